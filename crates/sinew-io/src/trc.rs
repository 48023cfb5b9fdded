//! Marker trajectories in the `.trc` format (Motion Analysis "Track Row
//! Column"), as read and written by OpenSim's `TRCFileAdapter`.
//!
//! # Format
//!
//! Tab-separated text. Five header lines, an optional blank line, then one
//! row per frame:
//!
//! ```text
//! PathFileType	4	(X/Y/Z)	arm26_elbow_flex.trc
//! DataRate	CameraRate	NumFrames	NumMarkers	Units	OrigDataRate	OrigDataStartFrame	OrigNumFrames
//! 120	120	2	2	mm	120	1	2
//! Frame#	Time	r_acromion			r_radius_styloid
//! 		X1	Y1	Z1	X2	Y2	Z2
//!
//! 1	0	-13.05452443	839.50547557	169.5054756	-13.12468341	266.4303173	251.4203173
//! 2	0.008333333	-12.96064763	839.59935237	169.5993524
//! ```
//!
//! * Line 1 is kept verbatim ([`TrcHeader::path_file_type`]); its words may
//!   be separated by blanks or tabs (`PathFileType  4\t(X/Y/Z)`), as OpenSim
//!   reads it. The other lines are tab-separated, each cell trimmed of
//!   blanks (`  100.0\t\t  100.0`); a line without tabs is split at blanks.
//! * Lines 2 and 3 are key/value pairs; `Units` is `mm`, `cm` or `m`
//!   (case-insensitive). Positions are converted to metres on reading:
//!   `p_m = p_file / k` with `k` = 1000, 100 or 1 ([`LengthUnit::per_metre`]).
//! * Line 4 holds `Frame#`, `Time` and one name per marker (usually followed
//!   by two empty cells); line 5 the coordinate labels `X1 Y1 Z1 X2 ...`.
//! * In a data row, marker `i` (0-based) occupies columns `3i+3 ..= 3i+5`
//!   (1-based). A marker with any empty or `NaN` coordinate is a gap: its
//!   position is `(NaN, NaN, NaN)`, as OpenSim does. Missing trailing columns
//!   are gaps too. Trailing tabs, CRLF line endings and blank lines are
//!   accepted.
//! * The row count wins over the header's `NumFrames`, and the marker-name
//!   row wins over `NumMarkers`; disagreements are reported in
//!   [`MarkerTable::warnings`].
//!
//! The writer follows OpenSim 4.6 `TRCFileAdapter::extendWrite`: the same
//! five lines, a blank line, and rows with a trailing tab after every
//! coordinate. Numbers are the shortest text that reads back to the same
//! metres (see `text::fmt_scaled`); gaps are written as empty cells, which
//! OpenSim reads as NaN.
//!
//! Reference: OpenSim `OpenSim/Common/TRCFileAdapter.cpp` (opensim-core 4.6).
#![allow(clippy::tabs_in_doc_comments)] // the samples are tab-separated, like the format

use std::collections::HashMap;
use std::fmt;
use std::path::Path;

use nalgebra::Vector3;

use crate::IoError;
use crate::text::{fmt_f64, fmt_scaled, numbered_lines, parse_ascii_row, parse_err, parse_f64, read_text, show, split_cells, split_cells_into};

/// Length unit of the coordinates in a `.trc` file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LengthUnit {
    Millimetres,
    Centimetres,
    Metres,
}

impl LengthUnit {
    /// Parse the `Units` header value: `mm`, `cm` or `m`, case-insensitive.
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "mm" => Some(Self::Millimetres),
            "cm" => Some(Self::Centimetres),
            "m" => Some(Self::Metres),
            _ => None,
        }
    }

    /// The header spelling: `mm`, `cm` or `m`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Millimetres => "mm",
            Self::Centimetres => "cm",
            Self::Metres => "m",
        }
    }

    /// How many of this unit make one metre (1000, 100 or 1).
    pub fn per_metre(self) -> f64 {
        match self {
            Self::Millimetres => 1000.0,
            Self::Centimetres => 100.0,
            Self::Metres => 1.0,
        }
    }

    /// Convert a length in this unit to metres: `v / per_metre`.
    pub fn to_metres(self, v: f64) -> f64 {
        v / self.per_metre()
    }
}

