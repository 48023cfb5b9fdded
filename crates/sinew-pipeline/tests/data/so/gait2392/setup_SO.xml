<?xml version="1.0" encoding="UTF-8"?>
<!-- The setup OpenSim 4.6 ran for the reference outputs in this folder, with
     paths pointed at the copies in this repository (see tests/data/SOURCES.md). -->
<OpenSimDocument Version="30000">
	<AnalyzeTool name="subject01">
		<model_file> ../../models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim </model_file>
		<replace_force_set> false </replace_force_set>
		<force_set_files> gait2392_SO_weak_Residual_Actuators.xml </force_set_files>
		<results_directory> out </results_directory>
		<initial_time> 0.5 </initial_time>
		<final_time> 1.9990000000000001 </final_time>
		<AnalysisSet><objects>
			<StaticOptimization name="StaticOptimization">
				<step_interval>1</step_interval>
				<use_model_force_set>true</use_model_force_set>
				<activation_exponent>2</activation_exponent>
				<use_muscle_physiology>true</use_muscle_physiology>
				<optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
			</StaticOptimization>
		</objects></AnalysisSet>
		<external_loads_file> foot_floor_loads.xml </external_loads_file>
		<coordinates_file> subject01_walk1_Kinematics.sto </coordinates_file>
		<lowpass_cutoff_frequency_for_coordinates> -1 </lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
