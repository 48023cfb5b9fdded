//! Scalar functions of one variable, as OpenSim uses them for joint transform
//! axes, coupler constraints and moving path points.
//!
//! Every function gives its value and first and second derivatives
//! analytically, so that Jacobians (and later accelerations) never rely on
//! finite differences.
//!
//! * `SimmSpline`: the cubic interpolating spline of Forsythe, Malcolm & Moler
//!   (1977, *Computer Methods for Mathematical Computations*, §4.4), whose end
//!   conditions match the third derivative of the cubic through the four end
//!   points; with two points it is the line, with three a parabola through the
//!   points' end slopes (FMM's `n < 4` special cases).
//! * `NaturalCubicSpline`: cubic spline with zero second derivative at the ends.
//! * `PiecewiseLinear`, `Linear` (`y = a x + b`), `Polynomial`
//!   (`Σ cᵢ x^(n−i)`, highest power first, as OpenSim stores it), `Constant`,
//!   and `Multiplier` (`s · f(x)`).
//!
//! Outside their knots, splines extrapolate linearly with the end slope, as
//! OpenSim's `SimmSpline::calcValue` does (second derivative zero there).

use crate::ModelError;

/// A function of one variable with analytic derivatives.
#[derive(Debug, Clone, PartialEq)]
pub enum Function {
    Constant(f64),
    /// `y = slope · x + intercept`.
    Linear {
        slope: f64,
        intercept: f64,
    },
    /// Coefficients highest power first: `c[0] x^(n-1) + … + c[n-1]`.
    Polynomial(Vec<f64>),
    /// Piecewise cubic `y = yᵢ + bᵢ d + cᵢ d² + dᵢ d³`, `d = x − xᵢ`.
    Cubic(CubicSpline),
    /// Piecewise linear interpolation (constant slope extrapolation).
    PiecewiseLinear {
        x: Vec<f64>,
        y: Vec<f64>,
    },
    /// `scale · f(x)`.
    Multiplier {
        scale: f64,
        inner: Box<Function>,
    },
    /// OpenSim's `GCVSpline` with zero error variance: the interpolating
    /// natural spline of degree `2m − 1` (Woltring 1986's GCVSPL with the
    /// smoothing parameter at zero); see [`crate::natural_spline`].
    Gcv(Box<crate::natural_spline::NaturalSplineSet>),
}

/// Coefficients of a piecewise cubic through `(x[i], y[i])`.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub b: Vec<f64>,
    pub c: Vec<f64>,
    pub d: Vec<f64>,
}

fn check_knots(x: &[f64], y: &[f64], what: &str) -> Result<(), ModelError> {
    if x.len() != y.len() {
        return Err(ModelError::BadFunction(format!("{what}: {} x values but {} y values", x.len(), y.len())));
    }
    if x.is_empty() {
        return Err(ModelError::BadFunction(format!("{what}: no points")));
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(ModelError::BadFunction(format!("{what}: non-finite point")));
    }
    if x.windows(2).any(|w| w[1] <= w[0]) {
        return Err(ModelError::BadFunction(format!("{what}: x values must be strictly increasing")));
    }
    Ok(())
}

