//! Scaling a body's mass and inertia with its length factors, as OpenSim
//! 4.6's `Body::scaleInertialProperties(scaleFactors, scaleMass)`
//! (opensim-core `OpenSim/Simulation/SimbodyEngine/Body.cpp`).
//!
//! With factors `s = (sx, sy, sz)` and `μ = |sx sy sz|` (the mass factor
//! when the mass scales with volume):
//!
//! * mass `m ≤ ε` (machine epsilon): the inertia becomes zero;
//! * equal factors (`isNumericallyEqual`, relative tolerance ≈ 2e-14): every
//!   element scales by `sx²` (and by `μ` first when the mass scales);
//! * unequal factors: the body is taken as a uniform cylinder whose axis is
//!   the direction of the smallest diagonal moment `I_aa`; its radius and
//!   length are recovered from `I_aa = m r²/2` and
//!   `I_oo = m (L²/12 + r²/4)` (with the unscaled mass, `o` the first other
//!   axis), `L` is scaled by `s_a`, `r²` by the product of the other two
//!   factors, and the diagonal recomputed with the (possibly scaled) mass;
//!   each product of inertia `I_ij` scales by `s_i s_j` (and `μ`).
//!
//! The mass scales by `μ` only when `scale_mass` is set (OpenSim's
//! `preserve_mass_distribution = false`).

use nalgebra::{Matrix3, Vector3};

/// `SimTK::isNumericallyEqual(a, b)` with the default tolerance
/// `SignificantReal = ε^(7/8)`, relative to `max(|a|, |b|, 1)`.
fn numerically_equal(a: f64, b: f64) -> bool {
    if a == b {
        return true;
    }
    let tol = f64::EPSILON.powf(7.0 / 8.0);
    let scale = a.abs().max(b.abs()).max(1.0);
    (a - b).abs() <= scale * tol
}

/// Scaled `(mass, inertia about the centre of mass)` (module docs).
pub fn scale_inertial_properties(
    mass_kg: f64,
    inertia: &Matrix3<f64>,
    s: &Vector3<f64>,
    scale_mass: bool,
) -> (f64, Matrix3<f64>) {
    let unscaled_mass = mass_kg;
    let mass_factor = (s[0] * s[1] * s[2]).abs();
    let mass = if scale_mass { mass_kg * mass_factor } else { mass_kg };
    let mut i = *inertia;
    if mass <= f64::EPSILON {
        i *= 0.0;
    } else if numerically_equal(s[0], s[1]) && numerically_equal(s[1], s[2]) {
        if scale_mass {
            i *= mass_factor;
        }
        i *= s[0] * s[0];
    } else {
        let axis = if i[(0, 0)] <= i[(1, 1)] {
            if i[(0, 0)] <= i[(2, 2)] { 0 } else { 2 }
        } else if i[(1, 1)] <= i[(2, 2)] {
            1
        } else {
            2
        };
        let term = 2.0 * i[(axis, axis)] / unscaled_mass;
        let radius = if term < 0.0 { 0.0 } else { term.sqrt() };
        let oa = if axis == 0 { 1 } else { 0 };
        let term = 12.0 * (i[(oa, oa)] - 0.25 * unscaled_mass * radius * radius) / unscaled_mass;
        let mut length = if term < 0.0 { 0.0 } else { term.sqrt() };
        length *= s[axis];
        // r² scaled by the two factors across the cylinder's axis.
        let r2 = match axis {
            0 => radius * s[1] * radius * s[2],
            1 => radius * s[0] * radius * s[2],
            _ => radius * s[0] * radius * s[1],
        };
        for k in 0..3 {
            i[(k, k)] = if k == axis { 0.5 * mass * r2 } else { mass * ((length * length / 12.0) + 0.25 * r2) };
        }
        for (r, c) in [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)] {
            i[(r, c)] *= s[r] * s[c];
            if scale_mass {
                i[(r, c)] *= mass_factor;
            }
        }
    }
    // SimTK::Inertia(Mat33) keeps the symmetric matrix; ours is symmetric
    // by construction (s_i s_j = s_j s_i exactly).
    (mass, i)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_scales_by_square() {
        let i = Matrix3::new(0.1, 0.01, 0.0, 0.01, 0.2, 0.0, 0.0, 0.0, 0.3);
        let (m, j) = scale_inertial_properties(2.0, &i, &Vector3::repeat(1.1), false);
        assert_eq!(m, 2.0);
        assert!((j - i * 1.21).norm() < 1e-16);
        let (m, j) = scale_inertial_properties(2.0, &i, &Vector3::repeat(1.1), true);
        assert!((m - 2.0 * 1.1f64.powi(3)).abs() < 1e-15);
        assert!((j - i * 1.1f64.powi(5)).norm() < 1e-15);
    }

    #[test]
    fn cylinder_rule_recovers_a_cylinder() {
        // A solid cylinder along y: m = 3, r = 0.05, L = 0.4.
        let (m, r, l): (f64, f64, f64) = (3.0, 0.05, 0.4);
        let side = m * (l * l / 12.0 + r * r / 4.0);
        let i = Matrix3::from_diagonal(&Vector3::new(side, 0.5 * m * r * r, side));
        let s = Vector3::new(1.2, 1.5, 1.2);
        let (m2, j) = scale_inertial_properties(m, &i, &s, false);
        assert_eq!(m2, m);
        // The same cylinder with r·1.2 and L·1.5 (closed form).
        let (r2, l2) = (r * 1.2, l * 1.5);
        let side2 = m * (l2 * l2 / 12.0 + r2 * r2 / 4.0);
        assert!((j[(0, 0)] - side2).abs() < 1e-15);
        assert!((j[(1, 1)] - 0.5 * m * r2 * r2).abs() < 1e-15);
        assert!((j[(2, 2)] - side2).abs() < 1e-15);
    }

    #[test]
    fn massless_body_has_no_inertia() {
        let (_, j) = scale_inertial_properties(0.0, &Matrix3::identity(), &Vector3::new(1.0, 2.0, 3.0), false);
        assert_eq!(j, Matrix3::zeros());
    }
}
