//! `Thelen2003Muscle` with its elastic tendon, as OpenSim 4.6 evaluates it
//! from the muscle's states (activation `a`, fibre length `l_M`) and the
//! path's length `L_MT` and lengthening speed `V_MT`.
//!
//! # State → fibre and tendon quantities (`calcMuscleLengthInfo`, `calcFiberVelocityInfo`, `calcMuscleDynamicsInfo`)
//!
//! ```text
//!   l_M ← max(l_M, l_min),  α = asin(h/l_M),  l_T = L_MT − l_M cos α,  ε = l_T/l_Ts − 1
//!   f_T = f_T(ε),  f_L = f_L(l_M/l_opt),  f_PE = f_PE(l_M/l_opt)
//!   a f_L f_V = f_T / cos α − f_PE                (the tendon force balances the fibre along the tendon)
//!   ṽ_M = Thelen's Eqs. 6–7 at (a, f_L, a f_L f_V), v_M = ṽ_M v_max l_opt
//!   α̇ = −(v_M/l_M) tan α,   v_T = V_MT − v_M cos α + l_M sin α α̇
//!   F_M = (a f_L f_V + f_PE) F₀,  F_active = a f_L f_V F₀,  F_T = f_T F₀
//!   P_active = F_active v_M,  P_passive = −F₀ f_PE v_M,  P_T = −F_T v_T,  P_MT = −F_T V_MT
//! ```
//!
//! with `f_V = (f_T/cos α − f_PE)/(a f_L)`. When the fibre sits at its
//! minimum length and would shorten, OpenSim clamps the fibre state
//! (`v_M = 0`, `f_V = 1`, no fibre force, `v_T = V_MT`).
//!
//! # Equilibrium (`computeInitialFiberEquilibrium` → `initMuscleState`)
//!
//! Newton's method on `l_M` for `F_M cos α − F_T = 0` with a step-halving
//! line search, starting from `l_T = 1.01 l_Ts`; the fibre velocity is
//! estimated at each iterate by sharing `V_MT` between fibre and tendon in
//! the ratio of their stiffnesses, and `f_V` by inverting Eqs. 6–7 with
//! Newton's method ([`Thelen2003::force_velocity_multiplier_inverse`]). The
//! tolerance is `max(10⁻⁸ F₀, 10 · SignificantReal)` N, at most 20
//! iterations. Every step is OpenSim's, in its order, so the fibre length
//! agrees with OpenSim's to rounding.
//!
//! The expressions below are OpenSim's own (`Thelen2003Muscle.cpp` at 4.6),
//! kept in its form so that results agree to the last bits; see
//! [`super::thelen2003`] for the curves.

use super::pennation::SIGNIFICANT_REAL;
use super::thelen2003::Thelen2003;

/// `SimTK::SqrtEps`.
const SQRT_EPS: f64 = 1.4901161193847656e-8;

/// Fibre and tendon quantities of a muscle with an elastic tendon at one
/// state (SI units; velocities lengthening positive).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FiberState {
    /// Activation as used (clamped to the model's range).
    pub activation: f64,
    /// Musculotendon (path) length L_MT, m.
    pub length_m: f64,
    /// Fibre length l_M (clamped to its minimum), m.
    pub fiber_length_m: f64,
    /// l_M / l_opt.
    pub norm_fiber_length: f64,
    /// α, rad.
    pub pennation_angle_rad: f64,
    pub cos_pennation: f64,
    /// l_T = L_MT − l_M cos α, m.
    pub tendon_length_m: f64,
    /// l_T / l_Ts − 1.
    pub tendon_strain: f64,
    /// v_M, m/s.
    pub fiber_velocity_mps: f64,
    /// v_M / (v_max l_opt).
    pub norm_fiber_velocity: f64,
    /// α̇, rad/s.
    pub pennation_angular_velocity_rad_per_s: f64,
    /// v_T, m/s.
    pub tendon_velocity_mps: f64,
    /// f_L, f_V, f_PE.
    pub active_force_length_multiplier: f64,
    pub force_velocity_multiplier: f64,
    pub passive_force_multiplier: f64,
    /// F_M = (a f_L f_V + f_PE) F₀, N.
    pub fiber_force_n: f64,
    /// a f_L f_V F₀, N.
    pub active_fiber_force_n: f64,
    /// f_PE F₀, N.
    pub passive_fiber_force_n: f64,
    /// F_T = f_T F₀, N (the force the muscle applies along its path).
    pub tendon_force_n: f64,
    /// W.
    pub fiber_active_power_w: f64,
    pub fiber_passive_power_w: f64,
    pub tendon_power_w: f64,
    /// −F_T V_MT, W.
    pub muscle_power_w: f64,
    /// The fibre is at its minimum length and shortening (OpenSim's clamp).
    pub clamped: bool,
}

