#!/usr/bin/env python3
"""OpenSim 4.6 AnalyzeTool references for Sinew's analyses: arm26 and
gait10dof18musc.

Writes ``tests/data/analyses/{arm26,gait10dof18musc}/`` (run from the
repository root)::

    /work/osimvenv/bin/python tools/opensim_ref/analyses_refs.py

Each case folder gets ``setup.xml`` (an AnalyzeTool setup whose paths point
at the copies already in ``tests/data/``, see ``tests/data/SOURCES.md``) and
``opensim-4.6/``: the files OpenSim 4.6's ``AnalyzeTool(setup).run()``
writes, run in its own process with the setup's folder as working directory
(as OpenSim's GUI and ``opensim-cmd`` do), ``output_precision`` 20.

* ``arm26``: model ``models/arm26/arm26.osim`` (6 Thelen2003Muscle, wrapping),
  IK ``id/arm26/arm26_InverseKinematics_os46.mot``, 6 Hz filter (as the SO
  run ``so/arm26/opensim46_force.sto`` it takes its forces from), 0.2-0.8 s,
  muscles at equilibrium:
  ``JointReaction`` (forces file, every 2nd row; shoulder and elbow on child
  and parent, in ground, child and parent), ``JointReactionStates`` (no
  forces file: the muscles' own forces), ``MuscleAnalysis`` (both
  coordinates), ``BodyKinematics`` in the bodies' frames, ``PointKinematics``
  (a hand point in ground and relative to the humerus), ``Kinematics``,
  ``ForceReporter``.
* ``gait10dof18musc``: model ``models/gait10dof18musc/subject01.osim``
  (18 Millard2012EquilibriumMuscle), reserves
  ``so/gait10dof18musc/gait10dof_Reserve_Actuators.xml``, GRF
  ``id/gait10dof18musc/subject01_walk_grf.xml``, IK
  ``id/gait10dof18musc/subject01_walk_IK_os46.mot``, 6 Hz, 0.6-1.2 s:
  ``JointReaction`` from ``so/gait10dof18musc/subject01_walk_StaticOptimization_force.sto``
  (hip, knee, ankle on child and parent), ``BodyKinematics``,
  ``PointKinematics``, ``Kinematics``, ``ForceReporter`` (with the external
  loads' columns) and ``MuscleAnalysis``, muscles at equilibrium.

It also writes ``timings.json`` per case (``tool.run()`` and whole-process
wall time, 3 repeats).
"""

import json
import os
import subprocess
import sys
import time

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(REPO, "tests", "data", "analyses")


def analysis(kind, name, body="", step=1, t0=0.0, t1=10.0):
    return f"""      <{kind} name="{name}">
        <on>true</on><start_time>{t0}</start_time><end_time>{t1}</end_time>
        <step_interval>{step}</step_interval><in_degrees>true</in_degrees>
{body}      </{kind}>
"""


def setup(name, model, coords, t0, t1, lowpass, analyses, loads="", force_sets="", equilibrium=True):
    return f"""<?xml version="1.0" encoding="UTF-8" ?>
<!-- Made by tools/opensim_ref/analyses_refs.py; OpenSim 4.6 ran it from this folder. -->
<OpenSimDocument Version="40000">
  <AnalyzeTool name="{name}">
    <model_file>{model}</model_file>
    <replace_force_set>false</replace_force_set>
    <force_set_files>{force_sets}</force_set_files>
    <results_directory>opensim-4.6</results_directory>
    <output_precision>20</output_precision>
    <initial_time>{t0}</initial_time>
    <final_time>{t1}</final_time>
    <solve_for_equilibrium_for_auxiliary_states>{"true" if equilibrium else "false"}</solve_for_equilibrium_for_auxiliary_states>
    <AnalysisSet name="Analyses">
      <objects>
{"".join(analyses)}      </objects>
      <groups />
    </AnalysisSet>
    <external_loads_file>{loads}</external_loads_file>
    <coordinates_file>{coords}</coordinates_file>
    <lowpass_cutoff_frequency_for_coordinates>{lowpass}</lowpass_cutoff_frequency_for_coordinates>
  </AnalyzeTool>
</OpenSimDocument>
"""


