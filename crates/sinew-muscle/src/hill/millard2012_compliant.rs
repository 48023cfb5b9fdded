//! `Millard2012EquilibriumMuscle` with its elastic tendon, as OpenSim 4.6
//! evaluates it from the muscle's states (activation `a`, fibre length
//! `l_M`), the path length `L_MT` and lengthening speed `V_MT`.
//!
//! # State → fibre and tendon quantities
//!
//! ```text
//!   l_M ← max(l_M, l_min),  α(l_M),  l_T = L_MT − l_M cos α
//!   f_L, f_PE (l_M/l_opt),  f_T (l_T/l_Ts)                 (the Bézier curves, super::curves)
//!   damped (β ≥ 0.001):  solve F₀ (a f_L f_V(ṽ) + f_PE + β ṽ) cos α = F₀ f_T  for ṽ  (Newton, 1e-10 F₀)
//!   undamped:            f_V = (f_T/cos α − f_PE)/(a f_L),  ṽ = f_V⁻¹(f_V)
//!   v_M = ṽ v_max l_opt,  α̇ = −(v_M/l_M) tan α,  v_T = V_MT − v_M cos α + l_M sin α α̇
//!   F_active = a f_L f_V F₀,  F_passive = (f_PE + β ṽ) F₀,  F_M = F_active + F_passive,  F_T = f_T F₀
//!   P_active = −(F_active + β ṽ F₀) v_M,  P_passive = −f_PE F₀ v_M,  P_T = −F_T v_T,  P_MT = −F_T V_MT
//! ```
//!
//! `f_V⁻¹` is OpenSim's `ForceVelocityInverseCurve`: the force–velocity
//! curve's Bézier sections with abscissae and ordinates swapped, built with
//! end slopes of half the "near" slopes (so it stays invertible); the damped
//! model uses it only for the Newton start. A fibre at its minimum length
//! that would shorten is clamped (`v_M = 0`, `f_V = 1`, no fibre force).
//!
//! # Equilibrium (`computeInitialFiberEquilibrium`)
//!
//! OpenSim 4.6 solves the *static* equilibrium (path speed taken as zero:
//! `f_V = 1`, `ṽ = 0`) by Newton's method on `l_M` with a step-halving line
//! search from `l_T = 1.01 l_Ts`, tolerance `max(10⁻⁸ F₀, 10 SignificantReal)`
//! N, 200 iterations (`estimateMuscleFiberState`); reproduced step for step.
//!
//! Reference: Millard, Uchida, Seth & Delp (2013) J. Biomech. Eng.
//! 135(2):021005, Eqs. 6 and 8; OpenSim 4.6 `Millard2012EquilibriumMuscle.cpp`.

use super::millard2012::Millard2012;
use super::pennation::SIGNIFICANT_REAL;
use super::smooth_segmented::{BezierSection, SmoothSegmentedFunction};
use super::thelen2003_compliant::{Equilibrium, FiberState};

/// `SimTK::SqrtEps`.
const SQRT_EPS: f64 = 1.4901161193847656e-8;

impl Millard2012 {
    /// OpenSim's `ForceVelocityInverseCurve` for this muscle (module docs).
    pub fn force_velocity_inverse(&self) -> SmoothSegmentedFunction {
        let p = &self.force_velocity_params;
        let (dydx_c, dydx_near_c, dydx_iso) = (p.concentric_slope_near_vmax * 0.5, p.concentric_slope_near_vmax, p.isometric_slope);
        let (dydx_e, dydx_near_e, fmax) = (p.eccentric_slope_near_vmax * 0.5, p.eccentric_slope_near_vmax, p.max_eccentric_velocity_force_multiplier);
        let (cc, ce) = (0.1 + 0.8 * p.concentric_curviness, 0.1 + 0.8 * p.eccentric_curviness);
        let (xc, yc) = (-1.0, 0.0);
        let x_near_c = -0.9;
        let y_near_c = yc + 0.5 * dydx_near_c * (x_near_c - xc) + 0.5 * dydx_c * (x_near_c - xc);
        let (x_iso, y_iso) = (0.0, 1.0);
        let (xe, ye) = (1.0, fmax);
        let x_near_e = 0.9;
        let y_near_e = ye + 0.5 * dydx_near_e * (x_near_e - xe) + 0.5 * dydx_e * (x_near_e - xe);
        let corners = [
            (xc, yc, dydx_c, x_near_c, y_near_c, dydx_near_c, cc),
            (x_near_c, y_near_c, dydx_near_c, x_iso, y_iso, dydx_iso, cc),
            (x_iso, y_iso, dydx_iso, x_near_e, y_near_e, dydx_near_e, ce),
            (x_near_e, y_near_e, dydx_near_e, xe, ye, dydx_e, ce),
        ];
        let sections = corners
            .iter()
            .map(|&(x0, y0, d0, x1, y1, d1, c)| {
                let s = BezierSection::corner(x0, y0, d0, x1, y1, d1, c).expect("valid force-velocity curve");
                BezierSection { x: s.y, y: s.x }
            })
            .collect();
        SmoothSegmentedFunction { sections, x0: yc, x1: ye, y0: xc, y1: xe, dydx0: 1.0 / dydx_c, dydx1: 1.0 / dydx_e }
    }

