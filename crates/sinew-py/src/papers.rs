//! The source papers' tables, as the command line makes them: the Han, Feng
//! & Zhu recomputation (`sinew metrics paper001-report`), the DH arm
//! paper's algebra check (`sinew dh paper-check`) and the lower-limb
//! exoskeleton study (`sinew exo study`). The reports are the library's
//! Markdown text; the Python half reads their tables into DataFrames.

use std::path::PathBuf;

use pyo3::prelude::*;
use sinew_exo::study::{self, StudyConfig};

use crate::errors;

/// Han, Feng & Zhu's Tables 1, 2, 4–9 recomputed, beside the printed values
/// (`sinew metrics paper001-report`), as Markdown.
#[pyfunction]
pub fn paper001_report(py: Python<'_>) -> String {
    py.detach(sinew_metrics::paper001::report)
}

/// The DH arm paper's printed algebra (eqs. 7–21) against the products of
/// its elementary rotations on the bundled chain (`sinew dh paper-check`),
/// as Markdown.
#[pyfunction]
pub fn dh_paper_check(py: Python<'_>) -> String {
    py.detach(|| sinew_dh::paper::algebra_report(&sinew_dh::paper::Lengths::of_bundled_chain()))
}

/// Run the exoskeleton study of `config` (its keys overridden by the
/// arguments given, as the command line's flags) into `out`; returns the
/// report's path.
#[pyfunction]
#[pyo3(signature = (config, out, height_cm=None, mass_kg=None, load_kg=None, kp=None))]
pub fn exo_study(
    py: Python<'_>,
    config: PathBuf,
    out: PathBuf,
    height_cm: Option<f64>,
    mass_kg: Option<f64>,
    load_kg: Option<f64>,
    kp: Option<f64>,
) -> PyResult<String> {
    let mut cfg = py.detach(|| StudyConfig::read(&config)).map_err(|e| errors::exo(py, &e))?;
    if let Some(h) = height_cm {
        cfg.subject.height_cm = h;
    }
    if let Some(m) = mass_kg {
        cfg.subject.mass_kg = m;
    }
    if let Some(l) = load_kg {
        if !(l > 0.0) {
            return Err(errors::setting(py, format!("load_kg must be positive, got {l}")));
        }
        cfg.load.mass_kg = l;
    }
    if let Some(k) = kp {
        if !(k >= 0.0) {
            return Err(errors::setting(py, format!("kp must be ≥ 0, got {k}")));
        }
        cfg.controller.kp = Some(k);
    }
    let report = py.detach(|| study::run(cfg).and_then(|r| study::write_outputs(&r, &out))).map_err(|e| errors::exo(py, &e))?;
    Ok(report.display().to_string())
}
