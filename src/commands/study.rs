//! `sinew check STUDY.toml` and `sinew merge`.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use sinew_pipeline::check::Severity;
use sinew_pipeline::study::{parse_shard, shard_jobs, Study};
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
        return super::scale::run(super::scale::ScaleArgs {
            setup: Some(a.study.clone()),
            check: true,
            lenient: a.lenient,
            ..Default::default()
        });
    }
    let study = Study::load(&a.study)?;
    let jobs = match &a.shard {
        Some(s) => {
            let (k, n) = parse_shard(s).with_context(|| format!("--shard '{s}': expected K/N with 1 ≤ K ≤ N"))?;
            shard_jobs(&study.jobs, k, n)
        }
        None => study.jobs.clone(),
    };
    let errors = report_checks(&jobs);
    if errors > 0 {
        anyhow::bail!("{errors} error(s) found in {}; fix them before running", a.study.display());
    }
    println!("{}: {} job(s) checked, no errors", a.study.display(), jobs.len());
    Ok(())
}

/// Print the findings of each job; returns the number of errors.
pub fn report_checks(jobs: &[sinew_pipeline::study::Job]) -> usize {
    let mut errors = 0;
    for job in jobs {
        let f = sinew_pipeline::preflight::check_job(job);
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
    /// Shard summaries (summary_shard_K_of_N.csv) to combine.
    #[arg(required = true)]
    pub summaries: Vec<PathBuf>,
    /// Output CSV.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn merge(a: MergeArgs) -> anyhow::Result<()> {
    let mut parts = Vec::new();
    for p in &a.summaries {
        let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
        parts.push(Summary::parse_csv(&text, p)?);
    }
    let m = Summary::merge(&parts);
    sinew_io::write_atomic(&a.out, m.to_csv().as_bytes())?;
    let failed = m.rows.iter().filter(|r| r[3] == "failed").count();
    println!("merged {} summaries: {} jobs ({} failed) into {}", parts.len(), m.rows.len(), failed, a.out.display());
    Ok(())
}
