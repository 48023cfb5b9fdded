//! Pre-flight over a whole job: load each of its files and run the
//! [`check`](crate::check) functions on them. A file that cannot be read is
//! itself a finding (an error naming the file), so one call reports every
//! problem of a study at once.

use std::path::PathBuf;

use crate::check::*;
use crate::study::{Job, Stage};

/// Every finding for one job, most serious first.
pub fn check_job(job: &Job) -> Vec<Finding> {
    let mut out = Vec::new();
    let err = |file: &PathBuf, msg: String| Finding { severity: Severity::Error, file: file.clone(), message: msg };
    let opts = sinew_io::osim::LoadOptions { allow_unsupported: job.model.allow_unsupported };
    let model = match sinew_io::osim::load_with(&job.model.file, &opts) {
        Ok(m) => Some(m),
        Err(e) => {
            out.push(err(&job.model.file, format!("cannot load the model: {e}")));
            None
        }
    };
    let mut ranges = Vec::new();
    let mut marker_rate = None;
    if let Some(p) = &job.markers {
        match sinew_io::markers::read_any(p) {
            Ok(t) => {
                if let (Some(a), Some(b)) = (t.times_s.first(), t.times_s.last()) {
                    ranges.push((p.clone(), *a, *b));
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
    if let Some(p) = &job.grf {
        match sinew_io::storage::read(p) {
            Ok(t) => {
                if let (Some(a), Some(b)) = (t.time_s.first(), t.time_s.last()) {
                    ranges.push((p.clone(), *a, *b));
                }
                if let Some(m) = &model {
                    out.extend(check_grf_weight(m, &t, p));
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
    if let Some(p) = &job.external_loads {
        if !p.exists() {
            out.push(err(p, "the external loads file does not exist".into()));
        }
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
    out.extend(check_time_overlap(&ranges, job.time));
    if let (Some(rate), true) = (marker_rate, job.lowpass_hz > 0.0) {
        let f = job.markers.clone().or(job.coordinates.clone()).unwrap_or_default();
        out.extend(check_filter(job.lowpass_hz, rate, &f));
    }
    out.sort_by(|a, b| b.severity.cmp(&a.severity));
    out
}
