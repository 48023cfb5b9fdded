//! OpenSim tool inputs as solver inputs: the tasks of an IK setup or task
//! set as IK marker and coordinate tasks (used by `sinew ik --setup` and by
//! a study's IK stage alike), and the files an `InverseDynamicsTool` or a
//! static-optimisation setup names, loaded into the solvers' in-memory
//! inputs ([`load_id_setup`], [`load_so_setup`]). The solver crates know no
//! files; this is where OpenSim's setups meet them.

use std::path::{Path, PathBuf};

use sinew_id::external_loads::ExternalLoads;
use sinew_id::payload::Payload;
use sinew_id::preprocess::PrepOptions;
use sinew_id::tool::{IdOptions, LoadedSetup};
use sinew_io::id_setup::IdSetup;
use sinew_io::so_setup::SoSetup;
use sinew_so::SoOptions;
use sinew_so::setup::LoadedSo;
use sinew_so::tool::SoToolOptions;

use sinew_ik::{CoordinateTarget, CoordinateTask, MarkerTask};
use sinew_io::ik_setup::{IkTaskSet, IkValueType};
use sinew_model::natural_spline::NaturalSplineSet;
use sinew_model::{Function, Model};

use crate::PipelineError;

/// The marker and coordinate tasks of `tasks`; `from_file` targets are the
/// interpolating quintic natural splines OpenSim's `GCVSplineSet(5,
/// coordinates)` builds (zero error variance: no smoothing) through the
/// samples of `coordinate_file` (rad, m), the same splines as ID's
/// (`sinew_model::natural_spline`).
pub fn ik_tasks(model: &Model, tasks: &IkTaskSet, coordinate_file: Option<&Path>) -> Result<(Vec<MarkerTask>, Vec<CoordinateTask>), PipelineError> {
    let marker_tasks = tasks.marker_tasks.iter().map(|t| MarkerTask { name: t.name.clone(), apply: t.apply, weight: t.weight }).collect();
    let needs_file = tasks.coordinate_tasks.iter().any(|t| t.apply && t.value_type == IkValueType::FromFile);
    let motion = match (coordinate_file, needs_file) {
        (Some(f), true) => {
            let table = sinew_io::storage::read(f)?;
            Some((sinew_io::motion::motion_from_table(model, &table, f)?, f.to_path_buf()))
        }
        (None, true) => return Err(PipelineError::MissingInput("a coordinate task takes its value from_file, but no coordinate_file is given".into())),
        _ => None,
    };
    let mut coordinate_tasks = Vec::new();
    for t in &tasks.coordinate_tasks {
        let target = match t.value_type {
            IkValueType::DefaultValue => CoordinateTarget::DefaultValue,
            IkValueType::ManualValue => CoordinateTarget::Value(t.value),
            IkValueType::FromFile => {
                if !t.apply {
                    CoordinateTarget::DefaultValue
                } else {
                    let Some((m, f)) = motion.as_ref() else {
                        return Err(PipelineError::MissingInput(format!(
                            "coordinate task '{}' takes its value from_file, but no coordinate file was read",
                            t.name
                        )));
                    };
                    let k = model.coordinate_index(&t.name).ok_or_else(|| sinew_ik::IkError::UnknownCoordinate { task: t.name.clone() })?;
                    if m.missing.contains(&t.name) {
                        return Err(PipelineError::from(sinew_ik::IkError::MissingCoordinateData { task: t.name.clone() }).context(f.display().to_string()));
                    }
                    let y: Vec<f64> = m.q.iter().map(|row| row[k]).collect();
                    let spline = NaturalSplineSet::fit(3, &m.time_s, &[y.as_slice()])
                        .map_err(|e| PipelineError::Input { file: f.clone(), msg: format!("column {}: {e}", t.name) })?;
                    CoordinateTarget::Function(Function::Gcv(Box::new(spline)))
                }
            }
        };
        coordinate_tasks.push(CoordinateTask { name: t.name.clone(), apply: t.apply, weight: t.weight, target });
    }
    Ok((marker_tasks, coordinate_tasks))
}

/// A scoped thread's result (its panic goes on in the caller).
pub(crate) fn join<T>(h: std::thread::ScopedJoinHandle<'_, T>) -> T {
    h.join().unwrap_or_else(|p| std::panic::resume_unwind(p))
}

