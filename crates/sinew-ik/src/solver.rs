//! The per-frame solver: bound-constrained Levenberg–Marquardt on the
//! weighted marker and coordinate residuals, with analytic Jacobians.
//!
//! With residual vector `r(x)` (see the crate docs) the goal is
//! `F(x) = ½‖r(x)‖²`. Each iteration linearises `r ≈ r + J δ` and solves
//!
//! ```text
//! (JᵀJ + λ D) δ = −Jᵀ r,      D = diag(JᵀJ)   (Marquardt 1963)
//! ```
//!
//! over the variables that are not held at a bound (a variable at its lower
//! bound whose gradient points outwards is held, and likewise at the upper
//! bound: a projected Newton step, Bertsekas 1982), then projects
//! `x + δ` onto the bounds. `λ` follows Nielsen's (1999) gain-ratio rule; a
//! rejected step raises it. The frame has converged when a step taken with
//! negligible damping (`λ ≤ 1e-3`) is no larger than `accuracy` in every
//! variable; that last short step is taken too (one more kinematics
//! evaluation), so the remaining error is far below `accuracy`.
//!
//! A warm-started frame starts from one Gauss–Newton step away from the
//! previous frame's solution against this frame's markers, taken with the
//! Jacobian at that solution and the normal matrix the previous frame
//! already factored (a chord step: the markers have moved, the model has
//! not yet):
//!
//! ```text
//! d = −(J_prevᵀJ_prev)⁻¹ J_prevᵀ r(x_prev; this frame),   x₀ = x_prev + ω d
//! ```
//!
//! It needs no kinematics (the residual uses the previous solution's marker
//! positions) and no new factorisation. `ω` is how far along its chord
//! step the previous frame's solution lay: with large residuals the chord
//! step falls short or overshoots by a few per cent, nearly along itself
//! and much the same from one frame to the next. On noisy marker data this
//! lands far closer than an extrapolation in time, which amplifies the
//! noise: on the gait2392 walk the first full step shrinks from about 0.08
//! to 0.001 and a frame takes 4.2 instead of 5.3 kinematics evaluations.
//! The convergence test is the same as from any start. When the markers
//! seen differ from the previous frame's, the start is the previous
//! solutions extrapolated in time (a quadratic through the last three good
//! frames). If that fails it restarts from the previous solution, then
//! from the default pose.
//!
//! Where the residuals are large, Gauss–Newton converges only linearly
//! (each step about tenfold on the gait10dof18musc walk, 36 mm RMS). In
//! warm-started frames the chord step and the undamped steps with every
//! unknown free are then corrected by a secant estimate of the missing
//! second-order term, learnt over the steps and frames (see
//! [`crate::secant`]; in place of `ω` for the chord step): a frame there
//! takes 4.3 instead of 5.3 kinematics evaluations. The test of
//! convergence stays on the plain Gauss–Newton step.
//!
//! The markers' `JᵀJ` and `Jᵀr` are summed up the tree without forming the
//! Jacobian (see [`crate::normal_equations`]).
//!
//! All buffers live in [`IkSolver`] and are sized once for the problem
//! (Pinocchio's `Data` pattern): the frame loop does not allocate.

use nalgebra::{DMatrix, DVector, Vector3};
use sinew_model::{Kinematics, Model, Workspace};

use crate::IkError;
use crate::linalg::{cholesky_in_place, cholesky_solve};
use crate::normal_equations::{Composite, MarkerRows, NONE, add_markers, marker_jacobian};
use crate::problem::{CoordRole, IkProblem, Penalty};
use crate::secant::Secant;
use sinew_model::BodyIndex;

/// Damping below which a step counts as a Gauss–Newton step for the
/// convergence test.
const LAMBDA_GN: f64 = 1e-3;
const LAMBDA_WARM: f64 = 1e-8;
const LAMBDA_COLD: f64 = 1e-3;
const LAMBDA_MAX: f64 = 1e16;
/// `L_kk²/A_kk` below which the normal matrix counts as rank deficient.
const RANK_RATIO: f64 = 1e-12;

/// What happened in one frame. Errors follow OpenSim's marker-error report:
/// `total_squared_error_m2 = Σ ‖eᵢ‖²` over the observed markers in use,
/// `rms_error_m = √(total / n_in_use)` where `n_in_use` counts every marker
/// in use (also those missing in this frame, whose error OpenSim reports as
/// zero), and `max_error_m = maxᵢ ‖eᵢ‖`.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameReport {
    pub time_s: f64,
    /// Residual evaluations (one forward kinematics each), all attempts.
    pub iterations: usize,
    pub converged: bool,
    /// Fewer independent residuals than unknowns (too few markers): the
    /// unresolved coordinates keep their previous values.
    pub underdetermined: bool,
    /// No marker and no coordinate goal in this frame: nothing was solved,
    /// the coordinates are those of the previous frame (or the defaults).
    pub no_data: bool,
    /// The frame was solved from the default pose (first frame, or the warm
    /// start failed).
    pub cold_start: bool,
    pub n_markers_observed: usize,
    /// The minimised objective `Σ wᵢ‖eᵢ‖²/W + Σ w_j (q_j − q̂_j)²` (+
    /// constraint penalties), `W = Σ wᵢ` over the observed markers.
    pub objective: f64,
    /// `Σ wᵢ ‖eᵢ‖²`, m².
    pub weighted_squared_error_m2: f64,
    pub total_squared_error_m2: f64,
    pub rms_error_m: f64,
    pub max_error_m: f64,
    /// Index into `problem.markers` of the marker with the largest error.
    pub worst_marker: Option<usize>,
    /// Largest distance between the two points of a model point
    /// constraint at the solution, m (0 without point constraints).
    pub constraint_violation_m: f64,
}

impl FrameReport {
    /// True when the frame should be looked at: not converged, too few
    /// markers, or no data.
    pub fn flagged(&self) -> bool {
        !self.converged || self.underdetermined || self.no_data
    }
}

