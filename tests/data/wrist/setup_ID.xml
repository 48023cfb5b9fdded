<?xml version="1.0" encoding="UTF-8"?>
<!-- ID on wrist_mass.osim of OpenSim's IK output (tools/opensim_ref/coupled_models_refs.py). -->
<OpenSimDocument Version="40000">
    <InverseDynamicsTool name="wrist">
        <model_file>wrist_mass.osim</model_file>
        <results_directory>out</results_directory>
        <coordinates_file>opensim46_IK.mot</coordinates_file>
        <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
        <time_range>0 1</time_range>
        <forces_to_exclude>Muscles</forces_to_exclude>
        <output_gen_force_file>opensim46_ID.sto</output_gen_force_file>
    </InverseDynamicsTool>
</OpenSimDocument>
