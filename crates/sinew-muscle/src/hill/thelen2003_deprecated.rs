//! `Thelen2003Muscle_Deprecated`: the pre-4.0 OpenSim implementation of
//! Thelen (2003), which the arm26 tutorial references and opensim-core's
//! static-optimisation regression standards were made with.
//!
//! Curves (l̃ = l_M/l_opt, ε = l_T/l_Ts − 1, ṽ_s = shortening velocity in
//! v_max l_opt):
//!
//! ```text
//!   f_L(l̃)  = exp(−(l̃ − 1)²/γ)                                      γ = KshapeActive
//!   f_PE(l̃) = exp(k_PE (l̃ − 1)/ε₀ᴹ) / exp(k_PE)          l̃ ≤ 1 + ε₀ᴹ
//!           = 1 + (k_PE/ε₀ᴹ)(l̃ − 1 − ε₀ᴹ)                 l̃ > 1 + ε₀ᴹ
//!   f_T(ε)  = 0.333333 (exp(3ε/ε_toe) − 1)/(exp(3) − 1)   0 < ε ≤ ε_toe = 0.609 ε₀ᵀ
//!           = (1.712/ε₀ᵀ)(ε − ε_toe) + 0.333333           ε > ε_toe
//!           (+ 0.001 (1 + ε) everywhere, so the tendon never goes fully slack)
//!   f_V(ṽ_s) = 1.8 − 1.8 / (1 + exp((0.04 − ṽ_s)/0.18))   (ActivationFiberLengthMuscle_Deprecated)
//! ```
//!
//! Static optimisation (`calcInextensibleTendonActiveFiberForce`) uses, in
//! spite of its name, the *compliant-tendon isometric* force at activation
//! 1 — the tendon force at which `F₀ f_T(ε) = F₀ (a f_L + f_PE) cos α` with
//! `l_T = L_MT − l_M cos α`, passive force included — times
//! `f_V(−cos α_opt · V_MT/(v_max l_opt))`. OpenSim finds that equilibrium
//! iteratively to within 0.01 N; [`Thelen2003Deprecated::isometric_force`]
//! brackets the root and solves it to machine precision.
//!
//! Reference: Thelen, D. G. (2003). J. Biomech. Eng. 125(1):70–77;
//! Delp et al. (2007), OpenSim, IEEE Trans. Biomed. Eng. 54(11):1940–1950.

use super::{HillError, MuscleBase, Props, RigidTendonState, rigid_state};
use sinew_model::ForceElement;

/// OpenSim's `ROUNDOFF_ERROR` (SimmMacros.h).
const ROUNDOFF: f64 = 2e-13;

/// Parameters of a `Thelen2003Muscle_Deprecated` (defaults in brackets).
#[derive(Debug, Clone, PartialEq)]
pub struct Thelen2003Deprecated {
    pub base: MuscleBase,
    /// `FmaxTendonStrain` ε₀ᵀ [0.033].
    pub fmax_tendon_strain: f64,
    /// `FmaxMuscleStrain` ε₀ᴹ [0.6].
    pub fmax_muscle_strain: f64,
    /// `KshapeActive` γ [0.5].
    pub kshape_active: f64,
    /// `KshapePassive` k_PE [4].
    pub kshape_passive: f64,
    /// `Af` [0.3], `Flen` [1.8], `damping` [0.05], `Vmax` [10], `Vmax0` [5]:
    /// used by its forward dynamics only, kept for completeness.
    pub af: f64,
    pub flen: f64,
    pub damping: f64,
    pub vmax: f64,
    pub vmax0: f64,
}

/// The compliant-tendon isometric equilibrium of a deprecated Thelen muscle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsometricEquilibrium {
    /// Tendon force, N.
    pub tendon_force_n: f64,
    pub fiber_length_m: f64,
    pub pennation_angle_rad: f64,
    pub tendon_length_m: f64,
}

impl Thelen2003Deprecated {
    pub fn from_force_element(fe: &ForceElement) -> Result<Self, HillError> {
        let p = Props { fe };
        let base = p.base(0.0)?;
        Ok(Self {
            fmax_tendon_strain: p.above("FmaxTendonStrain", 0.033, 0.0)?,
            fmax_muscle_strain: p.above("FmaxMuscleStrain", 0.6, 0.0)?,
            kshape_active: p.above("KshapeActive", 0.5, 0.0)?,
            kshape_passive: p.above("KshapePassive", 4.0, 0.0)?,
            af: p.above("Af", 0.3, 0.0)?,
            flen: p.above("Flen", 1.8, 1.0)?,
            damping: p.num("damping", 0.05)?,
            vmax: p.num("Vmax", 10.0)?,
            vmax0: p.num("Vmax0", 5.0)?,
            base,
        })
    }

    /// Muscle thickness w = l_opt sin α_opt, m.
    fn width_m(&self) -> f64 {
        self.base.optimal_fiber_length_m * self.base.pennation_angle_at_optimal_rad.sin()
    }

