//! The one error type of `sinew-dh`. Every variant names the file and, where
//! it can, the line and what was expected.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DhError {
    #[error("{}: cannot read: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{}: cannot write: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
    /// A syntax or value problem at a 1-based line (0 when unknown).
    #[error("{}:{line}: {msg}", path.display())]
    Parse { path: PathBuf, line: usize, msg: String },
    /// A whole-file or semantic problem (duplicate names, bad ranges…).
    #[error("{}: {msg}", path.display())]
    Invalid { path: PathBuf, msg: String },
    /// A call with arguments that do not fit the chain or spec.
    #[error("{0}")]
    Argument(String),
    #[error("building the Sinew model: {0}")]
    Model(#[from] sinew_model::ModelError),
    /// A figure could not be drawn or written (the error names the file).
    #[error(transparent)]
    Plot(#[from] sinew_plot::PlotError),
}

/// 1-based line number of byte `offset` in `text`.
pub(crate) fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
}
