//! Wrapping over a cylinder (OpenSim `WrapCylinder`, after SIMM).
//!
//! The cylinder has radius `R`, its axis is the frame's z axis and it is
//! `length` long, centred on the origin. For a segment `p₁ → p₂` (wrap frame):
//!
//! 1. No wrap if an end point is within `R` of the axis (`InsideRadius`).
//!    Unconstrained (`quadrant = all`): wrap only if the segment passes
//!    within `R` of the axis piece `z ∈ [−length/2, length/2]` at an interior
//!    point of the segment (`Mandatory`).
//! 2. Preliminary tangent points: in the plane ⊥ axis through each end point,
//!    the two tangents from `pᵢ` to the circle of radius `R`; the pair is
//!    chosen by the quadrant rules (which may also decide a "far side" or
//!    "long" wrap) or, unconstrained, as the most nearly parallel radial
//!    directions.
//! 3. The tangent points slide along the axis to the plane through `p₁`,
//!    `p₂` and the apex point (the point on the surface between them), so the
//!    wrap is a helix between `r₁` and `r₂`.
//! 4. No wrap if both tangent points lie beyond the cylinder's ends.
//! 5. Length on the surface: the helix `√((Rθ)² + Δz²)` with `θ` the angle
//!    between the radial directions of `r₁`, `r₂` (`2π − θ` for a long wrap).
//!    When the path has more than one wrap object, OpenSim then nudges `r₁`
//!    and `r₂` along the axis (factor 1.5 towards the intersection of the
//!    incoming line with the helix's first 2 mm chord) until the incoming
//!    straight line and the helix meet within 0.1° of tangency, for at most
//!    100 rounds; with a single wrap object it does not, and neither does
//!    this code.
//!
//! Reference: OpenSim 4.6 `WrapCylinder::wrapLine`, `_make_spiral_path`,
//! `_adjust_tangent_point` (opensim-core, Apache-2.0); the behaviour is
//! reproduced, the code is Sinew's own.

use nalgebra::{Rotation3, Vector3};

use super::wrap::{Quadrant, WrapCode, WrapLine, closest_on_line, closest_points_of_lines, dsign, segment_plane, unit_or_zero};

/// Tangency threshold of the multi-object adjustment, rad (0.1°).
const TANGENCY_THRESHOLD: f64 = 0.1 * std::f64::consts::PI / 180.0;
const MAX_ADJUST_ROUNDS: usize = 100;
/// Chord length OpenSim uses to sample the helix, m.
const SPIRAL_STEP_M: f64 = 0.002;

