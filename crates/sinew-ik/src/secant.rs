//! A secant correction of the Gauss–Newton step where the residuals are
//! large: Broyden's method (Broyden 1965, "A class of methods for solving
//! nonlinear simultaneous equations"; Nocedal & Wright 2006, *Numerical
//! Optimization*, §11.1) on the Gauss–Newton step itself.
//!
//! # Why
//!
//! The Gauss–Newton step `d(x) = −(JᵀJ)⁻¹ Jᵀr` leaves out the term
//! `Σ rᵢ ∇²rᵢ` of the Hessian. Near the solution `x*`,
//! `d(x) ≈ −(1 − M)(x − x*)` with `M = −(JᵀJ)⁻¹ Σ rᵢ∇²rᵢ`, so each step
//! shrinks the error only by the factor `M`: about tenfold per step on the
//! gait10dof18musc walk, whose markers sit 36 mm RMS from the model's. The
//! exact (Newton) step is `(1 − M)⁻¹ d`.
//!
//! # How
//!
//! `H ≈ (1 − M)⁻¹` is learnt from the steps taken: after a step `s` from
//! `x` with Gauss–Newton steps `d` at `x` and `d⁺` at `x + s`, the secant
//! condition `H y = s` with `y = d − d⁺` holds along `s`, and the inverse
//! ("good") Broyden update
//!
//! ```text
//! H ← H + (s − H y) sᵀH / (sᵀH y)
//! ```
//!
//! enforces it while changing `H` least. `M` depends on the pose and the
//! residuals, which change little from one frame to the next, so `H` is
//! carried over frames and keeps improving.
//!
//! The correction is used only while it matters: the relative change it
//! makes to the step, `κ = ‖H d − d‖∞ / ‖d‖∞`, is averaged over the
//! recent steps, and below [`KAPPA_MIN`] (residuals small enough that
//! Gauss–Newton is nearly Newton, as on the gait2392 walk, κ ≈ 0.02) the
//! plain step is taken. Nor is a correction that departs from the plain
//! step by more than the step's own size ([`MAX_CHANGE`]). A corrected
//! step that does not lower the goal is undone and `H` forgotten; the
//! caller then takes the plain step.

/// Mean relative correction below which the plain step is taken.
pub const KAPPA_MIN: f64 = 0.04;

/// Weight of the newest step in the running mean of `κ`.
const KAPPA_RATE: f64 = 0.2;

/// A corrected step is taken only when it departs from the plain step `d`
/// by at most this much of `‖d‖∞` in every unknown (so it is at most twice
/// as long, as the chord step's ω is); a larger correction means `H` is off.
pub const MAX_CHANGE: f64 = 1.0;

/// The inverse secant estimate `H` (column-major `n × n`) and the last step.
#[derive(Debug, Clone)]
pub struct Secant {
    n: usize,
    h: Vec<f64>,
    /// Whether `H` has been updated since it was last the identity.
    learnt: bool,
    kappa: f64,
    /// The last step taken and the Gauss–Newton step where it started, for
    /// the next update; `pending` when they are to be used.
    s: Vec<f64>,
    d: Vec<f64>,
    pending: bool,
    hy: Vec<f64>,
    sth: Vec<f64>,
}

impl Secant {
    pub fn new(n: usize) -> Self {
        let mut h =
            Self { n, h: vec![0.0; n * n], learnt: false, kappa: 0.0, s: vec![0.0; n], d: vec![0.0; n], pending: false, hy: vec![0.0; n], sth: vec![0.0; n] };
        h.forget();
        h
    }

    /// Back to the plain step: `H = 1`.
    pub fn forget(&mut self) {
        self.h.fill(0.0);
        for i in 0..self.n {
            self.h[i + i * self.n] = 1.0;
        }
        self.learnt = false;
        self.kappa = 0.0;
        self.pending = false;
    }

    /// Drop the recorded step (the next Gauss–Newton step is not its end).
    pub fn drop_step(&mut self) {
        self.pending = false;
    }

    /// Record that the step `s` was taken from a point whose Gauss–Newton
    /// step was `d`.
    pub fn record_step(&mut self, s: &[f64], d: &[f64]) {
        self.s.copy_from_slice(s);
        self.d.copy_from_slice(d);
        self.pending = true;
    }

