#!/usr/bin/env python3
"""Generate OpenSim 4.6 muscle-path reference data (lengths, lengthening speeds, moment arms).

For every model in MODELS this script

1. loads the .osim with the OpenSim Python bindings (the file on disk is never
   modified), unlocks every coordinate in memory and, for models with
   constraints, keeps two copies: one with the constraints enforced (used only
   to assemble the random poses) and one with every constraint disabled
   (``set_isEnforced(False)``), used for everything that is recorded. Sinew's
   path code works with independent coordinates, and OpenSim's
   ``computeMomentArm`` folds constraint couplings (its ``projectU`` coupling
   vector) into the moment arm, so the unconstrained copy gives the quantity
   that can be compared: r_k = -dL/dq_k with all other coordinates fixed;
2. samples the default pose (every coordinate at ``default_value``) and
   ``N_RANDOM`` random poses drawn with ``numpy.random.default_rng(seed)``:
   each coordinate uniform in ``[range_min, range_max]``, except that a range
   at least 2*pi wide (an "unbounded" coordinate, e.g. the thoracoscapular
   girdle and free joint) is sampled in ``default +- WIDE_HALF_WIDTH``;
   models with constraints are then assembled (``Model.assemble``) with the
   enforced copy so the poses are physical, and the assembled coordinates are
   what is recorded;
3. at each pose sets every coordinate with ``Coordinate.setValue(state, q,
   False)`` and a random speed (uniform in [-1, 1] rad/s or m/s, same
   generator) with ``setSpeedValue``, realizes Velocity and records for every
   muscle (speeds are OpenSim's generalized speeds ``u``, equal to the
   coordinate rates except for a ScapulothoracicJoint's ellipsoid
   coordinates, noted in the file)

   * ``length``: ``Muscle.getLength(state)`` (m),
   * ``speed``: ``Muscle.getLengtheningSpeed(state)`` (m/s),
   * ``moment_arms``: ``Muscle.computeMomentArm(state, coord)`` for every
     coordinate in CoordinateSet order (m or m/m; zero where the muscle does
     not cross the coordinate's joint),
   * ``path``: the current path, ``GeometryPath.getCurrentPath(state)``: the
     name of each active path point, and ``~<wrap object>`` for each of the two
     tangent points a wrap object inserted — so a test can tell which wrap
     objects were in contact.

It also writes ``tests/data/paths/arm26_coupler.json``: arm26 with a
``CoordinateCouplerConstraint`` added in memory (``r_elbow_flex`` =
``PolynomialFunction(0.4, 0.9, 0.6)`` of ``r_shoulder_elev``), lengths and
``computeMomentArm`` about both coordinates at 21 values of the independent
coordinate.

Output: ``tests/data/paths/<model-file-stem>.json``. Header fields: model,
OpenSim version, seed, coordinates, muscles (name, type, path point names and
types, path wraps with wrap object, type, method and range), wrap objects
(name, type, quadrant, active), notes. Then ``samples`` (one per pose) with
``q``, ``qdot``, ``length``, ``speed``, ``moment_arms`` (rows = muscles) and
``path``.

Usage (from the repository root)::

    /work/osimvenv/bin/python tools/opensim_ref/path_refs.py [--out tests/data/paths]

Floats are written with Python's ``repr`` (shortest round-trip string).
"""

import argparse
import json
import math
import os
import sys

import numpy as np
import opensim as osim

N_RANDOM = 20
WIDE_HALF_WIDTH = 0.3

# (repo-relative model path, fixed RNG seed)
MODELS = [
    ("tests/data/models/arm26/arm26.osim", 5261),
    ("tests/data/models/gait10dof18musc/subject01.osim", 5101),
    ("tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim", 5392),
    ("tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim", 5401),
    ("models/das3_simplified.osim", 5808),
]


def load(path, disable_constraints):
    model = osim.Model(path)
    cs = model.getCoordinateSet()
    for i in range(cs.getSize()):
        cs.get(i).set_locked(False)
    if disable_constraints:
        cons = model.getConstraintSet()
        for i in range(cons.getSize()):
            cons.get(i).set_isEnforced(False)
    state = model.initSystem()
    return model, state


def sampling_range(coord):
    lo, hi = coord.getRangeMin(), coord.getRangeMax()
    if hi - lo >= 2.0 * math.pi - 1e-6:
        d = coord.getDefaultValue()
        return max(lo, d - WIDE_HALF_WIDTH), min(hi, d + WIDE_HALF_WIDTH), True
    return lo, hi, False


