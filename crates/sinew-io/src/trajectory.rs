//! Trajectory files for the metrics, read into [`Trajectory`]: one row per
//! time sample, one column per coordinate, metres.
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
//!   [`crate::storage::read`]; the time column is the time, the other
//!   columns are data, values used as written (positions are metres; the
//!   `inDegrees` flag concerns rotational columns and is not applied here).
//! * `.trc`: marker files read by [`crate::trc::read`] (converted to
//!   metres from the file's units); marker `M` gives columns `M.X`, `M.Y`,
//!   `M.Z`.

use std::path::Path;

pub use sinew_model::table::Trajectory;

use crate::IoError;

fn is_time_label(label: &str) -> bool {
    matches!(label.trim().to_ascii_lowercase().as_str(), "time" | "time_s" | "t" | "time (s)")
}

/// Read a `.csv`, `.sto`, `.mot` or `.trc` file.
pub fn read(path: &Path) -> Result<Trajectory, IoError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    match ext.as_str() {
        "csv" => {
            let text = crate::files::read_input_string(path)?;
            parse_csv(&text, path)
        }
        "sto" | "mot" => {
            let t = crate::storage::read(path)?;
            Ok(Trajectory { path: path.to_path_buf(), labels: t.labels, time_s: Some(t.time_s), rows: t.data })
        }
        "trc" => {
            let t = crate::trc::read(path)?;
            let labels = t.marker_names.iter().flat_map(|m| ["X", "Y", "Z"].map(|a| format!("{m}.{a}"))).collect();
            let rows = t.positions_m.iter().map(|frame| frame.iter().flat_map(|p| [p.x, p.y, p.z]).collect()).collect();
            Ok(Trajectory { path: path.to_path_buf(), labels, time_s: Some(t.times_s), rows })
        }
        _ => Err(IoError::Invalid { path: path.to_path_buf(), msg: format!("unknown trajectory format '.{ext}': expected .csv, .sto, .mot or .trc") }),
    }
}

/// Parse CSV text (format in the [module docs](self)). `path` is used in
/// messages only.
pub fn parse_csv(text: &str, path: &Path) -> Result<Trajectory, IoError> {
    let csv_err = |line: usize, msg: String| IoError::Parse { path: path.to_path_buf(), line, msg };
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
    Ok(Trajectory { path: path.to_path_buf(), labels, time_s, rows })
}
