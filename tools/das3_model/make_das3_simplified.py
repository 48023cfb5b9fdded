#!/usr/bin/env python3
"""Generate models/das3_simplified.osim (OpenSim 4.0 format) and its
muscle-group and reserve-actuator files.

Plain Python 3 (no OpenSim needed): reads the bone frames and attachment
points extracted once by `extract_geometry.py` (committed as
`source_geometry.json` beside this file) and writes

* models/das3_simplified.osim
* models/das3_simplified_groups.toml   (study-file [muscle_groups] format)
* models/das3_simplified_reserves.xml  (CoordinateActuator force set for SO)

Usage: python3 tools/das3_model/make_das3_simplified.py [REPO_ROOT]

The model (see models/README.md for the sources):

* thorax welded to ground;
* clavicle (sternoclavicular joint, `clav_elev`) and scapula
  (acromioclavicular joint, `scap_uprot`) follow the glenohumeral
  elevation through CoordinateCouplerConstraints:
  scapular upward rotation relative to the thorax = 0.5 x glenohumeral
  elevation (the 2:1 glenohumeral:scapulothoracic rhythm of Inman,
  Saunders & Abbott 1944), of which the clavicle contributes
  0.1 x glenohumeral elevation (about 12 deg at 120 deg, within the
  11-15 deg maximum clavicular elevation measured by Ludewig et al. 2004,
  JOSPT 34:140) and the acromioclavicular joint the remaining 0.4;
* glenohumeral `plane_elv` (about the vertical), `shoulder_elv` (about
  the rotated anterior axis: abduction at plane 0, flexion at plane
  90 deg), `axial_rot` (about the humeral long axis);
* `elbow_flexion`, `pro_sup` (about the elbow-to-wrist axis),
  `wrist_flex`, `wrist_dev`;
* segment masses, centres of mass and radii of gyration of the upper arm,
  forearm and hand from de Leva (1996) Table 4 (male) for 1.75 m / 75 kg
  (the numbers transcribed in crates/sinew-exo/src/anthropometry.rs); the
  forearm segment is split equally between ulna and radius;
  thorax, clavicle and scapula inertias from the thoracoscapular model;
* 23 Thelen2003Muscle elements: 12 glenohumeral muscles with F0, l0,
  lTs, pennation from the thoracoscapular shoulder model (Seth et al.
  2019), 6 elbow muscles from arm26 (Holzbaur et al. 2005), 5 wrist
  muscles from the OpenSim wrist model (Gonzalez, Buchanan & Delp 1997).
  Attachment points: shoulder and elbow muscles from those models (bone
  frames kept; the shoulder muscles keep their wrap objects -- thorax
  ellipsoid, scapular cylinders and ellipsoid, humeral-head spheres and
  ellipsoid, copied in their body frames; the elbow muscles' conditional
  points and wraps are left out); wrist
  muscles on simple points written here (epicondyle -> distal forearm ->
  metacarpal base).

Joint frames: at q = 0 every joint frame is parallel to the thorax frame
(x anterior, y up, z right/lateral). Bones sit in their thoracoscapular
model pose with its glenohumeral, elbow and forearm angles at zero, the
whole arm then turned about the glenohumeral centre so that the humeral
shaft (glenohumeral centre -> elbow centre) is vertical.
"""
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

STATURE_M = 1.75
BODY_MASS_KG = 75.0
# de Leva (1996) Table 4, male: (length mm, mass %, CoM % from proximal,
# r_sag %, r_trans %, r_long %); reference stature 1741 mm.
DE_LEVA_REF_STATURE_MM = 1741.0
DE_LEVA = {
    "upper_arm": (281.7, 2.71, 57.72, 28.5, 26.9, 15.8),
    "forearm": (268.9, 1.62, 45.74, 27.6, 26.5, 12.1),
    "hand": (86.2, 0.61, 79.00, 62.8, 51.3, 40.1),
}

# Glenohumeral axial-rotation axis, written in the joint frame: the
# rotation3 axis of the thoracoscapular model's GlenoHumeral joint (an
# axis along the humeral shaft, tilted ~6 deg as in Holzbaur et al. 2005;
# OpenSim also rejects a rotation3 exactly collinear with rotation1).
AXIAL_ROT_AXIS = [-0.0846, 0.9947, -0.0584]

