#!/usr/bin/env python3
"""OpenSim 4.6 references for Schutte1993Muscle_Deprecated
(crates/sinew-muscle/tests/it/hill_golden.rs, ``schutte1993_*``).

Writes into ``tests/data/hill/``:

``schutte_defaults.osim``
    A one-joint test model (a PinJoint ``q`` swinging a lever, written here as
    XML since OpenSim's Python bindings do not wrap the class) with three
    Schutte1993Muscle_Deprecated: ``all_defaults`` (no curve properties, so
    OpenSim's default SimmSplines and, for the passive curve, its
    ``exp(8(l-1))/exp(4)`` branch), ``no_passive`` (own active and tendon
    curves, default passive) and ``pennated`` (all three curves given,
    pennation 0.3 rad, short tendon).

``schutte1993.json``
    * ``curves``: for every 4th muscle of ``tests/data/wrist/wrist_mass.osim``
      (the 25 WristModel muscles) and of the test model, each SimmSpline
      property (with OpenSim's ``getValueIsDefault``) evaluated with
      ``Function.calcValue`` on 81 points spanning its knots and beyond;
    * ``so``: for the same muscles at random poses (every coordinate uniform
      in its range, or in [-1, 1] where the range is wider than 2π; seed
      2593) and random speeds in [-1, 1]: ``getLength``,
      ``getLengtheningSpeed``, ``calcInextensibleTendonActiveFiberForce(s, 1)``
      (StaticOptimization's force per unit activation) and the fibre-length
      state ``computeIsometricForce`` leaves behind.

    /work/osimvenv/bin/python tools/opensim_ref/schutte_refs.py
"""

import json
import math
import os

import numpy as np
import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(REPO, "tests", "data", "hill")
WRIST = os.path.join(REPO, "tests", "data", "wrist", "wrist_mass.osim")
DEFAULTS = os.path.join(OUT, "schutte_defaults.osim")
SEED = 2593
N_POSES = 15
# Curves of every n-th muscle (the WristModel's muscles share their knots).
CURVE_EVERY = 4
CURVES = ["tendon_force_length_curve", "active_force_length_curve", "passive_force_length_curve"]

MUSCLE = """				<Schutte1993Muscle_Deprecated name="{name}">
					<GeometryPath name="geometrypath">
						<PathPointSet>
							<objects>
								<PathPoint name="{name}-P1">
									<socket_parent_frame>/ground</socket_parent_frame>
									<location>{origin}</location>
								</PathPoint>
								<PathPoint name="{name}-P2">
									<socket_parent_frame>/bodyset/lever</socket_parent_frame>
									<location>{insertion}</location>
								</PathPoint>
							</objects>
						</PathPointSet>
					</GeometryPath>
					<max_isometric_force>{f0}</max_isometric_force>
					<optimal_fiber_length>{lopt}</optimal_fiber_length>
					<tendon_slack_length>{lts}</tendon_slack_length>
					<pennation_angle_at_optimal>{alpha}</pennation_angle_at_optimal>
{curves}				</Schutte1993Muscle_Deprecated>
"""

TENDON = """					<SimmSpline name="tendon_force_length_curve">
						<x> -10 -0.002 -0.001 0 0.00131 0.00281 0.00431 0.00581 0.00731 0.00881 0.0103 0.0118 0.0123 9.2 9.201 9.202 20</x>
						<y> 0 0 0 0 0.0108 0.0257 0.0435 0.0652 0.0915 0.123 0.161 0.208 0.227 345 345 345 345</y>
					</SimmSpline>
"""
ACTIVE = """					<SimmSpline name="active_force_length_curve">
						<x> -5 0 0.401 0.402 0.4035 0.52725 0.62875 0.71875 0.86125 1.045 1.2175 1.43875 1.61875 1.62 1.621 2.2 5</x>
						<y> 0 0 0 0 0 0.226667 0.636667 0.856667 0.95 0.993333 0.77 0.246667 0 0 0 0 0</y>
					</SimmSpline>
"""
PASSIVE = """					<SimmSpline name="passive_force_length_curve">
						<x> -5 0.998 0.999 1 1.1 1.2 1.3 1.4 1.5 1.6 1.601 1.602 5</x>
						<y> 0 0 0 0 0.035 0.12 0.26 0.55 1.17 2 2 2 2</y>
					</SimmSpline>
"""