impl fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The values of `.trc` header lines 1 and 3, as declared in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct TrcHeader {
    /// Line 1 verbatim (trimmed), e.g. `PathFileType\t4\t(X/Y/Z)\twalk.trc`.
    pub path_file_type: String,
    pub data_rate_hz: f64,
    pub camera_rate_hz: f64,
    /// `NumFrames` as declared (the data rows may disagree).
    pub num_frames: usize,
    /// `NumMarkers` as declared (the marker-name row may disagree).
    pub num_markers: usize,
    /// Unit of the coordinates in the file (positions in memory are metres).
    pub units: LengthUnit,
    pub orig_data_rate_hz: f64,
    pub orig_data_start_frame: i64,
    pub orig_num_frames: usize,
}

impl TrcHeader {
    /// A header for a new table: camera and original rates equal
    /// `data_rate_hz`, original start frame 1.
    pub fn new(data_rate_hz: f64, num_frames: usize, num_markers: usize, units: LengthUnit) -> Self {
        Self {
            path_file_type: String::new(),
            data_rate_hz,
            camera_rate_hz: data_rate_hz,
            num_frames,
            num_markers,
            units,
            orig_data_rate_hz: data_rate_hz,
            orig_data_start_frame: 1,
            orig_num_frames: num_frames,
        }
    }
}

/// Marker trajectories: one row per frame, positions in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTable {
    pub header: TrcHeader,
    pub marker_names: Vec<String>,
    /// `Frame#` column.
    pub frame_numbers: Vec<i64>,
    /// `Time` column, seconds.
    pub times_s: Vec<f64>,
    /// `[frame][marker]` positions in metres; `(NaN, NaN, NaN)` marks a gap.
    pub positions_m: Vec<Vec<Vector3<f64>>>,
    /// Non-fatal problems found while reading (header counts that disagree
    /// with the data, unknown header keys, short rows, ...).
    pub warnings: Vec<String>,
}

impl MarkerTable {
    /// A new table with frame numbers `1..=n` and a header made by
    /// [`TrcHeader::new`] (units: metres).
    pub fn new(marker_names: Vec<String>, times_s: Vec<f64>, positions_m: Vec<Vec<Vector3<f64>>>, data_rate_hz: f64) -> Self {
        let n = positions_m.len();
        Self {
            header: TrcHeader::new(data_rate_hz, n, marker_names.len(), LengthUnit::Metres),
            frame_numbers: (1..=n as i64).collect(),
            marker_names,
            times_s,
            positions_m,
            warnings: Vec::new(),
        }
    }

    /// Index of the marker called `name` (exact match).
    pub fn marker_index(&self, name: &str) -> Option<usize> {
        self.marker_names.iter().position(|n| n == name)
    }

    pub fn n_frames(&self) -> usize {
        self.positions_m.len()
    }

    pub fn n_markers(&self) -> usize {
        self.marker_names.len()
    }
}

/// Read a `.trc` file; positions are converted to metres.
pub fn read(path: &Path) -> Result<MarkerTable, IoError> {
    parse(&read_text(path)?, path)
}

/// How strictly a `.trc` file is read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrcOptions {
    /// Accept data rows with fewer cells than the header's markers (the
    /// missing coordinates become gaps), fewer rows than `NumFrames`, and a
    /// `NumMarkers` that disagrees with the marker names, as warnings.
    /// Off by default: these are the marks of a truncated or hand-edited
    /// file, and reading on would shift or drop data silently.
    pub allow_ragged: bool,
}

/// [`read`] with options.
pub fn read_with(path: &Path, options: &TrcOptions) -> Result<MarkerTable, IoError> {
    parse_with(&read_text(path)?, path, options)
}

/// [`parse`] with options.
pub fn parse_with(text: &str, path: &Path, options: &TrcOptions) -> Result<MarkerTable, IoError> {
    let (t, ragged) = parse_lenient(text, path)?;
    match ragged {
        Some((line, msg)) if !options.allow_ragged => {
            Err(parse_err(path, line, format!("{msg}; the file looks truncated or edited (set allow_ragged to read it anyway)")))
        }
        _ => Ok(t),
    }
}

const KEYS: [&str; 8] = ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"];

/// Parse the text of a `.trc` file. `path` is used only in error messages.
/// Ragged files are errors (see [`TrcOptions::allow_ragged`]).
pub fn parse(text: &str, path: &Path) -> Result<MarkerTable, IoError> {
    parse_with(text, path, &TrcOptions::default())
}

