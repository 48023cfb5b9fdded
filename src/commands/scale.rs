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

use anyhow::{Context, bail};
use clap::Args;
use nalgebra::Vector3;
use sinew_ik::{CoordinateTarget, CoordinateTask, MarkerTask};
use sinew_io::ik_setup::{IkTaskSet, IkValueType};
use sinew_io::osim_write::{SourceDocument, WriteOptions};
use sinew_io::scale_setup::{MarkerPlacerSpec, MeasurementSpec, ModelScalerSpec, ScaleSetup, ScaleSpec, ScalingStepSpec};
use sinew_io::trc::MarkerTable;
use sinew_model::natural_spline::NaturalSplineSet;
use sinew_model::{Function, Model};
use sinew_scale::checks::{self, CheckLimits, Finding, Severity};
use sinew_scale::tool::{ScaleToolInput, ScaleToolOptions, ScaleToolOutput};
use sinew_scale::{
    BodyScale, ManualScale, MarkerFrames, MarkerPlacerOptions, MarkerSpec, Measurement, MeasurementOptions, ModelScalerOptions, ScaleModelOptions, ScalingStep,
};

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

/// Everything one run needs.
struct Job {
    label: String,
    model_file: PathBuf,
    marker_set_file: Option<PathBuf>,
    options: ScaleToolOptions,
    scaler_trial: Option<PathBuf>,
    placer_trial: Option<PathBuf>,
    placer_coordinate_file: Option<PathBuf>,
    placer_coordinate_tasks: Vec<(sinew_io::ik_setup::IkCoordinateTaskSpec, String)>,
    /// `max_marker_movement` in the placer trial's units (negative: none).
    max_marker_movement: f64,
    auto_measurements: bool,
    out_scaled: Option<PathBuf>,
    out_scale_file: Option<PathBuf>,
    out_placed: Option<PathBuf>,
    out_motion: Option<PathBuf>,
    out_marker_file: Option<PathBuf>,
}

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

fn measurement(m: &MeasurementSpec) -> Measurement {
    Measurement {
        name: m.name.clone(),
        apply: m.apply,
        marker_pairs: m.marker_pairs.iter().map(|p| p.markers.clone()).collect(),
        body_scales: m.body_scales.iter().map(|b| BodyScale { body: b.body.clone(), axes: b.axes, origin: b.origin.clone() }).collect(),
        origin: m.origin.clone(),
    }
}

fn manual(s: &ScaleSpec) -> ManualScale {
    ManualScale { body: s.segment.clone(), factors: s.scales, apply: s.apply, origin: s.origin.clone() }
}

fn marker_tasks(t: &IkTaskSet) -> Vec<MarkerTask> {
    t.marker_tasks.iter().map(|t| MarkerTask { name: t.name.clone(), apply: t.apply, weight: t.weight }).collect()
}

fn scaler_options(s: &ModelScalerSpec, mass_kg: Option<f64>, lenient: bool) -> ModelScalerOptions {
    ModelScalerOptions {
        scaling_order: s
            .scaling_order
            .iter()
            .map(|x| match x {
                ScalingStepSpec::Measurements => ScalingStep::Measurements,
                ScalingStepSpec::ManualScale => ScalingStep::ManualScale,
            })
            .collect(),
        measurements: s.measurements.iter().map(measurement).collect(),
        manual_scales: s.scales.iter().map(manual).collect(),
        time_range_s: s.time_range_s,
        time_range_origin: s.time_range_origin.clone(),
        scale: ScaleModelOptions { preserve_mass_distribution: s.preserve_mass_distribution, subject_mass_kg: mass_kg },
        measurement: MeasurementOptions { lenient },
    }
}

fn placer_options(p: &MarkerPlacerSpec) -> MarkerPlacerOptions {
    MarkerPlacerOptions {
        marker_tasks: marker_tasks(&p.tasks),
        coordinate_tasks: Vec::new(),
        time_range_s: p.time_range_s,
        time_range_origin: p.time_range_origin.clone(),
        ..Default::default()
    }
}