impl FiberState {
    /// F_M cos α, N.
    pub fn fiber_force_along_tendon_n(&self) -> f64 {
        self.fiber_force_n * self.cos_pennation
    }
    /// a f_L f_V F₀ cos α, N.
    pub fn active_fiber_force_along_tendon_n(&self) -> f64 {
        self.active_fiber_force_n * self.cos_pennation
    }
    /// f_PE F₀ cos α, N.
    pub fn passive_fiber_force_along_tendon_n(&self) -> f64 {
        self.passive_fiber_force_n * self.cos_pennation
    }
}

/// How an equilibrium solve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Equilibrium {
    /// Converged in `iterations` Newton steps; fibre length, m.
    Converged { fiber_length_m: f64, iterations: u32 },
    /// The fibre reached its minimum length without balancing the tendon
    /// (OpenSim warns and uses the minimum length).
    AtLowerBound { fiber_length_m: f64, force_error_n: f64 },
    /// No equilibrium within the iteration limit (OpenSim throws).
    Failed { force_error_n: f64, fiber_length_m: f64, iterations: u32 },
}

impl Equilibrium {
    /// The fibre length to use, if any.
    pub fn fiber_length_m(&self) -> Option<f64> {
        match *self {
            Equilibrium::Converged { fiber_length_m, .. } | Equilibrium::AtLowerBound { fiber_length_m, .. } => Some(fiber_length_m),
            Equilibrium::Failed { .. } => None,
        }
    }
}

impl Thelen2003 {
    fn tendon_constants(&self) -> (f64, f64) {
        let e0 = self.fmax_tendon_strain;
        let t1 = (0.3e1f64).exp();
        let e_toe = (0.99e2 * e0 * t1) / (0.166e3 * t1 - 0.67e2);
        let klin = (0.67e2 / 0.100e3) * 1.0 / (e0 - (0.99e2 * e0 * t1) / (0.166e3 * t1 - 0.67e2));
        (e_toe, klin)
    }

    /// `calcfse(l_T/l_Ts)`.
    fn fse(&self, tl_n: f64) -> f64 {
        let x = tl_n - 1.0;
        let (e_toe, klin) = self.tendon_constants();
        let (k_toe, f_toe) = (3.0f64, 33.0 / 100.0);
        if x > e_toe {
            klin * (x - e_toe) + f_toe
        } else if x > 0.0 {
            (f_toe / (k_toe.exp() - 1.0)) * ((k_toe * x / e_toe).exp() - 1.0)
        } else {
            0.0
        }
    }

    /// `calcDfseDtlN`.
    fn dfse(&self, tl_n: f64) -> f64 {
        let x = tl_n - 1.0;
        let (e_toe, klin) = self.tendon_constants();
        let (k_toe, f_toe) = (3.0f64, 33.0 / 100.0);
        if x > e_toe {
            klin
        } else if x > 0.0 {
            (f_toe / (k_toe.exp() - 1.0)) * (k_toe / e_toe) * (k_toe * x / e_toe).exp()
        } else {
            0.0
        }
    }

    /// `calcfal`.
    fn fal(&self, lce_n: f64) -> f64 {
        let x = (lce_n - 1.0) * (lce_n - 1.0);
        (-x / self.kshape_active).exp()
    }

    /// `calcDfalDlceN`.
    fn dfal(&self, lce_n: f64) -> f64 {
        let t1 = lce_n - 0.10e1;
        let t2 = 0.1e1 / self.kshape_active;
        let t4 = t1 * t1;
        let t6 = (-t4 * t2).exp();
        -0.2e1 * t1 * t2 * t6
    }