/// The table, and the first sign of a ragged file (line, what).
type Ragged = Option<(usize, String)>;

fn parse_lenient(text: &str, path: &Path) -> Result<(MarkerTable, Ragged), IoError> {
    parse_rows(text, path, true)
}

/// [`parse_lenient`]; `plain_rows` reads the rows [`plain_row`] accepts in
/// one pass (off only to test that it changes nothing).
fn parse_rows(text: &str, path: &Path, plain_rows: bool) -> Result<(MarkerTable, Ragged), IoError> {
    let mut ragged: Ragged = None;
    let lines = numbered_lines(text);
    let mut warnings = Vec::new();
    let header_line = |i: usize, what: &str| -> Result<&str, IoError> {
        lines.get(i).map(|&(_, l)| l).ok_or_else(|| parse_err(path, i + 1, format!("file ends inside the header: expected {what} on line {}", i + 1)))
    };
    let non_empty = |line: &str| -> Vec<String> { split_cells(line).into_iter().filter(|c| !c.is_empty()).map(str::to_string).collect() };

    // Line 1: PathFileType.
    let l1 = header_line(0, "the 'PathFileType 4 (X/Y/Z) <file>' line")?;
    // OpenSim splits this line at blanks as well as tabs
    // (`TRCFileAdapter::_headerDelimiters`), e.g. `PathFileType  4\t(X/Y/Z)`.
    let first: Vec<String> = l1.split_whitespace().map(str::to_string).collect();
    if !first.first().is_some_and(|t| t.eq_ignore_ascii_case("PathFileType")) {
        return Err(parse_err(
            path,
            1,
            format!("expected a .trc header starting with 'PathFileType', found {}", show(first.first().map(String::as_str).unwrap_or(""))),
        ));
    }
    let path_file_type = l1.trim().to_string();

    // Lines 2 and 3: keys and values.
    let keys = non_empty(header_line(1, "the header keys (DataRate CameraRate NumFrames ...)")?);
    let values = non_empty(header_line(2, "the header values")?);
    if !keys.iter().any(|k| KEYS.iter().any(|known| known.eq_ignore_ascii_case(k))) {
        return Err(parse_err(path, 2, format!("expected the header keys {}, found {}", KEYS.join(" "), show(&keys.join(" ")))));
    }
    if keys.len() != values.len() {
        return Err(parse_err(path, 3, format!("{} header keys on line 2 but {} values on line 3", keys.len(), values.len())));
    }
    let mut map: HashMap<&'static str, (usize, &str)> = HashMap::new();
    for (col, (k, v)) in keys.iter().zip(&values).enumerate() {
        match KEYS.iter().find(|known| known.eq_ignore_ascii_case(k)) {
            Some(known) => {
                map.insert(known, (col + 1, v.as_str()));
            }
            None => warnings.push(format!("line 2: unknown header key {} ignored", show(k))),
        }
    }
    let require = |key: &'static str| map.get(key).copied().ok_or_else(|| parse_err(path, 2, format!("header key '{key}' is missing")));
    let number = |key: &str, (col, v): (usize, &str)| -> Result<f64, IoError> {
        v.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite() && *x > 0.0)
            .ok_or_else(|| parse_err(path, 3, format!("{key} (column {col}): expected a positive number, found {}", show(v))))
    };
    let count = |key: &str, (col, v): (usize, &str)| -> Result<usize, IoError> {
        parse_integer(v)
            .and_then(|i| usize::try_from(i).ok())
            .ok_or_else(|| parse_err(path, 3, format!("{key} (column {col}): expected a whole number >= 0, found {}", show(v))))
    };
    let data_rate_hz = number("DataRate", require("DataRate")?)?;
    let num_frames = count("NumFrames", require("NumFrames")?)?;
    let num_markers = count("NumMarkers", require("NumMarkers")?)?;
    let (units_col, units_text) = require("Units")?;
    let units = LengthUnit::parse(units_text)
        .ok_or_else(|| parse_err(path, 3, format!("Units (column {units_col}): unknown unit {}, expected mm, cm or m", show(units_text))))?;
    let mut optional = |key: &'static str| {
        let v = map.get(key).copied();
        if v.is_none() {
            warnings.push(format!("line 2: header key '{key}' is missing; using a default"));
        }
        v
    };
    let camera_rate = optional("CameraRate");
    let orig_rate = optional("OrigDataRate");
    let orig_start = optional("OrigDataStartFrame");
    let orig_frames = optional("OrigNumFrames");
    let camera_rate_hz = camera_rate.map(|v| number("CameraRate", v)).transpose()?.unwrap_or(data_rate_hz);
    let orig_data_rate_hz = orig_rate.map(|v| number("OrigDataRate", v)).transpose()?.unwrap_or(data_rate_hz);
    let orig_data_start_frame = orig_start
        .map(|(col, v)| {
            parse_integer(v).ok_or_else(|| parse_err(path, 3, format!("OrigDataStartFrame (column {col}): expected a whole number, found {}", show(v))))
        })
        .transpose()?
        .unwrap_or(1);
    let orig_num_frames = orig_frames.map(|v| count("OrigNumFrames", v)).transpose()?.unwrap_or(num_frames);

    // Line 4: Frame#, Time, marker names.
    let labels = non_empty(header_line(3, "the column labels (Frame# Time <marker names>)")?);
    if labels.len() < 2 || !labels[0].eq_ignore_ascii_case("Frame#") || !labels[1].eq_ignore_ascii_case("Time") {
        return Err(parse_err(path, 4, format!("expected the column labels to start with 'Frame#' and 'Time', found {}", show(&labels.join(" ")))));
    }
    let marker_names: Vec<String> = labels[2..].to_vec();
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (i, name) in marker_names.iter().enumerate() {
        if let Some(j) = seen.insert(name.as_str(), i) {
            return Err(parse_err(path, 4, format!("duplicate marker name {} (markers {} and {})", show(name), j + 1, i + 1)));
        }
    }
    let n = marker_names.len();
    if n != num_markers {
        let msg = format!("header NumMarkers = {num_markers} but line 4 names {n} markers");
        ragged.get_or_insert((3, msg.clone()));
        warnings.push(format!("{msg}; using the names"));
    }

    // Line 5: X1 Y1 Z1 ... (checked, not needed).
    let l5 = header_line(4, "the coordinate labels (X1 Y1 Z1 ...)")?;
    let xyz = non_empty(l5);
    let expected_xyz: Vec<String> = (1..=n).flat_map(|i| ["X", "Y", "Z"].map(|a| format!("{a}{i}"))).collect();
    let mut data_start = 5;
    if xyz.is_empty() {
        if n > 0 {
            warnings.push("line 5: no coordinate labels (X1 Y1 Z1 ...)".to_string());
        }
    } else if xyz[0].parse::<f64>().is_ok() {
        warnings.push("line 5: no coordinate labels (X1 Y1 Z1 ...); line 5 read as data".to_string());
        data_start = 4;
    } else if xyz != expected_xyz {
        warnings.push(format!("line 5: coordinate labels {} differ from the expected X1 Y1 Z1 ... X{n} Y{n} Z{n}", show(&xyz.join(" "))));
    }

    // Data rows.
    let n_cols = 2 + 3 * n;
    let mut frame_numbers = Vec::new();
    let mut times_s = Vec::new();
    let mut positions_m = Vec::new();
    let mut short_rows = 0usize;
    let mut first_short = 0usize;
    let mut cells = Vec::with_capacity(n_cols);
    let mut values = Vec::with_capacity(n_cols);
    for &(ln, line) in lines.iter().skip(data_start) {
        if line.trim().is_empty() {
            continue;
        }
        if let Some((frame, time, row)) = plain_rows.then(|| plain_row(line, n, units, &mut values)).flatten() {
            frame_numbers.push(frame);
            times_s.push(time);
            positions_m.push(row);
            continue;
        }
        split_cells_into(line, &mut cells);
        if let Some(last) = cells.iter().rposition(|c| !c.is_empty())
            && last >= n_cols
        {
            return Err(parse_err(
                path,
                ln,
                format!(
                    "too many columns: found a value in column {} ({}) but the header defines {n_cols} \
                     (Frame#, Time and X Y Z for {n} markers)",
                    last + 1,
                    show(cells[last])
                ),
            ));
        }
        let frame_cell = cells[0];
        let frame =
            parse_integer(frame_cell).ok_or_else(|| parse_err(path, ln, format!("column 1 (Frame#): expected a whole number, found {}", show(frame_cell))))?;
        let time_cell = cells.get(1).copied().unwrap_or("");
        let time = time_cell
            .parse::<f64>()
            .ok()
            .filter(|t| t.is_finite())
            .ok_or_else(|| parse_err(path, ln, format!("column 2 (Time): expected a finite number, found {}", show(time_cell))))?;
        if cells.len() < n_cols {
            short_rows += 1;
            if first_short == 0 {
                first_short = ln;
            }
        }
        let mut row = Vec::with_capacity(n);
        for (m, name) in marker_names.iter().enumerate() {
            let mut p = [0.0; 3];
            let mut gap = false;
            for (k, axis) in ["X", "Y", "Z"].iter().enumerate() {
                let col = 2 + 3 * m + k;
                let cell = cells.get(col).copied().unwrap_or("");
                if cell.is_empty() {
                    gap = true;
                    continue;
                }
                let v: f64 = parse_f64(cell).map_err(|_| {
                    parse_err(path, ln, format!("column {} ({axis}{} of marker {}): expected a number, found {}", col + 1, m + 1, show(name), show(cell)))
                })?;
                if v.is_nan() {
                    gap = true;
                } else if v.is_infinite() {
                    return Err(parse_err(path, ln, format!("column {} ({axis}{} of marker {}): infinite coordinate", col + 1, m + 1, show(name))));
                }
                p[k] = units.to_metres(v);
            }
            row.push(if gap { Vector3::repeat(f64::NAN) } else { Vector3::from(p) });
        }
        frame_numbers.push(frame);
        times_s.push(time);
        positions_m.push(row);
    }
    if short_rows > 0 {
        let msg = format!("{short_rows} data rows (first: line {first_short}) have fewer than {n_cols} columns");
        ragged.get_or_insert((first_short, msg.clone()));
        warnings.push(format!("{msg}; the missing coordinates are gaps"));
    }
    if positions_m.len() < num_frames {
        let last = lines.last().map(|(l, _)| *l).unwrap_or(1);
        ragged.get_or_insert((last, format!("header NumFrames = {num_frames} but the file ends after {} data rows", positions_m.len())));
    }
    if positions_m.len() != num_frames {
        warnings.push(format!("header NumFrames = {num_frames} but the file has {} data rows; using the rows", positions_m.len()));
    }
    if let Some(i) = times_s.windows(2).position(|w| w[1] <= w[0]) {
        warnings.push(format!(
            "time does not increase from frame {} ({} s) to frame {} ({} s)",
            frame_numbers[i],
            times_s[i],
            frame_numbers[i + 1],
            times_s[i + 1]
        ));
    }

    let table = MarkerTable {
        header: TrcHeader {
            path_file_type,
            data_rate_hz,
            camera_rate_hz,
            num_frames,
            num_markers,
            units,
            orig_data_rate_hz,
            orig_data_start_frame,
            orig_num_frames,
        },
        marker_names,
        frame_numbers,
        times_s,
        positions_m,
        warnings,
    };
    Ok((table, ragged))
}

