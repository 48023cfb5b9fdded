//! `sinew run-tool SETUP.xml`: run an OpenSim tool setup file, choosing the
//! tool by its element (`<OpenSimDocument><InverseKinematicsTool>…`), as
//! `opensim-cmd run-tool` does.
//!
//! To support another tool, add one arm to the `match` in [`run`] that calls
//! that command's `run_setup`.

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
const SUPPORTED: &[&str] = &["InverseKinematicsTool", "InverseDynamicsTool", "AnalyzeTool (StaticOptimization)"];

pub fn run(a: RunToolArgs) -> anyhow::Result<()> {
    let tool = tool_element_name(&a.setup)?;
    match tool.as_str() {
        "InverseKinematicsTool" => super::ik::run(super::ik::IkArgs { setup: Some(a.setup.clone()), allow_unsupported: a.allow_unsupported, ..Default::default() }),
        "InverseDynamicsTool" => super::id::run(super::id::IdArgs { setup: Some(a.setup.clone()), allow_unsupported: a.allow_unsupported, ..Default::default() }),
        "AnalyzeTool" => super::so::run(super::so::SoArgs {
            setup: Some(a.setup.clone()),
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
            allow_unsupported: a.allow_unsupported,
        }),
        other => bail!(
            "{}: <{other}> is not a tool `sinew run-tool` can run (supported: {})",
            a.setup.display(),
            SUPPORTED.join(", ")
        ),
    }
}

/// The element name of the tool in an OpenSim setup document: the first
/// element inside `OpenSimDocument`, or the root element itself.
pub fn tool_element_name(path: &Path) -> anyhow::Result<String> {
    let text =
        std::fs::read_to_string(path).map_err(|source| sinew_io::IoError::Read { path: path.to_path_buf(), source })?;
    let root = sinew_io::xml::parse_document(&text, path)?;
    if root.name == "OpenSimDocument" {
        match root.children.first() {
            Some(c) => Ok(c.name.clone()),
            None => bail!(
                "{}: empty <OpenSimDocument>: expected a tool element such as <InverseKinematicsTool>",
                path.display()
            ),
        }
    } else {
        Ok(root.name)
    }
}