# Scapulohumeral rhythm (see module docs).
CLAV_ELEV_PER_GH = 0.1
AC_UPROT_PER_GH = 0.4

# Glenohumeral muscles: name in the thoracoscapular model -> name here.
SHOULDER_MUSCLES = [
    ("DeltoideusClavicle_A", "DELT_ant"),
    ("DeltoideusScapula_M", "DELT_mid"),
    ("DeltoideusScapula_P", "DELT_post"),
    ("PectoralisMajorClavicle_S", "PECM_clav"),
    ("PectoralisMajorThorax_M", "PECM_stern"),
    ("LatissimusDorsi_M", "LAT"),
    ("TeresMajor", "TMAJ"),
    ("Infraspinatus_S", "INFSP"),
    ("TeresMinor", "TMIN"),
    ("Subscapularis_M", "SUBSC"),
    ("Supraspinatus_A", "SUPSP"),
    ("Coracobrachialis", "CORB"),
]
# (max isometric force N, optimal fibre length m, tendon slack length m,
# pennation rad) as in ThoracoscapularShoulderModel.osim (Seth et al. 2019).
SHOULDER_PARAMS = {
    "DeltoideusClavicle_A": (707.70, 0.0940, 0.0880, 0.0873),
    "DeltoideusScapula_M": (2597.80, 0.0748, 0.0640, 0.0873),
    "DeltoideusScapula_P": (1324.40, 0.0949, 0.0760, 0.0873),
    "PectoralisMajorClavicle_S": (408.80, 0.1091, 0.0140, 0.0),
    "PectoralisMajorThorax_M": (683.20, 0.1500, 0.0260, 0.0),
    "LatissimusDorsi_M": (315.00, 0.2656, 0.0945, 0.0),
    "TeresMajor": (851.20, 0.1410, 0.0060, 0.0),
    "Infraspinatus_S": (967.40, 0.0698, 0.0500, 0.0),
    "TeresMinor": (695.80, 0.0550, 0.0510, 0.0),
    "Subscapularis_M": (609.00, 0.0744, 0.0550, 0.0873),
    "Supraspinatus_A": (543.20, 0.0554, 0.0310, 0.0),
    "Coracobrachialis": (648.20, 0.0683, 0.1040, 0.0),
}
# Elbow muscles as in arm26.osim (Holzbaur et al. 2005).
ELBOW_PARAMS = {
    "TRIlong": (798.52, 0.1340, 0.1430, 0.2094),
    "TRIlat": (624.30, 0.1138, 0.0980, 0.1571),
    "TRImed": (624.30, 0.1138, 0.0908, 0.1571),
    "BIClong": (624.30, 0.1157, 0.2723, 0.0),
    "BICshort": (435.56, 0.1321, 0.1923, 0.0),
    "BRA": (987.26, 0.0858, 0.0535, 0.0),
}
# Wrist muscles as in the OpenSim wrist model (Gonzalez et al. 1997).
WRIST_PARAMS = {
    "FCR": (59.70, 0.0628, 0.2185, 0.0541),
    "FCU": (102.60, 0.0509, 0.2420, 0.2112),
    "ECRL": (65.70, 0.0936, 0.2026, 0.0436),
    "ECRB": (122.90, 0.0585, 0.2205, 0.1553),
    "ECU": (117.00, 0.0622, 0.2310, 0.0611),
}
# Wrist-muscle points (m) in the thorax-parallel joint frames at q = 0,
# relative to the elbow centre E (humerus) or the wrist centre W (radius,
# ulna, hand): x anterior, y up, z lateral. Written for this model:
# flexors from the medial epicondyle, extensors from the lateral
# epicondyle / supracondylar ridge, via a point on the distal forearm, to
# the base of the metacarpal they insert on.
WRIST_POINTS = {
    "FCR": [("humerus", "E", (0.005, 0.0, -0.035)), ("radius", "W", (0.012, 0.025, 0.008)), ("hand", "W", (0.010, -0.030, 0.010))],
    "FCU": [("humerus", "E", (0.000, 0.0, -0.040)), ("ulna", "W", (0.010, 0.025, -0.015)), ("hand", "W", (0.010, -0.020, -0.020))],
    "ECRL": [("humerus", "E", (-0.005, 0.040, 0.030)), ("radius", "W", (-0.010, 0.025, 0.015)), ("hand", "W", (-0.010, -0.030, 0.012))],
    "ECRB": [("humerus", "E", (-0.005, 0.0, 0.030)), ("radius", "W", (-0.012, 0.025, 0.008)), ("hand", "W", (-0.010, -0.030, 0.000))],
    "ECU": [("humerus", "E", (-0.010, 0.0, 0.030)), ("ulna", "W", (-0.010, 0.025, -0.015)), ("hand", "W", (-0.008, -0.025, -0.020))],
}
# Markers (m) in the thorax-parallel frames at q = 0 relative to the joint
# centre named: G glenohumeral, E elbow, W wrist, or the body origin O.
MARKERS = [
    ("STRN", "thorax", "O", (0.07, -0.05, 0.0)),
    ("C7", "thorax", "O", (-0.08, 0.12, 0.0)),
    ("ACR", "scapula", "G", (-0.01, 0.03, 0.01)),
    ("HUM_lat", "humerus", "G", (0.0, -0.14, 0.04)),
    ("HUM_ant", "humerus", "G", (0.04, -0.12, 0.0)),
    ("EPI_lat", "humerus", "E", (0.0, 0.0, 0.035)),
    ("EPI_med", "humerus", "E", (0.0, 0.0, -0.045)),
    ("FA_post", "ulna", "E", (-0.03, -0.10, 0.0)),
    ("RSTY", "radius", "W", (0.0, 0.0, 0.035)),
    ("USTY", "ulna", "W", (0.0, 0.0, -0.025)),
    ("MCP2", "hand", "W", (0.0, -0.07, 0.03)),
    ("MCP5", "hand", "W", (0.0, -0.06, -0.03)),
    ("HAND_dors", "hand", "W", (-0.02, -0.04, 0.0)),
    ("FINGER3", "hand", "W", (0.0, -0.12, 0.0)),
    ("FA_ant", "radius", "W", (0.02, 0.12, 0.01)),
]


