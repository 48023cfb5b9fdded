#!/usr/bin/env python3
"""Generate OpenSim 4.6 inverse-dynamics reference data for Sinew's ID tests.

Writes into ``tests/data/id/`` (run from the repository root)::

    /work/osimvenv/bin/python tools/opensim_ref/id_refs.py [--out tests/data/id]

Outputs (all produced by OpenSim 4.6 through its Python bindings):

* ``gait10dof18musc/opensim46_ID_refIK_unfiltered.sto`` and
  ``arm26/opensim46_ID_unfiltered.sto``, ``arm26/opensim46_ID_coretest_unfiltered.sto``:
  ``InverseDynamicsTool.run()`` on the committed setups with
  ``lowpass_cutoff_frequency_for_coordinates = -1`` (no filtering). The 6 Hz
  outputs are the shared OpenSim 4.6 runs, copied verbatim (see SOURCES.md);
  this script re-runs them too and prints the largest difference from the
  committed copies as a sanity check.
* ``gait10dof18musc/opensim46_ID_refIK_payload_{6Hz,unfiltered}.sto``: the same
  trial on ``subject01.osim`` with a rigid payload added as a body welded to
  ``torso`` (``PAYLOAD`` below), as Sinew's ``--payload`` models it.
* ``gait10dof18musc/opensim46_refIK_pad_lowpass.json``: the reference IK
  storage after ``Storage.pad(n/2)`` and ``Storage.lowpassIIR(6)`` (which
  resamples first when the time step is not uniform), with full precision.
* ``gcvspline_ref.json``: ``GCVSplineSet(table, [], degree, 0)`` (the
  splines InverseDynamicsTool and ExternalForce build) evaluated with
  derivatives 0..2 at knots, between knots and outside the data, for degrees
  5 and 3.
* ``spring/opensim46_ID_{6Hz,unfiltered}.sto``: the ankle-spring model of
  the SO tests (``subject01_adjusted_spring.osim``, a CoordinateLimitForce
  on ``ankle_angle_r``) over 0.5-1.3 s with its GRF, muscles excluded and
  the spring left on, as OpenSim's ID does; and
  ``spring/opensim46_ID_unfiltered_spring_excluded.sto`` with the spring
  excluded too (to show what the spring contributes).
* ``ball_joints/``: inverse dynamics where OpenSim's generalised speeds are
  angular velocities (BallJoint, FreeJoint, ScapulothoracicJoint): the
  ThoracoscapularShoulderModel on ``tests/data/ik/thoracoscapular/truth.mot``
  (``opensim46_ID_thoracoscapular_{unfiltered,6Hz}.sto``) and the
  all-joint-types model on a 2 s sinusoidal movement of every coordinate
  (``all_joint_types_movement.mot``, ``opensim46_ID_all_joint_types_unfiltered.sto``),
  no gravity-free tricks: gravity on, muscles excluded.
* ``dynamics_ref.json``: per model (muscles disabled), random states
  ``(q, u = q̇, u̇)`` and OpenSim's ``InverseDynamicsSolver.solve(state, u̇)``
  (gravity, no external loads) and ``SimbodyMatterSubsystem.calcM``, plus the
  coordinates in multibody tree order (the order of OpenSim's Q vector,
  found by perturbing each coordinate).

Floats are written with Python's ``repr`` (shortest round-trip text) in JSON,
and with 17 significant digits in the .sto files.
"""

import argparse
import json
import math
import os
import shutil
import sys
import tempfile

import numpy as np
import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
GAIT_MODEL = "tests/data/models/gait10dof18musc/subject01.osim"
GAIT2392_MODEL = "tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim"
ARM_MODEL = "tests/data/models/arm26/arm26.osim"
ARM_CORE_MODEL = "tests/data/models/arm26/arm26_IDtest_v10901.osim"

# Rigid payload on the torso (a 20 kg backpack behind and above the torso
# origin), body frame: mass kg, centre of mass m, principal central inertia
# kg m^2. Sinew: --payload torso:20:-0.15,0.25,0:0.25,0.15,0.3
PAYLOAD = {"body": "torso", "mass": 20.0, "com": [-0.15, 0.25, 0.0], "inertia": [0.25, 0.15, 0.3]}

SEEDS = {GAIT_MODEL: 4101, GAIT2392_MODEL: 4102, ARM_MODEL: 4103}


def rel(p):
    return os.path.join(REPO, p)


