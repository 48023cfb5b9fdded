//! The stages: inverse kinematics, inverse dynamics, static optimisation and
//! scaling, called as the command line calls them, the GIL released while
//! they run.

use std::path::{Path, PathBuf};

use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinew_id::external_loads::ExternalLoads;
use sinew_id::payload::{LoadedGrfEstimate, Payload};
use sinew_id::preprocess::PrepOptions;
use sinew_ik::{CoordinateTarget, CoordinateTask, IkOptions, IkProblem, MarkerTask};
use sinew_io::ik_setup::{IkTaskSet, IkValueType};
use sinew_io::storage::StorageTable;
use sinew_model::natural_spline::NaturalSplineSet;
use sinew_model::{Function, Model};

use crate::errors;
use crate::files::{marker_table, positions_array, rows_array, storage_table};
use crate::model::PyModel;

/// A coordinates or forces table handed in from Python:
/// `(name, times, labels, values, in_degrees, header)`.
type TableArgs<'py> = (String, PyReadonlyArray1<'py, f64>, Vec<String>, PyReadonlyArray2<'py, f64>, Option<bool>, Vec<String>);

fn table(t: &TableArgs<'_>) -> PyResult<StorageTable> {
    storage_table(t.0.clone(), &t.1, t.2.clone(), &t.3, t.4, t.5.clone())
}

fn range(time_range: Option<(f64, f64)>) -> PyResult<[f64; 2]> {
    match time_range {
        None => Ok([f64::NEG_INFINITY, f64::INFINITY]),
        Some((a, b)) if a <= b => Ok([a, b]),
        Some((a, b)) => Err(PyValueError::new_err(format!("time_range ({a}, {b}): start must not be after end"))),
    }
}

fn bools<'py>(py: Python<'py>, v: impl Iterator<Item = bool>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, v.collect::<Vec<bool>>()).into_any()
}

/// Errors of the IK stage's own preparation (task targets).
enum IkPrep {
    Io(sinew_io::IoError),
    Ik(sinew_ik::IkError),
    Spline { column: String, msg: String },
    NoFile(String),
}

/// The task set's tasks; `from_file` targets are the interpolating quintic
/// natural splines of the coordinate data, as `sinew ik` builds them.
fn build_tasks(model: &Model, set: &IkTaskSet, coordinates: Option<&StorageTable>) -> Result<(Vec<MarkerTask>, Vec<CoordinateTask>), IkPrep> {
    let marker_tasks = set.marker_tasks.iter().map(|t| MarkerTask { name: t.name.clone(), apply: t.apply, weight: t.weight }).collect();
    let needs = set.coordinate_tasks.iter().any(|t| t.apply && t.value_type == IkValueType::FromFile);
    let motion = match (coordinates, needs) {
        (Some(c), true) => Some(sinew_io::motion::motion_from_table(model, c, Path::new("coordinates")).map_err(IkPrep::Io)?),
        (None, true) => {
            return Err(IkPrep::NoFile("a coordinate task takes its value from_file, but no coordinates are given".into()));
        }
        _ => None,
    };
    let mut out = Vec::new();
    for t in &set.coordinate_tasks {
        let target = match t.value_type {
            IkValueType::DefaultValue => CoordinateTarget::DefaultValue,
            IkValueType::ManualValue => CoordinateTarget::Value(t.value),
            IkValueType::FromFile if !t.apply => CoordinateTarget::DefaultValue,
            IkValueType::FromFile => {
                let m = motion.as_ref().expect("read above when a task needs it");
                let k = model.coordinate_index(&t.name).ok_or_else(|| IkPrep::Ik(sinew_ik::IkError::UnknownCoordinate { task: t.name.clone() }))?;
                if m.missing.contains(&t.name) {
                    return Err(IkPrep::Ik(sinew_ik::IkError::MissingCoordinateData { task: t.name.clone() }));
                }
                let y: Vec<f64> = m.q.iter().map(|row| row[k]).collect();
                let spline = NaturalSplineSet::fit(3, &m.time_s, &[y.as_slice()]).map_err(|e| IkPrep::Spline { column: t.name.clone(), msg: e.to_string() })?;
                CoordinateTarget::Function(Function::Gcv(Box::new(spline)))
            }
        };
        out.push(CoordinateTask { name: t.name.clone(), apply: t.apply, weight: t.weight, target });
    }
    Ok((marker_tasks, out))
}

