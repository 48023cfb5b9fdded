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
            <PathActuator name="knee_assist">
                <min_control>-Inf</min_control>
                <max_control>Inf</max_control>
                <GeometryPath name="geometrypath">
                    <PathPointSet>
                        <objects>
                                <PathPoint name="knee_assist-P1">
                                    <socket_parent_frame>/bodyset/femur_r</socket_parent_frame>
                                    <location>0.035 -0.3 0.0</location>
                                </PathPoint>
                                <PathPoint name="knee_assist-P2">
                                    <socket_parent_frame>/bodyset/tibia_r</socket_parent_frame>
                                    <location>0.04 -0.06 0.0</location>
                                </PathPoint>
                        </objects>
                    </PathPointSet>
                </GeometryPath>
                <optimal_force>50</optimal_force>
            </PathActuator>
        </objects>
        <groups/>
    </ForceSet>
</OpenSimDocument>
