//! OpenSim 4.6's static optimisation on a trial (`AnalyzeTool` +
//! `StaticOptimization`).
//!
//! Frames and kinematics come from `sinew_id::preprocess` (OpenSim's
//! padding, low-pass filter, resampling and quintic splines); the demand on
//! each free coordinate is the inverse-dynamics generalised force with the
//! external loads and passive limit forces; the actuators are the model's
//! muscles and actuators plus the force-set files' reserves
//! ([`crate::actuators`]). Every frame is an independent convex program
//! ([`crate::qp`]), so frames run in parallel when asked; the result does
//! not depend on the thread count.

use nalgebra::DMatrix;
use rayon::prelude::*;
use sinew_id::InverseDynamics;
use sinew_id::external_loads::ExternalLoads;
use sinew_id::force_elements::{ElementState, GeneralizedForceSink};
use sinew_id::preprocess::{self, PrepOptions};
use sinew_model::table::StorageTable;
use sinew_model::{ForceElement, Model};

use crate::SoError;
use crate::actuators::{self, ActuatorEntry, PassiveForces};
use crate::qp::{SoOptions, SoSolver, SoStatus};
use sinew_model::CoordIndex;
use sinew_muscle::path::{PosePaths, TrialPaths};

/// Options of a static-optimisation run.
#[derive(Debug, Clone)]
pub struct SoToolOptions {
    pub prep: PrepOptions,
    pub qp: SoOptions,
    /// Reserve and residual actuators appended to the model's forces.
    pub extra_forces: Vec<ForceElement>,
    /// Drop the model's own forces (OpenSim `replace_force_set`).
    pub replace_force_set: bool,
    /// Read `Thelen2003Muscle` as `Thelen2003Muscle_Deprecated`.
    pub deprecated_thelen: bool,
    /// Every n-th frame (OpenSim `step_interval`).
    pub step_interval: usize,
    /// Worker threads over frames (None = rayon's default; 1 = this thread).
    pub threads: Option<usize>,
    /// Not in OpenSim (whose SO overrides the whole muscle tension): count
    /// the muscles' passive fibre forces as known forces, so activations
    /// only supply what passive tissue does not.
    pub include_passive_fiber_force: bool,
    /// Not in OpenSim: weight each muscle's activation cost by its volume
    /// (`F₀ l_opt`, normalised to the mean muscle), reserves weight 1.
    pub volume_weighted: bool,
    /// Run although forces Sinew's SO cannot model apply force
    /// ([`actuators::unsupported_forces`]); they are left out and listed in
    /// the notes and the output headers. Off by default: the run is refused
    /// ([`SoError::Unsupported`]).
    pub allow_unsupported: bool,
    /// Keep every wrapping muscle path at every frame ([`SoResult::paths`])
    /// for a later computation at the same poses (joint reactions on these
    /// forces), which then need not wrap the paths again; up to 200,000
    /// path states (frames × wrapping paths, about 120 MB), else none and a
    /// note says so.
    pub keep_paths: bool,
}

impl Default for SoToolOptions {
    fn default() -> Self {
        Self {
            prep: PrepOptions::default(),
            qp: SoOptions::default(),
            extra_forces: Vec::new(),
            replace_force_set: false,
            deprecated_thelen: false,
            step_interval: 1,
            threads: None,
            include_passive_fiber_force: false,
            volume_weighted: false,
            allow_unsupported: false,
            keep_paths: false,
        }
    }
}

/// What one frame needed and got.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameDiagnostics {
    pub time_s: f64,
    pub iterations: u32,
    /// Coordinates whose demand could not be met: (name, shortfall τ − A x).
    pub unmet: Vec<(String, f64)>,
    pub failed: Option<String>,
}

/// Static optimisation of a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct SoResult {
    pub times_s: Vec<f64>,
    /// Actuator names, OpenSim's column order.
    pub names: Vec<String>,
    /// `[frame][actuator]` controls (muscle activations).
    pub activations: Vec<Vec<f64>>,
    /// `[frame][actuator]` forces (N) or generalised forces (N·m).
    pub forces: Vec<Vec<f64>>,
    pub frames: Vec<FrameDiagnostics>,
    pub notes: Vec<String>,
    /// The muscles' paths at each frame, with [`SoToolOptions::keep_paths`].
    pub paths: Option<TrialPaths>,
}

