//! An OpenSim static-optimisation setup, loaded (by
//! `sinew_pipeline::tools::load_so_setup`): the model, coordinates, loads and
//! options, ready to run.

use sinew_id::external_loads::ExternalLoads;
use sinew_model::Model;
use sinew_model::table::StorageTable;

use crate::SoError;
use crate::tool::{SoResult, SoToolOptions};

/// The model, coordinates, loads and options of a setup, loaded.
#[derive(Debug, Clone)]
pub struct LoadedSo {
    pub model: Model,
    pub coordinates: StorageTable,
    pub loads: Option<ExternalLoads>,
    pub options: SoToolOptions,
}

impl LoadedSo {
    pub fn run(&self) -> Result<SoResult, SoError> {
        crate::tool::run(&self.model, &self.coordinates, self.loads.as_ref(), &self.options)
    }
}
