//! The files a stage writes, as OpenSim's tools write them: the IK
//! coordinates and marker errors, the SO activations, forces and
//! diagnostics, and the muscle-group force table.

use std::collections::BTreeMap;
use std::path::Path;

use sinew_ik::TrialResult;
use sinew_io::storage::StorageTable;
use sinew_model::{Model, MotionType};
use sinew_so::tool::SoResult;

use crate::PipelineError;

/// IK coordinates as OpenSim's `.mot`: every model coordinate in model
/// order, rotational ones in degrees, translational in metres.
pub fn ik_coordinates_table(model: &Model, result: &TrialResult) -> StorageTable {
    let labels = model.coordinates().iter().map(|c| c.name.clone()).collect();
    let data = result
        .q
        .iter()
        .map(|q| q.iter().zip(model.coordinates()).map(|(v, c)| if c.motion_type == MotionType::Rotational { v.to_degrees() } else { *v }).collect())
        .collect();
    let mut t = StorageTable::new("Coordinates", true, labels, result.times_s.clone(), data);
    t.header_lines = vec![
        String::new(),
        "Units are S.I. units (second, meters, Newtons, ...)".into(),
        "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).".into(),
        String::new(),
    ];
    t.header_lines.extend(
        model.dropped().iter().chain(model.unsupported_constraints()).map(|d| format!("sinew: left out of the model (unsupported elements allowed): {d}")),
    );
    t
}

/// IK marker errors as OpenSim's `_ik_marker_errors.sto` (m², m).
pub fn ik_marker_errors_table(result: &TrialResult) -> StorageTable {
    let labels = ["total_squared_error", "marker_error_RMS", "marker_error_max"].map(String::from).to_vec();
    let data = result.reports.iter().map(|r| vec![r.total_squared_error_m2, r.rms_error_m, r.max_error_m]).collect();
    StorageTable::new("Model Marker Errors from IK", false, labels, result.times_s.clone(), data)
}

/// Write `<name>_StaticOptimization_activation.sto`, `_force.sto` and the
/// per-frame diagnostics (`_diagnostics.csv`: iterations and unmet demand).
pub fn write_so_outputs(r: &SoResult, dir: &Path, name: &str) -> Result<(), PipelineError> {
    sinew_io::storage::write(&dir.join(format!("{name}_StaticOptimization_activation.sto")), &r.activation_table())?;
    sinew_io::storage::write(&dir.join(format!("{name}_StaticOptimization_force.sto")), &r.force_table())?;
    let mut csv = String::from("time,iterations,status,unmet\n");
    for f in &r.frames {
        let status = if f.failed.is_some() {
            "failed"
        } else if f.unmet.is_empty() {
            "ok"
        } else {
            "unmet"
        };
        let unmet = f.unmet.iter().map(|(c, v)| format!("{c}={v:.6}")).collect::<Vec<_>>().join(";");
        csv.push_str(&format!("{},{},{status},{unmet}\n", f.time_s, f.iterations));
    }
    sinew_io::write_atomic(&dir.join(format!("{name}_StaticOptimization_diagnostics.csv")), csv.as_bytes())?;
    Ok(())
}

/// Per frame and muscle group: the RMS over the group's muscles of their
/// forces (`<group>_rms_n`) and their sum (`<group>_sum_n`), N. `None`
/// without groups that name a muscle of the result.
pub fn group_force_table(names: &[String], times_s: &[f64], forces: &[Vec<f64>], groups: &BTreeMap<String, Vec<String>>) -> Option<StorageTable> {
    let mut labels = Vec::new();
    let mut cols: Vec<Vec<usize>> = Vec::new();
    for (g, members) in groups {
        let idx: Vec<usize> = members.iter().filter_map(|m| names.iter().position(|n| n == m)).collect();
        if !idx.is_empty() {
            let g = g.replace(' ', "_");
            labels.push(format!("{g}_rms_n"));
            labels.push(format!("{g}_sum_n"));
            cols.push(idx);
        }
    }
    if cols.is_empty() {
        return None;
    }
    let data = forces
        .iter()
        .map(|row| {
            cols.iter()
                .flat_map(|idx| {
                    let ss: f64 = idx.iter().map(|&i| row[i] * row[i]).sum();
                    [(ss / idx.len() as f64).sqrt(), idx.iter().map(|&i| row[i]).sum()]
                })
                .collect()
        })
        .collect();
    Some(StorageTable::new("muscle group forces", false, labels, times_s.to_vec(), data))
}

