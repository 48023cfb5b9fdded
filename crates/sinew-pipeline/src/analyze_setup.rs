//! Loading what an OpenSim `AnalyzeTool` setup names
//! ([`sinew_io::analyze_setup`]) into the in-memory request of
//! [`sinew_analyze::tool::run`]: the model, force-set files, coordinates,
//! external loads and the analyses' forces files.

use nalgebra::Vector3;
use sinew_id::external_loads::ExternalLoads;
use sinew_id::preprocess::PrepOptions;
use sinew_io::analyze_setup::{AnalysisKind, AnalysisSetup, AnalyzeSetup};
use sinew_io::storage::StorageTable;
use sinew_model::{ForceElement, Model};

use sinew_analyze::tool::{Analysis, AnalyzeOptions, AnalyzeResult, Common};
use sinew_analyze::{Accelerations, AnalyzeError};

use crate::PipelineError;

/// Everything a setup names, loaded.
#[derive(Debug, Clone)]
pub struct LoadedAnalyze {
    pub model: Model,
    pub coordinates: StorageTable,
    pub loads: Option<ExternalLoads>,
    pub analyses: Vec<Analysis>,
    pub options: AnalyzeOptions,
    pub notes: Vec<String>,
}

impl LoadedAnalyze {
    pub fn run(&self) -> Result<AnalyzeResult, AnalyzeError> {
        let mut r = sinew_analyze::tool::run(&self.model, &self.coordinates, self.loads.as_ref(), &self.analyses, &self.options)?;
        let mut notes = self.notes.clone();
        notes.append(&mut r.notes);
        r.notes = notes;
        Ok(r)
    }
}

/// The analysis request of one setup entry (`StaticOptimization` gives
/// `None`: the static-optimisation tool runs it).
pub fn analysis(a: &AnalysisSetup) -> Result<Option<Analysis>, PipelineError> {
    Ok(analysis_with(a, forces_table(a)?)?)
}

/// The forces file a setup entry names (a JointReaction's `forces_file`), read.
fn forces_table(a: &AnalysisSetup) -> Result<Option<StorageTable>, PipelineError> {
    match &a.kind {
        AnalysisKind::JointReaction { forces_file: Some(p), .. } => Ok(Some(sinew_io::storage::read(p)?)),
        _ => Ok(None),
    }
}

/// [`analysis`] with the entry's forces file already read.
fn analysis_with(a: &AnalysisSetup, forces: Option<StorageTable>) -> Result<Option<Analysis>, AnalyzeError> {
    let common = Common { name: a.name.clone(), on: a.on, step_interval: a.step_interval, in_degrees: a.in_degrees };
    Ok(Some(match &a.kind {
        AnalysisKind::StaticOptimization => return Ok(None),
        AnalysisKind::JointReaction { joint_names, apply_on_bodies, express_in_frame, .. } => {
            let pick = |v: &[String], i: usize, d: &str| v.get(i).or(v.first()).cloned().unwrap_or_else(|| d.to_string());
            let reactions =
                joint_names.iter().enumerate().map(|(i, j)| (j.clone(), pick(apply_on_bodies, i, "child"), pick(express_in_frame, i, "ground"))).collect();
            Analysis::JointReaction { common, forces, reactions }
        }
        AnalysisKind::MuscleAnalysis { muscle_list, moment_arm_coordinate_list, compute_moments } => Analysis::MuscleAnalysis {
            common,
            muscles: muscle_list.clone(),
            coordinates: moment_arm_coordinate_list.clone(),
            compute_moments: *compute_moments,
        },
        AnalysisKind::BodyKinematics { bodies, express_results_in_body_local_frame } => {
            Analysis::BodyKinematics { common, bodies: bodies.clone(), local_frame: *express_results_in_body_local_frame }
        }
        AnalysisKind::PointKinematics { body_name, relative_to_body_name, point_name, point_m } => Analysis::PointKinematics {
            common,
            body: body_name.clone(),
            point_m: Vector3::from(*point_m),
            relative_to: relative_to_body_name.clone(),
            point_name: point_name.clone(),
        },
        AnalysisKind::Kinematics { coordinates } => Analysis::Kinematics { common, coordinates: coordinates.clone() },
        AnalysisKind::ForceReporter { include_constraint_forces } => {
            if *include_constraint_forces {
                return Err(AnalyzeError::Unsupported(format!("ForceReporter '{}': include_constraint_forces is not supported by Sinew", a.name)));
            }
            Analysis::ForceReporter { common }
        }
    }))
}

