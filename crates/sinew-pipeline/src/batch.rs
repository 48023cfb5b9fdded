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

use crate::manifest::{hash_file, is_current, outputs_intact, read_manifest, settings_of, Manifest, StageRecord, MANIFEST_FILE};
use crate::study::Job;
use crate::PipelineError;

/// What a job produced.
#[derive(Debug, Clone, Default)]
pub struct JobResult {
    pub stages: Vec<StageRecord>,
    pub summary: BTreeMap<String, f64>,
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

/// Most worker threads a batch runs with; more only thrash two-core nodes
/// and, at 100 000, exhaust the process's threads and memory.
pub const MAX_THREADS: usize = 256;

/// Stack of each worker thread. Parsers do not recurse without bound (XML
/// is limited to `sinew_io::xml::MAX_DEPTH` levels), but a worker that ran
/// out of stack would abort the whole process, so workers get far more
/// than they need.
pub const WORKER_STACK_BYTES: usize = 64 << 20;

/// The worker count for a request: `None` = one per core; capped at
/// [`MAX_THREADS`] (not at the number of jobs: a job's own parallel stages,
/// SO's frames, use the same pool). Returns the count and, when the request
/// was lowered, a note saying so.
pub fn worker_threads(requested: Option<usize>, _jobs: usize) -> (usize, Option<String>) {
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let want = requested.unwrap_or(cores).max(1);
    let n = want.min(MAX_THREADS);
    let note = match requested {
        Some(r) if r > MAX_THREADS => Some(format!("--threads {r} is more than the maximum of {MAX_THREADS}; using {n}")),
        _ => None,
    };
    (n, note)
}

/// Options for [`run_jobs`].
#[derive(Default)]
pub struct BatchOptions<'a> {
    /// Worker threads (None = one per core), see [`worker_threads`].
    pub threads: Option<usize>,
    pub resume: bool,
    /// Called after each job (from worker threads).
    pub on_done: Option<&'a (dyn Fn(&JobOutcome) + Sync)>,
}

/// Run `jobs` under `output_root`, in parallel. Results come back in the
/// order of `jobs`, whatever the thread count.
pub fn run_jobs(output_root: &Path, jobs: &[Job], runner: &dyn JobRunner, opts: &BatchOptions) -> Result<Vec<JobOutcome>, PipelineError> {
    let out_err = |e: std::io::Error| PipelineError::Output { file: output_root.to_path_buf(), msg: e.to_string() };
    std::fs::create_dir_all(output_root).map_err(out_err)?;
    // Job folders are made only directly inside the (canonical) output folder.
    let root = std::fs::canonicalize(output_root).map_err(out_err)?;
    let work = || -> Vec<JobOutcome> {
        jobs.par_iter()
            .map(|job| {
                let o = run_one(&root, job, runner, opts.resume);
                if let Some(f) = opts.on_done {
                    f(&o);
                }
                o
            })
            .collect()
    };
    let (n, _) = worker_threads(opts.threads, jobs.len());
    let pool = rayon::ThreadPoolBuilder::new().num_threads(n).stack_size(WORKER_STACK_BYTES).build().map_err(|e| PipelineError::Output { file: output_root.to_path_buf(), msg: e.to_string() })?;
    Ok(pool.install(work))
}

/// The folder of `job` under the canonical `root`, or why it may not be made.
fn job_dir(root: &Path, job: &Job) -> Result<PathBuf, String> {
    crate::study::check_name("job", &job.name)?;
    let dir = root.join(&job.name);
    if dir.parent() != Some(root) {
        return Err(format!("job folder {} would lie outside the study's output folder {}", dir.display(), root.display()));
    }
    Ok(dir)
}

/// Non-finite summary numbers (a NaN peak, an infinite RMS): never "ok".
fn non_finite(summary: &BTreeMap<String, f64>) -> Option<String> {
    let bad: Vec<String> = summary.iter().filter(|(_, v)| !v.is_finite()).map(|(k, v)| format!("{k} = {v}")).collect();
    (!bad.is_empty()).then(|| format!("non-finite result(s): {}", bad.join(", ")))
}

fn run_one(output_root: &Path, job: &Job, runner: &dyn JobRunner, resume: bool) -> JobOutcome {
    let dir = match job_dir(output_root, job) {
        Ok(d) => d,
        Err(e) => return JobOutcome { job: job.clone(), dir: output_root.to_path_buf(), outcome: Outcome::Failed(e) },
    };
    let done = |outcome| JobOutcome { job: job.clone(), dir: dir.clone(), outcome };
    if resume
        && let Some(m) = read_manifest(&dir)
        && is_current(&m, job)
        && outputs_intact(&m, &dir)
    {
        return done(Outcome::Skipped(Box::new(m)));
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
        if let Some(e) = non_finite(&r.summary) {
            return Err(e);
        }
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
