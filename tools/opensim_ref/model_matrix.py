#!/usr/bin/env python3
"""The model matrix: every public OpenSim model and pipeline against OpenSim 4.6.

For every ``.osim`` under ``Models/`` of a snapshot of opensim-org/opensim-models
and every pipeline under ``Pipelines/`` that has data, run the same thing in
OpenSim 4.6 (this Python) and in Sinew (the release ``sinew`` binary and the
``model_probe`` example), and write a Markdown table, model x stage, of the
agreement or of the reason a stage was refused.

Usage (from the repository root, after ``cargo build --release --bin sinew
--example model_probe``)::

    fetch the models: a bare git directory of opensim-org/opensim-models
    /work/osimvenv/bin/python tools/opensim_ref/model_matrix.py REPO_GIT_DIR \
        [--out tools/opensim_ref/model_matrix.md] [--work /tmp/model_matrix] \
        [--only SUBSTRING] [--json results.json]

``REPO_GIT_DIR`` is read with ``git --git-dir=REPO_GIT_DIR`` (``ls-tree``,
``show``); nothing from it is written into the repository. The files are
extracted into ``--work`` (default: a fresh temporary folder), each pipeline
into a folder that overlays ``Models/<name>/`` with ``Pipelines/<name>/``, as
OpenSim's installer lays them out (the setups name ``../subject01.osim`` and
such).

Stages, per model (``Models/**.osim``):

* **load** - OpenSim ``Model(path).initSystem()``; Sinew's loader (refusals
  name the element type, name and file line).
* **coordinates** - names and order, and the motion type of each coordinate
  as OpenSim reports it (``Coordinate.getMotionType``), which decides which
  columns of a ``.mot``/``.sto`` are in degrees.
* **FK** - every coordinate unlocked and every constraint disabled in memory;
  the default pose and 20 seeded random poses (uniform in each range, ranges
  wider than 2 pi clipped to [-pi, pi]); body poses (``getTransformInGround``)
  and marker positions (``getLocationInGround``); max error in m (rotations:
  max element of R_sinew - R_opensim). Tolerance 1e-9 m.
* **paths** - every force element with a geometry path: ``getLength`` at the
  21 poses and ``computeMomentArm`` about every coordinate at the default and
  the first 5 random poses (constraints disabled, as
  ``tools/opensim_ref/path_refs.py``). Tolerance 1e-6 m on paths OpenSim did
  not wrap, 1e-4 m on wrapped ones (as ``crates/sinew-muscle/tests/it/path_golden.rs``).
* **ID (bodies)** - ``InverseDynamicsSolver.solve(state, udot)`` with every
  force disabled, at the 21 poses with seeded random speeds and accelerations
  in [-1, 1] (OpenSim's generalised speeds); against Sinew's recursive
  Newton-Euler on the same state. Tolerance 1e-6 N m.
* **ID (tool)** - a smooth synthetic motion through each coordinate's range
  (1 s, 100 Hz, a sine per coordinate; dependent coupler coordinates from
  their function) written as a ``.mot`` in degrees (OpenSim's rotational
  coordinates only), then OpenSim's ``InverseDynamicsTool`` and ``sinew id
  --setup`` on the same setup (no filter, ``forces_to_exclude`` Muscles).
  Compares the column labels and values. Tolerance 1e-6 N m.
* **SO (tool)** - where the model has muscles: 0.1 s (11 frames) of a
  gentler synthetic motion (a third of the amplitude, the coordinates of
  joints on ground held at their defaults), OpenSim's ``AnalyzeTool`` +
  ``StaticOptimization`` run to convergence (``optimizer_convergence_criterion``
  1e-8: at its default 1e-4, and even at 1e-6, OpenSim's answer is several
  newtons from its own converged one) and ``sinew so --setup`` on the same
  setup, with a reserve ``CoordinateActuator`` on every free coordinate
  (optimal force 1, and 1000 on the coordinates of joints on ground;
  written to a force-set file both read). Tolerances 0.025 activation and
  2.5 N RMS per column (OpenSim's own regression tolerances). Even at 1e-8
  OpenSim's IPOPT sometimes stops ("Restoration failed") at a feasible but
  costlier point: when a cell is out of tolerance, the frames where
  OpenSim's cost (sum of squared activations and reserve controls) exceeds
  Sinew's by more than 1e-6 relative are named in the cell and the RMS is
  given again without them (``so_cell``).

Per pipeline trial: **IK** on the pipeline's marker file with its setup's
tasks (OpenSim run to convergence, accuracy 1e-9; Sinew the same setup);
**ID** on OpenSim's IK output with the pipeline's external loads (6 Hz
filter, Muscles excluded); **SO** on the same, with the pipeline's reserves
(or automatic ones as above). The window is the setup's time range cut to
at most about a second (``PIPELINES``). The Rajagopal pipeline's model is
made as its scripts make it: OpenSim's ScaleTool on
``Models/Rajagopal/Rajagopal2016.osim`` (``scale_setup_walk_scaleOnly.xml``,
then ``scale_setup_walk.xml``); a setup naming a scaled model the repository
only has among the pipeline's reference outputs (Gait2392, Hamner) uses
that one.

Nothing here edits Sinew's inputs; OpenSim's log goes to the work folder.
"""

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import zlib

import numpy as np
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
N_RANDOM = 20
N_MOMENT_ARM_POSES = 6
SKIP_EXT = (".vtp", ".stl", ".obj", ".asc", ".jpg", ".png", ".pdf", ".mat", ".anc", ".jnt", ".msl")
TOL = {"fk": 1e-9, "path": 1e-6, "path_wrapped": 1e-4, "id": 1e-6, "ik_deg": 0.05, "so_act": 0.025, "so_force": 2.5}
MOTION = {1: "rotational", 2: "translational", 3: "coupled"}
# OpenSim's SO run to convergence (its default, 1e-4, leaves several newtons).
SO_CONVERGENCE = 1e-8


# --------------------------------------------------------------------- helpers

def git(gitdir, *args, binary=False):
    out = subprocess.run(["git", "--git-dir", gitdir, *args], check=True, capture_output=True)
    return out.stdout if binary else out.stdout.decode()


def extract(gitdir, work):
    """Files under Models/ and Pipelines/ (no geometry, no reference outputs
    of other tools, no blobs missing from the snapshot) into ``work``."""
    listing = git(gitdir, "ls-tree", "-r", "-l", "HEAD", "Models", "Pipelines")
    n = 0
    for line in listing.splitlines():
        meta, path = line.split("\t", 1)
        size = meta.split()[3]
        low = path.lower()
        if size in ("-", "BAD") or low.endswith(SKIP_EXT):
            continue
        if re.search(r"/(OutputReference|outputReference)/.*(CMC|RRA|Forward)", path) or "/CMC/" in path or "/RRA/" in path:
            continue
        dest = os.path.join(work, "repo", path)
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        try:
            data = git(gitdir, "show", "HEAD:" + path, binary=True)
        except subprocess.CalledProcessError:
            continue
        with open(dest, "wb") as f:
            f.write(data)
        n += 1
    return n