def set_q(model, state, q):
    cs = model.getCoordinateSet()
    for i in range(cs.getSize()):
        cs.get(i).setValue(state, float(q[i]), False)
    model.realizePosition(state)


def read_q(model, state):
    cs = model.getCoordinateSet()
    return [cs.get(i).getValue(state) for i in range(cs.getSize())]


def geometry_path(muscle):
    gp = osim.GeometryPath.safeDownCast(muscle.getPath())
    if gp is None:
        raise RuntimeError("muscle %s has no GeometryPath" % muscle.getName())
    return gp


def current_path_names(gp, state):
    cp = gp.getCurrentPath(state)
    out = []
    for i in range(cp.getSize()):
        p = cp.get(i)
        if p.getConcreteClassName() == "PathWrapPoint":
            out.append("~" + p.getWrapObject().getName())
        else:
            out.append(p.getName())
    return out


def jnum(x):
    x = float(x)
    if not math.isfinite(x):
        raise ValueError("non-finite value")
    return repr(x)


def jlist(xs):
    return "[" + ", ".join(jnum(x) for x in xs) + "]"


def model_paths(path, seed, out_dir, poses=None, tag=""):
    notes = []
    model, state = load(path, disable_constraints=True)
    n_cons = model.getConstraintSet().getSize()
    assembler = None
    if n_cons > 0:
        assembler = load(path, disable_constraints=False)
        cons = model.getConstraintSet()
        notes.append(
            "Constraints %s disabled for all recorded quantities; random poses were assembled "
            "with them enforced (Model.assemble) first."
            % ", ".join("%s (%s)" % (cons.get(i).getName(), cons.get(i).getConcreteClassName()) for i in range(n_cons)))
    cs = model.getCoordinateSet()
    nq = cs.getSize()
    names = [cs.get(i).getName() for i in range(nq)]
    joints = model.getJointSet()
    for j in range(joints.getSize()):
        if joints.get(j).getConcreteClassName() == "ScapulothoracicJoint":
            jt = joints.get(j)
            notes.append(
                "Joint %s is a ScapulothoracicJoint: the speeds of its first three coordinates (%s) are the "
                "generalized speeds of Simbody's ellipsoid mobilizer (angular velocity expressed in the "
                "mobilizer frame), not the coordinates' time derivatives; qdot and moment_arms are per unit "
                "of those speeds." % (jt.getName(), ", ".join(jt.get_coordinates(k).getName() for k in range(3))))
    muscles = model.getMuscles()
    nm = muscles.getSize()

    wrap_objects = []
    bodies = model.getBodySet()
    frames = [model.getGround()] + [bodies.get(i) for i in range(bodies.getSize())]
    for f in frames:
        ws = f.get_WrapObjectSet()
        for k in range(ws.getSize()):
            w = ws.get(k)
            wrap_objects.append({"name": w.getName(), "type": w.getConcreteClassName(), "frame": f.getName(),
                                 "quadrant": w.get_quadrant(), "active": bool(w.get_active())})

    muscle_info = []
    for i in range(nm):
        mu = muscles.get(i)
        gp = geometry_path(mu)
        pps = gp.getPathPointSet()
        wset = gp.getWrapSet()
        wraps = []
        for k in range(wset.getSize()):
            pw = wset.get(k)
            wo = pw.getWrapObject()
            wraps.append({"wrap_object": pw.getWrapObjectName(), "type": wo.getConcreteClassName(),
                          "method": pw.get_method().strip(), "range": [pw.get_range(0), pw.get_range(1)]})
        muscle_info.append({
            "name": mu.getName(), "type": mu.getConcreteClassName(),
            "points": [pps.get(k).getName() for k in range(pps.getSize())],
            "point_types": [pps.get(k).getConcreteClassName() for k in range(pps.getSize())],
            "wraps": wraps,
        })

    ranges = [sampling_range(cs.get(i)) for i in range(nq)]
    lo = np.array([r[0] for r in ranges])
    hi = np.array([r[1] for r in ranges])
    narrowed = [names[i] for i in range(nq) if ranges[i][2]]
    if narrowed:
        notes.append("Coordinates with a range >= 2*pi sampled in default +- %g: %s" % (WIDE_HALF_WIDTH, ", ".join(narrowed)))
    rng = np.random.default_rng(seed=seed)
    defaults = [cs.get(i).getDefaultValue() for i in range(nq)]
    qs = [defaults] + [list(rng.uniform(lo, hi)) for _ in range(N_RANDOM)]
    qdots = [list(rng.uniform(-1.0, 1.0, nq)) for _ in qs]
    if poses is not None:
        # Poses of a movement (.mot), e.g. the frames an SO trial visits.
        text = open(poses).read()
        head, body = text.split("endheader", 1)
        deg = "inDegrees=yes" in head
        lines = [l for l in body.strip().split("\n") if l.strip()]
        labels = [x.strip() for x in lines[0].split("\t")]
        rows = [[float(x) for x in l.split("\t")] for l in lines[1:]]
        qs = []
        for r in rows[::10]:
            q = []
            for i in range(nq):
                c = cs.get(i)
                v = r[labels.index(names[i])] if names[i] in labels else defaults[i]
                q.append(math.radians(v) if deg and names[i] in labels and c.getMotionType() == 1 else v)
            qs.append(q)
        qdots = [list(rng.uniform(-1.0, 1.0, nq)) for _ in qs]
        notes.append("Poses: every 10th row of %s (not assembled)." % poses)

    if assembler is not None and poses is None:
        am, ast = assembler
        acs = am.getCoordinateSet()
        for si in range(1, len(qs)):
            for i in range(nq):
                acs.get(i).setValue(ast, float(qs[si][i]), False)
            am.assemble(ast)
            qs[si] = [acs.get(i).getValue(ast) for i in range(nq)]

    samples = []
    for q, qd in zip(qs, qdots):
        set_q(model, state, q)
        back = read_q(model, state)
        if max(abs(a - b) for a, b in zip(back, q)) > 0.0:
            raise AssertionError("coordinates did not read back exactly")
        for i in range(nq):
            cs.get(i).setSpeedValue(state, float(qd[i]))
        model.realizeVelocity(state)
        lengths, speeds, mas, cur = [], [], [], []
        for i in range(nm):
            mu = muscles.get(i)
            lengths.append(mu.getLength(state))
            speeds.append(mu.getLengtheningSpeed(state))
            cur.append(current_path_names(geometry_path(mu), state))
        for i in range(nm):
            mu = muscles.get(i)
            mas.append([mu.computeMomentArm(state, cs.get(k)) for k in range(nq)])
        samples.append({"q": q, "qdot": qd, "length": lengths, "speed": speeds, "moment_arms": mas, "path": cur})

    header = {
        "model": path,
        "opensim_version": osim.GetVersion(),
        "opensim_version_full": osim.GetVersionAndDate(),
        "generator": "tools/opensim_ref/path_refs.py",
        "seed": seed,
        "n_samples": len(samples),
        "sample0": "default pose (coordinate default_value), qdot random",
        "coordinates": names,
        "sampling_ranges": [[float(a), float(b)] for a, b, _ in ranges],
        "muscles": muscle_info,
        "wrap_objects": wrap_objects,
        "notes": notes,
    }
    lines = ["{"]
    for key, value in header.items():
        lines.append("  %s: %s," % (json.dumps(key), json.dumps(value)))
    lines.append('  "samples": [')
    for si, s in enumerate(samples):
        body = [
            '    "q": ' + jlist(s["q"]),
            '    "qdot": ' + jlist(s["qdot"]),
            '    "length": ' + jlist(s["length"]),
            '    "speed": ' + jlist(s["speed"]),
            '    "moment_arms": [\n      ' + ",\n      ".join(jlist(r) for r in s["moment_arms"]) + "\n    ]",
            '    "path": [\n      ' + ",\n      ".join(json.dumps(p) for p in s["path"]) + "\n    ]",
        ]
        lines.append("   {\n" + ",\n".join(body) + "\n   }" + ("," if si + 1 < len(samples) else ""))
    lines.append("  ]")
    lines.append("}")
    text = "\n".join(lines) + "\n"
    json.loads(text)
    stem = os.path.splitext(os.path.basename(path))[0]
    out = os.path.join(out_dir, stem + tag + ".json")
    with open(out, "w") as f:
        f.write(text)
    n_wrapped = sum(1 for s in samples for p in s["path"] if any(x.startswith("~") for x in p))
    print("%-70s coords=%2d muscles=%3d samples=%d wrapped paths=%d/%d -> %s"
          % (path, nq, nm, len(samples), n_wrapped, nm * len(samples), out))
    for note in notes:
        print("    note:", note)


