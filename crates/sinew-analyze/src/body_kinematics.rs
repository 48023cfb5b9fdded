//! Body kinematics (OpenSim 4.6 `BodyKinematics`): each body's centre of
//! mass and orientation, their velocities and accelerations, and the
//! whole-body centre of mass.
//!
//! Per body (columns `<body>_X, _Y, _Z, _Ox, _Oy, _Oz`):
//!
//! * position: the centre of mass `c = o + R c_B` in ground and the
//!   body-fixed X-Y-Z angles of `R` ([`sinew_model::rotation`]);
//! * velocity: `ċ = v_o + ω × R c_B` and `ω`;
//! * acceleration: `c̈ = a_o + α × R c_B + ω × (ω × R c_B)` and `α`;
//!
//! velocities and accelerations in ground, or re-expressed in the body's
//! axes with `express_results_in_body_local_frame` (positions stay in
//! ground). Angles and angular rates are in degrees when `in_degrees`. Then
//! `center_of_mass_X, _Y, _Z`: the mass-weighted mean of the bodies'
//! centres of mass (all bodies, whichever are listed), and its velocity and
//! acceleration.
//!
//! Accelerations follow [`crate::Accelerations`]; with OpenSim's forward
//! dynamics and no external loads the whole-body centre of mass accelerates
//! at exactly `g`.

use nalgebra::Vector3;
use sinew_model::BodyIndex;
use sinew_model::Model;
use sinew_model::rotation::body_fixed_xyz_angles;
use sinew_model::velocity::MotionWorkspace;

/// What to record.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyKinematicsSpec {
    /// Body indices (not ground).
    pub bodies: Vec<BodyIndex>,
    pub center_of_mass: bool,
    pub local_frame: bool,
    pub in_degrees: bool,
}

impl BodyKinematicsSpec {
    /// OpenSim's `bodies` list: `all` (every body and the centre of mass),
    /// `center_of_mass`, or body names.
    pub fn resolve(model: &Model, names: &[String], local_frame: bool, in_degrees: bool) -> Result<Self, crate::AnalyzeError> {
        let mut bodies = Vec::new();
        let mut com = false;
        for n in names {
            if n == "all" {
                bodies = (1..model.bodies().len()).map(BodyIndex).collect();
                com = true;
                break;
            }
            if n == "center_of_mass" {
                com = true;
                continue;
            }
            match model.body_index(n) {
                Some(b) if b > BodyIndex::GROUND => bodies.push(b),
                _ => {
                    return Err(crate::AnalyzeError::Invalid(format!("BodyKinematics: could not find body named '{n}' in model '{}'", model.name())));
                }
            }
        }
        Ok(Self { bodies, center_of_mass: com, local_frame, in_degrees })
    }

    pub fn labels(&self, model: &Model) -> Vec<String> {
        let mut out = Vec::new();
        for &b in &self.bodies {
            let n = &model.bodies()[b].name;
            for s in ["X", "Y", "Z", "Ox", "Oy", "Oz"] {
                out.push(format!("{n}_{s}"));
            }
        }
        if self.center_of_mass {
            for s in ["X", "Y", "Z"] {
                out.push(format!("center_of_mass_{s}"));
            }
        }
        out
    }

    /// One row each of positions, velocities and accelerations at the state
    /// in `mw` (accelerations set).
    pub fn record(&self, model: &Model, mw: &MotionWorkspace) -> [Vec<f64>; 3] {
        let deg = if self.in_degrees { 180.0 / std::f64::consts::PI } else { 1.0 };
        let mut rows = [Vec::new(), Vec::new(), Vec::new()];
        for &b in &self.bodies {
            let c_b = model.bodies()[b].mass_center_m;
            let r = mw.rot[b];
            let angles = body_fixed_xyz_angles(&r) * deg;
            rows[0].extend_from_slice(mw.point(b, &c_b).as_slice());
            rows[0].extend_from_slice(angles.as_slice());
            let (mut v, mut w) = (mw.point_velocity(b, &c_b), mw.w[b]);
            let (mut a, mut al) = (mw.point_acceleration(b, &c_b), mw.alpha[b]);
            if self.local_frame {
                v = r.transpose() * v;
                w = r.transpose() * w;
                a = r.transpose() * a;
                al = r.transpose() * al;
            }
            rows[1].extend_from_slice(v.as_slice());
            rows[1].extend_from_slice((w * deg).as_slice());
            rows[2].extend_from_slice(a.as_slice());
            rows[2].extend_from_slice((al * deg).as_slice());
        }
        if self.center_of_mass {
            let mut m = 0.0;
            let (mut p, mut v, mut a) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
            for (b, body) in model.bodies().iter().enumerate().skip(1) {
                let c_b = body.mass_center_m;
                m += body.mass_kg;
                p += mw.point(BodyIndex(b), &c_b) * body.mass_kg;
                v += mw.point_velocity(BodyIndex(b), &c_b) * body.mass_kg;
                a += mw.point_acceleration(BodyIndex(b), &c_b) * body.mass_kg;
            }
            rows[0].extend_from_slice((p / m).as_slice());
            rows[1].extend_from_slice((v / m).as_slice());
            rows[2].extend_from_slice((a / m).as_slice());
        }
        rows
    }
}
