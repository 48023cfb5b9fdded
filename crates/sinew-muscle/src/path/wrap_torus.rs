//! Wrapping through a torus (OpenSim `WrapTorus`, after SIMM).
//!
//! The torus lies in the wrap frame's xy plane, centred on the origin: its
//! centre circle has radius `R = outer_radius` and its tube radius is
//! `ρ = inner_radius`. OpenSim does not wrap over the torus surface itself;
//! for a segment `p₁ → p₂` (wrap frame) it
//!
//! 1. finds a point `c` of the centre circle near the segment's line: from
//!    each end `pᵢ` it solves `g(u) = 0` along the unit direction `n̂`
//!    towards the other end, where for the foot `a = pᵢ + u n̂` at distance
//!    `ρ` from the z axis OpenSim's `calcCircleResids` writes
//!    `g = d/du (|a|² − 4Rρ)` — twice the `−2Rρ` term of the squared
//!    distance to the circle, so its roots are the feet nearest the circle
//!    of radius 2R, not R (reproduced as written) — with MINPACK's `lmdif`
//!    (start `u = 0`, `ftol = xtol = 1e-4`, step factor 0.2, at most 500
//!    evaluations — [`super::lmdif`], so the stopping point is OpenSim's),
//!    and keeps the foot `aᵢ` whose distance to the circle of radius R,
//!    `√(|aᵢ|² + R² − 2R √(aᵢₓ² + aᵢᵧ²))`, is smaller; with a quadrant
//!    (`±x`, `±y`, `±z`) only a foot on that side counts, and no foot there
//!    means no wrap. `c` is the foot's projection onto the circle;
//! 2. wraps the segment over a cylinder of radius `ρ` and length 10 000 m
//!    whose axis is the circle's tangent at `c`, with the `+x` quadrant
//!    pointing from `c` to the torus centre ([`super::wrap_cylinder`]): the
//!    path runs through the hole of the torus and hugs its inner side.
//!    Cylinder frame: x = −ĉ, y = −ẑ, z = x × y, origin `c`.
//!
//! Every successful cylinder wrap is reported as `Wrapped` (never
//! `Mandatory`), so the path keeps the segment whose wrap lengthens it
//! least. When the cylinder does not wrap, OpenSim still reports `Wrapped`
//! but with undefined (NaN) tangent points, which the path then never
//! chooses; that is reproduced (the code also feeds the multi-wrap
//! ordering rule of [`super`]).
//!
//! Reference: OpenSim 4.6 `WrapTorus::wrapLine`, `findClosestPoint`,
//! `calcCircleResids` (opensim-core, Apache-2.0); the behaviour is
//! reproduced, the code is Sinew's own.

use nalgebra::Vector3;

use super::lmdif::{LmdifOptions, lmdif};
use super::wrap::{Quadrant, WrapCode, WrapLine, dsign, unit_or_zero};
use super::wrap_cylinder;

/// Length of the cylinder OpenSim wraps over (`CYL_LENGTH`), m.
const CYLINDER_LENGTH_M: f64 = 10000.0;

const LMDIF: LmdifOptions = LmdifOptions { ftol: 1e-4, xtol: 1e-4, gtol: 0.0, maxfev: 500, factor: 0.2 };

/// `|p₂ − p₁|` written out as OpenSim does.
fn distance(p1: &Vector3<f64>, p2: &Vector3<f64>) -> f64 {
    ((p2[0] - p1[0]) * (p2[0] - p1[0]) + (p2[1] - p1[1]) * (p2[1] - p1[1]) + (p2[2] - p1[2]) * (p2[2] - p1[2])).sqrt()
}

/// `calcCircleResids`: the derivative with respect to `u` of the squared
/// distance from `p₁ + u n̂` to the circle of radius `r` in the z = 0 plane
/// (`n̂` towards `p₂`).
fn circle_residual(p1: &Vector3<f64>, p2: &Vector3<f64>, r: f64, u: f64) -> f64 {
    let mag = distance(p1, p2);
    let nx = (p2[0] - p1[0]) / mag;
    let ny = (p2[1] - p1[1]) / mag;
    let nz = (p2[2] - p1[2]) / mag;
    let c2 = 2.0 * (p1[0] * nx + p1[1] * ny + p1[2] * nz);
    let c3 = p1[0] * nx + p1[1] * ny;
    let c4 = nx * nx + ny * ny;
    let c5 = p1[0] * p1[0] + p1[1] * p1[1];
    c2 + 2.0 * u - 2.0 * r * (2.0 * c4 * u + 2.0 * c3) / (u * u * c4 + 2.0 * c3 * u + c5).sqrt()
}

