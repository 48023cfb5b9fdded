//! A lower-body + trunk model from stature and body mass, and uniform
//! scaling of an existing model.
//!
//! # Segment parameters: de Leva (1996)
//!
//! P. de Leva (1996) "Adjustments to Zatsiorsky–Seluyanov's segment inertia
//! parameters", *J. Biomech.* 29(9):1223–1230, Table 4: for young adult
//! males (mean stature 1741 mm, mass 73.0 kg) and females (1735 mm,
//! 61.9 kg), each segment's length between two landmarks, its mass as a
//! percentage of body mass, its centre of mass (CoM) as a percentage of the
//! length from the first landmark, and radii of gyration as percentages of
//! the length, about the sagittal, transverse and longitudinal axes. The
//! rows used here ([`table`]) are the joint-centre based ones: head
//! VERT–CERV, upper trunk CERV–XYPH, middle trunk XYPH–OMPH, lower trunk
//! OMPH–MIDH, upper arm SJC–EJC, forearm EJC–WJC, hand WJC–MET3, thigh
//! HJC–KJC, shank KJC–AJC, foot HEEL–TTIP (and the whole trunk CERV–MIDH,
//! used only to check the sub-segments).
//!
//! Axes, as in OpenSim (x anterior, y up, z to the right): the "sagittal"
//! radius is taken about x (the antero-posterior axis), "transverse" about
//! z (medio-lateral) and "longitudinal" about the segment's long axis (y;
//! for the foot, whose long axis is x: longitudinal about x, sagittal
//! about z, transverse about y). de Leva's table does not say which of the
//! two transverse axes each column means; this reading gives the trunk a
//! larger frontal-plane moment (as its breadth exceeds its depth) and is
//! the one used by, e.g., Gurchiek's `deleva.m` look-up (2018). For the
//! thigh and shank the two radii are (nearly) equal anyway.
//!
//! Lengths scale with stature (`L = L_ref · H / H_ref`), masses with body
//! mass (`m = pct · M`), moments of inertia as `m (r L)²`.
//!
//! # The model (the paper's Fig. 1 degrees of freedom)
//!
//! Bodies and coordinates use OpenSim gait2392 names so that gait data
//! (IK `.mot` files) and ground-reaction `ExternalLoads` (applied to
//! `calcn_r`/`calcn_l`) drive it directly:
//!
//! | body | segments (de Leva rows) | parent joint: coordinates |
//! |---|---|---|
//! | `pelvis` | lower trunk | `ground_pelvis` (free): `pelvis_tilt` (z), `pelvis_list` (x), `pelvis_rotation` (y), `pelvis_tx/ty/tz` |
//! | `torso` | middle + upper trunk, head, both arms (hanging) | `waist` (1 DOF): `lumbar_extension` (z) |
//! | `femur_r/l` | thigh | `hip_r/l` (3 DOF): `hip_flexion` (z), `hip_adduction` (x), `hip_rotation` (y) |
//! | `tibia_r/l` | shank | `knee_r/l` (1 DOF): `knee_angle` (z; flexion negative, as gait2392) |
//! | `calcn_r/l` | foot | `ankle_r/l` (2 DOF): `ankle_angle` (z, dorsiflexion +), `ankle_adduction` (x) |
//!
//! Left-side x and y axes are negated, as in gait2392, so positive angles
//! mean the same anatomical motion on both sides.
//!
//! Geometry other than de Leva's lengths:
//!
//! * pelvis frame and hip joint centres as in OpenSim's generic
//!   gait2392/gait10dof models (Delp et al. 1990): origin at the midpoint of
//!   the anterior superior iliac spines, hip centres at
//!   `(−0.0707, −0.0661, ±0.0835) m`, scaled by `H / 1.80 m` (the generic
//!   model is documented as about 1.8 m tall);
//! * waist joint at the omphalion, de Leva's lower-trunk length above the
//!   hip-centre midpoint, on the same vertical;
//! * shoulder joint centres: de Leva's "mid-shoulder to mid-hip" trunk
//!   length (515.5 mm male, 497.9 mm female, Table 4, third trunk
//!   definition) above the hip-centre midpoint, `±0.259 H / 2` to the sides
//!   (shoulder breadth, Winter 2009, *Biomechanics and Motor Control of Human
//!   Movement*, 4th ed., Fig. 4.1, after Drillis & Contini 1966); arms hang
//!   straight (anatomical position);
//! * ankle joint centre `0.039 H` above the sole (Winter 2009, Fig. 4.1) and
//!   `0.2 L_foot` in front of the heel (as in OpenSim's generic foot, whose
//!   talus origin is 0.049 m in front of the heel of a ≈0.25 m foot); the
//!   foot CoM lies at de Leva's 44.15 % (male) from the heel along the
//!   sole, half the ankle height above it.
//!
//! The torso lumps its segments with the parallel-axis theorem
//! ([`Segment::combine`]); de Leva's whole-trunk row is reproduced by
//! lumping the three trunk sub-segments (tested), which checks both the
//! transcription of the table and the lumping.

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, Vector3};
use sinew_model::{AxisKind, Body, Coordinate, Function, Joint, JointKind, Model, ModelBuilder, MotionType, TransformAxis};

