//! OpenSim static-optimisation setups: an `AnalyzeTool` with a
//! `StaticOptimization` analysis.
//!
//! # Format (the parts Sinew reads)
//!
//! ```xml
//! <OpenSimDocument Version="30000">
//!   <AnalyzeTool name="subject01_walk">
//!     <model_file> ../subject01.osim </model_file>
//!     <replace_force_set> false </replace_force_set>
//!     <force_set_files> gait10dof_Reserve_Actuators.xml </force_set_files>
//!     <results_directory> Results </results_directory>
//!     <initial_time> 0.5 </initial_time>
//!     <final_time> 1.5 </final_time>
//!     <AnalysisSet><objects>
//!       <StaticOptimization name="StaticOptimization">
//!         <on> true </on>
//!         <start_time> 0.5 </start_time> <end_time> 1.5 </end_time>
//!         <step_interval> 1 </step_interval>
//!         <use_model_force_set> true </use_model_force_set>
//!         <activation_exponent> 2 </activation_exponent>
//!         <use_muscle_physiology> true </use_muscle_physiology>
//!         <optimizer_convergence_criterion> 0.0001 </optimizer_convergence_criterion>
//!       </StaticOptimization>
//!     </objects></AnalysisSet>
//!     <external_loads_file> subject01_walk_grf.xml </external_loads_file>
//!     <coordinates_file> subject01_walk_IK.mot </coordinates_file>
//!     <lowpass_cutoff_frequency_for_coordinates> 6 </lowpass_cutoff_frequency_for_coordinates>
//!   </AnalyzeTool>
//! </OpenSimDocument>
//! ```
//!
//! Relative paths resolve against the setup file's folder. Missing values
//! take OpenSim 4.6's defaults (exponent 2, muscle physiology on, filter
//! off, whole time range). A setup without an enabled `StaticOptimization`
//! analysis is an error naming the file.

use std::path::{Path, PathBuf};

use crate::IoError;
use crate::xml::{Element, parse_document};

/// The static-optimisation parts of an `AnalyzeTool` setup.
#[derive(Debug, Clone, PartialEq)]
pub struct SoSetup {
    pub path: PathBuf,
    pub name: String,
    pub model_file: Option<PathBuf>,
    pub coordinates_file: Option<PathBuf>,
    pub external_loads_file: Option<PathBuf>,
    pub force_set_files: Vec<PathBuf>,
    pub replace_force_set: bool,
    pub results_directory: PathBuf,
    /// `[t0, t1]`, s: the tool's range intersected with the analysis's.
    pub time_range_s: [f64; 2],
    /// Hz; `None` = no filtering (OpenSim filters when the value is > 0).
    pub lowpass_hz: Option<f64>,
    pub activation_exponent: f64,
    pub use_muscle_physiology: bool,
    pub use_model_force_set: bool,
    pub step_interval: usize,
    pub convergence_criterion: f64,
}

impl SoSetup {
    /// `<results_directory>/<name>_StaticOptimization_<kind>.sto`.
    pub fn output_path(&self, kind: &str) -> PathBuf {
        self.results_directory.join(format!("{}_StaticOptimization_{kind}.sto", self.name))
    }
}

pub fn read(path: &Path) -> Result<SoSetup, IoError> {
    let text = crate::files::read_input_string(path)?;
    parse(&text, path)
}

fn xml_err(path: &Path, el: &Element, msg: String) -> IoError {
    IoError::Xml { path: path.to_path_buf(), element: el.label(), msg }
}

fn num(path: &Path, el: &Element, key: &str, default: f64) -> Result<f64, IoError> {
    match el.child(key) {
        None => Ok(default),
        Some(c) if c.text.trim().is_empty() => Ok(default),
        Some(c) => c.text.trim().parse().map_err(|_| xml_err(path, c, format!("expected a number, found '{}'", c.text.trim()))),
    }
}

fn flag(path: &Path, el: &Element, key: &str, default: bool) -> Result<bool, IoError> {
    match el.child(key) {
        None => Ok(default),
        Some(c) => match c.text.trim().to_ascii_lowercase().as_str() {
            "" => Ok(default),
            "true" | "1" => Ok(true),
            "false" | "0" => Ok(false),
            t => Err(xml_err(path, c, format!("expected true or false, found '{t}'"))),
        },
    }
}

