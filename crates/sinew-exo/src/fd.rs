//! Forward dynamics and time integration.
//!
//! # Equations of motion
//!
//! For generalised coordinates `q` (every coordinate of the model, as
//! Sinew's inverse dynamics indexes them),
//!
//! ```text
//! M(q) q̈ + b(q, q̇) = τ,      b = C(q, q̇) q̇ + g(q) − Jᵀ f_ext
//! ```
//!
//! `M` is the composite-rigid-body mass matrix ([`sinew_id::crba`]) and `b`
//! is inverse dynamics at `q̈ = 0` with the external loads applied
//! ([`sinew_id::InverseDynamics`]), so forward dynamics is
//! `q̈ = M⁻¹ (τ − b)`, solved with a Cholesky factorisation (`M` is
//! symmetric positive definite for a tree of bodies with mass).
//!
//! Some coordinates may be *prescribed* (their `q̈ₚ` given, e.g. the pelvis
//! of an exoskeleton strapped to a walking human). Splitting `q = (q_f, qₚ)`,
//!
//! ```text
//! M_ff q̈_f = τ_f − b_f − M_fp q̈ₚ = τ_f − ID(q, q̇, (0, q̈ₚ))_f
//! ```
//!
//! — one inverse-dynamics call with the prescribed accelerations gives the
//! whole right-hand side. The generalised force needed to prescribe `qₚ`
//! (the constraint force) is then `ID(q, q̇, q̈)ₚ − τₚ`.
//!
//! Coupler constraints are not enforced here (as in Sinew's ID): every
//! coordinate is independent.
//!
//! # Integrators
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

use nalgebra::{DMatrix, DVector, Vector3};
use sinew_id::InverseDynamics;
use sinew_model::velocity::MotionWorkspace;
use sinew_model::{Model, ModelError};

use crate::{ExoError, Result};

/// Reusable forward-dynamics state for one model.
#[derive(Debug, Clone)]
pub struct ForwardDynamics {
    /// The inverse-dynamics solver (its kinematics hold the last state).
    pub id: InverseDynamics,
    mw: MotionWorkspace,
    mass: DMatrix<f64>,
    bias: Vec<f64>,
    qdd_in: Vec<f64>,
    free: Vec<usize>,
    prescribed: Vec<bool>,
    mff: DMatrix<f64>,
    rhs: DVector<f64>,
}

impl ForwardDynamics {
    /// All coordinates free.
    pub fn new(model: &Model) -> Self {
        let nq = model.nq();
        Self::build(model, vec![false; nq])
    }

    /// The listed coordinates are prescribed (their accelerations are
    /// inputs); the others are free.
    pub fn with_prescribed(model: &Model, prescribed: &[usize]) -> Result<Self> {
        let nq = model.nq();
        let mut mask = vec![false; nq];
        for &c in prescribed {
            if c >= nq {
                return Err(ExoError::Invalid(format!("prescribed coordinate index {c} is out of range (model '{}' has {nq} coordinates)", model.name)));
            }
            mask[c] = true;
        }
        Ok(Self::build(model, mask))
    }

    fn build(model: &Model, prescribed: Vec<bool>) -> Self {
        let nq = model.nq();
        let free: Vec<usize> = (0..nq).filter(|&c| !prescribed[c]).collect();
        let nf = free.len();
        Self {
            id: InverseDynamics::new(model),
            mw: MotionWorkspace::new(model),
            mass: DMatrix::zeros(nq, nq),
            bias: vec![0.0; nq],
            qdd_in: vec![0.0; nq],
            free,
            prescribed,
            mff: DMatrix::zeros(nf, nf),
            rhs: DVector::zeros(nf),
        }
    }

    /// Indices of the free coordinates.
    pub fn free(&self) -> &[usize] {
        &self.free
    }

