//! Bushings between two frames (OpenSim `BushingForce`, i.e. Simbody
//! `Force::LinearBushing`, and `ExpressionBasedBushingForce`, both through
//! OpenSim's `TwoFrameLinker`).
//!
//! Frame `F` is fixed in body 1, frame `M` in body 2. The deflection is the
//! pose of `M` in `F` as body-fixed X-Y-Z angles and a translation,
//! `q = (θ, p)`, `X_FM = X_GF⁻¹ X_GM`; its rate `q̇ = (N(θ) ω_FM^M, v_FM^F)`
//! with `N` the Euler-rate matrix ([`sinew_model::rotation::body_xyz_rate_matrix`]),
//! `ω_FM^M` the angular velocity of `M` relative to `F` in `M` and `v_FM^F`
//! the velocity of `M`'s origin relative to `F`, differentiated in `F`.
//!
//! The generalised force on body 2 in that basis is
//!
//! ```text
//! linear:      f = −(K ∘ q + C ∘ q̇)                 K, C: (rotational, translational) stiffness, damping
//! expression:  f = −(Mx, My, Mz, Fx, Fy, Fz)(θ, p) − C ∘ q̇
//! ```
//!
//! and becomes the moment `m₂ = R_GM N(θ)ᵀ f_θ` and the force
//! `F₂ = R_GF f_p` on body 2 at `M`'s origin, with `−F₂` and
//! `−(m₂ + p_FM × F₂)` on body 1 at `F`'s origin.
//!
//! Reference: Simbody `Force_LinearBushing.cpp`, OpenSim 4.6
//! `TwoFrameLinker::convertInternalForceToForcesOnFrames`,
//! `ExpressionBasedBushingForce::calcStiffnessForce`.

use nalgebra::{Isometry3, Matrix3, Vector3};
use sinew_model::expression::Expression;
use sinew_model::rotation::{body_fixed_xyz_angles, body_xyz_rate_matrix};
use sinew_model::{ForceElement, Model};

use super::ElementState;
use crate::IdError;
use sinew_model::BodyIndex;