pub fn parse(text: &str, path: &Path) -> Result<SoSetup, IoError> {
    let root = parse_document(text, path)?;
    let tool = if root.name == "AnalyzeTool" { Some(&root) } else { root.child("AnalyzeTool") };
    let tool = tool.ok_or_else(|| xml_err(path, &root, format!("expected an <AnalyzeTool> with a StaticOptimization analysis, found <{}>", root.name)))?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let resolve = |t: &str| -> Option<PathBuf> {
        let t = t.trim();
        if t.is_empty() || t == "Unassigned" {
            return None;
        }
        let p = Path::new(t);
        Some(if p.is_absolute() { p.to_path_buf() } else { dir.join(p) })
    };
    let file = |key: &str| tool.child_text(key).and_then(resolve);
    let so = tool
        .child("AnalysisSet")
        .into_iter()
        .flat_map(|s| s.objects())
        .find(|a| a.name == "StaticOptimization" && !matches!(a.child_text("on"), Some("false")))
        .ok_or_else(|| xml_err(path, tool, "no enabled <StaticOptimization> analysis in <AnalysisSet>".into()))?;
    let t0 = num(path, tool, "initial_time", f64::NEG_INFINITY)?.max(num(path, so, "start_time", f64::NEG_INFINITY)?);
    let t1 = num(path, tool, "final_time", f64::INFINITY)?.min(num(path, so, "end_time", f64::INFINITY)?);
    if t0 > t1 {
        return Err(xml_err(path, tool, format!("start time {t0} s is after end time {t1} s")));
    }
    let lowpass = num(path, tool, "lowpass_cutoff_frequency_for_coordinates", -1.0)?;
    let exponent = num(path, so, "activation_exponent", 2.0)?;
    if !(exponent >= 1.0) {
        return Err(xml_err(path, so, format!("activation_exponent must be ≥ 1, found {exponent}")));
    }
    let step = num(path, so, "step_interval", 1.0)?;
    if !(step >= 1.0) || step.fract() != 0.0 {
        return Err(xml_err(path, so, format!("step_interval must be a whole number ≥ 1, found {step}")));
    }
    Ok(SoSetup {
        path: path.to_path_buf(),
        name: tool.name_attr().to_string(),
        model_file: file("model_file"),
        coordinates_file: file("coordinates_file"),
        external_loads_file: file("external_loads_file"),
        force_set_files: tool.child_text("force_set_files").unwrap_or("").split_whitespace().filter_map(resolve).collect(),
        replace_force_set: flag(path, tool, "replace_force_set", false)?,
        results_directory: file("results_directory").unwrap_or_else(|| dir.clone()),
        time_range_s: [t0, t1],
        lowpass_hz: (lowpass > 0.0).then_some(lowpass),
        activation_exponent: exponent,
        use_muscle_physiology: flag(path, so, "use_muscle_physiology", true)?,
        use_model_force_set: flag(path, so, "use_model_force_set", true)?,
        step_interval: step as usize,
        convergence_criterion: num(path, so, "optimizer_convergence_criterion", 1e-4)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_sample_and_rejects_missing_analysis() {
        let t = r#"<OpenSimDocument Version="30000"><AnalyzeTool name="w">
            <model_file>m.osim</model_file><force_set_files> r.xml  s.xml </force_set_files>
            <initial_time>0.2</initial_time><final_time>2</final_time>
            <AnalysisSet><objects><StaticOptimization name="so"><start_time>0.5</start_time><end_time>1.5</end_time>
            <activation_exponent>3</activation_exponent></StaticOptimization></objects></AnalysisSet>
            <coordinates_file>q.mot</coordinates_file><lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
            </AnalyzeTool></OpenSimDocument>"#;
        let s = parse(t, Path::new("/d/setup.xml")).unwrap();
        assert_eq!(s.model_file.as_deref(), Some(Path::new("/d/m.osim")));
        assert_eq!(s.force_set_files.len(), 2);
        assert_eq!(s.time_range_s, [0.5, 1.5]);
        assert_eq!(s.lowpass_hz, Some(6.0));
        assert_eq!(s.activation_exponent, 3.0);
        assert_eq!(s.output_path("force"), Path::new("/d/w_StaticOptimization_force.sto"));
        let bad = t.replace("StaticOptimization name", "InducedAccelerations name").replace("</StaticOptimization>", "</InducedAccelerations>");
        let e = parse(&bad, Path::new("s.xml")).unwrap_err();
        assert!(e.to_string().contains("StaticOptimization"), "{e}");
    }
}
