//! C²-continuous curves made of quintic Bézier "corner" sections, with
//! linear extrapolation outside their domain (OpenSim's
//! `SmoothSegmentedFunction`, used by `Millard2012EquilibriumMuscle`).
//!
//! Each section is a quintic Bézier curve in the plane,
//!
//! ```text
//!     P(u) = Σ_{i=0..5} C(5,i) (1−u)^(5−i) u^i P_i ,   u ∈ [0, 1],
//! ```
//!
//! whose six control points join two points `(x0, y0)`, `(x1, y1)` with given
//! end slopes `dy/dx|₀`, `dy/dx|₁`: with `C` the intersection of the two end
//! tangents and `c ∈ [0, 1]` a curviness,
//!
//! ```text
//!     P0 = (x0, y0),  P1 = P2 = P0 + c (C − P0),  P3 = P4 = P5 + c (C − P5),  P5 = (x1, y1).
//! ```
//!
//! Repeated control points make the second derivative vanish at both ends, so
//! sections chained end to end, and the straight lines continuing the first
//! and last sections, join with continuous value, slope and curvature.
//! To evaluate `y(x)` the parameter `u` is found from `x(u) = x` by a
//! bracketed Newton iteration to machine precision; then
//!
//! ```text
//!     dy/dx = y_u / x_u ,     d²y/dx² = (y_uu x_u − y_u x_uu) / x_u³ .
//! ```
//!
//! Reference: Millard, Uchida, Seth & Delp (2013), "Flexing computational
//! muscle: modeling and simulation of musculotendon dynamics", J. Biomech.
//! Eng. 135(2):021005, Appendix (quintic Bézier curves).

use super::HillError;

/// Value and first two derivatives of a curve at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    pub value: f64,
    /// dy/dx
    pub d1: f64,
    /// d²y/dx²
    pub d2: f64,
}

/// One quintic Bézier section: control-point abscissae and ordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BezierSection {
    pub x: [f64; 6],
    pub y: [f64; 6],
}

/// Bernstein polynomials of degree 5 and their first two derivatives
/// applied to six control values: returns (p(u), p'(u), p''(u)).
fn bezier5(p: &[f64; 6], u: f64) -> (f64, f64, f64) {
    let v = 1.0 - u;
    let (u2, v2) = (u * u, v * v);
    let (u3, v3) = (u2 * u, v2 * v);
    let (u4, v4) = (u3 * u, v3 * v);
    let val = v4 * v * p[0] + 5.0 * v4 * u * p[1] + 10.0 * v3 * u2 * p[2] + 10.0 * v2 * u3 * p[3] + 5.0 * v * u4 * p[4] + u4 * u * p[5];
    // first differences → degree-4 Bernstein, times 5
    let d = [p[1] - p[0], p[2] - p[1], p[3] - p[2], p[4] - p[3], p[5] - p[4]];
    let d1 = 5.0 * (v4 * d[0] + 4.0 * v3 * u * d[1] + 6.0 * v2 * u2 * d[2] + 4.0 * v * u3 * d[3] + u4 * d[4]);
    // second differences → degree-3 Bernstein, times 20
    let e = [d[1] - d[0], d[2] - d[1], d[3] - d[2], d[4] - d[3]];
    let d2 = 20.0 * (v3 * e[0] + 3.0 * v2 * u * e[1] + 3.0 * v * u2 * e[2] + u3 * e[3]);
    (val, d1, d2)
}

impl BezierSection {
    /// The corner section from `(x0, y0)` with slope `dydx0` to `(x1, y1)`
    /// with slope `dydx1`, curviness `c` ∈ [0, 1] (already scaled).
    /// Fails when the end tangents do not form a "C"-shaped corner (their
    /// intersection must be closer to each end point than the end points are
    /// to each other).
    pub fn corner(x0: f64, y0: f64, dydx0: f64, x1: f64, y1: f64, dydx1: f64, c: f64) -> Result<Self, HillError> {
        if !(0.0..=1.0).contains(&c) {
            return Err(HillError::InvalidCurve(format!("corner curviness {c} is outside [0, 1]")));
        }
        // Intersection of y = y0 + dydx0 (x − x0) and y = y1 + dydx1 (x − x1).
        let xc = if (dydx0 - dydx1).abs() > f64::EPSILON.sqrt() { (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1) } else { 0.5 * (x0 + x1) };
        let yc = (xc - x1) * dydx1 + y1;
        let sq = |a: f64, b: f64| a * a + b * b;
        let to_start = sq(xc - x0, yc - y0);
        let to_end = sq(xc - x1, yc - y1);
        let span = sq(x1 - x0, y1 - y0);
        if !(span > to_start && span > to_end) {
            return Err(HillError::InvalidCurve(format!(
                "the tangents at ({x0}, {y0}) slope {dydx0} and ({x1}, {y1}) slope {dydx1} do not form a C-shaped corner"
            )));
        }
        let (xa, ya) = (x0 + c * (xc - x0), y0 + c * (yc - y0));
        let (xb, yb) = (x1 + c * (xc - x1), y1 + c * (yc - y1));
        Ok(Self { x: [x0, xa, xa, xb, xb, x1], y: [y0, ya, ya, yb, yb, y1] })
    }

