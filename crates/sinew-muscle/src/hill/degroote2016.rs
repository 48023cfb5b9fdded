//! `DeGrooteFregly2016Muscle` (De Groote, Kinney, Rao & Fregly 2016):
//! smooth, closed-form curves for optimal control.
//!
//! ```text
//!   active force–length  f_L(l̃) = Σ_{i=1..3} b1ᵢ exp(−½ (x − b2ᵢ)² / (b3ᵢ + b4ᵢ x)²),
//!                        x = (l̃ − 1)/s + 1,   s = active_force_width_scale
//!   force–velocity       f_V(ṽ) = d1 ln(d2 ṽ + d3 + √((d2 ṽ + d3)² + 1)) + d4
//!   passive              f_PE(l̃) = (exp(k_PE (l̃ − 1)/e₀) − exp(k_PE (0.2 − 1)/e₀))
//!                                  / (exp(k_PE) − exp(k_PE (0.2 − 1)/e₀)),   k_PE = 4,
//!                                  e₀ = passive_fiber_strain_at_one_norm_force
//!   tendon               f_T(l̃_T) = c1 exp(k_T (l̃_T − c2)) − c3,
//!                        k_T = ln((1 + c3)/c1) / (1 + e_T − c2),   e_T = tendon_strain_at_one_norm_force
//! ```
//!
//! with OpenSim 4.6's constants (b11 adjusted so f_L(1) = 1, d1 and d4 so
//! that f_V passes through (−1, 0) and (0, 1), c2 = 1 and c3 = 0.2 so that
//! f_T(1) = 0). Pennation: `sin α = l_opt sin α_opt / l_M`, without a cap.
//!
//! Static optimisation: OpenSim 4.6's
//! `DeGrooteFregly2016Muscle::calcInextensibleTendonActiveFiberForce`
//! returns the active *fibre* force `F₀ a f_L f_V`, without the `cos α`
//! projection onto the tendon that the other muscles apply;
//! [`DeGroote2016::so_force_per_activation`] reproduces that and
//! [`DeGroote2016::rigid_tendon`] gives the force along the tendon.
//!
//! Reference: De Groote, F., Kinney, A. L., Rao, A. V., Fregly, B. J.
//! (2016). Evaluation of direct collocation optimal control problem
//! formulations for solving the muscle redundancy problem. Ann. Biomed. Eng.
//! 44(10):2922–2936 (supplementary material).

use super::{HillError, MuscleBase, Props, RigidTendonState, rigid_state};
use sinew_model::ForceElement;

const B: [[f64; 4]; 3] = [
    [0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465],
    [0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188],
    [0.1, 1.0, 0.353553390593274, 0.0],
];
const K_PE: f64 = 4.0;
const C1: f64 = 0.2;
const C2: f64 = 1.0;
const C3: f64 = 0.2;
const D1: f64 = -0.3211346127989808;
const D2: f64 = -8.149;
const D3: f64 = -0.374;
const D4: f64 = 0.8825327733249912;
const MIN_NORM_FIBER_LENGTH: f64 = 0.2;

/// De Groote–Fregly 2016 muscle parameters (OpenSim 4.6 defaults in brackets).
#[derive(Debug, Clone, PartialEq)]
pub struct DeGroote2016 {
    pub base: MuscleBase,
    /// `active_force_width_scale` [1], ≥ 1.
    pub active_force_width_scale: f64,
    /// `fiber_damping` [0]: damping force F₀ β ṽ (not used by SO).
    pub fiber_damping: f64,
    /// `passive_fiber_strain_at_one_norm_force` [0.6].
    pub passive_fiber_strain_at_one_norm_force: f64,
    /// `tendon_strain_at_one_norm_force` [0.049].
    pub tendon_strain_at_one_norm_force: f64,
    /// `ignore_passive_fiber_force` [false].
    pub ignore_passive_fiber_force: bool,
}

impl DeGroote2016 {
    pub fn from_force_element(fe: &ForceElement) -> Result<Self, HillError> {
        let p = Props { fe };
        let base = p.base(0.0)?;
        let scale = p.num("active_force_width_scale", 1.0)?;
        if scale < 1.0 {
            return Err(HillError::InvalidProperty {
                muscle: fe.name.clone(),
                property: "active_force_width_scale".into(),
                value: scale.to_string(),
                expected: "a number ≥ 1".into(),
            });
        }
        Ok(Self {
            active_force_width_scale: scale,
            fiber_damping: p.within("fiber_damping", 0.0, 0.0, f64::INFINITY)?,
            passive_fiber_strain_at_one_norm_force: p.above("passive_fiber_strain_at_one_norm_force", 0.6, 0.0)?,
            tendon_strain_at_one_norm_force: p.above("tendon_strain_at_one_norm_force", 0.049, 0.0)?,
            ignore_passive_fiber_force: p.boolean("ignore_passive_fiber_force", false)?,
            base,
        })
    }

    /// f_L(l̃) and df_L/dl̃.
    pub fn active_force_length(&self, norm_fiber_length: f64) -> (f64, f64) {
        let s = self.active_force_width_scale;
        let x = (norm_fiber_length - 1.0) / s + 1.0;
        let (mut f, mut d) = (0.0, 0.0);
        for [b1, b2, b3, b4] in B {
            let den = b3 + b4 * x;
            let g = b1 * (-0.5 * (x - b2) * (x - b2) / (den * den)).exp();
            f += g;
            // d/dx of −½ (x − b2)²/den² = −(x − b2)/den² + (x − b2)² b4/den³
            d += g * (-(x - b2) / (den * den) + (x - b2) * (x - b2) * b4 / (den * den * den));
        }
        (f, d / s)
    }

