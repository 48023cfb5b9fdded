<?xml version="1.0" encoding="UTF-8"?>
<!-- IK on the ThoracoscapularShoulderModel (tools/opensim_ref/ik_thoracoscapular_ref.py). -->
<OpenSimDocument Version="40000">
    <InverseKinematicsTool name="thoracoscapular">
        <model_file>../../models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim</model_file>
        <constraint_weight>Inf</constraint_weight>
        <accuracy>1e-08</accuracy>
        <IKTaskSet><objects>
            <IKMarkerTask name="ij"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="c7"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="t8"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="px"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ClavicleMassCenter"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="acc"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="sc"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ScapulaMassCenter"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ScapulaThoracicContactPt"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ac"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ai"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ts"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="aa"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="HumerusMassCenter"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="gu"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="EpL"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="EpM"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="centelbow"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="centijc7"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="centpxt8"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ijc"><apply>true</apply><weight>1</weight></IKMarkerTask>
        </objects></IKTaskSet>
        <marker_file>markers.trc</marker_file>
        <time_range>0 1</time_range>
        <output_motion_file>opensim46_ik.mot</output_motion_file>
        <report_errors>true</report_errors>
        <results_directory>out</results_directory>
    </InverseKinematicsTool>
</OpenSimDocument>
