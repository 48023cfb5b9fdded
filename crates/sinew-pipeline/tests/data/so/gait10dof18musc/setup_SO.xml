<?xml version='1.0' encoding='UTF-8'?>
<!-- The setup OpenSim 4.6 ran for the reference outputs beside this file
     (/work/shared/.../gait10dof18musc/opensim-4.6/SO/setup.xml), with the
     paths pointed at the copies in this repository. -->
<OpenSimDocument Version="30517">
	<AnalyzeTool name="subject01_walk">
		<model_file> ../../models/gait10dof18musc/subject01.osim </model_file>
		<replace_force_set>false</replace_force_set>
		<force_set_files> gait10dof_Reserve_Actuators.xml </force_set_files>
		<results_directory> out </results_directory>
		<initial_time> 0 </initial_time>
		<final_time> 2.5 </final_time>
		<AnalysisSet name="Analyses">
			<objects>
				<StaticOptimization name="StaticOptimization">
					<step_interval>1</step_interval>
					<use_model_force_set>true</use_model_force_set>
					<activation_exponent>2</activation_exponent>
					<use_muscle_physiology>true</use_muscle_physiology>
					<optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
					<optimizer_max_iterations>100</optimizer_max_iterations>
				</StaticOptimization>
			</objects>
		</AnalysisSet>
		<external_loads_file> ../../id/gait10dof18musc/subject01_walk_grf.xml </external_loads_file>
		<coordinates_file> ../../id/gait10dof18musc/subject01_walk_IK_os46.mot </coordinates_file>
		<lowpass_cutoff_frequency_for_coordinates> 6 </lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