    /// f_V(ṽ) and df_V/dṽ (domain [−1, 1]; OpenSim evaluates it anywhere).
    pub fn force_velocity(norm_fiber_velocity: f64) -> (f64, f64) {
        let t = D2 * norm_fiber_velocity + D3;
        let r = (t * t + 1.0).sqrt();
        (D1 * (t + r).ln() + D4, D1 * D2 / r)
    }

    /// ṽ for a given f_V (the inverse curve).
    pub fn force_velocity_inverse(fv: f64) -> f64 {
        (((fv - D4) / D1).sinh() - D3) / D2
    }

    /// f_PE(l̃) and df_PE/dl̃ (zero if `ignore_passive_fiber_force`).
    pub fn passive_force_length(&self, norm_fiber_length: f64) -> (f64, f64) {
        if self.ignore_passive_fiber_force {
            return (0.0, 0.0);
        }
        let e0 = self.passive_fiber_strain_at_one_norm_force;
        let offset = (K_PE * (MIN_NORM_FIBER_LENGTH - 1.0) / e0).exp();
        let den = K_PE.exp() - offset;
        let e = (K_PE * (norm_fiber_length - 1.0) / e0).exp();
        ((e - offset) / den, K_PE * e / (e0 * den))
    }

    /// k_T.
    pub fn tendon_stiffness_parameter(&self) -> f64 {
        ((1.0 + C3) / C1).ln() / (1.0 + self.tendon_strain_at_one_norm_force - C2)
    }

    /// f_T(l̃_T) and df_T/dl̃_T.
    pub fn tendon_force_length(&self, norm_tendon_length: f64) -> (f64, f64) {
        let k = self.tendon_stiffness_parameter();
        let e = C1 * (k * (norm_tendon_length - C2)).exp();
        (e - C3, k * e)
    }

    /// Rigid-tendon fibre length, cos α and sin α (no clamping: the fibre
    /// length along the tendon is `L_MT − l_Ts`, whatever its sign).
    fn rigid_geometry(&self, l_mt_m: f64) -> (f64, f64, f64) {
        let b = &self.base;
        let w = b.optimal_fiber_length_m * b.pennation_angle_at_optimal_rad.sin();
        let along = l_mt_m - b.tendon_slack_length_m;
        let lm = (along * along + w * w).sqrt();
        (lm, along / lm, w / lm)
    }

    /// OpenSim 4.6's `calcInextensibleTendonActiveFiberForce(s, 1)`:
    /// `F₀ f_L f_V` (no cos α, see the module docs).
    pub fn so_force_per_activation(&self, l_mt_m: f64, v_mt_mps: f64) -> f64 {
        let b = &self.base;
        let (lm, cos, _) = self.rigid_geometry(l_mt_m);
        let vn = v_mt_mps * cos / (b.max_contraction_velocity_per_s * b.optimal_fiber_length_m);
        b.max_isometric_force_n * self.active_force_length(lm / b.optimal_fiber_length_m).0 * Self::force_velocity(vn).0
    }

    /// Rigid-tendon state at full activation.
    pub fn rigid_tendon(&self, l_mt_m: f64, v_mt_mps: f64) -> RigidTendonState {
        let b = &self.base;
        let (lm, cos, sin) = self.rigid_geometry(l_mt_m);
        let vm = v_mt_mps * cos;
        let ln = lm / b.optimal_fiber_length_m;
        let vn = vm / (b.max_contraction_velocity_per_s * b.optimal_fiber_length_m);
        rigid_state(b, lm, sin.asin(), vm, (self.active_force_length(ln).0, Self::force_velocity(vn).0, self.passive_force_length(ln).0), true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchor_points_and_derivatives() {
        let fe = crate::hill::test_element("DeGrooteFregly2016Muscle", &[("active_force_width_scale", 1.3)]);
        let m = DeGroote2016::from_force_element(&fe).unwrap();
        assert!((m.active_force_length(1.0).0 - 1.0).abs() < 1e-12);
        assert!(DeGroote2016::force_velocity(-1.0).0.abs() < 1e-12);
        assert!((DeGroote2016::force_velocity(0.0).0 - 1.0).abs() < 1e-12);
        assert!(m.passive_force_length(0.2).0.abs() < 1e-15);
        assert!((m.passive_force_length(1.6).0 - 1.0).abs() < 1e-12);
        assert!(m.tendon_force_length(1.0).0.abs() < 1e-15);
        assert!((m.tendon_force_length(1.049).0 - 1.0).abs() < 1e-12);
        let h = 1e-6;
        for i in 0..30 {
            let x = 0.4 + 0.05 * i as f64;
            for f in [|m: &DeGroote2016, x| m.active_force_length(x), |m: &DeGroote2016, x| m.passive_force_length(x)] {
                let fd = (f(&m, x + h).0 - f(&m, x - h).0) / (2.0 * h);
                assert!((f(&m, x).1 - fd).abs() < 1e-7 * fd.abs().max(1.0));
            }
            let v = -1.0 + 0.07 * i as f64;
            let fd = (DeGroote2016::force_velocity(v + h).0 - DeGroote2016::force_velocity(v - h).0) / (2.0 * h);
            assert!((DeGroote2016::force_velocity(v).1 - fd).abs() < 1e-7 * fd.abs().max(1.0));
            let fv = DeGroote2016::force_velocity(v).0;
            assert!((DeGroote2016::force_velocity_inverse(fv) - v).abs() < 1e-12);
            let t = 0.98 + 0.003 * i as f64;
            let fd = (m.tendon_force_length(t + h).0 - m.tendon_force_length(t - h).0) / (2.0 * h);
            assert!((m.tendon_force_length(t).1 - fd).abs() < 1e-7 * fd.abs().max(1.0));
        }
    }
}
