//! OpenSim storage tables: `.mot` (motions) and `.sto` (results), as read
//! by OpenSim's `Storage` class and `TimeSeriesTable` (`STOFileAdapter`).
//!
//! # Format
//!
//! A header ending in a line `endheader`, a row of column labels (the first
//! is the time column), then one row of numbers per time. Cells are
//! tab-separated (or, in lines without tabs, blank-separated):
//!
//! ```text
//! Coordinates
//! version=1
//! nRows=2
//! nColumns=3
//! inDegrees=yes
//! endheader
//! time	r_shoulder_elev	r_elbow_flex
//!       0.00000000	     -0.03394423	     -0.05440752
//!       0.00833333	     -0.03657365	      0.01417949
//! ```
//!
//! Header variants accepted:
//! * the first line is the table name unless it is a `key=value` line or
//!   `endheader` (new files may have no name line);
//! * `version=`, `nRows=`, `nColumns=` (counts the time column),
//!   `inDegrees=yes|no`, `DataType=double`, `OpenSimVersion=...`, in any
//!   order, with blank and free-text lines in between;
//! * old SIMM motion headers: `name <name>`, `datarows <n>`,
//!   `datacolumns <n>`, `range <t0> <t1>`.
//!
//! The data rows win over `nRows`/`datarows` and the label row over
//! `nColumns`/`datacolumns`. Values are kept as written: angles stay in
//! degrees when the file is in degrees; use
//! [`StorageTable::convert_to_radians`] to convert the rotational columns,
//! `q_rad = q_deg · π/180`.
//!
//! The writer writes the header OpenSim 4.6's `Storage::print` writes (name
//! line, `version=1`, `nRows`, `nColumns`, `inDegrees`, the other header
//! lines, `endheader`), tab-separated labels and rows, and every number as
//! the shortest text that reads back to the same `f64`. One exception keeps
//! a file's meaning: a table read from an old file that declares neither
//! `version` nor `inDegrees` is written with an old header (no `version=`,
//! no `inDegrees=`), because OpenSim decides the angle unit of such files by
//! their extension (see [`StorageTable::assumed_in_degrees_for`]).
//!
//! Reference: opensim-core 4.6 `OpenSim/Common/Storage.cpp`,
//! `OpenSim/Common/STOFileAdapter.cpp`.
#![allow(clippy::tabs_in_doc_comments)] // the samples are tab-separated, like the format

use std::collections::HashMap;
use std::path::Path;

use crate::IoError;
use crate::text::{numbered_lines, parse_ascii_row, parse_err, parse_f64, push_f64, read_text, show, split_cells_trimmed, split_cells_trimmed_into};

pub use sinew_model::table::StorageTable;

/// Read a `.mot`/`.sto` file.
pub fn read(path: &Path) -> Result<StorageTable, IoError> {
    parse(&read_text(path)?, path)
}

/// A header line `key=value` (key: one word) or SIMM `key value`.
fn key_value(line: &str) -> Option<(&str, &str)> {
    if let Some((k, v)) = line.split_once('=') {
        let k = k.trim();
        if !k.is_empty() && !k.contains(char::is_whitespace) {
            return Some((k, v.trim()));
        }
        return None;
    }
    let (k, v) = line.split_once(char::is_whitespace)?;
    const SIMM: [&str; 3] = ["datarows", "datacolumns", "name"];
    SIMM.iter().any(|s| s.eq_ignore_ascii_case(k)).then(|| (k, v.trim()))
}

