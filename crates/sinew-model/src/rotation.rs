//! Body-fixed X-Y-Z angles of a rotation matrix (the inverse of
//! `R = R_x(θ₁) R_y(θ₂) R_z(θ₃)`), as Simbody's
//! `Rotation::convertRotationToBodyFixedXYZ` computes them: OpenSim reports
//! body orientations (`BodyKinematics`) and bushing deflections this way.
//!
//! ```text
//! θ₂ = atan2(R₀₂, √((R₀₀² + R₀₁² + R₁₂² + R₂₂²)/2))
//! θ₁ = atan2(−R₁₂, R₂₂),   θ₃ = atan2(−R₀₁, R₀₀)          (cos θ₂ ≠ 0)
//! ```
//!
//! At the singularity (`cos θ₂ ≈ 0`) only `θ₁ ± θ₃` is defined; Simbody puts
//! it all in `θ₁`, and so does this.

use nalgebra::{Matrix3, Vector3};

/// `(θ₁, θ₂, θ₃)` with `R = R_x(θ₁) R_y(θ₂) R_z(θ₃)`, rad.
pub fn body_fixed_xyz_angles(r: &Matrix3<f64>) -> Vector3<f64> {
    let sq = |x: f64| x * x;
    let rsum = ((sq(r[(0, 0)]) + sq(r[(0, 1)]) + sq(r[(1, 2)]) + sq(r[(2, 2)])) / 2.0).sqrt();
    let t2 = r[(0, 2)].atan2(rsum);
    let (t1, t3) = if rsum > 4.0 * f64::EPSILON {
        ((-r[(1, 2)]).atan2(r[(2, 2)]), (-r[(0, 1)]).atan2(r[(0, 0)]))
    } else if r[(0, 2)] > 0.0 {
        ((r[(1, 0)] + r[(2, 1)]).atan2(r[(1, 1)] - r[(2, 0)]), 0.0)
    } else {
        ((r[(2, 1)] - r[(1, 0)]).atan2(r[(1, 1)] + r[(2, 0)]), 0.0)
    };
    Vector3::new(t1, t2, t3)
}

/// Simbody's `calcNForBodyXYZInBodyFrame`: `N(θ)` with `θ̇ = N ω_M` for
/// body-fixed X-Y-Z angles, `ω_M` the angular velocity in the rotated frame.
pub fn body_xyz_rate_matrix(theta: &Vector3<f64>) -> Matrix3<f64> {
    let (s1, c1) = theta.y.sin_cos();
    let (s2, c2) = theta.z.sin_cos();
    let ooc1 = 1.0 / c1;
    let (s2oc1, c2oc1) = (s2 * ooc1, c2 * ooc1);
    Matrix3::new(c2oc1, -s2oc1, 0.0, s2, c2, 0.0, -s1 * c2oc1, s1 * s2oc1, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    fn xyz(a: &Vector3<f64>) -> Matrix3<f64> {
        (Rotation3::from_axis_angle(&Vector3::x_axis(), a.x)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), a.y)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), a.z))
        .into_inner()
    }

    #[test]
    fn angles_round_trip_and_rates_invert_the_angular_velocity() {
        for a in [Vector3::new(0.3, -0.7, 2.1), Vector3::new(-2.9, 1.2, -0.4), Vector3::new(0.0, 0.0, 0.0)] {
            let got = body_fixed_xyz_angles(&xyz(&a));
            assert!((got - a).norm() < 1e-14, "{a:?} -> {got:?}");
            // ω_M for unit rates, from finite differences of R: ω̃ = Rᵀ Ṙ.
            let h = 1e-6;
            let rates = Vector3::new(0.4, -1.1, 0.7);
            let rdot = (xyz(&(a + rates * h)) - xyz(&(a - rates * h))) / (2.0 * h);
            let w = xyz(&a).transpose() * rdot;
            let w_m = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            assert!((body_xyz_rate_matrix(&a) * w_m - rates).norm() < 1e-8);
        }
        // Gimbal lock: θ₁ + θ₃ is kept in θ₁.
        let r = xyz(&Vector3::new(0.3, std::f64::consts::FRAC_PI_2, 0.2));
        let got = body_fixed_xyz_angles(&r);
        assert!((xyz(&got) - r).norm() < 1e-7);
    }
}