/// Inverse kinematics of marker data `(n, m, 3)` m. Returns a dict of
/// arrays; see `sinew.ik`.
#[pyfunction]
#[pyo3(signature = (model, times, labels, values, tasks=None, marker_weights=None, coordinates=None, time_range=None, accuracy=None, constraint_weight=None, marker_locations=false, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn ik<'py>(
    py: Python<'py>,
    model: &PyModel,
    times: PyReadonlyArray1<'py, f64>,
    labels: Vec<String>,
    values: PyReadonlyArray3<'py, f64>,
    tasks: Option<PathBuf>,
    marker_weights: Option<Vec<(String, f64)>>,
    coordinates: Option<TableArgs<'py>>,
    time_range: Option<(f64, f64)>,
    accuracy: Option<f64>,
    constraint_weight: Option<f64>,
    marker_locations: bool,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let markers = marker_table(&times, labels, &values, 0.0)?;
    let coords = coordinates.as_ref().map(table).transpose()?;
    // The library's time inside the call: reading the task set, then the
    // tasks, problem and solve.
    let t_read = std::time::Instant::now();
    let mut set = match &tasks {
        Some(p) => py.detach(|| sinew_io::ik_setup::read_task_set(p)).map_err(|e| errors::io(py, &e))?,
        None => IkTaskSet::default(),
    };
    let read_s = t_read.elapsed().as_secs_f64();
    if let Some(w) = marker_weights {
        if tasks.is_some() {
            return Err(PyValueError::new_err("give tasks (a task-set file) or marker_weights, not both"));
        }
        set.marker_tasks = w.into_iter().map(|(name, weight)| sinew_io::ik_setup::IkMarkerTaskSpec { name, apply: true, weight }).collect();
    }
    let mut options = IkOptions::default();
    if let Some(a) = accuracy {
        options.accuracy = a;
    }
    if let Some(c) = constraint_weight {
        options.constraint_weight = c;
    }
    options.allow_unsupported = model.allow_unsupported;
    let t_range = range(time_range)?;
    let m = &model.inner;
    let r = py.detach(|| -> Result<_, IkPrep> {
        let t0 = std::time::Instant::now();
        let (mt, ct) = build_tasks(m, &set, coords.as_ref())?;
        let problem = IkProblem::new(m, &markers.marker_names, &mt, &ct, options).map_err(IkPrep::Ik)?;
        let fr = sinew_ik::frame_range(&markers.times_s, t_range[0], t_range[1]).map_err(IkPrep::Ik)?;
        let trial = sinew_ik::TrialOptions {
            record_marker_locations: marker_locations,
            threads: threads.map(|n| n.clamp(1, sinew_pipeline::batch::MAX_THREADS)),
            ..sinew_ik::TrialOptions::default()
        };
        let result = sinew_ik::solve_trial_with(m, &problem, &markers.times_s, &markers.positions_m, fr, &trial).map_err(IkPrep::Ik)?;
        Ok((problem, result, read_s + t0.elapsed().as_secs_f64()))
    });
    let (problem, result, solve_s) = r.map_err(|e| match e {
        IkPrep::Io(e) => errors::io(py, &e),
        IkPrep::Ik(e) => errors::ik(py, &e),
        IkPrep::Spline { column, msg } => errors::ik_message(py, format!("coordinates column {column}: {msg}")),
        IkPrep::NoFile(msg) => errors::ik_message(py, msg),
    })?;
    let d = PyDict::new(py);
    let reps = &result.reports;
    d.set_item("solve_s", solve_s)?;
    d.set_item("times", PyArray1::from_vec(py, result.times_s.clone()))?;
    d.set_item("q", rows_array(py, &result.q, m.nq())?)?;
    d.set_item("total_squared_error", PyArray1::from_vec(py, reps.iter().map(|r| r.total_squared_error_m2).collect()))?;
    d.set_item("marker_error_rms", PyArray1::from_vec(py, reps.iter().map(|r| r.rms_error_m).collect()))?;
    d.set_item("marker_error_max", PyArray1::from_vec(py, reps.iter().map(|r| r.max_error_m).collect()))?;
    d.set_item("worst_marker", reps.iter().map(|r| r.worst_marker.map(|i| problem.markers[i].name.clone())).collect::<Vec<_>>())?;
    d.set_item("iterations", PyArray1::from_vec(py, reps.iter().map(|r| r.iterations as i64).collect()))?;
    d.set_item("converged", bools(py, reps.iter().map(|r| r.converged)))?;
    d.set_item("underdetermined", bools(py, reps.iter().map(|r| r.underdetermined)))?;
    d.set_item("no_data", bools(py, reps.iter().map(|r| r.no_data)))?;
    d.set_item("cold_start", bools(py, reps.iter().map(|r| r.cold_start)))?;
    d.set_item("markers_observed", PyArray1::from_vec(py, reps.iter().map(|r| r.n_markers_observed as i64).collect()))?;
    d.set_item("objective", PyArray1::from_vec(py, reps.iter().map(|r| r.objective).collect()))?;
    d.set_item("constraint_violation_m", PyArray1::from_vec(py, reps.iter().map(|r| r.constraint_violation_m).collect()))?;
    d.set_item("marker_names", problem.markers.iter().map(|mk| mk.name.clone()).collect::<Vec<_>>())?;
    d.set_item("warnings", problem.warnings.clone())?;
    if marker_locations {
        d.set_item("marker_locations", positions_array(py, &result.marker_locations_m, problem.markers.len())?)?;
    }
    Ok(d)
}

