//! Loaded-vs-unloaded comparison of ID results: torque curves side by side,
//! optionally normalised to the gait cycle, and a peaks table.
//!
//! # Gait cycle
//!
//! Heel strikes are the times the vertical ground reaction of one foot
//! rises through a threshold (default 20 N): the first sample pair
//! `(Fᵢ < F*, Fᵢ₊₁ ≥ F*)`, located by linear interpolation. One cycle runs
//! from the first heel strike to the next heel strike of the same foot; the
//! curves are resampled (linear interpolation) at 0, 1, …, 100 % of it.
//!
//! # Peaks
//!
//! For each column and condition: the maximum and minimum and their time
//! (or cycle %), and the largest magnitude; for conditions after the first,
//! the change of the largest magnitude relative to the first condition.

use crate::IdError;
use crate::tool::IdResult;

pub use sinew_model::table::{interp_linear as interp, rising_crossings as heel_strikes};

/// One condition of a comparison.
#[derive(Debug, Clone)]
pub struct Condition {
    pub name: String,
    pub result: IdResult,
}

/// How to put the conditions on a common axis.
#[derive(Debug, Clone, PartialEq)]
pub enum Axis {
    /// Each condition's own time, s.
    Time,
    /// Percent of the first full gait cycle of the external force named
    /// `force` (vertical threshold `threshold_n`).
    GaitCycle { force: String, threshold_n: f64 },
}

/// Curves of several conditions for a set of columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Column labels compared (e.g. `knee_angle_r_moment`).
    pub columns: Vec<String>,
    pub conditions: Vec<String>,
    /// `x[condition]`: time (s) or cycle (%).
    pub x: Vec<Vec<f64>>,
    /// `y[condition][column][sample]`.
    pub y: Vec<Vec<Vec<f64>>>,
    /// `"time_s"` or `"gait_cycle_percent"`.
    pub x_label: String,
    /// Heel strikes used per condition (empty on the time axis).
    pub cycles: Vec<[f64; 2]>,
}

/// A peaks-table row.
#[derive(Debug, Clone, PartialEq)]
pub struct Peak {
    pub column: String,
    pub condition: String,
    pub max: f64,
    pub x_at_max: f64,
    pub min: f64,
    pub x_at_min: f64,
    pub peak_abs: f64,
    /// `(peak_abs / first condition's peak_abs − 1)·100`, None for the first.
    pub change_percent: Option<f64>,
}

/// Build the comparison of `columns` across `conditions`.
pub fn compare(conditions: &[Condition], columns: &[String], axis: &Axis) -> Result<Comparison, IdError> {
    if conditions.is_empty() {
        return Err(IdError::NoConditions);
    }
    let mut x_all = Vec::new();
    let mut y_all = Vec::new();
    let mut cycles = Vec::new();
    for c in conditions {
        let r = &c.result;
        let idx: Vec<usize> = columns
            .iter()
            .map(|l| r.column(l).ok_or_else(|| IdError::ConditionColumn { condition: c.name.clone(), column: l.clone(), columns: r.labels.clone() }))
            .collect::<Result<_, _>>()?;
        let cols: Vec<Vec<f64>> = idx.iter().map(|&k| r.tau.iter().map(|row| row[k]).collect()).collect();
        match axis {
            Axis::Time => {
                x_all.push(r.times_s.clone());
                y_all.push(cols);
            }
            Axis::GaitCycle { force, threshold_n } => {
                let fi = r.external_forces.iter().position(|n| n == force).ok_or_else(|| IdError::ConditionForce {
                    condition: c.name.clone(),
                    force: force.clone(),
                    forces: r.external_forces.clone(),
                })?;
                let fy: Vec<f64> = r.external_vertical_n.iter().map(|v| v[fi]).collect();
                let hs = heel_strikes(&r.times_s, &fy, *threshold_n);
                if hs.len() < 2 {
                    return Err(IdError::HeelStrikes { condition: c.name.clone(), force: force.clone(), found: hs.len(), threshold_n: *threshold_n });
                }
                let (a, b) = (hs[0], hs[1]);
                cycles.push([a, b]);
                let pct: Vec<f64> = (0..=100).map(|i| i as f64).collect();
                let ys = cols.iter().map(|col| pct.iter().map(|p| interp(&r.times_s, col, a + (b - a) * p / 100.0)).collect()).collect();
                x_all.push(pct);
                y_all.push(ys);
            }
        }
    }
    Ok(Comparison {
        columns: columns.to_vec(),
        conditions: conditions.iter().map(|c| c.name.clone()).collect(),
        x: x_all,
        y: y_all,
        x_label: match axis {
            Axis::Time => "time_s".into(),
            Axis::GaitCycle { .. } => "gait_cycle_percent".into(),
        },
        cycles,
    })
}

impl Comparison {
    /// Peaks table (module docs).
    pub fn peaks(&self) -> Vec<Peak> {
        let mut out = Vec::new();
        for (j, col) in self.columns.iter().enumerate() {
            let mut first_abs = None;
            for (c, cond) in self.conditions.iter().enumerate() {
                let y = &self.y[c][j];
                let x = &self.x[c];
                let (mut imax, mut imin) = (0, 0);
                for i in 0..y.len() {
                    if y[i] > y[imax] {
                        imax = i;
                    }
                    if y[i] < y[imin] {
                        imin = i;
                    }
                }
                let peak_abs = y[imax].abs().max(y[imin].abs());
                let change = first_abs.map(|f: f64| (peak_abs / f - 1.0) * 100.0);
                if c == 0 {
                    first_abs = Some(peak_abs);
                }
                out.push(Peak {
                    column: col.clone(),
                    condition: cond.clone(),
                    max: y[imax],
                    x_at_max: x[imax],
                    min: y[imin],
                    x_at_min: x[imin],
                    peak_abs,
                    change_percent: change,
                });
            }
        }
        out
    }

