//! `sinew run-tool SETUP.xml`: run an OpenSim tool setup file, choosing the
//! tool by its element (`<OpenSimDocument><InverseKinematicsTool>…`), as
//! `opensim-cmd run-tool` does.
//!
//! To support another tool, add one arm to the `match` in [`run`] that calls
//! that command's entry point.

use std::path::{Path, PathBuf};

use anyhow::bail;
use clap::Args;

#[derive(Args, Debug)]
pub struct RunToolArgs {
    /// OpenSim tool setup file (.xml).
    pub setup: PathBuf,
    /// Run although the model has elements Sinew cannot simulate faithfully
    /// (refused by default); they are left out and listed in the output headers.
    #[arg(long)]
    pub allow_unsupported: bool,
}

/// The tools `run-tool` knows, for messages.
const SUPPORTED: &[&str] = &[
    "InverseKinematicsTool",
    "InverseDynamicsTool",
    "AnalyzeTool (StaticOptimization, JointReaction, MuscleAnalysis, BodyKinematics, PointKinematics, Kinematics, ForceReporter)",
    "ScaleTool",
];

pub fn run(a: RunToolArgs) -> anyhow::Result<()> {
    let tool = tool_element_name(&a.setup)?;
    match tool.as_str() {
        "InverseKinematicsTool" => {
            super::ik::run(super::ik::IkArgs { setup: Some(a.setup.clone()), allow_unsupported: a.allow_unsupported, ..Default::default() })
        }
        "InverseDynamicsTool" => {
            super::id::run(super::id::IdArgs { setup: Some(a.setup.clone()), allow_unsupported: a.allow_unsupported, ..Default::default() })
        }
        "ScaleTool" => super::scale::run_setup(&a.setup),
        "AnalyzeTool" => run_analyze_tool(&a.setup, a.allow_unsupported),
        other => bail!("{}: <{other}> is not a tool `sinew run-tool` can run (supported: {})", a.setup.display(), SUPPORTED.join(", ")),
    }
}

/// An AnalyzeTool setup: static optimisation if the set has one, then the
/// other analyses (an analysis Sinew does not implement fails the setup,
/// naming it, before anything runs).
fn run_analyze_tool(setup: &Path, allow_unsupported: bool) -> anyhow::Result<()> {
    let s = sinew_io::analyze_setup::read(setup)?;
    for n in &s.skipped {
        eprintln!("note: {n} is off and not run");
    }
    let so = s.has_static_optimization();
    let others = s.other_analyses().count() > 0;
    if !so && !others {
        bail!("{}: the AnalyzeTool has no enabled analysis", setup.display());
    }
    if so {
        run_so(setup, allow_unsupported)?;
    }
    if others {
        super::analyze::run_setup(setup)?;
    }
    Ok(())
}

fn run_so(setup: &Path, allow_unsupported: bool) -> anyhow::Result<()> {
    super::so::run(super::so::SoArgs {
        setup: Some(setup.to_path_buf()),
        model: None,
        coordinates: None,
        external_loads: None,
        actuators: Vec::new(),
        auto_reserves: None,
        lowpass_hz: None,
        time: None,
        exponent: 2.0,
        deprecated_thelen: false,
        out_dir: None,
        name: None,
        threads: None,
        include_passive: false,
        volume_weighted: false,
        moment_matching: None,
        skip_check: false,
        allow_unsupported,
    })
}

/// The element name of the tool in an OpenSim setup document: the first
/// element inside `OpenSimDocument`, or the root element itself.
pub fn tool_element_name(path: &Path) -> anyhow::Result<String> {
    let text = sinew_io::files::read_input_string(path)?;
    let root = sinew_io::xml::parse_document(&text, path)?;
    if root.name == "OpenSimDocument" {
        match root.children.first() {
            Some(c) => Ok(c.name.to_string()),
            None => bail!("{}: empty <OpenSimDocument>: expected a tool element such as <InverseKinematicsTool>", path.display()),
        }
    } else {
        Ok(root.name.into_owned())
    }
}
