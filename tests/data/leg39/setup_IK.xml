<?xml version="1.0" encoding="UTF-8"?>
<!-- IK on leg39.osim (tools/opensim_ref/coupled_models_refs.py). -->
<OpenSimDocument Version="40000">
    <InverseKinematicsTool name="leg39">
        <model_file>../models/leg39/leg39.osim</model_file>
        <constraint_weight>Inf</constraint_weight>
        <accuracy>1e-10</accuracy>
        <IKTaskSet><objects>
            <IKMarkerTask name="R.ASIS"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="L.ASIS"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="V.Sacral"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="R.Thigh.Upper"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="R.Thigh.Front"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="R.Thigh.Rear"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="R.Shank.Upper"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="R.Shank.Front"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="R.Shank.Rear"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="R.Heel"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="R.Midfoot.Lat"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="R.Toe.Tip"><apply>true</apply><weight>1</weight></IKMarkerTask>
        </objects></IKTaskSet>
        <marker_file>markers.trc</marker_file>
        <time_range>0 1</time_range>
        <output_motion_file>opensim46_IK.mot</output_motion_file>
        <report_errors>false</report_errors>
        <results_directory>out</results_directory>
    </InverseKinematicsTool>
</OpenSimDocument>
