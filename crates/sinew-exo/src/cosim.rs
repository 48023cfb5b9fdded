//! Human–exoskeleton co-simulation with the paper's zero-force controller.
//!
//! # Set-up (the paper's §3.4, Fig. 9–10, §4)
//!
//! * **Human**: the joint angles and pelvis motion are *prescribed* from gait
//!   data (IK output), through interpolating quintic splines
//!   ([`HumanMotion`]); the human is an input, as in the paper's Fig. 11–12.
//! * **Exoskeleton** ([`build_exoskeleton`]): a planar linkage per leg —
//!   thigh, shank and foot links with hip, knee and ankle pins at the human
//!   joint centres (link lengths adjusted to the wearer, Fig. 1 "A/C/D"),
//!   offset laterally — hanging from a back frame that follows the human
//!   pelvis (the back plate; its pose is prescribed, and the force the human
//!   must give it is reported). Actuators at the hips and knees; the ankles
//!   are passive. Links are uniform rods, the foot a plate under the sole.
//! * **Coupling** (Fig. 10b–c): a translational spring–damper (bushing) in
//!   the sagittal plane between each exoskeleton cuff point and the matching
//!   point of the human segment — mid-thigh, mid-shank and mid-foot.
//!   `F = K (p_h − p_e) + B (v_h − v_e)` acts on the exoskeleton, `−F` on
//!   the human. The human–machine torque `T_hm` of an exoskeleton joint is
//!   the generalised force of all cuff forces on that joint's coordinate
//!   (`Σ J_cᵀ F`), the multi-joint form of the paper's `K_h (q_h − q)`.
//! * **Load path**: in stance the exoskeleton's foot carries, straight
//!   under its ankle (a passive ankle transmits no moment), its share of the
//!   weight and inertial force of the exoskeleton and its load,
//!   `ΔF = m_exo (a_c − g)` (`a_c`: acceleration of the back frame's centre
//!   of mass), shared between the feet in proportion to the human's measured
//!   vertical ground forces.
//! * **Controller** (Eqs. 4–5): `T_act = K_p T̂_hm + K_d Ṫ̂_hm + G(q)` at the
//!   hips and knees, with `T̂_hm` the interaction torque through a
//!   first-order sensor filter (`τ_s Ṫ̂ = T_hm − T̂`, which also gives the
//!   derivative `Ṫ̂`), `G(q)` the exoskeleton's static torques (gravity and
//!   the static part of the stance load, from inverse dynamics at `q̇ = q̈ = 0`),
//!   and the torque produced through second-order actuator dynamics
//!   (`ä = ω_a² (u − a) − 2ζ_a ω_a ȧ`). Joint viscous damping `b` on every
//!   exoskeleton joint.
//!
//! The exoskeleton's free coordinates move by forward dynamics with the
//! back frame prescribed ([`sinew_id::forward_dynamics::ForwardDynamics::with_prescribed`]);
//! the state is `(q, q̇)` of the six leg joints, the four sensor states and
//! the four actuators' `(a, ȧ)` — 24 in all — integrated with Dormand–Prince
//! 5(4).
//!
//! # Gain sweep and stability
//!
//! [`sweep`] runs the walking co-simulation over a list of `K_p` (with
//! `K_d = (K_d/K_p)·K_p`) and reports the RMS interaction torque and
//! tracking error over a gait cycle; a run *diverges* if the interaction
//! torque exceeds [`DIVERGED_NM`] or the integrator fails. [`linearize`]
//! gives the Jacobian of the co-simulation's right-hand side with the human
//! frozen in a posture and no ground load (a swing-like equilibrium), whose
//! eigenvalues show where the loop loses stability in the full multi-joint
//! model; [`crate::stability`] does the same for the paper's single joint.

use nalgebra::{Complex, DMatrix, Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use rayon::prelude::*;
use sinew_id::InverseDynamics;
use sinew_id::spline::NaturalSplineSet;
use sinew_model::velocity::MotionWorkspace;
use sinew_model::{AxisKind, Body, Coordinate, Function, Joint, JointKind, Model, ModelBuilder, MotionType, TransformAxis};

use crate::anthropometry::Anthropometric;
use crate::gait::VerticalForces;
use crate::stability::{ControlHardware, Gains, SingleJoint};
use crate::{ExoError, Result};
use sinew_id::forward_dynamics::ForwardDynamics;
use sinew_id::integrators::{Dopri5, Flow, OdeSystem};
use sinew_model::{BodyIndex, CoordIndex};

/// Interaction torque (N·m) beyond which a run counts as diverged.
pub const DIVERGED_NM: f64 = 2000.0;

/// Exoskeleton and coupling parameters (all SI).
///
/// Defaults (our choices; the paper gives no numbers): link masses of a
/// hip–knee exoskeleton (5 kg back frame, 2.5 kg thigh, 2 kg shank, 1 kg
/// foot plate: 16 kg without load), 0.5 N·m·s/rad joint damping, cuffs of
/// 5 kN/m and 100 N·s/m (strap and soft tissue), a stiffer foot strap
/// (10 kN/m, 100 N·s/m), cuffs at mid-segment, and `K_d/K_p = 5 ms`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExoParams {
    pub frame_mass_kg: f64,
    pub thigh_mass_kg: f64,
    pub shank_mass_kg: f64,
    pub foot_mass_kg: f64,
    /// Lateral distance of the exoskeleton joints outside the human's, m.
    pub lateral_offset_m: f64,
    /// Viscous damping of every exoskeleton joint, N·m·s/rad.
    pub joint_damping_nms: f64,
    /// Thigh and shank cuffs, N/m and N·s/m.
    pub cuff_stiffness_n_per_m: f64,
    pub cuff_damping_ns_per_m: f64,
    /// Foot strap, N/m and N·s/m.
    pub foot_stiffness_n_per_m: f64,
    pub foot_damping_ns_per_m: f64,
    /// Cuff position along the thigh and shank (fraction of length from the proximal joint).
    pub cuff_fraction: f64,
    pub hardware: ControlHardware,
    /// `K_d / K_p`, s.
    pub kd_per_kp_s: f64,
}

