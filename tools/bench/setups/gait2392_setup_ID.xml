<?xml version="1.0" encoding="UTF-8"?>
<!-- Benchmark input (tools/bench/run.py): OpenSim's InverseDynamicsTool on the
     gait2392 walk of tests/data/so/gait2392 (1500 rows at 1 kHz, 0.5-1.999 s,
     measured ground reactions, coordinates low-pass filtered at 6 Hz), run by
     both `sinew id --setup` and OpenSim 4.6 from this folder. -->
<OpenSimDocument Version="40000">
	<InverseDynamicsTool name="subject01_walk1">
		<results_directory> out </results_directory>
		<model_file> ../../../tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim </model_file>
		<time_range> 0.5 1.9990000000000001 </time_range>
		<forces_to_exclude> Muscles </forces_to_exclude>
		<external_loads_file> ../../../tests/data/so/gait2392/foot_floor_loads.xml </external_loads_file>
		<coordinates_file> ../../../tests/data/so/gait2392/subject01_walk1_Kinematics.sto </coordinates_file>
		<lowpass_cutoff_frequency_for_coordinates> 6 </lowpass_cutoff_frequency_for_coordinates>
		<output_gen_force_file> subject01_walk1_ID.sto </output_gen_force_file>
	</InverseDynamicsTool>
</OpenSimDocument>
