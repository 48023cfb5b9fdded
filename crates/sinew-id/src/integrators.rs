//! Time integrators of first-order systems `ẏ = f(t, y)` (forward
//! dynamics in [`crate::forward_dynamics`], co-simulations on top).
//!
//! * [`rk4`]: the classical fourth-order Runge–Kutta method with a fixed
//!   step (global error `O(h⁴)`).
//! * [`Dopri5`]: the Dormand–Prince 5(4) embedded pair (Dormand & Prince
//!   1980, *J. Comput. Appl. Math.* 6:19–26), local extrapolation (the
//!   fifth-order solution is propagated), FSAL, error
//!   `‖e‖ = √(mean((eᵢ / (atol + rtol·max(|yᵢ|, |ŷᵢ|)))²))`, step factor
//!   `0.9 ‖e‖^(−1/5)` clamped to `[0.2, 5]` (no growth right after a
//!   rejection), Hairer's starting step (Hairer, Nørsett & Wanner, *Solving
//!   ODEs I*, 2nd ed., §II.4). Steps are shortened to land exactly on the
//!   requested stop times, so outputs need no interpolation.

use crate::IdError;

/// A first-order system `ẏ = f(t, y)`.
///
/// The integrators' own failures (bad settings, step-size underflow, a
/// non-finite state) are [`IdError`]s converted into the system's error, so
/// a system with a richer error (a co-simulation) keeps its own.
pub trait OdeSystem {
    type Error: From<IdError> + std::error::Error;
    fn dim(&self) -> usize;
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error>;
}

/// What the observer wants after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    Continue,
    Stop,
}

/// Work done by an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct IntegrationStats {
    pub steps: usize,
    pub rejected: usize,
    pub rhs_evals: usize,
    pub min_step_s: f64,
    pub max_step_s: f64,
    /// The observer asked to stop before `t_end`.
    pub stopped_early: bool,
    /// Time reached.
    pub t_end_s: f64,
}

fn next_stop(stops: &[f64], t: f64, t_end: f64) -> f64 {
    let eps = 1e-12 * t_end.abs().max(1.0);
    stops.iter().copied().filter(|&s| s > t + eps && s < t_end).fold(t_end, f64::min)
}

fn check_finite(t: f64, y: &[f64]) -> Result<(), IdError> {
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(IdError::IntegrationNonFinite { t_s: t, component: Some(i) });
    }
    Ok(())
}

