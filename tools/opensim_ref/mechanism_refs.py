#!/usr/bin/env python3
"""OpenSim 4.6 references for the exoskeleton vs end-effector comparison
(crates/sinew-rehab, tests/it/mechanism_golden.rs) on models/das3_simplified.osim
and motions/brunnstrom/flexion_extension.mot.

    target/release/sinew mechanism --model models/das3_simplified.osim \\
        --coordinates motions/brunnstrom/flexion_extension.mot --out /tmp/mech
    /work/osimvenv/bin/python tools/opensim_ref/mechanism_refs.py /tmp/mech/flexion_extension_mechanisms.csv

Writes into tests/data/mechanism/:

* ``links.json``: the two aluminium links as OpenSim's API sees them: from
  the humerus's (radius's) proximal joint centre (the joint's child frame in
  the body) to its distal one (the next joint's parent frame), mass
  2700 kg/m^3 x 1.445e-4 m^2 x length, centre of mass at mid-length,
  m L^2 / 12 about each axis;
* ``opensim46_ID_exo_links_6Hz.sto``: InverseDynamicsTool (6 Hz, muscles
  excluded) with those links as bodies welded to the humerus and radius —
  the exoskeleton's joint torques before folding the rhythm couplers;
* ``hand_force.mot`` and ``hand_force_loads.xml``: Sinew's end-effector hand
  force per frame (from the CSV given), applied at the hand's centre of mass
  (expressed in the hand), force in ground;
* ``opensim46_ID_hand_force_6Hz.sto``: ID of the passive arm with that force
  applied: the torques the end-effector leaves to the joints (tau - J^T F).
"""

import csv
import json
import os
import shutil
import sys
import tempfile

import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODEL = os.path.join(REPO, "models", "das3_simplified.osim")
MOTION = os.path.join(REPO, "motions", "brunnstrom", "flexion_extension.mot")
OUT = os.path.join(REPO, "tests", "data", "mechanism")
AREA_M2 = 1.445e-4
DENSITY = 2700.0


def vec(v):
    return [v.get(0), v.get(1), v.get(2)]


def links(model):
    out = []
    joints = model.getJointSet()
    for body in ("humerus", "radius"):
        prox = dist = None
        for i in range(joints.getSize()):
            j = joints.get(i)
            if j.getChildFrame().findBaseFrame().getName() == body:
                prox = vec(j.getChildFrame().findTransformInBaseFrame().p())
            if j.getParentFrame().findBaseFrame().getName() == body and dist is None:
                dist = vec(j.getParentFrame().findTransformInBaseFrame().p())
        length = sum((a - b) ** 2 for a, b in zip(prox, dist)) ** 0.5
        mass = DENSITY * AREA_M2 * length
        out.append({"body": body, "length_m": length, "mass_kg": mass,
                    "com_m": [(a + b) / 2 for a, b in zip(prox, dist)], "inertia_kgm2": mass * length ** 2 / 12.0})
    return out


def id_setup(model_file, out_file, loads=""):
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000">
    <InverseDynamicsTool name="mech">
        <model_file>{model_file}</model_file>
        <results_directory>results</results_directory>
        <coordinates_file>{MOTION}</coordinates_file>
        <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
        <time_range>0 5</time_range>
        <external_loads_file>{loads}</external_loads_file>
        <forces_to_exclude>Muscles</forces_to_exclude>
        <output_gen_force_file>{out_file}</output_gen_force_file>
    </InverseDynamicsTool>
</OpenSimDocument>
"""


def run_id(tmp, model_file, name, loads=""):
    setup = os.path.join(tmp, f"setup_{name}.xml")
    with open(setup, "w") as f:
        f.write(id_setup(model_file, f"{name}.sto", loads))
    cwd = os.getcwd()
    os.chdir(tmp)
    try:
        osim.InverseDynamicsTool(setup).run()
    finally:
        os.chdir(cwd)
    return os.path.join(tmp, "results", f"{name}.sto")


def main():
    sinew_csv = sys.argv[1]
    osim.Logger.setLevelString("error")
    os.makedirs(OUT, exist_ok=True)
    tmp = tempfile.mkdtemp()
    model = osim.Model(MODEL)
    model.initSystem()
    ls = links(model)
    with open(os.path.join(OUT, "links.json"), "w") as f:
        json.dump({"area_m2": AREA_M2, "density_kg_m3": DENSITY, "links": ls}, f, indent=1)
    # Exoskeleton: links welded to the segments.
    exo = osim.Model(MODEL)
    for l in ls:
        seg = exo.getBodySet().get(l["body"])
        i = l["inertia_kgm2"]
        b = osim.Body(f"exo_link_{l['body']}", l["mass_kg"], osim.Vec3(*l["com_m"]), osim.Inertia(i, i, i))
        exo.addBody(b)
        exo.addJoint(osim.WeldJoint(f"exo_weld_{l['body']}", seg, b))
    exo.finalizeConnections()
    exo_file = os.path.join(tmp, "das3_exo.osim")
    exo.printToXML(exo_file)
    shutil.copy(run_id(tmp, exo_file, "exo_links"), os.path.join(OUT, "opensim46_ID_exo_links_6Hz.sto"))
    # End-effector: Sinew's hand force applied at the hand's centre of mass.
    with open(sinew_csv) as f:
        rows = list(csv.DictReader(f))
    com = vec(model.getBodySet().get("hand").getMassCenter())
    mot = os.path.join(OUT, "hand_force.mot")
    with open(mot, "w") as f:
        f.write(f"hand_force\nversion=1\nnRows={len(rows)}\nnColumns=7\ninDegrees=no\nendheader\n")
        f.write("time\thand_force_vx\thand_force_vy\thand_force_vz\thand_force_px\thand_force_py\thand_force_pz\n")
        for r in rows:
            vals = [r["time_s"], r["hand_force_x_n"], r["hand_force_y_n"], r["hand_force_z_n"]] + [repr(c) for c in com]
            f.write("\t".join(vals) + "\n")
    loads = os.path.join(OUT, "hand_force_loads.xml")
    with open(loads, "w") as f:
        f.write(f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- Sinew's end-effector hand force on flexion_extension (tools/opensim_ref/mechanism_refs.py). -->
<OpenSimDocument Version="40000">
    <ExternalLoads name="hand_force">
        <objects>
            <ExternalForce name="hand_force">
                <applied_to_body>hand</applied_to_body>
                <force_expressed_in_body>ground</force_expressed_in_body>
                <point_expressed_in_body>hand</point_expressed_in_body>
                <force_identifier>hand_force_v</force_identifier>
                <point_identifier>hand_force_p</point_identifier>
                <data_source_name>hand_force</data_source_name>
            </ExternalForce>
        </objects>
        <datafile>hand_force.mot</datafile>
    </ExternalLoads>
</OpenSimDocument>
""")
    shutil.copy(run_id(tmp, MODEL, "hand_force", loads), os.path.join(OUT, "opensim46_ID_hand_force_6Hz.sto"))
    shutil.rmtree(tmp)
    print("links:", [(l["body"], round(l["mass_kg"], 6)) for l in ls])


if __name__ == "__main__":
    main()
