//! Small dense Cholesky factorisation in caller-owned buffers (no
//! allocation), for the IK normal equations.

/// Factor the symmetric positive definite `n × n` matrix `a` (row-major,
/// only the lower triangle is read) in place as `a = L Lᵀ`, `L` in the lower
/// triangle. Returns the smallest ratio `L_kk² / a_kk` (a cheap conditioning
/// indicator: near 0 means a nearly dependent column), or `None` if a pivot
/// is not positive.
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> Option<f64> {
    debug_assert!(a.len() >= n * n);
    let mut min_ratio = f64::INFINITY;
    for j in 0..n {
        let diag0 = a[j * n + j];
        let mut d = diag0;
        // (The same subtractions in the same order as indexing each
        // element; slices only spare the bounds checks.)
        for x in &a[j * n..j * n + j] {
            d -= x * x;
        }
        if !d.is_finite() || d <= 0.0 {
            return None;
        }
        if diag0 > 0.0 {
            min_ratio = min_ratio.min(d / diag0);
        }
        let l_jj = d.sqrt();
        a[j * n + j] = l_jj;
        for i in (j + 1)..n {
            let mut s = a[i * n + j];
            for (x, y) in a[i * n..i * n + j].iter().zip(&a[j * n..j * n + j]) {
                s -= x * y;
            }
            a[i * n + j] = s / l_jj;
        }
    }
    Some(min_ratio)
}

/// Solve `L Lᵀ x = b` in place (`b` becomes `x`) with the factor from
/// [`cholesky_in_place`].
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for (x, y) in l[i * n..i * n + i].iter().zip(&b[..i]) {
            s -= x * y;
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn solves_spd_system() {
        // A = Bᵀ B + I for a fixed B; check A x = b.
        let n = 4;
        let b_mat = [1.0, 2.0, 0.5, -1.0, 0.0, 1.0, 3.0, 2.0, -2.0, 0.5, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0];
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                let mut s = if i == j { 1.0 } else { 0.0 };
                for k in 0..n {
                    s += b_mat[k * n + i] * b_mat[k * n + j];
                }
                a[i * n + j] = s;
            }
        }
        let a0 = a.clone();
        let rhs = [1.0, -2.0, 3.0, 0.5];
        let mut x = rhs;
        assert!(cholesky_in_place(&mut a, n).is_some());
        cholesky_solve(&a, n, &mut x);
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| a0[i * n + j] * x[j]).sum();
            assert_relative_eq!(ax, rhs[i], epsilon = 1e-12);
        }
    }

    #[test]
    fn rejects_singular() {
        let mut a = vec![1.0, 1.0, 1.0, 1.0];
        assert!(cholesky_in_place(&mut a, 2).is_none());
    }
}
