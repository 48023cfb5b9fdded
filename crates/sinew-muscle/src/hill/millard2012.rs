//! `Millard2012EquilibriumMuscle` (Millard, Uchida, Seth & Delp 2013).
//!
//! Active fibre force `F₀ a f_L(l̃_M) f_V(ṽ_M)`, passive `F₀ f_PE(l̃_M)`
//! (plus damping `F₀ β ṽ_M` in the damped model), tendon `F₀ f_T(l̃_T)`; the
//! four curves are the quintic Bézier curves of [`super::curves`], read from
//! the muscle's `<ActiveForceLengthCurve>`, `<ForceVelocityCurve>`,
//! `<FiberForceLengthCurve>` and `<TendonForceLengthCurve>` objects.
//!
//! OpenSim 4.6 adjusts some curve parameters when the muscle is finalised
//! (`extendFinalizeFromProperties`), and so does this type:
//!
//! - damped model (`fiber_damping` ≥ 0.001) or rigid tendon: the
//!   active force–length `minimum_value` becomes 0, the force–velocity
//!   slopes at ±v_max become 0, `minimum_activation` is clamped to [0, 1];
//! - undamped model with an elastic tendon ("classic" Hill): the
//!   `minimum_value` is raised to at least 0.1 and the slopes at ±v_max to
//!   at least half the slopes near v_max.
//!
//! The minimum fibre length is `max(ε^(7/8), l̃_min,active l_opt, h/sin α_max)`.
//!
//! Static optimisation: [`Millard2012::so_force_per_activation`] reproduces
//! OpenSim 4.6's `calcInextensibleTendonActiveFiberForce(s, 1)`, which in its
//! last step takes the pennation angle of the *normalised* fibre length —
//! `sin α' = l_opt sin α_opt / l̃_M` with the numerator in metres — so for a
//! pennate muscle its `cos α'` is closer to 1 than the true `cos α`
//! (≈ 12 % more force for soleus in gait10dof18musc). The fibre velocity does
//! use the true α. [`Millard2012::rigid_tendon`] gives the consistent values.
//!
//! Reference: Millard, M., Uchida, T., Seth, A., Delp, S. L. (2013).
//! Flexing computational muscle: modeling and simulation of musculotendon
//! dynamics. J. Biomech. Eng. 135(2):021005.

use super::curves::{ActiveForceLengthCurve, FiberForceLengthCurve, ForceVelocityCurve, TendonForceLengthCurve};
use super::pennation::{FixedWidthPennation, SIGNIFICANT_REAL};
use super::smooth_segmented::SmoothSegmentedFunction;
use super::{HillError, MuscleBase, Props, RigidTendonState, rigid_state};
use sinew_model::ForceElement;

/// OpenSim's `MIN_NONZERO_DAMPING_COEFFICIENT`.
const MIN_NONZERO_DAMPING: f64 = 0.001;

/// A Millard 2012 equilibrium muscle with its curves built.
#[derive(Debug, Clone, PartialEq)]
pub struct Millard2012 {
    pub base: MuscleBase,
    /// `fiber_damping` β [0.1]; below 0.001 it is taken as 0 (undamped).
    pub fiber_damping: f64,
    /// `minimum_activation` [0.01] after OpenSim's adjustment.
    pub minimum_activation: f64,
    /// Curve parameters after OpenSim's adjustments.
    pub active_force_length_params: ActiveForceLengthCurve,
    pub force_velocity_params: ForceVelocityCurve,
    pub fiber_force_length_params: FiberForceLengthCurve,
    pub tendon_force_length_params: TendonForceLengthCurve,
    pub active_force_length: SmoothSegmentedFunction,
    pub force_velocity: SmoothSegmentedFunction,
    pub fiber_force_length: SmoothSegmentedFunction,
    pub tendon_force_length: SmoothSegmentedFunction,
    pub pennation: FixedWidthPennation,
    /// max(ε^(7/8), l̃_min,active l_opt, h/sin α_max), m.
    pub minimum_fiber_length_m: f64,
}

