//! Interpolating natural splines of odd degree `2m − 1`: what OpenSim's
//! `GCVSpline` (Woltring's GCVSPL) computes when the error variance is 0.
//!
//! # What OpenSim does
//!
//! `GCVSplineSet(5, storage)` fits every column with `GCVSpline(degree 5,
//! error variance 0)`, which Simbody's `SplineFitter::fitFromErrorVariance`
//! hands to GCVSPL in mode 3 (known error variance). GCVSPL minimises
//!
//! ```text
//! Σᵢ (yᵢ − s(xᵢ))² + p ∫ (s⁽ᵐ⁾(x))² dx
//! ```
//!
//! over natural splines of degree `2m − 1` with knots at the data; in mode 3
//! it picks `p` by minimising the estimated true error `RSS/n − σ²(2·tr/n − 1)`.
//! With `σ² = 0` that is the residual alone, which shrinks as `p` does, so
//! GCVSPL halves `p` until it reaches its floor `p·‖penalty‖ = 10⁻¹⁵`: the
//! result is the interpolating natural spline up to a relative perturbation
//! of about 10⁻¹⁵. OpenSim uses degree 5 (`m = 3`) for coordinates and
//! degree 3 (`m = 2`) for external-load data (`ExternalForce`).
//!
//! # What this module does
//!
//! It computes the interpolating natural spline directly: the unique `s` of
//! degree `2m − 1`, `C^{2m−2}` at the knots `x₁ < … < x_n`, with
//!
//! ```text
//! s(xᵢ) = yᵢ,      s⁽ʲ⁾(x₁) = s⁽ʲ⁾(x_n) = 0   for j = m … 2m − 2
//! ```
//!
//! and, outside `[x₁, x_n]`, the polynomial of degree `m − 1` that continues
//! it (the natural extension, as GCVSPL's `SPLDER` evaluates it). It is
//! represented in the B-spline basis of order `k = 2m` on the knot vector
//! `(x₁ ×k, x₂, …, x_{n−1}, x_n ×k)` (`n + 2m − 2` coefficients); ordering the
//! collocation rows as `[s(x₁), s⁽ᵐ⁾(x₁) … s⁽²ᵐ⁻²⁾(x₁), s(x₂) … s(x_{n−1}),
//! s⁽²ᵐ⁻²⁾(x_n) … s⁽ᵐ⁾(x_n), s(x_n)]` makes the system banded with half
//! bandwidth `m − 1`; it is solved by banded LU with partial pivoting, once
//! for all columns sharing the same `x`. Derivatives are evaluated from the
//! derivative splines (B-spline coefficients differenced, de Boor 1978).
//!
//! References: H. J. Woltring (1986), "A Fortran package for generalized,
//! cross-validatory spline smoothing and differentiation", *Adv. Eng.
//! Software* 8(2):104–113; C. de Boor (1978), *A Practical Guide to Splines*,
//! Springer (ch. IX–X); opensim-core `GCVSpline.cpp`, `GCVSplineSet.cpp`;
//! Simbody `SplineFitter.h`.

use crate::ModelError;

/// A banded matrix factorised by LU with partial pivoting (row `i`, column
/// `j` nonzero for `−kl ≤ j − i ≤ ku`; pivoting widens the upper band to
/// `kl + ku`).
#[derive(Debug, Clone, PartialEq)]
struct BandLu {
    n: usize,
    kl: usize,
    ku: usize,
    /// Row-major band: entry `(i, j)` at `i·w + (j + kl − i)`, `w = 2kl + ku + 1`.
    a: Vec<f64>,
    piv: Vec<usize>,
}

impl BandLu {
    fn new(n: usize, kl: usize, ku: usize) -> Self {
        let w = 2 * kl + ku + 1;
        Self { n, kl, ku, a: vec![0.0; n * w], piv: (0..n).collect() }
    }

    fn w(&self) -> usize {
        2 * self.kl + self.ku + 1
    }

    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(j + self.kl >= i && j <= i + self.kl + self.ku);
        i * self.w() + (j + self.kl - i)
    }

    fn set(&mut self, i: usize, j: usize, v: f64) {
        let k = self.idx(i, j);
        self.a[k] = v;
    }

    fn get(&self, i: usize, j: usize) -> f64 {
        self.a[self.idx(i, j)]
    }

    /// Factorise in place; `false` if the matrix is singular.
    fn factor(&mut self) -> bool {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        for k in 0..n {
            let last = (k + kl).min(n - 1);
            let mut p = k;
            let mut best = self.get(k, k).abs();
            for i in k + 1..=last {
                let v = self.get(i, k).abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return false;
            }
            self.piv[k] = p;
            let jmax = (k + kl + ku).min(n - 1);
            if p != k {
                for j in k..=jmax {
                    let (a, b) = (self.idx(k, j), self.idx(p, j));
                    self.a.swap(a, b);
                }
            }
            let d = self.get(k, k);
            for i in k + 1..=last {
                let l = self.get(i, k) / d;
                self.set(i, k, l);
                if l != 0.0 {
                    for j in k + 1..=jmax {
                        let v = self.get(i, j) - l * self.get(k, j);
                        self.set(i, j, v);
                    }
                }
            }
        }
        true
    }

    #[cfg(test)]
    fn solve(&self, b: &mut [f64]) {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                b.swap(k, p);
            }
            let bk = b[k];
            if bk != 0.0 {
                for i in k + 1..=(k + kl).min(n - 1) {
                    b[i] -= self.get(i, k) * bk;
                }
            }
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..=(i + kl + ku).min(n - 1) {
                s -= self.get(i, j) * b[j];
            }
            b[i] = s / self.get(i, i);
        }
    }
}