impl SoResult {
    fn table(&self, name: &str, data: &[Vec<f64>]) -> StorageTable {
        let mut t = StorageTable::new(name, false, self.names.clone(), self.times_s.clone(), data.to_vec());
        t.header_lines.push("Units are S.I. units (second, meters, Newtons, ...)".into());
        // What was left out is recorded with the numbers it affects.
        t.header_lines.extend(self.notes.iter().filter(|n| n.starts_with("left out")).map(|n| format!("sinew: {n}")));
        t
    }
    /// `<name>_StaticOptimization_activation.sto` as OpenSim writes it.
    pub fn activation_table(&self) -> StorageTable {
        self.table("Static Optimization", &self.activations)
    }
    /// `<name>_StaticOptimization_force.sto`.
    pub fn force_table(&self) -> StorageTable {
        self.table("ModelForces", &self.forces)
    }
    /// Frames with unmet demand or failures.
    pub fn troubled(&self) -> impl Iterator<Item = &FrameDiagnostics> {
        self.frames.iter().filter(|f| !f.unmet.is_empty() || f.failed.is_some())
    }
}

/// The elements of `model` (forces from `forces_of`, plus `extra`) that
/// Sinew's static optimisation cannot simulate faithfully: constraints it
/// does not model (point constraints included, which OpenSim's SO holds)
/// and the forces of [`actuators::unsupported_forces`].
pub fn unsupported_elements(model: &Model, forces_of: &Model, extra: &[ForceElement]) -> Vec<sinew_model::Unsupported> {
    let mut out = model.unsupported_constraints().to_vec();
    out.extend(model.point_constraints().iter().map(|c| sinew_model::Unsupported {
        element_type: "PointConstraint".into(),
        name: c.name.clone(),
        line: c.source_line.0,
        reason: "not enforced by Sinew's static optimisation (OpenSim's SO holds it)".into(),
    }));
    out.extend(actuators::unsupported_forces(forces_of, extra));
    out
}

/// Run static optimisation over a coordinates table.
pub fn run(model: &Model, coords: &StorageTable, loads: Option<&ExternalLoads>, opts: &SoToolOptions) -> Result<SoResult, SoError> {
    let prep = opts.prep.with_tool_threads(opts.threads);
    let traj = preprocess::prepare(model, coords, &prep)?;
    let base;
    let model_for_forces = if opts.replace_force_set {
        let mut m = model.clone();
        m.clear_forces();
        base = m;
        &base
    } else {
        model
    };
    let unsupported = unsupported_elements(model, model_for_forces, &opts.extra_forces);
    if !unsupported.is_empty() && !opts.allow_unsupported {
        return Err(SoError::Unsupported { model: model.name().to_string(), elements: unsupported });
    }
    let (acts, _, ignored) = actuators::build(model_for_forces, &opts.extra_forces, opts.deprecated_thelen)?;
    let mut notes = traj.notes.clone();
    notes.extend(model.dropped().iter().map(|u| format!("left out of the model (unsupported elements allowed): {u}")));
    notes.extend(unsupported.iter().map(|u| format!("left out (unsupported elements allowed): {u}")));
    notes.extend(ignored.into_iter().filter(|n| !n.contains("is not modelled by Sinew's static optimisation")));
    let names: Vec<String> = acts.iter().map(|a| a.name.clone()).collect();
    let wrapping = acts.iter().filter(|a| matches!(&a.actuator, actuators::Actuator::Muscle { path, .. } if path.n_wraps() > 0)).count();
    drop(acts);
    let step = opts.step_interval.max(1);
    let frames: Vec<usize> = (0..traj.times_s.len()).step_by(step).collect();
    // Kept paths within a memory budget; beyond it a later stage wraps them
    // again (slower, the same numbers).
    let kept_opts;
    let opts = if opts.keep_paths && frames.len() * wrapping > MAX_KEPT_PATH_STATES {
        notes.push(format!(
            "muscle paths not kept for the later stages: {} frames × {wrapping} wrapping paths is more than {MAX_KEPT_PATH_STATES} path states; they are wrapped again there",
            frames.len()
        ));
        kept_opts = SoToolOptions { keep_paths: false, ..opts.clone() };
        &kept_opts
    } else {
        opts
    };
    // Frames go in fixed chunks, each solved from a cold start and then
    // warm-started frame to frame, so the result is the same whatever the
    // number of threads.
    let chunks: Vec<&[usize]> = frames.chunks(CHUNK_FRAMES).collect();
    let solve = |chunk: &&[usize]| -> Result<Vec<SoFrame>, SoError> {
        let mut solver = FrameSolver::new(model, model_for_forces, &traj, loads, opts)?;
        let mut rows: Vec<SoFrame> = chunk.iter().map(|_| solver.new_frame()).collect();
        for (&f, row) in chunk.iter().zip(&mut rows) {
            solver.solve_frame(f, row)?;
        }
        Ok(rows)
    };
    let parts: Vec<Result<Vec<_>, SoError>> = match opts.threads {
        Some(1) => chunks.iter().map(solve).collect(),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build()?;
            pool.install(|| chunks.par_iter().map(solve).collect())
        }
        None => chunks.par_iter().map(solve).collect(),
    };
    let mut result = SoResult {
        times_s: Vec::with_capacity(frames.len()),
        paths: opts.keep_paths.then(|| TrialPaths { names: names.clone(), frames: Vec::with_capacity(frames.len()) }),
        names,
        activations: Vec::with_capacity(frames.len()),
        forces: Vec::with_capacity(frames.len()),
        frames: Vec::with_capacity(frames.len()),
        notes,
    };
    for part in parts {
        for row in part? {
            if let (Some(tp), Some(p)) = (result.paths.as_mut(), row.paths) {
                tp.frames.push(p);
            }
            result.times_s.push(row.time_s);
            result.activations.push(row.activations);
            result.forces.push(row.forces);
            result.frames.push(row.diagnostics);
        }
    }
    Ok(result)
}

