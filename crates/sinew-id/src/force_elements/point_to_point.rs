//! `PointToPointSpring`: a linear spring between a point on each of two
//! bodies (Simbody `Force::TwoPointLinearSpring`).
//!
//! ```text
//! r = p₂ − p₁,  d = |r|,  F₁ = k (d − d₀) r/d  on body 1 at p₁,  −F₁ on body 2 at p₂
//! ```
//!
//! (no force when the points coincide). As in OpenSim 4.6, `point1` and
//! `point2` are taken in the frames of the *bodies* the sockets lead to,
//! even when a socket names an offset frame
//! (`PointToPointSpring::extendAddToSystemAfterSubcomponents` passes the
//! base mobilized body with the raw point).

use nalgebra::Vector3;
use sinew_model::{ForceElement, Model};

use super::ElementState;
use crate::IdError;
use sinew_model::BodyIndex;

#[derive(Debug, Clone, PartialEq)]
pub struct PointToPointSpring {
    pub name: String,
    pub body1: BodyIndex,
    pub point1_m: Vector3<f64>,
    pub body2: BodyIndex,
    pub point2_m: Vector3<f64>,
    /// N/m.
    pub stiffness: f64,
    /// m.
    pub rest_length_m: f64,
}

impl PointToPointSpring {
    pub fn from_force_element(model: &Model, f: &ForceElement) -> Result<Self, IdError> {
        let [b1, b2] = f.bodies[..] else {
            return Err(IdError::ForceEnds {
                type_name: f.type_name.clone(),
                force: f.name.clone(),
                what: "bodies",
                elements: "socket_body1/socket_body2 or body1/body2",
                found: f.bodies.len(),
            });
        };
        let v = |k: &str| f.vectors.get(k).filter(|v| v.len() == 3).map(|v| Vector3::new(v[0], v[1], v[2])).unwrap_or_else(Vector3::zeros);
        let _ = model;
        Ok(Self {
            name: f.name.clone(),
            body1: b1,
            point1_m: v("point1"),
            body2: b2,
            point2_m: v("point2"),
            stiffness: f.scalars.get("stiffness").copied().unwrap_or(1.0),
            rest_length_m: f.scalars.get("rest_length").copied().unwrap_or(0.0),
        })
    }

    /// `(p₁, p₂, F₁)`: the points in ground and the force on body 1 (N).
    pub fn force(&self, s: &ElementState) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let p1 = s.kin.point_in_ground(self.body1, &self.point1_m);
        let p2 = s.kin.point_in_ground(self.body2, &self.point2_m);
        let r = p2 - p1;
        let d = r.norm();
        if d == 0.0 {
            return (p1, p2, Vector3::zeros());
        }
        (p1, p2, r * (self.stiffness * (d - self.rest_length_m) / d))
    }
}
