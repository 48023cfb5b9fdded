#!/usr/bin/env python3
"""OpenSim 4.6 references for models/das3_simplified.osim (tests/it/das3_golden.rs).

    /work/osimvenv/bin/python tools/opensim_ref/das3_refs.py [--out tests/data/das3]

Writes:

* ``fk_ref.json``: 25 random poses (seed 8801) of the 7 independent
  coordinates inside their ranges, the two scapulohumeral-rhythm coordinates
  set from the model's CoordinateCouplerConstraints, and OpenSim's body
  poses (origin + rotation matrix in ground) and marker positions.
* ``das3_movement.mot``: a smooth 2 s multi-joint movement (degrees, 100 Hz;
  every coordinate a sinusoid, the coupled ones from the rhythm) used for
  ID and SO.
* ``setup_ID.xml`` and ``opensim46_ID_6Hz.sto``: InverseDynamicsTool on it
  (6 Hz low-pass, muscles excluded).
* ``setup_SO.xml`` and ``opensim46_SO_{activation,force}.sto``:
  AnalyzeTool + StaticOptimization (activation exponent 2, muscle
  physiology on, 6 Hz low-pass), with the reserve actuators of
  models/das3_simplified_reserves.xml.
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
MODEL = os.path.join(REPO, "models", "das3_simplified.osim")
RESERVES = os.path.join(REPO, "models", "das3_simplified_reserves.xml")
INDEPENDENT = ["plane_elv", "shoulder_elv", "axial_rot", "elbow_flexion", "pro_sup", "wrist_flex", "wrist_dev"]
# Movement: coordinate -> (mean deg, amplitude deg, phase rad); 0.5 Hz.
MOVEMENT = {
    "plane_elv": (40.0, 30.0, 0.0),
    "shoulder_elv": (45.0, 30.0, 0.6),
    "axial_rot": (0.0, 20.0, 1.2),
    "elbow_flexion": (60.0, 40.0, 1.8),
    "pro_sup": (0.0, 25.0, 2.4),
    "wrist_flex": (0.0, 20.0, 3.0),
    "wrist_dev": (5.0, 10.0, 3.6),
}


def couplers(model):
    out = []
    cs = model.getConstraintSet()
    for i in range(cs.getSize()):
        c = osim.CoordinateCouplerConstraint.safeDownCast(cs.get(i))
        if c is None:
            continue
        ind = c.getIndependentCoordinateNames().get(0)
        out.append((c.getDependentCoordinateName(), ind, c.getFunction()))
    return out


def set_pose(model, state, values):
    cset = model.getCoordinateSet()
    vals = dict(values)
    for dep, ind, f in couplers(model):
        v = osim.Vector(1, vals[ind])
        vals[dep] = f.calcValue(v)
    for name, v in vals.items():
        cset.get(name).setValue(state, v, False)
    model.realizePosition(state)
    return vals


def fk_refs(out):
    model = osim.Model(MODEL)
    state = model.initSystem()
    rng = np.random.default_rng(8801)
    cset = model.getCoordinateSet()
    names = [cset.get(i).getName() for i in range(cset.getSize())]
    poses = []
    for _ in range(25):
        vals = {}
        for n in INDEPENDENT:
            c = cset.get(n)
            vals[n] = float(rng.uniform(c.getRangeMin(), c.getRangeMax()))
        vals = set_pose(model, state, vals)
        bodies = {}
        for i in range(model.getBodySet().getSize()):
            b = model.getBodySet().get(i)
            t = b.getTransformInGround(state)
            r = t.R()
            bodies[b.getName()] = {"p": [t.p().get(k) for k in range(3)], "r": [[r.get(a, k) for k in range(3)] for a in range(3)]}
        markers = {}
        for i in range(model.getMarkerSet().getSize()):
            mk = model.getMarkerSet().get(i)
            p = mk.getLocationInGround(state)
            markers[mk.getName()] = [p.get(k) for k in range(3)]
        poses.append({"q": [vals[n] for n in names], "bodies": bodies, "markers": markers})
    with open(os.path.join(out, "fk_ref.json"), "w") as f:
        json.dump({"coordinates": names, "poses": poses}, f, indent=1)


def write_movement(out):
    model = osim.Model(MODEL)
    model.initSystem()
    cset = model.getCoordinateSet()
    names = [cset.get(i).getName() for i in range(cset.getSize())]
    cpl = couplers(model)
    times = [i / 100.0 for i in range(201)]
    rows = []
    for t in times:
        vals = {n: math.radians(m + a * math.sin(2 * math.pi * 0.5 * t + ph)) for n, (m, a, ph) in MOVEMENT.items()}
        for dep, ind, f in cpl:
            vals[dep] = f.calcValue(osim.Vector(1, vals[ind]))
        rows.append([math.degrees(vals[n]) for n in names])
    path = os.path.join(out, "das3_movement.mot")
    with open(path, "w") as f:
        f.write("das3_movement\nversion=1\n")
        f.write(f"nRows={len(times)}\nnColumns={len(names) + 1}\ninDegrees=yes\nendheader\n")
        f.write("time\t" + "\t".join(names) + "\n")
        for t, r in zip(times, rows):
            f.write(f"{t:.17g}\t" + "\t".join(f"{v:.17g}" for v in r) + "\n")


ID_SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<!-- Inverse dynamics of das3_movement.mot on models/das3_simplified.osim (tools/opensim_ref/das3_refs.py). -->
<OpenSimDocument Version="40000">
    <InverseDynamicsTool name="das3">
        <model_file>../../../models/das3_simplified.osim</model_file>
        <results_directory>results</results_directory>
        <coordinates_file>das3_movement.mot</coordinates_file>
        <coordinates_in_degrees>true</coordinates_in_degrees>
        <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
        <time_range>0 2</time_range>
        <forces_to_exclude>Muscles</forces_to_exclude>
        <output_gen_force_file>das3_InverseDynamics.sto</output_gen_force_file>
    </InverseDynamicsTool>
</OpenSimDocument>
"""