/// Most path states [`SoToolOptions::keep_paths`] keeps (frames × wrapping
/// paths): about 120 MB at some 0.6 kB each.
const MAX_KEPT_PATH_STATES: usize = 200_000;

/// Frames per independently solved chunk (see [`run`]).
pub const CHUNK_FRAMES: usize = 64;

/// One frame's result.
#[derive(Debug, Clone, PartialEq)]
pub struct SoFrame {
    pub time_s: f64,
    /// Controls per actuator.
    pub activations: Vec<f64>,
    /// Forces (N) or generalised forces (N·m) per actuator.
    pub forces: Vec<f64>,
    pub diagnostics: FrameDiagnostics,
    /// The muscles' paths at this frame, with [`SoToolOptions::keep_paths`].
    pub paths: Option<PosePaths>,
}

/// One worker's static optimisation: the actuators, the solver and every
/// buffer a frame needs, allocated once in [`FrameSolver::new`]; a frame
/// ([`FrameSolver::solve_frame`]) allocates nothing unless the demand
/// cannot be met or Clarabel has to take it.
pub struct FrameSolver<'a> {
    model: &'a Model,
    traj: &'a preprocess::CoordinateTrajectory,
    loads: Option<&'a ExternalLoads>,
    opts: &'a SoToolOptions,
    acts: Vec<ActuatorEntry>,
    passive: PassiveForces,
    /// Equalities: every coordinate that is free (not locked, not dependent).
    eq: Vec<usize>,
    solver: SoSolver,
    passive_fibre: Vec<f64>,
    passive_tau: Vec<f64>,
    /// ID and the worker's kinematics (`id.kin`: the motion level for ID,
    /// the positions level for the muscle paths and passive elements).
    id: InverseDynamics,
    tau: Vec<f64>,
    a_full: DMatrix<f64>,
    a_eq: DMatrix<f64>,
    unit: Vec<f64>,
    scratch: Vec<f64>,
    demand: Vec<f64>,
    sol: crate::qp::SoSolution,
    q: Vec<f64>,
    qdd: Vec<f64>,
}