impl BandLu {
    /// [`BandLu::solve`] of `nc` right-hand sides at once, `b` row-major
    /// (`b[i · nc + c]`): each column sees exactly the operations `solve`
    /// does, in the same order.
    fn solve_columns(&self, b: &mut [f64], nc: usize) {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                for c in 0..nc {
                    b.swap(k * nc + c, p * nc + c);
                }
            }
            for i in k + 1..=(k + kl).min(n - 1) {
                let l = self.get(i, k);
                let (head, tail) = b.split_at_mut(i * nc);
                let bk = &head[k * nc..(k + 1) * nc];
                for (bi, &bkc) in tail[..nc].iter_mut().zip(bk) {
                    if bkc != 0.0 {
                        *bi -= l * bkc;
                    }
                }
            }
        }
        for i in (0..n).rev() {
            let (head, tail) = b.split_at_mut((i + 1) * nc);
            let bi = &mut head[i * nc..];
            for j in i + 1..=(i + kl + ku).min(n - 1) {
                let a = self.get(i, j);
                let bj = &tail[(j - i - 1) * nc..(j - i) * nc];
                for (s, &v) in bi.iter_mut().zip(bj) {
                    *s -= a * v;
                }
            }
            let d = self.get(i, i);
            for s in bi.iter_mut() {
                *s /= d;
            }
        }
    }
}

/// Span index `s` with `u[s] ≤ t < u[s+1]` among the spans of a B-spline of
/// degree `p` with `nb` coefficients (`t` clamped into the valid range).
///
/// The knots `u[p..=nb]` are the data abscissae, which are sampled at an
/// almost constant rate; the span is guessed from `t`'s position between
/// the ends and confirmed (or moved by a few spans) against the knots, so
/// a call costs a multiplication and two comparisons instead of a
/// bisection of a few thousand knots. The answer is the bisection's,
/// [`find_span_bisect`], always: the guess only chooses where to look.
fn find_span(u: &[f64], p: usize, nb: usize, t: f64) -> usize {
    if t >= u[nb] {
        return nb - 1;
    }
    if t <= u[p] {
        return p;
    }
    // u[p] < t < u[nb] here; the span is the last s in p..nb with u[s] <= t.
    let frac = (t - u[p]) / (u[nb] - u[p]);
    let mut s = p + ((frac * (nb - p) as f64) as usize).min(nb - 1 - p);
    const MAX_STEPS: usize = 4;
    for _ in 0..MAX_STEPS {
        if u[s] > t {
            s -= 1;
        } else if u[s + 1] <= t {
            s += 1;
        } else {
            return s;
        }
    }
    find_span_bisect(u, p, nb, t)
}

/// [`find_span`] by bisection of the knots.
fn find_span_bisect(u: &[f64], p: usize, nb: usize, t: f64) -> usize {
    if t >= u[nb] {
        return nb - 1;
    }
    if t <= u[p] {
        return p;
    }
    // u[p..=nb] is non-decreasing; last index with u[s] <= t.
    let slice = &u[p..=nb];
    let k = slice.partition_point(|&x| x <= t);
    (p + k - 1).clamp(p, nb - 1)
}

/// Largest supported degree + 1 (half order m ≤ 4 → degree ≤ 7).
const KMAX: usize = 8;

/// Values of the `p + 1` B-splines of degree `p` nonzero on span `s`, and of
/// their derivatives up to order `nd` (`out[r][j]` = r-th derivative of
/// `B_{s−p+j}`), by the Cox–de Boor recursion on the lower-degree bases.
fn basis_derivs(u: &[f64], p: usize, s: usize, t: f64, nd: usize, out: &mut [[f64; KMAX]; KMAX]) {
    // ndu[d][j]: degree-d bases B_{s−d+j, d}(t), j = 0..=d.
    let mut ndu = [[0.0f64; KMAX]; KMAX];
    ndu[0][0] = 1.0;
    for d in 1..=p {
        for j in 0..=d {
            // B_{i,d} = (t − u_i)/(u_{i+d} − u_i) B_{i,d−1} + (u_{i+d+1} − t)/(u_{i+d+1} − u_{i+1}) B_{i+1,d−1}
            let i = s + j - d; // index of B_{i,d}
            let mut v = 0.0;
            if j >= 1 {
                let den = u[i + d] - u[i];
                if den > 0.0 {
                    v += (t - u[i]) / den * ndu[d - 1][j - 1];
                }
            }
            if j < d {
                let den = u[i + d + 1] - u[i + 1];
                if den > 0.0 {
                    v += (u[i + d + 1] - t) / den * ndu[d - 1][j];
                }
            }
            ndu[d][j] = v;
        }
    }
    for row in out.iter_mut().take(nd + 1) {
        row.iter_mut().for_each(|x| *x = 0.0);
    }
    out[0][..=p].copy_from_slice(&ndu[p][..=p]);
    if nd == 0 {
        return;
    }
    // r-th derivative: D^r B_{i,p} = p!/(p−r)! Σ_{q=0}^{r} a_{r,q} B_{i+q, p−r},
    // a_{0,0} = 1, a_{r,q} = (a_{r−1,q} − a_{r−1,q−1}) / (u_{i+p+q−r+1} − u_{i+q})
    // (0 where the knot span is empty).
    for j in 0..=p {
        let i = s + j - p;
        let mut a_prev = [0.0f64; KMAX];
        a_prev[0] = 1.0;
        let mut fact = 1.0;
        for r in 1..=nd.min(p) {
            let mut a = [0.0f64; KMAX];
            for q in 0..=r {
                let num = (if q < r { a_prev[q] } else { 0.0 }) - (if q >= 1 { a_prev[q - 1] } else { 0.0 });
                let den = u[i + p + q - r + 1] - u[i + q];
                a[q] = if den > 0.0 { num / den } else { 0.0 };
            }
            fact *= (p - r + 1) as f64;
            let dp = p - r;
            let mut sum = 0.0;
            for (q, aq) in a.iter().enumerate().take(r + 1) {
                // B_{i+q, dp} is ndu[dp][i + q − (s − dp)] when that index is in 0..=dp.
                let idx = (i + q) as isize - (s as isize - dp as isize);
                if (0..=dp as isize).contains(&idx) {
                    sum += aq * ndu[dp][idx as usize];
                }
            }
            out[r][j] = fact * sum;
            a_prev = a;
        }
    }
}