    /// Curves as CSV. On the gait-cycle axis all conditions share `x` and
    /// the file has one `x` column; on the time axis each condition has its
    /// own time column (rows padded with empty cells).
    pub fn curves_csv(&self) -> String {
        let mut s = String::new();
        let shared = self.x_label == "gait_cycle_percent";
        let mut header = Vec::new();
        if shared {
            header.push(self.x_label.clone());
        }
        for c in &self.conditions {
            if !shared {
                header.push(format!("{} [{c}]", self.x_label));
            }
            for col in &self.columns {
                header.push(format!("{col} [{c}]"));
            }
        }
        s.push_str(&csv_row(&header));
        let n = self.x.iter().map(|x| x.len()).max().unwrap_or(0);
        for i in 0..n {
            let mut row = Vec::new();
            if shared {
                row.push(fmt(self.x[0][i]));
            }
            for (c, x) in self.x.iter().enumerate() {
                if !shared {
                    row.push(x.get(i).map_or(String::new(), |v| fmt(*v)));
                }
                for j in 0..self.columns.len() {
                    row.push(self.y[c][j].get(i).map_or(String::new(), |v| fmt(*v)));
                }
            }
            s.push_str(&csv_row(&row));
        }
        s
    }
}

/// Peaks as CSV.
pub fn peaks_csv(peaks: &[Peak], x_label: &str) -> String {
    let mut s = csv_row(&[
        "column".into(),
        "condition".into(),
        "max".into(),
        format!("{x_label}_at_max"),
        "min".into(),
        format!("{x_label}_at_min"),
        "peak_abs".into(),
        "peak_abs_change_percent_vs_first".into(),
    ]);
    for p in peaks {
        s.push_str(&csv_row(&[
            p.column.clone(),
            p.condition.clone(),
            fmt(p.max),
            fmt(p.x_at_max),
            fmt(p.min),
            fmt(p.x_at_min),
            fmt(p.peak_abs),
            p.change_percent.map_or(String::new(), fmt),
        ]));
    }
    s
}

fn fmt(v: f64) -> String {
    format!("{v}")
}

fn csv_row(cells: &[String]) -> String {
    let quoted: Vec<String> = cells.iter().map(|c| if c.contains([',', '"', '\n']) { format!("\"{}\"", c.replace('"', "\"\"")) } else { c.clone() }).collect();
    format!("{}\n", quoted.join(","))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_model::CoordIndex;

    #[test]
    fn heel_strikes_interpolate_the_crossing() {
        let t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
        let f = [0.0, 10.0, 30.0, 500.0, 0.0, 40.0];
        let hs = heel_strikes(&t, &f, 20.0);
        assert_eq!(hs.len(), 2);
        assert!((hs[0] - 0.15).abs() < 1e-12);
        assert!((hs[1] - 0.45).abs() < 1e-12);
    }

    fn result(vals: Vec<f64>, fy: Vec<f64>) -> IdResult {
        let n = vals.len();
        IdResult {
            times_s: (0..n).map(|i| i as f64 * 0.1).collect(),
            coordinates: vec![CoordIndex(0)],
            labels: vec!["knee_angle_r_moment".into()],
            tau: vals.into_iter().map(|v| vec![v]).collect(),
            notes: vec![],
            warnings: vec![],
            external_forces: vec!["right".into()],
            external_vertical_n: fy.into_iter().map(|v| vec![v]).collect(),
            body_force_labels: vec![],
            loaded_external: vec![],
            body_forces: vec![],
        }
    }

    #[test]
    fn cycle_normalisation_and_peaks() {
        // Linear ramp; heel strikes at t = 0.15 and 0.45.
        let fy = vec![0.0, 10.0, 30.0, 500.0, 0.0, 40.0, 60.0];
        let a = Condition { name: "unloaded".into(), result: result((0..7).map(|i| i as f64).collect(), fy.clone()) };
        let b = Condition { name: "loaded".into(), result: result((0..7).map(|i| 2.0 * i as f64).collect(), fy) };
        let axis = Axis::GaitCycle { force: "right".into(), threshold_n: 20.0 };
        let cmp = compare(&[a, b], &["knee_angle_r_moment".into()], &axis).unwrap();
        assert_eq!(cmp.x[0].len(), 101);
        // tau = 10 t: at 0 % t = 0.15 → 1.5; at 100 % t = 0.45 → 4.5.
        assert!((cmp.y[0][0][0] - 1.5).abs() < 1e-12);
        assert!((cmp.y[0][0][100] - 4.5).abs() < 1e-12);
        let p = cmp.peaks();
        assert_eq!(p.len(), 2);
        assert!((p[0].peak_abs - 4.5).abs() < 1e-12);
        assert!((p[1].change_percent.unwrap() - 100.0).abs() < 1e-9);
        let csv = cmp.curves_csv();
        assert!(csv.starts_with("gait_cycle_percent,knee_angle_r_moment [unloaded],knee_angle_r_moment [loaded]\n"));
        assert_eq!(csv.lines().count(), 102);
        assert!(matches!(compare(&cmp_conditions_without_strikes(), &["knee_angle_r_moment".into()], &axis), Err(IdError::HeelStrikes { found: 0, .. })));
    }

    fn cmp_conditions_without_strikes() -> Vec<Condition> {
        vec![Condition { name: "x".into(), result: result(vec![1.0; 4], vec![100.0; 4]) }]
    }
}