def arm26():
    jr = analysis("JointReaction", "JointReaction", step=2, body="""        <forces_file>../../so/arm26/opensim46_force.sto</forces_file>
        <joint_names> r_shoulder r_shoulder r_elbow r_elbow r_elbow</joint_names>
        <apply_on_bodies> child parent child parent child</apply_on_bodies>
        <express_in_frame> ground child ground parent child</express_in_frame>
""")
    jrs = analysis("JointReaction", "JointReactionStates", body="""        <forces_file />
        <joint_names> r_shoulder r_elbow</joint_names>
        <apply_on_bodies> child</apply_on_bodies>
        <express_in_frame> ground</express_in_frame>
""")
    ma = analysis("MuscleAnalysis", "MuscleAnalysis", body="""        <muscle_list> all</muscle_list>
        <moment_arm_coordinate_list> r_shoulder_elev r_elbow_flex</moment_arm_coordinate_list>
        <compute_moments>true</compute_moments>
""")
    bk = analysis("BodyKinematics", "BodyKinematics", body="""        <bodies> all</bodies>
        <express_results_in_body_local_frame>true</express_results_in_body_local_frame>
""")
    pk = analysis("PointKinematics", "PointKinematics", body="""        <body_name>r_ulna_radius_hand</body_name>
        <relative_to_body_name>r_humerus</relative_to_body_name>
        <point_name>hand</point_name>
        <point> 0.01 -0.28 0.05</point>
""")
    pkg = analysis("PointKinematics", "PointKinematicsGround", body="""        <body_name>r_ulna_radius_hand</body_name>
        <relative_to_body_name>none</relative_to_body_name>
        <point_name>hand</point_name>
        <point> 0.01 -0.28 0.05</point>
""")
    k = analysis("Kinematics", "Kinematics")
    fr = analysis("ForceReporter", "ForceReporter", body="        <include_constraint_forces>false</include_constraint_forces>\n")
    return setup("arm26", "../../models/arm26/arm26.osim", "../../id/arm26/arm26_InverseKinematics_os46.mot", 0.2, 0.8, 6, [jr, jrs, ma, bk, pk, pkg, k, fr])


def gait10():
    jr = analysis("JointReaction", "JointReaction", body="""        <forces_file>../../so/gait10dof18musc/subject01_walk_StaticOptimization_force.sto</forces_file>
        <joint_names> hip_r knee_r ankle_r hip_r knee_r ankle_r knee_l</joint_names>
        <apply_on_bodies> child child child parent parent parent child</apply_on_bodies>
        <express_in_frame> ground child child parent parent ground ground</express_in_frame>
""")
    ma = analysis("MuscleAnalysis", "MuscleAnalysis", step=3, body="""        <muscle_list> all</muscle_list>
        <moment_arm_coordinate_list> hip_flexion_r knee_angle_r ankle_angle_r</moment_arm_coordinate_list>
        <compute_moments>true</compute_moments>
""")
    bk = analysis("BodyKinematics", "BodyKinematics", body="""        <bodies> all</bodies>
        <express_results_in_body_local_frame>false</express_results_in_body_local_frame>
""")
    pk = analysis("PointKinematics", "PointKinematics", body="""        <body_name>toes_r</body_name>
        <relative_to_body_name>pelvis</relative_to_body_name>
        <point_name>toe</point_name>
        <point> 0.05 0.0 0.0</point>
""")
    k = analysis("Kinematics", "Kinematics")
    fr = analysis("ForceReporter", "ForceReporter", body="        <include_constraint_forces>false</include_constraint_forces>\n")
    return setup(
        "subject01_walk",
        "../../models/gait10dof18musc/subject01.osim",
        "../../id/gait10dof18musc/subject01_walk_IK_os46.mot",
        0.6,
        1.2,
        6,
        [jr, ma, bk, pk, k, fr],
        loads="../../id/gait10dof18musc/subject01_walk_grf.xml",
        force_sets="../../so/gait10dof18musc/gait10dof_Reserve_Actuators.xml",
    )


RUNNER = r"""
import json, sys, time
t0 = time.perf_counter()
import opensim as o
o.Logger.removeFileSink()
t1 = time.perf_counter()
tool = o.AnalyzeTool("setup.xml")
t2 = time.perf_counter()
ok = tool.run()
t3 = time.perf_counter()
print("OSIM_TIMING " + json.dumps({"ok": bool(ok), "import_s": t1 - t0, "construct_s": t2 - t1, "run_s": t3 - t2}))
"""


def run_case(folder, text, repeats=3):
    os.makedirs(os.path.join(folder, "opensim-4.6"), exist_ok=True)
    with open(os.path.join(folder, "setup.xml"), "w") as f:
        f.write(text)
    timings = []
    for i in range(1 + repeats):
        start = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", RUNNER], cwd=folder, capture_output=True, text=True)
        wall = time.perf_counter() - start
        if p.returncode != 0:
            print(p.stdout[-3000:], p.stderr[-3000:])
            raise SystemExit(f"AnalyzeTool failed in {folder}")
        line = [l for l in p.stdout.splitlines() if l.startswith("OSIM_TIMING ")][-1]
        t = json.loads(line[len("OSIM_TIMING "):])
        t["process_wall_s"] = wall
        timings.append(t)
        if i == 0:
            with open(os.path.join(folder, "opensim-4.6", "log.txt"), "w") as f:
                f.write(p.stdout + p.stderr)
    with open(os.path.join(folder, "timings.json"), "w") as f:
        json.dump({"opensim": "4.6", "runs": timings[1:]}, f, indent=1)
    print("wrote", folder, [round(t["run_s"], 3) for t in timings[1:]])


def main():
    run_case(os.path.join(OUT, "arm26"), arm26())
    run_case(os.path.join(OUT, "gait10dof18musc"), gait10())


if __name__ == "__main__":
    main()