def seed_of(name):
    return zlib.crc32(name.encode()) & 0x7FFFFFFF


def fmt(x):
    if x is None:
        return "-"
    if x == 0:
        return "0"
    return "%.1e" % x


def short(msg, n=160):
    msg = " ".join(str(msg).split())
    return msg if len(msg) <= n else msg[: n - 1] + "…"


def run(cmd, cwd=None, timeout=3600):
    t = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr, time.perf_counter() - t


def sinew_error(stderr):
    lines = [l for l in stderr.strip().splitlines() if l.startswith("error")]
    msg = lines[-1] if lines else stderr.strip().splitlines()[-1] if stderr.strip() else "failed"
    # Drop "error: " and the work folder's paths.
    msg = re.sub(r"^error:\s*", "", msg)
    msg = re.sub(r"/\S*/(repo|pipelines|pipeline_runs|tools)/", "", msg)
    return short(msg, 100000)


def read_sto(path):
    """(labels, times, data[rows][cols], in_degrees) of an OpenSim storage file."""
    text = open(path).read()
    head, body = re.split(r"(?mi)^endheader\s*$", text, maxsplit=1)
    deg = re.search(r"(?mi)^inDegrees\s*=\s*yes", head) is not None
    lines = [l for l in body.strip().splitlines() if l.strip()]
    labels = [x.strip() for x in re.split(r"\t", lines[0].strip())]
    rows = [[float(x) for x in l.split()] for l in lines[1:]]
    arr = np.array(rows)
    return labels[1:], arr[:, 0], arr[:, 1:], deg


def compare_tables(a_path, b_path, time_tol=1e-6, skip_times=()):
    """Max abs difference per common column of two storage files at common
    times (leaving out ``skip_times``)."""
    la, ta, da, _ = read_sto(a_path)
    lb, tb, db, _ = read_sto(b_path)
    ia, ib = [], []
    for i, t in enumerate(ta):
        j = int(np.argmin(np.abs(tb - t)))
        if abs(tb[j] - t) <= time_tol and not any(abs(t - s) <= time_tol for s in skip_times):
            ia.append(i)
            ib.append(j)
    out = {}
    for k, name in enumerate(la):
        if name in lb:
            j = lb.index(name)
            x, y = da[ia, k], db[ib, j]
            out[name] = (float(np.max(np.abs(x - y))) if len(ia) else math.nan,
                         float(np.sqrt(np.mean((x - y) ** 2))) if len(ia) else math.nan,
                         float(np.max(np.abs(y))) if len(ib) else 0.0)
    return out, [l for l in la if l not in lb], [l for l in lb if l not in la], len(ia)


def write_mot(path, names, times, q_cols, in_degrees, name="synthetic"):
    with open(path, "w") as f:
        f.write("%s\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=%s\nendheader\n" % (name, len(times), len(names) + 1, "yes" if in_degrees else "no"))
        f.write("time\t" + "\t".join(names) + "\n")
        for r, t in enumerate(times):
            f.write(repr(float(t)) + "\t" + "\t".join(repr(float(c[r])) for c in q_cols) + "\n")


def quiet_opensim(work):
    osim.Logger.setLevelString("error")
    try:
        osim.Logger.removeFileSink()
    except Exception:
        pass
    os.chdir(work)


# ------------------------------------------------------------------- OpenSim

def geometry_path(force):
    for cast in ("PathActuator", "PathSpring", "Ligament", "Blankevoort1991Ligament"):
        c = getattr(osim, cast, None)
        if c is None:
            continue
        x = c.safeDownCast(force)
        if x is not None:
            for getter in ("getPath", "getGeometryPath", "get_GeometryPath"):
                if hasattr(x, getter):
                    try:
                        return getattr(x, getter)()
                    except Exception:
                        pass
    return None


def is_wrapped(gp, state):
    try:
        g = osim.GeometryPath.safeDownCast(gp)
        cp = g.getCurrentPath(state)
        return any(cp.get(i).getConcreteClassName() == "PathWrapPoint" for i in range(cp.getSize()))
    except Exception:
        return False


def state_u_order(model, state, values):
    """Coordinate-order values as a Vector in the state's u order."""
    cs = model.getCoordinateSet()
    keep = [cs.get(i).getSpeedValue(state) for i in range(cs.getSize())]
    for i in range(cs.getSize()):
        cs.get(i).setSpeedValue(state, float(values[i]))
    u = osim.Vector(state.getU())
    for i in range(cs.getSize()):
        cs.get(i).setSpeedValue(state, keep[i])
    return u


def from_u_order(model, state, vec):
    cs = model.getCoordinateSet()
    keep = osim.Vector(state.getU())
    state.setU(vec)
    out = [cs.get(i).getSpeedValue(state) for i in range(cs.getSize())]
    state.setU(keep)
    return out


