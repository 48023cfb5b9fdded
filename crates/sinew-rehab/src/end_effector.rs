//! End-effector mechanism: traction at the hand.
//!
//! **Hand force.** A force `F` (ground frame, N) applied at a hand point
//! `p(q)` does virtual work `F · δp = (Jᵀ F) · δq`, `J = ∂p/∂q` (3 × n, folded
//! onto the independent coordinates). The force that best supplies the arm's
//! demand `τ̃` is the least-squares solution
//!
//! ```text
//! F = argmin ‖Jᵀ F − τ̃‖²  =  (J Jᵀ)⁻¹ J τ̃        (pseudo-inverse if J Jᵀ is singular)
//! ```
//!
//! The joints then carry `τ_F = Jᵀ F`; the remainder `τ̃ − Jᵀ F` (e.g. the
//! wrist and axial rotation, which a point force at the wrist cannot turn) is
//! left to the passive joint structures.
//!
//! **Working plane.** A planar linkage (the mechanism of Han, Feng & Zhu,
//! whose mobility is counted with the planar formula F = 3n − 2P_L − P_H)
//! moves its end in one plane. The plane set up for an exercise is the
//! total-least-squares plane of the hand path: through the mean point `p̄`,
//! normal `n` = the eigenvector of the smallest eigenvalue of
//! `C = Σ (pᵢ − p̄)(pᵢ − p̄)ᵀ`. The mechanism's end is the projection
//! `pᵢ − ((pᵢ − p̄)·n) n`, so the out-of-plane motion of the hand is what the
//! device cannot reproduce.

use nalgebra::{Matrix3, Matrix3xX, SymmetricEigen, Vector3};
use sinew_model::CoordIndex;

/// Damped least-squares hand force for a demand `tau` (one value per entry
/// of `cols`, N·m) over columns `cols` of the folded hand Jacobian `jac`
/// (3 × nq, m/rad), damping `lambda_m` (m). Returns `F` in ground, N.
pub fn hand_force(jac: &Matrix3xX<f64>, cols: &[CoordIndex], tau: &[f64], lambda_m: f64) -> Vector3<f64> {
    // J Jᵀ + λ² I and J τ̃ summed over the chosen columns.
    let mut a = Matrix3::identity() * (lambda_m * lambda_m);
    let mut b = Vector3::zeros();
    for (&c, &t) in cols.iter().zip(tau) {
        let jc = jac.column(c.0);
        a += jc * jc.transpose();
        b += jc * t;
    }
    match a.try_inverse() {
        Some(inv) => inv * b,
        None => a.pseudo_inverse(1e-12).map(|p| p * b).unwrap_or_else(|_| Vector3::zeros()),
    }
}

/// A plane through `origin_m` with unit normal `normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkingPlane {
    pub origin_m: Vector3<f64>,
    pub normal: Vector3<f64>,
}

impl WorkingPlane {
    /// Total-least-squares plane of `points` (at least one point; with fewer
    /// than three distinct points the normal is an arbitrary one of the
    /// smallest-variance directions).
    pub fn fit(points: &[Vector3<f64>]) -> Option<Self> {
        if points.is_empty() {
            return None;
        }
        let n = points.len() as f64;
        let mean = points.iter().fold(Vector3::zeros(), |a, p| a + p) / n;
        let c = points.iter().fold(Matrix3::zeros(), |a, p| {
            let d = p - mean;
            a + d * d.transpose()
        });
        let eig = SymmetricEigen::new(c);
        let k = eig.eigenvalues.imin();
        let normal = eig.eigenvectors.column(k).into_owned().normalize();
        Some(Self { origin_m: mean, normal })
    }

    /// Signed distance of `p` from the plane, m.
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        (p - self.origin_m).dot(&self.normal)
    }

    /// Orthogonal projection of `p` onto the plane.
    pub fn project(&self, p: &Vector3<f64>) -> Vector3<f64> {
        p - self.normal * self.distance(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The damped solution minimises ‖Jᵀ F − τ‖² + λ²‖F‖² (no perturbation
    /// lowers it), and near a singular J it asks for far less force than
    /// plain least squares while leaving a well-conditioned demand alone.
    #[test]
    fn damped_hand_force_minimises_its_objective() {
        // Columns: two nearly parallel (straight elbow) and one independent;
        // z is reachable only through the 2 mm/rad of the second column.
        let jac = Matrix3xX::from_columns(&[Vector3::new(0.0, 0.6, 0.0), Vector3::new(0.0, 0.3, 0.002), Vector3::new(0.4, 0.0, 0.0)]);
        let cols = [CoordIndex(0), CoordIndex(1), CoordIndex(2)];
        let tau = [6.0, 2.5, -2.0];
        let lam = 0.01;
        let cost = |f: &Vector3<f64>| cols.iter().zip(&tau).map(|(&c, t)| (jac.column(c.0).dot(f) - t).powi(2)).sum::<f64>() + lam * lam * f.norm_squared();
        let f = hand_force(&jac, &cols, &tau, lam);
        let c0 = cost(&f);
        for d in [Vector3::x(), Vector3::y(), Vector3::z(), Vector3::new(1.0, -1.0, 0.5)] {
            for h in [1e-3, -1e-3, 1.0, -1.0] {
                assert!(cost(&(f + d * h)) >= c0 - 1e-12);
            }
        }
        let plain = hand_force(&jac, &cols, &tau, 0.0);
        assert!(plain.norm() > 5.0 * f.norm(), "plain {plain} vs damped {f}");
        // A demand that is exactly a well-conditioned hand force is met to λ²/σ².
        let f0 = Vector3::new(3.0, 10.0, 0.0);
        let t0: Vec<f64> = cols.iter().map(|&c| jac.column(c.0).dot(&f0)).collect();
        let fd = hand_force(&jac, &cols, &t0, lam);
        assert!((fd.y - f0.y).abs() / f0.y < 1e-3 && (fd.x - f0.x).abs() / f0.x < 1e-3, "{fd}");
    }

    /// Points on a tilted plane plus known offsets along its normal: the fit
    /// recovers the normal and the projection removes exactly the offsets.
    #[test]
    fn plane_fit_recovers_a_tilted_plane() {
        let n0 = Vector3::new(0.2, -0.5, 0.84).normalize();
        let u = n0.cross(&Vector3::x()).normalize();
        let v = n0.cross(&u);
        let c = Vector3::new(0.1, 0.3, -0.2);
        let pts: Vec<Vector3<f64>> = (0..50)
            .map(|i| {
                let t = i as f64 * 0.13;
                c + u * (0.3 * t.cos()) + v * (0.2 * t.sin())
            })
            .collect();
        let p = WorkingPlane::fit(&pts).unwrap();
        assert!(p.normal.dot(&n0).abs() > 1.0 - 1e-12);
        for q in &pts {
            assert!(p.distance(q).abs() < 1e-12);
            let off = q + n0 * 0.004;
            assert!((p.distance(&off).abs() - 0.004).abs() < 1e-12);
            assert!((p.project(&off) - q).norm() < 1e-12);
        }
    }
}