COUPLER_SEED = 5262
COUPLER_POLY = [0.4, 0.9, 0.6]  # r_elbow_flex = 0.4 s^2 + 0.9 s + 0.6, s = r_shoulder_elev


def arm26_coupler(out_dir):
    """arm26 with a CoordinateCouplerConstraint added in memory (r_elbow_flex
    = polynomial of r_shoulder_elev): lengths and computeMomentArm about both
    coordinates, to check how moment arms fold through a coupler."""
    path = "tests/data/models/arm26/arm26.osim"
    model = osim.Model(path)
    cc = osim.CoordinateCouplerConstraint()
    cc.setName("test_coupler")
    cc.setIndependentCoordinateNames(osim.ArrayStr("r_shoulder_elev", 1))
    cc.setDependentCoordinateName("r_elbow_flex")
    coeffs = osim.Vector(len(COUPLER_POLY), 0.0)
    for i, c in enumerate(COUPLER_POLY):
        coeffs.set(i, c)
    cc.setFunction(osim.PolynomialFunction(coeffs))
    model.addConstraint(cc)
    state = model.initSystem()
    cs = model.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    ish, iel = names.index("r_shoulder_elev"), names.index("r_elbow_flex")
    sh = cs.get(ish)
    rng = np.random.default_rng(seed=COUPLER_SEED)
    xs = [sh.getDefaultValue()] + list(rng.uniform(sh.getRangeMin(), sh.getRangeMax(), N_RANDOM))
    muscles = model.getMuscles()
    samples = []
    for x in xs:
        q = [0.0] * len(names)
        q[ish] = float(x)
        q[iel] = float(np.polyval(COUPLER_POLY, x))
        set_q(model, state, q)
        lengths = [muscles.get(i).getLength(state) for i in range(muscles.getSize())]
        mas = [[muscles.get(i).computeMomentArm(state, cs.get(k)) for k in range(len(names))] for i in range(muscles.getSize())]
        cur = [current_path_names(geometry_path(muscles.get(i)), state) for i in range(muscles.getSize())]
        samples.append({"q": q, "length": lengths, "moment_arms": mas, "path": cur})
    lines = ["{"]
    header = {
        "model": path,
        "opensim_version": osim.GetVersion(),
        "generator": "tools/opensim_ref/path_refs.py (arm26_coupler)",
        "seed": COUPLER_SEED,
        "coupler": {"dependent": "r_elbow_flex", "independent": "r_shoulder_elev",
                    "PolynomialFunction_coefficients_highest_first": COUPLER_POLY, "scale_factor": 1.0},
        "coordinates": names,
        "muscles": [muscles.get(i).getName() for i in range(muscles.getSize())],
        "notes": ["Sample 0: r_shoulder_elev at its default; then uniform in its range. r_elbow_flex from the coupler."],
    }
    for key, value in header.items():
        lines.append("  %s: %s," % (json.dumps(key), json.dumps(value)))
    lines.append('  "samples": [')
    for si, smp in enumerate(samples):
        body = [
            '    "q": ' + jlist(smp["q"]),
            '    "length": ' + jlist(smp["length"]),
            '    "moment_arms": [\n      ' + ",\n      ".join(jlist(r) for r in smp["moment_arms"]) + "\n    ]",
            '    "path": [\n      ' + ",\n      ".join(json.dumps(p) for p in smp["path"]) + "\n    ]",
        ]
        lines.append("   {\n" + ",\n".join(body) + "\n   }" + ("," if si + 1 < len(samples) else ""))
    lines.append("  ]")
    lines.append("}")
    text = "\n".join(lines) + "\n"
    json.loads(text)
    out = os.path.join(out_dir, "arm26_coupler.json")
    with open(out, "w") as f:
        f.write(text)
    print("arm26 + coupler r_elbow_flex = poly(r_shoulder_elev): samples=%d -> %s" % (len(samples), out))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="tests/data/paths", help="output directory (default tests/data/paths)")
    ap.add_argument("--only", default=None, help="only the model whose file name contains this")
    ap.add_argument("--poses", default=None, help="with --only: poses from this .mot (every 10th row) instead of random ones")
    ap.add_argument("--tag", default="", help="suffix of the output file name (with --poses)")
    args = ap.parse_args()
    for path, _ in MODELS:
        if not os.path.isfile(path):
            sys.exit("model file not found: %s (run from the repository root)" % path)
    os.makedirs(args.out, exist_ok=True)
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    for path, seed in MODELS:
        if args.only is None or args.only in path:
            model_paths(path, seed, args.out, args.poses, args.tag)
    if args.only is None:
        arm26_coupler(args.out)


if __name__ == "__main__":
    main()
