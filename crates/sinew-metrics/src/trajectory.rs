//! Two trajectories compared row by row ([`align`]): column selection and
//! the time alignment checks. The files are read by `sinew-io`'s
//! `trajectory` module (`.csv`, `.sto`/`.mot`, `.trc`).
//!
//! Two trajectories must have the same number of rows, and where both have
//! times, equal times.

pub use sinew_model::table::Trajectory;

use crate::MetricsError;

/// Times closer than this are the same sample. Text files print times with
/// about 8 significant digits (OpenSim writes `0.00833333`), so exact
/// equality would reject files written by different tools.
pub const TIME_TOLERANCE_S: f64 = 1e-6;

/// The points of `t` made of the named columns, in the given order.
pub fn select(t: &Trajectory, columns: &[String]) -> Result<Vec<Vec<f64>>, MetricsError> {
    let idx = columns
        .iter()
        .map(|c| {
            t.labels.iter().position(|l| l == c).ok_or_else(|| MetricsError::MissingColumn {
                path: t.path.clone(),
                column: c.clone(),
                available: t.labels.join(", "),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(t.rows.iter().map(|r| idx.iter().map(|&i| r[i]).collect()).collect())
}

/// Two trajectories reduced to the chosen columns and checked to be
/// row-aligned.
#[derive(Debug, Clone, PartialEq)]
pub struct AlignedPair {
    /// Columns taken from the reference.
    pub columns: Vec<String>,
    /// Columns taken from the candidate (same count, same order).
    pub candidate_columns: Vec<String>,
    pub reference: Vec<Vec<f64>>,
    pub candidate: Vec<Vec<f64>>,
}

/// Select `columns` from the reference and `candidate_columns` (default:
/// the same names) from the candidate. With no `columns`, all data columns
/// of the reference are used. Errors if a column is missing, the row counts
/// differ (naming both files), or two rows have different times.
pub fn align(
    reference: &Trajectory,
    candidate: &Trajectory,
    columns: Option<&[String]>,
    candidate_columns: Option<&[String]>,
) -> Result<AlignedPair, MetricsError> {
    let columns: Vec<String> = columns.map(<[String]>::to_vec).unwrap_or_else(|| reference.labels.clone());
    let candidate_columns: Vec<String> = candidate_columns.map(<[String]>::to_vec).unwrap_or_else(|| columns.clone());
    if columns.is_empty() {
        return Err(MetricsError::File { path: reference.path.clone(), msg: "no columns selected".into() });
    }
    if candidate_columns.len() != columns.len() {
        return Err(MetricsError::File {
            path: candidate.path.clone(),
            msg: format!("{} candidate columns were named but {} reference columns ({})", candidate_columns.len(), columns.len(), columns.join(", ")),
        });
    }
    if reference.rows.len() != candidate.rows.len() {
        return Err(MetricsError::RowCount {
            reference: reference.path.clone(),
            reference_rows: reference.rows.len(),
            candidate: candidate.path.clone(),
            candidate_rows: candidate.rows.len(),
        });
    }
    if let (Some(tr), Some(tc)) = (&reference.time_s, &candidate.time_s)
        && let Some(row) = tr.iter().zip(tc).position(|(a, b)| (a - b).abs() > TIME_TOLERANCE_S)
    {
        return Err(MetricsError::TimeMismatch {
            reference: reference.path.clone(),
            candidate: candidate.path.clone(),
            row: row + 1,
            reference_time_s: tr[row],
            candidate_time_s: tc[row],
        });
    }
    Ok(AlignedPair { reference: select(reference, &columns)?, candidate: select(candidate, &candidate_columns)?, columns, candidate_columns })
}
