//! `Schutte1993Muscle_Deprecated` (and `Schutte1993Muscle`, which OpenSim
//! 4.6 reads as it): Schutte's (1993) Hill-type muscle with spline curves,
//! as in OpenSim's WristModel (Gonzalez, Buchanan & Delp 1997).
//!
//! Curves (l̃ = l_M/l_opt, ε = l_T/l_Ts − 1, ṽ_s = shortening velocity in
//! v_max l_opt), each a `SimmSpline` property of the muscle with OpenSim's
//! default knots when absent:
//!
//! ```text
//!   f_L(l̃)   = active_force_length_curve(l̃)         (clamped at 0)
//!   f_PE(l̃)  = passive_force_length_curve(l̃),  or exp(8 (l̃ − 1)) / exp(4)
//!              when the property is absent from the file (OpenSim tests
//!              "value is default", not the knots)
//!   f_T(ε)   = tendon_force_length_curve(ε)          (0 for ε < 0)
//!   f_V(ṽ_s) = 1.8 − 1.8 / (1 + exp((0.04 − ṽ_s)/0.18))
//!              (ActivationFiberLengthMuscle_Deprecated's force–velocity)
//! ```
//!
//! # Static optimisation in OpenSim 4.6
//!
//! `calcInextensibleTendonActiveFiberForce(s, 1)` of
//! `ActivationFiberLengthMuscle_Deprecated` is, whatever its name, the
//! *compliant-tendon isometric* force at full activation,
//! `computeIsometricForce(s, 1)` — tendon force where
//! `F₀ f_T(ε) = F₀ (a f_L + f_PE) cos α` with `l_T = L_MT − l_M cos α`,
//! passive force included — times `f_V(−cos α_opt · V_MT / (v_max l_opt))`.
//! Schutte's `computeIsometricForce` finds that equilibrium by its own
//! iteration (start at l_M = l_opt; a stiffness-scaled Newton-like step
//! limited to l_opt/2, or regula falsi once the force error changes sign;
//! stop when |F_T − F_M cos α| ≤ 0.01 N or after 100 steps; the tendon is
//! never shorter than its slack length). The equilibrium is therefore only
//! as good as 0.01 N, and [`Schutte1993Deprecated::isometric_force`]
//! reproduces that iteration step for step so Sinew's SO sees OpenSim's
//! number, not the exact root.
//!
//! References: Schutte, L. M. (1992) Using musculoskeletal models to
//! explore strategies for improving performance in electrical stimulation-
//! induced leg cycle ergometry. PhD thesis, Stanford University; Schutte,
//! Rodgers, Zajac & Glaser (1993) IEEE Trans. Rehabil. Eng. 1(2):109–125;
//! Gonzalez, Buchanan & Delp (1997) J. Biomech. 30(7):705–712.

use sinew_model::function::CubicSpline;
use sinew_model::{ForceElement, Function};

use super::{HillError, MuscleBase, Props, RigidTendonState, rigid_state};

/// OpenSim's `ROUNDOFF_ERROR` (SimmMacros.h).
const ROUNDOFF: f64 = 2e-13;
/// `computeIsometricForce`'s `ERROR_LIMIT`, N.
const ERROR_LIMIT_N: f64 = 0.01;
/// `computeIsometricForce`'s `MAX_ITERATIONS`.
const MAX_ITERATIONS: usize = 100;

/// OpenSim's default curves (`Schutte1993Muscle_Deprecated::constructProperties`).
const DEFAULT_TENDON_X: [f64; 17] =
    [-10.0, -0.002, -0.001, 0.0, 0.00131, 0.00281, 0.00431, 0.00581, 0.00731, 0.00881, 0.0103, 0.0118, 0.0123, 9.2, 9.201, 9.202, 20.0];
const DEFAULT_TENDON_Y: [f64; 17] = [0.0, 0.0, 0.0, 0.0, 0.0108, 0.0257, 0.0435, 0.0652, 0.0915, 0.123, 0.161, 0.208, 0.227, 345.0, 345.0, 345.0, 345.0];
const DEFAULT_ACTIVE_X: [f64; 21] = [
    -5.307692, -4.307692, -1.923077, -0.884615, -0.269231, 0.230769, 0.461538, 0.52725, 0.62875, 0.71875, 0.86125, 1.045, 1.2175, 1.43875, 1.5, 1.615385, 2.0,
    2.961538, 3.692308, 5.461538, 9.901902,
];
const DEFAULT_ACTIVE_Y: [f64; 21] = [
    0.012188, 0.021899, 0.036466, 0.052493, 0.075312, 0.114158, 0.157859, 0.226667, 0.636667, 0.856667, 0.95, 0.993333, 0.77, 0.246667, 0.193821, 0.133252,
    0.072683, 0.044417, 0.036341, 0.021899, 0.007332,
];

