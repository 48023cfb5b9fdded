//! The gait trial: IK coordinates and ground reactions, scaled to the
//! subject, transferred between models, and cut into gait cycles.
//!
//! # Scaling a trial to another subject
//!
//! A trial recorded on a subject of mass `M₀` is applied to a model scaled
//! by `s_L` (lengths) and `s_m = M / M₀` (mass) by keeping the joint angles
//! and the timing, scaling the pelvis translations by `s_L`, ground-reaction
//! forces by `s_m`, their points (in ground) by `s_L` and free torques by
//! `s_m s_L`. Every body position then scales by `s_L` about the ground
//! origin, so the centres of pressure stay under the scaled feet; the
//! forces carry the scaled weight. (Inertial forces would need time scaled
//! by `√s_L` too for exact dynamic similarity — a < 1 % effect here, since
//! `s_L` is close to 1.)
//!
//! # Transferring ground reactions to another model
//!
//! The de Leva model's feet are not where the recorded subject's feet
//! were. [`GrfFrames::transfer`] moves each force's point of application by
//! the displacement between the two models' ankle joint centres at the same
//! frame, so each ground reaction keeps its lever arm about the ankle (and
//! its force and free torque).
//!
//! # Gait events
//!
//! Heel strikes are the times the vertical force under a foot rises through
//! a threshold (20 N by default), found on the raw force data with linear
//! interpolation between samples.

use std::path::Path;

use nalgebra::Vector3;
use sinew_id::InverseDynamics;
use sinew_id::external_loads::{ExternalLoads, LoadSample};
use sinew_id::preprocess::CoordinateTrajectory;
use sinew_io::external_loads::{ExternalLoadsSpec, columns_for_identifier};
use sinew_io::storage::StorageTable;
use sinew_model::{Model, MotionType};

use crate::{ExoError, Result};

/// A gait trial: coordinates (as read) and ground reactions.
#[derive(Debug, Clone)]
pub struct Trial {
    pub coordinates: StorageTable,
    pub grf_spec: ExternalLoadsSpec,
    pub grf_table: StorageTable,
}

impl Trial {
    /// Read the coordinates (`.mot`/`.sto`) and an `ExternalLoads` file
    /// (its data file is resolved next to it).
    pub fn load(coordinates: &Path, external_loads: &Path) -> Result<Self> {
        let coordinates = sinew_io::storage::read(coordinates)?;
        let grf_spec = sinew_io::external_loads::read(external_loads)?;
        let dir = external_loads.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let grf_table = sinew_io::external_loads::read_data(&grf_spec, dir)?;
        Ok(Self { coordinates, grf_spec, grf_table })
    }

    /// The trial scaled to a subject `s_l` times as tall and `s_m` times as
    /// heavy (module docs). Translational coordinates are found by name in
    /// `model` (coordinates of other types are left alone).
    pub fn scaled(&self, model: &Model, s_l: f64, s_m: f64) -> Result<Trial> {
        let mut t = self.clone();
        for (k, label) in self.coordinates.labels.iter().enumerate() {
            let translational = model.coordinate_index(label).map(|c| model.coordinates()[c].motion_type == MotionType::Translational).unwrap_or(false);
            if translational {
                t.coordinates.data.iter_mut().for_each(|r| r[k] *= s_l);
            }
        }
        let table = &mut t.grf_table;
        for f in self.grf_spec.forces.iter().filter(|f| f.enabled) {
            for (id, factor) in [(&f.force_identifier, s_m), (&f.point_identifier, s_l), (&f.torque_identifier, s_m * s_l)] {
                if let Some(id) = id {
                    for c in columns_for_identifier(&self.grf_table, id) {
                        table.data.iter_mut().for_each(|r| r[c] *= factor);
                    }
                }
            }
        }
        Ok(t)
    }

    /// The vertical (y) force column of each enabled external force, with
    /// the force's body name.
    pub fn vertical_forces(&self) -> Result<Vec<(String, Vec<f64>)>> {
        let mut out = Vec::new();
        for f in self.grf_spec.forces.iter().filter(|f| f.enabled) {
            let Some(id) = &f.force_identifier else { continue };
            let cols = columns_for_identifier(&self.grf_table, id);
            if cols.len() != 3 {
                return Err(ExoError::ForceColumns {
                    file: self.grf_spec.path.clone(),
                    line: f.line,
                    identifier: id.clone(),
                    found: cols.len(),
                    data_file: self.grf_table.name.clone(),
                });
            }
            out.push((f.applied_to_body.clone(), self.grf_table.column_values(cols[1])));
        }
        Ok(out)
    }

    /// Heel strikes of the foot `body`: times the vertical force rises
    /// through `threshold_n`.
    pub fn heel_strikes(&self, body: &str, threshold_n: f64) -> Result<Vec<f64>> {
        let fy = self
            .vertical_forces()?
            .into_iter()
            .find(|(b, _)| b == body)
            .map(|(_, v)| v)
            .ok_or_else(|| ExoError::NoForceOnBody { body: body.to_string(), file: self.grf_spec.path.clone() })?;
        Ok(sinew_model::table::rising_crossings(&self.grf_table.time_s, &fy, threshold_n))
    }

    /// Vertical forces of the feet by side (`[right, left]`, N) linearly
    /// interpolated at `t`; bodies ending in `_r`/`_l` (others ignored).
    pub fn vertical_by_side(&self) -> Result<VerticalForces> {
        let mut right = None;
        let mut left = None;
        for (b, v) in self.vertical_forces()? {
            if b.ends_with("_r") {
                right = Some(v);
            } else if b.ends_with("_l") {
                left = Some(v);
            }
        }
        match (right, left) {
            (Some(r), Some(l)) => Ok(VerticalForces { t: self.grf_table.time_s.clone(), right: r, left: l }),
            _ => Err(ExoError::FeetForces { file: self.grf_spec.path.clone() }),
        }
    }
}

