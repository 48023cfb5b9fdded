#!/usr/bin/env python3
"""OpenSim 4.6 references for WrapTorus path wrapping
(crates/sinew-muscle/tests/it/torus_golden.rs).

No model in opensim-org/opensim-models uses WrapTorus (``git grep WrapTorus``
finds none), and the opensim-core models that do also need an EllipsoidJoint,
so this script builds a small test model with OpenSim's API and writes it to
``tests/data/models/torus/torus_wrap.osim``:

* ``arm`` on a PinJoint to ground about z (``q_swing``), ``fore`` on a PinJoint
  to ``arm`` about the arm's x (``q_bend``), and ``hand`` on a PinJoint to
  ``fore`` about y (``q_twist``);
* three tori: ``ring_arm`` on the arm (quadrant all), ``ring_arm_px`` further
  down the arm (quadrant +x), ``ring_ground`` on ground (quadrant -y), each
  with its plane across the limb so paths thread their holes, and a cylinder
  ``cyl_fore`` on the forearm for two-object paths;
* seven Thelen2003Muscle paths through them (``MUSCLES``): single-torus paths,
  a torus + cylinder path, a path whose wrap is limited to a point range, and
  one with a via point between two tori.

Samples: the default pose and ``N_RANDOM`` poses with every coordinate uniform
in its range (``numpy.random.default_rng(SEED)``) and a random speed in
[-1, 1] rad/s. At each: ``getLength``, ``getLengtheningSpeed``,
``computeMomentArm`` about every coordinate, and the current path
(``GeometryPath.getCurrentPath``: point names, ``~<wrap object>`` for tangent
points), written to ``tests/data/paths/torus_wrap.json`` (floats with repr).

    /work/osimvenv/bin/python tools/opensim_ref/wrap_torus_refs.py
"""

import json
import math
import os

import numpy as np
import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODEL_OUT = os.path.join(REPO, "tests", "data", "models", "torus", "torus_wrap.osim")
JSON_OUT = os.path.join(REPO, "tests", "data", "paths", "torus_wrap.json")
SEED = 7707
N_RANDOM = 40

# name -> (parent body, location (m), xyz body rotation (rad), inner radius, outer radius, quadrant)
TORI = {
    "ring_arm": ("arm", (0.0, -0.12, 0.0), (math.pi / 2, 0.0, 0.0), 0.012, 0.045, "all"),
    "ring_arm_px": ("arm", (0.005, -0.24, 0.0), (math.pi / 2, 0.25, 0.0), 0.01, 0.04, "+x"),
    "ring_ground": ("ground", (0.0, 0.06, 0.0), (math.pi / 2, 0.0, 0.3), 0.01, 0.05, "-y"),
}
# Cylinder: (parent, location, rotation, radius, length, quadrant)
CYLINDERS = {
    "cyl_fore": ("fore", (0.0, -0.05, 0.0), (0.0, math.pi / 2, 0.0), 0.02, 0.12, "+z"),
}
# name -> (points [(body, location)], wraps [(object, range or None)])
MUSCLES = {
    "thread_arm": ([("ground", (0.03, 0.15, 0.01)), ("fore", (0.025, -0.12, 0.015))], [("ring_arm", None)]),
    "thread_arm_back": ([("ground", (-0.032, 0.18, -0.02)), ("fore", (-0.02, -0.1, -0.025))], [("ring_arm", None)]),
    "thread_px": ([("ground", (0.035, 0.2, 0.0)), ("hand", (0.02, -0.05, 0.01))], [("ring_arm_px", None)]),
    "thread_ground": ([("ground", (0.04, 0.25, 0.01)), ("arm", (0.035, -0.1, 0.012))], [("ring_ground", None)]),
    "torus_and_cylinder": ([("ground", (0.03, 0.2, 0.02)), ("hand", (0.0, -0.06, 0.03))], [("ring_arm", None), ("cyl_fore", None)]),
    "ranged": ([("ground", (0.02, 0.3, 0.0)), ("arm", (0.03, -0.05, 0.0)), ("fore", (0.03, -0.15, 0.0))], [("ring_arm", [2, 3])]),
    "two_rings": ([("ground", (0.03, 0.2, -0.01)), ("arm", (0.03, -0.18, 0.0)), ("hand", (0.015, -0.05, -0.01))],
                  [("ring_arm", None), ("ring_arm_px", None)]),
}


