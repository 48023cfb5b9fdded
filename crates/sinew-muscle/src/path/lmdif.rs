//! MINPACK's `lmdif` (Levenberg–Marquardt with a forward-difference
//! Jacobian) exactly as OpenSim 4.6 runs it (`OpenSim/Common/Lmdif.cpp`),
//! for the one caller that needs OpenSim's iterates rather than the exact
//! minimiser: `WrapTorus`'s closest point, which OpenSim solves only to
//! `ftol = xtol = 1e-4`, so the path length depends on where its iteration
//! stops.
//!
//! Minimises `Σ fᵢ(x)²` over `x ∈ ℝⁿ` (`m ≥ n` residuals) by the trust-region
//! Levenberg–Marquardt method of Moré (1978): each outer iteration forms the
//! Jacobian by forward differences, factors it `J P = Q R` (Householder with
//! column pivoting, `qrfac`), and the inner loop finds the parameter `λ`
//! with `‖D p(λ)‖ ≈ Δ` (`lmpar`, solving `(JᵀJ + λDᵀD) p = −Jᵀf` by Givens
//! rotations in `qrsolv`), accepting the step when the actual reduction is
//! at least 1e-4 of the predicted one and updating `Δ`.
//!
//! OpenSim's copy differs from MINPACK in ways kept here: the difference
//! step is a fixed `h = 1e-5` (not `√ε |x|`); the initial step bound is
//! `factor` whenever `|factor·‖D x₀‖| ≤ 1e-4` (not only when it is 0);
//! machine precision is taken as 1.2e-16; `nfev` does not count the
//! Jacobian's evaluations. Floating-point operations follow the C code
//! in order, so the iterates are OpenSim's.
//!
//! Reference: J. J. Moré (1978) "The Levenberg–Marquardt algorithm:
//! implementation and theory", in *Numerical Analysis*, Lecture Notes in
//! Mathematics 630:105–116, Springer; B. S. Garbow, K. E. Hillstrom,
//! J. J. Moré (1980) MINPACK-1, Argonne National Laboratory (public domain).

// Index loops on purpose: the arithmetic must follow MINPACK's, element by
// element and in order.
#![allow(clippy::needless_range_loop)]

const MACHEP: f64 = 1.2e-16;
const DWARF: f64 = 1.0e-38;
const RDWARF: f64 = 3.834e-20;
const RGIANT: f64 = 1.304e19;

/// Settings of one `lmdif` call (OpenSim's argument names).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LmdifOptions {
    pub ftol: f64,
    pub xtol: f64,
    pub gtol: f64,
    pub maxfev: usize,
    /// Initial step bound factor.
    pub factor: f64,
}

/// Euclidean norm with MINPACK's scaling against over- and underflow
/// (`enorm`).
fn enorm(x: &[f64]) -> f64 {
    let (mut s1, mut s2, mut s3) = (0.0f64, 0.0f64, 0.0f64);
    let (mut x1max, mut x3max) = (0.0f64, 0.0f64);
    let agiant = RGIANT / x.len() as f64;
    for &v in x {
        let xabs = v.abs();
        if xabs > RDWARF && xabs < agiant {
            s2 += xabs * xabs;
            continue;
        }
        if xabs > RDWARF {
            if xabs > x1max {
                let t = x1max / xabs;
                s1 = 1.0 + s1 * t * t;
                x1max = xabs;
            } else {
                let t = xabs / x1max;
                s1 += t * t;
            }
            continue;
        }
        if xabs > x3max {
            let t = x3max / xabs;
            s3 = 1.0 + s3 * t * t;
            x3max = xabs;
        } else if xabs != 0.0 {
            let t = xabs / x3max;
            s3 += t * t;
        }
    }
    if s1 != 0.0 {
        return x1max * (s1 + (s2 / x1max) / x1max).sqrt();
    }
    if s2 != 0.0 {
        let t = if s2 >= x3max { s2 * (1.0 + (x3max / s2) * (x3max * s3)) } else { x3max * ((s2 / x3max) + (x3max * s3)) };
        t.sqrt()
    } else {
        x3max * s3.sqrt()
    }
}

