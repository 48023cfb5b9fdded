//! Pre-flight over a whole job: load each of its files and run the
//! [`check`](crate::check) functions on them. A file that cannot be read is
//! itself a finding (an error naming the file), so one call reports every
//! problem of a study at once.

use std::path::{Path, PathBuf};

use crate::check::*;
use crate::study::{Job, Stage};
use sinew_model::table::StorageTable;

/// [`check_job`] of every job on up to `threads` threads, in the jobs'
/// order.
pub fn check_jobs(jobs: &[Job], threads: usize) -> Vec<Vec<Finding>> {
    use rayon::prelude::*;
    match rayon::ThreadPoolBuilder::new().num_threads(threads.clamp(1, jobs.len().max(1))).build() {
        Ok(pool) => pool.install(|| jobs.par_iter().map(check_job).collect()),
        Err(_) => jobs.iter().map(check_job).collect(),
    }
}

/// Every finding for one job, most serious first.
pub fn check_job(job: &Job) -> Vec<Finding> {
    let mut out = Vec::new();
    let err = |file: &PathBuf, msg: String| Finding { severity: Severity::Error, file: file.clone(), message: msg };
    let opts = sinew_io::osim::LoadOptions { allow_unsupported: job.model.allow_unsupported };
    let model = match sinew_io::osim::load_with(&job.model.file, &opts) {
        // A subject's scaled model is made by the scale stage: until then
        // the subject's own checks (`check_subject`) stand for the model's.
        Err(_) if job.subject.is_some() && !job.model.file.exists() => None,
        Ok(m) => Some(m),
        Err(e) => {
            out.push(err(&job.model.file, format!("cannot load the model: {e}")));
            None
        }
    };
    let mut ranges = Vec::new();
    let mut marker_rate = None;
    // The time span of the motion the stages run on: the markers with IK,
    // else the coordinates.
    let mut motion_range: Option<(PathBuf, f64, f64)> = None;
    let trc_options = sinew_io::trc::TrcOptions { allow_ragged: job.allow_ragged_trc };
    if let Some(p) = &job.markers {
        match sinew_io::markers::read_any_with(p, &trc_options) {
            Ok(t) => {
                if let (Some(a), Some(b)) = (t.times_s.first(), t.times_s.last()) {
                    ranges.push((p.clone(), *a, *b));
                    if job.stages.contains(&Stage::Ik) {
                        motion_range = Some((p.clone(), *a, *b));
                    }
                }
                marker_rate = Some(t.header.data_rate_hz);
                if let Some(m) = &model {
                    out.extend(check_markers(m, &t, p));
                }
            }
            Err(e) => out.push(err(p, format!("cannot read the markers: {e}"))),
        }
    }
    // A C3D trial: its markers as the markers, its plates as the ground
    // reactions (rotated into OpenSim's frame as the stages get them).
    let mut c3d_grf = None;
    if let Some(c) = &job.c3d {
        match crate::trial_input::read_c3d(job, c) {
            Ok(d) => {
                let t = &d.markers;
                if c.markers_from_c3d {
                    if let (Some(a), Some(b)) = (t.times_s.first(), t.times_s.last()) {
                        ranges.push((c.file.clone(), *a, *b));
                        if job.stages.contains(&Stage::Ik) {
                            motion_range = Some((c.file.clone(), *a, *b));
                        }
                    }
                    marker_rate = Some(t.header.data_rate_hz);
                }
                if let Some(m) = &model {
                    if c.markers_from_c3d {
                        out.extend(check_markers(m, t, &c.file));
                    }
                    // The file's own markers, in its (rotated) lab frame.
                    out.extend(check_lab_vertical(m, t, d.grf.as_ref(), &c.file, c.lab_to_opensim.as_deref()));
                }
                if c.loads_from_plates {
                    c3d_grf = Some((d.grf, d.loads, d.n_plates));
                }
            }
            // The study's or the ExternalLoads file's own errors as they
            // are; the C3D file's as unreadable.
            Err(crate::PipelineError::Study { file, msg } | crate::PipelineError::Input { file, msg }) => out.push(err(&file, msg)),
            Err(e) => out.push(err(&c.file, format!("cannot read the C3D trial: {e}"))),
        }
    }
    if let Some(p) = &job.coordinates {
        match sinew_io::storage::read(p) {
            Ok(t) => {
                if let (Some(a), Some(b)) = (t.time_s.first(), t.time_s.last()) {
                    ranges.push((p.clone(), *a, *b));
                    if motion_range.is_none() {
                        motion_range = Some((p.clone(), *a, *b));
                    }
                }
                if marker_rate.is_none() && t.time_s.len() > 1 {
                    marker_rate = Some((t.time_s.len() - 1) as f64 / (t.time_s[t.time_s.len() - 1] - t.time_s[0]));
                }
                if let Some(m) = &model {
                    out.extend(check_coordinate_units(m, &t, p));
                }
            }
            Err(e) => out.push(err(p, format!("cannot read the coordinates: {e}"))),
        }
    }
    // Ground reactions: the study's `grf` file wins over the ExternalLoads
    // file's own <datafile> (as in `sinew run`); without `grf` the
    // <datafile> is read and checked.
    let plates = job.c3d.as_ref().is_some_and(|c| c.loads_from_plates);
    let spec = match &job.external_loads {
        Some(p) if !plates => match sinew_io::external_loads::read(p) {
            Ok(s) => Some(s),
            Err(e) => {
                out.push(err(p, format!("cannot read the external loads: {e}")));
                None
            }
        },
        _ => None,
    };
    let grf_file: Option<PathBuf> = match (&job.grf, &spec) {
        (Some(g), Some(s)) => {
            if let Some(d) = sinew_io::external_loads::datafile_path(s, job.external_loads.as_deref().and_then(|p| p.parent()).unwrap_or(Path::new(".")))
                && !same_path(&d, g)
            {
                out.push(Finding {
                    severity: Severity::Info,
                    file: g.clone(),
                    message: format!("grf = {} is used; the ExternalLoads file's <datafile> {} is ignored (the study's grf wins)", g.display(), d.display()),
                });
            }
            Some(g.clone())
        }
        (Some(g), None) => Some(g.clone()),
        (None, Some(s)) => match sinew_io::external_loads::datafile_path(s, job.external_loads.as_deref().and_then(|p| p.parent()).unwrap_or(Path::new("."))) {
            Some(d) => Some(d),
            None => {
                out.push(err(&s.path, "the ExternalLoads file names no <datafile> and the trial gives no grf file".into()));
                None
            }
        },
        (None, None) => None,
    };
    if let Some(p) = &grf_file {
        match sinew_io::storage::read(p) {
            Ok(t) => {
                if let (Some(a), Some(b)) = (t.time_s.first(), t.time_s.last()) {
                    ranges.push((p.clone(), *a, *b));
                }
                if let Some(m) = &model {
                    out.extend(check_grf_weight(m, &t, p));
                }
                let points: Vec<String> = spec.iter().flat_map(|s| s.forces.iter().filter_map(|f| f.point_identifier.clone())).collect();
                out.extend(check_cop_units(&t, &points, p));
                if let Some(&(ref mf, m0, m1)) = motion_range.as_ref() {
                    out.extend(check_grf_covers(p, &t, (mf.as_path(), m0, m1), job.time));
                }
            }
            Err(e) => out.push(err(p, format!("cannot read the ground reactions: {e}"))),
        }
    } else if let Some((grf, loads, n_plates)) = &c3d_grf {
        let file = job.c3d.as_ref().map(|c| c.file.clone()).unwrap_or_default();
        out.extend(check_c3d_loads(job, model.as_ref(), grf.as_ref(), loads.as_ref(), *n_plates, &file, motion_range.as_ref(), &mut ranges));
    } else if job.stages.iter().any(|s| matches!(s, Stage::Id | Stage::So)) {
        out.push(Finding {
            severity: Severity::Info,
            file: job.markers.clone().or(job.c3d.as_ref().map(|c| c.file.clone())).or(job.coordinates.clone()).unwrap_or_default(),
            message: "no ground reaction file: ID and SO run without external loads (for a model with a free-floating base, its residuals then carry the body weight)".into(),
        });
    }
    for p in [&job.model.ik_tasks, &job.model.actuators].into_iter().flatten() {
        if !p.exists() {
            out.push(err(p, "the file does not exist".into()));
        }
    }
    if let (true, Some(m)) = (job.stages.contains(&Stage::Mechanism), &model) {
        let mech = &job.mechanism;
        for (key, b) in [("hand_body", &mech.hand_body), ("upper_arm_body", &mech.upper_arm_body), ("forearm_body", &mech.forearm_body)] {
            if m.body_index(b).is_none() {
                let names: Vec<&str> = m.bodies().iter().map(|x| x.name.as_str()).collect();
                out.push(err(&job.model.file, format!("[mechanism] {key} = '{b}' is not a body of the model (bodies: {})", names.join(", "))));
            }
        }
    }
    if let (true, Some(a), Some(m)) = (job.stages.contains(&Stage::Analyze), &job.analyze, &model) {
        out.extend(crate::stages::analyze::check(a, m));
    }
    out.extend(check_time_overlap(&ranges, job.time));
    if let (Some(rate), true) = (marker_rate, job.lowpass_hz > 0.0) {
        let f = job.markers.clone().or(job.c3d.as_ref().map(|c| c.file.clone())).or(job.coordinates.clone()).unwrap_or_default();
        out.extend(check_filter(job.lowpass_hz, rate, &f));
    }
    out.sort_by_key(|f| std::cmp::Reverse(f.severity));
    out
}