impl Default for ExoParams {
    fn default() -> Self {
        Self {
            frame_mass_kg: 5.0,
            thigh_mass_kg: 2.5,
            shank_mass_kg: 2.0,
            foot_mass_kg: 1.0,
            lateral_offset_m: 0.10,
            joint_damping_nms: 0.5,
            cuff_stiffness_n_per_m: 5.0e3,
            cuff_damping_ns_per_m: 100.0,
            foot_stiffness_n_per_m: 1.0e4,
            foot_damping_ns_per_m: 100.0,
            cuff_fraction: 0.5,
            hardware: ControlHardware::default(),
            kd_per_kp_s: 0.005,
        }
    }
}

/// A load carried on the exoskeleton's back frame (or the human torso).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct Load {
    pub mass_kg: f64,
    /// Centre of mass in the pelvis frame (exoskeleton) or torso frame (human), m.
    pub com_m: [f64; 3],
    /// Principal central inertia, kg·m².
    pub inertia_kgm2: [f64; 3],
}

/// One bushing between the exoskeleton and the human.
#[derive(Debug, Clone, PartialEq)]
pub struct Cuff {
    pub name: String,
    pub exo_body: BodyIndex,
    pub exo_point_m: Vector3<f64>,
    pub human_body: BodyIndex,
    pub human_point_m: Vector3<f64>,
    pub stiffness_n_per_m: f64,
    pub damping_ns_per_m: f64,
}

/// The exoskeleton model and its coupling to a human model.
#[derive(Debug, Clone)]
pub struct Exoskeleton {
    pub model: Model,
    /// Exoskeleton coordinates prescribed from the human pelvis, and the
    /// matching human coordinates.
    pub prescribed: Vec<(CoordIndex, CoordIndex)>,
    /// Free exoskeleton coordinates and the matching human coordinates
    /// (`hip_flexion`, `knee_angle`, `ankle_angle` of each side).
    pub joints: Vec<(CoordIndex, CoordIndex)>,
    /// Actuated exoskeleton coordinates (hips and knees), indices into `model.coordinates`.
    pub actuated: Vec<CoordIndex>,
    pub cuffs: Vec<Cuff>,
    /// Exoskeleton feet (body index) and the ground-force share index (0 right, 1 left).
    pub feet: Vec<(BodyIndex, usize)>,
    /// Total mass including the load, kg.
    pub total_mass_kg: f64,
    /// Centre of mass of the back frame with its load, in the pelvis frame, m.
    pub frame_com_m: Vector3<f64>,
    /// The human body the back frame follows (the pelvis).
    pub human_pelvis: BodyIndex,
    pub params: ExoParams,
}

fn rz(coord: usize) -> TransformAxis {
    TransformAxis {
        kind: AxisKind::Rotation,
        axis: Unit::new_normalize(Vector3::z()),
        coordinate: Some(CoordIndex(coord)),
        function: Function::Linear { slope: 1.0, intercept: 0.0 },
    }
}

fn at(v: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(v), UnitQuaternion::identity())
}

fn rod(name: &str, mass: f64, length: f64) -> Body {
    // Uniform rod along −y from the joint: CoM at the middle, I = m L²/12 about x and z.
    let i = mass * length * length / 12.0;
    Body {
        name: name.into(),
        mass_kg: mass,
        mass_center_m: Vector3::new(0.0, -0.5 * length, 0.0),
        inertia_com: Matrix3::from_diagonal(&Vector3::new(i, 1e-4 * mass, i)),
    }
}