/// Classical RK4 with step `h` from `t0` to `t_end`, shortening steps to
/// land on each time in `stops`. `observe(t, y)` is called at `t0` and
/// after every step.
pub fn rk4<S: OdeSystem>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    h: f64,
    stops: &[f64],
    mut observe: impl FnMut(f64, &[f64]) -> Flow,
) -> Result<IntegrationStats, S::Error> {
    if !(h > 0.0) || !h.is_finite() {
        return Err(IdError::StepSize { method: "RK4", step_s: h }.into());
    }
    let n = sys.dim();
    if y0.len() != n {
        return Err(IdError::StateLength { expected: n, got: y0.len() }.into());
    }
    let mut y = y0.to_vec();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut stats = IntegrationStats { min_step_s: f64::INFINITY, ..Default::default() };
    let mut t = t0;
    if observe(t, &y) == Flow::Stop {
        stats.stopped_early = true;
        stats.t_end_s = t;
        return Ok(stats);
    }
    while t < t_end - 1e-12 * t_end.abs().max(1.0) {
        let stop = next_stop(stops, t, t_end);
        let hs = h.min(stop - t);
        sys.rhs(t, &y, &mut k1)?;
        for i in 0..n {
            tmp[i] = y[i] + 0.5 * hs * k1[i];
        }
        sys.rhs(t + 0.5 * hs, &tmp, &mut k2)?;
        for i in 0..n {
            tmp[i] = y[i] + 0.5 * hs * k2[i];
        }
        sys.rhs(t + 0.5 * hs, &tmp, &mut k3)?;
        for i in 0..n {
            tmp[i] = y[i] + hs * k3[i];
        }
        sys.rhs(t + hs, &tmp, &mut k4)?;
        for i in 0..n {
            y[i] += hs / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        stats.rhs_evals += 4;
        t = if (stop - t - hs).abs() <= 1e-12 * stop.abs().max(1.0) { stop } else { t + hs };
        stats.steps += 1;
        stats.min_step_s = stats.min_step_s.min(hs);
        stats.max_step_s = stats.max_step_s.max(hs);
        check_finite(t, &y)?;
        if observe(t, &y) == Flow::Stop {
            stats.stopped_early = true;
            break;
        }
    }
    stats.t_end_s = t;
    Ok(stats)
}

// Dormand–Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Scratch of a Dormand–Prince step.
#[derive(Debug, Clone)]
pub struct Dopri5Scratch {
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    err: Vec<f64>,
}

impl Dopri5Scratch {
    pub fn new(n: usize) -> Self {
        Self { k: std::array::from_fn(|_| vec![0.0; n]), tmp: vec![0.0; n], err: vec![0.0; n] }
    }

    /// Set `k1 = f(t, y)` before [`dopri5_step`].
    pub fn set_k1(&mut self, k1: &[f64]) {
        self.k[0].copy_from_slice(k1);
    }

    /// The error estimate of the last step.
    pub fn error(&self) -> &[f64] {
        &self.err
    }
}

/// One Dormand–Prince step of size `h` from `(t, y)` with `k1 = f(t, y)`
/// given in `s.k[0]`: writes the fifth-order solution to `y_new`, the error
/// estimate to `s.err`, and `f(t + h, y_new)` to `s.k[6]` (FSAL).
pub fn dopri5_step<S: OdeSystem>(sys: &mut S, t: f64, y: &[f64], h: f64, s: &mut Dopri5Scratch, y_new: &mut [f64]) -> Result<(), S::Error> {
    let n = y.len();
    let Dopri5Scratch { k, tmp, err } = s;
    let [k1, k2, k3, k4, k5, k6, k7] = k;
    for i in 0..n {
        tmp[i] = y[i] + h * A21 * k1[i];
    }
    sys.rhs(t + C2 * h, tmp, k2)?;
    for i in 0..n {
        tmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
    }
    sys.rhs(t + C3 * h, tmp, k3)?;
    for i in 0..n {
        tmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
    }
    sys.rhs(t + C4 * h, tmp, k4)?;
    for i in 0..n {
        tmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
    }
    sys.rhs(t + C5 * h, tmp, k5)?;
    for i in 0..n {
        tmp[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
    }
    sys.rhs(t + h, tmp, k6)?;
    for i in 0..n {
        y_new[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
    }
    sys.rhs(t + h, y_new, k7)?;
    for i in 0..n {
        err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
    }
    Ok(())
}

/// Error-controlled Dormand–Prince 5(4) integrator (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5 {
    pub rtol: f64,
    pub atol: f64,
    /// First step (s); `None` = Hairer's estimate.
    pub h_init: Option<f64>,
    pub h_max: f64,
    /// Below this step the integration fails (stiffness or a singularity).
    pub h_min: f64,
    pub max_steps: usize,
}

impl Default for Dopri5 {
    fn default() -> Self {
        Self { rtol: 1e-8, atol: 1e-10, h_init: None, h_max: f64::INFINITY, h_min: 1e-12, max_steps: 10_000_000 }
    }
}

impl Dopri5 {
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Self { rtol, atol, ..Default::default() }
    }

    fn norm(&self, y0: &[f64], y1: &[f64], e: &[f64]) -> f64 {
        let n = y0.len().max(1) as f64;
        let s: f64 = (0..y0.len())
            .map(|i| {
                let sk = self.atol + self.rtol * y0[i].abs().max(y1[i].abs());
                (e[i] / sk).powi(2)
            })
            .sum();
        (s / n).sqrt()
    }

    fn initial_step<S: OdeSystem>(&self, sys: &mut S, t0: f64, y0: &[f64], f0: &[f64], span: f64) -> Result<f64, S::Error> {
        let n = y0.len();
        let sc = |i: usize| self.atol + self.rtol * y0[i].abs();
        let nrm = |v: &dyn Fn(usize) -> f64| ((0..n).map(|i| (v(i) / sc(i)).powi(2)).sum::<f64>() / n.max(1) as f64).sqrt();
        let d0 = nrm(&|i| y0[i]);
        let d1 = nrm(&|i| f0[i]);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let h0 = h0.min(span).min(self.h_max);
        let y1: Vec<f64> = (0..n).map(|i| y0[i] + h0 * f0[i]).collect();
        let mut f1 = vec![0.0; n];
        sys.rhs(t0 + h0, &y1, &mut f1)?;
        let d2 = nrm(&|i| f1[i] - f0[i]) / h0;
        let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
        Ok((100.0 * h0).min(h1).min(span).min(self.h_max))
    }

    /// Integrate from `t0` to `t_end`; steps are shortened to land on each
    /// time in `stops`. `observe(t, y)` is called at `t0` and after every
    /// accepted step.
    pub fn integrate<S: OdeSystem>(
        &self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        stops: &[f64],
        mut observe: impl FnMut(f64, &[f64]) -> Flow,
    ) -> Result<IntegrationStats, S::Error> {
        if !(self.rtol > 0.0 && self.atol >= 0.0) {
            return Err(IdError::Tolerances { rtol: self.rtol, atol: self.atol }.into());
        }
        let n = sys.dim();
        if y0.len() != n {
            return Err(IdError::StateLength { expected: n, got: y0.len() }.into());
        }
        let mut s = Dopri5Scratch::new(n);
        let mut y = y0.to_vec();
        let mut y_new = vec![0.0; n];
        let mut stats = IntegrationStats { min_step_s: f64::INFINITY, ..Default::default() };
        let mut t = t0;
        if observe(t, &y) == Flow::Stop || t_end <= t0 {
            stats.stopped_early = t_end > t0;
            stats.t_end_s = t;
            return Ok(stats);
        }
        sys.rhs(t, &y, &mut s.k[0])?;
        stats.rhs_evals += 1;
        let mut h = match self.h_init {
            Some(h) => h,
            None => {
                stats.rhs_evals += 1;
                self.initial_step(sys, t, &y, &s.k[0].clone(), t_end - t0)?
            }
        };
        let mut last_rejected = false;
        let tiny = 1e-12 * t_end.abs().max(1.0);
        while t < t_end - tiny {
            if stats.steps + stats.rejected >= self.max_steps {
                return Err(IdError::IntegrationSteps { t_s: t, max_steps: self.max_steps }.into());
            }
            let stop = next_stop(stops, t, t_end);
            let mut hs = h.min(self.h_max);
            let mut lands = false;
            if t + hs >= stop - tiny {
                hs = stop - t;
                lands = true;
            }
            dopri5_step(sys, t, &y, hs, &mut s, &mut y_new)?;
            stats.rhs_evals += 6;
            let err = self.norm(&y, &y_new, &s.err);
            if err.is_nan() || y_new.iter().any(|v| !v.is_finite()) {
                // Treat as a failed step.
                h = hs * 0.2;
                stats.rejected += 1;
                last_rejected = true;
                if h < self.h_min {
                    return Err(IdError::IntegrationNonFinite { t_s: t, component: None }.into());
                }
                continue;
            }
            if err <= 1.0 {
                t = if lands { stop } else { t + hs };
                std::mem::swap(&mut y, &mut y_new);
                let k7 = std::mem::take(&mut s.k[6]);
                s.k[6] = std::mem::replace(&mut s.k[0], k7);
                stats.steps += 1;
                stats.min_step_s = stats.min_step_s.min(hs);
                stats.max_step_s = stats.max_step_s.max(hs);
                let mut fac = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
                if last_rejected {
                    fac = fac.min(1.0);
                }
                last_rejected = false;
                // Keep the proposed step when a stop shortened this one.
                h = if lands { h.max(hs * fac) } else { hs * fac };
                if observe(t, &y) == Flow::Stop {
                    stats.stopped_early = t < t_end - tiny;
                    break;
                }
            } else {
                h = hs * (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
                stats.rejected += 1;
                last_rejected = true;
                if h < self.h_min {
                    return Err(IdError::IntegrationStepSize { t_s: t, step_s: h, min_step_s: self.h_min }.into());
                }
            }
        }
        stats.t_end_s = t;
        Ok(stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẏ = λ y: both integrators against e^{λt}; RK4's error falls 16× when h halves.
    #[test]
    fn scalar_exponential() {
        struct Exp;
        impl OdeSystem for Exp {
            type Error = IdError;
            fn dim(&self) -> usize {
                1
            }
            fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), IdError> {
                dy[0] = -2.0 * y[0];
                Ok(())
            }
        }
        let exact = (-2.0f64).exp();
        let mut last = 0.0;
        let run = |h: f64| {
            let mut yend = 0.0;
            rk4(&mut Exp, 0.0, &[1.0], 1.0, h, &[], |_, y| {
                yend = y[0];
                Flow::Continue
            })
            .unwrap();
            (yend - exact).abs()
        };
        let e1 = run(0.05);
        let e2 = run(0.025);
        let ratio = e1 / e2;
        assert!((ratio - 16.0).abs() < 1.0, "RK4 error ratio {ratio}");
        let d = Dopri5::with_tolerances(1e-10, 1e-12);
        let stats = d
            .integrate(&mut Exp, 0.0, &[1.0], 1.0, &[0.5], |t, y| {
                if t == 0.5 {
                    assert!((y[0] - (-1.0f64).exp()).abs() < 1e-9);
                }
                last = y[0];
                Flow::Continue
            })
            .unwrap();
        assert!((last - exact).abs() < 1e-9, "{last} vs {exact}");
        assert_eq!(stats.t_end_s, 1.0);
    }
}
