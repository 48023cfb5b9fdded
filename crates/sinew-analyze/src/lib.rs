//! OpenSim 4.6's `AnalyzeTool` analyses on a trial, and the design envelope
//! of joint torques for mechanism design.
//!
//! # Brief overview
//!
//! An analysis run ([`tool::run`]) takes a [`sinew_model::Model`], its
//! coordinates over time (rad, m), optional external loads and an optional
//! table of actuator forces (e.g. static optimisation's), all in memory, and
//! returns OpenSim-named tables. Per frame it builds OpenSim's state:
//!
//! 1. `q`, `u` from the coordinates ([`sinew_id::preprocess`]: OpenSim's
//!    quintic splines, optional filter), coupler constraints applied;
//! 2. muscle states: activation `default_activation`, fibre length at
//!    equilibrium ([`sinew_muscle::hill::fiber_state`]) when the setup asks
//!    for it, else `default_fiber_length`;
//! 3. the forces the model applies ([`model_forces`]): muscles (their
//!    tendon force, or the forces table's value), actuators (the table's
//!    value, else zero: no controls), passive elements
//!    ([`sinew_id::force_elements`]), external loads, gravity;
//! 4. accelerations ([`Accelerations`]): OpenSim's forward dynamics of those
//!    forces ([`forward_dynamics`]) by default, or the motion's own second
//!    derivative;
//!
//! and then records the analyses:
//!
//! | OpenSim analysis | module | outputs (`<tool>_<analysis>_…`) |
//! |---|---|---|
//! | `JointReaction` | [`joint_reaction`] | `ReactionLoads` |
//! | `MuscleAnalysis` | [`muscle_analysis`] | `Length`, `FiberLength`, …, `MomentArm_<q>`, `Moment_<q>` |
//! | `BodyKinematics` | [`body_kinematics`] | `pos_global`, `vel_global`/`_bodyLocal`, `acc_…` |
//! | `PointKinematics` | [`point_kinematics`] | `<point>_pos`, `_vel`, `_acc` |
//! | `Kinematics` | [`kinematics`] | `q`, `u`, `dudt` |
//! | `ForceReporter` | [`force_reporter`] | `forces` |
//!
//! Which outputs depend on the accelerations: `JointReaction`, the `_acc` and
//! `dudt` files. Everything else is kinematic or from the state.
//!
//! [`envelope`] turns inverse-dynamics torques and coordinate speeds into the
//! per-joint numbers a motor and gearbox are chosen from.
//!
//! Knows no file format: `sinew_pipeline::analyze_setup` loads what an
//! OpenSim `AnalyzeTool` setup names into the in-memory request.

pub mod body_kinematics;
pub mod envelope;
pub mod force_reporter;
pub mod forward_dynamics;
pub mod joint_reaction;
pub mod kinematics;
pub mod model_forces;
pub mod muscle_analysis;
pub mod point_kinematics;
pub mod tool;

/// Where the accelerations of an analysis come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Accelerations {
    /// OpenSim's `AnalyzeTool`: forward dynamics of the applied forces at
    /// the state (`realizeAcceleration`), not the motion's acceleration.
    #[default]
    ForwardDynamics,
    /// The second derivative of the coordinates' quintic spline: what the
    /// motion in the file does. Joint reactions are then the loads the joints
    /// carry if that motion happens with the applied forces.
    Motion,
}

/// Errors of the analyses.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AnalyzeError {
    #[error(transparent)]
    Model(#[from] sinew_model::ModelError),
    #[error(transparent)]
    Id(#[from] sinew_id::IdError),
    #[error(transparent)]
    Path(#[from] sinew_muscle::path::PathError),
    #[error(transparent)]
    Hill(#[from] sinew_muscle::hill::HillError),
    #[error(transparent)]
    FiberState(#[from] sinew_muscle::hill::fiber_state::FiberStateError),
    /// An analysis, joint, body, frame or coordinate the request names that
    /// the model does not have, or a setting out of range.
    #[error("{0}")]
    Invalid(String),
    /// Something OpenSim does that Sinew does not.
    #[error("{0}")]
    Unsupported(String),
    /// The mass matrix is singular at a frame (a massless chain).
    #[error("forward dynamics at t = {time_s} s: the mass matrix is singular (bodies without mass?)")]
    Singular { time_s: f64 },
}
