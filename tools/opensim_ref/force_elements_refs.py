#!/usr/bin/env python3
"""OpenSim 4.6 references for the passive force elements Sinew applies in ID,
SO and the analyses.

Writes into ``tests/data/force_elements/`` (run from the repository root)::

    /work/osimvenv/bin/python tools/opensim_ref/force_elements_refs.py [--out DIR]

A small 6-coordinate chain built here with the OpenSim API (``base_model``):
ground -> ``thigh`` (PinJoint ``hip``) -> ``shank`` (PinJoint ``knee``, offset
frames rotated) -> ``foot`` (GimbalJoint ``ankle``, 3 rotations) and a
``block`` on a SliderJoint ``slide`` from ground. Gravity on. One copy per
force element type, each carrying only that element (``<Type>.osim``), and
``all_elements.osim`` with all of them:

* ``SpringGeneralizedForce`` on ``knee_q``;
* ``ExpressionBasedCoordinateForce`` on ``hip_q`` (a nonlinear expression of
  ``q`` and ``qdot``);
* ``CoordinateLimitForce`` on ``knee_q`` (in ``all_elements`` only; its own
  ID check is the spring-ankle model);
* ``PointToPointSpring`` from ``thigh`` to ``foot``;
* ``BushingForce`` between offset frames on ``shank`` and ``foot``;
* ``ExpressionBasedBushingForce`` between offset frames on ``thigh`` and
  ``shank`` (nonlinear expressions of the deflections, damping);
* ``Ligament`` from ``thigh`` to ``shank`` (a via point on ``thigh``) with a
  SimmSpline force-length curve;
* ``PathSpring`` from ``ground`` over ``thigh`` to ``foot`` with dissipation;
* ``HuntCrossleyForce`` (``contact.osim``): a sphere on ``foot`` and a
  ground half space, to check that Sinew refuses it by name.

``motion.mot``: 1 s at 100 Hz, every coordinate a sum of two sinusoids
(degrees for rotations), so the springs stretch and slacken.

OpenSim outputs:

* ``<Type>_ID.sto``: ``InverseDynamicsTool`` on ``motion.mot`` (no filter,
  nothing excluded) for each one-element model, and ``none_ID.sto`` for the
  model without force elements (the difference is the element's
  generalised force);
* ``all_elements_ForceReporter_forces.sto`` and
  ``all_elements_JointReaction_ReactionLoads.sto``: ``AnalyzeTool`` on
  ``all_elements.osim`` with a ForceReporter and a JointReaction on every
  joint (child, in ground and in the child) over the whole motion;
* ``all_elements_ID.sto``;
* ``states.json``: 20 random states per model (seed 2024; ``q`` uniform in
  ±0.8 rad or ±0.2 m, ``u`` in ±2, ``u̇`` in ±5) and, at full precision,
  OpenSim's ``InverseDynamicsSolver.solve(state, u̇)`` for every
  one-element model and for ``none`` (gravity, no external loads), plus
  every force's ``getRecordValues`` on ``all_elements``. The ID tool files
  above carry 8 decimals only; these are the 1e-8 N·m checks.

* ``arm26_elements.osim`` (arm26 with a SpringGeneralizedForce on
  ``r_elbow_flex``, an ExpressionBasedCoordinateForce on ``r_shoulder_elev``
  and a PathSpring from the humerus to the forearm), ``setup_SO_arm26_elements.xml``
  (the arm26 SO case of ``tests/data/so/arm26/setup_SO.xml`` on it) and OpenSim
  4.6's static optimisation on it,
  ``arm26_elements_StaticOptimization_{activation,force}.sto``: the passive
  elements in SO.

Floats are written with 17 significant digits.
"""

import argparse
import json
import math
import os
import shutil
import tempfile

import numpy as np
import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(REPO, "tests", "data", "force_elements")
COORDS = ["hip_q", "knee_q", "ankle_x", "ankle_y", "ankle_z", "slide_x"]


