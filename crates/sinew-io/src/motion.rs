//! Coordinate trajectories: a storage table (`.mot`/`.sto`) mapped onto a
//! model's coordinates, in SI (rad, m).
//!
//! Column labels may be coordinate names (`knee_angle_r`) or OpenSim 4 state
//! paths (`/jointset/knee_r/knee_angle_r/value`). When the table says
//! `inDegrees=yes` (or, as OpenSim assumes, says nothing), the model's
//! rotational coordinates are converted to radians; translational ones stay
//! in metres, as OpenSim does.

use std::path::Path;

use sinew_model::{Model, MotionType};

use crate::IoError;
use crate::storage::StorageTable;

/// Coordinates over time, all of the model's coordinates per row.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    pub time_s: Vec<f64>,
    /// `[row][coordinate]`, rad or m, model coordinate order.
    pub q: Vec<Vec<f64>>,
    /// Model coordinates the table lacked (filled with defaults, or by
    /// coupler constraints for dependent coordinates).
    pub missing: Vec<String>,
    /// Table columns that are not model coordinates (ignored).
    pub unused_columns: Vec<String>,
}

/// The coordinate name a column label refers to.
pub fn coordinate_label(label: &str) -> &str {
    let l = label.trim();
    if l.starts_with('/') {
        let mut parts = l.trim_end_matches('/').rsplit('/');
        let last = parts.next().unwrap_or(l);
        if matches!(last, "value" | "speed") {
            return parts.next().unwrap_or(l);
        }
        return last;
    }
    l
}

/// Map `table` onto `model`'s coordinates.
pub fn motion_from_table(model: &Model, table: &StorageTable, path: &Path) -> Result<Motion, IoError> {
    let degrees = table.assumed_in_degrees();
    let mut col_of = vec![None; model.nq()];
    let mut unused = Vec::new();
    for (j, label) in table.labels.iter().enumerate() {
        if label.trim().ends_with("/speed") {
            unused.push(label.clone());
            continue;
        }
        match model.coordinate_index(coordinate_label(label)) {
            Some(i) => {
                if col_of[i].is_some() {
                    return Err(IoError::Invalid {
                        path: path.to_path_buf(),
                        msg: format!("coordinate '{}' appears in two columns", model.coordinates()[i].name),
                    });
                }
                col_of[i] = Some(j);
            }
            None => unused.push(label.clone()),
        }
    }
    if col_of.iter().all(|c| c.is_none()) {
        return Err(IoError::Invalid {
            path: path.to_path_buf(),
            msg: format!(
                "no column names a coordinate of model '{}' (expected names such as '{}')",
                model.name(),
                model.coordinates().first().map(|c| c.name.as_str()).unwrap_or("")
            ),
        });
    }
    let missing: Vec<String> = col_of.iter().enumerate().filter(|(_, c)| c.is_none()).map(|(i, _)| model.coordinates()[i].name.clone()).collect();
    let defaults = model.default_q();
    let mut q = Vec::with_capacity(table.n_rows());
    for row in &table.data {
        let mut qi = defaults.clone();
        for (i, c) in col_of.iter().enumerate() {
            if let Some(j) = c {
                let mut v = row[*j];
                if degrees && model.coordinates()[i].motion_type == MotionType::Rotational {
                    v = v.to_radians();
                }
                qi[i] = v;
            }
        }
        // Dependent coordinates the file lacks follow their couplers.
        for cc in model.couplers() {
            if col_of[cc.dependent].is_none() {
                qi[cc.dependent] = cc.scale_factor * cc.function.value(qi[cc.independent]);
            }
        }
        q.push(qi);
    }
    Ok(Motion { time_s: table.time_s.clone(), q, missing, unused_columns: unused })
}

/// A coordinates table in OpenSim's layout: every model coordinate in model
/// order, rotational ones in degrees when `in_degrees`.
pub fn table_from_motion(model: &Model, name: &str, time_s: &[f64], q: &[Vec<f64>], in_degrees: bool) -> StorageTable {
    let labels = model.coordinates().iter().map(|c| c.name.clone()).collect();
    let data = q
        .iter()
        .map(|row| {
            row.iter().zip(model.coordinates()).map(|(v, c)| if in_degrees && c.motion_type == MotionType::Rotational { v.to_degrees() } else { *v }).collect()
        })
        .collect();
    let mut t = StorageTable::new(name, in_degrees, labels, time_s.to_vec(), data);
    t.header_lines.push("Units are S.I. units (second, meters, Newtons, ...)".into());
    if in_degrees {
        t.header_lines.push("Angles are in degrees.".into());
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels() {
        assert_eq!(coordinate_label("/jointset/knee_r/knee_angle_r/value"), "knee_angle_r");
        assert_eq!(coordinate_label("knee_angle_r"), "knee_angle_r");
    }
}
