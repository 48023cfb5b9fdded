#!/usr/bin/env python3
"""OpenSim 4.6's JointReaction of the arm chain of models/das3_simplified.osim
on OpenSim's own static-optimisation forces: the reference for the muscles'
bearing loads of the mechanism comparison (crates/sinew-rehab/tests/it/mechanisms.rs).

    /work/osimvenv/bin/python tools/opensim_ref/bearing_refs.py

Inputs (all in the repository): the model and its reserve actuators
(models/das3_simplified_reserves.xml), the movement
tests/data/das3/das3_movement.mot (6 Hz low-pass) and OpenSim's SO forces
on it, tests/data/das3/opensim46_SO_force.sto (IPOPT tolerance 1e-8; both
made by tools/opensim_ref/das3_refs.py). The AnalyzeTool runs one
JointReaction with that forces file over 0-2 s (every frame) for the joints
from the humerus to the hand (glenohumeral, elbow, radioulnar, wrist), each
on its child body and expressed in ground.

Writes tests/data/das3/setup_JR_SO.xml (paths relative to it, as
setup_SO.xml) and tests/data/das3/opensim46_JR_SO_ReactionLoads.sto.
OpenSim runs in a temporary folder (no opensim.log in the repository).
"""
import os
import shutil
import tempfile

import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(REPO, "tests", "data", "das3")
JOINTS = ["glenohumeral", "elbow", "radioulnar", "wrist"]

SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<!-- JointReaction of the arm chain of models/das3_simplified.osim on OpenSim's SO forces (tools/opensim_ref/bearing_refs.py). -->
<OpenSimDocument Version="40000">
    <AnalyzeTool name="das3">
        <model_file>../../../models/das3_simplified.osim</model_file>
        <replace_force_set>false</replace_force_set>
        <force_set_files>../../../models/das3_simplified_reserves.xml</force_set_files>
        <results_directory>results</results_directory>
        <initial_time>0</initial_time>
        <final_time>2</final_time>
        <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
        <AnalysisSet><objects>
            <JointReaction name="JointReaction">
                <on>true</on>
                <start_time>0</start_time>
                <end_time>2</end_time>
                <step_interval>1</step_interval>
                <in_degrees>true</in_degrees>
                <forces_file>opensim46_SO_force.sto</forces_file>
                <joint_names> {joints} </joint_names>
                <apply_on_bodies> child </apply_on_bodies>
                <express_in_frame> ground </express_in_frame>
            </JointReaction>
        </objects></AnalysisSet>
        <external_loads_file></external_loads_file>
        <coordinates_file>das3_movement.mot</coordinates_file>
        <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
    </AnalyzeTool>
</OpenSimDocument>
""".format(joints=" ".join(JOINTS))


def main():
    setup = os.path.join(DATA, "setup_JR_SO.xml")
    with open(setup, "w") as f:
        f.write(SETUP)
    tmp = tempfile.mkdtemp()
    try:
        # The setup's relative paths resolve against the tool's folder: run on
        # a copy of the inputs in the same layout.
        work = os.path.join(tmp, "tests", "data", "das3")
        os.makedirs(work)
        os.makedirs(os.path.join(tmp, "models"))
        for f in ["setup_JR_SO.xml", "das3_movement.mot", "opensim46_SO_force.sto"]:
            shutil.copy(os.path.join(DATA, f), work)
        for f in ["das3_simplified.osim", "das3_simplified_reserves.xml"]:
            shutil.copy(os.path.join(REPO, "models", f), os.path.join(tmp, "models"))
        for d in ["Geometry"]:
            src = os.path.join(REPO, "models", d)
            if os.path.isdir(src):
                shutil.copytree(src, os.path.join(tmp, "models", d))
        cwd = os.getcwd()
        os.chdir(work)
        try:
            osim.Logger.removeFileSink()
            tool = osim.AnalyzeTool("setup_JR_SO.xml")
            tool.run()
        finally:
            os.chdir(cwd)
        out = os.path.join(DATA, "opensim46_JR_SO_ReactionLoads.sto")
        shutil.copy(os.path.join(work, "results", "das3_JointReaction_ReactionLoads.sto"), out)
        print(f"wrote {os.path.relpath(setup, REPO)} and {os.path.relpath(out, REPO)}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
