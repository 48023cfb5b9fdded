//! `Thelen2003Muscle` (OpenSim ≥ 3.0 formulation of Thelen 2003).
//!
//! Normalised curves (l̃ = l_M/l_opt, ṽ = v_M/(v_max l_opt) lengthening
//! positive, ε = l_T/l_Ts − 1):
//!
//! ```text
//!   active force–length   f_L(l̃)  = exp(−(l̃ − 1)² / γ)                       γ = KshapeActive
//!   passive force–length  f_PE(l̃) = (exp(k_PE (l̃ − 1)/ε₀ᴹ) − 1)/(exp(k_PE) − 1) for l̃ > 1, else 0
//!                                                                    k_PE = KshapePassive, ε₀ᴹ = FmaxMuscleStrain
//!   tendon force–strain   f_T(ε)  = F_toe (exp(k_toe ε/ε_toe) − 1)/(exp(k_toe) − 1)   0 < ε ≤ ε_toe
//!                                 = k_lin (ε − ε_toe) + F_toe                         ε > ε_toe
//!        with k_toe = 3, F_toe = 0.33, ε_toe = 99 ε₀ᵀ e³/(166 e³ − 67), k_lin = 0.67/(ε₀ᵀ − ε_toe)
//!                                                                    ε₀ᵀ = FmaxTendonStrain
//! ```
//!
//! Force–velocity (Thelen 2003, Eqs. 6–7) relates the normalised velocity to
//! the active fibre force `F = a f_L f_V`:
//!
//! ```text
//!   ṽ = (0.25 + 0.75 a) (F − a f_L) / b,
//!   b = a f_L + F/A_f                                 F ≤ a f_L  (shortening)
//!   b = (2 + 2/A_f)(a f_L F_len − F)/(F_len − 1)       F > a f_L  (lengthening)
//! ```
//!
//! continued linearly (in F) beyond `F = fv_linear_extrap_threshold · F_len ·
//! a f_L` and below `F = 0`. OpenSim inverts it by Newton's method; writing
//! `w = ṽ/(0.25 + 0.75 a)` it inverts in closed form, independent of f_L:
//!
//! ```text
//!   f_V = (1 + w)/(1 − w/A_f)                               −1 < w ≤ 0
//!   f_V = (F_len − 1 + w c F_len)/(F_len − 1 + w c)          0 < w < w₀,   c = 2 + 2/A_f
//!   f_V = f₀ + (w − w₀) c (F_len − f₀)²/(F_len − 1)²          w ≥ w₀,      f₀ = threshold · F_len
//!   f_V = 0                                                  w ≤ −1
//! ```
//!
//! with `w₀ = (f₀ − 1)(F_len − 1)/(c (F_len − f₀))`.
//!
//! Reference: Thelen, D. G. (2003). Adjustment of muscle mechanics model
//! parameters to simulate dynamic contractions in older adults. J. Biomech.
//! Eng. 125(1):70–77. Pennation: [`super::pennation`].

use super::pennation::FixedWidthPennation;
use super::{HillError, MuscleBase, Props, RigidTendonState, rigid_state};
use sinew_model::ForceElement;

/// Thelen 2003 muscle parameters (OpenSim 4.6 defaults in brackets).
#[derive(Debug, Clone, PartialEq)]
pub struct Thelen2003 {
    pub base: MuscleBase,
    /// `FmaxTendonStrain` ε₀ᵀ [0.04].
    pub fmax_tendon_strain: f64,
    /// `FmaxMuscleStrain` ε₀ᴹ [0.6].
    pub fmax_muscle_strain: f64,
    /// `KshapeActive` γ [0.45].
    pub kshape_active: f64,
    /// `KshapePassive` k_PE [5].
    pub kshape_passive: f64,
    /// `Af` [0.25].
    pub af: f64,
    /// `Flen` [1.4].
    pub flen: f64,
    /// `fv_linear_extrap_threshold` [0.95].
    pub fv_linear_extrap_threshold: f64,
    /// `minimum_activation` [0.01].
    pub minimum_activation: f64,
    pub pennation: FixedWidthPennation,
}