    /// `calcfpe`.
    fn fpe(&self, lce_n: f64) -> f64 {
        if lce_n > 1.0 {
            let t5 = (self.kshape_passive * (lce_n - 0.10e1) / self.fmax_muscle_strain).exp();
            let t7 = self.kshape_passive.exp();
            (t5 - 0.10e1) / (t7 - 0.10e1)
        } else {
            0.0
        }
    }

    /// `calcDfpeDlceN`.
    fn dfpe(&self, lce_n: f64) -> f64 {
        if lce_n > 1.0 {
            let t1 = 0.1e1 / self.fmax_muscle_strain;
            let t6 = (self.kshape_passive * (lce_n - 0.10e1) * t1).exp();
            let t7 = self.kshape_passive.exp();
            self.kshape_passive * t1 * t6 / (t7 - 0.10e1)
        } else {
            0.0
        }
    }

    /// Thelen 2003 Eqs. 6–7 (`calcdlceN`): normalised fibre velocity for the
    /// active force `a f_L f_V` (continued linearly outside
    /// `0 < F < threshold · F_len a f_L`), and its derivative in that force
    /// (`calcDdlceDaFalFv`).
    fn dlce_n_and_slope(&self, act: f64, fal: f64, act_fal_fv: f64) -> (f64, f64) {
        let af = self.af;
        let a = act;
        let afl = a * fal;
        let fm = act_fal_fv;
        let flen = self.flen;
        let fm_asy_c = 0.0;
        let fm_asy_e = afl * flen;
        let thr = self.fv_linear_extrap_threshold;
        if fm > fm_asy_c && fm < fm_asy_e * thr {
            let (b, db) =
                if fm <= afl { (afl + fm / af, 1.0 / af) } else { (((2.0 + 2.0 / af) * (afl * flen - fm)) / (flen - 1.0), -(2.0 + 2.0 / af) / (flen - 1.0)) };
            let dlce_n = (0.25 + 0.75 * a) * (fm - afl) / b;
            let slope = (0.25 + 0.75 * a) * (1.0) / b - ((0.25 + 0.75 * a) * (fm - afl) / (b * b)) * db;
            (dlce_n, slope)
        } else {
            let (fm0, b, db) = if fm <= fm_asy_c {
                let fm0 = fm_asy_c;
                (fm0, afl + fm0 / af, 1.0 / af)
            } else {
                let fm0 = thr * fm_asy_e;
                (fm0, ((2.0 + 2.0 / af) * (afl * flen - fm0)) / (flen - 1.0), -(2.0 + 2.0 / af) / (flen - 1.0))
            };
            let dlce0 = (0.25 + 0.75 * a) * (fm0 - afl) / b;
            let slope = (0.25 + 0.75 * a) * (1.0) / b - ((0.25 + 0.75 * a) * (fm0 - afl) / (b * b)) * db;
            (dlce0 + slope * (fm - fm0), slope)
        }
    }

    /// OpenSim's `calcfvInv`: the force–velocity multiplier at normalised
    /// fibre velocity `dlce_n` by Newton's method on Eqs. 6–7 from `f_V = 1`,
    /// stopping when the velocity residual is below `tolerance` (OpenSim
    /// passes the equilibrium's force tolerance, in N, as this velocity
    /// tolerance). `None` if it does not converge in `max_iterations`.
    pub fn force_velocity_multiplier_inverse(&self, act: f64, fal: f64, dlce_n: f64, tolerance: f64, max_iterations: u32) -> Option<f64> {
        let mut ferr = 1.0f64;
        let mut iter = 0;
        let mut a_fal_fv = act * fal;
        while ferr.abs() >= tolerance && iter < max_iterations {
            let (d1, slope) = self.dlce_n_and_slope(act, fal, a_fal_fv);
            ferr = d1 - dlce_n;
            if slope.abs() > SIGNIFICANT_REAL {
                a_fal_fv += -ferr / slope;
            }
            iter += 1;
        }
        (ferr.abs() < tolerance).then(|| (a_fal_fv / (act * fal)).max(0.0))
    }