/// A data row of `n_markers` markers read in one pass ([`parse_ascii_row`]),
/// when it is what the cell-by-cell reading of [`parse_lenient`] accepts as
/// it stands: exactly `2 + 3·n_markers` cells, all numbers (the same bits:
/// both read as `str::parse` does), a whole frame number, a finite time and
/// coordinates that are finite or NaN. Anything else — gaps, short or long
/// rows, cells that are not numbers — is `None` and left to that reading
/// and its messages.
fn plain_row(line: &str, n_markers: usize, units: LengthUnit, values: &mut Vec<f64>) -> Option<(i64, f64, Vec<Vector3<f64>>)> {
    if !line.is_ascii() {
        return None;
    }
    let r = parse_ascii_row(line, values);
    if r.bad.is_some() || r.cells != 2 + 3 * n_markers {
        return None;
    }
    let (frame, time) = (values[0], values[1]);
    // `parse_integer`'s whole numbers: below 9e15 every one is an exact double.
    if !(frame.is_finite() && frame.fract() == 0.0 && frame.abs() < 9.0e15 && time.is_finite()) {
        return None;
    }
    let mut row = Vec::with_capacity(n_markers);
    for p in values[2..].chunks_exact(3) {
        if p.iter().any(|v| v.is_infinite()) {
            return None;
        }
        row.push(if p.iter().any(|v| v.is_nan()) {
            Vector3::repeat(f64::NAN)
        } else {
            Vector3::new(units.to_metres(p[0]), units.to_metres(p[1]), units.to_metres(p[2]))
        });
    }
    Some((frame as i64, time, row))
}