impl Thelen2003 {
    pub fn from_force_element(fe: &ForceElement) -> Result<Self, HillError> {
        let p = Props { fe };
        let base = p.base(0.01)?;
        let flen = p.above("Flen", 1.4, 1.0)?;
        let thr = p.num("fv_linear_extrap_threshold", 0.95)?;
        if !(thr > 1.0 / flen && thr < 1.0) {
            return Err(HillError::InvalidProperty {
                muscle: fe.name.clone(),
                property: "fv_linear_extrap_threshold".into(),
                value: thr.to_string(),
                expected: format!("a number in (1/Flen, 1) = ({}, 1)", 1.0 / flen),
            });
        }
        let max_pen = p.within("maximum_pennation_angle", 0.1f64.acos(), 0.0, std::f64::consts::FRAC_PI_2)?;
        // OpenSim 4.6 rejects minimum_activation < 0.01 here
        // (Thelen2003Muscle::extendFinalizeFromProperties throws
        // InvalidPropertyValue), so it cannot run a model such as opensim-core's
        // 3.0-format arm26 test model (minimum_activation 0, min_control 1e-5)
        // with this class at all: its static-optimisation references for that
        // file come from `Object::renameType("Thelen2003Muscle",
        // "Thelen2003Muscle_Deprecated")`, as opensim-core's
        // testStaticOptimization does (use `MuscleKind::Thelen2003Deprecated`
        // to compare with them). Sinew still accepts 0: neither the SO force
        // per activation nor the rigid-tendon state uses minimum_activation,
        // and the SO bounds come from min_control.
        let min_act = p.within("minimum_activation", 0.01, 0.0, 1.0)?;
        if base.min_control < min_act {
            return Err(HillError::InvalidProperty {
                muscle: fe.name.clone(),
                property: "min_control".into(),
                value: base.min_control.to_string(),
                expected: format!("≥ minimum_activation ({min_act})"),
            });
        }
        let pennation = FixedWidthPennation::new(base.optimal_fiber_length_m, base.pennation_angle_at_optimal_rad, max_pen);
        Ok(Self {
            fmax_tendon_strain: p.above("FmaxTendonStrain", 0.04, 0.0)?,
            fmax_muscle_strain: p.above("FmaxMuscleStrain", 0.6, 0.0)?,
            kshape_active: p.above("KshapeActive", 0.45, 0.0)?,
            kshape_passive: p.above("KshapePassive", 5.0, 0.0)?,
            af: p.above("Af", 0.25, 0.0)?,
            flen,
            fv_linear_extrap_threshold: thr,
            minimum_activation: min_act,
            pennation,
            base,
        })
    }

    /// f_L(l̃) and df_L/dl̃.
    pub fn active_force_length(&self, norm_fiber_length: f64) -> (f64, f64) {
        let d = norm_fiber_length - 1.0;
        let f = (-d * d / self.kshape_active).exp();
        (f, -2.0 * d / self.kshape_active * f)
    }

    /// f_PE(l̃) and df_PE/dl̃.
    pub fn passive_force_length(&self, norm_fiber_length: f64) -> (f64, f64) {
        if norm_fiber_length <= 1.0 {
            return (0.0, 0.0);
        }
        let k = self.kshape_passive;
        let e = (k * (norm_fiber_length - 1.0) / self.fmax_muscle_strain).exp();
        let den = k.exp() - 1.0;
        ((e - 1.0) / den, k / self.fmax_muscle_strain * e / den)
    }

    /// (ε_toe, k_lin) of the tendon curve.
    fn tendon_toe(&self) -> (f64, f64) {
        let e0 = self.fmax_tendon_strain;
        let e3 = 3.0f64.exp();
        let e_toe = 99.0 * e0 * e3 / (166.0 * e3 - 67.0);
        (e_toe, 0.67 / (e0 - e_toe))
    }

    /// f_T(ε) and df_T/dε for tendon strain ε = l_T/l_Ts − 1.
    pub fn tendon_force_length(&self, strain: f64) -> (f64, f64) {
        let (e_toe, k_lin) = self.tendon_toe();
        let (k_toe, f_toe) = (3.0_f64, 0.33);
        if strain > e_toe {
            (k_lin * (strain - e_toe) + f_toe, k_lin)
        } else if strain > 0.0 {
            let c = f_toe / (k_toe.exp() - 1.0);
            let e = (k_toe * strain / e_toe).exp();
            (c * (e - 1.0), c * k_toe / e_toe * e)
        } else {
            (0.0, 0.0)
        }
    }

    /// Activation clamped to [minimum_activation, 1] as OpenSim does.
    pub fn clamp_activation(&self, a: f64) -> f64 {
        a.clamp(self.minimum_activation, 1.0)
    }