# ---- small 3-vector / 3x3 helpers ---------------------------------------
def add(a, b):
    return [a[i] + b[i] for i in range(3)]


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def scale(a, s):
    return [x * s for x in a]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    return scale(a, 1.0 / norm(a))


def mv(m, v):
    return [dot(m[i], v) for i in range(3)]


def mm(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def tr(m):
    return [[m[j][i] for j in range(3)] for i in range(3)]


def axis_angle(axis, ang):
    x, y, z = unit(axis)
    c, s, t = math.cos(ang), math.sin(ang), 1 - math.cos(ang)
    return [[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c]]


def body_xyz(r):
    """Body-fixed X-Y-Z Euler angles of R = Rx(a) Ry(b) Rz(c) (OpenSim's
    PhysicalOffsetFrame orientation)."""
    b = math.asin(max(-1.0, min(1.0, r[0][2])))
    a = math.atan2(-r[1][2], r[2][2])
    c = math.atan2(-r[0][1], r[0][0])
    return [a, b, c]


def fmt(v):
    return " ".join(repr(float(x)) for x in v)


# ---- geometry -----------------------------------------------------------
def build_poses(src):
    b = src["bodies"]
    pose = {n: (b[n]["r_in_thorax"], b[n]["p_in_thorax"]) for n in ["thorax", "clavicle", "scapula", "humerus", "ulna", "radius", "hand"]}
    gh = pose["humerus"][1]
    shaft = unit(sub(pose["ulna"][1], gh))
    down = [0.0, -1.0, 0.0]
    ax = cross(shaft, down)
    ang = math.atan2(norm(ax), dot(shaft, down))
    rc = axis_angle(ax, ang) if norm(ax) > 1e-12 else [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    for n in ["humerus", "ulna", "radius", "hand"]:
        r, p = pose[n]
        pose[n] = (mm(rc, r), add(gh, mv(rc, sub(p, gh))))
    return pose


def to_body(pose, body, x_thorax):
    r, p = pose[body]
    return mv(tr(r), sub(x_thorax, p))


def from_body(pose, body, x_body):
    r, p = pose[body]
    return add(p, mv(r, x_body))


def inertia_in_body(pose, body, diag_xyz):
    """Principal inertia diag about thorax-parallel axes -> body frame."""
    r = pose[body][0]
    d = [[diag_xyz[0], 0, 0], [0, diag_xyz[1], 0], [0, 0, diag_xyz[2]]]
    i = mm(tr(r), mm(d, r))
    return [i[0][0], i[1][1], i[2][2], i[0][1], i[0][2], i[1][2]]


def de_leva_segment(name, length_m):
    l_mm, m_pct, c_pct, rs, rt, rl = DE_LEVA[name]
    mass = m_pct / 100.0 * BODY_MASS_KG
    ld = l_mm / 1000.0 * STATURE_M / (DE_LEVA_REF_STATURE_MM / 1000.0)
    moment = lambda pct: mass * (pct / 100.0 * ld) ** 2
    # sagittal about x (antero-posterior), transverse about z, long about y.
    return mass, c_pct / 100.0, [moment(rs), moment(rl), moment(rt)], ld


# ---- XML writers --------------------------------------------------------
def offset_frame(name, body, trans, orient):
    return (f"\t\t\t\t\t\t<PhysicalOffsetFrame name=\"{name}\">\n"
            f"\t\t\t\t\t\t\t<socket_parent>{body}</socket_parent>\n"
            f"\t\t\t\t\t\t\t<translation>{fmt(trans)}</translation>\n"
            f"\t\t\t\t\t\t\t<orientation>{fmt(orient)}</orientation>\n"
            f"\t\t\t\t\t\t</PhysicalOffsetFrame>\n")


def coordinate(name, rng_deg):
    return (f"\t\t\t\t\t\t<Coordinate name=\"{name}\">\n"
            f"\t\t\t\t\t\t\t<default_value>0</default_value>\n"
            f"\t\t\t\t\t\t\t<default_speed_value>0</default_speed_value>\n"
            f"\t\t\t\t\t\t\t<range>{fmt([math.radians(rng_deg[0]), math.radians(rng_deg[1])])}</range>\n"
            f"\t\t\t\t\t\t\t<clamped>false</clamped>\n"
            f"\t\t\t\t\t\t\t<locked>false</locked>\n"
            f"\t\t\t\t\t\t</Coordinate>\n")


def transform_axis(name, coord, axis):
    if coord is None:
        fn = "<Constant name=\"function\"><value>0</value></Constant>"
        cs = ""
    else:
        fn = "<LinearFunction name=\"function\"><coefficients>1 0</coefficients></LinearFunction>"
        cs = coord
    return (f"\t\t\t\t\t\t<TransformAxis name=\"{name}\">\n"
            f"\t\t\t\t\t\t\t<coordinates>{cs}</coordinates>\n"
            f"\t\t\t\t\t\t\t<axis>{fmt(axis)}</axis>\n"
            f"\t\t\t\t\t\t\t{fn}\n"
            f"\t\t\t\t\t\t</TransformAxis>\n")


def complete_axes(rot):
    """Fill unused rotation axes with independent unit vectors."""
    axes = [a for _, a in rot]
    out = list(rot)
    for cand in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]):
        if len(out) == 3:
            break
        if len(axes) == 1 and abs(dot(unit(axes[0]), cand)) > 0.9:
            continue
        if len(axes) == 2 and abs(dot(unit(cross(axes[0], axes[1])), cand)) < 0.1:
            continue
        out.append((None, cand))
        axes.append(cand)
    return out


