//! One module per subcommand; each has an `Args`/subcommand type and `run`.

pub mod dh;
pub mod fk;
pub mod metrics;
pub mod model;
pub mod report;
pub mod rms;
pub mod run;
pub mod so;
pub mod study;
pub mod ik;
pub mod run_tool;
pub mod scale;
pub mod id;
pub mod id_study;
pub mod exo;
pub mod motion;
pub mod c3d;
pub mod mechanism;
pub mod paper_report;
