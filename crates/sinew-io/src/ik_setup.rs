//! OpenSim inverse-kinematics setup files (`InverseKinematicsTool`) and
//! task sets (`IKTaskSet`).
//!
//! # Format
//!
//! ```xml
//! <?xml version="1.0" encoding="UTF-8"?>
//! <OpenSimDocument Version="30000">
//!   <InverseKinematicsTool name="arm26">
//!     <results_directory> ../IK </results_directory>
//!     <model_file> ../../arm26.osim </model_file>
//!     <constraint_weight> infinity </constraint_weight>
//!     <accuracy> 0.00001 </accuracy>
//!     <IKTaskSet>
//!       <objects>
//!         <IKMarkerTask name="r_acromion">
//!           <apply> true </apply>
//!           <weight> 1 </weight>
//!         </IKMarkerTask>
//!         <IKCoordinateTask name="r_shoulder_elev">
//!           <apply> true </apply>
//!           <weight> 0.1 </weight>
//!           <value_type> manual_value </value_type>
//!           <value> 0.2 </value>
//!         </IKCoordinateTask>
//!       </objects>
//!     </IKTaskSet>
//!     <marker_file> ../../arm26_elbow_flex.trc </marker_file>
//!     <coordinate_file> Unassigned </coordinate_file>
//!     <time_range> 0 1 </time_range>
//!     <report_errors> true </report_errors>
//!     <output_motion_file> ../IK/arm26_InverseKinematics.mot </output_motion_file>
//!     <report_marker_locations> false </report_marker_locations>
//!   </InverseKinematicsTool>
//! </OpenSimDocument>
//! ```
//!
//! * The tool may also be the root element (no `OpenSimDocument`).
//! * Missing properties take OpenSim 4.6's defaults: `accuracy` 1e-5,
//!   `constraint_weight` ∞, `time_range` (−∞, ∞), `report_errors` true,
//!   `report_marker_locations` false, `results_directory` the setup's
//!   folder; task `apply` true, `weight` 0, `value_type` `default_value`,
//!   `value` 0.
//! * Numbers may be written `1e-005`, `Inf`, `infinity`; booleans `true` /
//!   `false` (any case). A file name that is empty or `Unassigned` means none.
//! * Relative file names resolve against the setup file's folder, as OpenSim
//!   does (it changes into that folder while the tool runs).
//! * `<IKTaskSet file="tasks.xml"/>` reads the task set from another file
//!   (relative to the setup's folder).
//! * An `IKCoordinateTask`'s `value` is used as is: radians for rotational
//!   coordinates, metres for translational ones (OpenSim does not convert).
//!
//! Reference: opensim-core 4.6 `OpenSim/Tools/InverseKinematicsTool.cpp`,
//! `InverseKinematicsToolBase.h`, `IKTask.h`, `IKCoordinateTask.cpp`.

use std::path::{Path, PathBuf};

use crate::IoError;
use crate::xml::{Element, parse_document, parse_number, xml_err};

/// An `IKMarkerTask`.
#[derive(Debug, Clone, PartialEq)]
pub struct IkMarkerTaskSpec {
    pub name: String,
    pub apply: bool,
    pub weight: f64,
}

/// `IKCoordinateTask/value_type`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkValueType {
    /// `default_value`: the coordinate's default value in the model.
    DefaultValue,
    /// `manual_value`: the task's `value` (rad or m).
    ManualValue,
    /// `from_file`: the coordinate's column of the `coordinate_file`.
    FromFile,
}

/// An `IKCoordinateTask`.
#[derive(Debug, Clone, PartialEq)]
pub struct IkCoordinateTaskSpec {
    pub name: String,
    pub apply: bool,
    pub weight: f64,
    pub value_type: IkValueType,
    /// Target for `manual_value`, rad or m.
    pub value: f64,
}

/// The tasks of an `IKTaskSet`, in file order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct IkTaskSet {
    pub marker_tasks: Vec<IkMarkerTaskSpec>,
    pub coordinate_tasks: Vec<IkCoordinateTaskSpec>,
}