/// External loads from an ExternalLoads XML (its data file found beside it,
/// or at `data` when given) for `model`.
fn external_loads(py: Python<'_>, model: &Model, path: &Path) -> PyResult<ExternalLoads> {
    let r = py.detach(|| -> Result<ExternalLoads, sinew_pipeline::PipelineError> {
        let spec = sinew_io::external_loads::read(path)?;
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let table = sinew_io::external_loads::read_data(&spec, dir)?;
        Ok(ExternalLoads::new(model, &spec, &table)?)
    });
    r.map_err(|e| errors::pipeline(py, &e))
}

/// Inverse dynamics of a coordinates table. Returns a dict of arrays; see
/// `sinew.inverse_dynamics`.
#[pyfunction]
#[pyo3(signature = (model, coordinates, external_loads=None, lowpass_hz=None, time_range=None, exclude=None, payloads=Vec::new(), estimate_loaded_grf=false, body_forces=Vec::new(), joints_to_report_body_forces=Vec::new(), opensim_ball_joint_rates=false))]
#[allow(clippy::too_many_arguments)]
pub fn inverse_dynamics<'py>(
    py: Python<'py>,
    model: &PyModel,
    coordinates: TableArgs<'py>,
    external_loads: Option<PathBuf>,
    lowpass_hz: Option<f64>,
    time_range: Option<(f64, f64)>,
    exclude: Option<Vec<String>>,
    payloads: Vec<String>,
    estimate_loaded_grf: bool,
    body_forces: Vec<(String, [f64; 3], [f64; 3])>,
    joints_to_report_body_forces: Vec<String>,
    opensim_ball_joint_rates: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let coords = table(&coordinates)?;
    let payloads: Vec<Payload> = payloads.iter().map(|s| Payload::parse(s)).collect::<Result<_, _>>().map_err(|e| errors::id(py, &e))?;
    // The model itself unless payloads are welded on (no copy per call).
    let m: std::borrow::Cow<'_, Model> = if payloads.is_empty() {
        std::borrow::Cow::Borrowed(&*model.inner)
    } else {
        std::borrow::Cow::Owned(sinew_id::payload::apply_payloads(&model.inner, &payloads).map_err(|e| errors::id(py, &e))?)
    };
    let m: &Model = &m;
    // The library's time inside the call: the external loads read, then the tool.
    let t_read = std::time::Instant::now();
    let loads = external_loads.as_deref().map(|p| self::external_loads(py, m, p)).transpose()?;
    let read_s = t_read.elapsed().as_secs_f64();
    let mut options = sinew_id::tool::IdOptions {
        prep: PrepOptions { lowpass_hz, time_range_s: range(time_range)?, ..Default::default() },
        forces_to_exclude: exclude.unwrap_or_else(|| vec!["Muscles".to_string()]),
        allow_unsupported: model.allow_unsupported,
        opensim_ball_joint_rates,
        joints_to_report_body_forces,
        ..Default::default()
    };
    if estimate_loaded_grf {
        if loads.is_none() {
            return Err(PyValueError::new_err("estimate_loaded_grf needs external loads (ground reactions) to scale"));
        }
        options.loaded_grf_estimate = Some(LoadedGrfEstimate::new(m, &payloads).map_err(|e| errors::id(py, &e))?);
    }
    for (body, f, p) in body_forces {
        let b = m.body_index(&body).ok_or_else(|| PyValueError::new_err(format!("body_forces: no body '{body}' in model '{}'", m.name())))?;
        options.constant_forces.push((b, f.into(), p.into()));
    }
    let t0 = std::time::Instant::now();
    // The tool, then freeing the inputs it was given (the external loads' splines and the table's rows:
    // many allocations), all the library's work, with the GIL released.
    let r = py
        .detach(move || {
            let r = sinew_id::tool::run(m, &coords, loads.as_ref(), &options);
            drop((loads, coords, options));
            r
        })
        .map_err(|e| errors::id(py, &e))?;
    let solve_s = read_s + t0.elapsed().as_secs_f64();
    let d = PyDict::new(py);
    d.set_item("solve_s", solve_s)?;
    d.set_item("times", PyArray1::from_vec(py, r.times_s.clone()))?;
    d.set_item("labels", r.labels.clone())?;
    d.set_item("values", rows_array(py, &r.tau, r.labels.len())?)?;
    d.set_item("notes", r.notes.clone())?;
    d.set_item("warnings", r.warnings.clone())?;
    d.set_item("body_force_labels", r.body_force_labels.clone())?;
    d.set_item("body_forces", rows_array(py, &r.body_forces, r.body_force_labels.len())?)?;
    Ok(d)
}

