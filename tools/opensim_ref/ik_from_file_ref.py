#!/usr/bin/env python3
"""OpenSim 4.6 IK reference with `from_file` coordinate tasks (tests/it/ik_golden.rs).

    /work/osimvenv/bin/python tools/opensim_ref/ik_from_file_ref.py

The gait10dof18musc walking trial of tests/data/ik/gait10dof18musc/, with two
coordinate tasks taking their values from a coordinate file: OpenSim's own IK
result, subsampled to every third row (so the targets between the file's
rows come from OpenSim's spline, GCVSplineSet(5, …), not from samples) and
with knee_angle_r offset by 8·sin(2πt) degrees (so the task pulls against
the markers). Writes into tests/data/ik/from_file/: ``targets.mot``,
``setup_IK.xml`` (accuracy 1e-8; knee_angle_r weight 20, hip_flexion_r
weight 5, from_file) and ``opensim46_ik.mot``.
"""
import math
import os
import re
import shutil

import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SRC = os.path.join(REPO, "tests", "data", "ik", "gait10dof18musc")
OUT = os.path.join(REPO, "tests", "data", "ik", "from_file")


def main():
    osim.Logger.setLevelString("error")
    try:
        osim.Logger.removeFileSink()
    except Exception:
        pass
    os.makedirs(OUT, exist_ok=True)
    text = open(os.path.join(SRC, "opensim-4.6", "subject01_walk_IK.mot")).read()
    head, body = text.split("endheader\n", 1)
    lines = body.strip("\n").split("\n")
    labels = lines[0].split("\t")
    rows = [l for l in lines[1:] if l.strip()]
    keep = rows[::3]
    k = [x.strip() for x in labels].index("knee_angle_r")
    out_rows = []
    for r in keep:
        v = [float(x) for x in r.split("\t")]
        v[k] += 8.0 * math.sin(2 * math.pi * v[0])
        out_rows.append("\t".join(repr(x) for x in v))
    head = re.sub(r"nRows=\d+", f"nRows={len(out_rows)}", head)
    with open(os.path.join(OUT, "targets.mot"), "w") as f:
        f.write(head + "endheader\n" + lines[0] + "\n" + "\n".join(out_rows) + "\n")
    setup = open(os.path.join(SRC, "walk_Setup_IK.xml")).read()
    setup = setup.replace("../../models/", "../../models/").replace("../../formats/", "../../formats/")
    setup = re.sub(r"<accuracy>.*?</accuracy>", "<accuracy>1e-08</accuracy>", setup)
    setup = re.sub(r"<coordinate_file>.*?</coordinate_file>", "<coordinate_file> targets.mot </coordinate_file>", setup)
    setup = re.sub(r"<output_motion_file>.*?</output_motion_file>", "<output_motion_file> opensim46_ik.mot </output_motion_file>", setup)
    tasks = (
        "<IKCoordinateTask name=\"knee_angle_r\"><apply>true</apply><weight>20</weight><value_type>from_file</value_type></IKCoordinateTask>\n"
        "<IKCoordinateTask name=\"hip_flexion_r\"><apply>true</apply><weight>5</weight><value_type>from_file</value_type></IKCoordinateTask>\n"
    )
    setup = setup.replace("<objects>", "<objects>\n" + tasks, 1)
    with open(os.path.join(OUT, "setup_IK.xml"), "w") as f:
        f.write(setup)
    cwd = os.getcwd()
    os.chdir(OUT)
    try:
        tool = osim.InverseKinematicsTool("setup_IK.xml")
        tool.run()
        if os.path.isdir("out"):
            shutil.rmtree("out")
    finally:
        os.chdir(cwd)
    print("wrote", OUT)


if __name__ == "__main__":
    main()