    /// The full mass matrix `M(q)` of the last [`ForwardDynamics::accelerations`] call.
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// Accelerations of the free coordinates.
    ///
    /// `q`, `qd`, `tau` (applied generalised forces, N·m or N) have one
    /// entry per coordinate; `qdd` holds the prescribed accelerations on
    /// input (free entries are ignored) and receives the free ones. `loads`
    /// is called after the kinematics are set, to add external loads to the
    /// solver (e.g. `id.add_force_at_body_point(...)`).
    pub fn accelerations<F: FnOnce(&mut InverseDynamics)>(
        &mut self,
        model: &Model,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
        loads: F,
    ) -> Result<()> {
        let nq = model.nq();
        if tau.len() != nq || qdd.len() != nq {
            return Err(ModelError::WrongQLength { expected: nq, got: if tau.len() != nq { tau.len() } else { qdd.len() } }.into());
        }
        for c in 0..nq {
            self.qdd_in[c] = if self.prescribed[c] { qdd[c] } else { 0.0 };
        }
        self.id.set_state(model, q, qd, &self.qdd_in)?;
        self.id.clear_loads();
        loads(&mut self.id);
        self.id.solve(model, &mut self.bias);
        sinew_id::crba::mass_matrix(model, &mut self.mw, q, &mut self.mass)?;
        for (i, &ci) in self.free.iter().enumerate() {
            self.rhs[i] = tau[ci] - self.bias[ci];
            for (j, &cj) in self.free.iter().enumerate() {
                self.mff[(i, j)] = self.mass[(ci, cj)];
            }
        }
        let chol = self.mff.clone().cholesky().ok_or_else(|| ExoError::SingularMassMatrix {
            model: model.name.clone(),
            coordinates: self.free.iter().map(|&c| model.coordinates[c].name.as_str()).collect::<Vec<_>>().join(", "),
        })?;
        chol.solve_mut(&mut self.rhs);
        for (i, &ci) in self.free.iter().enumerate() {
            qdd[ci] = self.rhs[i];
        }
        Ok(())
    }
}

/// Kinetic and potential energy (J) of `model` at `(q, q̇)` in uniform
/// gravity `g`: `T = ½ q̇ᵀ M(q) q̇`, `V = −Σ mᵦ g·cᵦ` (ground origin = zero).
pub fn mechanical_energy(model: &Model, q: &[f64], qd: &[f64], gravity: &Vector3<f64>) -> Result<(f64, f64)> {
    let mut mw = MotionWorkspace::new(model);
    let mut m = DMatrix::zeros(model.nq(), model.nq());
    sinew_id::crba::mass_matrix(model, &mut mw, q, &mut m)?;
    if qd.len() != model.nq() {
        return Err(ModelError::WrongQLength { expected: model.nq(), got: qd.len() }.into());
    }
    let v = DVector::from_column_slice(qd);
    let ke = 0.5 * (v.transpose() * &m * &v)[(0, 0)];
    let pe: f64 = model.bodies.iter().enumerate().skip(1).map(|(b, body)| -body.mass_kg * gravity.dot(&mw.point(b, &body.mass_center_m))).sum();
    Ok((ke, pe))
}

