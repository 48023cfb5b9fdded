#!/usr/bin/env python3
"""Do the .osim files Sinew writes load in OpenSim 4.6, with Sinew's numbers?

A development check (not a test: it needs OpenSim). Run from the repository root after
`cargo build --release --bins --examples`:

    /work/osimvenv/bin/python tools/opensim_ref/check_written_osim.py \
        [--sinew target/release/sinew] [--numbers target/release/examples/model_numbers]

Models written by Sinew, in a temporary folder:

* `sinew scale --setup` on the gait2392 and arm26 scale cases of tests/data/scale/ (the scaled model
  and the marker-placed model of each);
* `sinew model write` of repository models: arm26 (wrap objects), gait10dof18musc subject01 with a
  20 kg torso payload, the ThoracoscapularShoulder model (scapulothoracic joints, a point constraint),
  and arm26 in format 30000 (an old file, so the writer generates the 4.x document from the model).

For each written file, OpenSim 4.6 loads it (`Model(file).initSystem()`, which fails on anything it
cannot read) and, at the default pose and 10 seeded random states (q uniform in range clipped to
[-pi, pi], qdot in [-3, 3], qddot in [-20, 20] per second), computes body transforms in ground,
inverse dynamics (`InverseDynamicsSolver.solve`, every force disabled: multibody dynamics and gravity;
models whose joints all have u = qdot only) and muscle lengths (`getLength`). Sinew computes the same
on its own model of the file (`examples/model_numbers.rs`; the writer's round trip is exact, so this is
the model Sinew computed on). Tolerances: 1e-9 m for positions and muscle lengths, 1e-9 for rotation
entries, 1e-9 relative to the largest |tau| of the sample for inverse dynamics. Prints the largest
differences per file and exits non-zero if any exceeds them.

It also compares the documents Sinew writes for the scale cases with OpenSim's own outputs for the same
setups, element by element (numbers to 1e-12 relative): it prints what differs (on gait2392: only the
`MultiplierFunction`s OpenSim wraps around constant-zero joint translations, which Sinew's model does not
keep, and the `name="path"` OpenSim adds to each `GeometryPath`).
"""

import argparse
import json
import re
import os
import shutil
import subprocess
import sys
import tempfile

import xml.etree.ElementTree as ET
from collections import Counter

import numpy as np
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
U_IS_QDOT = {"CustomJoint", "PinJoint", "SliderJoint", "WeldJoint", "UniversalJoint", "GimbalJoint", "PlanarJoint"}


def run(cmd, cwd):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{r.stdout}{r.stderr}")
    return r.stdout


def written_models(tmp, sinew):
    out = []
    for case, lenient, files in [("gait2392", True, ["subject01_scaledOnly.osim", "subject01_simbody.osim"]),
                                 ("arm26", False, ["arm26_scaledOnly.osim", "arm26_placed.osim"])]:
        d = os.path.join(tmp, case)
        os.makedirs(os.path.join(d, "run"))
        src = os.path.join(ROOT, "tests/data/scale", case)
        for f in os.listdir(src):
            if os.path.isfile(os.path.join(src, f)):
                shutil.copy(os.path.join(src, f), d)
        shutil.copy(os.path.join(src, "opensim-4.6/setup.xml"), os.path.join(d, "run/setup.xml"))
        run([sinew, "scale", "--setup", "run/setup.xml"] + (["--lenient"] if lenient else []), d)
        out += [os.path.join(d, "run", f) for f in files]
    for rel, extra in [("tests/data/models/arm26/arm26.osim", []),
                       ("tests/data/models/gait10dof18musc/subject01.osim", ["--payload", "torso:20:-0.15,0.35,0"]),
                       ("tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim", []),
                       ("tests/data/models/arm26/arm26_v30000.osim", [])]:
        dst = os.path.join(tmp, "written_" + os.path.basename(rel))
        run([sinew, "model", "write", os.path.join(ROOT, rel), "--out", dst] + extra, tmp)
        out.append(dst)
    return out


