//! OpenSim `AnalyzeTool` setups: the tool's files and settings and every
//! analysis of its `AnalysisSet`.
//!
//! # Format (the parts Sinew reads)
//!
//! ```xml
//! <OpenSimDocument Version="40000">
//!   <AnalyzeTool name="subject01">
//!     <model_file>subject01.osim</model_file>
//!     <replace_force_set>false</replace_force_set>
//!     <force_set_files>reserves.xml</force_set_files>
//!     <results_directory>Results</results_directory>
//!     <initial_time>0.7</initial_time> <final_time>0.9</final_time>
//!     <solve_for_equilibrium_for_auxiliary_states>true</solve_for_equilibrium_for_auxiliary_states>
//!     <AnalysisSet name="Analyses"><objects>
//!       <JointReaction name="JointReaction">
//!         <on>true</on> <step_interval>10</step_interval> <in_degrees>true</in_degrees>
//!         <forces_file>subject01_StaticOptimization_force.sto</forces_file>
//!         <joint_names> knee_r hip_r</joint_names>
//!         <apply_on_bodies> child parent</apply_on_bodies>
//!         <express_in_frame> ground child</express_in_frame>
//!       </JointReaction>
//!       <MuscleAnalysis name="MuscleAnalysis">
//!         <muscle_list> all</muscle_list>
//!         <moment_arm_coordinate_list> knee_angle_r</moment_arm_coordinate_list>
//!         <compute_moments>true</compute_moments>
//!       </MuscleAnalysis>
//!       <BodyKinematics name="BodyKinematics"><bodies> all</bodies></BodyKinematics>
//!       <PointKinematics name="PointKinematics">
//!         <body_name>calcn_r</body_name> <relative_to_body_name>none</relative_to_body_name>
//!         <point_name>heel</point_name> <point> -0.02 0.02 0</point>
//!       </PointKinematics>
//!       <Kinematics name="Kinematics"/>
//!       <ForceReporter name="ForceReporter"/>
//!     </objects></AnalysisSet>
//!     <external_loads_file>grf.xml</external_loads_file>
//!     <coordinates_file>subject01_walk1_ik.mot</coordinates_file>
//!     <lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
//!   </AnalyzeTool>
//! </OpenSimDocument>
//! ```
//!
//! Relative paths resolve against the setup file's folder (OpenSim 4.6
//! changes into it). `<defaults>` (template objects) are ignored. Missing
//! values take OpenSim 4.6's defaults. An analysis type Sinew does not
//! implement is an error naming it and its line; one that is off
//! (`<on>false</on>`) is listed in [`AnalyzeSetup::skipped`] instead, as
//! OpenSim would not run it either.

use std::path::{Path, PathBuf};

use crate::IoError;
use crate::xml::{Element, parse_document};

/// The analyses Sinew implements (besides `StaticOptimization`, run by the
/// static-optimisation tool).
pub const SUPPORTED: &[&str] = &["JointReaction", "MuscleAnalysis", "BodyKinematics", "PointKinematics", "Kinematics", "ForceReporter", "StaticOptimization"];

/// What one analysis asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalysisKind {
    /// Run by the static-optimisation tool ([`crate::so_setup`]).
    StaticOptimization,
    JointReaction {
        forces_file: Option<PathBuf>,
        joint_names: Vec<String>,
        apply_on_bodies: Vec<String>,
        express_in_frame: Vec<String>,
    },
    MuscleAnalysis {
        muscle_list: Vec<String>,
        moment_arm_coordinate_list: Vec<String>,
        compute_moments: bool,
    },
    BodyKinematics {
        bodies: Vec<String>,
        express_results_in_body_local_frame: bool,
    },
    PointKinematics {
        body_name: String,
        relative_to_body_name: String,
        point_name: String,
        point_m: [f64; 3],
    },
    Kinematics {
        coordinates: Vec<String>,
    },
    ForceReporter {
        include_constraint_forces: bool,
    },
}

/// One analysis of the set.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisSetup {
    /// OpenSim class (`JointReaction`, …).
    pub type_name: String,
    pub name: String,
    pub on: bool,
    pub step_interval: usize,
    pub in_degrees: bool,
    pub kind: AnalysisKind,
}

/// An `AnalyzeTool` setup.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeSetup {
    pub path: PathBuf,
    pub name: String,
    pub model_file: Option<PathBuf>,
    pub coordinates_file: Option<PathBuf>,
    pub states_file: Option<PathBuf>,
    pub speeds_file: Option<PathBuf>,
    pub controls_file: Option<PathBuf>,
    pub external_loads_file: Option<PathBuf>,
    pub force_set_files: Vec<PathBuf>,
    pub replace_force_set: bool,
    pub results_directory: PathBuf,
    /// `[initial_time, final_time]`, s.
    pub time_range_s: [f64; 2],
    /// Hz; `None` = no filtering (OpenSim filters when the value is ≥ 0).
    pub lowpass_hz: Option<f64>,
    pub solve_for_equilibrium: bool,
    pub analyses: Vec<AnalysisSetup>,
    /// Analyses that are off and that Sinew would not know, as `Type 'name'`.
    pub skipped: Vec<String>,
}