def opensim_samples(path, seed):
    """Load a model and evaluate the FK/path/ID-solver samples."""
    model = osim.Model(path)
    cs = model.getCoordinateSet()
    info = {"coordinates": [], "constraints": model.getConstraintSet().getSize()}
    for i in range(cs.getSize()):
        c = cs.get(i)
        info["coordinates"].append({"name": c.getName(), "motion_type": MOTION.get(int(c.getMotionType()), "undefined"),
                                    "range": [c.getRangeMin(), c.getRangeMax()], "default": c.getDefaultValue(),
                                    "locked": bool(c.get_locked())})
        c.set_locked(False)
    for i in range(model.getConstraintSet().getSize()):
        model.getConstraintSet().get(i).set_isEnforced(False)
    fs = model.getForceSet()
    for i in range(fs.getSize()):
        fs.get(i).set_appliesForce(False)
    state = model.initSystem()
    nq = cs.getSize()
    bodies = model.getBodySet()
    markers = model.getMarkerSet()
    paths = []
    for i in range(fs.getSize()):
        gp = geometry_path(fs.get(i))
        if gp is not None:
            paths.append((fs.get(i).getName(), gp))
    rng = np.random.default_rng(seed)
    lo = np.array([max(c["range"][0], -math.pi) if c["range"][1] - c["range"][0] > 2 * math.pi else c["range"][0] for c in info["coordinates"]])
    hi = np.array([min(c["range"][1], math.pi) if c["range"][1] - c["range"][0] > 2 * math.pi else c["range"][1] for c in info["coordinates"]])
    qs = [[c["default"] for c in info["coordinates"]]] + [list(rng.uniform(lo, hi)) for _ in range(N_RANDOM)]
    samples = []
    ids = osim.InverseDynamicsSolver(model)
    for si, q in enumerate(qs):
        u = list(rng.uniform(-1, 1, nq))
        udot = list(rng.uniform(-1, 1, nq))
        for i in range(nq):
            cs.get(i).setValue(state, float(q[i]), False)
        for i in range(nq):
            cs.get(i).setSpeedValue(state, float(u[i]))
        model.realizeVelocity(state)
        s = {"q": [cs.get(i).getValue(state) for i in range(nq)], "u": u, "udot": udot}
        s["bodies"] = []
        for b in range(bodies.getSize()):
            x = bodies.get(b).getTransformInGround(state)
            p, r = x.p(), x.R().asMat33()
            s["bodies"].append([p.get(0), p.get(1), p.get(2)] + [r.get(i, j) for i in range(3) for j in range(3)])
        s["markers"] = [list(np.array([markers.get(m).getLocationInGround(state).get(k) for k in range(3)])) for m in range(markers.getSize())]
        s["lengths"] = [gp.getLength(state) for _, gp in paths]
        s["wrapped"] = [is_wrapped(gp, state) for _, gp in paths]
        if si < N_MOMENT_ARM_POSES:
            s["moment_arms"] = [[gp.computeMomentArm(state, cs.get(k)) for k in range(nq)] for _, gp in paths]
        tau_u = ids.solve(state, state_u_order(model, state, udot))
        s["tau"] = from_u_order(model, state, tau_u)
        samples.append(s)
    info["bodies"] = [bodies.get(b).getName() for b in range(bodies.getSize())]
    info["markers"] = [markers.get(m).getName() for m in range(markers.getSize())]
    info["paths"] = [n for n, _ in paths]
    info["muscles"] = model.getMuscles().getSize()
    return info, samples


def root_coordinates(model):
    """Names of the coordinates of joints attached to ground."""
    out = set()
    js = model.getJointSet()
    ground = model.getGround().getName()
    for j in range(js.getSize()):
        jt = js.get(j)
        if jt.getParentFrame().findBaseFrame().getName() == ground:
            for k in range(jt.numCoordinates()):
                out.add(jt.get_coordinates(k).getName())
    return out


def synthetic_motion(path, seed, duration_s=1.0, rate_hz=100.0, amplitude=0.35, hold_root=False):
    """Times and coordinate columns (model units) of a smooth motion through
    each coordinate's range; dependent coupler coordinates from their
    function; locked coordinates (and with ``hold_root`` those of joints on
    ground) at their default."""
    model = osim.Model(path)
    model.initSystem()
    cs = model.getCoordinateSet()
    n = cs.getSize()
    rng = np.random.default_rng(seed + 1)
    times = np.arange(0.0, duration_s + 1e-9, 1.0 / rate_hz)
    roots = root_coordinates(model) if hold_root else set()
    cols = []
    for i in range(n):
        c = cs.get(i)
        lo, hi, d = c.getRangeMin(), c.getRangeMax(), c.getDefaultValue()
        if hi - lo > 2 * math.pi:
            lo, hi = d - 0.5, d + 0.5
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        if c.get_locked() or c.getName() in roots:
            cols.append(np.full_like(times, d))
            continue
        f, ph = rng.uniform(0.5, 1.5), rng.uniform(0, 2 * math.pi)
        cols.append(mid + amplitude * half * np.sin(2 * math.pi * f * times + ph))
    names = [cs.get(i).getName() for i in range(n)]
    ccs = model.getConstraintSet()
    for _ in range(3):
        for k in range(ccs.getSize()):
            cc = osim.CoordinateCouplerConstraint.safeDownCast(ccs.get(k))
            if cc is None or not cc.get_isEnforced():
                continue
            ind = [cc.getIndependentCoordinateNames().get(j) for j in range(cc.getIndependentCoordinateNames().getSize())]
            dep = cc.getDependentCoordinateName()
            fun = cc.getFunction()
            scale = cc.get_scale_factor() if hasattr(cc, "get_scale_factor") else 1.0
            vals = []
            for r in range(len(times)):
                x = osim.Vector(len(ind), 0.0)
                for j, nme in enumerate(ind):
                    x.set(j, float(cols[names.index(nme)][r]))
                vals.append(scale * fun.calcValue(x))
            cols[names.index(dep)] = np.array(vals)
    types = [int(cs.get(i).getMotionType()) for i in range(n)]
    return names, times, cols, types


def to_file_units(cols, types):
    """Rotational (and only rotational) coordinates in degrees, as OpenSim
    writes them."""
    return [np.degrees(c) if t == 1 else c for c, t in zip(cols, types)]


# ------------------------------------------------------------------ setups

def id_setup(path, model, coords, out_dir, out_name, t0, t1, loads=None, lowpass=-1, exclude="Muscles"):
    t0, t1 = float(t0), float(t1)
    with open(path, "w") as f:
        f.write(f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000"><InverseDynamicsTool name="matrix">
<results_directory>{out_dir}</results_directory><model_file>{model}</model_file>
<time_range>{t0!r} {t1!r}</time_range><forces_to_exclude>{exclude}</forces_to_exclude>
<external_loads_file>{loads or ''}</external_loads_file><coordinates_file>{coords}</coordinates_file>
<lowpass_cutoff_frequency_for_coordinates>{lowpass}</lowpass_cutoff_frequency_for_coordinates>
<output_gen_force_file>{out_name}</output_gen_force_file></InverseDynamicsTool></OpenSimDocument>""")


def so_setup(path, name, model, coords, out_dir, t0, t1, force_set_files, loads=None, lowpass=-1):
    t0, t1 = float(t0), float(t1)
    with open(path, "w") as f:
        f.write(f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000"><AnalyzeTool name="{name}">
<model_file>{model}</model_file><replace_force_set>false</replace_force_set><force_set_files>{' '.join(force_set_files)}</force_set_files>
<solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
<results_directory>{out_dir}</results_directory><initial_time>{t0!r}</initial_time><final_time>{t1!r}</final_time>
<AnalysisSet><objects><StaticOptimization name="StaticOptimization"><start_time>{t0!r}</start_time><end_time>{t1!r}</end_time>
<step_interval>1</step_interval><use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
<use_muscle_physiology>true</use_muscle_physiology><optimizer_convergence_criterion>{SO_CONVERGENCE}</optimizer_convergence_criterion>
<optimizer_max_iterations>1000</optimizer_max_iterations></StaticOptimization></objects></AnalysisSet>
<external_loads_file>{loads or ''}</external_loads_file><coordinates_file>{coords}</coordinates_file>
<lowpass_cutoff_frequency_for_coordinates>{lowpass}</lowpass_cutoff_frequency_for_coordinates></AnalyzeTool></OpenSimDocument>""")