def load(path):
    """The model of a file. arm26 in format 30000 has minimum_activation 0 on its Thelen muscles, which
    OpenSim 4.6 refuses (as it refuses the original file); raised to 0.01 in memory, as
    tools/opensim_ref/fk_refs.py does (no effect on kinematics, dynamics without forces, or lengths)."""
    with open(path) as f:
        text = f.read()
    low = lambda mt: "<%s>0.01</%s>" % (mt.group(1), mt.group(1)) if float(mt.group(2)) < 0.01 else mt.group(0)
    text2, fixed = re.subn(r"<(minimum_activation)>\s*([-+0-9.eE]+)\s*</minimum_activation>", low, text)
    fixed = sum(1 for a, b in zip(text.split("<minimum_activation>")[1:], text2.split("<minimum_activation>")[1:]) if a != b)
    if fixed:
        text = re.sub(r"<(min_control)>\s*([-+0-9.eE]+)\s*</min_control>", low, text2)
        path = path + ".fixed.osim"
        with open(path, "w") as f:
            f.write(text)
    return osim.Model(path), fixed


def states(model, seed):
    cs = model.getCoordinateSet()
    rng = np.random.default_rng(seed)
    names = [c.getName() for c in cs]
    lo = np.array([max(c.getRangeMin(), -np.pi) for c in cs])
    hi = np.array([min(c.getRangeMax(), np.pi) for c in cs])
    samples = [{"q": [c.getDefaultValue() for c in cs], "qd": [0.0] * len(names), "qdd": [0.0] * len(names)}]
    for _ in range(10):
        samples.append({"q": list(lo + rng.random(len(names)) * (hi - lo)),
                        "qd": list(rng.uniform(-3, 3, len(names))),
                        "qdd": list(rng.uniform(-20, 20, len(names)))})
    return {"coordinates": names, "samples": samples}


def q_order(m, s):
    """Coordinates in Simbody's mobility order (the order of InverseDynamicsSolver's vector)."""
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
            return None
        idx[int(changed[0])] = c.getName()
    return [idx[k] for k in sorted(idx)]


def opensim_numbers(path, st):
    m, fixed = load(path)
    for i in range(m.getForceSet().getSize()):
        m.getForceSet().get(i).set_appliesForce(False)
    for c in m.getCoordinateSet():
        c.set_locked(False)
    s = m.initSystem()
    cs = m.getCoordinateSet()
    joint_types = {m.getJointSet().get(i).getConcreteClassName() for i in range(m.getJointSet().getSize())}
    order = q_order(m, s) if joint_types <= U_IS_QDOT and s.getNQ() == s.getNU() else None
    solver = osim.InverseDynamicsSolver(m)
    muscles = m.getMuscles()
    out = []
    for smp in st["samples"]:
        for n, q, qd in zip(st["coordinates"], smp["q"], smp["qd"]):
            cs.get(n).setValue(s, q, False)
            cs.get(n).setSpeedValue(s, qd)
        m.realizeVelocity(s)
        bodies = []
        for b in m.getBodySet():
            x = b.getTransformInGround(s)
            bodies.append([x.p()[0], x.p()[1], x.p()[2]] + [x.R().get(i, j) for i in range(3) for j in range(3)])
        tau = None
        if order is not None:
            qdd = dict(zip(st["coordinates"], smp["qdd"]))
            udot = osim.Vector(s.getNU(), 0.0)
            for j, n in enumerate(order):
                udot.set(j, qdd[n])
            t = solver.solve(s, udot)
            by_name = {n: t.get(j) for j, n in enumerate(order)}
            tau = [by_name[n] for n in st["coordinates"]]
        lengths = {muscles.get(i).getName(): muscles.get(i).getLength(s) for i in range(muscles.getSize())}
        out.append({"bodies": bodies, "tau": tau, "lengths": lengths})
    return [b.getName() for b in m.getBodySet()], out, fixed