def body(name, mass, com, inertia):
    return osim.Body(name, mass, osim.Vec3(*com), osim.Inertia(*inertia))


def base_model():
    m = osim.Model()
    m.setName("force_elements")
    m.setGravity(osim.Vec3(0, -9.80665, 0))
    g = m.getGround()
    thigh = body("thigh", 3.0, (0.01, -0.2, 0.005), (0.05, 0.01, 0.05, 0.001, -0.002, 0.0015))
    shank = body("shank", 2.0, (0.0, -0.18, 0.01), (0.03, 0.006, 0.03, 0.0, 0.001, -0.0005))
    foot = body("foot", 0.8, (0.05, -0.02, 0.0), (0.002, 0.004, 0.003, 0.0002, 0.0, 0.0001))
    block = body("block", 1.5, (0.0, 0.0, 0.0), (0.01, 0.01, 0.01, 0, 0, 0))
    for b in (thigh, shank, foot, block):
        m.addBody(b)
    hip = osim.PinJoint("hip", g, osim.Vec3(0, 1.0, 0), osim.Vec3(0, 0, 0), thigh, osim.Vec3(0, 0, 0), osim.Vec3(0, 0, 0))
    knee = osim.PinJoint("knee", thigh, osim.Vec3(0, -0.4, 0.01), osim.Vec3(0.1, 0, 0), shank, osim.Vec3(0, 0.02, 0), osim.Vec3(0, 0.05, 0))
    ankle = osim.GimbalJoint("ankle", shank, osim.Vec3(0, -0.38, 0), osim.Vec3(0, 0, 0), foot, osim.Vec3(-0.03, 0.03, 0), osim.Vec3(0, 0, 0))
    slide = osim.SliderJoint("slide", g, osim.Vec3(0.5, 0.3, 0), osim.Vec3(0, 0, 0.3), block, osim.Vec3(0, 0, 0), osim.Vec3(0, 0, 0))
    for j in (hip, knee, ankle, slide):
        m.addJoint(j)
    names = iter(COORDS)
    for j in (hip, knee, ankle, slide):
        for i in range(j.numCoordinates()):
            c = j.upd_coordinates(i)
            c.setName(next(names))
            c.setRangeMin(-3.0)
            c.setRangeMax(3.0)
    m.finalizeConnections()
    return m


def add_spring_generalized(m):
    f = osim.SpringGeneralizedForce("knee_q")
    f.setName("knee_spring")
    f.setStiffness(40.0)
    f.setRestLength(0.35)
    f.setViscosity(1.5)
    m.addForce(f)


def add_expression_coordinate(m):
    f = osim.ExpressionBasedCoordinateForce("hip_q", "-20*q - 0.8*qdot + step(q-0.2)*(-150*(q-0.2)^2) + 3*sin(2*q)*qdot^2/(1+qdot^2)")
    f.setName("hip_expression")
    m.addForce(f)


def add_limit(m):
    f = osim.CoordinateLimitForce("knee_q", 40.0, 20.0, -30.0, 15.0, 0.5, 5.0)
    f.setName("knee_limit")
    m.addForce(f)


def add_point_to_point(m):
    f = osim.PointToPointSpring(m.getBodySet().get("thigh"), osim.Vec3(0.05, -0.1, 0.02), m.getBodySet().get("foot"), osim.Vec3(0.1, -0.01, 0.0), 300.0, 0.4)
    f.setName("p2p")
    m.addForce(f)


def xform(p, xyz):
    """Transform from a position and body-fixed X-Y-Z angles (rad)."""
    axes = [osim.CoordinateAxis(i) for i in range(3)]
    r = osim.Rotation(osim.BodyRotationSequence, xyz[0], axes[0], xyz[1], axes[1], xyz[2], axes[2])
    return osim.Transform(r, osim.Vec3(*p))