/// A whole number, written either as an integer (`151`) or as a float with
/// no fractional part (`151.0`).
fn parse_integer(s: &str) -> Option<i64> {
    if let Ok(i) = s.parse::<i64>() {
        return Some(i);
    }
    let f: f64 = s.parse().ok()?;
    (f.is_finite() && f.fract() == 0.0 && f.abs() < 9.0e15).then_some(f as i64)
}

/// Write `table` to `path` in OpenSim's layout with coordinates in `units`,
/// atomically (the file is complete or untouched).
///
/// Errors ([`IoError::Invalid`]) when the table is inconsistent: rows whose
/// length differs from the number of markers, a time column of another
/// length or with non-finite values, or marker names that are empty,
/// repeated or contain tabs or line breaks.
pub fn write(path: &Path, table: &MarkerTable, units: LengthUnit) -> Result<(), IoError> {
    let invalid = |msg: String| IoError::Invalid { path: path.to_path_buf(), msg };
    let n = table.marker_names.len();
    let mut seen = HashMap::new();
    for (i, name) in table.marker_names.iter().enumerate() {
        if name.trim().is_empty() || name.trim() != name || name.contains(['\t', '\r', '\n']) {
            return Err(invalid(format!("marker {} has name {}: names must be non-empty, without tabs, line breaks or surrounding blanks", i + 1, show(name))));
        }
        if let Some(j) = seen.insert(name.as_str(), i) {
            return Err(invalid(format!("duplicate marker name {} (markers {} and {})", show(name), j + 1, i + 1)));
        }
    }
    if table.times_s.len() != table.n_frames() {
        return Err(invalid(format!("{} times for {} frames", table.times_s.len(), table.n_frames())));
    }
    if !table.frame_numbers.is_empty() && table.frame_numbers.len() != table.n_frames() {
        return Err(invalid(format!("{} frame numbers for {} frames", table.frame_numbers.len(), table.n_frames())));
    }
    if let Some(i) = table.times_s.iter().position(|t| !t.is_finite()) {
        return Err(invalid(format!("time of frame {} is {}", i + 1, table.times_s[i])));
    }
    if let Some(i) = table.positions_m.iter().position(|r| r.len() != n) {
        return Err(invalid(format!("frame {} has {} positions for {n} markers", i + 1, table.positions_m[i].len())));
    }
    if !(table.header.data_rate_hz.is_finite() && table.header.data_rate_hz > 0.0) {
        return Err(invalid(format!("DataRate {} is not a positive number", table.header.data_rate_hz)));
    }
    let file_name = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
    crate::write_atomic(path, render(table, units, &file_name).as_bytes())
}