/// Build the exoskeleton for the anthropometric `human` (module docs).
pub fn build_exoskeleton(human: &Anthropometric, p: &ExoParams, load: Option<&Load>) -> Result<Exoskeleton> {
    for (n, v) in [
        ("frame mass", p.frame_mass_kg),
        ("thigh mass", p.thigh_mass_kg),
        ("shank mass", p.shank_mass_kg),
        ("foot mass", p.foot_mass_kg),
        ("cuff stiffness", p.cuff_stiffness_n_per_m),
        ("foot strap stiffness", p.foot_stiffness_n_per_m),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(ExoError::Parameter { parameter: format!("exoskeleton {n}"), value: v, allowed: "positive", unit: "" });
        }
    }
    if !(0.05..=0.95).contains(&p.cuff_fraction) {
        return Err(ExoError::Parameter { parameter: "cuff fraction".into(), value: p.cuff_fraction, allowed: "within 0.05–0.95", unit: "" });
    }
    let d = &human.dims;
    let hm = &human.model;
    let mut frame_mass = p.frame_mass_kg;
    // Back frame: a box of the frame mass centred 0.1 m behind and 0.2 m above the hip centres.
    let frame_com = Vector3::new(d.hjc_m.x - 0.10, d.hjc_m.y + 0.20, 0.0);
    let mut frame = crate::anthropometry::Segment {
        mass_kg: p.frame_mass_kg,
        com_m: frame_com,
        inertia_kgm2: Matrix3::from_diagonal(&Vector3::new(0.1, 0.05, 0.1)) * (p.frame_mass_kg / 5.0),
    };
    if let Some(l) = load {
        if !(l.mass_kg > 0.0) {
            return Err(ExoError::Parameter { parameter: "load mass".into(), value: l.mass_kg, allowed: "positive", unit: " kg" });
        }
        frame = crate::anthropometry::Segment::combine(&[
            frame,
            crate::anthropometry::Segment {
                mass_kg: l.mass_kg,
                com_m: Vector3::from(l.com_m),
                inertia_kgm2: Matrix3::from_diagonal(&Vector3::from(l.inertia_kgm2)),
            },
        ]);
        frame_mass += l.mass_kg;
    }
    let mut b = ModelBuilder::new(format!("exoskeleton_for_{}", hm.name()));
    let fr = b.add_body(Body { name: "exo_frame".into(), mass_kg: frame.mass_kg, mass_center_m: frame.com_m, inertia_com: frame.inertia_kgm2 })?;
    let mut coords = Vec::new();
    let mut joints = Vec::new();
    let c = |name: &str, joint: usize, rotational: bool, default: f64| Coordinate {
        name: name.into(),
        motion_type: if rotational { MotionType::Rotational } else { MotionType::Translational },
        default_value: default,
        range: if rotational { [-3.2, 3.2] } else { [-10.0, 10.0] },
        clamped: false,
        locked: false,
        joint,
    };
    coords.push(c("pelvis_tilt", 0, true, 0.0));
    coords.push(c("pelvis_tx", 0, false, 0.0));
    coords.push(c("pelvis_ty", 0, false, d.standing_pelvis_ty_m));
    joints.push(Joint {
        name: "exo_back".into(),
        kind: JointKind::Transform("PlanarJoint".into()),
        parent: BodyIndex::GROUND,
        child: fr,
        x_parent_f: Isometry3::identity(),
        x_child_m: Isometry3::identity(),
        axes: vec![
            rz(0),
            TransformAxis {
                kind: AxisKind::Translation,
                axis: Unit::new_normalize(Vector3::x()),
                coordinate: Some(CoordIndex(1)),
                function: Function::Linear { slope: 1.0, intercept: 0.0 },
            },
            TransformAxis {
                kind: AxisKind::Translation,
                axis: Unit::new_normalize(Vector3::y()),
                coordinate: Some(CoordIndex(2)),
                function: Function::Linear { slope: 1.0, intercept: 0.0 },
            },
        ],
        coordinates: vec![CoordIndex(0), CoordIndex(1), CoordIndex(2)],
    });
    let plate_i = p.foot_mass_kg * d.foot_m * d.foot_m / 12.0;
    let mut sides = Vec::new();
    for side in ["r", "l"] {
        let sgn = if side == "r" { 1.0 } else { -1.0 };
        let th = b.add_body(rod(&format!("exo_thigh_{side}"), p.thigh_mass_kg, d.thigh_m))?;
        let sh = b.add_body(rod(&format!("exo_shank_{side}"), p.shank_mass_kg, d.shank_m))?;
        let ft = b.add_body(Body {
            name: format!("exo_foot_{side}"),
            mass_kg: p.foot_mass_kg,
            // Plate under the sole: from the heel to the toe tip, ankle height below the ankle.
            mass_center_m: Vector3::new(0.5 * d.foot_m - d.heel_to_ankle_m, -d.ankle_height_m, 0.0),
            inertia_com: Matrix3::from_diagonal(&Vector3::new(1e-3 * p.foot_mass_kg, plate_i, plate_i)),
        })?;
        let base = coords.len();
        let jh = joints.len();
        coords.push(c(&format!("hip_flexion_{side}"), jh, true, 0.0));
        coords.push(c(&format!("knee_angle_{side}"), jh + 1, true, 0.0));
        coords.push(c(&format!("ankle_angle_{side}"), jh + 2, true, 0.0));
        let z = sgn * (d.hjc_m.z + p.lateral_offset_m);
        joints.push(Joint {
            name: format!("exo_hip_{side}"),
            kind: JointKind::Transform("PinJoint".into()),
            parent: fr,
            child: th,
            x_parent_f: at(Vector3::new(d.hjc_m.x, d.hjc_m.y, z)),
            x_child_m: Isometry3::identity(),
            axes: vec![rz(base)],
            coordinates: vec![CoordIndex(base)],
        });
        joints.push(Joint {
            name: format!("exo_knee_{side}"),
            kind: JointKind::Transform("PinJoint".into()),
            parent: th,
            child: sh,
            x_parent_f: at(Vector3::new(0.0, -d.thigh_m, 0.0)),
            x_child_m: Isometry3::identity(),
            axes: vec![rz(base + 1)],
            coordinates: vec![CoordIndex(base + 1)],
        });
        joints.push(Joint {
            name: format!("exo_ankle_{side}"),
            kind: JointKind::Transform("PinJoint".into()),
            parent: sh,
            child: ft,
            x_parent_f: at(Vector3::new(0.0, -d.shank_m, 0.0)),
            x_child_m: Isometry3::identity(),
            axes: vec![rz(base + 2)],
            coordinates: vec![CoordIndex(base + 2)],
        });
        sides.push((side, th, sh, ft));
    }
    b.coordinates = coords;
    b.joints = joints;
    let model = b.build()?;
    let hc = |n: &str| hm.coordinate_index(n).ok_or_else(|| ExoError::UnknownCoordinate { model: hm.name().to_string(), coordinate: n.to_string() });
    let ec = |n: &str| model.coordinate_index(n).ok_or_else(|| ExoError::UnknownCoordinate { model: model.name().to_string(), coordinate: n.to_string() });
    let hb = |n: &str| hm.body_index(n).ok_or_else(|| ExoError::UnknownBody { model: hm.name().to_string(), body: n.to_string() });
    let mut prescribed = Vec::new();
    for n in ["pelvis_tilt", "pelvis_tx", "pelvis_ty"] {
        prescribed.push((ec(n)?, hc(n)?));
    }
    let mut jmap = Vec::new();
    let mut actuated = Vec::new();
    let mut cuffs = Vec::new();
    let mut feet = Vec::new();
    let f = p.cuff_fraction;
    for (k, (side, th, sh, ft)) in sides.iter().enumerate() {
        for n in ["hip_flexion", "knee_angle", "ankle_angle"] {
            let name = format!("{n}_{side}");
            jmap.push((ec(&name)?, hc(&name)?));
        }
        actuated.push(ec(&format!("hip_flexion_{side}"))?);
        actuated.push(ec(&format!("knee_angle_{side}"))?);
        cuffs.push(Cuff {
            name: format!("thigh_{side}"),
            exo_body: *th,
            exo_point_m: Vector3::new(0.0, -f * d.thigh_m, 0.0),
            human_body: hb(&format!("femur_{side}"))?,
            human_point_m: Vector3::new(0.0, -f * d.thigh_m, 0.0),
            stiffness_n_per_m: p.cuff_stiffness_n_per_m,
            damping_ns_per_m: p.cuff_damping_ns_per_m,
        });
        cuffs.push(Cuff {
            name: format!("shank_{side}"),
            exo_body: *sh,
            exo_point_m: Vector3::new(0.0, -f * d.shank_m, 0.0),
            human_body: hb(&format!("tibia_{side}"))?,
            human_point_m: Vector3::new(0.0, -f * d.shank_m, 0.0),
            stiffness_n_per_m: p.cuff_stiffness_n_per_m,
            damping_ns_per_m: p.cuff_damping_ns_per_m,
        });
        // Mid-foot, half the ankle height above the sole; the human foot
        // frame has its origin at the heel on the sole, the ankle at
        // (heel_to_ankle, ankle_height).
        let rel = Vector3::new(0.5 * d.foot_m - d.heel_to_ankle_m, -0.5 * d.ankle_height_m, 0.0);
        cuffs.push(Cuff {
            name: format!("foot_{side}"),
            exo_body: *ft,
            exo_point_m: rel,
            human_body: hb(&format!("calcn_{side}"))?,
            human_point_m: rel + Vector3::new(d.heel_to_ankle_m, d.ankle_height_m, 0.0),
            stiffness_n_per_m: p.foot_stiffness_n_per_m,
            damping_ns_per_m: p.foot_damping_ns_per_m,
        });
        feet.push((*ft, k));
    }
    let total = frame_mass + 2.0 * (p.thigh_mass_kg + p.shank_mass_kg + p.foot_mass_kg);
    let human_pelvis = hb("pelvis")?;
    Ok(Exoskeleton { model, prescribed, joints: jmap, actuated, cuffs, feet, total_mass_kg: total, frame_com_m: frame.com_m, human_pelvis, params: *p })
}

