#!/usr/bin/env python3
"""OpenSim 4.6 IK -> ID -> SO references on two public models whose joints are
driven by CoordinateCouplerConstraints (tests/it/coupled_models_golden.rs):

* **Leg39** (opensim-models ``Models/Leg39/leg39.osim``, verbatim copy in
  ``tests/data/models/leg39/``): knee translations and the patella follow the
  knee angle through five SimmSpline couplers; 9 Thelen2003Muscle.
* **WristModel** (opensim-models ``Models/WristModel/wrist.osim``, verbatim copy
  in ``tests/data/models/wrist/``): the carpal bones follow wrist flexion and
  deviation through four couplers; 25 Schutte1993Muscle_Deprecated. The public
  model is massless (OpenSim's accelerations are NaN, so ID and SO are
  meaningless on it), so this script writes ``tests/data/wrist/wrist_mass.osim``:
  the same model with masses and inertias on the bones (values in ``WRIST_MASS``;
  a 0.3 kg metacarpal3 stands for hand plus a held object), 16 markers
  (``WRIST_MARKERS``), printed by OpenSim with its comments removed.

    /work/osimvenv/bin/python tools/opensim_ref/coupled_models_refs.py [--only leg39|wrist]

For each model, into ``tests/data/<case>/``:

* ``truth.mot``: a 1 s, 100 Hz smooth movement (degrees): every independent
  coordinate a sinusoid (``MOVE``: mean, amplitude in degrees or metres,
  frequency, phase), locked coordinates at their defaults, each dependent
  coordinate set from its coupler function, ``s f(q_indep)``;
* ``markers.trc``: the model's markers at those poses (OpenSim FK), in mm,
  plus Gaussian noise (SD 1 mm per axis, seed per case);
* ``setup_IK.xml`` + ``opensim46_IK.mot``: InverseKinematicsTool, every marker
  weight 1, constraint weight infinite, accuracy 1e-10 (run to convergence);
* ``setup_ID.xml`` + ``opensim46_ID.sto``: InverseDynamicsTool on
  ``opensim46_IK.mot`` (6 Hz low-pass, muscles excluded);
* ``reserves.xml``: CoordinateActuators (``RESERVES``) for the SO;
* ``setup_SO.xml`` + ``opensim46_SO_{activation,force}.sto``: AnalyzeTool +
  StaticOptimization on ``opensim46_IK.mot`` (6 Hz low-pass, activation
  exponent 2, muscle physiology on, IPOPT convergence 1e-8), with the
  reserves; ``setup_SO_unfiltered.xml`` + ``opensim46_SO_unfiltered_*.sto``:
  the same without the low-pass filter; Leg39 only:
  ``setup_SO_path_actuator.xml`` + ``opensim46_SO_path_actuator_*.sto``,
  unfiltered, with ``path_actuator.xml`` (the reserves plus a PathActuator
  across the knee, ``PATH_ACTUATOR``). IPOPT fails at a few frames whatever
  the tolerance ("OPTIMIZATION FAILED ... could not find a solution at
  time = t"; OpenSim then writes the failed iterate): each SO run goes
  through a subprocess whose log is parsed, and the times of those frames
  are written to ``opensim46_SO*_failed.txt`` (one per line) for the test
  to leave out.
"""

import argparse
import math
import os
import random
import re
import shutil
import subprocess
import sys

import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
RATE = 100.0
N = 101

CASES = {
    "leg39": {
        "model": "tests/data/models/leg39/leg39.osim",
        "seed": 3901,
        # coordinate -> (mean, amplitude, frequency Hz, phase rad); degrees or metres.
        "move": {
            "pelvis_tx": (0.0, 0.05, 1.0, 0.0),
            "pelvis_ty": (0.0, 0.02, 2.0, 0.4),
            "pelvis_tz": (0.0, 0.01, 1.0, 1.1),
            "hip_angle_r": (5.0, 25.0, 1.0, 0.0),
            "knee_angle_r": (-40.0, 35.0, 1.0, -0.9),
            "ankle_angle_r": (0.0, 15.0, 1.0, 0.6),
        },
        # name, coordinate, optimal force.
        "reserves": [("FX", "pelvis_tx", 100.0), ("FY", "pelvis_ty", 100.0), ("FZ", "pelvis_tz", 100.0),
                     ("hip_r_reserve", "hip_angle_r", 1.0), ("knee_r_reserve", "knee_angle_r", 1.0),
                     ("ankle_r_reserve", "ankle_angle_r", 1.0)],
    },
    "wrist": {
        "model": "tests/data/wrist/wrist_mass.osim",
        "seed": 2501,
        "move": {
            "elbow_flexion": (60.0, 20.0, 1.0, 0.0),
            "pro_sup": (0.0, 20.0, 1.0, 0.5),
            "MCP2_lateral": (0.0, 8.0, 1.0, 1.5),
            "MCP2_flex": (30.0, 20.0, 1.0, 2.0),
            "PIP_flex": (30.0, 20.0, 1.0, 2.5),
            "DIP_flex": (20.0, 15.0, 1.0, 3.0),
            "thumb_abd": (-15.0, 10.0, 1.0, 3.5),
            "thumb_flex": (20.0, 15.0, 1.0, 4.0),
            "deviation": (5.0, 15.0, 1.0, 2.0),
            "flexion": (0.0, 45.0, 1.0, 1.0),
        },
        "reserves": [(f"reserve_{c}", c, 1.0) for c in
                     ["elbow_flexion", "pro_sup", "MCP2_lateral", "MCP2_flex", "PIP_flex", "DIP_flex",
                      "thumb_abd", "thumb_flex", "deviation", "flexion"]],
    },
}

