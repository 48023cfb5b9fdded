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
//! runs everything; see [`study::StudyConfig`] for every key (all optional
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
pub mod gait;
pub mod load_carriage;
pub mod osim_export;
pub mod paper_muscle;
pub mod passive;
pub mod report;
pub mod stability;
pub mod study;

use std::path::PathBuf;

/// Errors of the exoskeleton study.
#[derive(Debug, thiserror::Error)]
pub enum ExoError {
    #[error(transparent)]
    Model(#[from] sinew_model::ModelError),
    #[error(transparent)]
    Io(#[from] sinew_io::IoError),
    #[error(transparent)]
    Id(#[from] sinew_id::IdError),
    #[error(transparent)]
    Plot(#[from] sinew_plot::PlotError),
    /// A parameter is out of its valid range.
    #[error("{0}")]
    Invalid(String),
    /// A study file could not be understood.
    #[error("{}: {msg}", path.display())]
    Study { path: PathBuf, msg: String },
    /// Writing an output failed.
    #[error("{}: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
}

pub type Result<T> = std::result::Result<T, ExoError>;
