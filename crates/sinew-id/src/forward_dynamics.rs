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
//! [`MultibodySystem`] is such a model as an [`OdeSystem`] for the
//! integrators in [`crate::integrators`].

use nalgebra::{DMatrix, DVector, Vector3};
use sinew_model::velocity::MotionWorkspace;
use sinew_model::{Model, ModelError};

use crate::integrators::OdeSystem;
use crate::{IdError, InverseDynamics};
use sinew_model::BodyIndex;
use sinew_model::CoordIndex;

type Result<T> = std::result::Result<T, IdError>;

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
    pub fn with_prescribed(model: &Model, prescribed: &[CoordIndex]) -> Result<Self> {
        let nq = model.nq();
        let mut mask = vec![false; nq];
        for &c in prescribed {
            if c >= CoordIndex(nq) {
                return Err(IdError::CoordinateIndex { index: c.0, model: model.name().to_string(), n_coordinates: nq });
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
        crate::crba::mass_matrix(model, &mut self.mw, q, &mut self.mass)?;
        for (i, &ci) in self.free.iter().enumerate() {
            self.rhs[i] = tau[ci] - self.bias[ci];
            for (j, &cj) in self.free.iter().enumerate() {
                self.mff[(i, j)] = self.mass[(ci, cj)];
            }
        }
        let chol = self.mff.clone().cholesky().ok_or_else(|| IdError::SingularMassMatrix {
            model: model.name().to_string(),
            coordinates: self.free.iter().map(|&c| model.coordinates()[c].name.clone()).collect(),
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
    crate::crba::mass_matrix(model, &mut mw, q, &mut m)?;
    if qd.len() != model.nq() {
        return Err(ModelError::WrongQLength { expected: model.nq(), got: qd.len() }.into());
    }
    let v = DVector::from_column_slice(qd);
    let ke = 0.5 * (v.transpose() * &m * &v)[(0, 0)];
    let pe: f64 = model.bodies().iter().enumerate().skip(1).map(|(b, body)| -body.mass_kg * gravity.dot(&mw.point(BodyIndex(b), &body.mass_center_m))).sum();
    Ok((ke, pe))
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
    type Error = IdError;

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

    #[test]
    fn elliptic_k_values() {
        // K(0) = π/2; K(1/√2) = Γ(1/4)² / (4 √π) = 1.854074677301372 (A&S Table 17.1).
        assert!((elliptic_k(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((elliptic_k(std::f64::consts::FRAC_1_SQRT_2) - 1.854_074_677_301_372).abs() < 1e-14);
    }
}
