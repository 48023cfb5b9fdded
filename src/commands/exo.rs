//! `sinew exo`: the lower-limb exoskeleton study (Zhu et al.).
//!
//! ```text
//! sinew exo study [--config studies/exo_load_carriage.toml] [--height-cm 175] [--mass-kg 75]
//!                 [--load-kg 20] [--kp 4] --out outputs/exo
//! sinew exo model --height-cm 175 --mass-kg 75 [--sex male|female] --out human.osim
//! ```
//!
//! `study` runs everything of `sinew_exo::experiment` (anthropometric model, load
//! carriage inverse dynamics, human–exoskeleton co-simulation with a gain
//! sweep, stability analysis, the paper's muscle law) and writes CSVs,
//! SVG/PNG plots and `report.md` into `--out`; the flags override the study
//! file. `model` writes the de Leva (1996) model for a stature and mass as
//! an OpenSim `.osim` file.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::{Args, Subcommand};
use sinew_exo::anthropometry::{self, Sex};
use sinew_exo::experiment::{self, ExperimentConfig};

#[derive(Subcommand)]
pub enum ExoCmd {
    /// Run the exoskeleton study from a study file into an output folder.
    Study(StudyArgs),
    /// Write the anthropometric (de Leva 1996) model for a stature and mass as .osim.
    Model(ModelArgs),
}

#[derive(Args)]
pub struct StudyArgs {
    /// Study file (TOML; keys documented in sinew_exo::experiment).
    #[arg(long, default_value = "studies/exo_load_carriage.toml")]
    pub config: PathBuf,
    /// Subject stature, cm (overrides [subject] height_cm).
    #[arg(long)]
    pub height_cm: Option<f64>,
    /// Subject mass, kg (overrides [subject] mass_kg).
    #[arg(long)]
    pub mass_kg: Option<f64>,
    /// Carried load, kg (overrides [load] mass_kg).
    #[arg(long)]
    pub load_kg: Option<f64>,
    /// Controller gain K_p of the load-on-exoskeleton case (overrides [controller] kp).
    #[arg(long)]
    pub kp: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "outputs/exo")]
    pub out: PathBuf,
}

#[derive(Args)]
pub struct ModelArgs {
    #[arg(long, default_value_t = 175.0)]
    pub height_cm: f64,
    #[arg(long, default_value_t = 75.0)]
    pub mass_kg: f64,
    /// `male` or `female` (de Leva's table).
    #[arg(long, default_value = "male")]
    pub sex: String,
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(cmd: ExoCmd) -> anyhow::Result<()> {
    match cmd {
        ExoCmd::Study(a) => run_study(a),
        ExoCmd::Model(a) => run_model(a),
    }
}

fn run_study(a: StudyArgs) -> anyhow::Result<()> {
    let mut cfg = ExperimentConfig::read(&a.config).with_context(|| format!("reading study file {}", a.config.display()))?;
    if let Some(h) = a.height_cm {
        cfg.subject.height_cm = h;
    }
    if let Some(m) = a.mass_kg {
        cfg.subject.mass_kg = m;
    }
    if let Some(l) = a.load_kg {
        anyhow::ensure!(l > 0.0, "--load-kg must be positive, got {l}");
        cfg.load.mass_kg = l;
    }
    if let Some(k) = a.kp {
        anyhow::ensure!(k >= 0.0, "--kp must be ≥ 0, got {k}");
        cfg.controller.kp = Some(k);
    }
    let t = Instant::now();
    eprintln!(
        "exo study '{}': subject {} cm / {} kg, load {} kg; sweeping {} gains…",
        cfg.name,
        cfg.subject.height_cm,
        cfg.subject.mass_kg,
        cfg.load.mass_kg,
        cfg.controller.sweep_kp.len()
    );
    let r = experiment::run(cfg).context("running the exoskeleton study")?;
    let report = experiment::write_outputs(&r, &a.out).with_context(|| format!("writing outputs to {}", a.out.display()))?;
    let c = &r.controller;
    if let Some([lo, hi]) = c.critical_bracket {
        eprintln!(
            "critical gain (walking co-simulation): K_p between {lo:.2} and {hi:.2}; linearised: {:?}",
            c.linearized_critical.map(|k| (k * 100.0).round() / 100.0)
        );
    }
    eprintln!("done in {:.1} s", t.elapsed().as_secs_f64());
    println!("report: {}", report.display());
    Ok(())
}

fn run_model(a: ModelArgs) -> anyhow::Result<()> {
    let sex = match a.sex.to_ascii_lowercase().as_str() {
        "male" | "m" => Sex::Male,
        "female" | "f" => Sex::Female,
        s => anyhow::bail!("--sex must be male or female, got '{s}'"),
    };
    let m = anthropometry::build(a.height_cm / 100.0, a.mass_kg, sex)?;
    sinew_exo::osim_export::write(&m.model, "Sinew anthropometric model: segment parameters of de Leva (1996) J Biomech 29:1223-1230, Table 4", &a.out)?;
    println!(
        "{}: {} bodies, {} coordinates, {:.2} kg, vertex {:.3} m",
        a.out.display(),
        m.model.bodies().len() - 1,
        m.model.nq(),
        m.model.total_mass_kg(),
        m.dims.vertex_height_m
    );
    Ok(())
}
