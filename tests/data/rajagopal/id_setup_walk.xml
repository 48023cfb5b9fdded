<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000"><InverseDynamicsTool name="matrix">
<results_directory>.</results_directory><model_file>subject_scaled_walk.osim</model_file>
<time_range>0.5 1.1</time_range><forces_to_exclude>Muscles</forces_to_exclude>
<external_loads_file>grf_walk.xml</external_loads_file><coordinates_file>opensim46_ik.mot</coordinates_file>
<lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
<output_gen_force_file>opensim46_id.sto</output_gen_force_file></InverseDynamicsTool></OpenSimDocument>