//! Upper-limb rehabilitation mechanisms: Han, Feng & Zhu's exoskeleton vs
//! end-effector comparison, on any arm model (e.g. the project's
//! `models/das3_simplified.osim`).
//!
//! For a movement `q(t)` of the arm (IK output), the passive, flaccid arm
//! (Brunnstrom stage I: no muscle force) needs the generalised forces
//! `τ(q, q̇, q̈)` of inverse dynamics ([`sinew_id`]). Each mechanism supplies
//! them differently:
//!
//! * **Exoskeleton** ([`exoskeleton`]): links strapped to the upper arm and
//!   forearm, hinges aligned with the anatomical axes; its joint torques are
//!   the ID of the arm plus its aluminium links ([`links`]). Its shoulder
//!   hinge sits at a point fixed on the frame (set at donning), while the
//!   human glenohumeral centre moves with the scapulohumeral rhythm: the
//!   mechanism's end point is displaced from the hand by that excursion.
//! * **End-effector** ([`end_effector`]): traction at the hand only (a glove
//!   at the hand's centre of mass by default). The hand force `F` that best
//!   supplies `τ` is the damped least-squares `argmin ‖Jᵀ F − τ‖² + λ²‖F‖²`
//!   (λ = 1 cm); it loads the joints with `Jᵀ F` and leaves `τ − Jᵀ F` to
//!   the passive joint structures. A planar linkage (the paper's mobility count uses the planar
//!   Grübler formula) keeps its end in a working plane fitted to the hand
//!   path, so the hand's out-of-plane motion is lost.
//!
//! [`compare::compare`] runs both on one movement and reports peak torques
//! against the paper's 40 N·m safety threshold and the discrete Fréchet
//! distance and R² ([`sinew_metrics`]) of each mechanism's end point
//! against the human hand path.
//!
//! Coordinates coupled by CoordinateCouplerConstraints (the rhythm) are
//! folded onto their independent coordinates by virtual work ([`fold`]).

pub mod bearing;
pub mod claims_report;
pub mod compare;
pub mod end_effector;
pub mod exoskeleton;
pub mod fold;
pub mod han_feng_zhu;
pub mod links;
pub mod study_stage;

pub use bearing::SoForces;
pub use compare::{MechanismComparison, MechanismOptions, compare, compare_with_so};

/// Errors of the mechanism comparison.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RehabError {
    #[error("body '{0}' is not in the model")]
    NoBody(String),
    #[error("body '{0}' has no joint into it (no proximal joint centre)")]
    NoProximalJoint(String),
    #[error("body '{0}' has no child joint to end an exoskeleton link at (and is not the hand body)")]
    NoDistalJoint(String),
    #[error("only {matched} of {frames} ID frames line up with the coordinate rows")]
    Frames { matched: usize, frames: usize },
    #[error("invalid option: {0}")]
    Option(String),
    /// Static-optimisation forces that do not fit the arm model.
    #[error("static-optimisation forces: {0}")]
    SoForces(String),
    #[error("exoskeleton shoulder '{0}': expected start, mean or follow")]
    Shoulder(String),
    #[error(transparent)]
    Model(#[from] sinew_model::ModelError),
    #[error(transparent)]
    Id(#[from] sinew_id::IdError),
    #[error(transparent)]
    Analyze(#[from] sinew_analyze::AnalyzeError),
    #[error(transparent)]
    Metrics(#[from] sinew_metrics::MetricsError),
}
