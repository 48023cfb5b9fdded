//! The four normalised muscle curves of Millard et al. (2013) as built by
//! OpenSim 4.6 (`ActiveForceLengthCurve`, `ForceVelocityCurve`,
//! `FiberForceLengthCurve`, `TendonForceLengthCurve`; shapes from
//! `SmoothSegmentedFunctionFactory`), each a chain of quintic Bézier corners
//! (see [`super::smooth_segmented`]). Field names are the OpenSim property
//! names; `Default` gives OpenSim 4.6's defaults.
//!
//! Reference: Millard, Uchida, Seth & Delp (2013), J. Biomech. Eng.
//! 135(2):021005, Fig. 2 and Appendix.

use super::HillError;
use super::smooth_segmented::{SmoothSegmentedFunction, scale_curviness};

fn check(ok: bool, what: impl FnOnce() -> String) -> Result<(), HillError> {
    if ok { Ok(()) } else { Err(HillError::InvalidCurve(what())) }
}

/// Active force–length multiplier `f_L(l̃_M)`, l̃_M = l_M / l_opt.
///
/// Five corners join (l̃₀, y_min) → ascending limb → shallow plateau of slope
/// `s` → (1, 1) → descending limb → (l̃₃, y_min), with a shoulder half-width
/// δ = 0.05 around the peak:
///
/// ```text
///   x_s = 1 − δ,  y₁ = 1 − s (x_s − l̃₁),
///   (l̃₀, y_min, 0) → (½(l̃₀+l̃₁), ½ y₁, 1.25 y₁/(l̃₁−l̃₀)) → (½(l̃₁+x_s), ½(1+y₁), s)
///   → (1, 1, 0) → (½(1+δ+l̃₃), ½, −1/(l̃₃−1−2δ)) → (l̃₃, y_min, 0),
/// ```
///
/// every corner with curviness 1 (c = 0.9); constant `y_min` outside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveForceLengthCurve {
    pub min_norm_active_fiber_length: f64,
    pub transition_norm_fiber_length: f64,
    pub max_norm_active_fiber_length: f64,
    pub shallow_ascending_slope: f64,
    pub minimum_value: f64,
}

impl Default for ActiveForceLengthCurve {
    fn default() -> Self {
        Self {
            min_norm_active_fiber_length: 0.47 - 0.0259,
            transition_norm_fiber_length: 0.73,
            max_norm_active_fiber_length: 1.8123,
            shallow_ascending_slope: 0.8616,
            minimum_value: 0.1,
        }
    }
}

impl ActiveForceLengthCurve {
    pub fn build(&self) -> Result<SmoothSegmentedFunction, HillError> {
        let (l0, l1, l2, l3) = (self.min_norm_active_fiber_length, self.transition_norm_fiber_length, 1.0, self.max_norm_active_fiber_length);
        let (ymin, slope) = (self.minimum_value, self.shallow_ascending_slope);
        let r = f64::EPSILON.sqrt();
        check(l0 >= 0.0 && l1 > l0 + r && l2 > l1 + r && l3 > l2 + r, || {
            format!(
                "ActiveForceLengthCurve needs 0 ≤ min_norm_active_fiber_length < transition_norm_fiber_length < 1 < max_norm_active_fiber_length, got {l0}, {l1}, {l3}"
            )
        })?;
        check(ymin >= 0.0, || format!("ActiveForceLengthCurve minimum_value must be ≥ 0, got {ymin}"))?;
        let upper = (1.0 - ymin) / (l2 - l1);
        check(slope >= 0.0 && slope < upper, || format!("ActiveForceLengthCurve shallow_ascending_slope must be in [0, {upper}), got {slope}"))?;
        let c = scale_curviness(1.0);
        let delta = 0.05 * l2;
        let xs = l2 - delta;
        let y1 = 1.0 - slope * (xs - l1);
        let knots = [
            (l0, ymin, 0.0),
            (l0 + 0.5 * (l1 - l0), 0.5 * y1, 1.25 * y1 / (l1 - l0)),
            (l1 + 0.5 * (xs - l1), y1 + 0.5 * (1.0 - y1), slope),
            (l2, 1.0, 0.0),
            ((l2 + delta) + 0.5 * (l3 - (l2 + delta)), 0.5, -1.0 / ((l3 - delta) - (l2 + delta))),
            (l3, ymin, 0.0),
        ];
        SmoothSegmentedFunction::from_corners(&knots, &[c; 5])
    }
}

