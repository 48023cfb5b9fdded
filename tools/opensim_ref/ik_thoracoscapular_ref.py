#!/usr/bin/env python3
"""OpenSim 4.6 IK reference on the ThoracoscapularShoulderModel, whose
acromioclavicular PointConstraint ("AC") IK must enforce.

    /work/osimvenv/bin/python tools/opensim_ref/ik_thoracoscapular_ref.py

Writes into tests/data/ik/thoracoscapular/:

* ``truth.mot``: a 1 s, 50 Hz movement: thorax rotations, clavicle, the four
  scapulothoracic coordinates and the glenohumeral angles on sinusoids about
  their defaults (elbow, forearm and thorax translations locked), each pose
  then assembled by OpenSim so that the AC constraint holds;
* ``markers.trc``: the model's 21 markers at those poses (mm), and
  ``markers_noisy.trc`` with Gaussian noise (SD 2 mm per axis, seed 4242),
  with which the constraint matters: an IK that ignores it pulls the
  scapula off the clavicle;
* ``setup_IK.xml``: every marker weight 1, constraint weight infinite,
  accuracy 1e-8 (OpenSim's default 1e-5 stops short on weakly determined
  coordinates, see tests/it/ik_golden.rs);
* ``opensim46_ik{,_noisy}.mot`` and ``opensim46_ik{,_noisy}_marker_errors.sto``:
  OpenSim's InverseKinematicsTool on each.
"""
import math
import random
import os
import shutil
import tempfile

import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODEL = os.path.join(REPO, "tests", "data", "models", "thoracoscapular_shoulder", "ThoracoscapularShoulderModel.osim")
OUT = os.path.join(REPO, "tests", "data", "ik", "thoracoscapular")
RATE = 50.0
N = 51
# coordinate -> (amplitude rad, frequency Hz, phase rad) about the default.
MOVE = {
    "ground_thorax_rot_x": (0.05, 1.0, 0.0),
    "ground_thorax_rot_y": (0.08, 1.0, 0.7),
    "ground_thorax_rot_z": (0.05, 1.0, 1.4),
    "clav_prot": (0.08, 1.0, 0.3),
    "clav_elev": (0.06, 1.0, 1.1),
    "scapula_abduction": (0.08, 1.0, 0.5),
    "scapula_elevation": (0.06, 1.0, 1.9),
    "scapula_upward_rot": (0.15, 1.0, 2.3),
    "scapula_winging": (0.06, 1.0, 2.9),
    "plane_elv": (0.4, 1.0, 0.2),
    "shoulder_elv": (0.5, 1.0, 0.9),
    "axial_rot": (0.3, 1.0, 1.6),
}

SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<!-- IK on the ThoracoscapularShoulderModel (tools/opensim_ref/ik_thoracoscapular_ref.py). -->
<OpenSimDocument Version="40000">
    <InverseKinematicsTool name="thoracoscapular">
        <model_file>../../models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim</model_file>
        <constraint_weight>Inf</constraint_weight>
        <accuracy>1e-08</accuracy>
        <IKTaskSet><objects>
{tasks}
        </objects></IKTaskSet>
        <marker_file>markers.trc</marker_file>
        <time_range>0 1</time_range>
        <output_motion_file>opensim46_ik.mot</output_motion_file>
        <report_errors>true</report_errors>
        <results_directory>out</results_directory>
    </InverseKinematicsTool>
</OpenSimDocument>
"""


def main():
    osim.Logger.setLevelString("error")
    try:
        osim.Logger.removeFileSink()
    except Exception:
        pass
    os.makedirs(OUT, exist_ok=True)
    m = osim.Model(MODEL)
    s = m.initSystem()
    cs = m.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    markers = m.getMarkerSet()
    mnames = [markers.get(i).getName() for i in range(markers.getSize())]
    rows_q, rows_m, times = [], [], []
    for k in range(N):
        t = k / RATE
        for n in names:
            c = cs.get(n)
            if n in MOVE and not c.getLocked(s):
                a, f, ph = MOVE[n]
                c.setValue(s, c.getDefaultValue() + a * math.sin(2 * math.pi * f * t + ph), False)
            else:
                c.setValue(s, c.getDefaultValue(), False)
        m.assemble(s)
        m.realizePosition(s)
        rows_q.append([cs.get(n).getValue(s) for n in names])
        # Copy the numbers now: getLocationInGround returns a view of a cache.
        rows_m.append([[markers.get(i).getLocationInGround(s).get(j) for j in range(3)] for i in range(len(mnames))])
        times.append(t)
    with open(os.path.join(OUT, "truth.mot"), "w") as f:
        f.write(f"truth\nversion=1\nnRows={N}\nnColumns={len(names) + 1}\ninDegrees=no\nendheader\n")
        f.write("\t".join(["time"] + names) + "\n")
        for t, r in zip(times, rows_q):
            f.write("\t".join(repr(v) for v in [t] + r) + "\n")
    rng = random.Random(4242)
    noisy = [[[v + rng.gauss(0.0, 0.002) for v in p] for p in ps] for ps in rows_m]
    for name, rows in [("markers.trc", rows_m), ("markers_noisy.trc", noisy)]:
        with open(os.path.join(OUT, name), "w") as f:
            f.write(f"PathFileType\t4\t(X/Y/Z)\t{name}\n")
            f.write("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n")
            f.write(f"{RATE:g}\t{RATE:g}\t{N}\t{len(mnames)}\tmm\t{RATE:g}\t1\t{N}\n")
            f.write("Frame#\tTime\t" + "\t\t\t".join(mnames) + "\n")
            f.write("\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(mnames))) + "\n\n")
            for k, (t, ps) in enumerate(zip(times, rows)):
                vals = []
                for p in ps:
                    vals += [repr(1000.0 * p[j]) for j in range(3)]
                f.write(f"{k + 1}\t{t!r}\t" + "\t".join(vals) + "\n")
    tasks = "\n".join(f"            <IKMarkerTask name=\"{n}\"><apply>true</apply><weight>1</weight></IKMarkerTask>" for n in mnames)
    for tag, trc in [("", "markers.trc"), ("_noisy", "markers_noisy.trc")]:
        with open(os.path.join(OUT, f"setup_IK{tag}.xml"), "w") as f:
            f.write(SETUP.replace("{tasks}", tasks).replace("markers.trc", trc).replace("opensim46_ik.mot", f"opensim46_ik{tag}.mot"))
        cwd = os.getcwd()
        os.chdir(OUT)
        try:
            tool = osim.InverseKinematicsTool(f"setup_IK{tag}.xml")
            tool.run()
            for fn in os.listdir("out"):
                if fn.endswith("_ik_marker_errors.sto"):
                    shutil.move(os.path.join("out", fn), f"opensim46_ik{tag}_marker_errors.sto")
            shutil.rmtree("out")
        finally:
            os.chdir(cwd)
    print("wrote", OUT)


if __name__ == "__main__":
    main()