    /// Pennation of a fibre of length `l_m`: asin(w / l_M), 0 for a zero
    /// length or width, π/2 once w ≥ l_M.
    pub fn pennation_angle(&self, fiber_length_m: f64) -> f64 {
        if fiber_length_m < f64::EPSILON {
            return 0.0;
        }
        let s = self.width_m() / fiber_length_m;
        if s.is_nan() || s <= 0.0 {
            0.0
        } else if s >= 1.0 {
            std::f64::consts::FRAC_PI_2
        } else {
            s.asin()
        }
    }

    /// f_L(l̃) and its derivative.
    pub fn active_force_length(&self, l: f64) -> (f64, f64) {
        let d = l - 1.0;
        let f = (-d * d / self.kshape_active).exp();
        (f, -2.0 * d / self.kshape_active * f)
    }

    /// f_PE(l̃) and its derivative.
    pub fn passive_force_length(&self, l: f64) -> (f64, f64) {
        let (k, e0) = (self.kshape_passive, self.fmax_muscle_strain);
        if l > 1.0 + e0 {
            let slope = (k / e0) * (k * e0 / e0).exp() / k.exp();
            (1.0 + slope * (l - (1.0 + e0)), slope)
        } else {
            let f = (k * (l - 1.0) / e0).exp() / k.exp();
            (f, k / e0 * f)
        }
    }

    /// f_T(ε) (with its 0.001 (1 + ε) floor) and its derivative.
    pub fn tendon_force_length(&self, strain: f64) -> (f64, f64) {
        let e_toe = 0.609 * self.fmax_tendon_strain;
        let f_toe = 0.333333;
        let k_lin = 1.712 / self.fmax_tendon_strain;
        let (f, d) = if strain > e_toe {
            (k_lin * (strain - e_toe) + f_toe, k_lin)
        } else if strain > 0.0 {
            let c = f_toe / (3.0f64.exp() - 1.0);
            let e = (3.0 * strain / e_toe).exp();
            (c * (e - 1.0), c * 3.0 / e_toe * e)
        } else {
            (0.0, 0.0)
        };
        (f + 0.001 * (1.0 + strain), d + 0.001)
    }

    /// f_V(ṽ_s) of `ActivationFiberLengthMuscle_Deprecated` (shortening
    /// velocity positive) and its derivative.
    pub fn force_velocity(&self, norm_shortening_velocity: f64) -> (f64, f64) {
        let e = ((0.04 - norm_shortening_velocity) / 0.18).exp();
        (1.8 - 1.8 / (1.0 + e), -1.8 * e / (0.18 * (1.0 + e) * (1.0 + e)))
    }

    /// Compliant-tendon isometric equilibrium at musculotendon length
    /// `l_mt_m` and activation `a` (OpenSim's `computeIsometricForce`), with
    /// the tendon never shorter than its slack length.
    pub fn isometric_force(&self, l_mt_m: f64, a: f64) -> IsometricEquilibrium {
        let b = &self.base;
        let (lopt, lts, f0) = (b.optimal_fiber_length_m, b.tendon_slack_length_m, b.max_isometric_force_n);
        let w = self.width_m();
        let zero = |lm: f64| IsometricEquilibrium {
            tendon_force_n: 0.0,
            fiber_length_m: lm,
            pennation_angle_rad: self.pennation_angle(lm),
            tendon_length_m: l_mt_m - lm * self.pennation_angle(lm).cos(),
        };
        if lopt < ROUNDOFF {
            return zero(0.0);
        }
        // Fibre force along the tendon for a fibre length along the tendon x.
        let fiber_along = |x: f64| {
            let lm = (x * x + w * w).sqrt();
            let ln = lm / lopt;
            let fa = (self.active_force_length(ln).0 * a).max(0.0);
            let fp = self.passive_force_length(ln).0.max(0.0);
            (fa + fp) * f0 * self.pennation_angle(lm).cos()
        };
        if lts < ROUNDOFF {
            let lm = (l_mt_m * l_mt_m + w * w).sqrt();
            return IsometricEquilibrium {
                tendon_force_n: fiber_along(l_mt_m),
                fiber_length_m: lm,
                pennation_angle_rad: self.pennation_angle(lm),
                tendon_length_m: 0.0,
            };
        }
        if l_mt_m < lts {
            return zero(w);
        }
        let tendon = |x: f64| f0 * self.tendon_force_length((l_mt_m - x - lts) / lts).0;
        let g = |x: f64| tendon(x) - fiber_along(x);
        let x_max = l_mt_m - lts;
        let at = |x: f64| {
            let lm = (x * x + w * w).sqrt();
            IsometricEquilibrium { tendon_force_n: tendon(x), fiber_length_m: lm, pennation_angle_rad: self.pennation_angle(lm), tendon_length_m: l_mt_m - x }
        };
        let g_max = g(x_max);
        if g_max >= 0.0 {
            // Even a slack tendon pulls harder than the fibre: OpenSim's
            // iteration stays at the slack-length clamp.
            return at(x_max);
        }
        // g(0) = f_T(L_MT/l_Ts − 1) F₀ > 0 (the fibre is perpendicular).
        at(bracketed_root(g, 0.0, g(0.0), x_max, g_max))
    }