/// Parameters of a `Schutte1993Muscle_Deprecated` (OpenSim defaults in brackets).
#[derive(Debug, Clone, PartialEq)]
pub struct Schutte1993Deprecated {
    pub base: MuscleBase,
    /// `time_scale` [0.1], s: the model's time normalisation (dynamics only).
    pub time_scale_s: f64,
    /// `activation1` [7.667], `activation2` [1.459854]: activation dynamics
    /// rates (dynamics only).
    pub activation1: f64,
    pub activation2: f64,
    /// `damping` [0.1]: fibre damping (dynamics only; zero fibre speed in
    /// the isometric force).
    pub damping: f64,
    /// `tendon_force_length_curve` f_T(ε).
    pub tendon_force_length: Function,
    /// `active_force_length_curve` f_L(l̃).
    pub active_force_length: Function,
    /// `passive_force_length_curve` f_PE(l̃); `None` when the file leaves it
    /// out, in which case OpenSim uses `exp(8 (l̃ − 1)) / exp(4)`.
    pub passive_force_length: Option<Function>,
}

/// Result of the isometric equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchutteIsometric {
    /// Tendon force, N (OpenSim's return value).
    pub tendon_force_n: f64,
    /// Fibre length the iteration ended at, m (OpenSim's fibre-length state).
    pub fiber_length_m: f64,
    /// Iterations taken (100 = not converged to 0.01 N).
    pub iterations: usize,
}

fn curve(p: &Props<'_>, name: &str, x: &[f64], y: &[f64]) -> Result<Function, HillError> {
    match p.fe.functions.get(name) {
        Some(f) => Ok(f.clone()),
        None => CubicSpline::simm(x.to_vec(), y.to_vec()).map(Function::Cubic).map_err(|source| HillError::CurveFunction {
            muscle: p.fe.name.clone(),
            curve: name.into(),
            source,
        }),
    }
}

impl Schutte1993Deprecated {
    pub fn from_force_element(fe: &ForceElement) -> Result<Self, HillError> {
        let p = Props { fe };
        let base = p.base(0.0)?;
        Ok(Self {
            time_scale_s: p.above("time_scale", 0.1, 0.0)?,
            activation1: p.num("activation1", 7.667)?,
            activation2: p.num("activation2", 1.459854)?,
            damping: p.num("damping", 0.1)?,
            tendon_force_length: curve(&p, "tendon_force_length_curve", &DEFAULT_TENDON_X, &DEFAULT_TENDON_Y)?,
            active_force_length: curve(&p, "active_force_length_curve", &DEFAULT_ACTIVE_X, &DEFAULT_ACTIVE_Y)?,
            passive_force_length: fe.functions.get("passive_force_length_curve").cloned(),
            base,
        })
    }

    /// Muscle width w = l_opt sin α_opt, m.
    fn width_m(&self) -> f64 {
        self.base.optimal_fiber_length_m * self.base.pennation_angle_at_optimal_rad.sin()
    }

    /// `ActivationFiberLengthMuscle_Deprecated::calcPennation`: asin(w / l_M),
    /// 0 for a zero length or width, π/2 once w ≥ l_M.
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

    /// f_L(l̃), not clamped (OpenSim's `calcActiveForce`).
    pub fn active_force_length_value(&self, norm_fiber_length: f64) -> f64 {
        self.active_force_length.value(norm_fiber_length)
    }

    /// f_PE(l̃) at zero fibre speed (`calcNonzeroPassiveForce(l̃, 0)`).
    pub fn passive_force_length_value(&self, norm_fiber_length: f64) -> f64 {
        match &self.passive_force_length {
            Some(f) => f.value(norm_fiber_length),
            None => (8.0 * (norm_fiber_length - 1.0)).exp() / 4.0f64.exp(),
        }
    }

