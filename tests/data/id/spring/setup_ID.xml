<?xml version="1.0" encoding="UTF-8"?>
<!-- Inverse dynamics of the ankle-spring model (a CoordinateLimitForce on ankle_angle_r left on), as tools/opensim_ref/id_refs.py ran it. -->
<OpenSimDocument Version="40000">
  <InverseDynamicsTool name="spring">
    <model_file>../../models/gait10dof18musc_spring_so/subject01_adjusted_spring.osim</model_file>
    <results_directory>out</results_directory>
    <time_range>0.5 1.3</time_range>
    <forces_to_exclude>Muscles</forces_to_exclude>
    <external_loads_file>../../so/spring/externalForces.xml</external_loads_file>
    <coordinates_file>../../so/spring/walk_subject01_Kinematics_q.sto</coordinates_file>
    <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
    <output_gen_force_file>spring_id.sto</output_gen_force_file>
  </InverseDynamicsTool>
</OpenSimDocument>
