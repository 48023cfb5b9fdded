//! OpenSim `ExternalLoads` files: a set of `ExternalForce`s and the data
//! file (`.mot`/`.sto`, read with [`crate::storage`]) that drives them.
//!
//! # Format
//!
//! ```xml
//! <OpenSimDocument Version="30000">
//!   <ExternalLoads name="WalkingGRF">
//!     <objects>
//!       <ExternalForce name="right">
//!         <isDisabled>false</isDisabled>
//!         <applied_to_body>calcn_r</applied_to_body>
//!         <force_expressed_in_body>ground</force_expressed_in_body>
//!         <point_expressed_in_body>ground</point_expressed_in_body>
//!         <force_identifier>ground_force_v</force_identifier>
//!         <point_identifier>ground_force_p</point_identifier>
//!         <torque_identifier>ground_torque_</torque_identifier>
//!         <data_source_name>Unassigned</data_source_name>
//!       </ExternalForce>
//!     </objects>
//!     <groups />
//!     <datafile>subject01_walk_grf.mot</datafile>
//!   </ExternalLoads>
//! </OpenSimDocument>
//! ```
//!
//! * An identifier is the common prefix of three data columns (`x, y, z`
//!   in column order): `ground_force_v` selects `ground_force_vx`,
//!   `ground_force_vy`, `ground_force_vz`. An empty or `Unassigned`
//!   identifier means "not given" (no force, point or torque).
//! * `force_expressed_in_body` / `point_expressed_in_body` default to
//!   `ground`; a point that is not given means the applied body's origin.
//!   The torque is expressed in `force_expressed_in_body`, as OpenSim does.
//! * `appliesForce` (4.x) or `isDisabled` (3.x) switch a force off.
//! * `datafile` resolves, as in OpenSim, first against the current folder
//!   of the tool (the setup's folder, passed in as `tool_dir`) and then
//!   against the folder of the ExternalLoads file. `data_source_name` is
//!   informational (OpenSim overwrites it with the data file's name).
//! * The legacy `external_loads_model_kinematics_file` and
//!   `lowpass_cutoff_frequency_for_load_kinematics` (OpenSim 3.x) are read
//!   and reported but, as in OpenSim 4.6, not used.
//!
//! Reference: opensim-core 4.6 `OpenSim/Simulation/Model/ExternalForce.cpp`,
//! `ExternalLoads.cpp`, `OpenSim/Common/Storage.cpp`
//! (`getColumnIndicesForIdentifier`: prefix match).

use std::path::{Path, PathBuf};

use crate::IoError;
use crate::storage::{self, StorageTable};
use crate::xml::{Element, parse_document, xml_err};

pub use sinew_model::loads_spec::{ExternalForceSpec, ExternalLoadsSpec, columns_for_identifier};

/// Read an ExternalLoads XML file.
pub fn read(path: &Path) -> Result<ExternalLoadsSpec, IoError> {
    let text = crate::files::read_input_string(path)?;
    parse(&text, path)
}

/// Interpret ExternalLoads text; `path` names the file in messages.
pub fn parse(text: &str, path: &Path) -> Result<ExternalLoadsSpec, IoError> {
    let root = parse_document(text, path)?;
    let el = if root.name == "ExternalLoads" {
        Some(&root)
    } else if root.name == "OpenSimDocument" {
        root.child("ExternalLoads")
    } else {
        None
    };
    let el = el.ok_or_else(|| IoError::Xml {
        path: path.to_path_buf(),
        element: root.label(),
        msg: format!("expected an <ExternalLoads> (at the root or inside <OpenSimDocument>), found <{}>", root.name),
    })?;
    let mut forces = Vec::new();
    for f in el.objects() {
        if f.name != "ExternalForce" {
            return Err(xml_err(path, el, f, format!("unsupported load type <{}>: expected <ExternalForce>", f.name)));
        }
        forces.push(force(f, el, path)?);
    }
    let text_of = |key: &str| el.child_text(key).filter(|t| !t.is_empty()).map(str::to_string);
    Ok(ExternalLoadsSpec {
        path: path.to_path_buf(),
        name: el.attr("name").unwrap_or("").to_string(),
        forces,
        datafile: text_of("datafile").unwrap_or_default(),
        legacy_kinematics_file: text_of("external_loads_model_kinematics_file").filter(|t| t != "Unassigned"),
    })
}

fn force(f: &Element, parent: &Element, path: &Path) -> Result<ExternalForceSpec, IoError> {
    let ident = |key: &str| -> Option<String> {
        let t = f.child_text(key)?;
        (!t.is_empty() && t != "Unassigned").then(|| t.to_string())
    };
    let boolean = |key: &str| -> Result<Option<bool>, IoError> {
        match f.child(key) {
            None => Ok(None),
            Some(e) => match e.text.trim().to_ascii_lowercase().as_str() {
                "true" | "1" => Ok(Some(true)),
                "false" | "0" => Ok(Some(false)),
                t => Err(xml_err(path, parent, e, format!("expected true or false, found '{t}'"))),
            },
        }
    };
    let enabled = match boolean("appliesForce")? {
        Some(v) => v,
        None => !boolean("isDisabled")?.unwrap_or(false),
    };
    let applied_to_body = f.child_text("applied_to_body").unwrap_or("").to_string();
    if applied_to_body.is_empty() {
        return Err(xml_err(path, parent, f, "no <applied_to_body>".into()));
    }
    let frame = |key: &str| f.child_text(key).filter(|t| !t.is_empty()).unwrap_or("ground").to_string();
    let spec = ExternalForceSpec {
        name: f.attr("name").unwrap_or("").to_string(),
        enabled,
        applied_to_body,
        force_expressed_in_body: frame("force_expressed_in_body"),
        point_expressed_in_body: frame("point_expressed_in_body"),
        force_identifier: ident("force_identifier"),
        point_identifier: ident("point_identifier"),
        torque_identifier: ident("torque_identifier"),
        data_source_name: ident("data_source_name"),
        line: f.line,
    };
    if spec.force_identifier.is_none() && spec.torque_identifier.is_none() {
        return Err(xml_err(path, parent, f, "neither <force_identifier> nor <torque_identifier> is given".into()));
    }
    if spec.force_identifier.is_none() && spec.point_identifier.is_some() {
        return Err(xml_err(path, parent, f, "a <point_identifier> is given without a <force_identifier>".into()));
    }
    Ok(spec)
}