pub(crate) fn wrap_line(p1: &Vector3<f64>, p2: &Vector3<f64>, radius: f64, length: f64, quadrant: Quadrant, single_wrap: bool) -> WrapLine {
    let r2_ = radius * radius;
    let z = Vector3::z();
    let radial_sq = |p: &Vector3<f64>| p.x * p.x + p.y * p.y;
    if radial_sq(p1) < r2_ || radial_sq(p2) < r2_ {
        return WrapLine::none(WrapCode::InsideRadius);
    }
    let constrained = quadrant.constrained();
    let half = 0.5 * length;
    // Closest approach of the segment's line and the finite axis.
    let near = closest_points_of_lines(p1, p2, &Vector3::new(0.0, 0.0, -half), &Vector3::new(0.0, 0.0, half));
    let nan3 = Vector3::repeat(f64::NAN);
    let (near12, t12, near00) = match near {
        Some((a, s, b, _)) => (a, s, b),
        None => (nan3, f64::NAN, nan3),
    };
    let intersects = (near12 - near00).norm_squared() < r2_ && t12 > 0.0 && t12 < 1.0;
    let mut code = WrapCode::Wrapped;
    if !constrained {
        if intersects {
            code = WrapCode::Mandatory;
        } else {
            return WrapLine::none(WrapCode::NoWrap);
        }
    }

    // Axis feet of the end points and the preliminary tangent candidates.
    let p11 = Vector3::new(0.0, 0.0, p1.z);
    let p22 = Vector3::new(0.0, 0.0, p2.z);
    let candidates = |p: &Vector3<f64>, foot: &Vector3<f64>| -> (Vector3<f64>, Vector3<f64>, f64) {
        let d = p - foot;
        let dist = d.norm();
        let u = unit_or_zero(&d);
        // Foot of the chord of contact: R²/dist from the axis along u; half
        // chord √(R² − (R²/dist)²) along z × u.
        let along = radius * (radius / dist);
        let centre = foot + u * along;
        let h = (r2_ - along * along).sqrt();
        let side = z.cross(&u);
        (centre + side * h, centre - side * h, dist)
    };
    let (r1a, r1b, d1) = candidates(p1, &p11);
    let (r2a, r2b, d2) = candidates(p2, &p22);

    let (mut r1, mut r2);
    let mut far_side = false;
    let mut long_wrap = false;
    if constrained {
        let s = quadrant.sign;
        let ax = quadrant.axis;
        if dsign(p1[ax]) == s || dsign(p2[ax]) == s {
            if intersects {
                code = WrapCode::Mandatory;
            } else if dsign(p1[ax]) != dsign(p2[ax]) && dsign(near12[ax]) != s {
                code = WrapCode::Wrapped;
            } else {
                return WrapLine::none(WrapCode::NoWrap);
            }
        }
        let angle = |a: Vector3<f64>, b: Vector3<f64>| (a.dot(&b) / (a.norm() * b.norm())).acos();
        let alpha = angle(r1a - p11, r2b - p22);
        let beta = angle(r1b - p11, r2a - p22);
        let on = |v: &Vector3<f64>| quadrant.on_side(v);
        // The pairs (r1a, r2b) and (r1b, r2a), and which is the far side.
        // (`alpha > beta` is false for NaN angles, which then count as far
        // side for the (r1b, r2a) pair, as in OpenSim.)
        let a_gt_b = alpha > beta;
        let ab = (r1a, r2b, a_gt_b);
        let ba = (r1b, r2a, !a_gt_b);
        let pick = match (on(&r1a), on(&r1b)) {
            (true, true) => {
                if on(&r2a) {
                    ba
                } else {
                    ab
                }
            }
            (true, false) => ab,
            (false, true) => ba,
            (false, false) => {
                if on(&r2a) {
                    ba
                } else if on(&r2b) {
                    ab
                } else if a_gt_b {
                    (r1a, r2b, true)
                } else {
                    (r1b, r2a, true)
                }
            }
        };
        r1 = pick.0;
        r2 = pick.1;
        far_side = pick.2;
        let sum_musc = (r1 - p1) + (r2 - p2);
        let sum_r = (r1 - p11) + (r2 - p22);
        if sum_r.dot(&sum_musc) < 0.0 {
            long_wrap = true;
        }
    } else {
        let (ua, ub) = (unit_or_zero(&(r1a - p11)), unit_or_zero(&(r1b - p11)));
        let (va, vb) = (unit_or_zero(&(r2a - p22)), unit_or_zero(&(r2b - p22)));
        let (k1, k2, k3, k4) = (ua.dot(&va), ua.dot(&vb), ub.dot(&va), ub.dot(&vb));
        (r1, r2) = if k1 > k2 && k1 > k3 && k1 > k4 {
            (r1a, r2a)
        } else if k2 > k3 && k2 > k4 {
            (r1a, r2b)
        } else if k3 > k4 {
            (r1b, r2a)
        } else {
            (r1b, r2b)
        };
    }

    // Apex: the surface point in the plane through the axis foot of the
    // point that divides p1p2 in the ratio of the end points' distances.
    let t = d1 / (d1 + d2);
    let mpt = p1 + (p2 - p1) * t;
    let axispt = Vector3::new(0.0, 0.0, mpt.z);
    let l1 = unit_or_zero(&(p1 - axispt));
    let l2 = unit_or_zero(&(p2 - axispt));
    let normal = unit_or_zero(&l1.cross(&l2));
    let vert = unit_or_zero(&z.cross(&normal));
    let apex1 = axispt + vert * radius;
    let apex2 = axispt + unit_or_zero(&normal.cross(&z)) * radius;
    let dist1 = (mpt - apex1).norm_squared();
    let dist2 = (mpt - apex2).norm_squared();
    let apex = if far_side == (dist1 < dist2) { apex2 } else { apex1 };

    // Slide r1, r2 along the axis into the plane (p1, p2, apex).
    let plane_n = unit_or_zero(&unit_or_zero(&(p1 - apex)).cross(&unit_or_zero(&(p2 - apex))));
    let plane_d = -p1.dot(&plane_n);
    let axis_dir = p22; // OpenSim projects onto the line through p11 along p22 (= ±z or 0).
    if let Some(hit) = segment_plane(&(r1 - z * 10.0), &(r1 + z * 10.0), &plane_n, plane_d) {
        let foot = closest_on_line(&hit, &p11, &axis_dir);
        if (foot - p22).norm_squared() < (p11 - p22).norm_squared() {
            r1 = hit;
        }
    }
    if let Some(hit) = segment_plane(&(r2 - z * 10.0), &(r2 + z * 10.0), &plane_n, plane_d) {
        let foot = closest_on_line(&hit, &p11, &axis_dir);
        if (foot - p11).norm_squared() < (p22 - p11).norm_squared() {
            r2 = hit;
        }
    }

    if (r1.z < -half || r1.z > half) && (r2.z < -half || r2.z > half) {
        return WrapLine::none(WrapCode::NoWrap);
    }

    let length = spiral(p1, p2, &mut r1, &mut r2, radius, long_wrap, single_wrap);
    WrapLine { code, r1, r2, length }
}