/// Parse the text of a `.mot`/`.sto` file. `path` is used only in error
/// messages.
pub fn parse(text: &str, path: &Path) -> Result<StorageTable, IoError> {
    let lines = numbered_lines(text);
    let end = lines
        .iter()
        .position(|(_, l)| l.trim().eq_ignore_ascii_case("endheader"))
        .ok_or_else(|| parse_err(path, lines.len() + 1, "file ends inside the header: no 'endheader' line was found"))?;

    let mut name = String::new();
    let mut version = None;
    let mut in_degrees = None;
    let mut header_lines = Vec::new();
    for (i, &(ln, raw)) in lines[..end].iter().enumerate() {
        let line = raw.trim_end();
        let kv = key_value(line.trim_start());
        if i == 0 {
            match kv {
                Some((k, v)) if k.eq_ignore_ascii_case("name") => {
                    name = v.to_string();
                    continue;
                }
                Some(_) => {}
                None => {
                    name = line.trim().to_string();
                    continue;
                }
            }
        }
        let Some((key, value)) = kv else {
            header_lines.push(line.to_string());
            continue;
        };
        let count =
            |what: &str| value.parse::<usize>().map_err(|_| parse_err(path, ln, format!("{what}: expected a whole number >= 0, found {}", show(value))));
        match key.to_ascii_lowercase().as_str() {
            "version" => version = Some(value.parse::<i32>().map_err(|_| parse_err(path, ln, format!("version: expected an integer, found {}", show(value))))?),
            "indegrees" => {
                in_degrees = Some(match value.to_ascii_lowercase().as_str() {
                    "yes" | "true" => true,
                    "no" | "false" => false,
                    _ => {
                        return Err(parse_err(path, ln, format!("inDegrees: expected yes or no, found {}", show(value))));
                    }
                })
            }
            // Counts are checked for form only: the data decide the shape.
            "nrows" | "datarows" | "ncolumns" | "datacolumns" => {
                count(key)?;
            }
            "datatype" => {
                if !value.eq_ignore_ascii_case("double") {
                    return Err(parse_err(path, ln, format!("DataType {}: only tables of scalars (double) are supported", show(value))));
                }
                header_lines.push(line.to_string());
            }
            _ => header_lines.push(line.to_string()),
        }
    }

    // Column labels: the first non-blank line after endheader.
    let mut rest = lines[end + 1..].iter().filter(|(_, l)| !l.trim().is_empty());
    let Some(&(label_ln, label_line)) = rest.next() else {
        return Err(parse_err(path, lines.len() + 1, "file ends after 'endheader': expected the column labels (time ...)"));
    };
    let all_labels = split_cells_trimmed(label_line);
    if let Some(c) = all_labels.iter().position(|l| l.is_empty()) {
        return Err(parse_err(path, label_ln, format!("column {}: empty column label", c + 1)));
    }
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (c, l) in all_labels.iter().enumerate() {
        if let Some(prev) = seen.insert(l, c) {
            return Err(parse_err(path, label_ln, format!("duplicate column label {} (columns {} and {})", show(l), prev + 1, c + 1)));
        }
    }
    let n_cols = all_labels.len();

    let mut time_s = Vec::with_capacity(lines.len() - end);
    let mut data = Vec::with_capacity(lines.len() - end);
    let mut cells = Vec::with_capacity(n_cols);
    let mut values = Vec::with_capacity(n_cols);
    for &(ln, line) in rest {
        if line.is_ascii() {
            // One pass over the line (the same cells and numbers as below).
            let r = parse_ascii_row(line, &mut values);
            if r.cells != n_cols {
                return Err(parse_err(
                    path,
                    ln,
                    format!("found {} columns but the labels define {n_cols} ({} and {} data columns)", r.cells, all_labels[0], n_cols - 1),
                ));
            }
            // The errors of the cell-by-cell loop below, in its order.
            let bad = |(c, lo, hi): (usize, usize, usize)| {
                parse_err(path, ln, format!("column {} ({}): expected a number, found {}", c + 1, all_labels[c], show(&line[lo..hi])))
            };
            if let Some(b) = r.bad.filter(|b| b.0 == 0) {
                return Err(bad(b));
            }
            if !values[0].is_finite() {
                let mut cells = Vec::new();
                split_cells_trimmed_into(line, &mut cells);
                return Err(parse_err(path, ln, format!("column 1 ({}): time must be finite, found {}", all_labels[0], show(cells[0]))));
            }
            if let Some(b) = r.bad {
                return Err(bad(b));
            }
            time_s.push(values[0]);
            data.push(values[1..].to_vec());
            continue;
        }
        split_cells_trimmed_into(line, &mut cells);
        if cells.len() != n_cols {
            return Err(parse_err(
                path,
                ln,
                format!("found {} columns but the labels define {n_cols} ({} and {} data columns)", cells.len(), all_labels[0], n_cols - 1),
            ));
        }
        let mut row = Vec::with_capacity(n_cols - 1);
        for (c, cell) in cells.iter().enumerate() {
            let v: f64 =
                parse_f64(cell).map_err(|_| parse_err(path, ln, format!("column {} ({}): expected a number, found {}", c + 1, all_labels[c], show(cell))))?;
            if c == 0 {
                if !v.is_finite() {
                    return Err(parse_err(path, ln, format!("column 1 ({}): time must be finite, found {}", all_labels[0], show(cell))));
                }
                time_s.push(v);
            } else {
                row.push(v);
            }
        }
        data.push(row);
    }

    Ok(StorageTable {
        name,
        version,
        in_degrees,
        header_lines,
        time_label: all_labels[0].to_string(),
        labels: all_labels[1..].iter().map(|s| s.to_string()).collect(),
        time_s,
        data,
    })
}