    /// f_T(ε), 0 for a slack tendon (`calcTendonForce`).
    pub fn tendon_force_length_value(&self, strain: f64) -> f64 {
        if strain < 0.0 { 0.0 } else { self.tendon_force_length.value(strain) }
    }

    /// f_V(ṽ_s), shortening velocity positive
    /// (`ActivationFiberLengthMuscle_Deprecated::evaluateForceLengthVelocityCurve`
    /// at a = 1, l̃ = 1).
    pub fn force_velocity(&self, norm_shortening_velocity: f64) -> f64 {
        1.8 - 1.8 / (1.0 + ((0.04 - norm_shortening_velocity) / 0.18).exp())
    }

    /// `Schutte1993Muscle_Deprecated::computeIsometricForce(s, a)` at
    /// musculotendon length `l_mt_m`, step for step (see the module docs).
    pub fn isometric_force(&self, l_mt_m: f64, a: f64) -> SchutteIsometric {
        let b = &self.base;
        let (lopt, lts, f0) = (b.optimal_fiber_length_m, b.tendon_slack_length_m, b.max_isometric_force_n);
        let done = |tendon_force_n, fiber_length_m, iterations| SchutteIsometric { tendon_force_n, fiber_length_m, iterations };
        if lopt < ROUNDOFF {
            return done(0.0, 0.0, 0);
        }
        let length = l_mt_m;
        let width = self.width_m();
        if lts < ROUNDOFF {
            let cos_factor = (width / length).atan().cos();
            let fiber = length / cos_factor;
            let active = (self.active_force_length_value(fiber / lopt) * a * f0).max(0.0);
            let passive = self.passive_force_length_value(fiber / lopt) * f0;
            return done((active + passive) * cos_factor, fiber, 0);
        }
        if length < lts {
            return done(0.0, width, 0);
        }
        let mut fiber = lopt;
        let mut cos_factor = self.pennation_angle(fiber).cos();
        let mut tendon_length = length - fiber * cos_factor;
        if tendon_length < lts {
            tendon_length = lts;
            cos_factor = (width / (length - tendon_length)).atan().cos();
            fiber = (length - tendon_length) / cos_factor;
            if fiber < width {
                fiber = width;
            }
        }
        let sign = |v: f64| if v >= 0.0 { 1 } else { -1 };
        let mut old_fiber = f64::NAN;
        let mut error = 0.0;
        let mut tendon_force = 0.0;
        let mut iterations = 0;
        for i in 0..MAX_ITERATIONS {
            iterations = i + 1;
            let active = (self.active_force_length_value(fiber / lopt) * a).max(0.0);
            let passive = self.passive_force_length_value(fiber / lopt).max(0.0);
            let fiber_force = (active + passive) * f0 * cos_factor;
            let strain = tendon_length / lts - 1.0;
            tendon_force = if strain < 0.0 { 0.0 } else { self.tendon_force_length.value(strain) * f0 };
            let mut old_error = error;
            error = tendon_force - fiber_force;
            if error.abs() <= ERROR_LIMIT_N {
                break;
            }
            if i == 0 {
                old_error = error;
            }
            if sign(error) != sign(old_error) {
                let percent = error.abs() / (error.abs() + old_error.abs());
                let tmp = old_fiber;
                old_fiber = fiber;
                fiber += percent * (tmp - fiber);
            } else {
                // OpenSim's stiffness estimates: the tendon's from the curve
                // value (not its slope), raised to at least the force-scaled
                // stiffness of a tendon with E = 1200 MPa at 32 MPa.
                let tendon_elastic_modulus = 1200.0;
                let tendon_max_stress = 32.0;
                let mut tendon_stiffness = self.tendon_force_length.value(strain) * f0 / lts;
                let min_tendon_stiffness = (active + passive) * tendon_elastic_modulus * f0 / (tendon_max_stress * lts);
                if tendon_stiffness < min_tendon_stiffness {
                    tendon_stiffness = min_tendon_stiffness;
                }
                let fiber_stiffness = f0 / lopt * (self.active_force_length_value(fiber / lopt) + self.passive_force_length_value(fiber / lopt));
                let mut length_change = (error / (fiber_stiffness / cos_factor + tendon_stiffness)).abs();
                if (length_change / lopt).abs() > 0.5 {
                    length_change = 0.5 * lopt;
                }
                old_fiber = fiber;
                if error > 0.0 {
                    fiber += length_change;
                } else {
                    fiber -= length_change;
                }
            }
            cos_factor = self.pennation_angle(fiber).cos();
            tendon_length = length - fiber * cos_factor;
            if tendon_length < lts {
                tendon_length = lts;
                cos_factor = (width / (length - tendon_length)).atan().cos();
                fiber = (length - tendon_length) / cos_factor;
            }
        }
        done(tendon_force, fiber, iterations)
    }