/// Prescribed human motion: every coordinate of the human model through
/// an interpolating quintic spline of the prepared trajectory, or a frozen
/// posture.
#[derive(Debug, Clone)]
pub struct HumanMotion {
    spline: Option<NaturalSplineSet>,
    frozen: Vec<f64>,
    pub t_range_s: [f64; 2],
}

impl HumanMotion {
    pub fn from_trajectory(traj: &sinew_id::preprocess::CoordinateTrajectory) -> Result<Self> {
        let nq = traj.q.first().map_or(0, |q| q.len());
        let cols: Vec<Vec<f64>> = (0..nq).map(|c| traj.q.iter().map(|q| q[c]).collect()).collect();
        let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        let spline = NaturalSplineSet::fit(3, &traj.times_s, &refs)?;
        let t = &traj.times_s;
        Ok(Self { spline: Some(spline), frozen: Vec::new(), t_range_s: [t[0], t[t.len() - 1]] })
    }

    pub fn frozen(q: &[f64]) -> Self {
        Self { spline: None, frozen: q.to_vec(), t_range_s: [f64::NEG_INFINITY, f64::INFINITY] }
    }

    pub fn eval(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        match &self.spline {
            Some(s) => {
                for c in 0..q.len() {
                    let (a, b, cc) = s.eval3(c, t);
                    q[c] = a;
                    qd[c] = b;
                    qdd[c] = cc;
                }
            }
            None => {
                q.copy_from_slice(&self.frozen);
                qd.iter_mut().for_each(|v| *v = 0.0);
                qdd.iter_mut().for_each(|v| *v = 0.0);
            }
        }
    }
}

/// Where the stance load comes from.
#[derive(Debug, Clone)]
pub enum GroundShares {
    /// No ground load on the exoskeleton (swing-like; for linearisation).
    None,
    /// Shares of the human's measured vertical ground forces.
    Measured(VerticalForces),
}

impl GroundShares {
    fn at(&self, t: f64) -> [f64; 2] {
        match self {
            GroundShares::None => [0.0, 0.0],
            GroundShares::Measured(v) => v.shares(t),
        }
    }
}

/// Diagnostics of the co-simulation at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub t_s: f64,
    /// Human and exoskeleton angles of the free joints (order of [`Exoskeleton::joints`]), rad.
    pub q_human: Vec<f64>,
    pub q_exo: Vec<f64>,
    /// Interaction torque on each free exoskeleton joint, N·m.
    pub t_hm: Vec<f64>,
    /// Actuator torque produced and static term `G` (order of [`Exoskeleton::actuated`]), N·m.
    pub t_act: Vec<f64>,
    pub g: Vec<f64>,
    /// Force of each cuff on the exoskeleton (ground axes, N) and the human
    /// point it acts at (ground, m).
    pub cuff_force_n: Vec<Vector3<f64>>,
    pub cuff_human_point_m: Vec<Vector3<f64>>,
    /// Force (N, ground x and y) and moment about the pelvis origin (N·m, z)
    /// the human gives the back frame.
    pub back_force_n: [f64; 2],
    pub back_moment_nm: f64,
    pub pelvis_origin_m: Vector3<f64>,
    /// Ground force on each exoskeleton foot, N.
    pub exo_grf_n: Vec<Vector3<f64>>,
}