    /// Fibre and tendon quantities at activation `activation` (clamped to
    /// `[minimum_activation, 1]`) and fibre-length state `fiber_length_m`,
    /// for path length `l_mt_m` and lengthening speed `v_mt_mps` (module
    /// docs).
    pub fn compliant_state(&self, activation: f64, fiber_length_m: f64, l_mt_m: f64, v_mt_mps: f64) -> FiberState {
        let b = &self.base;
        let pen = &self.pennation;
        let (ofl, tsl, fiso) = (b.optimal_fiber_length_m, b.tendon_slack_length_m, b.max_isometric_force_n);
        let a = self.clamp_activation(activation);
        // Length info.
        let lce = pen.clamp_fiber_length(fiber_length_m);
        let lce_n = lce / ofl;
        let phi = pen.pennation_angle(lce);
        let (sinphi, cosphi) = (phi.sin(), phi.cos());
        let tl = l_mt_m - lce * cosphi;
        let tl_n = tl / tsl;
        let fpe = self.fpe(lce_n);
        let fal = self.fal(lce_n);
        // Velocity info.
        let fse = self.fse(tl / tsl);
        let afalfv = (fse / cosphi) - fpe;
        let mut fv = afalfv / (a * fal);
        let mut dlce_n = self.dlce_n_and_slope(a, fal, afalfv).0;
        let mut dlce = dlce_n * b.max_contraction_velocity_per_s * ofl;
        let tan_phi = phi.tan();
        let mut dphi = if b.pennation_angle_at_optimal_rad > f64::EPSILON { -(dlce / lce) * tan_phi } else { 0.0 };
        let mut dtl = v_mt_mps - dlce * cosphi + lce * sinphi * dphi;
        let clamped = fiber_length_m <= pen.minimum_fiber_length_m && dlce_n <= 0.0;
        if clamped {
            dlce = 0.0;
            dlce_n = 0.0;
            dphi = 0.0;
            dtl = v_mt_mps;
            fv = 1.0;
        }
        // Dynamics info.
        let (afm, fm) = if clamped { (0.0, 0.0) } else { ((a * fal * fv) * fiso, (a * fal * fv + fpe) * fiso) };
        let tendon_force = fse * fiso;
        FiberState {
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
            fiber_force_n: fm,
            active_fiber_force_n: afm,
            passive_fiber_force_n: fpe * fiso,
            tendon_force_n: tendon_force,
            fiber_active_power_w: -afm * dlce,
            fiber_passive_power_w: -(fpe * fiso * dlce),
            tendon_power_w: -(fse * fiso * dtl),
            muscle_power_w: -v_mt_mps * tendon_force,
            clamped,
        }
    }

