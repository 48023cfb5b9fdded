//! Trajectories read from files, for the metrics: one row per time sample,
//! one column per coordinate, metres.
//!
//! Formats, chosen by the file extension:
//!
//! * `.csv`: a header row of column labels, then one row of numbers per
//!   sample; comma-separated, blank lines and lines starting with `#`
//!   ignored. A column labelled `time`, `time_s`, `t` or `time (s)` (any
//!   case) is the time column, seconds; all others are data columns.
//!
//!   ```text
//!   time,hand_x,hand_y,hand_z
//!   0.00,0.5500,0.0000,0.0
//!   0.25,0.5499,0.0088,0.0
//!   ```
//!
//! * `.sto` / `.mot`: OpenSim storage files read by
//!   [`sinew_io::storage::read`]; the time column is the time, the other
//!   columns are data, values used as written (positions are metres; the
//!   `inDegrees` flag concerns rotational columns and is not applied here).
//! * `.trc`: marker files read by [`sinew_io::trc::read`] (converted to
//!   metres from the file's units); marker `M` gives columns `M.X`, `M.Y`,
//!   `M.Z`.
//!
//! Two trajectories are compared row by row ([`load_aligned`]): they must
//! have the same number of rows, and where both have times, equal times.

use std::path::{Path, PathBuf};

use crate::MetricsError;

/// Times closer than this are the same sample. Text files print times with
/// about 8 significant digits (OpenSim writes `0.00833333`), so exact
/// equality would reject files written by different tools.
pub const TIME_TOLERANCE_S: f64 = 1e-6;

/// A table of samples read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The file it was read from (for messages).
    pub path: PathBuf,
    /// Data column labels (the time column excluded).
    pub labels: Vec<String>,
    /// Time of each row, seconds, if the file has a time column.
    pub time_s: Option<Vec<f64>>,
    /// `[row][column]`, columns in the order of `labels`.
    pub rows: Vec<Vec<f64>>,
}

fn is_time_label(label: &str) -> bool {
    matches!(label.trim().to_ascii_lowercase().as_str(), "time" | "time_s" | "t" | "time (s)")
}

impl Trajectory {
    /// Read a `.csv`, `.sto`, `.mot` or `.trc` file.
    pub fn read(path: &Path) -> Result<Self, MetricsError> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "csv" => {
                let text = std::fs::read_to_string(path).map_err(|source| sinew_io::IoError::Read { path: path.to_path_buf(), source })?;
                Self::parse_csv(&text, path)
            }
            "sto" | "mot" => {
                let t = sinew_io::storage::read(path)?;
                Ok(Self { path: path.to_path_buf(), labels: t.labels, time_s: Some(t.time_s), rows: t.data })
            }
            "trc" => {
                let t = sinew_io::trc::read(path)?;
                let labels = t.marker_names.iter().flat_map(|m| ["X", "Y", "Z"].map(|a| format!("{m}.{a}"))).collect();
                let rows = t.positions_m.iter().map(|frame| frame.iter().flat_map(|p| [p.x, p.y, p.z]).collect()).collect();
                Ok(Self { path: path.to_path_buf(), labels, time_s: Some(t.times_s), rows })
            }
            _ => Err(MetricsError::File { path: path.to_path_buf(), msg: format!("unknown trajectory format '.{ext}': expected .csv, .sto, .mot or .trc") }),
        }
    }

    /// Parse CSV text (format in the [module docs](self)). `path` is used in
    /// messages only.
    pub fn parse_csv(text: &str, path: &Path) -> Result<Self, MetricsError> {
        let csv_err = |line: usize, msg: String| MetricsError::Csv { path: path.to_path_buf(), line, msg };
        let mut reader = csv::ReaderBuilder::new().has_headers(true).flexible(true).trim(csv::Trim::All).comment(Some(b'#')).from_reader(text.as_bytes());
        let header = reader.headers().map_err(|e| csv_err(1, format!("cannot read the header row: {e}")))?.clone();
        if header.is_empty() || header.iter().all(|h| h.is_empty()) {
            return Err(csv_err(1, "expected a header row of column labels".into()));
        }
        let header_line = header.position().map(|p| p.line() as usize).unwrap_or(1);
        let time_col = header.iter().position(is_time_label);
        let labels: Vec<String> = header.iter().enumerate().filter(|(i, _)| Some(*i) != time_col).map(|(_, h)| h.to_string()).collect();
        if labels.is_empty() {
            return Err(csv_err(header_line, "the header has no data columns (only a time column)".into()));
        }
        let mut time_s = time_col.map(|_| Vec::new());
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map(|p| p.line() as usize).unwrap_or(0);
                csv_err(line, format!("cannot read the row: {e}"))
            })?;
            let line = record.position().map(|p| p.line() as usize).unwrap_or(0);
            if record.len() != header.len() {
                return Err(csv_err(line, format!("expected {} cells as in the header, found {}", header.len(), record.len())));
            }
            let mut row = Vec::with_capacity(labels.len());
            for (i, cell) in record.iter().enumerate() {
                let v: f64 = cell.parse().map_err(|_| csv_err(line, format!("column '{}': expected a number, found '{cell}'", &header[i])))?;
                if !v.is_finite() {
                    return Err(csv_err(line, format!("column '{}': value '{cell}' is not finite", &header[i])));
                }
                if Some(i) == time_col {
                    time_s.as_mut().expect("time column present").push(v);
                } else {
                    row.push(v);
                }
            }
            rows.push(row);
        }
        if rows.is_empty() {
            return Err(csv_err(header_line, "no data rows after the header".into()));
        }
        Ok(Self { path: path.to_path_buf(), labels, time_s, rows })
    }

    /// The points made of the named columns, in the given order.
    pub fn select(&self, columns: &[String]) -> Result<Vec<Vec<f64>>, MetricsError> {
        let idx = columns
            .iter()
            .map(|c| {
                self.labels.iter().position(|l| l == c).ok_or_else(|| MetricsError::MissingColumn {
                    path: self.path.clone(),
                    column: c.clone(),
                    available: self.labels.join(", "),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(self.rows.iter().map(|r| idx.iter().map(|&i| r[i]).collect()).collect())
    }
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

/// Read two files and select `columns` from the reference and
/// `candidate_columns` (default: the same names) from the candidate. With no
/// `columns`, all data columns of the reference are used. Errors if a column
/// is missing, the row counts differ (naming both files), or two rows have
/// different times.
pub fn load_aligned(
    reference_path: &Path,
    candidate_path: &Path,
    columns: Option<&[String]>,
    candidate_columns: Option<&[String]>,
) -> Result<AlignedPair, MetricsError> {
    let reference = Trajectory::read(reference_path)?;
    let candidate = Trajectory::read(candidate_path)?;
    align(&reference, &candidate, columns, candidate_columns)
}

/// [`load_aligned`] on trajectories already read.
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
    Ok(AlignedPair { reference: reference.select(&columns)?, candidate: candidate.select(&candidate_columns)?, columns, candidate_columns })
}
