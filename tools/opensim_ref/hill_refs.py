#!/usr/bin/env python3
"""Generate OpenSim 4.6 Hill-type muscle reference data for Sinew's golden tests.

Writes ``tests/data/hill/*.json`` (read by
``crates/sinew-muscle/tests/it/hill_golden.rs``):

``millard_curves.json``
    The four Millard curve classes (``ActiveForceLengthCurve``,
    ``ForceVelocityCurve``, ``FiberForceLengthCurve``,
    ``TendonForceLengthCurve``) built standalone with OpenSim's defaults and
    with non-default parameters; ``calcValue`` and ``calcDerivative(x, 1|2)``
    on a grid that covers the Bezier sections and the linear extrapolation.

``thelen2003.json``
    Thelen2003Muscle of arm26.osim and of the gait2392 SO model:

    * ``fiber``: ``calcActiveFiberForceAlongTendon(a, l_M, v_M)`` on a grid of
      activation, fibre length and fibre velocity (tests f_L, Thelen's
      inverted f_V and pennation);
    * ``state``: the default pose, activation 1, ``setFiberLength`` on a grid,
      ``realizeDynamics``, then ``getActiveForceLengthMultiplier``,
      ``getPassiveForceMultiplier``, ``getPennationAngle``,
      ``getTendonStrain`` and ``getTendonForce`` (f_T = tendon force / F0);
    * ``so``: random poses and speeds: ``getLength``, ``getLengtheningSpeed``
      and ``calcInextensibleTendonActiveFiberForce(s, 1.0)`` (the force per
      unit activation StaticOptimization uses), plus the rigid-tendon fibre
      length from the muscle's pennation model.

``thelen2003_deprecated.json``
    arm26.osim loaded with ``Object::renameType("Thelen2003Muscle",
    "Thelen2003Muscle_Deprecated")`` (as opensim-core's testStaticOptimization
    does): ``so`` samples as above.

``millard2012.json``
    Millard2012EquilibriumMuscle of gait10dof18musc/subject01.osim and of the
    thoracoscapular shoulder model: the curve parameters OpenSim uses after
    ``extendFinalizeFromProperties`` adjusted them, each muscle's own curves
    on a grid, ``so`` samples, and ``rigid`` samples from a copy of the model
    with ``ignore_tendon_compliance = true`` (activation 1, realizeDynamics:
    fibre length, pennation, fibre velocity, multipliers,
    ``getActiveFiberForceAlongTendon``,
    ``getPassiveFiberElasticForceAlongTendon``).

``degroote2016.json``
    DeGrooteFregly2016Muscle: the static curve functions for several
    parameter sets, and ``so`` samples from arm26.osim after
    ``DeGrooteFregly2016Muscle.replaceMuscles`` (the muscles' properties are
    written out, since that model exists only in memory).

Random poses: each coordinate uniform in its range (a range wider than 2*pi
is clipped to [-pi, pi]), speeds uniform in [-2, 2] (rad/s or m/s); the RNG
seed is fixed per file. Floats are written with ``repr``.

Usage (from the repository root)::

    /work/osimvenv/bin/python tools/opensim_ref/hill_refs.py [--out tests/data/hill]
"""

import argparse
import json
import math
import os

import numpy as np
import opensim as osim

osim.Logger.setLevelString("error")

ARM26 = "tests/data/models/arm26/arm26.osim"
GAIT2392 = "tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim"
GAIT10 = "tests/data/models/gait10dof18musc/subject01.osim"
SHOULDER = "tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim"

N_POSES = 12
# Fibre-grid and state samples for every n-th muscle (SO samples for all).
FIBER_EVERY = {ARM26: 1, GAIT2392: 6}


def linspace(a, b, n):
    return [a + (b - a) * i / (n - 1) for i in range(n)]


def finite(x):
    x = float(x)
    if not math.isfinite(x):
        raise ValueError("non-finite reference value")
    return x


