//! The one error type of `sinew-ik`.

/// Problems that stop an IK problem from being set up or a frame from being
/// evaluated. A frame that merely fails to converge, or has too few markers,
/// is *not* an error: it is flagged in its [`crate::FrameReport`].
#[derive(Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IkError {
    /// Constraints of the model Sinew does not model (refused unless
    /// [`crate::IkOptions::allow_unsupported`]).
    #[error("{} constraint(s) of model '{model}' Sinew cannot simulate faithfully in IK: {}; allow unsupported elements (--allow-unsupported, or allow_unsupported = true in a study's model) to solve without them", elements.len(), elements.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Unsupported { model: String, elements: Vec<sinew_model::Unsupported> },
    /// A coordinate task names a coordinate the model does not have.
    #[error("IK coordinate task '{task}': the model has no coordinate of that name")]
    UnknownCoordinate { task: String },
    /// A task weight is negative or not a number.
    #[error("IK task '{task}': weight {weight} is not a finite number >= 0")]
    BadWeight { task: String, weight: f64 },
    /// A `from_file` coordinate task whose coordinate is not in the
    /// coordinate data.
    #[error("IK coordinate task '{task}' takes its value from the coordinate file, but the file has no column '{task}'")]
    MissingCoordinateData { task: String },
    /// No marker of the marker data is both in the model and applied.
    #[error("no marker is in use: none of the {observed} markers of the marker data {why}")]
    NoMarkersInUse { observed: usize, why: String },
    /// The accuracy (convergence tolerance) is not a positive number.
    #[error("IK accuracy must be a positive number, got {0}")]
    BadAccuracy(f64),
    /// The constraint weight is not a positive number (or infinity).
    #[error("IK constraint weight must be positive (or infinity), got {0}")]
    BadConstraintWeight(f64),
    /// A frame of marker data has fewer columns than the problem needs.
    #[error("marker frame has {got} markers, the IK problem needs at least {expected}")]
    WrongObservationCount { expected: usize, got: usize },
    /// The requested time range holds no frame of the marker data.
    #[error("time range [{t0}, {t1}] s selects no frame of the marker data (which spans [{first}, {last}] s)")]
    EmptyTimeRange { t0: f64, t1: f64, first: f64, last: f64 },
    /// Marker data without frames, or with frames and times of different
    /// lengths.
    #[error("marker data: {0}")]
    BadMarkerData(String),
    /// The model evaluation failed (wrong coordinate count etc.).
    #[error("model: {0}")]
    Model(#[from] sinew_model::ModelError),
}