def custom_joint(name, parent, child, p_trans, p_orient, c_trans, c_orient, rot, coords_ranges):
    rot = complete_axes(rot)
    s = f"\t\t\t\t<CustomJoint name=\"{name}\">\n"
    s += f"\t\t\t\t\t<socket_parent_frame>{parent}_offset</socket_parent_frame>\n"
    s += f"\t\t\t\t\t<socket_child_frame>{child}_offset</socket_child_frame>\n"
    s += "\t\t\t\t\t<coordinates>\n" + "".join(coordinate(c, r) for c, r in coords_ranges) + "\t\t\t\t\t</coordinates>\n"
    s += "\t\t\t\t\t<frames>\n"
    s += offset_frame(f"{parent}_offset", "/ground" if parent == "ground" else f"/bodyset/{parent}", p_trans, p_orient)
    s += offset_frame(f"{child}_offset", f"/bodyset/{child}", c_trans, c_orient)
    s += "\t\t\t\t\t</frames>\n\t\t\t\t\t<SpatialTransform>\n"
    for k, (c, a) in enumerate(rot):
        s += transform_axis(f"rotation{k + 1}", c, a)
    for k, a in enumerate(([1, 0, 0], [0, 1, 0], [0, 0, 1])):
        s += transform_axis(f"translation{k + 1}", None, a)
    s += "\t\t\t\t\t</SpatialTransform>\n\t\t\t\t</CustomJoint>\n"
    return s