# body -> (mass kg, mass centre in the body frame m, radius of gyration m).
WRIST_MASS = {
    "ulna": (0.5, (0.0, -0.10, 0.0), 0.03),
    "radius": (0.5, (0.0, -0.12, 0.0), 0.03),
    "scaphoid": (0.01, (0.0, 0.0, 0.0), 0.006),
    "lunate": (0.01, (0.0, 0.0, 0.0), 0.006),
    "trapezium": (0.01, (0.0, 0.0, 0.0), 0.006),
    "trapezoid": (0.01, (0.0, 0.0, 0.0), 0.006),
    "capitate": (0.01, (0.0, 0.0, 0.0), 0.006),
    "pisiform": (0.01, (0.0, 0.0, 0.0), 0.006),
    "triquetrum": (0.01, (0.0, 0.0, 0.0), 0.006),
    "hamate": (0.01, (0.0, 0.0, 0.0), 0.006),
    "metacarpal2": (0.02, (0.0, -0.033, 0.0), 0.01),
    "Iphalanx1": (0.01, (0.0, -0.024, 0.0), 0.008),
    "Iphalanx2": (0.008, (0.0, -0.016, 0.0), 0.006),
    "Iphalanx3": (0.005, (0.0, -0.01, 0.0), 0.005),
    "metacarpal3": (0.3, (0.0, -0.05, 0.01), 0.03),
    "midfinger": (0.03, (0.0, -0.09, 0.0), 0.015),
    "metacarpal4": (0.02, (0.0, -0.03, 0.0), 0.01),
    "ringfinger": (0.03, (0.0, -0.085, 0.0), 0.015),
    "metacarpal5": (0.02, (0.0, -0.03, 0.0), 0.01),
    "littlefinger": (0.02, (0.0, -0.07, 0.0), 0.012),
    "thumb": (0.04, (0.01, -0.03, 0.01), 0.012),
    "imagine": (0.005, (0.0, 0.0, 0.0), 0.01),
}

# name -> (body, location in the body frame m).
WRIST_MARKERS = {
    "ulna_prox": ("ulna", (-0.02, -0.03, 0.0)),
    "ulna_dist": ("ulna", (-0.02, -0.22, 0.0)),
    "radius_prox": ("radius", (0.02, -0.05, 0.01)),
    "radius_dist": ("radius", (0.03, -0.20, 0.02)),
    "radius_back": ("radius", (0.0, -0.15, -0.03)),
    "mc2_base": ("metacarpal2", (0.01, -0.005, 0.01)),
    "mc2_head": ("metacarpal2", (0.015, -0.06, 0.02)),
    "mc3_head": ("metacarpal3", (0.0, -0.065, 0.01)),
    "mc5_head": ("metacarpal5", (-0.01, -0.055, -0.02)),
    "hand_back": ("metacarpal3", (-0.015, -0.03, 0.0)),
    "ph1": ("Iphalanx1", (0.005, -0.02, 0.005)),
    "ph2": ("Iphalanx2", (0.005, -0.015, 0.005)),
    "ph3": ("Iphalanx3", (0.004, -0.012, 0.004)),
    "ph1_side": ("Iphalanx1", (0.0, -0.025, -0.008)),
    "thumb_tip": ("thumb", (0.02, -0.05, 0.02)),
    "thumb_side": ("thumb", (0.0, -0.03, 0.015)),
}