/// Static optimisation of a coordinates table. Returns a dict of arrays;
/// see `sinew.static_optimization`.
#[pyfunction]
#[pyo3(signature = (model, coordinates, external_loads=None, actuators=Vec::new(), auto_reserves=None, lowpass_hz=None, time_range=None, exponent=2.0, deprecated_thelen=false, include_passive=false, volume_weighted=false, moment_matching=None, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn static_optimization<'py>(
    py: Python<'py>,
    model: &PyModel,
    coordinates: TableArgs<'py>,
    external_loads: Option<PathBuf>,
    actuators: Vec<PathBuf>,
    auto_reserves: Option<f64>,
    lowpass_hz: Option<f64>,
    time_range: Option<(f64, f64)>,
    exponent: f64,
    deprecated_thelen: bool,
    include_passive: bool,
    volume_weighted: bool,
    moment_matching: Option<f64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let coords = table(&coordinates)?;
    let m = &model.inner;
    // The library's time inside the call: the files read, then the tool.
    let t_read = std::time::Instant::now();
    let mut extra = Vec::new();
    for f in &actuators {
        extra.extend(py.detach(|| sinew_io::osim::load_force_set(f, m)).map_err(|e| errors::io(py, &e))?);
    }
    let loads = external_loads.as_deref().map(|p| self::external_loads(py, m, p)).transpose()?;
    let read_s = t_read.elapsed().as_secs_f64();
    let mut options = sinew_so::tool::SoToolOptions {
        prep: PrepOptions { lowpass_hz, time_range_s: range(time_range)?, accelerations_from_speed_spline: true, ..Default::default() },
        qp: sinew_so::SoOptions { exponent, moment_matching_weight: moment_matching, ..Default::default() },
        extra_forces: extra,
        deprecated_thelen,
        allow_unsupported: model.allow_unsupported,
        threads: threads.map(|n| n.clamp(1, sinew_pipeline::batch::MAX_THREADS)),
        include_passive_fiber_force: include_passive,
        volume_weighted,
        ..Default::default()
    };
    if let Some(f) = auto_reserves {
        let existing: Vec<sinew_model::ForceElement> = m.forces().iter().chain(&options.extra_forces).cloned().collect();
        let r = sinew_so::actuators::reserve_actuators(m, &existing, f).map_err(|e| errors::so(py, &e))?;
        options.extra_forces.extend(r);
    }
    let t0 = std::time::Instant::now();
    // The tool, then freeing the inputs it was given (the external loads' splines and the table's rows:
    // many allocations), all the library's work, with the GIL released.
    let r = py
        .detach(move || {
            let r = sinew_so::tool::run(m, &coords, loads.as_ref(), &options);
            drop((loads, coords, options));
            r
        })
        .map_err(|e| errors::so(py, &e))?;
    let solve_s = read_s + t0.elapsed().as_secs_f64();
    let d = PyDict::new(py);
    d.set_item("solve_s", solve_s)?;
    let k = r.names.len();
    d.set_item("times", PyArray1::from_vec(py, r.times_s.clone()))?;
    d.set_item("labels", r.names.clone())?;
    d.set_item("activations", rows_array(py, &r.activations, k)?)?;
    d.set_item("forces", rows_array(py, &r.forces, k)?)?;
    d.set_item("iterations", PyArray1::from_vec(py, r.frames.iter().map(|f| f.iterations as i64).collect()))?;
    d.set_item("failed", r.frames.iter().map(|f| f.failed.clone()).collect::<Vec<_>>())?;
    // Unmet demand per frame and coordinate (τ − A x, N·m or N; 0 when met).
    let coords_out: Vec<String> = {
        let mut names: Vec<String> = Vec::new();
        for f in &r.frames {
            for (c, _) in &f.unmet {
                if !names.contains(c) {
                    names.push(c.clone());
                }
            }
        }
        names
    };
    let unmet: Vec<Vec<f64>> =
        r.frames.iter().map(|f| coords_out.iter().map(|c| f.unmet.iter().find(|(n, _)| n == c).map_or(0.0, |(_, v)| *v)).collect()).collect();
    d.set_item("unmet_labels", coords_out.clone())?;
    d.set_item("unmet", rows_array(py, &unmet, coords_out.len())?)?;
    d.set_item("notes", r.notes.clone())?;
    Ok(d)
}
