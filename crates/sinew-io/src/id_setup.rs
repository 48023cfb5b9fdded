//! OpenSim inverse-dynamics setup files (`InverseDynamicsTool`).
//!
//! # Format
//!
//! ```xml
//! <?xml version="1.0" encoding="UTF-8"?>
//! <OpenSimDocument Version="30000">
//!   <InverseDynamicsTool name="walk_subject">
//!     <model_file> ../subject01.osim </model_file>
//!     <results_directory> ../ID </results_directory>
//!     <time_range> 0 2.5 </time_range>
//!     <forces_to_exclude> Muscles </forces_to_exclude>
//!     <external_loads_file> subject01_walk_grf.xml </external_loads_file>
//!     <coordinates_file> subject01_walk_IK.mot </coordinates_file>
//!     <lowpass_cutoff_frequency_for_coordinates> 6 </lowpass_cutoff_frequency_for_coordinates>
//!     <output_gen_force_file> subject01_walk_ID.sto </output_gen_force_file>
//!   </InverseDynamicsTool>
//! </OpenSimDocument>
//! ```
//!
//! * The tool may also be the root element (no `OpenSimDocument`).
//! * Missing properties take OpenSim 4.6's defaults: `time_range` (−∞, ∞),
//!   `forces_to_exclude` none, `lowpass_cutoff_frequency_for_coordinates`
//!   −1 (no filtering; OpenSim filters when the value is ≥ 0),
//!   `output_gen_force_file` `inverse_dynamics.sto`, `results_directory`
//!   the setup's folder.
//! * `forces_to_exclude` is a blank-separated list of force or group names
//!   and the keywords `All`, `Actuators`, `Muscles` (keywords in any case).
//! * `coordinates_in_degrees` (written by old versions) is ignored, as
//!   OpenSim 4.6 ignores it: the `inDegrees` header of the coordinates file
//!   decides.
//! * A file name that is empty or `Unassigned` means none. Relative file
//!   names resolve against the setup file's folder (OpenSim changes into it
//!   while the tool runs). `output_gen_force_file` is a name inside
//!   `results_directory`.
//!
//! Reference: opensim-core 4.6 `OpenSim/Tools/InverseDynamicsTool.cpp`,
//! `DynamicsTool.cpp`.

use std::path::{Path, PathBuf};

use crate::IoError;
use crate::xml::{Element, parse_document, parse_number, xml_err};

/// An `InverseDynamicsTool` setup, paths resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct IdSetup {
    /// The setup file.
    pub path: PathBuf,
    /// The tool's `name` attribute.
    pub name: String,
    pub model_file: Option<PathBuf>,
    pub coordinates_file: Option<PathBuf>,
    pub external_loads_file: Option<PathBuf>,
    pub results_directory: PathBuf,
    /// File name of the generalised forces (inside `results_directory`).
    pub output_gen_force_file: String,
    /// `[t0, t1]`, s.
    pub time_range_s: [f64; 2],
    /// `lowpass_cutoff_frequency_for_coordinates` as written (Hz; < 0 = off).
    pub lowpass_cutoff_hz: f64,
    pub forces_to_exclude: Vec<String>,
    /// `joints_to_report_body_forces`.
    pub joints_to_report_body_forces: Vec<String>,
    /// `output_body_forces_file` (OpenSim's default `body_forces_at_joints.sto`).
    pub output_body_forces_file: String,
}

impl IdSetup {
    /// The low-pass cut-off if filtering is on (OpenSim: value ≥ 0).
    pub fn lowpass_hz(&self) -> Option<f64> {
        (self.lowpass_cutoff_hz >= 0.0).then_some(self.lowpass_cutoff_hz)
    }

    /// Where the generalised forces go.
    pub fn output_path(&self) -> PathBuf {
        self.results_directory.join(&self.output_gen_force_file)
    }

    /// Where the equivalent body forces at joints go.
    pub fn body_forces_path(&self) -> PathBuf {
        self.results_directory.join(&self.output_body_forces_file)
    }
}

/// Read an ID setup file.
pub fn read(path: &Path) -> Result<IdSetup, IoError> {
    let text = crate::files::read_input_string(path)?;
    parse(&text, path)
}

