//! Denavit–Hartenberg kinematics, joint range-of-motion checks and
//! point-to-point trajectory profiles for upper-limb exoskeleton design,
//! after the upper-limb arm paper ("Design and Modelling of a Human Upper Limb for
//! Rehabilitation Exoskeleton", J. Eng. Sci. Technol. Rev. 17(2), 2024,
//! doi:10.25103/jestr.172.02).
//!
//! * [`chain`]: standard and modified DH chains from a TOML/JSON file,
//!   forward kinematics with 4×4 transforms, conversion to a
//!   [`sinew_model::Model`].
//! * [`paper`]: the paper's 7-angle arm and the check of its printed algebra.
//! * [`rom`]: range-of-motion specs (CSV) and a checker over motions.
//! * [`trajectory`]: cubic, quintic and minimum-jerk joint profiles.
//! * [`plot`]: SVG/PNG plots of position, velocity and acceleration.
//! * [`osim_export`]: an OpenSim 4 `.osim` text of a chain.

pub mod chain;
pub mod error;

pub use chain::{Chain, ChainPose, Convention, DhJoint, JointType};
pub use error::DhError;
pub mod osim_export;
pub mod paper;
pub mod plot;
pub mod rom;
pub mod trajectory;

pub use rom::{RomSpec, Violation};
pub use trajectory::Profile;
