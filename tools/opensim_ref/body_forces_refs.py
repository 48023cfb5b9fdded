#!/usr/bin/env python3
"""OpenSim 4.6 references for `joints_to_report_body_forces` (tests/it/id_golden.rs).

    /work/osimvenv/bin/python tools/opensim_ref/body_forces_refs.py

Runs the InverseDynamicsTool on the two committed setups of
tests/data/id/body_forces/ (the gait10dof18musc walk with five joints, 6 Hz;
the all-joint-types model's movement with every joint, unfiltered) and keeps
their body-force files as ``opensim46_body_forces_at_joints.sto`` and
``opensim46_all_joint_types_body_forces.sto``.
"""
import os
import shutil

import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DIR = os.path.join(REPO, "tests", "data", "id", "body_forces")
CASES = [
    ("setup_ID.xml", "body_forces_at_joints.sto", "opensim46_body_forces_at_joints.sto"),
    ("setup_ID_all_joint_types.xml", "all_joint_types_body_forces.sto", "opensim46_all_joint_types_body_forces.sto"),
]


def main():
    osim.Logger.setLevelString("error")
    try:
        osim.Logger.removeFileSink()
    except Exception:
        pass
    cwd = os.getcwd()
    os.chdir(DIR)
    try:
        for setup, out, keep in CASES:
            osim.InverseDynamicsTool(setup).run()
            shutil.move(os.path.join("out", out), keep)
            shutil.rmtree("out")
            print("wrote", os.path.join(DIR, keep))
    finally:
        os.chdir(cwd)


if __name__ == "__main__":
    main()
