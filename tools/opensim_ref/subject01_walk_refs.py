#!/usr/bin/env python3
"""OpenSim 4.6 IK, ID and SO of subject01's walk on OpenSim's scaled gait2392 model: the reference of the
study `studies/gait2392_subject01.toml` (read by `tests/it/study_subjects.rs`).

Run from the repository root:

    /work/osimvenv/bin/python tools/opensim_ref/subject01_walk_refs.py

The model is OpenSim's ScaleTool result for the Gait2392 pipeline's subject01 with the MarkerPlacer's static
pose converged (tests/data/scale/gait2392/opensim-4.6/accuracy_1e-9/subject01_simbody.osim, made by
scale_refs.py): the model Sinew's scale stage makes agrees with it to 1e-9 in every scaled quantity and to 1e-5 m
in the placed markers, whereas OpenSim's own MarkerPlacer stops short of convergence (placed markers up to
10 mm away). Each tool runs in its own process with cwd = tests/data/scale/gait2392/opensim-4.6/walk/, the
setups written there naming their inputs by relative path, with the study's settings:

* IK: studies/gait2392_subject01/subject01_Setup_IK.xml (the Gait2392 pipeline's, verbatim) with the model, the
  marker file motions/subject01_walk.trc (= the pipeline's subject01_walk1.trc), time range 0.5-2.0 s, accuracy
  1e-8 and the output renamed -> subject01_walk_ik.mot.
* ID: the IK motion, low-pass 6 Hz, motions/subject01_walk_grf.xml, 0.5-2.0 s, muscles excluded
  -> subject01_walk_id.sto.
* SO (AnalyzeTool + StaticOptimization): the IK motion, low-pass 6 Hz, the same external loads, the pipeline's
  gait2392_SO_Residual_Actuators.xml appended, activation exponent 2, muscle physiology, convergence 1e-8
  -> subject01_walk_StaticOptimization_activation.sto (force and controls files are deleted).
"""

import os
import shutil
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(ROOT, "tests/data/scale/gait2392/opensim-4.6/walk")
UP = "../../../../../../"  # OUT -> repository root

IK = f"""
import opensim as o, re
o.Logger.removeFileSink()
s = open("{UP}studies/gait2392_subject01/subject01_Setup_IK.xml").read()
s = s.replace("<model_file>subject01_simbody.osim</model_file>", "<model_file>../accuracy_1e-9/subject01_simbody.osim</model_file>")
s = s.replace("<marker_file>subject01_walk1.trc</marker_file>", "<marker_file>{UP}motions/subject01_walk.trc</marker_file>")
s = re.sub(r"<time_range>[^<]*</time_range>", "<time_range> 0.5 2.0</time_range>", s)
s = s.replace("<accuracy>1e-005</accuracy>", "<accuracy>1e-8</accuracy>")
s = s.replace("<output_motion_file>subject01_walk1_ik.mot</output_motion_file>", "<output_motion_file>subject01_walk_ik.mot</output_motion_file>")
open("setup_ik.xml", "w").write(s)
o.InverseKinematicsTool("setup_ik.xml").run()
"""

ID = f"""
import opensim as o
o.Logger.removeFileSink()
t = o.InverseDynamicsTool()
t.setName("subject01_walk")
t.setModelFileName("../accuracy_1e-9/subject01_simbody.osim")
t.setCoordinatesFileName("subject01_walk_ik.mot")
t.setLowpassCutoffFrequency(6.0)
t.setExternalLoadsFileName("{UP}motions/subject01_walk_grf.xml")
t.setStartTime(0.5)
t.setEndTime(2.0)
ex = o.ArrayStr()
ex.append("Muscles")
t.setExcludedForces(ex)
t.setResultsDir(".")
t.setOutputGenForceFileName("subject01_walk_id.sto")
t.printToXML("setup_id.xml")
o.InverseDynamicsTool("setup_id.xml").run()
"""

SO = f"""
import opensim as o
o.Logger.removeFileSink()
model = "../accuracy_1e-9/subject01_simbody.osim"
t = o.AnalyzeTool(o.Model(model))
t.setName("subject01_walk")
t.setModelFilename(model)
fs = o.ArrayStr()
fs.append("{UP}studies/gait2392_subject01/gait2392_SO_Residual_Actuators.xml")
t.setForceSetFiles(fs)
t.setReplaceForceSet(False)
t.setCoordinatesFileName("subject01_walk_ik.mot")
t.setLowpassCutoffFrequency(6.0)
t.setExternalLoadsFileName("{UP}motions/subject01_walk_grf.xml")
t.setInitialTime(0.5)
t.setFinalTime(2.0)
so = o.StaticOptimization()
so.setStartTime(0.5)
so.setEndTime(2.0)
so.setUseModelForceSet(True)
so.setActivationExponent(2)
so.setUseMusclePhysiology(True)
so.setConvergenceCriterion(1e-8)
so.setMaxIterations(1000)
t.getAnalysisSet().cloneAndAppend(so)
t.setResultsDir(".")
t.printToXML("setup_so.xml")
o.AnalyzeTool("setup_so.xml").run()
"""


def run(name, code, log):
    r = subprocess.run([sys.executable, "-c", code], cwd=OUT, capture_output=True, text=True)
    lines = [l for l in (r.stdout + r.stderr).splitlines() if "Couldn't find file" not in l and "Frame " not in l]
    log.write(f"## {name}\n" + "\n".join(lines) + "\n")
    if r.returncode != 0:
        sys.exit(f"{name} failed:\n" + "\n".join(lines[-20:]))


def main():
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, "log.txt"), "w") as log:
        run("IK", IK, log)
        run("ID", ID, log)
        run("SO", SO, log)
    for f in ["subject01_walk_StaticOptimization_force.sto", "subject01_walk_StaticOptimization_controls.xml", "subject01_ik_marker_errors.sto"]:
        p = os.path.join(OUT, f)
        if os.path.exists(p):
            os.remove(p)
    for f in sorted(os.listdir(OUT)):
        print(f, os.path.getsize(os.path.join(OUT, f)))


if __name__ == "__main__":
    main()