    /// OpenSim 4.6's SO force per activation for this model (see the module
    /// docs): isometric tendon force at a = 1 times
    /// `f_V(−cos α_opt V_MT/(v_max l_opt))`.
    pub fn so_force_per_activation(&self, l_mt_m: f64, v_mt_mps: f64) -> f64 {
        let b = &self.base;
        let iso = self.isometric_force(l_mt_m, 1.0).tendon_force_n;
        let vs = -b.pennation_angle_at_optimal_rad.cos() * v_mt_mps / (b.max_contraction_velocity_per_s * b.optimal_fiber_length_m);
        iso * self.force_velocity(vs).0
    }

    /// Rigid-tendon state at full activation with this model's curves
    /// (f_V evaluated at the shortening velocity −ṽ_M).
    pub fn rigid_tendon(&self, l_mt_m: f64, v_mt_mps: f64) -> RigidTendonState {
        let b = &self.base;
        let w = self.width_m();
        let x = (l_mt_m - b.tendon_slack_length_m).max(0.0);
        let lm = (x * x + w * w).sqrt();
        let alpha = self.pennation_angle(lm);
        let vm = v_mt_mps * alpha.cos();
        let ln = lm / b.optimal_fiber_length_m;
        let vn = vm / (b.max_contraction_velocity_per_s * b.optimal_fiber_length_m);
        rigid_state(b, lm, alpha, vm, (self.active_force_length(ln).0, self.force_velocity(-vn).0, self.passive_force_length(ln).0), lm > 0.0)
    }
}

/// A root of `g` in `[a, b]` with `g(a) > 0 > g(b)`: Illinois false
/// position with bisection safeguard, to a bracket of a few ulps.
fn bracketed_root(g: impl Fn(f64) -> f64, mut a: f64, mut ga: f64, mut b: f64, mut gb: f64) -> f64 {
    let mut side = 0i8;
    for _ in 0..300 {
        if (b - a).abs() <= 4.0 * f64::EPSILON * b.abs().max(a.abs()) {
            break;
        }
        let mut x = (a * gb - b * ga) / (gb - ga);
        if !(x > a.min(b) && x < a.max(b)) {
            x = 0.5 * (a + b);
        }
        let gx = g(x);
        if gx == 0.0 {
            return x;
        }
        if (gx > 0.0) == (ga > 0.0) {
            a = x;
            ga = gx;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = x;
            gb = gx;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    if ga.abs() < gb.abs() { a } else { b }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn muscle() -> Thelen2003Deprecated {
        let fe = crate::hill::test_element(
            "Thelen2003Muscle_Deprecated",
            &[("max_isometric_force", 798.52), ("optimal_fiber_length", 0.134), ("tendon_slack_length", 0.143), ("pennation_angle_at_optimal", 0.20944)],
        );
        Thelen2003Deprecated::from_force_element(&fe).unwrap()
    }

    #[test]
    fn isometric_equilibrium_balances_tendon_and_fibre() {
        let m = muscle();
        for &l in &[0.2, 0.25, 0.2776, 0.3, 0.35] {
            let e = m.isometric_force(l, 1.0);
            let ln = e.fiber_length_m / 0.134;
            let fib = (m.active_force_length(ln).0 + m.passive_force_length(ln).0) * 798.52 * e.pennation_angle_rad.cos();
            assert!((e.tendon_force_n - fib).abs() < 1e-9 * fib, "L={l}: {} vs {fib}", e.tendon_force_n);
            assert!((e.tendon_length_m + e.fiber_length_m * e.pennation_angle_rad.cos() - l).abs() < 1e-15);
            assert!((e.fiber_length_m * e.pennation_angle_rad.sin() - 0.134 * 0.20944f64.sin()).abs() < 1e-15);
        }
        assert_eq!(m.isometric_force(0.1, 1.0).tendon_force_n, 0.0);
    }

    #[test]
    fn curve_derivatives_match_finite_differences() {
        let m = muscle();
        let h = 1e-6;
        for i in 0..50 {
            let x = 0.3 + i as f64 * 0.03;
            let fd = (m.passive_force_length(x + h).0 - m.passive_force_length(x - h).0) / (2.0 * h);
            assert!((m.passive_force_length(x).1 - fd).abs() < 1e-7 * fd.abs().max(1.0));
            let v = -1.0 + i as f64 * 0.04;
            let fd = (m.force_velocity(v + h).0 - m.force_velocity(v - h).0) / (2.0 * h);
            assert!((m.force_velocity(v).1 - fd).abs() < 1e-8);
            let e = 0.0005 + i as f64 * 0.0011;
            if (e - 0.609 * 0.033).abs() > 2.0 * h {
                let fd = (m.tendon_force_length(e + h).0 - m.tendon_force_length(e - h).0) / (2.0 * h);
                assert!((m.tendon_force_length(e).1 - fd).abs() < 1e-6 * fd.abs().max(1.0));
            }
        }
    }
}