/// Write `table` to `path` atomically (the file is complete or untouched).
///
/// Errors ([`IoError::Invalid`]) when the table is inconsistent: rows whose
/// length differs from the number of labels, a time column of another length
/// or with non-finite values, or labels that are empty, repeated or contain
/// tabs or line breaks.
pub fn write(path: &Path, table: &StorageTable) -> Result<(), IoError> {
    crate::write_atomic(path, render(path, table)?.as_bytes())
}

/// The text [`write`] writes to `path`, with its checks (errors name
/// `path`): for callers that format several tables at once and write the
/// files themselves ([`crate::write_atomic`]).
pub fn render(path: &Path, table: &StorageTable) -> Result<String, IoError> {
    let invalid = |msg: String| IoError::Invalid { path: path.to_path_buf(), msg };
    let mut seen = HashMap::new();
    for (c, l) in std::iter::once(&table.time_label).chain(&table.labels).enumerate() {
        // A label with a blank is only ambiguous when no tab follows it.
        let blank_ok = !table.labels.is_empty();
        if l.is_empty() || l.trim() != l || l.contains(['\t', '\r', '\n']) || (!blank_ok && l.contains(char::is_whitespace)) {
            return Err(invalid(format!(
                "column {} has label {}: labels must be non-empty, without tabs, line breaks or \
                 surrounding blanks (and without blanks in a time-only table)",
                c + 1,
                show(l)
            )));
        }
        if let Some(prev) = seen.insert(l.as_str(), c) {
            return Err(invalid(format!("duplicate column label {} (columns {} and {})", show(l), prev + 1, c + 1)));
        }
    }
    if table.time_s.len() != table.data.len() {
        return Err(invalid(format!("{} times for {} rows", table.time_s.len(), table.data.len())));
    }
    if let Some(i) = table.time_s.iter().position(|t| !t.is_finite()) {
        return Err(invalid(format!("time of row {} is {}", i + 1, table.time_s[i])));
    }
    if let Some(i) = table.data.iter().position(|r| r.len() != table.labels.len()) {
        return Err(invalid(format!("row {} has {} values for {} labels", i + 1, table.data[i].len(), table.labels.len())));
    }
    Ok(to_string(table))
}