/// Force–velocity multiplier `f_V(ṽ_M)`, ṽ_M = v_M / (v_max l_opt)
/// (lengthening positive), on [−1, 1]:
///
/// ```text
///   (−1, 0, s_c) → (−0.9, 0.05 (s_nc + s_c), s_nc) → (0, 1, s_iso)
///   → (0.9, f_e − 0.05 (s_ne + s_e), s_ne) → (1, f_e, s_e),
/// ```
///
/// concentric corners with `concentric_curviness`, eccentric ones with
/// `eccentric_curviness`; linear beyond ±1 with the end slopes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceVelocityCurve {
    pub concentric_slope_at_vmax: f64,
    pub concentric_slope_near_vmax: f64,
    pub isometric_slope: f64,
    pub eccentric_slope_at_vmax: f64,
    pub eccentric_slope_near_vmax: f64,
    pub max_eccentric_velocity_force_multiplier: f64,
    pub concentric_curviness: f64,
    pub eccentric_curviness: f64,
}

impl Default for ForceVelocityCurve {
    fn default() -> Self {
        Self {
            concentric_slope_at_vmax: 0.0,
            concentric_slope_near_vmax: 0.25,
            isometric_slope: 5.0,
            eccentric_slope_at_vmax: 0.0,
            eccentric_slope_near_vmax: 0.15,
            max_eccentric_velocity_force_multiplier: 1.4,
            concentric_curviness: 0.6,
            eccentric_curviness: 0.9,
        }
    }
}

impl ForceVelocityCurve {
    pub fn build(&self) -> Result<SmoothSegmentedFunction, HillError> {
        let fe = self.max_eccentric_velocity_force_multiplier;
        let (sc, snc, siso, se, sne) = (
            self.concentric_slope_at_vmax,
            self.concentric_slope_near_vmax,
            self.isometric_slope,
            self.eccentric_slope_at_vmax,
            self.eccentric_slope_near_vmax,
        );
        let (kc, ke) = (self.concentric_curviness, self.eccentric_curviness);
        check(fe > 1.0, || format!("ForceVelocityCurve max_eccentric_velocity_force_multiplier must be > 1, got {fe}"))?;
        check((0.0..1.0).contains(&sc), || format!("ForceVelocityCurve concentric_slope_at_vmax must be in [0, 1), got {sc}"))?;
        check(snc > sc && snc <= 1.0, || format!("ForceVelocityCurve concentric_slope_near_vmax must be in (concentric_slope_at_vmax, 1], got {snc}"))?;
        check(siso > 1.0, || format!("ForceVelocityCurve isometric_slope must be > 1, got {siso}"))?;
        check(se >= 0.0 && se < fe - 1.0, || format!("ForceVelocityCurve eccentric_slope_at_vmax must be in [0, {}), got {se}", fe - 1.0))?;
        check(sne >= se && sne < fe - 1.0, || {
            format!("ForceVelocityCurve eccentric_slope_near_vmax must be in [eccentric_slope_at_vmax, {}), got {sne}", fe - 1.0)
        })?;
        check((0.0..=1.0).contains(&kc) && (0.0..=1.0).contains(&ke), || format!("ForceVelocityCurve curviness must be in [0, 1], got {kc}, {ke}"))?;
        let (cc, ce) = (scale_curviness(kc), scale_curviness(ke));
        let (x_nc, x_ne) = (-0.9, 0.9);
        let y_nc = 0.5 * snc * (x_nc + 1.0) + 0.5 * sc * (x_nc + 1.0);
        let y_ne = fe + 0.5 * sne * (x_ne - 1.0) + 0.5 * se * (x_ne - 1.0);
        let knots = [(-1.0, 0.0, sc), (x_nc, y_nc, snc), (0.0, 1.0, siso), (x_ne, y_ne, sne), (1.0, fe, se)];
        SmoothSegmentedFunction::from_corners(&knots, &[cc, cc, ce, ce])
    }
}