/// An `InverseKinematicsTool` setup, paths resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSetup {
    /// The setup file.
    pub path: PathBuf,
    /// The tool's `name` attribute ("" when absent): the trial name in
    /// `<name>_ik_marker_errors.sto`.
    pub name: String,
    pub model_file: Option<PathBuf>,
    pub marker_file: Option<PathBuf>,
    pub coordinate_file: Option<PathBuf>,
    pub results_directory: PathBuf,
    pub output_motion_file: Option<PathBuf>,
    /// `[t0, t1]`, s.
    pub time_range_s: [f64; 2],
    pub accuracy: f64,
    pub constraint_weight: f64,
    pub report_errors: bool,
    pub report_marker_locations: bool,
    pub tasks: IkTaskSet,
}

/// Read an IK setup file.
pub fn read(path: &Path) -> Result<IkSetup, IoError> {
    parse(&read_text(path)?, path)
}

/// Interpret IK setup text; `path` names the file in messages and anchors
/// relative file names.
pub fn parse(text: &str, path: &Path) -> Result<IkSetup, IoError> {
    let root = parse_document(text, path)?;
    let tool = find_tool(&root, "InverseKinematicsTool").ok_or_else(|| IoError::Xml {
        path: path.to_path_buf(),
        element: root.label(),
        msg: format!(
            "expected an <InverseKinematicsTool> (at the root or inside <OpenSimDocument>), found <{}>{}",
            root.name,
            if root.name == "IKTool" || root.child("IKTool").is_some() {
                " (the pre-2.3 IKTool format is not supported; open and save it with OpenSim 4 first)"
            } else {
                ""
            }
        ),
    })?;
    let dir = base_dir(path);
    let p = Props { path, tool };
    let tasks = match tool.child("IKTaskSet") {
        None => IkTaskSet::default(),
        Some(ts) => match ts.attr("file").map(str::trim).filter(|f| !f.is_empty() && *f != "Unassigned") {
            Some(f) => read_task_set(&dir.join(f))?,
            None => parse_task_set_element(ts, path)?,
        },
    };
    Ok(IkSetup {
        path: path.to_path_buf(),
        name: tool.attr("name").unwrap_or("").to_string(),
        model_file: p.file("model_file", &dir),
        marker_file: p.file("marker_file", &dir),
        coordinate_file: p.file("coordinate_file", &dir),
        results_directory: p.file("results_directory", &dir).unwrap_or_else(|| dir.clone()),
        output_motion_file: p.file("output_motion_file", &dir),
        time_range_s: match tool.child("time_range") {
            None => [f64::NEG_INFINITY, f64::INFINITY],
            Some(el) => {
                let v = numbers(el, path)?;
                if v.len() != 2 {
                    return Err(xml_err(path, tool, el, format!("expected 2 numbers (start and end time, s), found {}", v.len())));
                }
                [v[0], v[1]]
            }
        },
        accuracy: p.number("accuracy", 1e-5)?,
        constraint_weight: p.number("constraint_weight", f64::INFINITY)?,
        report_errors: p.boolean("report_errors", true)?,
        report_marker_locations: p.boolean("report_marker_locations", false)?,
        tasks,
    })
}

/// Read a task set file: root (or `OpenSimDocument` child) `IKTaskSet`, or
/// an `InverseKinematicsTool` whose task set is used.
pub fn read_task_set(path: &Path) -> Result<IkTaskSet, IoError> {
    let text = read_text(path)?;
    let root = parse_document(&text, path)?;
    if let Some(ts) = find_tool(&root, "IKTaskSet") {
        return parse_task_set_element(ts, path);
    }
    if find_tool(&root, "InverseKinematicsTool").is_some() {
        return Ok(parse(&text, path)?.tasks);
    }
    Err(IoError::Xml {
        path: path.to_path_buf(),
        element: root.label(),
        msg: format!("expected an <IKTaskSet> or <InverseKinematicsTool>, found <{}>", root.name),
    })
}

/// The tool element of a setup document: the root itself, or the first
/// child of an `OpenSimDocument` root, when it is named `name`.
fn find_tool<'a, 'd>(root: &'a Element<'d>, name: &str) -> Option<&'a Element<'d>> {
    if root.name == name {
        return Some(root);
    }
    if root.name == "OpenSimDocument" {
        return root.child(name);
    }
    None
}

