//! Coordinate kinematics (OpenSim 4.6 `Kinematics`): each coordinate's value
//! `q`, speed `u` and acceleration `u̇`, in CoordinateSet order, rotational
//! ones in degrees when `in_degrees` (coupled coordinates stay as they are,
//! as OpenSim converts only `Rotational` ones). `u̇` follows
//! [`crate::Accelerations`].

use sinew_model::{Model, MotionType};

use crate::AnalyzeError;
use sinew_model::CoordIndex;

#[derive(Debug, Clone, PartialEq)]
pub struct KinematicsSpec {
    pub coordinates: Vec<CoordIndex>,
    pub in_degrees: bool,
}

impl KinematicsSpec {
    /// OpenSim's `coordinates` list (`all` or names).
    pub fn resolve(model: &Model, names: &[String], in_degrees: bool) -> Result<Self, AnalyzeError> {
        let mut coordinates = Vec::new();
        for n in names {
            if n == "all" {
                coordinates = (0..model.nq()).map(CoordIndex).collect();
                break;
            }
            coordinates.push(
                model
                    .coordinate_index(n)
                    .ok_or_else(|| AnalyzeError::Invalid(format!("Kinematics: could not find coordinate named '{n}' in model '{}'", model.name())))?,
            );
        }
        Ok(Self { coordinates, in_degrees })
    }

    pub fn labels(&self, model: &Model) -> Vec<String> {
        self.coordinates.iter().map(|&c| model.coordinates()[c].name.clone()).collect()
    }

    /// `q`, `u`, `u̇` rows.
    pub fn record(&self, model: &Model, q: &[f64], u: &[f64], udot: &[f64]) -> [Vec<f64>; 3] {
        let conv = |c: usize, v: f64| {
            if self.in_degrees && model.coordinates()[c].motion_type == MotionType::Rotational { v.to_degrees() } else { v }
        };
        let row = |x: &[f64]| self.coordinates.iter().map(|&c| conv(c.0, x[c])).collect();
        [row(q), row(u), row(udot)]
    }
}
