//! Forward dynamics with the model's constraints: the accelerations OpenSim's
//! `realizeAcceleration` gives for the applied forces at a state.
//!
//! # Equations
//!
//! With the mass matrix `M(q)` ([`sinew_id::crba`]) and the bias
//! `b(q, q̇) = ID(q, q̇, 0)` (inverse dynamics with gravity and the applied
//! body loads as external loads: `C q̇ + g − Jᵀ F`),
//!
//! ```text
//! M q̈ = τ − b                      τ: the applied generalised forces
//! ```
//!
//! Locked coordinates (OpenSim's lock is a prescribed constant value) have
//! `q̈ = 0`; the dependent coordinate of a `CoordinateCouplerConstraint`
//! `q_d = s f(q_i)` follows `q̈_d = s (f'(q_i) q̈_i + f''(q_i) q̇_i²)` (the
//! constraint at acceleration level, with the state's speeds). So
//! `q̈ = G z + c` over the free coordinates `z`, and
//!
//! ```text
//! (Gᵀ M G) z = Gᵀ (τ − b − M c)
//! ```
//!
//! solved by Cholesky (LU if the reduced matrix is not positive definite).
//! The constraint forces are then the residual `M q̈ + b − τ` on the
//! constrained coordinates; they are internal to the joints, so the joint
//! reactions from the solved accelerations include them.
//!
//! Reference: Featherstone, *Rigid Body Dynamics Algorithms* (2008), §3.2
//! (constrained dynamics by projection onto the free coordinates), §6.2.

use nalgebra::{DMatrix, DVector};
use sinew_id::InverseDynamics;
use sinew_model::Model;
use sinew_model::velocity::MotionWorkspace;

use crate::AnalyzeError;
use sinew_model::CoordIndex;

/// Reusable forward-dynamics state (one per worker).
#[derive(Debug, Clone)]
pub struct ForwardDynamics {
    mw: MotionWorkspace,
    mass: DMatrix<f64>,
    bias: Vec<f64>,
    zero: Vec<f64>,
    /// Free coordinates (not locked, not coupler-dependent).
    free: Vec<usize>,
    g: DMatrix<f64>,
    c: DVector<f64>,
}

impl ForwardDynamics {
    pub fn new(model: &Model) -> Self {
        let nq = model.nq();
        let free: Vec<usize> = (0..nq).filter(|&k| !model.coordinates()[k].locked && !model.is_dependent(CoordIndex(k))).collect();
        Self {
            mw: MotionWorkspace::new(model),
            mass: DMatrix::zeros(nq, nq),
            bias: vec![0.0; nq],
            zero: vec![0.0; nq],
            g: DMatrix::zeros(nq, free.len()),
            c: DVector::zeros(nq),
            free,
        }
    }

    #[allow(clippy::too_many_arguments)]
    /// `q̈` (written to `qdd`) at `(q, q̇)` with the applied generalised
    /// forces `tau` and the body loads already added to `id` as external
    /// loads (`id`'s kinematics are reset to `(q, q̇, 0)` here). `time_s` is
    /// for messages.
    pub fn accelerations(
        &mut self,
        model: &Model,
        id: &mut InverseDynamics,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
        time_s: f64,
    ) -> Result<(), AnalyzeError> {
        let nq = model.nq();
        id.set_state(model, q, qd, &self.zero)?;
        id.solve(model, &mut self.bias);
        sinew_id::crba::mass_matrix(model, &mut self.mw, q, &mut self.mass)?;
        // q̈ = G z + c.
        self.g.fill(0.0);
        self.c.fill(0.0);
        for (j, &k) in self.free.iter().enumerate() {
            self.g[(k, j)] = 1.0;
        }
        for cpl in model.couplers() {
            let (i, d) = (cpl.independent, cpl.dependent);
            let (_, d1, d2) = cpl.function.eval3(q[i]);
            let (s1, s2) = (cpl.scale_factor * d1, cpl.scale_factor * d2);
            for j in 0..self.free.len() {
                self.g[(d.0, j)] = s1 * self.g[(i.0, j)];
            }
            self.c[d] = s1 * self.c[i] + s2 * qd[i] * qd[i];
        }
        let rhs = DVector::from_iterator(nq, (0..nq).map(|k| tau[k] - self.bias[k])) - &self.mass * &self.c;
        let reduced = self.g.transpose() * &self.mass * &self.g;
        let r = self.g.transpose() * rhs;
        let z = match reduced.clone().cholesky() {
            Some(ch) => ch.solve(&r),
            None => reduced.lu().solve(&r).ok_or(AnalyzeError::Singular { time_s })?,
        };
        let a = &self.g * z + &self.c;
        qdd.copy_from_slice(a.as_slice());
        if qdd.iter().any(|v| !v.is_finite()) {
            return Err(AnalyzeError::Singular { time_s });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Forward dynamics inverts inverse dynamics: ID(q, q̇, FD(q, q̇, τ)) = τ
    /// on a model without constraints (the gait10dof18musc tree).
    #[test]
    fn forward_dynamics_inverts_inverse_dynamics() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/models/gait10dof18musc/gait10dof18musc.osim");
        let model = sinew_io::osim::load(&path).unwrap();
        let nq = model.nq();
        let q: Vec<f64> = (0..nq).map(|k| 0.1 * (k as f64 * 0.7).sin()).collect();
        let qd: Vec<f64> = (0..nq).map(|k| 0.5 * (k as f64 * 1.3).cos()).collect();
        let tau: Vec<f64> = (0..nq).map(|k| 3.0 * (k as f64 * 0.4 + 1.0).sin()).collect();
        let mut id = InverseDynamics::new(&model);
        let mut fd = ForwardDynamics::new(&model);
        let mut qdd = vec![0.0; nq];
        id.clear_loads();
        fd.accelerations(&model, &mut id, &q, &qd, &tau, &mut qdd, 0.0).unwrap();
        let mut back = vec![0.0; nq];
        id.rnea(&model, &q, &qd, &qdd, &mut back).unwrap();
        for k in 0..nq {
            assert!((back[k] - tau[k]).abs() < 1e-9, "{k}: {} vs {}", back[k], tau[k]);
        }
    }
}