impl Millard2012 {
    pub fn from_force_element(fe: &ForceElement) -> Result<Self, HillError> {
        let p = Props { fe };
        let base = p.base(0.01)?;
        let mut damping = p.num("fiber_damping", 0.1)?;
        let damped = damping >= MIN_NONZERO_DAMPING;
        if !damped {
            damping = 0.0;
        }
        let mut min_act = p.num("minimum_activation", 0.01)?;
        let max_pen = p.within("maximum_pennation_angle", 0.1f64.acos(), 0.0, std::f64::consts::FRAC_PI_2)?;

        let n = |o: &str, k: &str, d: f64| p.nested(o, k).unwrap_or(d);
        let d = ActiveForceLengthCurve::default();
        let o = "ActiveForceLengthCurve";
        let mut fal = ActiveForceLengthCurve {
            min_norm_active_fiber_length: n(o, "min_norm_active_fiber_length", d.min_norm_active_fiber_length),
            transition_norm_fiber_length: n(o, "transition_norm_fiber_length", d.transition_norm_fiber_length),
            max_norm_active_fiber_length: n(o, "max_norm_active_fiber_length", d.max_norm_active_fiber_length),
            shallow_ascending_slope: n(o, "shallow_ascending_slope", d.shallow_ascending_slope),
            minimum_value: n(o, "minimum_value", d.minimum_value),
        };
        let d = ForceVelocityCurve::default();
        let o = "ForceVelocityCurve";
        let mut fv = ForceVelocityCurve {
            concentric_slope_at_vmax: n(o, "concentric_slope_at_vmax", d.concentric_slope_at_vmax),
            concentric_slope_near_vmax: n(o, "concentric_slope_near_vmax", d.concentric_slope_near_vmax),
            isometric_slope: n(o, "isometric_slope", d.isometric_slope),
            eccentric_slope_at_vmax: n(o, "eccentric_slope_at_vmax", d.eccentric_slope_at_vmax),
            eccentric_slope_near_vmax: n(o, "eccentric_slope_near_vmax", d.eccentric_slope_near_vmax),
            max_eccentric_velocity_force_multiplier: n(o, "max_eccentric_velocity_force_multiplier", d.max_eccentric_velocity_force_multiplier),
            concentric_curviness: n(o, "concentric_curviness", d.concentric_curviness),
            eccentric_curviness: n(o, "eccentric_curviness", d.eccentric_curviness),
        };
        let o = "FiberForceLengthCurve";
        let d = FiberForceLengthCurve::default();
        let fpe = FiberForceLengthCurve {
            strain_at_zero_force: n(o, "strain_at_zero_force", d.strain_at_zero_force),
            strain_at_one_norm_force: n(o, "strain_at_one_norm_force", d.strain_at_one_norm_force),
            stiffness_at_low_force: p.nested(o, "stiffness_at_low_force"),
            stiffness_at_one_norm_force: p.nested(o, "stiffness_at_one_norm_force"),
            curviness: p.nested(o, "curviness"),
        };
        let o = "TendonForceLengthCurve";
        let d = TendonForceLengthCurve::default();
        let ft = TendonForceLengthCurve {
            strain_at_one_norm_force: n(o, "strain_at_one_norm_force", d.strain_at_one_norm_force),
            stiffness_at_one_norm_force: p.nested(o, "stiffness_at_one_norm_force"),
            norm_force_at_toe_end: p.nested(o, "norm_force_at_toe_end"),
            curviness: p.nested(o, "curviness"),
        };

        let near_c = fv.concentric_slope_near_vmax;
        let near_e = fv.eccentric_slope_near_vmax;
        for (key, v) in [("concentric_slope_near_vmax", near_c), ("eccentric_slope_near_vmax", near_e)] {
            if v < f64::EPSILON.sqrt() {
                return Err(HillError::Curve {
                    muscle: fe.name.clone(),
                    curve: "ForceVelocityCurve".into(),
                    message: format!("{key} is {v}, expected ≥ 1.49e-8"),
                });
            }
        }
        if !base.ignore_tendon_compliance && !damped {
            // Classic Hill model with an elastic tendon.
            if min_act < 0.01 {
                return Err(HillError::InvalidProperty {
                    muscle: fe.name.clone(),
                    property: "minimum_activation".into(),
                    value: min_act.to_string(),
                    expected: "≥ 0.01 for the undamped model with an elastic tendon".into(),
                });
            }
            fal.minimum_value = fal.minimum_value.max(0.1);
            fv.concentric_slope_at_vmax = fv.concentric_slope_at_vmax.max(0.5 * near_c);
            fv.eccentric_slope_at_vmax = fv.eccentric_slope_at_vmax.max(0.5 * near_e);
        } else {
            min_act = min_act.clamp(0.0, 1.0);
            fal.minimum_value = fal.minimum_value.min(0.0);
            fv.concentric_slope_at_vmax = fv.concentric_slope_at_vmax.min(0.0);
            fv.eccentric_slope_at_vmax = fv.eccentric_slope_at_vmax.min(0.0);
        }
        if base.min_control < min_act {
            return Err(HillError::InvalidProperty {
                muscle: fe.name.clone(),
                property: "min_control".into(),
                value: base.min_control.to_string(),
                expected: format!("≥ minimum_activation ({min_act})"),
            });
        }

        let active_force_length = fal.build().map_err(|e| p.curve_error("ActiveForceLengthCurve", e))?;
        let force_velocity = fv.build().map_err(|e| p.curve_error("ForceVelocityCurve", e))?;
        let fiber_force_length = fpe.build().map_err(|e| p.curve_error("FiberForceLengthCurve", e))?;
        let tendon_force_length = ft.build().map_err(|e| p.curve_error("TendonForceLengthCurve", e))?;
        let pennation = FixedWidthPennation::new(base.optimal_fiber_length_m, base.pennation_angle_at_optimal_rad, max_pen);
        let minimum_fiber_length_m = SIGNIFICANT_REAL.max(fal.min_norm_active_fiber_length * base.optimal_fiber_length_m).max(pennation.minimum_fiber_length_m);
        Ok(Self {
            base,
            fiber_damping: damping,
            minimum_activation: min_act,
            active_force_length_params: fal,
            force_velocity_params: fv,
            fiber_force_length_params: fpe,
            tendon_force_length_params: ft,
            active_force_length,
            force_velocity,
            fiber_force_length,
            tendon_force_length,
            pennation,
            minimum_fiber_length_m,
        })
    }

