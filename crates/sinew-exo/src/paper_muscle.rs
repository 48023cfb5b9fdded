//! The paper's muscle law (Zhu et al., §3.3, Eqs. 1–2): a muscle is a
//! PD servo on its own length, towards a desired length recorded from a
//! reference motion (LifeMOD's "trained" muscles), saturated at the maximum
//! force and weighted by an output filter.
//!
//! # Equations
//!
//! The paper prints Eq. 1 as a force on the length coordinate,
//! `F₁ = P (L_d − L) + D (L̇_d − L̇)`, active only when `L > L_d` ("force is only
//! produced when the muscle is being stretched") and capped at `F_max`. As a
//! tension (the pulling force, ≥ 0) that is
//!
//! ```text
//! T₁ = 0                                   if L ≤ L_d
//! T₁ = clamp(P (L − L_d) + D (L̇ − L̇_d), 0, F_max)   otherwise
//! F  = w · T₁,   0 ≤ w ≤ 2   (Eq. 2, F_filter = w · 100 %)
//! F_max = pCSA · σ_max
//! ```
//!
//! with `P` (N/m) and `D` (N·s/m) the gains, pCSA the physiological
//! cross-sectional area (m²) and `σ_max` the maximum tissue stress (Pa).
//! The lower clamp says a muscle cannot push even when the damping term
//! is negative. The paper gives no values for `P`, `D` or `σ_max`; they
//! are parameters here.
//!
//! # As an actuator
//!
//! A muscle spanning coordinate `q` with moment arm `r(q) = −∂L/∂q`
//! (OpenSim's sign: positive when the muscle shortens as `q` grows)
//! contributes the generalised force `τ = r F`. [`LinearPathMuscle`] gives
//! the simplest path, `L = L₀ − r (q − q₀)`: an agonist/antagonist pair with
//! moment arms `±r` and desired lengths from a desired angle `q_d` is, while
//! unsaturated, exactly the joint-space PD law
//! `τ = r² P (q_d − q) + r² D (q̇_d − q̇)` (tested), and saturates at
//! `± r w F_max`.

use crate::{ExoError, Result};

/// A muscle obeying the paper's Eqs. 1–2.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperMuscle {
    pub name: String,
    /// Proportional gain `P`, N/m.
    pub p_gain_n_per_m: f64,
    /// Derivative gain `D`, N·s/m.
    pub d_gain_ns_per_m: f64,
    /// `F_max`, N.
    pub f_max_n: f64,
    /// Output weight `F_filter` as a fraction (0–2 = 0–200 %).
    pub weight: f64,
}

/// `F_max = pCSA · σ_max` (m², Pa → N).
pub fn f_max_from_pcsa(pcsa_m2: f64, max_stress_pa: f64) -> f64 {
    pcsa_m2 * max_stress_pa
}

impl PaperMuscle {
    pub fn new(name: impl Into<String>, p_gain_n_per_m: f64, d_gain_ns_per_m: f64, f_max_n: f64, weight: f64) -> Result<Self> {
        let name = name.into();
        if !(p_gain_n_per_m >= 0.0 && d_gain_ns_per_m >= 0.0 && p_gain_n_per_m.is_finite() && d_gain_ns_per_m.is_finite()) {
            return Err(ExoError::MuscleGains { muscle: name.to_string(), p_gain_n_per_m, d_gain_ns_per_m });
        }
        if !(f_max_n > 0.0 && f_max_n.is_finite()) {
            return Err(ExoError::Parameter { parameter: format!("muscle '{name}': F_max"), value: f_max_n, allowed: "positive", unit: " N" });
        }
        if !(0.0..=2.0).contains(&weight) {
            return Err(ExoError::Parameter {
                parameter: format!("muscle '{name}': output weight"),
                value: weight * 100.0,
                allowed: "within 0–200 %",
                unit: " %",
            });
        }
        Ok(Self { name, p_gain_n_per_m, d_gain_ns_per_m, f_max_n, weight })
    }

    /// Eq. 1 as a tension `T₁` (N) at length `l_m`, lengthening speed
    /// `ld_mps`, and the desired length and speed.
    pub fn raw_tension(&self, l_m: f64, ld_mps: f64, l_des_m: f64, ld_des_mps: f64) -> f64 {
        if l_m <= l_des_m {
            return 0.0;
        }
        (self.p_gain_n_per_m * (l_m - l_des_m) + self.d_gain_ns_per_m * (ld_mps - ld_des_mps)).clamp(0.0, self.f_max_n)
    }

    /// Eq. 2: `F = w T₁`, N.
    pub fn tension(&self, l_m: f64, ld_mps: f64, l_des_m: f64, ld_des_mps: f64) -> f64 {
        self.weight * self.raw_tension(l_m, ld_mps, l_des_m, ld_des_mps)
    }
}

/// A paper muscle on one coordinate with the path `L = L₀ − r (q − q₀)`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearPathMuscle {
    pub muscle: PaperMuscle,
    pub coordinate: usize,
    /// Moment arm `r`, m (positive: shortens as `q` grows).
    pub moment_arm_m: f64,
    /// Length at `q₀`, m.
    pub length_at_zero_m: f64,
    pub q0: f64,
}

impl LinearPathMuscle {
    pub fn length(&self, q: f64) -> f64 {
        self.length_at_zero_m - self.moment_arm_m * (q - self.q0)
    }

    /// Generalised force `r F` (N·m) for the state `(q, q̇)` and the desired
    /// coordinate trajectory `(q_d, q̇_d)` (desired lengths follow from the path).
    pub fn generalized_force(&self, q: f64, qd: f64, q_des: f64, qd_des: f64) -> f64 {
        let r = self.moment_arm_m;
        let (l, ld) = (self.length(q), -r * qd);
        let (l_des, ld_des) = (self.length(q_des), -r * qd_des);
        r * self.muscle.tension(l, ld, l_des, ld_des)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn law_regions() {
        let m = PaperMuscle::new("m", 1000.0, 50.0, 300.0, 1.0).unwrap();
        // Shorter than desired: no force, whatever the speeds.
        assert_eq!(m.raw_tension(0.10, 5.0, 0.12, 0.0), 0.0);
        // Stretched: PD (1000·0.02 + 50·0.1 = 25 N).
        assert!((m.raw_tension(0.12, 0.1, 0.10, 0.0) - 25.0).abs() < 1e-12);
        // Saturation at F_max, and never negative.
        assert_eq!(m.raw_tension(0.5, 0.0, 0.10, 0.0), 300.0);
        assert_eq!(m.raw_tension(0.101, -10.0, 0.10, 0.0), 0.0);
        // Output weight 0–200 %.
        let w = PaperMuscle { weight: 2.0, ..m.clone() };
        assert_eq!(w.tension(0.5, 0.0, 0.10, 0.0), 600.0);
        assert!(PaperMuscle::new("x", 1.0, 1.0, 1.0, 2.01).is_err());
        assert!(PaperMuscle::new("x", -1.0, 1.0, 1.0, 1.0).is_err());
        // F_max = pCSA · σ: 20 cm² at 0.3 MPa = 600 N.
        assert!((f_max_from_pcsa(20e-4, 0.3e6) - 600.0).abs() < 1e-9);
    }
}