    /// The parameter `u` ∈ [0, 1] with `x(u) = x`, for `x` within the
    /// section. Newton steps, falling back to bisection whenever a step
    /// leaves the current bracket, to a residual of a few ulps.
    fn solve_u(&self, x: f64) -> f64 {
        let (xa, xb) = (self.x[0], self.x[5]);
        if x <= xa {
            return 0.0;
        }
        if x >= xb {
            return 1.0;
        }
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        let mut u = (x - xa) / (xb - xa);
        let tol = 2.0 * f64::EPSILON * x.abs().max(xa.abs()).max(xb.abs());
        for _ in 0..200 {
            let (f, df, _) = bezier5(&self.x, u);
            let r = f - x;
            if r.abs() <= tol {
                break;
            }
            if r > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let mut next = if df > 0.0 { u - r / df } else { f64::NAN };
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if next == u || hi - lo <= f64::EPSILON {
                u = next;
                break;
            }
            u = next;
        }
        u
    }

    fn eval(&self, x: f64) -> CurvePoint {
        let u = self.solve_u(x);
        let (_, xu, xuu) = bezier5(&self.x, u);
        let (y, yu, yuu) = bezier5(&self.y, u);
        CurvePoint { value: y, d1: yu / xu, d2: (yuu * xu - yu * xuu) / (xu * xu * xu) }
    }
}

/// A curve made of Bézier sections over `[x0, x1]`, continued by straight
/// lines of slope `dydx0` left of `x0` and `dydx1` right of `x1`.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothSegmentedFunction {
    pub sections: Vec<BezierSection>,
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
    pub dydx0: f64,
    pub dydx1: f64,
}

impl SmoothSegmentedFunction {
    /// Chain of corner sections through `knots` = [(x, y, dy/dx), …] with
    /// one curviness per section (already scaled to `0.1 + 0.8 k`).
    pub(crate) fn from_corners(knots: &[(f64, f64, f64)], curviness: &[f64]) -> Result<Self, HillError> {
        debug_assert_eq!(knots.len(), curviness.len() + 1);
        let sections = knots
            .windows(2)
            .zip(curviness)
            .map(|(w, &c)| BezierSection::corner(w[0].0, w[0].1, w[0].2, w[1].0, w[1].1, w[1].2, c))
            .collect::<Result<Vec<_>, _>>()?;
        let first = knots[0];
        let last = knots[knots.len() - 1];
        Ok(Self { sections, x0: first.0, x1: last.0, y0: first.1, y1: last.1, dydx0: first.2, dydx1: last.2 })
    }

    /// Value and first two derivatives at `x`.
    pub fn eval(&self, x: f64) -> CurvePoint {
        if x < self.x0 {
            return CurvePoint { value: self.y0 + self.dydx0 * (x - self.x0), d1: self.dydx0, d2: 0.0 };
        }
        if x > self.x1 {
            return CurvePoint { value: self.y1 + self.dydx1 * (x - self.x1), d1: self.dydx1, d2: 0.0 };
        }
        if x.is_nan() {
            return CurvePoint { value: f64::NAN, d1: f64::NAN, d2: f64::NAN };
        }
        // First section whose [x_start, x_end) holds x; x == x1 goes to the last.
        let idx = self.sections.iter().position(|s| x >= s.x[0] && x < s.x[5]).unwrap_or(self.sections.len() - 1);
        self.sections[idx].eval(x)
    }

    /// y(x).
    pub fn value(&self, x: f64) -> f64 {
        self.eval(x).value
    }

    /// dy/dx.
    pub fn derivative(&self, x: f64) -> f64 {
        self.eval(x).d1
    }
}

/// OpenSim's mapping of a user curviness `k` ∈ [0, 1] to the corner
/// parameter: `c = 0.1 + 0.8 k`.
pub(crate) fn scale_curviness(k: f64) -> f64 {
    0.1 + 0.8 * k
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corner_hits_its_ends_and_slopes() {
        let s = BezierSection::corner(0.0, 0.0, 0.0, 1.0, 1.0, 3.0, 0.5).unwrap();
        let f = SmoothSegmentedFunction { sections: vec![s], x0: 0.0, x1: 1.0, y0: 0.0, y1: 1.0, dydx0: 0.0, dydx1: 3.0 };
        let a = f.eval(0.0);
        let b = f.eval(1.0);
        assert!(a.value.abs() < 1e-15 && a.d1.abs() < 1e-15 && a.d2.abs() < 1e-12);
        assert!((b.value - 1.0).abs() < 1e-15 && (b.d1 - 3.0).abs() < 1e-12 && b.d2.abs() < 1e-9);
        // derivatives against central differences inside
        for i in 1..20 {
            let x = i as f64 / 20.0;
            let h = 1e-6;
            let p = f.eval(x);
            let fd1 = (f.value(x + h) - f.value(x - h)) / (2.0 * h);
            let fd2 = (f.derivative(x + h) - f.derivative(x - h)) / (2.0 * h);
            assert!((p.d1 - fd1).abs() < 1e-7, "x={x}: {} vs {fd1}", p.d1);
            assert!((p.d2 - fd2).abs() < 1e-5 * fd2.abs().max(1.0), "x={x}: {} vs {fd2}", p.d2);
        }
        // linear continuation
        assert!((f.value(2.0) - 4.0).abs() < 1e-15);
        assert_eq!(f.value(-1.0), 0.0);
    }

    #[test]
    fn s_shaped_corner_is_rejected() {
        // slopes that cross on the far side make an S, not a corner
        assert!(BezierSection::corner(0.0, 0.0, 10.0, 1.0, 1.0, 10.0, 0.5).is_err());
    }
}