SO_SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<!-- Static optimisation of das3_movement.mot on models/das3_simplified.osim (tools/opensim_ref/das3_refs.py). -->
<OpenSimDocument Version="40000">
    <AnalyzeTool name="das3">
        <model_file>../../../models/das3_simplified.osim</model_file>
        <replace_force_set>false</replace_force_set>
        <force_set_files>../../../models/das3_simplified_reserves.xml</force_set_files>
        <results_directory>results</results_directory>
        <initial_time>0</initial_time>
        <final_time>2</final_time>
        <AnalysisSet><objects>
            <StaticOptimization name="StaticOptimization">
                <step_interval>1</step_interval>
                <use_model_force_set>true</use_model_force_set>
                <activation_exponent>2</activation_exponent>
                <use_muscle_physiology>true</use_muscle_physiology>
                <optimizer_convergence_criterion>1e-08</optimizer_convergence_criterion>
            </StaticOptimization>
        </objects></AnalysisSet>
        <external_loads_file></external_loads_file>
        <coordinates_file>das3_movement.mot</coordinates_file>
        <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
    </AnalyzeTool>
</OpenSimDocument>
"""


def run_tools(out):
    with open(os.path.join(out, "setup_ID.xml"), "w") as f:
        f.write(ID_SETUP)
    with open(os.path.join(out, "setup_SO.xml"), "w") as f:
        f.write(SO_SETUP)
    cwd = os.getcwd()
    os.chdir(out)
    try:
        tool = osim.InverseDynamicsTool("setup_ID.xml")
        tool.run()
        shutil.copy(os.path.join("results", "das3_InverseDynamics.sto"), "opensim46_ID_6Hz.sto")
        tool = osim.AnalyzeTool("setup_SO.xml")
        tool.run()
        shutil.copy(os.path.join("results", "das3_StaticOptimization_activation.sto"), "opensim46_SO_activation.sto")
        shutil.copy(os.path.join("results", "das3_StaticOptimization_force.sto"), "opensim46_SO_force.sto")
        shutil.rmtree("results")
    finally:
        os.chdir(cwd)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(REPO, "tests", "data", "das3"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    fk_refs(a.out)
    write_movement(a.out)
    run_tools(a.out)


if __name__ == "__main__":
    main()