/// RMS over time of each column.
pub fn rms_by_column(names: &[String], rows: &[Vec<f64>]) -> BTreeMap<String, f64> {
    let n = rows.len().max(1) as f64;
    names.iter().enumerate().map(|(j, name)| (name.clone(), (rows.iter().map(|r| r[j] * r[j]).sum::<f64>() / n).sqrt())).collect()
}

/// The ground reactions ID applied with a loaded-GRF estimate
/// ([`sinew_id::tool::IdResult::loaded_external`]) as an ExternalLoads
/// description and its data table (OpenSim's `.mot` layout: per force
/// `<name>_force_v{x,y,z}`, `<name>_force_p{x,y,z}`, `<name>_torque_{x,y,z}`,
/// all in ground), so that SO (or OpenSim) sees the same loads as ID.
/// `None` when ID had no estimate.
pub fn loaded_grf(
    model: &Model,
    loads: &sinew_id::external_loads::ExternalLoads,
    id: &sinew_id::tool::IdResult,
    datafile: &str,
) -> Option<(sinew_io::external_loads::ExternalLoadsSpec, StorageTable)> {
    if id.loaded_external.is_empty() || id.loaded_external.len() != id.times_s.len() {
        return None;
    }
    let mut labels = Vec::new();
    let mut forces = Vec::new();
    for f in &loads.forces {
        let n = &f.name;
        for (what, axes) in [("force_v", ["x", "y", "z"]), ("force_p", ["x", "y", "z"]), ("torque_", ["x", "y", "z"])] {
            labels.extend(axes.iter().map(|a| format!("{n}_{what}{a}")));
        }
        forces.push(sinew_io::external_loads::ExternalForceSpec {
            name: n.clone(),
            enabled: true,
            applied_to_body: model.bodies()[f.body].name.clone(),
            force_expressed_in_body: "ground".into(),
            point_expressed_in_body: "ground".into(),
            force_identifier: Some(format!("{n}_force_v")),
            point_identifier: Some(format!("{n}_force_p")),
            torque_identifier: Some(format!("{n}_torque_")),
            data_source_name: None,
            line: 0,
        });
    }
    let data = id
        .loaded_external
        .iter()
        .map(|frame| frame.iter().flat_map(|s| s.force.iter().chain(s.point.iter()).chain(s.torque.iter()).copied().collect::<Vec<f64>>()).collect())
        .collect();
    let mut table = StorageTable::new("loaded ground reactions", false, labels, id.times_s.clone(), data);
    table.header_lines =
        vec!["ground reactions as inverse dynamics applied them: measured plus the payloads' estimated share (N, m, N·m; ground frame)".into()];
    let spec = sinew_io::external_loads::ExternalLoadsSpec {
        path: std::path::PathBuf::from(datafile).with_extension("xml"),
        name: "loaded_ground_reactions".into(),
        forces,
        datafile: datafile.into(),
        legacy_kinematics_file: None,
    };
    Some((spec, table))
}

/// An ExternalLoads XML file (OpenSim 4 format) for `spec`.
pub fn external_loads_xml(spec: &sinew_io::external_loads::ExternalLoadsSpec) -> String {
    let esc = |s: &str| s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    let mut x = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">\n\t<ExternalLoads name=\"{}\">\n\t\t<objects>\n",
        esc(&spec.name)
    );
    for f in spec.forces.iter().filter(|f| f.enabled) {
        x.push_str(&format!("\t\t\t<ExternalForce name=\"{}\">\n", esc(&f.name)));
        x.push_str(&format!("\t\t\t\t<applied_to_body>{}</applied_to_body>\n", esc(&f.applied_to_body)));
        x.push_str(&format!("\t\t\t\t<force_expressed_in_body>{}</force_expressed_in_body>\n", esc(&f.force_expressed_in_body)));
        x.push_str(&format!("\t\t\t\t<point_expressed_in_body>{}</point_expressed_in_body>\n", esc(&f.point_expressed_in_body)));
        for (tag, v) in [("force_identifier", &f.force_identifier), ("point_identifier", &f.point_identifier), ("torque_identifier", &f.torque_identifier)] {
            if let Some(v) = v {
                x.push_str(&format!("\t\t\t\t<{tag}>{}</{tag}>\n", esc(v)));
            }
        }
        x.push_str("\t\t\t</ExternalForce>\n");
    }
    x.push_str(&format!("\t\t</objects>\n\t\t<groups />\n\t\t<datafile>{}</datafile>\n\t</ExternalLoads>\n</OpenSimDocument>\n", esc(&spec.datafile)));
    x
}
