//! What to scale by: measurements (marker pairs whose model and
//! experimental distances give a factor for some axes of some bodies),
//! manual scales, and the resulting per-body [`ScaleSet`].
//!
//! These mirror OpenSim 4.6's `Measurement` / `MarkerPair` / `BodyScale`,
//! `Scale` and `ScaleSet` (opensim-core `OpenSim/Tools/Measurement.cpp`,
//! `OpenSim/Common/Scale.cpp`).

use nalgebra::Vector3;
use sinew_model::{BodyIndex, Model};

/// A `BodyScale` of a measurement: the measured factor goes to these axes
/// of this body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyScale {
    pub body: String,
    /// X, Y, Z: which axes take the factor.
    pub axes: [bool; 3],
    /// Where it was defined, for messages (opaque to this crate).
    pub origin: String,
}

/// A `Measurement`: the mean over its marker pairs of (experimental
/// distance / model distance) scales the axes of its body scales.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub name: String,
    pub apply: bool,
    /// Marker pairs (model marker names, also the static trial's names).
    pub marker_pairs: Vec<[String; 2]>,
    pub body_scales: Vec<BodyScale>,
    /// Where it was defined, for messages (opaque to this crate).
    pub origin: String,
}

/// A manual `Scale`: these factors for this body (`segment`).
#[derive(Debug, Clone, PartialEq)]
pub struct ManualScale {
    pub body: String,
    pub factors: Vector3<f64>,
    pub apply: bool,
    /// Where it was defined, for messages (opaque to this crate).
    pub origin: String,
}

/// One step of `scaling_order`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalingStep {
    /// `measurements`: every applied measurement, in order.
    Measurements,
    /// `manualScale`: every applied manual scale, in order (each overwrites
    /// all three factors of its body).
    ManualScale,
}

/// Scale factors per body (model body order, ground included), all 1 to
/// start with: OpenSim's ScaleSet with one `Scale` per physical frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleSet {
    /// Body names, model order (index 0 is ground).
    pub bodies: Vec<String>,
    /// X, Y, Z factors of each body.
    pub factors: Vec<Vector3<f64>>,
}

impl ScaleSet {
    /// Factors (1, 1, 1) for every body of `model`.
    pub fn unity(model: &Model) -> Self {
        Self {
            bodies: model.bodies().iter().map(|b| b.name.clone()).collect(),
            factors: vec![Vector3::new(1.0, 1.0, 1.0); model.bodies().len()],
        }
    }

    pub fn body_index(&self, name: &str) -> Option<BodyIndex> {
        (self.bodies.iter().position(|b| b == name)).map(BodyIndex)
    }

    /// Factors of a body by name.
    pub fn get(&self, name: &str) -> Option<Vector3<f64>> {
        self.body_index(name).map(|i| self.factors[i])
    }
}
