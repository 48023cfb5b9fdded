//! `sinew ik`: inverse kinematics, from an OpenSim setup file or from flags.
//!
//! ```text
//! sinew ik --setup SETUP_IK.xml
//! sinew ik --model M.osim --markers T.trc [--tasks TASKS.xml] [--time T0 T1] --out Q.mot
//! ```
//!
//! Outputs, as OpenSim 4.6's `InverseKinematicsTool`:
//! * the coordinates `.mot` (every model coordinate, model order; rotational
//!   ones in degrees, translational in metres; time = the marker file's time
//!   column as written);
//! * `<trial>_ik_marker_errors.sto` (`total_squared_error`,
//!   `marker_error_RMS`, `marker_error_max`, m² / m) when errors are
//!   reported;
//! * `<trial>_ik_model_marker_locations.sto` (`<marker>_tx/_ty/_tz`, m) when
//!   requested;
//!
//! plus Sinew's `<trial>_ik_solver_report.sto` beside the errors: per frame
//! the iterations, flags (`converged`, `underdetermined`, `no_data`,
//! `cold_start` as 1/0), the markers observed, the minimised objective and
//! the largest point-constraint violation (m; 0 without point constraints).
//! Flagged frames are also warned about on stderr; the trial goes on.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use sinew_ik::{CoordinateTask, IkOptions, IkProblem, MarkerTask, TrialResult};
use sinew_io::ik_setup::{IkSetup, IkTaskSet};
use sinew_io::storage::StorageTable;
use sinew_model::Model;

