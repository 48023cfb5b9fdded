//! Studies of many trials: the study file ([`study`]), pre-flight
//! [`check`]s, batch runs with isolation and resume ([`batch`]), run
//! [`manifest`]s and the study [`summary`].

pub mod batch;
pub mod check;
pub mod finite;
pub mod gaps;
pub mod lock;
pub mod manifest;
pub mod preflight;
pub mod stages;
pub mod study;
pub mod summary;
#[cfg(feature = "parquet")]
pub mod summary_parquet;

use std::path::PathBuf;

/// Errors of the pipeline layer; each names the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error("{}: {msg}", file.display())]
    Study { file: PathBuf, msg: String },
    #[error("{}: {msg}", file.display())]
    Input { file: PathBuf, msg: String },
    #[error("{}: {msg}", file.display())]
    Output { file: PathBuf, msg: String },
    /// The study's output folder is in use by another run.
    #[error("{}: {msg}", file.display())]
    Locked { file: PathBuf, msg: String },
    /// An analysis of the `analyze` stage failed.
    #[error(transparent)]
    Analyze(#[from] sinew_analyze::AnalyzeError),
}
