//! `sinew scale`: subject-specific models, as OpenSim 4.6's ScaleTool.
//!
//! ```text
//! sinew scale --setup SETUP_Scale.xml [--lenient] [--check]
//! sinew scale --model GENERIC.osim --static STATIC.trc --mass-kg M [--measurements M.xml]
//!             [--marker-set MS.xml] [--time T0 T1] [--no-place-markers] --out SCALED.osim
//! sinew run-tool SETUP_Scale.xml
//! ```
//!
//! With a setup, the files it names are written where it says (relative to
//! its folder): the ModelScaler's `output_model_file` (scaled model) and
//! `output_scale_file` (factors), the MarkerPlacer's `output_model_file`
//! (markers placed), `output_motion_file` (static pose) and
//! `output_marker_file`. Nothing is written unless every step succeeds.
//!
//! Without a setup: the measurement set of `--measurements` (a
//! `MeasurementSet` file or a ScaleTool setup holding one), else one
//! automatic measurement per body from the markers on it
//! (`sinew_scale::auto_measurements`); the mass distribution is preserved
//! and the masses scaled to `--mass-kg`; the markers are placed with every
//! marker at weight 1 unless `--no-place-markers`.
//!
//! `--check` runs the pre-flight checks (`sinew_scale::checks`) and writes
//! nothing: missing or gappy measurement markers, unknown bodies, empty time
//! ranges, implausible factors, the subject mass against `--grf` walking
//! trials, the static-pose marker error.
//!
//! Models are written by `sinew_io::osim_write`, editing the generic
//! model's own document, so they open in OpenSim 4.6 with their geometry.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::bail;
use clap::Args;
use sinew_io::scale_setup::ScaleSetup;
use sinew_model::Model;
use sinew_pipeline::stages::scale::{self as scale_stage, GenericScale, ScaleInputs, ScalePlan};
use sinew_scale::checks::{self, Finding, Severity};
use sinew_scale::tool::{ScaleToolInput, ScaleToolOutput};

#[derive(Args, Debug, Default)]
pub struct ScaleArgs {
    /// OpenSim ScaleTool setup file. Paths inside resolve against its folder.
    #[arg(long, conflicts_with_all = ["model", "static_trial", "measurements", "marker_set"])]
    pub setup: Option<PathBuf>,
    /// Generic model (.osim), without --setup.
    #[arg(long, requires_all = ["static_trial", "mass_kg"])]
    pub model: Option<PathBuf>,
    /// Static trial (.trc or .c3d), without --setup.
    #[arg(long = "static", requires = "model")]
    pub static_trial: Option<PathBuf>,
    /// Subject mass, kg (overrides the setup's mass).
    #[arg(long, allow_negative_numbers = true)]
    pub mass_kg: Option<f64>,
    /// MeasurementSet file (or a ScaleTool setup holding one), without --setup.
    #[arg(long)]
    pub measurements: Option<PathBuf>,
    /// Marker set replacing or adding to the model's markers, without --setup.
    #[arg(long)]
    pub marker_set: Option<PathBuf>,
    /// Time range of the static trial, s (default: the whole trial).
    #[arg(long, num_args = 2, value_names = ["T0", "T1"], allow_negative_numbers = true)]
    pub time: Option<Vec<f64>>,
    /// Scale masses with volume before the subject mass (OpenSim's
    /// preserve_mass_distribution false); without --setup.
    #[arg(long)]
    pub scale_mass_distribution: bool,
    /// Do not run the marker placer (without --setup).
    #[arg(long)]
    pub no_place_markers: bool,
    /// Output model (.osim): the placed model, or the scaled one with
    /// --no-place-markers. Required without --setup.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the scaled model before marker placement.
    #[arg(long)]
    pub scaled_only: Option<PathBuf>,
    /// Also write the scale factors (OpenSim ScaleSet file).
    #[arg(long)]
    pub scale_file: Option<PathBuf>,
    /// Also write the static pose (.mot).
    #[arg(long)]
    pub static_pose: Option<PathBuf>,
    /// Do as OpenSim when a measurement's marker is missing or has gaps
    /// (skip the measurement) and when a body scale or manual scale names a
    /// body the model lacks (ignore it); each is reported as a warning.
    #[arg(long)]
    pub lenient: bool,
    /// Pre-flight checks only: report every problem, write nothing.
    #[arg(long)]
    pub check: bool,
    /// Walking trials' ground reactions (.mot) to check the subject mass against (with --check).
    #[arg(long)]
    pub grf: Vec<PathBuf>,
    /// Print the time the tool took (loading, scaling, placing, writing).
    #[arg(long)]
    pub timing: bool,
}