/// Per-worker IK state for one problem: workspace, iterate, linearisation
/// and the warm start. Create one per thread.
#[derive(Debug, Clone)]
pub struct IkSolver<'a> {
    model: &'a Model,
    problem: &'a IkProblem,
    kin: Kinematics,
    /// Whether `kin` holds the positions of `q`.
    kin_at_q: bool,
    default_q: Vec<f64>,
    q: Vec<f64>,
    q_trial: Vec<f64>,
    x: Vec<f64>,
    x_trial: Vec<f64>,
    x_best: Vec<f64>,
    /// Solutions of the last three frames (most recent first) and their
    /// times; `n_hist` of them are consecutive good frames.
    hist: [Vec<f64>; 3],
    t_hist: [f64; 3],
    n_hist: usize,
    x_keep: Vec<f64>,
    has_prev: bool,
    cost: f64,
    // Frame data.
    obs: Vec<Vector3<f64>>,
    scale: Vec<f64>,
    targets: Vec<f64>,
    n_obs: usize,
    // Linearisation: dq_k/dx = d_fac[k] · e_{d_var[k]}.
    d_var: Vec<usize>,
    d_fac: Vec<f64>,
    r: DVector<f64>,
    r_trial: DVector<f64>,
    jac: DMatrix<f64>,
    a: DMatrix<f64>,
    g: DVector<f64>,
    step: Vec<f64>,
    // Reduced system.
    idx: Vec<usize>,
    m: Vec<f64>,
    rhs: Vec<f64>,
    mask: Vec<bool>,
    /// Sparse Jacobian rows of one marker: (variable, ∂p/∂x column), and the
    /// slot of each variable in that list.
    touched: Vec<(usize, Vector3<f64>)>,
    slot: Vec<usize>,
    /// Marker positions at `q` and at the trial point.
    pos: Vec<Vector3<f64>>,
    pos_trial: Vec<Vector3<f64>>,
    positions: Vec<Vector3<f64>>,
    /// Augmented-Lagrangian shift of each point-constraint residual
    /// (`√w c + ν`), kept from frame to frame.
    nu: Vec<Vector3<f64>>,
    /// Marker scales of the frame whose solution the chord step starts from.
    chord_scale: Vec<f64>,
    /// Whether the last frame left its factored normal matrix in `m` (over
    /// the variables `idx`) for the next frame's chord step.
    chord_ok: bool,
    /// Scratch of the markers' normal equations.
    composite: Composite,
    /// The secant correction of the Gauss–Newton step (see [`crate::secant`])
    /// and its output.
    secant: Secant,
    corrected: Vec<f64>,
    /// This frame's chord step (`x` − previous solution before `omega`),
    /// when it started from one.
    chord_dx: Vec<f64>,
    chord_used: bool,
    /// Length of the last good frame's solution step along its chord step,
    /// in chord steps (clamped to 0.5–2): the factor by which the next
    /// chord step is stretched.
    omega: f64,
}

impl<'a> IkSolver<'a> {
    /// Allocate all buffers for `problem` on `model`.
    pub fn new(model: &'a Model, problem: &'a IkProblem) -> Self {
        let n = problem.n_vars();
        let nr = problem.n_residuals();
        let nm = problem.markers.len();
        let default_q = model.default_q();
        let mut x = vec![0.0; n];
        problem.restrict(&default_q, &mut x);
        Self {
            model,
            problem,
            kin: Kinematics::new(model),
            kin_at_q: false,
            q: default_q.clone(),
            q_trial: default_q.clone(),
            default_q,
            x: x.clone(),
            x_trial: x.clone(),
            x_best: x.clone(),
            x_keep: x.clone(),
            hist: [x.clone(), x.clone(), x],
            t_hist: [0.0; 3],
            n_hist: 0,
            has_prev: false,
            cost: f64::INFINITY,
            obs: vec![Vector3::zeros(); nm],
            scale: vec![0.0; nm],
            targets: vec![0.0; problem.coordinate_goals.len()],
            n_obs: 0,
            d_var: vec![NONE; model.nq()],
            d_fac: vec![0.0; model.nq()],
            r: DVector::zeros(nr),
            r_trial: DVector::zeros(nr),
            jac: DMatrix::zeros(nr, n),
            a: DMatrix::zeros(n, n),
            g: DVector::zeros(n),
            step: vec![0.0; n],
            idx: Vec::with_capacity(n),
            m: vec![0.0; n * n],
            rhs: vec![0.0; n],
            mask: vec![true; n],
            touched: Vec::with_capacity(n),
            slot: vec![NONE; n],
            pos: vec![Vector3::zeros(); nm],
            pos_trial: vec![Vector3::zeros(); nm],
            positions: vec![Vector3::zeros(); nm],
            nu: vec![Vector3::zeros(); model.point_constraints().len()],
            chord_scale: vec![0.0; nm],
            chord_ok: false,
            composite: Composite::new(model),
            secant: Secant::new(n),
            corrected: vec![0.0; n],
            chord_dx: vec![0.0; n],
            chord_used: false,
            omega: 1.0,
        }
    }

    pub fn problem(&self) -> &IkProblem {
        self.problem
    }

    /// Forget the warm start: the next frame is solved from the default pose.
    pub fn reset(&mut self) {
        self.has_prev = false;
        self.n_hist = 0;
        self.chord_ok = false;
        self.omega = 1.0;
        self.secant.forget();
    }

    /// The full coordinate vector of the last solved frame (rad, m).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Ground positions (m) of the markers in use at the last solved frame,
    /// in `problem.markers` order.
    pub fn model_marker_positions(&self) -> &[Vector3<f64>] {
        &self.positions
    }