fn job_from_setup(s: ScaleSetup, a: &ScaleArgs) -> anyhow::Result<Job> {
    let setup = s.path.display().to_string();
    let Some(g) = &s.generic_model_maker else { bail!("{setup}: no <GenericModelMaker>: the setup names no model to scale (OpenSim stops here too)") };
    let Some(model_file) = g.model_file.clone() else { bail!("{}: no <model_file>", g.origin) };
    let mass_kg = a.mass_kg.or(s.mass_kg);
    let scaler = s.model_scaler.as_ref().filter(|m| m.apply);
    let placer = s.marker_placer.as_ref().filter(|m| m.apply);
    if let Some(m) = scaler {
        let uses = m.scaling_order.contains(&ScalingStepSpec::Measurements) && m.measurements.iter().any(|x| x.apply);
        if uses && m.marker_file.is_none() {
            bail!("{}: measurements are used but no <marker_file> (static trial) is given", m.origin);
        }
    }
    if let Some(p) = placer
        && p.marker_file.is_none()
    {
        bail!("{}: the marker placer applies but no <marker_file> (static trial) is given", p.origin);
    }
    let time = a.time.as_ref().map(|t| [t[0], t[1]]);
    let mut options = ScaleToolOptions {
        model_name: Some(s.name.clone()).filter(|n| !n.is_empty()),
        scaler: scaler.map(|m| scaler_options(m, mass_kg, a.lenient)),
        placer: placer.map(placer_options),
    };
    if let Some(t) = time {
        if let Some(o) = options.scaler.as_mut() {
            o.time_range_s = t;
            o.time_range_origin = "--time".into();
        }
        if let Some(o) = options.placer.as_mut() {
            o.time_range_s = t;
            o.time_range_origin = "--time".into();
        }
    }
    Ok(Job {
        label: setup,
        model_file,
        marker_set_file: g.marker_set_file.clone(),
        options,
        scaler_trial: scaler.and_then(|m| m.marker_file.clone()),
        placer_trial: placer.and_then(|p| p.marker_file.clone()),
        placer_coordinate_file: placer.and_then(|p| p.coordinate_file.clone()),
        placer_coordinate_tasks: placer.map(|p| p.tasks.coordinate_tasks.iter().map(|t| (t.clone(), p.origin.clone())).collect()).unwrap_or_default(),
        max_marker_movement: placer.map_or(-1.0, |p| p.max_marker_movement),
        auto_measurements: false,
        out_scaled: a.scaled_only.clone().or_else(|| scaler.and_then(|m| m.output_model_file.clone())),
        out_scale_file: a.scale_file.clone().or_else(|| scaler.and_then(|m| m.output_scale_file.clone())),
        out_placed: a.out.clone().or_else(|| placer.and_then(|p| p.output_model_file.clone())),
        out_motion: a.static_pose.clone().or_else(|| placer.and_then(|p| p.output_motion_file.clone())),
        out_marker_file: placer.and_then(|p| p.output_marker_file.clone()),
    })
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
    let time = a.time.as_ref().map_or([f64::NEG_INFINITY, f64::INFINITY], |t| [t[0], t[1]]);
    let (measurements, auto) = match &a.measurements {
        Some(f) => (sinew_io::scale_setup::read_measurement_set(f)?.iter().map(measurement).collect(), false),
        None => (Vec::new(), true),
    };
    let scaler = ModelScalerOptions {
        scaling_order: vec![ScalingStep::Measurements],
        measurements,
        manual_scales: Vec::new(),
        time_range_s: time,
        time_range_origin: if a.time.is_some() { "--time".into() } else { String::new() },
        scale: ScaleModelOptions { preserve_mass_distribution: !a.scale_mass_distribution, subject_mass_kg: Some(mass) },
        measurement: MeasurementOptions { lenient: a.lenient },
    };
    let placer =
        (!a.no_place_markers).then(|| MarkerPlacerOptions { time_range_s: time, time_range_origin: scaler.time_range_origin.clone(), ..Default::default() });
    let placed = !a.no_place_markers;
    Ok(Job {
        label: model_file.display().to_string(),
        model_file,
        marker_set_file: a.marker_set.clone(),
        options: ScaleToolOptions { model_name: None, scaler: Some(scaler), placer },
        scaler_trial: Some(trial.clone()),
        placer_trial: placed.then(|| trial.clone()),
        placer_coordinate_file: None,
        placer_coordinate_tasks: Vec::new(),
        max_marker_movement: -1.0,
        auto_measurements: auto,
        out_scaled: if placed { a.scaled_only.clone() } else { a.out.clone() },
        out_scale_file: a.scale_file.clone(),
        out_placed: if placed { a.out.clone() } else { None },
        out_motion: a.static_pose.clone(),
        out_marker_file: None,
    })
}

