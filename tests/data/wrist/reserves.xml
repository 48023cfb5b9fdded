<?xml version="1.0" encoding="UTF-8"?>
<!-- Reserve actuators for the SO reference (tools/opensim_ref/coupled_models_refs.py). -->
<OpenSimDocument Version="40000">
    <ForceSet name="reserves">
        <objects>
            <CoordinateActuator name="reserve_elbow_flexion">
                <coordinate>elbow_flexion</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="reserve_pro_sup">
                <coordinate>pro_sup</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="reserve_MCP2_lateral">
                <coordinate>MCP2_lateral</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="reserve_MCP2_flex">
                <coordinate>MCP2_flex</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="reserve_PIP_flex">
                <coordinate>PIP_flex</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="reserve_DIP_flex">
                <coordinate>DIP_flex</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="reserve_thumb_abd">
                <coordinate>thumb_abd</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="reserve_thumb_flex">
                <coordinate>thumb_flex</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="reserve_deviation">
                <coordinate>deviation</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
            <CoordinateActuator name="reserve_flexion">
                <coordinate>flexion</coordinate>
                <optimal_force>1</optimal_force>
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
            </CoordinateActuator>
        </objects>
        <groups/>
    </ForceSet>
</OpenSimDocument>
