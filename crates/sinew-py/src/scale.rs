//! Scaling: OpenSim 4.6's ScaleTool through `sinew-scale`, from a ScaleTool
//! setup or from a generic model, a static trial and a mass, as `sinew
//! scale` runs it (the same options, the same output files when asked).
//!
//! The steps mirror `sinew scale` (src/commands/scale.rs): the plan from the
//! setup or the arguments, the inputs read, the options completed from the
//! data (automatic measurements, coordinate tasks, the largest marker
//! movement), `sinew_scale::tool::run`, and the files rendered and written
//! whole or not at all.

use std::path::PathBuf;

use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinew_ik::{CoordinateTarget, CoordinateTask, MarkerTask};
use sinew_io::ik_setup::{IkCoordinateTaskSpec, IkValueType};
use sinew_io::osim_write::{SourceDocument, WriteOptions};
use sinew_io::scale_setup::{MeasurementSpec, ScaleSetup, ScalingStepSpec};
use sinew_io::trc::MarkerTable;
use sinew_model::natural_spline::NaturalSplineSet;
use sinew_model::{Function, Model};
use sinew_scale::tool::{ScaleToolInput, ScaleToolOptions, ScaleToolOutput};
use sinew_scale::{
    BodyScale, ManualScale, MarkerFrames, MarkerPlacerOptions, MarkerSpec, Measurement, MeasurementOptions, ModelScalerOptions, ScaleModelOptions, ScalingStep,
};

use crate::errors;
use crate::model::PyModel;

/// Why a scaling run failed.
enum Fail {
    Io(sinew_io::IoError),
    Scale(sinew_scale::ScaleError),
    Msg(String),
}

impl From<sinew_io::IoError> for Fail {
    fn from(e: sinew_io::IoError) -> Self {
        Fail::Io(e)
    }
}

impl From<sinew_scale::ScaleError> for Fail {
    fn from(e: sinew_scale::ScaleError) -> Self {
        Fail::Scale(e)
    }
}

fn raise(py: Python<'_>, f: Fail) -> PyErr {
    match f {
        Fail::Io(e) => errors::io(py, &e),
        Fail::Scale(e) => errors::scale(py, &e),
        Fail::Msg(m) => errors::scale_message(py, m),
    }
}