    /// `calcDampedNormFiberVelocity`: `(ṽ, f_V, converged)`.
    #[allow(clippy::too_many_arguments)]
    fn damped_norm_fiber_velocity(
        &self,
        fv_inv: &SmoothSegmentedFunction,
        fiso: f64,
        a: f64,
        fal: f64,
        fpe: f64,
        fse: f64,
        beta: f64,
        cosphi: f64,
    ) -> (f64, f64, bool) {
        let max_iter = 20;
        let tol = (1.0e-10 * fiso).max(SIGNIFICANT_REAL * 100.0);
        let mut err = 1.0e10f64;
        let mut iter = 0;
        let fv0 = (fse / cosphi.max(0.01) - fpe) / (a.max(0.01) * fal.max(0.01));
        let mut v = fv_inv.value(fv0).clamp(-1.0, 1.0);
        let mut fv = 0.0;
        while err.abs() > tol && iter < max_iter {
            let e = self.force_velocity.eval(v);
            fv = e.value;
            let force = fiso * (a * fal * fv) + (fiso * fpe + fiso * beta * v);
            err = force * cosphi - fse * fiso;
            let derr = fiso * (a * fal * e.d1 + beta) * cosphi;
            if err.abs() > tol && derr.abs() > SIGNIFICANT_REAL {
                v += -err / derr;
            }
            iter += 1;
        }
        let converged = err.abs() <= tol;
        (if converged { v } else { -1.0 }, fv, converged)
    }

    /// Fibre and tendon quantities at activation `activation` (clamped to
    /// `[minimum_activation, 1]`), fibre-length state `fiber_length_m`, path
    /// length `l_mt_m` and lengthening speed `v_mt_mps` (module docs).
    /// `None` where OpenSim's damped fibre-velocity solve does not converge
    /// (OpenSim throws there).
    pub fn compliant_state(&self, activation: f64, fiber_length_m: f64, l_mt_m: f64, v_mt_mps: f64) -> Option<FiberState> {
        let b = &self.base;
        let pen = &self.pennation;
        let (ofl, tsl, fiso, vmax) = (b.optimal_fiber_length_m, b.tendon_slack_length_m, b.max_isometric_force_n, b.max_contraction_velocity_per_s);
        let beta = self.fiber_damping;
        let a = activation.clamp(self.minimum_activation, 1.0);
        let lce = fiber_length_m.max(self.minimum_fiber_length_m);
        let lce_n = lce / ofl;
        let phi = pen.pennation_angle(lce);
        let (cosphi, sinphi) = (phi.cos(), phi.sin());
        let tl = l_mt_m - lce * cosphi;
        let tl_n = tl / tsl;
        let fpe = self.fiber_force_length.value(lce_n);
        let fal = self.active_force_length.value(lce_n);
        let fse = self.tendon_force_length.value(tl_n);
        let fv_inv = self.force_velocity_inverse();
        let (mut dlce_n, mut fv) = if beta > 0.0 {
            let (v, fv, ok) = self.damped_norm_fiber_velocity(&fv_inv, fiso, a, fal, fpe, fse, beta, cosphi);
            if !ok {
                return None;
            }
            (v, fv)
        } else {
            let fv = (fse / cosphi - fpe) / (a * fal);
            (fv_inv.value(fv), fv)
        };
        let mut dlce = dlce_n * vmax * ofl;
        let mut dphi = if b.pennation_angle_at_optimal_rad > f64::EPSILON { -(dlce / lce) * phi.tan() } else { 0.0 };
        let mut dtl = v_mt_mps - dlce * cosphi + lce * sinphi * dphi;
        let lmin = self.minimum_fiber_length_m;
        let clamped = (lce <= lmin && dlce <= 0.0) || lce < lmin;
        if clamped {
            dlce = 0.0;
            dlce_n = 0.0;
            dphi = 0.0;
            dtl = v_mt_mps;
            fv = 1.0;
        }
        let (afm, p1, p2) = if clamped { (0.0, 0.0, 0.0) } else { (fiso * (a * fal * fv), fiso * fpe, fiso * beta * dlce_n) };
        let tendon_force = fse * fiso;
        Some(FiberState {
            activation: a,
            length_m: l_mt_m,
            fiber_length_m: lce,
            norm_fiber_length: lce_n,
            pennation_angle_rad: phi,
            cos_pennation: cosphi,
            tendon_length_m: tl,
            tendon_strain: tl_n - 1.0,
            fiber_velocity_mps: dlce,
            norm_fiber_velocity: dlce_n,
            pennation_angular_velocity_rad_per_s: dphi,
            tendon_velocity_mps: dtl,
            active_force_length_multiplier: fal,
            force_velocity_multiplier: fv,
            passive_force_multiplier: fpe,
            fiber_force_n: afm + (p1 + p2),
            active_fiber_force_n: afm,
            passive_fiber_force_n: p1 + p2,
            tendon_force_n: tendon_force,
            fiber_active_power_w: -(afm + p2) * dlce,
            fiber_passive_power_w: -(p1 * dlce),
            tendon_power_w: -(fse * fiso * dtl),
            muscle_power_w: -v_mt_mps * tendon_force,
            clamped,
        })
    }