# ------------------------------------------------------------------ curves
def sample_curve(curve, xs):
    return {
        "x": [finite(x) for x in xs],
        "y": [finite(curve.calcValue(x)) for x in xs],
        "dy": [finite(curve.calcDerivative(x, 1)) for x in xs],
        "d2y": [finite(curve.calcDerivative(x, 2)) for x in xs],
    }


def props_of(obj, names):
    out = {}
    for n in names:
        p = obj.getPropertyByName(n)
        if p.size() > 0:
            # toString() rounds to ~6 digits; read the double itself.
            out[n] = float(osim.PropertyHelper.getValueDouble(p))
    return out


FAL_PROPS = ["min_norm_active_fiber_length", "transition_norm_fiber_length", "max_norm_active_fiber_length",
             "shallow_ascending_slope", "minimum_value"]
FV_PROPS = ["concentric_slope_at_vmax", "concentric_slope_near_vmax", "isometric_slope", "eccentric_slope_at_vmax",
            "eccentric_slope_near_vmax", "max_eccentric_velocity_force_multiplier", "concentric_curviness",
            "eccentric_curviness"]
FPE_PROPS = ["strain_at_zero_force", "strain_at_one_norm_force", "stiffness_at_low_force",
             "stiffness_at_one_norm_force", "curviness"]
FT_PROPS = ["strain_at_one_norm_force", "stiffness_at_one_norm_force", "norm_force_at_toe_end", "curviness"]

FAL_X = linspace(0.2, 2.0, 361)
FV_X = linspace(-1.2, 1.2, 481)
FPE_X = linspace(0.8, 2.0, 241)
FT_X = linspace(0.98, 1.1, 241)


def millard_curves():
    curves = []

    def add(kind, obj, names, xs):
        d = {"kind": kind, "params": props_of(obj, names)}
        d.update(sample_curve(obj, xs))
        curves.append(d)

    add("ActiveForceLengthCurve", osim.ActiveForceLengthCurve(), FAL_PROPS, FAL_X)
    c = osim.ActiveForceLengthCurve()
    c.setMinValue(0.0)
    c.ensureCurveUpToDate()
    add("ActiveForceLengthCurve", c, FAL_PROPS, FAL_X)
    add("ActiveForceLengthCurve", osim.ActiveForceLengthCurve(0.5, 0.75, 1.7, 0.5, 0.05), FAL_PROPS, FAL_X)

    add("ForceVelocityCurve", osim.ForceVelocityCurve(), FV_PROPS, FV_X)
    add("ForceVelocityCurve", osim.ForceVelocityCurve(0.125, 0.25, 5.0, 0.075, 0.15, 1.4, 0.6, 0.9), FV_PROPS, FV_X)
    add("ForceVelocityCurve", osim.ForceVelocityCurve(0.05, 0.4, 3.5, 0.1, 0.3, 1.8, 0.2, 0.5), FV_PROPS, FV_X)

    add("FiberForceLengthCurve", osim.FiberForceLengthCurve(), FPE_PROPS, FPE_X)
    c = osim.FiberForceLengthCurve()
    c.set_strain_at_zero_force(0.1)
    c.set_strain_at_one_norm_force(0.6)
    c.set_stiffness_at_low_force(0.3)
    c.set_stiffness_at_one_norm_force(5.0)
    c.set_curviness(0.4)
    c.ensureCurveUpToDate()  # set_* alone does not rebuild the curve
    add("FiberForceLengthCurve", c, FPE_PROPS, FPE_X)

    add("TendonForceLengthCurve", osim.TendonForceLengthCurve(), FT_PROPS, FT_X)
    c = osim.TendonForceLengthCurve()
    c.set_strain_at_one_norm_force(0.033)
    c.ensureCurveUpToDate()
    add("TendonForceLengthCurve", c, FT_PROPS, FT_X)
    c = osim.TendonForceLengthCurve()
    c.set_strain_at_one_norm_force(0.04)
    c.set_stiffness_at_one_norm_force(40.0)
    c.set_norm_force_at_toe_end(0.6)
    c.set_curviness(0.7)
    c.ensureCurveUpToDate()
    add("TendonForceLengthCurve", c, FT_PROPS, FT_X)
    return {"opensim": osim.GetVersion(), "curves": curves}


