//! OpenSim 4.6's `GenericModelMaker`: the generic model with the markers of
//! a marker set (`Model::updateMarkerSet`). Each marker of the set replaces
//! the model's marker of the same name — removed from its place and
//! appended — or is appended if new, in the set's order.

use nalgebra::Vector3;
use sinew_model::{Marker, Model};

use crate::ScaleError;
use crate::error::closest;

/// A marker of a marker set, on a body named by the set.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSpec {
    pub name: String,
    /// Body name.
    pub body: String,
    /// Location in the body frame, m.
    pub location_m: Vector3<f64>,
    pub fixed: bool,
    /// Where it was defined, for messages (opaque to this crate).
    pub origin: String,
}

/// `model` with `markers` replacing or added to its marker set (module
/// docs). A marker on a body the model lacks is an error.
pub fn update_marker_set(model: &Model, markers: &[MarkerSpec]) -> Result<Model, ScaleError> {
    let mut m = model.clone();
    for spec in markers {
        let body = m.body_index(&spec.body).ok_or_else(|| ScaleError::MarkerSetBody {
            origin: spec.origin.clone(),
            marker: spec.name.clone(),
            body: spec.body.clone(),
            closest: closest(&spec.body, m.bodies().iter().map(|b| b.name.as_str())),
        })?;
        if !spec.location_m.iter().all(|v| v.is_finite()) {
            return Err(ScaleError::NonFinite(format!(
                "{}location of marker '{}'",
                crate::error::at(&spec.origin),
                spec.name
            )));
        }
        m.set_marker(Marker { name: spec.name.clone(), body, location_m: spec.location_m, fixed: spec.fixed })?;
    }
    Ok(m)
}
