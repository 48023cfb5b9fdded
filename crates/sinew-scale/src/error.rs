//! The one error type of `sinew-scale`.
//!
//! Errors that come from a user's specification (a measurement, a manual
//! scale, a marker of the marker set) start with that item's `origin`: an
//! opaque label the caller supplies (for example the setup file and the XML
//! element with its line), so a message can point at the place to fix
//! without this crate knowing about files.

use sinew_ik::IkError;
use sinew_model::ModelError;
use sinew_muscle::path::PathError;

/// `origin: ` when an origin is known, else nothing.
pub(crate) fn at(origin: &str) -> String {
    if origin.is_empty() { String::new() } else { format!("{origin}: ") }
}

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScaleError {
    /// A measurement names a marker the model does not have.
    #[error("{}measurement '{measurement}': marker '{marker}' is not in the model{}", at(origin), hint(closest))]
    MarkerNotInModel { origin: String, measurement: String, marker: String, closest: Option<String> },
    /// A measurement names a marker the static trial does not have.
    #[error("{}measurement '{measurement}': marker '{marker}' is not in the static trial{}", at(origin), hint(closest))]
    MarkerNotInTrial { origin: String, measurement: String, marker: String, closest: Option<String> },
    /// A measurement marker is a gap (NaN) in a frame of the time range:
    /// OpenSim would silently drop the whole measurement.
    #[error(
        "{}measurement '{measurement}': marker '{marker}' has no data at t = {time_s} s (frame {frame} of the static trial), inside the time range; fill the gap or narrow the time range",
        at(origin)
    )]
    MarkerGap { origin: String, measurement: String, marker: String, time_s: f64, frame: usize },
    /// A measurement without marker pairs.
    #[error("{}measurement '{measurement}' has no marker pairs", at(origin))]
    NoMarkerPairs { origin: String, measurement: String },
    /// The two markers of a pair coincide on the model: no scale factor.
    #[error(
        "{}measurement '{measurement}': markers '{marker1}' and '{marker2}' coincide on the model (distance {distance_m} m)",
        at(origin)
    )]
    ZeroModelDistance { origin: String, measurement: String, marker1: String, marker2: String, distance_m: f64 },
    /// A `BodyScale` names a body the model does not have.
    #[error(
        "{}measurement '{measurement}': BodyScale names body '{body}', which the model does not have{} (OpenSim ignores it silently; remove it, or allow it with the lenient option)",
        at(origin),
        hint(closest)
    )]
    UnknownBody { origin: String, measurement: String, body: String, closest: Option<String> },
    /// A manual scale names a body the model does not have.
    #[error("{}manual Scale names segment '{body}', which the model does not have{}", at(origin), hint(closest))]
    UnknownManualBody { origin: String, body: String, closest: Option<String> },
    /// A `BodyScale` with an axis name other than X, Y, Z.
    #[error("{}measurement '{measurement}': BodyScale '{body}': axis '{axis}' is not X, Y or Z", at(origin))]
    BadAxis { origin: String, measurement: String, body: String, axis: String },
    /// A scale factor that is zero, negative or not finite.
    #[error("{}{what}: scale factor {value} is not a positive finite number", at(origin))]
    BadFactor { origin: String, what: String, value: f64 },
    /// A time range that selects no frame of the marker data.
    #[error(
        "{}{what} time range [{t0}, {t1}] s selects no frames of the static trial (its times run from {first} to {last} s)",
        at(origin)
    )]
    EmptyTimeRange { origin: String, what: String, t0: f64, t1: f64, first: f64, last: f64 },
    /// Marker data whose shape is inconsistent.
    #[error("static trial: {0}")]
    BadTrial(String),
    /// A subject mass that is not positive and finite.
    #[error("subject mass {0} kg is not a positive finite number")]
    BadMass(f64),
    /// The model has no mass to scale to the subject's.
    #[error("the model's total mass is {0} kg: cannot scale it to a subject mass")]
    NoModelMass(f64),
    /// OpenSim refuses non-uniform scaling of a translational coupled
    /// coordinate (`CoordinateCouplerConstraint::extendScale`).
    #[error(
        "coupler constraint '{constraint}': its dependent coordinate is translational and body '{body}' is scaled non-uniformly {factors:?}; OpenSim does not define this (it throws) and neither does Sinew"
    )]
    NonUniformCoupler { constraint: String, body: String, factors: [f64; 3] },
    /// A marker of a marker set names a body the model does not have.
    #[error("{}marker '{marker}' is on body '{body}', which the model does not have{}", at(origin), hint(closest))]
    MarkerSetBody { origin: String, marker: String, body: String, closest: Option<String> },
    /// The static pose could not be solved.
    #[error("marker placer: {0}")]
    Ik(#[from] IkError),
    /// A muscle path could not be evaluated (path lengths before/after).
    #[error("muscle path: {0}")]
    Path(#[from] PathError),
    /// The scaled model failed validation.
    #[error("scaled model: {0}")]
    Model(#[from] ModelError),
    /// A result that is not finite (a failure, never a number).
    #[error("{0} is not finite")]
    NonFinite(String),
}

fn hint(closest: &Option<String>) -> String {
    match closest {
        Some(c) => format!(" (did you mean '{c}'?)"),
        None => String::new(),
    }
}

pub(crate) fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    sinew_model::names::closest(name, candidates).map(str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_names() {
        let e = ScaleError::UnknownBody {
            origin: "setup.xml: <BodyScale> (line 3)".into(),
            measurement: "thigh".into(),
            body: "femur_R".into(),
            closest: Some("femur_r".into()),
        };
        let s = e.to_string();
        assert!(s.starts_with("setup.xml: <BodyScale> (line 3): measurement 'thigh'"), "{s}");
        assert!(s.contains("did you mean 'femur_r'"), "{s}");
    }
}
