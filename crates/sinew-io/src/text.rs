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
    if line.is_ascii() {
        split_ascii_cells_into(line, cells);
    } else if line.contains('\t') {
        cells.extend(line.split('\t').map(str::trim));
    } else {
        cells.extend(line.split_whitespace());
    }
}

/// The ASCII characters `char::is_whitespace` accepts (what `str::trim`
/// and `split_whitespace` strip on an ASCII line).
fn ascii_blank(b: u8) -> bool {
    matches!(b, b'\t' | b'\n' | 0x0B | 0x0C | b'\r' | b' ')
}

/// [`split_cells_into`] of an ASCII line, byte by byte: the same cells as
/// `split('\t').map(str::trim)` (with a tab) or `split_whitespace` (without).
fn split_ascii_cells_into<'a>(line: &'a str, cells: &mut Vec<&'a str>) {
    let b = line.as_bytes();
    // Every index below is at a byte boundary of ASCII text, so each slice is
    // a valid &str.
    let cell = |lo: usize, hi: usize| &line[lo..hi];
    if memchr::memchr(b'\t', b).is_some() {
        let mut start = 0;
        loop {
            let end = memchr::memchr(b'\t', &b[start..]).map_or(b.len(), |k| start + k);
            let (mut lo, mut hi) = (start, end);
            while lo < hi && ascii_blank(b[lo]) {
                lo += 1;
            }
            while hi > lo && ascii_blank(b[hi - 1]) {
                hi -= 1;
            }
            cells.push(cell(lo, hi));
            if end == b.len() {
                return;
            }
            start = end + 1;
        }
    }
    let mut i = 0;
    while i < b.len() {
        while i < b.len() && ascii_blank(b[i]) {
            i += 1;
        }
        let lo = i;
        while i < b.len() && !ascii_blank(b[i]) {
            i += 1;
        }
        if i > lo {
            cells.push(cell(lo, i));
        }
    }
}

/// A data row read by [`parse_ascii_row`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct AsciiRow {
    /// Cells, as [`split_cells_trimmed_into`] counts them.
    pub cells: usize,
    /// The first cell that is not a number: its index and its trimmed text
    /// as a byte range of the line.
    pub bad: Option<(usize, usize, usize)>,
}

/// `[+-]digits[.digits]` at `b[i..]`: the value as [`plain_decimal`] gives
/// it (`None` when the number is too long for that), and the index after
/// the characters read.
fn scan_decimal(b: &[u8], mut i: usize) -> (Option<f64>, usize) {
    const POW10: [f64; 23] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22];
    let n = b.len();
    let neg = i < n && b[i] == b'-';
    if i < n && (b[i] == b'-' || b[i] == b'+') {
        i += 1;
    }
    // Digits accumulate with wrapping arithmetic; past 19 of them the value
    // is not used.
    let mut m = 0u64;
    let first = i;
    while i < n && b[i].is_ascii_digit() {
        m = m.wrapping_mul(10).wrapping_add(u64::from(b[i] - b'0'));
        i += 1;
    }
    let mut digits = i - first;
    let mut frac = 0;
    if i < n && b[i] == b'.' {
        i += 1;
        let f0 = i;
        while i < n && b[i].is_ascii_digit() {
            m = m.wrapping_mul(10).wrapping_add(u64::from(b[i] - b'0'));
            i += 1;
        }
        frac = i - f0;
        digits += frac;
    }
    if digits == 0 || digits > 19 || m > 1 << 53 || frac > 22 {
        return (None, i);
    }
    let v = m as f64 / POW10[frac];
    (Some(if neg { -v } else { v }), i)
}

