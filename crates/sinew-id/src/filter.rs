//! OpenSim's signal conditioning of coordinate data: reflective padding,
//! the zero-phase IIR low-pass, and resampling onto a uniform grid.
//!
//! # Padding (`Signal::Pad`)
//!
//! `pad` points are prepended and appended by reflecting the signal about
//! its end points *and negating* (point reflection), which keeps value and
//! slope continuous:
//!
//! ```text
//! s[−i]      = 2 x₀ − x_i,          i = 1 … pad
//! s[N−1+i]   = 2 x_{N−1} − x_{N−1−i}
//! ```
//!
//! The time column is padded the same way, so a uniform grid stays uniform.
//! A pad longer than the signal is built up by repeated padding, as OpenSim
//! does. `InverseDynamicsTool` pads by `N/2` (integer division).
//!
//! # Low-pass (`Signal::LowpassIIR`)
//!
//! A third-order Butterworth low-pass designed by the bilinear transform
//! with frequency pre-warping, `ω_a = tan(π f_c T)`:
//!
//! ```text
//! H(z) = ω_a³ (1 + z⁻¹)³ / (d₀ + d₁ z⁻¹ + d₂ z⁻² + d₃ z⁻³)
//! D    = (ω_a + 1)(ω_a² + ω_a + 1)
//! b    = ω_a³/D · (1, 3, 3, 1)
//! a₁   = (3ω_a³ + 2ω_a² − 2ω_a − 3)/D,  a₂ = (3ω_a³ − 2ω_a² − 2ω_a + 3)/D,
//! a₃   = (ω_a − 1)(ω_a² − ω_a + 1)/D
//! ```
//!
//! run forward, then backward over the reversed output (zero phase, sixth
//! order in magnitude). Each pass starts by copying the first three samples
//! unfiltered, then `y_i = Σ b_k x_{i−k} − Σ a_k y_{i−k}` for `i ≥ 3`. A
//! cut-off at or above half the sampling rate is lowered to `0.49 f_s`.
//!
//! # Resampling (`Storage::resample`)
//!
//! Before filtering, OpenSim checks the time step: if the mean step exceeds
//! the smallest by more than machine epsilon (for example because the times
//! were printed with 8 decimals), every column is fitted with an
//! interpolating natural quintic spline and evaluated on the grid
//! `t = t₀, t₀ + Δ, t₀ + 2Δ, …` (`Δ` = smallest step, `t` accumulated by
//! repeated addition, up to and including the last time), and that grid is
//! what the rest of the tool sees. At most 100 000 samples: a longer span
//! uses `Δ = (t_end − t₀)/100 000`.
//!
//! References: opensim-core 4.6 `OpenSim/Common/Signal.cpp`
//! (`Pad`, `LowpassIIR`), `OpenSim/Common/Storage.cpp` (`pad`, `lowpassIIR`,
//! `resample`), `GCVSplineSet::constructStorage`.

use crate::IdError;
use crate::spline::NaturalSplineSet;

/// Reflect-and-negate padding (see module docs). `pad = 0` returns a copy.
pub fn pad(signal: &[f64], pad: usize) -> Vec<f64> {
    let n = signal.len();
    if pad == 0 || n == 0 {
        return signal.to_vec();
    }
    if pad >= n {
        // OpenSim: pad by n − 1 repeatedly until the requested length.
        let target = n + 2 * pad;
        let mut s = signal.to_vec();
        let mut p = n - 1;
        while s.len() < target {
            if p == 0 {
                break;
            }
            s = pad_once(&s, p);
            p = (target - s.len()) / 2;
            if p >= s.len() {
                p = s.len() - 1;
            }
        }
        return s;
    }
    pad_once(signal, pad)
}

fn pad_once(x: &[f64], pad: usize) -> Vec<f64> {
    let n = x.len();
    let mut s = Vec::with_capacity(n + 2 * pad);
    for i in 0..pad {
        s.push(2.0 * x[0] - x[pad - i]);
    }
    s.extend_from_slice(x);
    for i in 0..pad {
        s.push(2.0 * x[n - 1] - x[n - 2 - i]);
    }
    s
}

/// The cut-off OpenSim actually uses: `fc`, or `0.49 / dt` when `fc` is at
/// or above the Nyquist frequency `0.5 / dt`.
pub fn effective_cutoff_hz(dt_s: f64, fc_hz: f64) -> f64 {
    let fs = 1.0 / dt_s;
    if fc_hz >= 0.5 * fs { 0.49 * fs } else { fc_hz }
}

