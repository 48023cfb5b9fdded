//! Composite-rigid-body algorithm: the joint-space mass matrix `M(q)`, and
//! the bias forces `b(q, q̇) = C(q, q̇) q̇ + g(q)` so that
//! `τ = M(q) q̈ + b(q, q̇)` (building blocks for forward dynamics).
//!
//! # Equations
//!
//! Each subtree rooted at body `B` is lumped into a composite rigid body,
//! described about the ground origin `O` in ground axes by its mass `m`,
//! first moment `h = Σ mᵢ cᵢ` and inertia `I_O = Σ (R Iᵢ Rᵀ + mᵢ(|cᵢ|² 1 − cᵢ cᵢᵀ))`.
//! A joint column `k` of the joint above `B` moves the subtree with angular
//! velocity `wₖ` and velocity `vₖ − wₖ × o_M` of the body point at `O`; the
//! momentum it creates is
//!
//! ```text
//! pₖ = m v_O + wₖ × h,      Lₖ = I_O wₖ + h × v_O
//! ```
//!
//! and `M[l, k] = w_l · Lₖ + v_{O,l} · pₖ` for every column `l` of the joints
//! from the root to `B` (Featherstone 2008, §6.2; Walker & Orin 1982).
//!
//! Like OpenSim's ID, `M` is indexed by every coordinate; coupler
//! constraints are not applied.

use nalgebra::{DMatrix, Matrix3, Vector3};
use sinew_model::velocity::MotionWorkspace;
use sinew_model::{Model, ModelError};

use crate::rnea::InverseDynamics;

/// `M(q)` (nq × nq, kg·m², kg·m or kg per coordinate pair) into `mass`.
/// The workspace is updated to the poses at `q`.
pub fn mass_matrix(model: &Model, mw: &mut MotionWorkspace, q: &[f64], mass: &mut DMatrix<f64>) -> Result<(), ModelError> {
    mw.update_positions(model, q)?;
    let nb = model.bodies().len();
    let nq = model.nq();
    if mass.nrows() != nq || mass.ncols() != nq {
        *mass = DMatrix::zeros(nq, nq);
    } else {
        mass.fill(0.0);
    }
    let mut cm = vec![0.0; nb];
    let mut ch = vec![Vector3::zeros(); nb];
    let mut ci = vec![Matrix3::zeros(); nb];
    for (b, body) in model.bodies().iter().enumerate().skip(1) {
        let r = mw.rot[b];
        let c = mw.pos[b] + r * body.mass_center_m;
        let m = body.mass_kg;
        cm[b] = m;
        ch[b] = c * m;
        ci[b] = r * body.inertia_com * r.transpose() + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
    }
    for (ji, joint) in model.joints().iter().enumerate().rev() {
        let b = joint.child;
        let (m, h, i_o) = (cm[b], ch[b], ci[b]);
        for ck in &mw.columns[ji] {
            let v_o = ck.v - ck.w.cross(&mw.o_m[ji]);
            let p = v_o * m + ck.w.cross(&h);
            let l = i_o * ck.w + h.cross(&v_o);
            for &ai in model.support(b) {
                for cl in &mw.columns[ai] {
                    let vl = cl.v - cl.w.cross(&mw.o_m[ai]);
                    let val = cl.w.dot(&l) + vl.dot(&p);
                    mass[(cl.coord.0, ck.coord.0)] += val;
                    if ai != ji {
                        mass[(ck.coord.0, cl.coord.0)] += val;
                    }
                }
            }
        }
        let pb = joint.parent;
        cm[pb] += m;
        ch[pb] += h;
        ci[pb] += i_o;
    }
    Ok(())
}

/// Bias forces `b(q, q̇) = C(q, q̇) q̇ + g(q)` (with the solver's gravity, no
/// external loads): inverse dynamics at `q̈ = 0`.
pub fn bias_forces(model: &Model, id: &mut InverseDynamics, q: &[f64], qd: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
    let zero = vec![0.0; model.nq()];
    id.rnea(model, q, qd, &zero, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn double_pendulum_mass_matrix_is_closed_form() {
        let (m1, m2, l1, l2, i1, i2) = (2.0, 1.5, 0.7, 0.5, 0.01, 0.02);
        let model = crate::rnea::tests_support::double_pendulum(m1, m2, l1, l2, [i1, i2]);
        let mut mw = MotionWorkspace::new(&model);
        let mut m = DMatrix::zeros(2, 2);
        let q = [0.4, -1.2];
        mass_matrix(&model, &mut mw, &q, &mut m).unwrap();
        let c2 = q[1].cos();
        let m11 = i1 + i2 + m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2);
        let m12 = i2 + m2 * (l2 * l2 + l1 * l2 * c2);
        let m22 = i2 + m2 * l2 * l2;
        assert!((m[(0, 0)] - m11).abs() < 1e-12);
        assert!((m[(0, 1)] - m12).abs() < 1e-12 && (m[(1, 0)] - m12).abs() < 1e-12);
        assert!((m[(1, 1)] - m22).abs() < 1e-12);
    }
}
