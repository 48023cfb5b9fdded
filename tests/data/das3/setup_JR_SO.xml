<?xml version="1.0" encoding="UTF-8"?>
<!-- JointReaction of the arm chain of models/das3_simplified.osim on OpenSim's SO forces (tools/opensim_ref/bearing_refs.py). -->
<OpenSimDocument Version="40000">
    <AnalyzeTool name="das3">
        <model_file>../../../models/das3_simplified.osim</model_file>
        <replace_force_set>false</replace_force_set>
        <force_set_files>../../../models/das3_simplified_reserves.xml</force_set_files>
        <results_directory>results</results_directory>
        <initial_time>0</initial_time>
        <final_time>2</final_time>
        <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
        <AnalysisSet><objects>
            <JointReaction name="JointReaction">
                <on>true</on>
                <start_time>0</start_time>
                <end_time>2</end_time>
                <step_interval>1</step_interval>
                <in_degrees>true</in_degrees>
                <forces_file>opensim46_SO_force.sto</forces_file>
                <joint_names> glenohumeral elbow radioulnar wrist </joint_names>
                <apply_on_bodies> child </apply_on_bodies>
                <express_in_frame> ground </express_in_frame>
            </JointReaction>
        </objects></AnalysisSet>
        <external_loads_file></external_loads_file>
        <coordinates_file>das3_movement.mot</coordinates_file>
        <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
    </AnalyzeTool>
</OpenSimDocument>
