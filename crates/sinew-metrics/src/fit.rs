//! Goodness of fit between a reference trajectory `y` (e.g. the human hand)
//! and a candidate `ŷ` (e.g. a mechanism's end point), sampled at the same
//! `n` times, each sample a point with axes `k = 1 … d`.
//!
//! # Coefficient of determination R²
//!
//! Per axis `k` (the paper's eq. 2, one axis at a time):
//!
//! ```text
//! R²_k = 1 − SS_res,k / SS_tot,k
//! SS_res,k = Σ_i (y_ik − ŷ_ik)²      SS_tot,k = Σ_i (y_ik − ȳ_k)²,  ȳ_k = (1/n) Σ_i y_ik
//! ```
//!
//! i.e. the total sum of squares is taken about the **reference's** mean on
//! that axis, and `ŷ` is used as it is (no regression is fitted). R²_k ≤ 1,
//! equals 1 only for `ŷ = y`, and is negative when `ŷ` is worse than the
//! constant `ȳ_k`.
//!
//! **Pooled** (Sinew's single number for a multi-axis trajectory): the sums
//! are added over the axes before the ratio,
//!
//! ```text
//! R²_pooled = 1 − Σ_k SS_res,k / Σ_k SS_tot,k = 1 − Σ_i ‖y_i − ŷ_i‖² / Σ_i ‖y_i − ȳ‖²
//! ```
//!
//! (ȳ the mean point). It is a weighted mean of the R²_k with weights
//! SS_tot,k, and is unchanged by any rigid motion applied to both curves.
//!
//! **Flattened** (offered because Han, Feng & Zhu appears to use it, see
//! `han_feng_zhu`): all `n·d` coordinates are treated as one series with a single
//! grand mean `ȳ_all`, `SS_tot,flat = Σ_k Σ_i (y_ik − ȳ_all)²`. Since
//! `SS_tot,flat = Σ_k SS_tot,k + n Σ_k (ȳ_k − ȳ_all)²`, flattened R² ≥ pooled
//! R², and it depends on where the coordinate origin is — the gap between the
//! axes' means counts as "explained" variance. This is what `1 − sum((y(:) −
//! yhat(:)).^2) / sum((y(:) − mean(y(:))).^2)` gives in MATLAB.
//!
//! # Squared Pearson correlation r²
//!
//! `r_k = Σ_i (y_ik − ȳ_k)(ŷ_ik − ŷ̄_k) / √(SS_tot,k · Σ_i (ŷ_ik − ŷ̄_k)²)`.
//! r²_k is the R² of the least-squares *affine* fit `y ≈ a + b ŷ`, so it
//! ignores offset and scale errors of the candidate; R²_k uses `ŷ` as given
//! (the affine map with a = 0, b = 1), hence `R²_k ≤ r²_k`, with equality only
//! when the least-squares fit is the identity. A candidate shifted by a
//! constant has r² = 1 but R² < 1.
//!
//! # RMSE
//!
//! Per axis `RMSE_k = √((1/n) Σ_i (y_ik − ŷ_ik)²)`; the Euclidean (3-D for
//! three axes) `RMSE = √((1/n) Σ_i ‖y_i − ŷ_i‖²) = √(Σ_k RMSE_k²)`. Units
//! of the coordinates (metres).

use crate::MetricsError;
use crate::points::{check_aligned, euclidean};

/// R² of a candidate against a reference, see the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct RSquared {
    /// R²_k per axis; `None` where the reference is constant on that axis
    /// (SS_tot,k = 0, R² undefined).
    pub per_axis: Vec<Option<f64>>,
    /// 1 − Σ_k SS_res,k / Σ_k SS_tot,k (each axis about its own mean).
    pub pooled: f64,
    /// 1 − Σ SS_res / SS_tot about one grand mean of all coordinates.
    pub flattened: f64,
}

/// Root-mean-square error per axis and Euclidean, in coordinate units.
#[derive(Debug, Clone, PartialEq)]
pub struct Rmse {
    pub per_axis: Vec<f64>,
    /// √(Σ_k RMSE_k²), the RMS of the point-to-point distance.
    pub euclidean: f64,
}

fn axis_mean<P: AsRef<[f64]>>(c: &[P], k: usize) -> f64 {
    c.iter().map(|p| p.as_ref()[k]).sum::<f64>() / c.len() as f64
}

fn axis_name(k: usize) -> String {
    match k {
        0 => "axis 0 (x)".into(),
        1 => "axis 1 (y)".into(),
        2 => "axis 2 (z)".into(),
        _ => format!("axis {k}"),
    }
}

