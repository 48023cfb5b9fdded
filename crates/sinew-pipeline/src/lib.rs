//! Studies of many trials as a library call: the study file ([`study`]),
//! pre-flight [`check`]s, the stage runner ([`runner`]: IK → ID → SO per job
//! and [`run_study`] over a whole study), batch runs with isolation and
//! resume ([`batch`]), run [`manifest`]s, the study [`summary`], per-job
//! plots and the HTML [`report`]. Stages and reports of particular studies
//! plug in through [`extension`] without this crate depending on them.

pub mod analyze_setup;
pub mod batch;
pub mod check;
pub mod extension;
pub mod finite;
pub mod gaps;
pub mod job_view;
pub mod lock;
pub mod manifest;
pub mod outputs;
pub mod preflight;
pub mod report;
pub mod runner;
pub mod stages;
pub mod study;
pub mod summary;
#[cfg(feature = "parquet")]
pub mod summary_parquet;
pub mod tools;
pub mod trial_input;

use std::path::PathBuf;

pub use extension::{JobContext, Registry, ReportContext, ReportExtension, StageExtension};
pub use runner::{Isolation, JobEvent, Progress, RunOptions, StudyResult, run_job, run_study, serve_job_worker};

/// Errors of the pipeline layer; each names the file, job or stage
/// concerned, and wraps the error of the layer below.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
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
    /// A file could not be read, parsed or written.
    #[error(transparent)]
    Io(#[from] sinew_io::IoError),
    #[error(transparent)]
    Model(#[from] sinew_model::ModelError),
    #[error(transparent)]
    Ik(#[from] sinew_ik::IkError),
    #[error(transparent)]
    Id(#[from] sinew_id::IdError),
    #[error(transparent)]
    So(#[from] sinew_so::SoError),
    #[error(transparent)]
    Plot(#[from] sinew_plot::PlotError),
    #[error(transparent)]
    Viewer(#[from] sinew_viewer::ViewerError),
    /// The job's pre-flight check found errors (one line each).
    #[error("pre-flight check failed: {}", errors.join("; "))]
    Preflight { errors: Vec<String> },
    /// A stage produced a non-finite number (the message names the stage,
    /// time and column).
    #[error("{0}")]
    NonFinite(String),
    /// A stage needs an input the job does not give.
    #[error("{0}")]
    MissingInput(String),
    /// The job lists a stage no registered extension runs.
    #[error("stage '{0}' is not available: no stage extension for it is registered")]
    UnknownStage(String),
    /// An error of a stage or report extension.
    #[error(transparent)]
    Extension(Box<dyn std::error::Error + Send + Sync>),
    /// The scale stage (`sinew-scale`) failed.
    #[error(transparent)]
    Scale(#[from] sinew_scale::ScaleError),
    /// An analysis of the `analyze` stage failed.
    #[error(transparent)]
    Analyze(#[from] sinew_analyze::AnalyzeError),
    #[error(transparent)]
    Metrics(#[from] sinew_metrics::MetricsError),
    /// `source`, with what was being done when it happened.
    #[error("{context}")]
    Context {
        context: String,
        #[source]
        source: Box<PipelineError>,
    },
}

impl PipelineError {
    /// `self` with what was being done when it happened.
    pub fn context(self, context: impl Into<String>) -> PipelineError {
        PipelineError::Context { context: context.into(), source: Box::new(self) }
    }

    /// The message and every cause, joined by ": " (one line, as recorded
    /// for a failed job).
    pub fn chain_text(&self) -> String {
        error_chain_text(self)
    }
}

/// `e` and every cause of it, joined by ": ". A cause whose text already
/// ends the message (an error that prints its source, as `cannot read:
/// {source}`) is not repeated.
pub fn error_chain_text(e: &(dyn std::error::Error + 'static)) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        let t = c.to_string();
        if !s.ends_with(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        cur = c.source();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cause_the_message_already_prints_is_not_repeated() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file or directory");
        let e = PipelineError::Io(sinew_io::IoError::Read { path: "walk.trc".into(), source: io });
        assert_eq!(e.chain_text(), "walk.trc: cannot read: No such file or directory");
        let wrapped = e.context("reading the markers");
        assert_eq!(wrapped.chain_text(), "reading the markers: walk.trc: cannot read: No such file or directory");
    }
}