IK_SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<!-- IK on {model_name} (tools/opensim_ref/coupled_models_refs.py). -->
<OpenSimDocument Version="40000">
    <InverseKinematicsTool name="{case}">
        <model_file>{model}</model_file>
        <constraint_weight>Inf</constraint_weight>
        <accuracy>1e-10</accuracy>
        <IKTaskSet><objects>
{tasks}
        </objects></IKTaskSet>
        <marker_file>markers.trc</marker_file>
        <time_range>0 1</time_range>
        <output_motion_file>opensim46_IK.mot</output_motion_file>
        <report_errors>false</report_errors>
        <results_directory>out</results_directory>
    </InverseKinematicsTool>
</OpenSimDocument>
"""

ID_SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<!-- ID on {model_name} of OpenSim's IK output (tools/opensim_ref/coupled_models_refs.py). -->
<OpenSimDocument Version="40000">
    <InverseDynamicsTool name="{case}">
        <model_file>{model}</model_file>
        <results_directory>out</results_directory>
        <coordinates_file>opensim46_IK.mot</coordinates_file>
        <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
        <time_range>0 1</time_range>
        <forces_to_exclude>Muscles</forces_to_exclude>
        <output_gen_force_file>opensim46_ID.sto</output_gen_force_file>
    </InverseDynamicsTool>
</OpenSimDocument>
"""

SO_SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<!-- SO on {model_name} of OpenSim's IK output (tools/opensim_ref/coupled_models_refs.py). -->
<OpenSimDocument Version="40000">
    <AnalyzeTool name="{case}">
        <model_file>{model}</model_file>
        <replace_force_set>false</replace_force_set>
        <force_set_files>reserves.xml</force_set_files>
        <results_directory>out</results_directory>
        <initial_time>0</initial_time>
        <final_time>1</final_time>
        <AnalysisSet><objects>
            <StaticOptimization name="StaticOptimization">
                <step_interval>1</step_interval>
                <use_model_force_set>true</use_model_force_set>
                <activation_exponent>2</activation_exponent>
                <use_muscle_physiology>true</use_muscle_physiology>
                <optimizer_convergence_criterion>1e-08</optimizer_convergence_criterion>
                <optimizer_max_iterations>1000</optimizer_max_iterations>
            </StaticOptimization>
        </objects></AnalysisSet>
        <external_loads_file></external_loads_file>
        <coordinates_file>opensim46_IK.mot</coordinates_file>
        <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
    </AnalyzeTool>