    /// f_V(ṽ) and df_V/dṽ at activation `a` (already clamped).
    pub fn force_velocity(&self, norm_fiber_velocity: f64, a: f64) -> (f64, f64) {
        let k = 0.25 + 0.75 * a;
        let w = norm_fiber_velocity / k;
        let (af, fl) = (self.af, self.flen);
        let c = 2.0 + 2.0 / af;
        let f0 = self.fv_linear_extrap_threshold * fl;
        let w0 = (f0 - 1.0) * (fl - 1.0) / (c * (fl - f0));
        let (f, dfdw) = if w <= -1.0 {
            (0.0, 0.0)
        } else if w <= 0.0 {
            let d = 1.0 - w / af;
            ((1.0 + w) / d, (1.0 + 1.0 / af) / (d * d))
        } else if w < w0 {
            let d = fl - 1.0 + w * c;
            ((fl - 1.0 + w * c * fl) / d, c * (fl - 1.0) * (fl - 1.0) / (d * d))
        } else {
            let s = c * (fl - f0) * (fl - f0) / ((fl - 1.0) * (fl - 1.0));
            (f0 + (w - w0) * s, s)
        };
        (f, dfdw / k)
    }

    /// The normalised velocity Thelen's Eqs. 6–7 give for `f_V` at
    /// activation `a` (the forward relation OpenSim inverts).
    pub fn velocity_from_force_velocity_multiplier(&self, fv: f64, a: f64) -> f64 {
        let k = 0.25 + 0.75 * a;
        let (af, fl) = (self.af, self.flen);
        let c = 2.0 + 2.0 / af;
        let f0 = self.fv_linear_extrap_threshold * fl;
        let w = if fv <= 0.0 {
            -1.0 + fv * (1.0 + 1.0 / af)
        } else if fv <= 1.0 {
            (fv - 1.0) / (1.0 + fv / af)
        } else if fv < f0 {
            (fv - 1.0) * (fl - 1.0) / (c * (fl - fv))
        } else {
            let w0 = (f0 - 1.0) * (fl - 1.0) / (c * (fl - f0));
            w0 + (fv - f0) * (fl - 1.0) * (fl - 1.0) / (c * (fl - f0) * (fl - f0))
        };
        k * w
    }

    /// Active fibre force along the tendon, N, as OpenSim's
    /// `calcActiveFiberForceAlongTendon(a, l_M, v_M)`:
    /// `F₀ a f_L(l̃) f_V(ṽ; a) cos α`, zero at or below the minimum fibre
    /// length; activation clamped to [minimum_activation, 1].
    pub fn active_fiber_force_along_tendon(&self, activation: f64, fiber_length_m: f64, fiber_velocity_mps: f64) -> f64 {
        if fiber_length_m <= self.pennation.minimum_fiber_length_m {
            return 0.0;
        }
        let b = &self.base;
        let a = self.clamp_activation(activation);
        let ln = self.pennation.clamp_fiber_length(fiber_length_m) / b.optimal_fiber_length_m;
        let vn = fiber_velocity_mps / (b.optimal_fiber_length_m * b.max_contraction_velocity_per_s);
        let fal = self.active_force_length(ln).0;
        let fv = self.force_velocity(vn, a).0;
        b.max_isometric_force_n * a * fal * fv * self.pennation.pennation_angle(fiber_length_m).cos()
    }

    /// OpenSim 4.6's `Thelen2003Muscle::calcInextensibleTendonActiveFiberForce(s, 1)`:
    /// rigid-tendon fibre length and velocity, then
    /// [`Self::active_fiber_force_along_tendon`] at activation 1.
    pub fn so_force_per_activation(&self, l_mt_m: f64, v_mt_mps: f64) -> f64 {
        let lm = self.pennation.fiber_length(l_mt_m, self.base.tendon_slack_length_m);
        if lm <= self.pennation.minimum_fiber_length_m {
            return 0.0;
        }
        let cos = self.pennation.pennation_angle(lm).cos();
        let vm = self.pennation.fiber_velocity(cos, v_mt_mps, 0.0);
        self.active_fiber_force_along_tendon(1.0, lm, vm)
    }

