//! Running many jobs: in parallel (rayon), each in isolation.
//!
//! A job writes into a private temporary folder beside its final one; only
//! when every stage succeeded and the manifest is written is the folder
//! renamed into place. A failing (or panicking) job leaves nothing behind
//! and never affects another job. With `resume`, jobs whose manifest is
//! current (same Sinew version, settings and input hashes) and whose
//! outputs are intact are skipped. With [`BatchOptions::isolate`] each job
//! runs in its own worker process, so even an abort is only that job's
//! failure; in-process jobs are contained when they panic (workers have
//! [`WORKER_STACK_BYTES`] of stack, and no parser recurses without bound).

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use crate::PipelineError;
use crate::manifest::{MANIFEST_FILE, Manifest, StageRecord, hash_file, is_current, outputs_intact, read_manifest, settings_of};
use crate::study::Job;

/// What a job produced.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct JobResult {
    pub stages: Vec<StageRecord>,
    pub summary: BTreeMap<String, f64>,
    /// Model elements Sinew cannot simulate that were left out because the
    /// study allowed it (`allow_unsupported`), one line each.
    #[serde(default)]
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

/// A worker process for each job: `program args… OUT_DIR`, the [`Job`] as
/// JSON on its standard input; it runs the job into `OUT_DIR` and writes
/// its [`ChildReply`] as JSON to `OUT_DIR/.sinew-job-result.json` (see
/// [`serve_child_job`]). Whatever the worker does — panic, abort, overflow
/// its stack, run out of memory, be killed — only its job fails.
#[derive(Debug, Clone)]
pub struct ChildCommand {
    pub program: PathBuf,
    pub args: Vec<String>,
}

/// What a worker process reports.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub enum ChildReply {
    Ok(JobResult),
    Err(String),
}

/// The file a worker process writes its [`ChildReply`] to, inside its
/// job's folder (removed before the outputs are hashed).
pub const CHILD_REPLY_FILE: &str = ".sinew-job-result.json";

/// The worker side of [`ChildCommand`]: read the job from standard input,
/// run it into `out_dir` with `runner` (panics caught), write the reply.
/// Returns the process exit code (0 when the job succeeded).
pub fn serve_child_job(out_dir: &Path, runner: &dyn JobRunner) -> i32 {
    use std::io::Read;
    let mut text = String::new();
    let reply = match std::io::stdin()
        .read_to_string(&mut text)
        .map_err(|e| e.to_string())
        .and_then(|_| serde_json::from_str::<Job>(&text).map_err(|e| format!("bad job description: {e}")))
    {
        Err(e) => ChildReply::Err(e),
        Ok(job) => match catch_unwind(AssertUnwindSafe(|| runner.run(&job, out_dir))) {
            Ok(Ok(r)) => ChildReply::Ok(r),
            Ok(Err(e)) => ChildReply::Err(e),
            Err(p) => ChildReply::Err(format!("internal error (panic): {}", panic_text(&p))),
        },
    };
    let ok = matches!(reply, ChildReply::Ok(_));
    let text = serde_json::to_string(&reply).unwrap_or_else(|e| format!("{{\"Err\":\"cannot encode the reply: {e}\"}}"));
    if sinew_io::write_atomic(&out_dir.join(CHILD_REPLY_FILE), text.as_bytes()).is_err() {
        return 2;
    }
    if ok { 0 } else { 1 }
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_else(|| "unknown panic".into())
}

/// Run `job` in a worker process (see [`ChildCommand`]).
fn run_in_child(cmd: &ChildCommand, job: &Job, out_dir: &Path, rayon_threads: usize) -> Result<JobResult, String> {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let json = serde_json::to_string(job).map_err(|e| e.to_string())?;
    let mut child = Command::new(&cmd.program)
        .args(&cmd.args)
        .arg(out_dir)
        .env("RAYON_NUM_THREADS", rayon_threads.to_string())
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start the worker process {}: {e}", cmd.program.display()))?;
    if let Some(mut stdin) = child.stdin.take() {
        let _ = stdin.write_all(json.as_bytes());
    }
    let out = child.wait_with_output().map_err(|e| format!("lost the worker process: {e}"))?;
    let reply_path = out_dir.join(CHILD_REPLY_FILE);
    let reply = std::fs::read_to_string(&reply_path).ok().and_then(|t| serde_json::from_str::<ChildReply>(&t).ok());
    let _ = std::fs::remove_file(&reply_path);
    match reply {
        Some(ChildReply::Ok(r)) if out.status.success() => Ok(r),
        Some(ChildReply::Err(e)) => Err(e),
        _ => {
            let stderr = String::from_utf8_lossy(&out.stderr);
            let tail: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).rev().take(3).collect();
            let tail: Vec<&str> = tail.into_iter().rev().collect();
            let how = {
                use std::os::unix::process::ExitStatusExt;
                match out.status.signal() {
                    Some(6) => "aborted (SIGABRT: a stack overflow, a failed allocation or an abort)".to_string(),
                    Some(9) => "was killed (SIGKILL: out of memory?)".to_string(),
                    Some(11) => "crashed (SIGSEGV)".to_string(),
                    Some(s) => format!("died of signal {s}"),
                    None => format!("ended with {} and no result", out.status),
                }
            };
            Err(format!(
                "the job's worker process {how}; nothing of the job is kept{}",
                if tail.is_empty() { String::new() } else { format!(" (stderr: {})", tail.join(" | ")) }
            ))
        }
    }
}