impl AnalyzeSetup {
    /// Does the set have an enabled `StaticOptimization`?
    pub fn has_static_optimization(&self) -> bool {
        self.analyses.iter().any(|a| a.on && a.kind == AnalysisKind::StaticOptimization)
    }

    /// The enabled analyses other than `StaticOptimization`.
    pub fn other_analyses(&self) -> impl Iterator<Item = &AnalysisSetup> {
        self.analyses.iter().filter(|a| a.on && a.kind != AnalysisKind::StaticOptimization)
    }
}

pub fn read(path: &Path) -> Result<AnalyzeSetup, IoError> {
    let text = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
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

fn words(el: &Element, key: &str) -> Vec<String> {
    el.child_text(key).unwrap_or("").split_whitespace().map(str::to_string).collect()
}

pub fn parse(text: &str, path: &Path) -> Result<AnalyzeSetup, IoError> {
    let root = parse_document(text, path)?;
    let tool = if root.name == "AnalyzeTool" { Some(&root) } else { root.child("AnalyzeTool") };
    let tool =
        tool.ok_or_else(|| xml_err(path, &root, format!("expected an <AnalyzeTool>, found <{}>", root.children.first().map_or(&*root.name, |c| &*c.name))))?;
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
    let file = |el: &Element, key: &str| el.child_text(key).and_then(resolve);
    let t0 = num(path, tool, "initial_time", f64::NEG_INFINITY)?;
    let t1 = num(path, tool, "final_time", f64::INFINITY)?;
    if t0 > t1 {
        return Err(xml_err(path, tool, format!("initial_time {t0} s is after final_time {t1} s")));
    }
    let lowpass = num(path, tool, "lowpass_cutoff_frequency_for_coordinates", -1.0)?;
    let mut analyses = Vec::new();
    let mut skipped = Vec::new();
    for a in tool.child("AnalysisSet").into_iter().flat_map(|s| s.objects()) {
        let on = flag(path, a, "on", true)?;
        let step = num(path, a, "step_interval", 1.0)?;
        if step.is_nan() || step < 1.0 || step.fract() != 0.0 {
            return Err(xml_err(path, a, format!("step_interval must be a whole number ≥ 1, found {step}")));
        }
        let kind = match &*a.name {
            "StaticOptimization" => AnalysisKind::StaticOptimization,
            "JointReaction" => AnalysisKind::JointReaction {
                forces_file: file(a, "forces_file"),
                joint_names: words(a, "joint_names"),
                apply_on_bodies: words(a, "apply_on_bodies"),
                express_in_frame: words(a, "express_in_frame"),
            },
            "MuscleAnalysis" => AnalysisKind::MuscleAnalysis {
                muscle_list: Some(words(a, "muscle_list")).filter(|v| !v.is_empty()).unwrap_or_else(|| vec!["all".into()]),
                moment_arm_coordinate_list: Some(words(a, "moment_arm_coordinate_list")).filter(|v| !v.is_empty()).unwrap_or_else(|| vec!["all".into()]),
                compute_moments: flag(path, a, "compute_moments", true)?,
            },
            "BodyKinematics" => AnalysisKind::BodyKinematics {
                bodies: Some(words(a, "bodies")).filter(|v| !v.is_empty()).unwrap_or_else(|| vec!["all".into()]),
                express_results_in_body_local_frame: flag(path, a, "express_results_in_body_local_frame", false)?,
            },
            "PointKinematics" => {
                let p = a.child_text("point").unwrap_or("0 0 0");
                let v: Vec<f64> = p
                    .split_whitespace()
                    .map(|t| t.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| xml_err(path, a, format!("<point> must hold 3 numbers, found '{p}'")))?;
                if v.len() != 3 {
                    return Err(xml_err(path, a, format!("<point> must hold 3 numbers, found {}", v.len())));
                }
                AnalysisKind::PointKinematics {
                    body_name: a.child_text("body_name").unwrap_or("ground").to_string(),
                    relative_to_body_name: a.child_text("relative_to_body_name").unwrap_or("none").to_string(),
                    point_name: a.child_text("point_name").unwrap_or("NONAME").to_string(),
                    point_m: [v[0], v[1], v[2]],
                }
            }
            "Kinematics" => {
                AnalysisKind::Kinematics { coordinates: Some(words(a, "coordinates")).filter(|v| !v.is_empty()).unwrap_or_else(|| vec!["all".into()]) }
            }
            "ForceReporter" => AnalysisKind::ForceReporter { include_constraint_forces: flag(path, a, "include_constraint_forces", false)? },
            other => {
                if !on {
                    skipped.push(format!("{other} '{}'", a.name_attr()));
                    continue;
                }
                return Err(xml_err(path, a, format!("analysis {other} '{}' is not one Sinew can run (supported: {})", a.name_attr(), SUPPORTED.join(", "))));
            }
        };
        analyses.push(AnalysisSetup {
            type_name: a.name.to_string(),
            name: a.name_attr().to_string(),
            on,
            step_interval: step as usize,
            in_degrees: flag(path, a, "in_degrees", true)?,
            kind,
        });
    }
    Ok(AnalyzeSetup {
        path: path.to_path_buf(),
        name: tool.name_attr().to_string(),
        model_file: file(tool, "model_file"),
        coordinates_file: file(tool, "coordinates_file"),
        states_file: file(tool, "states_file"),
        speeds_file: file(tool, "speeds_file"),
        controls_file: file(tool, "controls_file"),
        external_loads_file: file(tool, "external_loads_file"),
        force_set_files: tool.child_text("force_set_files").unwrap_or("").split_whitespace().filter_map(resolve).collect(),
        replace_force_set: flag(path, tool, "replace_force_set", false)?,
        results_directory: file(tool, "results_directory").unwrap_or_else(|| dir.clone()),
        time_range_s: [t0, t1],
        lowpass_hz: (lowpass >= 0.0).then_some(lowpass),
        solve_for_equilibrium: flag(path, tool, "solve_for_equilibrium_for_auxiliary_states", false)?,
        analyses,
        skipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"<OpenSimDocument Version="40000"><AnalyzeTool name="s">
        <defaults><JointReaction name="default"><joint_names>x</joint_names></JointReaction></defaults>
        <model_file>m.osim</model_file><force_set_files> r.xml </force_set_files>
        <results_directory>out</results_directory>
        <initial_time>0.7</initial_time><final_time>0.9</final_time>
        <solve_for_equilibrium_for_auxiliary_states>true</solve_for_equilibrium_for_auxiliary_states>
        <AnalysisSet name="Analyses"><objects>
          <JointReaction name="JR"><step_interval>10</step_interval><forces_file>f.sto</forces_file>
            <joint_names> knee_r hip_r</joint_names><apply_on_bodies> child</apply_on_bodies><express_in_frame> ground</express_in_frame></JointReaction>
          <MuscleAnalysis name="MA"><moment_arm_coordinate_list> knee_angle_r</moment_arm_coordinate_list></MuscleAnalysis>
          <PointKinematics name="PK"><body_name>calcn_r</body_name><point_name>heel</point_name><point> -0.02 0.02 0</point></PointKinematics>
          <InducedAccelerations name="IA"><on>false</on></InducedAccelerations>
        </objects></AnalysisSet>
        <coordinates_file>q.mot</coordinates_file><lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
        </AnalyzeTool></OpenSimDocument>"#;

    #[test]
    fn reads_the_sample() {
        let s = parse(SAMPLE, Path::new("/d/setup.xml")).unwrap();
        assert_eq!(s.model_file.as_deref(), Some(Path::new("/d/m.osim")));
        assert_eq!(s.results_directory, Path::new("/d/out"));
        assert_eq!(s.time_range_s, [0.7, 0.9]);
        assert_eq!(s.lowpass_hz, Some(6.0));
        assert!(s.solve_for_equilibrium);
        assert_eq!(s.analyses.len(), 3);
        assert_eq!(s.skipped, vec!["InducedAccelerations 'IA'".to_string()]);
        match &s.analyses[0].kind {
            AnalysisKind::JointReaction { forces_file, joint_names, .. } => {
                assert_eq!(forces_file.as_deref(), Some(Path::new("/d/f.sto")));
                assert_eq!(joint_names, &["knee_r", "hip_r"]);
            }
            k => panic!("{k:?}"),
        }
        assert_eq!(s.analyses[0].step_interval, 10);
        match &s.analyses[1].kind {
            AnalysisKind::MuscleAnalysis { muscle_list, compute_moments, .. } => assert!(muscle_list == &["all"] && *compute_moments),
            k => panic!("{k:?}"),
        }
        match &s.analyses[2].kind {
            AnalysisKind::PointKinematics { point_m, relative_to_body_name, .. } => assert!(point_m == &[-0.02, 0.02, 0.0] && relative_to_body_name == "none"),
            k => panic!("{k:?}"),
        }
    }

    /// An analysis Sinew does not implement is an error naming it.
    #[test]
    fn unknown_analysis_is_an_error_naming_it() {
        let t = SAMPLE.replace("<on>false</on>", "<on>true</on>");
        let e = parse(&t, Path::new("setup.xml")).unwrap_err().to_string();
        assert!(e.contains("InducedAccelerations 'IA'") && e.contains("not one Sinew can run"), "{e}");
        let t = SAMPLE.replace("<InducedAccelerations name=\"IA\"><on>false</on></InducedAccelerations>", "<Actuation name=\"act\"/>");
        let e = parse(&t, Path::new("setup.xml")).unwrap_err().to_string();
        assert!(e.contains("Actuation 'act'"), "{e}");
    }
}
