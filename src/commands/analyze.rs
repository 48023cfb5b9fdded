//! `sinew analyze`: OpenSim's AnalyzeTool analyses, from a setup or flags.
//!
//! ```text
//! sinew analyze --setup SETUP.xml [--accelerations motion] [--out-dir DIR] [--time T0 T1]
//! sinew analyze --model M.osim --coordinates Q.mot [--external-loads EL.xml] [--actuators F.xml]...
//!     [--joint-reaction JOINT[:child|parent[:FRAME]]]... [--forces-file SO_force.sto]
//!     [--muscle-analysis] [--moment-arms COORD,...] [--body-kinematics] [--kinematics] [--force-reporter]
//!     [--point NAME:BODY:X,Y,Z[:RELATIVE_TO]]... [--no-equilibrium] [--step N] [--lowpass-hz F]
//!     [--time T0 T1] [--accelerations forward-dynamics|motion] --out-dir DIR [--name NAME]
//! ```
//!
//! Writes one `.sto` per output, named as OpenSim names them
//! (`<name>_<analysis>_<what>.sto`). Accelerations are OpenSim's forward
//! dynamics of the applied forces unless `--accelerations motion`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use nalgebra::Vector3;
use sinew_analyze::Accelerations;
use sinew_analyze::tool::{Analysis, AnalyzeOptions, Common};
use sinew_id::external_loads::ExternalLoads;
use sinew_id::preprocess::PrepOptions;
use sinew_pipeline::analyze_setup::LoadedAnalyze;

#[derive(Clone, Copy, Debug, Default, ValueEnum)]
pub enum AccelerationsArg {
    /// OpenSim's AnalyzeTool: forward dynamics of the applied forces.
    #[default]
    ForwardDynamics,
    /// The second derivative of the coordinates' spline.
    Motion,
}