def reserve_file(path, model_path, residual_force=None):
    """A CoordinateActuator (optimal force 1, unbounded) on every coordinate
    that is not locked, not a coupler's dependent and has no
    CoordinateActuator in the model: what ``sinew so --auto-reserves 1``
    adds. With ``residual_force``, those of joints on ground get that
    optimal force instead (cheap residual actuators)."""
    model = osim.Model(model_path)
    model.initSystem()
    roots = root_coordinates(model) if residual_force else set()
    cs = model.getCoordinateSet()
    dep = set()
    ccs = model.getConstraintSet()
    for k in range(ccs.getSize()):
        cc = osim.CoordinateCouplerConstraint.safeDownCast(ccs.get(k))
        if cc is not None and cc.get_isEnforced():
            dep.add(cc.getDependentCoordinateName())
    have = set()
    fs = model.getForceSet()
    for i in range(fs.getSize()):
        ca = osim.CoordinateActuator.safeDownCast(fs.get(i))
        if ca is not None:
            have.add(ca.get_coordinate())
    objs = []
    for i in range(cs.getSize()):
        c = cs.get(i)
        if c.get_locked() or c.getName() in dep or c.getName() in have:
            continue
        force = residual_force if c.getName() in roots else 1
        objs.append(f"""<CoordinateActuator name="reserve_{c.getName()}"><coordinate>{c.getName()}</coordinate>
<optimal_force>{force}</optimal_force><min_control>-Inf</min_control><max_control>Inf</max_control></CoordinateActuator>""")
    with open(path, "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n<OpenSimDocument Version="40000"><ForceSet name="reserves"><objects>\n'
                + "\n".join(objs) + "\n</objects><groups/></ForceSet></OpenSimDocument>\n")
    return len(objs)


def so_costlier_frames(os_dir, sw_dir, name, rel_tol=1e-6):
    """Times where OpenSim's SO optimum costs more than Sinew's (the sum of
    squared activations and reserve controls, exponent 2 as in these
    setups) by more than ``rel_tol``: OpenSim's IPOPT stopped at a feasible
    but costlier point there (at convergence 1e-8 it reports "Restoration
    failed" and stops short on some frames). Returns [(time, relative excess)]."""
    la, ta, da, _ = read_sto(os.path.join(os_dir, f"{name}_StaticOptimization_activation.sto"))
    lb, tb, db, _ = read_sto(os.path.join(sw_dir, f"{name}_StaticOptimization_activation.sto"))
    common = [l for l in la if l in lb]
    ka, kb = [la.index(l) for l in common], [lb.index(l) for l in common]
    out = []
    for i, t in enumerate(ta):
        j = int(np.argmin(np.abs(tb - t)))
        if abs(tb[j] - t) > 1e-6:
            continue
        ca, cb = float(np.sum(da[i, ka] ** 2)), float(np.sum(db[j, kb] ** 2))
        if ca > cb * (1 + rel_tol):
            out.append((float(t), (ca - cb) / cb))
    return out


def so_compare(os_dir, sw_dir, name, skip_times=()):
    res = {}
    for kind in ("activation", "force"):
        a = os.path.join(os_dir, f"{name}_StaticOptimization_{kind}.sto")
        b = os.path.join(sw_dir, f"{name}_StaticOptimization_{kind}.sto")
        cmp, only_a, only_b, n = compare_tables(a, b, time_tol=1e-6, skip_times=skip_times)
        res[kind] = {"rms_max": max((v[1] for v in cmp.values()), default=math.nan),
                     "worst": max(cmp, key=lambda k: cmp[k][1]) if cmp else None,
                     "only_opensim": only_a, "only_sinew": only_b, "rows": n}
    return res


def so_cell(os_dir, sw_dir, name):
    """The SO cell: the largest column RMS over all frames; if that is out of
    tolerance, again without the frames where OpenSim's optimum costs more
    than Sinew's (said in the cell, with the count and the largest excess)."""
    r = so_compare(os_dir, sw_dir, name)
    a, f = r["activation"]["rms_max"], r["force"]["rms_max"]
    ok = a <= TOL["so_act"] and f <= TOL["so_force"]
    note = ""
    if not ok:
        worse = so_costlier_frames(os_dir, sw_dir, name)
        if worse:
            r2 = so_compare(os_dir, sw_dir, name, skip_times=[t for t, _ in worse])
            a2, f2 = r2["activation"]["rms_max"], r2["force"]["rms_max"]
            note = "; over all frames act %s, force %s N RMS (%s), but at %d frame(s) (t = %s) OpenSim's optimum costs more than Sinew's (by up to %s relative): without them" % (
                fmt(a), fmt(f), r["force"]["worst"], len(worse), ", ".join("%g" % t for t, _ in worse), fmt(max(e for _, e in worse)))
            r, a, f = r2, a2, f2
            ok = a <= TOL["so_act"] and f <= TOL["so_force"]
    cell = "%s%s act %s, force %s N RMS (%s)" % ("ok" if ok else "OFF", note, fmt(a), fmt(f), r["force"]["worst"])
    return cell, (a, f)


# ------------------------------------------------------------------ stages

class Ctx:
    def __init__(self, args, work):
        self.a = args
        self.work = work
        self.sinew = os.path.abspath(args.sinew)
        self.probe = os.path.abspath(args.probe)


def probe(ctx, model_path, info, samples, allow):
    req = {"model": model_path, "coordinates": [c["name"] for c in info["coordinates"]],
           "samples": [{"q": s["q"], "u": s["u"], "udot": s["udot"]} for s in samples]}
    rq = os.path.join(ctx.work, "probe_request.json")
    with open(rq, "w") as f:
        json.dump(req, f)
    rc, out, err, _ = run([ctx.probe, rq] + (["--allow-unsupported"] if allow else []))
    if rc != 0:
        return {"load_error": "probe failed: " + short(err)}
    return json.loads(out)


