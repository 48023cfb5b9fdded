"""Extract the bone frames, AC point, shoulder-girdle inertias and muscle
attachment points that `make_das3_simplified.py` uses, from two published
OpenSim models (run once with OpenSim 4.6; the output JSON is committed):

* ThoracoscapularShoulderModel.osim (Seth, Dong, Matias & Delp 2019,
  Front. Neurorobot. 13:90; opensim-core, Apache-2.0): thorax, clavicle,
  scapula, humerus, ulna, radius, hand frames; shoulder muscle paths.
* arm26.osim (Holzbaur, Murray & Delp 2005, Ann. Biomed. Eng. 33:829;
  opensim-models, CC BY 3.0): elbow muscle paths.

Bone poses are read with the glenohumeral, elbow and forearm coordinates at
zero and the shoulder girdle at the model's default pose, and expressed in
the thorax frame. Moving path points are frozen at that pose. The wrap
objects of the thorax, scapula and humerus (in their body frames) and each
shoulder muscle's path wraps are read from the model file's XML.

Usage: python extract_geometry.py THORACOSCAPULAR.osim ARM26.osim OUT.json
"""
import json
import sys
import xml.etree.ElementTree as ET

import opensim as osim


def vec(v):
    return [v.get(i) for i in range(3)]


def mat(r):
    return [[r.get(i, j) for j in range(3)] for i in range(3)]


def main(ts_path, arm_path, out_path):
    m = osim.Model(ts_path)
    s = m.initSystem()
    for c in ["plane_elv", "shoulder_elv", "axial_rot", "elbow_flexion", "pro_sup"]:
        m.getCoordinateSet().get(c).setValue(s, 0.0)
    m.realizePosition(s)
    th = m.getBodySet().get("thorax")
    out = {"bodies": {}, "muscles": {}, "ac": {}}
    for i in range(m.getBodySet().getSize()):
        b = m.getBodySet().get(i)
        t = b.findTransformBetween(s, th)
        ine = b.getInertia()
        out["bodies"][b.getName()] = {
            "p_in_thorax": vec(t.p()),
            "r_in_thorax": mat(t.R()),
            "mass_kg": b.getMass(),
            "com_m": vec(b.getMassCenter()),
            "inertia_moments": vec(ine.getMoments()),
            "inertia_products": vec(ine.getProducts()),
        }
    ac = osim.PointConstraint.safeDownCast(m.getConstraintSet().get("AC"))
    out["ac"] = {
        "body1": ac.getSocket("body_1").getConnecteeAsObject().getName(), "p1": vec(ac.get_location_body_1()),
        "body2": ac.getSocket("body_2").getConnecteeAsObject().getName(), "p2": vec(ac.get_location_body_2()),
    }
    for src, model, state in [("thoracoscapular", m, s)]:
        ms = model.getMuscles()
        for i in range(ms.getSize()):
            mu = ms.get(i)
            pps = mu.getGeometryPath().getPathPointSet()
            pts = [[pps.get(j).getBodyName(), vec(pps.get(j).getLocation(state))] for j in range(pps.getSize())]
            out["muscles"][mu.getName()] = {"source": src, "points": pts, "length_m": mu.getLength(state)}
    a = osim.Model(arm_path)
    sa = a.initSystem()
    ja = a.getJointSet()
    out["arm26"] = {
        "shoulder_in_base": vec(ja.get("r_shoulder").get_frames(0).get_translation()),
        "elbow_in_humerus": vec(ja.get("r_elbow").get_frames(0).get_translation()),
        "muscles": {},
    }
    ms = a.getMuscles()
    for i in range(ms.getSize()):
        mu = ms.get(i)
        pps = mu.getGeometryPath().getPathPointSet()
        pts = []
        for j in range(pps.getSize()):
            pp = pps.get(j)
            if osim.ConditionalPathPoint.safeDownCast(pp) is not None:
                continue  # elbow-angle-dependent via points: left out
            pts.append([pp.getBodyName(), vec(pp.getLocation(sa))])
        out["arm26"]["muscles"][mu.getName()] = pts
    root = ET.parse(ts_path).getroot()
    out["wraps"] = {}
    for b in root.iter("Body"):
        objs = b.find("WrapObjectSet/objects")
        if b.get("name") not in ("thorax", "scapula", "humerus") or objs is None:
            continue
        lst = []
        for o in objs:
            w = {"type": o.tag, "name": o.get("name")}
            for k in ["active", "xyz_body_rotation", "translation", "quadrant", "dimensions", "radius", "length"]:
                e = o.find(k)
                if e is not None:
                    w[k] = " ".join(e.text.split())
            lst.append(w)
        out["wraps"][b.get("name")] = lst
    for mu in root.iter():
        if mu.get("name") in out["muscles"] and mu.find("GeometryPath/PathWrapSet/objects") is not None:
            out["muscles"][mu.get("name")]["wraps"] = [
                [pw.find("wrap_object").text.strip(), pw.find("method").text.strip(), " ".join(pw.find("range").text.split())]
                for pw in mu.find("GeometryPath/PathWrapSet/objects")
            ]
    with open(out_path, "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    main(*sys.argv[1:4])