use crate::passive::{self, PassiveSet};
use crate::{ExoError, Result};
use sinew_model::{BodyIndex, CoordIndex};

/// Sex of the de Leva table used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Sex {
    Male,
    Female,
}

/// One row of de Leva (1996) Table 4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentRow {
    pub name: &'static str,
    /// First and second landmark (CoM measured from the first).
    pub landmarks: &'static str,
    pub length_mm: f64,
    /// % of body mass.
    pub mass_pct: f64,
    /// % of the length from the first landmark.
    pub com_pct: f64,
    /// Radii of gyration, % of the length.
    pub r_sag_pct: f64,
    pub r_trans_pct: f64,
    pub r_long_pct: f64,
}

#[allow(clippy::too_many_arguments)]
const fn row(name: &'static str, landmarks: &'static str, l: f64, m: f64, c: f64, rs: f64, rt: f64, rl: f64) -> SegmentRow {
    SegmentRow { name, landmarks, length_mm: l, mass_pct: m, com_pct: c, r_sag_pct: rs, r_trans_pct: rt, r_long_pct: rl }
}

/// Mean stature (mm) and mass (kg) of de Leva's samples.
pub fn reference_subject(sex: Sex) -> (f64, f64) {
    match sex {
        Sex::Male => (1741.0, 73.0),
        Sex::Female => (1735.0, 61.9),
    }
}

/// de Leva (1996) Table 4 rows (see module docs).
static MALE: [SegmentRow; 11] = [
    row("head", "VERT-CERV", 242.9, 6.94, 50.02, 30.3, 31.5, 26.1),
    row("upper_trunk", "CERV-XYPH", 242.1, 15.96, 50.66, 50.5, 32.0, 46.5),
    row("middle_trunk", "XYPH-OMPH", 215.5, 16.33, 45.02, 48.2, 38.3, 46.8),
    row("lower_trunk", "OMPH-MIDH", 145.7, 11.17, 61.15, 61.5, 55.1, 58.7),
    row("trunk", "CERV-MIDH", 603.3, 43.46, 51.38, 32.8, 30.6, 16.9),
    row("upper_arm", "SJC-EJC", 281.7, 2.71, 57.72, 28.5, 26.9, 15.8),
    row("forearm", "EJC-WJC", 268.9, 1.62, 45.74, 27.6, 26.5, 12.1),
    row("hand", "WJC-MET3", 86.2, 0.61, 79.00, 62.8, 51.3, 40.1),
    row("thigh", "HJC-KJC", 422.2, 14.16, 40.95, 32.9, 32.9, 14.9),
    row("shank", "KJC-AJC", 440.3, 4.33, 43.95, 25.1, 24.6, 10.2),
    row("foot", "HEEL-TTIP", 258.1, 1.37, 44.15, 25.7, 24.5, 12.4),
];

static FEMALE: [SegmentRow; 11] = [
    row("head", "VERT-CERV", 243.7, 6.68, 48.41, 27.1, 29.5, 26.1),
    row("upper_trunk", "CERV-XYPH", 228.0, 15.45, 50.50, 46.6, 31.4, 44.9),
    row("middle_trunk", "XYPH-OMPH", 205.3, 14.65, 45.12, 43.3, 35.4, 41.5),
    row("lower_trunk", "OMPH-MIDH", 181.5, 12.47, 49.20, 43.3, 40.2, 44.4),
    row("trunk", "CERV-MIDH", 614.8, 42.57, 49.64, 30.7, 29.2, 14.7),
    row("upper_arm", "SJC-EJC", 275.1, 2.55, 57.54, 27.8, 26.0, 14.8),
    row("forearm", "EJC-WJC", 264.3, 1.38, 45.59, 26.1, 25.7, 9.4),
    row("hand", "WJC-MET3", 78.0, 0.56, 74.74, 53.1, 45.4, 33.5),
    row("thigh", "HJC-KJC", 368.5, 14.78, 36.12, 36.9, 36.4, 16.2),
    row("shank", "KJC-AJC", 438.6, 4.81, 43.52, 26.7, 26.3, 9.2),
    row("foot", "HEEL-TTIP", 228.3, 1.29, 40.14, 29.9, 27.9, 13.9),
];