/// The cells of an ASCII data line as numbers, in one pass and without
/// collecting the cells first: the cells of [`split_cells_trimmed_into`]
/// (tab-separated when the line has a tab, else blank-separated; trailing
/// empty cells dropped), each read as [`parse_f64`] reads it (the plain
/// decimals directly, anything else by `str::parse`). Cells that are not
/// numbers are NaN in `out` and the first is reported.
pub(crate) fn parse_ascii_row(line: &str, out: &mut Vec<f64>) -> AsciiRow {
    debug_assert!(line.is_ascii());
    let b = line.as_bytes();
    let n = b.len();
    out.clear();
    let mut bad = None;
    let tabbed = memchr::memchr(b'\t', b).is_some();
    let stop = |c: u8| if tabbed { c == b'\t' } else { ascii_blank(c) };
    // Read the cell whose trimmed text starts at `lo` (every index is at a
    // byte boundary of ASCII text); returns its trimmed end and where the
    // scan stopped (the delimiter or the line's end).
    let mut cell = |lo: usize, out: &mut Vec<f64>| -> (usize, usize) {
        let (v, mut i) = scan_decimal(b, lo);
        let mut hi = i;
        while tabbed && i < n && b[i] != b'\t' && ascii_blank(b[i]) {
            i += 1;
        }
        let v = match v {
            Some(v) if i == n || stop(b[i]) => v,
            _ => {
                while i < n && !stop(b[i]) {
                    i += 1;
                }
                hi = i;
                while hi > lo && ascii_blank(b[hi - 1]) {
                    hi -= 1;
                }
                match line[lo..hi].parse::<f64>() {
                    Ok(v) => v,
                    Err(_) => {
                        if bad.is_none() {
                            bad = Some((out.len(), lo, hi));
                        }
                        f64::NAN
                    }
                }
            }
        };
        out.push(v);
        (hi, i)
    };
    let mut i = 0;
    if tabbed {
        // Cells up to the last non-empty one.
        let mut keep = 0;
        loop {
            while i < n && b[i] != b'\t' && ascii_blank(b[i]) {
                i += 1;
            }
            let lo = i;
            let (hi, end) = cell(lo, out);
            if hi > lo {
                keep = out.len();
            }
            if end >= n {
                break;
            }
            i = end + 1;
        }
        out.truncate(keep);
        if bad.is_some_and(|(k, _, _)| k >= keep) {
            bad = None;
        }
    } else {
        loop {
            while i < n && ascii_blank(b[i]) {
                i += 1;
            }
            if i == n {
                break;
            }
            let (_, end) = cell(i, out);
            i = end;
        }
    }
    AsciiRow { cells: out.len(), bad }
}

/// `cell.parse::<f64>()`, bit for bit, with a fast path for the plain
/// decimals of OpenSim's tables (`-17.99348041`): a sign, at most 19 digits
/// and a point, no exponent. When the digits `m` (as an integer) are at most
/// 2^53 and there are at most 22 after the point, both `m` and `10^k` are
/// exact doubles and one correctly rounded division gives the correctly
/// rounded value (Clinger, "How to read floating point numbers accurately",
/// 1990), which is what `parse` returns. Everything else goes to `parse`.
pub(crate) fn parse_f64(cell: &str) -> Result<f64, std::num::ParseFloatError> {
    match plain_decimal(cell.as_bytes()) {
        Some(v) => Ok(v),
        None => cell.parse(),
    }
}

fn plain_decimal(b: &[u8]) -> Option<f64> {
    const POW10: [f64; 23] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22];
    // Sign, 19 digits and a point at most: longer cells go to `parse` at once.
    if b.len() > 21 {
        return None;
    }
    let (neg, digits) = match b.first()? {
        b'-' => (true, &b[1..]),
        b'+' => (false, &b[1..]),
        _ => (false, b),
    };
    let (mut m, mut n_digits, mut frac, mut point) = (0u64, 0usize, 0usize, false);
    for &c in digits {
        match c {
            b'0'..=b'9' => {
                if n_digits == 19 {
                    return None;
                }
                m = m * 10 + u64::from(c - b'0');
                n_digits += 1;
                frac += usize::from(point);
            }
            b'.' if !point => point = true,
            _ => return None,
        }
    }
    if n_digits == 0 || m > 1 << 53 || frac > 22 {
        return None;
    }
    let v = m as f64 / POW10[frac];
    Some(if neg { -v } else { v })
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

/// Whether the exact decimal value of `v` has at most 18 significant
/// digits, or `v` is a whole number: only then can two shortest round-trip
/// candidates be equally close to `v` (a tie, which the shortest-digit
/// algorithms may break to even and the standard library upwards). `v = n · 2^f` with `n` odd; for `f < 0`
/// the exact digits are those of `n · 5^(−f)`, more than 18 once `−f > 27`.
fn short_exact(v: f64) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let (mut n, mut f) = if biased == 0 { (frac, -1074) } else { (frac | 1u64 << 52, biased - 1075) };
    if n == 0 {
        return true;
    }
    let tz = n.trailing_zeros();
    n >>= tz;
    f += tz as i32;
    if f >= 0 {
        return true;
    }
    if -f > 27 {
        return false;
    }
    u128::from(n) * 5u128.pow((-f) as u32) < 10u128.pow(18)
}

