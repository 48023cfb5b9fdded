//! Stages beyond IK → ID → SO, as functions of a job's inputs and settings.

pub mod analyze;
pub mod scale;
