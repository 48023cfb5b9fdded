<?xml version="1.0" encoding="UTF-8" ?>
<!-- Benchmark input (tools/bench/analyses.sh): the gait2392 analyses setup of
     tests/data/analyses/gait2392/analyses (Kinematics, MuscleAnalysis, BodyKinematics, two
     PointKinematics; OpenSim 4.6's reference run, 0.7-0.9 s) over the whole walk of its coordinates
     file, 0.5-4 s (211 frames at 60 Hz); run by both `sinew analyze --setup` and OpenSim 4.6 from this folder. -->
<OpenSimDocument Version="40600">
	<AnalyzeTool name="subject01_walk1">
		<!--Name of the .osim file used to construct a model.-->
		<model_file>../../../tests/data/analyses/gait2392/analyses/subject01_simbody.osim</model_file>
		<!--Replace the model's force set with sets specified in <force_set_files>? If false, the force set is appended to.-->
		<replace_force_set>false</replace_force_set>
		<!--List of xml files used to construct a force set for the model.-->
		<force_set_files />
		<!--Directory used for writing results.-->
		<results_directory>out</results_directory>
		<!--Output precision.  It is 8 by default.-->
		<output_precision>20</output_precision>
		<!--Initial time for the simulation.-->
		<initial_time>0.5</initial_time>
		<!--Final time for the simulation.-->
		<final_time>4</final_time>
		<!--Flag indicating whether or not to compute equilibrium values for states other than the coordinates or speeds.  For example, equilibrium muscle fiber lengths or muscle forces.-->
		<solve_for_equilibrium_for_auxiliary_states>true</solve_for_equilibrium_for_auxiliary_states>
		<!--Maximum number of integrator steps.-->
		<maximum_number_of_integrator_steps>20000</maximum_number_of_integrator_steps>
		<!--Maximum integration step size.-->
		<maximum_integrator_step_size>1</maximum_integrator_step_size>
		<!--Minimum integration step size.-->
		<minimum_integrator_step_size>1e-08</minimum_integrator_step_size>
		<!--Integrator error tolerance. When the error is greater, the integrator step size is decreased.-->
		<integrator_error_tolerance>1.0000000000000001e-05</integrator_error_tolerance>
		<!--Set of analyses to be run during the investigation.-->
		<AnalysisSet name="Analyses">
			<objects>
				<Kinematics name="Kinematics">
					<!--Flag (true or false) specifying whether on. True by default.-->
					<on>true</on>
					<!--Start time.-->
					<start_time>0.5</start_time>
					<!--End time.-->
					<end_time>4</end_time>
					<!--Specifies how often to store results during a simulation. More specifically, the interval (a positive integer) specifies how many successful integration steps should be taken before results are recorded again.-->
					<step_interval>1</step_interval>
					<!--Flag (true or false) indicating whether the results are in degrees or not.-->
					<in_degrees>true</in_degrees>
				</Kinematics>
				<MuscleAnalysis name="MuscleAnalysis">
					<!--Flag (true or false) specifying whether on. True by default.-->
					<on>true</on>
					<!--Start time.-->
					<start_time>0.5</start_time>
					<!--End time.-->
					<end_time>4</end_time>
					<!--Specifies how often to store results during a simulation. More specifically, the interval (a positive integer) specifies how many successful integration steps should be taken before results are recorded again.-->
					<step_interval>1</step_interval>
					<!--Flag (true or false) indicating whether the results are in degrees or not.-->
					<in_degrees>true</in_degrees>
					<!--List of muscles for which to perform the analysis. Use 'all' to perform the analysis for all muscles.-->
					<muscle_list> all</muscle_list>
					<!--List of generalized coordinates for which to compute moment arms. Use 'all' to compute for all coordinates.-->
					<moment_arm_coordinate_list> knee_angle_r hip_flexion_r</moment_arm_coordinate_list>
					<!--Flag indicating whether moment-arms and/or moments should be computed.-->
					<compute_moments>true</compute_moments>
				</MuscleAnalysis>
				<BodyKinematics name="BodyKinematics">
					<!--Flag (true or false) specifying whether on. True by default.-->
					<on>true</on>
					<!--Start time.-->
					<start_time>0.5</start_time>
					<!--End time.-->
					<end_time>4</end_time>
					<!--Specifies how often to store results during a simulation. More specifically, the interval (a positive integer) specifies how many successful integration steps should be taken before results are recorded again.-->
					<step_interval>1</step_interval>
					<!--Flag (true or false) indicating whether the results are in degrees or not.-->
					<in_degrees>true</in_degrees>
					<!--Names of bodies to record kinematics for.  Use 'all' to record all bodies.  The special name 'center_of_mass' refers to the combined center of mass.-->
					<bodies> all</bodies>
					<!--Flag (true or false) indicating whether to express results in the global frame or local-frames of the bodies. Body positions and center of mass results are always given in the global frame. This flag is set to false by default.-->
					<express_results_in_body_local_frame>false</express_results_in_body_local_frame>
				</BodyKinematics>
				<PointKinematics name="PointKinematics">
					<!--Flag (true or false) specifying whether on. True by default.-->
					<on>true</on>
					<!--Start time.-->
					<start_time>0.5</start_time>
					<!--End time.-->
					<end_time>4</end_time>
					<!--Specifies how often to store results during a simulation. More specifically, the interval (a positive integer) specifies how many successful integration steps should be taken before results are recorded again.-->
					<step_interval>1</step_interval>
					<!--Flag (true or false) indicating whether the results are in degrees or not.-->
					<in_degrees>true</in_degrees>
					<body_name>calcn_r</body_name>
					<relative_to_body_name>none</relative_to_body_name>
					<point_name>heel</point_name>
					<point> -0.02 0.02 0</point>
				</PointKinematics>
				<PointKinematics name="PointKinematicsPelvis">
					<!--Flag (true or false) specifying whether on. True by default.-->
					<on>true</on>
					<!--Start time.-->
					<start_time>0.5</start_time>
					<!--End time.-->
					<end_time>4</end_time>
					<!--Specifies how often to store results during a simulation. More specifically, the interval (a positive integer) specifies how many successful integration steps should be taken before results are recorded again.-->
					<step_interval>1</step_interval>
					<!--Flag (true or false) indicating whether the results are in degrees or not.-->
					<in_degrees>true</in_degrees>
					<body_name>calcn_r</body_name>
					<relative_to_body_name>pelvis</relative_to_body_name>
					<point_name>heel</point_name>
					<point> -0.02 0.02 0</point>
				</PointKinematics>
			</objects>
			<groups />
		</AnalysisSet>
		<!--Controller objects in the model.-->
		<ControllerSet name="Controllers">
			<objects />
			<groups />
		</ControllerSet>
		<!--XML file (.xml) containing the forces applied to the model as ExternalLoads.-->
		<external_loads_file />
		<!--Storage file (.sto) containing the time history of states for the model. This file often contains multiple rows of data, each row being a time-stamped array of states. The first column contains the time.  The rest of the columns contain the states in the order appropriate for the model. In a storage file, unlike a motion file (.mot), non-uniform time spacing is allowed.  If the user-specified initial time for a simulation does not correspond exactly to one of the time stamps in this file, interpolation is NOT used because it is sometimes necessary to use an exact set of states for analyses.  Instead, the closest earlier set of states is used.-->
		<states_file />
		<!--Motion file (.mot) or storage file (.sto) containing the time history of the generalized coordinates for the model. These can be specified in place of the states file.-->
		<coordinates_file>../../../tests/data/analyses/gait2392/analyses/subject01_walk1_ik.mot</coordinates_file>
		<!--Storage file (.sto) containing the time history of the generalized speeds for the model. If coordinates_file is used in place of states_file, these can be optionally set as well to give the speeds. If not specified, speeds will be computed from coordinates by differentiation.-->
		<speeds_file />
		<!--Low-pass cut-off frequency for filtering the coordinates_file data (currently does not apply to states_file or speeds_file). A negative value results in no filtering. The default value is -1.0, so no filtering.-->
		<lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