/// The tasks of an `IKTaskSet` element (`path` names the file in messages).
pub fn parse_task_set_element(ts: &Element, path: &Path) -> Result<IkTaskSet, IoError> {
    let mut out = IkTaskSet::default();
    for t in ts.objects() {
        let name = t.attr("name").unwrap_or("").trim().to_string();
        if name.is_empty() && (t.name == "IKMarkerTask" || t.name == "IKCoordinateTask") {
            return Err(xml_err(path, ts, t, "task without a name attribute".into()));
        }
        let p = Props { path, tool: t };
        let apply = p.boolean("apply", true)?;
        let weight = p.number("weight", 0.0)?;
        match &*t.name {
            "IKMarkerTask" => out.marker_tasks.push(IkMarkerTaskSpec { name, apply, weight }),
            "IKCoordinateTask" => {
                let value_type = match t.child_text("value_type") {
                    None | Some("") => IkValueType::DefaultValue,
                    Some(s) => match s.to_ascii_lowercase().as_str() {
                        "default_value" => IkValueType::DefaultValue,
                        "manual_value" => IkValueType::ManualValue,
                        "from_file" => IkValueType::FromFile,
                        other => {
                            return Err(xml_err(
                                path,
                                t,
                                t.child("value_type").unwrap_or(t),
                                format!("unknown value_type '{other}': expected default_value, manual_value or from_file"),
                            ));
                        }
                    },
                };
                let value = p.number("value", 0.0)?;
                out.coordinate_tasks.push(IkCoordinateTaskSpec { name, apply, weight, value_type, value });
            }
            other => {
                return Err(xml_err(path, ts, t, format!("unknown task type <{other}>: expected IKMarkerTask or IKCoordinateTask")));
            }
        }
    }
    Ok(out)
}

struct Props<'a> {
    path: &'a Path,
    tool: &'a Element<'a>,
}

impl Props<'_> {
    fn file(&self, key: &str, dir: &Path) -> Option<PathBuf> {
        let t = self.tool.child_text(key)?;
        if t.is_empty() || t == "Unassigned" {
            return None;
        }
        let p = Path::new(t);
        Some(if p.is_absolute() { p.to_path_buf() } else { dir.join(p) })
    }

    fn number(&self, key: &str, default: f64) -> Result<f64, IoError> {
        match self.tool.child(key) {
            None => Ok(default),
            Some(el) => {
                let t = el.text.trim();
                parse_number(t).ok_or_else(|| xml_err(self.path, self.tool, el, format!("expected a number, found '{t}'")))
            }
        }
    }

    fn boolean(&self, key: &str, default: bool) -> Result<bool, IoError> {
        match self.tool.child(key) {
            None => Ok(default),
            Some(el) => match el.text.trim().to_ascii_lowercase().as_str() {
                "true" | "1" => Ok(true),
                "false" | "0" => Ok(false),
                t => Err(xml_err(self.path, self.tool, el, format!("expected true or false, found '{t}'"))),
            },
        }
    }
}

fn numbers(el: &Element, path: &Path) -> Result<Vec<f64>, IoError> {
    el.text
        .split_whitespace()
        .map(|t| parse_number(t).ok_or_else(|| IoError::Xml { path: path.to_path_buf(), element: el.label(), msg: format!("expected numbers, found '{t}'") }))
        .collect()
}

