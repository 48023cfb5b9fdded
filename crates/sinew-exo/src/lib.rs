//! Lower-limb exoskeleton study (Zhu et al., "Biomechanical
//! modeling and load-carrying simulation of lower limb exoskeleton"), done
//! with open, checkable numbers.
//!
//! * [`anthropometry`]: a lower-body + trunk model from stature and mass
//!   (segment parameters of de Leva 1996), passive joint properties, and
//!   uniform scaling of an OpenSim model for comparison; [`osim_export`]
//!   writes such models as `.osim` files.
//! * [`paper_muscle`]: the paper's muscle law (Eqs. 1–2).
//! * Forward dynamics and its integrators are the dynamics crate's
//!   ([`sinew_id::forward_dynamics`], [`sinew_id::integrators`]).
//! * [`stability`]: the linearised single-joint human–exoskeleton model
//!   (the paper's Fig. 11–12, Eq. 3) and its critical gain.
//! * [`cosim`]: human joint angles prescribed from gait data, an
//!   exoskeleton coupled by bushings, the zero-force controller
//!   `T_act = K_p T_hm + K_d Ṫ_hm + G(q)` (Eqs. 4–5), gain sweeps.
//! * [`gait`]: the gait trial (IK coordinates, ground reactions, events).
//! * [`load_carriage`]: the three load cases and their joint torques.
//! * [`study`], [`report`]: the bundled study file, CSV/plots, Markdown.
//!
//! # The study file
//!
//! `sinew exo study --config studies/exo_load_carriage.toml --out outputs/exo`
//! runs everything; see [`experiment::ExperimentConfig`] for every key (all optional
//! except the data files), e.g.
//!
//! ```toml
//! [subject]
//! height_cm = 175.0
//! mass_kg = 75.0
//! [data]
//! model = "../models/gait10dof18musc_subject01.osim"
//! coordinates = "../tests/data/exo/subject01_walk_IK.mot"
//! external_loads = "../motions/subject01_walk_grf.xml"
//! [load]
//! mass_kg = 20.0
//! ```

pub mod anthropometry;
pub mod cosim;
pub mod experiment;
pub mod gait;
pub mod load_carriage;
pub mod osim_export;
pub mod paper_muscle;
pub mod passive;
pub mod report;
pub mod stability;

use std::path::PathBuf;

/// Errors of the exoskeleton study. Lower crates' errors are kept whole
/// (`Model`, `Io`, `Id`, `Plot`), so a caller can match on them.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExoError {
    #[error(transparent)]
    Model(#[from] sinew_model::ModelError),
    #[error(transparent)]
    Io(#[from] sinew_io::IoError),
    #[error(transparent)]
    Id(#[from] sinew_id::IdError),
    #[error(transparent)]
    Plot(#[from] sinew_plot::PlotError),
    /// A parameter is out of its valid range (`unit` is appended to the
    /// value, with its leading space).
    #[error("{parameter} must be {allowed}, got {value}{unit}")]
    Parameter { parameter: String, value: f64, allowed: &'static str, unit: &'static str },
    /// Scale factors that are not positive.
    #[error("scale factors must be positive (length {length}, mass {mass})")]
    ScaleFactors { length: f64, mass: f64 },
    /// A muscle's controller gains are negative.
    #[error("muscle '{muscle}': gains must be ≥ 0 (P {p_gain_n_per_m}, D {d_gain_ns_per_m})")]
    MuscleGains { muscle: String, p_gain_n_per_m: f64, d_gain_ns_per_m: f64 },
    /// A model lacks a body the study needs.
    #[error("model '{model}' has no body '{body}'")]
    UnknownBody { model: String, body: String },
    /// A model lacks the body a ground reaction is applied to.
    #[error("model '{model}' has no body '{body}' for a ground reaction")]
    GroundReactionBody { model: String, body: String },
    /// A model lacks a coordinate the study needs.
    #[error("model '{model}' has no coordinate '{coordinate}'")]
    UnknownCoordinate { model: String, coordinate: String },
    /// A model lacks a joint the study needs.
    #[error("model '{model}' has no joint '{joint}'")]
    UnknownJoint { model: String, joint: String },
    /// A passive joint names a coordinate the model lacks.
    #[error("passive joint: coordinate '{coordinate}' is not in model '{model}'")]
    PassiveJointCoordinate { coordinate: String, model: String },
    /// A passive joint's range is reversed (rad).
    #[error("passive joint '{coordinate}': range min {min} > max {max}")]
    PassiveJointRange { coordinate: String, min: f64, max: f64 },
    /// Ground reactions sampled at other frames than the motion they go with.
    #[error("ground reactions and {motion} have different frames ({grf_frames} vs {motion_frames})")]
    FrameMismatch { motion: &'static str, grf_frames: usize, motion_frames: usize },
    /// An external force's identifier does not pick the x, y, z columns.
    #[error("{} line {line}: force identifier '{identifier}' matches {found} columns of '{data_file}', expected 3", file.display())]
    ForceColumns { file: PathBuf, line: usize, identifier: String, found: usize, data_file: String },
    /// No external force is applied to a body.
    #[error("no external force is applied to '{body}' in {}", file.display())]
    NoForceOnBody { body: String, file: PathBuf },
    /// The external loads lack a right or a left foot's force.
    #[error("{}: need one external force on a right ('_r') and one on a left ('_l') body", file.display())]
    FeetForces { file: PathBuf },
    /// An external force's body is neither a right nor a left one.
    #[error("external force on '{body}': cannot tell its side (name must end in _r or _l)")]
    ForceSide { body: String },
    /// Fewer than two right heel strikes in the external loads.
    #[error("{}: fewer than two right heel strikes ({found}; vertical force through {threshold_n} N); cannot cut a gait cycle", file.display())]
    HeelStrikes { file: PathBuf, found: usize, threshold_n: f64 },
    /// No swing phase of the right leg inside the gait cycle.
    #[error("no swing phase of the right leg in the gait cycle")]
    NoSwing,
    /// The co-simulation diverged at the operating gain.
    #[error("the co-simulation diverged at the operating gain K_p = {kp}; choose a lower [controller] kp")]
    Diverged { kp: f64 },
    /// A joint that is not a transform joint cannot be exported.
    #[error("joint '{joint}': only transform joints can be exported")]
    ExportJointKind { joint: String },
    /// A joint with more than three rotation or translation axes.
    #[error("joint '{joint}': more than 3 rotations or translations ({rotations} rotations, {translations} translations)")]
    ExportAxes { joint: String, rotations: usize, translations: usize },
    /// A joint axis function other than linear or constant.
    #[error("joint '{joint}': only linear or constant axis functions can be exported")]
    ExportFunction { joint: String },
    /// A study file could not be understood.
    #[error("{}: {msg}", path.display())]
    Study { path: PathBuf, msg: String },
    /// Writing an output failed.
    #[error("{}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

pub type Result<T> = std::result::Result<T, ExoError>;