/// Passive fibre force–length multiplier `f_PE(l̃_M)`: zero up to
/// `1 + ε₀` (`strain_at_zero_force`), a toe of initial slope `k_low`
/// (`stiffness_at_low_force`), reaching 1 at `1 + ε₁`
/// (`strain_at_one_norm_force`) with slope `k_iso`, linear beyond:
///
/// ```text
///   Δ = min(0.1/k_iso, 0.1 (ε₁ − ε₀)),  x_low = 1 + ε₀ + Δ,  y_low = ½ k_low Δ,
///   (1+ε₀, 0, 0) → (x_low, y_low, k_low) → (1+ε₁, 1, k_iso).
/// ```
///
/// The three optional properties are either all given or all absent; when
/// absent OpenSim uses `k_iso = 2/(ε₁−ε₀)`, `k_low = 0.2`, curviness 0.75.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiberForceLengthCurve {
    pub strain_at_zero_force: f64,
    pub strain_at_one_norm_force: f64,
    pub stiffness_at_low_force: Option<f64>,
    pub stiffness_at_one_norm_force: Option<f64>,
    pub curviness: Option<f64>,
}

impl Default for FiberForceLengthCurve {
    fn default() -> Self {
        Self { strain_at_zero_force: 0.0, strain_at_one_norm_force: 0.7, stiffness_at_low_force: None, stiffness_at_one_norm_force: None, curviness: None }
    }
}

impl FiberForceLengthCurve {
    /// (k_low, k_iso, curviness) in use.
    pub fn parameters_in_use(&self) -> Result<(f64, f64, f64), HillError> {
        let (e0, e1) = (self.strain_at_zero_force, self.strain_at_one_norm_force);
        match (self.stiffness_at_low_force, self.stiffness_at_one_norm_force, self.curviness) {
            (Some(kl), Some(ki), Some(c)) => Ok((kl, ki, c)),
            (None, None, None) => Ok((0.2, 2.0 / (e1 - e0), 0.75)),
            _ => Err(HillError::InvalidCurve(
                "FiberForceLengthCurve: stiffness_at_low_force, stiffness_at_one_norm_force and curviness must all be set or all be absent".into(),
            )),
        }
    }

    pub fn build(&self) -> Result<SmoothSegmentedFunction, HillError> {
        let (e0, e1) = (self.strain_at_zero_force, self.strain_at_one_norm_force);
        let (klow, kiso, k) = self.parameters_in_use()?;
        check(e1 > e0, || format!("FiberForceLengthCurve needs strain_at_one_norm_force > strain_at_zero_force, got {e1} ≤ {e0}"))?;
        check(kiso > 1.0 / (e1 - e0), || format!("FiberForceLengthCurve stiffness_at_one_norm_force must exceed {}, got {kiso}", 1.0 / (e1 - e0)))?;
        check(klow > 0.0 && klow < 1.0 / (e1 - e0), || {
            format!("FiberForceLengthCurve stiffness_at_low_force must be in (0, {}), got {klow}", 1.0 / (e1 - e0))
        })?;
        check((0.0..=1.0).contains(&k), || format!("FiberForceLengthCurve curviness must be in [0, 1], got {k}"))?;
        let c = scale_curviness(k);
        let (x_zero, x_iso) = (1.0 + e0, 1.0 + e1);
        let delta = (0.1 / kiso).min(0.1 * (x_iso - x_zero));
        let x_low = x_zero + delta;
        let x_foot = x_zero + 0.5 * (x_low - x_zero);
        let y_low = klow * (x_low - x_foot);
        let knots = [(x_zero, 0.0, 0.0), (x_low, y_low, klow), (x_iso, 1.0, kiso)];
        SmoothSegmentedFunction::from_corners(&knots, &[c, c])
    }
}

/// Tendon force–length multiplier `f_T(l̃_T)`, l̃_T = l_T / l_Ts = 1 + ε_T:
/// zero up to slack, a toe reaching `f_toe` (`norm_force_at_toe_end`), then
/// linear with slope `k_iso` through (1 + ε_iso, 1):
///
/// ```text
///   x_toe = 1 + ε_iso − (1 − f_toe)/k_iso,  x_foot = 1 + (x_toe − 1)/10,
///   x_mid = 1 + ε_iso − (1 − f_toe/2)/k_iso,  s_mid = (f_toe/2)/(x_mid − x_foot),
///   x_c = ½ (x_foot + x_mid),  y_c = s_mid (x_c − x_foot),
///   (1, 0, 0) → (x_c, y_c, s_mid) → (x_toe, f_toe, k_iso).
/// ```
///
/// The three optional properties are all given or all absent; when absent
/// OpenSim uses `k_iso = 1.375/ε_iso`, `f_toe = 2/3`, curviness 0.5.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TendonForceLengthCurve {
    pub strain_at_one_norm_force: f64,
    pub stiffness_at_one_norm_force: Option<f64>,
    pub norm_force_at_toe_end: Option<f64>,
    pub curviness: Option<f64>,
}