def write_sto(path, table, name="Inverse Dynamics Generalized Forces"):
    """Write a TimeSeriesTable with 17 significant digits."""
    labels = list(table.getColumnLabels())
    times = list(table.getIndependentColumn())
    data = table.getMatrix().to_numpy()
    with open(path, "w") as f:
        f.write(f"{name}\nversion=1\nnRows={len(times)}\nnColumns={len(labels) + 1}\ninDegrees=no\nendheader\n")
        f.write("\t".join(["time"] + labels) + "\n")
        for i, t in enumerate(times):
            f.write("\t".join(f"{v:.17g}" for v in [t] + list(data[i])) + "\n")


def run_id(setup_text, out_dir, out_name, model_path=None):
    """Run InverseDynamicsTool from setup XML text (absolute paths) and
    return the output as a TimeSeriesTable."""
    with tempfile.TemporaryDirectory() as tmp:
        sp = os.path.join(tmp, "setup.xml")
        with open(sp, "w") as f:
            f.write(setup_text.replace("@RESULTS@", tmp))
        tool = osim.InverseDynamicsTool(sp)
        if not tool.run():
            raise RuntimeError("InverseDynamicsTool failed")
        table = osim.TimeSeriesTable(os.path.join(tmp, out_name))
        return table


def setup_xml(model, coords, lowpass, t0, t1, out_name, loads=None, exclude="Muscles"):
    ext = f"<external_loads_file>{loads}</external_loads_file>" if loads else ""
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000">
  <InverseDynamicsTool name="ref">
    <model_file>{model}</model_file>
    <results_directory>@RESULTS@</results_directory>
    <time_range>{t0} {t1}</time_range>
    <forces_to_exclude>{exclude}</forces_to_exclude>
    {ext}
    <coordinates_file>{coords}</coordinates_file>
    <lowpass_cutoff_frequency_for_coordinates>{lowpass}</lowpass_cutoff_frequency_for_coordinates>
    <output_gen_force_file>{out_name}</output_gen_force_file>
  </InverseDynamicsTool>
