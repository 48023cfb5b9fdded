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
//! * `CoordinateLimitForce`: applied ([`crate::passive`]); ID reports the
//!   generalised forces the actuators must add to it, as OpenSim does;
//! * muscles that were not excluded, and other force elements (springs,
//!   ligaments, bushings, contact, expression-based forces, …): Sinew
//!   cannot compute them, so the generalised forces would differ from
//!   OpenSim's by their contributions. Each is listed in
//!   [`ForcePlan::unsupported`] (type, name, file line), and the tool
//!   refuses to run unless unsupported elements are allowed
//!   ([`crate::tool::IdOptions::allow_unsupported`]).

use sinew_model::{ForceElement, Model, Unsupported};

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
    pub unsupported: Vec<Unsupported>,
    /// Active `CoordinateLimitForce`s, by index into `model.forces`.
    pub coordinate_limits: Vec<usize>,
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
            out.unsupported.push(Unsupported::force(
                f,
                "muscle not excluded from inverse dynamics; Sinew does not compute muscle forces there (add 'Muscles' to forces_to_exclude)",
            ));
        } else if is_actuator(f) {
            zero_actuators.push(f.name.clone());
        } else if f.type_name == "CoordinateLimitForce" {
            out.coordinate_limits.push(i);
        } else {
            out.unsupported.push(Unsupported::force(f, "force element not modelled by Sinew's inverse dynamics; its contribution would be missing"));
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
