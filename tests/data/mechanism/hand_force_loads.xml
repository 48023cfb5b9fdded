<?xml version="1.0" encoding="UTF-8"?>
<!-- Sinew's end-effector hand force on flexion_extension (tools/opensim_ref/mechanism_refs.py). -->
<OpenSimDocument Version="40000">
    <ExternalLoads name="hand_force">
        <objects>
            <ExternalForce name="hand_force">
                <applied_to_body>hand</applied_to_body>
                <force_expressed_in_body>ground</force_expressed_in_body>
                <point_expressed_in_body>hand</point_expressed_in_body>
                <force_identifier>hand_force_v</force_identifier>
                <point_identifier>hand_force_p</point_identifier>
                <data_source_name>hand_force</data_source_name>
            </ExternalForce>
        </objects>
        <datafile>hand_force.mot</datafile>
    </ExternalLoads>
</OpenSimDocument>
