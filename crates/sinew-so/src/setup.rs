//! Loading everything an OpenSim static-optimisation setup names.

use sinew_id::external_loads::ExternalLoads;
use sinew_id::preprocess::PrepOptions;
use sinew_io::so_setup::SoSetup;
use sinew_io::storage::StorageTable;
use sinew_model::Model;

use crate::SoError;
use crate::qp::SoOptions;
use crate::tool::{SoResult, SoToolOptions};

/// The model, coordinates, loads and options of a setup, loaded.
#[derive(Debug, Clone)]
pub struct LoadedSo {
    pub model: Model,
    pub coordinates: StorageTable,
    pub loads: Option<ExternalLoads>,
    pub options: SoToolOptions,
}

fn io(e: impl std::fmt::Display) -> SoError {
    SoError::Model(e.to_string())
}

/// Load a setup's files. `deprecated_thelen` reads `Thelen2003Muscle` as
/// OpenSim's `Thelen2003Muscle_Deprecated` (OpenSim's `Object::renameType`),
/// as the arm26 tutorial references and opensim-core's
/// `testStaticOptimization` do; OpenSim 4.6 can only run its 3.0-format
/// arm26 test model (`minimum_activation` 0) that way.
pub fn load(setup: &SoSetup, deprecated_thelen: bool) -> Result<LoadedSo, SoError> {
    load_with(setup, deprecated_thelen, false)
}

/// [`load`]; `allow_unsupported` leaves out model elements Sinew cannot
/// simulate (recorded in the notes and output headers) instead of refusing
/// the run.
pub fn load_with(setup: &SoSetup, deprecated_thelen: bool, allow_unsupported: bool) -> Result<LoadedSo, SoError> {
    let mf = setup.model_file.as_ref().ok_or_else(|| SoError::Model(format!("{}: <model_file> is not set", setup.path.display())))?;
    let cf = setup.coordinates_file.as_ref().ok_or_else(|| SoError::Model(format!("{}: <coordinates_file> is not set", setup.path.display())))?;
    let model = sinew_io::osim::load_with(mf, &sinew_io::osim::LoadOptions { allow_unsupported }).map_err(io)?;
    let coordinates = sinew_io::storage::read(cf).map_err(io)?;
    let mut extra = Vec::new();
    for f in &setup.force_set_files {
        extra.extend(sinew_io::osim::load_force_set(f, &model).map_err(io)?);
    }
    let loads = match &setup.external_loads_file {
        None => None,
        Some(p) => {
            let spec = sinew_io::external_loads::read(p).map_err(io)?;
            let dir = setup.path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
            let table = spec.read_data(dir).map_err(io)?;
            Some(ExternalLoads::new(&model, &spec, &table).map_err(io)?)
        }
    };
    if !setup.use_muscle_physiology {
        return Err(SoError::Model(format!(
            "{}: use_muscle_physiology = false is not supported yet (Sinew always uses the force-length-velocity muscle strength)",
            setup.path.display()
        )));
    }
    let options = SoToolOptions {
        prep: PrepOptions { lowpass_hz: setup.lowpass_hz, time_range_s: setup.time_range_s, accelerations_from_speed_spline: true },
        qp: SoOptions { exponent: setup.activation_exponent, ..Default::default() },
        extra_forces: extra,
        replace_force_set: setup.replace_force_set,
        deprecated_thelen,
        step_interval: setup.step_interval,
        threads: None,
        include_passive_fiber_force: false,
        volume_weighted: false,
        allow_unsupported,
    };
    Ok(LoadedSo { model, coordinates, loads, options })
}

impl LoadedSo {
    pub fn run(&self) -> Result<SoResult, SoError> {
        crate::tool::run(&self.model, &self.coordinates, self.loads.as_ref(), &self.options)
    }
}