def check_model(ctx, rel):
    path = os.path.join(ctx.work, "repo", rel)
    row = {"model": rel}
    seed = seed_of(rel)
    try:
        t = time.perf_counter()
        info, samples = opensim_samples(path, seed)
        row["opensim_s"] = time.perf_counter() - t
    except Exception as e:
        row["load"] = "OpenSim 4.6 cannot load it: " + short(e)
        return row
    row["n"] = {"coordinates": len(info["coordinates"]), "bodies": len(info["bodies"]), "markers": len(info["markers"]),
                "paths": len(info["paths"]), "muscles": info["muscles"], "constraints": info["constraints"]}
    strict = probe(ctx, path, info, samples, allow=False)
    if strict.get("load_error"):
        row["load"] = "refused: " + short(re.sub(r"/\S*/repo/", "", strict["load_error"]), 400)
        p = probe(ctx, path, info, samples, allow=True)
        if p.get("load_error"):
            return row
        row["load_allowed"] = "with --allow-unsupported: dropped " + "; ".join(short(d, 120) for d in p.get("dropped", []))
    else:
        p = strict
        row["load"] = "ok"
    if p.get("unsupported_constraints"):
        row["load"] += "; IK and SO refuse (ID ignores constraints, as OpenSim's): " + "; ".join(short(u, 120) for u in p["unsupported_constraints"])
    # Coordinates: order and motion types.
    ours = {c["name"]: c for c in p["coordinates"]}
    names_os = [c["name"] for c in info["coordinates"]]
    names_sw = [c["name"] for c in p["coordinates"]]
    diffs = []
    if names_os != names_sw:
        diffs.append("order/names differ: Sinew %s" % names_sw)
    for c in info["coordinates"]:
        o = ours.get(c["name"])
        if o is None:
            continue
        if o["motion_type"] != c["motion_type"]:
            diffs.append("%s: Sinew %s, OpenSim %s" % (c["name"], o["motion_type"], c["motion_type"]))
    counts = {}
    for c in info["coordinates"]:
        counts[c["motion_type"]] = counts.get(c["motion_type"], 0) + 1
    summary = ", ".join("%d %s" % (v, k) for k, v in sorted(counts.items()))
    row["coordinates"] = ("ok (" + summary + ")") if not diffs else "DIFFERS: " + short("; ".join(diffs), 400)
    row["coordinates_ok"] = not diffs
    if p.get("sample_error"):
        row["fk"] = "not compared: " + short(p["sample_error"])
        return row
    # FK.
    fk_b = fk_m = 0.0
    for so, ss in zip(samples, p["samples"]):
        if "error" in ss:
            row["fk"] = "Sinew error: " + short(ss["error"])
            return row
        for bname, bo in zip(info["bodies"], so["bodies"]):
            k = p["bodies"].index(bname)
            fk_b = max(fk_b, float(np.max(np.abs(np.array(ss["bodies"][k]) - np.array(bo)))))
        for mname, mo in zip(info["markers"], so["markers"]):
            k = p["markers"].index(mname)
            fk_m = max(fk_m, float(np.max(np.abs(np.array(ss["markers"][k]) - np.array(mo)))))
    row["fk_err"] = max(fk_b, fk_m)
    row["fk"] = "%s bodies %s, markers %s" % ("ok" if row["fk_err"] <= TOL["fk"] else "OFF", fmt(fk_b), fmt(fk_m) if info["markers"] else "-")
    # Paths.
    if info["paths"]:
        sw_names = [x["name"] for x in p["paths"]]
        errs = {"len": 0.0, "len_w": 0.0, "ma": 0.0, "ma_w": 0.0}
        missing = []
        for pi, name in enumerate(info["paths"]):
            if name not in sw_names:
                missing.append(name)
                continue
            k = sw_names.index(name)
            if p["paths"][k]["error"]:
                missing.append("%s (%s)" % (name, short(p["paths"][k]["error"], 120)))
                continue
            for so, ss in zip(samples, p["samples"]):
                w = so["wrapped"][pi]
                e = abs(ss["lengths"][k] - so["lengths"][pi])
                errs["len_w" if w else "len"] = max(errs["len_w" if w else "len"], e)
                if "moment_arms" in so:
                    e = float(np.max(np.abs(np.array(ss["moment_arms"][k]) - np.array(so["moment_arms"][pi]))))
                    errs["ma_w" if w else "ma"] = max(errs["ma_w" if w else "ma"], e)
        ok = errs["len"] <= TOL["path"] and errs["ma"] <= TOL["path"] and errs["len_w"] <= TOL["path_wrapped"] and errs["ma_w"] <= TOL["path_wrapped"]
        row["paths"] = "%s L %s, r %s (wrapped: L %s, r %s)" % ("ok" if ok and not missing else "OFF", fmt(errs["len"]), fmt(errs["ma"]), fmt(errs["len_w"]), fmt(errs["ma_w"]))
        if missing:
            row["paths"] += "; not built: " + short(", ".join(missing), 200)
    else:
        row["paths"] = "-"
    # ID at identical states.
    e_id, peak = 0.0, 0.0
    for so, ss in zip(samples, p["samples"]):
        if not isinstance(ss["tau"], list):
            row["id_bodies"] = "Sinew error: " + short(ss["tau"])
            break
        e_id = max(e_id, float(np.max(np.abs(np.array(ss["tau"]) - np.array(so["tau"])))))
        peak = max(peak, float(np.max(np.abs(so["tau"]))))
    else:
        row["id_bodies_err"] = e_id
        row["id_bodies"] = "%s %s N·m (peak %.0f)" % ("ok" if e_id <= TOL["id"] else "OFF", fmt(e_id), peak)
    # ID and SO through the tools on a synthetic motion.
    check_tools(ctx, row, rel, path, seed, info)
    return row