/// R² per axis, pooled and flattened. Errors if the curves are empty, not
/// aligned, non-finite, or the reference is constant on every axis.
///
/// ```
/// let y = [[0.0, 0.0], [1.0, 2.0], [2.0, 4.0]];
/// let yhat = [[0.0, 0.0], [1.0, 2.0], [2.0, 4.0]];
/// let r2 = sinew_metrics::r_squared(&y, &yhat).unwrap();
/// assert_eq!(r2.pooled, 1.0);
/// ```
pub fn r_squared<P: AsRef<[f64]>, Q: AsRef<[f64]>>(reference: &[P], candidate: &[Q]) -> Result<RSquared, MetricsError> {
    let dim = check_aligned("R²", reference, candidate)?;
    let n = reference.len();
    let mut per_axis = Vec::with_capacity(dim);
    let (mut res_sum, mut tot_sum) = (0.0, 0.0);
    for k in 0..dim {
        let mean = axis_mean(reference, k);
        let (mut res, mut tot) = (0.0, 0.0);
        for i in 0..n {
            let y = reference[i].as_ref()[k];
            let e = y - candidate[i].as_ref()[k];
            res += e * e;
            tot += (y - mean) * (y - mean);
        }
        per_axis.push((tot > 0.0).then(|| 1.0 - res / tot));
        res_sum += res;
        tot_sum += tot;
    }
    if tot_sum <= 0.0 {
        return Err(MetricsError::ZeroVariance { axis: "every axis".into() });
    }
    let grand_mean = reference.iter().flat_map(|p| p.as_ref().iter().copied()).sum::<f64>() / (n * dim) as f64;
    let tot_flat: f64 = reference.iter().flat_map(|p| p.as_ref().iter()).map(|&y| (y - grand_mean) * (y - grand_mean)).sum();
    Ok(RSquared { per_axis, pooled: 1.0 - res_sum / tot_sum, flattened: 1.0 - res_sum / tot_flat })
}

/// R² of one axis alone; errors if the reference is constant on it.
pub fn r_squared_axis<P: AsRef<[f64]>, Q: AsRef<[f64]>>(reference: &[P], candidate: &[Q], axis: usize) -> Result<f64, MetricsError> {
    let dim = check_aligned("R²", reference, candidate)?;
    if axis >= dim {
        return Err(MetricsError::Dimension { what: "R²: requested axis".into(), index: axis, expected: dim, found: axis + 1 });
    }
    let mean = axis_mean(reference, axis);
    let (mut res, mut tot) = (0.0, 0.0);
    for (y, c) in reference.iter().zip(candidate) {
        let y = y.as_ref()[axis];
        let e = y - c.as_ref()[axis];
        res += e * e;
        tot += (y - mean) * (y - mean);
    }
    if tot > 0.0 { Ok(1.0 - res / tot) } else { Err(MetricsError::ZeroVariance { axis: axis_name(axis) }) }
}

/// Pearson's correlation coefficient of two equally long series,
/// `r = Σ(aᵢ−ā)(bᵢ−b̄) / √(Σ(aᵢ−ā)² Σ(bᵢ−b̄)²)`; `None` where either is
/// constant (or the lengths differ, or both are empty).
pub fn pearson_r(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() != b.len() || a.is_empty() {
        return None;
    }
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (da, db) = (x - ma, y - mb);
        sab += da * db;
        saa += da * da;
        sbb += db * db;
    }
    (saa > 0.0 && sbb > 0.0).then(|| sab / (saa * sbb).sqrt())
}

/// Squared Pearson correlation per axis ([`pearson_r`]²); `None` where the
/// reference or the candidate is constant on that axis.
pub fn pearson_r2<P: AsRef<[f64]>, Q: AsRef<[f64]>>(reference: &[P], candidate: &[Q]) -> Result<Vec<Option<f64>>, MetricsError> {
    let dim = check_aligned("Pearson r²", reference, candidate)?;
    Ok((0..dim)
        .map(|k| {
            let a: Vec<f64> = reference.iter().map(|p| p.as_ref()[k]).collect();
            let b: Vec<f64> = candidate.iter().map(|q| q.as_ref()[k]).collect();
            pearson_r(&a, &b).map(|r| r * r)
        })
        .collect())
}

/// RMSE per axis and Euclidean.
pub fn rmse<P: AsRef<[f64]>, Q: AsRef<[f64]>>(reference: &[P], candidate: &[Q]) -> Result<Rmse, MetricsError> {
    let dim = check_aligned("RMSE", reference, candidate)?;
    let n = reference.len() as f64;
    let per_axis: Vec<f64> = (0..dim)
        .map(|k| {
            let ss: f64 = reference
                .iter()
                .zip(candidate)
                .map(|(y, c)| {
                    let e = y.as_ref()[k] - c.as_ref()[k];
                    e * e
                })
                .sum();
            (ss / n).sqrt()
        })
        .collect();
    let euclidean = per_axis.iter().map(|r| r * r).sum::<f64>().sqrt();
    Ok(Rmse { per_axis, euclidean })
}

/// The largest and the mean point-to-point distance `‖y_i − ŷ_i‖` of two
/// time-aligned curves.
pub fn pointwise_distance<P: AsRef<[f64]>, Q: AsRef<[f64]>>(reference: &[P], candidate: &[Q]) -> Result<(f64, f64), MetricsError> {
    check_aligned("point distance", reference, candidate)?;
    let d: Vec<f64> = reference.iter().zip(candidate).map(|(a, b)| euclidean(a.as_ref(), b.as_ref())).collect();
    let max = d.iter().copied().fold(0.0, f64::max);
    Ok((max, d.iter().sum::<f64>() / d.len() as f64))
}