    /// The Gauss–Newton step `d_new` at the end of the recorded step:
    /// update `H` with that pair (unless it is degenerate).
    pub fn update(&mut self, d_new: &[f64]) {
        if !std::mem::take(&mut self.pending) {
            return;
        }
        let n = self.n;
        // y = d − d⁺ (into sth as scratch), H y, sᵀ H y.
        for v in 0..n {
            self.sth[v] = self.d[v] - d_new[v];
        }
        mat_vec(&self.h, n, &self.sth, &mut self.hy);
        let denom = dot(&self.s, &self.hy);
        let (ns, nhy) = (dot(&self.s, &self.s).sqrt(), dot(&self.hy, &self.hy).sqrt());
        if !(denom.abs() > 1e-8 * ns * nhy) {
            return;
        }
        // sᵀH (row j: column j of H with s).
        for j in 0..n {
            self.sth[j] = dot(&self.h[j * n..(j + 1) * n], &self.s);
        }
        for v in 0..n {
            self.hy[v] = (self.s[v] - self.hy[v]) / denom;
        }
        for j in 0..n {
            let f = self.sth[j];
            for (hij, u) in self.h[j * n..(j + 1) * n].iter_mut().zip(&self.hy) {
                *hij += u * f;
            }
        }
        if self.h.iter().all(|h| h.is_finite()) {
            self.learnt = true;
        } else {
            self.forget();
        }
    }

    /// The corrected step `H d` (with `d_max = ‖d‖∞ > 0`) into `out`, when
    /// the correction is in use; updates the running mean of `κ`. Returns
    /// whether `out` holds a step to take.
    pub fn correct(&mut self, d: &[f64], d_max: f64, out: &mut [f64]) -> bool {
        if !self.learnt || !(d_max > 0.0) {
            return false;
        }
        mat_vec(&self.h, self.n, d, out);
        let change = out.iter().zip(d).fold(0.0f64, |c, (o, di)| c.max((o - di).abs())) / d_max;
        if !(change <= MAX_CHANGE) {
            return false;
        }
        self.kappa += KAPPA_RATE * (change - self.kappa);
        self.kappa >= KAPPA_MIN
    }
}

/// `out = H x` for the column-major `n × n` `H`.
fn mat_vec(h: &[f64], n: usize, x: &[f64], out: &mut [f64]) {
    out.fill(0.0);
    for (j, &xj) in x.iter().enumerate() {
        for (o, hij) in out.iter_mut().zip(&h[j * n..(j + 1) * n]) {
            *o += hij * xj;
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a linear map `d(x) = −B (x − x*)`, `n` independent steps make
    /// `H = B⁻¹` along them, and the corrected step lands on `x*`.
    #[test]
    fn learns_the_inverse_of_a_linear_step_map() {
        let b = [[1.5, 0.2, -0.1], [0.1, 0.6, 0.05], [-0.05, 0.1, 1.4]];
        let x_star = [0.3, -0.2, 0.5];
        let d_at = |x: &[f64; 3]| -> [f64; 3] {
            let e = [x[0] - x_star[0], x[1] - x_star[1], x[2] - x_star[2]];
            let mut d = [0.0; 3];
            for i in 0..3 {
                d[i] = -(b[i][0] * e[0] + b[i][1] * e[1] + b[i][2] * e[2]);
            }
            d
        };
        let mut sec = Secant::new(3);
        let mut x = [0.0, 0.0, 0.0];
        let mut steps = 0;
        let mut out = [0.0; 3];
        loop {
            let d = d_at(&x);
            sec.update(&d);
            let d_max = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if d_max < 1e-14 {
                break;
            }
            let s = if sec.correct(&d, d_max, &mut out) { out } else { d };
            for k in 0..3 {
                x[k] += s[k];
            }
            sec.record_step(&s, &d);
            steps += 1;
            assert!(steps < 60, "no convergence: x = {x:?}");
        }
        // Broyden's method terminates on a linear map of size n in at most
        // 2n steps (Gay 1979); plain Gauss–Newton steps here contract by
        // only about 0.5 per step and take some 45.
        assert!(steps <= 6, "{steps} steps");
        for k in 0..3 {
            assert!((x[k] - x_star[k]).abs() < 1e-12, "{x:?}");
        }
    }

    #[test]
    fn a_degenerate_pair_leaves_the_identity() {
        let mut sec = Secant::new(2);
        sec.record_step(&[0.0, 0.0], &[1.0, 0.0]);
        sec.update(&[1.0, 0.0]);
        let mut out = [0.0; 2];
        assert!(!sec.correct(&[1.0, 2.0], 2.0, &mut out), "H = 1 is not a correction");
    }
}