fn read_trial(path: &Path) -> anyhow::Result<MarkerTable> {
    Ok(sinew_io::markers::read_any(path)?)
}

fn frames(t: &MarkerTable) -> anyhow::Result<MarkerFrames<'_>> {
    Ok(MarkerFrames::new(&t.marker_names, &t.times_s, &t.positions_m)?)
}

/// Coordinate tasks of the marker placer: `from_file` targets are the
/// interpolating quintic splines OpenSim's `GCVSplineSet(5, …)` builds.
fn coordinate_tasks(model: &Model, job: &Job) -> anyhow::Result<Vec<CoordinateTask>> {
    let needs_file = job.placer_coordinate_tasks.iter().any(|(t, _)| t.apply && t.value_type == IkValueType::FromFile);
    let motion = match (&job.placer_coordinate_file, needs_file) {
        (Some(f), true) => {
            let table = sinew_io::storage::read(f)?;
            Some((sinew_io::motion::motion_from_table(model, &table, f)?, f.clone()))
        }
        (None, true) => {
            bail!("a marker placer coordinate task takes its value from_file, but no <coordinate_file> is given")
        }
        _ => None,
    };
    let mut out = Vec::new();
    for (t, origin) in &job.placer_coordinate_tasks {
        if model.coordinate_index(&t.name).is_none() {
            bail!("{origin}: IKCoordinateTask '{}' names a coordinate the model does not have", t.name);
        }
        let target = match t.value_type {
            IkValueType::DefaultValue => CoordinateTarget::DefaultValue,
            IkValueType::ManualValue => CoordinateTarget::Value(t.value),
            IkValueType::FromFile if !t.apply => CoordinateTarget::DefaultValue,
            IkValueType::FromFile => {
                let (m, f) = motion.as_ref().expect("read above");
                let k = model.coordinate_index(&t.name).expect("checked");
                if m.missing.contains(&t.name) {
                    bail!("{}: no column for coordinate '{}' (IKCoordinateTask from_file)", f.display(), t.name);
                }
                let y: Vec<f64> = m.q.iter().map(|row| row[k]).collect();
                let spline = NaturalSplineSet::fit(3, &m.time_s, &[y.as_slice()]).map_err(|e| anyhow::anyhow!("{}: column {}: {e}", f.display(), t.name))?;
                CoordinateTarget::Function(Function::Gcv(Box::new(spline)))
            }
        };
        out.push(CoordinateTask { name: t.name.clone(), apply: t.apply, weight: t.weight, target });
    }
    Ok(out)
}

/// The loaded inputs.
struct Inputs {
    source: SourceDocument,
    marker_set: Vec<MarkerSpec>,
    scaler_trial: Option<MarkerTable>,
    placer_trial: Option<MarkerTable>,
}

/// Read the model, marker set and trials (each file in its own thread).
fn load(job: &Job) -> anyhow::Result<Inputs> {
    let marker_set = |f: &Path| -> anyhow::Result<Vec<MarkerSpec>> {
        Ok(sinew_io::scale_setup::read_marker_set(f)?
            .into_iter()
            .map(|m| MarkerSpec { name: m.name, body: m.body, location_m: m.location_m, fixed: m.fixed, origin: m.origin })
            .collect())
    };
    let placer_path = match (&job.placer_trial, &job.scaler_trial) {
        (Some(p), Some(s)) if p == s => None,
        (p, _) => p.clone(),
    };
    std::thread::scope(|sc| {
        let source = sc.spawn(|| SourceDocument::read(&job.model_file).with_context(|| format!("loading the generic model {}", job.model_file.display())));
        let ms = sc.spawn(|| job.marker_set_file.as_deref().map(marker_set).transpose());
        let st = sc.spawn(|| job.scaler_trial.as_deref().map(read_trial).transpose());
        let pt = placer_path.as_deref().map(read_trial).transpose();
        let join = |e| anyhow::anyhow!("reader thread panicked: {e:?}");
        Ok(Inputs {
            source: source.join().map_err(join)??,
            marker_set: ms.join().map_err(join)??.unwrap_or_default(),
            scaler_trial: st.join().map_err(join)??,
            placer_trial: pt?,
        })
    })
}