/// Helix length between the tangent points, with OpenSim's tangency
/// adjustment when the path has several wrap objects.
fn spiral(p1: &Vector3<f64>, p2: &Vector3<f64>, r1: &mut Vector3<f64>, r2: &mut Vector3<f64>, radius: f64, long_wrap: bool, single_wrap: bool) -> f64 {
    let z = Vector3::z();
    let sense = if long_wrap { -1.0 } else { 1.0 };
    let mut rounds = 0;
    loop {
        let axial = r2.z - r1.z;
        let u = Vector3::new(r1.x, r1.y, 0.0);
        let v = Vector3::new(r2.x, r2.y, 0.0);
        let mut theta = u.cross(&v).z.atan2(u.dot(&v));
        if long_wrap {
            theta = 2.0 * std::f64::consts::PI - theta;
        }
        let x = radius * theta;
        let length = (x * x + axial * axial).sqrt();
        if single_wrap {
            return length;
        }
        let n = ((length / SPIRAL_STEP_M) as i64).max(1);
        if n < 2 || rounds >= MAX_ADJUST_ROUNDS {
            return length;
        }
        // The second sample of the helix from each end.
        // (The sample near r2 is taken from the already adjusted r1, as in
        // OpenSim.)
        let t = 1.0 / n as f64;
        let at = |r1: &Vector3<f64>, s: f64| Rotation3::from_axis_angle(&Vector3::z_axis(), sense * s * theta) * r1 + z * (s * axial);
        let w1 = at(r1, t);
        let a1 = adjust_tangent_point(p1, r1, &w1);
        let w2 = at(r1, 1.0 - t);
        let a2 = adjust_tangent_point(p2, r2, &w2);
        if !(a1 || a2) {
            return length;
        }
        rounds += 1;
    }
}

/// If the line `p → r` and the chord `r → w` differ in their angle to the
/// axis by more than the threshold, move `r` along the axis 1.5 times towards
/// the point where the line `p → w` passes closest to the axis line through
/// `r`; returns whether `r` moved.
fn adjust_tangent_point(p: &Vector3<f64>, r: &mut Vector3<f64>, w: &Vector3<f64>) -> bool {
    let z = Vector3::z();
    let pr = unit_or_zero(&(*r - p));
    let rw = unit_or_zero(&(w - *r));
    let alpha = pr.dot(&z).acos();
    let omega = rw.dot(&z).acos();
    if (alpha - omega).abs() <= TANGENCY_THRESHOLD {
        return false;
    }
    let pa = closest_on_line(p, r, &z);
    let wa = closest_on_line(w, r, &z);
    if let Some((_, _, on_axis_line, _)) = closest_points_of_lines(p, w, &pa, &wa) {
        *r += (on_axis_line - *r) * 1.5;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A segment crossing straight over a unit cylinder, symmetric in the xz
    /// plane: tangent points at ±60° from the line's closest radius, length
    /// R·(π − 2·acos(R/d)) for end points at distance d from the axis.
    #[test]
    fn symmetric_wrap_length_is_the_arc() {
        let r = 0.5;
        let p1 = Vector3::new(-1.0, 0.2, 0.0);
        let p2 = Vector3::new(1.0, 0.2, 0.0);
        let w = wrap_line(&p1, &p2, r, 1.0, Quadrant::ALL, true);
        assert_eq!(w.code, WrapCode::Mandatory);
        let d = p1.norm();
        let phi1 = p1.y.atan2(p1.x);
        let phi2 = p2.y.atan2(p2.x);
        // Each tangent point lies acos(R/d) from the end point's direction,
        // towards the other end point over the +y side.
        let gap = (phi1 - phi2).abs() - 2.0 * (r / d).acos();
        assert!((w.length - r * gap).abs() < 1e-12, "{} vs {}", w.length, r * gap);
        assert!((w.r1.norm() - r).abs() < 1e-12 && (w.r2.norm() - r).abs() < 1e-12);
        // Tangency: r1 − p1 ⊥ radius at r1.
        assert!((w.r1 - p1).dot(&w.r1).abs() < 1e-12);
    }

    #[test]
    fn misses_and_inside() {
        let w = wrap_line(&Vector3::new(-1.0, 0.7, 0.0), &Vector3::new(1.0, 0.7, 0.0), 0.5, 1.0, Quadrant::ALL, true);
        assert_eq!(w.code, WrapCode::NoWrap);
        let w = wrap_line(&Vector3::new(-0.1, 0.2, 0.0), &Vector3::new(1.0, 0.7, 0.0), 0.5, 1.0, Quadrant::ALL, true);
        assert_eq!(w.code, WrapCode::InsideRadius);
    }
}