MODEL = """<?xml version="1.0" encoding="UTF-8" ?>
<!-- Schutte1993Muscle_Deprecated test model written by tools/opensim_ref/schutte_refs.py. -->
<OpenSimDocument Version="40000">
	<Model name="schutte_defaults">
		<gravity>0 -9.80665 0</gravity>
		<BodySet name="bodyset">
			<objects>
				<Body name="lever">
					<mass>1</mass>
					<mass_center>0 -0.2 0</mass_center>
					<inertia>0.01 0.01 0.01 0 0 0</inertia>
				</Body>
			</objects>
		</BodySet>
		<JointSet name="jointset">
			<objects>
				<PinJoint name="pin">
					<socket_parent_frame>/ground</socket_parent_frame>
					<socket_child_frame>/bodyset/lever</socket_child_frame>
					<coordinates>
						<Coordinate name="q">
							<range>-1.2 1.2</range>
						</Coordinate>
					</coordinates>
				</PinJoint>
			</objects>
		</JointSet>
		<ForceSet name="forceset">
			<objects>
{muscles}			</objects>
		</ForceSet>
	</Model>
</OpenSimDocument>
"""


def write_defaults_model():
    muscles = [
        MUSCLE.format(name="all_defaults", origin="0.05 0.3 0", insertion="0.04 -0.25 0", f0=400, lopt=0.12, lts=0.35, alpha=0.1, curves=""),
        MUSCLE.format(name="no_passive", origin="-0.05 0.25 0.01", insertion="-0.03 -0.3 0", f0=250, lopt=0.1, lts=0.38, alpha=0.05,
                      curves=TENDON + ACTIVE),
        MUSCLE.format(name="pennated", origin="0.02 0.2 -0.02", insertion="0.05 -0.15 0.01", f0=800, lopt=0.2, lts=0.12, alpha=0.3,
                      curves=TENDON + ACTIVE + PASSIVE),
    ]
    with open(DEFAULTS, "w") as f:
        f.write(MODEL.format(muscles="".join(muscles)))


def curve_grid(fn_x):
    lo, hi = min(fn_x), max(fn_x)
    if hi - lo > 5:
        # Knots far out (±35, 20): sample the working part densely.
        lo, hi = -0.2, 2.5
    return [lo - 0.3 + (hi - lo + 0.6) * i / 80 for i in range(81)]


def muscle_samples(path, rng):
    m = osim.Model(path)
    s = m.initSystem()
    cs = m.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    mus = [m.getMuscles().get(i) for i in range(m.getMuscles().getSize())]
    curves = {}
    for mu in mus[::CURVE_EVERY]:
        curves[mu.getName()] = {}
        for cname in CURVES:
            prop = mu.getPropertyByName(cname)
            fn = osim.Function.safeDownCast(prop.getValueAsObject())
            ss = osim.SimmSpline.safeDownCast(fn)
            xs = [ss.getX(i) for i in range(ss.getSize())]
            grid = curve_grid(xs)
            curves[mu.getName()][cname] = {"is_default": prop.getValueIsDefault(), "x": grid,
                                           "y": [fn.calcValue(osim.Vector(1, x)) for x in grid]}
    so = {mu.getName(): [] for mu in mus}
    for _ in range(N_POSES):
        for c in coords:
            lo, hi = c.getRangeMin(), c.getRangeMax()
            if hi - lo > 2 * math.pi:
                lo, hi = -1.0, 1.0
            c.setValue(s, rng.uniform(lo, hi), False)
            c.setSpeedValue(s, rng.uniform(-1.0, 1.0))
        m.realizeVelocity(s)
        for mu in mus:
            length = mu.getLength(s)
            speed = mu.getLengtheningSpeed(s)
            f = mu.calcInextensibleTendonActiveFiberForce(s, 1.0)
            lm = mu.getStateVariableValue(s, "fiber_length")
            so[mu.getName()].append([length, speed, f, lm])
    return curves, so


def main():
    osim.Logger.setLevelString("error")
    try:
        osim.Logger.removeFileSink()
    except Exception:
        pass
    write_defaults_model()
    rng = np.random.default_rng(SEED)
    doc = {"opensim_version": osim.GetVersion(), "seed": SEED, "models": {}}
    for path in [WRIST, DEFAULTS]:
        curves, so = muscle_samples(path, rng)
        doc["models"][os.path.relpath(path, REPO)] = {"curves": curves, "so": so}
    with open(os.path.join(OUT, "schutte1993.json"), "w") as f:
        json.dump(doc, f)
    print("wrote", os.path.join(OUT, "schutte1993.json"), "and", DEFAULTS)


if __name__ == "__main__":
    main()