/// The co-simulation as an ODE system (module docs).
pub struct CoSim<'a> {
    pub human: &'a Model,
    pub motion: &'a HumanMotion,
    pub exo: &'a Exoskeleton,
    pub shares: &'a GroundShares,
    pub gains: Gains,
    fd: ForwardDynamics,
    mw_e: MotionWorkspace,
    mw_h: MotionWorkspace,
    id_g: InverseDynamics,
    qh: Vec<f64>,
    qdh: Vec<f64>,
    qddh: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    genf: Vec<f64>,
    forces: Vec<Vector3<f64>>,
    pe: Vec<Vector3<f64>>,
    ph: Vec<Vector3<f64>>,
    grf: Vec<(BodyIndex, Vector3<f64>, Vector3<f64>)>,
}

impl<'a> CoSim<'a> {
    pub fn new(human: &'a Model, motion: &'a HumanMotion, exo: &'a Exoskeleton, shares: &'a GroundShares, gains: Gains) -> Result<Self> {
        let pres: Vec<CoordIndex> = exo.prescribed.iter().map(|p| p.0).collect();
        let ne = exo.model.nq();
        let nh = human.nq();
        Ok(Self {
            human,
            motion,
            exo,
            shares,
            gains,
            fd: ForwardDynamics::with_prescribed(&exo.model, &pres)?,
            mw_e: MotionWorkspace::new(&exo.model),
            mw_h: MotionWorkspace::new(human),
            id_g: InverseDynamics::new(&exo.model),
            qh: vec![0.0; nh],
            qdh: vec![0.0; nh],
            qddh: vec![0.0; nh],
            q: vec![0.0; ne],
            qd: vec![0.0; ne],
            qdd: vec![0.0; ne],
            tau: vec![0.0; ne],
            genf: vec![0.0; ne],
            forces: vec![Vector3::zeros(); exo.cuffs.len()],
            pe: vec![Vector3::zeros(); exo.cuffs.len()],
            ph: vec![Vector3::zeros(); exo.cuffs.len()],
            grf: Vec::new(),
        })
    }

    fn nj(&self) -> usize {
        self.exo.joints.len()
    }

    fn na(&self) -> usize {
        self.exo.actuated.len()
    }

    /// The state with the exoskeleton aligned with the human at `t`, at
    /// rest relative to it, sensors at zero and actuators at `G(q)`.
    pub fn aligned_state(&mut self, t: f64) -> Result<Vec<f64>> {
        let (nj, na) = (self.nj(), self.na());
        let mut y = vec![0.0; 2 * nj + 3 * na];
        self.motion.eval(t, &mut self.qh, &mut self.qdh, &mut self.qddh);
        for (k, &(_, h)) in self.exo.joints.iter().enumerate() {
            y[k] = self.qh[h];
            y[nj + k] = self.qdh[h];
        }
        self.load_state(t, &y);
        let g = self.static_torques(t)?;
        for k in 0..na {
            y[2 * nj + na + k] = g[k];
        }
        Ok(y)
    }

    fn load_state(&mut self, t: f64, y: &[f64]) {
        self.motion.eval(t, &mut self.qh, &mut self.qdh, &mut self.qddh);
        for &(e, h) in &self.exo.prescribed {
            self.q[e] = self.qh[h];
            self.qd[e] = self.qdh[h];
            self.qdd[e] = self.qddh[h];
        }
        let nj = self.nj();
        for (k, &(e, _)) in self.exo.joints.iter().enumerate() {
            self.q[e] = y[k];
            self.qd[e] = y[nj + k];
        }
    }

    /// Exoskeleton static torques `G(q)` of the actuated joints: gravity and
    /// the static stance load (module docs).
    fn static_torques(&mut self, t: f64) -> Result<Vec<f64>> {
        let ne = self.exo.model.nq();
        let zero = vec![0.0; ne];
        let m = &self.exo.model;
        self.id_g.set_state(m, &self.q, &zero, &zero)?;
        self.id_g.clear_loads();
        let shares = self.shares.at(t);
        let w = -self.id_g.gravity * self.exo.total_mass_kg;
        for &(foot, k) in &self.exo.feet {
            if shares[k] > 0.0 {
                let p = self.id_g.kin.motion.point(foot, &Vector3::zeros());
                self.id_g.add_force_at_point(foot, &p, &(w * shares[k]));
            }
        }
        self.id_g.solve(m, &mut self.genf);
        Ok(self.exo.actuated.iter().map(|&c| self.genf[c]).collect())
    }

    /// Cuff forces and interaction torques at the loaded state; fills
    /// `forces`, `pe`, `ph` and returns `T_hm` on every exo coordinate.
    fn interaction(&mut self) -> Result<Vec<f64>> {
        let m = &self.exo.model;
        let ne = m.nq();
        let zero = vec![0.0; ne];
        self.mw_e.update(m, &self.q, &self.qd, &zero)?;
        self.mw_h.update(self.human, &self.qh, &self.qdh, &self.qddh)?;
        let mut t_hm = vec![0.0; ne];
        for (i, c) in self.exo.cuffs.iter().enumerate() {
            let pe = self.mw_e.point(c.exo_body, &c.exo_point_m);
            let ve = self.mw_e.point_velocity(c.exo_body, &c.exo_point_m);
            let ph = self.mw_h.point(c.human_body, &c.human_point_m);
            let vh = self.mw_h.point_velocity(c.human_body, &c.human_point_m);
            let mut f = (ph - pe) * c.stiffness_n_per_m + (vh - ve) * c.damping_ns_per_m;
            f.z = 0.0;
            self.forces[i] = f;
            self.pe[i] = pe;
            self.ph[i] = ph;
            // Generalised force of f at pe on every joint from ground to the cuff's body.
            for &ji in m.support(c.exo_body) {
                let om = self.mw_e.o_m[ji];
                for col in &self.mw_e.columns[ji] {
                    t_hm[col.coord] += col.w.dot(&(pe - om).cross(&f)) + col.v.dot(&f);
                }
            }
        }
        Ok(t_hm)
    }

