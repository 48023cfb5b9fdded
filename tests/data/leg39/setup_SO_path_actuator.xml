<?xml version="1.0" encoding="UTF-8"?>
<!-- SO on leg39.osim of OpenSim's IK output, unfiltered, with a PathActuator, (tools/opensim_ref/coupled_models_refs.py). -->
<OpenSimDocument Version="40000">
    <AnalyzeTool name="leg39">
        <model_file>../models/leg39/leg39.osim</model_file>
        <replace_force_set>false</replace_force_set>
        <force_set_files>path_actuator.xml</force_set_files>
        <results_directory>out</results_directory>
        <initial_time>0</initial_time>
        <final_time>1</final_time>
        <AnalysisSet><objects>
            <StaticOptimization name="StaticOptimization">
                <step_interval>1</step_interval>
                <use_model_force_set>true</use_model_force_set>
                <activation_exponent>2</activation_exponent>
                <use_muscle_physiology>true</use_muscle_physiology>
                <optimizer_convergence_criterion>1e-08</optimizer_convergence_criterion>
                <optimizer_max_iterations>1000</optimizer_max_iterations>
            </StaticOptimization>
        </objects></AnalysisSet>
        <external_loads_file></external_loads_file>
        <coordinates_file>opensim46_IK.mot</coordinates_file>
        <lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
    </AnalyzeTool>
</OpenSimDocument>
