<?xml version="1.0" encoding="UTF-8"?>
<!-- Static optimisation of das3_movement.mot on models/das3_simplified.osim (tools/opensim_ref/das3_refs.py). -->
<OpenSimDocument Version="40000">
    <AnalyzeTool name="das3">
        <model_file>../../../models/das3_simplified.osim</model_file>
        <replace_force_set>false</replace_force_set>
        <force_set_files>../../../models/das3_simplified_reserves.xml</force_set_files>
        <results_directory>results</results_directory>
        <initial_time>0</initial_time>
        <final_time>2</final_time>
        <AnalysisSet><objects>
            <StaticOptimization name="StaticOptimization">
                <step_interval>1</step_interval>
                <use_model_force_set>true</use_model_force_set>
                <activation_exponent>2</activation_exponent>
                <use_muscle_physiology>true</use_muscle_physiology>
                <optimizer_convergence_criterion>1e-08</optimizer_convergence_criterion>
            </StaticOptimization>
        </objects></AnalysisSet>
        <external_loads_file></external_loads_file>
        <coordinates_file>das3_movement.mot</coordinates_file>
        <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
    </AnalyzeTool>
</OpenSimDocument>