/// QR factorisation with column pivoting of the `m × n` column-major `a`
/// (`qrfac` with `pivot = true`): on return the strict upper triangle of
/// `a` holds `R` without its diagonal, the lower trapezoid the Householder
/// vectors; `rdiag` the diagonal of `R`, `acnorm` the column norms of the
/// input, `ipvt` the permutation.
fn qrfac(m: usize, n: usize, a: &mut [f64], ipvt: &mut [usize], rdiag: &mut [f64], acnorm: &mut [f64], wa: &mut [f64]) {
    for j in 0..n {
        acnorm[j] = enorm(&a[m * j..m * j + m]);
        rdiag[j] = acnorm[j];
        wa[j] = rdiag[j];
        ipvt[j] = j;
    }
    for j in 0..m.min(n) {
        let mut kmax = j;
        for k in j..n {
            if rdiag[k] > rdiag[kmax] {
                kmax = k;
            }
        }
        if kmax != j {
            for i in 0..m {
                a.swap(i + m * j, i + m * kmax);
            }
            rdiag[kmax] = rdiag[j];
            wa[kmax] = wa[j];
            ipvt.swap(j, kmax);
        }
        let jj = j + m * j;
        let mut ajnorm = enorm(&a[jj..m * j + m]);
        if ajnorm != 0.0 {
            if a[jj] < 0.0 {
                ajnorm = -ajnorm;
            }
            for i in j..m {
                a[i + m * j] /= ajnorm;
            }
            a[jj] += 1.0;
            for k in j + 1..n {
                let mut sum = 0.0;
                for i in j..m {
                    sum += a[i + m * j] * a[i + m * k];
                }
                let temp = sum / a[j + m * j];
                for i in j..m {
                    a[i + m * k] -= temp * a[i + m * j];
                }
                if rdiag[k] != 0.0 {
                    let t = a[j + m * k] / rdiag[k];
                    let t = (1.0 - t * t).max(0.0);
                    rdiag[k] *= t.sqrt();
                    let t = rdiag[k] / wa[k];
                    if 0.05 * t * t <= MACHEP {
                        rdiag[k] = enorm(&a[j + 1 + m * k..m * k + m]);
                        wa[k] = rdiag[k];
                    }
                }
            }
        }
        rdiag[j] = -ajnorm;
    }
}

/// Solve `(R; D) x ≈ (Qᵀb; 0)` in the least-squares sense by Givens
/// rotations (`qrsolv`); `r` is `n × n` column-major with leading dimension
/// `ldr`, its strict lower triangle is overwritten.
#[allow(clippy::too_many_arguments)]
fn qrsolv(n: usize, r: &mut [f64], ldr: usize, ipvt: &[usize], diag: &[f64], qtb: &[f64], x: &mut [f64], sdiag: &mut [f64], wa: &mut [f64]) {
    for j in 0..n {
        for i in j..n {
            r[i + ldr * j] = r[j + ldr * i];
        }
        x[j] = r[j + ldr * j];
        wa[j] = qtb[j];
    }
    for j in 0..n {
        let l = ipvt[j];
        if diag[l] != 0.0 {
            for v in sdiag[j..n].iter_mut() {
                *v = 0.0;
            }
            sdiag[j] = diag[l];
            let mut qtbpj = 0.0;
            for k in j..n {
                if sdiag[k] == 0.0 {
                    continue;
                }
                let kk = k + ldr * k;
                let (sin, cos);
                if r[kk].abs() < sdiag[k].abs() {
                    let cotan = r[kk] / sdiag[k];
                    sin = 0.5 / (0.25 + 0.25 * cotan * cotan).sqrt();
                    cos = sin * cotan;
                } else {
                    let tan = sdiag[k] / r[kk];
                    cos = 0.5 / (0.25 + 0.25 * tan * tan).sqrt();
                    sin = cos * tan;
                }
                r[kk] = cos * r[kk] + sin * sdiag[k];
                let temp = cos * wa[k] + sin * qtbpj;
                qtbpj = -sin * wa[k] + cos * qtbpj;
                wa[k] = temp;
                for i in k + 1..n {
                    let ik = i + ldr * k;
                    let temp = cos * r[ik] + sin * sdiag[i];
                    sdiag[i] = -sin * r[ik] + cos * sdiag[i];
                    r[ik] = temp;
                }
            }
        }
        let kk = j + ldr * j;
        sdiag[j] = r[kk];
        r[kk] = x[j];
    }
    let mut nsing = n;
    for j in 0..n {
        if sdiag[j] == 0.0 && nsing == n {
            nsing = j;
        }
        if nsing < n {
            wa[j] = 0.0;
        }
    }
    for k in 0..nsing {
        let j = nsing - k - 1;
        let mut sum = 0.0;
        for i in j + 1..nsing {
            sum += r[i + ldr * j] * wa[i];
        }
        wa[j] = (wa[j] - sum) / sdiag[j];
    }
    for j in 0..n {
        x[ipvt[j]] = wa[j];
    }
}