/// The ground reactions of a C3D trial's plates: body weight, COP units,
/// time cover, and the plate → body assignment against the model.
#[allow(clippy::too_many_arguments)]
fn check_c3d_loads(
    job: &Job,
    model: Option<&sinew_model::Model>,
    grf: Option<&sinew_io::storage::StorageTable>,
    loads: Option<&sinew_io::external_loads::ExternalLoadsSpec>,
    n_plates: usize,
    file: &Path,
    motion_range: Option<&(PathBuf, f64, f64)>,
    ranges: &mut Vec<(PathBuf, f64, f64)>,
) -> Vec<Finding> {
    let mut out = Vec::new();
    let dynamics = job.stages.iter().any(|s| matches!(s, Stage::Id | Stage::So));
    let Some(t) = grf else {
        if dynamics {
            out.push(Finding {
                severity: Severity::Info,
                file: file.to_path_buf(),
                message: "the C3D file has no force plates: ID and SO run without external loads (for a model with a free-floating base, its residuals then carry the body weight)".into(),
            });
        }
        return out;
    };
    if let (Some(a), Some(b)) = (t.time_s.first(), t.time_s.last()) {
        ranges.push((file.to_path_buf(), *a, *b));
    }
    if let Some(m) = model {
        out.extend(check_grf_weight(m, t, file));
    }
    let points: Vec<String> = loads.iter().flat_map(|s| s.forces.iter().filter_map(|f| f.point_identifier.clone())).collect();
    out.extend(check_cop_units(t, &points, file));
    if let Some((mf, m0, m1)) = motion_range {
        out.extend(check_grf_covers(file, t, (mf.as_path(), *m0, *m1), job.time));
    }
    match (loads, model) {
        (None, _) if dynamics => out.push(Finding {
            severity: Severity::Warning,
            file: file.to_path_buf(),
            message: format!(
                "the file has {n_plates} force plate(s) but the trial does not say which body each loads: ID and SO run without ground reactions; add force_plates = [{{ plate = 1, body = \"calcn_r\" }}, …] (or external_loads) to the trial"
            ),
        }),
        (Some(s), Some(m)) => {
            for f in s.forces.iter().filter(|f| f.enabled) {
                if m.body_index(&f.applied_to_body).is_none() {
                    let names: Vec<&str> = m.bodies().iter().map(|b| b.name.as_str()).collect();
                    let hint = closest(&f.applied_to_body, names.iter().copied()).map(|c| format!("did you mean '{c}'? ")).unwrap_or_default();
                    let what = format!("body '{}', which model '{}' does not have; {hint}(bodies: {})", f.applied_to_body, m.name(), names.join(", "));
                    // Where the assignment is written: the ExternalLoads
                    // file, or the trial's force_plates in the study file.
                    let (file, message) = match (&job.external_loads, &job.c3d) {
                        (Some(x), _) => (x.clone(), format!("line {}: ExternalForce '{}' is applied to {what}", f.line, f.name)),
                        (None, Some(c)) => {
                            let plate = f.name.strip_prefix("plate").unwrap_or(&f.name);
                            (c.study_file.clone(), format!("trial '{}': force_plates plate {plate} is applied to {what}", job.trial))
                        }
                        (None, None) => (file.to_path_buf(), format!("force plate '{}' is applied to {what}", f.name)),
                    };
                    out.push(Finding { severity: Severity::Error, file, message });
                }
            }
        }
        _ => {}
    }
    out
}

