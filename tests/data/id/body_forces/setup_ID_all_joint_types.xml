<?xml version="1.0" encoding="UTF-8"?>
<!-- Equivalent body forces at every joint of the all-joint-types model on its 2 s movement (unfiltered). -->
<OpenSimDocument Version="40000">
  <InverseDynamicsTool name="all_joint_types">
    <model_file>../../joints/all_joint_types.osim</model_file>
    <results_directory>out</results_directory>
    <time_range>0 2</time_range>
    <forces_to_exclude>Muscles</forces_to_exclude>
    <coordinates_file>../ball_joints/all_joint_types_movement.mot</coordinates_file>
    <lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
    <output_gen_force_file>all_joint_types_ID.sto</output_gen_force_file>
    <joints_to_report_body_forces>pin slider universal gimbal ball free planar custom </joints_to_report_body_forces>
    <output_body_forces_file>all_joint_types_body_forces.sto</output_body_forces_file>
  </InverseDynamicsTool>
</OpenSimDocument>