    /// OpenSim's `initMuscleState` (module docs): the fibre length at which
    /// fibre and tendon balance for activation `activation` (not clamped,
    /// as OpenSim passes the state's value), path length `l_mt_m` and
    /// lengthening speed `v_mt_mps`.
    pub fn equilibrium_fiber_length(&self, activation: f64, l_mt_m: f64, v_mt_mps: f64) -> Equilibrium {
        let b = &self.base;
        let pen = &self.pennation;
        let tol = (1e-8 * b.max_isometric_force_n).max(SIGNIFICANT_REAL * 10.0);
        let max_iter = 20u32;
        let (ma, ml, dml) = (activation, l_mt_m, v_mt_mps);
        let (tsl, ofl, fiso) = (b.tendon_slack_length_m, b.optimal_fiber_length_m, b.max_isometric_force_n);
        let vol = ofl * b.pennation_angle_at_optimal_rad.sin();
        let vmax = b.max_contraction_velocity_per_s;
        let lmin = pen.minimum_fiber_length_m;

        // positionFunc + multipliersFunc.
        let at = |lce: f64| -> Iterate {
            let phi = pen.pennation_angle(lce);
            let cosphi = phi.cos();
            let tl = ml - lce * cosphi;
            let (lce_n, tl_n) = (lce / ofl, tl / tsl);
            Iterate { lce, phi, cosphi, tl, fse: self.fse(tl_n), fal: self.fal(lce_n), fpe: self.fpe(lce_n) }
        };
        // ferrFunc: (Fm, FmAT − Ft).
        let ferr_of = |it: &Iterate, fv: f64| {
            let fm = (ma * it.fal * fv + it.fpe) * fiso;
            (fm, fm * it.cosphi - it.fse * fiso)
        };
        // partialsFunc: (dFmAT/dlce, dFmAT/dlceAT, dFt/dtl, dFt/dlce).
        let partials = |it: &Iterate, fm: f64, fv: f64| {
            let (lce, phi, cosphi, tl) = (it.lce, it.phi, it.cosphi, it.tl);
            let lce_n = lce / ofl;
            let dfm_dlce = ((ma * fv) * self.dfal(lce_n) + self.dfpe(lce_n)) * fiso * (1.0 / ofl);
            let tmp1 = vol * vol;
            let tmp2 = lce * lce;
            let tmp3 = tmp2 * lce;
            let dcosphi_d_lce = tmp1 / (tmp3 * (1.0 - (tmp1 / tmp2)).powf(0.5));
            let dfmat_dlce = dfm_dlce * cosphi + fm * dcosphi_d_lce;
            // dfse and cos φ once each (OpenSim evaluates them twice: the
            // same numbers).
            let dfse = self.dfse(tl / tsl);
            let dft_d_tl = dfse * (fiso / tsl);
            let t = vol / lce;
            let dphi_d_lce = -vol / (lce * lce * (1.0 - t * t).powf(0.5));
            let dtl_d_lce = -cosphi + lce * phi.sin() * dphi_d_lce;
            let dft_d_lce = dfse * dtl_d_lce * (fiso / tsl);
            (dfmat_dlce, dfmat_dlce * cosphi, dft_d_tl, dft_d_lce)
        };
        // velocityFunc: share V_MT by stiffness, then invert f_V.
        let velocity = |it: &Iterate, dfmat_dlceat: f64, dft_d_tl: f64| -> f64 {
            let dtl = if (dfmat_dlceat + dft_d_tl).abs() > SIGNIFICANT_REAL && it.tl > tsl { (dfmat_dlceat / (dfmat_dlceat + dft_d_tl)) * dml } else { dml };
            let dlce_n = pen.fiber_velocity(it.cosphi, dml, dtl) / (vmax * ofl);
            self.force_velocity_multiplier_inverse(ma, it.fal, dlce_n, tol, 100).unwrap_or(f64::NAN)
        };

        let mut it = at(pen.fiber_length(ml, tsl * 1.01));
        let mut fv = 1.0;
        // OpenSim's first partialsFunc runs before any ferrFunc, with Fm = 0.
        let (_, at_lceat, dft_d_tl, _) = partials(&it, 0.0, fv);
        fv = velocity(&it, at_lceat, dft_d_tl);
        let (mut fm, mut ferr) = ferr_of(&it, fv);
        let (mut dfmat_dlce, _, _, mut dft_d_lce) = partials(&it, fm, fv);

        let mut ferr_prev = ferr;
        let mut lce_prev = it.lce;
        let mut iter = 0u32;
        while ferr.abs() > tol && iter < max_iter {
            let dferr_d_lce = dfmat_dlce - dft_d_lce;
            let mut h = 1.0f64;
            while ferr.abs() >= ferr_prev.abs() {
                let delta = -h * ferr_prev / dferr_d_lce;
                let mut lce = if delta.abs() > SIGNIFICANT_REAL {
                    lce_prev + delta
                } else {
                    // Stagnated: approach from the other side and stop halving.
                    h = 0.0;
                    lce_prev - delta.signum_or_zero() * SQRT_EPS
                };
                if lce < lmin {
                    lce = lmin;
                }
                it = at(lce);
                (fm, ferr) = ferr_of(&it, fv);
                if h <= SQRT_EPS {
                    break;
                }
                h *= 0.5;
            }
            ferr_prev = ferr;
            lce_prev = it.lce;
            let (a, at_lceat, dft_d_tl, d) = partials(&it, fm, fv);
            (dfmat_dlce, dft_d_lce) = (a, d);
            fv = velocity(&it, at_lceat, dft_d_tl);
            iter += 1;
        }
        if ferr.abs() < tol {
            Equilibrium::Converged { fiber_length_m: it.lce, iterations: iter }
        } else if it.lce <= lmin {
            Equilibrium::AtLowerBound { fiber_length_m: lmin, force_error_n: ferr }
        } else {
            Equilibrium::Failed { force_error_n: ferr, fiber_length_m: it.lce, iterations: iter }
        }
    }
}

