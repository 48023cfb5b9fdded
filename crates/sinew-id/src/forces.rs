//! Which of a model's force elements stay on in inverse dynamics, after
//! OpenSim's `forces_to_exclude` (`DynamicsTool::disableModelForces`).
//!
//! * Keywords (any case): `All` excludes every force of the model's
//!   ForceSet; `Actuators` every actuator (muscles included); `Muscles`
//!   every muscle.
//! * Any other word names a ForceSet group (case-sensitive), whose members
//!   are excluded. Only when the ForceSet has no groups at all is the word
//!   taken as a force's name — OpenSim 4.6's rule
//!   (`DynamicsTool::disableModelForces`): in a model with groups (most
//!   public gait models have muscle groups) a single force cannot be
//!   excluded by name, and the word is reported as not found.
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
//! * muscles that were not excluded, and any other force that applies
//!   force (contact, …): Sinew does not compute them in ID, so the
//!   generalised forces would differ from OpenSim's by their
//!   contributions. Each is listed in [`ForcePlan::unsupported`] (type,
//!   name, file line), and the tool refuses to run unless unsupported
//!   elements are allowed ([`crate::tool::IdOptions::allow_unsupported`]).

use sinew_model::{ForceElement, Model, Unsupported};

/// Muscles: OpenSim `Muscle` subclasses (all carry `Muscle` in the name).
pub fn is_muscle(f: &ForceElement) -> bool {
    f.type_name.contains("Muscle")
}

/// Actuators: muscles and other `Actuator` subclasses.
pub fn is_actuator(f: &ForceElement) -> bool {
    is_muscle(f) || f.type_name.ends_with("Actuator") || matches!(f.type_name.as_str(), "ClutchedPathSpring" | "McKibbenActuator" | "BodyActuator")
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
    /// Every active passive element ([`crate::force_elements::PASSIVE_TYPES`],
    /// coordinate limits included), by index into `model.forces`.
    pub passive: Vec<usize>,
}

/// Apply OpenSim's exclusion rules (see module docs).
pub fn plan(model: &Model, forces_to_exclude: &[String]) -> ForcePlan {
    let mut on: Vec<bool> = model.forces().iter().map(|f| f.applies_force).collect();
    let mut notes = Vec::new();
    for word in forces_to_exclude {
        match word.to_ascii_uppercase().as_str() {
            "ALL" => on.iter_mut().for_each(|x| *x = false),
            "ACTUATORS" => {
                for (i, f) in model.forces().iter().enumerate() {
                    if is_actuator(f) {
                        on[i] = false;
                    }
                }
            }
            "MUSCLES" => {
                for (i, f) in model.forces().iter().enumerate() {
                    if is_muscle(f) {
                        on[i] = false;
                    }
                }
            }
            _ if !model.force_groups().is_empty() => match model.force_groups().iter().find(|(g, _)| g == word) {
                Some((_, members)) => {
                    for (i, f) in model.forces().iter().enumerate() {
                        if members.contains(&f.name) {
                            on[i] = false;
                        }
                    }
                }
                None => notes.push(format!(
                    "forces_to_exclude: no force group named '{word}' in model '{}' (its ForceSet has groups, so OpenSim looks up group names only)",
                    model.name()
                )),
            },
            _ => match model.forces().iter().position(|f| &f.name == word) {
                Some(i) => on[i] = false,
                None => notes.push(format!("forces_to_exclude: no force named '{word}' in model '{}'", model.name())),
            },
        }
    }
    let mut out = ForcePlan { notes, ..Default::default() };
    let mut zero_actuators = Vec::new();
    for (i, f) in model.forces().iter().enumerate() {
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
        } else if crate::force_elements::is_passive(&f.type_name) {
            if f.type_name == "CoordinateLimitForce" {
                out.coordinate_limits.push(i);
            }
            out.passive.push(i);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A pendulum with a muscle-less force set: two coordinate limit
    /// forces and a contact force, optionally grouped.
    fn model(groups: &str) -> Model {
        let text = format!(
            r#"<OpenSimDocument Version="40000"><Model name="m"><Ground name="ground"/>
  <BodySet><objects><Body name="b"><mass>1</mass><inertia>1 1 1 0 0 0</inertia></Body></objects></BodySet>
  <JointSet><objects><PinJoint name="j"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>
    <coordinates><Coordinate name="q"/></coordinates></PinJoint></objects></JointSet>
  <ForceSet><objects>
    <CoordinateLimitForce name="lim1"><coordinate>q</coordinate></CoordinateLimitForce>
    <CoordinateLimitForce name="lim2"><coordinate>q</coordinate></CoordinateLimitForce>
    <HuntCrossleyForce name="contact"/>
  </objects>{groups}</ForceSet>
</Model></OpenSimDocument>"#
        );
        sinew_io::osim::parse(&text, std::path::Path::new("m.osim")).unwrap()
    }

    fn names(m: &Model, idx: &[usize]) -> Vec<String> {
        idx.iter().map(|&i| m.forces()[i].name.clone()).collect()
    }

    #[test]
    fn names_exclude_forces_when_the_force_set_has_no_groups() {
        let m = model("");
        let p = plan(&m, &["lim2".into(), "contact".into()]);
        assert_eq!(names(&m, &p.active), ["lim1"]);
        assert!(p.unsupported.is_empty());
        let p = plan(&m, &["lim2".into()]);
        let u: Vec<&str> = p.unsupported.iter().map(|u| u.name.as_str()).collect();
        assert_eq!(u, ["contact"], "the contact force is refused, named");
        assert!(p.unsupported[0].to_string().starts_with("HuntCrossleyForce 'contact' (line "), "{}", p.unsupported[0]);
    }

    /// OpenSim 4.6 (`DynamicsTool::disableModelForces`) looks up group
    /// names only once the ForceSet has any group.
    #[test]
    fn with_groups_only_group_names_exclude() {
        let m = model(r#"<groups><ObjectGroup name="passive"><members> lim1 contact</members></ObjectGroup></groups>"#);
        assert_eq!(m.force_groups(), vec![("passive".to_string(), vec!["lim1".to_string(), "contact".to_string()])]);
        let p = plan(&m, &["passive".into()]);
        assert_eq!(names(&m, &p.active), ["lim2"]);
        let p = plan(&m, &["contact".into()]);
        assert_eq!(names(&m, &p.active), ["lim1", "lim2", "contact"], "a force name does nothing then");
        assert!(p.notes.iter().any(|n| n.contains("no force group named 'contact'")), "{:?}", p.notes);
        let p = plan(&m, &["all".into()]);
        assert!(p.active.is_empty());
    }
}