/// One run: inputs, options and output paths.
#[derive(Default)]
struct Plan {
    label: String,
    model_file: PathBuf,
    marker_set_file: Option<PathBuf>,
    options: ScaleToolOptions,
    scaler_trial: Option<PathBuf>,
    placer_trial: Option<PathBuf>,
    placer_coordinate_file: Option<PathBuf>,
    placer_coordinate_tasks: Vec<(IkCoordinateTaskSpec, String)>,
    max_marker_movement: f64,
    auto_measurements: bool,
    out_scaled: Option<PathBuf>,
    out_scale_file: Option<PathBuf>,
    out_placed: Option<PathBuf>,
    out_motion: Option<PathBuf>,
    out_marker_file: Option<PathBuf>,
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

fn plan_from_setup(s: ScaleSetup, mass_kg: Option<f64>, time: Option<[f64; 2]>, lenient: bool) -> Result<Plan, Fail> {
    let setup = s.path.display().to_string();
    let g = s.generic_model_maker.as_ref().ok_or_else(|| Fail::Msg(format!("{setup}: no <GenericModelMaker>: the setup names no model to scale")))?;
    let model_file = g.model_file.clone().ok_or_else(|| Fail::Msg(format!("{}: no <model_file>", g.origin)))?;
    let mass_kg = mass_kg.or(s.mass_kg);
    let scaler = s.model_scaler.as_ref().filter(|m| m.apply);
    let placer = s.marker_placer.as_ref().filter(|m| m.apply);
    if let Some(m) = scaler {
        let uses = m.scaling_order.contains(&ScalingStepSpec::Measurements) && m.measurements.iter().any(|x| x.apply);
        if uses && m.marker_file.is_none() {
            return Err(Fail::Msg(format!("{}: measurements are used but no <marker_file> (static trial) is given", m.origin)));
        }
    }
    if let Some(p) = placer
        && p.marker_file.is_none()
    {
        return Err(Fail::Msg(format!("{}: the marker placer applies but no <marker_file> (static trial) is given", p.origin)));
    }
    let mut options = ScaleToolOptions {
        model_name: Some(s.name.clone()).filter(|n| !n.is_empty()),
        scaler: scaler.map(|m| ModelScalerOptions {
            scaling_order: m
                .scaling_order
                .iter()
                .map(|x| match x {
                    ScalingStepSpec::Measurements => ScalingStep::Measurements,
                    ScalingStepSpec::ManualScale => ScalingStep::ManualScale,
                })
                .collect(),
            measurements: m.measurements.iter().map(measurement).collect(),
            manual_scales: m.scales.iter().map(|s| ManualScale { body: s.segment.clone(), factors: s.scales, apply: s.apply, origin: s.origin.clone() }).collect(),
            time_range_s: m.time_range_s,
            time_range_origin: m.time_range_origin.clone(),
            scale: ScaleModelOptions { preserve_mass_distribution: m.preserve_mass_distribution, subject_mass_kg: mass_kg },
            measurement: MeasurementOptions { lenient },
        }),
        placer: placer.map(|p| MarkerPlacerOptions {
            marker_tasks: p.tasks.marker_tasks.iter().map(|t| MarkerTask { name: t.name.clone(), apply: t.apply, weight: t.weight }).collect(),
            coordinate_tasks: Vec::new(),
            time_range_s: p.time_range_s,
            time_range_origin: p.time_range_origin.clone(),
            ..Default::default()
        }),
    };
    if let Some(t) = time {
        if let Some(o) = options.scaler.as_mut() {
            o.time_range_s = t;
            o.time_range_origin = "time_range".into();
        }
        if let Some(o) = options.placer.as_mut() {
            o.time_range_s = t;
            o.time_range_origin = "time_range".into();
        }
    }
    Ok(Plan {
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
        out_scaled: scaler.and_then(|m| m.output_model_file.clone()),
        out_scale_file: scaler.and_then(|m| m.output_scale_file.clone()),
        out_placed: placer.and_then(|p| p.output_model_file.clone()),
        out_motion: placer.and_then(|p| p.output_motion_file.clone()),
        out_marker_file: placer.and_then(|p| p.output_marker_file.clone()),
    })
}

/// Arguments of a run without a setup.
struct Generic {
    model: PathBuf,
    static_trial: PathBuf,
    mass_kg: f64,
    measurements: Option<PathBuf>,
    marker_set: Option<PathBuf>,
    time: Option<[f64; 2]>,
    preserve_mass_distribution: bool,
    place_markers: bool,
    lenient: bool,
}

fn plan_from_generic(a: Generic) -> Result<Plan, Fail> {
    if !(a.mass_kg.is_finite() && a.mass_kg > 0.0) {
        return Err(Fail::Msg(format!("mass_kg {}: expected a positive mass in kg", a.mass_kg)));
    }
    let time = a.time.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
    let origin = if a.time.is_some() { "time_range".to_string() } else { String::new() };
    let (measurements, auto) = match &a.measurements {
        Some(f) => (sinew_io::scale_setup::read_measurement_set(f)?.iter().map(measurement).collect(), false),
        None => (Vec::new(), true),
    };
    let scaler = ModelScalerOptions {
        scaling_order: vec![ScalingStep::Measurements],
        measurements,
        manual_scales: Vec::new(),
        time_range_s: time,
        time_range_origin: origin.clone(),
        scale: ScaleModelOptions { preserve_mass_distribution: a.preserve_mass_distribution, subject_mass_kg: Some(a.mass_kg) },
        measurement: MeasurementOptions { lenient: a.lenient },
    };
    let placer = a.place_markers.then(|| MarkerPlacerOptions { time_range_s: time, time_range_origin: origin, ..Default::default() });
    Ok(Plan {
        label: a.model.display().to_string(),
        model_file: a.model,
        marker_set_file: a.marker_set,
        options: ScaleToolOptions { model_name: None, scaler: Some(scaler), placer },
        scaler_trial: Some(a.static_trial.clone()),
        placer_trial: a.place_markers.then_some(a.static_trial),
        max_marker_movement: -1.0,
        auto_measurements: auto,
        ..Default::default()
    })
}

/// The marker placer's coordinate tasks: `from_file` targets are the
/// interpolating quintic splines of the coordinate file, as `sinew scale`.
fn coordinate_tasks(model: &Model, plan: &Plan) -> Result<Vec<CoordinateTask>, Fail> {
    let needs_file = plan.placer_coordinate_tasks.iter().any(|(t, _)| t.apply && t.value_type == IkValueType::FromFile);
    let motion = match (&plan.placer_coordinate_file, needs_file) {
        (Some(f), true) => Some((sinew_io::motion::motion_from_table(model, &sinew_io::storage::read(f)?, f)?, f.clone())),
        (None, true) => return Err(Fail::Msg("a marker placer coordinate task takes its value from_file, but no <coordinate_file> is given".into())),
        _ => None,
    };
    let mut out = Vec::new();
    for (t, origin) in &plan.placer_coordinate_tasks {
        let Some(k) = model.coordinate_index(&t.name) else {
            return Err(Fail::Msg(format!("{origin}: IKCoordinateTask '{}' names a coordinate the model does not have", t.name)));
        };
        let target = match t.value_type {
            IkValueType::DefaultValue => CoordinateTarget::DefaultValue,
            IkValueType::ManualValue => CoordinateTarget::Value(t.value),
            IkValueType::FromFile if !t.apply => CoordinateTarget::DefaultValue,
            IkValueType::FromFile => {
                let (m, f) = motion.as_ref().expect("read above when a task needs it");
                if m.missing.contains(&t.name) {
                    return Err(Fail::Msg(format!("{}: no column for coordinate '{}' (IKCoordinateTask from_file)", f.display(), t.name)));
                }
                let y: Vec<f64> = m.q.iter().map(|row| row[k]).collect();
                let spline = NaturalSplineSet::fit(3, &m.time_s, &[y.as_slice()]).map_err(|e| Fail::Msg(format!("{}: column {}: {e}", f.display(), t.name)))?;
                CoordinateTarget::Function(Function::Gcv(Box::new(spline)))
            }
        };
        out.push(CoordinateTask { name: t.name.clone(), apply: t.apply, weight: t.weight, target });
    }
    Ok(out)
}

/// What a run made: the tool's output and the rendered files.
struct Done {
    out: ScaleToolOutput,
    notes: Vec<String>,
    files: Vec<(PathBuf, Vec<u8>)>,
}

fn frames(t: &MarkerTable) -> Result<MarkerFrames<'_>, Fail> {
    Ok(MarkerFrames::new(&t.marker_names, &t.times_s, &t.positions_m)?)
}