    /// Ground forces on the exoskeleton feet at `t`: (foot, point, force).
    fn ground_forces(&mut self, t: f64) {
        self.grf.clear();
        let shares = self.shares.at(t);
        if shares == [0.0, 0.0] {
            return;
        }
        let pel = self.exo.prescribed_body_human();
        let a = self.mw_h.point_acceleration(pel, &self.exo.frame_com_m);
        let df = (a - self.mw_h_gravity()) * self.exo.total_mass_kg;
        for &(foot, k) in &self.exo.feet {
            if shares[k] > 0.0 {
                let p = self.mw_e.point(foot, &Vector3::zeros());
                self.grf.push((foot, p, df * shares[k]));
            }
        }
    }

    fn mw_h_gravity(&self) -> Vector3<f64> {
        self.human.gravity()
    }

    /// Everything at `(t, y)`: `dy` (if given) and the diagnostics.
    fn evaluate(&mut self, t: f64, y: &[f64], dy: Option<&mut [f64]>) -> Result<Sample> {
        let (nj, na) = (self.nj(), self.na());
        self.load_state(t, y);
        let t_hm_all = self.interaction()?;
        let g = self.static_torques(t)?;
        self.ground_forces(t);
        let hw = self.exo.params.hardware;
        let (w, z, ts) = (hw.omega_a(), hw.actuator_damping_ratio, hw.tau_s());
        let base = 2 * nj;
        let mut u = vec![0.0; na];
        let mut t_act = vec![0.0; na];
        let mut dsens = vec![0.0; na];
        let mut da = vec![0.0; na];
        let mut dad = vec![0.0; na];
        for (k, &c) in self.exo.actuated.iter().enumerate() {
            let that = y[base + k];
            let deriv = (t_hm_all[c] - that) / ts;
            dsens[k] = deriv;
            u[k] = self.gains.kp * that + self.gains.kd_s * deriv + g[k];
            let (a, ad) = (y[base + na + k], y[base + 2 * na + k]);
            t_act[k] = a;
            da[k] = ad;
            dad[k] = w * w * (u[k] - a) - 2.0 * z * w * ad;
        }
        self.tau.iter_mut().for_each(|v| *v = 0.0);
        for (k, &c) in self.exo.actuated.iter().enumerate() {
            self.tau[c] = t_act[k];
        }
        let b = self.exo.params.joint_damping_nms;
        for &(e, _) in &self.exo.joints {
            self.tau[e] -= b * self.qd[e];
        }
        let (forces, cuffs, pe, grf) = (&self.forces, &self.exo.cuffs, &self.pe, &self.grf);
        self.fd.accelerations(&self.exo.model, &self.q, &self.qd, &self.tau, &mut self.qdd, |id| {
            for (i, c) in cuffs.iter().enumerate() {
                id.add_force_at_point(c.exo_body, &pe[i], &forces[i]);
            }
            for (foot, p, f) in grf {
                id.add_force_at_point(*foot, p, f);
            }
        })?;
        if let Some(dy) = dy {
            for (k, &(e, _)) in self.exo.joints.iter().enumerate() {
                dy[k] = self.qd[e];
                dy[nj + k] = self.qdd[e];
            }
            for k in 0..na {
                dy[base + k] = dsens[k];
                dy[base + na + k] = da[k];
                dy[base + 2 * na + k] = dad[k];
            }
            return Ok(Sample::empty());
        }
        // Back-frame force: generalised forces of the prescribed coordinates.
        let mut id = InverseDynamics::new(&self.exo.model);
        id.set_state(&self.exo.model, &self.q, &self.qd, &self.qdd)?;
        id.clear_loads();
        for (i, c) in cuffs.iter().enumerate() {
            id.add_force_at_point(c.exo_body, &pe[i], &forces[i]);
        }
        for (foot, p, f) in grf {
            id.add_force_at_point(*foot, p, f);
        }
        let mut genf = vec![0.0; self.exo.model.nq()];
        id.solve(&self.exo.model, &mut genf);
        let [c_tilt, c_tx, c_ty] = [self.exo.prescribed[0].0, self.exo.prescribed[1].0, self.exo.prescribed[2].0];
        let pel = self.exo.prescribed_body_human();
        Ok(Sample {
            t_s: t,
            q_human: self.exo.joints.iter().map(|&(_, h)| self.qh[h]).collect(),
            q_exo: self.exo.joints.iter().map(|&(e, _)| self.q[e]).collect(),
            t_hm: self.exo.joints.iter().map(|&(e, _)| t_hm_all[e]).collect(),
            t_act,
            g,
            cuff_force_n: forces.clone(),
            cuff_human_point_m: self.ph.clone(),
            back_force_n: [genf[c_tx], genf[c_ty]],
            back_moment_nm: genf[c_tilt],
            pelvis_origin_m: self.mw_h.pos[pel],
            exo_grf_n: {
                let mut v = vec![Vector3::zeros(); self.exo.feet.len()];
                for (foot, _, f) in grf {
                    if let Some(k) = self.exo.feet.iter().position(|x| x.0 == *foot) {
                        v[k] = *f;
                    }
                }
                v
            },
        })
    }

    /// Diagnostics at `(t, y)`.
    pub fn sample(&mut self, t: f64, y: &[f64]) -> Result<Sample> {
        self.evaluate(t, y, None)
    }
}