/// Options for [`run_jobs`].
#[derive(Default)]
pub struct BatchOptions<'a> {
    /// Worker threads (None = one per core), see [`worker_threads`].
    pub threads: Option<usize>,
    pub resume: bool,
    /// Run each job in its own worker process (crash-proof); `None` runs
    /// jobs on the worker threads of this process.
    pub isolate: Option<ChildCommand>,
    /// Called before each job starts (from worker threads).
    pub on_start: Option<&'a (dyn Fn(&Job) + Sync)>,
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
    let (n, _) = worker_threads(opts.threads, jobs.len());
    let child_threads = (n / n.min(jobs.len()).max(1)).max(1);
    let work = || -> Vec<JobOutcome> {
        jobs.par_iter()
            .map(|job| {
                if let Some(f) = opts.on_start {
                    f(job);
                }
                let o = run_one(&root, job, runner, opts.resume, opts.isolate.as_ref().map(|c| (c, child_threads)));
                if let Some(f) = opts.on_done {
                    f(&o);
                }
                o
            })
            .collect()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .stack_size(WORKER_STACK_BYTES)
        .build()
        .map_err(|e| PipelineError::Output { file: output_root.to_path_buf(), msg: e.to_string() })?;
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

fn run_one(output_root: &Path, job: &Job, runner: &dyn JobRunner, resume: bool, isolate: Option<(&ChildCommand, usize)>) -> JobOutcome {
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
        let r = match isolate {
            Some((cmd, threads)) => run_in_child(cmd, job, &tmp, threads)?,
            None => runner.run(job, &tmp)?,
        };
        if let Some(e) = non_finite(&r.summary) {
            return Err(e);
        }
        let mut outputs = Vec::new();
        let mut files: Vec<PathBuf> =
            std::fs::read_dir(&tmp).map_err(|e| e.to_string())?.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect();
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
        Err(p) => Err(format!("internal error (panic): {}", panic_text(&p))),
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

#[cfg(test)]
mod tests {
    use super::*;

    fn job(name: &str) -> Job {
        let text = format!(
            "name = \"s\"\n[models.m]\nfile = \"/dev/null\"\n[defaults]\nstages = [\"id\"]\n[[trials]]\nname = \"{name}\"\nmodel = \"m\"\ncoordinates = \"/dev/null\"\n"
        );
        crate::study::Study::parse(&text, Path::new("/tmp/s.toml")).unwrap().jobs.remove(0)
    }

    /// Worker processes that abort, die of SIGSEGV or are killed fail only
    /// their own job; a well-behaved worker's files and result are kept.
    /// The "worker" is a shell script speaking the protocol.
    #[test]
    fn a_crashing_worker_process_fails_only_its_job() {
        let root = std::env::temp_dir().join(format!("sinew-child-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let script = r#"out="$1"; job=$(cat); case "$job" in
            *'"name":"abort"'*) kill -ABRT $$ ;;
            *'"name":"segv"'*) kill -SEGV $$ ;;
            *'"name":"killed"'*) kill -KILL $$ ;;
            *'"name":"err"'*) printf '{"Err":"bad input"}' > "$out/.sinew-job-result.json"; exit 1 ;;
        esac
        echo data > "$out/good.sto"
        printf '{"Ok":{"stages":[],"summary":{"x":1.5}}}' > "$out/.sinew-job-result.json""#;
        let cmd = ChildCommand { program: "sh".into(), args: vec!["-c".into(), script.into(), "worker".into()] };
        let jobs: Vec<Job> = ["good", "abort", "segv", "killed", "err"].iter().map(|n| job(n)).collect();
        let never = |_: &Job, _: &Path| -> Result<JobResult, String> { panic!("in-process runner used") };
        // The inputs are /dev/null, which hash fine; hashing is not the point here.
        let out = run_jobs(&root, &jobs, &never, &BatchOptions { threads: Some(2), isolate: Some(cmd), ..Default::default() }).unwrap();
        let status: Vec<String> = out
            .iter()
            .map(|o| match &o.outcome {
                Outcome::Done(m) => format!("{} ok {:?}", o.job.name, m.summary.get("x")),
                Outcome::Failed(e) => format!("{} failed: {e}", o.job.name),
                Outcome::Skipped(_) => unreachable!(),
            })
            .collect();
        assert_eq!(status[0], "good ok Some(1.5)");
        assert!(status[1].contains("aborted (SIGABRT"), "{}", status[1]);
        assert!(status[2].contains("SIGSEGV"), "{}", status[2]);
        assert!(status[3].contains("SIGKILL"), "{}", status[3]);
        assert_eq!(status[4], "err failed: bad input");
        assert_eq!(std::fs::read_to_string(root.join("good/good.sto")).unwrap(), "data\n");
        assert!(!root.join("good").join(CHILD_REPLY_FILE).exists());
        let left: Vec<String> = std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        assert_eq!(left, ["good"], "nothing of the crashed jobs is left");
        let _ = std::fs::remove_dir_all(&root);
    }
}