/// Zero-phase third-order Butterworth low-pass of a uniformly sampled
/// signal (sample interval `dt_s`, cut-off `fc_hz`), as OpenSim's
/// `Signal::LowpassIIR`.
pub fn lowpass_iir(dt_s: f64, fc_hz: f64, x: &[f64]) -> Result<Vec<f64>, IdError> {
    if !(dt_s > 0.0) || !dt_s.is_finite() {
        return Err(IdError::SampleInterval { dt_s });
    }
    if !(fc_hz >= 0.0) || !fc_hz.is_finite() {
        return Err(IdError::Cutoff { cutoff_hz: fc_hz });
    }
    if x.len() < 4 {
        return Err(IdError::TooFewSamples { samples: x.len(), min: 4 });
    }
    let (b, a) = butterworth3(dt_s, fc_hz);
    let pass = |x: &[f64]| -> Vec<f64> {
        let mut y = x.to_vec();
        for i in 3..x.len() {
            y[i] = b[0] * x[i] + b[1] * x[i - 1] + b[2] * x[i - 2] + b[3] * x[i - 3] - a[1] * y[i - 1] - a[2] * y[i - 2] - a[3] * y[i - 3];
        }
        y
    };
    let mut y = pass(x);
    y.reverse();
    let mut z = pass(&y);
    z.reverse();
    Ok(z)
}

/// The coefficients `(b, a)` of OpenSim's third-order Butterworth section
/// (`Signal::LowpassIIR`) for the cut-off [`effective_cutoff_hz`].
fn butterworth3(dt_s: f64, fc_hz: f64) -> ([f64; 4], [f64; 4]) {
    let fc = effective_cutoff_hz(dt_s, fc_hz);
    let wa = (std::f64::consts::PI * fc * dt_s).tan();
    let (wa2, wa3) = (wa * wa, wa * wa * wa);
    let den = (wa + 1.0) * (wa2 + wa + 1.0);
    let b = [wa3 / den, 3.0 * wa3 / den, 3.0 * wa3 / den, wa3 / den];
    let a = [1.0, (3.0 * wa3 + 2.0 * wa2 - 2.0 * wa - 3.0) / den, (3.0 * wa3 - 2.0 * wa2 - 2.0 * wa + 3.0) / den, (wa - 1.0) * (wa2 - wa + 1.0) / den];
    (b, a)
}

/// [`lowpass_iir`] of several columns, in place, bit for bit the
/// column-by-column filter. The recursion of one column is a chain
/// of dependent operations; [`LANES`] columns run side by side so that
/// their chains overlap (each column sees exactly its own operations, in
/// the same order).
pub fn lowpass_iir_columns(dt_s: f64, fc_hz: f64, columns: &mut [Vec<f64>]) -> Result<(), IdError> {
    if !(dt_s > 0.0) || !dt_s.is_finite() {
        return Err(IdError::SampleInterval { dt_s });
    }
    if !(fc_hz >= 0.0) || !fc_hz.is_finite() {
        return Err(IdError::Cutoff { cutoff_hz: fc_hz });
    }
    let Some(n) = columns.first().map(Vec::len) else { return Ok(()) };
    if columns.iter().any(|c| c.len() != n) {
        // Columns of different lengths: one at a time.
        for c in columns.iter_mut() {
            *c = lowpass_iir(dt_s, fc_hz, c)?;
        }
        return Ok(());
    }
    if n < 4 {
        return Err(IdError::TooFewSamples { samples: n, min: 4 });
    }
    let (b, a) = butterworth3(dt_s, fc_hz);
    // x: the input, lane-interleaved; y: the forward pass; z: the backward
    // pass (the forward pass of the reversed signal, read backwards).
    let mut x = vec![[0.0f64; LANES]; n];
    let mut y = vec![[0.0f64; LANES]; n];
    for group in columns.chunks_mut(LANES) {
        let w = group.len();
        for (i, xi) in x.iter_mut().enumerate() {
            for (l, c) in group.iter().enumerate() {
                xi[l] = c[i];
            }
        }
        y[..3].copy_from_slice(&x[..3]);
        for i in 3..n {
            let mut v = [0.0; LANES];
            for l in 0..LANES {
                v[l] = b[0] * x[i][l] + b[1] * x[i - 1][l] + b[2] * x[i - 2][l] + b[3] * x[i - 3][l]
                    - a[1] * y[i - 1][l]
                    - a[2] * y[i - 2][l]
                    - a[3] * y[i - 3][l];
            }
            y[i] = v;
        }
        // The backward pass into x (no longer needed).
        let z = &mut x;
        z[n - 3..].copy_from_slice(&y[n - 3..]);
        for i in (0..n - 3).rev() {
            let mut v = [0.0; LANES];
            for l in 0..LANES {
                v[l] = b[0] * y[i][l] + b[1] * y[i + 1][l] + b[2] * y[i + 2][l] + b[3] * y[i + 3][l]
                    - a[1] * z[i + 1][l]
                    - a[2] * z[i + 2][l]
                    - a[3] * z[i + 3][l];
            }
            z[i] = v;
        }
        for (l, c) in group.iter_mut().enumerate().take(w) {
            for (ci, zi) in c.iter_mut().zip(z.iter()) {
                *ci = zi[l];
            }
        }
    }
    Ok(())
}

