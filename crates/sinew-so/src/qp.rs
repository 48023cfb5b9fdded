//! The per-frame convex program, with one Clarabel solver reused across
//! frames (presolve off so that `A` and `b` can be updated in place).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

use crate::SoError;

/// Options of the program.
#[derive(Debug, Clone, PartialEq)]
pub struct SoOptions {
    /// Exponent `p` of the cost `Σ|xᵢ|^p` (OpenSim's `activation_exponent`, default 2).
    pub exponent: f64,
    /// Interior-point tolerance (gap and feasibility).
    pub tolerance: f64,
    /// Weight on squared equality slack when a frame is infeasible, per
    /// (N·m)²; large, so that slack is used only where the bounds force it.
    pub slack_weight: f64,
    /// Equality residual (N or N·m) above which a coordinate is reported
    /// as not met.
    pub residual_report: f64,
    /// For `p = 2`, try the dual Newton method first (fast; exact); Clarabel
    /// handles what it cannot.
    pub dual_newton: bool,
    /// Not in OpenSim: match the demanded moments in the least-squares sense
    /// instead of exactly, `min Σ wᵢ|xᵢ|^p + W‖A x − τ‖²` with this `W`
    /// (per (N·m)²). `None` = OpenSim's exact equalities.
    pub moment_matching_weight: Option<f64>,
}

impl Default for SoOptions {
    fn default() -> Self {
        Self { exponent: 2.0, tolerance: 1e-9, slack_weight: 1e6, residual_report: 1e-3, dual_newton: true, moment_matching_weight: None }
    }
}

/// How a frame was solved.
#[derive(Debug, Clone, PartialEq)]
pub enum SoStatus {
    /// All equalities met within tolerance.
    Solved,
    /// The bounds could not meet the demand; the solution minimises the
    /// slack. `unmet` lists (equality index, residual τ − A x).
    Unmet { unmet: Vec<(usize, f64)> },
    /// The solver failed even with slack (message from the solver).
    Failed(String),
}

/// One frame's answer.
#[derive(Debug, Clone, PartialEq)]
pub struct SoSolution {
    pub x: Vec<f64>,
    pub status: SoStatus,
    /// `τ − A x` per equality.
    pub residual: Vec<f64>,
    pub iterations: u32,
    pub cost: f64,
}

/// A reusable solver for problems with fixed sizes and bounds.
pub struct SoSolver {
    n_eq: usize,
    n_x: usize,
    lower: Vec<f64>,
    upper: Vec<f64>,
    opts: SoOptions,
    main: Option<DefaultSolver<f64>>,
    /// Dual variables of the equalities from the last frame (warm start of
    /// the dual Newton method).
    lambda: Vec<f64>,
    /// Frames solved by the dual Newton method / by Clarabel.
    pub stats: (usize, usize),
    /// Cost weight of each actuator (`Σ wᵢ|xᵢ|^p`; 1 = OpenSim).
    weights: Vec<f64>,
    /// The dual Newton method's buffers, sized once and reused every frame.
    dn: DualNewtonBuffers,
    /// Whether `SINEW_SO_DEBUG` is set (read once, not per iteration).
    debug: bool,
}

/// Work arrays of [`SoSolver::dual_newton`] (`m` equalities, `n` actuators).
struct DualNewtonBuffers {
    lam: Vec<f64>,
    trial: Vec<f64>,
    r: Vec<f64>,
    rt: Vec<f64>,
    xt: Vec<f64>,
    free: Vec<bool>,
    mat: DMatrix<f64>,
    step: nalgebra::DVector<f64>,
}

impl DualNewtonBuffers {
    fn new(m: usize, n: usize) -> Self {
        Self {
            lam: vec![0.0; m],
            trial: vec![0.0; m],
            r: vec![0.0; m],
            rt: vec![0.0; m],
            xt: vec![0.0; n],
            free: vec![false; n],
            mat: DMatrix::zeros(m, m),
            step: nalgebra::DVector::zeros(m),
        }
    }
}