/// The text [`write`] would write. Never fails: missing values are written
/// as `NaN`, surplus values are dropped and unusable labels or header lines
/// are cleaned up; use [`write`] to have such tables rejected.
pub fn to_string(table: &StorageTable) -> String {
    use std::fmt::Write as _;
    let one_line = |s: &str| s.replace(['\r', '\n'], " ");
    let mut s = String::with_capacity(1024 + 20 * table.data.len() * (table.labels.len() + 1));
    let name = one_line(table.name.trim());
    // A name that looks like a header key would be read back as one.
    if name.is_empty() || key_value(&name).is_some() || name.eq_ignore_ascii_case("endheader") {
        s.push_str("Untitled");
        if !name.is_empty() {
            let _ = write!(s, " {name}");
        }
    } else {
        s.push_str(&name);
    }
    s.push('\n');
    let n_cols = table.labels.len() + 1;
    let old = table.version.is_none() && table.in_degrees.is_none();
    if !old {
        s.push_str("version=1\n");
    }
    let _ = writeln!(s, "nRows={}\nnColumns={n_cols}", table.data.len());
    if !old {
        // Declared even when the table has none: a versioned file without it
        // is radians, which is what `assumed_in_degrees` says then.
        let _ = writeln!(s, "inDegrees={}", if table.assumed_in_degrees() { "yes" } else { "no" });
    }
    for line in &table.header_lines {
        let line = one_line(line.trim_end());
        let interpreted = key_value(line.trim_start())
            .is_some_and(|(k, _)| ["version", "nrows", "ncolumns", "indegrees", "datarows", "datacolumns"].contains(&k.to_ascii_lowercase().as_str()));
        if interpreted || line.trim().eq_ignore_ascii_case("endheader") {
            continue;
        }
        s.push_str(&line);
        s.push('\n');
    }
    s.push_str("endheader\n");
    let label = |l: &str, c: usize| {
        let l = l.trim().replace(['\t', '\r', '\n'], "_");
        let l = if table.labels.is_empty() { l.replace(char::is_whitespace, "_") } else { l };
        if l.is_empty() { format!("column{}", c + 1) } else { l }
    };
    s.push_str(&label(&table.time_label, 0));
    for (c, l) in table.labels.iter().enumerate() {
        s.push('\t');
        s.push_str(&label(l, c + 1));
    }
    s.push('\n');
    let rows = |first: usize, rows: &[Vec<f64>], s: &mut String| {
        for (r, row) in rows.iter().enumerate() {
            push_f64(s, table.time_s.get(first + r).copied().unwrap_or(f64::NAN));
            for c in 0..table.labels.len() {
                s.push('\t');
                push_f64(s, row.get(c).copied().unwrap_or(f64::NAN));
            }
            s.push('\n');
        }
    };
    // The pool's size is asked only for a large table: asking starts
    // rayon's global pool (a thread per core), which a small table's
    // command would otherwise pay for at its end.
    let numbers = table.data.len() * n_cols;
    if numbers < PARALLEL_NUMBERS || rayon::current_num_threads() < 2 {
        rows(0, &table.data, &mut s);
    } else {
        // Large tables (a 1500-frame trial's forces) are formatted in row
        // blocks on the rayon pool and joined in order: the same text.
        use rayon::prelude::*;
        let per = table.data.len().div_ceil(2 * rayon::current_num_threads());
        let parts: Vec<String> = table
            .data
            .par_chunks(per)
            .enumerate()
            .map(|(k, block)| {
                let mut t = String::with_capacity(20 * block.len() * n_cols);
                rows(k * per, block, &mut t);
                t
            })
            .collect();
        for t in parts {
            s.push_str(&t);
        }
    }
    s
}