type Job = ScalePlan;

pub fn run(a: ScaleArgs) -> anyhow::Result<()> {
    let t_start = Instant::now();
    let job = match &a.setup {
        Some(s) => job_from_setup(sinew_io::scale_setup::read(s)?, &a)?,
        None => job_from_flags(&a)?,
    };
    run_job(job, &a, t_start)
}

/// Run a ScaleTool setup as OpenSim does (`sinew run-tool`).
pub fn run_setup(setup: &Path) -> anyhow::Result<()> {
    let a = ScaleArgs { setup: Some(setup.to_path_buf()), ..Default::default() };
    run(a)
}

fn job_from_setup(s: ScaleSetup, a: &ScaleArgs) -> anyhow::Result<Job> {
    let time = a.time.as_ref().map(|t| ([t[0], t[1]], "--time"));
    let mut job = ScalePlan::from_setup(&s, a.mass_kg, time, None, a.lenient)?;
    if a.scaled_only.is_some() {
        job.out_scaled = a.scaled_only.clone();
    }
    if a.scale_file.is_some() {
        job.out_scale_file = a.scale_file.clone();
    }
    if a.out.is_some() {
        job.out_placed = a.out.clone();
    }
    if a.static_pose.is_some() {
        job.out_motion = a.static_pose.clone();
    }
    Ok(job)
}

fn job_from_flags(a: &ScaleArgs) -> anyhow::Result<Job> {
    let Some(model_file) = a.model.clone() else {
        bail!("give --setup SETUP_Scale.xml, or --model GENERIC.osim --static STATIC.trc --mass-kg M --out SCALED.osim")
    };
    let Some(trial) = a.static_trial.clone() else { bail!("--model needs --static STATIC.trc") };
    let Some(mass) = a.mass_kg else { bail!("--model needs --mass-kg M") };
    if !(mass.is_finite() && mass > 0.0) {
        bail!("--mass-kg {mass}: expected a positive mass in kg");
    }
    if a.out.is_none() && !a.check {
        bail!("--out SCALED.osim is required without --setup");
    }
    let placed = !a.no_place_markers;
    let mut job = ScalePlan::from_generic(&GenericScale {
        model: model_file,
        static_trial: trial,
        mass_kg: mass,
        measurements: a.measurements.clone(),
        marker_set: a.marker_set.clone(),
        time: a.time.as_ref().map(|t| [t[0], t[1]]),
        time_origin: "--time".into(),
        scale_mass_distribution: a.scale_mass_distribution,
        place_markers: placed,
        lenient: a.lenient,
    })?;
    job.out_scaled = if placed { a.scaled_only.clone() } else { a.out.clone() };
    job.out_scale_file = a.scale_file.clone();
    job.out_placed = if placed { a.out.clone() } else { None };
    job.out_motion = a.static_pose.clone();
    Ok(job)
}

fn run_job(mut job: Job, a: &ScaleArgs, t_start: Instant) -> anyhow::Result<()> {
    let inputs = ScaleInputs::load(&job)?;
    let t_loaded = Instant::now();
    let (with_markers, notes) = scale_stage::prepare(&mut job, &inputs)?;
    let input = inputs.tool_input(&job)?;

    if a.check {
        return run_check(&job, &with_markers, input, a);
    }
    let out = sinew_scale::tool::run(input, &job.options).map_err(with_hint)?;
    let t_run = Instant::now();
    report(&out, &notes);
    // Render every output, then write them (nothing is written on error).
    let (files, render_notes) = scale_stage::render(&job, &inputs, &out)?;
    for n in &render_notes {
        eprintln!("note: {n}");
    }
    let t_rendered = Instant::now();
    for (path, _) in &files {
        refuse_inputs(path, &job)?;
    }
    // Each file whole or not at all; their flushes to disk overlap.
    let results: Vec<Result<(), sinew_io::IoError>> = std::thread::scope(|s| {
        let handles: Vec<_> = files.iter().map(|(p, b)| s.spawn(move || sinew_io::write_atomic(p, b))).collect();
        handles.into_iter().map(|h| h.join().expect("writer thread")).collect()
    });
    for ((path, _), r) in files.iter().zip(results) {
        r?;
        println!("wrote {}", path.display());
    }
    if files.is_empty() {
        eprintln!("warning: no output file is named (setup outputs Unassigned, or no --out)");
    }
    if a.timing {
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        println!(
            "timing: load {:.1} ms, scale+place {:.1} ms, render {:.1} ms, write {:.1} ms, total {:.1} ms",
            ms(t_loaded - t_start),
            ms(t_run - t_loaded),
            ms(t_rendered - t_run),
            ms(t_rendered.elapsed()),
            ms(t_start.elapsed())
        );
    }
    Ok(())
}

