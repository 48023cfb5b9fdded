//! Pre-flight over a whole job: load each of its files and run the
//! [`check`](crate::check) functions on them. A file that cannot be read is
//! itself a finding (an error naming the file), so one call reports every
//! problem of a study at once.

use std::path::{Path, PathBuf};

use crate::check::*;
use crate::study::{Job, Stage};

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
    let spec = match &job.external_loads {
        Some(p) => match sinew_io::external_loads::read(p) {
            Ok(s) => Some(s),
            Err(e) => {
                out.push(err(p, format!("cannot read the external loads: {e}")));
                None
            }
        },
        None => None,
    };
    let grf_file: Option<PathBuf> = match (&job.grf, &spec) {
        (Some(g), Some(s)) => {
            if let Some(d) = s.datafile_path(job.external_loads.as_deref().and_then(|p| p.parent()).unwrap_or(Path::new(".")))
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
        (None, Some(s)) => match s.datafile_path(job.external_loads.as_deref().and_then(|p| p.parent()).unwrap_or(Path::new("."))) {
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
    } else if job.stages.iter().any(|s| matches!(s, Stage::Id | Stage::So)) {
        out.push(Finding {
            severity: Severity::Info,
            file: job.markers.clone().or(job.coordinates.clone()).unwrap_or_default(),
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
                let names: Vec<&str> = m.bodies.iter().map(|x| x.name.as_str()).collect();
                out.push(err(&job.model.file, format!("[mechanism] {key} = '{b}' is not a body of the model (bodies: {})", names.join(", "))));
            }
        }
    }
    if let (true, Some(a), Some(m)) = (job.stages.contains(&Stage::Analyze), &job.analyze, &model) {
        out.extend(crate::stages::analyze::check(a, m));
    }
    out.extend(check_time_overlap(&ranges, job.time));
    if let (Some(rate), true) = (marker_rate, job.lowpass_hz > 0.0) {
        let f = job.markers.clone().or(job.coordinates.clone()).unwrap_or_default();
        out.extend(check_filter(job.lowpass_hz, rate, &f));
    }
    out.sort_by_key(|f| std::cmp::Reverse(f.severity));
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
    let mut out = Vec::new();
    let err = |file: &Path, msg: String| Finding { severity: Severity::Error, file: file.to_path_buf(), message: msg };
    let mut motion = None;
    match sinew_io::storage::read(coordinates) {
        Ok(t) => {
            out.extend(check_coordinate_units(model, &t, coordinates));
            if let (Some(a), Some(b)) = (t.time_s.first(), t.time_s.last()) {
                motion = Some((*a, *b));
            }
        }
        Err(e) => out.push(err(coordinates, format!("cannot read the coordinates: {e}"))),
    }
    if let Some((el, tool_dir)) = external_loads {
        match sinew_io::external_loads::read(el) {
            Ok(spec) => match spec.datafile_path(tool_dir) {
                Some(d) => match sinew_io::storage::read(&d) {
                    Ok(t) => {
                        out.extend(check_grf_weight(model, &t, &d));
                        let points: Vec<String> = spec.forces.iter().filter_map(|f| f.point_identifier.clone()).collect();
                        out.extend(check_cop_units(&t, &points, &d));
                        if let Some((a, b)) = motion {
                            out.extend(check_grf_covers(&d, &t, (coordinates, a, b), time.filter(|r| r[0].is_finite() || r[1].is_finite())));
                        }
                    }
                    Err(e) => out.push(err(&d, format!("cannot read the ground reactions: {e}"))),
                },
                None => out.push(err(el, "the ExternalLoads file names no <datafile>".into())),
            },
            Err(e) => out.push(err(el, format!("cannot read the external loads: {e}"))),
        }
    }
    out.sort_by_key(|f| std::cmp::Reverse(f.severity));
    out
}