</OpenSimDocument>
"""


def write_wrist_mass_model(out_path):
    """The public wrist model with masses and markers (see the module docs)."""
    m = osim.Model(os.path.join(REPO, "tests", "data", "models", "wrist", "wrist.osim"))
    bs = m.getBodySet()
    for name, (mass, com, r) in WRIST_MASS.items():
        b = bs.get(name)
        b.setMass(mass)
        b.setMassCenter(osim.Vec3(*com))
        i = mass * r * r
        b.setInertia(osim.Inertia(i, i, i, 0.0, 0.0, 0.0))
    for name, (body, loc) in WRIST_MARKERS.items():
        m.addMarker(osim.Marker(name, bs.get(body), osim.Vec3(*loc)))
    m.setName("Wrist_Model_with_mass")
    m.finalizeConnections()
    tmp = out_path + ".tmp"
    m.printToXML(tmp)
    with open(tmp) as f:
        text = f.read()
    os.remove(tmp)
    text = re.sub(r"[ \t]*<!--.*?-->\n", "", text, flags=re.S)
    head = ("<!-- Derived from opensim-models Models/WristModel/wrist.osim (Gonzalez, Buchanan & Delp 1997; CC BY 3.0):\n"
            "     masses, inertias and markers added by tools/opensim_ref/coupled_models_refs.py. -->\n")
    text = text.replace("?>\n", "?>\n" + head, 1)
    with open(out_path, "w") as f:
        f.write(text)


def couplers(model):
    out = []
    cs = model.getConstraintSet()
    for i in range(cs.getSize()):
        c = osim.CoordinateCouplerConstraint.safeDownCast(cs.get(i))
        if c is None or not c.get_isEnforced():
            continue
        ind = c.getIndependentCoordinateNames().get(0)
        out.append((c.getDependentCoordinateName(), ind, c.getFunction(), osim.PropertyHelper.getValueDouble(c.getPropertyByName("scale_factor"))))
    return out


def truth_motion(model, state, move):
    cs = model.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    cpl = couplers(model)
    times, rows = [], []
    for k in range(N):
        t = k / RATE
        vals = {}
        for n in names:
            c = cs.get(n)
            if n in move:
                mean, amp, fr, ph = move[n]
                v = mean + amp * math.sin(2 * math.pi * fr * t + ph)
                vals[n] = math.radians(v) if c.getMotionType() == 1 else v
            else:
                vals[n] = c.getDefaultValue()
        for dep, ind, f, s in cpl:
            vals[dep] = s * f.calcValue(osim.Vector(1, vals[ind]))
        times.append(t)
        rows.append([vals[n] for n in names])
    return names, times, rows


def write_mot(path, names, types, times, rows):
    with open(path, "w") as f:
        f.write(f"truth\nversion=1\nnRows={len(times)}\nnColumns={len(names) + 1}\ninDegrees=yes\nendheader\n")
        f.write("\t".join(["time"] + names) + "\n")
        for t, r in zip(times, rows):
            vals = [math.degrees(v) if ty == 1 else v for v, ty in zip(r, types)]
            f.write("\t".join(repr(v) for v in [t] + vals) + "\n")


def marker_rows(model, state, names, rows):
    cs = model.getCoordinateSet()
    ms = model.getMarkerSet()
    out = []
    for r in rows:
        for n, v in zip(names, r):
            cs.get(n).setValue(state, v, False)
        model.realizePosition(state)
        out.append([[ms.get(i).getLocationInGround(state).get(j) for j in range(3)] for i in range(ms.getSize())])
    return [ms.get(i).getName() for i in range(ms.getSize())], out


def write_trc(path, mnames, times, rows):
    with open(path, "w") as f:
        f.write(f"PathFileType\t4\t(X/Y/Z)\t{os.path.basename(path)}\n")
        f.write("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n")
        f.write(f"{RATE:g}\t{RATE:g}\t{len(times)}\t{len(mnames)}\tmm\t{RATE:g}\t1\t{len(times)}\n")
        f.write("Frame#\tTime\t" + "\t\t\t".join(mnames) + "\n")
        f.write("\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(mnames))) + "\n\n")
        for k, (t, ps) in enumerate(zip(times, rows)):
            vals = []
            for p in ps:
                vals += [f"{1000.0 * p[j]:.10f}" for j in range(3)]
            f.write(f"{k + 1}\t{t!r}\t" + "\t".join(vals) + "\n")


def write_reserves(path, reserves):
    with open(path, "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n')
        f.write("<!-- Reserve actuators for the SO reference (tools/opensim_ref/coupled_models_refs.py). -->\n")
        f.write('<OpenSimDocument Version="40000">\n    <ForceSet name="reserves">\n        <objects>\n')
        for name, coord, fopt in reserves:
            f.write(f'            <CoordinateActuator name="{name}">\n'
                    f"                <coordinate>{coord}</coordinate>\n"
                    f"                <optimal_force>{fopt:g}</optimal_force>\n"
                    f"                <min_control>-Inf</min_control>\n"
                    f"                <max_control>Inf</max_control>\n"
                    f"            </CoordinateActuator>\n")
        f.write("        </objects>\n        <groups/>\n    </ForceSet>\n</OpenSimDocument>\n")


# Leg39 only: a PathActuator across the knee (knee-extension assist), for
# SO with a path actuator: (name, [(body, location)], optimal force).
PATH_ACTUATOR = ("knee_assist", [("femur_r", (0.035, -0.3, 0.0)), ("tibia_r", (0.04, -0.06, 0.0))], 50.0)


def write_path_actuator_set(path, reserves):
    name, points, fopt = PATH_ACTUATOR
    pts = "".join(f'                                <PathPoint name="{name}-P{k + 1}">\n'
                  f"                                    <socket_parent_frame>/bodyset/{body}</socket_parent_frame>\n"
                  f"                                    <location>{loc[0]!r} {loc[1]!r} {loc[2]!r}</location>\n"
                  f"                                </PathPoint>\n" for k, (body, loc) in enumerate(points))
    write_reserves(path, reserves)
    with open(path) as f:
        text = f.read()
    actuator = (f'            <PathActuator name="{name}">\n'
                f"                <min_control>-Inf</min_control>\n"
                f"                <max_control>Inf</max_control>\n"
                f'                <GeometryPath name="geometrypath">\n'
                f"                    <PathPointSet>\n                        <objects>\n{pts}"
                f"                        </objects>\n                    </PathPointSet>\n"
                f"                </GeometryPath>\n"
                f"                <optimal_force>{fopt:g}</optimal_force>\n"
                f"            </PathActuator>\n")
    text = text.replace("        </objects>\n        <groups/>", actuator + "        </objects>\n        <groups/>")
    with open(path, "w") as f:
        f.write(text)


def run_so_logging_failures(setup, failed_out):
    """AnalyzeTool on `setup` in a subprocess (to read OpenSim's log), writing
    the times of the frames where IPOPT failed to `failed_out`."""
    code = ("import opensim as osim\nosim.Logger.setLevelString('warn')\n"
            "osim.Logger.removeFileSink()\n"
            f"osim.AnalyzeTool({setup!r}).run()\n")
    log = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    times = re.findall(r"could not find a solution at time = ([0-9eE.+-]+)", log.stdout + log.stderr)
    with open(failed_out, "w") as f:
        f.write("".join(f"{t.rstrip('.')}\n" for t in times))
    print(setup, "IPOPT failed at", times)


def run_case(case):
    cfg = CASES[case]
    out = os.path.join(REPO, "tests", "data", case)
    os.makedirs(out, exist_ok=True)
    if case == "wrist":
        write_wrist_mass_model(os.path.join(out, "wrist_mass.osim"))
    model_path = os.path.join(REPO, cfg["model"])
    model_rel = os.path.relpath(model_path, out)
    m = osim.Model(model_path)
    s = m.initSystem()
    names, times, rows = truth_motion(m, s, cfg["move"])
    cs = m.getCoordinateSet()
    types = [cs.get(n).getMotionType() for n in names]
    write_mot(os.path.join(out, "truth.mot"), names, types, times, rows)
    mnames, mrows = marker_rows(m, s, names, rows)
    rng = random.Random(cfg["seed"])
    noisy = [[[v + rng.gauss(0.0, 0.001) for v in p] for p in ps] for ps in mrows]
    write_trc(os.path.join(out, "markers.trc"), mnames, times, noisy)
    write_reserves(os.path.join(out, "reserves.xml"), cfg["reserves"])
    tasks = "\n".join(f'            <IKMarkerTask name="{n}"><apply>true</apply><weight>1</weight></IKMarkerTask>' for n in mnames)
    fill = {"model_name": os.path.basename(model_path), "case": case, "model": model_rel}
    with open(os.path.join(out, "setup_IK.xml"), "w") as f:
        f.write(IK_SETUP.format(tasks=tasks, **fill))
    with open(os.path.join(out, "setup_ID.xml"), "w") as f:
        f.write(ID_SETUP.format(**fill))
    with open(os.path.join(out, "setup_SO.xml"), "w") as f:
        f.write(SO_SETUP.format(**fill))
    with open(os.path.join(out, "setup_SO_unfiltered.xml"), "w") as f:
        f.write(SO_SETUP.format(**fill).replace(">6</lowpass", ">-1</lowpass").replace("of OpenSim's IK output", "of OpenSim's IK output, unfiltered,"))
    so_tags = ["", "_unfiltered"]
    if case == "leg39":
        write_path_actuator_set(os.path.join(out, "path_actuator.xml"), cfg["reserves"])
        with open(os.path.join(out, "setup_SO_path_actuator.xml"), "w") as f:
            f.write(SO_SETUP.format(**fill).replace(">6</lowpass", ">-1</lowpass").replace("reserves.xml", "path_actuator.xml")
                    .replace("of OpenSim's IK output", "of OpenSim's IK output, unfiltered, with a PathActuator,"))
        so_tags.append("_path_actuator")
    cwd = os.getcwd()
    os.chdir(out)
    try:
        osim.InverseKinematicsTool("setup_IK.xml").run()
        osim.InverseDynamicsTool("setup_ID.xml").run()
        shutil.move(os.path.join("out", "opensim46_ID.sto"), "opensim46_ID.sto")
        for tag in so_tags:
            run_so_logging_failures(f"setup_SO{tag}.xml", f"opensim46_SO{tag}_failed.txt")
            shutil.move(os.path.join("out", f"{case}_StaticOptimization_activation.sto"), f"opensim46_SO{tag}_activation.sto")
            shutil.move(os.path.join("out", f"{case}_StaticOptimization_force.sto"), f"opensim46_SO{tag}_force.sto")
        shutil.rmtree("out")
    finally:
        os.chdir(cwd)
    print("wrote", out)


def main():
    osim.Logger.setLevelString("error")
    try:
        osim.Logger.removeFileSink()
    except Exception:
        pass
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", choices=sorted(CASES))
    a = ap.parse_args()
    for case in CASES:
        if a.only in (None, case):
            run_case(case)


if __name__ == "__main__":
    main()