def add_bushing(m):
    shank, foot = m.getBodySet().get("shank"), m.getBodySet().get("foot")
    f = osim.BushingForce(
        "bushing",
        shank, xform((0.0, -0.38, 0.01), (0.02, -0.05, 0.1)),
        foot, xform((-0.03, 0.02, 0.0), (0.0, 0.03, 0.0)),
        osim.Vec3(800, 1200, 600), osim.Vec3(12, 9, 15), osim.Vec3(20, 30, 10), osim.Vec3(0.3, 0.2, 0.4),
    )
    m.addForce(f)


def add_expression_bushing(m):
    thigh, shank = m.getBodySet().get("thigh"), m.getBodySet().get("shank")
    f = osim.ExpressionBasedBushingForce("expr_bushing", thigh, osim.Vec3(0.0, -0.4, 0.0), osim.Vec3(0.0, 0.0, 0.05), shank, osim.Vec3(0.0, 0.02, 0.01), osim.Vec3(0.05, 0.0, 0.0))
    f.setMxExpression("10*theta_x + 40*theta_x^3")
    f.setMyExpression("5*theta_y")
    f.setMzExpression("8*theta_z + 2*sin(theta_z)*delta_x")
    f.setFxExpression("500*delta_x")
    f.setFyExpression("900*delta_y + 20000*delta_y^3")
    f.setFzExpression("700*delta_z*(1+theta_z^2)")
    f.set_rotational_damping(osim.Vec3(0.1, 0.05, 0.2))
    f.set_translational_damping(osim.Vec3(5, 8, 3))
    m.addForce(f)


def add_ligament(m):
    lig = osim.Ligament()
    lig.setName("ligament")
    path = lig.updGeometryPath()
    path.appendNewPathPoint("origin", m.getBodySet().get("thigh"), osim.Vec3(0.03, -0.3, 0.02))
    path.appendNewPathPoint("via", m.getBodySet().get("thigh"), osim.Vec3(0.04, -0.38, 0.02))
    path.appendNewPathPoint("insertion", m.getBodySet().get("shank"), osim.Vec3(0.03, -0.05, 0.015))
    curve = osim.SimmSpline()
    for x, y in [(-5.0, 0.0), (0.998, 0.0), (0.999, 0.0), (1.0, 0.0), (1.1, 0.035), (1.2, 0.12), (1.3, 0.25), (1.4, 0.4), (2.0, 1.3)]:
        curve.addPoint(x, y)
    lig.set_force_length_curve(curve)
    lig.set_resting_length(0.06)
    lig.set_pcsa_force(900.0)
    m.addForce(lig)


def add_path_spring(m):
    ps = osim.PathSpring()
    ps.setName("path_spring")
    ps.setRestingLength(0.7)
    ps.setStiffness(150.0)
    ps.setDissipation(0.3)
    path = ps.updGeometryPath()
    path.appendNewPathPoint("p0", m.getGround(), osim.Vec3(0.1, 1.05, 0.05))
    path.appendNewPathPoint("p1", m.getBodySet().get("thigh"), osim.Vec3(0.06, -0.25, 0.03))
    path.appendNewPathPoint("p2", m.getBodySet().get("foot"), osim.Vec3(0.08, 0.0, 0.02))
    m.addForce(ps)


ELEMENTS = [
    ("SpringGeneralizedForce", add_spring_generalized),
    ("ExpressionBasedCoordinateForce", add_expression_coordinate),
    ("PointToPointSpring", add_point_to_point),
    ("BushingForce", add_bushing),
    ("ExpressionBasedBushingForce", add_expression_bushing),
    ("Ligament", add_ligament),
    ("PathSpring", add_path_spring),
]


def contact_model():
    m = base_model()
    foot = m.getBodySet().get("foot")
    sphere = osim.ContactSphere(0.03, osim.Vec3(0.05, -0.04, 0), foot, "heel")
    floor = osim.ContactHalfSpace(osim.Vec3(0, 0, 0), osim.Vec3(0, 0, -math.pi / 2), m.getGround(), "floor")
    m.addContactGeometry(sphere)
    m.addContactGeometry(floor)
    hc = osim.HuntCrossleyForce()
    hc.setName("heel_contact")
    hc.addGeometry("heel")
    hc.addGeometry("floor")
    hc.setStiffness(1e6)
    hc.setDissipation(1.0)
    m.addForce(hc)
    m.finalizeConnections()
    return m


