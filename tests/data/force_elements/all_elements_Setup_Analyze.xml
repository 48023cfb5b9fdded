<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <AnalyzeTool name="all_elements">
    <model_file>all_elements.osim</model_file>
    <results_directory>.</results_directory>
    <output_precision>20</output_precision>
    <initial_time>0</initial_time>
    <final_time>1</final_time>
    <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
    <AnalysisSet name="Analyses"><objects>
      <ForceReporter name="ForceReporter">
        <on>true</on><start_time>0</start_time><end_time>1</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
        <include_constraint_forces>false</include_constraint_forces>
      </ForceReporter>
      <JointReaction name="JointReaction">
        <on>true</on><start_time>0</start_time><end_time>1</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
        <forces_file />
        <joint_names> hip knee ankle slide hip knee ankle slide</joint_names>
        <apply_on_bodies> child child child child parent parent parent parent</apply_on_bodies>
        <express_in_frame> ground child ground child ground parent child ground</express_in_frame>
      </JointReaction>
    </objects></AnalysisSet>
    <coordinates_file>motion.mot</coordinates_file>
    <lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
  </AnalyzeTool>
</OpenSimDocument>