def check_tools(ctx, row, rel, path, seed, info):
    d = os.path.join(ctx.work, "tools", re.sub(r"[^A-Za-z0-9]+", "_", rel))
    os.makedirs(d, exist_ok=True)
    names, times, cols, types = synthetic_motion(path, seed)
    mot = os.path.join(d, "synthetic.mot")
    write_mot(mot, names, times, to_file_units(cols, types), True)
    for who in ("opensim", "sinew"):
        os.makedirs(os.path.join(d, who), exist_ok=True)
    id_setup(os.path.join(d, "id_opensim.xml"), path, mot, os.path.join(d, "opensim"), "id.sto", times[0], times[-1])
    id_setup(os.path.join(d, "id_sinew.xml"), path, mot, os.path.join(d, "sinew"), "id.sto", times[0], times[-1])
    try:
        osim.InverseDynamicsTool(os.path.join(d, "id_opensim.xml")).run()
    except Exception as e:
        row["id_tool"] = "OpenSim fails: " + short(e)
        return
    rc, _, err, secs = run([ctx.sinew, "id", "--setup", os.path.join(d, "id_sinew.xml")])
    if rc != 0:
        row["id_tool"] = "refused: " + sinew_error(err)
    else:
        cmp, only_os, only_sw, nrows = compare_tables(os.path.join(d, "opensim", "id.sto"), os.path.join(d, "sinew", "id.sto"))
        worst = max(cmp, key=lambda k: cmp[k][0]) if cmp else None
        e = cmp[worst][0] if worst else math.nan
        peak = max((v[2] for v in cmp.values()), default=0.0)
        row["id_tool_err"] = e
        ok = e <= TOL["id"] and not only_os and not only_sw
        row["id_tool"] = "%s %s N·m (%s; peak %.0f)" % ("ok" if ok else "OFF", fmt(e), worst, peak)
        if only_os or only_sw:
            row["id_tool"] += "; columns only in OpenSim %s, only in Sinew %s" % (only_os, only_sw)
    if info["muscles"] == 0:
        row["so_tool"] = "-"
        return
    names, times, cols, types = synthetic_motion(path, seed, duration_s=0.1, amplitude=0.12, hold_root=True)
    mot = os.path.join(d, "synthetic_so.mot")
    write_mot(mot, names, times, to_file_units(cols, types), True)
    res = os.path.join(d, "reserves.xml")
    reserve_file(res, path, residual_force=1000)
    for who in ("opensim", "sinew"):
        so_setup(os.path.join(d, f"so_{who}.xml"), "so", path, mot, os.path.join(d, who), times[0], times[-1], [res])
    t = time.perf_counter()
    try:
        osim.AnalyzeTool(os.path.join(d, "so_opensim.xml")).run()
    except Exception as e:
        row["so_tool"] = "OpenSim fails: " + short(e)
        return
    row["so_opensim_s"] = time.perf_counter() - t
    rc, _, err, secs = run([ctx.sinew, "so", "--setup", os.path.join(d, "so_sinew.xml"), "--threads", "1"])
    if rc != 0:
        row["so_tool"] = "refused: " + sinew_error(err)
        return
    row["so_sinew_s"] = secs
    row["so_tool"], row["so_tool_err"] = so_cell(os.path.join(d, "opensim"), os.path.join(d, "sinew"), "so")


# --------------------------------------------------------------- pipelines

def pipeline_dir(ctx, name):
    """Models/<name> overlaid with Pipelines/<name>, as OpenSim installs them."""
    d = os.path.join(ctx.work, "pipelines", name)
    if os.path.isdir(d):
        return d
    for src in (os.path.join(ctx.work, "repo", "Models", name), os.path.join(ctx.work, "repo", "Pipelines", name)):
        if os.path.isdir(src):
            shutil.copytree(src, d, dirs_exist_ok=True)
    return d


def rewrite(text, tag, value):
    new, n = re.subn(r"<%s>.*?</%s>|<%s\s*/>" % (tag, tag, tag), "<%s>%s</%s>" % (tag, value, tag), text, flags=re.S)
    if n == 0:
        new = text.replace("</InverseKinematicsTool>", "<%s>%s</%s></InverseKinematicsTool>" % (tag, value, tag))
    return new


def setup_value(text, tag):
    m = re.search(r"<%s>(.*?)</%s>" % (tag, tag), text, flags=re.S)
    return m.group(1).strip() if m else None


def scale_rajagopal(ctx, d):
    out = os.path.join(d, "Scale", "subject_scaled_walk.osim")
    if os.path.exists(out):
        return out
    shutil.copy(os.path.join(d, "Rajagopal2016.osim"), os.path.join(d, "generic_unscaled.osim"))
    cwd = os.getcwd()
    try:
        os.chdir(os.path.join(d, "Scale"))
        for s in ("scale_setup_walk_scaleOnly.xml", "scale_setup_walk.xml"):
            osim.ScaleTool(s).run()
    finally:
        os.chdir(cwd)
    return out


PIPELINES = [
    # (pipeline, trial, IK setup (relative), time window or None, ID external loads (relative), SO reserves (relative) or None = automatic)
    ("Gait10dof18musc", "walk", "IK/walk_Setup_IK.xml", (0.5, 1.5), "ExperimentalData/subject01_walk_grf.xml", "gait10dof_Reserve_Actuators.xml"),
    ("Gait2354_Simbody", "walk1", "subject01_Setup_IK.xml", (0.6, 1.6), "subject01_walk1_grf.xml", None),
    ("Gait2392_Simbody", "walk1", "subject01_Setup_IK.xml", (0.6, 1.6), "subject01_walk1_grf.xml", "gait2392_SO_weak_Residual_Actuators.xml"),
    ("Hamner", "running", "Setup_IK.xml", (1.0, 1.6), "External_Loads.xml", None),
    ("Leg39", "swing", "leg39_swing_IK_Setup.xml", None, None, None),
    ("Leg39", "swing_short", "leg39_swing_short_IK_Setup.xml", None, None, None),
    ("Rajagopal", "walk", "IK/ik_setup_walk.xml", (0.5, 1.1), "ID/grf_walk.xml", None),
]