    /// Solve the frame at `time_s` whose marker observations are `row`
    /// (marker-data column order, metres, NaN for a gap). The solution is
    /// in [`IkSolver::q`]; the report says how it went. A frame that does
    /// not converge or lacks markers is flagged, not an error.
    pub fn solve_frame(&mut self, time_s: f64, row: &[Vector3<f64>]) -> Result<FrameReport, IkError> {
        self.set_frame(time_s, row)?;
        let n = self.problem.n_vars();
        let n_rows = 3 * self.n_obs + self.problem.coordinate_goals.len() + self.problem.penalties.len() + 3 * self.problem.n_point_constraints;
        let mut report = FrameReport {
            time_s,
            iterations: 0,
            converged: false,
            underdetermined: n_rows < n,
            no_data: self.n_obs == 0 && self.problem.coordinate_goals.is_empty(),
            cold_start: false,
            n_markers_observed: self.n_obs,
            objective: 0.0,
            weighted_squared_error_m2: 0.0,
            total_squared_error_m2: 0.0,
            rms_error_m: 0.0,
            max_error_m: 0.0,
            worst_marker: None,
            constraint_violation_m: 0.0,
        };
        if report.no_data {
            // Keep the previous solution (or the default pose).
            if !self.has_prev {
                self.problem.restrict(&self.default_q, &mut self.hist[0]);
            }
            self.x.copy_from_slice(&self.hist[0]);
            self.start()?;
        } else if self.has_prev {
            let predicted = self.chord_start() || self.predict(time_s);
            let (it, mut ok) = self.minimise(self.problem.options.max_iterations, false, LAMBDA_WARM, true)?;
            report.iterations += it;
            if !ok && predicted {
                // The extrapolated start failed: start from the previous frame.
                self.x.copy_from_slice(&self.hist[0]);
                let (it, ok2) = self.minimise(self.problem.options.max_iterations, false, LAMBDA_WARM, true)?;
                report.iterations += it;
                ok = ok2;
            }
            report.converged = ok;
            if !ok {
                // Warm start failed: try from scratch, keep the better.
                let warm_cost = self.cost;
                self.x_keep.copy_from_slice(&self.x);
                let (it, ok) = self.cold_start()?;
                report.iterations += it;
                report.cold_start = true;
                if ok || self.cost < warm_cost {
                    report.converged = ok;
                } else {
                    self.x.copy_from_slice(&self.x_keep);
                    self.start()?;
                }
            }
        } else {
            let (it, ok) = self.cold_start()?;
            report.iterations += it;
            report.converged = ok;
            report.cold_start = true;
        }
        if !report.no_data && self.problem.exact_point_constraints && self.problem.n_point_constraints > 0 {
            report.iterations += self.enforce_point_constraints()?;
        }
        if !self.kin_at_q {
            self.kin.update_positions(self.model, &self.q)?;
            self.kin_at_q = true;
        }
        if !report.no_data && !report.underdetermined {
            report.underdetermined = self.rank_deficient();
        }
        // The factor `rank_deficient` leaves in `m` is the next frame's
        // chord step (point constraints carry a shift that moves between
        // frames; those problems extrapolate instead).
        self.chord_ok = !report.no_data && !report.underdetermined && self.problem.n_point_constraints == 0;
        self.chord_scale.copy_from_slice(&self.scale);
        self.learn_omega(!report.flagged());
        if !report.converged {
            self.secant.forget();
        }
        // Remember the solution; only good frames extend the history used
        // for extrapolation.
        self.hist.rotate_right(1);
        self.t_hist.rotate_right(1);
        self.hist[0].copy_from_slice(&self.x);
        self.t_hist[0] = time_s;
        self.n_hist = if report.flagged() { 1 } else { (self.n_hist + 1).min(3) };
        self.has_prev = true;
        self.fill_errors(&mut report);
        Ok(report)
    }

    /// Start point of a warm-started frame in `x`: the Gauss–Newton step
    /// from the previous solution against this frame's data, with the
    /// previous frame's factored normal matrix (see the module docs), when
    /// the previous frame left it and sees the same markers. Returns whether
    /// it did.
    fn chord_start(&mut self) -> bool {
        if !self.chord_ok || !self.kin_at_q || self.scale != self.chord_scale {
            return false;
        }
        let p = self.problem;
        let model = self.model;
        // The previous solution's kinematics and marker positions are
        // known; only the residual against this frame's data is new.
        self.x.copy_from_slice(&self.hist[0]);
        self.pos.copy_from_slice(&self.positions);
        let nm = p.markers.len();
        for i in 0..nm {
            self.r.as_mut_slice()[3 * i..3 * i + 3].copy_from_slice(marker_residual(&self.positions[i], &self.obs[i], self.scale[i]).as_slice());
        }
        for j in 0..p.coordinate_goals.len() + p.penalties.len() {
            self.r[3 * nm + j] = scalar_residual(p, model, &self.q, &self.targets, j);
        }
        self.linearise_with(false, false);
        if self.chord_step().is_none() {
            return false;
        }
        self.chord_dx.fill(0.0);
        for (i, &v) in self.idx.iter().enumerate() {
            self.chord_dx[v] = self.rhs[i];
        }
        // Stretched by the last ω, or corrected by the secant estimate
        // where that is in use (all unknowns free).
        let n = p.n_vars();
        let all_free = self.idx.len() == n;
        let big = self.chord_dx.iter().fold(0.0f64, |b, d| b.max(d.abs()));
        if !(all_free && self.secant.correct(&self.chord_dx, big, &mut self.corrected)) {
            for v in 0..n {
                self.corrected[v] = self.omega * self.chord_dx[v];
            }
        }
        for v in 0..n {
            let x0 = self.x[v];
            self.x[v] = (x0 + self.corrected[v]).max(p.lower[v]).min(p.upper[v]);
            self.corrected[v] = self.x[v] - x0;
        }
        if all_free {
            self.secant.record_step(&self.corrected, &self.chord_dx);
        }
        self.chord_used = true;
        true
    }

    /// After a frame solved from a chord step: how far along that step the
    /// solution lies (`ω = Δx·d / d·d`, with `d` the chord step and `Δx`
    /// the solution's step from the previous frame). Where the residuals
    /// are large the chord step falls short or overshoots by a few per cent,
    /// nearly along itself and much the same from frame to frame (on the
    /// gait10dof18musc walk ω goes smoothly through 0.94–1.10); the next
    /// chord step is stretched by the last ω.
    fn learn_omega(&mut self, good: bool) {
        if !std::mem::take(&mut self.chord_used) || !good {
            return;
        }
        let (mut along, mut dd) = (0.0, 0.0);
        for v in 0..self.problem.n_vars() {
            along += (self.x[v] - self.hist[0][v]) * self.chord_dx[v];
            dd += self.chord_dx[v] * self.chord_dx[v];
        }
        if dd > 0.0 && along.is_finite() {
            self.omega = (along / dd).clamp(0.5, 2.0);
        }
    }

