//! Point kinematics (OpenSim 4.6 `PointKinematics`): a point fixed on a
//! body, its position, velocity and acceleration in ground, or — with
//! `relative_to_body_name` — its position located in that body's frame and
//! its (ground) velocity and acceleration re-expressed in that body's axes
//! (OpenSim's `expressVectorInAnotherFrame`: not the velocity relative to
//! the body).
//!
//! OpenSim 4.6 writes the columns as `state_0 state_1 state_2` (the
//! `<point>_X/_Y/_Z` labels are built after its storages, and never used);
//! Sinew writes the same labels.

use nalgebra::Vector3;
use sinew_model::Model;
use sinew_model::velocity::MotionWorkspace;

use crate::AnalyzeError;
use sinew_model::BodyIndex;

#[derive(Debug, Clone, PartialEq)]
pub struct PointKinematicsSpec {
    pub body: BodyIndex,
    pub point_m: Vector3<f64>,
    /// Body the results are expressed in (`None`: ground).
    pub relative_to: Option<BodyIndex>,
    pub point_name: String,
}

impl PointKinematicsSpec {
    pub fn resolve(model: &Model, body: &str, point_m: Vector3<f64>, relative_to: &str, point_name: &str) -> Result<Self, AnalyzeError> {
        let find =
            |n: &str| model.body_index(n).ok_or_else(|| AnalyzeError::Invalid(format!("PointKinematics: body '{n}' is not in model '{}'", model.name())));
        let body = find(body)?;
        let relative_to = match relative_to.trim() {
            "" | "none" => None,
            n => Some(find(n)?).filter(|&b| b != BodyIndex::GROUND),
        };
        Ok(Self { body, point_m, relative_to, point_name: point_name.to_string() })
    }

    pub fn labels(&self) -> Vec<String> {
        (0..3).map(|i| format!("state_{i}")).collect()
    }

    /// Position, velocity and acceleration rows.
    pub fn record(&self, mw: &MotionWorkspace) -> [Vec<f64>; 3] {
        let mut p = mw.point(self.body, &self.point_m);
        let mut v = mw.point_velocity(self.body, &self.point_m);
        let mut a = mw.point_acceleration(self.body, &self.point_m);
        if let Some(b) = self.relative_to {
            let rt = mw.rot[b].transpose();
            p = rt * (p - mw.pos[b]);
            v = rt * v;
            a = rt * a;
        }
        [p.as_slice().to_vec(), v.as_slice().to_vec(), a.as_slice().to_vec()]
    }
}
