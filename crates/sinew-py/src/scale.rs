//! Scaling: OpenSim 4.6's ScaleTool through `sinew-scale`, from a ScaleTool
//! setup or from a generic model, a static trial and a mass, as `sinew
//! scale` runs it: the same plan, inputs, options and rendered files
//! (`sinew_pipeline::stages::scale`, which the command line and a study's
//! `[[subjects]]` use too), so the files written are the command line's
//! byte for byte.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinew_pipeline::PipelineError;
use sinew_pipeline::stages::scale::{self as stage, GenericScale, ScaleInputs, ScalePlan};
use sinew_scale::tool::ScaleToolOutput;

use crate::errors;
use crate::model::PyModel;

/// What a run made: the tool's output, notes and the rendered files.
struct Done {
    out: ScaleToolOutput,
    notes: Vec<String>,
    files: Vec<(PathBuf, Vec<u8>)>,
}

fn run_plan(plan: &mut ScalePlan, render: bool) -> Result<Done, PipelineError> {
    let inputs = ScaleInputs::load(plan)?;
    let (_, mut notes) = stage::prepare(plan, &inputs)?;
    let out = sinew_scale::tool::run(inputs.tool_input(plan)?, &plan.options)?;
    let files = if render {
        let (files, n) = stage::render(plan, &inputs, &out)?;
        notes.extend(n);
        files
    } else {
        Vec::new()
    };
    Ok(Done { out, notes, files })
}

/// Never write over an input of the run.
fn check_outputs(plan: &ScalePlan, files: &[(PathBuf, Vec<u8>)]) -> Result<(), PipelineError> {
    for (path, _) in files {
        for i in plan.inputs() {
            if let (Ok(a), Ok(b)) = (std::fs::canonicalize(path), std::fs::canonicalize(&i))
                && a == b
            {
                return Err(PipelineError::Output { file: path.clone(), msg: "refusing to write an output over an input".into() });
            }
        }
    }
    Ok(())
}

/// Where the plan comes from.
enum Source {
    Setup(PathBuf),
    Generic(GenericScale),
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
    let source = match (setup, model) {
        (Some(s), None) => Source::Setup(s),
        (None, Some(m)) => {
            let (Some(static_trial), Some(mass_kg)) = (static_trial.clone(), mass_kg) else {
                return Err(errors::setting(py, "model needs static (the static trial, .trc or .c3d) and mass_kg".into()));
            };
            Source::Generic(GenericScale {
                model: m,
                static_trial,
                mass_kg,
                measurements,
                marker_set,
                time,
                time_origin: "time_range".into(),
                scale_mass_distribution: !preserve_mass_distribution,
                place_markers,
                lenient,
            })
        }
        _ => return Err(errors::setting(py, "give setup (a ScaleTool setup file), or model with static and mass_kg".into())),
    };
    let r = py.detach(|| -> Result<(Done, Vec<PathBuf>), PipelineError> {
        let mut plan = match source {
            Source::Setup(s) => {
                let setup = sinew_io::scale_setup::read(&s)?;
                ScalePlan::from_setup(&setup, mass_kg, time.map(|t| (t, "time_range")), static_trial.as_deref(), lenient)?
            }
            Source::Generic(g) => ScalePlan::from_generic(&g)?,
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
        let render = !plan.outputs().is_empty();
        let done = run_plan(&mut plan, render)?;
        check_outputs(&plan, &done.files)?;
        let mut written = Vec::new();
        for (p, bytes) in &done.files {
            sinew_io::write_atomic(p, bytes)?;
            written.push(p.clone());
        }
        Ok((done, written))
    });
    let (done, written) = r.map_err(|e| errors::scale_pipeline(py, &e))?;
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