/// Columns filtered side by side by [`lowpass_iir_columns`].
const LANES: usize = 4;

/// Smallest time step of a time column (∞ for fewer than two samples).
pub fn min_time_step(t: &[f64]) -> f64 {
    t.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min)
}

/// Columns resampled by OpenSim's `Storage::resample(dt, 5)`: returns the
/// new time grid, the new columns and the step actually used.
pub fn resample_quintic(t: &[f64], columns: &[Vec<f64>], dt_s: f64) -> Result<(Vec<f64>, Vec<Vec<f64>>, f64), IdError> {
    let (times, dt) = resample_grid(t, dt_s);
    let out = resample_quintic_at(t, columns, &times)?;
    Ok((times, out, dt))
}

/// The time grid of [`resample_quintic`] over the span of `t`, and the step
/// actually used.
pub fn resample_grid(t: &[f64], dt_s: f64) -> (Vec<f64>, f64) {
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let mut dt = dt_s;
    const MAX_SAMPLES: f64 = 100_000.0;
    if (t1 - t0) / dt > MAX_SAMPLES {
        dt = (t1 - t0) / MAX_SAMPLES;
    }
    let mut times = Vec::new();
    let mut x = t0;
    while x <= t1 {
        times.push(x);
        x += dt;
    }
    (times, dt)
}