/// Load a setup's files and analyses (`StaticOptimization` entries are left
/// to the static-optimisation tool). `accelerations` chooses OpenSim's
/// forward dynamics (as OpenSim runs the setup) or the motion's own.
pub fn load(setup: &AnalyzeSetup, accelerations: Accelerations) -> Result<LoadedAnalyze, PipelineError> {
    let need = |p: &Option<std::path::PathBuf>, key: &str| {
        p.clone().ok_or_else(|| PipelineError::Analyze(AnalyzeError::Invalid(format!("{}: <{key}> is not set", setup.path.display()))))
    };
    for (p, key) in [(&setup.states_file, "states_file"), (&setup.speeds_file, "speeds_file"), (&setup.controls_file, "controls_file")] {
        if let Some(p) = p {
            return Err(AnalyzeError::Unsupported(format!(
                "{}: <{key}> {} is set; Sinew's analyses take the states from the coordinates file only",
                setup.path.display(),
                p.display()
            ))
            .into());
        }
    }
    let model_file = need(&setup.model_file, "model_file")?;
    let coordinates_file = need(&setup.coordinates_file, "coordinates_file")?;
    // The model (and the force sets, which need it) on this thread, the
    // coordinates and external loads on a second one and the analyses'
    // forces files on a third: the files are independent until the external
    // loads are resolved against the model, and the three parts take
    // similar times on the gait2392 JointReaction setup (an OpenSim force
    // table of 20-decimal numbers parses about as slowly as the model). (The
    // model's XML tree is the largest transient allocation; freed on this
    // thread, its memory serves the run that follows here.) Errors are
    // reported in the order the files are named (model first).
    let (model, tables, forces) = std::thread::scope(|s| {
        let tables = s.spawn(|| -> Result<_, PipelineError> {
            let coordinates = sinew_io::storage::read(&coordinates_file)?;
            let loads = match &setup.external_loads_file {
                None => None,
                Some(p) => {
                    let spec = sinew_io::external_loads::read(p)?;
                    let table = sinew_io::external_loads::read_data(&spec, crate::tools::tool_dir(&setup.path))?;
                    Some((spec, table))
                }
            };
            Ok((coordinates, loads))
        });
        let forces = s.spawn(|| setup.other_analyses().map(forces_table).collect::<Result<Vec<_>, _>>());
        let model = (|| -> Result<(Model, Vec<ForceElement>), PipelineError> {
            let model = sinew_io::osim::load(&model_file)?;
            let mut extra = Vec::new();
            for f in &setup.force_set_files {
                extra.extend(sinew_io::osim::load_force_set(f, &model)?);
            }
            Ok((model, extra))
        })();
        (model, crate::tools::join(tables), crate::tools::join(forces))
    });
    let (model, extra) = model?;
    let (coordinates, loads) = tables?;
    let forces = forces?;
    let loads = match loads {
        None => None,
        Some((spec, table)) => Some(ExternalLoads::new(&model, &spec, &table)?),
    };
    let mut analyses = Vec::new();
    for (a, f) in setup.other_analyses().zip(forces) {
        if let Some(x) = analysis_with(a, f)? {
            analyses.push(x);
        }
    }
    let notes = setup.skipped.iter().map(|s| format!("{s} is off and not run")).collect();
    let options = AnalyzeOptions {
        name: setup.name.clone(),
        prep: PrepOptions { lowpass_hz: setup.lowpass_hz, time_range_s: setup.time_range_s, accelerations_from_speed_spline: false, ..Default::default() },
        solve_for_equilibrium: setup.solve_for_equilibrium,
        accelerations,
        extra_forces: extra,
        replace_force_set: setup.replace_force_set,
    };
    Ok(LoadedAnalyze { model, coordinates, loads, analyses, options, notes })
}