/// Tables of at least this many numbers are formatted on several threads
/// ([`to_string`]); below it, waking the pool costs more than it saves.
const PARALLEL_NUMBERS: usize = 20_000;

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = "Coordinates\nversion=1\nnRows=2\nnColumns=3\ninDegrees=yes\n\n\
        Units are S.I. units (second, meters, Newtons, ...)\nendheader\n\
        time\tr_shoulder_elev\tr_elbow_flex\n\
        \x20     0.00000000\t     -0.03394423\t     -0.05440752\n\
        \x20     0.00833333\t     -0.03657365\t     90.01417949\n";

    fn p() -> &'static Path {
        Path::new("sample.mot")
    }

    /// A table large enough to be formatted in blocks on several threads
    /// gives the text of one thread, and reads back to the same bits.
    #[test]
    fn large_tables_format_the_same_on_any_thread_count() {
        let (rows, cols) = (2100, 12);
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 400.0 - 200.0
        };
        let labels = (0..cols).map(|c| format!("c{c}")).collect();
        let time = (0..rows).map(|r| r as f64 / 1000.0).collect();
        let data = (0..rows).map(|_| (0..cols).map(|_| next()).collect()).collect();
        let t = StorageTable::new("big", false, labels, time, data);
        assert!(rows * (cols + 1) >= PARALLEL_NUMBERS);
        let on = |n: usize| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(|| to_string(&t));
        let one = on(1);
        assert_eq!(one, on(3));
        let back = parse(&one, p()).unwrap();
        let bits = |t: &StorageTable| t.data.iter().flatten().map(|v| v.to_bits()).collect::<Vec<u64>>();
        assert_eq!(bits(&back), bits(&t));
        assert_eq!(back.time_s, t.time_s);
    }

    #[test]
    fn parses_sample() {
        let t = parse(SAMPLE, p()).unwrap();
        assert_eq!(t.name, "Coordinates");
        assert_eq!(t.version, Some(1));
        assert_eq!(t.in_degrees, Some(true));
        assert_eq!(t.header_lines, ["", "Units are S.I. units (second, meters, Newtons, ...)"]);
        assert_eq!(t.time_label, "time");
        assert_eq!(t.labels, ["r_shoulder_elev", "r_elbow_flex"]);
        assert_eq!(t.time_s, [0.0, 0.00833333]);
        assert_eq!(t.column_values(1), [-0.05440752, 90.01417949]);
        assert_eq!(t.column("r_elbow_flex"), Some(1));
        assert_eq!(t.column("time"), None);
        assert!(t.column_values(2).is_empty());
        assert_eq!(t.n_rows(), 2);
    }

    #[test]
    fn writes_opensim_storage_header() {
        let t = parse(SAMPLE, p()).unwrap();
        let expected = "Coordinates\nversion=1\nnRows=2\nnColumns=3\ninDegrees=yes\n\n\
            Units are S.I. units (second, meters, Newtons, ...)\nendheader\n\
            time\tr_shoulder_elev\tr_elbow_flex\n\
            0\t-0.03394423\t-0.05440752\n\
            0.00833333\t-0.03657365\t90.01417949\n";
        assert_eq!(to_string(&t), expected);
    }

    #[test]
    fn degrees_conversion_touches_only_rotational_columns() {
        let mut t = StorageTable::new("q", true, vec!["knee".into(), "pelvis_tx".into()], vec![0.0], vec![vec![90.0, 0.5]]);
        t.convert_to_radians(|l| l != "pelvis_tx");
        assert_eq!(t.data[0], [std::f64::consts::FRAC_PI_2, 0.5]);
        assert_eq!(t.in_degrees, Some(false));
        // Already radians: a second call must not scale again.
        t.convert_to_radians(|_| true);
        assert_eq!(t.data[0], [std::f64::consts::FRAC_PI_2, 0.5]);
        t.convert_to_degrees(|l| l != "pelvis_tx");
        assert_eq!(t.data[0], [90.0, 0.5]);
        assert_eq!(t.in_degrees, Some(true));
    }

    #[test]
    fn old_files_without_indegrees_are_assumed_degrees() {
        // Matches OpenSim 4.6 Storage: "Old version storage/motion file
        // encountered ... assuming rotations in Degrees".
        let old = parse("name a\ndatacolumns 2\ndatarows 1\nendheader\ntime q\n0 1\n", p()).unwrap();
        assert_eq!((old.version, old.in_degrees, old.assumed_in_degrees()), (None, None, true));
        assert_eq!(old.name, "a");
        assert!(old.assumed_in_degrees_for(Path::new("a.mot")));
        assert!(!old.assumed_in_degrees_for(Path::new("a.sto")));
        let new = parse("version=1\nendheader\ntime q\n0 1\n", p()).unwrap();
        assert_eq!((new.name.as_str(), new.assumed_in_degrees()), ("", false));
        assert!(!new.assumed_in_degrees_for(Path::new("a.mot")));
        // Old files stay old when written, so OpenSim reads them the same way.
        assert_eq!(to_string(&old), "a\nnRows=1\nnColumns=2\nendheader\ntime\tq\n0\t1\n");
    }
}