/// The data file path: relative to `tool_dir` if it exists there, else
/// relative to this file's folder (OpenSim's search order).
pub fn datafile_path(spec: &ExternalLoadsSpec, tool_dir: &Path) -> Option<PathBuf> {
    if spec.datafile.is_empty() {
        return None;
    }
    let p = Path::new(&spec.datafile);
    if p.is_absolute() {
        return Some(p.to_path_buf());
    }
    let in_tool = tool_dir.join(p);
    if in_tool.is_file() {
        return Some(in_tool);
    }
    let dir = spec.path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Some(dir.join(p))
}

/// Read the data file (see [`datafile_path`]).
pub fn read_data(spec: &ExternalLoadsSpec, tool_dir: &Path) -> Result<StorageTable, IoError> {
    let p =
        datafile_path(spec, tool_dir).ok_or_else(|| IoError::Invalid { path: spec.path.clone(), msg: "the ExternalLoads file names no <datafile>".into() })?;
    storage::read(&p)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="30000">
	<ExternalLoads name="WalkingGRF">
		<objects>
			<ExternalForce name="right">
				<isDisabled>false</isDisabled>
				<applied_to_body>calcn_r</applied_to_body>
				<force_expressed_in_body>ground</force_expressed_in_body>
				<point_expressed_in_body>ground</point_expressed_in_body>
				<force_identifier>ground_force_v</force_identifier>
				<point_identifier>ground_force_p</point_identifier>
				<torque_identifier>ground_torque_</torque_identifier>
				<data_source_name>Unassigned</data_source_name>
			</ExternalForce>
			<ExternalForce name="push">
				<appliesForce>false</appliesForce>
				<applied_to_body>torso</applied_to_body>
				<force_identifier>push_</force_identifier>
			</ExternalForce>
		</objects>
		<groups />
		<datafile>subject01_walk_grf.mot</datafile>
	</ExternalLoads>
</OpenSimDocument>"#;

    #[test]
    fn reads_forces_and_defaults() {
        let s = parse(SAMPLE, Path::new("/x/grf.xml")).unwrap();
        assert_eq!(s.name, "WalkingGRF");
        assert_eq!(s.datafile, "subject01_walk_grf.mot");
        assert_eq!(s.forces.len(), 2);
        let r = &s.forces[0];
        assert!(r.enabled);
        assert_eq!(r.applied_to_body, "calcn_r");
        assert_eq!(r.force_identifier.as_deref(), Some("ground_force_v"));
        assert_eq!(r.point_identifier.as_deref(), Some("ground_force_p"));
        assert_eq!(r.torque_identifier.as_deref(), Some("ground_torque_"));
        assert_eq!(r.data_source_name, None);
        let p = &s.forces[1];
        assert!(!p.enabled);
        assert_eq!(p.force_expressed_in_body, "ground");
        assert_eq!(p.point_identifier, None);
        assert_eq!(datafile_path(&s, Path::new("/nonexistent")).unwrap(), Path::new("/x/subject01_walk_grf.mot"));
    }

    #[test]
    fn prefix_columns() {
        let t = StorageTable::new(
            "grf",
            false,
            ["ground_force_vx", "ground_force_vy", "ground_force_vz", "1_ground_force_vx", "ground_force_px"].map(String::from).to_vec(),
            vec![0.0],
            vec![vec![0.0; 5]],
        );
        assert_eq!(columns_for_identifier(&t, "ground_force_v"), vec![0, 1, 2]);
        assert_eq!(columns_for_identifier(&t, "1_ground_force_v"), vec![3]);
        assert!(columns_for_identifier(&t, "").is_empty());
    }

    #[test]
    fn bad_files_are_errors() {
        let e = parse(
            "<ExternalLoads><objects><ExternalForce name=\"a\"><force_identifier>f</force_identifier></ExternalForce></objects></ExternalLoads>",
            Path::new("e.xml"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("applied_to_body"), "{e}");
        let e = parse(
            "<ExternalLoads><objects><ExternalForce name=\"a\"><applied_to_body>b</applied_to_body></ExternalForce></objects></ExternalLoads>",
            Path::new("e.xml"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("neither"), "{e}");
        let e = parse("<ExternalLoads><objects><PrescribedForce name=\"a\"/></objects></ExternalLoads>", Path::new("e.xml")).unwrap_err();
        assert!(e.to_string().contains("PrescribedForce"), "{e}");
    }
}