# ------------------------------------------------------------------ models
def load(path):
    model = osim.Model(path)
    cs = model.getCoordinateSet()
    for i in range(cs.getSize()):
        cs.get(i).set_locked(False)
    state = model.initSystem()
    return model, state


def random_states(model, rng, n):
    cs = model.getCoordinateSet()
    out = []
    for _ in range(n):
        q, u = [], []
        for i in range(cs.getSize()):
            c = cs.get(i)
            lo, hi = c.getRangeMin(), c.getRangeMax()
            if hi - lo > 2 * math.pi:
                lo, hi = -math.pi, math.pi
            q.append(rng.uniform(lo, hi))
            u.append(rng.uniform(-2.0, 2.0))
        out.append((q, u))
    return out


def set_state(model, state, q, u):
    cs = model.getCoordinateSet()
    for i in range(cs.getSize()):
        cs.get(i).setValue(state, q[i], False)
        cs.get(i).setSpeedValue(state, u[i])
    model.realizeVelocity(state)


def muscle_list(model, cast):
    ms = model.getMuscles()
    return [cast(ms.get(i)) for i in range(ms.getSize())]


def so_samples(model, state, muscles, poses, rigid_fiber=True):
    per = {m.getName(): [] for m in muscles}
    for q, u in poses:
        set_state(model, state, q, u)
        for m in muscles:
            L = m.getLength(state)
            V = m.getLengtheningSpeed(state)
            f = m.calcInextensibleTendonActiveFiberForce(state, 1.0)
            row = [finite(L), finite(V), finite(f)]
            if rigid_fiber:
                pm = m.getPennationModel()
                lm = pm.calcFiberLength(L, m.getTendonSlackLength())
                row += [finite(lm), finite(pm.calcPennationAngle(lm))]
            per[m.getName()].append(row)
    return per


def thelen_file():
    rng = np.random.default_rng(2003)
    out = {"opensim": osim.GetVersion(), "models": []}
    for path in (ARM26, GAIT2392):
        model, state = load(path)
        muscles = muscle_list(model, osim.Thelen2003Muscle.safeDownCast)
        poses = random_states(model, rng, N_POSES)
        so = so_samples(model, state, muscles, poses)
        # state samples at the default pose
        model, state = load(path)
        muscles = muscle_list(model, osim.Thelen2003Muscle.safeDownCast)
        model.realizeVelocity(state)
        entries = []
        for k, m in enumerate(muscles):
            lo, ts = m.getOptimalFiberLength(), m.getTendonSlackLength()
            if k % FIBER_EVERY[path] != 0:
                entries.append({"name": m.getName(), "so": so[m.getName()]})
                continue
            fiber = []
            for a in (0.01, 0.3, 1.0):
                for ln in (0.45, 0.8, 1.0, 1.3, 1.7):
                    for vn in (-1.2, -0.9, -0.5, -0.1, 0.0, 0.05, 0.2, 0.5, 1.0, 2.0):
                        lm = ln * lo
                        vm = vn * lo * m.getMaxContractionVelocity()
                        fiber.append([a, lm, vm, finite(m.calcActiveFiberForceAlongTendon(a, lm, vm))])
            st = []
            L = m.getLength(state)
            for ln in linspace(0.4, 1.9, 31):
                st.append(("len", ln * lo))
            h = lo * math.sin(m.getPennationAngleAtOptimalFiberLength())
            for eps in linspace(-0.005, 0.06, 27):
                along = L - ts * (1.0 + eps)
                if along > 0.3 * lo:
                    st.append(("tendon", math.sqrt(h * h + along * along)))
            rows = []
            for kind, lm in st:
                m.setActivation(state, 1.0)
                m.setFiberLength(state, lm)
                model.realizeDynamics(state)
                rows.append([finite(m.getFiberLength(state)), finite(m.getActiveForceLengthMultiplier(state)),
                             finite(m.getPassiveForceMultiplier(state)), finite(m.getPennationAngle(state)),
                             finite(m.getTendonStrain(state)), finite(m.getTendonForce(state))])
            entries.append({"name": m.getName(), "length_m": finite(L), "fiber": fiber, "state": rows,
                            "so": so[m.getName()]})
        out["models"].append({"model": path, "muscles": entries})
    return out