/// The folder a setup's relative paths resolve against (OpenSim's tool
/// directory): the setup file's folder.
pub(crate) fn tool_dir(setup_path: &Path) -> &Path {
    setup_path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// The external loads a setup names: the ExternalLoads file, its data
/// table (found as OpenSim finds it: the tool folder, then the file's own),
/// applied to `model`.
/// The model, read on this thread, and the trial's tables — coordinates
/// and, when named, the external loads — read meanwhile on a second thread
/// (they are independent until the loads are resolved against the model).
/// An error names the first bad file in the order the setup names them:
/// the model, the coordinates, the external loads.
fn model_and_trial(
    model_file: &Path,
    allow_unsupported: bool,
    coordinates_file: &Path,
    loads_file: Option<&Path>,
    setup_path: &Path,
) -> Result<(Model, sinew_model::table::StorageTable, Option<(sinew_io::external_loads::ExternalLoadsSpec, sinew_model::table::StorageTable)>), PipelineError> {
    let (model, tables) = std::thread::scope(|s| {
        let tables = s.spawn(|| -> Result<_, PipelineError> {
            let coordinates = sinew_io::storage::read(coordinates_file)?;
            let loads = match loads_file {
                None => None,
                Some(p) => {
                    let spec = sinew_io::external_loads::read(p)?;
                    let table = sinew_io::external_loads::read_data(&spec, tool_dir(setup_path))?;
                    Some((spec, table))
                }
            };
            Ok((coordinates, loads))
        });
        let model = sinew_io::osim::load_with(model_file, &sinew_io::osim::LoadOptions { allow_unsupported });
        (model, join(tables))
    });
    let model = model?;
    let (coordinates, loads) = tables?;
    Ok((model, coordinates, loads))
}

fn required<'a>(setup_path: &Path, value: &'a Option<PathBuf>, element: &str) -> Result<&'a PathBuf, PipelineError> {
    value.as_ref().ok_or_else(|| PipelineError::Input { file: setup_path.to_path_buf(), msg: format!("<{element}> is not set") })
}

/// Load the model, coordinates and external loads of an ID setup (paths as
/// resolved by [`sinew_io::id_setup`]); `payloads` are merged into the model
/// first (they are not part of OpenSim's setup). `allow_unsupported` leaves
/// out model elements Sinew cannot simulate (recorded in the warnings and
/// the output header) instead of refusing the run.
pub fn load_id_setup(setup: &IdSetup, payloads: &[Payload], allow_unsupported: bool) -> Result<LoadedSetup, PipelineError> {
    Ok(load_id_setup_checked(setup, payloads, allow_unsupported, None)?.0)
}

/// [`load_id_setup`], and with `checks` = `Some(time range)` the input
/// checks of [`crate::preflight::check_stage_tables`] on the tables as read
/// (each file is read once), against the model with the payloads.
pub fn load_id_setup_checked(
    setup: &IdSetup,
    payloads: &[Payload],
    allow_unsupported: bool,
    checks: Option<Option<[f64; 2]>>,
) -> Result<(LoadedSetup, Vec<crate::check::Finding>), PipelineError> {
    let model_file = required(&setup.path, &setup.model_file, "model_file")?;
    let coords_file = required(&setup.path, &setup.coordinates_file, "coordinates_file")?;
    let (base, coordinates, loads) = model_and_trial(model_file, allow_unsupported, coords_file, setup.external_loads_file.as_deref(), &setup.path)?;
    let model = if payloads.is_empty() { base } else { sinew_id::payload::apply_payloads(&base, payloads)? };
    let findings = stage_findings(&model, coords_file, &coordinates, loads.as_ref(), &setup.path, checks);
    let loads = match loads {
        None => None,
        Some((spec, table)) => Some(ExternalLoads::new(&model, &spec, &table)?),
    };
    let options = IdOptions {
        prep: PrepOptions { lowpass_hz: setup.lowpass_hz(), time_range_s: setup.time_range_s, ..Default::default() },
        forces_to_exclude: setup.forces_to_exclude.clone(),
        joints_to_report_body_forces: setup.joints_to_report_body_forces.clone(),
        allow_unsupported,
        ..Default::default()
    };
    Ok((LoadedSetup { model, coordinates, loads, options }, findings))
}