/// The foot on the line from `from` towards `to` where OpenSim's `lmdif`
/// stops, and its distance to the circle.
fn foot(from: &Vector3<f64>, to: &Vector3<f64>, r: f64, mag: f64) -> (Vector3<f64>, f64) {
    let mut q = [0.0];
    lmdif(|x, f| f[0] = circle_residual(from, to, r, x[0]), 1, &mut q, LMDIF);
    let u = q[0];
    let n = Vector3::new((to[0] - from[0]) / mag, (to[1] - from[1]) / mag, (to[2] - from[2]) / mag);
    let a = Vector3::new(from[0] + u * n[0], from[1] + u * n[1], from[2] + u * n[2]);
    let (x, y, z) = (a[0], a[1], a[2]);
    let d = (x * x + y * y + z * z + r * r - 2.0 * r * (x * x + y * y).sqrt()).sqrt();
    (a, d)
}

/// `findClosestPoint`: OpenSim's point of the centre circle (radius `r`)
/// for the line `p₁ p₂` (see the module docs), or `None` when the quadrant
/// excludes both feet.
pub(crate) fn closest_point(r: f64, p1: &Vector3<f64>, p2: &Vector3<f64>, quadrant: Quadrant) -> Option<Vector3<f64>> {
    let mag = distance(p1, p2);
    let (a1, d1) = foot(p1, p2, r, mag);
    let (a2, d2) = foot(p2, p1, r, mag);
    let better_first = if quadrant.constrained() {
        let (s, ax) = (quadrant.sign, quadrant.axis);
        match (dsign(a1[ax]) == s, dsign(a2[ax]) == s) {
            (true, true) => d1 < d2,
            (true, false) => true,
            (false, true) => false,
            (false, false) => return None,
        }
    } else {
        d1 < d2
    };
    let a = if better_first { a1 } else { a2 };
    let m = (a[0] * a[0] + a[1] * a[1]).sqrt();
    Some(Vector3::new(a[0] * r / m, a[1] * r / m, 0.0))
}