/// Interpolating natural splines of degree `2m − 1` through several data
/// columns sampled at the same `x`.
#[derive(Debug, Clone, PartialEq)]
pub struct NaturalSplineSet {
    m: usize,
    x: Vec<f64>,
    /// Knot vector of the spline (`n + 4m − 2` knots); the r-th derivative
    /// spline (degree `2m − 1 − r`) has the knots `u[r .. len − r]`.
    u: Vec<f64>,
    n_cols: usize,
    /// `coefs[r][i · n_cols + c]`: B-spline coefficient `i` of the r-th
    /// derivative of column `c`, for the orders every evaluation path uses
    /// (`r ≤ max(2, m − 1)`: values, first and second derivatives, and the
    /// natural extension); higher orders are derived when asked for.
    coefs: Vec<Vec<f64>>,
}

/// The B-spline coefficients of the derivative of a spline of degree `pr`
/// on the knots `ur` (`n_cols` columns interleaved):
/// `c'_i = pr (c_{i+1} − c_i) / (u_{i+pr+1} − u_{i+1})` (de Boor 1978, ch. X).
fn derivative_coefs(prev: &[f64], ur: &[f64], pr: usize, n_cols: usize) -> Vec<f64> {
    let nb = prev.len() / n_cols.max(1);
    let deg = pr as f64;
    let mut next = vec![0.0; (nb - 1) * n_cols];
    for i in 0..nb - 1 {
        let den = ur[i + pr + 1] - ur[i + 1];
        let (lo, hi) = (&prev[i * n_cols..(i + 1) * n_cols], &prev[(i + 1) * n_cols..(i + 2) * n_cols]);
        for ((o, a), b) in next[i * n_cols..(i + 1) * n_cols].iter_mut().zip(lo).zip(hi) {
            *o = if den > 0.0 { deg * (b - a) / den } else { 0.0 };
        }
    }
    next
}

impl NaturalSplineSet {
    /// Fit natural splines of degree `2m − 1` (`m` = half order: 3 for
    /// OpenSim's quintic coordinate splines, 2 for cubic load splines) to
    /// the columns `ys` (each as long as `x`). `x` must be strictly
    /// increasing with at least `2m` points (GCVSPL's requirement).
    pub fn fit(m: usize, x: &[f64], ys: &[&[f64]]) -> Result<Self, ModelError> {
        Self::fit_storing(m, x, ys, false)
    }

    /// [`NaturalSplineSet::fit`] for evaluations of values inside the data
    /// range (resampling): only the values' coefficients are stored, so the
    /// fit skips differencing them. A derivative, or a value outside the
    /// range, is still right, with the same bits, but derives the column's
    /// coefficients at every call.
    pub fn fit_values(m: usize, x: &[f64], ys: &[&[f64]]) -> Result<Self, ModelError> {
        Self::fit_storing(m, x, ys, true)
    }

    /// The fit, storing the coefficients of the values only or of every
    /// order the evaluations use (the `coefs` field).
    fn fit_storing(m: usize, x: &[f64], ys: &[&[f64]], values_only: bool) -> Result<Self, ModelError> {
        if m == 0 || m > 4 {
            return Err(ModelError::BadFunction(format!("half order {m} not supported (1..=4)")));
        }
        let n = x.len();
        if n < 2 * m {
            return Err(ModelError::BadFunction(format!("a degree-{} spline needs at least {} samples, got {n}", 2 * m - 1, 2 * m)));
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::BadFunction(format!("abscissa {} is not finite ({})", i + 1, x[i])));
        }
        if let Some(i) = x.windows(2).position(|w| w[1] <= w[0]) {
            return Err(ModelError::BadFunction(format!("abscissae must be strictly increasing: x[{}] = {} is followed by {}", i + 1, x[i], x[i + 1])));
        }
        for (c, y) in ys.iter().enumerate() {
            if y.len() != n {
                return Err(ModelError::BadFunction(format!("column {} has {} values for {n} abscissae", c + 1, y.len())));
            }
            if let Some(i) = y.iter().position(|v| !v.is_finite()) {
                return Err(ModelError::BadFunction(format!("column {} value {} is not finite ({})", c + 1, i + 1, y[i])));
            }
        }
        let k = 2 * m;
        let p = k - 1;
        let nb = n + k - 2;
        let mut u = Vec::with_capacity(nb + k);
        u.extend(std::iter::repeat_n(x[0], k));
        u.extend_from_slice(&x[1..n - 1]);
        u.extend(std::iter::repeat_n(x[n - 1], k));