/// The table rows for `sex`.
pub fn table(sex: Sex) -> &'static [SegmentRow] {
    match sex {
        Sex::Male => &MALE,
        Sex::Female => &FEMALE,
    }
}

/// The row called `name`.
pub fn table_row(sex: Sex, name: &str) -> Option<&'static SegmentRow> {
    table(sex).iter().find(|r| r.name == name)
}

/// de Leva's "mid-shoulder to mid-hip" trunk length, mm (Table 4).
pub fn mid_shoulder_to_mid_hip_mm(sex: Sex) -> f64 {
    match sex {
        Sex::Male => 515.5,
        Sex::Female => 497.9,
    }
}

/// Shoulder breadth as a fraction of stature (Winter 2009, Fig. 4.1).
pub const SHOULDER_BREADTH_PER_STATURE: f64 = 0.259;
/// Ankle joint height above the sole as a fraction of stature (Winter 2009, Fig. 4.1).
pub const ANKLE_HEIGHT_PER_STATURE: f64 = 0.039;
/// Ankle joint centre in front of the heel, fraction of foot length.
pub const HEEL_TO_ANKLE_PER_FOOT: f64 = 0.2;
/// Stature of OpenSim's generic gait2392/gait10dof model, m.
pub const GENERIC_OPENSIM_STATURE_M: f64 = 1.80;
/// Hip joint centre in the generic OpenSim pelvis frame, m (right side).
pub const GENERIC_HJC_M: [f64; 3] = [-0.0707, -0.0661, 0.0835];

/// A rigid segment: mass, CoM and central inertia in a common frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub mass_kg: f64,
    pub com_m: Vector3<f64>,
    pub inertia_kgm2: Matrix3<f64>,
}

impl Segment {
    /// Principal central inertia `m (r L)²` about (x, y, z) from a table row
    /// with the long axis along y (`foot = false`) or x (`foot = true`).
    pub fn from_row(row: &SegmentRow, length_m: f64, body_mass_kg: f64, com_m: Vector3<f64>, foot: bool) -> Self {
        let m = row.mass_pct / 100.0 * body_mass_kg;
        let i = |pct: f64| m * (pct / 100.0 * length_m).powi(2);
        let d = if foot {
            Vector3::new(i(row.r_long_pct), i(row.r_trans_pct), i(row.r_sag_pct))
        } else {
            Vector3::new(i(row.r_sag_pct), i(row.r_long_pct), i(row.r_trans_pct))
        };
        Self { mass_kg: m, com_m, inertia_kgm2: Matrix3::from_diagonal(&d) }
    }

    /// One rigid body made of `parts`: `m = Σmᵢ`, `c = Σmᵢcᵢ/m`,
    /// `I = Σ Iᵢ + mᵢ(|dᵢ|²·1 − dᵢdᵢᵀ)`, `dᵢ = cᵢ − c`.
    pub fn combine(parts: &[Segment]) -> Segment {
        let m: f64 = parts.iter().map(|p| p.mass_kg).sum();
        let c = parts.iter().map(|p| p.com_m * p.mass_kg).sum::<Vector3<f64>>() / m;
        let i = parts
            .iter()
            .map(|p| {
                let d = p.com_m - c;
                p.inertia_kgm2 + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass_kg
            })
            .sum();
        Segment { mass_kg: m, com_m: c, inertia_kgm2: i }
    }
}

