//! OpenSim 4.6's `InverseDynamicsTool` on a trial: coordinates prepared by
//! [`crate::preprocess`], external loads from [`crate::external_loads`],
//! model forces per [`crate::forces`], gravity from the model, and one
//! [`InverseDynamics`] solve per frame.
//!
//! The output has one column per coordinate in Simbody's *multibody tree
//! order* (OpenSim's `getCoordinatesInMultibodyTreeOrder`: joints level by
//! level from ground, in model order within a level; each joint's
//! coordinates in declaration order), named `<coordinate>_moment` for
//! rotational and `<coordinate>_force` for other coordinates, as OpenSim
//! names them.

use nalgebra::Vector3;
use sinew_io::storage::StorageTable;
use sinew_model::{MotionType, Model};

use crate::external_loads::ExternalLoads;
use crate::forces;
use crate::payload::LoadedGrfEstimate;
use crate::preprocess::{self, PrepOptions};
use crate::rnea::InverseDynamics;
use crate::IdError;

/// Options of an ID run.
#[derive(Debug, Clone, Default)]
pub struct IdOptions {
    pub prep: PrepOptions,
    /// OpenSim `forces_to_exclude`.
    pub forces_to_exclude: Vec<String>,
    /// Add the loaded-GRF estimate of these payloads to the external forces
    /// (see [`crate::payload`]).
    pub loaded_grf_estimate: Option<LoadedGrfEstimate>,
    /// Constant external forces: `(body, force in ground N, point in body m)`.
    pub constant_forces: Vec<(usize, Vector3<f64>, Vector3<f64>)>,
}

/// Generalised forces of a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct IdResult {
    pub times_s: Vec<f64>,
    /// Model coordinate index of each output column.
    pub coordinates: Vec<usize>,
    /// Column labels (`<coordinate>_moment` / `_force`).
    pub labels: Vec<String>,
    /// `[frame][column]`, N·m or N.
    pub tau: Vec<Vec<f64>>,
    /// Informational notes.
    pub notes: Vec<String>,
    /// Things that make the result differ from OpenSim's.
    pub warnings: Vec<String>,
    /// Names of the external forces (empty without loads).
    pub external_forces: Vec<String>,
    /// `[frame][force]`: component of each measured external force along
    /// `−g` (vertical, N), e.g. to find heel strikes.
    pub external_vertical_n: Vec<Vec<f64>>,
}

/// Coordinates in Simbody's multibody tree order (module docs).
pub fn tree_order(model: &Model) -> Vec<usize> {
    let mut joints: Vec<usize> = (0..model.joints.len()).collect();
    joints.sort_by_key(|&j| model.support[model.joints[j].child].len());
    let mut out = Vec::with_capacity(model.nq());
    for j in joints {
        out.extend(model.joints[j].coordinates.iter().copied());
    }
    // Coordinates not owned by any joint's list (should not happen) last.
    for c in 0..model.nq() {
        if !out.contains(&c) {
            out.push(c);
        }
    }
    out
}

/// OpenSim's output label of a coordinate's generalised force.
pub fn label(model: &Model, coord: usize) -> String {
    let c = &model.coordinates[coord];
    let suffix = if c.motion_type == MotionType::Rotational { "_moment" } else { "_force" };
    format!("{}{suffix}", c.name)
}

/// Warnings about joints whose OpenSim generalised speeds are not `q̇`.
fn joint_warnings(model: &Model) -> Vec<String> {
    let mut w = Vec::new();
    for j in &model.joints {
        let ty = match &j.kind {
            sinew_model::JointKind::Transform(t) => t.as_str(),
            sinew_model::JointKind::Scapulothoracic(_) => "ScapulothoracicJoint",
        };
        if matches!(ty, "BallJoint" | "FreeJoint" | "ScapulothoracicJoint" | "EllipsoidJoint") {
            w.push(format!(
                "joint '{}' ({ty}): OpenSim's generalised speeds for this joint are angular velocities, not coordinate rates, \
                 so its ID columns are not directly comparable; Sinew reports generalised forces conjugate to the coordinates",
                j.name
            ));
        }
    }
    w
}

