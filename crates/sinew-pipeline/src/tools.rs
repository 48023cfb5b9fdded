//! OpenSim tool inputs as solver inputs: the tasks of an IK setup or task
//! set as IK marker and coordinate tasks (used by `sinew ik --setup` and by
//! a study's IK stage alike).

use std::path::Path;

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