fn base_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn read_text(path: &Path) -> Result<String, IoError> {
    crate::files::read_input_string(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="30000">
  <InverseKinematicsTool name="arm26">
    <results_directory> ../IK </results_directory>
    <model_file> ../../arm26.osim </model_file>
    <constraint_weight> infinity </constraint_weight>
    <accuracy>1e-005</accuracy>
    <IKTaskSet>
      <objects>
        <IKMarkerTask name="r_acromion">
          <apply> true </apply>
          <weight> 2.5 </weight>
        </IKMarkerTask>
        <IKMarkerTask name="r_radius_styloid">
          <apply>false</apply>
        </IKMarkerTask>
        <IKCoordinateTask name="r_shoulder_elev">
          <weight> 0.1 </weight>
          <value_type> manual_value </value_type>
          <value> 0.2 </value>
        </IKCoordinateTask>
        <IKCoordinateTask name="r_elbow_flex">
          <weight>1</weight>
        </IKCoordinateTask>
      </objects>
      <groups />
    </IKTaskSet>
    <marker_file> ../../arm26_elbow_flex.trc </marker_file>
    <coordinate_file> Unassigned </coordinate_file>
    <time_range>       0.00000000       1.00000000 </time_range>
    <output_motion_file> ../IK/arm26_InverseKinematics.mot </output_motion_file>
    <report_marker_locations> TRUE </report_marker_locations>
  </InverseKinematicsTool>
</OpenSimDocument>
"#;

    #[test]
    fn parses_sample_with_defaults_and_relative_paths() {
        let s = parse(SAMPLE, Path::new("/data/case/setup/ik.xml")).unwrap();
        assert_eq!(s.name, "arm26");
        assert_eq!(s.model_file.as_deref(), Some(Path::new("/data/case/setup/../../arm26.osim")));
        assert_eq!(s.marker_file.as_deref(), Some(Path::new("/data/case/setup/../../arm26_elbow_flex.trc")));
        assert_eq!(s.coordinate_file, None);
        assert_eq!(s.results_directory, Path::new("/data/case/setup/../IK"));
        assert_eq!(s.output_motion_file.as_deref(), Some(Path::new("/data/case/setup/../IK/arm26_InverseKinematics.mot")));
        assert_eq!(s.time_range_s, [0.0, 1.0]);
        assert_eq!(s.accuracy, 1e-5);
        assert_eq!(s.constraint_weight, f64::INFINITY);
        assert!(s.report_errors, "default true");
        assert!(s.report_marker_locations);
        let m = &s.tasks.marker_tasks;
        assert_eq!(m.len(), 2);
        assert_eq!(m[0], IkMarkerTaskSpec { name: "r_acromion".into(), apply: true, weight: 2.5 });
        assert_eq!(m[1], IkMarkerTaskSpec { name: "r_radius_styloid".into(), apply: false, weight: 0.0 });
        let c = &s.tasks.coordinate_tasks;
        assert_eq!(c[0].value_type, IkValueType::ManualValue);
        assert_eq!((c[0].weight, c[0].value, c[0].apply), (0.1, 0.2, true));
        assert_eq!(c[1].value_type, IkValueType::DefaultValue);
    }

    #[test]
    fn root_tool_without_document_and_defaults() {
        let s = parse("<InverseKinematicsTool><model_file>m.osim</model_file></InverseKinematicsTool>", Path::new("s.xml")).unwrap();
        assert_eq!(s.name, "");
        assert_eq!(s.model_file.as_deref(), Some(Path::new("./m.osim")));
        assert_eq!(s.time_range_s, [f64::NEG_INFINITY, f64::INFINITY]);
        assert_eq!(s.results_directory, Path::new("."));
        assert!(s.output_motion_file.is_none());
        assert!(s.tasks.marker_tasks.is_empty());
    }

    #[test]
    fn bad_values_name_the_element_and_line() {
        let t = "<OpenSimDocument>\n<InverseKinematicsTool>\n<accuracy>fine</accuracy>\n</InverseKinematicsTool>\n</OpenSimDocument>";
        let e = parse(t, Path::new("s.xml")).unwrap_err().to_string();
        assert!(e.contains("accuracy (line 3)") && e.contains("expected a number, found 'fine'"), "{e}");
        let t = "<InverseKinematicsTool><IKTaskSet><objects><IKCoordinateTask name=\"a\"><value_type>guess</value_type></IKCoordinateTask></objects></IKTaskSet></InverseKinematicsTool>";
        let e = parse(t, Path::new("s.xml")).unwrap_err().to_string();
        assert!(e.contains("unknown value_type 'guess'"), "{e}");
        let t = "<InverseKinematicsTool><time_range>0</time_range></InverseKinematicsTool>";
        let e = parse(t, Path::new("s.xml")).unwrap_err().to_string();
        assert!(e.contains("expected 2 numbers"), "{e}");
        let t = "<InverseKinematicsTool><report_errors>maybe</report_errors></InverseKinematicsTool>";
        assert!(parse(t, Path::new("s.xml")).unwrap_err().to_string().contains("expected true or false"));
        let e = parse("<OpenSimDocument><InverseDynamicsTool/></OpenSimDocument>", Path::new("s.xml")).unwrap_err().to_string();
        assert!(e.contains("expected an <InverseKinematicsTool>"), "{e}");
    }

    #[test]
    fn numbers_as_opensim_writes_them() {
        assert_eq!(parse_number("1e-005"), Some(1e-5));
        assert_eq!(parse_number("Inf"), Some(f64::INFINITY));
        assert_eq!(parse_number("-Infinity"), Some(f64::NEG_INFINITY));
        assert_eq!(parse_number("  "), None);
        assert_eq!(parse_number("0.00001000"), Some(1e-5));
    }
}
