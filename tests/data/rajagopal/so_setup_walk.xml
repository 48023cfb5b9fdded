<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000"><AnalyzeTool name="opensim46_so">
<model_file>subject_scaled_walk.osim</model_file><replace_force_set>false</replace_force_set><force_set_files>reserves.xml</force_set_files>
<results_directory>.</results_directory><initial_time>0.5</initial_time><final_time>1.1</final_time>
<AnalysisSet><objects><StaticOptimization name="StaticOptimization"><start_time>0.5</start_time><end_time>1.1</end_time>
<step_interval>1</step_interval><use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
<use_muscle_physiology>true</use_muscle_physiology><optimizer_convergence_criterion>1e-08</optimizer_convergence_criterion>
<optimizer_max_iterations>1000</optimizer_max_iterations></StaticOptimization></objects></AnalysisSet>
<external_loads_file>grf_walk.xml</external_loads_file><coordinates_file>opensim46_ik.mot</coordinates_file>
<lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates></AnalyzeTool></OpenSimDocument>