    /// The chord step `−A_prev⁻¹ g` over the variables `idx` into `rhs`,
    /// with `A_prev` the previous frame's factored normal matrix in `m` and
    /// `g` this point's gradient. Returns its largest component, or `None`
    /// if it is not finite.
    fn chord_step(&mut self) -> Option<f64> {
        let nf = self.idx.len();
        for (i, &v) in self.idx.iter().enumerate() {
            self.rhs[i] = -self.g[v];
        }
        cholesky_solve(&self.m[..nf * nf], nf, &mut self.rhs[..nf]);
        let big = self.rhs[..nf].iter().fold(0.0f64, |b, d| b.max(d.abs()));
        big.is_finite().then_some(big)
    }

    /// Start point of a warm-started frame at `t` in `x`: the previous
    /// solution extrapolated along the last frames (a quadratic through
    /// three, or a line through two, in time), projected into the bounds.
    /// Returns whether it differs from the previous solution.
    fn predict(&mut self, t: f64) -> bool {
        let p = self.problem;
        let [t1, t2, t3] = self.t_hist;
        let order = if self.n_hist >= 3 && t > t1 && t1 > t2 && t2 > t3 {
            2
        } else if self.n_hist >= 2 && t > t1 && t1 > t2 {
            1
        } else {
            0
        };
        let (l1, l2, l3) = match order {
            2 => ((t - t2) * (t - t3) / ((t1 - t2) * (t1 - t3)), (t - t1) * (t - t3) / ((t2 - t1) * (t2 - t3)), (t - t1) * (t - t2) / ((t3 - t1) * (t3 - t2))),
            1 => ((t - t2) / (t1 - t2), (t - t1) / (t2 - t1), 0.0),
            _ => (1.0, 0.0, 0.0),
        };
        for v in 0..p.n_vars() {
            let e = l1 * self.hist[0][v] + l2 * self.hist[1][v] + l3 * self.hist[2][v];
            self.x[v] = e.max(p.lower[v]).min(p.upper[v]);
        }
        order > 0
    }

    /// Residual vector `r` and Jacobian `∂r/∂x` of the frame at unknowns
    /// `x` (for tests and diagnostics). Allocates.
    pub fn residual_and_jacobian(&mut self, time_s: f64, row: &[Vector3<f64>], x: &[f64]) -> Result<(DVector<f64>, DMatrix<f64>), IkError> {
        self.set_frame(time_s, row)?;
        self.x.copy_from_slice(x);
        self.start()?;
        self.linearise(true);
        Ok((self.r.clone(), self.jac.clone()))
    }

    /// `A = JᵀJ` and `g = Jᵀr` as the last linearisation left them (after
    /// [`IkSolver::residual_and_jacobian`]: at its `x`), for tests and
    /// diagnostics.
    pub fn normal_equations(&self) -> (&DMatrix<f64>, &DVector<f64>) {
        (&self.a, &self.g)
    }

    /// Residual vector at unknowns `x` for the current frame data (for
    /// finite-difference tests). Allocates.
    pub fn residual_at(&mut self, x: &[f64]) -> Result<DVector<f64>, IkError> {
        self.x_trial.copy_from_slice(x);
        self.eval_trial()?;
        self.kin_at_q = false;
        Ok(self.r_trial.clone())
    }

    // ---- frame data ---------------------------------------------------------

    fn set_frame(&mut self, time_s: f64, row: &[Vector3<f64>]) -> Result<(), IkError> {
        let p = self.problem;
        if row.len() < p.n_observed_columns {
            return Err(IkError::WrongObservationCount { expected: p.n_observed_columns, got: row.len() });
        }
        let mut w_total = 0.0;
        self.n_obs = 0;
        for (i, mk) in p.markers.iter().enumerate() {
            let o = row[mk.observation];
            let seen = o.iter().all(|v| v.is_finite());
            self.obs[i] = if seen { o } else { Vector3::repeat(f64::NAN) };
            if seen && mk.weight > 0.0 {
                w_total += mk.weight;
                self.n_obs += 1;
            }
        }
        for (i, mk) in p.markers.iter().enumerate() {
            self.scale[i] = if self.obs[i].x.is_finite() && mk.weight > 0.0 { (mk.weight / w_total).sqrt() } else { 0.0 };
        }
        for (j, goal) in p.coordinate_goals.iter().enumerate() {
            self.targets[j] = goal.target.value(time_s);
        }
        Ok(())
    }

    // ---- evaluation ---------------------------------------------------------

    /// Evaluate residuals at `x_trial` into `r_trial` (FK into `kin`);
    /// returns the goal ½‖r‖².
    fn eval_trial(&mut self) -> Result<f64, IkError> {
        let p = self.problem;
        let model = self.model;
        p.expand(model, &self.x_trial, &mut self.q_trial);
        self.kin.update_positions(model, &self.q_trial)?;
        let r = &mut self.r_trial;
        for (i, mk) in p.markers.iter().enumerate() {
            let s = self.scale[i];
            let pos = self.kin.poses.point_in_ground(mk.body, &mk.location_m);
            self.pos_trial[i] = pos;
            r.as_mut_slice()[3 * i..3 * i + 3].copy_from_slice(marker_residual(&pos, &self.obs[i], s).as_slice());
        }
        let mut row = 3 * p.markers.len();
        for j in 0..p.coordinate_goals.len() + p.penalties.len() {
            r[row] = scalar_residual(p, model, &self.q_trial, &self.targets, j);
            row += 1;
        }
        let sp = p.sqrt_point_weight;
        for (k, pc) in model.point_constraints().iter().enumerate() {
            let d = (self.kin.poses.point_in_ground(pc.body1, &pc.point1_m) - self.kin.poses.point_in_ground(pc.body2, &pc.point2_m)) * sp + self.nu[k];
            r[row] = d.x;
            r[row + 1] = d.y;
            r[row + 2] = d.z;
            row += 3;
        }
        Ok(0.5 * r.norm_squared())
    }

