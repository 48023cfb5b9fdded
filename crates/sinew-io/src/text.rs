//! Small helpers shared by the delimited text formats ([`crate::trc`],
//! [`crate::storage`]): line splitting, cell splitting and number formatting.

use std::path::Path;

use crate::IoError;

/// Split `text` into lines numbered from 1, without their line endings.
///
/// Accepts `\n`, `\r\n` and (for files that contain no `\n` at all) old
/// Mac `\r` line endings. A leading UTF-8 byte-order mark is dropped.
pub(crate) fn numbered_lines(text: &str) -> Vec<(usize, &str)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let sep = if !text.contains('\n') && text.contains('\r') { '\r' } else { '\n' };
    let mut out: Vec<(usize, &str)> = text.split(sep).enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l))).collect();
    // `split` yields an empty piece after a final line ending: not a line.
    if out.last().is_some_and(|(_, l)| l.is_empty()) {
        out.pop();
    }
    out
}

/// Split one line into trimmed cells.
///
/// If the line contains a tab, cells are tab-separated and may be empty
/// (two tabs in a row = an empty cell); otherwise cells are separated by
/// runs of blanks and are never empty.
pub(crate) fn split_cells(line: &str) -> Vec<&str> {
    if line.contains('\t') { line.split('\t').map(str::trim).collect() } else { line.split_whitespace().collect() }
}

/// [`split_cells`] into `cells` (cleared first), reusing its allocation.
pub(crate) fn split_cells_into<'a>(line: &'a str, cells: &mut Vec<&'a str>) {
    cells.clear();
    if line.contains('\t') {
        cells.extend(line.split('\t').map(str::trim));
    } else {
        cells.extend(line.split_whitespace());
    }
}

/// Like [`split_cells`] but with trailing empty cells (from trailing tabs)
/// removed.
pub(crate) fn split_cells_trimmed(line: &str) -> Vec<&str> {
    let mut cells = Vec::new();
    split_cells_trimmed_into(line, &mut cells);
    cells
}

/// [`split_cells_trimmed`] into `cells` (cleared first), reusing its allocation.
pub(crate) fn split_cells_trimmed_into<'a>(line: &'a str, cells: &mut Vec<&'a str>) {
    split_cells_into(line, cells);
    while cells.last().is_some_and(|c| c.is_empty()) {
        cells.pop();
    }
}

/// Format `v` so that parsing the text gives back exactly `v`: the shortest
/// round-trip decimal, in positional notation for `1e-5 <= |v| < 1e16` and in
/// scientific notation (`1.5e-7`) outside that range. Non-finite values are
/// written `NaN`, `inf`, `-inf` (all read back by C's `strtod`, which OpenSim
/// uses).
pub(crate) fn fmt_f64(v: f64) -> String {
    let mut s = String::new();
    push_f64(&mut s, v);
    s
}

/// Append [`fmt_f64`]'s text of `v` to `s` (no temporary string).
pub(crate) fn push_f64(s: &mut String, v: f64) {
    use std::fmt::Write as _;
    if v.is_nan() {
        s.push_str("NaN");
        return;
    }
    let a = v.abs();
    let _ = if a == 0.0 || a.is_infinite() || (1e-5..1e16).contains(&a) { write!(s, "{v}") } else { write!(s, "{v:e}") };
}

/// Format `value_si * per_si` (a value converted from SI into file units)
/// with the fewest significant digits such that a reader computing
/// `parse(text) / per_si` gets back exactly `value_si`. Falls back to the
/// shortest round-trip text of the product (error below one unit in the last
/// place) when no such text exists.
pub(crate) fn fmt_scaled(value_si: f64, per_si: f64) -> String {
    let y = value_si * per_si;
    if per_si == 1.0 || !y.is_finite() {
        return fmt_f64(y);
    }
    for digits in 0..17 {
        let s = format!("{:.*e}", digits, y);
        if let Ok(z) = s.parse::<f64>()
            && z / per_si == value_si
        {
            return fmt_f64(z);
        }
    }
    for z in [y.next_down(), y.next_up()] {
        if z / per_si == value_si {
            return fmt_f64(z);
        }
    }
    fmt_f64(y)
}

/// A parse error at a 1-based line.
pub(crate) fn parse_err(path: &Path, line: usize, msg: impl Into<String>) -> IoError {
    IoError::Parse { path: path.to_path_buf(), line, msg: msg.into() }
}

/// Read a whole file as text (invalid UTF-8 is replaced, which can only
/// affect labels, never numbers).
pub(crate) fn read_text(path: &Path) -> Result<String, IoError> {
    crate::files::read_input_lossy(path)
}

/// Shorten a cell for an error message.
pub(crate) fn show(cell: &str) -> String {
    const MAX: usize = 40;
    if cell.chars().count() <= MAX {
        format!("'{cell}'")
    } else {
        let head: String = cell.chars().take(MAX).collect();
        format!("'{head}...'")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_handle_crlf_lf_cr_and_final_newline() {
        assert_eq!(numbered_lines("a\r\nb\r\n"), vec![(1, "a"), (2, "b")]);
        assert_eq!(numbered_lines("a\nb"), vec![(1, "a"), (2, "b")]);
        assert_eq!(numbered_lines("a\rb\r"), vec![(1, "a"), (2, "b")]);
        assert_eq!(numbered_lines("a\n\n"), vec![(1, "a"), (2, "")]);
        assert_eq!(numbered_lines("\u{feff}x"), vec![(1, "x")]);
        assert!(numbered_lines("").is_empty());
    }

    #[test]
    fn cells_split_on_tabs_or_blanks() {
        assert_eq!(split_cells("1\t\t 2 \t"), vec!["1", "", "2", ""]);
        assert_eq!(split_cells_trimmed("1\t\t 2 \t\t"), vec!["1", "", "2"]);
        assert_eq!(split_cells("  1   2 3 "), vec!["1", "2", "3"]);
    }

    #[test]
    fn fmt_f64_round_trips() {
        for v in [0.1, -617.24762, 1e-7, 1.5e300, 123456789.0, 5e-324, -0.0, 1e16, 0.00001] {
            assert_eq!(fmt_f64(v).parse::<f64>().unwrap().to_bits(), v.to_bits(), "{v}");
        }
        assert_eq!(fmt_f64(60.0), "60");
        assert_eq!(fmt_f64(1e-7), "1e-7");
        assert_eq!(fmt_f64(f64::NAN), "NaN");
    }

    #[test]
    fn fmt_scaled_is_exact_after_division_and_short() {
        // 617.24762 mm read as metres and written back in mm gives the same text.
        let m = 617.24762 / 1000.0;
        assert_eq!(fmt_scaled(m, 1000.0), "617.24762");
        for v in [0.617_247_62, -1.0e-9, 3.3, 1.0 / 3.0, 12345.6789, 7e-300] {
            let s = fmt_scaled(v, 1000.0);
            let back = s.parse::<f64>().unwrap() / 1000.0;
            assert!((back - v).abs() <= v.abs() * 2.0 * f64::EPSILON, "{v} -> {s}");
        }
    }
}
