#!/usr/bin/env python3
"""OpenSim 4.6 forward-kinematics references for the DH chains of crates/sinew-dh.

The ``.osim`` files are written by Sinew from DH chain files
(``sinew dh to-osim CHAIN OUT.osim``, see ``crates/sinew-dh/src/osim_export.rs``);
OpenSim evaluates them independently of Sinew. For every (model, output) pair
in ``MODELS`` this script

1. loads the model with the OpenSim Python bindings and calls ``initSystem``,
2. builds the poses (coordinate values in CoordinateSet order, rad or m):

   * ``zero``: every coordinate 0;
   * ``<coord>=90deg`` (revolute) or ``<coord>=0.1m`` (prismatic): one
     coordinate moved, the others 0;
   * the model's extra named poses (``POSES``, degrees, e.g. the paper's
     Table 2 initial and final angles);
   * ``N_RANDOM`` poses from ``numpy.random.default_rng(seed)``: rotational
     coordinates uniform in [-pi, pi), translational uniform in
     [range_min, range_max];

3. sets each pose with ``Coordinate.setValue(state, q, False)``, realizes
   Position and records every marker's ``getLocationInGround`` and every
   body's ``getTransformInGround`` as ``[px, py, pz, r00, r01, ..., r22]``
   (``v_G = R v_B + p``, R row-major).

Output JSON fields: ``model``, ``opensim_version``, ``coordinates``,
``motion_types``, ``markers``, ``bodies``, ``seed``, ``cases: [{label, q,
markers: {name: [x, y, z]}, bodies: {name: [12 numbers]}}]``. Floats are
written with ``repr`` (shortest round-trip).

Usage (from the repository root)::

    cargo run -- dh to-osim models/upper_limb_arm.dh.toml models/upper_limb_arm.osim
    cargo run -- dh to-osim tests/data/dh/std_prismatic.dh.toml tests/data/dh/std_prismatic.osim
    /work/osimvenv/bin/python tools/opensim_ref/dh_arm_ref.py [--out-dir DIR]
"""

import argparse
import json
import math
import os

import numpy as np
import opensim as osim

N_RANDOM = 12

# (model, output file name, seed, extra named poses in degrees / metres)
MODELS = [
    (
        "models/upper_limb_arm.osim",
        "upper_limb_arm_fk_opensim.json",
        7,
        {
            "table2_initial": [-50, 0, -45, 0, -80, -40, -30],
            "table2_final": [130, 150, 45, 140, 80, 40, 30],
        },
    ),
    ("tests/data/dh/std_prismatic.osim", "std_prismatic_fk_opensim.json", 11, {}),
]


def mat_row(t):
    p = t.p()
    r = t.R()
    row = [p.get(0), p.get(1), p.get(2)]
    for i in range(3):
        for j in range(3):
            row.append(r.get(i, j))
    return row


def evaluate(model, state, q):
    coords = model.getCoordinateSet()
    for i in range(coords.getSize()):
        coords.get(i).setValue(state, float(q[i]), False)
    model.realizePosition(state)
    markers = {}
    ms = model.getMarkerSet()
    for i in range(ms.getSize()):
        v = ms.get(i).getLocationInGround(state)
        markers[ms.get(i).getName()] = [v.get(0), v.get(1), v.get(2)]
    bodies = {}
    bs = model.getBodySet()
    for i in range(bs.getSize()):
        bodies[bs.get(i).getName()] = mat_row(bs.get(i).getTransformInGround(state))
    return markers, bodies


def run(model_path, out_path, seed, poses):
    model = osim.Model(model_path)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    n = coords.getSize()
    names = [coords.get(i).getName() for i in range(n)]
    rotational = [coords.get(i).getMotionType() == osim.Coordinate.Rotational for i in range(n)]
    cases = [("zero", [0.0] * n)]
    for i in range(n):
        q = [0.0] * n
        q[i] = math.pi / 2 if rotational[i] else 0.1
        cases.append((f"{names[i]}={'90deg' if rotational[i] else '0.1m'}", q))
    for label, vals in poses.items():
        q = [math.radians(v) if rotational[i] else v for i, v in enumerate(vals)]
        cases.append((label, q))
    rng = np.random.default_rng(seed)
    for k in range(N_RANDOM):
        q = []
        for i in range(n):
            c = coords.get(i)
            if rotational[i]:
                q.append(float(rng.uniform(-math.pi, math.pi)))
            else:
                q.append(float(rng.uniform(c.getRangeMin(), c.getRangeMax())))
        cases.append((f"random{k}", q))
    out_cases = []
    for label, q in cases:
        markers, bodies = evaluate(model, state, q)
        out_cases.append({"label": label, "q": q, "markers": markers, "bodies": bodies})
    doc = {
        "model": model_path,
        "opensim_version": osim.GetVersion(),
        "generator": "tools/opensim_ref/dh_arm_ref.py",
        "coordinates": names,
        "motion_types": ["rotational" if r else "translational" for r in rotational],
        "markers": list(out_cases[0]["markers"].keys()),
        "bodies": list(out_cases[0]["bodies"].keys()),
        "seed": seed,
        "cases": out_cases,
    }
    with open(out_path, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(f"{out_path}: {len(out_cases)} poses of {model_path}")


def main():
    # No opensim.log files in the repository.
    osim.Logger.removeFileSink()
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out-dir", default="tests/data/dh")
    args = ap.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    for model_path, out_name, seed, poses in MODELS:
        run(model_path, os.path.join(args.out_dir, out_name), seed, poses)


if __name__ == "__main__":
    main()