/// The Levenberg–Marquardt parameter for the step bound `delta` (`lmpar`);
/// returns the step in `x`.
#[allow(clippy::too_many_arguments)]
fn lmpar(
    n: usize,
    r: &mut [f64],
    ldr: usize,
    ipvt: &[usize],
    diag: &[f64],
    qtb: &[f64],
    delta: f64,
    par: &mut f64,
    x: &mut [f64],
    sdiag: &mut [f64],
    wa1: &mut [f64],
    wa2: &mut [f64],
) {
    let mut nsing = n;
    for j in 0..n {
        wa1[j] = qtb[j];
        if r[j + ldr * j] == 0.0 && nsing == n {
            nsing = j;
        }
        if nsing < n {
            wa1[j] = 0.0;
        }
    }
    for k in 0..nsing {
        let j = nsing - k - 1;
        wa1[j] /= r[j + ldr * j];
        let temp = wa1[j];
        for i in 0..j {
            wa1[i] -= r[i + ldr * j] * temp;
        }
    }
    for j in 0..n {
        x[ipvt[j]] = wa1[j];
    }
    let mut iter = 0;
    for j in 0..n {
        wa2[j] = diag[j] * x[j];
    }
    let mut dxnorm = enorm(&wa2[..n]);
    let mut fp = dxnorm - delta;
    if fp > 0.1 * delta {
        let mut parl = 0.0;
        if nsing >= n {
            for j in 0..n {
                let l = ipvt[j];
                wa1[j] = diag[l] * (wa2[l] / dxnorm);
            }
            for j in 0..n {
                let mut sum = 0.0;
                for i in 0..j {
                    sum += r[i + ldr * j] * wa1[i];
                }
                wa1[j] = (wa1[j] - sum) / r[j + ldr * j];
            }
            let temp = enorm(&wa1[..n]);
            parl = ((fp / delta) / temp) / temp;
        }
        for j in 0..n {
            let mut sum = 0.0;
            for i in 0..=j {
                sum += r[i + ldr * j] * qtb[i];
            }
            wa1[j] = sum / diag[ipvt[j]];
        }
        let gnorm = enorm(&wa1[..n]);
        let mut paru = gnorm / delta;
        if paru == 0.0 {
            paru = DWARF / delta.min(0.1);
        }
        *par = par.max(parl);
        *par = par.min(paru);
        if *par == 0.0 {
            *par = gnorm / dxnorm;
        }
        loop {
            iter += 1;
            if *par == 0.0 {
                *par = DWARF.max(0.001 * paru);
            }
            let temp = par.sqrt();
            for j in 0..n {
                wa1[j] = temp * diag[j];
            }
            qrsolv(n, r, ldr, ipvt, wa1, qtb, x, sdiag, wa2);
            for j in 0..n {
                wa2[j] = diag[j] * x[j];
            }
            dxnorm = enorm(&wa2[..n]);
            let temp = fp;
            fp = dxnorm - delta;
            if fp.abs() <= 0.1 * delta || (parl == 0.0 && fp <= temp && temp < 0.0) || iter == 10 {
                break;
            }
            for j in 0..n {
                let l = ipvt[j];
                wa1[j] = diag[l] * (wa2[l] / dxnorm);
            }
            for j in 0..n {
                wa1[j] /= sdiag[j];
                let temp = wa1[j];
                for i in j + 1..n {
                    wa1[i] -= r[i + ldr * j] * temp;
                }
            }
            let temp = enorm(&wa1[..n]);
            let parc = ((fp / delta) / temp) / temp;
            if fp > 0.0 {
                parl = parl.max(*par);
            }
            if fp < 0.0 {
                paru = paru.min(*par);
            }
            *par = parl.max(*par + parc);
        }
    }
    if iter == 0 {
        *par = 0.0;
    }
}

/// Minimise `Σ f(x)²` from the start `x` (`lmdif_C` with `mode = 1`,
/// `epsfcn` unused, no printing). `fcn(x, f)` writes the `m` residuals.
/// Returns MINPACK's `info` (1–3 converged, 4 gradient, 5 `maxfev`, 6–8
/// tolerances too small, 0 bad input).
/// At most `MAX_M` residuals and `MAX_N` unknowns (work arrays live on the
/// stack: no allocation per call).
pub(crate) const MAX_M: usize = 8;
pub(crate) const MAX_N: usize = 4;