fn same_path(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// The checks of a single-stage command (`sinew id`, `sinew so`) on the
/// files it was given: degrees vs radians of the coordinates, and the
/// ground reactions against body weight, in metres and covering the motion.
/// `external_loads`: the ExternalLoads file and the folder its datafile
/// resolves against.
pub fn check_stage_inputs(model: &sinew_model::Model, coordinates: &Path, external_loads: Option<(&Path, &Path)>, time: Option<[f64; 2]>) -> Vec<Finding> {
    let err = |file: &Path, msg: String| Finding { severity: Severity::Error, file: file.to_path_buf(), message: msg };
    let mut out = Vec::new();
    let table = match sinew_io::storage::read(coordinates) {
        Ok(t) => Some(t),
        Err(e) => {
            out.push(err(coordinates, format!("cannot read the coordinates: {e}")));
            None
        }
    };
    let mut loads = None;
    if let Some((el, tool_dir)) = external_loads {
        match sinew_io::external_loads::read(el) {
            Ok(spec) => match sinew_io::external_loads::datafile_path(&spec, tool_dir) {
                Some(d) => match sinew_io::storage::read(&d) {
                    Ok(t) => loads = Some((spec, d, t)),
                    Err(e) => out.push(err(&d, format!("cannot read the ground reactions: {e}"))),
                },
                None => out.push(err(el, "the ExternalLoads file names no <datafile>".into())),
            },
            Err(e) => out.push(err(el, format!("cannot read the external loads: {e}"))),
        }
    }
    let loads = loads.as_ref().map(|(spec, d, t)| (spec, d.as_path(), t));
    out.extend(check_stage_tables(model, table.as_ref().map(|t| (coordinates, t)), loads, time));
    out.sort_by_key(|f| std::cmp::Reverse(f.severity));
    out
}

/// [`check_stage_inputs`] on tables already read: the coordinates
/// (`(file, table)`) and the external loads (`(spec, data file, data)`),
/// either absent when it could not be read.
pub fn check_stage_tables(
    model: &sinew_model::Model,
    coordinates: Option<(&Path, &StorageTable)>,
    external_loads: Option<(&sinew_io::external_loads::ExternalLoadsSpec, &Path, &StorageTable)>,
    time: Option<[f64; 2]>,
) -> Vec<Finding> {
    let mut out = Vec::new();
    let mut motion = None;
    if let Some((file, t)) = coordinates {
        out.extend(check_coordinate_units(model, t, file));
        if let (Some(a), Some(b)) = (t.time_s.first(), t.time_s.last()) {
            motion = Some((file, *a, *b));
        }
    }
    if let Some((spec, d, t)) = external_loads {
        out.extend(check_grf_weight(model, t, d));
        let points: Vec<String> = spec.forces.iter().filter_map(|f| f.point_identifier.clone()).collect();
        out.extend(check_cop_units(t, &points, d));
        if let Some(m) = motion {
            out.extend(check_grf_covers(d, t, m, time.filter(|r| r[0].is_finite() || r[1].is_finite())));
        }
    }
    out.sort_by_key(|f| std::cmp::Reverse(f.severity));
    out
}
