//! Which of a model's force elements stay on in inverse dynamics, after
//! OpenSim's `forces_to_exclude` (`DynamicsTool::disableModelForces`).
//!
//! * Keywords (any case): `All` excludes every force of the model's
//!   ForceSet; `Actuators` every actuator (muscles included); `Muscles`
//!   every muscle.
//! * Any other word names a force (case-sensitive). Force *groups* of the
//!   ForceSet are not read by Sinew's model loader, so a group name is
//!   reported as not found (OpenSim would disable its members).
//!
//! What remains, and how Sinew treats it:
//!
//! * actuators other than muscles (`CoordinateActuator`, `PointActuator`,
//!   `TorqueActuator`, …): zero, because ID runs without controls (OpenSim's
//!   default controls are zero) — reported as a note;
//! * passive force elements (`CoordinateLimitForce`, springs, bushings,
//!   ligaments, path springs: [`crate::force_elements`]): applied; ID
//!   reports the generalised forces the actuators must add to them, as
//!   OpenSim does;
//! * muscles that were not excluded: Sinew does not compute their state
//!   in ID; each is reported as a warning;
//! * any other force that applies force (contact, …): refused by name
//!   ([`ForcePlan::refused`]), since the result would lack it.

use sinew_model::{ForceElement, Model};

/// Muscles: OpenSim `Muscle` subclasses (all carry `Muscle` in the name).
pub fn is_muscle(f: &ForceElement) -> bool {
    f.type_name.contains("Muscle")
}

/// Actuators: muscles and other `Actuator` subclasses.
pub fn is_actuator(f: &ForceElement) -> bool {
    is_muscle(f)
        || f.type_name.ends_with("Actuator")
        || matches!(f.type_name.as_str(), "ClutchedPathSpring" | "McKibbenActuator" | "BodyActuator")
}

/// The outcome of `forces_to_exclude` on a model.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ForcePlan {
    /// Forces left on, by index into `model.forces`.
    pub active: Vec<usize>,
    /// Informational notes (zero actuators, names not found).
    pub notes: Vec<String>,
    /// Forces left on that Sinew cannot compute.
    pub unsupported: Vec<String>,
    /// Active `CoordinateLimitForce`s, by index into `model.forces`.
    pub coordinate_limits: Vec<usize>,
    /// Every active passive element ([`crate::force_elements::PASSIVE_TYPES`],
    /// coordinate limits included), by index into `model.forces`.
    pub passive: Vec<usize>,
    /// Active forces Sinew cannot compute (name and type), which make a run
    /// an error.
    pub refused: Vec<String>,
}

/// Apply OpenSim's exclusion rules (see module docs).
pub fn plan(model: &Model, forces_to_exclude: &[String]) -> ForcePlan {
    let mut on: Vec<bool> = model.forces.iter().map(|f| f.applies_force).collect();
    let mut notes = Vec::new();
    for word in forces_to_exclude {
        match word.to_ascii_uppercase().as_str() {
            "ALL" => on.iter_mut().for_each(|x| *x = false),
            "ACTUATORS" => {
                for (i, f) in model.forces.iter().enumerate() {
                    if is_actuator(f) {
                        on[i] = false;
                    }
                }
            }
            "MUSCLES" => {
                for (i, f) in model.forces.iter().enumerate() {
                    if is_muscle(f) {
                        on[i] = false;
                    }
                }
            }
            _ => match model.forces.iter().position(|f| &f.name == word) {
                Some(i) => on[i] = false,
                None => notes.push(format!(
                    "forces_to_exclude: no force named '{word}' in model '{}' (force groups are not read by Sinew)",
                    model.name
                )),
            },
        }
    }
    let mut out = ForcePlan { notes, ..Default::default() };
    let mut zero_actuators = Vec::new();
    for (i, f) in model.forces.iter().enumerate() {
        if !on[i] {
            continue;
        }
        out.active.push(i);
        if is_muscle(f) {
            out.unsupported.push(format!(
                "muscle '{}' ({}) is not excluded; Sinew does not compute muscle forces in ID (add 'Muscles' to forces_to_exclude)",
                f.name, f.type_name
            ));
        } else if is_actuator(f) {
            zero_actuators.push(f.name.clone());
        } else if crate::force_elements::is_passive(&f.type_name) {
            if f.type_name == "CoordinateLimitForce" {
                out.coordinate_limits.push(i);
            }
            out.passive.push(i);
        } else {
            out.refused.push(format!("'{}' ({})", f.name, f.type_name));
        }
    }
    if !zero_actuators.is_empty() {
        out.notes.push(format!(
            "{} actuator(s) left on produce no force without controls (as in OpenSim's ID): {}",
            zero_actuators.len(),
            zero_actuators.join(", ")
        ));
    }
    out
}
