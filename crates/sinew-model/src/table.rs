//! Labelled time series: the in-memory form of OpenSim's storage tables
//! (`.mot`/`.sto`, read and written by `sinew-io`'s `storage` module), as
//! the solvers take them. Values are kept as the source gave them; the
//! angle unit is recorded in `in_degrees` and converted with
//! [`StorageTable::convert_to_radians`], `q_rad = q_deg · π/180`. Also the
//! plain [`Trajectory`] of a metrics input file.

use std::path::{Path, PathBuf};

/// Samples of a trajectory file (`.csv`, `.sto`/`.mot` or `.trc`, read by
/// `sinew-io`'s `trajectory` module): one row per time sample, one column
/// per coordinate, values as the file gives them (a `.trc`'s markers in
/// metres).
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

/// A time series table from a `.mot`/`.sto` file.
#[derive(Debug, Clone, PartialEq)]
pub struct StorageTable {
    /// The name line (e.g. `Coordinates`); empty when the file has none.
    pub name: String,
    /// `version=` as declared; `None` for old files without it.
    pub version: Option<i32>,
    /// `inDegrees=` as declared; see [`StorageTable::assumed_in_degrees`].
    pub in_degrees: Option<bool>,
    /// Header lines before `endheader` that are not interpreted here (free
    /// text, blank lines, `OpenSimVersion=`, `DataType=`, `range`, ...), in
    /// file order, trailing blanks removed.
    pub header_lines: Vec<String>,
    /// Data column labels, excluding the time column.
    pub labels: Vec<String>,
    /// Label of the time column, usually `time`.
    pub time_label: String,
    /// Time column, seconds.
    pub time_s: Vec<f64>,
    /// `[row][column]`, columns in the order of `labels`.
    pub data: Vec<Vec<f64>>,
}

/// Linear interpolation of the samples `(x, y)` (`x` ascending) at `t`,
/// held at the end values outside `[x₀, xₙ₋₁]`:
/// `y(t) = y_k + (y_{k+1} − y_k)·(t − x_k)/(x_{k+1} − x_k)` for
/// `x_k ≤ t < x_{k+1}`. An empty series reads as 0.
pub fn interp_linear(x: &[f64], y: &[f64], t: f64) -> f64 {
    let n = x.len().min(y.len());
    if n == 0 {
        return 0.0;
    }
    if t <= x[0] || n == 1 {
        return y[0];
    }
    if t >= x[n - 1] {
        return y[n - 1];
    }
    let k = x[..n].partition_point(|v| *v <= t).saturating_sub(1).min(n - 2);
    y[k] + (y[k + 1] - y[k]) * (t - x[k]) / (x[k + 1] - x[k])
}

/// Times at which the samples `f(t)` rise through `threshold` (from below
/// to at or above it), each found by linear interpolation between the two
/// samples around the crossing: heel strikes from a vertical ground force.
pub fn rising_crossings(times: &[f64], f: &[f64], threshold: f64) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 1..f.len().min(times.len()) {
        if f[i - 1] < threshold && f[i] >= threshold {
            let a = (threshold - f[i - 1]) / (f[i] - f[i - 1]);
            out.push(times[i - 1] + a * (times[i] - times[i - 1]));
        }
    }
    out
}

impl StorageTable {
    /// A new table named `name` with `version=1`, `inDegrees` as given, no
    /// extra header lines and time label `time`.
    pub fn new(name: impl Into<String>, in_degrees: bool, labels: Vec<String>, time_s: Vec<f64>, data: Vec<Vec<f64>>) -> Self {
        Self {
            name: name.into(),
            version: Some(1),
            in_degrees: Some(in_degrees),
            header_lines: Vec::new(),
            labels,
            time_label: "time".to_string(),
            time_s,
            data,
        }
    }

