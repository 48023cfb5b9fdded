//! Stages and reports of particular studies, plugged into the runner.
//!
//! The core runner knows the IK, ID and SO stages and the report sections
//! every study has. A study crate adds a stage (e.g. a mechanism
//! comparison run on each job's coordinates) with a [`StageExtension`], and
//! study-level report sections with a [`ReportExtension`]; a front end puts
//! them in a [`Registry`] and passes it in [`crate::RunOptions`]. The
//! pipeline never depends on those crates.

use std::path::Path;
use std::sync::Arc;

use sinew_id::external_loads::ExternalLoads;
use sinew_id::preprocess::PrepOptions;
use sinew_io::storage::StorageTable;
use sinew_model::Model;
use sinew_muscle::path::TrialPaths;

use crate::PipelineError;
use crate::batch::{JobOutcome, JobResult};
use crate::study::{Job, Stage, Study};
use crate::summary::Summary;

/// What a stage extension sees of a job, once the core stages ran.
pub struct JobContext<'a> {
    pub job: &'a Job,
    /// The job's private output folder.
    pub out_dir: &'a Path,
    /// The model as read (no payloads).
    pub model: &'a Model,
    /// The model with the job's payloads welded on.
    pub loaded_model: &'a Model,
    /// The job's coordinates: the IK result, or its coordinates file.
    pub coordinates: &'a StorageTable,
    /// The coordinate preparation (filter, time range) ID and SO used.
    pub prep: &'a PrepOptions,
    /// The SO stage's forces (`<trial>_StaticOptimization_force.sto`, on
    /// `loaded_model`), when the job ran it.
    pub so_forces: Option<&'a StorageTable>,
    /// The external loads SO balanced (the job's ground reactions, or their
    /// loaded estimate), if any.
    pub so_loads: Option<&'a ExternalLoads>,
    /// The muscles' paths SO evaluated at each frame, kept when a stage of
    /// the job asks for them ([`StageExtension::wants_so_paths`]).
    pub so_paths: Option<&'a TrialPaths>,
}

/// A stage a study crate adds (run after IK, ID and SO, in registration
/// order, for jobs that list it).
pub trait StageExtension: Send + Sync {
    /// The stage of the study file this extension runs.
    fn stage(&self) -> Stage;
    /// Run the stage: write files into `cx.out_dir`, push a stage record
    /// and summary values into `result`.
    fn run(&self, cx: &JobContext<'_>, result: &mut JobResult) -> Result<(), PipelineError>;
    /// Figures the stage writes per job, `<trial>_<kind>.png` (listed in
    /// the report's jobs table).
    fn plot_kinds(&self) -> &[&str] {
        &[]
    }
    /// Whether the stage computes at SO's poses and can take SO's muscle
    /// paths ([`JobContext::so_paths`]) instead of wrapping them again;
    /// keeping them costs memory (about 0.6 kB per wrapping muscle and frame).
    fn wants_so_paths(&self) -> bool {
        false
    }
}

/// What a report extension sees of a finished study.
pub struct ReportContext<'a> {
    pub study: &'a Study,
    pub outcomes: &'a [JobOutcome],
    pub summary: &'a Summary,
    /// Suffix of every study-level file (`_shard_K_of_N` for a shard).
    pub tag: &'a str,
}

/// Study-level report sections a study crate adds (after the muscle-group
/// table, before the summary, in registration order). An extension that
/// has nothing to say for a study returns no sections.
pub trait ReportExtension: Send + Sync {
    fn sections(&self, cx: &ReportContext<'_>) -> Result<Vec<sinew_viewer::Section>, PipelineError>;
}

/// The extensions a run uses.
#[derive(Clone, Default)]
pub struct Registry {
    stages: Vec<Arc<dyn StageExtension>>,
    reports: Vec<Arc<dyn ReportExtension>>,
}

impl Registry {
    /// No extensions: the core stages and report only.
    pub fn new() -> Self {
        Self::default()
    }

    pub fn with_stage(mut self, s: impl StageExtension + 'static) -> Self {
        self.stages.push(Arc::new(s));
        self
    }

    pub fn with_report(mut self, r: impl ReportExtension + 'static) -> Self {
        self.reports.push(Arc::new(r));
        self
    }

    /// The extension that runs `stage`, if registered.
    pub fn stage(&self, stage: Stage) -> Option<&dyn StageExtension> {
        self.stages.iter().find(|s| s.stage() == stage).map(|s| s.as_ref())
    }

    pub fn stages(&self) -> impl Iterator<Item = &dyn StageExtension> {
        self.stages.iter().map(|s| s.as_ref())
    }

    pub fn reports(&self) -> impl Iterator<Item = &dyn ReportExtension> {
        self.reports.iter().map(|r| r.as_ref())
    }
}