    /// Rigid-tendon state at full activation.
    pub fn rigid_tendon(&self, l_mt_m: f64, v_mt_mps: f64) -> RigidTendonState {
        let b = &self.base;
        let raw = self.pennation.fiber_length(l_mt_m, b.tendon_slack_length_m);
        let lm = self.pennation.clamp_fiber_length(raw);
        let alpha = self.pennation.pennation_angle(lm);
        let vm = self.pennation.fiber_velocity(alpha.cos(), v_mt_mps, 0.0);
        let ln = lm / b.optimal_fiber_length_m;
        let vn = vm / (b.optimal_fiber_length_m * b.max_contraction_velocity_per_s);
        let fv = self.force_velocity(vn, 1.0).0;
        let active = raw > self.pennation.minimum_fiber_length_m;
        rigid_state(b, lm, alpha, vm, (self.active_force_length(ln).0, fv, self.passive_force_length(ln).0), active)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn muscle(alpha: f64) -> Thelen2003 {
        let fe = crate::hill::test_element(
            "Thelen2003Muscle",
            &[
                ("max_isometric_force", 1000.0),
                ("optimal_fiber_length", 0.1),
                ("tendon_slack_length", 0.2),
                ("pennation_angle_at_optimal", alpha),
                ("FmaxTendonStrain", 0.033),
                ("KshapeActive", 0.5),
                ("KshapePassive", 4.0),
                ("Af", 0.3),
                ("Flen", 1.8),
            ],
        );
        Thelen2003::from_force_element(&fe).unwrap()
    }

    #[test]
    fn force_velocity_inverts_thelen_eq6() {
        let m = muscle(0.2);
        for &a in &[0.01, 0.3, 1.0] {
            for i in -30..=40 {
                let fv = i as f64 * 0.05;
                if fv < 0.0 {
                    continue;
                }
                let v = m.velocity_from_force_velocity_multiplier(fv, a);
                let (back, d) = m.force_velocity(v, a);
                assert!((back - fv).abs() < 1e-13 * fv.max(1.0), "a={a} fv={fv}: {back}");
                let h = 1e-7;
                let fd = (m.force_velocity(v + h, a).0 - m.force_velocity(v - h, a).0) / (2.0 * h);
                if fv > 0.0 && (fv - 1.0).abs() > 1e-3 && (fv - 0.95 * 1.8).abs() > 1e-3 {
                    assert!((d - fd).abs() < 1e-6 * d.abs().max(1.0), "a={a} fv={fv}: {d} vs {fd}");
                }
            }
        }
        assert_eq!(m.force_velocity(-1.5, 1.0).0, 0.0);
        assert!((m.force_velocity(0.0, 1.0).0 - 1.0).abs() < 1e-15);
    }

    #[test]
    fn curve_derivatives_match_finite_differences() {
        let m = muscle(0.0);
        let h = 1e-6;
        for i in 0..40 {
            let x = 0.4 + i as f64 * 0.03;
            let fd = (m.active_force_length(x + h).0 - m.active_force_length(x - h).0) / (2.0 * h);
            assert!((m.active_force_length(x).1 - fd).abs() < 1e-8);
            if (x - 1.0).abs() > 2.0 * h {
                let fd = (m.passive_force_length(x + h).0 - m.passive_force_length(x - h).0) / (2.0 * h);
                assert!((m.passive_force_length(x).1 - fd).abs() < 1e-7 * fd.abs().max(1.0));
            }
            let e = -0.01 + i as f64 * 0.002;
            let (e_toe, _) = m.tendon_toe();
            if e.abs() > 2.0 * h && (e - e_toe).abs() > 2.0 * h {
                let fd = (m.tendon_force_length(e + h).0 - m.tendon_force_length(e - h).0) / (2.0 * h);
                assert!((m.tendon_force_length(e).1 - fd).abs() < 1e-6 * fd.abs().max(1.0));
            }
        }
        // tendon curve reaches 1 at ε₀ᵀ and is C¹ at the toe
        assert!((m.tendon_force_length(0.033).0 - 1.0).abs() < 1e-12);
        let (e_toe, k_lin) = m.tendon_toe();
        assert!((m.tendon_force_length(e_toe * (1.0 - 1e-12)).1 - k_lin).abs() < 1e-6 * k_lin);
    }

    #[test]
    fn rigid_tendon_identities() {
        let m = muscle(0.3);
        let (l_mt, v_mt) = (0.31, -0.2);
        let s = m.rigid_tendon(l_mt, v_mt);
        assert!((s.fiber_length_m * s.cos_pennation - (l_mt - 0.2)).abs() < 1e-15);
        assert!((s.fiber_length_m * s.pennation_angle_rad.sin() - 0.1 * 0.3f64.sin()).abs() < 1e-15);
        // fibre velocity is d l_M/dt of the rigid-tendon fibre length
        let h = 1e-7;
        let fd = (m.rigid_tendon(l_mt + h * v_mt, v_mt).fiber_length_m - m.rigid_tendon(l_mt - h * v_mt, v_mt).fiber_length_m) / (2.0 * h);
        assert!((s.fiber_velocity_mps - fd).abs() < 1e-9);
        assert!((s.active_force_per_activation_n - m.so_force_per_activation(l_mt, v_mt)).abs() < 1e-12);
        assert_eq!(m.so_force_per_activation(0.2, 0.0), 0.0);
    }
}