/// Append [`fmt_f64`]'s text of `v` to `s` (no temporary string): the text
/// of `format!("{v}")` for `1e-5 <= |v| < 1e16`, zero and infinities, else
/// of `format!("{v:e}")`. The text comes from Żmij (Zverovich, "Faster
/// double-to-string conversion", 2025, after Giulietti's Schubfach; the
/// `zmij` crate), which finds the digits the standard library's
/// Grisu/Dragon finds (the fewest that read back as `v`, the closest to `v`
/// among them) faster (30 % fewer instructions per number than Ryū on the
/// gait2392 analyses' outputs), and lays them out as the standard library
/// does in these two ranges. Where the two could
/// break a tie differently ([`short_exact`]: whole numbers and values with
/// short exact decimals) the standard library writes the text.
pub(crate) fn push_f64(s: &mut String, v: f64) {
    use std::fmt::Write as _;
    if v.is_nan() {
        s.push_str("NaN");
        return;
    }
    if v == 0.0 {
        s.push_str(if v.is_sign_negative() { "-0" } else { "0" });
        return;
    }
    let a = v.abs();
    if a.is_infinite() || short_exact(v) {
        let _ = if a.is_infinite() || (1e-5..1e16).contains(&a) { write!(s, "{v}") } else { write!(s, "{v:e}") };
        return;
    }
    // Outside the ties Żmij's own layout is the standard library's: positional
    // (`ddd.ddd`, `0.000ddd`) for 10⁻⁵ ≤ |v| < 10¹⁶, `d.ddde[-]x` beyond; its
    // `ddd.0` is only written for whole numbers, which are short_exact.
    s.push_str(zmij::Buffer::new().format_finite(v));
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

    /// The ASCII path gives the cells of the `str` methods it replaces.
    #[test]
    fn ascii_cells_equal_the_str_split() {
        let lines = [
            "1\t\t 2 \t",
            "\t",
            "",
            "  1   2 3 ",
            " \x0b1\x0c2\r",
            "a b\tc  d \t  e",
            "time\tpelvis_tilt\tpelvis_list",
            "      0.50000000\t      4.52639516\t     -0.03032307",
            "\t\t",
            "x\x1fy z",
        ];
        for l in lines {
            let mut fast = Vec::new();
            split_ascii_cells_into(l, &mut fast);
            let slow: Vec<&str> = if l.contains('\t') { l.split('\t').map(str::trim).collect() } else { l.split_whitespace().collect() };
            assert_eq!(fast, slow, "{l:?}");
        }
    }

    /// `parse_ascii_row` gives the cells and values of splitting and
    /// parsing each cell, and names the same first bad cell.
    #[test]
    fn ascii_rows_equal_split_then_parse() {
        let lines = [
            "      0.50000000\t      4.52639516\t     -0.03032307",
            "      0.50000000000000000000\t     28.30815054449919543345\t",
            "0.5 1 2.5e-3 -inf NaN",
            "1\t\t2",
            "1\t2\t\t",
            "\t",
            "",
            "   ",
            "1\tx\t2",
            "1 2x 3",
            "1\t 2 \t3 ",
            "1.\t.5\t-.5\t+7\t-\t.",
            "12345678901234567890\t0.00000000000000000000001",
            " \x0b1\x0c2\r",
            "1e5\t1E-5\tinf\tInfinity",
            "1\t2 3\t4",
        ];
        for l in lines {
            let mut cells = Vec::new();
            split_cells_trimmed_into(l, &mut cells);
            let mut out = Vec::new();
            let r = parse_ascii_row(l, &mut out);
            assert_eq!(r.cells, cells.len(), "{l:?}");
            let want_bad = cells.iter().position(|c| c.parse::<f64>().is_err());
            assert_eq!(r.bad.map(|(k, _, _)| k), want_bad, "{l:?}");
            if let Some((k, lo, hi)) = r.bad {
                assert_eq!(&l[lo..hi], cells[k], "{l:?}");
            }
            for (k, c) in cells.iter().enumerate() {
                match c.parse::<f64>() {
                    Ok(v) => assert!(v.to_bits() == out[k].to_bits() || (v.is_nan() && out[k].is_nan()), "{l:?} cell {k}"),
                    Err(_) => assert!(out[k].is_nan()),
                }
            }
        }
    }

    /// The fast path of `parse_f64` is `parse` bit for bit, and what it
    /// leaves to `parse` parses (or fails) as `parse` does.
    #[test]
    fn parse_f64_is_parse_bit_for_bit() {
        let fixed = [
            "0",
            "-0",
            "+0",
            "-0.00000000",
            "4.52639516",
            "-17.99348041",
            "1.",
            ".5",
            "-.5",
            "9007199254740992",
            "9007199254740993",
            "0.1",
            "123456789012345678",
            "1234567890123456789",
            "12345678901234567890",
            "0.0000000000000000000001",
            "0.00000000000000000000001",
            "1e5",
            "-1.5E-3",
            "inf",
            "-inf",
            "NaN",
            "nan",
            "",
            "-",
            ".",
            "1..2",
            "1-2",
            "--1",
            "+-1",
            " 1",
            "1 ",
            "0x10",
            "1_000",
        ];
        let same = |c: &str| match (parse_f64(c), c.parse::<f64>()) {
            (Ok(a), Ok(b)) => assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{c:?}: {a} vs {b}"),
            (Err(_), Err(_)) => {}
            (a, b) => panic!("{c:?}: {a:?} vs {b:?}"),
        };
        for c in fixed {
            same(c);
        }
        // Random plain decimals: 1–20 digits, the point anywhere (or none).
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for _ in 0..200_000 {
            let n = 1 + (next() % 20) as usize;
            let mut c = String::new();
            match next() % 3 {
                0 => c.push('-'),
                1 => c.push('+'),
                _ => {}
            }
            let point = (next() % (n as u64 + 2)) as usize;
            for i in 0..n {
                if i == point {
                    c.push('.');
                }
                c.push(char::from(b'0' + (next() % 10) as u8));
            }
            same(&c);
        }
    }

    /// The standard library's text, the one `push_f64` must reproduce.
    fn std_text(v: f64) -> String {
        if v.is_nan() {
            return "NaN".into();
        }
        let a = v.abs();
        if a == 0.0 || a.is_infinite() || (1e-5..1e16).contains(&a) { format!("{v}") } else { format!("{v:e}") }
    }

    /// `push_f64` writes the standard library's text exactly: special
    /// values, powers of ten and their neighbours, the range limits, and a
    /// random bit patterns, random decimals of every magnitude and values with few fraction bits.
    #[test]
    fn push_f64_is_the_standard_text() {
        let check = |v: f64| {
            let mut s = String::new();
            push_f64(&mut s, v);
            assert_eq!(s, std_text(v), "{:?} ({:#x})", v, v.to_bits());
        };
        for v in [0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MIN_POSITIVE, f64::MAX, f64::MIN, 5e-324, 1e-5, 1e16, 0.1, 60.0, 123456789.0] {
            check(v);
            check(-v);
        }
        for e in -324..=308 {
            let p: f64 = format!("1e{e}").parse().unwrap();
            for v in [p, p.next_up(), p.next_down(), 1.5 * p, 9.999999999999999 * p] {
                check(v);
                check(-v);
            }
        }
        let mut x: u64 = 0x2545_F491_4F6C_DD1D;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        // A tie of two 17-digit candidates (…797.25): shortest-digit
        // algorithms round it to even.
        check(f64::from_bits(0xc310_565a_94b4_e5f5));
        for _ in 0..400_000 {
            check(f64::from_bits(next()));
        }
        // Few fraction bits (ties and short exact decimals) and every scale
        // around them: m · 2^e, m of 1–53 bits, e in −90…60.
        for _ in 0..400_000 {
            let bits = 1 + next() % 53;
            let m = (next() >> (64 - bits)) as f64;
            let e = (next() % 151) as i32 - 90;
            check(m * 2f64.powi(e));
        }
        for _ in 0..400_000 {
            // A decimal of 1–17 digits times 10^(−12…20), as tables hold.
            let digits = 1 + next() % 17;
            let m = next() % 10u64.pow(digits as u32);
            let e = (next() % 33) as i32 - 12;
            let v: f64 = format!("{m}e{e}").parse().unwrap();
            check(v);
            check(-v);
        }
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