def check_pipeline(ctx, pipe, trial, ik_rel, window, loads_rel, reserves_rel):
    d = pipeline_dir(ctx, pipe)
    row = {"pipeline": "%s %s" % (pipe, trial)}
    out = os.path.join(ctx.work, "pipeline_runs", pipe + "_" + trial)
    for who in ("opensim", "sinew"):
        os.makedirs(os.path.join(out, who), exist_ok=True)
    ik_path = os.path.join(d, ik_rel)
    ik_dir = os.path.dirname(ik_path)
    text = open(ik_path).read()
    model_rel = setup_value(text, "model_file")
    if pipe == "Rajagopal":
        try:
            model = scale_rajagopal(ctx, d)
        except Exception as e:
            row["ik"] = "OpenSim's ScaleTool fails: " + short(e)
            return row
    else:
        model = os.path.normpath(os.path.join(ik_dir, model_rel))
        # A scaled model the pipeline's Scale step writes: take the one its
        # reference outputs hold (Hamner's setup names subject01_registered,
        # its reference folder holds subject02_registered).
        for ref in ("OutputReference", "outputReference"):
            for name in (os.path.basename(model_rel), "subject02_registered.osim"):
                cand = os.path.join(d, ref, name)
                if not os.path.exists(model) and os.path.exists(cand):
                    model = cand
    row["model"] = os.path.relpath(model, d)
    if not os.path.exists(model):
        row["ik"] = "model %s not in the repository" % model_rel
        return row
    markers = os.path.normpath(os.path.join(ik_dir, setup_value(text, "marker_file")))
    tr = setup_value(text, "time_range")
    if tr and len(tr.split()) == 2:
        t0, t1 = [float(x) for x in tr.split()]
    else:
        # No time range: the whole marker file.
        rows = [l.split("\t") for l in open(markers).read().splitlines()[5:] if l.strip()]
        times = [float(r[1]) for r in rows if len(r) > 1]
        t0, t1 = times[0], times[-1]
    if window:
        t0, t1 = max(t0, window[0]), min(t1, window[1])
    row["window"] = [t0, t1]
    for who in ("opensim", "sinew"):
        s = text
        s = rewrite(s, "model_file", model)
        s = rewrite(s, "marker_file", markers)
        s = rewrite(s, "accuracy", "1e-9")
        s = rewrite(s, "time_range", "%r %r" % (t0, t1))
        s = rewrite(s, "results_directory", os.path.join(out, who))
        s = rewrite(s, "output_motion_file", os.path.join(out, who, "ik.mot"))
        s = rewrite(s, "coordinate_file", "")
        with open(os.path.join(ik_dir, "matrix_ik_%s.xml" % who), "w") as f:
            f.write(s)
    t = time.perf_counter()
    try:
        cwd = os.getcwd()
        os.chdir(ik_dir)
        osim.InverseKinematicsTool("matrix_ik_opensim.xml").run()
    except Exception as e:
        row["ik"] = "OpenSim fails: " + short(e)
        return row
    finally:
        os.chdir(cwd)
    row["ik_opensim_s"] = time.perf_counter() - t
    rc, _, err, secs = run([ctx.sinew, "ik", "--setup", os.path.join(ik_dir, "matrix_ik_sinew.xml"), "--quiet"])
    row["ik_sinew_s"] = secs
    os_ik = os.path.join(out, "opensim", "ik.mot")
    if rc != 0:
        row["ik"] = "refused: " + sinew_error(err)
    else:
        cmp, only_os, only_sw, nrows = compare_tables(os_ik, os.path.join(out, "sinew", "ik.mot"))
        m = osim.Model(model)
        m.initSystem()
        cs = m.getCoordinateSet()
        worst_deg, worst_name, worst_m = 0.0, None, 0.0
        for name, (mx, _, _) in cmp.items():
            if cs.contains(name) and int(cs.get(name).getMotionType()) == 2:
                worst_m = max(worst_m, mx)
            elif mx > worst_deg:
                worst_deg, worst_name = mx, name
        row["ik_err_deg"] = worst_deg
        ok = worst_deg <= TOL["ik_deg"] and not only_os and not only_sw
        row["ik"] = "%s %s° (%s), %s m; %d frames" % ("ok" if ok else "OFF", fmt(worst_deg), worst_name, fmt(worst_m), nrows)
        if only_os or only_sw:
            row["ik"] += "; columns only in OpenSim %s, only in Sinew %s" % (only_os, only_sw)
    # ID on OpenSim's IK output.
    loads = os.path.join(d, loads_rel) if loads_rel else None
    if loads:
        # The loads file names its data relative to itself; write a copy
        # beside our setups with an absolute datafile.
        lt = open(loads).read()
        datafile = os.path.normpath(os.path.join(os.path.dirname(loads), setup_value(lt, "datafile")))
        lt = re.sub(r"<datafile>.*?</datafile>", "<datafile>%s</datafile>" % datafile, lt, flags=re.S)
        lt = re.sub(r"<external_loads_model_kinematics_file>.*?</external_loads_model_kinematics_file>", "<external_loads_model_kinematics_file></external_loads_model_kinematics_file>", lt, flags=re.S)
        loads = os.path.join(out, "loads.xml")
        with open(loads, "w") as f:
            f.write(lt)
    for who in ("opensim", "sinew"):
        id_setup(os.path.join(out, "id_%s.xml" % who), model, os_ik, os.path.join(out, who), "id.sto", t0, t1, loads=loads, lowpass=6)
    try:
        osim.InverseDynamicsTool(os.path.join(out, "id_opensim.xml")).run()
        rc, _, err, secs = run([ctx.sinew, "id", "--setup", os.path.join(out, "id_sinew.xml")])
        if rc != 0:
            row["id"] = "refused: " + sinew_error(err)
        else:
            cmp, only_os, only_sw, nrows = compare_tables(os.path.join(out, "opensim", "id.sto"), os.path.join(out, "sinew", "id.sto"))
            worst = max(cmp, key=lambda k: cmp[k][0])
            peak = max(v[2] for v in cmp.values())
            row["id_err"] = cmp[worst][0]
            ok = cmp[worst][0] <= TOL["id"] and not only_os and not only_sw
            row["id"] = "%s %s N·m (%s; peak %.0f)" % ("ok" if ok else "OFF", fmt(cmp[worst][0]), worst, peak)
    except Exception as e:
        row["id"] = "OpenSim fails: " + short(e)
    # SO.
    m = osim.Model(model)
    if m.getMuscles().getSize() == 0:
        row["so"] = "-"
        return row
    if reserves_rel:
        res = os.path.join(d, reserves_rel)
        row["so_reserves"] = reserves_rel
    else:
        res = os.path.join(out, "reserves.xml")
        reserve_file(res, model, residual_force=1000)
        row["so_reserves"] = "automatic (1 N·m; 1000 on joints to ground)"
    for who in ("opensim", "sinew"):
        so_setup(os.path.join(out, "so_%s.xml" % who), "so", model, os_ik, os.path.join(out, who), t0, t1, [res], loads=loads, lowpass=6)
    t = time.perf_counter()
    try:
        osim.AnalyzeTool(os.path.join(out, "so_opensim.xml")).run()
    except Exception as e:
        row["so"] = "OpenSim fails: " + short(e)
        return row
    row["so_opensim_s"] = time.perf_counter() - t
    rc, _, err, secs = run([ctx.sinew, "so", "--setup", os.path.join(out, "so_sinew.xml"), "--threads", "1"])
    if rc != 0:
        row["so"] = "refused: " + sinew_error(err)
        return row
    row["so_sinew_s"] = secs
    row["so"], row["so_err"] = so_cell(os.path.join(out, "opensim"), os.path.join(out, "sinew"), "so")
    return row


# ------------------------------------------------------------------ report