def wrap_object(w):
    """A WrapObject element from its extracted fields (body frame)."""
    s = f"\t\t\t\t\t\t<{w['type']} name=\"{w['name']}\">\n"
    for k in ["active", "xyz_body_rotation", "translation", "quadrant", "dimensions", "radius", "length"]:
        if k in w:
            s += f"\t\t\t\t\t\t\t<{k}>{w[k]}</{k}>\n"
    return s + f"\t\t\t\t\t\t</{w['type']}>\n"


def muscle(name, params, points, wraps=()):
    f0, l0, lts, pa = params
    s = f"\t\t\t\t<Thelen2003Muscle name=\"{name}\">\n"
    s += "\t\t\t\t\t<GeometryPath name=\"geometrypath\">\n\t\t\t\t\t\t<PathPointSet>\n\t\t\t\t\t\t\t<objects>\n"
    for k, (body, x) in enumerate(points):
        s += (f"\t\t\t\t\t\t\t\t<PathPoint name=\"{name}-P{k + 1}\">\n"
              f"\t\t\t\t\t\t\t\t\t<socket_parent_frame>/bodyset/{body}</socket_parent_frame>\n"
              f"\t\t\t\t\t\t\t\t\t<location>{fmt(x)}</location>\n"
              f"\t\t\t\t\t\t\t\t</PathPoint>\n")
    s += "\t\t\t\t\t\t\t</objects>\n\t\t\t\t\t\t\t<groups />\n\t\t\t\t\t\t</PathPointSet>\n"
    if wraps:
        s += "\t\t\t\t\t\t<PathWrapSet>\n\t\t\t\t\t\t\t<objects>\n"
        for k, (obj, method, rng) in enumerate(wraps):
            s += (f"\t\t\t\t\t\t\t\t<PathWrap name=\"{name}-W{k + 1}\">\n\t\t\t\t\t\t\t\t\t<wrap_object>{obj}</wrap_object>\n"
                  f"\t\t\t\t\t\t\t\t\t<method>{method}</method>\n\t\t\t\t\t\t\t\t\t<range>{rng}</range>\n\t\t\t\t\t\t\t\t</PathWrap>\n")
        s += "\t\t\t\t\t\t\t</objects>\n\t\t\t\t\t\t\t<groups />\n\t\t\t\t\t\t</PathWrapSet>\n"
    s += "\t\t\t\t\t</GeometryPath>\n"
    s += (f"\t\t\t\t\t<max_isometric_force>{f0!r}</max_isometric_force>\n"
          f"\t\t\t\t\t<optimal_fiber_length>{l0!r}</optimal_fiber_length>\n"
          f"\t\t\t\t\t<tendon_slack_length>{lts!r}</tendon_slack_length>\n"
          f"\t\t\t\t\t<pennation_angle_at_optimal>{pa!r}</pennation_angle_at_optimal>\n"
          f"\t\t\t\t\t<max_contraction_velocity>10</max_contraction_velocity>\n"
          f"\t\t\t\t</Thelen2003Muscle>\n")
    return s


CREDITS = (
    "Sinew das3_simplified: a simplified shoulder-arm model in the spirit of DAS3 (Chadwick et al. 2014, "
    "IEEE TBME 61:1947), generated by tools/das3_model/make_das3_simplified.py. "
    "Scapulohumeral rhythm: 2:1 glenohumeral:scapulothoracic (Inman, Saunders and Abbott 1944, JBJS 26:1), "
    "clavicular share after Ludewig et al. 2004 (JOSPT 34:140). "
    "Segment inertial parameters (upper arm, forearm, hand): de Leva 1996 (J Biomech 29:1223) Table 4, male, "
    "for 1.75 m / 75 kg. Bone frames, thorax/clavicle/scapula inertia and glenohumeral muscle parameters and "
    "attachments: ThoracoscapularShoulderModel (Seth, Dong, Matias and Delp 2019, Front Neurorobot 13:90; "
    "opensim-core, Apache-2.0), whose credits give these parameters as from van der Helm and Klein-Breteler "
    "(Delft Shoulder and Elbow Model data: van der Helm 1994, J Biomech 27:551; Klein Breteler, Spoor and van der "
    "Helm 1999, J Biomech 32:1191; the data DAS3 is built on). Elbow muscle parameters and attachments: arm26 after Holzbaur, Murray and Delp "
    "2005 (Ann Biomed Eng 33:829; opensim-models, CC BY 3.0). Wrist muscle parameters: OpenSim wrist model after "
    "Gonzalez, Buchanan and Delp 1997 (J Biomech 30:705). License of this file: Apache-2.0 (Sinew), with the "
    "credits above."
)


