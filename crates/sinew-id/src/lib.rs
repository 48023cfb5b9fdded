//! Inverse dynamics for Sinew models, matching OpenSim 4.6's
//! `InverseDynamicsTool`.
//!
//! * [`rnea`]: recursive Newton–Euler over the general joint model
//!   (`τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − J(q)ᵀ f_ext`, for every coordinate).
//! * [`crba`]: the composite-rigid-body mass matrix `M(q)` and bias forces.
//! * [`spline`], [`filter`], [`preprocess`]: OpenSim's preparation of the
//!   coordinates (padding, third-order Butterworth low-pass run forward and backward,
//!   resampling, interpolating natural quintic splines for `q̇`, `q̈`).
//! * [`external_loads`]: OpenSim `ExternalLoads` evaluated in time.
//! * [`payload`]: rigid loads welded to bodies, and the loaded-GRF estimate.
//! * [`forces`]: which model forces OpenSim's `forces_to_exclude` leaves on.
//! * [`force_elements`]: the passive force elements (springs, bushings,
//!   ligaments, …) applied as OpenSim applies them.
//! * [`tool`]: the whole InverseDynamicsTool run on a trial.
//! * [`study`]: loaded-vs-unloaded curves, gait-cycle normalisation, peaks.

pub mod body_forces;
pub mod crba;
pub mod external_loads;
pub mod filter;
pub mod force_elements;
pub mod forces;
pub mod forward_dynamics;
pub mod integrators;
pub mod passive;
pub mod payload;
pub mod preprocess;
pub mod rnea;
pub mod spline;
pub mod study;
pub mod tool;

pub use rnea::InverseDynamics;

/// Errors of the inverse dynamics crate. Lower crates' errors are kept as
/// sources (`Model`, `Path`, `Expression`), so a caller can match on them.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdError {
    #[error(transparent)]
    Model(#[from] sinew_model::ModelError),
    /// A payload or an external force names a body the model lacks.
    #[error("{context}: body '{body}' is not in model '{model}'")]
    UnknownBody { context: String, body: String, model: String },
    /// A path force's geometry (points, wrapping) cannot be built.
    #[error("forces: {type_name} '{force}': {source}")]
    Path {
        type_name: String,
        force: String,
        #[source]
        source: sinew_muscle::path::PathError,
    },
    /// An expression-based force's expression does not parse.
    #[error("forces: {element}: {source}")]
    Expression {
        element: String,
        #[source]
        source: sinew_model::expression::ExpressionError,
    },
    /// The joint-space mass matrix is not positive definite.
    #[error("model '{model}': the mass matrix of coordinates [{coordinates}] is not positive definite (massless chain or locked mechanism?)")]
    SingularMassMatrix { model: String, coordinates: String },
    /// A time integration failed (step-size underflow, too many steps, a
    /// non-finite state).
    #[error("integration failed at t = {t_s} s: {msg}")]
    Integration { t_s: f64, msg: String },
    #[error("filter: {0}")]
    Filter(String),
    #[error("coordinates: {0}")]
    Coordinates(String),
    #[error("external loads: {0}")]
    ExternalLoads(String),
    #[error("payload: {0}")]
    Payload(String),
    #[error("forces: {0}")]
    Forces(String),
    #[error("{0}")]
    Invalid(String),
    /// Force elements left on that Sinew cannot compute (refused unless
    /// allowed, [`tool::IdOptions::allow_unsupported`]).
    #[error("{} element(s) of model '{model}' Sinew cannot simulate faithfully in inverse dynamics: {}; exclude them (forces_to_exclude) or allow unsupported elements (--allow-unsupported, or allow_unsupported = true in a study's model) to run without them", elements.len(), elements.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Unsupported { model: String, elements: Vec<sinew_model::Unsupported> },
}
