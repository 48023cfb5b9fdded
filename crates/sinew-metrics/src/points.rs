//! Validation shared by the metrics: a curve is a slice of points, each a
//! slice of coordinates (`[f64; 2]`, `[f64; 3]`, `Vec<f64>`, ...).

use crate::MetricsError;

/// Check that `curve` is non-empty, every point has the dimension of the
/// first, and every coordinate is finite. Returns the dimension.
pub(crate) fn check_curve<P: AsRef<[f64]>>(what: &str, curve: &[P]) -> Result<usize, MetricsError> {
    let first = curve.first().ok_or_else(|| MetricsError::Empty { what: what.to_string() })?;
    let dim = first.as_ref().len();
    if dim == 0 {
        return Err(MetricsError::Dimension { what: what.to_string(), index: 0, expected: 1, found: 0 });
    }
    for (index, p) in curve.iter().enumerate() {
        let p = p.as_ref();
        if p.len() != dim {
            return Err(MetricsError::Dimension { what: what.to_string(), index, expected: dim, found: p.len() });
        }
        if let Some((axis, &value)) = p.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(MetricsError::NonFinite { what: what.to_string(), index, axis, value });
        }
    }
    Ok(dim)
}

/// Check two curves of the same dimension; returns the dimension.
pub(crate) fn check_pair<P: AsRef<[f64]>, Q: AsRef<[f64]>>(what: &str, reference: &[P], candidate: &[Q]) -> Result<usize, MetricsError> {
    let d_ref = check_curve(&format!("{what}: reference"), reference)?;
    let d_cand = check_curve(&format!("{what}: candidate"), candidate)?;
    if d_ref != d_cand {
        return Err(MetricsError::Dimension { what: format!("{what}: candidate"), index: 0, expected: d_ref, found: d_cand });
    }
    Ok(d_ref)
}

/// Check two curves that must also be sample-aligned (same length).
pub(crate) fn check_aligned<P: AsRef<[f64]>, Q: AsRef<[f64]>>(what: &str, reference: &[P], candidate: &[Q]) -> Result<usize, MetricsError> {
    let dim = check_pair(what, reference, candidate)?;
    if reference.len() != candidate.len() {
        return Err(MetricsError::LengthMismatch { what: what.to_string(), reference: reference.len(), candidate: candidate.len() });
    }
    Ok(dim)
}

/// Euclidean distance between two points of equal dimension.
pub fn euclidean(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}
