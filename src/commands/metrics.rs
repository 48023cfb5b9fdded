//! `sinew metrics`: trajectory similarity between two time-aligned files,
//! and the report that recomputes Han, Feng & Zhu's tables.
//!
//! ```text
//! sinew metrics frechet --reference human.csv --candidate exo.csv --columns hand_x,hand_y
//! sinew metrics r2      --reference human.sto --candidate exo.sto
//! sinew metrics rmse    --reference a.trc --candidate b.trc --columns Hand.X,Hand.Y,Hand.Z
//! sinew metrics han-feng-zhu-report --out outputs/han_feng_zhu/report.md
//! ```
//!
//! Files: CSV with a header row, OpenSim `.sto`/`.mot`, or `.trc` (see
//! `sinew_io::trajectory`). Rows are compared one to one; different row
//! counts or times are an error. Metres in, metres out; output lines are
//! `name<TAB>value`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, Subcommand};
use sinew_metrics::trajectory::AlignedPair;
use sinew_pipeline::tools::load_aligned;

#[derive(Subcommand)]
pub enum MetricsCmd {
    /// Discrete Fréchet distance between the two curves (m).
    Frechet(PairArgs),
    /// Coefficient of determination R² per axis and pooled (also flattened and Pearson r²).
    R2(PairArgs),
    /// Root-mean-square error per axis and Euclidean (m).
    Rmse(PairArgs),
    /// Recompute Han, Feng & Zhu's Tables 1, 2, 4–9 and print the Markdown report.
    #[command(name = "han-feng-zhu-report")]
    HanFengZhuReport(ReportArgs),
}

#[derive(Args)]
pub struct PairArgs {
    /// Reference trajectory (.csv with header, .sto, .mot or .trc).
    #[arg(long)]
    pub reference: PathBuf,
    /// Candidate trajectory, row-aligned with the reference.
    #[arg(long)]
    pub candidate: PathBuf,
    /// Columns to compare, comma-separated (default: every data column of the reference).
    #[arg(long, value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// Candidate columns, if named differently from --columns (same count and order).
    #[arg(long, value_delimiter = ',')]
    pub candidate_columns: Option<Vec<String>>,
}

#[derive(Args)]
pub struct ReportArgs {
    /// Also write the report to this file (e.g. outputs/han_feng_zhu/report.md).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn load(a: &PairArgs) -> anyhow::Result<AlignedPair> {
    load_aligned(&a.reference, &a.candidate, a.columns.as_deref(), a.candidate_columns.as_deref())
        .with_context(|| format!("comparing {} with {}", a.reference.display(), a.candidate.display()))
}

fn axis_label(p: &AlignedPair, k: usize) -> String {
    if p.columns[k] == p.candidate_columns[k] { p.columns[k].clone() } else { format!("{}~{}", p.columns[k], p.candidate_columns[k]) }
}

pub fn run(c: MetricsCmd) -> anyhow::Result<()> {
    match c {
        MetricsCmd::Frechet(a) => {
            let p = load(&a)?;
            let d = sinew_metrics::discrete_frechet_linear_memory(&p.reference, &p.candidate)?;
            println!("frechet_m\t{d}");
        }
        MetricsCmd::R2(a) => {
            let p = load(&a)?;
            let r2 = sinew_metrics::r_squared(&p.reference, &p.candidate)?;
            let pearson = sinew_metrics::pearson_r2(&p.reference, &p.candidate)?;
            for k in 0..p.columns.len() {
                let show = |v: Option<f64>| v.map_or_else(|| "undefined (constant)".to_string(), |x| x.to_string());
                println!("r2[{}]\t{}", axis_label(&p, k), show(r2.per_axis[k]));
                println!("pearson_r2[{}]\t{}", axis_label(&p, k), show(pearson[k]));
            }
            println!("r2_pooled\t{}", r2.pooled);
            println!("r2_flattened\t{}", r2.flattened);
        }
        MetricsCmd::Rmse(a) => {
            let p = load(&a)?;
            let e = sinew_metrics::rmse(&p.reference, &p.candidate)?;
            for k in 0..p.columns.len() {
                println!("rmse_m[{}]\t{}", axis_label(&p, k), e.per_axis[k]);
            }
            println!("rmse_m\t{}", e.euclidean);
        }
        MetricsCmd::HanFengZhuReport(a) => {
            let text = sinew_rehab::han_feng_zhu::report();
            print!("{text}");
            if let Some(out) = a.out {
                write_report(&out, &text)?;
                eprintln!("wrote {}", out.display());
            }
        }
    }
    Ok(())
}

fn write_report(path: &Path, text: &str) -> anyhow::Result<()> {
    sinew_io::write_atomic(path, text.as_bytes())?;
    Ok(())
}
