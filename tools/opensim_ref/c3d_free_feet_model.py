"""Build tests/data/c3d/qualisys_free_feet.osim: a test model for the
markers of tests/data/c3d/Qualisys.c3d (pyomeca/ezc3d, MIT).

Three rigid bodies, each on its own FreeJoint to ground, carrying the
markers of the file that are fixed on one segment:

* pelvis (66 kg): L_IAS, L_IPS, R_IPS, R_IAS;
* calcn_l, calcn_r (2 kg each): <side>_FCC, <side>_FM1, <side>_FM5.

Marker locations are the markers' positions in the first frame, in
OpenSim's Y-up frame (`sinew c3d convert --rotate x:-90`), relative to the
body's marker centroid; each body's frame is the ground's, placed at that
centroid, and the free joints' default translations put it there, so the
default pose reproduces the first frame. Masses sum to 70 kg (the plates'
single-stance peak, ~840 N, is ~1.2 body weights); centres of mass at the
body origins, inertias of a solid box of roughly the segment's size.

Usage (the converted markers as input):

    sinew c3d convert tests/data/c3d/Qualisys.c3d --out-dir /tmp/q --rotate x:-90
    /work/osimvenv/bin/python tools/opensim_ref/c3d_free_feet_model.py /tmp/q/Qualisys.trc \
        tests/data/c3d/qualisys_free_feet.osim
"""

import sys

import numpy as np
import opensim as osim

BODIES = {
    "pelvis": (66.0, [1.0, 0.9, 0.8], ["L_IAS", "L_IPS", "R_IPS", "R_IAS"]),
    "calcn_l": (2.0, [0.004, 0.01, 0.01], ["L_FCC", "L_FM1", "L_FM5"]),
    "calcn_r": (2.0, [0.004, 0.01, 0.01], ["R_FCC", "R_FM1", "R_FM5"]),
}


def first_frame(trc_path):
    """Marker name -> first-frame position, m (the TRC is in mm)."""
    lines = open(trc_path).read().split("\n")
    units = lines[2].split("\t")[4].strip()
    scale = {"mm": 1e-3, "m": 1.0}[units]
    names = [n for n in lines[3].split("\t")[2:] if n.strip()]
    data = next(l for l in lines[5:] if l.strip())
    row = [float(x) if x.strip() else float("nan") for x in data.split("\t")]
    return {n: np.array(row[2 + 3 * i : 5 + 3 * i]) * scale for i, n in enumerate(names)}


def main(trc_path, out_path):
    osim.Logger.removeFileSink()
    pos = first_frame(trc_path)
    model = osim.Model()
    model.setName("qualisys_free_feet")
    model.setGravity(osim.Vec3(0, -9.80665, 0))
    for name, (mass, inertia, markers) in BODIES.items():
        pts = np.array([pos[m] for m in markers])
        c = pts.mean(axis=0)
        body = osim.Body(name, mass, osim.Vec3(0), osim.Inertia(*inertia))
        model.addBody(body)
        joint = osim.FreeJoint(f"{name}_free", model.getGround(), body)
        suffix = ["rx", "ry", "rz", "tx", "ty", "tz"]
        for k in range(6):
            coord = joint.upd_coordinates(k)
            coord.setName(f"{name}_{suffix[k]}")
            if k >= 3:
                coord.setDefaultValue(float(c[k - 3]))
                coord.setRangeMin(-10.0)
                coord.setRangeMax(10.0)
        model.addJoint(joint)
        for m, p in zip(markers, pts):
            model.addMarker(osim.Marker(m, body, osim.Vec3(*(p - c))))
    model.finalizeConnections()
    model.initSystem()
    model.printToXML(out_path)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