impl<'a> FrameSolver<'a> {
    /// Set up for frames of `traj`: actuators from `forces_of`'s forces plus
    /// `opts.extra_forces`, kinematics and dynamics from `model`. The first
    /// frame solved starts cold, each later one from the one before.
    pub fn new(
        model: &'a Model,
        forces_of: &Model,
        traj: &'a preprocess::CoordinateTrajectory,
        loads: Option<&'a ExternalLoads>,
        opts: &'a SoToolOptions,
    ) -> Result<Self, SoError> {
        let (acts, passive, _) = actuators::build(forces_of, &opts.extra_forces, opts.deprecated_thelen)?;
        let eq: Vec<usize> = (0..model.nq()).filter(|&k| !model.coordinates()[k].locked && !model.is_dependent(CoordIndex(k))).collect();
        let lower: Vec<f64> = acts.iter().map(|a| a.lower).collect();
        let upper: Vec<f64> = acts.iter().map(|a| a.upper).collect();
        let mut solver = SoSolver::new(eq.len(), lower, upper, opts.qp.clone())?;
        if opts.volume_weighted {
            let vols: Vec<Option<f64>> = acts.iter().map(actuators::muscle_volume).collect();
            let known: Vec<f64> = vols.iter().flatten().copied().collect();
            let mean = known.iter().sum::<f64>() / known.len().max(1) as f64;
            let w = vols.iter().map(|v| v.map(|v| (v / mean).max(1e-6)).unwrap_or(1.0)).collect();
            solver = solver.with_weights(w)?;
        }
        let nq = model.nq();
        let n = acts.len();
        let m = eq.len();
        Ok(Self {
            model,
            traj,
            loads,
            opts,
            acts,
            passive,
            solver,
            passive_fibre: vec![0.0; nq],
            passive_tau: vec![0.0; nq],
            id: InverseDynamics::new(model),
            tau: vec![0.0; nq],
            a_full: DMatrix::zeros(nq, n),
            a_eq: DMatrix::zeros(m, n),
            unit: vec![0.0; n],
            scratch: vec![0.0; 2 * nq],
            demand: vec![0.0; m],
            sol: crate::qp::SoSolution { x: vec![0.0; n], status: SoStatus::Solved, residual: vec![0.0; m], iterations: 0, cost: 0.0 },
            q: vec![0.0; nq],
            qdd: vec![0.0; nq],
            eq,
        })
    }

    /// A result row of the right size, for [`FrameSolver::solve_frame`].
    pub fn new_frame(&self) -> SoFrame {
        let n = self.acts.len();
        SoFrame {
            time_s: 0.0,
            activations: vec![0.0; n],
            forces: vec![0.0; n],
            diagnostics: FrameDiagnostics { time_s: 0.0, iterations: 0, unmet: Vec::new(), failed: None },
            paths: None,
        }
    }

