//! `sinew check STUDY.toml` and `sinew merge`.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use sinew_pipeline::batch::{JobOutcome, Outcome};
use sinew_pipeline::check::Severity;
use sinew_pipeline::study::{Study, parse_shard, shard_jobs};
use sinew_pipeline::summary::Summary;

#[derive(Args)]
pub struct CheckArgs {
    /// Study file (TOML), or an OpenSim ScaleTool setup (.xml) for the
    /// scaling pre-flight checks (as `sinew scale --setup … --check`).
    pub study: PathBuf,
    /// Only the jobs of shard K of N.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Scale setups: treat missing measurement markers and unknown bodies as
    /// OpenSim does (warnings).
    #[arg(long)]
    pub lenient: bool,
}

/// Print every finding; fail when any is an error.
pub fn check(a: CheckArgs) -> anyhow::Result<()> {
    if a.study.extension().is_some_and(|e| e.eq_ignore_ascii_case("xml")) {
        return super::scale::run(super::scale::ScaleArgs { setup: Some(a.study.clone()), check: true, lenient: a.lenient, ..Default::default() });
    }
    let study = Study::load(&a.study)?;
    let jobs = match &a.shard {
        Some(s) => {
            let (k, n) = parse_shard(s).with_context(|| format!("--shard '{s}': expected K/N with 1 ≤ K ≤ N"))?;
            shard_jobs(&study.jobs, k, n)
        }
        None => study.jobs.clone(),
    };
    let (threads, _) = sinew_pipeline::batch::worker_threads(None, jobs.len());
    let errors = report_checks(&study, &jobs, threads);
    if errors > 0 {
        anyhow::bail!("{errors} error(s) found in {}; fix them before running", a.study.display());
    }
    let subjects = study.subjects.iter().filter(|s| jobs.iter().any(|j| j.subject.as_deref() == Some(s.name.as_str()))).count();
    let subjects = if subjects > 0 { format!(" and {subjects} subject(s)") } else { String::new() };
    println!("{}: {} job(s){subjects} checked, no errors", a.study.display(), jobs.len());
    Ok(())
}

/// Print the findings of each subject the jobs use (scaling) and of each
/// job (checked on up to `threads` threads); returns the number of errors.
pub fn report_checks(study: &Study, jobs: &[sinew_pipeline::study::Job], threads: usize) -> usize {
    let mut errors = 0;
    for s in study.subjects.iter().filter(|s| jobs.iter().any(|j| j.subject.as_deref() == Some(s.name.as_str()))) {
        let f = sinew_pipeline::stages::scale::check_subject(s, jobs, &study.output_root);
        if f.is_empty() {
            continue;
        }
        println!("subject {} (scale):", s.name);
        for x in &f {
            println!("  {x}");
            if x.severity == Severity::Error {
                errors += 1;
            }
        }
    }
    for (job, f) in jobs.iter().zip(sinew_pipeline::preflight::check_jobs(jobs, threads)) {
        if f.is_empty() {
            continue;
        }
        println!("{}:", job.name);
        for x in &f {
            println!("  {x}");
            if x.severity == Severity::Error {
                errors += 1;
            }
        }
    }
    errors
}

#[derive(Args)]
pub struct MergeArgs {
    /// Shard summaries (summary_shard_K_of_N.csv) to combine: every K of one N.
    #[arg(required = true)]
    pub summaries: Vec<PathBuf>,
    /// Output CSV (summary.parquet and the study-level report, plots and
    /// group tables are written beside it).
    #[arg(long)]
    pub out: PathBuf,
    /// The study file (default: the one recorded by the shard runs in
    /// shard_K_of_N.json beside the summaries).
    #[arg(long)]
    pub study: Option<PathBuf>,
}