fn finite(v: f64) -> bool {
    v.is_finite() && v.abs() < 1e19
}

impl SoSolver {
    /// `lower`/`upper`: bounds per actuator (±∞ allowed).
    pub fn new(n_eq: usize, lower: Vec<f64>, upper: Vec<f64>, opts: SoOptions) -> Result<Self, SoError> {
        if !(opts.exponent >= 1.0) {
            return Err(SoError::Exponent(opts.exponent));
        }
        for (i, (l, u)) in lower.iter().zip(&upper).enumerate() {
            if l > u {
                return Err(SoError::Bounds { index: i, lower: *l, upper: *u });
            }
        }
        let n_x = lower.len();
        let debug = std::env::var_os("SINEW_SO_DEBUG").is_some();
        Ok(Self {
            n_eq,
            n_x,
            lower,
            upper,
            opts,
            main: None,
            lambda: vec![0.0; n_eq],
            stats: (0, 0),
            weights: vec![1.0; n_x],
            dn: DualNewtonBuffers::new(n_eq, n_x),
            debug,
        })
    }

    /// Weight the cost per actuator (`Σ wᵢ|xᵢ|^p`, all `wᵢ > 0`); not in
    /// OpenSim (e.g. muscle-volume weighting).
    pub fn with_weights(mut self, weights: Vec<f64>) -> Result<Self, SoError> {
        if weights.len() != self.n_x || weights.iter().any(|w| !(*w > 0.0 && w.is_finite())) {
            return Err(SoError::Weights { given: weights.len(), actuators: self.n_x });
        }
        self.weights = weights;
        self.main = None;
        Ok(self)
    }

    fn settings(&self) -> DefaultSettings<f64> {
        // With p ≠ 2 the cost is flat to second order at the optimum, so the
        // controls are only as accurate as √(gap tolerance): tighten it.
        let tol = if self.opts.exponent == 2.0 { self.opts.tolerance } else { self.opts.tolerance.min(1e-12) };
        DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .max_iter(200)
            .equilibrate_enable(false)
            .build()
            .expect("valid settings")
    }