def build():
    m = osim.Model()
    m.setName("torus_wrap")
    ground = m.getGround()
    bodies = {"ground": ground}
    for name, mass, com in [("arm", 2.0, (0, -0.15, 0)), ("fore", 1.2, (0, -0.12, 0)), ("hand", 0.4, (0, -0.05, 0))]:
        b = osim.Body(name, mass, osim.Vec3(*com), osim.Inertia(0.01, 0.002, 0.01))
        m.addBody(b)
        bodies[name] = b

    def pin(name, parent, child, loc_parent, rot, coord, lo, hi):
        j = osim.PinJoint(name, bodies[parent], osim.Vec3(*loc_parent), osim.Vec3(*rot), bodies[child], osim.Vec3(0, 0, 0), osim.Vec3(*rot))
        c = j.updCoordinate()
        c.setName(coord)
        c.setRangeMin(lo)
        c.setRangeMax(hi)
        m.addJoint(j)

    pin("shoulder", "ground", "arm", (0, 0, 0), (0, 0, 0), "q_swing", -1.0, 1.0)
    pin("elbow", "arm", "fore", (0, -0.3, 0), (0, math.pi / 2, 0), "q_bend", -0.8, 1.2)
    pin("wrist", "fore", "hand", (0, -0.25, 0), (-math.pi / 2, 0, 0), "q_twist", -1.2, 1.2)
    wraps = {}
    for name, (body, loc, rot, ri, ro, quad) in TORI.items():
        w = osim.WrapTorus()
        w.setName(name)
        w.set_translation(osim.Vec3(*loc))
        w.set_xyz_body_rotation(osim.Vec3(*rot))
        w.set_inner_radius(ri)
        w.set_outer_radius(ro)
        w.set_quadrant(quad)
        bodies[body].addWrapObject(w)
        wraps[name] = w
    for name, (body, loc, rot, r, length, quad) in CYLINDERS.items():
        w = osim.WrapCylinder()
        w.setName(name)
        w.set_translation(osim.Vec3(*loc))
        w.set_xyz_body_rotation(osim.Vec3(*rot))
        w.set_radius(r)
        w.set_length(length)
        w.set_quadrant(quad)
        bodies[body].addWrapObject(w)
        wraps[name] = w
    for name, (points, pws) in MUSCLES.items():
        mus = osim.Thelen2003Muscle(name, 500.0, 0.1, 0.2, 0.0)
        for k, (body, loc) in enumerate(points):
            mus.addNewPathPoint(f"{name}-P{k + 1}", bodies[body], osim.Vec3(*loc))
        m.addForce(mus)
        gp = mus.updGeometryPath()
        for k, (wname, rng) in enumerate(pws):
            gp.addPathWrap(wraps[wname])
            if rng is not None:
                pw = gp.updWrapSet().get(k)
                pw.set_range(0, rng[0])
                pw.set_range(1, rng[1])
    m.finalizeConnections()
    os.makedirs(os.path.dirname(MODEL_OUT), exist_ok=True)
    m.printToXML(MODEL_OUT)
    with open(MODEL_OUT) as f:
        text = f.read()
    head = "<!-- WrapTorus test model written by tools/opensim_ref/wrap_torus_refs.py with OpenSim 4.6. -->\n"
    with open(MODEL_OUT, "w") as f:
        f.write(text.replace("?>\n", "?>\n" + head, 1))


def current_path(gp, state):
    out = []
    cp = gp.getCurrentPath(state)
    for j in range(cp.getSize()):
        p = cp.get(j)
        wo = p.getWrapObject()
        out.append("~" + wo.getName() if wo is not None else p.getName())
    return out


def samples():
    m = osim.Model(MODEL_OUT)
    s = m.initSystem()
    cs = m.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    muscles = [m.getMuscles().get(i) for i in range(m.getMuscles().getSize())]
    rng = np.random.default_rng(SEED)
    out = []
    contacts = {}
    for k in range(N_RANDOM + 1):
        q = [c.getDefaultValue() for c in coords] if k == 0 else [rng.uniform(c.getRangeMin(), c.getRangeMax()) for c in coords]
        qd = [0.0] * len(coords) if k == 0 else [rng.uniform(-1.0, 1.0) for _ in coords]
        for c, v, w in zip(coords, q, qd):
            c.setValue(s, v, False)
            c.setSpeedValue(s, w)
        m.realizeVelocity(s)
        rows = {"q": q, "qdot": qd, "length": [], "speed": [], "moment_arms": [], "path": []}
        for mus in muscles:
            rows["length"].append(mus.getLength(s))
            rows["speed"].append(mus.getLengtheningSpeed(s))
            path = current_path(mus.getGeometryPath(), s)
            rows["path"].append(path)
            for p in path:
                if p.startswith("~"):
                    contacts[(mus.getName(), p)] = contacts.get((mus.getName(), p), 0) + 1
        for mus in muscles:
            rows["moment_arms"].append([mus.computeMomentArm(s, c) for c in coords])
        out.append(rows)
    return m, coords, muscles, out, contacts


def main():
    osim.Logger.setLevelString("error")
    try:
        osim.Logger.removeFileSink()
    except Exception:
        pass
    build()
    m, coords, muscles, rows, contacts = samples()
    doc = {
        "model": "tests/data/models/torus/torus_wrap.osim",
        "opensim_version": osim.GetVersion(),
        "seed": SEED,
        "coordinates": [c.getName() for c in coords],
        "muscles": [mu.getName() for mu in muscles],
        "contacts": {f"{a} {b}": n // 2 for (a, b), n in sorted(contacts.items())},
        "samples": rows,
    }
    os.makedirs(os.path.dirname(JSON_OUT), exist_ok=True)
    with open(JSON_OUT, "w") as f:
        json.dump(doc, f, indent=1)
    print("contacts (poses with the wrap in the path):", doc["contacts"])
    print("wrote", MODEL_OUT, "and", JSON_OUT)


if __name__ == "__main__":
    main()