/// Dimensions of a built anthropometric model, m.
#[derive(Debug, Clone, PartialEq)]
pub struct Dimensions {
    pub stature_m: f64,
    pub body_mass_kg: f64,
    pub thigh_m: f64,
    pub shank_m: f64,
    pub foot_m: f64,
    pub ankle_height_m: f64,
    pub heel_to_ankle_m: f64,
    pub lower_trunk_m: f64,
    /// Pelvis-frame hip joint centre (right), m.
    pub hjc_m: Vector3<f64>,
    /// Pelvis-frame waist joint location, m.
    pub waist_m: Vector3<f64>,
    /// Standing height of the model's vertex above the soles, m.
    pub vertex_height_m: f64,
    /// Default `pelvis_ty` that puts the soles on the floor, m.
    pub standing_pelvis_ty_m: f64,
}

/// A built anthropometric model with its passive joint properties.
#[derive(Debug, Clone)]
pub struct Anthropometric {
    pub model: Model,
    pub sex: Sex,
    pub dims: Dimensions,
    pub passive: PassiveSet,
}

fn rot(axis: Vector3<f64>, coord: usize) -> TransformAxis {
    TransformAxis {
        kind: AxisKind::Rotation,
        axis: Unit::new_normalize(axis),
        coordinate: Some(CoordIndex(coord)),
        function: Function::Linear { slope: 1.0, intercept: 0.0 },
    }
}

fn trans(axis: Vector3<f64>, coord: usize) -> TransformAxis {
    TransformAxis { kind: AxisKind::Translation, ..rot(axis, coord) }
}

fn coord(name: &str, joint: usize, rotational: bool, default: f64, range: [f64; 2]) -> Coordinate {
    Coordinate {
        name: name.into(),
        motion_type: if rotational { MotionType::Rotational } else { MotionType::Translational },
        default_value: default,
        range,
        clamped: false,
        locked: false,
        joint,
    }
}

fn body(name: &str, s: &Segment) -> Body {
    Body { name: name.into(), mass_kg: s.mass_kg, mass_center_m: s.com_m, inertia_com: s.inertia_kgm2 }
}

fn at(v: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(v), nalgebra::UnitQuaternion::identity())
}