/// The library's error, with the flag that makes Sinew skip what OpenSim
/// skips silently.
fn with_hint(e: sinew_scale::ScaleError) -> anyhow::Error {
    use sinew_scale::ScaleError as E;
    match e {
        E::UnknownBody { .. } | E::UnknownManualBody { .. } | E::MarkerNotInModel { .. } | E::MarkerNotInTrial { .. } | E::MarkerGap { .. } => {
            anyhow::anyhow!("{e}\n(`--lenient` does as OpenSim: skips or ignores it with a warning)")
        }
        e => anyhow::anyhow!("{e}"),
    }
}

/// Never write over an input.
fn refuse_inputs(path: &Path, job: &Job) -> anyhow::Result<()> {
    let inputs =
        [Some(&job.model_file), job.marker_set_file.as_ref(), job.scaler_trial.as_ref(), job.placer_trial.as_ref(), job.placer_coordinate_file.as_ref()];
    for i in inputs.into_iter().flatten() {
        if let (Ok(a), Ok(b)) = (std::fs::canonicalize(path), std::fs::canonicalize(i))
            && a == b
        {
            bail!("{}: refusing to write an output over an input", path.display());
        }
    }
    Ok(())
}

fn report(out: &ScaleToolOutput, notes: &[String]) {
    for n in notes {
        eprintln!("note: {n}");
    }
    if let Some((f, s)) = &out.scaled {
        for m in &f.measurements {
            match m.factor {
                Some(x) => {
                    let pairs: Vec<String> =
                        m.pairs.iter().map(|p| format!("{}–{} {:.1}/{:.1} mm", p.markers[0], p.markers[1], p.experimental_m * 1e3, p.model_m * 1e3)).collect();
                    println!("measurement {:<12} {x:.6}  ({}) -> {}", m.name, pairs.join(", "), m.bodies.join(" "));
                }
                None => println!("measurement {:<12} skipped", m.name),
            }
        }
        if !f.manual.is_empty() {
            println!("manual scales: {}", f.manual.join(" "));
        }
        println!("model mass {:.4} kg -> {:.4} kg", out.generic.total_mass_kg(), s.model.total_mass_kg());
    }
    if let Some(p) = &out.placed {
        let worst = p.marker_errors_m.iter().max_by(|a, b| a.1.total_cmp(&b.1)).map_or("-".to_string(), |w| w.0.clone());
        println!(
            "static pose at t = {} s: marker error RMS {:.2} mm, max {:.2} mm ({worst}); {} markers moved (largest {:.1} mm){}",
            p.time_s,
            p.report.rms_error_m * 1e3,
            p.report.max_error_m * 1e3,
            p.moved.len(),
            p.moved.iter().map(|m| m.distance_m()).fold(0.0, f64::max) * 1e3,
            if p.deleted.is_empty() { String::new() } else { format!("; deleted (not in the trial): {}", p.deleted.join(" ")) }
        );
    }
    for w in out.warnings() {
        eprintln!("warning: {w}");
    }
}

fn run_check(job: &Job, with_markers: &Model, input: ScaleToolInput, a: &ScaleArgs) -> anyhow::Result<()> {
    let mut findings: Vec<Finding> = Vec::new();
    if let Some(s) = &job.options.scaler {
        findings.extend(checks::check_inputs(with_markers, input.scaler_trial.as_ref(), s));
    }
    let blocking = findings.iter().any(|f| f.severity == Severity::Error);
    if !blocking {
        match sinew_scale::tool::run(input, &job.options) {
            Ok(out) => findings.extend(scale_stage::check_output(&out, &a.grf)),
            Err(e) => findings.push(Finding { severity: Severity::Error, origin: String::new(), message: e.to_string() }),
        }
    }
    let errors = findings.iter().filter(|f| f.severity == Severity::Error).count();
    for f in &findings {
        println!("{f}");
    }
    if errors > 0 {
        bail!("{errors} error(s) found in {}; fix them before scaling", job.label);
    }
    println!("{}: scaling checks passed ({} finding(s), no errors); nothing written", job.label, findings.len());
    Ok(())
}