impl CubicSpline {
    /// SIMM / FMM cubic spline (OpenSim `SimmSpline`).
    pub fn simm(x: Vec<f64>, y: Vec<f64>) -> Result<Self, ModelError> {
        check_knots(&x, &y, "SimmSpline")?;
        let n = x.len();
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        if n == 1 {
            return Ok(Self { x, y, b, c, d });
        }
        if n < 3 {
            // Straight line.
            let t = (y[1] - y[0]) / (x[1] - x[0]);
            b[0] = t;
            b[1] = t;
            return Ok(Self { x, y, b, c, d });
        }
        let nm1 = n - 1;
        // Tridiagonal system: b = diagonal, d = off-diagonal, c = rhs.
        d[0] = x[1] - x[0];
        c[1] = (y[1] - y[0]) / d[0];
        for i in 1..nm1 {
            d[i] = x[i + 1] - x[i];
            b[i] = 2.0 * (d[i - 1] + d[i]);
            c[i + 1] = (y[i + 1] - y[i]) / d[i];
            c[i] = c[i + 1] - c[i];
        }
        // End conditions: third derivatives at x[0] and x[n-1] from divided
        // differences (FMM).
        b[0] = -d[0];
        b[nm1] = -d[n - 2];
        c[0] = 0.0;
        c[nm1] = 0.0;
        if n > 3 {
            let d1 = (c[2] / (x[3] - x[1])) - (c[1] / (x[2] - x[0]));
            let d2 = (c[n - 2] / (x[nm1] - x[n - 3])) - (c[n - 3] / (x[n - 2] - x[n - 4]));
            c[0] = d1 * d[0] * d[0] / (x[3] - x[0]);
            c[nm1] = -d2 * d[n - 2] * d[n - 2] / (x[nm1] - x[n - 4]);
        }
        // Forward elimination.
        for i in 1..n {
            let t = d[i - 1] / b[i - 1];
            b[i] -= t * d[i - 1];
            c[i] -= t * c[i - 1];
        }
        // Back substitution.
        c[nm1] /= b[nm1];
        for i in (0..nm1).rev() {
            c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
        }
        // Polynomial coefficients.
        b[nm1] = (y[nm1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[nm1]);
        for i in 0..nm1 {
            b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
            d[i] = (c[i + 1] - c[i]) / d[i];
            c[i] *= 3.0;
        }
        c[nm1] *= 3.0;
        d[nm1] = d[n - 2];
        Ok(Self { x, y, b, c, d })
    }

    /// Natural cubic spline (second derivative zero at both ends).
    pub fn natural(x: Vec<f64>, y: Vec<f64>) -> Result<Self, ModelError> {
        check_knots(&x, &y, "NaturalCubicSpline")?;
        let n = x.len();
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        if n == 1 {
            return Ok(Self { x, y, b, c, d });
        }
        if n == 2 {
            let t = (y[1] - y[0]) / (x[1] - x[0]);
            b[0] = t;
            b[1] = t;
            return Ok(Self { x, y, b, c, d });
        }
        // Solve for second-derivative/2 coefficients c with c[0] = c[n-1] = 0.
        let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
        let mut diag = vec![1.0; n];
        let mut rhs = vec![0.0; n];
        let mut upper = vec![0.0; n];
        let mut lower = vec![0.0; n];
        for i in 1..n - 1 {
            lower[i] = h[i - 1];
            diag[i] = 2.0 * (h[i - 1] + h[i]);
            upper[i] = h[i];
            rhs[i] = 3.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
        }
        // Thomas algorithm.
        for i in 1..n {
            let m = lower[i] / diag[i - 1];
            diag[i] -= m * upper[i - 1];
            rhs[i] -= m * rhs[i - 1];
        }
        c[n - 1] = rhs[n - 1] / diag[n - 1];
        for i in (0..n - 1).rev() {
            c[i] = (rhs[i] - upper[i] * c[i + 1]) / diag[i];
        }
        for i in 0..n - 1 {
            b[i] = (y[i + 1] - y[i]) / h[i] - h[i] * (2.0 * c[i] + c[i + 1]) / 3.0;
            d[i] = (c[i + 1] - c[i]) / (3.0 * h[i]);
        }
        let hl = h[n - 2];
        b[n - 1] = b[n - 2] + 2.0 * c[n - 2] * hl + 3.0 * d[n - 2] * hl * hl;
        d[n - 1] = 0.0;
        Ok(Self { x, y, b, c, d })
    }

    /// Value, first and second derivative at `t`.
    pub fn eval3(&self, t: f64) -> (f64, f64, f64) {
        let n = self.x.len();
        if n == 1 {
            return (self.y[0], 0.0, 0.0);
        }
        // Outside the knots: linear extrapolation with the end slope, as
        // OpenSim's SimmSpline::calcValue does.
        if t < self.x[0] {
            return (self.y[0] + (t - self.x[0]) * self.b[0], self.b[0], 0.0);
        }
        if t > self.x[n - 1] {
            return (self.y[n - 1] + (t - self.x[n - 1]) * self.b[n - 1], self.b[n - 1], 0.0);
        }
        let k = (self.x.partition_point(|v| *v <= t)).saturating_sub(1).min(n - 2);
        let dx = t - self.x[k];
        let (b, c, d) = (self.b[k], self.c[k], self.d[k]);
        (self.y[k] + dx * (b + dx * (c + dx * d)), b + dx * (2.0 * c + 3.0 * d * dx), 2.0 * c + 6.0 * d * dx)
    }
}

impl Function {
    pub fn piecewise_linear(x: Vec<f64>, y: Vec<f64>) -> Result<Self, ModelError> {
        check_knots(&x, &y, "PiecewiseLinearFunction")?;
        Ok(Self::PiecewiseLinear { x, y })
    }

    /// Value at `x`.
    pub fn value(&self, x: f64) -> f64 {
        self.eval3(x).0
    }

    /// First derivative at `x`.
    pub fn deriv(&self, x: f64) -> f64 {
        self.eval3(x).1
    }