def write_motion(path):
    t = np.arange(0, 101) / 100.0
    amp = {"hip_q": (35, 10), "knee_q": (40, 12), "ankle_x": (15, 5), "ankle_y": (20, 6), "ankle_z": (25, 8), "slide_x": (0.1, 0.03)}
    with open(path, "w") as f:
        f.write(f"motion\nversion=1\nnRows={len(t)}\nnColumns={len(COORDS) + 1}\ninDegrees=yes\nendheader\n")
        f.write("\t".join(["time"] + COORDS) + "\n")
        for ti in t:
            row = [ti]
            for k, c in enumerate(COORDS):
                a1, a2 = amp[c]
                off = 0.2 if c == "slide_x" else (25.0 if c == "knee_q" else 5.0 * k)
                row.append(off + a1 * math.sin(2 * math.pi * (0.8 + 0.15 * k) * ti + 0.3 * k) + a2 * math.sin(2 * math.pi * 2.3 * ti + k))
            f.write("\t".join(f"{v:.17g}" for v in row) + "\n")


def write_sto(path, table, name):
    labels = list(table.getColumnLabels())
    times = list(table.getIndependentColumn())
    data = table.getMatrix().to_numpy()
    with open(path, "w") as f:
        f.write(f"{name}\nversion=1\nnRows={len(times)}\nnColumns={len(labels) + 1}\ninDegrees=no\nendheader\n")
        f.write("\t".join(["time"] + labels) + "\n")
        for i, t in enumerate(times):
            f.write("\t".join(f"{v:.17g}" for v in [t] + list(data[i])) + "\n")


def run_id(model_path, motion, out_path):
    with tempfile.TemporaryDirectory() as tmp:
        tool = osim.InverseDynamicsTool()
        tool.setModelFileName(model_path)
        tool.setCoordinatesFileName(motion)
        tool.setLowpassCutoffFrequency(-1)
        tool.setStartTime(0)
        tool.setEndTime(1)
        tool.setResultsDir(tmp)
        tool.setOutputGenForceFileName("id.sto")
        excl = osim.ArrayStr()
        tool.setExcludedForces(excl)
        tool.setName("id")
        sp = os.path.join(tmp, "setup.xml")
        tool.printToXML(sp)
        if not osim.InverseDynamicsTool(sp).run():
            raise RuntimeError("ID failed for " + model_path)
        write_sto(out_path, osim.TimeSeriesTable(os.path.join(tmp, "id.sto")), "Inverse Dynamics Generalized Forces")


def run_analyses(model_path, motion, out):
    setup = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <AnalyzeTool name="all_elements">
    <model_file>{model_path}</model_file>
    <results_directory>@OUT@</results_directory>
    <output_precision>20</output_precision>
    <initial_time>0</initial_time>
    <final_time>1</final_time>
    <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
    <AnalysisSet name="Analyses"><objects>
      <ForceReporter name="ForceReporter">
        <on>true</on><start_time>0</start_time><end_time>1</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
        <include_constraint_forces>false</include_constraint_forces>
      </ForceReporter>
      <JointReaction name="JointReaction">
        <on>true</on><start_time>0</start_time><end_time>1</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
        <forces_file />
        <joint_names> hip knee ankle slide hip knee ankle slide</joint_names>
        <apply_on_bodies> child child child child parent parent parent parent</apply_on_bodies>
        <express_in_frame> ground child ground child ground parent child ground</express_in_frame>
      </JointReaction>
    </objects></AnalysisSet>
    <coordinates_file>{motion}</coordinates_file>
    <lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
  </AnalyzeTool>