/// Vertical ground forces under the two feet, sampled.
#[derive(Debug, Clone)]
pub struct VerticalForces {
    pub t: Vec<f64>,
    pub right: Vec<f64>,
    pub left: Vec<f64>,
}

impl VerticalForces {
    /// `[w_r, w_l]`: each foot's share of the upward force (negative
    /// values count as 0); `[0, 0]` if neither foot pushes.
    pub fn shares(&self, x: f64) -> [f64; 2] {
        let r = sinew_model::table::interp_linear(&self.t, &self.right, x).max(0.0);
        let l = sinew_model::table::interp_linear(&self.t, &self.left, x).max(0.0);
        if r + l <= 1e-9 { [0.0, 0.0] } else { [r / (r + l), l / (r + l)] }
    }
}

/// Ground reactions at the frames of a trajectory, in ground.
#[derive(Debug, Clone)]
pub struct GrfFrames {
    pub times_s: Vec<f64>,
    /// Applied body name of each force.
    pub bodies: Vec<String>,
    /// `[frame][force]`.
    pub samples: Vec<Vec<LoadSample>>,
}

/// Origin of joint `joint` (its `M` frame) in ground for every frame of `traj`.
pub fn joint_centres(model: &Model, traj: &CoordinateTrajectory, joint: &str) -> Result<Vec<Vector3<f64>>> {
    let ji = model.joint_index(joint).ok_or_else(|| ExoError::UnknownJoint { model: model.name().to_string(), joint: joint.to_string() })?;
    let mut mw = sinew_model::velocity::MotionWorkspace::new(model);
    traj.q
        .iter()
        .map(|q| {
            mw.update_positions(model, q)?;
            Ok(mw.o_m[ji])
        })
        .collect()
}

impl GrfFrames {
    /// Evaluate the external loads of `trial` connected to `model` at every
    /// frame of `traj` (a trajectory of the same model).
    pub fn sample(model: &Model, trial: &Trial, traj: &CoordinateTrajectory) -> Result<Self> {
        let loads = ExternalLoads::new(model, &trial.grf_spec, &trial.grf_table)?;
        let mut id = InverseDynamics::new(model);
        let mut samples = Vec::with_capacity(traj.times_s.len());
        for f in 0..traj.times_s.len() {
            id.set_state(model, &traj.q[f], &traj.qd[f], &traj.qdd[f])?;
            samples.push((0..loads.forces.len()).map(|k| loads.sample(k, traj.times_s[f], &id)).collect());
        }
        let bodies = loads.forces.iter().map(|f| model.bodies()[f.body].name.clone()).collect();
        Ok(Self { times_s: traj.times_s.clone(), bodies, samples })
    }

    /// Move every force's point by `to − from` of the ankle joint on its
    /// side (`ankle_r` for a body ending in `_r`, `ankle_l` for `_l`),
    /// frame by frame (module docs).
    pub fn transfer(&self, from: &Model, from_traj: &CoordinateTrajectory, to: &Model, to_traj: &CoordinateTrajectory) -> Result<Self> {
        for traj in [from_traj, to_traj] {
            if traj.times_s.len() != self.times_s.len() {
                return Err(ExoError::FrameMismatch { motion: "trajectories", grf_frames: self.times_s.len(), motion_frames: traj.times_s.len() });
            }
        }
        let mut out = self.clone();
        for (k, b) in self.bodies.iter().enumerate() {
            let side = if b.ends_with("_r") {
                "ankle_r"
            } else if b.ends_with("_l") {
                "ankle_l"
            } else {
                return Err(ExoError::ForceSide { body: b.clone() });
            };
            let a0 = joint_centres(from, from_traj, side)?;
            let a1 = joint_centres(to, to_traj, side)?;
            for f in 0..self.times_s.len() {
                out.samples[f][k].point += a1[f] - a0[f];
            }
        }
        Ok(out)
    }

    /// Apply the loads of frame `f` to `id` (kinematics set), bodies found
    /// by name in `model`.
    pub fn apply(&self, model: &Model, f: usize, id: &mut InverseDynamics) -> Result<()> {
        for (k, b) in self.bodies.iter().enumerate() {
            let bi = model.body_index(b).ok_or_else(|| ExoError::GroundReactionBody { model: model.name().to_string(), body: b.clone() })?;
            let s = &self.samples[f][k];
            id.add_force_at_point(bi, &s.point, &s.force);
            id.add_torque(bi, &s.torque);
        }
        Ok(())
    }
}

/// `values` (sampled at `times`) resampled at `n` points evenly spread over
/// `[t0, t1]` (0 % … 100 % of a gait cycle), linear interpolation.
pub fn normalize_cycle(times: &[f64], values: &[f64], t0: f64, t1: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let x = t0 + (t1 - t0) * i as f64 / (n - 1).max(1) as f64;
            let m = times.len();
            if m == 0 {
                return f64::NAN;
            }
            if x <= times[0] {
                return values[0];
            }
            if x >= times[m - 1] {
                return values[m - 1];
            }
            let k = times.partition_point(|s| *s <= x).saturating_sub(1).min(m - 2);
            values[k] + (values[k + 1] - values[k]) * (x - times[k]) / (times[k + 1] - times[k])
        })
        .collect()
}
