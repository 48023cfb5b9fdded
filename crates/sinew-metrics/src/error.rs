//! The one error type of `sinew-metrics`.

use std::path::PathBuf;

/// Everything that can go wrong computing a metric or aligning two trajectories.
/// File variants name the file (and line/column where there is one) and say
/// what was expected.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MetricsError {
    /// A curve or series with no samples.
    #[error("{what} is empty: at least one sample is needed")]
    Empty { what: String },
    /// Two series that must be sample-aligned have different lengths.
    #[error("{what}: the reference has {reference} samples but the candidate has {candidate}; the rows must be time-aligned")]
    LengthMismatch { what: String, reference: usize, candidate: usize },
    /// A point whose dimension differs from the first point's.
    #[error("{what}: point {index} has {found} coordinates, expected {expected}")]
    Dimension { what: String, index: usize, expected: usize, found: usize },
    /// NaN or infinity in an input.
    #[error("{what}: point {index}, coordinate {axis} is not finite ({value})")]
    NonFinite { what: String, index: usize, axis: usize, value: f64 },
    /// R² is undefined when the reference does not vary (SS_tot = 0).
    #[error("R² is undefined for {axis}: the reference is constant (total sum of squares is 0)")]
    ZeroVariance { axis: String },
    /// A mobility count that the formula does not accept.
    #[error("mobility: {msg}")]
    Mobility { msg: String },
    /// A requested column is not in a file.
    #[error("{}: no column '{column}'; the file has: {available}", path.display())]
    MissingColumn { path: PathBuf, column: String, available: String },
    /// A whole-file problem (unknown extension, no data columns, ...).
    #[error("{}: {msg}", path.display())]
    File { path: PathBuf, msg: String },
    /// The two trajectory files do not have the same number of rows.
    #[error("{} has {reference_rows} rows but {} has {candidate_rows}; the trajectories must be time-aligned row by row", reference.display(), candidate.display())]
    RowCount { reference: PathBuf, reference_rows: usize, candidate: PathBuf, candidate_rows: usize },
    /// The two trajectory files have different times in the same row.
    #[error("row {row} (1-based data row): {} has time {reference_time_s} s but {} has {candidate_time_s} s; the trajectories must be time-aligned row by row", reference.display(), candidate.display())]
    TimeMismatch { reference: PathBuf, candidate: PathBuf, row: usize, reference_time_s: f64, candidate_time_s: f64 },
}
