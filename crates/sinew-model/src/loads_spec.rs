//! The `ExternalLoads` of an OpenSim tool as data: which body each
//! `ExternalForce` loads and which columns of the data table hold its
//! force, point and torque (parsed from XML by `sinew-io`'s
//! `external_loads` module; applied by `sinew-id`'s).
//!
//! An identifier is the common prefix of three data columns (`x, y, z` in
//! column order), OpenSim's `Storage::getColumnIndicesForIdentifier`.

use std::path::PathBuf;

use crate::table::StorageTable;

/// One `ExternalForce` as described in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalForceSpec {
    pub name: String,
    /// `false` when `appliesForce` is false or `isDisabled` is true.
    pub enabled: bool,
    pub applied_to_body: String,
    pub force_expressed_in_body: String,
    pub point_expressed_in_body: String,
    pub force_identifier: Option<String>,
    pub point_identifier: Option<String>,
    pub torque_identifier: Option<String>,
    pub data_source_name: Option<String>,
    /// 1-based line of the `<ExternalForce>` element.
    pub line: usize,
}

/// An `ExternalLoads` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalLoadsSpec {
    pub path: PathBuf,
    pub name: String,
    pub forces: Vec<ExternalForceSpec>,
    /// `datafile` as written ("" when absent).
    pub datafile: String,
    /// Legacy 3.x kinematics file (not used by OpenSim 4.6).
    pub legacy_kinematics_file: Option<String>,
}

/// Indices of the data columns whose label starts with `identifier`, in
/// column order (OpenSim's `Storage::getColumnIndicesForIdentifier`).
pub fn columns_for_identifier(table: &StorageTable, identifier: &str) -> Vec<usize> {
    if identifier.is_empty() {
        return Vec::new();
    }
    table.labels.iter().enumerate().filter(|(_, l)| l.starts_with(identifier)).map(|(i, _)| i).collect()
}