/// One iterate of [`Thelen2003::equilibrium_fiber_length`].
struct Iterate {
    lce: f64,
    phi: f64,
    cosphi: f64,
    tl: f64,
    fse: f64,
    fal: f64,
    fpe: f64,
}

/// `SimTK::sign`: −1, 0 or 1.
trait SignOrZero {
    fn signum_or_zero(self) -> f64;
}

impl SignOrZero for f64 {
    fn signum_or_zero(self) -> f64 {
        if self > 0.0 {
            1.0
        } else if self < 0.0 {
            -1.0
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn muscle(alpha: f64) -> Thelen2003 {
        let fe = crate::hill::test_element(
            "Thelen2003Muscle",
            &[
                ("max_isometric_force", 800.0),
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

    /// At the equilibrium fibre length the tendon force equals the fibre
    /// force along the tendon (to the solver's tolerance, 1e-8 F₀), and the
    /// fibre velocity recovered from the state reproduces the force-velocity
    /// multiplier the balance requires.
    #[test]
    fn equilibrium_balances_fibre_and_tendon() {
        for &alpha in &[0.0, 0.2] {
            let m = muscle(alpha);
            for &(a, l, v) in &[(0.05, 0.31, 0.0), (0.5, 0.30, -0.2), (1.0, 0.305, 0.15), (0.2, 0.32, 0.05)] {
                let eq = m.equilibrium_fiber_length(a, l, v);
                let Equilibrium::Converged { fiber_length_m, .. } = eq else { panic!("{eq:?}") };
                let s = m.compliant_state(a, fiber_length_m, l, v);
                let err = s.fiber_force_along_tendon_n() - s.tendon_force_n;
                assert!(err.abs() < 1e-8 * 800.0, "a {a} l {l} v {v}: error {err}");
                assert!((s.length_m - s.tendon_length_m - s.fiber_length_m * s.cos_pennation).abs() < 1e-15);
                // Eqs. 6–7 at the recovered multiplier give the velocity back.
                let (dn, _) = m.dlce_n_and_slope(
                    s.activation,
                    s.active_force_length_multiplier,
                    s.activation * s.active_force_length_multiplier * s.force_velocity_multiplier,
                );
                assert!((dn - s.norm_fiber_velocity).abs() < 1e-12);
            }
        }
    }

    /// The inverse of Eqs. 6–7 inverts them (closed form of
    /// `velocity_from_force_velocity_multiplier` as the reference).
    #[test]
    fn force_velocity_inverse_matches_closed_form() {
        let m = muscle(0.0);
        for &fv in &[0.2, 0.7, 1.0, 1.3, 1.65] {
            let a = 0.4;
            let vn = m.velocity_from_force_velocity_multiplier(fv, a);
            let inv = m.force_velocity_multiplier_inverse(a, 1.0, vn, 1e-12, 100).unwrap();
            assert!((inv - fv).abs() < 1e-9, "{fv} -> {vn} -> {inv}");
        }
    }

    /// Powers: fibre active + passive + tendon powers sum to the muscle's
    /// power (−F_T V_MT) when fibre and tendon are in equilibrium:
    /// F_M cos α v_M-along = F_T (V_MT − v_T).
    #[test]
    fn powers_balance_at_equilibrium() {
        let m = muscle(0.0);
        let (a, l, v) = (0.6, 0.305, -0.1);
        let lm = m.equilibrium_fiber_length(a, l, v).fiber_length_m().unwrap();
        let s = m.compliant_state(a, lm, l, v);
        let sum = s.fiber_active_power_w + s.fiber_passive_power_w + s.tendon_power_w;
        assert!((sum - s.muscle_power_w).abs() < 1e-6 * s.tendon_force_n.abs().max(1.0), "{sum} vs {}", s.muscle_power_w);
    }
}
