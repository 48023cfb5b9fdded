"""Where OpenSim 4.6's SO reference for opensim-core's arm26 test model comes from.

Run from the repository root:

    /work/osimvenv/bin/python tools/opensim_ref/so_coretest_diag.py

1. Runs AnalyzeTool on tests/data/so/arm26/setup_SO_coretest.xml (in a
   temporary directory) as the file is, and with
   Object::renameType("Thelen2003Muscle", "Thelen2003Muscle_Deprecated") as
   opensim-core's testStaticOptimization does, and compares each run with
   tests/data/so/arm26/opensim46_coretest_activation.sto. As written the
   model's Thelen2003Muscle (minimum_activation 0) is rejected by 4.6; the
   renamed run reproduces the reference exactly.
2. Prints, at three frames (q, q-dot, q-ddot as Sinew's preprocessing gives
   them, printed by `cargo run --release --example
   so_arm26_coretest_diag`), per muscle: length, lengthening speed, moment
   arms about r_shoulder_elev / r_elbow_flex, the SO force per activation
   calcInextensibleTendonActiveFiberForce(s, 1.0), min/max control, and the
   ID generalised forces with no force element applying force, for both
   classes (the modern class with minimum_activation and min_control raised
   to 0.01 in memory so that it loads).
"""
import os
import shutil
import tempfile

import numpy as np
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODEL = os.path.join(ROOT, "tests/data/models/arm26/arm26_v30000.osim")
SETUP = os.path.join(ROOT, "tests/data/so/arm26/setup_SO_coretest.xml")
REF = os.path.join(ROOT, "tests/data/so/arm26/opensim46_coretest_activation.sto")
MODERN, DEPRECATED = "Thelen2003Muscle", "Thelen2003Muscle_Deprecated"

# frame: (q, qd, qdd) for (r_shoulder_elev, r_elbow_flex), rad, rad/s, rad/s^2
FRAMES = {
    0: ([-0.0005829246246401942, 0.23039206294626646], [0.003212883192299202, 1.7459151589828088], [-0.05679693771816499, 5.800312287849999]),
    30: ([0.00021128815101444884, 0.7897081789951659], [0.001504475701655023, 2.486112622448694], [0.008800940090738164, -0.11910942743186151]),
    60: ([0.0010428071341065093, 1.3449822545060717], [-0.004684973473974301, 1.7348973318242042], [-0.09117265040612649, -5.527641291748722]),
}


def read_sto(path):
    lines = open(path).read().splitlines()
    i = next(k for k, l in enumerate(lines) if l.strip() == "endheader")
    labels = [s.strip() for s in lines[i + 1].split("\t")]
    data = np.array([[float(x) for x in l.split()] for l in lines[i + 2:] if l.strip()])
    return labels, data


def use_class(rename):
    """Object::renameType is process-wide and cannot be undone, so the
    modern class must be used before any renaming."""
    if rename != MODERN:
        osim.OpenSimObject.renameType("Thelen2003Muscle", rename)


def run_analyze(rename):
    use_class(rename)
    d = tempfile.mkdtemp(prefix="so_coretest_")
    try:
        tool = osim.AnalyzeTool(SETUP)
        tool.setResultsDir(d)
        tool.run()
        labels, got = read_sto(os.path.join(d, "arm26_StaticOptimization_activation.sto"))
    except RuntimeError as e:
        return "AnalyzeTool failed: " + str(e).strip().splitlines()[0]
    finally:
        shutil.rmtree(d, ignore_errors=True)
    rlabels, ref = read_sto(REF)
    n = min(len(got), len(ref))
    worst = max(np.abs(got[:n, j] - ref[:n, rlabels.index(l)]).max() for j, l in enumerate(labels) if j > 0)
    return "%d frames, largest |activation - reference| %.3g" % (n, worst)


def load(rename):
    use_class(rename)
    m = osim.Model(MODEL)
    if rename == MODERN:
        for i in range(m.getForceSet().getSize()):
            t = osim.Thelen2003Muscle.safeDownCast(m.getForceSet().get(i))
            if t is not None:
                t.set_minimum_activation(0.01)
                t.setMinControl(0.01)
    s = m.initSystem()
    return m, s


def per_frame(rename):
    m, s = load(rename)
    cs = m.getCoordinateSet()
    sh, el = cs.get("r_shoulder_elev"), cs.get("r_elbow_flex")
    print("==", rename, "(classes:", ", ".join(sorted({m.getMuscles().get(i).getConcreteClassName() for i in range(m.getMuscles().getSize())})) + ")")
    for f, (q, u, a) in FRAMES.items():
        sh.setValue(s, q[0], False)
        el.setValue(s, q[1], True)
        sh.setSpeedValue(s, u[0])
        el.setSpeedValue(s, u[1])
        m.realizeVelocity(s)
        print("frame %d" % f)
        print("  %-9s %10s %11s %10s %10s %11s %8s %4s" % ("muscle", "L_MT", "V_MT", "r_shoulder", "r_elbow", "F/a", "min", "max"))
        for i in range(m.getMuscles().getSize()):
            mu = m.getMuscles().get(i)
            print("  %-9s %10.7f %11.7f %10.7f %10.7f %11.5f %8.1e %4g" % (
                mu.getName(), mu.getLength(s), mu.getLengtheningSpeed(s), mu.computeMomentArm(s, sh),
                mu.computeMomentArm(s, el), mu.calcInextensibleTendonActiveFiberForce(s, 1.0),
                mu.getMinControl(), mu.getMaxControl()))
        # Demand: inverse dynamics with no force element applying force.
        s2 = osim.State(s)
        for i in range(m.getForceSet().getSize()):
            m.getForceSet().get(i).setAppliesForce(s2, False)
        m.realizeVelocity(s2)
        udot = osim.Vector(2, 0.0)
        udot.set(0, a[0])
        udot.set(1, a[1])
        tau = osim.InverseDynamicsSolver(m).solve(s2, udot)
        print("  tau = [%r, %r]" % (tau.get(0), tau.get(1)))


if __name__ == "__main__":
    for rename in (MODERN, DEPRECATED):  # modern first: see use_class
        print("AnalyzeTool with Thelen2003Muscle read as %s: %s" % (rename, run_analyze(rename)))
        per_frame(rename)