pub(crate) fn lmdif(mut fcn: impl FnMut(&[f64], &mut [f64]), m: usize, x: &mut [f64], opts: LmdifOptions) -> i32 {
    let n = x.len();
    let LmdifOptions { ftol, xtol, gtol, maxfev, factor } = opts;
    if n == 0 || m < n || m > MAX_M || n > MAX_N || ftol < 0.0 || xtol < 0.0 || gtol < 0.0 || maxfev == 0 || factor <= 0.0 {
        return 0;
    }
    let mut fvec_buf = [0.0; MAX_M];
    let mut fjac_buf = [0.0; MAX_M * MAX_N];
    let mut wa4_buf = [0.0; MAX_M];
    let mut nbufs = [[0.0; MAX_N]; 6];
    let mut ipvt_buf = [0usize; MAX_N];
    let fvec = &mut fvec_buf[..m];
    let fjac = &mut fjac_buf[..m * n];
    let wa4 = &mut wa4_buf[..m];
    let ipvt = &mut ipvt_buf[..n];
    let [diag, qtf, wa1, wa2, wa3, _] = &mut nbufs;
    let (diag, qtf, wa1, wa2, wa3) = (&mut diag[..n], &mut qtf[..n], &mut wa1[..n], &mut wa2[..n], &mut wa3[..n]);
    fcn(x, fvec);
    let mut nfev = 1;
    let mut fnorm = enorm(fvec);
    let mut par = 0.0;
    let mut iter = 1;
    let mut delta = 0.0;
    let mut xnorm = 0.0;
    loop {
        // Forward-difference Jacobian with OpenSim's fixed step.
        let h = 1e-5;
        for j in 0..n {
            let temp = x[j];
            x[j] = temp + h;
            fcn(x, wa4);
            x[j] = temp;
            for i in 0..m {
                fjac[i + m * j] = (wa4[i] - fvec[i]) / h;
            }
        }
        qrfac(m, n, fjac, ipvt, wa1, wa2, wa3);
        if iter == 1 {
            for j in 0..n {
                diag[j] = if wa2[j] == 0.0 { 1.0 } else { wa2[j] };
            }
            for j in 0..n {
                wa3[j] = diag[j] * x[j];
            }
            xnorm = enorm(wa3);
            delta = factor * xnorm;
            if delta.abs() <= 1e-4 {
                delta = factor;
            }
        }
        wa4.copy_from_slice(fvec);
        for j in 0..n {
            let jj = j + m * j;
            let temp3 = fjac[jj];
            if temp3 != 0.0 {
                let mut sum = 0.0;
                for i in j..m {
                    sum += fjac[i + m * j] * wa4[i];
                }
                let temp = -sum / temp3;
                for i in j..m {
                    wa4[i] += fjac[i + m * j] * temp;
                }
            }
            fjac[jj] = wa1[j];
            qtf[j] = wa4[j];
        }
        let mut gnorm: f64 = 0.0;
        if fnorm != 0.0 {
            for j in 0..n {
                let l = ipvt[j];
                if wa2[l] != 0.0 {
                    let mut sum = 0.0;
                    for i in 0..=j {
                        sum += fjac[i + m * j] * (qtf[i] / fnorm);
                    }
                    gnorm = gnorm.max((sum / wa2[l]).abs());
                }
            }
        }
        if gnorm <= gtol {
            return 4;
        }
        for j in 0..n {
            diag[j] = diag[j].max(wa2[j]);
        }
        loop {
            lmpar(n, fjac, m, ipvt, diag, qtf, delta, &mut par, wa1, wa2, wa3, wa4);
            for j in 0..n {
                wa1[j] = -wa1[j];
                wa2[j] = x[j] + wa1[j];
                wa3[j] = diag[j] * wa1[j];
            }
            let pnorm = enorm(wa3);
            if iter == 1 {
                delta = delta.min(pnorm);
            }
            fcn(wa2, wa4);
            nfev += 1;
            let fnorm1 = enorm(wa4);
            let mut actred = -1.0;
            if 0.1 * fnorm1 < fnorm {
                let temp = fnorm1 / fnorm;
                actred = 1.0 - temp * temp;
            }
            for j in 0..n {
                wa3[j] = 0.0;
                let temp = wa1[ipvt[j]];
                for i in 0..=j {
                    wa3[i] += fjac[i + m * j] * temp;
                }
            }
            let temp1 = enorm(wa3) / fnorm;
            let temp2 = (par.sqrt() * pnorm) / fnorm;
            let prered = temp1 * temp1 + (temp2 * temp2) / 0.5;
            let dirder = -(temp1 * temp1 + temp2 * temp2);
            let ratio = if prered != 0.0 { actred / prered } else { 0.0 };
            if ratio <= 0.25 {
                let mut temp = if actred >= 0.0 { 0.5 } else { 0.5 * dirder / (dirder + 0.5 * actred) };
                if 0.1 * fnorm1 >= fnorm || temp < 0.1 {
                    temp = 0.1;
                }
                delta = temp * delta.min(pnorm / 0.1);
                par /= temp;
            } else if par == 0.0 || ratio >= 0.75 {
                delta = pnorm / 0.5;
                par *= 0.5;
            }
            if ratio >= 1e-4 {
                for j in 0..n {
                    x[j] = wa2[j];
                    wa2[j] = diag[j] * x[j];
                }
                fvec.copy_from_slice(wa4);
                xnorm = enorm(wa2);
                fnorm = fnorm1;
                iter += 1;
            }
            let mut info = 0;
            if actred.abs() <= ftol && prered <= ftol && 0.5 * ratio <= 1.0 {
                info = 1;
            }
            if delta <= xtol * xnorm {
                info = 2;
            }
            if actred.abs() <= ftol && prered <= ftol && 0.5 * ratio <= 1.0 && info == 2 {
                info = 3;
            }
            if info != 0 {
                return info;
            }
            if nfev >= maxfev {
                info = 5;
            }
            if actred.abs() <= MACHEP && prered <= MACHEP && 0.5 * ratio <= 1.0 {
                info = 6;
            }
            if delta <= MACHEP * xnorm {
                info = 7;
            }
            if gnorm <= MACHEP {
                info = 8;
            }
            if info != 0 {
                return info;
            }
            if ratio >= 1e-4 {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OPTS: LmdifOptions = LmdifOptions { ftol: 1e-12, xtol: 1e-12, gtol: 0.0, maxfev: 500, factor: 100.0 };

    #[test]
    fn enorm_matches_the_plain_norm_in_range_and_survives_extremes() {
        assert_eq!(enorm(&[3.0, 4.0]), 5.0);
        assert_eq!(enorm(&[-2.5]), 2.5);
        let big = enorm(&[3e200, 4e200]);
        assert!((big / 5e200 - 1.0).abs() < 1e-15);
        let small = enorm(&[3e-200, 4e-200]);
        assert!((small / 5e-200 - 1.0).abs() < 1e-15);
    }

    #[test]
    fn solves_rosenbrock_as_least_squares() {
        // f = (10 (x₂ − x₁²), 1 − x₁): minimum 0 at (1, 1).
        let mut x = [-1.2, 1.0];
        let info = lmdif(
            |x, f| {
                f[0] = 10.0 * (x[1] - x[0] * x[0]);
                f[1] = 1.0 - x[0];
            },
            2,
            &mut x,
            OPTS,
        );
        assert!((1..=3).contains(&info), "info {info}");
        assert!((x[0] - 1.0).abs() < 1e-6 && (x[1] - 1.0).abs() < 1e-6, "{x:?}");
    }

    #[test]
    fn fits_an_overdetermined_linear_model() {
        // Least squares line through 5 points: y = 2 + 0.5 t exactly.
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let mut x = [0.0, 0.0];
        lmdif(
            |x, f| {
                for (i, ti) in t.iter().enumerate() {
                    f[i] = x[0] + x[1] * ti - (2.0 + 0.5 * ti);
                }
            },
            5,
            &mut x,
            OPTS,
        );
        assert!((x[0] - 2.0).abs() < 1e-8 && (x[1] - 0.5).abs() < 1e-8, "{x:?}");
    }

    #[test]
    fn one_dimensional_root_stops_at_the_requested_tolerance() {
        // Residual x − 0.3 from 0: converges; a loose tolerance stops early
        // but within it.
        let mut x = [0.0];
        let info = lmdif(|x, f| f[0] = x[0] - 0.3, 1, &mut x, LmdifOptions { ftol: 1e-4, xtol: 1e-4, gtol: 0.0, maxfev: 500, factor: 0.2 });
        assert!(info > 0 && info < 5, "info {info}");
        assert!((x[0] - 0.3).abs() < 1e-3, "{x:?}");
    }
}