/// A first-order system `ẏ = f(t, y)`.
pub trait OdeSystem {
    fn dim(&self) -> usize;
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<()>;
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

fn check_finite(t: f64, y: &[f64]) -> Result<()> {
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(ExoError::Integration { t_s: t, msg: format!("state component {i} is not finite") });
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
) -> Result<IntegrationStats> {
    if !(h > 0.0) || !h.is_finite() {
        return Err(ExoError::Invalid(format!("RK4 step must be positive, got {h}")));
    }
    let n = sys.dim();
    if y0.len() != n {
        return Err(ExoError::Invalid(format!("initial state has {} entries, system has {n}", y0.len())));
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
pub fn dopri5_step<S: OdeSystem>(sys: &mut S, t: f64, y: &[f64], h: f64, s: &mut Dopri5Scratch, y_new: &mut [f64]) -> Result<()> {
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

    fn initial_step<S: OdeSystem>(&self, sys: &mut S, t0: f64, y0: &[f64], f0: &[f64], span: f64) -> Result<f64> {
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
    ) -> Result<IntegrationStats> {
        if !(self.rtol > 0.0 && self.atol >= 0.0) {
            return Err(ExoError::Invalid(format!("tolerances must be positive (rtol {}, atol {})", self.rtol, self.atol)));
        }
        let n = sys.dim();
        if y0.len() != n {
            return Err(ExoError::Invalid(format!("initial state has {} entries, system has {n}", y0.len())));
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
                return Err(ExoError::Integration { t_s: t, msg: format!("more than {} steps", self.max_steps) });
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
                    return Err(ExoError::Integration { t_s: t, msg: "state became non-finite".into() });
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
                    return Err(ExoError::Integration {
                        t_s: t,
                        msg: format!("step size {h:e} s below the minimum {:e} s (stiff or unstable system)", self.h_min),
                    });
                }
            }
        }
        stats.t_end_s = t;
        Ok(stats)
    }
}

/// A system whose state is `y = (q_f, q̇_f)` for the free coordinates of a
/// model with no prescribed coordinates and a generalised-force law
/// `τ(t, q, q̇)`; external loads are not applied. Used by the tests and
/// the passive-model demonstrations.
pub struct MultibodySystem<'m, F: FnMut(f64, &[f64], &[f64], &mut [f64])> {
    pub model: &'m Model,
    pub fd: ForwardDynamics,
    /// `torque(t, q, q̇, τ)` fills the applied generalised forces.
    pub torque: F,
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
    qdd: Vec<f64>,
}

impl<'m, F: FnMut(f64, &[f64], &[f64], &mut [f64])> MultibodySystem<'m, F> {
    pub fn new(model: &'m Model, torque: F) -> Self {
        let nq = model.nq();
        Self { model, fd: ForwardDynamics::new(model), torque, q: vec![0.0; nq], qd: vec![0.0; nq], tau: vec![0.0; nq], qdd: vec![0.0; nq] }
    }
}

impl<F: FnMut(f64, &[f64], &[f64], &mut [f64])> OdeSystem for MultibodySystem<'_, F> {
    fn dim(&self) -> usize {
        2 * self.model.nq()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<()> {
        let nq = self.model.nq();
        self.q.copy_from_slice(&y[..nq]);
        self.qd.copy_from_slice(&y[nq..]);
        self.tau.iter_mut().for_each(|v| *v = 0.0);
        (self.torque)(t, &self.q, &self.qd, &mut self.tau);
        self.fd.accelerations(self.model, &self.q, &self.qd, &self.tau, &mut self.qdd, |_| {})?;
        dy[..nq].copy_from_slice(&self.qd);
        dy[nq..].copy_from_slice(&self.qdd);
        Ok(())
    }
}

/// Complete elliptic integral of the first kind `K(k) = ∫₀^{π/2} dθ / √(1 − k² sin²θ)`
/// by the arithmetic–geometric mean, `K = π / (2 AGM(1, √(1 − k²)))`
/// (Abramowitz & Stegun 17.6). `0 ≤ k < 1`.
pub fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    for _ in 0..60 {
        if (a - b).abs() <= 1e-16 * a {
            break;
        }
        let an = 0.5 * (a + b);
        b = (a * b).sqrt();
        a = an;
    }
    std::f64::consts::PI / (2.0 * a)
}

/// Exact period of a pendulum of equivalent length `l_m` released from
/// rest at amplitude `theta0` (rad): `T = 4 √(l/g) K(sin(θ₀/2))`.
pub fn pendulum_period_s(l_m: f64, g: f64, theta0: f64) -> f64 {
    4.0 * (l_m / g).sqrt() * elliptic_k((theta0 / 2.0).sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẏ = λ y: both integrators against e^{λt}; RK4's error falls 16× when h halves.
    #[test]
    fn scalar_exponential() {
        struct Exp;
        impl OdeSystem for Exp {
            fn dim(&self) -> usize {
                1
            }
            fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<()> {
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

    #[test]
    fn elliptic_k_values() {
        // K(0) = π/2; K(1/√2) = Γ(1/4)² / (4 √π) = 1.854074677301372 (A&S Table 17.1).
        assert!((elliptic_k(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((elliptic_k(std::f64::consts::FRAC_1_SQRT_2) - 1.854_074_677_301_372).abs() < 1e-14);
    }
}