/// Wrap `p₁ → p₂` (torus frame) through a torus with tube radius
/// `inner_radius` and centre-circle radius `outer_radius`.
pub(crate) fn wrap_line(p1: &Vector3<f64>, p2: &Vector3<f64>, inner_radius: f64, outer_radius: f64, quadrant: Quadrant, single_wrap: bool) -> WrapLine {
    let Some(c) = closest_point(outer_radius, p1, p2, quadrant) else {
        return WrapLine::none(WrapCode::NoWrap);
    };
    let c = -c;
    let x = unit_or_zero(&c);
    let y = Vector3::new(0.0, 0.0, -1.0);
    let z = x.cross(&y);
    // Rows x, y, z: torus coordinates → cylinder coordinates.
    let rot = |v: &Vector3<f64>| Vector3::new(x.dot(v), y.dot(v), z.dot(v));
    let origin = rot(&c);
    let to_cyl = |v: &Vector3<f64>| rot(v) + origin;
    let back = |v: &Vector3<f64>| {
        let w = v - origin;
        x * w[0] + y * w[1] + z * w[2]
    };
    let cyl_quadrant = Quadrant { axis: 0, sign: 1 };
    let line = wrap_cylinder::wrap_line(&to_cyl(p1), &to_cyl(p2), inner_radius, CYLINDER_LENGTH_M, cyl_quadrant, single_wrap);
    match line.code {
        WrapCode::Wrapped | WrapCode::Mandatory => WrapLine { code: WrapCode::Wrapped, r1: back(&line.r1), r2: back(&line.r2), length: line.length },
        WrapCode::NoWrap | WrapCode::InsideRadius => {
            let nan = Vector3::repeat(f64::NAN);
            WrapLine { code: WrapCode::Wrapped, r1: nan, r2: nan, length: 0.0 }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_of_a_line_through_the_hole() {
        // A vertical line at x = 0.05 through a torus of centre radius 0.08:
        // the nearest circle point is (0.08, 0, 0).
        let p1 = Vector3::new(0.05, 0.0, 0.2);
        let p2 = Vector3::new(0.05, 0.0, -0.2);
        let c = closest_point(0.08, &p1, &p2, Quadrant::ALL).unwrap();
        assert!((c - Vector3::new(0.08, 0.0, 0.0)).norm() < 1e-12, "{c:?}");
        // A skew line: the point found lies on the circle, in the direction
        // of a stationary foot of OpenSim's residual on the line (a root of
        // `circle_residual`, found here by a fine scan; lmdif stops within
        // its 1e-4 tolerance of one).
        let p1 = Vector3::new(0.02, -0.1, 0.15);
        let p2 = Vector3::new(0.03, 0.1, -0.12);
        let c = closest_point(0.08, &p1, &p2, Quadrant::ALL).unwrap();
        assert!((c.norm() - 0.08).abs() < 1e-15 && c.z == 0.0);
        let n = (p2 - p1).normalize();
        let mut best_angle = f64::INFINITY;
        let mut last = circle_residual(&p1, &p2, 0.08, -1.0);
        for k in 1..=200_000 {
            let u = -1.0 + k as f64 * 1e-5;
            let g = circle_residual(&p1, &p2, 0.08, u);
            if g.signum() != last.signum() {
                let a = p1 + n * u;
                best_angle = best_angle.min((a.y.atan2(a.x) - c.y.atan2(c.x)).abs());
            }
            last = g;
        }
        assert!(best_angle < 1e-3, "{best_angle}");
    }

    #[test]
    fn residual_is_the_derivative_opensim_writes() {
        // calcCircleResids is d/du of |a|² − 4Rρ (ρ = distance of the foot
        // a(u) from the z axis): twice the −2Rρ term of the squared
        // distance to the circle, so its roots are the feet nearest the
        // circle of radius 2R. Reproduced as written.
        let (p1, p2, r) = (Vector3::new(0.02, -0.1, 0.15), Vector3::new(0.03, 0.1, -0.12), 0.08);
        let n = (p2 - p1).normalize();
        let f = |u: f64| {
            let a = p1 + n * u;
            a.norm_squared() - 4.0 * r * (a.x * a.x + a.y * a.y).sqrt()
        };
        for k in 0..20 {
            let u = -0.5 + 0.05 * k as f64;
            let h = 1e-6;
            let fd = (f(u + h) - f(u - h)) / (2.0 * h);
            assert!((circle_residual(&p1, &p2, r, u) - fd).abs() < 1e-8, "u = {u}");
        }
    }

    #[test]
    fn quadrant_excludes_feet_on_the_other_side() {
        let p1 = Vector3::new(0.05, 0.0, 0.2);
        let p2 = Vector3::new(0.05, 0.0, -0.2);
        assert!(closest_point(0.08, &p1, &p2, Quadrant { axis: 0, sign: -1 }).is_none());
        assert!(closest_point(0.08, &p1, &p2, Quadrant { axis: 0, sign: 1 }).is_some());
    }

    #[test]
    fn a_path_through_the_hole_hugs_the_inner_side() {
        // Torus: centre radius 0.08, tube 0.03; a path from above to below
        // through the hole, offset towards +x so it presses on the tube at
        // (0.05, 0, 0).
        let p1 = Vector3::new(0.07, 0.0, 0.2);
        let p2 = Vector3::new(0.07, 0.0, -0.2);
        let w = wrap_line(&p1, &p2, 0.03, 0.08, Quadrant::ALL, true);
        assert_eq!(w.code, WrapCode::Wrapped);
        for r in [w.r1, w.r2] {
            // On the tube: distance 0.03 from the circle point (0.08, 0, 0).
            assert!(((r - Vector3::new(0.08, 0.0, 0.0)).norm() - 0.03).abs() < 1e-12, "{r:?}");
            assert!(r.x < 0.08);
        }
        assert!(w.r1.z > 0.0 && w.r2.z < 0.0);
        // Straight line from p1 to r1 is tangent to the tube circle.
        let c = Vector3::new(0.08, 0.0, 0.0);
        assert!((p1 - w.r1).dot(&(w.r1 - c)).abs() < 1e-12);
        let total = (p1 - w.r1).norm() + w.length + (w.r2 - p2).norm();
        assert!(total > 0.4);
        // A path that stays clear of the tube: the cylinder does not wrap;
        // OpenSim's "wrapped with undefined tangent points".
        let w = wrap_line(&Vector3::new(0.01, 0.0, 0.2), &Vector3::new(0.01, 0.0, -0.2), 0.03, 0.08, Quadrant::ALL, true);
        assert_eq!(w.code, WrapCode::Wrapped);
        assert!(w.r1.x.is_nan());
    }
}
