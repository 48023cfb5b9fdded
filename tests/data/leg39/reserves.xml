<?xml version="1.0" encoding="UTF-8"?>
<!-- Reserve actuators for the SO reference (tools/opensim_ref/coupled_models_refs.py). -->
<OpenSimDocument Version="40000">
    <ForceSet name="reserves">
        <objects>
            <CoordinateActuator name="FX">
                <coordinate>pelvis_tx</coordinate>
                <optimal_force>100</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="FY">
                <coordinate>pelvis_ty</coordinate>
                <optimal_force>100</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="FZ">
                <coordinate>pelvis_tz</coordinate>
                <optimal_force>100</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="hip_r_reserve">
                <coordinate>hip_angle_r</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="knee_r_reserve">
                <coordinate>knee_angle_r</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="ankle_r_reserve">
                <coordinate>ankle_angle_r</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
        </objects>
        <groups/>
    </ForceSet>
</OpenSimDocument>
