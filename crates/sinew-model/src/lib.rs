//! Sinew's model core: an immutable multibody [`Model`], the joint
//! [`function::Function`]s, and the per-worker [`Kinematics`] (body poses,
//! velocities and accelerations) the solvers evaluate it into.
//!
//! This crate knows no file format: `sinew-io` builds models from `.osim`
//! files; `sinew-dh` from Denavit–Hartenberg chains.

pub mod builder;
pub mod expression;
pub mod fk;
pub mod function;
pub mod jacobian;
pub mod kinematics;
pub mod loads_spec;
pub mod model;
pub mod names;
pub mod natural_spline;
pub mod rotation;
pub mod scapulothoracic;
pub mod table;
pub mod velocity;

pub use builder::ModelBuilder;
pub use fk::Workspace;
pub use function::Function;
pub use kinematics::Kinematics;
pub use model::*;

/// Errors from model construction and evaluation.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    #[error("bad function: {0}")]
    BadFunction(String),
    #[error("invalid model: {0}")]
    Invalid(String),
    #[error("coordinate vector has {got} entries, model has {expected} coordinates")]
    WrongQLength { expected: usize, got: usize },
}