#[derive(Args, Debug, Default)]
pub struct AnalyzeArgs {
    /// OpenSim AnalyzeTool setup (paths resolve against its folder).
    #[arg(long, conflicts_with_all = ["model", "coordinates"])]
    pub setup: Option<PathBuf>,
    #[arg(long, requires = "coordinates")]
    pub model: Option<PathBuf>,
    /// Coordinates (.mot/.sto).
    #[arg(long, requires = "model")]
    pub coordinates: Option<PathBuf>,
    /// ExternalLoads file (.xml); its data file is found beside it.
    #[arg(long)]
    pub external_loads: Option<PathBuf>,
    /// Extra actuators (OpenSim ForceSet file); repeatable.
    #[arg(long)]
    pub actuators: Vec<PathBuf>,
    /// JointReaction entry JOINT[:child|parent[:FRAME]] (FRAME: ground, child, parent or a body; default child:ground); repeatable.
    #[arg(long)]
    pub joint_reaction: Vec<String>,
    /// Actuator forces for the joint reactions (e.g. SO's _force.sto).
    #[arg(long)]
    pub forces_file: Option<PathBuf>,
    /// MuscleAnalysis of every muscle.
    #[arg(long)]
    pub muscle_analysis: bool,
    /// Coordinates for the MuscleAnalysis moment arms and moments (comma-separated; default all).
    #[arg(long, value_delimiter = ',')]
    pub moment_arms: Vec<String>,
    /// BodyKinematics of every body and the whole-body centre of mass.
    #[arg(long)]
    pub body_kinematics: bool,
    /// Express BodyKinematics velocities and accelerations in the bodies' frames.
    #[arg(long)]
    pub body_local: bool,
    /// PointKinematics NAME:BODY:X,Y,Z[:RELATIVE_TO] (point in the body frame, m); repeatable.
    #[arg(long, allow_hyphen_values = true)]
    pub point: Vec<String>,
    /// Kinematics (q, u, udot).
    #[arg(long)]
    pub kinematics: bool,
    /// ForceReporter.
    #[arg(long)]
    pub force_reporter: bool,
    /// Fibre lengths at their defaults instead of at equilibrium (without --setup).
    #[arg(long)]
    pub no_equilibrium: bool,
    /// Record every n-th row (and the first and last), without --setup.
    #[arg(long, default_value_t = 1)]
    pub step: usize,
    /// Angles in radians (default degrees, OpenSim's in_degrees), without --setup.
    #[arg(long)]
    pub radians: bool,
    /// Low-pass cut-off for the coordinates, Hz.
    #[arg(long)]
    pub lowpass_hz: Option<f64>,
    #[arg(long, num_args = 2, value_names = ["T0", "T1"], allow_negative_numbers = true)]
    pub time: Option<Vec<f64>>,
    /// Where the accelerations come from.
    #[arg(long, value_enum, default_value_t)]
    pub accelerations: AccelerationsArg,
    /// Output folder (default: the setup's results_directory).
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Output name prefix (default: the setup's name, else the coordinates file stem).
    #[arg(long)]
    pub name: Option<String>,
}

fn common(name: &str, a: &AnalyzeArgs) -> Common {
    Common { name: name.to_string(), on: true, step_interval: a.step.max(1), in_degrees: !a.radians }
}

fn parse_point(s: &str) -> anyhow::Result<Analysis> {
    let p: Vec<&str> = s.split(':').collect();
    if p.len() != 3 && p.len() != 4 {
        bail!("--point '{s}': expected NAME:BODY:X,Y,Z[:RELATIVE_TO]");
    }
    let v: Vec<f64> =
        p[2].split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().with_context(|| format!("--point '{s}': X,Y,Z must be numbers"))?;
    if v.len() != 3 {
        bail!("--point '{s}': X,Y,Z must be three numbers");
    }
    Ok(Analysis::PointKinematics {
        common: Common { name: format!("PointKinematics_{}", p[0]), ..Default::default() },
        body: p[1].to_string(),
        point_m: Vector3::new(v[0], v[1], v[2]),
        relative_to: p.get(3).copied().unwrap_or("none").to_string(),
        point_name: p[0].to_string(),
    })
}

/// Load what the arguments name; returns the loaded run and the output folder.
fn load(a: &AnalyzeArgs) -> anyhow::Result<(LoadedAnalyze, PathBuf)> {
    let acc = match a.accelerations {
        AccelerationsArg::ForwardDynamics => Accelerations::ForwardDynamics,
        AccelerationsArg::Motion => Accelerations::Motion,
    };
    let (mut loaded, out) = if let Some(setup) = &a.setup {
        let s = sinew_io::analyze_setup::read(setup)?;
        if s.other_analyses().next().is_none() {
            bail!("{}: no enabled analysis other than StaticOptimization (use `sinew so` or `sinew run-tool` for that)", setup.display());
        }
        let out = a.out_dir.clone().unwrap_or_else(|| s.results_directory.clone());
        (sinew_pipeline::analyze_setup::load(&s, acc)?, out)
    } else {
        let (Some(mp), Some(cp)) = (&a.model, &a.coordinates) else { bail!("give --setup SETUP.xml, or --model M.osim --coordinates Q.mot") };
        let Some(out) = a.out_dir.clone() else { bail!("--out-dir DIR is required without --setup") };
        let model = sinew_io::osim::load(mp)?;
        let coordinates = sinew_io::storage::read(cp)?;
        let mut extra = Vec::new();
        for f in &a.actuators {
            extra.extend(sinew_io::osim::load_force_set(f, &model)?);
        }
        let loads = match &a.external_loads {
            None => None,
            Some(p) => {
                let spec = sinew_io::external_loads::read(p)?;
                let table = sinew_io::external_loads::read_data(&spec, p.parent().unwrap_or(std::path::Path::new(".")))?;
                Some(ExternalLoads::new(&model, &spec, &table)?)
            }
        };
        let mut analyses = Vec::new();
        if a.kinematics {
            analyses.push(Analysis::Kinematics { common: common("Kinematics", a), coordinates: vec!["all".into()] });
        }
        if !a.joint_reaction.is_empty() {
            let forces = a.forces_file.as_ref().map(|p| sinew_io::storage::read(p)).transpose()?;
            let reactions = a
                .joint_reaction
                .iter()
                .map(|s| {
                    let p: Vec<&str> = s.split(':').collect();
                    (p[0].to_string(), p.get(1).copied().unwrap_or("child").to_string(), p.get(2).copied().unwrap_or("ground").to_string())
                })
                .collect();
            analyses.push(Analysis::JointReaction { common: common("JointReaction", a), forces, reactions });
        } else if a.forces_file.is_some() {
            bail!("--forces-file is for the joint reactions: add --joint-reaction JOINT");
        }
        if a.muscle_analysis {
            let coords = if a.moment_arms.is_empty() { vec!["all".to_string()] } else { a.moment_arms.clone() };
            analyses.push(Analysis::MuscleAnalysis {
                common: common("MuscleAnalysis", a),
                muscles: vec!["all".into()],
                coordinates: coords,
                compute_moments: true,
            });
        }
        if a.body_kinematics {
            analyses.push(Analysis::BodyKinematics { common: common("BodyKinematics", a), bodies: vec!["all".into()], local_frame: a.body_local });
        }
        for s in &a.point {
            let mut p = parse_point(s)?;
            if let Analysis::PointKinematics { common: c, .. } = &mut p {
                c.step_interval = a.step.max(1);
            }
            analyses.push(p);
        }
        if a.force_reporter {
            analyses.push(Analysis::ForceReporter { common: common("ForceReporter", a) });
        }
        if analyses.is_empty() {
            bail!("no analysis asked for: give --joint-reaction, --muscle-analysis, --body-kinematics, --point, --kinematics or --force-reporter");
        }
        let name = a.name.clone().unwrap_or_else(|| cp.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "analyze".into()));
        let options = AnalyzeOptions {
            name,
            prep: PrepOptions { lowpass_hz: a.lowpass_hz, ..Default::default() },
            solve_for_equilibrium: !a.no_equilibrium,
            accelerations: acc,
            extra_forces: extra,
            replace_force_set: false,
        };
        (LoadedAnalyze { model, coordinates, loads, analyses, options, notes: Vec::new() }, out)
    };
    if let Some(n) = &a.name {
        loaded.options.name = n.clone();
    }
    if let Some(t) = &a.time {
        if t[0].is_nan() || t[1].is_nan() || t[0] > t[1] {
            bail!("--time {} {}: start must not be after end", t[0], t[1]);
        }
        loaded.options.prep.time_range_s = [t[0], t[1]];
    }
    if let Some(f) = a.lowpass_hz {
        loaded.options.prep.lowpass_hz = Some(f);
    }
    Ok((loaded, out))
}