/// Merge a complete set of shard summaries and rebuild the study-level
/// report, plots and group tables from the merged summary.
pub fn merge(a: MergeArgs) -> anyhow::Result<()> {
    let n = sinew_pipeline::summary::check_shard_set(&a.summaries)?;
    let mut parts = Vec::new();
    for p in &a.summaries {
        let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
        parts.push(Summary::parse_csv(&text, p)?);
    }
    let m = Summary::merge(&parts);
    // The study: given, or recorded by the shards.
    let study_file = match &a.study {
        Some(s) => Some(s.clone()),
        None => a.summaries.iter().find_map(|p| {
            let (k, n) = sinew_pipeline::summary::shard_of_file_name(p)?;
            let info = p.parent()?.join(sinew_pipeline::summary::ShardInfo::file_name(k, n));
            sinew_pipeline::summary::ShardInfo::read(&info).ok().map(|i| i.study_file)
        }),
    };
    let study = match &study_file {
        Some(f) => Some(Study::load(f)?),
        None => None,
    };
    if let Some(study) = &study {
        // Every job of the study must be in the merged summary.
        let have: std::collections::BTreeSet<&str> = m.rows.iter().map(|r| r[0].as_str()).collect();
        let missing: Vec<String> = study
            .jobs
            .iter()
            .enumerate()
            .filter(|(_, j)| !have.contains(j.name.as_str()))
            .map(|(i, j)| format!("{} (shard {} of {n})", j.name, i % n + 1))
            .collect();
        if !missing.is_empty() {
            anyhow::bail!("the shard summaries lack {} of the study's {} job(s): {}; rerun those shards", missing.len(), study.jobs.len(), missing.join(", "));
        }
    }
    sinew_io::write_atomic(&a.out, m.to_csv().as_bytes())?;
    sinew_pipeline::summary_parquet::write_parquet(&m, &a.out.with_extension("parquet"))?;
    let failed = m.rows.iter().filter(|r| r[3] == "failed").count();
    let report = match &study {
        Some(study) => {
            let outcomes = outcomes_from_summary(study, &m);
            let p = sinew_pipeline::report::write_study_report(study, &outcomes, &m, "", &super::run::registry())?;
            format!("; report {}", p.display())
        }
        None => "; no study file recorded beside the summaries (give --study) so no report".into(),
    };
    let line = format!("merged {} summaries: {} jobs ({} failed) into {}{report}", parts.len(), m.rows.len(), failed, a.out.display());
    println!("{line}");
    if failed > 0 {
        return Err(crate::commands::Failure {
            code: crate::commands::exit::JOBS_FAILED,
            message: format!("{failed} of {} job(s) failed", m.rows.len()),
            printed: false,
        }
        .into());
    }
    Ok(())
}

/// Job outcomes rebuilt from a summary and the jobs' manifests.
fn outcomes_from_summary(study: &Study, m: &Summary) -> Vec<JobOutcome> {
    let err_col = m.header.iter().position(|h| h == "error").unwrap_or(5);
    let mut out = Vec::new();
    for job in &study.jobs {
        let Some(r) = m.rows.iter().find(|r| r[0] == job.name) else { continue };
        let dir = study.output_root.join(&job.name);
        let outcome = if r[3].starts_with("ok") {
            match sinew_pipeline::manifest::read_manifest(&dir) {
                Some(man) => Outcome::Done(Box::new(man)),
                None => Outcome::Failed(format!("summary says ok but {} has no manifest", dir.display())),
            }
        } else {
            Outcome::Failed(r.get(err_col).cloned().unwrap_or_default())
        };
        out.push(JobOutcome { job: job.clone(), dir, outcome });
    }
    out
}

/// Print the findings of [`sinew_pipeline::preflight::check_stage_inputs`]
/// for a single-stage command; errors stop it (the result would be
/// meaningless) unless `skip` is set.
pub fn check_stage_inputs(
    model: &sinew_model::Model,
    coordinates: &std::path::Path,
    external_loads: Option<(&std::path::Path, &std::path::Path)>,
    time: Option<[f64; 2]>,
    skip: bool,
) -> anyhow::Result<()> {
    if skip {
        return Ok(());
    }
    report_stage_findings(&sinew_pipeline::preflight::check_stage_inputs(model, coordinates, external_loads, time))
}

/// Print a single-stage command's input findings; errors stop it.
pub fn report_stage_findings(findings: &[sinew_pipeline::check::Finding]) -> anyhow::Result<()> {
    let mut errors = 0;
    for x in findings {
        if x.severity == Severity::Error {
            errors += 1;
        }
        if x.severity != Severity::Info {
            eprintln!("{x}");
        }
    }
    if errors > 0 {
        anyhow::bail!("{errors} input error(s) (above) would make the results meaningless; fix the files, or pass --skip-check to run anyway");
    }
    Ok(())
}