/// The text [`write`] would write, with coordinates in `units`. Never fails:
/// missing positions are written as gaps, missing times as `NaN`, unusable
/// marker names are replaced; use [`write`] to have such tables rejected.
pub fn to_string(table: &MarkerTable, units: LengthUnit) -> String {
    render(table, units, "untitled.trc")
}

fn render(table: &MarkerTable, units: LengthUnit, file_name: &str) -> String {
    use std::fmt::Write as _;
    let h = &table.header;
    let n = table.marker_names.len();
    let n_frames = table.n_frames();
    let mut s = String::new();

    let pft = h.path_file_type.trim();
    let first_cell = pft.split(['\t', ' ']).next().unwrap_or("");
    if first_cell.eq_ignore_ascii_case("PathFileType") && !pft.contains(['\r', '\n']) {
        s.push_str(pft);
    } else {
        let name = file_name.replace(['\t', '\r', '\n'], "_");
        let _ = write!(s, "PathFileType\t4\t(X/Y/Z)\t{name}");
    }
    s.push('\n');
    s.push_str(&KEYS.join("\t"));
    s.push('\n');
    let _ = writeln!(
        s,
        "{}\t{}\t{n_frames}\t{n}\t{}\t{}\t{}\t{}",
        fmt_f64(h.data_rate_hz),
        fmt_f64(h.camera_rate_hz),
        units.as_str(),
        fmt_f64(h.orig_data_rate_hz),
        h.orig_data_start_frame,
        h.orig_num_frames
    );
    s.push_str("Frame#\tTime");
    for (i, name) in table.marker_names.iter().enumerate() {
        let clean = name.trim().replace(['\t', '\r', '\n'], "_");
        if clean.is_empty() {
            let _ = write!(s, "\tmarker{}\t\t", i + 1);
        } else {
            let _ = write!(s, "\t{clean}\t\t");
        }
    }
    s.push_str("\t\n\t");
    for i in 1..=n {
        let _ = write!(s, "\tX{i}\tY{i}\tZ{i}");
    }
    s.push_str("\t\n\n");

    let k = units.per_metre();
    for (f, row) in table.positions_m.iter().enumerate() {
        let frame = table.frame_numbers.get(f).copied().unwrap_or(f as i64 + 1);
        let time = table.times_s.get(f).copied().unwrap_or(f64::NAN);
        let _ = write!(s, "{frame}\t{}\t", fmt_f64(time));
        for m in 0..n {
            match row.get(m) {
                Some(p) if p.iter().all(|c| c.is_finite()) => {
                    for c in p.iter() {
                        s.push_str(&fmt_scaled(*c, k));
                        s.push('\t');
                    }
                }
                _ => s.push_str("\t\t\t"),
            }
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = "PathFileType\t4\t(X/Y/Z)\tsample.trc\n\
        DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n\
        100\t100\t2\t2\tmm\t100\t1\t2\n\
        Frame#\tTime\tA\t\t\tB\t\t\t\n\
        \t\tX1\tY1\tZ1\tX2\tY2\tZ2\t\n\
        \n\
        1\t0\t1\t2\t3\t4\t5\t6\t\n\
        2\t0.01\t7\t\t9\t10\t11\t12\t\n";

    fn p() -> &'static Path {
        Path::new("sample.trc")
    }

    /// What a reading gives, NaN included (`Debug` prints it).
    fn outcome(text: &str, plain_rows: bool) -> String {
        format!("{:?}", parse_rows(text, p(), plain_rows))
    }

    proptest::proptest! {
        /// Reading the plain rows in one pass changes nothing: tables,
        /// warnings, ragged-file findings and errors are those of the
        /// cell-by-cell reading, for rows of every shape.
        #[test]
        fn plain_rows_read_as_cell_by_cell(
            rows in proptest::collection::vec((proptest::collection::vec(0usize..12, 5..8), proptest::bool::ANY, proptest::bool::ANY, proptest::bool::ANY), 1..6),
        ) {
            const CELLS: [&str; 12] = ["1", "-2.5", "617.247620", "", "NaN", "inf", "x1", " 3.25 ", "1e3", "7.0", "12345678901234567890", "0.12345678901234567890123"];
            const PLAIN: [&str; 4] = ["1", "-2.5", "617.247620", "0.000000"];
            let mut text = String::from("PathFileType\t4\t(X/Y/Z)\ts.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n\
                100\t100\t3\t2\tmm\t100\t1\t3\nFrame#\tTime\tA\t\t\tB\t\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n");
            for (k, (cells, blanks, trailing_tab, plain)) in rows.iter().enumerate() {
                // Half the rows plain (six numbers after a frame number and
                // a time); the others of any cells, frame and time included.
                let mut line: Vec<String> = vec![(k + 1).to_string(), format!("{}", 0.01 * k as f64)];
                if *plain {
                    line.extend((0..6).map(|i| PLAIN[cells[i % cells.len()] % 4].to_string()));
                } else {
                    line[0] = CELLS[cells[0]].to_string();
                    line[1] = CELLS[cells[1]].to_string();
                    line.extend(cells.iter().map(|&c| CELLS[c].to_string()));
                }
                let sep = if *blanks { " " } else { "\t" };
                text.push_str(&line.join(sep));
                if *trailing_tab && !*blanks {
                    text.push('\t');
                }
                text.push('\n');
            }
            proptest::prop_assert_eq!(outcome(&text, true), outcome(&text, false));
        }
    }

    /// The same for the marker files of the repository's test data.
    #[test]
    fn plain_rows_read_the_test_data_as_cell_by_cell() {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
        let mut files = Vec::new();
        let mut dirs = vec![data];
        while let Some(d) = dirs.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let path = e.unwrap().path();
                if path.is_dir() {
                    dirs.push(path);
                } else if path.extension().is_some_and(|x| x == "trc") {
                    files.push(path);
                }
            }
        }
        assert!(files.len() >= 5, "{files:?}");
        for f in &files {
            let text = std::fs::read_to_string(f).unwrap();
            assert_eq!(outcome(&text, true), outcome(&text, false), "{}", f.display());
        }
    }

    #[test]
    fn parses_sample_in_metres_with_gaps() {
        let t = parse(SAMPLE, p()).unwrap();
        assert_eq!(t.marker_names, ["A", "B"]);
        assert_eq!(t.frame_numbers, [1, 2]);
        assert_eq!(t.times_s, [0.0, 0.01]);
        assert_eq!(t.positions_m[0][1], Vector3::new(0.004, 0.005, 0.006));
        assert!(t.positions_m[1][0].iter().all(|c| c.is_nan()), "empty Y cell = gap");
        assert_eq!(t.positions_m[1][1], Vector3::new(0.010, 0.011, 0.012));
        assert_eq!(t.header.units, LengthUnit::Millimetres);
        assert_eq!(t.header.path_file_type, "PathFileType\t4\t(X/Y/Z)\tsample.trc");
        assert!(t.warnings.is_empty(), "{:?}", t.warnings);
        assert_eq!(t.marker_index("B"), Some(1));
        assert_eq!(t.marker_index("C"), None);
    }

    /// The layout of the Rajagopal 2016 walking trial
    /// (opensim-models `Pipelines/Rajagopal/ExpData/motion_capture_walk.trc`):
    /// blanks inside line 1, values padded with blanks and separated by
    /// double tabs. OpenSim 4.6 reads it; so must Sinew, to the same numbers.
    #[test]
    fn blank_separated_header_and_padded_cells_read_as_opensim() {
        let text = "PathFileType  4\t(X/Y/Z) C:\\Inversekin\\Files\\\n\
            DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n\
            \x20 100.0\t\t  100.0\t\t      2\t\t      2\t\t mm\t  100.0\t      1\t      2\n\
            Frame#\tTime\tA\t\t\tB\t\t\t\n\
            \t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\
            \n\
            1\t 0.000\t 1.5\t 2\t 3\t 4\t 5\t 6\n\
            2\t 0.010\t 7\t 8\t 9\t 10\t 11\t 12\n";
        let t = parse(text, p()).unwrap();
        assert_eq!(t.header.data_rate_hz, 100.0);
        assert_eq!(t.header.num_frames, 2);
        assert_eq!(t.header.units, LengthUnit::Millimetres);
        assert_eq!(t.marker_names, ["A", "B"]);
        assert_eq!(t.times_s, [0.0, 0.01]);
        assert_eq!(t.positions_m[0][0], Vector3::new(0.0015, 0.002, 0.003));
        assert_eq!(t.positions_m[1][1], Vector3::new(0.010, 0.011, 0.012));
        assert!(t.warnings.is_empty(), "{:?}", t.warnings);
        // Still refused: a first word other than PathFileType.
        let err = parse(&text.replacen("PathFileType", "PathType", 1), p()).unwrap_err().to_string();
        assert!(err.contains("sample.trc:1") && err.contains("'PathType'"), "{err}");
    }

    #[test]
    fn written_text_matches_opensim_layout() {
        let t = parse(SAMPLE, p()).unwrap();
        // Same layout as OpenSim's TRCFileAdapter writes (gaps as empty cells).
        assert_eq!(to_string(&t, LengthUnit::Millimetres), SAMPLE.replace("7\t\t9\t", "\t\t\t"));
    }

    #[test]
    fn units_parse_case_insensitively() {
        assert_eq!(LengthUnit::parse("MM"), Some(LengthUnit::Millimetres));
        assert_eq!(LengthUnit::parse("Cm"), Some(LengthUnit::Centimetres));
        assert_eq!(LengthUnit::parse(" m "), Some(LengthUnit::Metres));
        assert_eq!(LengthUnit::parse("in"), None);
        assert_eq!(LengthUnit::Centimetres.to_metres(250.0), 2.5);
    }

    #[test]
    fn integers_may_be_written_as_floats() {
        assert_eq!(parse_integer("151"), Some(151));
        assert_eq!(parse_integer("151.0"), Some(151));
        assert_eq!(parse_integer("1.5"), None);
        assert_eq!(parse_integer("x"), None);
    }
}
