<?xml version='1.0' encoding='UTF-8'?>
<!-- As ../gait10dof18musc/setup_ID_refIK.xml (OpenSim 4.6 walk_Setup_ID.xml (opensim-models Pipelines/Gait10dof18musc/ID) with the
     paths of that folder), reporting the equivalent body forces at five joints. -->
<OpenSimDocument Version="30000">
	<InverseDynamicsTool name="walk_subject">
		<model_file> ../../models/gait10dof18musc/subject01.osim </model_file>
		<results_directory> out </results_directory>
		<time_range> 0 2.5</time_range>
		<forces_to_exclude> Muscles</forces_to_exclude>
		<external_loads_file> ../gait10dof18musc/subject01_walk_grf.xml </external_loads_file>
		<coordinates_file> ../gait10dof18musc/subject01_walk_IK_reference.mot </coordinates_file>
		<lowpass_cutoff_frequency_for_coordinates> 6 </lowpass_cutoff_frequency_for_coordinates>
		<output_gen_force_file> subject01_walk_ID.sto </output_gen_force_file>
		<joints_to_report_body_forces> hip_r knee_r ankle_r back ground_pelvis </joints_to_report_body_forces>
		<output_body_forces_file> body_forces_at_joints.sto </output_body_forces_file>
	</InverseDynamicsTool>
</OpenSimDocument>