</OpenSimDocument>
"""
    with tempfile.TemporaryDirectory() as tmp:
        sp = os.path.join(tmp, "setup.xml")
        with open(sp, "w") as f:
            f.write(setup.replace("@OUT@", tmp))
        if not osim.AnalyzeTool(sp).run():
            raise RuntimeError("AnalyzeTool failed")
        for name in ["all_elements_ForceReporter_forces.sto", "all_elements_JointReaction_ReactionLoads.sto"]:
            shutil.copy(os.path.join(tmp, name), os.path.join(out, name))
        with open(os.path.join(out, "all_elements_Setup_Analyze.xml"), "w") as f:
            f.write(setup.replace("@OUT@", ".").replace(model_path, "all_elements.osim").replace(motion, "motion.mot"))


def solver_states(out, names):
    rng = np.random.default_rng(2024)
    n = 20
    nq = len(COORDS)
    qs = rng.uniform(-0.8, 0.8, (n, nq))
    qs[:, COORDS.index("slide_x")] = rng.uniform(-0.2, 0.2, n)
    us = rng.uniform(-2, 2, (n, nq))
    uds = rng.uniform(-5, 5, (n, nq))
    res = {"coordinates": COORDS, "opensim_version": osim.GetVersion(), "states": [], "id": {}, "records": {}}
    for i in range(n):
        res["states"].append({"q": list(map(float, qs[i])), "u": list(map(float, us[i])), "udot": list(map(float, uds[i]))})
    for name in names + ["all_elements"]:
        m = osim.Model(os.path.join(out, f"{name}.osim"))
        st = m.initSystem()
        cs = m.getCoordinateSet()
        solver = osim.InverseDynamicsSolver(m)
        rows, recs = [], []
        for s_ in res["states"]:
            for k, c in enumerate(COORDS):
                cs.get(c).setValue(st, s_["q"][k], False)
                cs.get(c).setSpeedValue(st, s_["u"][k])
            m.realizeDynamics(st)
            udot = osim.Vector(nq, 0.0)
            # The solver's udot is in the model's mobility (Q) order.
            order = mobility_order(m, st)
            for k, c in enumerate(COORDS):
                udot.set(order.index(c), s_["udot"][k])
            tau = solver.solve(st, udot)
            rows.append({c: float(tau.get(order.index(c))) for c in COORDS})
            if name == "all_elements":
                fs = m.getForceSet()
                rec = {}
                for j in range(fs.getSize()):
                    f = fs.get(j)
                    al = f.getRecordLabels()
                    labels = [al.get(k) for k in range(al.getSize())]
                    vals = f.getRecordValues(st)
                    rec.update({labels[k]: float(vals.get(k)) for k in range(len(labels))})
                recs.append(rec)
        res["id"][name] = rows
        if recs:
            res["records"] = recs
    with open(os.path.join(out, "states.json"), "w") as f:
        json.dump(res, f, indent=1)


def mobility_order(m, st):
    """Coordinate names in the order of the state's Q vector (perturb each
    coordinate and see which entry moves)."""
    cs = m.getCoordinateSet()
    nq = st.getQ().size()
    out = [None] * nq
    for k in range(cs.getSize()):
        c = cs.get(k)
        before = [st.getQ().get(i) for i in range(nq)]
        old = c.getValue(st)
        c.setValue(st, old + 0.123, False)
        after = [st.getQ().get(i) for i in range(nq)]
        c.setValue(st, old, False)
        moved = [i for i in range(nq) if abs(after[i] - before[i]) > 1e-9]
        out[moved[0]] = c.getName()
    return out


SO_SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="30000">
	<AnalyzeTool name="arm26_elements">
		<model_file> arm26_elements.osim </model_file>
		<replace_force_set> false </replace_force_set>
		<force_set_files>  </force_set_files>
		<results_directory> @OUT@ </results_directory>
		<initial_time> 0 </initial_time>
		<final_time> 1 </final_time>
		<AnalysisSet><objects>
			<StaticOptimization name="StaticOptimization">
				<step_interval>1</step_interval>
				<use_model_force_set>true</use_model_force_set>
				<activation_exponent>2</activation_exponent>
				<use_muscle_physiology>true</use_muscle_physiology>
				<optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
			</StaticOptimization>
		</objects></AnalysisSet>
		<external_loads_file>  </external_loads_file>
		<coordinates_file> ../id/arm26/arm26_InverseKinematics_os46.mot </coordinates_file>
		<lowpass_cutoff_frequency_for_coordinates> 6 </lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
"""