pub fn run(a: AnalyzeArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let (loaded, out) = load(&a)?;
    let t0 = Instant::now();
    let r = loaded.run()?;
    let secs = t0.elapsed().as_secs_f64();
    sinew_pipeline::stages::analyze::write_outputs(&r, &out)?;
    // The notes and the summary in one write (stderr is unbuffered).
    let mut text = String::new();
    for n in &r.notes {
        text.push_str(&format!("note: {n}\n"));
    }
    text.push_str(&format!(
        "analyses: {} ({}) on {} frames in {:.5} s ({:.0} frames/s; {:.4} s with loading); wrote {} file(s) to {}\n",
        loaded.analyses.len(),
        loaded.analyses.iter().map(|x| format!("{} '{}'", x.type_name(), x.common().name)).collect::<Vec<_>>().join(", "),
        r.frames,
        secs,
        r.frames as f64 / secs.max(1e-9),
        start.elapsed().as_secs_f64(),
        r.outputs.len(),
        out.display()
    ));
    eprint!("{text}");
    // The process ends after this command: the model, tables and results
    // go back to the system with it instead of being freed block by block
    // (about 1 ms of the gait2392 JointReaction process).
    std::mem::forget((loaded, r));
    Ok(())
}

/// `sinew run-tool` entry point for the analyses of an `AnalyzeTool` setup.
pub fn run_setup(setup: &std::path::Path) -> anyhow::Result<()> {
    run(AnalyzeArgs { setup: Some(setup.to_path_buf()), step: 1, ..Default::default() })
}
