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

/// Run a study in this process through the library (`sinew_pipeline::run_study`,
/// with the stages and reports the command line registers), the GIL released
/// while the jobs run. `progress(done, total, job, status)` is called after each
/// job (from the worker threads, with the GIL held for the call). Returns the
/// summary file, the report and the failed jobs as (name, reason).
#[pyfunction]
#[pyo3(signature = (path=None, json=None, base_dir=None, threads=None, resume=false, progress=None, shard=None))]
#[allow(clippy::too_many_arguments)]
pub fn run_study_in_process<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    json: Option<String>,
    base_dir: Option<PathBuf>,
    threads: Option<usize>,
    resume: bool,
    progress: Option<Py<PyAny>>,
    shard: Option<(usize, usize)>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some((k, n)) = shard
        && !(1 <= k && k <= n)
    {
        return Err(PyValueError::new_err(format!("shard ({k}, {n}): expected (K, N) with 1 <= K <= N")));
    }
    use sinew_pipeline::batch::Outcome;
    use sinew_pipeline::{Isolation, JobEvent, Registry, RunOptions};
    let study = load(py, path, json, base_dir)?;
    let callback_error: std::sync::Mutex<Option<PyErr>> = std::sync::Mutex::new(None);
    let on_event = |e: JobEvent<'_>| {
        if let (JobEvent::JobFinished { outcome, done, total }, Some(cb)) = (e, progress.as_ref()) {
            let status = match &outcome.outcome {
                Outcome::Done(m) => format!("ok in {:.2} s", m.total_seconds),
                Outcome::Skipped(_) => "up to date (resumed)".into(),
                Outcome::Failed(e) => format!("FAILED: {e}"),
            };
            Python::attach(|py| {
                if let Err(err) = cb.call1(py, (done, total, outcome.job.name.clone(), status)) {
                    callback_error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(err);
                }
            });
        }
    };
    let registry = Registry::new()
        .with_stage(sinew_rehab::study_stage::MechanismStage)
        .with_report(sinew_rehab::study_stage::MechanismTable)
        .with_report(sinew_rehab::claims_report::ClaimsReport);
    let opts = RunOptions { threads, resume, shard, isolation: Isolation::InProcess, registry, progress: Some(&on_event) };
    let t0 = std::time::Instant::now();
    let r = py.detach(|| sinew_pipeline::run_study(&study, &opts)).map_err(|e| errors::pipeline(py, &e))?;
    let run_s = t0.elapsed().as_secs_f64();
    if let Some(err) = callback_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(err);
    }
    let d = PyDict::new(py);
    d.set_item("run_s", run_s)?;
    d.set_item("summary_csv", r.summary_csv.display().to_string())?;
    d.set_item("report", r.report.display().to_string())?;
    let failed: Vec<(String, String)> =
        r.failed().map(|o| (o.job.name.clone(), if let Outcome::Failed(e) = &o.outcome { e.clone() } else { String::new() })).collect();
    d.set_item("failed", failed)?;
    Ok(d)
}