    /// `(f, f', f'')` at `x`.
    pub fn eval3(&self, x: f64) -> (f64, f64, f64) {
        match self {
            Function::Constant(v) => (*v, 0.0, 0.0),
            Function::Linear { slope, intercept } => (slope * x + intercept, *slope, 0.0),
            Function::Polynomial(c) => {
                // Horner for value and two derivatives.
                let (mut p, mut dp, mut ddp) = (0.0, 0.0, 0.0);
                for &ci in c {
                    ddp = ddp * x + 2.0 * dp;
                    dp = dp * x + p;
                    p = p * x + ci;
                }
                (p, dp, ddp)
            }
            Function::Cubic(s) => s.eval3(x),
            Function::PiecewiseLinear { x: xs, y: ys } => {
                let n = xs.len();
                if n == 1 {
                    return (ys[0], 0.0, 0.0);
                }
                let k = if x <= xs[0] {
                    0
                } else if x >= xs[n - 1] {
                    n - 2
                } else {
                    xs.partition_point(|v| *v <= x) - 1
                };
                let k = k.min(n - 2);
                let slope = (ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k]);
                (ys[k] + slope * (x - xs[k]), slope, 0.0)
            }
            Function::Multiplier { scale, inner } => {
                let (a, b, c) = inner.eval3(x);
                (scale * a, scale * b, scale * c)
            }
            Function::Gcv(s) => s.eval3(0, x),
        }
    }

    /// True when the function is `y = x` (an identity map of a coordinate).
    pub fn is_identity(&self) -> bool {
        matches!(self, Function::Linear { slope, intercept } if *slope == 1.0 && *intercept == 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn splines_interpolate_knots_and_derivatives_match_fd() {
        let x = vec![-2.0, -1.0, 0.0, 0.5, 1.3, 2.0, 3.0];
        let y: Vec<f64> = x.iter().map(|v: &f64| v.sin() + 0.1 * v * v).collect();
        for s in [CubicSpline::simm(x.clone(), y.clone()).unwrap(), CubicSpline::natural(x.clone(), y.clone()).unwrap()] {
            for (xi, yi) in x.iter().zip(&y) {
                assert_relative_eq!(s.eval3(*xi).0, *yi, epsilon = 1e-12);
            }
            let f = Function::Cubic(s);
            for t in [-1.7, -0.3, 0.2, 0.9, 1.99, 2.5, 2.9] {
                let h = 1e-6;
                let fd = (f.value(t + h) - f.value(t - h)) / (2.0 * h);
                assert_relative_eq!(f.deriv(t), fd, epsilon = 1e-7);
                let fd2 = (f.deriv(t + h) - f.deriv(t - h)) / (2.0 * h);
                assert_relative_eq!(f.eval3(t).2, fd2, epsilon = 1e-5);
            }
        }
    }

    #[test]
    fn simm_spline_reproduces_a_cubic_exactly() {
        // FMM end conditions make the spline exact for any cubic polynomial.
        let p = |t: f64| 0.3 * t * t * t - t * t + 2.0 * t - 1.0;
        let x: Vec<f64> = vec![0.0, 0.4, 1.1, 1.5, 2.7, 3.0];
        let y: Vec<f64> = x.iter().map(|t| p(*t)).collect();
        let s = CubicSpline::simm(x, y).unwrap();
        for t in [0.1, 0.77, 1.3, 2.0, 2.9] {
            assert_relative_eq!(s.eval3(t).0, p(t), epsilon = 1e-12);
        }
    }

    #[test]
    fn natural_spline_has_zero_end_curvature() {
        let s = CubicSpline::natural(vec![0.0, 1.0, 2.0, 4.0], vec![0.0, 1.0, 0.0, 2.0]).unwrap();
        assert_relative_eq!(s.eval3(0.0).2, 0.0, epsilon = 1e-12);
        assert_relative_eq!(s.eval3(4.0 - 1e-12).2, 0.0, epsilon = 1e-9);
    }

    #[test]
    fn polynomial_and_multiplier() {
        let f = Function::Multiplier { scale: 2.0, inner: Box::new(Function::Polynomial(vec![1.0, -3.0, 2.0])) };
        // 2(x² − 3x + 2) at x = 3: 4; derivative 2(2x − 3) = 6; second 4.
        assert_eq!(f.eval3(3.0), (4.0, 6.0, 4.0));
    }

    #[test]
    fn bad_knots_are_errors() {
        assert!(CubicSpline::simm(vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
        assert!(CubicSpline::simm(vec![0.0], vec![1.0, 2.0]).is_err());
        assert!(Function::piecewise_linear(vec![], vec![]).is_err());
    }
}