/// Run inverse dynamics on `coords` (a coordinates table as read from a
/// `.mot`/`.sto` file) with optional external loads.
pub fn run(model: &Model, coords: &StorageTable, loads: Option<&ExternalLoads>, opts: &IdOptions) -> Result<IdResult, IdError> {
    let traj = preprocess::prepare(model, coords, &opts.prep)?;
    let plan = forces::plan(model, &opts.forces_to_exclude);
    let mut notes = traj.notes.clone();
    notes.extend(plan.notes.iter().cloned());
    let mut warnings = plan.unsupported.clone();
    warnings.extend(joint_warnings(model));
    if !traj.missing.is_empty() {
        notes.push(format!(
            "coordinates not in the coordinates file (held at their default values): {}",
            traj.missing.iter().map(|&c| model.coordinates[c].name.as_str()).collect::<Vec<_>>().join(", ")
        ));
    }
    if let Some(l) = loads {
        warnings.extend(l.warnings.iter().cloned());
        let (a, b) = (traj.times_s[0], traj.times_s[traj.times_s.len() - 1]);
        // Resampled frames may start a rounding error before the data
        // (e.g. −5e-7 s); only warn beyond 1 ms.
        if a < l.time_span_s[0] - 1e-3 || b > l.time_span_s[1] + 1e-3 {
            warnings.push(format!(
                "ID frames span [{a}, {b}] s but the external-load data span [{}, {}] s: loads outside are extrapolated",
                l.time_span_s[0], l.time_span_s[1]
            ));
        }
    }
    let limits: Vec<crate::passive::CoordinateLimit> =
        plan.coordinate_limits.iter().map(|&i| crate::passive::CoordinateLimit::from_force_element(model, &model.forces[i])).collect::<Result<_, _>>()?;
    if !limits.is_empty() {
        notes.push(format!(
            "applied passive force(s): {} (CoordinateLimitForce); the generalised forces are what the actuators add to them",
            limits.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", ")
        ));
    }
    let order = tree_order(model);
    let labels: Vec<String> = order.iter().map(|&c| label(model, c)).collect();
    let mut id = InverseDynamics::new(model);
    let mut tau_all = vec![0.0; model.nq()];
    let mut out = Vec::with_capacity(traj.times_s.len());
    let mut no_support_frames = 0usize;
    let mut vertical = Vec::new();
    let up = if model.gravity.norm() > 0.0 { -model.gravity.normalize() } else { Vector3::y() };
    for f in 0..traj.times_s.len() {
        let t = traj.times_s[f];
        id.set_state(model, &traj.q[f], &traj.qd[f], &traj.qdd[f])?;
        id.clear_loads();
        if let Some(l) = loads {
            l.apply(t, &mut id);
            let samples: Vec<_> = (0..l.forces.len()).map(|k| l.sample(k, t, &id)).collect();
            vertical.push(samples.iter().map(|s| s.force.dot(&up)).collect::<Vec<f64>>());
            if let Some(est) = &opts.loaded_grf_estimate {
                let extra = est.extra_force(&id.motion, &id.gravity);
                let total: f64 = samples.iter().map(|s| s.force.dot(&up).max(0.0)).sum();
                if total > 0.0 {
                    for (k, s) in samples.iter().enumerate() {
                        let share = s.force.dot(&up).max(0.0) / total;
                        if share > 0.0 {
                            id.add_force_at_point(l.forces[k].body, &s.point, &(extra * share));
                        }
                    }
                } else {
                    no_support_frames += 1;
                }
            }
        }
        for (b, force, local) in &opts.constant_forces {
            id.add_force_at_body_point(*b, local, force);
        }
        id.solve(model, &mut tau_all);
        for l in &limits {
            tau_all[l.coord] -= l.force(traj.q[f][l.coord], traj.qd[f][l.coord]);
        }
        out.push(order.iter().map(|&c| tau_all[c]).collect());
    }
    if opts.loaded_grf_estimate.is_some() {
        if loads.is_none() {
            warnings.push("loaded-GRF estimate requested without external loads: nothing to scale".into());
        } else if no_support_frames > 0 {
            notes.push(format!(
                "loaded-GRF estimate: {no_support_frames} frame(s) without upward ground force; no payload force added there"
            ));
        }
    }
    Ok(IdResult {
        times_s: traj.times_s,
        coordinates: order,
        labels,
        tau: out,
        notes,
        warnings,
        external_forces: loads.map(|l| l.forces.iter().map(|f| f.name.clone()).collect()).unwrap_or_default(),
        external_vertical_n: vertical,
    })
}

impl IdResult {
    /// The result as OpenSim writes it (`Inverse Dynamics Generalized
    /// Forces`, `inDegrees=no`).
    pub fn to_storage(&self) -> StorageTable {
        StorageTable::new(
            "Inverse Dynamics Generalized Forces",
            false,
            self.labels.clone(),
            self.times_s.clone(),
            self.tau.clone(),
        )
    }

    /// Column index of a label.
    pub fn column(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }
}

/// Everything an `InverseDynamicsTool` setup names, loaded.
#[derive(Debug, Clone)]
pub struct LoadedSetup {
    pub model: Model,
    pub coordinates: StorageTable,
    pub loads: Option<ExternalLoads>,
    pub options: IdOptions,
}

/// Load the model, coordinates and external loads of an ID setup (paths as
/// resolved by [`sinew_io::id_setup`]); `payloads` are merged into the model
/// first (they are not part of OpenSim's setup).
pub fn load_setup(setup: &sinew_io::id_setup::IdSetup, payloads: &[crate::payload::Payload]) -> Result<LoadedSetup, IdError> {
    let model_file = setup.model_file.as_ref().ok_or_else(|| {
        IdError::Invalid(format!("{}: <model_file> is not set", setup.path.display()))
    })?;
    let coords_file = setup.coordinates_file.as_ref().ok_or_else(|| {
        IdError::Invalid(format!("{}: <coordinates_file> is not set", setup.path.display()))
    })?;
    let base = sinew_io::osim::load(model_file)?;
    let model = if payloads.is_empty() { base } else { crate::payload::apply_payloads(&base, payloads)? };
    let coordinates = sinew_io::storage::read(coords_file)?;
    let loads = match &setup.external_loads_file {
        None => None,
        Some(p) => {
            let spec = sinew_io::external_loads::read(p)?;
            let tool_dir = setup.path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
            let table = spec.read_data(tool_dir)?;
            Some(ExternalLoads::new(&model, &spec, &table)?)
        }
    };
    let options = IdOptions {
        prep: PrepOptions { lowpass_hz: setup.lowpass_hz(), time_range_s: setup.time_range_s, ..Default::default() },
        forces_to_exclude: setup.forces_to_exclude.clone(),
        ..Default::default()
    };
    Ok(LoadedSetup { model, coordinates, loads, options })
}

impl LoadedSetup {
    /// Run the tool.
    pub fn run(&self) -> Result<IdResult, IdError> {
        run(&self.model, &self.coordinates, self.loads.as_ref(), &self.options)
    }
}