    /// OpenSim 4.6's SO force per activation for this model (see the module
    /// docs): isometric tendon force at a = 1 times
    /// `f_V(−cos α_opt V_MT/(v_max l_opt))`.
    pub fn so_force_per_activation(&self, l_mt_m: f64, v_mt_mps: f64) -> f64 {
        let b = &self.base;
        let iso = self.isometric_force(l_mt_m, 1.0).tendon_force_n;
        let vs = -b.pennation_angle_at_optimal_rad.cos() * v_mt_mps / (b.max_contraction_velocity_per_s * b.optimal_fiber_length_m);
        iso * self.force_velocity(vs)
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
        rigid_state(
            b,
            lm,
            alpha,
            vm,
            (self.active_force_length_value(ln).max(0.0), self.force_velocity(-vn), self.passive_force_length_value(ln).max(0.0)),
            lm > 0.0,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn muscle(passive: bool) -> Schutte1993Deprecated {
        let mut fe = crate::hill::test_element(
            "Schutte1993Muscle_Deprecated",
            &[("max_isometric_force", 59.7), ("optimal_fiber_length", 0.0628), ("tendon_slack_length", 0.2185), ("pennation_angle_at_optimal", 0.05410521)],
        );
        if passive {
            let x = vec![-35.0, 0.998, 0.999, 1.15, 1.25, 1.35, 1.45, 1.55, 1.65, 1.75, 1.7501, 1.7502, 35.0];
            let y = vec![0.0, 0.0, 0.0, 0.0, 0.035, 0.12, 0.26, 0.55, 1.17, 2.0, 2.0, 2.0, 2.0];
            fe.functions.insert("passive_force_length_curve".into(), Function::Cubic(CubicSpline::simm(x, y).unwrap()));
        }
        Schutte1993Deprecated::from_force_element(&fe).unwrap()
    }

    #[test]
    fn isometric_force_balances_tendon_and_fibre_within_opensims_limit() {
        for passive in [false, true] {
            let m = muscle(passive);
            for i in 0..40 {
                let l = 0.24 + 0.002 * i as f64;
                let e = m.isometric_force(l, 1.0);
                assert!(e.iterations < MAX_ITERATIONS, "L = {l}: not converged");
                // The returned tendon force and fibre length are those of the
                // last step: the fibre side agrees within ERROR_LIMIT.
                let lm = e.fiber_length_m;
                let cos = m.pennation_angle(lm).cos();
                let fibre = (m.active_force_length_value(lm / 0.0628).max(0.0) + m.passive_force_length_value(lm / 0.0628).max(0.0)) * 59.7 * cos;
                assert!((e.tendon_force_n - fibre).abs() <= ERROR_LIMIT_N + 1e-9, "L = {l}: tendon {} fibre {fibre}", e.tendon_force_n);
                assert!(e.tendon_force_n > 0.0);
            }
        }
    }

    #[test]
    fn slack_musculotendon_unit_carries_no_force() {
        let m = muscle(true);
        let e = m.isometric_force(0.2, 1.0);
        assert_eq!(e.tendon_force_n, 0.0);
        assert_eq!(e.fiber_length_m, 0.0628 * 0.05410521f64.sin());
    }

    #[test]
    fn default_passive_curve_is_opensims_exponential() {
        let m = muscle(false);
        assert!((m.passive_force_length_value(1.0) - (-4.0f64).exp()).abs() < 1e-17);
        assert!((m.passive_force_length_value(1.5) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn force_velocity_is_one_near_isometric_and_monotone() {
        let m = muscle(true);
        assert!((m.force_velocity(0.0) - (1.8 - 1.8 / (1.0 + (0.04f64 / 0.18).exp()))).abs() < 1e-16);
        let mut last = f64::INFINITY;
        for i in 0..50 {
            let v = -1.0 + 0.04 * i as f64;
            let f = m.force_velocity(v);
            assert!(f < last);
            last = f;
        }
    }
}