/// Build the anthropometric model for stature `height_m` and mass
/// `mass_kg` (module docs).
pub fn build(height_m: f64, mass_kg: f64, sex: Sex) -> Result<Anthropometric> {
    if !(height_m > 0.5 && height_m < 2.6) {
        return Err(ExoError::Parameter { parameter: "stature".into(), value: height_m, allowed: "between 0.5 and 2.6 m", unit: " m" });
    }
    if !(mass_kg > 5.0 && mass_kg < 400.0) {
        return Err(ExoError::Parameter { parameter: "body mass".into(), value: mass_kg, allowed: "between 5 and 400 kg", unit: " kg" });
    }
    let (h_ref_mm, _) = reference_subject(sex);
    let s = height_m / (h_ref_mm / 1000.0);
    let len = |name: &str| -> f64 { table_row(sex, name).map_or(0.0, |r| r.length_mm / 1000.0 * s) };
    let r = |name: &str| -> &'static SegmentRow { table_row(sex, name).expect("table rows exist") };
    let (l_head, l_up, l_mid, l_low) = (len("head"), len("upper_trunk"), len("middle_trunk"), len("lower_trunk"));
    let (l_ua, l_fa, l_hand) = (len("upper_arm"), len("forearm"), len("hand"));
    let (l_th, l_sh, l_ft) = (len("thigh"), len("shank"), len("foot"));
    let h_ankle = ANKLE_HEIGHT_PER_STATURE * height_m;
    let d_heel = HEEL_TO_ANKLE_PER_FOOT * l_ft;
    let sp = height_m / GENERIC_OPENSIM_STATURE_M;
    let hjc = Vector3::new(GENERIC_HJC_M[0], GENERIC_HJC_M[1], GENERIC_HJC_M[2]) * sp;
    let mid_hjc = Vector3::new(hjc.x, hjc.y, 0.0);
    let waist = mid_hjc + Vector3::new(0.0, l_low, 0.0);

    // Pelvis = lower trunk (OMPH at the top, MIDH at the bottom).
    let low = r("lower_trunk");
    let pelvis = Segment::from_row(low, l_low, mass_kg, mid_hjc + Vector3::new(0.0, l_low * (1.0 - low.com_pct / 100.0), 0.0), false);

    // Torso (frame at the waist joint, y up): middle + upper trunk, head, arms.
    let mid = r("middle_trunk");
    let up = r("upper_trunk");
    let head = r("head");
    let mut parts = vec![
        Segment::from_row(mid, l_mid, mass_kg, Vector3::new(0.0, l_mid * (1.0 - mid.com_pct / 100.0), 0.0), false),
        Segment::from_row(up, l_up, mass_kg, Vector3::new(0.0, l_mid + l_up * (1.0 - up.com_pct / 100.0), 0.0), false),
        Segment::from_row(head, l_head, mass_kg, Vector3::new(0.0, l_mid + l_up + l_head * (1.0 - head.com_pct / 100.0), 0.0), false),
    ];
    let sjc_y = mid_shoulder_to_mid_hip_mm(sex) / 1000.0 * s - l_low;
    let half_w = SHOULDER_BREADTH_PER_STATURE * height_m / 2.0;
    let (ua, fa, hd) = (r("upper_arm"), r("forearm"), r("hand"));
    for z in [half_w, -half_w] {
        parts.push(Segment::from_row(ua, l_ua, mass_kg, Vector3::new(0.0, sjc_y - l_ua * ua.com_pct / 100.0, z), false));
        parts.push(Segment::from_row(fa, l_fa, mass_kg, Vector3::new(0.0, sjc_y - l_ua - l_fa * fa.com_pct / 100.0, z), false));
        parts.push(Segment::from_row(hd, l_hand, mass_kg, Vector3::new(0.0, sjc_y - l_ua - l_fa - l_hand * hd.com_pct / 100.0, z), false));
    }
    let torso = Segment::combine(&parts);

    let th = r("thigh");
    let sh = r("shank");
    let ft = r("foot");
    let thigh = Segment::from_row(th, l_th, mass_kg, Vector3::new(0.0, -l_th * th.com_pct / 100.0, 0.0), false);
    let shank = Segment::from_row(sh, l_sh, mass_kg, Vector3::new(0.0, -l_sh * sh.com_pct / 100.0, 0.0), false);
    let foot = Segment::from_row(ft, l_ft, mass_kg, Vector3::new(l_ft * ft.com_pct / 100.0, 0.5 * h_ankle, 0.0), true);

    let mut b = ModelBuilder::new(format!("deleva1996_{}_{:.0}cm_{:.0}kg", if sex == Sex::Male { "male" } else { "female" }, height_m * 100.0, mass_kg));
    let pel = b.add_body(body("pelvis", &pelvis))?;
    let tor = b.add_body(body("torso", &torso))?;
    let mut legs = Vec::new();
    for side in ["r", "l"] {
        let f = b.add_body(body(&format!("femur_{side}"), &thigh))?;
        let t = b.add_body(body(&format!("tibia_{side}"), &shank))?;
        let c = b.add_body(body(&format!("calcn_{side}"), &foot))?;
        legs.push((side, f, t, c));
    }
    let standing_ty = h_ankle + l_sh + l_th - hjc.y;
    let pi = std::f64::consts::PI;
    let deg = |a: f64| a.to_radians();
    let mut coords = Vec::new();
    let mut joints = Vec::new();
    // ground_pelvis.
    let j = joints.len();
    let c0 = coords.len();
    for (n, rotational, def, range) in [
        ("pelvis_tilt", true, 0.0, [-pi / 2.0, pi / 2.0]),
        ("pelvis_list", true, 0.0, [-pi / 2.0, pi / 2.0]),
        ("pelvis_rotation", true, 0.0, [-pi / 2.0, pi / 2.0]),
        ("pelvis_tx", false, 0.0, [-5.0, 5.0]),
        ("pelvis_ty", false, standing_ty, [-1.0, 2.0]),
        ("pelvis_tz", false, 0.0, [-3.0, 3.0]),
    ] {
        coords.push(coord(n, j, rotational, def, range));
    }
    joints.push(Joint {
        name: "ground_pelvis".into(),
        kind: JointKind::Transform("CustomJoint".into()),
        parent: BodyIndex::GROUND,
        child: pel,
        x_parent_f: Isometry3::identity(),
        x_child_m: Isometry3::identity(),
        axes: vec![
            rot(Vector3::z(), c0),
            rot(Vector3::x(), c0 + 1),
            rot(Vector3::y(), c0 + 2),
            trans(Vector3::x(), c0 + 3),
            trans(Vector3::y(), c0 + 4),
            trans(Vector3::z(), c0 + 5),
        ],
        coordinates: (c0..c0 + 6).map(CoordIndex).collect(),
    });
    for &(side, f, t, c) in &legs {
        let m = if side == "r" { 1.0 } else { -1.0 };
        // Hip.
        let j = joints.len();
        let c0 = coords.len();
        coords.push(coord(&format!("hip_flexion_{side}"), j, true, 0.0, [deg(-120.0), deg(120.0)]));
        coords.push(coord(&format!("hip_adduction_{side}"), j, true, 0.0, [deg(-120.0), deg(120.0)]));
        coords.push(coord(&format!("hip_rotation_{side}"), j, true, 0.0, [deg(-120.0), deg(120.0)]));
        joints.push(Joint {
            name: format!("hip_{side}"),
            kind: JointKind::Transform("CustomJoint".into()),
            parent: pel,
            child: f,
            x_parent_f: at(Vector3::new(hjc.x, hjc.y, m * hjc.z)),
            x_child_m: Isometry3::identity(),
            axes: vec![rot(Vector3::z(), c0), rot(Vector3::x() * m, c0 + 1), rot(Vector3::y() * m, c0 + 2)],
            coordinates: vec![CoordIndex(c0), CoordIndex(c0 + 1), CoordIndex(c0 + 2)],
        });
        // Knee.
        let j = joints.len();
        let c0 = coords.len();
        coords.push(coord(&format!("knee_angle_{side}"), j, true, 0.0, [deg(-120.0), deg(10.0)]));
        joints.push(Joint {
            name: format!("knee_{side}"),
            kind: JointKind::Transform("CustomJoint".into()),
            parent: f,
            child: t,
            x_parent_f: at(Vector3::new(0.0, -l_th, 0.0)),
            x_child_m: Isometry3::identity(),
            axes: vec![rot(Vector3::z(), c0)],
            coordinates: vec![CoordIndex(c0)],
        });
        // Ankle.
        let j = joints.len();
        let c0 = coords.len();
        coords.push(coord(&format!("ankle_angle_{side}"), j, true, 0.0, [deg(-90.0), deg(90.0)]));
        coords.push(coord(&format!("ankle_adduction_{side}"), j, true, 0.0, [deg(-90.0), deg(90.0)]));
        joints.push(Joint {
            name: format!("ankle_{side}"),
            kind: JointKind::Transform("CustomJoint".into()),
            parent: t,
            child: c,
            x_parent_f: at(Vector3::new(0.0, -l_sh, 0.0)),
            x_child_m: at(Vector3::new(d_heel, h_ankle, 0.0)),
            axes: vec![rot(Vector3::z(), c0), rot(Vector3::x() * m, c0 + 1)],
            coordinates: vec![CoordIndex(c0), CoordIndex(c0 + 1)],
        });
    }
    let j = joints.len();
    let c0 = coords.len();
    coords.push(coord("lumbar_extension", j, true, 0.0, [deg(-90.0), deg(90.0)]));
    joints.push(Joint {
        name: "waist".into(),
        kind: JointKind::Transform("CustomJoint".into()),
        parent: pel,
        child: tor,
        x_parent_f: at(waist),
        x_child_m: Isometry3::identity(),
        axes: vec![rot(Vector3::z(), c0)],
        coordinates: vec![CoordIndex(c0)],
    });
    b.coordinates = coords;
    b.joints = joints;
    let model = b.build()?;
    let passive = passive::default_set(&model)?;
    let vertex = h_ankle + l_sh + l_th + l_low + l_mid + l_up + l_head;
    let dims = Dimensions {
        stature_m: height_m,
        body_mass_kg: mass_kg,
        thigh_m: l_th,
        shank_m: l_sh,
        foot_m: l_ft,
        ankle_height_m: h_ankle,
        heel_to_ankle_m: d_heel,
        lower_trunk_m: l_low,
        hjc_m: hjc,
        waist_m: waist,
        vertex_height_m: vertex,
        standing_pelvis_ty_m: standing_ty,
    };
    Ok(Anthropometric { model, sex, dims, passive })
}