    /// Accept the trial point as the iterate.
    fn accept(&mut self, cost: f64) {
        std::mem::swap(&mut self.x, &mut self.x_trial);
        std::mem::swap(&mut self.q, &mut self.q_trial);
        std::mem::swap(&mut self.r, &mut self.r_trial);
        std::mem::swap(&mut self.pos, &mut self.pos_trial);
        self.cost = cost;
        self.kin_at_q = true;
    }

    /// Evaluate and linearise at `x`.
    fn start(&mut self) -> Result<(), IkError> {
        self.x_trial.copy_from_slice(&self.x);
        let c = self.eval_trial()?;
        self.accept(c);
        self.linearise(false);
        Ok(())
    }

    /// Jacobian `J = ∂r/∂x`, `A = JᵀJ` and `g = Jᵀr` at `q` (needs `kin` at `q`).
    ///
    /// A marker `i` on body `b` contributes, for each joint column
    /// `(ω_k, v_k)` of the joints supporting `b`, `sᵢ (ω_k × (p − o_M) + v_k)`
    /// times `∂q_k/∂x` (Featherstone 2008 §8.1, as
    /// [`sinew_model::jacobian::add_point_jacobian`]); dependent coordinates
    /// are folded into their independent variable by the chain rule
    /// `∂q_dep/∂x = s·f'(q_ind) ∂q_ind/∂x`, as
    /// [`sinew_model::jacobian::fold_couplers`] does for full Jacobians.
    fn linearise(&mut self, dense: bool) {
        self.linearise_with(true, dense);
    }

    /// [`IkSolver::linearise`], or with `hessian` false the gradient `g`
    /// alone (`A` is left as it was), for the chord step.
    fn linearise_with(&mut self, hessian: bool, dense: bool) {
        debug_assert!(self.kin_at_q);
        let p = self.problem;
        let model = self.model;
        // dq/dx.
        for (k, role) in p.roles.iter().enumerate() {
            match *role {
                CoordRole::Free(v) => {
                    self.d_var[k] = v;
                    self.d_fac[k] = 1.0;
                }
                _ => {
                    self.d_var[k] = NONE;
                    self.d_fac[k] = 0.0;
                }
            }
        }
        for c in model.couplers() {
            if matches!(p.roles[c.dependent], CoordRole::Dependent(_)) && self.d_var[c.independent] != NONE {
                self.d_var[c.dependent] = self.d_var[c.independent];
                self.d_fac[c.dependent] = self.d_fac[c.independent] * c.scale_factor * c.function.deriv(self.q[c.independent]);
            }
        }
        let n = p.n_vars();
        let a = &mut self.a;
        let g = &mut self.g;
        if hessian {
            a.fill(0.0);
        }
        g.fill(0.0);
        if dense {
            self.jac.fill(0.0);
        }
        // Markers: summed up the tree (see [`crate::normal_equations`]).
        let rows = MarkerRows { markers: &p.markers, pos: &self.pos, scale: &self.scale, r: self.r.as_slice(), d_var: &self.d_var, d_fac: &self.d_fac };
        add_markers(model, &self.kin.poses, &rows, &mut self.composite, hessian.then_some(&mut *a), g.as_mut_slice());
        if dense {
            marker_jacobian(model, &self.kin.poses, &rows, &mut self.jac);
        }
        // Scalar rows: coordinate goals, then penalties; at most two entries.
        let mut row = 3 * p.markers.len();
        let sc = p.sqrt_constraint_weight;
        let n_scalar = p.coordinate_goals.len() + p.penalties.len();
        for j in 0..n_scalar {
            let mut ent = [(NONE, 0.0); 2];
            if j < p.coordinate_goals.len() {
                let k = p.coordinate_goals[j].coordinate;
                ent[0] = (self.d_var[k], p.coordinate_goals[j].weight.sqrt() * self.d_fac[k]);
            } else {
                match p.penalties[j - p.coordinate_goals.len()] {
                    Penalty::Lock { coord, .. } => ent[0] = (self.d_var[coord], sc * self.d_fac[coord]),
                    Penalty::Coupler(ci) => {
                        let c = &model.couplers()[ci];
                        let f1 = c.scale_factor * c.function.deriv(self.q[c.independent]);
                        ent[0] = (self.d_var[c.dependent], sc * self.d_fac[c.dependent]);
                        ent[1] = (self.d_var[c.independent], -sc * f1 * self.d_fac[c.independent]);
                        if ent[0].0 == ent[1].0 {
                            ent[0].1 += ent[1].1;
                            ent[1] = (NONE, 0.0);
                        }
                    }
                }
            }
            let rj = self.r[row];
            for (ka, &(va, ca)) in ent.iter().enumerate() {
                if va == NONE {
                    continue;
                }
                g[va] += ca * rj;
                if hessian {
                    for &(vb, cb) in &ent[ka..] {
                        if vb != NONE {
                            a[(va.max(vb), va.min(vb))] += ca * cb;
                        }
                    }
                }
                if dense {
                    self.jac[(row, va)] += ca;
                }
            }
            row += 1;
        }
        // Point constraints: √w (p₁ − p₂), the difference of two point
        // Jacobians (the marker formula with sign +1 on body 1, −1 on body 2).
        let sp = p.sqrt_point_weight;
        for pc in model.point_constraints() {
            self.touched.clear();
            for (body, local, sign) in [(pc.body1, &pc.point1_m, 1.0), (pc.body2, &pc.point2_m, -1.0)] {
                let pos = self.kin.poses.point_in_ground(body, local);
                touch_point(model, &self.kin.poses, &self.d_var, &self.d_fac, &mut self.slot, &mut self.touched, body, &pos, sign * sp);
            }
            if hessian {
                add_block(&self.touched, row, &self.r, a, g, dense.then_some(&mut self.jac));
            } else {
                add_gradient(&self.touched, row, &self.r, g);
            }
            for &(v, _) in &self.touched {
                self.slot[v] = NONE;
            }
            row += 3;
        }
        if !hessian {
            return;
        }
        // The upper triangle from the lower (column-major: (i, j) at i + j·n).
        let na = a.nrows();
        let a = a.as_mut_slice();
        for v in 0..n {
            for w in (v + 1)..n {
                a[v + w * na] = a[w + v * na];
            }
        }
    }