/// The input checks on a setup's tables when asked for (`checks` =
/// `Some(time range)`).
fn stage_findings(
    model: &Model,
    coordinates_file: &Path,
    coordinates: &sinew_model::table::StorageTable,
    loads: Option<&(sinew_io::external_loads::ExternalLoadsSpec, sinew_model::table::StorageTable)>,
    setup_path: &Path,
    checks: Option<Option<[f64; 2]>>,
) -> Vec<crate::check::Finding> {
    let Some(time) = checks else { return Vec::new() };
    let data_file = loads.and_then(|(spec, _)| sinew_io::external_loads::datafile_path(spec, tool_dir(setup_path)));
    let loads = loads.zip(data_file.as_deref()).map(|((spec, table), d)| (spec, d, table));
    crate::preflight::check_stage_tables(model, Some((coordinates_file, coordinates)), loads, time)
}

/// Load a static-optimisation setup's files. `deprecated_thelen` reads
/// `Thelen2003Muscle` as OpenSim's `Thelen2003Muscle_Deprecated` (OpenSim's
/// `Object::renameType`), as the arm26 tutorial references and
/// opensim-core's `testStaticOptimization` do; OpenSim 4.6 can only run its
/// 3.0-format arm26 test model (`minimum_activation` 0) that way.
/// `allow_unsupported` leaves out model elements Sinew cannot simulate
/// (recorded in the notes and output headers) instead of refusing the run.
pub fn load_so_setup(setup: &SoSetup, deprecated_thelen: bool, allow_unsupported: bool) -> Result<LoadedSo, PipelineError> {
    Ok(load_so_setup_checked(setup, deprecated_thelen, allow_unsupported, None)?.0)
}

/// [`load_so_setup`], and with `checks` = `Some(time range)` the input
/// checks of [`crate::preflight::check_stage_tables`] on the tables as read
/// (each file is read once).
pub fn load_so_setup_checked(
    setup: &SoSetup,
    deprecated_thelen: bool,
    allow_unsupported: bool,
    checks: Option<Option<[f64; 2]>>,
) -> Result<(LoadedSo, Vec<crate::check::Finding>), PipelineError> {
    let model_file = required(&setup.path, &setup.model_file, "model_file")?;
    let coords_file = required(&setup.path, &setup.coordinates_file, "coordinates_file")?;
    let (model, coordinates, loads) = model_and_trial(model_file, allow_unsupported, coords_file, setup.external_loads_file.as_deref(), &setup.path)?;
    let findings = stage_findings(&model, coords_file, &coordinates, loads.as_ref(), &setup.path, checks);
    let mut extra = Vec::new();
    for f in &setup.force_set_files {
        extra.extend(sinew_io::osim::load_force_set(f, &model)?);
    }
    let loads = match loads {
        None => None,
        Some((spec, table)) => Some(ExternalLoads::new(&model, &spec, &table)?),
    };
    if !setup.use_muscle_physiology {
        return Err(PipelineError::Input {
            file: setup.path.clone(),
            msg: "use_muscle_physiology = false is not supported yet (Sinew always uses the force-length-velocity muscle strength)".into(),
        });
    }
    let options = SoToolOptions {
        prep: PrepOptions { lowpass_hz: setup.lowpass_hz, time_range_s: setup.time_range_s, accelerations_from_speed_spline: true, ..Default::default() },
        qp: SoOptions { exponent: setup.activation_exponent, ..Default::default() },
        extra_forces: extra,
        replace_force_set: setup.replace_force_set,
        deprecated_thelen,
        step_interval: setup.step_interval,
        threads: None,
        include_passive_fiber_force: false,
        volume_weighted: false,
        allow_unsupported,
        keep_paths: false,
    };
    Ok((LoadedSo { model, coordinates, loads, options }, findings))
}

/// Read two trajectory files (`.csv`, `.sto`/`.mot`, `.trc`; see
/// [`sinew_io::trajectory`]) and align them row by row
/// ([`sinew_metrics::trajectory::align`]): `columns` from the reference (all
/// of its data columns when `None`) and `candidate_columns` (default: the
/// same names) from the candidate. Errors name the file, line or column.
pub fn load_aligned(
    reference: &Path,
    candidate: &Path,
    columns: Option<&[String]>,
    candidate_columns: Option<&[String]>,
) -> Result<sinew_metrics::trajectory::AlignedPair, PipelineError> {
    let r = sinew_io::trajectory::read(reference)?;
    let c = sinew_io::trajectory::read(candidate)?;
    Ok(sinew_metrics::trajectory::align(&r, &c, columns, candidate_columns)?)
}
