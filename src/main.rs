//! `sinew`: the command-line front end.

/// `eprintln!` that writes its line in one call. Standard error is
/// unbuffered, so `std`'s macro hands the kernel each formatted piece on
/// its own: 23 `write`s for the IK summary line. This one formats the
/// line first. A failed write to standard error is ignored (there is
/// nowhere left to report it).
macro_rules! eprintln {
    () => {{
        use std::io::Write as _;
        let _ = std::io::stderr().write_all(b"\n");
    }};
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let mut line = format!($($arg)*);
        line.push('\n');
        let _ = std::io::stderr().write_all(line.as_bytes());
    }};
}

mod alloc;
mod commands;

use clap::{Args, FromArgMatches, Parser, Subcommand};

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

/// The command line, parsed.
///
/// clap describes every subcommand before it parses (its derive builds the
/// whole tree: about 0.4 M instructions and a page fault for each
/// subcommand's code, a tenth of a short `sinew model info`). A command
/// line that names one of the commands below, with arguments and no call
/// for help, is parsed against that command alone: the same arguments, the
/// same values and the same errors (a unit test compares the two trees).
/// Everything else — help, `--version`, a bare command, the rarer
/// commands — goes through the whole tree.
fn parse_cli() -> Cli {
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let help = |a: &std::ffi::OsString| a == "-h" || a == "--help" || a == "help";
    if args.len() > 2
        && !args[2..].iter().any(help)
        && let Some(sub) = args[1].to_str().and_then(one_command)
    {
        let cmd = clap::Command::new("sinew").subcommand_required(true).subcommand(sub);
        return cmd.try_get_matches_from(&args).and_then(|m| Cli::from_arg_matches(&m)).unwrap_or_else(|e| e.exit());
    }
    Cli::parse()
}

/// clap's description of the command `name` alone, as [`Command`] derives
/// it (for the commands [`parse_cli`] parses on their own).
fn one_command(name: &str) -> Option<clap::Command> {
    use clap::Command as C;
    Some(match name {
        "ik" => commands::ik::IkArgs::augment_args(C::new("ik")),
        "id" => commands::id::IdArgs::augment_args(C::new("id")),
        "so" => commands::so::SoArgs::augment_args(C::new("so")),
        "analyze" => commands::analyze::AnalyzeArgs::augment_args(C::new("analyze")),
        "scale" => commands::scale::ScaleArgs::augment_args(C::new("scale")),
        "run-tool" => commands::run_tool::RunToolArgs::augment_args(C::new("run-tool")),
        "fk" => commands::fk::FkArgs::augment_args(C::new("fk")),
        "run" => commands::run::RunArgs::augment_args(C::new("run")),
        "job-worker" => commands::run::JobWorkerArgs::augment_args(C::new("job-worker")),
        "model" => commands::model::ModelCmd::augment_subcommands(C::new("model").subcommand_required(true).arg_required_else_help(true)),
        _ => return None,
    })
}

fn main() -> std::process::ExitCode {
    alloc::keep_freed_memory();
    let cli = parse_cli();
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

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// An argument as clap sees it: id, flags, value count and parser.
    fn shape(a: &clap::Arg) -> String {
        format!(
            "{} {:?} {:?} {:?} {:?} {} {:?} {:?} {:?}",
            a.get_id(),
            a.get_long(),
            a.get_short(),
            a.get_num_args(),
            a.get_action(),
            a.is_required_set(),
            a.get_default_values(),
            a.get_value_names(),
            a.get_value_parser().type_id()
        )
    }

    fn describe(c: &clap::Command) -> Vec<String> {
        let mut out: Vec<String> = c.get_arguments().map(shape).collect();
        out.push(format!("subcommand required {}, help without arguments {}", c.is_subcommand_required_set(), c.is_arg_required_else_help_set()));
        for g in c.get_groups() {
            out.push(format!("group {} {:?}", g.get_id(), g.get_args().collect::<Vec<_>>()));
        }
        for s in c.get_subcommands() {
            out.push(format!("subcommand {}", s.get_name()));
            out.extend(describe(s).into_iter().map(|l| format!("  {l}")));
        }
        out
    }

    #[test]
    fn each_command_alone_is_the_command_of_the_whole_tree() {
        let full = super::Cli::command();
        let mut checked = 0;
        for sub in full.get_subcommands() {
            let Some(alone) = super::one_command(sub.get_name()) else { continue };
            assert_eq!(alone.get_name(), sub.get_name());
            assert_eq!(describe(&alone), describe(sub), "sinew {}", sub.get_name());
            checked += 1;
        }
        assert_eq!(checked, 10, "every command of one_command is a subcommand of the tree");
        assert!(super::one_command("no-such-command").is_none());
    }
}
