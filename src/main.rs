//! `sinew`: the command-line front end.

mod alloc;
mod commands;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "sinew", version, about = "Musculoskeletal analysis: IK, ID and SO on OpenSim models")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Model inspection.
    #[command(subcommand)]
    Model(commands::model::ModelCmd),
    /// Marker trajectories (.trc) of a model driven by coordinates (.mot).
    Fk(commands::fk::FkArgs),
    /// Static optimisation (muscle activations and forces).
    So(commands::so::SoArgs),
    /// OpenSim's analyses: joint reactions, muscle analysis, body and point kinematics, force reporter (AnalyzeTool setup or flags).
    Analyze(commands::analyze::AnalyzeArgs),
    /// Design envelope of the joint drives: peak/RMS torque, speed, power, work per cycle, torque–speed envelope (CSV, Markdown, SVG/PNG).
    Envelope(commands::envelope::EnvelopeArgs),
    /// Run the bundled demo study (gait walk unloaded and with a 20 kg backpack, arm26) into outputs/demo/.
    Demo(commands::run::DemoArgs),
    /// Run a study: every trial and load condition through IK → ID → SO, in parallel.
    Run(commands::run::RunArgs),
    /// RMS muscle forces per muscle and muscle group (CSV and Markdown).
    Rms(commands::rms::RmsArgs),
    /// Pre-flight checks of a study: units, names, gaps, time ranges, filter, GRF.
    Check(commands::study::CheckArgs),
    /// Combine shard summaries into one table.
    Merge(commands::study::MergeArgs),
    /// Coordinates file (.mot) on a model's coordinates from a range-of-motion spec (linear/cubic/quintic).
    Motion(commands::motion::MotionArgs),
    /// Exoskeleton vs end-effector (Han, Feng & Zhu): joint torques, hand force (τ = Jᵀ F), 40 N·m check, endpoint similarity.
    Mechanism(commands::mechanism::MechanismArgs),
    /// Trajectory similarity (Fréchet, R², RMSE) and the check of Han, Feng & Zhu's tables.
    #[command(subcommand)]
    Metrics(commands::metrics::MetricsCmd),
    /// Denavit-Hartenberg chains: forward kinematics, .osim export, the upper-limb arm paper's algebra check.
    #[command(subcommand)]
    Dh(commands::dh::DhCmd),
    /// Joint trajectory profiles (cubic, quintic, minimum jerk) from a range-of-motion spec.
    Trajectory(commands::dh::TrajectoryArgs),
    /// Report every frame and joint of a motion outside a range-of-motion spec.
    CheckRom(commands::dh::CheckRomArgs),
    /// Inverse kinematics: coordinates from marker trajectories (OpenSim IK setup or flags).
    Ik(commands::ik::IkArgs),
    /// Subject-specific model: OpenSim's ScaleTool (measurements, manual scales, marker placer).
    Scale(commands::scale::ScaleArgs),
    /// Run an OpenSim tool setup file (InverseKinematicsTool, InverseDynamicsTool, AnalyzeTool, ScaleTool).
    RunTool(commands::run_tool::RunToolArgs),
    /// Inverse dynamics: generalised forces from coordinates and external loads (OpenSim ID setup or flags).
    Id(commands::id::IdArgs),
    /// Inverse dynamics of an unloaded and a loaded condition side by side (CSV, peaks, SVG/PNG).
    IdStudy(commands::id_study::IdStudyArgs),
    /// Lower-limb exoskeleton study: anthropometric model, load carriage, zero-force co-simulation.
    #[command(subcommand)]
    Exo(commands::exo::ExoCmd),
    /// C3D motion-capture files: convert markers and force plates to .trc, GRF .mot and ExternalLoads.
    #[command(subcommand)]
    C3d(commands::c3d::C3dCmd),
    /// Internal: one job of `sinew run` in its own process (job as JSON on stdin).
    #[command(hide = true)]
    JobWorker(commands::run::JobWorkerArgs),
}

fn main() -> std::process::ExitCode {
    alloc::keep_freed_memory();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model(c) => commands::model::run(c),
        Command::Fk(a) => commands::fk::run(a),
        Command::Motion(a) => commands::motion::run(a),
        Command::Mechanism(a) => commands::mechanism::run(a),
        Command::So(a) => commands::so::run(a),
        Command::Analyze(a) => commands::analyze::run(a),
        Command::Envelope(a) => commands::envelope::run(a),
        Command::Run(a) => commands::run::run(a),
        Command::Demo(a) => commands::run::demo(a),
        Command::Rms(a) => commands::rms::run(a),
        Command::Check(a) => commands::study::check(a),
        Command::Merge(a) => commands::study::merge(a),
        Command::Metrics(c) => commands::metrics::run(c),
        Command::Dh(c) => commands::dh::run(c),
        Command::Trajectory(a) => commands::dh::run_trajectory(a),
        Command::CheckRom(a) => commands::dh::run_check_rom(a),
        Command::Ik(a) => commands::ik::run(a),
        Command::Scale(a) => commands::scale::run(a),
        Command::RunTool(a) => commands::run_tool::run(a),
        Command::Id(a) => commands::id::run(a),
        Command::IdStudy(a) => commands::id_study::run(a),
        Command::Exo(c) => commands::exo::run(c),
        Command::C3d(c) => commands::c3d::run(c),
        Command::JobWorker(a) => commands::run::job_worker(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            if let Some(f) = e.downcast_ref::<commands::Failure>() {
                if !f.printed {
                    eprintln!("error: {f}");
                }
                return std::process::ExitCode::from(f.code);
            }
            // The message and its causes; a cause the message already ends
            // with (`cannot read: {source}`) is not repeated.
            let mut text = String::new();
            for c in e.chain() {
                let t = c.to_string();
                if text.ends_with(&t) {
                    continue;
                }
                if !text.is_empty() {
                    text.push_str(": ");
                }
                text.push_str(&t);
            }
            eprintln!("error: {text}");
            let locked = e.chain().any(|c| matches!(c.downcast_ref::<sinew_pipeline::PipelineError>(), Some(sinew_pipeline::PipelineError::Locked { .. })));
            std::process::ExitCode::from(if locked { commands::exit::LOCKED } else { commands::exit::ERROR })
        }
    }
}