    // ---- minimisation -------------------------------------------------------

    /// Solve the damped, reduced normal equations for `step`. Returns the
    /// largest step component, or `None` if the system is not positive
    /// definite.
    fn solve_step(&mut self, lambda: f64) -> Option<f64> {
        let p = self.problem;
        let n = p.n_vars();
        self.idx.clear();
        for v in 0..n {
            self.step[v] = 0.0;
            if !self.mask[v] {
                continue;
            }
            let g = self.g[v];
            let held = (self.x[v] <= p.lower[v] && g > 0.0) || (self.x[v] >= p.upper[v] && g < 0.0);
            if !held {
                self.idx.push(v);
            }
        }
        let nf = self.idx.len();
        if nf == 0 {
            return Some(0.0);
        }
        let (na, a) = (self.a.nrows(), self.a.as_slice());
        let max_diag = self.idx.iter().map(|&v| a[v + v * na]).fold(0.0, f64::max);
        let floor = (1e-12 * max_diag).max(1e-30);
        for (i, &vi) in self.idx.iter().enumerate() {
            for (j, &vj) in self.idx.iter().enumerate().take(i + 1) {
                self.m[i * nf + j] = a[vi + vj * na];
            }
            self.m[i * nf + i] += lambda * a[vi + vi * na].max(floor);
            self.rhs[i] = -self.g[vi];
        }
        cholesky_in_place(&mut self.m[..nf * nf], nf)?;
        cholesky_solve(&self.m[..nf * nf], nf, &mut self.rhs[..nf]);
        let mut big: f64 = 0.0;
        for (i, &v) in self.idx.iter().enumerate() {
            self.step[v] = self.rhs[i];
            big = big.max(self.rhs[i].abs());
        }
        big.is_finite().then_some(big)
    }