def thelen_deprecated_file():
    rng = np.random.default_rng(1993)
    # The rename cannot be undone (renaming back makes a cycle in OpenSim's
    # rename table), so this runs last.
    osim.OpenSimObject.renameType("Thelen2003Muscle", "Thelen2003Muscle_Deprecated")
    model, state = load(ARM26)
    muscles = muscle_list(model, lambda x: x)
    assert all(m.getConcreteClassName() == "Thelen2003Muscle_Deprecated" for m in muscles)
    poses = random_states(model, rng, 40)
    so = so_samples(model, state, muscles, poses, rigid_fiber=False)
    return {"opensim": osim.GetVersion(), "model": ARM26,
            "muscles": [{"name": m.getName(), "so": so[m.getName()]} for m in muscles]}


def millard_file():
    rng = np.random.default_rng(2012)
    out = {"opensim": osim.GetVersion(), "models": []}
    for path in (GAIT10, SHOULDER):
        model, state = load(path)
        muscles = muscle_list(model, osim.Millard2012EquilibriumMuscle.safeDownCast)
        poses = random_states(model, rng, N_POSES)
        so = so_samples(model, state, muscles, poses)
        # rigid-tendon copy
        rmodel = osim.Model(path)
        cs = rmodel.getCoordinateSet()
        for i in range(cs.getSize()):
            cs.get(i).set_locked(False)
        for m in muscle_list(rmodel, osim.Millard2012EquilibriumMuscle.safeDownCast):
            m.set_ignore_tendon_compliance(True)
        rstate = rmodel.initSystem()
        rmus = muscle_list(rmodel, osim.Millard2012EquilibriumMuscle.safeDownCast)
        rigid = {m.getName(): [] for m in rmus}
        for q, u in poses:
            set_state(rmodel, rstate, q, u)
            for m in rmus:
                m.setActivation(rstate, 1.0)
            rmodel.realizeDynamics(rstate)
            for m in rmus:
                rigid[m.getName()].append([
                    finite(m.getLength(rstate)), finite(m.getLengtheningSpeed(rstate)),
                    finite(m.getFiberLength(rstate)), finite(m.getPennationAngle(rstate)),
                    finite(m.getFiberVelocity(rstate)), finite(m.getActiveForceLengthMultiplier(rstate)),
                    finite(m.getForceVelocityMultiplier(rstate)), finite(m.getPassiveForceMultiplier(rstate)),
                    finite(m.getActiveFiberForceAlongTendon(rstate)),
                    finite(m.getPassiveFiberElasticForceAlongTendon(rstate))])
        entries = []
        for m in muscles:
            fal, fv = m.getActiveForceLengthCurve(), m.getForceVelocityCurve()
            fpe, ft = m.getFiberForceLengthCurve(), m.getTendonForceLengthCurve()
            xs_l = linspace(0.3, 1.9, 33)
            xs_v = linspace(-1.1, 1.1, 23)
            xs_t = linspace(0.99, 1.07, 17)
            entries.append({
                "name": m.getName(),
                "ignore_tendon_compliance": bool(m.get_ignore_tendon_compliance()),
                "fiber_damping": finite(m.getFiberDamping()),
                "minimum_fiber_length_m": finite(m.getMinimumFiberLength()),
                "params": {
                    "ActiveForceLengthCurve": props_of(fal, FAL_PROPS),
                    "ForceVelocityCurve": props_of(fv, FV_PROPS),
                    "FiberForceLengthCurve": props_of(fpe, FPE_PROPS),
                    "TendonForceLengthCurve": props_of(ft, FT_PROPS),
                },
                "curves": {
                    "fal": [[x, finite(fal.calcValue(x))] for x in xs_l],
                    "fpe": [[x, finite(fpe.calcValue(x))] for x in xs_l],
                    "fv": [[x, finite(fv.calcValue(x))] for x in xs_v],
                    "ft": [[x, finite(ft.calcValue(x))] for x in xs_t],
                },
                "so": so[m.getName()],
                "rigid": rigid[m.getName()],
            })
        out["models"].append({"model": path, "muscles": entries})
    return out