def so_case(out):
    m = osim.Model(os.path.join(REPO, "tests", "data", "models", "arm26", "arm26.osim"))
    f = osim.SpringGeneralizedForce("r_elbow_flex")
    f.setName("elbow_spring")
    f.setStiffness(5.0)
    f.setRestLength(1.0)
    f.setViscosity(0.2)
    m.addForce(f)
    e = osim.ExpressionBasedCoordinateForce("r_shoulder_elev", "-3*q - 0.1*qdot")
    e.setName("shoulder_expression")
    m.addForce(e)
    ps = osim.PathSpring()
    ps.setName("arm_path_spring")
    ps.setRestingLength(0.2)
    ps.setStiffness(300.0)
    ps.setDissipation(0.05)
    path = ps.updGeometryPath()
    path.appendNewPathPoint("p0", m.getBodySet().get("r_humerus"), osim.Vec3(0.01, -0.1, 0.01))
    path.appendNewPathPoint("p1", m.getBodySet().get("r_ulna_radius_hand"), osim.Vec3(0.02, -0.1, 0.0))
    m.addForce(ps)
    m.finalizeConnections()
    m.printToXML(os.path.join(out, "arm26_elements.osim"))
    with open(os.path.join(out, "setup_SO_arm26_elements.xml"), "w") as fh:
        fh.write(SO_SETUP.replace("@OUT@", "out"))
    with tempfile.TemporaryDirectory() as tmp:
        sp = os.path.join(out, f".so_{os.getpid()}.xml")
        with open(sp, "w") as fh:
            fh.write(SO_SETUP.replace("@OUT@", tmp))
        cwd = os.getcwd()
        os.chdir(out)
        try:
            ok = osim.AnalyzeTool(os.path.basename(sp)).run()
        finally:
            os.chdir(cwd)
            os.remove(sp)
        if not ok:
            raise RuntimeError("SO failed")
        for kind in ["activation", "force"]:
            shutil.copy(os.path.join(tmp, f"arm26_elements_StaticOptimization_{kind}.sto"), os.path.join(out, f"arm26_elements_StaticOptimization_{kind}.sto"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=OUT)
    args = ap.parse_args()
    out = args.out
    os.makedirs(out, exist_ok=True)
    osim.Logger.removeFileSink()
    motion = os.path.join(out, "motion.mot")
    write_motion(motion)
    m = base_model()
    p = os.path.join(out, "none.osim")
    m.printToXML(p)
    run_id(p, motion, os.path.join(out, "none_ID.sto"))
    for name, add in ELEMENTS:
        m = base_model()
        add(m)
        m.finalizeConnections()
        p = os.path.join(out, f"{name}.osim")
        m.printToXML(p)
        run_id(p, motion, os.path.join(out, f"{name}_ID.sto"))
        print("wrote", p)
    m = base_model()
    for name, add in ELEMENTS:
        add(m)
    add_limit(m)
    m.finalizeConnections()
    p = os.path.join(out, "all_elements.osim")
    m.printToXML(p)
    run_id(p, motion, os.path.join(out, "all_elements_ID.sto"))
    run_analyses(p, motion, out)
    contact_model().printToXML(os.path.join(out, "contact.osim"))
    solver_states(out, ["none"] + [n for n, _ in ELEMENTS])
    so_case(out)
    print("wrote", out)


if __name__ == "__main__":
    main()