    /// OpenSim 4.6's `calcInextensibleTendonActiveFiberForce(s, 1)` (see the
    /// module docs for its use of the normalised length in the last `cos`).
    pub fn so_force_per_activation(&self, l_mt_m: f64, v_mt_mps: f64) -> f64 {
        let b = &self.base;
        let lm = self.pennation.fiber_length(l_mt_m, b.tendon_slack_length_m);
        let alpha = self.pennation.pennation_angle(lm);
        let vm = self.pennation.fiber_velocity(alpha.cos(), v_mt_mps, 0.0);
        if vm.is_nan() || lm <= self.minimum_fiber_length_m {
            return 0.0;
        }
        let a = 1.0f64.clamp(self.minimum_activation, 1.0);
        let ln = lm / b.optimal_fiber_length_m;
        let vn = vm / (b.optimal_fiber_length_m * b.max_contraction_velocity_per_s);
        let fal = self.active_force_length.value(ln);
        let fv = self.force_velocity.value(vn);
        // OpenSim 4.6 passes the normalised length to calcPennationAngle here.
        let alpha_quirk = self.pennation.pennation_angle(ln);
        b.max_isometric_force_n * a * fal * fv * alpha_quirk.cos()
    }

    /// Rigid-tendon state at full activation (as the muscle computes it with
    /// `ignore_tendon_compliance = true`).
    pub fn rigid_tendon(&self, l_mt_m: f64, v_mt_mps: f64) -> RigidTendonState {
        let b = &self.base;
        let lm = self.pennation.fiber_length(l_mt_m, b.tendon_slack_length_m).max(self.minimum_fiber_length_m);
        let alpha = self.pennation.pennation_angle(lm);
        let tendon_length = l_mt_m - lm * alpha.cos();
        // A fibre clamped at its minimum length leaves the tendon buckled:
        // OpenSim then takes the fibre as still (v_M = 0, f_V = 1).
        let (vm, fv) = if tendon_length < b.tendon_slack_length_m - SIGNIFICANT_REAL {
            (0.0, 1.0)
        } else {
            let vm = self.pennation.fiber_velocity(alpha.cos(), v_mt_mps, 0.0);
            (vm, self.force_velocity.value(vm / (b.optimal_fiber_length_m * b.max_contraction_velocity_per_s)))
        };
        let ln = lm / b.optimal_fiber_length_m;
        rigid_state(b, lm, alpha, vm, (self.active_force_length.value(ln), fv, self.fiber_force_length.value(ln)), true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damped_default_adjusts_curves_like_opensim() {
        let fe = crate::hill::test_element("Millard2012EquilibriumMuscle", &[("pennation_angle_at_optimal", 0.3)]);
        let m = Millard2012::from_force_element(&fe).unwrap();
        assert_eq!(m.active_force_length_params.minimum_value, 0.0);
        assert_eq!(m.fiber_damping, 0.1);
        let fe = crate::hill::test_element("Millard2012EquilibriumMuscle", &[("fiber_damping", 0.0)]);
        let m = Millard2012::from_force_element(&fe).unwrap();
        assert_eq!(m.active_force_length_params.minimum_value, 0.1);
        assert_eq!(m.force_velocity_params.concentric_slope_at_vmax, 0.125);
        assert_eq!(m.force_velocity_params.eccentric_slope_at_vmax, 0.075);
    }

    #[test]
    fn rigid_tendon_identities() {
        let fe = crate::hill::test_element(
            "Millard2012EquilibriumMuscle",
            &[("optimal_fiber_length", 0.05), ("tendon_slack_length", 0.25), ("pennation_angle_at_optimal", 0.436)],
        );
        let m = Millard2012::from_force_element(&fe).unwrap();
        let s = m.rigid_tendon(0.29, 0.1);
        assert!((s.fiber_length_m * s.cos_pennation - 0.04).abs() < 1e-15);
        assert!((s.fiber_velocity_mps - 0.1 * s.cos_pennation).abs() < 1e-16);
        // the OpenSim quirk: same f_L f_V, different cos
        let q = m.so_force_per_activation(0.29, 0.1);
        let quirk_cos = (1.0 - (0.05 * 0.436f64.sin() / s.norm_fiber_length).powi(2)).sqrt();
        assert!((q - s.active_force_per_activation_n / s.cos_pennation * quirk_cos).abs() < 1e-9 * q);
    }
}
