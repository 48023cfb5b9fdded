//! Laboratory-frame rotations at the file edge.
//!
//! Motion-capture systems often record with Z up (C3D from Vicon, Qualisys,
//! …) while OpenSim models are Y up. A [`Rotation`] given as a list of
//! elementary rotations, e.g. `x:-90` (Z-up with X forward → OpenSim's Y-up:
//! `(x, y, z) ↦ (x, z, −y)`) or `x:-90,y:90`, rotates every marker position
//! and every force, point and torque triple of a ground-reaction table:
//! `p' = R p`, `R = R_k ⋯ R_1` for the rotations applied in the order written,
//! `R_x(θ) = [[1, 0, 0], [0, cos θ, −sin θ], [0, sin θ, cos θ]]` (and
//! likewise about y and z), θ in degrees.

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::IoError;
use crate::storage::StorageTable;
use crate::trc::MarkerTable;

/// A rotation of the laboratory frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotation {
    pub matrix: Matrix3<f64>,
}

impl Rotation {
    /// Parse `AXIS:DEG[,AXIS:DEG…]` (axes `x`, `y`, `z`, degrees), applied
    /// left to right; `what` names the setting in errors.
    pub fn parse(spec: &str, what: &str) -> Result<Self, IoError> {
        let bad = |msg: String| IoError::Setting { what: what.to_string(), msg };
        let mut m = Matrix3::identity();
        for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (axis, deg) = part.split_once(':').ok_or_else(|| bad(format!("'{part}': expected AXIS:DEGREES, e.g. x:-90")))?;
            let deg: f64 = deg.trim().parse().map_err(|_| bad(format!("'{part}': '{deg}' is not a number of degrees")))?;
            if !deg.is_finite() {
                return Err(bad(format!("'{part}': the angle must be finite")));
            }
            let a = match axis.trim() {
                "x" | "X" => Vector3::x_axis(),
                "y" | "Y" => Vector3::y_axis(),
                "z" | "Z" => Vector3::z_axis(),
                other => return Err(bad(format!("'{part}': axis '{other}' is not x, y or z"))),
            };
            let r = *Rotation3::from_axis_angle(&a, deg.to_radians()).matrix();
            // Snap the cosines and sines of multiples of 90° so a Z-up → Y-up
            // swap moves coordinates exactly.
            let r = r.map(|v| if (v - v.round()).abs() < 1e-15 { v.round() } else { v });
            m = r * m;
        }
        Ok(Self { matrix: m })
    }

    /// Rotate every marker position (gaps stay NaN).
    pub fn apply_to_markers(&self, t: &mut MarkerTable) {
        for frame in &mut t.positions_m {
            for p in frame.iter_mut() {
                *p = self.matrix * *p;
            }
        }
    }

    /// Rotate the triples of a ground-reaction table: every group of three
    /// columns whose labels differ only in a final `x`, `y`, `z` (e.g.
    /// `1_ground_force_vx/vy/vz`, `…_px/py/pz`, `1_ground_torque_x/y/z`).
    /// Returns the number of triples rotated.
    pub fn apply_to_table(&self, t: &mut StorageTable) -> usize {
        let mut triples = Vec::new();
        for (i, l) in t.labels.iter().enumerate() {
            if let Some(stem) = l.strip_suffix('x') {
                let y = t.labels.iter().position(|k| k.strip_suffix('y') == Some(stem));
                let z = t.labels.iter().position(|k| k.strip_suffix('z') == Some(stem));
                if let (Some(y), Some(z)) = (y, z) {
                    triples.push([i, y, z]);
                }
            }
        }
        for row in &mut t.data {
            for [a, b, c] in &triples {
                let v = self.matrix * Vector3::new(row[*a], row[*b], row[*c]);
                row[*a] = v.x;
                row[*b] = v.y;
                row[*c] = v.z;
            }
        }
        triples.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_up_to_y_up() {
        let r = Rotation::parse("x:-90", "--rotate").unwrap();
        assert_eq!(r.matrix * Vector3::new(1.0, 2.0, 3.0), Vector3::new(1.0, 3.0, -2.0));
        // Order: x then y.
        let r2 = Rotation::parse("x:-90, y:90", "--rotate").unwrap();
        assert_eq!(r2.matrix * Vector3::new(1.0, 2.0, 3.0), Vector3::new(-2.0, 3.0, -1.0));
        let back = Rotation::parse("y:-90,x:90", "--rotate").unwrap();
        assert!((back.matrix * r2.matrix - Matrix3::identity()).norm() < 1e-15);
        let odd = Rotation::parse("z:33.3", "s").unwrap().matrix;
        assert!((odd.transpose() * odd - Matrix3::identity()).norm() < 1e-15 && (odd.determinant() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bad_specs_name_the_setting() {
        for (s, want) in [("w:90", "axis 'w'"), ("x90", "AXIS:DEGREES"), ("x:ninety", "not a number"), ("x:inf", "finite")] {
            let e = Rotation::parse(s, "--rotate").unwrap_err().to_string();
            assert!(e.starts_with("--rotate: ") && e.contains(want), "{s}: {e}");
        }
    }

    #[test]
    fn table_triples_rotate_and_others_stay() {
        let labels: Vec<String> =
            ["1_ground_force_vx", "1_ground_force_vy", "1_ground_force_vz", "1_ground_torque_x", "1_ground_torque_y", "1_ground_torque_z", "other"]
                .iter()
                .map(|s| s.to_string())
                .collect();
        let mut t = StorageTable::new("g", false, labels, vec![0.0], vec![vec![1.0, 2.0, 700.0, 0.1, 0.2, 0.3, 9.0]]);
        let n = Rotation::parse("x:-90", "r").unwrap().apply_to_table(&mut t);
        assert_eq!(n, 2);
        assert_eq!(t.data[0], vec![1.0, 700.0, -2.0, 0.1, 0.3, -0.2, 9.0]);
    }
}