def compact(cell):
    """A refusal as the list of elements it names (type 'name' (line N))."""
    cell = str(cell)
    items = re.findall(r"(\w+) '([^']+)' \(line (\d+)\)", cell)
    if not items or not (cell.startswith("refused") or "refuse" in cell):
        return cell
    head = cell.split(":", 1)[0] if cell.startswith("refused") else cell.split(":", 1)[0].split(";")[-1].strip()
    stage = ""
    m = re.search(r"in (inverse dynamics|static optimisation|IK)", cell)
    if m:
        stage = {"inverse dynamics": "ID", "static optimisation": "SO", "IK": "IK"}[m.group(1)] + " "
    shown = ["%s '%s' (line %s)" % it for it in items[:4]]
    more = " and %d more" % (len(items) - 4) if len(items) > 4 else ""
    prefix = cell.split(";")[0] + "; " if not cell.startswith("refused") else ""
    return "%s%s%s: %s%s" % (prefix, head, (" (" + stage.strip() + ")") if stage and cell.startswith("refused") else "", ", ".join(shown), more)


def markdown(models, pipelines, commit, when):
    L = []
    L.append("# Model matrix: opensim-org/opensim-models against OpenSim 4.6")
    L.append("")
    L.append("Generated by `tools/opensim_ref/model_matrix.py` on %s from opensim-models commit `%s` with OpenSim %s. "
             "Each cell is the largest disagreement with OpenSim 4.6 (`ok` within tolerance, `OFF` outside it), "
             "`refused:` with Sinew's reason (the stage does not run), or `-` (nothing to compare). "
             "Tolerances: FK %g m; paths %g m (%g m on wrapped paths); ID %g N·m; IK %g°; SO %g activation, %g N RMS. "
             "See the script's docstring for how each stage is run." % (when, commit, osim.GetVersion(), TOL["fk"], TOL["path"], TOL["path_wrapped"], TOL["id"], TOL["ik_deg"], TOL["so_act"], TOL["so_force"]))
    L.append("")
    L.append("## Models (`Models/`)")
    L.append("")
    L.append("| model | load | coordinates (OpenSim's motion types) | FK (21 poses) | paths: length L, moment arm r | ID, bodies only (21 states) | ID tool, synthetic motion | SO tool, synthetic motion |")
    L.append("|---|---|---|---|---|---|---|---|")
    esc = lambda s: str(s).replace("|", "\\|")
    for r in models:
        load = r.get("load", "-")
        if r.get("load_allowed"):
            load += "<br>" + r["load_allowed"]
        L.append("| %s | %s |" % (esc(r["model"]), " | ".join(esc(compact(x)) for x in [load, r.get("coordinates", "-"), r.get("fk", "-"), r.get("paths", "-"), r.get("id_bodies", "-"), r.get("id_tool", "-"), r.get("so_tool", "-")])))
    L.append("")
    L.append("## Pipelines (`Pipelines/`)")
    L.append("")
    L.append("| pipeline, trial | model | window (s) | IK vs OpenSim at accuracy 1e-9 | ID on OpenSim's IK (6 Hz) | SO on OpenSim's IK (reserves) |")
    L.append("|---|---|---|---|---|---|")
    for r in pipelines:
        so = r.get("so", "-")
        if r.get("so_reserves") and so != "-":
            so += " (reserves: %s)" % r["so_reserves"]
        w = r.get("window")
        L.append("| %s | %s | %s | %s | %s | %s |" % (esc(r["pipeline"]), esc(r.get("model", "-")), "%g–%g" % tuple(w) if w else "-", esc(compact(r.get("ik", "-"))), esc(compact(r.get("id", "-"))), esc(compact(so))))
    L.append("")
    return "\n".join(L)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("repo", help="bare git directory of opensim-org/opensim-models")
    ap.add_argument("--out", default=os.path.join(ROOT, "tools/opensim_ref/model_matrix.md"))
    ap.add_argument("--json", default=None, help="also write the raw results as JSON")
    ap.add_argument("--work", default=None, help="work folder (default: a new temporary folder)")
    ap.add_argument("--sinew", default=os.path.join(ROOT, "target/release/sinew"))
    ap.add_argument("--probe", default=os.path.join(ROOT, "target/release/examples/model_probe"))
    ap.add_argument("--only", default=None, help="only models/pipelines whose path contains this")
    ap.add_argument("--no-models", action="store_true")
    ap.add_argument("--no-pipelines", action="store_true")
    ap.add_argument("--reuse", default=None, help="results JSON of an earlier run (--json): rows not run now are taken from it")
    a = ap.parse_args()
    for exe in (a.sinew, a.probe):
        if not os.path.exists(exe):
            sys.exit("%s not found: build with `cargo build --release --bin sinew --example model_probe`" % exe)
    repo = os.path.abspath(a.repo)
    work = os.path.abspath(a.work) if a.work else tempfile.mkdtemp(prefix="model_matrix_")
    os.makedirs(work, exist_ok=True)
    commit = git(repo, "rev-parse", "HEAD").strip()
    if not os.path.isdir(os.path.join(work, "repo")):
        print("extracted %d files into %s" % (extract(repo, work), work), flush=True)
    quiet_opensim(work)
    ctx = Ctx(a, work)
    models, pipelines = [], []
    if not a.no_models:
        listing = git(repo, "ls-tree", "-r", "--name-only", "HEAD", "Models").splitlines()
        for rel in sorted(p for p in listing if p.endswith(".osim")):
            if a.only and a.only not in rel:
                continue
            t = time.perf_counter()
            r = check_model(ctx, rel)
            models.append(r)
            print("%-60s %.0f s  %s" % (rel, time.perf_counter() - t, {k: v for k, v in r.items() if k in ("load", "coordinates", "fk", "paths", "id_bodies", "id_tool", "so_tool")}), flush=True)
    if not a.no_pipelines:
        for spec in PIPELINES:
            if a.only and a.only not in spec[0] + " " + spec[1] and a.only not in spec[0]:
                continue
            t = time.perf_counter()
            try:
                r = check_pipeline(ctx, *spec)
            except Exception as e:
                r = {"pipeline": "%s %s" % spec[:2], "ik": "matrix script error: " + short(e)}
            pipelines.append(r)
            print("%-30s %.0f s  %s" % (r["pipeline"], time.perf_counter() - t, r), flush=True)
    if a.reuse:
        old = json.load(open(a.reuse))
        done_m = {r["model"] for r in models}
        models = sorted(models + [r for r in old.get("models", []) if r["model"] not in done_m], key=lambda r: r["model"])
        done_p = {r["pipeline"] for r in pipelines}
        order = ["%s %s" % spec[:2] for spec in PIPELINES]
        pipelines = sorted(pipelines + [r for r in old.get("pipelines", []) if r["pipeline"] not in done_p],
                           key=lambda r: order.index(r["pipeline"]) if r["pipeline"] in order else len(order))
    text = markdown(models, pipelines, commit, time.strftime("%Y-%m-%d"))
    with open(a.out, "w") as f:
        f.write(text)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"models": models, "pipelines": pipelines, "commit": commit}, f, indent=1, default=str)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