</OpenSimDocument>
"""


def max_diff(table, sto_path):
    ref = osim.TimeSeriesTable(sto_path)
    a = table.getMatrix().to_numpy()
    b = ref.getMatrix().to_numpy()
    if a.shape != b.shape:
        return f"shape {a.shape} vs {b.shape}"
    return float(np.max(np.abs(a - b)))


def payload_model(tmp):
    m = osim.Model(rel(GAIT_MODEL))
    torso = m.getBodySet().get(PAYLOAD["body"])
    i = PAYLOAD["inertia"]
    b = osim.Body("payload", PAYLOAD["mass"], osim.Vec3(*PAYLOAD["com"]), osim.Inertia(i[0], i[1], i[2]))
    m.addBody(b)
    j = osim.WeldJoint("payload_weld", torso, osim.Vec3(0), osim.Vec3(0), b, osim.Vec3(0), osim.Vec3(0))
    m.addJoint(j)
    m.finalizeConnections()
    p = os.path.join(tmp, "subject01_payload.osim")
    m.printToXML(p)
    # Geometry files are looked up next to the model; not needed for ID.
    return p


def id_runs(out):
    g = os.path.join(out, "gait10dof18musc")
    a = os.path.join(out, "arm26")
    grf = os.path.join(g, "subject01_walk_grf.xml")
    ref_ik = os.path.join(g, "subject01_walk_IK_reference.mot")
    cases = [
        # (model, coords, loads, t0, t1, output, committed 6 Hz copy)
        (rel(GAIT_MODEL), ref_ik, grf, 0, 2.5, os.path.join(g, "opensim46_ID_refIK"), os.path.join(g, "opensim46_ID_refIK_6Hz.sto")),
        (rel(ARM_MODEL), os.path.join(a, "arm26_InverseKinematics_os46.mot"), None, 0, 1, os.path.join(a, "opensim46_ID"), os.path.join(a, "opensim46_ID_6Hz.sto")),
        (rel(ARM_CORE_MODEL), os.path.join(a, "arm26_InverseKinematics_coretest.mot"), None, 0, 1, os.path.join(a, "opensim46_ID_coretest"), os.path.join(a, "opensim46_ID_coretest_6Hz.sto")),
    ]
    for model, coords, loads, t0, t1, stem, copy6 in cases:
        t = run_id(setup_xml(model, coords, 6, t0, t1, "id.sto", loads), None, "id.sto")
        print(f"{os.path.basename(stem)}: re-run 6 Hz vs committed copy: max |diff| = {max_diff(t, copy6)}")
        t = run_id(setup_xml(model, coords, -1, t0, t1, "id.sto", loads), None, "id.sto")
        write_sto(stem + "_unfiltered.sto", t)
        print("wrote", stem + "_unfiltered.sto")
    with tempfile.TemporaryDirectory() as tmp:
        pm = payload_model(tmp)
        for lp, tag in [(6, "6Hz"), (-1, "unfiltered")]:
            t = run_id(setup_xml(pm, ref_ik, lp, 0, 2.5, "id.sto", grf), None, "id.sto")
            p = os.path.join(g, f"opensim46_ID_refIK_payload_{tag}.sto")
            write_sto(p, t)
            print("wrote", p)


def spring_runs(out):
    d = os.path.join(out, "spring")
    os.makedirs(d, exist_ok=True)
    model = rel("tests/data/models/gait10dof18musc_spring_so/subject01_adjusted_spring.osim")
    coords = rel("tests/data/so/spring/walk_subject01_Kinematics_q.sto")
    loads = rel("tests/data/so/spring/externalForces.xml")
    for lp, tag, exclude in [(6, "6Hz", "Muscles"), (-1, "unfiltered", "Muscles"), (-1, "unfiltered_spring_excluded", "Muscles AnkleLimitSpringDamper")]:
        t = run_id(setup_xml(model, coords, lp, 0.5, 1.3, "id.sto", loads, exclude), None, "id.sto")
        p = os.path.join(d, f"opensim46_ID_{tag}.sto")
        write_sto(p, t)
        print("wrote", p)


def ball_joint_runs(out):
    d = os.path.join(out, "ball_joints")
    os.makedirs(d, exist_ok=True)
    thor = rel("tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim")
    truth = rel("tests/data/ik/thoracoscapular/truth.mot")
    for lp, tag in [(-1, "unfiltered"), (6, "6Hz")]:
        t = run_id(setup_xml(thor, truth, lp, 0, 1, "id.sto"), None, "id.sto")
        p = os.path.join(d, f"opensim46_ID_thoracoscapular_{tag}.sto")
        write_sto(p, t)
        print("wrote", p)
    model_path = rel("tests/data/joints/all_joint_types.osim")
    m = osim.Model(model_path)
    st = m.initSystem()
    cs = m.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    mot = os.path.join(d, "all_joint_types_movement.mot")
    rows = []
    for k in range(201):
        t = k / 100.0
        row = [t]
        for i, n in enumerate(names):
            c = cs.get(n)
            amp = 0.05 if c.getMotionType() == 2 else 0.4
            row.append(c.getDefaultValue() + amp * math.sin(2 * math.pi * 0.7 * t + 0.9 * i))
        rows.append(row)
    with open(mot, "w") as f:
        f.write(f"all_joint_types_movement\nversion=1\nnRows={len(rows)}\nnColumns={len(names) + 1}\ninDegrees=no\nendheader\n")
        f.write("\t".join(["time"] + names) + "\n")
        for r in rows:
            f.write("\t".join(repr(v) for v in r) + "\n")
    t = run_id(setup_xml(model_path, mot, -1, 0, 2, "id.sto"), None, "id.sto")
    p = os.path.join(d, "opensim46_ID_all_joint_types_unfiltered.sto")
    write_sto(p, t)
    print("wrote", p)
    # The same movement with consistent speeds: at a few times, q, qdot and
    # qddot from the sinusoids (exact), u = N^-1 qdot, udot by central
    # differences of u(t), then InverseDynamicsSolver.solve (gravity on,
    # forces off) -- what the InverseDynamicsTool would give if it set
    # u = N^-1 qdot.
    fs = m.getForceSet()
    for i in range(fs.getSize()):
        fs.get(i).set_appliesForce(False)
    st = m.initSystem()
    matter = m.getMatterSubsystem()
    nq, nu = st.getNQ(), st.getNU()
    w = 2 * math.pi * 0.7
    amps = [0.05 if cs.get(n).getMotionType() == 2 else 0.4 for n in names]
    qix, uix = {}, {}
    for n in names:
        st.updQ().setToZero()
        cs.get(n).setValue(st, 0.3, False)
        qix[n] = [k for k in range(nq) if abs(st.getQ().get(k)) > 1e-12][0]
        st.updU().setToZero()
        cs.get(n).setSpeedValue(st, 1.0)
        uix[n] = [k for k in range(nu) if abs(st.getU().get(k)) > 0.5][0]

    def set_q(t):
        for i, n in enumerate(names):
            cs.get(n).setValue(st, cs.get(n).getDefaultValue() + amps[i] * math.sin(w * t + 0.9 * i), False)
        m.realizePosition(st)

    def u_of(t):
        set_q(t)
        qd = osim.Vector(nq, 0.0)
        for i, n in enumerate(names):
            qd.set(qix[n], amps[i] * w * math.cos(w * t + 0.9 * i))
        u = osim.Vector(nu, 0.0)
        matter.multiplyByNInv(st, False, qd, u)
        return [u.get(k) for k in range(nu)]

    frames = []
    for t in [0.13, 0.57, 0.91, 1.42, 1.88]:
        h = 1e-5
        up, um = u_of(t + h), u_of(t - h)
        u = u_of(t)
        st.updU().setToZero()
        for k in range(nu):
            st.updU().set(k, u[k])
        m.realizeVelocity(st)
        ud = osim.Vector(nu, 0.0)
        for k in range(nu):
            ud.set(k, (up[k] - um[k]) / (2 * h))
        tau = osim.InverseDynamicsSolver(m).solve(st, ud)
        frames.append({"time": t, "tau": {n: tau.get(uix[n]) for n in names}})
    p = os.path.join(d, "opensim46_consistent_speeds_all_joint_types.json")
    with open(p, "w") as f:
        json.dump({"note": "InverseDynamicsSolver with u = N^-1 qdot of the sinusoids of all_joint_types_movement.mot", "amplitudes": amps, "omega": w, "frames": frames}, f, indent=1)
    print("wrote", p)


def storage_table(s):
    """(times, labels, data[row][col]) of a Storage, full precision."""
    arr = osim.ArrayDouble()
    s.getTimeColumn(arr)
    times = [arr.get(i) for i in range(arr.getSize())]
    labels = [s.getColumnLabels().get(i) for i in range(1, s.getColumnLabels().getSize())]
    cols = []
    for lab in labels:
        a = osim.ArrayDouble()
        s.getDataColumn(lab, a, -1e300)  # startTime defaults to 0
        cols.append([a.get(i) for i in range(a.getSize())])
    data = np.array(cols).T
    return times, labels, data


def filter_ref(out):
    p = os.path.join(out, "gait10dof18musc", "subject01_walk_IK_reference.mot")
    s = osim.Storage(p)
    n = s.getSize()
    s.pad(n // 2)
    padded_t, _, _ = storage_table(s)
    s.lowpassIIR(6.0)
    times, labels, data = storage_table(s)
    doc = {
        "source": "subject01_walk_IK_reference.mot",
        "opensim_version": osim.GetVersion(),
        "steps": "Storage(file); pad(getSize()/2); lowpassIIR(6.0)",
        "n_rows_in": n,
        "n_rows_padded": len(padded_t),
        "padded_time_first_last": [padded_t[0], padded_t[-1]],
        "labels": labels,
        "in_degrees": bool(s.isInDegrees()),
        "times": times,
        "data": [list(map(float, r)) for r in data],
    }
    path = os.path.join(out, "gait10dof18musc", "opensim46_refIK_pad_lowpass.json")
    with open(path, "w") as f:
        json.dump(doc, f)
    print("wrote", path)


def gcvspline_ref(out):
    rng = np.random.default_rng(4104)
    cases = []
    for degree, n in [(5, 12), (5, 40), (3, 9), (3, 30)]:
        x = np.cumsum(0.01 + 0.02 * rng.random(n)) - 0.1
        y = np.sin(7 * x) + 0.3 * rng.standard_normal(n)
        t = osim.TimeSeriesTable()
        t.setColumnLabels(["y"])
        for xi, yi in zip(x, y):
            r = osim.RowVector(1, float(yi))
            t.appendRow(float(xi), r)
        gs = osim.GCVSplineSet(t, osim.StdVectorString(), degree, 0.0)
        pts = list(x) + list((x[:-1] + x[1:]) / 2) + [x[0] - 0.03, x[0] - 0.005, x[-1] + 0.004, x[-1] + 0.05]
        evals = [[float(p), [gs.evaluate(0, d, float(p)) for d in range(3)]] for p in pts]
        cases.append({"degree": degree, "x": list(map(float, x)), "y": list(map(float, y)), "evals": evals})
    path = os.path.join(out, "gcvspline_ref.json")
    with open(path, "w") as f:
        json.dump({"opensim_version": osim.GetVersion(), "cases": cases}, f)
    print("wrote", path)


def q_order(m, s):
    cs = m.getCoordinateSet()
    idx = {}
    for i in range(cs.getSize()):
        c = cs.get(i)
        v0 = np.array([s.getQ().get(k) for k in range(s.getNQ())])
        c.setValue(s, c.getValue(s) + 0.123, False)
        v1 = np.array([s.getQ().get(k) for k in range(s.getNQ())])
        c.setValue(s, c.getValue(s) - 0.123, False)
        changed = np.nonzero(np.abs(v1 - v0) > 1e-9)[0]
        if len(changed) != 1:
            raise RuntimeError(f"coordinate {c.getName()} maps to Q entries {changed}")
        idx[int(changed[0])] = c.getName()
    return [idx[k] for k in sorted(idx)]


def dynamics_ref(out):
    doc = {"opensim_version": osim.GetVersion(), "models": []}
    for path in [ARM_MODEL, GAIT_MODEL, GAIT2392_MODEL]:
        m = osim.Model(rel(path))
        ms = m.getMuscles()
        for i in range(ms.getSize()):
            ms.get(i).set_appliesForce(False)
        # Other actuators produce no force without controls; disable them too
        # so the reference is pure multibody dynamics + gravity.
        fs = m.getForceSet()
        for i in range(fs.getSize()):
            fs.get(i).set_appliesForce(False)
        cs = m.getCoordinateSet()
        for i in range(cs.getSize()):
            cs.get(i).set_locked(False)
        s = m.initSystem()
        order = q_order(m, s)
        names = [cs.get(i).getName() for i in range(cs.getSize())]
        rng = np.random.default_rng(SEEDS[path])
        solver = osim.InverseDynamicsSolver(m)
        matter = m.getMatterSubsystem()
        samples = []
        for k in range(5):
            q = {}
            for i in range(cs.getSize()):
                c = cs.get(i)
                lo, hi = c.getRangeMin(), c.getRangeMax()
                if hi - lo > 2 * math.pi:
                    lo, hi = -math.pi, math.pi
                q[c.getName()] = float(rng.uniform(lo, hi)) if k > 0 else c.getDefaultValue()
            qd = {n: float(rng.uniform(-3, 3)) for n in names}
            qdd = {n: float(rng.uniform(-20, 20)) for n in names}
            for n in names:
                c = cs.get(n)
                c.setValue(s, q[n], False)
                c.setSpeedValue(s, qd[n])
            m.realizeVelocity(s)
            udot = osim.Vector(s.getNU(), 0.0)
            for j, n in enumerate(order):
                udot.set(j, qdd[n])
            tau = solver.solve(s, udot)
            mm = osim.Matrix()
            matter.calcM(s, mm)
            nq = s.getNU()
            samples.append(
                {
                    "q": q,
                    "qd": qd,
                    "qdd": qdd,
                    "tau_tree_order": [tau.get(j) for j in range(nq)],
                    "mass_matrix_tree_order": [[mm.get(r, c) for c in range(nq)] for r in range(nq)],
                }
            )
        doc["models"].append({"model": path, "tree_order": order, "gravity": [m.getGravity()[i] for i in range(3)], "samples": samples})
        print("dynamics:", path, order)
    p = os.path.join(out, "dynamics_ref.json")
    with open(p, "w") as f:
        json.dump(doc, f)
    print("wrote", p)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=rel("tests/data/id"))
    ap.add_argument("--only", choices=["id", "filter", "spline", "dynamics", "spring", "ball"], default=None)
    args = ap.parse_args()
    osim.Logger.setLevelString("error")
    osim.Logger.removeFileSink()  # no opensim.log in the working directory
    out = os.path.abspath(args.out)
    if args.only in (None, "spline"):
        gcvspline_ref(out)
    if args.only in (None, "filter"):
        filter_ref(out)
    if args.only in (None, "dynamics"):
        dynamics_ref(out)
    if args.only in (None, "id"):
        id_runs(out)
    if args.only in (None, "spring"):
        spring_runs(out)
    if args.only in (None, "ball"):
        ball_joint_runs(out)


if __name__ == "__main__":
    sys.exit(main())