#[derive(Args, Debug, Default)]
pub struct IkArgs {
    /// OpenSim IK setup file (InverseKinematicsTool). Paths inside resolve
    /// against its folder.
    #[arg(long, conflicts_with_all = ["model", "markers", "tasks"])]
    pub setup: Option<PathBuf>,
    /// Model (.osim), without --setup.
    #[arg(long, requires = "markers")]
    pub model: Option<PathBuf>,
    /// Marker trajectories (.trc), without --setup.
    #[arg(long, requires = "model")]
    pub markers: Option<PathBuf>,
    /// IKTaskSet file (or an IK setup whose task set is used). Without it
    /// every marker of the .trc that the model has is tracked with weight 1.
    #[arg(long)]
    pub tasks: Option<PathBuf>,
    /// Coordinate data (.mot/.sto) for `from_file` coordinate tasks
    /// (overrides the setup's coordinate_file).
    #[arg(long)]
    pub coordinates: Option<PathBuf>,
    /// Time range in seconds (overrides the setup's time_range).
    #[arg(long, num_args = 2, value_names = ["T0", "T1"], allow_negative_numbers = true)]
    pub time: Option<Vec<f64>>,
    /// Output coordinates (.mot). Required without --setup; overrides the
    /// setup's output_motion_file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Folder for the marker-error, marker-location and solver reports
    /// (default: the setup's results_directory, or the folder of --out).
    #[arg(long)]
    pub results_dir: Option<PathBuf>,
    /// Do not write the marker-error and solver reports.
    #[arg(long)]
    pub no_errors: bool,
    /// Also write the model marker locations (.sto).
    #[arg(long)]
    pub marker_locations: bool,
    /// Convergence tolerance (overrides the setup's accuracy; default 1e-5).
    #[arg(long)]
    pub accuracy: Option<f64>,
    /// Weight of constraint (lock, coupler) violations (default: infinity = exact).
    #[arg(long)]
    pub constraint_weight: Option<f64>,
    /// Print only warnings and errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Read a .trc with short rows, fewer rows than NumFrames or a NumMarkers
    /// that disagrees with its names (by default an error: a truncated file).
    #[arg(long)]
    pub allow_ragged_trc: bool,
    /// Run although the model has elements Sinew cannot simulate faithfully
    /// (refused by default); they are left out and listed in the output header.
    #[arg(long)]
    pub allow_unsupported: bool,
    /// Worker threads over the segments of trials of 128 frames or more
    /// (default: one per core). Results are identical for any count.
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Everything one IK run needs, from a setup or from flags.
struct IkJob {
    trial_name: String,
    model_file: PathBuf,
    marker_file: PathBuf,
    coordinate_file: Option<PathBuf>,
    tasks: IkTaskSet,
    time_range_s: [f64; 2],
    options: IkOptions,
    output_motion_file: Option<PathBuf>,
    results_directory: PathBuf,
    report_errors: bool,
    report_marker_locations: bool,
    quiet: bool,
    allow_ragged_trc: bool,
    /// The setup file, when there is one (an input the outputs may not replace).
    setup_file: Option<PathBuf>,
    allow_unsupported: bool,
    threads: Option<usize>,
}

pub fn run(a: IkArgs) -> anyhow::Result<()> {
    let job = match &a.setup {
        Some(setup) => {
            let s = sinew_io::ik_setup::read(setup)?;
            job_from_setup(s, &a)?
        }
        None => job_from_flags(&a)?,
    };
    run_job(job)
}

fn job_from_setup(s: IkSetup, a: &IkArgs) -> anyhow::Result<IkJob> {
    let setup = s.path.display().to_string();
    let Some(model_file) = s.model_file else {
        bail!("{setup}: <model_file> is missing or Unassigned; the IK tool needs a model");
    };
    let Some(marker_file) = s.marker_file else {
        bail!("{setup}: <marker_file> is missing or Unassigned; the IK tool needs marker data (.trc)");
    };
    let mut options = IkOptions { accuracy: s.accuracy, constraint_weight: s.constraint_weight, ..IkOptions::default() };
    override_options(&mut options, a);
    Ok(IkJob {
        trial_name: s.name,
        model_file,
        marker_file,
        coordinate_file: a.coordinates.clone().or(s.coordinate_file),
        tasks: s.tasks,
        time_range_s: time_range(a).unwrap_or(s.time_range_s),
        options,
        output_motion_file: a.out.clone().or(s.output_motion_file),
        results_directory: a.results_dir.clone().unwrap_or(s.results_directory),
        report_errors: s.report_errors && !a.no_errors,
        report_marker_locations: s.report_marker_locations || a.marker_locations,
        quiet: a.quiet,
        allow_ragged_trc: a.allow_ragged_trc,
        setup_file: Some(s.path.clone()),
        allow_unsupported: a.allow_unsupported,
        threads: a.threads,
    })
}

fn job_from_flags(a: &IkArgs) -> anyhow::Result<IkJob> {
    let (Some(model_file), Some(marker_file)) = (a.model.clone(), a.markers.clone()) else {
        bail!("give either --setup SETUP.xml, or --model M.osim --markers T.trc --out Q.mot");
    };
    let Some(out) = a.out.clone() else {
        bail!("--out Q.mot is required with --model/--markers");
    };
    let tasks = match &a.tasks {
        Some(t) => sinew_io::ik_setup::read_task_set(t)?,
        None => IkTaskSet::default(),
    };
    let mut options = IkOptions::default();
    override_options(&mut options, a);
    let results_directory = a.results_dir.clone().unwrap_or_else(|| match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    });
    Ok(IkJob {
        trial_name: out.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        model_file,
        marker_file,
        coordinate_file: a.coordinates.clone(),
        tasks,
        time_range_s: time_range(a).unwrap_or([f64::NEG_INFINITY, f64::INFINITY]),
        options,
        output_motion_file: Some(out),
        results_directory,
        report_errors: !a.no_errors,
        report_marker_locations: a.marker_locations,
        quiet: a.quiet,
        allow_ragged_trc: a.allow_ragged_trc,
        setup_file: None,
        allow_unsupported: a.allow_unsupported,
        threads: a.threads,
    })
}

fn override_options(o: &mut IkOptions, a: &IkArgs) {
    if let Some(acc) = a.accuracy {
        o.accuracy = acc;
    }
    if let Some(cw) = a.constraint_weight {
        o.constraint_weight = cw;
    }
    o.allow_unsupported = a.allow_unsupported;
}