/// A copy of `model` scaled uniformly: every length by `length_scale`
/// (joint frames, joint translations that are functions of angles, the
/// values and ranges of translational coordinates, centres
/// of mass, markers, path points, wrap objects), masses by `mass_scale`,
/// inertias by `mass_scale · length_scale²`. Muscle parameters are left as
/// they are (OpenSim's ScaleTool would rescale fibre and tendon lengths
/// with the path; inverse dynamics does not use them).
///
/// Under dynamic similarity — time scaled by `√length_scale`, forces by
/// `mass_scale` — every generalised force of a rotational coordinate scales
/// by `mass_scale · length_scale` and of a translational one by
/// `mass_scale` (tested).
pub fn scale_model(model: &Model, length_scale: f64, mass_scale: f64) -> Result<Model> {
    if !(length_scale > 0.0 && length_scale.is_finite() && mass_scale > 0.0 && mass_scale.is_finite()) {
        return Err(ExoError::ScaleFactors { length: length_scale, mass: mass_scale });
    }
    let sl = length_scale;
    let mut m = model.clone().into_builder();
    m.name = format!("{}_scaled", model.name());
    for b in &mut m.bodies {
        b.mass_kg *= mass_scale;
        b.mass_center_m *= sl;
        b.inertia_com *= mass_scale * sl * sl;
    }
    let scale_fn = |f: &Function| -> Function { Function::Multiplier { scale: sl, inner: Box::new(f.clone()) } };
    let translational: Vec<bool> = model.coordinates().iter().map(|c| c.motion_type == MotionType::Translational).collect();
    for j in &mut m.joints {
        j.x_parent_f.translation.vector *= sl;
        j.x_child_m.translation.vector *= sl;
        for a in &mut j.axes {
            // A translation driven by a translational coordinate maps metres to
            // metres: the coordinate's values scale instead. Translations that
            // are functions of angles (e.g. gait2392's knee) or constant scale.
            if a.kind == AxisKind::Translation && !a.coordinate.is_some_and(|c| translational[c]) {
                a.function = scale_fn(&a.function);
            }
        }
    }
    for c in &mut m.coordinates {
        if c.motion_type == MotionType::Translational {
            c.default_value *= sl;
            c.range = [c.range[0] * sl, c.range[1] * sl];
        }
    }
    for mk in &mut m.markers {
        mk.location_m *= sl;
    }
    for f in &mut m.forces {
        for p in &mut f.path {
            p.location_m *= sl;
            if let sinew_model::PathPointKind::Moving { components } = &mut p.kind {
                for comp in components.iter_mut().flatten() {
                    comp.1 = scale_fn(&comp.1);
                }
            }
        }
    }
    for w in &mut m.wrap_objects {
        w.x_body_wrap.translation.vector *= sl;
        for (k, v) in w.dimensions.iter_mut() {
            if matches!(k.as_str(), "radius" | "length" | "dimensions" | "inner_radius" | "outer_radius" | "radii") {
                v.iter_mut().for_each(|x| *x *= sl);
            }
        }
    }
    Ok(m.build()?)
}