fn run_plan(mut plan: Plan, render: bool) -> Result<Done, Fail> {
    let source = SourceDocument::read(&plan.model_file)?;
    let marker_set: Vec<MarkerSpec> = match &plan.marker_set_file {
        Some(f) => sinew_io::scale_setup::read_marker_set(f)?
            .into_iter()
            .map(|m| MarkerSpec { name: m.name, body: m.body, location_m: m.location_m, fixed: m.fixed, origin: m.origin })
            .collect(),
        None => Vec::new(),
    };
    let scaler_table = plan.scaler_trial.as_deref().map(sinew_io::markers::read_any).transpose()?;
    let placer_own = match (&plan.placer_trial, &plan.scaler_trial) {
        (Some(p), Some(s)) if p == s => None,
        (p, _) => p.as_deref().map(sinew_io::markers::read_any).transpose()?,
    };
    let placer_table = placer_own.as_ref().or(if plan.placer_trial.is_some() { scaler_table.as_ref() } else { None });
    let generic = &source.model;
    let with_markers = sinew_scale::update_marker_set(generic, &marker_set)?;
    let mut notes = Vec::new();
    if plan.auto_measurements {
        let names = scaler_table.as_ref().map(|t| t.marker_names.clone()).unwrap_or_default();
        let (m, n) = sinew_scale::auto_measurements(&with_markers, &names, 0.02)?;
        if m.is_empty() {
            return Err(Fail::Msg(format!("{}: no body carries two markers of the static trial: no automatic measurement possible; give measurements", plan.label)));
        }
        notes.extend(n);
        if let Some(s) = plan.options.scaler.as_mut() {
            s.measurements = m;
        }
    }
    let tasks = coordinate_tasks(&with_markers, &plan)?;
    if let (Some(p), Some(t)) = (plan.options.placer.as_mut(), placer_table) {
        p.coordinate_tasks = tasks;
        if plan.max_marker_movement > 0.0 {
            p.max_marker_movement_m = Some(t.header.units.to_metres(plan.max_marker_movement));
        }
    }
    let input = ScaleToolInput {
        generic,
        marker_set: &marker_set,
        scaler_trial: scaler_table.as_ref().map(frames).transpose()?,
        placer_trial: placer_table.map(frames).transpose()?,
    };
    let out = sinew_scale::tool::run(input, &plan.options)?;
    let files = if render { render_files(&plan, &source, &out)? } else { Vec::new() };
    Ok(Done { out, notes, files })
}