fn run_job(mut job: Job, a: &ScaleArgs, t_start: Instant) -> anyhow::Result<()> {
    let inputs = load(&job)?;
    let t_loaded = Instant::now();
    let generic = &inputs.source.model;
    let scaler_table = inputs.scaler_trial.as_ref();
    let placer_table = inputs.placer_trial.as_ref().or(if job.placer_trial.is_some() { scaler_table } else { None });
    let scaler_frames = scaler_table.map(frames).transpose()?;
    let placer_frames = placer_table.map(frames).transpose()?;
    // The model with the marker set, for task and measurement preparation.
    let with_markers = sinew_scale::update_marker_set(generic, &inputs.marker_set).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut notes = Vec::new();
    if job.auto_measurements {
        let names = scaler_table.map(|t| t.marker_names.clone()).unwrap_or_default();
        let (m, n) = sinew_scale::auto_measurements(&with_markers, &names, 0.02).map_err(|e| anyhow::anyhow!("{e}"))?;
        if m.is_empty() {
            bail!("{}: no body carries two markers of the static trial: no automatic measurement possible; give --measurements", job.label);
        }
        notes.extend(n);
        if let Some(s) = job.options.scaler.as_mut() {
            s.measurements = m;
        }
    }
    let coord_tasks = coordinate_tasks(&with_markers, &job)?;
    if let (Some(p), Some(t)) = (job.options.placer.as_mut(), placer_table) {
        p.coordinate_tasks = coord_tasks;
        if job.max_marker_movement > 0.0 {
            p.max_marker_movement_m = Some(t.header.units.to_metres(job.max_marker_movement));
        }
    }
    let input = ScaleToolInput { generic, marker_set: &inputs.marker_set, scaler_trial: scaler_frames, placer_trial: placer_frames };

    if a.check {
        return run_check(&job, &with_markers, input, a);
    }
    let out = sinew_scale::tool::run(input, &job.options).map_err(with_hint)?;
    let t_run = Instant::now();
    report(&out, &notes);
    // Render every output, then write them (nothing is written on error).
    let files = render(&job, &inputs, &out)?;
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

/// Every output file's path and bytes.
fn render(job: &Job, inputs: &Inputs, out: &ScaleToolOutput) -> anyhow::Result<Vec<(PathBuf, Vec<u8>)>> {
    let mut files = Vec::new();
    let model_text = |m: &Model, scale: Option<&[Vector3<f64>]>| -> anyhow::Result<Vec<u8>> {
        let w = sinew_io::osim_write::to_osim(m, Some(&inputs.source), &WriteOptions { geometry_scale: scale })?;
        for n in w.notes.iter().skip(1) {
            eprintln!("note: {n}");
        }
        Ok(w.text.into_bytes())
    };
    let scale = out.scaled.as_ref().map(|(f, _)| f.scale_set.factors.as_slice());
    // The placed model's text is made in a second thread.
    let placed_text = std::thread::scope(|sc| -> anyhow::Result<Option<Vec<u8>>> {
        let h = match (&out.placed, &job.out_placed) {
            (Some(placed), Some(_)) => Some(sc.spawn(|| model_text(&placed.model, scale))),
            _ => None,
        };
        if let (Some(p), Some((_, s))) = (&job.out_scaled, &out.scaled) {
            files.push((p.clone(), model_text(&s.model, scale)?));
        }
        h.map(|h| h.join().map_err(|e| anyhow::anyhow!("writer thread panicked: {e:?}"))?).transpose()
    })?;
    if let (Some(p), Some((f, _))) = (&job.out_scale_file, &out.scaled) {
        let scales: Vec<(String, Vector3<f64>)> = f.scale_set.bodies.iter().cloned().zip(f.scale_set.factors.iter().copied()).collect();
        files.push((p.clone(), sinew_io::scale_setup::scale_set_text(&scales).into_bytes()));
    }
    if let Some(placed) = &out.placed {
        if let (Some(p), Some(text)) = (&job.out_placed, placed_text) {
            files.push((p.clone(), text));
        }
        if let Some(p) = &job.out_motion {
            files.push((p.clone(), static_pose_text(&placed.model, placed.time_s, &placed.q).into_bytes()));
        }
        if let Some(p) = &job.out_marker_file {
            let m = &placed.model;
            let markers: Vec<_> = m.markers.iter().map(|k| (k.name.clone(), m.bodies[k.body].name.clone(), k.location_m, k.fixed)).collect();
            files.push((p.clone(), sinew_io::scale_setup::marker_set_text("markerset", &markers).into_bytes()));
        }
    } else if job.out_scaled.is_none()
        && let (Some(p), Some((_, s))) = (&job.out_placed, &out.scaled)
    {
        files.push((p.clone(), model_text(&s.model, scale)?));
    }
    Ok(files)
}

/// The static pose as OpenSim's MarkerPlacer writes it: one row of states
/// (`/jointset/<joint>/<coordinate>/value` and `/speed`, radians and m,
/// speeds 0), then the activation and fibre length of each Thelen or
/// Millard muscle at its defaults.
fn static_pose_text(m: &Model, time_s: f64, q: &[f64]) -> String {
    let mut labels = Vec::new();
    let mut row = Vec::new();
    for (k, c) in m.coordinates.iter().enumerate() {
        let j = &m.joints[c.joint].name;
        labels.push(format!("/jointset/{j}/{}/value", c.name));
        row.push(q[k]);
        labels.push(format!("/jointset/{j}/{}/speed", c.name));
        row.push(0.0);
    }
    for f in &m.forces {
        let (act, fib) = match f.type_name.as_str() {
            "Thelen2003Muscle" => (true, true),
            "Millard2012EquilibriumMuscle" => {
                (f.texts.get("ignore_activation_dynamics").is_none_or(|t| t != "true"), f.texts.get("ignore_tendon_compliance").is_none_or(|t| t != "true"))
            }
            _ => (false, false),
        };
        if act {
            labels.push(format!("/forceset/{}/activation", f.name));
            row.push(f.scalars.get("default_activation").copied().unwrap_or(0.05));
        }
        if fib {
            labels.push(format!("/forceset/{}/fiber_length", f.name));
            row.push(f.scalars.get("default_fiber_length").copied().unwrap_or(0.1));
        }
    }
    let t = sinew_io::storage::StorageTable::new("static pose", false, labels, vec![time_s], vec![row]);
    sinew_io::storage::to_string(&t)
}

fn run_check(job: &Job, with_markers: &Model, input: ScaleToolInput, a: &ScaleArgs) -> anyhow::Result<()> {
    let limits = CheckLimits::default();
    let mut findings: Vec<Finding> = Vec::new();
    if let Some(s) = &job.options.scaler {
        findings.extend(checks::check_inputs(with_markers, input.scaler_trial.as_ref(), s));
    }
    let blocking = findings.iter().any(|f| f.severity == Severity::Error);
    if !blocking {
        match sinew_scale::tool::run(input, &job.options) {
            Ok(out) => {
                if let Some((f, s)) = &out.scaled {
                    // (What a lenient run skipped, check_inputs reported already.)
                    findings.extend(checks::check_factors(f, &limits));
                    if !a.grf.is_empty() {
                        let mass = s.model.total_mass_kg();
                        let g = s.model.gravity;
                        let axis = (0..3).max_by(|x, y| g[*x].abs().total_cmp(&g[*y].abs())).unwrap_or(1);
                        let suffix = format!("force_v{}", ["x", "y", "z"][axis]);
                        let mut trials = Vec::new();
                        for f in &a.grf {
                            let t = sinew_io::storage::read(f)?;
                            let cols: Vec<usize> = t.labels.iter().enumerate().filter(|(_, l)| l.ends_with(&suffix)).map(|(j, _)| j).collect();
                            if cols.is_empty() {
                                findings.push(Finding {
                                    severity: Severity::Warning,
                                    origin: f.display().to_string(),
                                    message: format!("no columns ending in '{suffix}': cannot compare with the subject mass"),
                                });
                                continue;
                            }
                            let up = -g[axis].signum();
                            let total: Vec<f64> = t.data.iter().map(|r| cols.iter().map(|&j| r[j]).filter(|v| v.is_finite()).sum::<f64>() * up).collect();
                            trials.push((f.display().to_string(), total));
                        }
                        findings.extend(checks::check_subject_mass(mass, g.norm(), &trials, &limits));
                    }
                }
                if let Some(p) = &out.placed {
                    findings.extend(checks::check_marker_placer(p, &limits));
                    for w in &p.warnings {
                        findings.push(Finding { severity: Severity::Warning, origin: String::new(), message: w.clone() });
                    }
                }
            }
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
