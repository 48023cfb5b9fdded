//! Passive force elements that inverse dynamics and static optimisation
//! both apply.
//!
//! `CoordinateLimitForce` (OpenSim, after Simbody's smooth step): beyond the
//! upper limit `q_up` a stiffness `K_up` switched on over `transition` by
//! a quintic step, likewise below `q_low`, and a damping `c` scaled by the
//! same steps:
//!
//! ```text
//! k_u(q) = step(0 → K_up, q_up … q_up + Δ),   k_l(q) = step(K_low → 0, q_low − Δ … q_low)
//! f(q, q̇) = −k_u (q − q_up) + k_l (q_low − q) − c (k_u/K_up + k_l/K_low) q̇
//! ```
//!
//! The file gives limits and transition in degrees and stiffness and damping
//! per degree for rotational coordinates; they are stored here in SI.

use sinew_model::{ForceElement, Model, MotionType};

use crate::IdError;
use sinew_model::CoordIndex;

/// `CoordinateLimitForce` (OpenSim): stiffness `K` beyond the limits with a
/// quintic smooth step over `transition`, damping scaled by the same step.
/// Stored in SI (the file's per-degree values converted for rotational
/// coordinates).
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateLimit {
    pub name: String,
    pub coord: CoordIndex,
    pub q_up: f64,
    pub q_low: f64,
    pub k_up: f64,
    pub k_low: f64,
    pub damping: f64,
    pub transition: f64,
}

/// Simbody's smooth step from `y0` at `x0` to `y1` at `x1`:
/// `y0 + (y1 − y0)(10t³ − 15t⁴ + 6t⁵)`, clamped outside.
pub fn smooth_step(y0: f64, y1: f64, x0: f64, x1: f64, x: f64) -> f64 {
    let t = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
    y0 + (y1 - y0) * t * t * t * (10.0 + t * (6.0 * t - 15.0))
}

impl CoordinateLimit {
    /// Read a `CoordinateLimitForce` element of `model`.
    pub fn from_force_element(model: &Model, f: &ForceElement) -> Result<Self, IdError> {
        let coord = f.coordinate.ok_or_else(|| IdError::ForceCoordinate { type_name: f.type_name.clone(), force: f.name.clone() })?;
        let s = |k: &str| f.scalars.get(k).copied().unwrap_or(0.0);
        let w = if model.coordinates()[coord].motion_type == MotionType::Rotational { std::f64::consts::PI / 180.0 } else { 1.0 };
        Ok(Self {
            name: f.name.clone(),
            coord,
            q_up: w * s("upper_limit"),
            q_low: w * s("lower_limit"),
            k_up: s("upper_stiffness") / w,
            k_low: s("lower_stiffness") / w,
            damping: s("damping") / w,
            transition: w * s("transition"),
        })
    }

    /// Generalised force at `(q, q̇)`, N·m or N.
    pub fn force(&self, q: f64, qd: f64) -> f64 {
        let ku = smooth_step(0.0, self.k_up, self.q_up, self.q_up + self.transition, q);
        let kl = smooth_step(self.k_low, 0.0, self.q_low - self.transition, self.q_low, q);
        let f_up = -ku * (q - self.q_up);
        let f_low = kl * (self.q_low - q);
        let up = if self.k_up != 0.0 { ku / self.k_up } else { 0.0 };
        let low = if self.k_low != 0.0 { kl / self.k_low } else { 0.0 };
        f_up + f_low - self.damping * (up + low) * qd
    }

    /// Elastic energy stored at `q`, J (OpenSim's
    /// `CoordinateLimitForce::computePotentialEnergy`: the integral of the
    /// smooth-stepped stiffness times the penetration).
    pub fn potential_energy(&self, q: f64) -> f64 {
        let (k, delta) = if q > self.q_up {
            (self.k_up, q - self.q_up)
        } else if q < self.q_low {
            (self.k_low, self.q_low - q)
        } else {
            return 0.0;
        };
        let trans = self.transition;
        if delta >= trans {
            k * ((-2.0 / 14.0) * trans * trans + 0.5 * delta * delta)
        } else {
            let x = delta / trans;
            k * x * x * x * (2.0 - 2.5 * x + (6.0 / 7.0) * x * x) * (delta * delta)
        }
    }
}