fn time_range(a: &IkArgs) -> Option<[f64; 2]> {
    a.time.as_ref().map(|t| [t[0], t[1]])
}

fn run_job(job: IkJob) -> anyhow::Result<()> {
    let t_start = Instant::now();
    // No output may replace an input of the run.
    let mut inputs: Vec<(&str, &Path)> = vec![("model_file", job.model_file.as_path()), ("marker_file", job.marker_file.as_path())];
    if let Some(c) = &job.coordinate_file {
        inputs.push(("coordinate_file", c.as_path()));
    }
    if let Some(s) = &job.setup_file {
        inputs.push(("setup file", s.as_path()));
    }
    let mut outputs: Vec<PathBuf> = job.output_motion_file.iter().cloned().collect();
    if job.report_errors {
        outputs.push(job.results_directory.join(format!("{}_ik_marker_errors.sto", job.trial_name)));
        outputs.push(job.results_directory.join(format!("{}_ik_solver_report.sto", job.trial_name)));
    }
    if job.report_marker_locations {
        outputs.push(job.results_directory.join(format!("{}_ik_model_marker_locations.sto", job.trial_name)));
    }
    for o in &outputs {
        sinew_io::files::check_output_distinct(o, &inputs)?;
        sinew_io::files::check_writable_target(o)?;
    }
    let model = sinew_io::osim::load_with(&job.model_file, &sinew_io::osim::LoadOptions { allow_unsupported: job.allow_unsupported })
        .with_context(|| format!("loading model {}", job.model_file.display()))?;
    for d in model.dropped() {
        eprintln!("warning: left out of the model (unsupported elements allowed): {d}");
    }
    let markers = sinew_io::trc::read_with(&job.marker_file, &sinew_io::trc::TrcOptions { allow_ragged: job.allow_ragged_trc })?;
    for w in &markers.warnings {
        eprintln!("warning: {}: {w}", job.marker_file.display());
    }
    let (marker_tasks, coordinate_tasks) = build_tasks(&model, &job)?;
    let problem = IkProblem::new(&model, &markers.marker_names, &marker_tasks, &coordinate_tasks, job.options.clone())
        .with_context(|| format!("setting up IK of {} on {}", job.marker_file.display(), job.model_file.display()))?;
    for w in &problem.warnings {
        eprintln!("warning: {w}");
    }
    let range = sinew_ik::frame_range(&markers.times_s, job.time_range_s[0], job.time_range_s[1]).with_context(|| format!("{}", job.marker_file.display()))?;
    let t_solve = Instant::now();
    let trial_options = sinew_ik::TrialOptions {
        record_marker_locations: job.report_marker_locations,
        threads: job.threads.map(|n| n.clamp(1, sinew_pipeline::batch::MAX_THREADS)),
        ..sinew_ik::TrialOptions::default()
    };
    let result = sinew_ik::solve_trial_with(&model, &problem, &markers.times_s, &markers.positions_m, range, &trial_options)?;
    let solve_s = t_solve.elapsed().as_secs_f64();

    warn_flagged(&problem, &result);
    let mut written = Vec::new();
    let q_table = sinew_pipeline::outputs::ik_coordinates_table(&model, &result);
    sinew_pipeline::finite::check_table("IK", &q_table).map_err(anyhow::Error::msg)?;
    if let Some(out) = &job.output_motion_file {
        sinew_io::storage::write(out, &q_table)?;
        written.push(out.clone());
    }
    if job.report_errors {
        let p = job.results_directory.join(format!("{}_ik_marker_errors.sto", job.trial_name));
        sinew_io::storage::write(&p, &sinew_pipeline::outputs::ik_marker_errors_table(&result))?;
        written.push(p);
        let p = job.results_directory.join(format!("{}_ik_solver_report.sto", job.trial_name));
        sinew_io::storage::write(&p, &solver_table(&result))?;
        written.push(p);
    }
    if job.report_marker_locations {
        let p = job.results_directory.join(format!("{}_ik_model_marker_locations.sto", job.trial_name));
        sinew_io::storage::write(&p, &locations_table(&problem, &result))?;
        written.push(p);
    }
    if !job.quiet {
        let n = result.reports.len();
        let mean_rms = result.reports.iter().map(|r| r.rms_error_m).sum::<f64>() / n as f64;
        let worst = result.reports.iter().max_by(|a, b| a.max_error_m.total_cmp(&b.max_error_m));
        let iters: usize = result.reports.iter().map(|r| r.iterations).sum();
        eprintln!(
            "IK: {n} frames in {} segment(s), {} markers, {} unknowns: solved in {:.4} s ({:.0} frames/s, {:.1} iterations/frame); total {:.3} s",
            result.segment_starts.len() + 1,
            problem.markers.len(),
            problem.n_vars(),
            solve_s,
            n as f64 / solve_s.max(1e-12),
            iters as f64 / n as f64,
            t_start.elapsed().as_secs_f64()
        );
        if let Some(w) = worst {
            let name = w.worst_marker.map(|i| problem.markers[i].name.as_str()).unwrap_or("-");
            eprintln!(
                "IK: marker error RMS mean {:.2} mm, max {:.2} mm ({name} at t = {} s); {} flagged frames",
                1e3 * mean_rms,
                1e3 * w.max_error_m,
                w.time_s,
                result.flagged().count()
            );
        }
        for p in &written {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// The setup's tasks as IK tasks (`sinew_pipeline::tools::ik_tasks`).
fn build_tasks(model: &Model, job: &IkJob) -> anyhow::Result<(Vec<MarkerTask>, Vec<CoordinateTask>)> {
    Ok(sinew_pipeline::tools::ik_tasks(model, &job.tasks, job.coordinate_file.as_deref())?)
}

fn warn_flagged(problem: &IkProblem, result: &TrialResult) {
    const SHOWN: usize = 20;
    let flagged: Vec<_> = result.flagged().collect();
    for r in flagged.iter().take(SHOWN) {
        let what = if r.no_data {
            "no marker data: coordinates held from the previous frame".to_string()
        } else if r.underdetermined {
            format!(
                "only {} of {} markers observed: too few to determine every coordinate ({} unknowns)",
                r.n_markers_observed,
                problem.markers.len(),
                problem.n_vars()
            )
        } else {
            format!("did not converge in {} iterations", r.iterations)
        };
        eprintln!("warning: IK frame at t = {} s: {what}", r.time_s);
    }
    if flagged.len() > SHOWN {
        eprintln!("warning: ... and {} more flagged frames (see the solver report)", flagged.len() - SHOWN);
    }
}

/// OpenSim's `Kinematics` position storage: every coordinate, rotational in
/// degrees.
fn solver_table(result: &TrialResult) -> StorageTable {
    let labels = ["iterations", "converged", "underdetermined", "no_data", "cold_start", "markers_observed", "objective", "constraint_violation_m"]
        .map(String::from)
        .to_vec();
    let b = |v: bool| if v { 1.0 } else { 0.0 };
    let data = result
        .reports
        .iter()
        .map(|r| {
            vec![
                r.iterations as f64,
                b(r.converged),
                b(r.underdetermined),
                b(r.no_data),
                b(r.cold_start),
                r.n_markers_observed as f64,
                r.objective,
                r.constraint_violation_m,
            ]
        })
        .collect();
    StorageTable::new("Sinew IK solver report", false, labels, result.times_s.clone(), data)
}

fn locations_table(problem: &IkProblem, result: &TrialResult) -> StorageTable {
    let labels = problem.markers.iter().flat_map(|m| ["_tx", "_ty", "_tz"].map(|s| format!("{}{s}", m.name))).collect();
    let data = result.marker_locations_m.iter().map(|row| row.iter().flat_map(|p| [p.x, p.y, p.z]).collect()).collect();
    StorageTable::new("Model Marker Locations from IK", false, labels, result.times_s.clone(), data)
}
