//! `sinew run STUDY.toml`: the study through `sinew_pipeline::run_study`
//! (every job through IK → ID → SO and the registered study stages, in
//! parallel, each job in its own worker process), printing progress.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use sinew_pipeline::batch::Outcome;
use sinew_pipeline::study::{Study, parse_shard};
use sinew_pipeline::{Isolation, JobEvent, Registry, RunOptions};

#[derive(Args)]
pub struct RunArgs {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Skip jobs whose manifest is current (same inputs, settings, version).
    #[arg(long)]
    pub resume: bool,
    /// Run only shard K of N (e.g. a Slurm array task: --shard $((SLURM_ARRAY_TASK_ID+1))/$SLURM_ARRAY_TASK_COUNT).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run even when the pre-flight check finds errors (the jobs concerned will fail).
    #[arg(long)]
    pub skip_check: bool,
    /// Run jobs on threads of this process instead of one worker process per
    /// job (saves ~25 ms a job; a job that aborts the process then ends the run).
    #[arg(long)]
    pub in_process: bool,
}

#[derive(Args)]
pub struct JobWorkerArgs {
    /// The job's private output folder.
    pub out_dir: PathBuf,
}

/// The study stages and report sections this build knows: the upper-limb
/// rehabilitation mechanisms and their paper-claims report.
pub fn registry() -> Registry {
    Registry::new()
        .with_stage(sinew_rehab::study_stage::MechanismStage)
        .with_report(sinew_rehab::study_stage::MechanismTable)
        .with_report(sinew_rehab::claims_report::ClaimsReport)
}

/// `sinew job-worker OUT_DIR`: the worker process of one job (see
/// `sinew_pipeline::Isolation::Worker`).
pub fn job_worker(a: JobWorkerArgs) -> anyhow::Result<()> {
    match sinew_pipeline::serve_job_worker(&a.out_dir, &registry()) {
        0 => Ok(()),
        code => Err(super::Failure { code: code as u8, message: "job failed".into(), printed: true }.into()),
    }
}

pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.study)?;
    let shard = match &a.shard {
        Some(s) => Some(parse_shard(s).with_context(|| format!("--shard '{s}': expected K/N with 1 ≤ K ≤ N"))?),
        None => None,
    };
    let t0 = Instant::now();
    let tty = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
    let bar = std::sync::OnceLock::<indicatif::ProgressBar>::new();
    let progress = |e: JobEvent<'_>| match e {
        JobEvent::RunStarted { study, jobs, shard, threads } => {
            if let (_, Some(n)) = sinew_pipeline::batch::worker_threads(a.threads, jobs.len()) {
                eprintln!("note: {n}");
            }
            println!(
                "study '{}': {} job(s){} → {}",
                study.spec.name,
                jobs.len(),
                shard.map(|(k, n)| format!(" (shard {k}/{n})")).unwrap_or_default(),
                study.output_root.display()
            );
            if !a.skip_check {
                let errors = super::study::report_checks(study, jobs, threads);
                if errors > 0 {
                    println!("pre-flight: {errors} error(s); the jobs concerned are expected to fail (their reasons are in the summary)");
                }
            }
            if tty {
                let b = indicatif::ProgressBar::new(jobs.len() as u64);
                b.set_style(
                    indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} jobs  {elapsed_precise} (ETA {eta})  {msg}")
                        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                let _ = bar.set(b);
            }
        }
        JobEvent::JobFinished { outcome: o, done: n, total } => {
            let status = match &o.outcome {
                Outcome::Done(m) => format!("ok in {:.2} s", m.total_seconds),
                Outcome::Skipped(_) => "up to date (resumed)".into(),
                Outcome::Failed(e) => format!("FAILED: {e}"),
            };
            match bar.get() {
                Some(b) => {
                    b.set_message(format!("{}: {status}", o.job.name));
                    b.inc(1);
                }
                None => eprintln!("[{n}/{total}] {} {status} ({:.1} s elapsed)", o.job.name, t0.elapsed().as_secs_f64()),
            }
        }
        JobEvent::SubjectFinished { subject, outcome } => {
            use sinew_pipeline::stages::scale::SubjectOutcome as S;
            let numbers = outcome.manifest().map(sinew_pipeline::stages::scale::describe).unwrap_or_default();
            match outcome {
                S::Done(m) => eprintln!("subject {subject}: scaled in {:.2} s{numbers}", m.total_seconds),
                S::Skipped(_) => eprintln!("subject {subject}: scale up to date (resumed){numbers}"),
                // The reason names the subject.
                S::Failed(e) => eprintln!("scale FAILED: {e}"),
            }
        }
        _ => {}
    };
    // Each job in its own process (this binary's `job-worker`), so that
    // nothing a job does can end the run.
    let isolation = if a.in_process {
        Isolation::InProcess
    } else {
        Isolation::Worker(sinew_pipeline::batch::ChildCommand {
            program: std::env::current_exe().context("locating the sinew binary for worker processes")?,
            args: vec!["job-worker".into()],
        })
    };
    let opts = RunOptions { threads: a.threads, resume: a.resume, shard, isolation, registry: registry(), progress: Some(&progress) };
    let r = sinew_pipeline::run_study(&study, &opts)?;
    if let Some(b) = bar.get() {
        b.finish_and_clear();
    }
    let failed: Vec<_> = r.failed().collect();
    for f in &failed {
        if let Outcome::Failed(e) = &f.outcome {
            println!("  FAILED {}: {e}", f.job.name);
        }
    }
    let line = format!(
        "{} job(s) ok, {} failed in {:.2} s; summary {}; report {}",
        r.outcomes.len() - failed.len(),
        failed.len(),
        t0.elapsed().as_secs_f64(),
        r.summary_csv.display(),
        r.report.display()
    );
    if failed.is_empty() {
        println!("{line}");
        Ok(())
    } else {
        println!("{line}; exit code {}: {} of {} job(s) FAILED", super::exit::JOBS_FAILED, failed.len(), r.outcomes.len());
        Err(super::Failure { code: super::exit::JOBS_FAILED, message: format!("{} of {} job(s) failed", failed.len(), r.outcomes.len()), printed: true }.into())
    }
}

#[derive(Args)]
pub struct DemoArgs {
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// The bundled demo study (`studies/demo.toml`, run from the repository).
pub fn demo(a: DemoArgs) -> anyhow::Result<()> {
    let study = PathBuf::from("studies/demo.toml");
    if !study.exists() {
        anyhow::bail!("studies/demo.toml not found: run `sinew demo` from the root of the Sinew repository");
    }
    run(RunArgs { study, resume: false, shard: None, threads: a.threads, skip_check: false, in_process: false })
}