        // Collocation rows (see module docs).
        let band = m - 1;
        let mut lu = BandLu::new(nb, band, band);
        let mut d = [[0.0f64; KMAX]; KMAX];
        let mut put_row = |lu: &mut BandLu, row: usize, t: f64, order: usize| {
            let s = find_span(&u, p, nb, t);
            basis_derivs(&u, p, s, t, order, &mut d);
            for j in 0..=p {
                let col = s - p + j;
                let v = d[order][j];
                if v != 0.0 {
                    lu.set(row, col, v);
                }
            }
        };
        put_row(&mut lu, 0, x[0], 0);
        for r in 1..m {
            put_row(&mut lu, r, x[0], m + r - 1);
        }
        for i in 1..n - 1 {
            put_row(&mut lu, m + i - 1, x[i], 0);
        }
        for r in 1..m {
            put_row(&mut lu, nb - 1 - r, x[n - 1], m + r - 1);
        }
        put_row(&mut lu, nb - 1, x[n - 1], 0);
        if !lu.factor() {
            return Err(ModelError::BadFunction("singular spline collocation system".into()));
        }

        // Every column's right-hand side at once, row-major (`[row][column]`):
        // the natural-condition rows are zero.
        let nc = ys.len();
        let mut rhs = vec![0.0; nb * nc];
        for (c, y) in ys.iter().enumerate() {
            rhs[c] = y[0];
            for i in 1..n - 1 {
                rhs[(m + i - 1) * nc + c] = y[i];
            }
            rhs[(nb - 1) * nc + c] = y[n - 1];
        }
        lu.solve_columns(&mut rhs, nc);
        let stored = if values_only { 1 } else { 2.max(m - 1).min(k - 1) + 1 };
        let mut coefs = Vec::with_capacity(stored);
        coefs.push(rhs);
        for r in 1..stored {
            let next = derivative_coefs(&coefs[r - 1], &u[r - 1..u.len() - (r - 1)], p - (r - 1), nc);
            coefs.push(next);
        }
        Ok(Self { m, x: x.to_vec(), u, n_cols: nc, coefs })
    }

    pub fn n_columns(&self) -> usize {
        self.n_cols
    }

    /// The half order `m` (degree `2m − 1`).
    pub fn half_order(&self) -> usize {
        self.m
    }

    /// The abscissae (knots) of the fit.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Knots of the r-th derivative spline.
    fn knots(&self, r: usize) -> &[f64] {
        &self.u[r..self.u.len() - r]
    }

    /// The `order`-th derivative of column `col` at `t` (order 0 = value).
    pub fn eval(&self, col: usize, order: usize, t: f64) -> f64 {
        let k = 2 * self.m;
        if order >= k {
            return 0.0;
        }
        let n = self.x.len();
        let (x0, x1) = (self.x[0], self.x[n - 1]);
        if t < x0 || t > x1 {
            // Natural extension: polynomial of degree m − 1 through the end
            // derivatives.
            let e = if t < x0 { x0 } else { x1 };
            let h = t - e;
            let mut sum = 0.0;
            let mut fact = 1.0;
            let mut hp = 1.0;
            for r in order..self.m {
                if r > order {
                    fact *= (r - order) as f64;
                    hp *= h;
                }
                sum += self.eval_inside(col, r, e) * hp / fact;
            }
            return sum;
        }
        self.eval_inside(col, order, t)
    }

    /// Value, first and second derivative of column `col` at `t`.
    pub fn eval3(&self, col: usize, t: f64) -> (f64, f64, f64) {
        (self.eval(col, 0, t), self.eval(col, 1, t), self.eval(col, 2, t))
    }

    /// The `order`-th derivative of every column at `t` into `out` (one
    /// per column), bit for bit [`NaturalSplineSet::eval`] of each: the
    /// knot span and the de Boor weights, which all columns share, are
    /// found once.
    pub fn eval_columns(&self, order: usize, t: f64, out: &mut [f64]) {
        let k = out.len().min(self.n_cols);
        self.eval_column_range(order, t, 0, &mut out[..k]);
    }

    /// The `order`-th derivative of columns `first..first + out.len()` at
    /// `t` into `out`, bit for bit [`NaturalSplineSet::eval`] of each (the
    /// knot span and the de Boor weights found once for all of them).
    ///
    /// # Panics
    /// If the range runs past the last column.
    pub fn eval_column_range(&self, order: usize, t: f64, first: usize, out: &mut [f64]) {
        assert!(first + out.len() <= self.n_cols, "columns {first}..{} of a spline set of {}", first + out.len(), self.n_cols);
        let n = self.x.len();
        if order >= self.coefs.len() || t < self.x[0] || t > self.x[n - 1] {
            for (i, o) in out.iter_mut().enumerate() {
                *o = self.eval(first + i, order, t);
            }
            return;
        }
        let p = 2 * self.m - 1 - order;
        let u = self.knots(order);
        let nc = self.n_cols;
        let c = &self.coefs[order];
        let nb = c.len() / nc.max(1);
        let s = find_span(u, p, nb, t);
        // alpha[r][j], as eval_inside computes it for every column.
        let mut alpha = [[0.0f64; KMAX]; KMAX];
        for (r, row) in alpha.iter_mut().enumerate().take(p + 1).skip(1) {
            for (j, a) in row.iter_mut().enumerate().take(p + 1).skip(r) {
                let lo = u[s - p + j];
                let hi = u[s + 1 + j - r];
                *a = if hi > lo { (t - lo) / (hi - lo) } else { 0.0 };
            }
        }
        // De Boor on up to LANES columns side by side (each column sees the
        // operations of eval_inside, in the same order).
        const LANES: usize = 32;
        let block = &c[(s - p) * nc..(s + 1) * nc];
        let mut c0 = 0;
        while c0 < out.len() {
            let w = LANES.min(out.len() - c0);
            let mut d = [[0.0f64; LANES]; KMAX];
            for (j, dj) in d.iter_mut().enumerate().take(p + 1) {
                let from = j * nc + first + c0;
                dj[..w].copy_from_slice(&block[from..from + w]);
            }
            for (r, row) in alpha.iter().enumerate().take(p + 1).skip(1) {
                for j in (r..=p).rev() {
                    let a = row[j];
                    let (lo, hi) = d.split_at_mut(j);
                    for (x, &y) in hi[0][..w].iter_mut().zip(&lo[j - 1][..w]) {
                        *x = (1.0 - a) * y + a * *x;
                    }
                }
            }
            out[c0..c0 + w].copy_from_slice(&d[p][..w]);
            c0 += w;
        }
    }

    /// The B-spline coefficients of column `col`'s `order`-th derivative
    /// (derived from the highest stored order when not stored).
    fn column_coefs(&self, col: usize, order: usize) -> std::borrow::Cow<'_, [f64]> {
        let nc = self.n_cols;
        if order < self.coefs.len() && nc == 1 {
            return std::borrow::Cow::Borrowed(&self.coefs[order]);
        }
        let top = order.min(self.coefs.len() - 1);
        let mut c: Vec<f64> = self.coefs[top].iter().skip(col).step_by(nc).copied().collect();
        let p = 2 * self.m - 1;
        for r in top + 1..=order {
            c = derivative_coefs(&c, self.knots(r - 1), p - (r - 1), 1);
        }
        std::borrow::Cow::Owned(c)
    }

    fn eval_inside(&self, col: usize, order: usize, t: f64) -> f64 {
        let p = 2 * self.m - 1 - order;
        let u = self.knots(order);
        let nc = self.n_cols;
        let (stride, base, owned);
        let c: &[f64] = if order < self.coefs.len() {
            (stride, base) = (nc, col);
            &self.coefs[order]
        } else {
            (stride, base) = (1, 0);
            owned = self.column_coefs(col, order);
            &owned
        };
        let nb = c.len() / stride;
        let s = find_span(u, p, nb, t);
        // de Boor.
        let mut d = [0.0f64; KMAX];
        for j in 0..=p {
            d[j] = c[(s - p + j) * stride + base];
        }
        for r in 1..=p {
            for j in (r..=p).rev() {
                let lo = u[s - p + j];
                let hi = u[s + 1 + j - r];
                let alpha = if hi > lo { (t - lo) / (hi - lo) } else { 0.0 };
                d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
            }
        }
        d[p]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The implementation before the columns were solved and stored
    /// together (one right-hand side and one coefficient vector per column,
    /// every derivative order stored): the reference the current one must
    /// equal bit for bit.
    mod reference {
        use super::super::{BandLu, KMAX, basis_derivs, find_span_bisect as find_span};
        use crate::ModelError;

        /// Interpolating natural splines of degree `2m − 1` through several data
        /// columns sampled at the same `x`.
        #[derive(Debug, Clone, PartialEq)]
        pub struct OldSet {
            m: usize,
            x: Vec<f64>,
            /// Knot vectors of the spline and of its derivative splines: `knots[r]`
            /// belongs to the r-th derivative (degree `2m − 1 − r`).
            knots: Vec<Vec<f64>>,
            /// `coefs[col][r]`: B-spline coefficients of the r-th derivative.
            coefs: Vec<Vec<Vec<f64>>>,
        }

        impl OldSet {
            /// Fit natural splines of degree `2m − 1` (`m` = half order: 3 for
            /// OpenSim's quintic coordinate splines, 2 for cubic load splines) to
            /// the columns `ys` (each as long as `x`). `x` must be strictly
            /// increasing with at least `2m` points (GCVSPL's requirement).
            pub fn fit(m: usize, x: &[f64], ys: &[&[f64]]) -> Result<Self, ModelError> {
                if m == 0 || m > 4 {
                    return Err(ModelError::BadFunction(format!("half order {m} not supported (1..=4)")));
                }
                let n = x.len();
                if n < 2 * m {
                    return Err(ModelError::BadFunction(format!("a degree-{} spline needs at least {} samples, got {n}", 2 * m - 1, 2 * m)));
                }
                if let Some(i) = x.iter().position(|v| !v.is_finite()) {
                    return Err(ModelError::BadFunction(format!("abscissa {} is not finite ({})", i + 1, x[i])));
                }
                if let Some(i) = x.windows(2).position(|w| w[1] <= w[0]) {
                    return Err(ModelError::BadFunction(format!("abscissae must be strictly increasing: x[{}] = {} is followed by {}", i + 1, x[i], x[i + 1])));
                }
                for (c, y) in ys.iter().enumerate() {
                    if y.len() != n {
                        return Err(ModelError::BadFunction(format!("column {} has {} values for {n} abscissae", c + 1, y.len())));
                    }
                    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
                        return Err(ModelError::BadFunction(format!("column {} value {} is not finite ({})", c + 1, i + 1, y[i])));
                    }
                }
                let k = 2 * m;
                let p = k - 1;
                let nb = n + k - 2;
                let mut u = Vec::with_capacity(nb + k);
                u.extend(std::iter::repeat_n(x[0], k));
                u.extend_from_slice(&x[1..n - 1]);
                u.extend(std::iter::repeat_n(x[n - 1], k));

                // Collocation rows (see module docs).
                let band = m - 1;
                let mut lu = BandLu::new(nb, band, band);
                let mut d = [[0.0f64; KMAX]; KMAX];
                let mut put_row = |lu: &mut BandLu, row: usize, t: f64, order: usize| {
                    let s = find_span(&u, p, nb, t);
                    basis_derivs(&u, p, s, t, order, &mut d);
                    for j in 0..=p {
                        let col = s - p + j;
                        let v = d[order][j];
                        if v != 0.0 {
                            lu.set(row, col, v);
                        }
                    }
                };
                put_row(&mut lu, 0, x[0], 0);
                for r in 1..m {
                    put_row(&mut lu, r, x[0], m + r - 1);
                }
                for i in 1..n - 1 {
                    put_row(&mut lu, m + i - 1, x[i], 0);
                }
                for r in 1..m {
                    put_row(&mut lu, nb - 1 - r, x[n - 1], m + r - 1);
                }
                put_row(&mut lu, nb - 1, x[n - 1], 0);
                if !lu.factor() {
                    return Err(ModelError::BadFunction("singular spline collocation system".into()));
                }

                // Knot vectors of the derivative splines: drop one knot at each end per order.
                let knots: Vec<Vec<f64>> = (0..k).map(|r| u[r..u.len() - r].to_vec()).collect();
                let mut coefs = Vec::with_capacity(ys.len());
                let mut rhs = vec![0.0; nb];
                for y in ys {
                    rhs.fill(0.0);
                    rhs[0] = y[0];
                    for i in 1..n - 1 {
                        rhs[m + i - 1] = y[i];
                    }
                    rhs[nb - 1] = y[n - 1];
                    lu.solve(&mut rhs);
                    let mut per_order = Vec::with_capacity(k);
                    per_order.push(rhs.clone());
                    // c'_i = (p − r + 1)(c_{i+1} − c_i)/(u_{i+p−r+1} − u_{i})   on knots[r−1].
                    for r in 1..k {
                        let prev: &Vec<f64> = &per_order[r - 1];
                        let ur = &knots[r - 1];
                        let deg = (p - (r - 1)) as f64;
                        let pr = p - (r - 1);
                        let next: Vec<f64> = (0..prev.len() - 1)
                            .map(|i| {
                                let den = ur[i + pr + 1] - ur[i + 1];
                                if den > 0.0 { deg * (prev[i + 1] - prev[i]) / den } else { 0.0 }
                            })
                            .collect();
                        per_order.push(next);
                    }
                    coefs.push(per_order);
                }
                Ok(Self { m, x: x.to_vec(), knots, coefs })
            }

            /// The `order`-th derivative of column `col` at `t` (order 0 = value).
            pub fn eval(&self, col: usize, order: usize, t: f64) -> f64 {
                let k = 2 * self.m;
                if order >= k {
                    return 0.0;
                }
                let n = self.x.len();
                let (x0, x1) = (self.x[0], self.x[n - 1]);
                if t < x0 || t > x1 {
                    // Natural extension: polynomial of degree m − 1 through the end
                    // derivatives.
                    let e = if t < x0 { x0 } else { x1 };
                    let h = t - e;
                    let mut sum = 0.0;
                    let mut fact = 1.0;
                    let mut hp = 1.0;
                    for r in order..self.m {
                        if r > order {
                            fact *= (r - order) as f64;
                            hp *= h;
                        }
                        sum += self.eval_inside(col, r, e) * hp / fact;
                    }
                    return sum;
                }
                self.eval_inside(col, order, t)
            }

            fn eval_inside(&self, col: usize, order: usize, t: f64) -> f64 {
                let p = 2 * self.m - 1 - order;
                let u = &self.knots[order];
                let c = &self.coefs[col][order];
                let nb = c.len();
                let s = find_span(u, p, nb, t);
                // de Boor.
                let mut d = [0.0f64; KMAX];
                for j in 0..=p {
                    d[j] = c[s - p + j];
                }
                for r in 1..=p {
                    for j in (r..=p).rev() {
                        let lo = u[s - p + j];
                        let hi = u[s + 1 + j - r];
                        let alpha = if hi > lo { (t - lo) / (hi - lo) } else { 0.0 };
                        d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
                    }
                }
                d[p]
            }
        }
    }

    /// Fit and evaluation equal the reference implementation bit for bit:
    /// several columns, half orders 1–4, every derivative order, inside, on
    /// the knots and outside the data.
    #[test]
    fn equals_the_per_column_implementation_bit_for_bit() {
        let x: Vec<f64> = (0..57).map(|i| 0.01 * i as f64 + 1e-3 * ((i * 7) % 5) as f64).collect();
        let cols: Vec<Vec<f64>> =
            (0..5).map(|c| x.iter().map(|t| (3.0 * t + c as f64).sin() * (1.0 + c as f64) + if c == 4 { 0.0 } else { t * t }).collect()).collect();
        let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        for m in 1..=4 {
            let new = NaturalSplineSet::fit(m, &x, &refs).unwrap();
            let one: Vec<NaturalSplineSet> = refs.iter().map(|c| NaturalSplineSet::fit(m, &x, &[c]).unwrap()).collect();
            let old = reference::OldSet::fit(m, &x, &refs).unwrap();
            let mut out = vec![0.0; refs.len()];
            for k in 0..300 {
                let t = -0.05 + 0.7 * k as f64 / 299.0;
                let t = if k % 13 == 0 { x[k % x.len()] } else { t };
                for order in 0..2 * m + 1 {
                    new.eval_columns(order, t, &mut out);
                    for c in 0..refs.len() {
                        let want = old.eval(c, order, t).to_bits();
                        assert_eq!(new.eval(c, order, t).to_bits(), want, "m {m} col {c} order {order} t {t}");
                        assert_eq!(out[c].to_bits(), want, "m {m} col {c} order {order} t {t} (all columns)");
                        assert_eq!(one[c].eval(0, order, t).to_bits(), want, "m {m} col {c} order {order} t {t} (alone)");
                    }
                }
            }
        }
    }

    #[test]
    fn all_columns_at_once_equal_each_column_bit_for_bit() {
        let x: Vec<f64> = (0..40).map(|i| 0.01 * i as f64 + 1e-3 * ((i * 7) % 5) as f64).collect();
        // More columns than eval_columns takes side by side at once.
        let cols: Vec<Vec<f64>> = (0..70).map(|c| x.iter().map(|t| (3.0 * t + c as f64).sin() * (1.0 + c as f64)).collect()).collect();
        let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        let s = NaturalSplineSet::fit(3, &x, &refs).unwrap();
        let mut out = vec![0.0; 70];
        for k in 0..200 {
            // Inside, on the knots, and outside the data on both sides.
            let t = -0.05 + 0.5 * k as f64 / 199.0;
            let t = if k % 17 == 0 { x[k % x.len()] } else { t };
            for order in 0..7 {
                s.eval_columns(order, t, &mut out);
                for (c, v) in out.iter().enumerate() {
                    assert_eq!(v.to_bits(), s.eval(c, order, t).to_bits(), "col {c} order {order} t {t}");
                }
                // Any range of columns, across the side-by-side blocks too.
                for (first, len) in [(0, 3), (5, 3), (30, 4), (31, 39), (69, 1)] {
                    let mut part = vec![0.0; len];
                    s.eval_column_range(order, t, first, &mut part);
                    for (i, v) in part.iter().enumerate() {
                        assert_eq!(v.to_bits(), out[first + i].to_bits(), "cols {first}+{i} order {order} t {t}");
                    }
                }
            }
        }
    }

    /// A fit storing only the values' coefficients evaluates every order,
    /// inside and outside the data, with the bits of the full fit.
    #[test]
    fn values_only_fit_evaluates_as_the_full_fit() {
        let x: Vec<f64> = (0..40).map(|i| 0.01 * i as f64 + 1e-3 * ((i * 7) % 5) as f64).collect();
        let cols: Vec<Vec<f64>> = (0..5).map(|c| x.iter().map(|t| (3.0 * t + c as f64).sin() * (1.0 + c as f64)).collect()).collect();
        let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        for m in 1..=4 {
            let full = NaturalSplineSet::fit(m, &x, &refs).unwrap();
            let values = NaturalSplineSet::fit_values(m, &x, &refs).unwrap();
            assert_eq!(values.coefs.len(), 1);
            let (mut a, mut b) = (vec![0.0; 5], vec![0.0; 5]);
            for k in 0..120 {
                let t = if k % 11 == 0 { x[k % x.len()] } else { -0.05 + 0.5 * k as f64 / 119.0 };
                for order in 0..2 * m + 1 {
                    full.eval_columns(order, t, &mut a);
                    values.eval_columns(order, t, &mut b);
                    for (c, (p, q)) in a.iter().zip(&b).enumerate() {
                        assert_eq!(p.to_bits(), q.to_bits(), "m {m} col {c} order {order} t {t}");
                    }
                }
            }
        }
        assert!(NaturalSplineSet::fit_values(0, &x, &refs).is_err());
    }

    /// The guessed span search gives the bisection's span for every `t`:
    /// at and between the knots, outside them, for uniform, jittered and
    /// very uneven sampling, and for NaN.
    #[test]
    fn span_search_is_the_bisections() {
        let uniform: Vec<f64> = (0..200).map(|i| 0.5 + i as f64 * 0.001).collect();
        let jittered: Vec<f64> = (0..200).map(|i| i as f64 * 0.01 + if i % 3 == 0 { 1e-9 } else { 0.0 }).collect();
        let uneven: Vec<f64> = (0..60).map(|i| (i as f64).powi(3) * 1e-3).collect();
        for x in [uniform, jittered, uneven] {
            for m in 1..=4 {
                let k = 2 * m;
                let (p, nb) = (k - 1, x.len() + k - 2);
                let mut u = vec![x[0]; k];
                u.extend_from_slice(&x[1..x.len() - 1]);
                u.extend(std::iter::repeat_n(x[x.len() - 1], k));
                let mut ts: Vec<f64> = vec![x[0] - 1.0, x[x.len() - 1] + 1.0, f64::NAN];
                for w in x.windows(2) {
                    ts.extend([w[0], 0.5 * (w[0] + w[1]), w[1].next_down(), w[0].next_up()]);
                }
                for t in ts {
                    assert_eq!(find_span(&u, p, nb, t), find_span_bisect(&u, p, nb, t), "m = {m}, t = {t}");
                }
            }
        }
    }

    #[test]
    fn band_lu_solves_a_pivoting_system() {
        // A 5×5 band matrix (kl = ku = 1) whose first pivot must be swapped.
        let n = 5;
        let mut lu = BandLu::new(n, 1, 1);
        let dense = [[0.0, 2.0, 0.0, 0.0, 0.0], [1.0, 3.0, -1.0, 0.0, 0.0], [0.0, 4.0, 1.0, 2.0, 0.0], [0.0, 0.0, -2.0, 5.0, 1.0], [0.0, 0.0, 0.0, 1.0, 1.0]];
        for i in 0..n {
            for j in 0..n {
                if dense[i][j] != 0.0 {
                    lu.set(i, j, dense[i][j]);
                }
            }
        }
        assert!(lu.factor());
        let x_true = [1.0, -2.0, 0.5, 3.0, -1.0];
        let mut b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| dense[i][j] * x_true[j]).sum()).collect();
        lu.solve(&mut b);
        for i in 0..n {
            assert!((b[i] - x_true[i]).abs() < 1e-13, "{b:?}");
        }
    }

    /// A natural spline of degree 2m − 1 reproduces any polynomial of degree
    /// ≤ m − 1 exactly (it satisfies the natural conditions), inside and
    /// outside the knots.
    #[test]
    fn reproduces_low_degree_polynomials() {
        let x: Vec<f64> = (0..12).map(|i| 0.1 * i as f64 + 0.013 * (i as f64).sin()).collect();
        for m in 1..=4usize {
            let poly = |t: f64| -> (f64, f64, f64) {
                // degree m − 1
                let c = [0.7, -1.3, 2.1, 0.4];
                let (mut v, mut d1, mut d2) = (0.0, 0.0, 0.0);
                for (pw, ci) in c.iter().enumerate().take(m) {
                    let pwf = pw as f64;
                    v += ci * t.powi(pw as i32);
                    if pw >= 1 {
                        d1 += ci * pwf * t.powi(pw as i32 - 1);
                    }
                    if pw >= 2 {
                        d2 += ci * pwf * (pwf - 1.0) * t.powi(pw as i32 - 2);
                    }
                }
                (v, d1, d2)
            };
            let y: Vec<f64> = x.iter().map(|&t| poly(t).0).collect();
            let s = NaturalSplineSet::fit(m, &x, &[&y]).unwrap();
            for t in [-0.2, 0.0, 0.05, 0.33, 0.7, 1.1, 1.4] {
                let (v, d1, d2) = s.eval3(0, t);
                let (pv, pd1, pd2) = poly(t);
                // Degree 7 (m = 4) extrapolated 0.3 beyond the knots loses a
                // few digits to conditioning; 1e-9 still pins the polynomial.
                assert!((v - pv).abs() < 1e-9, "m {m} t {t}: {v} vs {pv}");
                assert!((d1 - pd1).abs() < 1e-9, "m {m} t {t}: {d1} vs {pd1}");
                assert!((d2 - pd2).abs() < 1e-7, "m {m} t {t}: {d2} vs {pd2}");
            }
        }
    }

    /// Interpolation, the natural end conditions, C⁴ continuity of the
    /// quintic at the knots and derivatives against finite differences.
    #[test]
    fn quintic_interpolates_and_is_natural() {
        let x: Vec<f64> = (0..20).map(|i| 0.05 * i as f64 + 0.002 * ((3 * i) as f64).cos()).collect();
        let y: Vec<f64> = x.iter().map(|t| (4.0 * t).sin() + 0.3 * t * t * t).collect();
        let s = NaturalSplineSet::fit(3, &x, &[&y]).unwrap();
        for (xi, yi) in x.iter().zip(&y) {
            assert!((s.eval(0, 0, *xi) - yi).abs() < 1e-13);
        }
        let (a, b) = (x[0], x[19]);
        for order in [3, 4] {
            assert!(s.eval(0, order, a).abs() < 1e-7, "order {order} at start: {}", s.eval(0, order, a));
            assert!(s.eval(0, order, b).abs() < 1e-7, "order {order} at end: {}", s.eval(0, order, b));
        }
        // Continuity of derivatives 0..4 across an interior knot.
        let t = x[7];
        for order in 0..5 {
            let l = s.eval(0, order, t - 1e-12);
            let r = s.eval(0, order, t + 1e-12);
            assert!((l - r).abs() < 1e-6 * (1.0 + l.abs()), "order {order}: {l} vs {r}");
        }
        let h = 1e-6;
        for t in [0.012, 0.31, 0.555, 0.9] {
            let fd1 = (s.eval(0, 0, t + h) - s.eval(0, 0, t - h)) / (2.0 * h);
            let fd2 = (s.eval(0, 1, t + h) - s.eval(0, 1, t - h)) / (2.0 * h);
            assert!((fd1 - s.eval(0, 1, t)).abs() < 1e-7);
            assert!((fd2 - s.eval(0, 2, t)).abs() < 1e-5);
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [0.0; 5];
        assert!(NaturalSplineSet::fit(3, &x, &[&y]).is_err()); // needs 6 points
        let x = [0.0, 1.0, 1.0, 3.0, 4.0, 5.0];
        let y = [0.0; 6];
        assert!(NaturalSplineSet::fit(3, &x, &[&y]).is_err());
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [0.0, 1.0, f64::NAN, 0.0, 0.0, 0.0];
        assert!(NaturalSplineSet::fit(3, &x, &[&y]).is_err());
    }
}
