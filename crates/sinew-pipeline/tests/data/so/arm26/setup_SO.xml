<?xml version="1.0" encoding="UTF-8"?>
<!-- The setup OpenSim 4.6 ran for the reference outputs in this folder, with
     paths pointed at the copies in this repository (see tests/data/SOURCES.md). -->
<OpenSimDocument Version="30000">
	<AnalyzeTool name="arm26">
		<model_file> ../../models/arm26/arm26.osim </model_file>
		<replace_force_set> false </replace_force_set>
		<force_set_files>  </force_set_files>
		<results_directory> out </results_directory>
		<initial_time> 0 </initial_time>
		<final_time> 1 </final_time>
		<AnalysisSet><objects>
			<StaticOptimization name="StaticOptimization">
				<step_interval>1</step_interval>
				<use_model_force_set>true</use_model_force_set>
				<activation_exponent>2</activation_exponent>
				<use_muscle_physiology>true</use_muscle_physiology>
				<optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
			</StaticOptimization>
		</objects></AnalysisSet>
		<external_loads_file>  </external_loads_file>
		<coordinates_file> ../../id/arm26/arm26_InverseKinematics_os46.mot </coordinates_file>
		<lowpass_cutoff_frequency_for_coordinates> 6 </lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
