//! Force reporter (OpenSim 4.6 `ForceReporter`): every force's
//! `getRecordValues` at each frame, in the model's force order, then the
//! external loads.
//!
//! | force | columns |
//! |---|---|
//! | muscles and actuators | `<name>`: the actuation (tension N, N·m or N) |
//! | passive elements | as [`sinew_id::force_elements::PassiveForces::record_labels`] |
//! | external forces | `<body>_<name>_Fx…Fz` (ground), `_px…pz` (in the body), `_Tx…Tz` |
//!
//! Constraint forces (`include_constraint_forces`) are not reported.

use sinew_id::InverseDynamics;
use sinew_id::external_loads::ExternalLoads;
use sinew_id::force_elements::ElementState;
use sinew_model::Model;

use crate::model_forces::{ForcesWorkspace, ModelForces};

/// Labels and the layout of the passive elements' values, built once.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceReporterSpec {
    pub labels: Vec<String>,
    /// Per passive element: offset and count in its record values.
    passive: Vec<(usize, usize)>,
}

impl ForceReporterSpec {
    pub fn new(model: &Model, forces: &ModelForces, loads: Option<&ExternalLoads>) -> Self {
        let per = forces.passive.record_labels_per_element(model);
        let mut passive = Vec::with_capacity(per.len());
        let mut acc = 0;
        for l in &per {
            passive.push((acc, l.len()));
            acc += l.len();
        }
        let mut labels = Vec::new();
        for &(is_act, i) in &forces.order {
            if is_act {
                labels.push(forces.actuators[i].name.clone());
            } else {
                labels.extend_from_slice(&per[i]);
            }
        }
        if let Some(l) = loads {
            for f in &l.forces {
                let base = format!("{}_{}", model.bodies()[f.body].name, f.name);
                if f.applies_force() {
                    labels.extend(["Fx", "Fy", "Fz"].map(|s| format!("{base}_{s}")));
                    if f.specifies_point() {
                        labels.extend(["px", "py", "pz"].map(|s| format!("{base}_{s}")));
                    }
                }
                if f.applies_torque() {
                    labels.extend(["Tx", "Ty", "Tz"].map(|s| format!("{base}_{s}")));
                }
            }
        }
        Self { labels, passive }
    }

    /// One row at the state (actuation set in `fw`, kinematics in `id`).
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        model: &Model,
        forces: &mut ModelForces,
        fw: &ForcesWorkspace,
        state: &ElementState,
        loads: Option<&ExternalLoads>,
        id: &InverseDynamics,
        t: f64,
        values: &mut Vec<f64>,
    ) -> Vec<f64> {
        values.clear();
        forces.passive.record(model, state, values);
        let mut row = Vec::with_capacity(self.labels.len());
        for &(is_act, i) in &forces.order {
            if is_act {
                row.push(fw.actuation[i]);
            } else {
                let (o, n) = self.passive[i];
                row.extend_from_slice(&values[o..o + n]);
            }
        }
        if let Some(l) = loads {
            let mw = &id.kin.motion;
            for (k, f) in l.forces.iter().enumerate() {
                let s = l.sample(k, t, id);
                if f.applies_force() {
                    row.extend_from_slice(s.force.as_slice());
                    if f.specifies_point() {
                        // The point located in the applied-to body.
                        let p = mw.rot[f.body].transpose() * (s.point - mw.pos[f.body]);
                        row.extend_from_slice(p.as_slice());
                    }
                }
                if f.applies_torque() {
                    row.extend_from_slice(s.torque.as_slice());
                }
            }
        }
        row
    }
}
