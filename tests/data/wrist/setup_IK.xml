<?xml version="1.0" encoding="UTF-8"?>
<!-- IK on wrist_mass.osim (tools/opensim_ref/coupled_models_refs.py). -->
<OpenSimDocument Version="40000">
    <InverseKinematicsTool name="wrist">
        <model_file>wrist_mass.osim</model_file>
        <constraint_weight>Inf</constraint_weight>
        <accuracy>1e-10</accuracy>
        <IKTaskSet><objects>
            <IKMarkerTask name="ulna_prox"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ulna_dist"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="radius_prox"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="radius_dist"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="radius_back"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="mc2_base"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="mc2_head"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="mc3_head"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="mc5_head"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="hand_back"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ph1"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ph2"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ph3"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="ph1_side"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="thumb_tip"><apply>true</apply><weight>1</weight></IKMarkerTask>
            <IKMarkerTask name="thumb_side"><apply>true</apply><weight>1</weight></IKMarkerTask>
        </objects></IKTaskSet>
        <marker_file>markers.trc</marker_file>
        <time_range>0 1</time_range>
        <output_motion_file>opensim46_IK.mot</output_motion_file>
        <report_errors>false</report_errors>
        <results_directory>out</results_directory>
    </InverseKinematicsTool>
</OpenSimDocument>