def generate(root):
    with open(os.path.join(HERE, "source_geometry.json")) as f:
        src = json.load(f)
    pose = build_poses(src)
    sb = src["bodies"]
    gh = pose["humerus"][1]
    elbow = pose["ulna"][1]
    wrist = pose["hand"][1]
    ac = from_body(pose, "clavicle", src["ac"]["p1"])
    fa_axis = unit(sub(wrist, elbow))

    # Inertial parameters.
    bodies = {}
    for n in ["thorax", "clavicle", "scapula"]:
        bodies[n] = (sb[n]["mass_kg"], sb[n]["com_m"], sb[n]["inertia_moments"] + sb[n]["inertia_products"])
    l_ua = norm(sub(elbow, gh))
    m, c, d, _ = de_leva_segment("upper_arm", l_ua)
    bodies["humerus"] = (m, to_body(pose, "humerus", add(gh, scale(sub(elbow, gh), c))), inertia_in_body(pose, "humerus", d))
    m, c, d, _ = de_leva_segment("forearm", norm(sub(wrist, elbow)))
    com_fa = add(elbow, scale(sub(wrist, elbow), c))
    for n in ["ulna", "radius"]:
        bodies[n] = (m / 2, to_body(pose, n, com_fa), inertia_in_body(pose, n, [x / 2 for x in d]))
    m, c, d, l_hand = de_leva_segment("hand", 0)
    bodies["hand"] = (m, to_body(pose, "hand", add(wrist, scale(fa_axis, c * l_hand))), inertia_in_body(pose, "hand", d))

    ident = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]

    def frames(parent, child, o):
        if parent == "ground":
            pt, po = o, [0.0, 0.0, 0.0]
        else:
            pt, po = to_body(pose, parent, o), body_xyz(tr(pose[parent][0]))
        return pt, po, to_body(pose, child, o), body_xyz(tr(pose[child][0]))

    joints = ""
    # Thorax welded to ground (thorax frame = ground frame).
    joints += ("\t\t\t\t<WeldJoint name=\"ground_thorax\">\n"
               "\t\t\t\t\t<socket_parent_frame>ground_offset</socket_parent_frame>\n"
               "\t\t\t\t\t<socket_child_frame>thorax_offset</socket_child_frame>\n\t\t\t\t\t<frames>\n"
               + offset_frame("ground_offset", "/ground", [0, 0, 0], [0, 0, 0])
               + offset_frame("thorax_offset", "/bodyset/thorax", [0, 0, 0], [0, 0, 0])
               + "\t\t\t\t\t</frames>\n\t\t\t\t</WeldJoint>\n")
    del ident
    spec = [
        ("sternoclavicular", "thorax", "clavicle", pose["clavicle"][1], [("clav_elev", [-1, 0, 0])], [("clav_elev", (-30, 30))]),
        ("acromioclavicular", "clavicle", "scapula", ac, [("scap_uprot", [-1, 0, 0])], [("scap_uprot", (-60, 90))]),
        ("glenohumeral", "scapula", "humerus", gh, [("plane_elv", [0, 1, 0]), ("shoulder_elv", [-1, 0, 0]), ("axial_rot", AXIAL_ROT_AXIS)],
         [("plane_elv", (-90, 180)), ("shoulder_elv", (-90, 180)), ("axial_rot", (-90, 90))]),
        ("elbow", "humerus", "ulna", elbow, [("elbow_flexion", [0, 0, 1])], [("elbow_flexion", (-5, 150))]),
        ("radioulnar", "ulna", "radius", pose["radius"][1], [("pro_sup", fa_axis)], [("pro_sup", (-90, 90))]),
        ("wrist", "radius", "hand", wrist, [("wrist_flex", [0, 0, 1]), ("wrist_dev", [1, 0, 0])], [("wrist_flex", (-70, 70)), ("wrist_dev", (-25, 35))]),
    ]
    for name, p, ch, o, rot, cr in spec:
        joints += custom_joint(name, p, ch, *frames(p, ch, o), rot, cr)

    # Muscles.
    ms = ""
    used_wraps = set()
    upper, fore = [], []
    for sname, name in SHOULDER_MUSCLES:
        pts = [(b, x) for b, x in src["muscles"][sname]["points"]]
        wraps = src["muscles"][sname].get("wraps", [])
        used_wraps.update(w[0] for w in wraps)
        ms += muscle(name, SHOULDER_PARAMS[sname], pts, wraps)
        upper.append(name)
    a26 = src["arm26"]
    sh_base = a26["shoulder_in_base"]
    for name in ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]:
        pts = []
        for b, x in a26["muscles"][name]:
            if b == "base":
                # arm26's base frame is taken as thorax-parallel, its
                # shoulder centre placed on this model's GH centre.
                pts.append(("scapula", to_body(pose, "scapula", add(gh, sub(x, sh_base)))))
            elif b == "r_humerus":
                pts.append(("humerus", x))
            else:
                # r_ulna_radius_hand (origin at the elbow centre): biceps to
                # the radius, triceps and brachialis to the ulna.
                xt = from_body(pose, "ulna", x)
                body = "radius" if name.startswith("BIC") else "ulna"
                pts.append((body, to_body(pose, body, xt)))
        ms += muscle(name, ELBOW_PARAMS[name], pts)
        upper.append(name)
    centres = {"E": elbow, "W": wrist, "G": gh}
    for name, spec_pts in WRIST_POINTS.items():
        pts = [(b, to_body(pose, b, add(centres[c], list(x)))) for b, c, x in spec_pts]
        ms += muscle(name, WRIST_PARAMS[name], pts)
        fore.append(name)

    markers = ""
    for name, body, c, x in MARKERS:
        base = pose[body][1] if c == "O" else centres[c]
        loc = to_body(pose, body, add(base, list(x)))
        markers += (f"\t\t\t\t<Marker name=\"{name}\">\n\t\t\t\t\t<socket_parent_frame>/bodyset/{body}</socket_parent_frame>\n"
                    f"\t\t\t\t\t<location>{fmt(loc)}</location>\n\t\t\t\t\t<fixed>false</fixed>\n\t\t\t\t</Marker>\n")

    def coupler(name, dep, k):
        return (f"\t\t\t\t<CoordinateCouplerConstraint name=\"{name}\">\n\t\t\t\t\t<isEnforced>true</isEnforced>\n"
                f"\t\t\t\t\t<coupled_coordinates_function>\n\t\t\t\t\t\t<LinearFunction name=\"function\"><coefficients>{k!r} 0</coefficients></LinearFunction>\n"
                f"\t\t\t\t\t</coupled_coordinates_function>\n\t\t\t\t\t<independent_coordinate_names>shoulder_elv</independent_coordinate_names>\n"
                f"\t\t\t\t\t<dependent_coordinate_name>{dep}</dependent_coordinate_name>\n\t\t\t\t\t<scale_factor>1</scale_factor>\n"
                f"\t\t\t\t</CoordinateCouplerConstraint>\n")

    body_xml = ""
    for n in ["thorax", "clavicle", "scapula", "humerus", "ulna", "radius", "hand"]:
        m, com, ine = bodies[n]
        body_xml += (f"\t\t\t\t<Body name=\"{n}\">\n\t\t\t\t\t<mass>{m!r}</mass>\n\t\t\t\t\t<mass_center>{fmt(com)}</mass_center>\n"
                     f"\t\t\t\t\t<inertia>{fmt(ine)}</inertia>\n")
        ws = [w for w in src.get("wraps", {}).get(n, []) if w["name"] in used_wraps]
        if ws:
            body_xml += "\t\t\t\t\t<WrapObjectSet>\n\t\t\t\t\t\t<objects>\n" + "".join(wrap_object(w) for w in ws) + "\t\t\t\t\t\t</objects>\n\t\t\t\t\t\t<groups />\n\t\t\t\t\t</WrapObjectSet>\n"
        body_xml += "\t\t\t\t</Body>\n"

    osim = ("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<!-- Generated by tools/das3_model/make_das3_simplified.py; do not edit by hand. -->\n"
            "<OpenSimDocument Version=\"40000\">\n\t<Model name=\"das3_simplified\">\n"
            "\t\t<Ground name=\"ground\" />\n\t\t<gravity>0 -9.8066499999999994 0</gravity>\n"
            f"\t\t<credits>{CREDITS}</credits>\n"
            "\t\t<publications>de Leva 1996; Inman et al. 1944; Ludewig et al. 2004; Seth et al. 2019; van der Helm 1994; Klein Breteler et al. 1999; Holzbaur et al. 2005; Gonzalez et al. 1997</publications>\n"
            "\t\t<length_units>meters</length_units>\n\t\t<force_units>N</force_units>\n"
            "\t\t<BodySet name=\"bodyset\">\n\t\t\t<objects>\n" + body_xml + "\t\t\t</objects>\n\t\t\t<groups />\n\t\t</BodySet>\n"
            "\t\t<JointSet name=\"jointset\">\n\t\t\t<objects>\n" + joints + "\t\t\t</objects>\n\t\t\t<groups />\n\t\t</JointSet>\n"
            "\t\t<ConstraintSet name=\"constraintset\">\n\t\t\t<objects>\n"
            + coupler("clav_elev_rhythm", "clav_elev", CLAV_ELEV_PER_GH) + coupler("scap_uprot_rhythm", "scap_uprot", AC_UPROT_PER_GH)
            + "\t\t\t</objects>\n\t\t\t<groups />\n\t\t</ConstraintSet>\n"
            "\t\t<ForceSet name=\"forceset\">\n\t\t\t<objects>\n" + ms + "\t\t\t</objects>\n\t\t\t<groups />\n\t\t</ForceSet>\n"
            "\t\t<MarkerSet name=\"markerset\">\n\t\t\t<objects>\n" + markers + "\t\t\t</objects>\n\t\t\t<groups />\n\t\t</MarkerSet>\n"
            "\t</Model>\n</OpenSimDocument>\n")
    models = os.path.join(root, "models")
    with open(os.path.join(models, "das3_simplified.osim"), "w") as f:
        f.write(osim)
    with open(os.path.join(models, "das3_simplified_groups.toml"), "w") as f:
        f.write("# Muscle groups of models/das3_simplified.osim (study-file [muscle_groups] format).\n"
                "# Generated by tools/das3_model/make_das3_simplified.py.\n[muscle_groups]\n")
        f.write("\"upper arm\" = [" + ", ".join(f"\"{n}\"" for n in upper) + "]\n")
        f.write("\"forearm\" = [" + ", ".join(f"\"{n}\"" for n in fore) + "]\n")
    reserves = ""
    for c in ["plane_elv", "shoulder_elv", "axial_rot", "elbow_flexion", "pro_sup", "wrist_flex", "wrist_dev"]:
        reserves += (f"\t\t\t<CoordinateActuator name=\"reserve_{c}\">\n\t\t\t\t<coordinate>{c}</coordinate>\n"
                     f"\t\t\t\t<optimal_force>1</optimal_force>\n\t\t\t\t<min_control>-Inf</min_control>\n\t\t\t\t<max_control>Inf</max_control>\n"
                     f"\t\t\t</CoordinateActuator>\n")
    with open(os.path.join(models, "das3_simplified_reserves.xml"), "w") as f:
        f.write("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<!-- Reserve actuators (1 N m optimal force) for static optimisation on das3_simplified.osim. Generated. -->\n"
                "<OpenSimDocument Version=\"40000\">\n\t<ForceSet name=\"das3_simplified_reserves\">\n\t\t<objects>\n"
                + reserves + "\t\t</objects>\n\t\t<groups />\n\t</ForceSet>\n</OpenSimDocument>\n")
    # Report path lengths against l0 + lTs at q = 0 (a sanity print only).
    return upper, fore


if __name__ == "__main__":
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "..")
    u, fa = generate(root)
    print(f"wrote models/das3_simplified.osim: {len(u) + len(fa)} muscles ({len(u)} upper arm, {len(fa)} forearm)")