/// Interpret ID setup text; `path` names the file in messages and anchors
/// relative file names.
pub fn parse(text: &str, path: &Path) -> Result<IdSetup, IoError> {
    let root = parse_document(text, path)?;
    let tool = if root.name == "InverseDynamicsTool" {
        Some(&root)
    } else if root.name == "OpenSimDocument" {
        root.child("InverseDynamicsTool")
    } else {
        None
    };
    let tool = tool.ok_or_else(|| IoError::Xml {
        path: path.to_path_buf(),
        element: root.label(),
        msg: format!(
            "expected an <InverseDynamicsTool> (at the root or inside <OpenSimDocument>), found <{}>{}",
            root.name,
            if root.name == "AnalyzeTool" || root.child("AnalyzeTool").is_some() {
                " (the pre-2.2 AnalyzeTool/InverseDynamics format is not supported; open and save it with OpenSim 4 first)"
            } else {
                ""
            }
        ),
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file = |key: &str| -> Option<PathBuf> {
        let t = tool.child_text(key)?;
        if t.is_empty() || t == "Unassigned" {
            return None;
        }
        let p = Path::new(t);
        Some(if p.is_absolute() { p.to_path_buf() } else { dir.join(p) })
    };
    let words = |key: &str| -> Vec<String> { tool.child_text(key).map(|t| t.split_whitespace().map(str::to_string).collect()).unwrap_or_default() };
    let time_range_s = match tool.child("time_range") {
        None => [f64::NEG_INFINITY, f64::INFINITY],
        Some(el) => {
            let v = numbers(el, path, tool)?;
            if v.len() != 2 {
                return Err(xml_err(path, tool, el, format!("expected 2 numbers (start and end time, s), found {}", v.len())));
            }
            if v[0].is_nan() || v[1].is_nan() || v[0] > v[1] {
                return Err(xml_err(path, tool, el, format!("start time {} is after end time {}", v[0], v[1])));
            }
            [v[0], v[1]]
        }
    };
    let lowpass_cutoff_hz = match tool.child("lowpass_cutoff_frequency_for_coordinates") {
        None => -1.0,
        Some(el) => {
            let v = numbers(el, path, tool)?;
            if v.len() != 1 || v[0].is_nan() {
                return Err(xml_err(path, tool, el, "expected one number (Hz; negative = no filtering)".into()));
            }
            v[0]
        }
    };
    let output_gen_force_file = match tool.child_text("output_gen_force_file") {
        None | Some("") => "inverse_dynamics.sto".to_string(),
        Some(t) => t.to_string(),
    };
    Ok(IdSetup {
        path: path.to_path_buf(),
        name: tool.attr("name").unwrap_or("").to_string(),
        model_file: file("model_file"),
        coordinates_file: file("coordinates_file"),
        external_loads_file: file("external_loads_file"),
        results_directory: file("results_directory").unwrap_or_else(|| dir.clone()),
        output_gen_force_file,
        time_range_s,
        lowpass_cutoff_hz,
        forces_to_exclude: words("forces_to_exclude"),
        joints_to_report_body_forces: words("joints_to_report_body_forces"),
        output_body_forces_file: match tool.child_text("output_body_forces_file") {
            None | Some("") | Some("Unassigned") => "body_forces_at_joints.sto".to_string(),
            Some(t) => t.to_string(),
        },
    })
}

fn numbers(el: &Element, path: &Path, tool: &Element) -> Result<Vec<f64>, IoError> {
    el.text.split_whitespace().map(|t| parse_number(t).ok_or_else(|| xml_err(path, tool, el, format!("expected numbers, found '{t}'")))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"<?xml version='1.0' encoding='UTF-8'?>
<OpenSimDocument Version="30000">
	<InverseDynamicsTool name="walk_subject">
		<model_file> ../subject01.osim </model_file>
		<results_directory> ../ID </results_directory>
		<time_range> 0 2.5</time_range>
		<forces_to_exclude> Muscles</forces_to_exclude>
		<external_loads_file> subject01_walk_grf.xml </external_loads_file>
		<coordinates_file> subject01_walk_IK.mot </coordinates_file>
		<lowpass_cutoff_frequency_for_coordinates> 6 </lowpass_cutoff_frequency_for_coordinates>
		<output_gen_force_file> subject01_walk_ID.sto </output_gen_force_file>
		<joints_to_report_body_forces />
		<output_body_forces_file />
	</InverseDynamicsTool>
</OpenSimDocument>"#;

    #[test]
    fn reads_the_gait_setup() {
        let s = parse(SAMPLE, Path::new("/data/id/setup.xml")).unwrap();
        assert_eq!(s.name, "walk_subject");
        assert_eq!(s.model_file.as_deref(), Some(Path::new("/data/id/../subject01.osim")));
        assert_eq!(s.coordinates_file.as_deref(), Some(Path::new("/data/id/subject01_walk_IK.mot")));
        assert_eq!(s.external_loads_file.as_deref(), Some(Path::new("/data/id/subject01_walk_grf.xml")));
        assert_eq!(s.output_path(), Path::new("/data/id/../ID/subject01_walk_ID.sto"));
        assert_eq!(s.time_range_s, [0.0, 2.5]);
        assert_eq!(s.lowpass_hz(), Some(6.0));
        assert_eq!(s.forces_to_exclude, vec!["Muscles".to_string()]);
        assert!(s.joints_to_report_body_forces.is_empty());
    }

    #[test]
    fn defaults_and_root_tool() {
        let s = parse("<InverseDynamicsTool><model_file>m.osim</model_file></InverseDynamicsTool>", Path::new("s.xml")).unwrap();
        assert_eq!(s.lowpass_hz(), None);
        assert_eq!(s.time_range_s, [f64::NEG_INFINITY, f64::INFINITY]);
        assert_eq!(s.output_gen_force_file, "inverse_dynamics.sto");
        assert_eq!(s.results_directory, Path::new("."));
        assert!(s.external_loads_file.is_none());
    }

    #[test]
    fn errors_name_the_element() {
        let e = parse("<InverseDynamicsTool><time_range>0 x</time_range></InverseDynamicsTool>", Path::new("s.xml")).unwrap_err();
        assert!(e.to_string().contains("time_range"), "{e}");
        let e = parse("<InverseDynamicsTool><time_range>2 1</time_range></InverseDynamicsTool>", Path::new("s.xml")).unwrap_err();
        assert!(e.to_string().contains("after"), "{e}");
        let e = parse("<OpenSimDocument><InverseKinematicsTool/></OpenSimDocument>", Path::new("s.xml")).unwrap_err();
        assert!(e.to_string().contains("expected an <InverseDynamicsTool>"), "{e}");
    }
}
