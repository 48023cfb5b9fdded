//! Running many jobs: in parallel (rayon), each in isolation.
//!
//! A job writes into a private temporary folder beside its final one; only
//! when every stage succeeded and the manifest is written is the folder
//! renamed into place. A failing (or panicking) job leaves nothing behind
//! and never affects another job. With `resume`, jobs whose manifest is
//! current (same Sinew version, settings and input hashes) are skipped.

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use crate::manifest::{hash_file, is_current, read_manifest, settings_of, Manifest, StageRecord, MANIFEST_FILE};
use crate::study::Job;
use crate::PipelineError;

/// What a job produced.
#[derive(Debug, Clone, Default)]
pub struct JobResult {
    pub stages: Vec<StageRecord>,
    pub summary: BTreeMap<String, f64>,
    /// Model elements Sinew cannot simulate that were left out because the
    /// study allowed it (`allow_unsupported`), one line each.
    pub unsupported_dropped: Vec<String>,
}

/// Runs one job's stages, writing its files into `out_dir` (a fresh,
/// empty, private folder).
pub trait JobRunner: Sync {
    fn run(&self, job: &Job, out_dir: &Path) -> Result<JobResult, String>;
}

impl<F> JobRunner for F
where
    F: Fn(&Job, &Path) -> Result<JobResult, String> + Sync,
{
    fn run(&self, job: &Job, out_dir: &Path) -> Result<JobResult, String> {
        self(job, out_dir)
    }
}

#[derive(Debug, Clone)]
pub enum Outcome {
    Done(Box<Manifest>),
    /// Skipped by `--resume`: the existing manifest is current.
    Skipped(Box<Manifest>),
    Failed(String),
}

#[derive(Debug, Clone)]
pub struct JobOutcome {
    pub job: Job,
    pub dir: PathBuf,
    pub outcome: Outcome,
}

/// Options for [`run_jobs`].
#[derive(Default)]
pub struct BatchOptions<'a> {
    /// Worker threads (None = rayon's default, one per core).
    pub threads: Option<usize>,
    pub resume: bool,
    /// Called after each job (from worker threads).
    pub on_done: Option<&'a (dyn Fn(&JobOutcome) + Sync)>,
}

/// Run `jobs` under `output_root`, in parallel. Results come back in the
/// order of `jobs`, whatever the thread count.
pub fn run_jobs(output_root: &Path, jobs: &[Job], runner: &dyn JobRunner, opts: &BatchOptions) -> Result<Vec<JobOutcome>, PipelineError> {
    std::fs::create_dir_all(output_root).map_err(|e| PipelineError::Output { file: output_root.to_path_buf(), msg: e.to_string() })?;
    let work = || -> Vec<JobOutcome> {
        jobs.par_iter()
            .map(|job| {
                let o = run_one(output_root, job, runner, opts.resume);
                if let Some(f) = opts.on_done {
                    f(&o);
                }
                o
            })
            .collect()
    };
    match opts.threads {
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n.max(1)).build().map_err(|e| PipelineError::Output { file: output_root.to_path_buf(), msg: e.to_string() })?;
            Ok(pool.install(work))
        }
        None => Ok(work()),
    }
}

fn run_one(output_root: &Path, job: &Job, runner: &dyn JobRunner, resume: bool) -> JobOutcome {
    let dir = output_root.join(&job.name);
    let done = |outcome| JobOutcome { job: job.clone(), dir: dir.clone(), outcome };
    if resume {
        if let Some(m) = read_manifest(&dir) {
            if is_current(&m, job) {
                return done(Outcome::Skipped(Box::new(m)));
            }
        }
    }
    // Leftovers of this job from a killed run (this job belongs to this
    // process's shard, so no other process owns them).
    let prefix = format!(".partial-{}-", job.name);
    if let Ok(entries) = std::fs::read_dir(output_root) {
        for e in entries.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
    let tmp = output_root.join(format!("{prefix}{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&tmp) {
        return done(Outcome::Failed(format!("cannot create {}: {e}", tmp.display())));
    }
    let t0 = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(|| -> Result<Manifest, String> {
        // Hash inputs first: a missing input is this job's error, early.
        let inputs = job.inputs().iter().map(|p| hash_file(p).map_err(|e| e.to_string())).collect::<Result<Vec<_>, _>>()?;
        let r = runner.run(job, &tmp)?;
        let mut outputs = Vec::new();
        let mut files: Vec<PathBuf> = std::fs::read_dir(&tmp).map_err(|e| e.to_string())?.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect();
        files.sort();
        for f in files {
            let mut h = hash_file(&f).map_err(|e| e.to_string())?;
            h.path = PathBuf::from(f.file_name().unwrap_or_default());
            outputs.push(h);
        }
        let (settings, settings_sha256) = settings_of(job);
        let m = Manifest {
            sinew_version: env!("CARGO_PKG_VERSION").to_string(),
            job: job.name.clone(),
            trial: job.trial.clone(),
            condition: job.condition.clone(),
            settings_sha256,
            settings,
            inputs,
            outputs,
            stages: r.stages,
            summary: r.summary,
            unsupported_dropped: r.unsupported_dropped,
            total_seconds: t0.elapsed().as_secs_f64(),
            finished_unix_s: std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0),
        };
        let text = serde_json::to_string_pretty(&m).map_err(|e| e.to_string())?;
        sinew_io::write_atomic(&tmp.join(MANIFEST_FILE), text.as_bytes()).map_err(|e| e.to_string())?;
        Ok(m)
    }));
    let result = match result {
        Ok(r) => r,
        Err(p) => {
            let msg = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_else(|| "unknown panic".into());
            Err(format!("internal error (panic): {msg}"))
        }
    };
    match result {
        Ok(m) => {
            // Swap the finished folder into place.
            let _ = std::fs::remove_dir_all(&dir);
            match std::fs::rename(&tmp, &dir) {
                Ok(()) => done(Outcome::Done(Box::new(m))),
                Err(e) => {
                    let _ = std::fs::remove_dir_all(&tmp);
                    done(Outcome::Failed(format!("cannot move results into {}: {e}", dir.display())))
                }
            }
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            done(Outcome::Failed(e))
        }
    }
}