    /// OpenSim's static equilibrium (`estimateMuscleFiberState` with zero
    /// path speed, module docs) at activation `activation` and path length
    /// `l_mt_m`.
    pub fn equilibrium_fiber_length(&self, activation: f64, l_mt_m: f64) -> Equilibrium {
        let b = &self.base;
        let pen = &self.pennation;
        let tol = (1e-8 * b.max_isometric_force_n).max(SIGNIFICANT_REAL * 10.0);
        let max_iter = 200u32;
        let (ma, ml) = (activation, l_mt_m);
        let (tsl, ofl, fiso, beta) = (b.tendon_slack_length_m, b.optimal_fiber_length_m, b.max_isometric_force_n, self.fiber_damping);
        let lmin = self.minimum_fiber_length_m;
        let h = pen.height_m;
        // positionFunc + multipliersFunc.
        let at = |lce: f64| {
            let phi = pen.pennation_angle(lce);
            let (cosphi, sinphi) = (phi.cos(), phi.sin());
            let tl = ml - lce * cosphi;
            let (lce_n, tl_n) = (lce / ofl, tl / tsl);
            let fal = self.active_force_length.value(lce_n);
            let fpe = self.fiber_force_length.value(lce_n);
            let fse = self.tendon_force_length.value(tl_n);
            (lce, cosphi, sinphi, lce_n, tl_n, fal, fpe, fse)
        };
        // f_V = 1, ṽ = 0 throughout.
        let fiber_force = |fal: f64, fpe: f64| fiso * (ma * fal * 1.0) + (fiso * fpe + fiso * beta * 0.0);
        let dphi_dlce = |lce: f64| {
            let hl = h / lce;
            (-hl / lce) / (1.0 - hl * hl).sqrt()
        };
        // partialsFunc: (dFmAT/dlce, dFt/dlce).
        let partials = |lce: f64, cosphi: f64, sinphi: f64, lce_n: f64, tl_n: f64, fm: f64| {
            let dfm_dlce =
                fiso * (ma * (self.active_force_length.derivative(lce_n) * (1.0 / ofl)) * 1.0 + self.fiber_force_length.derivative(lce_n) * (1.0 / ofl));
            let dphi = dphi_dlce(lce);
            let dfmat_dlce = dfm_dlce * cosphi + fm * (-sinphi * dphi);
            let dft_d_tl = self.tendon_force_length.derivative(tl_n) * fiso / tsl;
            let dtl_dlce = lce * sinphi * dphi - cosphi;
            (dfmat_dlce, dft_d_tl * dtl_dlce)
        };
        let mut lce = pen.fiber_length(ml, tsl * 1.01).max(lmin);
        let (_, mut cosphi, mut sinphi, mut lce_n, mut tl_n, mut fal, mut fpe, mut fse) = at(lce);
        let mut fm = fiber_force(fal, fpe);
        // OpenSim evaluates the partials before and after its first ferrFunc;
        // with the static solution both see the same state.
        let (mut dfmat, mut dft) = partials(lce, cosphi, sinphi, lce_n, tl_n, fm);
        let mut ferr = fm * cosphi - fse * fiso;
        let mut ferr_prev = ferr;
        let mut lce_prev = lce;
        let mut iter = 0u32;
        while ferr.abs() > tol && iter < max_iter {
            let dferr = dfmat - dft;
            let mut step = 1.0f64;
            while ferr.abs() >= ferr_prev.abs() {
                let delta = -step * ferr_prev / dferr;
                lce = if delta.abs() > SIGNIFICANT_REAL {
                    lce_prev + delta
                } else {
                    step = 0.0;
                    let sign = if delta > 0.0 {
                        1.0
                    } else if delta < 0.0 {
                        -1.0
                    } else {
                        0.0
                    };
                    lce_prev - sign * SQRT_EPS
                };
                if lce < lmin {
                    lce = lmin;
                }
                (_, cosphi, sinphi, lce_n, tl_n, fal, fpe, fse) = at(lce);
                fm = fiber_force(fal, fpe);
                ferr = fm * cosphi - fse * fiso;
                if step <= SQRT_EPS {
                    break;
                }
                step *= 0.5;
            }
            ferr_prev = ferr;
            lce_prev = lce;
            (dfmat, dft) = partials(lce, cosphi, sinphi, lce_n, tl_n, fm);
            iter += 1;
        }
        if ferr.abs() < tol {
            Equilibrium::Converged { fiber_length_m: lce.max(lmin), iterations: iter }
        } else if lce <= lmin {
            Equilibrium::AtLowerBound { fiber_length_m: lmin, force_error_n: ferr }
        } else {
            Equilibrium::Failed { force_error_n: ferr, fiber_length_m: lce, iterations: iter }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn muscle(damping: f64) -> Millard2012 {
        let fe = crate::hill::test_element(
            "Millard2012EquilibriumMuscle",
            &[
                ("max_isometric_force", 1500.0),
                ("optimal_fiber_length", 0.09),
                ("tendon_slack_length", 0.25),
                ("pennation_angle_at_optimal", 0.2),
                ("fiber_damping", damping),
            ],
        );
        Millard2012::from_force_element(&fe).unwrap()
    }

    /// The inverse force–velocity curve inverts the curve between the "near
    /// vmax" points (where they coincide; beyond, the end slopes differ by
    /// design).
    #[test]
    fn inverse_force_velocity_curve_inverts_the_curve() {
        let m = muscle(0.0);
        let inv = m.force_velocity_inverse();
        for &v in &[-0.85, -0.5, -0.1, 0.0, 0.2, 0.6, 0.85] {
            let f = m.force_velocity.value(v);
            assert!((inv.value(f) - v).abs() < 1e-12, "{v}: {}", inv.value(f));
        }
    }

    /// At equilibrium (static: zero velocity) fibre and tendon balance; at
    /// any path speed the state's fibre velocity keeps the (damped) balance.
    #[test]
    fn equilibrium_and_state_balance() {
        for damping in [0.1, 0.0] {
            let m = muscle(damping);
            let (a, l) = (0.3, 0.335);
            let Equilibrium::Converged { fiber_length_m, .. } = m.equilibrium_fiber_length(a, l) else { panic!() };
            let s = m.compliant_state(a, fiber_length_m, l, 0.0).unwrap();
            assert!((s.fiber_force_along_tendon_n() - s.tendon_force_n).abs() < 1e-8 * 1500.0, "{s:?}");
            assert!(s.norm_fiber_velocity.abs() < 1e-6, "{}", s.norm_fiber_velocity);
            let s = m.compliant_state(a, fiber_length_m, l, -0.2).unwrap();
            // F_M cos α = F_T at the velocity found (to the solver's 1e-10 F₀).
            assert!((s.fiber_force_along_tendon_n() - s.tendon_force_n).abs() < 1e-7, "{}", s.fiber_force_along_tendon_n() - s.tendon_force_n);
            // The fibre velocity follows from the force balance at the state;
            // the tendon takes the rest of the path speed.
            let along = s.fiber_velocity_mps * s.cos_pennation - s.fiber_length_m * s.pennation_angle_rad.sin() * s.pennation_angular_velocity_rad_per_s;
            assert!((s.tendon_velocity_mps + along + 0.2).abs() < 1e-15);
        }
    }
}
