//! Studies (TOML files or the same tables as a Python dict) through
//! `sinew-pipeline`.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinew_pipeline::study::Study;

use crate::errors;

/// A study from a file, or from its tables given as JSON text (`json`), whose
/// relative paths resolve against `base_dir`.
pub fn load(py: Python<'_>, path: Option<PathBuf>, json: Option<String>, base_dir: Option<PathBuf>) -> PyResult<Study> {
    match (path, json) {
        (Some(p), None) => py.detach(|| Study::load(&p)).map_err(|e| errors::pipeline(py, &e)),
        (None, Some(j)) => {
            let base = base_dir.unwrap_or_else(|| PathBuf::from("."));
            let file = base.join("study.toml");
            let value: toml::Value = serde_json::from_str(&j)
                .map_err(|e| PyValueError::new_err(format!("study tables: {e} (nested dicts, lists, strings, numbers and booleans only; no None)")))?;
            let text = toml::to_string(&value).map_err(|e| PyValueError::new_err(format!("study tables: {e}")))?;
            Study::parse(&text, &file).map_err(|e| errors::pipeline(py, &e))
        }
        _ => Err(PyValueError::new_err("give a study file or a study dict")),
    }
}

/// Read and check a study: its name, output folder and jobs (each as a dict
/// with every path resolved).
#[pyfunction]
#[pyo3(signature = (path=None, json=None, base_dir=None))]
pub fn check_study<'py>(py: Python<'py>, path: Option<PathBuf>, json: Option<String>, base_dir: Option<PathBuf>) -> PyResult<Bound<'py, PyDict>> {
    let s = load(py, path, json, base_dir)?;
    let d = PyDict::new(py);
    d.set_item("name", &s.spec.name)?;
    d.set_item("file", s.file.display().to_string())?;
    d.set_item("output_root", s.output_root.display().to_string())?;
    let jobs = serde_json::to_string(&s.jobs).map_err(|e| PyValueError::new_err(e.to_string()))?;
    d.set_item("jobs_json", jobs)?;
    Ok(d)
}

/// The TOML text of a study given as JSON (tables as a Python dict), checked
/// as a study first.
#[pyfunction]
pub fn study_toml(py: Python<'_>, json: String, base_dir: PathBuf) -> PyResult<String> {
    load(py, None, Some(json.clone()), Some(base_dir))?;
    let value: toml::Value = serde_json::from_str(&json).map_err(|e| PyValueError::new_err(e.to_string()))?;
    toml::to_string(&value).map_err(|e| PyValueError::new_err(e.to_string()))
}