def document_differences(ours, theirs):
    """Element-by-element differences of two .osim documents, counted by kind and element."""
    diffs = []

    def nums(t):
        try:
            return [float(x) for x in t.split()]
        except ValueError:
            return None

    def walk(a, b, where):
        if a.tag != b.tag or a.get("name") != b.get("name"):
            diffs.append(("element", f"{a.tag} name={a.get('name')} vs {b.tag} name={b.get('name')}"))
            return
        if len(a) == 0 and len(b) == 0:
            ta, tb = (a.text or "").strip(), (b.text or "").strip()
            na, nb = nums(ta), nums(tb)
            if na is not None and nb is not None and len(na) == len(nb):
                if any(abs(x - y) > 1e-12 * max(1.0, abs(y)) for x, y in zip(na, nb)):
                    diffs.append(("value", where))
            elif ta != tb:
                diffs.append(("text", where))
            return
        if len(a) != len(b):
            diffs.append(("children", where))
        for x, y in zip(a, b):
            walk(x, y, x.tag)

    walk(ET.parse(ours).getroot(), ET.parse(theirs).getroot(), "")
    return Counter(diffs)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sinew", default=os.path.join(ROOT, "target/release/sinew"))
    ap.add_argument("--numbers", default=os.path.join(ROOT, "target/release/examples/model_numbers"))
    a = ap.parse_args()
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        for k, path in enumerate(written_models(tmp, a.sinew)):
            st = states(load(path)[0], 100 + k)
            sp = os.path.join(tmp, f"states_{k}.json")
            with open(sp, "w") as f:
                json.dump(st, f)
            ours = json.loads(run([a.numbers, path, sp], tmp))
            names, theirs, fixed = opensim_numbers(path, st)
            assert names == ours["bodies"], (names, ours["bodies"])
            wp = wr = wl = wt = 0.0
            for o, t in zip(ours["samples"], theirs):
                for bo, bt in zip(o["bodies"], t["bodies"]):
                    wp = max(wp, float(np.max(np.abs(np.array(bo[:3]) - bt[:3]))))
                    wr = max(wr, float(np.max(np.abs(np.array(bo[3:]) - bt[3:]))))
                for n, l in zip(ours["muscles"], o["muscle_lengths_m"]):
                    wl = max(wl, abs(l - t["lengths"][n]))
                if t["tau"] is not None:
                    scale = max(1.0, max(abs(x) for x in t["tau"]))
                    wt = max(wt, max(abs(x - y) for x, y in zip(o["tau"], t["tau"])) / scale)
            ok = wp < 1e-9 and wr < 1e-9 and wl < 1e-9 and wt < 1e-9
            failed |= not ok
            id_note = f"ID {wt:.1e} (rel)" if theirs[0]["tau"] is not None else "ID skipped (u != qdot joints)"
            print(f"{'ok  ' if ok else 'FAIL'} {os.path.relpath(path, tmp)}: loads in OpenSim {osim.GetVersion()}; "
                  f"FK {wp:.1e} m / {wr:.1e}, {id_note}, {len(ours['muscles'])} muscle lengths {wl:.1e} m"
                  + (f" (minimum_activation raised to 0.01 in memory on {fixed} muscles, as for the source file)" if fixed else ""))
        for case, f in [("gait2392", "subject01_scaledOnly.osim"), ("arm26", "arm26_scaledOnly.osim")]:
            c = document_differences(os.path.join(tmp, case, "run", f),
                                     os.path.join(ROOT, "tests/data/scale", case, "opensim-4.6", f))
            print(f"{case}/{f} vs OpenSim's: {sum(c.values())} differing elements" +
                  "".join(f"\n    {n} x {k}: {w}" for (k, w), n in c.most_common()))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