impl Default for TendonForceLengthCurve {
    fn default() -> Self {
        Self { strain_at_one_norm_force: 0.049, stiffness_at_one_norm_force: None, norm_force_at_toe_end: None, curviness: None }
    }
}

impl TendonForceLengthCurve {
    /// (k_iso, f_toe, curviness) in use.
    pub fn parameters_in_use(&self) -> Result<(f64, f64, f64), HillError> {
        let e = self.strain_at_one_norm_force;
        match (self.stiffness_at_one_norm_force, self.norm_force_at_toe_end, self.curviness) {
            (Some(k), Some(f), Some(c)) => Ok((k, f, c)),
            (None, None, None) => Ok((1.375 / e, 2.0 / 3.0, 0.5)),
            _ => Err(HillError::InvalidCurve(
                "TendonForceLengthCurve: stiffness_at_one_norm_force, norm_force_at_toe_end and curviness must all be set or all be absent".into(),
            )),
        }
    }

    pub fn build(&self) -> Result<SmoothSegmentedFunction, HillError> {
        let e_iso = self.strain_at_one_norm_force;
        let (k_iso, f_toe, k) = self.parameters_in_use()?;
        check(e_iso > 0.0, || format!("TendonForceLengthCurve strain_at_one_norm_force must be > 0, got {e_iso}"))?;
        check(f_toe > 0.0 && f_toe < 1.0, || format!("TendonForceLengthCurve norm_force_at_toe_end must be in (0, 1), got {f_toe}"))?;
        check(k_iso > 1.0 / e_iso, || format!("TendonForceLengthCurve stiffness_at_one_norm_force must exceed {}, got {k_iso}", 1.0 / e_iso))?;
        check((0.0..=1.0).contains(&k), || format!("TendonForceLengthCurve curviness must be in [0, 1], got {k}"))?;
        let c = scale_curviness(k);
        let x_iso = 1.0 + e_iso;
        let x_toe = (f_toe - 1.0) / k_iso + x_iso;
        let x_foot = 1.0 + (x_toe - 1.0) / 10.0;
        let y_mid = 0.5 * f_toe;
        let x_mid = (y_mid - 1.0) / k_iso + x_iso;
        let s_mid = y_mid / (x_mid - x_foot);
        let x_c = x_foot + 0.5 * (x_mid - x_foot);
        let y_c = s_mid * (x_c - x_foot);
        let knots = [(1.0, 0.0, 0.0), (x_c, y_c, s_mid), (x_toe, f_toe, k_iso)];
        SmoothSegmentedFunction::from_corners(&knots, &[c, c])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed-form anchor points every curve must pass through.
    #[test]
    fn curves_pass_through_their_anchor_points() {
        let fl = ActiveForceLengthCurve::default().build().unwrap();
        assert!((fl.value(1.0) - 1.0).abs() < 1e-14);
        assert!(fl.derivative(1.0).abs() < 1e-12);
        assert!((fl.value(0.3) - 0.1).abs() < 1e-15 && (fl.value(2.0) - 0.1).abs() < 1e-15);
        let fv = ForceVelocityCurve::default().build().unwrap();
        assert!((fv.value(0.0) - 1.0).abs() < 1e-14);
        assert!((fv.derivative(0.0) - 5.0).abs() < 1e-11);
        assert!(fv.value(-1.0).abs() < 1e-15 && (fv.value(1.0) - 1.4).abs() < 1e-14);
        let fpe = FiberForceLengthCurve::default().build().unwrap();
        assert_eq!(fpe.value(0.9), 0.0);
        assert!((fpe.value(1.7) - 1.0).abs() < 1e-14);
        assert!((fpe.derivative(1.7) - 2.0 / 0.7).abs() < 1e-10);
        let ft = TendonForceLengthCurve::default().build().unwrap();
        assert!((ft.value(1.049) - 1.0).abs() < 1e-14);
        assert!((ft.derivative(1.049) - 1.375 / 0.049).abs() < 1e-9);
        assert_eq!(ft.value(0.99), 0.0);
    }

    #[test]
    fn bad_parameters_are_reported() {
        let c = ActiveForceLengthCurve { transition_norm_fiber_length: 0.3, ..Default::default() };
        assert!(matches!(c.build(), Err(HillError::InvalidCurve(m)) if m.contains("transition_norm_fiber_length")));
        let t = TendonForceLengthCurve { curviness: Some(0.5), ..Default::default() };
        assert!(t.build().is_err());
    }
}