DG_PROPS = ["max_isometric_force", "optimal_fiber_length", "tendon_slack_length", "pennation_angle_at_optimal",
            "max_contraction_velocity", "active_force_width_scale", "fiber_damping",
            "passive_fiber_strain_at_one_norm_force", "tendon_strain_at_one_norm_force", "min_control", "max_control"]


def degroote_file():
    rng = np.random.default_rng(2016)
    curves = []
    for scale, e0, et, ignore_pe in ((1.0, 0.6, 0.049, False), (1.5, 0.4, 0.033, False), (2.0, 0.9, 0.1, True)):
        m = osim.DeGrooteFregly2016Muscle()
        m.set_active_force_width_scale(scale)
        m.set_passive_fiber_strain_at_one_norm_force(e0)
        m.set_tendon_strain_at_one_norm_force(et)
        m.set_ignore_passive_fiber_force(ignore_pe)
        xs = linspace(0.2, 1.9, 171)
        ts = linspace(0.95, 1.12, 69)
        vs = linspace(-1.2, 1.2, 97)
        curves.append({
            "params": {"active_force_width_scale": scale, "passive_fiber_strain_at_one_norm_force": e0,
                       "tendon_strain_at_one_norm_force": et},
            "ignore_passive_fiber_force": ignore_pe,
            "fl": [[x, finite(m.calcActiveForceLengthMultiplier(x)),
                    finite(m.calcActiveForceLengthMultiplierDerivative(x))] for x in xs],
            "fpe": [[x, finite(m.calcPassiveForceMultiplier(x)),
                     finite(m.calcPassiveForceMultiplierDerivative(x))] for x in xs],
            "ft": [[t, finite(m.calcTendonForceMultiplier(t)),
                    finite(m.calcTendonForceMultiplierDerivative(t))] for t in ts],
            "fv": [[v, finite(osim.DeGrooteFregly2016Muscle.calcForceVelocityMultiplier(v)),
                    finite(osim.DeGrooteFregly2016Muscle.calcForceVelocityInverseCurve(
                        osim.DeGrooteFregly2016Muscle.calcForceVelocityMultiplier(v)))] for v in vs],
        })
    model = osim.Model(ARM26)
    cs = model.getCoordinateSet()
    for i in range(cs.getSize()):
        cs.get(i).set_locked(False)
    osim.DeGrooteFregly2016Muscle.replaceMuscles(model)
    for m in muscle_list(model, osim.DeGrooteFregly2016Muscle.safeDownCast):
        m.set_ignore_tendon_compliance(True)
    state = model.initSystem()
    muscles = muscle_list(model, osim.DeGrooteFregly2016Muscle.safeDownCast)
    poses = random_states(model, rng, 30)
    so = so_samples(model, state, muscles, poses, rigid_fiber=False)
    entries = []
    for m in muscles:
        entries.append({"name": m.getName(), "scalars": props_of(m, DG_PROPS), "so": so[m.getName()]})
    return {"opensim": osim.GetVersion(), "curves": curves, "so_model": ARM26 + " after replaceMuscles",
            "muscles": entries}


def write(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f, separators=(",", ":"))
        f.write("\n")
    print("wrote", path, os.path.getsize(path), "bytes")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="tests/data/hill")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    write(os.path.join(args.out, "millard_curves.json"), millard_curves())
    write(os.path.join(args.out, "thelen2003.json"), thelen_file())
    write(os.path.join(args.out, "millard2012.json"), millard_file())
    write(os.path.join(args.out, "degroote2016.json"), degroote_file())
    write(os.path.join(args.out, "thelen2003_deprecated.json"), thelen_deprecated_file())


if __name__ == "__main__":
    main()
