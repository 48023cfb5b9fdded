//! The `scale` stage: a subject's model from a generic one and a static
//! trial, OpenSim 4.6's ScaleTool (`sinew-scale`), run once per subject
//! before the subject's trials.
//!
//! The same plan serves `sinew scale` and a study's `[[subjects]]`: a
//! [`ScalePlan`] from a ScaleTool setup ([`ScalePlan::from_setup`], paths
//! inside relative to the setup's folder, as OpenSim resolves them) or from
//! a generic model, measurement set and marker set
//! ([`ScalePlan::from_generic`]); [`ScaleInputs::load`] reads its files;
//! [`prepare`] completes the options that depend on the data (automatic
//! measurements, coordinate tasks, the largest marker movement); then
//! `sinew_scale::tool::run`; [`render`] makes every output file's bytes.
//!
//! In a study, [`run_subject`] runs it into `<output>/subjects/<subject>/`
//! (temporary folder + rename, so the folder appears only complete) with a
//! manifest of input (the setup or measurement set included) and output
//! hashes; with resume a current manifest with intact outputs skips it, and
//! a subject that fails leaves no folder. The files: `<subject>_scaled.osim` (the final
//! model: markers placed, else scaled), the scale set, the static pose and
//! the placed markers under the setup's names (`output_scale_file`,
//! `output_motion_file`, `output_marker_file`; without a setup or where it
//! says `Unassigned`: `<subject>_scaleSet_applied.xml`,
//! `<subject>_static_output.mot`, `<subject>_markers.xml`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::Vector3;
use sinew_ik::{CoordinateTarget, CoordinateTask, MarkerTask};
use sinew_io::ik_setup::{IkCoordinateTaskSpec, IkTaskSet, IkValueType};
use sinew_io::osim_write::{SourceDocument, WriteOptions};
use sinew_io::scale_setup::{MarkerPlacerSpec, MeasurementSpec, ModelScalerSpec, ScaleSetup, ScaleSpec, ScalingStepSpec};
use sinew_io::trc::MarkerTable;
use sinew_model::natural_spline::NaturalSplineSet;
use sinew_model::{Function, Model};
use sinew_scale::tool::{ScaleToolInput, ScaleToolOptions, ScaleToolOutput};
use sinew_scale::{
    BodyScale, ManualScale, MarkerFrames, MarkerPlacerOptions, MarkerSpec, Measurement, MeasurementOptions, ModelScalerOptions, ScaleModelOptions, ScalingStep,
};

use crate::PipelineError;
use crate::manifest::{FileHash, MANIFEST_FILE, Manifest, StageRecord, hash_file, outputs_intact, read_manifest};
use crate::study::SubjectJob;

/// Everything one ScaleTool run needs: inputs, options and output paths.
#[derive(Debug, Clone)]
pub struct ScalePlan {
    /// What the messages name (the setup file, or the generic model).
    pub label: String,
    pub model_file: PathBuf,
    pub marker_set_file: Option<PathBuf>,
    pub options: ScaleToolOptions,
    pub scaler_trial: Option<PathBuf>,
    pub placer_trial: Option<PathBuf>,
    pub placer_coordinate_file: Option<PathBuf>,
    /// The marker placer's coordinate tasks and where each was given.
    pub placer_coordinate_tasks: Vec<(IkCoordinateTaskSpec, String)>,
    /// `max_marker_movement` in the placer trial's units (negative: none).
    pub max_marker_movement: f64,
    /// One measurement per body from the markers on it (no measurement set).
    pub auto_measurements: bool,
    pub out_scaled: Option<PathBuf>,
    pub out_scale_file: Option<PathBuf>,
    pub out_placed: Option<PathBuf>,
    pub out_motion: Option<PathBuf>,
    pub out_marker_file: Option<PathBuf>,
}

/// A generic model scaled without a setup (`sinew scale --model …`, a
/// subject's `generic_model`).
#[derive(Debug, Clone, Default)]
pub struct GenericScale {
    pub model: PathBuf,
    pub static_trial: PathBuf,
    pub mass_kg: f64,
    /// A MeasurementSet file (or a ScaleTool setup holding one); `None`:
    /// automatic measurements.
    pub measurements: Option<PathBuf>,
    pub marker_set: Option<PathBuf>,
    pub time: Option<[f64; 2]>,
    /// What the time range's messages name (e.g. `--time`).
    pub time_origin: String,
    /// Scale masses with volume first (`preserve_mass_distribution` false).
    pub scale_mass_distribution: bool,
    pub place_markers: bool,
    pub lenient: bool,
}

fn input_err(file: &Path, msg: String) -> PipelineError {
    PipelineError::Input { file: file.to_path_buf(), msg }
}