impl Sample {
    fn empty() -> Self {
        Sample {
            t_s: 0.0,
            q_human: Vec::new(),
            q_exo: Vec::new(),
            t_hm: Vec::new(),
            t_act: Vec::new(),
            g: Vec::new(),
            cuff_force_n: Vec::new(),
            cuff_human_point_m: Vec::new(),
            back_force_n: [0.0; 2],
            back_moment_nm: 0.0,
            pelvis_origin_m: Vector3::zeros(),
            exo_grf_n: Vec::new(),
        }
    }
}

impl Exoskeleton {
    /// Human body the back frame follows (the pelvis).
    fn prescribed_body_human(&self) -> BodyIndex {
        self.human_pelvis
    }
}

impl OdeSystem for CoSim<'_> {
    type Error = ExoError;

    fn dim(&self) -> usize {
        2 * self.nj() + 3 * self.na()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<()> {
        self.evaluate(t, y, Some(dy)).map(|_| ())
    }
}

/// Result of one co-simulation run.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub gains: Gains,
    pub samples: Vec<Sample>,
    /// The run stopped because it diverged (or the integrator failed).
    pub diverged: bool,
    pub message: Option<String>,
    pub stats: sinew_id::integrators::IntegrationStats,
}

/// Integrator settings for the co-simulation.
pub fn cosim_integrator() -> Dopri5 {
    Dopri5 { rtol: 1e-6, atol: 1e-8, h_max: 2e-3, h_min: 1e-10, max_steps: 3_000_000, h_init: Some(1e-4) }
}

/// Run the co-simulation from `t0` to `t1`, sampling at `times` (within `[t0, t1]`).
#[allow(clippy::too_many_arguments)]
pub fn run(human: &Model, motion: &HumanMotion, exo: &Exoskeleton, shares: &GroundShares, gains: Gains, t0: f64, t1: f64, times: &[f64]) -> Result<RunResult> {
    let mut sim = CoSim::new(human, motion, exo, shares, gains)?;
    let y0 = sim.aligned_state(t0)?;
    let nj = sim.nj();
    let na = sim.na();
    let mut states: Vec<(f64, Vec<f64>)> = Vec::new();
    let stops: Vec<f64> = times.iter().copied().filter(|&t| t > t0 && t <= t1).collect();
    let is_stop = |t: f64| stops.binary_search_by(|s| s.total_cmp(&t)).is_ok();
    let mut diverged = false;
    let res = cosim_integrator().integrate(&mut sim, t0, &y0, t1, &stops, |t, y| {
        let sens = &y[2 * nj..2 * nj + na];
        if sens.iter().any(|v| v.abs() > DIVERGED_NM || !v.is_finite()) || y[..nj].iter().any(|v| v.abs() > 10.0) {
            diverged = true;
            return Flow::Stop;
        }
        if t == t0 || is_stop(t) {
            states.push((t, y.to_vec()));
        }
        Flow::Continue
    });
    let (stats, message) = match res {
        Ok(s) => (s, None),
        Err(e) => {
            diverged = true;
            (sinew_id::integrators::IntegrationStats::default(), Some(e.to_string()))
        }
    };
    let mut samples = Vec::with_capacity(states.len());
    for (t, y) in &states {
        samples.push(sim.sample(*t, y)?);
    }
    Ok(RunResult { gains, samples, diverged, message, stats })
}

/// Summary of a run over `[t0, t1]` (a gait cycle).
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    pub kp: f64,
    pub kd_s: f64,
    pub diverged: bool,
    /// RMS interaction torque per free joint (order of [`Exoskeleton::joints`]), N·m.
    pub rms_t_hm: Vec<f64>,
    pub peak_t_hm: Vec<f64>,
    /// RMS of `q − q_h` per joint, rad.
    pub rms_error_rad: Vec<f64>,
    /// Peak vertical back-frame force the human gives, N (positive = holding the frame up).
    pub peak_back_vertical_n: f64,
    pub mean_back_vertical_n: f64,
    /// Peak actuator torque per actuated joint, N·m.
    pub peak_t_act: Vec<f64>,
    pub steps: usize,
}

pub fn summarize(r: &RunResult, t0: f64, t1: f64) -> RunSummary {
    let s: Vec<&Sample> = r.samples.iter().filter(|s| s.t_s >= t0 - 1e-9 && s.t_s <= t1 + 1e-9).collect();
    let nj = r.samples.first().map_or(0, |s| s.t_hm.len());
    let na = r.samples.first().map_or(0, |s| s.t_act.len());
    let rms = |f: &dyn Fn(&Sample) -> f64| {
        if s.is_empty() { f64::NAN } else { (s.iter().map(|x| f(x).powi(2)).sum::<f64>() / s.len() as f64).sqrt() }
    };
    let peak = |f: &dyn Fn(&Sample) -> f64| s.iter().map(|x| f(x).abs()).fold(if s.is_empty() { f64::NAN } else { 0.0 }, f64::max);
    RunSummary {
        kp: r.gains.kp,
        kd_s: r.gains.kd_s,
        diverged: r.diverged,
        rms_t_hm: (0..nj).map(|k| rms(&|x: &Sample| x.t_hm[k])).collect(),
        peak_t_hm: (0..nj).map(|k| peak(&|x: &Sample| x.t_hm[k])).collect(),
        rms_error_rad: (0..nj).map(|k| rms(&|x: &Sample| x.q_exo[k] - x.q_human[k])).collect(),
        peak_back_vertical_n: s.iter().map(|x| x.back_force_n[1]).fold(f64::NEG_INFINITY, f64::max),
        mean_back_vertical_n: if s.is_empty() { f64::NAN } else { s.iter().map(|x| x.back_force_n[1]).sum::<f64>() / s.len() as f64 },
        peak_t_act: (0..na).map(|k| peak(&|x: &Sample| x.t_act[k])).collect(),
        steps: r.stats.steps,
    }
}