/// Stature estimated from the standing leg length of `model` at its
/// default pose: the distance between the origins of `hip_body` (hip
/// joint centre) and `ankle_body` (ankle joint centre) divided by de Leva's
/// `(thigh + shank) / stature` ratio (862.5 / 1741 for males).
pub fn estimate_stature_m(model: &Model, hip_body: &str, ankle_body: &str, sex: Sex) -> Result<f64> {
    let bi = |n: &str| model.body_index(n).ok_or_else(|| ExoError::UnknownBody { model: model.name().to_string(), body: n.to_string() });
    let (h, a) = (bi(hip_body)?, bi(ankle_body)?);
    let mut ws = sinew_model::Workspace::new(model);
    ws.forward_kinematics(model, &model.default_q())?;
    let d = (ws.x_gb[h].translation.vector - ws.x_gb[a].translation.vector).norm();
    let (href, _) = reference_subject(sex);
    let ratio = (table_row(sex, "thigh").map_or(0.0, |r| r.length_mm) + table_row(sex, "shank").map_or(0.0, |r| r.length_mm)) / href;
    Ok(d / ratio)
}

/// Per-body summary (mass, CoM, principal moments) for comparison tables.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySummary {
    pub name: String,
    pub mass_kg: f64,
    pub com_m: Vector3<f64>,
    /// Diagonal of the central inertia, kg·m².
    pub inertia_diag_kgm2: Vector3<f64>,
}

/// Summaries of all non-ground bodies of `model`.
pub fn summarize(model: &Model) -> Vec<BodySummary> {
    model
        .bodies()
        .iter()
        .skip(1)
        .map(|b| BodySummary {
            name: b.name.clone(),
            mass_kg: b.mass_kg,
            com_m: b.mass_center_m,
            inertia_diag_kgm2: Vector3::new(b.inertia_com[(0, 0)], b.inertia_com[(1, 1)], b.inertia_com[(2, 2)]),
        })
        .collect()
}