/// An error at an element of a setup: `origin` already names the file and
/// the element (with its line).
fn at_origin(origin: &str, msg: String) -> PipelineError {
    PipelineError::Input { file: PathBuf::from(origin), msg }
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

impl ScalePlan {
    /// The plan of a ScaleTool setup. `mass_kg` overrides the setup's mass,
    /// `time` (with `time_origin` for messages) both steps' time ranges,
    /// `static_trial` both steps' `marker_file`s; `lenient` does as OpenSim
    /// where a measurement marker is missing or a body unknown.
    pub fn from_setup(
        s: &ScaleSetup,
        mass_kg: Option<f64>,
        time: Option<([f64; 2], &str)>,
        static_trial: Option<&Path>,
        lenient: bool,
    ) -> Result<Self, PipelineError> {
        let setup = s.path.display().to_string();
        let Some(g) = &s.generic_model_maker else {
            return Err(input_err(&s.path, "no <GenericModelMaker>: the setup names no model to scale (OpenSim stops here too)".into()));
        };
        let Some(model_file) = g.model_file.clone() else { return Err(at_origin(&g.origin, "no <model_file>".into())) };
        let mass_kg = mass_kg.or(s.mass_kg);
        let scaler = s.model_scaler.as_ref().filter(|m| m.apply);
        let placer = s.marker_placer.as_ref().filter(|m| m.apply);
        let scaler_trial = static_trial.map(Path::to_path_buf).or_else(|| scaler.and_then(|m| m.marker_file.clone()));
        let placer_trial = static_trial.map(Path::to_path_buf).or_else(|| placer.and_then(|p| p.marker_file.clone()));
        if let Some(m) = scaler {
            let uses = m.scaling_order.contains(&ScalingStepSpec::Measurements) && m.measurements.iter().any(|x| x.apply);
            if uses && scaler_trial.is_none() {
                return Err(at_origin(&m.origin, "measurements are used but no <marker_file> (static trial) is given".into()));
            }
        }
        if let Some(p) = placer
            && placer_trial.is_none()
        {
            return Err(at_origin(&p.origin, "the marker placer applies but no <marker_file> (static trial) is given".into()));
        }
        let mut options = ScaleToolOptions {
            model_name: Some(s.name.clone()).filter(|n| !n.is_empty()),
            scaler: scaler.map(|m| scaler_options(m, mass_kg, lenient)),
            placer: placer.map(placer_options),
        };
        if let Some((t, origin)) = time {
            if let Some(o) = options.scaler.as_mut() {
                o.time_range_s = t;
                o.time_range_origin = origin.into();
            }
            if let Some(o) = options.placer.as_mut() {
                o.time_range_s = t;
                o.time_range_origin = origin.into();
            }
        }
        Ok(Self {
            label: setup,
            model_file,
            marker_set_file: g.marker_set_file.clone(),
            options,
            scaler_trial: scaler.and(scaler_trial),
            placer_trial: placer.and(placer_trial),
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

    /// The plan without a setup (module docs of `sinew scale`): the given
    /// measurement set or automatic ones, the mass distribution preserved
    /// unless asked otherwise, every marker at weight 1 in the placer. No
    /// output is named; the caller sets them.
    pub fn from_generic(g: &GenericScale) -> Result<Self, PipelineError> {
        if !(g.mass_kg.is_finite() && g.mass_kg > 0.0) {
            return Err(input_err(&g.model, format!("subject mass {} kg: expected a positive mass in kg", g.mass_kg)));
        }
        let time = g.time.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        let (measurements, auto) = match &g.measurements {
            Some(f) => (sinew_io::scale_setup::read_measurement_set(f)?.iter().map(measurement).collect(), false),
            None => (Vec::new(), true),
        };
        let origin = if g.time.is_some() { g.time_origin.clone() } else { String::new() };
        let scaler = ModelScalerOptions {
            scaling_order: vec![ScalingStep::Measurements],
            measurements,
            manual_scales: Vec::new(),
            time_range_s: time,
            time_range_origin: origin.clone(),
            scale: ScaleModelOptions { preserve_mass_distribution: !g.scale_mass_distribution, subject_mass_kg: Some(g.mass_kg) },
            measurement: MeasurementOptions { lenient: g.lenient },
        };
        let placer = g.place_markers.then(|| MarkerPlacerOptions { time_range_s: time, time_range_origin: origin, ..Default::default() });
        Ok(Self {
            label: g.model.display().to_string(),
            model_file: g.model.clone(),
            marker_set_file: g.marker_set.clone(),
            options: ScaleToolOptions { model_name: None, scaler: Some(scaler), placer },
            scaler_trial: Some(g.static_trial.clone()),
            placer_trial: g.place_markers.then(|| g.static_trial.clone()),
            placer_coordinate_file: None,
            placer_coordinate_tasks: Vec::new(),
            max_marker_movement: -1.0,
            auto_measurements: auto,
            out_scaled: None,
            out_scale_file: None,
            out_placed: None,
            out_motion: None,
            out_marker_file: None,
        })
    }

    /// Every input file (for hashing), in a fixed order, without repeats.
    pub fn inputs(&self) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = Vec::new();
        for p in [
            Some(&self.model_file),
            self.marker_set_file.as_ref(),
            self.scaler_trial.as_ref(),
            self.placer_trial.as_ref(),
            self.placer_coordinate_file.as_ref(),
        ]
        .into_iter()
        .flatten()
        {
            if !v.contains(p) {
                v.push(p.clone());
            }
        }
        v
    }

    /// Every output path the plan names.
    pub fn outputs(&self) -> Vec<&Path> {
        [&self.out_scaled, &self.out_scale_file, &self.out_placed, &self.out_motion, &self.out_marker_file]
            .into_iter()
            .flatten()
            .map(PathBuf::as_path)
            .collect()
    }
}

/// The loaded inputs of a plan.
pub struct ScaleInputs {
    pub source: SourceDocument,
    pub marker_set: Vec<MarkerSpec>,
    pub scaler_trial: Option<MarkerTable>,
    /// The placer's trial when it is another file than the scaler's.
    placer_trial_own: Option<MarkerTable>,
    placer_is_scaler: bool,
}

impl ScaleInputs {
    /// Read the model, marker set and trials (each file in its own thread).
    pub fn load(plan: &ScalePlan) -> Result<Self, PipelineError> {
        let marker_set = |f: &Path| -> Result<Vec<MarkerSpec>, PipelineError> {
            Ok(sinew_io::scale_setup::read_marker_set(f)?
                .into_iter()
                .map(|m| MarkerSpec { name: m.name, body: m.body, location_m: m.location_m, fixed: m.fixed, origin: m.origin })
                .collect())
        };
        let read_trial = |p: &Path| -> Result<MarkerTable, PipelineError> { Ok(sinew_io::markers::read_any(p)?) };
        let placer_is_scaler = matches!((&plan.placer_trial, &plan.scaler_trial), (Some(p), Some(s)) if p == s);
        let placer_path = if placer_is_scaler { None } else { plan.placer_trial.clone() };
        std::thread::scope(|sc| {
            let source = sc.spawn(|| {
                SourceDocument::read(&plan.model_file)
                    .map_err(|e| PipelineError::from(e).context(format!("loading the generic model {}", plan.model_file.display())))
            });
            let ms = sc.spawn(|| plan.marker_set_file.as_deref().map(marker_set).transpose());
            let st = sc.spawn(|| plan.scaler_trial.as_deref().map(read_trial).transpose());
            let pt = placer_path.as_deref().map(read_trial).transpose();
            let join = |_| PipelineError::MissingInput("a reader thread panicked".into());
            Ok(Self {
                source: source.join().map_err(join)??,
                marker_set: ms.join().map_err(join)??.unwrap_or_default(),
                scaler_trial: st.join().map_err(join)??,
                placer_trial_own: pt?,
                placer_is_scaler,
            })
        })
    }

    /// The marker placer's trial.
    pub fn placer_trial(&self, plan: &ScalePlan) -> Option<&MarkerTable> {
        if plan.placer_trial.is_none() {
            None
        } else if self.placer_is_scaler {
            self.scaler_trial.as_ref()
        } else {
            self.placer_trial_own.as_ref()
        }
    }

    /// The tool's input, borrowing these data.
    pub fn tool_input<'a>(&'a self, plan: &ScalePlan) -> Result<ScaleToolInput<'a>, PipelineError> {
        let frames = |t: &'a MarkerTable| MarkerFrames::new(&t.marker_names, &t.times_s, &t.positions_m);
        Ok(ScaleToolInput {
            generic: &self.source.model,
            marker_set: &self.marker_set,
            scaler_trial: self.scaler_trial.as_ref().map(frames).transpose()?,
            placer_trial: self.placer_trial(plan).map(frames).transpose()?,
        })
    }
}

/// Complete the options that depend on the data: automatic measurements
/// (without a measurement set), the placer's coordinate tasks and its
/// largest marker movement in metres. Returns the generic model with the
/// marker set (for the checks) and notes.
pub fn prepare(plan: &mut ScalePlan, inputs: &ScaleInputs) -> Result<(Model, Vec<String>), PipelineError> {
    let with_markers = sinew_scale::update_marker_set(&inputs.source.model, &inputs.marker_set)?;
    let mut notes = Vec::new();
    if plan.auto_measurements {
        let names = inputs.scaler_trial.as_ref().map(|t| t.marker_names.clone()).unwrap_or_default();
        let (m, n) = sinew_scale::auto_measurements(&with_markers, &names, 0.02)?;
        if m.is_empty() {
            return Err(input_err(
                Path::new(&plan.label),
                "no body carries two markers of the static trial: no automatic measurement possible; give a measurement set".into(),
            ));
        }
        notes.extend(n);
        if let Some(s) = plan.options.scaler.as_mut() {
            s.measurements = m;
        }
    }
    let tasks = coordinate_tasks(&with_markers, plan)?;
    let units = inputs.placer_trial(plan).map(|t| t.header.units);
    if let (Some(p), Some(units)) = (plan.options.placer.as_mut(), units) {
        p.coordinate_tasks = tasks;
        if plan.max_marker_movement > 0.0 {
            p.max_marker_movement_m = Some(units.to_metres(plan.max_marker_movement));
        }
    }
    Ok((with_markers, notes))
}

/// Coordinate tasks of the marker placer: `from_file` targets are the
/// interpolating quintic splines OpenSim's `GCVSplineSet(5, …)` builds.
fn coordinate_tasks(model: &Model, plan: &ScalePlan) -> Result<Vec<CoordinateTask>, PipelineError> {
    let needs_file = plan.placer_coordinate_tasks.iter().any(|(t, _)| t.apply && t.value_type == IkValueType::FromFile);
    let motion = match (&plan.placer_coordinate_file, needs_file) {
        (Some(f), true) => {
            let table = sinew_io::storage::read(f)?;
            Some((sinew_io::motion::motion_from_table(model, &table, f)?, f.clone()))
        }
        (None, true) => {
            return Err(input_err(
                Path::new(&plan.label),
                "a marker placer coordinate task takes its value from_file, but no <coordinate_file> is given".into(),
            ));
        }
        _ => None,
    };
    let mut out = Vec::new();
    for (t, origin) in &plan.placer_coordinate_tasks {
        let Some(k) = model.coordinate_index(&t.name) else {
            return Err(at_origin(origin, format!("IKCoordinateTask '{}' names a coordinate the model does not have", t.name)));
        };
        let target = match (t.value_type, &motion) {
            (IkValueType::DefaultValue, _) => CoordinateTarget::DefaultValue,
            (IkValueType::ManualValue, _) => CoordinateTarget::Value(t.value),
            (IkValueType::FromFile, _) if !t.apply => CoordinateTarget::DefaultValue,
            (IkValueType::FromFile, Some((m, f))) => {
                if m.missing.contains(&t.name) {
                    return Err(input_err(f, format!("no column for coordinate '{}' (IKCoordinateTask from_file)", t.name)));
                }
                let y: Vec<f64> = m.q.iter().map(|row| row[k]).collect();
                let spline = NaturalSplineSet::fit(3, &m.time_s, &[y.as_slice()]).map_err(|e| input_err(f, format!("column {}: {e}", t.name)))?;
                CoordinateTarget::Function(Function::Gcv(Box::new(spline)))
            }
            (IkValueType::FromFile, None) => CoordinateTarget::DefaultValue,
        };
        out.push(CoordinateTask { name: t.name.clone(), apply: t.apply, weight: t.weight, target });
    }
    Ok(out)
}

/// Every output file's path and bytes, and the writer's notes.
pub fn render(plan: &ScalePlan, inputs: &ScaleInputs, out: &ScaleToolOutput) -> Result<(Vec<(PathBuf, Vec<u8>)>, Vec<String>), PipelineError> {
    let mut files = Vec::new();
    let notes = std::sync::Mutex::new(Vec::new());
    let model_text = |m: &Model, scale: Option<&[Vector3<f64>]>| -> Result<Vec<u8>, PipelineError> {
        let w = sinew_io::osim_write::to_osim(m, Some(&inputs.source), &WriteOptions { geometry_scale: scale })?;
        if let Ok(mut n) = notes.lock() {
            n.extend(w.notes.iter().skip(1).cloned());
        }
        Ok(w.text.into_bytes())
    };
    let scale = out.scaled.as_ref().map(|(f, _)| f.scale_set.factors.as_slice());
    // The placed model's text is made in a second thread.
    let placed_text = std::thread::scope(|sc| -> Result<Option<Vec<u8>>, PipelineError> {
        let h = match (&out.placed, &plan.out_placed) {
            (Some(placed), Some(_)) => Some(sc.spawn(|| model_text(&placed.model, scale))),
            _ => None,
        };
        if let (Some(p), Some((_, s))) = (&plan.out_scaled, &out.scaled) {
            files.push((p.clone(), model_text(&s.model, scale)?));
        }
        h.map(|h| h.join().map_err(|_| PipelineError::MissingInput("the model writer thread panicked".into()))?).transpose()
    })?;
    if let (Some(p), Some((f, _))) = (&plan.out_scale_file, &out.scaled) {
        files.push((p.clone(), sinew_io::scale_setup::scale_set_text(&scale_pairs(f)).into_bytes()));
    }
    if let Some(placed) = &out.placed {
        if let (Some(p), Some(text)) = (&plan.out_placed, placed_text) {
            files.push((p.clone(), text));
        }
        if let Some(p) = &plan.out_motion {
            files.push((p.clone(), static_pose_text(&placed.model, placed.time_s, &placed.q).into_bytes()));
        }
        if let Some(p) = &plan.out_marker_file {
            let m = &placed.model;
            let markers: Vec<_> = m.markers().iter().map(|k| (k.name.clone(), m.bodies()[k.body].name.clone(), k.location_m, k.fixed)).collect();
            files.push((p.clone(), sinew_io::scale_setup::marker_set_text("markerset", &markers).into_bytes()));
        }
    } else if plan.out_scaled.is_none()
        && let (Some(p), Some((_, s))) = (&plan.out_placed, &out.scaled)
    {
        files.push((p.clone(), model_text(&s.model, scale)?));
    }
    Ok((files, notes.into_inner().unwrap_or_default()))
}

fn scale_pairs(f: &sinew_scale::ScaleFactors) -> Vec<(String, Vector3<f64>)> {
    f.scale_set.bodies.iter().cloned().zip(f.scale_set.factors.iter().copied()).collect()
}

/// The static pose as OpenSim's MarkerPlacer writes it: one row of states
/// (`/jointset/<joint>/<coordinate>/value` and `/speed`, radians and m,
/// speeds 0), then the activation and fibre length of each Thelen or
/// Millard muscle at its defaults.
pub fn static_pose_text(m: &Model, time_s: f64, q: &[f64]) -> String {
    let mut labels = Vec::new();
    let mut row = Vec::new();
    for (k, c) in m.coordinates().iter().enumerate() {
        let j = &m.joints()[c.joint].name;
        labels.push(format!("/jointset/{j}/{}/value", c.name));
        row.push(q[k]);
        labels.push(format!("/jointset/{j}/{}/speed", c.name));
        row.push(0.0);
    }
    for f in m.forces() {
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

// ---- the study stage ------------------------------------------------------

/// The folder of a subject's scale stage.
pub fn subject_dir(output_root: &Path, subject: &str) -> PathBuf {
    output_root.join("subjects").join(subject)
}

/// The scaled model a subject's trials use.
pub fn scaled_model_path(output_root: &Path, subject: &str) -> PathBuf {
    subject_dir(output_root, subject).join(format!("{subject}_scaled.osim"))
}

/// The plan of a study subject, its outputs in `dir` (file names only).
pub fn subject_plan(s: &SubjectJob, dir: &Path) -> Result<ScalePlan, PipelineError> {
    let time = s.time.map(|t| (t, "[[subjects]] time"));
    let mut plan = match (&s.scale_setup, &s.generic_model) {
        (Some(f), None) => {
            let setup = sinew_io::scale_setup::read(f)?;
            ScalePlan::from_setup(&setup, s.mass_kg, time, s.static_trial.as_deref(), s.lenient)?
        }
        (None, Some(m)) => {
            let static_trial = s
                .static_trial
                .clone()
                .ok_or_else(|| PipelineError::Study { file: s.study_file.clone(), msg: format!("subject '{}': generic_model needs static_trial", s.name) })?;
            let mass_kg = s
                .mass_kg
                .ok_or_else(|| PipelineError::Study { file: s.study_file.clone(), msg: format!("subject '{}': generic_model needs mass_kg", s.name) })?;
            ScalePlan::from_generic(&GenericScale {
                model: m.clone(),
                static_trial,
                mass_kg,
                measurements: s.measurements.clone(),
                marker_set: s.marker_set.clone(),
                time: s.time,
                time_origin: "[[subjects]] time".into(),
                scale_mass_distribution: false,
                place_markers: s.marker_placer,
                lenient: s.lenient,
            })?
        }
        _ => {
            return Err(PipelineError::Study {
                file: s.study_file.clone(),
                msg: format!("subject '{}': give exactly one of scale_setup and generic_model", s.name),
            });
        }
    };
    let name = &s.name;
    let file = |p: &Option<PathBuf>, default: String| -> PathBuf {
        let n = p.as_ref().and_then(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()).filter(|n| n != &format!("{name}_scaled.osim"));
        dir.join(n.unwrap_or(default))
    };
    let placed = plan.options.placer.is_some();
    plan.out_scale_file = plan.options.scaler.as_ref().map(|_| file(&plan.out_scale_file, format!("{name}_scaleSet_applied.xml")));
    plan.out_motion = placed.then(|| file(&plan.out_motion, format!("{name}_static_output.mot")));
    plan.out_marker_file = placed.then(|| file(&plan.out_marker_file, format!("{name}_markers.xml")));
    // The final model (placed, else scaled) as <subject>_scaled.osim.
    plan.out_placed = Some(dir.join(format!("{name}_scaled.osim")));
    plan.out_scaled = None;
    Ok(plan)
}

/// What a subject's scale stage gives its trials and the summary.
#[derive(Debug, Clone)]
pub enum SubjectOutcome {
    Done(Box<Manifest>),
    /// Skipped by resume: the manifest is current and the outputs intact.
    Skipped(Box<Manifest>),
    Failed(String),
}

impl SubjectOutcome {
    pub fn manifest(&self) -> Option<&Manifest> {
        match self {
            Self::Done(m) | Self::Skipped(m) => Some(m),
            Self::Failed(_) => None,
        }
    }
}

/// The subject's settings as JSON and their hash (the scale options of the
/// study, with every path resolved).
fn settings(s: &SubjectJob) -> (serde_json::Value, String) {
    use sha2::Digest;
    let v = serde_json::to_value(s).unwrap_or(serde_json::Value::Null);
    let text = serde_json::to_string(&v).unwrap_or_default();
    (v, sha2::Sha256::digest(text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect())
}

/// Numbers for the summary of the subject's trials: each measurement's
/// factor (`scale_factor_<measurement>`), the static-pose marker error
/// (`scale_marker_rms_mm`, `scale_marker_max_mm`) and the model mass.
fn summary_of(out: &ScaleToolOutput) -> BTreeMap<String, f64> {
    let mut s = BTreeMap::new();
    if let Some((f, m)) = &out.scaled {
        for r in &f.measurements {
            if let Some(x) = r.factor {
                s.insert(format!("scale_factor_{}", r.name.replace(' ', "_")), x);
            }
        }
        s.insert("scale_model_mass_kg".into(), m.model.total_mass_kg());
    }
    if let Some(p) = &out.placed {
        s.insert("scale_marker_rms_mm".into(), p.report.rms_error_m * 1e3);
        s.insert("scale_marker_max_mm".into(), p.report.max_error_m * 1e3);
    }
    s
}

/// A one-line account of a subject's manifest for progress output: the
/// model mass, the factor range and the static-pose marker error.
pub fn describe(m: &Manifest) -> String {
    let mut parts = Vec::new();
    if let Some(x) = m.summary.get("scale_model_mass_kg") {
        parts.push(format!("model mass {x:.2} kg"));
    }
    let factors: Vec<f64> = m.summary.iter().filter(|(k, _)| k.starts_with("scale_factor_")).map(|(_, v)| *v).collect();
    if !factors.is_empty() {
        let lo = factors.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = factors.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        parts.push(format!("{} measurement factor(s) {lo:.4}–{hi:.4}", factors.len()));
    }
    if let (Some(r), Some(x)) = (m.summary.get("scale_marker_rms_mm"), m.summary.get("scale_marker_max_mm")) {
        parts.push(format!("static-pose marker error RMS {r:.1} mm, max {x:.1} mm"));
    }
    if parts.is_empty() { String::new() } else { format!(" ({})", parts.join("; ")) }
}

/// Every file a subject's scaling reads: the setup or measurement set (their
/// contents are settings) and the plan's inputs.
fn subject_inputs(s: &SubjectJob, plan: &ScalePlan) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = s.scale_setup.iter().chain(&s.measurements).cloned().collect();
    for p in plan.inputs() {
        if !v.contains(&p) {
            v.push(p);
        }
    }
    v
}

/// Run a subject's scale stage into `<output_root>/subjects/<subject>/`
/// (module docs); with `resume`, skipped when current.
pub fn run_subject(s: &SubjectJob, output_root: &Path, resume: bool) -> SubjectOutcome {
    let dir = subject_dir(output_root, &s.name);
    let (settings, settings_sha256) = settings(s);
    let plan_inputs = subject_plan(s, &dir).map(|p| subject_inputs(s, &p));
    if resume
        && let (Some(m), Ok(inputs)) = (read_manifest(&dir), &plan_inputs)
        && m.sinew_version == env!("CARGO_PKG_VERSION")
        && m.settings_sha256 == settings_sha256
        && inputs.len() == m.inputs.len()
        && inputs.iter().zip(&m.inputs).all(|(p, h)| hash_file(p).map(|x| x.sha256 == h.sha256).unwrap_or(false))
        && outputs_intact(&m, &dir)
    {
        return SubjectOutcome::Skipped(Box::new(m));
    }
    let parent = output_root.join("subjects");
    if let Err(e) = std::fs::create_dir_all(&parent) {
        return SubjectOutcome::Failed(format!("subject '{}': cannot create {}: {e}", s.name, parent.display()));
    }
    let prefix = format!(".partial-{}-", s.name);
    if let Ok(entries) = std::fs::read_dir(&parent) {
        for e in entries.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
    let tmp = parent.join(format!("{prefix}{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    if let Err(e) = std::fs::create_dir_all(&tmp) {
        return SubjectOutcome::Failed(format!("subject '{}': cannot create {}: {e}", s.name, tmp.display()));
    }
    let t0 = Instant::now();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| scale_into(s, &tmp, settings, settings_sha256, t0)));
    let result = match result {
        Ok(r) => r.map_err(|e| format!("subject '{}': {}", s.name, e.chain_text())),
        Err(_) => Err(format!("subject '{}': internal error (panic) in the scale stage", s.name)),
    };
    match result {
        Ok(m) => {
            let _ = std::fs::remove_dir_all(&dir);
            match std::fs::rename(&tmp, &dir) {
                Ok(()) => SubjectOutcome::Done(Box::new(m)),
                Err(e) => {
                    let _ = std::fs::remove_dir_all(&tmp);
                    SubjectOutcome::Failed(format!("subject '{}': cannot move the scaled model into {}: {e}", s.name, dir.display()))
                }
            }
        }
        Err(e) => {
            // An older result is not this subject's model any more.
            let _ = std::fs::remove_dir_all(&tmp);
            let _ = std::fs::remove_dir_all(&dir);
            SubjectOutcome::Failed(e)
        }
    }
}

/// The stage's work: plan (outputs in `tmp`), load, check, scale, write,
/// manifest.
fn scale_into(s: &SubjectJob, tmp: &Path, settings: serde_json::Value, settings_sha256: String, t0: Instant) -> Result<Manifest, PipelineError> {
    let mut plan = subject_plan(s, tmp)?;
    let inputs_hashed = subject_inputs(s, &plan).iter().map(|p| hash_file(p)).collect::<Result<Vec<FileHash>, _>>()?;
    let inputs = ScaleInputs::load(&plan)?;
    let (with_markers, notes) = prepare(&mut plan, &inputs)?;
    let input = inputs.tool_input(&plan)?;
    // Every problem with the measurements at once, before scaling.
    if let Some(o) = &plan.options.scaler {
        let errors: Vec<String> = sinew_scale::checks::check_inputs(&with_markers, input.scaler_trial.as_ref(), o)
            .into_iter()
            .filter(|f| f.severity == sinew_scale::checks::Severity::Error)
            .map(|f| f.to_string())
            .collect();
        if !errors.is_empty() {
            return Err(PipelineError::Preflight { errors }.context(format!("scaling with {}", plan.label)));
        }
    }
    let out = sinew_scale::tool::run(input, &plan.options).map_err(|e| PipelineError::from(e).context(format!("scaling with {}", plan.label)))?;
    if let Some((f, _)) = &out.scaled
        && let Some((b, x)) = f.scale_set.bodies.iter().zip(&f.scale_set.factors).find(|(_, x)| !x.iter().all(|v| v.is_finite()))
    {
        return Err(PipelineError::NonFinite(format!("scale: body '{b}' has a non-finite scale factor {x:?}")));
    }
    if out.model().bodies().iter().any(|b| !b.mass_kg.is_finite()) || out.placed.as_ref().is_some_and(|p| p.q.iter().any(|v| !v.is_finite())) {
        return Err(PipelineError::NonFinite("scale: the scaled model or the static pose has a non-finite value".into()));
    }
    let mut rec = StageRecord { stage: "scale".into(), frames: 1, ..Default::default() };
    rec.warnings.extend(notes);
    rec.warnings.extend(out.warnings());
    let (files, notes) = render(&plan, &inputs, &out)?;
    rec.warnings.extend(notes);
    for (p, bytes) in &files {
        sinew_io::write_atomic(p, bytes)?;
    }
    let mut outputs = Vec::new();
    for (p, _) in &files {
        let mut h = hash_file(p)?;
        h.path = PathBuf::from(p.file_name().unwrap_or_default());
        outputs.push(h);
    }
    outputs.sort_by(|a, b| a.path.cmp(&b.path));
    let summary = summary_of(&out);
    rec.stats = summary.clone();
    rec.seconds = t0.elapsed().as_secs_f64();
    let m = Manifest {
        sinew_version: env!("CARGO_PKG_VERSION").to_string(),
        job: s.name.clone(),
        trial: s.name.clone(),
        condition: None,
        settings_sha256,
        settings,
        inputs: inputs_hashed,
        outputs,
        stages: vec![rec],
        summary,
        unsupported_dropped: Vec::new(),
        total_seconds: t0.elapsed().as_secs_f64(),
        finished_unix_s: std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0),
    };
    let text = serde_json::to_string_pretty(&m).map_err(|e| PipelineError::Output { file: tmp.join(MANIFEST_FILE), msg: e.to_string() })?;
    sinew_io::write_atomic(&tmp.join(MANIFEST_FILE), text.as_bytes())?;
    Ok(m)
}

// ---- pre-flight -------------------------------------------------------------

/// The checks on a finished tool run (`sinew_scale::checks`): implausible
/// factors, the subject mass against the body weight the walking trials'
/// ground reactions (`grf`, OpenSim `.mot`) imply, the static-pose marker
/// error, and the tool's warnings.
pub fn check_output(out: &ScaleToolOutput, grf: &[PathBuf]) -> Vec<sinew_scale::checks::Finding> {
    use sinew_scale::checks::{self, CheckLimits, Finding, Severity};
    let limits = CheckLimits::default();
    let mut findings = Vec::new();
    if let Some((f, s)) = &out.scaled {
        // (What a lenient run skipped, check_inputs reported already.)
        findings.extend(checks::check_factors(f, &limits));
        if !grf.is_empty() {
            let mass = s.model.total_mass_kg();
            let g = s.model.gravity();
            let axis = (0..3).max_by(|x, y| g[*x].abs().total_cmp(&g[*y].abs())).unwrap_or(1);
            let suffix = format!("force_v{}", ["x", "y", "z"][axis]);
            let mut trials = Vec::new();
            for f in grf {
                let t = match sinew_io::storage::read(f) {
                    Ok(t) => t,
                    Err(e) => {
                        findings.push(Finding { severity: Severity::Error, origin: String::new(), message: e.to_string() });
                        continue;
                    }
                };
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
    findings
}

/// The ground-reaction files of a subject's trials (the trial's `grf`, else
/// its ExternalLoads `<datafile>`), for the subject-mass check.
pub fn subject_grf_files(subject: &str, jobs: &[crate::study::Job]) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = Vec::new();
    for j in jobs.iter().filter(|j| j.subject.as_deref() == Some(subject)) {
        let f = j.grf.clone().or_else(|| {
            let el = j.external_loads.as_deref()?;
            sinew_io::external_loads::datafile_path(&sinew_io::external_loads::read(el).ok()?, el.parent().unwrap_or(Path::new(".")))
        });
        if let Some(f) = f
            && !v.contains(&f)
        {
            v.push(f);
        }
    }
    v
}

/// The scaling pre-flight of a study subject: the plan and its files, every
/// measurement marker, body and time range (`check_inputs`); when those
/// pass, the tool is run (it is cheap) and its factors, the subject mass
/// against the walking trials' ground reactions and the static-pose marker
/// error are checked. Nothing is written.
pub fn check_subject(s: &SubjectJob, jobs: &[crate::study::Job], output_root: &Path) -> Vec<crate::check::Finding> {
    use crate::check::{Finding, Severity};
    let file = s.scale_setup.clone().or_else(|| s.static_trial.clone()).unwrap_or_else(|| s.study_file.clone());
    let error = |msg: String| Finding { severity: Severity::Error, file: file.clone(), message: format!("subject '{}': {msg}", s.name) };
    let convert = |f: sinew_scale::checks::Finding| Finding {
        severity: match f.severity {
            sinew_scale::checks::Severity::Info => Severity::Info,
            sinew_scale::checks::Severity::Warning => Severity::Warning,
            sinew_scale::checks::Severity::Error => Severity::Error,
        },
        file: file.clone(),
        message: {
            // The origin starts with the file the finding already names.
            let lead = format!("{}: ", file.display());
            let origin = f.origin.strip_prefix(&lead).unwrap_or(&f.origin);
            format!("subject '{}': {}{}", s.name, if origin.is_empty() { String::new() } else { format!("{origin}: ") }, f.message)
        },
    };
    let mut plan = match subject_plan(s, &subject_dir(output_root, &s.name)) {
        Ok(p) => p,
        Err(e) => return vec![error(e.chain_text())],
    };
    let inputs = match ScaleInputs::load(&plan) {
        Ok(i) => i,
        Err(e) => return vec![error(e.chain_text())],
    };
    let with_markers = match prepare(&mut plan, &inputs) {
        Ok((m, _)) => m,
        Err(e) => return vec![error(e.chain_text())],
    };
    let input = match inputs.tool_input(&plan) {
        Ok(i) => i,
        Err(e) => return vec![error(e.chain_text())],
    };
    let mut out: Vec<Finding> = Vec::new();
    if let Some(o) = &plan.options.scaler {
        out.extend(sinew_scale::checks::check_inputs(&with_markers, input.scaler_trial.as_ref(), o).into_iter().map(convert));
    }
    if out.iter().any(|f| f.severity == Severity::Error) {
        out.sort_by_key(|f| std::cmp::Reverse(f.severity));
        return out;
    }
    match sinew_scale::tool::run(input, &plan.options) {
        Ok(r) => out.extend(check_output(&r, &subject_grf_files(&s.name, jobs)).into_iter().map(convert)),
        Err(e) => out.push(error(e.to_string())),
    }
    out.sort_by_key(|f| std::cmp::Reverse(f.severity));
    out
}