    /// Build `(P, q, A, b, cones)` for variables `[x; t (p≠2); s (slack)]`.
    fn build(&self, a: &DMatrix<f64>, tau: &[f64], slack: bool) -> (CscMatrix<f64>, Vec<f64>, CscMatrix<f64>, Vec<f64>, Vec<SupportedConeT<f64>>) {
        let (m, n) = (self.n_eq, self.n_x);
        let quad = self.opts.exponent == 2.0;
        let nt = if quad { 0 } else { n };
        let ns = if slack { m } else { 0 };
        let nv = n + nt + ns;
        // Objective.
        let mut p_diag = vec![0.0; nv];
        let mut q = vec![0.0; nv];
        if quad {
            for i in 0..n {
                p_diag[i] = 2.0 * self.weights[i];
            }
        } else {
            q[n..n + nt].copy_from_slice(&self.weights[..nt]);
        }
        let sw = self.opts.moment_matching_weight.unwrap_or(self.opts.slack_weight);
        for k in 0..ns {
            p_diag[n + nt + k] = 2.0 * sw;
        }
        let p = CscMatrix::new(nv, nv, (0..=nv).collect(), (0..nv).collect(), p_diag);
        // Constraint rows: [equalities (m)] [upper bounds] [lower bounds] [power cones 3n].
        let ub: Vec<usize> = (0..n).filter(|&i| finite(self.upper[i])).collect();
        let lb: Vec<usize> = (0..n).filter(|&i| finite(self.lower[i])).collect();
        let rows = m + ub.len() + lb.len() + 3 * nt;
        let mut b = vec![0.0; rows];
        b[..m].copy_from_slice(tau);
        // Columns: triplets per column, rows sorted.
        let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nv];
        for i in 0..n {
            for k in 0..m {
                // Keep structural entries even when zero, so updates keep the pattern.
                cols[i].push((k, a[(k, i)]));
            }
        }
        for (r, &i) in ub.iter().enumerate() {
            cols[i].push((m + r, 1.0));
            b[m + r] = self.upper[i];
        }
        for (r, &i) in lb.iter().enumerate() {
            cols[i].push((m + ub.len() + r, -1.0));
            b[m + ub.len() + r] = -self.lower[i];
        }
        let base = m + ub.len() + lb.len();
        for i in 0..nt {
            // s = (t_i, 1, x_i) ∈ K_pow(1/p).
            cols[n + i].push((base + 3 * i, -1.0));
            b[base + 3 * i + 1] = 1.0;
            cols[i].push((base + 3 * i + 2, -1.0));
        }
        for k in 0..ns {
            cols[n + nt + k].push((k, 1.0));
        }
        let mut colptr = vec![0usize];
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        for c in &mut cols {
            c.sort_by_key(|(r, _)| *r);
            for (r, v) in c.iter() {
                rowval.push(*r);
                nzval.push(*v);
            }
            colptr.push(rowval.len());
        }
        let amat = CscMatrix::new(rows, nv, colptr, rowval, nzval);
        let mut cones = vec![SupportedConeT::ZeroConeT(m)];
        if ub.len() + lb.len() > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(ub.len() + lb.len()));
        }
        for _ in 0..nt {
            cones.push(SupportedConeT::PowerConeT(1.0 / self.opts.exponent));
        }
        (p, q, amat, b, cones)
    }

    /// The quadratic case `min Σxᵢ² s.t. A x = τ, l ≤ x ≤ u` by its dual:
    /// `x(λ) = clip(Aᵀλ / 2, l, u)` and the concave dual
    /// `g(λ) = ‖x‖² + λᵀ(τ − A x)`, whose gradient is `τ − A x`. A
    /// semismooth Newton step `(½ A_F A_Fᵀ) Δλ = τ − A x` over the actuators
    /// `F` strictly inside their bounds, with a backtracking line search on
    /// `g`, warm-started from the previous frame's `λ` (Qi & Sun 1993;
    /// the same dual is used for box-constrained minimum-norm problems in
    /// e.g. Nocedal & Wright 2006, §16.6). Converges to the exact optimum
    /// in a few iterations when the demand is feasible; returns `None`
    /// (and Clarabel, with slack, takes over) when it does not converge —
    /// e.g. when the bounds cannot meet the demand, where the dual is
    /// unbounded.
    fn dual_newton(&mut self, a: &DMatrix<f64>, tau: &[f64], x: &mut [f64]) -> Option<u32> {
        let (m, n) = (self.n_eq, self.n_x);
        let scale = tau.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        let tol = 1e-10 * scale;
        if self.lambda.iter().any(|v| !v.is_finite()) {
            self.lambda.iter_mut().for_each(|v| *v = 0.0);
        }
        let DualNewtonBuffers { lam, trial, r, rt, xt, free, mat, step } = &mut self.dn;
        let (weights, lower, upper) = (&self.weights, &self.lower, &self.upper);
        lam.copy_from_slice(&self.lambda);
        let eval = |lam: &[f64], x: &mut [f64], r: &mut [f64], free: Option<&mut [bool]>| -> f64 {
            let mut free = free;
            for i in 0..n {
                let mut z = 0.0;
                for k in 0..m {
                    z += a[(k, i)] * lam[k];
                }
                let z = 0.5 * z / weights[i];
                x[i] = z.clamp(lower[i], upper[i]);
                if let Some(f) = free.as_deref_mut() {
                    f[i] = z > lower[i] && z < upper[i];
                }
            }
            let mut g = x.iter().zip(weights).map(|(v, w)| w * v * v).sum::<f64>();
            for k in 0..m {
                let mut ax = 0.0;
                for i in 0..n {
                    ax += a[(k, i)] * x[i];
                }
                r[k] = tau[k] - ax;
                g += lam[k] * r[k];
            }
            g
        };
        let mut g = eval(lam, x, r, Some(free));
        for it in 0..60u32 {
            let rmax = r.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            if rmax <= tol {
                self.lambda.copy_from_slice(lam);
                return Some(it);
            }
            if self.debug && it > 20 {
                eprintln!("dual newton: iteration {it}, residual {rmax:e}, tol {tol:e}");
            }
            // ½ A_F A_Fᵀ + ε ½ A Aᵀ: the generalised Jacobian of the dual
            // gradient, kept positive definite (when A has full row rank)
            // by a small share of the actuators at their bounds; the line
            // search absorbs the inexactness.
            mat.fill(0.0);
            for i in 0..n {
                let w = if free[i] { 0.5 } else { 0.5e-8 } / weights[i];
                for p in 0..m {
                    let ap = a[(p, i)];
                    if ap == 0.0 {
                        continue;
                    }
                    for q in 0..=p {
                        mat[(p, q)] += w * ap * a[(q, i)];
                    }
                }
            }
            let dmax = (0..m).map(|k| mat[(k, k)]).fold(0.0f64, f64::max);
            for k in 0..m {
                for q in 0..k {
                    mat[(q, k)] = mat[(k, q)];
                }
                mat[(k, k)] += 1e-14 * dmax.max(1e-300);
            }
            // Factor in place; the buffer comes back for the next iteration.
            let chol = nalgebra::Cholesky::new(std::mem::replace(mat, DMatrix::zeros(0, 0)))?;
            step.as_mut_slice().copy_from_slice(r);
            chol.solve_mut(step);
            *mat = chol.unpack();
            let slope: f64 = (0..m).map(|k| r[k] * step[k]).sum();
            if slope.is_nan() || slope <= 0.0 {
                return None;
            }
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..40 {
                for k in 0..m {
                    trial[k] = lam[k] + t * step[k];
                }
                let gt = eval(trial, xt, rt, None);
                if gt >= g + 1e-4 * t * slope || (gt - g).abs() <= 1e-15 * g.abs().max(1.0) {
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                return None;
            }
            lam.copy_from_slice(trial);
            g = eval(lam, x, r, Some(free));
            if lam.iter().any(|v| v.abs() > 1e12) {
                return None;
            }
        }
        None
    }

    /// Solve one frame: `a` is `n_eq × n_x` (generalised force per unit
    /// control), `tau` the demanded generalised forces.
    pub fn solve(&mut self, a: &DMatrix<f64>, tau: &[f64]) -> Result<SoSolution, SoError> {
        let mut sol = SoSolution { x: Vec::new(), status: SoStatus::Solved, residual: Vec::new(), iterations: 0, cost: 0.0 };
        self.solve_into(a, tau, &mut sol)?;
        Ok(sol)
    }

    /// [`SoSolver::solve`] into `out`, reusing its vectors: a frame the
    /// dual Newton method solves allocates nothing once `out` has been
    /// used for a frame of the same size.
    pub fn solve_into(&mut self, a: &DMatrix<f64>, tau: &[f64], out: &mut SoSolution) -> Result<(), SoError> {
        if a.nrows() != self.n_eq || a.ncols() != self.n_x || tau.len() != self.n_eq {
            return Err(SoError::Shape { rows: a.nrows(), cols: a.ncols(), expected_rows: self.n_eq, expected_cols: self.n_x });
        }
        let (m, n) = (self.n_eq, self.n_x);
        let exact = self.opts.moment_matching_weight.is_none();
        if exact && self.opts.exponent == 2.0 && self.opts.dual_newton {
            out.x.resize(n, 0.0);
            if let Some(iterations) = self.dual_newton(a, tau, &mut out.x) {
                out.residual.clear();
                out.residual.extend((0..m).map(|k| tau[k] - (0..n).map(|i| a[(k, i)] * out.x[i]).sum::<f64>()));
                out.cost = out.x.iter().zip(&self.weights).map(|(v, w)| w * v * v).sum();
                out.status = SoStatus::Solved;
                out.iterations = iterations;
                self.stats.0 += 1;
                return Ok(());
            }
        }
        *out = self.solve_program(a, tau)?;
        Ok(())
    }

    /// Clarabel's interior-point solve of the frame (with slack when the
    /// exact program fails).
    fn solve_program(&mut self, a: &DMatrix<f64>, tau: &[f64]) -> Result<SoSolution, SoError> {
        let (m, n) = (self.n_eq, self.n_x);
        let exact = self.opts.moment_matching_weight.is_none();
        self.stats.1 += 1;
        // Reuse the solver: update A's equality block and b's first m entries.
        let reuse = self.main.is_some();
        if !exact {
            // Moment matching: straight to the program with penalised slack.
        } else if reuse {
            let (_, _, amat, b, _) = self.build(a, tau, false);
            let solver = self.main.as_mut().expect("checked");
            if solver.update_A(&amat.nzval).is_err() || solver.update_b(&b).is_err() {
                self.main = None;
            }
        }
        if exact && self.main.is_none() {
            let (p, q, amat, b, cones) = self.build(a, tau, false);
            let s = DefaultSolver::new(&p, &q, &amat, &b, &cones, self.settings()).map_err(SoError::Solver)?;
            self.main = Some(s);
        }
        let (ok, x, iterations) = if exact {
            let solver = self.main.as_mut().expect("built");
            solver.solve();
            let sol = &solver.solution;
            if self.debug {
                eprintln!("so: status {:?} after {} iterations, residual {:?}", sol.status, sol.iterations, sol.r_prim);
            }
            (matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved), sol.x[..n].to_vec(), sol.iterations)
        } else {
            (false, Vec::new(), 0)
        };
        let residual = |x: &[f64]| -> Vec<f64> { (0..m).map(|k| tau[k] - (0..n).map(|i| a[(k, i)] * x[i]).sum::<f64>()).collect() };
        let weights = self.weights.clone();
        let cost = |x: &[f64], p: f64| x.iter().zip(&weights).map(|(v, w)| w * v.abs().powf(p)).sum::<f64>();
        if ok {
            let r = residual(&x);
            if r.iter().all(|v| v.abs() <= self.opts.residual_report) {
                let c = cost(&x, self.opts.exponent);
                return Ok(SoSolution { x, status: SoStatus::Solved, residual: r, iterations, cost: c });
            }
        }
        // Infeasible or inaccurate: penalised slack on every equality.
        let (p, q, amat, b, cones) = self.build(a, tau, true);
        let mut relaxed = DefaultSolver::new(&p, &q, &amat, &b, &cones, self.settings()).map_err(SoError::Solver)?;
        relaxed.solve();
        let rs = &relaxed.solution;
        let x: Vec<f64> = rs.x[..n].to_vec();
        let r = residual(&x);
        let status = if matches!(rs.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            let unmet: Vec<(usize, f64)> = r.iter().enumerate().filter(|(_, v)| v.abs() > self.opts.residual_report).map(|(k, v)| (k, *v)).collect();
            // With moment matching a residual is the method, not a failure.
            if unmet.is_empty() || !exact { SoStatus::Solved } else { SoStatus::Unmet { unmet } }
        } else {
            SoStatus::Failed(format!("{:?}", rs.status))
        };
        let c = cost(&x, self.opts.exponent);
        Ok(SoSolution { x, status, residual: r, iterations: iterations + rs.iterations, cost: c })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn two_muscles_one_joint_closed_form() {
        // min a1² + a2²  s.t. F1 a1 + F2 a2 = τ  →  aᵢ = Fᵢ τ / (F1² + F2²).
        let (f1, f2, tau) = (30.0, 50.0, 20.0);
        let a = DMatrix::from_row_slice(1, 2, &[f1, f2]);
        let mut s = SoSolver::new(1, vec![0.0; 2], vec![1.0; 2], SoOptions::default()).unwrap();
        let sol = s.solve(&a, &[tau]).unwrap();
        assert_eq!(sol.status, SoStatus::Solved);
        let d = f1 * f1 + f2 * f2;
        assert_relative_eq!(sol.x[0], f1 * tau / d, epsilon = 1e-7);
        assert_relative_eq!(sol.x[1], f2 * tau / d, epsilon = 1e-7);
        // Reused solver on a new frame.
        let sol = s.solve(&a, &[2.0 * tau]).unwrap();
        assert_relative_eq!(sol.x[1], 2.0 * f2 * tau / d, epsilon = 1e-7);
    }

    #[test]
    fn cubic_cost_matches_lagrange_solution() {
        // p = 3, a ≥ 0: 3 aᵢ² = λ Fᵢ → aᵢ = c √Fᵢ, c from the constraint.
        let f = [10.0, 40.0, 90.0];
        let tau = 30.0;
        let a = DMatrix::from_row_slice(1, 3, &f);
        let mut s = SoSolver::new(1, vec![0.0; 3], vec![1.0; 3], SoOptions { exponent: 3.0, ..Default::default() }).unwrap();
        let sol = s.solve(&a, &[tau]).unwrap();
        assert_eq!(sol.status, SoStatus::Solved);
        let c = tau / f.iter().map(|v: &f64| v * v.sqrt()).sum::<f64>();
        for i in 0..3 {
            assert_relative_eq!(sol.x[i], c * f[i].sqrt(), epsilon = 1e-6);
        }
    }

    #[test]
    fn active_bound() {
        // A strong muscle capped at 1 leaves the rest to the weak one.
        let a = DMatrix::from_row_slice(1, 2, &[100.0, 10.0]);
        let mut s = SoSolver::new(1, vec![0.0; 2], vec![0.5, 1.0], SoOptions::default()).unwrap();
        let sol = s.solve(&a, &[55.0]).unwrap();
        assert_relative_eq!(sol.x[0], 0.5, epsilon = 1e-6);
        assert_relative_eq!(sol.x[1], 0.5, epsilon = 1e-5);
    }

    #[test]
    fn unmet_demand_is_reported_per_coordinate() {
        // Two coordinates; the second needs 100 N·m but can only get 10.
        let a = DMatrix::from_row_slice(2, 2, &[20.0, 0.0, 0.0, 10.0]);
        let mut s = SoSolver::new(2, vec![0.0; 2], vec![1.0; 2], SoOptions::default()).unwrap();
        let sol = s.solve(&a, &[5.0, 100.0]).unwrap();
        match &sol.status {
            SoStatus::Unmet { unmet } => {
                assert_eq!(unmet.len(), 1);
                assert_eq!(unmet[0].0, 1);
                assert_relative_eq!(unmet[0].1, 90.0, epsilon = 1e-3);
            }
            other => panic!("expected unmet, got {other:?}"),
        }
        assert_relative_eq!(sol.x[0], 0.25, epsilon = 1e-5);
    }

    #[test]
    fn dual_newton_equals_the_interior_point_solution() {
        // Random SO-like problems: 6 equalities, 30 actuators, bounds [0, 1]
        // on 24 "muscles" and free "reserves"; demands made feasible by
        // construction from a random interior point.
        let mut seed = 11u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64)
        };
        let (m, n) = (6, 30);
        let lower: Vec<f64> = (0..n).map(|i| if i < 24 { 0.0 } else { f64::NEG_INFINITY }).collect();
        let upper: Vec<f64> = (0..n).map(|i| if i < 24 { 1.0 } else { f64::INFINITY }).collect();
        let mut fast = SoSolver::new(m, lower.clone(), upper.clone(), SoOptions::default()).unwrap();
        let mut ipm = SoSolver::new(m, lower, upper, SoOptions { dual_newton: false, tolerance: 1e-11, ..Default::default() }).unwrap();
        for _ in 0..50 {
            let a = DMatrix::from_fn(m, n, |_, i| {
                if i < 24 {
                    200.0 * (rnd() - 0.5)
                } else if (i - 24) == 0 {
                    1.0
                } else {
                    0.0
                }
            });
            let a = DMatrix::from_fn(m, n, |k, i| if i >= 24 { if i - 24 == k { 1.0 } else { 0.0 } } else { a[(k, i)] });
            let x0: Vec<f64> = (0..n).map(|i| if i < 24 { rnd() } else { 5.0 * (rnd() - 0.5) }).collect();
            let tau: Vec<f64> = (0..m).map(|k| (0..n).map(|i| a[(k, i)] * x0[i]).sum()).collect();
            let s1 = fast.solve(&a, &tau).unwrap();
            let s2 = ipm.solve(&a, &tau).unwrap();
            assert_eq!(s1.status, SoStatus::Solved);
            for i in 0..n {
                assert!((s1.x[i] - s2.x[i]).abs() < 1e-6, "x[{i}]: {} vs {}", s1.x[i], s2.x[i]);
            }
            // Frames the dual method hands to Clarabel meet the equalities to
            // its 1e-9 relative feasibility tolerance (demands ~1e2).
            assert!(s1.residual.iter().all(|r| r.abs() < 1e-6), "{:?}", s1.residual);
        }
        assert!(fast.stats.0 >= 45, "dual Newton solved only {} of 50", fast.stats.0);
    }

    #[test]
    fn weighted_cost_closed_form() {
        // min w1 a1² + w2 a2²  s.t. F1 a1 + F2 a2 = τ  →  aᵢ = (Fᵢ/wᵢ) τ / Σ Fⱼ²/wⱼ.
        let (f1, f2, w1, w2, tau) = (30.0, 50.0, 2.0, 0.5, 20.0);
        let a = DMatrix::from_row_slice(1, 2, &[f1, f2]);
        for dual in [true, false] {
            let mut s = SoSolver::new(1, vec![0.0; 2], vec![1.0; 2], SoOptions { dual_newton: dual, tolerance: 1e-11, ..Default::default() })
                .unwrap()
                .with_weights(vec![w1, w2])
                .unwrap();
            let sol = s.solve(&a, &[tau]).unwrap();
            let d = f1 * f1 / w1 + f2 * f2 / w2;
            assert_relative_eq!(sol.x[0], f1 / w1 * tau / d, epsilon = 1e-7);
            assert_relative_eq!(sol.x[1], f2 / w2 * tau / d, epsilon = 1e-7);
        }
    }

    #[test]
    fn moment_matching_closed_form() {
        // min a² + W (F a − τ)²  →  a = W F τ / (1 + W F²).
        let (f, tau, w) = (10.0, 3.0, 0.05);
        let a = DMatrix::from_row_slice(1, 1, &[f]);
        let mut s = SoSolver::new(
            1,
            vec![f64::NEG_INFINITY],
            vec![f64::INFINITY],
            SoOptions { moment_matching_weight: Some(w), tolerance: 1e-11, ..Default::default() },
        )
        .unwrap();
        let sol = s.solve(&a, &[tau]).unwrap();
        assert_relative_eq!(sol.x[0], w * f * tau / (1.0 + w * f * f), epsilon = 1e-7);
        assert_eq!(sol.status, SoStatus::Solved);
    }

    #[test]
    fn bad_set_up() {
        assert!(matches!(SoSolver::new(1, vec![1.0], vec![0.0], SoOptions::default()), Err(SoError::Bounds { .. })));
        assert!(matches!(SoSolver::new(1, vec![0.0], vec![1.0], SoOptions { exponent: 0.5, ..Default::default() }), Err(SoError::Exponent(_))));
    }
}
