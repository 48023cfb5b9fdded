<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000"><ForceSet name="reserves"><objects>
<CoordinateActuator name="reserve_pelvis_tilt"><coordinate>pelvis_tilt</coordinate>
<optimal_force>1000</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_pelvis_list"><coordinate>pelvis_list</coordinate>
<optimal_force>1000</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_pelvis_rotation"><coordinate>pelvis_rotation</coordinate>
<optimal_force>1000</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_pelvis_tx"><coordinate>pelvis_tx</coordinate>
<optimal_force>1000</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_pelvis_ty"><coordinate>pelvis_ty</coordinate>
<optimal_force>1000</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_pelvis_tz"><coordinate>pelvis_tz</coordinate>
<optimal_force>1000</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_hip_flexion_r"><coordinate>hip_flexion_r</coordinate>
<optimal_force>1</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_hip_adduction_r"><coordinate>hip_adduction_r</coordinate>
<optimal_force>1</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_hip_rotation_r"><coordinate>hip_rotation_r</coordinate>
<optimal_force>1</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_knee_angle_r"><coordinate>knee_angle_r</coordinate>
<optimal_force>1</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_ankle_angle_r"><coordinate>ankle_angle_r</coordinate>
<optimal_force>1</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_hip_flexion_l"><coordinate>hip_flexion_l</coordinate>
<optimal_force>1</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_hip_adduction_l"><coordinate>hip_adduction_l</coordinate>
<optimal_force>1</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_hip_rotation_l"><coordinate>hip_rotation_l</coordinate>
<optimal_force>1</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_knee_angle_l"><coordinate>knee_angle_l</coordinate>
<optimal_force>1</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
<CoordinateActuator name="reserve_ankle_angle_l"><coordinate>ankle_angle_l</coordinate>
<optimal_force>1</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>
</objects><groups/></ForceSet></OpenSimDocument>