/// Every output file's path and bytes, as `sinew scale` writes them.
fn render_files(plan: &Plan, source: &SourceDocument, out: &ScaleToolOutput) -> Result<Vec<(PathBuf, Vec<u8>)>, Fail> {
    let scale = out.scaled.as_ref().map(|(f, _)| f.scale_set.factors.as_slice());
    let text = |m: &Model| -> Result<Vec<u8>, Fail> {
        Ok(sinew_io::osim_write::to_osim(m, Some(source), &WriteOptions { geometry_scale: scale })?.text.into_bytes())
    };
    let mut files = Vec::new();
    if let (Some(p), Some((_, s))) = (&plan.out_scaled, &out.scaled) {
        files.push((p.clone(), text(&s.model)?));
    }
    if let (Some(p), Some((f, _))) = (&plan.out_scale_file, &out.scaled) {
        let scales: Vec<(String, Vector3<f64>)> = f.scale_set.bodies.iter().cloned().zip(f.scale_set.factors.iter().copied()).collect();
        files.push((p.clone(), sinew_io::scale_setup::scale_set_text(&scales).into_bytes()));
    }
    if let Some(placed) = &out.placed {
        if let Some(p) = &plan.out_placed {
            files.push((p.clone(), text(&placed.model)?));
        }
        if let Some(p) = &plan.out_motion {
            files.push((p.clone(), static_pose_text(&placed.model, placed.time_s, &placed.q).into_bytes()));
        }
        if let Some(p) = &plan.out_marker_file {
            let m = &placed.model;
            let markers: Vec<_> = m.markers.iter().map(|k| (k.name.clone(), m.bodies[k.body].name.clone(), k.location_m, k.fixed)).collect();
            files.push((p.clone(), sinew_io::scale_setup::marker_set_text("markerset", &markers).into_bytes()));
        }
    } else if plan.out_scaled.is_none()
        && let (Some(p), Some((_, s))) = (&plan.out_placed, &out.scaled)
    {
        files.push((p.clone(), text(&s.model)?));
    }
    Ok(files)
}

/// The static pose as OpenSim's MarkerPlacer writes it (one row of
/// coordinate values and zero speeds, then each Thelen or Millard muscle's
/// default activation and fibre length), as `sinew scale`.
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

/// Never write over an input of the run.
fn check_outputs(plan: &Plan, files: &[(PathBuf, Vec<u8>)]) -> Result<(), Fail> {
    let inputs = [Some(&plan.model_file), plan.marker_set_file.as_ref(), plan.scaler_trial.as_ref(), plan.placer_trial.as_ref(), plan.placer_coordinate_file.as_ref()];
    for (path, _) in files {
        for i in inputs.iter().flatten() {
            if let (Ok(a), Ok(b)) = (std::fs::canonicalize(path), std::fs::canonicalize(i))
                && a == b
            {
                return Err(Fail::Msg(format!("{}: refusing to write an output over an input", path.display())));
            }
        }
    }
    Ok(())
}