    /// Levenberg–Marquardt from the current `x`. Returns (residual
    /// evaluations, converged). Leaves the best point found in `x`/`q`/`cost`.
    ///
    /// With `secant` (warm-started frames), undamped steps with every
    /// unknown free are corrected by, and teach, the secant estimate (see
    /// [`crate::secant`]); the convergence test is on the plain step.
    fn minimise(&mut self, max_iter: usize, root_only: bool, lambda0: f64, secant: bool) -> Result<(usize, bool), IkError> {
        let p = self.problem;
        let n = p.n_vars();
        for v in 0..n {
            self.mask[v] = !root_only;
        }
        if root_only {
            for &v in &p.root_vars {
                self.mask[v] = true;
            }
        }
        self.start()?;
        let mut evals = 1;
        let tol = p.options.accuracy;
        let mut lambda = lambda0;
        let mut nu = 2.0;
        let mut converged = false;
        let mut resets = 0;
        let secant = secant && !root_only && p.n_point_constraints == 0;
        let mut plain_next = false;
        while evals <= max_iter {
            let step = self.solve_step(lambda);
            // Every unknown free and the step undamped: a step of the map the
            // secant estimate is learning.
            let gauss_newton = secant && step.is_some() && self.idx.len() == n && lambda <= LAMBDA_GN;
            if gauss_newton {
                self.secant.update(&self.step);
            } else {
                self.secant.drop_step();
            }
            let Some(big) = step else {
                lambda = (lambda * nu).max(LAMBDA_COLD);
                nu *= 2.0;
                if lambda > LAMBDA_MAX {
                    break;
                }
                continue;
            };
            if big <= tol {
                if lambda <= LAMBDA_GN {
                    converged = true;
                    if big > 0.0 {
                        if gauss_newton && self.secant.correct(&self.step, big, &mut self.corrected) {
                            self.step.copy_from_slice(&self.corrected);
                        }
                        // Take the last, short Gauss–Newton step too: one
                        // more kinematics evaluation, and the remaining
                        // error is of the order of its square.
                        self.take_final_step()?;
                        evals += 1;
                    }
                    break;
                }
                // A short step because of heavy damping: retry undamped. A
                // system that is only solvable with heavy damping is
                // singular; its tiny damped step is the best there is.
                resets += 1;
                if resets > 3 {
                    converged = true;
                    break;
                }
                lambda = LAMBDA_WARM;
                nu = 2.0;
                if self.solve_step(lambda).is_some_and(|b| b <= tol) {
                    converged = true;
                    break;
                }
                continue;
            }
            let corrected = gauss_newton && !std::mem::take(&mut plain_next) && self.secant.correct(&self.step, big, &mut self.corrected);
            let dir = if corrected { &self.corrected } else { &self.step };
            for v in 0..n {
                self.x_trial[v] = (self.x[v] + dir[v]).max(p.lower[v]).min(p.upper[v]);
            }
            let trial_cost = self.eval_trial()?;
            evals += 1;
            self.kin_at_q = false;
            if corrected && !(trial_cost < self.cost) {
                // The estimate is off: forget it and take the plain step.
                self.secant.forget();
                plain_next = true;
                continue;
            }
            if trial_cost < self.cost || (trial_cost == 0.0 && self.cost == 0.0) {
                if gauss_newton {
                    for v in 0..n {
                        self.corrected[v] = self.x_trial[v] - self.x[v];
                    }
                    self.secant.record_step(&self.corrected, &self.step);
                }
                // Gain ratio with the projected step actually taken.
                let mut pred = 0.0;
                for v in 0..n {
                    let dv = self.x_trial[v] - self.x[v];
                    let mut adv = 0.0;
                    for w in 0..n {
                        adv += self.a[(v, w)] * (self.x_trial[w] - self.x[w]);
                    }
                    pred -= self.g[v] * dv + 0.5 * dv * adv;
                }
                let rho = if pred > 0.0 { (self.cost - trial_cost) / pred } else { 1.0 };
                self.accept(trial_cost);
                self.linearise(false);
                lambda = (lambda * (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3))).max(1e-12);
                nu = 2.0;
            } else {
                lambda = (lambda * nu).max(1e-6);
                nu *= 2.0;
                if lambda > LAMBDA_MAX {
                    break;
                }
            }
        }
        self.secant.drop_step();
        Ok((evals, converged))
    }

    /// Apply `step` (projected) and keep the result if it is no worse. The
    /// linearisation (`A`, `g`) stays that of the previous point, which is
    /// close enough for the rank check.
    fn take_final_step(&mut self) -> Result<(), IkError> {
        let p = self.problem;
        for v in 0..p.n_vars() {
            self.x_trial[v] = (self.x[v] + self.step[v]).max(p.lower[v]).min(p.upper[v]);
        }
        let c = self.eval_trial()?;
        if c <= self.cost {
            self.accept(c);
        } else {
            self.kin_at_q = false;
        }
        Ok(())
    }

    /// Solve from the default pose: first the root joint's coordinates
    /// alone then all, and all at once; keep the better. If neither
    /// converges, also try the middle of the clamped ranges (zero where
    /// unbounded).
    fn cold_start(&mut self) -> Result<(usize, bool), IkError> {
        let p = self.problem;
        let n = p.n_vars();
        let mut evals = 0;
        let mut best: Option<(f64, bool)> = None;
        for attempt in 0..4 {
            if attempt >= 2 && best.is_some_and(|(_, ok)| ok) {
                break;
            }
            match attempt {
                0 | 1 => p.restrict(&self.default_q, &mut self.x),
                2 => {
                    for v in 0..n {
                        let (lo, hi) = (p.lower[v], p.upper[v]);
                        self.x[v] = if lo.is_finite() && hi.is_finite() { 0.5 * (lo + hi) } else { 0.0f64.max(lo).min(hi) };
                    }
                }
                _ => {
                    for v in 0..n {
                        self.x[v] = 0.0f64.max(p.lower[v]).min(p.upper[v]);
                    }
                }
            }
            if attempt == 0 {
                if p.root_vars.is_empty() || p.root_vars.len() == n {
                    continue;
                }
                let (it, _) = self.minimise(p.options.max_iterations_cold, true, LAMBDA_COLD, false)?;
                evals += it;
            }
            let (it, ok) = self.minimise(p.options.max_iterations_cold, false, LAMBDA_COLD, false)?;
            evals += it;
            let better = match best {
                None => true,
                Some((c, was_ok)) => (ok && !was_ok) || (ok == was_ok && self.cost < c),
            };
            if better {
                best = Some((self.cost, ok));
                self.x_best.copy_from_slice(&self.x);
            }
        }
        let ok = best.is_some_and(|(_, ok)| ok);
        self.x.copy_from_slice(&self.x_best);
        self.unwind_turns()?;
        self.start()?;
        Ok((evals, ok))
    }

    /// Exact point constraints by the augmented Lagrangian (Nocedal &
    /// Wright 2006, §17.3): with the penalty residual `√w c + ν`, update
    /// `ν ← ν + √w c` and minimise again from the current solution until
    /// `|c| ≤ 1e-10 m` (at most 20 updates; usually one or two, as `ν` is
    /// carried over from the previous frame). Returns the iterations used.
    fn enforce_point_constraints(&mut self) -> Result<usize, IkError> {
        let sp = self.problem.sqrt_point_weight;
        let mut iterations = 0;
        for _ in 0..20 {
            if !self.kin_at_q {
                self.kin.update_positions(self.model, &self.q)?;
                self.kin_at_q = true;
            }
            let mut worst: f64 = 0.0;
            for (k, pc) in self.model.point_constraints().iter().enumerate() {
                let c = self.kin.poses.point_in_ground(pc.body1, &pc.point1_m) - self.kin.poses.point_in_ground(pc.body2, &pc.point2_m);
                worst = worst.max(c.norm());
                self.nu[k] += c * sp;
            }
            if worst <= 1e-10 {
                break;
            }
            self.start()?;
            let (it, _) = self.minimise(self.problem.options.max_iterations, false, LAMBDA_WARM, false)?;
            iterations += it;
        }
        Ok(iterations)
    }

    /// A cold start can land a rotational unknown whole turns away from its
    /// range (an elbow at 360° + 93°, a wrist at −360°): the same pose, but
    /// not the joint angle a reader expects, nor the one a muscle path with
    /// conditional points or a coordinate-dependent function sees. Move each
    /// such unknown by whole turns towards the middle of its range (its
    /// default value when the range is unbounded) when that stays inside the
    /// bounds and leaves the goal unchanged (to 1e-9 relative); later frames
    /// warm-start from there.
    fn unwind_turns(&mut self) -> Result<(), IkError> {
        const TURN: f64 = std::f64::consts::TAU;
        let p = self.problem;
        let model = self.model;
        self.x_trial.copy_from_slice(&self.x);
        let base = self.eval_trial()?;
        for v in 0..p.n_vars() {
            let c = &model.coordinates()[p.vars[v]];
            if c.motion_type != sinew_model::MotionType::Rotational {
                continue;
            }
            let [lo, hi] = c.range;
            let centre = if lo.is_finite() && hi.is_finite() { 0.5 * (lo + hi) } else { c.default_value };
            let turns = ((self.x[v] - centre) / TURN).round();
            let shifted = self.x[v] - turns * TURN;
            if turns == 0.0 || shifted < p.lower[v] || shifted > p.upper[v] {
                continue;
            }
            self.x_trial.copy_from_slice(&self.x);
            self.x_trial[v] = shifted;
            if self.eval_trial()? <= base * (1.0 + 1e-9) + 1e-18 {
                self.x[v] = shifted;
            }
        }
        Ok(())
    }

    /// Whether `JᵀJ` over the free variables not held at a bound is
    /// (numerically) singular.
    fn rank_deficient(&mut self) -> bool {
        let p = self.problem;
        let n = p.n_vars();
        for v in 0..n {
            self.mask[v] = true;
        }
        self.idx.clear();
        for v in 0..n {
            let g = self.g[v];
            let held = (self.x[v] <= p.lower[v] && g > 0.0) || (self.x[v] >= p.upper[v] && g < 0.0);
            if !held {
                self.idx.push(v);
            }
        }
        let nf = self.idx.len();
        for (i, &vi) in self.idx.iter().enumerate() {
            for (j, &vj) in self.idx.iter().enumerate().take(i + 1) {
                self.m[i * nf + j] = self.a[(vi, vj)];
            }
        }
        !matches!(cholesky_in_place(&mut self.m[..nf * nf], nf), Some(r) if r > RANK_RATIO)
    }

    /// Marker errors and objective at `q` (needs `kin` at `q`).
    fn fill_errors(&mut self, report: &mut FrameReport) {
        let p = self.problem;
        report.constraint_violation_m = self
            .model
            .point_constraints()
            .iter()
            .map(|pc| (self.kin.poses.point_in_ground(pc.body1, &pc.point1_m) - self.kin.poses.point_in_ground(pc.body2, &pc.point2_m)).norm())
            .fold(0.0, f64::max);
        let mut total = 0.0;
        let mut weighted = 0.0;
        let mut worst = (0.0, None);
        for (i, mk) in p.markers.iter().enumerate() {
            let pos = self.kin.poses.point_in_ground(mk.body, &mk.location_m);
            self.positions[i] = pos;
            if self.obs[i].x.is_finite() {
                let e2 = (pos - self.obs[i]).norm_squared();
                total += e2;
                weighted += mk.weight * e2;
                if e2 > worst.0 || worst.1.is_none() {
                    worst = (e2, Some(i));
                }
            }
        }
        report.total_squared_error_m2 = total;
        report.weighted_squared_error_m2 = weighted;
        report.rms_error_m = if p.markers.is_empty() { 0.0 } else { (total / p.markers.len() as f64).sqrt() };
        report.max_error_m = worst.0.sqrt();
        report.worst_marker = worst.1;
        report.objective = 2.0 * self.cost;
    }
}

