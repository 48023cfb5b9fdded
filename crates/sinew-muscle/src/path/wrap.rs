//! Shared pieces of the wrap-object algorithms: the quadrant constraint, the
//! outcome of wrapping one straight segment, and small geometric helpers.
//!
//! Every wrap algorithm works in the wrap object's own frame (OpenSim's
//! convention: cylinder axis = z, torus in the xy plane, sphere and ellipsoid
//! centred at the origin) and returns the two tangent points `r1` (nearer the
//! first path point) and `r2` plus the length of the path on the surface
//! between them.

use nalgebra::Vector3;

/// Outcome of wrapping one segment, as OpenSim's `WrapObject::WrapAction`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapCode {
    /// The segment misses the object (or the quadrant rules exclude it).
    NoWrap,
    /// An end point lies inside the object; no wrap.
    InsideRadius,
    /// The segment wraps, but another segment in range may wrap with a
    /// smaller length change (the path keeps the smallest).
    Wrapped,
    /// The segment intersects the object: this wrap is taken.
    Mandatory,
}

/// Result of wrapping one segment, in the wrap object's frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WrapLine {
    pub code: WrapCode,
    pub r1: Vector3<f64>,
    pub r2: Vector3<f64>,
    /// Path length on the surface between `r1` and `r2`, m.
    pub length: f64,
}

impl WrapLine {
    pub(crate) fn none(code: WrapCode) -> Self {
        WrapLine { code, r1: Vector3::zeros(), r2: Vector3::zeros(), length: 0.0 }
    }
}

/// OpenSim's quadrant constraint: wrapping only on the side of the object
/// where coordinate `axis` has sign `sign`; `sign == 0` means unconstrained
/// (`all`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Quadrant {
    pub axis: usize,
    pub sign: i32,
}

impl Quadrant {
    pub const ALL: Quadrant = Quadrant { axis: 0, sign: 0 };

    /// Parse OpenSim's quadrant names (`all`, `x`, `+x`, `-x`, … in either
    /// case; an empty or `Unassigned` value means `all`).
    pub fn parse(s: &str) -> Option<Quadrant> {
        let t = s.trim();
        if t.is_empty() || t.eq_ignore_ascii_case("all") || t == "Unassigned" {
            return Some(Quadrant::ALL);
        }
        let (sign, rest) = match t.as_bytes()[0] {
            b'-' => (-1, &t[1..]),
            b'+' => (1, &t[1..]),
            _ => (1, t),
        };
        let axis = match rest {
            "x" | "X" => 0,
            "y" | "Y" => 1,
            "z" | "Z" => 2,
            _ => return None,
        };
        Some(Quadrant { axis, sign })
    }

    pub fn constrained(&self) -> bool {
        self.sign != 0
    }

    /// True when `v`'s coordinate along the quadrant axis has the quadrant's
    /// sign (zero counts as positive, as OpenSim's `DSIGN`).
    pub(crate) fn on_side(&self, v: &Vector3<f64>) -> bool {
        dsign(v[self.axis]) == self.sign
    }
}

/// `+1` for `x ≥ 0`, `−1` otherwise (also for NaN), as SIMM's `DSIGN`.
pub(crate) fn dsign(x: f64) -> i32 {
    if x >= 0.0 { 1 } else { -1 }
}

/// `v / |v|`, or zero when `|v|` is below machine epsilon (OpenSim's
/// `WrapMath::NormalizeOrZero`, which also turns a NaN vector into zero).
pub(crate) fn unit_or_zero(v: &Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n >= f64::EPSILON { v / n } else { Vector3::zeros() }
}

/// Closest point to `p` on the line through `base` with direction `dir`
/// (need not be unit; a zero direction gives `base`).
pub(crate) fn closest_on_line(p: &Vector3<f64>, base: &Vector3<f64>, dir: &Vector3<f64>) -> Vector3<f64> {
    let u = unit_or_zero(dir);
    base + u * (p - base).dot(&u)
}

/// Closest points of two lines, `a0 + s (a1 − a0)` and `b0 + t (b1 − b0)`:
/// returns `(point on a, s, point on b, t)` with `s`, `t` relative to the
/// given end points, or `None` for parallel lines (`|â × b̂|² ≤ 2·10⁻¹³`, the
/// tolerance of OpenSim's `WrapMath::IntersectLines`).
pub(crate) fn closest_points_of_lines(
    a0: &Vector3<f64>,
    a1: &Vector3<f64>,
    b0: &Vector3<f64>,
    b1: &Vector3<f64>,
) -> Option<(Vector3<f64>, f64, Vector3<f64>, f64)> {
    let da = a1 - a0;
    let db = b1 - b0;
    let la = da.norm();
    let lb = db.norm();
    let ua = unit_or_zero(&da);
    let ub = unit_or_zero(&db);
    let n = ua.cross(&ub);
    let denom = n.norm_squared();
    if denom.abs() <= 2e-13 {
        return None;
    }
    // Solve a0 + s ua + k n = b0 + t ub for the distances s, t (Cramer).
    let w = b0 - a0;
    let t_dist = w.dot(&ua.cross(&n)) / denom;
    let s_dist = w.dot(&ub.cross(&n)) / denom;
    Some((a0 + ua * s_dist, s_dist / la, b0 + ub * t_dist, t_dist / lb))
}

/// Intersection of the segment `a → b` with the plane `n·x + d = 0`, with
/// OpenSim's tolerances (`|(b − a)·n| < 10⁻⁵` counts as parallel; the
/// parameter may overshoot `[0, 1]` by 10⁻⁵).
pub(crate) fn segment_plane(a: &Vector3<f64>, b: &Vector3<f64>, n: &Vector3<f64>, d: f64) -> Option<Vector3<f64>> {
    let v = b - a;
    let dn = v.dot(n);
    if dn.abs() < 1e-5 {
        return None;
    }
    let t = (-d - n.dot(a)) / dn;
    if !(-1e-5..=1.0 + 1e-5).contains(&t) {
        return None;
    }
    Some(a + v * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadrant_names() {
        assert_eq!(Quadrant::parse("all"), Some(Quadrant::ALL));
        assert_eq!(Quadrant::parse("-y"), Some(Quadrant { axis: 1, sign: -1 }));
        assert_eq!(Quadrant::parse("x"), Some(Quadrant { axis: 0, sign: 1 }));
        assert_eq!(Quadrant::parse("+Z"), Some(Quadrant { axis: 2, sign: 1 }));
        assert_eq!(Quadrant::parse("-w"), None);
    }

    #[test]
    fn closest_points_of_skew_lines() {
        let (pa, s, pb, t) =
            closest_points_of_lines(&Vector3::new(0.0, 0.0, 0.0), &Vector3::new(2.0, 0.0, 0.0), &Vector3::new(1.0, -1.0, 1.0), &Vector3::new(1.0, 3.0, 1.0))
                .unwrap();
        assert!((pa - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
        assert!((pb - Vector3::new(1.0, 0.0, 1.0)).norm() < 1e-15);
        assert!((s - 0.5).abs() < 1e-15 && (t - 0.25).abs() < 1e-15);
    }
}