    /// Solve frame `f` of the trajectory into `row` (from
    /// [`FrameSolver::new_frame`]).
    pub fn solve_frame(&mut self, f: usize, row: &mut SoFrame) -> Result<(), SoError> {
        let (model, traj, opts) = (self.model, self.traj, self.opts);
        let n = self.acts.len();
        let t = traj.times_s[f];
        let qd = &traj.qd[f];
        // OpenSim's AnalyzeTool assembles every frame (`Model::assemble`):
        // the dependent coordinates are set from their couplers, while the
        // speeds stay those of the splines.
        self.q.copy_from_slice(&traj.q[f]);
        model.apply_couplers(&mut self.q);
        self.qdd.copy_from_slice(&traj.qdd[f]);
        constrained_accelerations(model, &self.q, qd, &mut self.qdd);
        let q = &self.q[..];
        let id = &mut self.id;
        let tau = &mut self.tau;
        id.set_state(model, q, qd, &self.qdd)?;
        id.clear_loads();
        if let Some(l) = self.loads {
            l.apply(t, id);
        }
        id.solve(model, tau);
        id.kin.update_positions(model, q)?;
        if !self.passive.is_empty() {
            // The passive elements' generalised forces are known forces.
            self.passive_tau.iter_mut().for_each(|v| *v = 0.0);
            let state = ElementState { kin: &id.kin.poses, motion: &id.kin.motion, q, qd };
            self.passive.apply(model, &state, &mut GeneralizedForceSink { model, kin: &id.kin.poses, tau: &mut self.passive_tau });
            for (t, p) in tau.iter_mut().zip(&self.passive_tau) {
                *t -= p;
            }
        }
        sinew_id::rnea::fold_couplers(model, q, tau);
        self.passive_fibre.iter_mut().for_each(|v| *v = 0.0);
        let pass = if opts.include_passive_fiber_force { Some(&mut self.passive_fibre[..]) } else { None };
        actuators::fill_matrix(model, &id.kin.poses, q, qd, &mut self.acts, &mut self.a_full, &mut self.unit, &mut self.scratch, pass);
        if opts.keep_paths {
            // Only wrapping paths: one without a wrap object is evaluated
            // again faster than its state is copied.
            let paths = self
                .acts
                .iter()
                .map(|e| match &e.actuator {
                    actuators::Actuator::Muscle { path, work, .. } if path.n_wraps() > 0 => Some(work.state()),
                    _ => None,
                })
                .collect();
            row.paths = Some(PosePaths { time_s: t, q: q.to_vec(), paths });
        }
        if opts.include_passive_fiber_force {
            sinew_id::rnea::fold_couplers(model, q, &mut self.passive_fibre);
            for (t, p) in tau.iter_mut().zip(&self.passive_fibre) {
                *t -= p;
            }
        }
        fold_matrix_couplers(model, q, &mut self.a_full);
        for (r, &k) in self.eq.iter().enumerate() {
            for i in 0..n {
                self.a_eq[(r, i)] = self.a_full[(k, i)];
            }
        }
        for (d, &k) in self.demand.iter_mut().zip(&self.eq) {
            *d = tau[k];
        }
        let sol = &mut self.sol;
        self.solver.solve_into(&self.a_eq, &self.demand, sol)?;
        let (unmet, failed) = match &sol.status {
            SoStatus::Solved => (Vec::new(), None),
            SoStatus::Unmet { unmet } => (unmet.iter().map(|(r, v)| (model.coordinates()[self.eq[*r]].name.clone(), *v)).collect(), None),
            SoStatus::Failed(m) => (Vec::new(), Some(m.clone())),
        };
        row.time_s = t;
        row.activations.clear();
        row.activations.extend_from_slice(&sol.x);
        row.forces.clear();
        row.forces.extend(sol.x.iter().zip(&self.unit).map(|(x, u)| x * u));
        row.diagnostics = FrameDiagnostics { time_s: t, iterations: sol.iterations, unmet, failed };
        Ok(())
    }
}

/// The accelerations OpenSim's SO sees for constrained coordinates, in place.
///
/// OpenSim's `StaticOptimizationTarget::computeAcceleration` realises the
/// model's forward dynamics with its constraints, so only the free
/// coordinates' accelerations are the measured (splined) ones; Simbody's
/// acceleration-level constraints fix the others from the state's `q, q̇`:
///
/// ```text
///   coupler  q_d = s f(q_i):   q̈_d = s (f'(q_i) q̈_i + f''(q_i) q̇_i²)
///   locked   q = q₀:           q̈ = 0
/// ```
///
/// (the dependent coordinate's own spline acceleration, which the
/// InverseDynamicsTool uses, differs wherever `f` is not linear). The
/// generalised forces of the constrained system are then `Jᵀ τ` with
/// `J = ∂q/∂q_free` ([`sinew_id::rnea::fold_couplers`]): the constraint
/// forces `Gᵀλ` drop out of the projected equations, as they do from the
/// free coordinates' accelerations in OpenSim. Couplers are applied in the
/// model's order (a chain listed independent-first), as
/// [`Model::apply_couplers`] does.
pub fn constrained_accelerations(model: &Model, q: &[f64], qd: &[f64], qdd: &mut [f64]) {
    for (k, c) in model.coordinates().iter().enumerate() {
        if c.locked && !model.is_dependent(CoordIndex(k)) {
            qdd[k] = 0.0;
        }
    }
    for c in model.couplers() {
        let i = c.independent;
        let (_, d1, d2) = c.function.eval3(q[i]);
        qdd[c.dependent] = c.scale_factor * (d1 * qdd[i] + d2 * qd[i] * qd[i]);
    }
}

/// Fold generalised-force rows of dependent coordinates into their
/// independent ones (the chain rule of the coupler), as for `τ`.
fn fold_matrix_couplers(model: &Model, q: &[f64], a: &mut DMatrix<f64>) {
    for c in model.couplers().iter().rev() {
        let g = c.scale_factor * c.function.deriv(q[c.independent]);
        for i in 0..a.ncols() {
            let d = a[(c.dependent.0, i)];
            a[(c.independent.0, i)] += g * d;
            a[(c.dependent.0, i)] = 0.0;
        }
    }
}