/// Run the walking co-simulation for each `K_p` (in parallel).
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    human: &Model,
    motion: &HumanMotion,
    exo: &Exoskeleton,
    shares: &GroundShares,
    kps: &[f64],
    t0: f64,
    t1: f64,
    times: &[f64],
) -> Result<Vec<RunResult>> {
    kps.par_iter().map(|&kp| run(human, motion, exo, shares, Gains { kp, kd_s: exo.params.kd_per_kp_s * kp }, t0, t1, times)).collect()
}

/// Jacobian `∂ẏ/∂y` of the co-simulation at `(t, y)` by central differences
/// (step `1e-6 · max(1, |yᵢ|)`).
pub fn jacobian(sim: &mut CoSim, t: f64, y: &[f64]) -> Result<DMatrix<f64>> {
    let n = y.len();
    let mut jac = DMatrix::zeros(n, n);
    let mut yp = y.to_vec();
    let (mut f1, mut f2) = (vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let h = 1e-6 * y[i].abs().max(1.0);
        yp[i] = y[i] + h;
        sim.rhs(t, &yp, &mut f1)?;
        yp[i] = y[i] - h;
        sim.rhs(t, &yp, &mut f2)?;
        yp[i] = y[i];
        for r in 0..n {
            jac[(r, i)] = (f1[r] - f2[r]) / (2.0 * h);
        }
    }
    Ok(jac)
}

/// Eigenvalues of the co-simulation linearised about the aligned state
/// with the human frozen in posture `q_human` and no ground load (module docs).
pub fn linearized_poles(human: &Model, q_human: &[f64], exo: &Exoskeleton, gains: Gains) -> Result<Vec<Complex<f64>>> {
    let motion = HumanMotion::frozen(q_human);
    let shares = GroundShares::None;
    let mut sim = CoSim::new(human, &motion, exo, &shares, gains)?;
    let y = sim.aligned_state(0.0)?;
    let j = jacobian(&mut sim, 0.0, &y)?;
    Ok(j.complex_eigenvalues().iter().copied().collect())
}

/// Smallest `K_p` at which the linearised multi-joint loop has a pole with
/// positive real part (bisection to 1e-4 relative on a log grid up to `kp_max`).
pub fn linearized_critical_kp(human: &Model, q_human: &[f64], exo: &Exoskeleton, kp_max: f64) -> Result<Option<f64>> {
    let unstable = |kp: f64| -> Result<bool> {
        let p = linearized_poles(human, q_human, exo, Gains { kp, kd_s: exo.params.kd_per_kp_s * kp })?;
        Ok(p.iter().any(|z| z.re > 1e-6))
    };
    if unstable(0.0)? {
        return Ok(Some(0.0));
    }
    let n = 60;
    let mut prev = 0.0;
    for i in 0..=n {
        let kp = 0.1 * (kp_max / 0.1).powf(i as f64 / n as f64);
        if unstable(kp)? {
            let (mut a, mut b) = (prev, kp);
            while b - a > 1e-4 * b {
                let m = 0.5 * (a + b);
                if unstable(m)? { b = m } else { a = m }
            }
            return Ok(Some(b));
        }
        prev = kp;
    }
    Ok(None)
}

/// The paper's single joint (Fig. 11) for one exoskeleton joint: the links
/// distal to it taken as one rigid body (distal joints locked at `q_human`),
/// inertia about the joint from the exoskeleton's mass matrix, gravity
/// stiffness from the hanging posture, and the cuff impedances lumped as
/// `K_h = Σ k d²`, `B_h = Σ b d²` (`d`: distance from the joint to each
/// distal cuff point in the sagittal plane).
pub fn single_joint_model(q_human: &[f64], exo: &Exoskeleton, joint: usize) -> Result<SingleJoint> {
    let m = &exo.model;
    let (ec, _) = exo.joints[joint];
    let mut q = m.default_q();
    for &(e, h) in exo.prescribed.iter().chain(exo.joints.iter()) {
        q[e] = q_human[h];
    }
    // Inertia about the joint with distal joints locked: M[ec, ec].
    let mut mw = MotionWorkspace::new(m);
    let mut mass = DMatrix::zeros(m.nq(), m.nq());
    sinew_id::crba::mass_matrix(m, &mut mw, &q, &mut mass)?;
    let inertia = mass[(ec.0, ec.0)];
    let ji = m.coordinates()[ec].joint;
    let o = mw.o_m[ji];
    // Distal bodies: those whose support includes this joint.
    let distal: Vec<usize> = (1..m.bodies().len()).filter(|&b| m.support(BodyIndex(b)).contains(&ji)).collect();
    let g = m.gravity().norm();
    let mut mgl = 0.0;
    for &b in &distal {
        let c = mw.point(BodyIndex(b), &m.bodies()[b].mass_center_m);
        // Hanging link: restoring stiffness m g × (horizontal-plane distance below the joint).
        mgl += m.bodies()[b].mass_kg * g * (o.y - c.y).max(0.0);
    }
    let (mut kh, mut bh) = (0.0, 0.0);
    for c in exo.cuffs.iter().filter(|c| distal.contains(&c.exo_body.0)) {
        let p = mw.point(c.exo_body, &c.exo_point_m);
        let d2 = (p.x - o.x).powi(2) + (p.y - o.y).powi(2);
        kh += c.stiffness_n_per_m * d2;
        bh += c.damping_ns_per_m * d2;
    }
    Ok(SingleJoint {
        inertia_kgm2: inertia,
        joint_damping_nms: exo.params.joint_damping_nms,
        gravity_stiffness_nm_per_rad: mgl,
        coupling_stiffness_nm_per_rad: kh,
        coupling_damping_nms: bh,
        hardware: exo.params.hardware,
        with_lags: true,
    })
}