/// The columns (sampled at `t`) interpolated by their quintic splines at
/// `times` (the grid of [`resample_grid`]).
pub fn resample_quintic_at(t: &[f64], columns: &[Vec<f64>], times: &[f64]) -> Result<Vec<Vec<f64>>, IdError> {
    let refs: Vec<&[f64]> = columns.iter().map(|c| c.as_slice()).collect();
    // The grid lies inside the data's span, where values need only the
    // values' coefficients.
    let spl = NaturalSplineSet::fit_values(3, t, &refs)?;
    // Every column at each time at once (one knot-span search per time),
    // bit for bit the per-column evaluation.
    let mut out: Vec<Vec<f64>> = columns.iter().map(|_| Vec::with_capacity(times.len())).collect();
    let mut row = vec![0.0; columns.len()];
    for &x in times {
        spl.eval_columns(0, x, &mut row);
        for (o, v) in out.iter_mut().zip(&row) {
            o.push(*v);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pad_reflects_and_negates() {
        let x = [1.0, 2.0, 4.0, 7.0];
        assert_eq!(pad(&x, 2), vec![-2.0, 0.0, 1.0, 2.0, 4.0, 7.0, 10.0, 12.0]);
        // Uniform time stays uniform.
        let t = [0.0, 0.1, 0.2, 0.3, 0.4];
        let p = pad(&t, 2);
        for w in p.windows(2) {
            assert!((w[1] - w[0] - 0.1).abs() < 1e-15);
        }
        // A pad longer than the signal grows it repeatedly to the requested size.
        assert_eq!(pad(&x, 5).len(), 4 + 10);
    }

    /// Passband / stopband of the zero-phase filter against the analytic
    /// magnitude |H(e^{jωT})|² of the bilinear third-order Butterworth:
    /// |H|² = 1/(1 + (tan(ωT/2)/ω_a)⁶) per pass, squared for two passes.
    #[test]
    fn lowpass_gain_matches_butterworth_design() {
        let dt = 0.01;
        let fc = 6.0;
        let wa = (std::f64::consts::PI * fc * dt).tan();
        for f in [1.0, 6.0, 15.0] {
            let n = 4000;
            let x: Vec<f64> = (0..n).map(|i| (2.0 * std::f64::consts::PI * f * i as f64 * dt).sin()).collect();
            let y = lowpass_iir(dt, fc, &x).unwrap();
            // Amplitude in the middle (transients gone).
            let mid = &y[1000..3000];
            let amp = mid.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let r = (std::f64::consts::PI * f * dt).tan() / wa;
            let expected = 1.0 / (1.0 + r.powi(6)); // |H|² (two passes) = 1/(1 + r⁶)
            assert!((amp - expected).abs() < 2e-3, "f = {f}: {amp} vs {expected}");
        }
        // Zero phase: a filtered symmetric pulse stays symmetric.
        let x: Vec<f64> = (0..401).map(|i| (-((i as f64 - 200.0) / 20.0).powi(2)).exp()).collect();
        let y = lowpass_iir(dt, fc, &x).unwrap();
        for k in 1..60 {
            assert!((y[200 - k] - y[200 + k]).abs() < 1e-9);
        }
    }

    /// The columns filtered side by side are bit for bit the columns
    /// filtered one at a time: for a column count that is not a multiple of
    /// the lanes, for the shortest signal, and for columns of different
    /// lengths.
    #[test]
    fn columns_side_by_side_are_each_column() {
        let signal = |n: usize, c: usize| -> Vec<f64> {
            (0..n).map(|i| ((i * (c + 3)) as f64 * 0.037).sin() + 0.1 * c as f64 + if i % 7 == 0 { 0.02 } else { 0.0 }).collect()
        };
        for (n, n_cols) in [(4, 1), (5, 3), (300, 7), (1000, 9)] {
            let cols: Vec<Vec<f64>> = (0..n_cols).map(|c| signal(n, c)).collect();
            let mut together = cols.clone();
            lowpass_iir_columns(0.01, 6.0, &mut together).unwrap();
            for (c, (a, x)) in together.iter().zip(&cols).enumerate() {
                let one = lowpass_iir(0.01, 6.0, x).unwrap();
                assert!(a.iter().zip(&one).all(|(p, q)| p.to_bits() == q.to_bits()), "{n} samples, column {c}");
            }
        }
        let mut ragged = vec![signal(50, 0), signal(40, 1)];
        lowpass_iir_columns(0.01, 6.0, &mut ragged).unwrap();
        assert_eq!(ragged[1], lowpass_iir(0.01, 6.0, &signal(40, 1)).unwrap());
        assert!(matches!(lowpass_iir_columns(0.01, 6.0, &mut [vec![1.0; 3]]), Err(IdError::TooFewSamples { samples: 3, min: 4 })));
    }

    #[test]
    fn nyquist_cutoff_is_lowered() {
        assert_eq!(effective_cutoff_hz(0.01, 60.0), 49.0);
        assert_eq!(effective_cutoff_hz(0.01, 6.0), 6.0);
        assert!(matches!(lowpass_iir(0.01, 6.0, &[1.0, 2.0, 3.0]), Err(IdError::TooFewSamples { samples: 3, min: 4 })));
        assert!(matches!(lowpass_iir(0.0, 6.0, &[1.0; 10]), Err(IdError::SampleInterval { dt_s: 0.0 })));
        assert!(matches!(lowpass_iir(0.01, -1.0, &[1.0; 10]), Err(IdError::Cutoff { cutoff_hz: -1.0 })));
    }

    #[test]
    fn resampling_keeps_smooth_signals() {
        let t: Vec<f64> = (0..50).map(|i| (i as f64 * 0.01 * 1e8).round() / 1e8 + if i % 3 == 0 { 1e-9 } else { 0.0 }).collect();
        let y: Vec<f64> = t.iter().map(|x| (3.0 * x).sin()).collect();
        let dt = min_time_step(&t);
        let (tn, yn, _) = resample_quintic(&t, &[y], dt).unwrap();
        assert!(tn.len() >= 49);
        for (ti, yi) in tn.iter().zip(&yn[0]) {
            assert!((yi - (3.0 * ti).sin()).abs() < 1e-8);
        }
    }
}