/// Scale a model (see `sinew.scale`). Returns a dict: `model` (the final
/// model: markers placed, else scaled), `scaled` (before marker placement),
/// `factors` [(body, [sx, sy, sz])], `measurements` [(name, factor or None,
/// bodies)], `static_pose` (q, rad/m) and `static_time_s`, `marker_errors_m`
/// [(marker, m)], `warnings`, `notes` and `written` (the files written).
#[pyfunction]
#[pyo3(signature = (setup=None, model=None, static_trial=None, mass_kg=None, measurements=None, marker_set=None, time_range=None, preserve_mass_distribution=true, place_markers=true, lenient=false, write=false, out=None))]
#[allow(clippy::too_many_arguments)]
pub fn scale<'py>(
    py: Python<'py>,
    setup: Option<PathBuf>,
    model: Option<PathBuf>,
    static_trial: Option<PathBuf>,
    mass_kg: Option<f64>,
    measurements: Option<PathBuf>,
    marker_set: Option<PathBuf>,
    time_range: Option<(f64, f64)>,
    preserve_mass_distribution: bool,
    place_markers: bool,
    lenient: bool,
    write: bool,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let time = time_range.map(|(a, b)| [a, b]);
    let r = py.detach(|| -> Result<(Done, Vec<PathBuf>), Fail> {
        let mut plan = match (setup, model) {
            (Some(s), None) => plan_from_setup(sinew_io::scale_setup::read(&s)?, mass_kg, time, lenient)?,
            (None, Some(m)) => {
                let st = static_trial.ok_or_else(|| Fail::Msg("model needs static (the static trial, .trc or .c3d)".into()))?;
                let mass = mass_kg.ok_or_else(|| Fail::Msg("model needs mass_kg".into()))?;
                plan_from_generic(Generic {
                    model: m,
                    static_trial: st,
                    mass_kg: mass,
                    measurements,
                    marker_set,
                    time,
                    preserve_mass_distribution,
                    place_markers,
                    lenient,
                })?
            }
            _ => return Err(Fail::Msg("give setup (a ScaleTool setup file), or model with static and mass_kg".into())),
        };
        if !write {
            plan.out_scaled = None;
            plan.out_scale_file = None;
            plan.out_placed = None;
            plan.out_motion = None;
            plan.out_marker_file = None;
        }
        if let Some(o) = out {
            // The final model goes here: the placed one, else the scaled one.
            if plan.options.placer.is_some() {
                plan.out_placed = Some(o);
            } else {
                plan.out_scaled = Some(o);
            }
        }
        let has_outputs = plan.out_scaled.is_some() || plan.out_scale_file.is_some() || plan.out_placed.is_some() || plan.out_motion.is_some() || plan.out_marker_file.is_some();
        let done = run_plan(std::mem::take(&mut plan), has_outputs)?;
        check_outputs(&plan, &done.files)?;
        let mut written = Vec::new();
        for (p, bytes) in &done.files {
            sinew_io::write_atomic(p, bytes)?;
            written.push(p.clone());
        }
        Ok((done, written))
    });
    let (done, written) = r.map_err(|e| raise(py, e))?;
    let o = &done.out;
    let d = PyDict::new(py);
    d.set_item("model", PyModel::new(o.model().clone(), None, false))?;
    d.set_item("scaled", o.scaled.as_ref().map(|(_, s)| PyModel::new(s.model.clone(), None, false)))?;
    if let Some((f, _)) = &o.scaled {
        let factors: Vec<(String, [f64; 3])> = f.scale_set.bodies.iter().cloned().zip(f.scale_set.factors.iter().map(|v| [v.x, v.y, v.z])).collect();
        d.set_item("factors", factors)?;
        let ms: Vec<(String, Option<f64>, Vec<String>)> = f.measurements.iter().map(|m| (m.name.clone(), m.factor, m.bodies.clone())).collect();
        d.set_item("measurements", ms)?;
    } else {
        d.set_item("factors", Vec::<(String, [f64; 3])>::new())?;
        d.set_item("measurements", Vec::<(String, Option<f64>, Vec<String>)>::new())?;
    }
    match &o.placed {
        Some(p) => {
            d.set_item("static_pose", PyArray1::from_vec(py, p.q.clone()))?;
            d.set_item("static_time_s", p.time_s)?;
            d.set_item("marker_errors_m", p.marker_errors_m.clone())?;
        }
        None => {
            d.set_item("static_pose", py.None())?;
            d.set_item("static_time_s", py.None())?;
            d.set_item("marker_errors_m", Vec::<(String, f64)>::new())?;
        }
    }
    d.set_item("warnings", o.warnings())?;
    d.set_item("notes", done.notes.clone())?;
    d.set_item("written", written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>())?;
    Ok(d)
}

