//! One module per subcommand; each has an `Args`/subcommand type and `run`.

pub mod analyze;
pub mod c3d;
pub mod dh;
pub mod envelope;
pub mod exo;
pub mod fk;
pub mod id;
pub mod id_study;
pub mod ik;
pub mod mechanism;
pub mod metrics;
pub mod model;
pub mod motion;
pub mod rms;
pub mod run;
pub mod run_tool;
pub mod scale;
pub mod so;
pub mod study;

/// Exit codes of `sinew` (README, "Exit codes").
#[allow(dead_code)] // OK and USAGE document codes main() returns implicitly
pub mod exit {
    /// Everything succeeded.
    pub const OK: u8 = 0;
    /// The command failed: bad input, a refused file, an I/O error.
    pub const ERROR: u8 = 1;
    /// The command line is wrong (clap's usage errors).
    pub const USAGE: u8 = 2;
    /// A study ran (or merged) but at least one job failed.
    pub const JOBS_FAILED: u8 = 3;
    /// The study's output folder is locked by another run.
    pub const LOCKED: u8 = 4;
}

/// An error with a specific exit code; `printed` when the command already
/// said everything on its last line.
#[derive(Debug)]
pub struct Failure {
    pub code: u8,
    pub message: String,
    pub printed: bool,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Failure {}