/// A marker's three residual rows: `s (p − p̂)`, zero for a marker not in
/// use (`s = 0`, whose observation may be NaN).
fn marker_residual(pos: &Vector3<f64>, obs: &Vector3<f64>, s: f64) -> Vector3<f64> {
    if s > 0.0 { (pos - obs) * s } else { Vector3::zeros() }
}

/// Residual row `j` after the markers' rows at `q`: the coordinate goals
/// (`√w (q − q̂)`, `targets` = q̂ of the frame), then the penalties.
fn scalar_residual(p: &IkProblem, model: &Model, q: &[f64], targets: &[f64], j: usize) -> f64 {
    if let Some(goal) = p.coordinate_goals.get(j) {
        return goal.weight.sqrt() * (q[goal.coordinate] - targets[j]);
    }
    p.sqrt_constraint_weight
        * match p.penalties[j - p.coordinate_goals.len()] {
            Penalty::Lock { coord, value } => q[coord] - value,
            Penalty::Coupler(ci) => {
                let c = &model.couplers()[ci];
                q[c.dependent] - c.scale_factor * c.function.value(q[c.independent])
            }
        }
}

/// Accumulate `scale · ∂p/∂x` of a point `pos` (ground) fixed on `body` into
/// `touched` (variable, 3-vector), one entry per variable (`slot` maps a
/// variable to its entry, `NONE` when absent): for each joint column
/// `(ω, v)` supporting the body, `(ω × (p − o_M) + v) · ∂q/∂x`.
#[allow(clippy::too_many_arguments)]
fn touch_point(
    model: &Model,
    ws: &Workspace,
    d_var: &[usize],
    d_fac: &[f64],
    slot: &mut [usize],
    touched: &mut Vec<(usize, Vector3<f64>)>,
    body: BodyIndex,
    pos: &Vector3<f64>,
    scale: f64,
) {
    for &ji in model.support(body) {
        let lever = pos - ws.o_m[ji];
        for col in &ws.columns[ji] {
            let v = d_var[col.coord];
            if v == NONE {
                continue;
            }
            let d = (col.w.cross(&lever) + col.v) * (scale * d_fac[col.coord]);
            match slot[v] {
                NONE => {
                    slot[v] = touched.len();
                    touched.push((v, d));
                }
                k => touched[k].1 += d,
            }
        }
    }
}

/// Add a 3-row residual block's share of `g = Jᵀr` alone (see
/// [`add_block`]).
fn add_gradient(touched: &[(usize, Vector3<f64>)], row: usize, r: &DVector<f64>, g: &mut DVector<f64>) {
    let e = Vector3::new(r[row], r[row + 1], r[row + 2]);
    for &(v, d) in touched {
        g[v] += d.dot(&e);
    }
}

/// Add a 3-row residual block (a point constraint's: markers are added per
/// body in [`IkSolver::linearise`]; rows `row..row+3` of `r`, Jacobian columns
/// `touched` = (variable, ∂r/∂x over the 3 rows)) to the lower triangle of
/// `A = JᵀJ` and to `g = Jᵀr`, and write its rows of `J` when asked.
fn add_block(touched: &[(usize, Vector3<f64>)], row: usize, r: &DVector<f64>, a: &mut DMatrix<f64>, g: &mut DVector<f64>, jac: Option<&mut DMatrix<f64>>) {
    let e = Vector3::new(r[row], r[row + 1], r[row + 2]);
    // A's storage is column-major: entry (i, j) at i + j·n.
    let n = a.nrows();
    let a = a.as_mut_slice();
    let at = |va: usize, vb: usize| if va >= vb { va + vb * n } else { vb + va * n };
    for (ka, &(va, da)) in touched.iter().enumerate() {
        g[va] += da.dot(&e);
        // Two products before their two sums into `A`: each entry gets the
        // same sum as one product at a time, but a product does not wait
        // for the store before it.
        let mut pairs = touched[ka..].chunks_exact(2);
        for p in &mut pairs {
            let (d0, d1) = (da.dot(&p[0].1), da.dot(&p[1].1));
            let (i0, i1) = (at(va, p[0].0), at(va, p[1].0));
            a[i0] += d0;
            a[i1] += d1;
        }
        for &(vb, db) in pairs.remainder() {
            a[at(va, vb)] += da.dot(&db);
        }
    }
    if let Some(j) = jac {
        for &(va, da) in touched {
            for k in 0..3 {
                j[(row + k, va)] = da[k];
            }
        }
    }
}