    /// Index of the data column labelled `label` (exact match; the time
    /// column is not a data column).
    pub fn column(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// The values of data column `index`, one per row (empty if there is no
    /// such column).
    pub fn column_values(&self, index: usize) -> Vec<f64> {
        if index >= self.labels.len() {
            return Vec::new();
        }
        self.data.iter().filter_map(|r| r.get(index).copied()).collect()
    }

    pub fn n_rows(&self) -> usize {
        self.data.len()
    }

    /// Number of data columns (excluding time).
    pub fn n_columns(&self) -> usize {
        self.labels.len()
    }

    /// Whether rotational values are in degrees: the declared `inDegrees`;
    /// if absent, degrees for old files without `version=` (OpenSim's rule
    /// for `.mot` files, where old angle data live) and radians for files with
    /// `version=`. For OpenSim's exact rule, which needs the file name, use
    /// [`assumed_in_degrees_for`](Self::assumed_in_degrees_for).
    pub fn assumed_in_degrees(&self) -> bool {
        self.in_degrees.unwrap_or(self.version.is_none())
    }

    /// Whether OpenSim 4.6 `Storage` reads the file `path` this table came
    /// from as in degrees: the declared `inDegrees`; if absent, radians for
    /// files with `version=`; for old files without `version=` ("Old version
    /// storage/motion file encountered"), degrees if the extension is `.mot`
    /// and radians otherwise (checked with OpenSim 4.6).
    pub fn assumed_in_degrees_for(&self, path: &Path) -> bool {
        let mot = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mot"));
        self.in_degrees.unwrap_or(self.version.is_none() && mot)
    }

    /// Convert the columns whose label satisfies `is_rotational` from degrees
    /// to radians (`x · π/180`) and set `in_degrees = Some(false)`.
    /// Translational columns are left unchanged (already metres). Does
    /// nothing if the table is already in radians
    /// ([`assumed_in_degrees`](Self::assumed_in_degrees) is false).
    pub fn convert_to_radians(&mut self, is_rotational: impl Fn(&str) -> bool) {
        if self.assumed_in_degrees() {
            self.scale_columns(&is_rotational, std::f64::consts::PI / 180.0);
        }
        self.in_degrees = Some(false);
    }

    /// Convert the columns whose label satisfies `is_rotational` from
    /// radians to degrees (`x · 180/π`) and set `in_degrees = Some(true)`.
    /// Does nothing if the table is already in degrees.
    pub fn convert_to_degrees(&mut self, is_rotational: impl Fn(&str) -> bool) {
        if !self.assumed_in_degrees() {
            self.scale_columns(&is_rotational, 180.0 / std::f64::consts::PI);
        }
        self.in_degrees = Some(true);
    }

    fn scale_columns(&mut self, is_rotational: &dyn Fn(&str) -> bool, factor: f64) {
        let cols: Vec<usize> = self.labels.iter().enumerate().filter(|(_, l)| is_rotational(l)).map(|(i, _)| i).collect();
        for row in &mut self.data {
            for &c in &cols {
                if let Some(v) = row.get_mut(c) {
                    *v *= factor;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn interpolation_and_crossings() {
        let x = [0.0, 1.0, 3.0];
        let y = [2.0, 4.0, 0.0];
        assert_eq!(super::interp_linear(&x, &y, -1.0), 2.0);
        assert_eq!(super::interp_linear(&x, &y, 0.5), 3.0);
        assert_eq!(super::interp_linear(&x, &y, 2.0), 2.0);
        assert_eq!(super::interp_linear(&x, &y, 9.0), 0.0);
        assert_eq!(super::interp_linear(&[], &[], 1.0), 0.0);
        // 0 → 10 N crosses 5 N half-way; 10 → 0 falls, no strike; 0 → 20 N at a quarter.
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let f = [0.0, 10.0, 0.0, 0.0, 20.0];
        assert_eq!(super::rising_crossings(&t, &f, 5.0), vec![0.5, 3.25]);
    }
}