/// The stiffness law.
#[derive(Debug, Clone, PartialEq)]
pub enum Stiffness {
    /// `(K_θx, K_θy, K_θz, K_x, K_y, K_z)` N·m/rad and N/m.
    Linear([f64; 6]),
    /// `Mx, My, Mz, Fx, Fy, Fz` of `theta_x … delta_z`.
    Expressions(Box<[Expression; 6]>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Bushing {
    pub name: String,
    pub body1: BodyIndex,
    /// Pose of `F` in body 1.
    pub x_b1_f: Isometry3<f64>,
    pub body2: BodyIndex,
    /// Pose of `M` in body 2.
    pub x_b2_m: Isometry3<f64>,
    /// Names OpenSim reports the frames by.
    pub frame1_name: String,
    pub frame2_name: String,
    pub stiffness: Stiffness,
    /// `(C_θx, C_θy, C_θz, C_x, C_y, C_z)`.
    pub damping: [f64; 6],
    /// `ExpressionBasedBushingForce` reports its loads at the frames, a
    /// `BushingForce` (Simbody) at the body origins.
    pub record_at_frames: bool,
}

/// The loads of a bushing at one state (ground axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BushingWrenches {
    pub origin_f: Vector3<f64>,
    pub force_on_f: Vector3<f64>,
    /// About `F`'s origin.
    pub torque_on_f: Vector3<f64>,
    pub origin_m: Vector3<f64>,
    pub force_on_m: Vector3<f64>,
    /// About `M`'s origin.
    pub torque_on_m: Vector3<f64>,
}

fn vec3(f: &ForceElement, key: &str) -> [f64; 3] {
    f.vectors.get(key).filter(|v| v.len() == 3).map(|v| [v[0], v[1], v[2]]).unwrap_or([0.0; 3])
}

fn cat(a: [f64; 3], b: [f64; 3]) -> [f64; 6] {
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

impl Bushing {
    pub fn from_force_element(model: &Model, f: &ForceElement) -> Result<Self, IdError> {
        let [(body1, x_b1_f), (body2, x_b2_m)] = f.frames[..] else {
            return Err(IdError::ForceEnds {
                type_name: f.type_name.clone(),
                force: f.name.clone(),
                what: "frames",
                elements: "socket_frame1/socket_frame2 or body_1/body_2",
                found: f.frames.len(),
            });
        };
        let frame_name = |key: &str, old: &str, body: usize| -> String {
            match f.texts.get(key) {
                Some(t) => t.trim().trim_end_matches('/').rsplit('/').next().unwrap_or("").to_string(),
                // 3.x files: OpenSim names the upgraded frames `<body>_offset`.
                None => f.texts.get(old).map(|b| format!("{}_offset", b.trim())).unwrap_or_else(|| model.bodies()[body].name.clone()),
            }
        };
        let expression = f.type_name == "ExpressionBasedBushingForce";
        let stiffness = if expression {
            let vars = ["theta_x", "theta_y", "theta_z", "delta_x", "delta_y", "delta_z"];
            let keys = ["Mx_expression", "My_expression", "Mz_expression", "Fx_expression", "Fy_expression", "Fz_expression"];
            let mut ex = Vec::with_capacity(6);
            for k in keys {
                let text = match (f.texts.get(k), f.scalars.get(k)) {
                    (Some(t), _) => t.clone(),
                    (None, Some(v)) => v.to_string(),
                    (None, None) => "0.0".into(),
                };
                ex.push(
                    Expression::parse(&text, &vars)
                        .map_err(|source| IdError::Expression { element: format!("ExpressionBasedBushingForce '{}' <{k}>", f.name), source })?,
                );
            }
            let ex: [Expression; 6] = ex.try_into().expect("six expressions");
            Stiffness::Expressions(Box::new(ex))
        } else {
            Stiffness::Linear(cat(vec3(f, "rotational_stiffness"), vec3(f, "translational_stiffness")))
        };
        Ok(Self {
            name: f.name.clone(),
            body1,
            x_b1_f,
            body2,
            x_b2_m,
            frame1_name: frame_name("socket_frame1", "body_1", body1.0),
            frame2_name: frame_name("socket_frame2", "body_2", body2.0),
            stiffness,
            damping: cat(vec3(f, "rotational_damping"), vec3(f, "translational_damping")),
            record_at_frames: expression,
        })
    }

    /// Deflection `q = (θ, p)` and its rate (module docs), and the frame
    /// poses in ground.
    fn deflection(&self, s: &ElementState) -> ([f64; 6], [f64; 6], Isometry3<f64>, Isometry3<f64>) {
        let x_gb1 = s.kin.x_gb[self.body1];
        let x_gb2 = s.kin.x_gb[self.body2];
        let x_gf = x_gb1 * self.x_b1_f;
        let x_gm = x_gb2 * self.x_b2_m;
        let x_fm = x_gf.inverse() * x_gm;
        let r_fm: Matrix3<f64> = x_fm.rotation.to_rotation_matrix().into_inner();
        let r_gf: Matrix3<f64> = x_gf.rotation.to_rotation_matrix().into_inner();
        let theta = body_fixed_xyz_angles(&r_fm);
        let p = x_fm.translation.vector;
        let p_b1f_g = x_gb1.rotation * self.x_b1_f.translation.vector;
        let p_b2m_g = x_gb2.rotation * self.x_b2_m.translation.vector;
        let p_fm_g = r_gf * p;
        let (w1, v1) = (s.motion.w[self.body1], s.motion.v[self.body1]);
        let (w2, v2) = (s.motion.w[self.body2], s.motion.v[self.body2]);
        let v_gf = v1 + w1.cross(&p_b1f_g);
        let v_gm = v2 + w2.cross(&p_b2m_g);
        let w_fm = r_gf.transpose() * (w2 - w1);
        let v_fm = r_gf.transpose() * ((v_gm - v_gf) - w1.cross(&p_fm_g));
        let w_fm_m = r_fm.transpose() * w_fm;
        let rates = body_xyz_rate_matrix(&theta) * w_fm_m;
        ([theta.x, theta.y, theta.z, p.x, p.y, p.z], [rates.x, rates.y, rates.z, v_fm.x, v_fm.y, v_fm.z], x_gf, x_gm)
    }

    /// The loads on both bodies at `s` (module docs).
    pub fn wrenches(&self, s: &ElementState) -> BushingWrenches {
        let (q, qd, x_gf, x_gm) = self.deflection(s);
        let fk: [f64; 6] = match &self.stiffness {
            Stiffness::Linear(k) => std::array::from_fn(|i| k[i] * q[i]),
            Stiffness::Expressions(ex) => std::array::from_fn(|i| ex[i].eval(&q)),
        };
        let f: [f64; 6] = std::array::from_fn(|i| -(fk[i] + self.damping[i] * qd[i]));
        let theta = Vector3::new(q[0], q[1], q[2]);
        let n = body_xyz_rate_matrix(&theta);
        let m2_m = n.transpose() * Vector3::new(f[0], f[1], f[2]);
        let m2_g = x_gm.rotation * m2_m;
        let f_g = x_gf.rotation * Vector3::new(f[3], f[4], f[5]);
        let p_fm_g = x_gm.translation.vector - x_gf.translation.vector;
        BushingWrenches {
            origin_f: x_gf.translation.vector,
            force_on_f: -f_g,
            torque_on_f: -(m2_g + p_fm_g.cross(&f_g)),
            origin_m: x_gm.translation.vector,
            force_on_m: f_g,
            torque_on_m: m2_g,
        }
    }

    /// OpenSim's `getRecordValues`: force and torque on frame 1 then frame 2
    /// (`BushingForce`: torques about the body origins, as Simbody's body
    /// forces; `ExpressionBasedBushingForce`: about the frame origins).
    pub fn record(&self, s: &ElementState, out: &mut Vec<f64>) {
        let w = self.wrenches(s);
        let (t1, t2) = if self.record_at_frames {
            (w.torque_on_f, w.torque_on_m)
        } else {
            let o1 = s.kin.x_gb[self.body1].translation.vector;
            let o2 = s.kin.x_gb[self.body2].translation.vector;
            (w.torque_on_f + (w.origin_f - o1).cross(&w.force_on_f), w.torque_on_m + (w.origin_m - o2).cross(&w.force_on_m))
        };
        for v in [w.force_on_f, t1, w.force_on_m, t2] {
            out.extend_from_slice(v.as_slice());
        }
    }
}
