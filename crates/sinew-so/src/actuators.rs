//! The actuators static optimisation distributes the demand over, and the
//! generalised force each produces per unit control.
//!
//! | kind | generalised force per unit control |
//! |---|---|
//! | muscle | `r_k · F(a=1)`, `r_k` OpenSim's moment arm, `F(a=1)` the muscle's force at full activation (rigid tendon, `sinew_muscle::hill`) |
//! | `CoordinateActuator` | `optimal_force` on its coordinate |
//! | `PathActuator` | `r_k · optimal_force` (tension along its path, OpenSim's moment arms) |
//! | `PointActuator` | `Jₚᵀ d · optimal_force`, direction `d` in ground or the body, point in ground or the body |
//! | `TorqueActuator` | `(J_ω,A − J_ω,B)ᵀ n · optimal_force`, axis `n` in ground or body A |
//!
//! Passive elements that are not actuators but apply force in OpenSim's SO
//! (`CoordinateLimitForce`, springs, bushings, ligaments, path springs:
//! [`sinew_id::force_elements`]) are subtracted from the demand. Any other
//! force that applies force is refused by name.

use nalgebra::{DMatrix, Vector3};
use sinew_model::{ForceElement, Model, Workspace};
use sinew_muscle::hill::{Muscle, MuscleKind};
use sinew_muscle::path::{MomentArmConvention, MusclePath, PathWorkspace};

use crate::SoError;
pub use sinew_id::force_elements::PassiveForces;
pub use sinew_id::passive::{CoordinateLimit, smooth_step};
use sinew_model::{BodyIndex, CoordIndex};

/// One actuator of the problem.
pub enum Actuator {
    Muscle { path: MusclePath, model: Muscle, work: PathWorkspace },
    Coordinate { coord: CoordIndex, optimal_force: f64 },
    Path { path: MusclePath, work: PathWorkspace, optimal_force: f64 },
    Point { body: BodyIndex, point: Vector3<f64>, point_is_global: bool, direction: Vector3<f64>, force_is_global: bool, optimal_force: f64 },
    Torque { body_a: BodyIndex, body_b: BodyIndex, axis: Vector3<f64>, torque_is_global: bool, optimal_force: f64 },
}

/// A named actuator with its control bounds.
pub struct ActuatorEntry {
    pub name: String,
    pub lower: f64,
    pub upper: f64,
    pub actuator: Actuator,
}

fn scalar(f: &ForceElement, key: &str, default: f64) -> f64 {
    f.scalars.get(key).copied().unwrap_or(default)
}

fn flag(f: &ForceElement, key: &str, default: bool) -> bool {
    f.texts.get(key).map(|t| t.eq_ignore_ascii_case("true")).unwrap_or(default)
}

fn vec3(f: &ForceElement, key: &str, default: Vector3<f64>) -> Vector3<f64> {
    f.vectors.get(key).filter(|v| v.len() == 3).map(|v| Vector3::new(v[0], v[1], v[2])).unwrap_or(default)
}

fn incomplete(f: &ForceElement, what: &'static str) -> SoError {
    SoError::Incomplete { type_name: f.type_name.clone(), actuator: f.name.clone(), what }
}

fn body_by_text(model: &Model, f: &ForceElement, keys: &[&str]) -> Result<Option<BodyIndex>, SoError> {
    for k in keys {
        if let Some(t) = f.texts.get(*k) {
            let name = t.trim().trim_end_matches('/').rsplit('/').next().unwrap_or("");
            if name.is_empty() {
                continue;
            }
            return model.body_index(name).map(Some).ok_or_else(|| SoError::UnknownBody { actuator: f.name.clone(), body: name.to_string() });
        }
    }
    Ok(None)
}

/// Muscle volume proxy `F₀ · l_opt` (PCSA × optimal fibre length, up to the
/// specific tension), for volume-weighted costs; `None` for non-muscles.
pub fn muscle_volume(e: &ActuatorEntry) -> Option<f64> {
    match &e.actuator {
        Actuator::Muscle { model, .. } => {
            let b = model.base();
            Some(b.max_isometric_force_n * b.optimal_fiber_length_m)
        }
        _ => None,
    }
}

/// Reserve actuators for a model that comes without a reserve file: one
/// unbounded `CoordinateActuator` named `reserve_<coordinate>` with
/// `optimal_force_nm` (N·m, or N for translations) on every coordinate that
/// is neither locked nor driven by a coupler constraint and has no
/// CoordinateActuator among `existing` (the model's forces and any reserve
/// file). A small optimal force makes a reserve expensive in the
/// Σ aᵖ cost, so muscles are used first (OpenSim's best practice; 1 N·m is
/// what the bundled reserve files use).
pub fn reserve_actuators(model: &Model, existing: &[ForceElement], optimal_force_nm: f64) -> Result<Vec<ForceElement>, SoError> {
    if !(optimal_force_nm > 0.0 && optimal_force_nm.is_finite()) {
        return Err(SoError::ReserveForce(optimal_force_nm));
    }
    let dependent: Vec<CoordIndex> = model.couplers().iter().map(|c| c.dependent).collect();
    let actuated: Vec<CoordIndex> = existing.iter().filter(|f| f.type_name == "CoordinateActuator").filter_map(|f| f.coordinate).collect();
    Ok(model
        .coordinates()
        .iter()
        .enumerate()
        .filter(|&(i, c)| !c.locked && !dependent.contains(&CoordIndex(i)) && !actuated.contains(&CoordIndex(i)))
        .map(|(i, c)| ForceElement {
            name: format!("reserve_{}", c.name),
            type_name: "CoordinateActuator".into(),
            applies_force: true,
            scalars: [
                ("optimal_force".to_string(), optimal_force_nm),
                ("min_control".to_string(), f64::NEG_INFINITY),
                ("max_control".to_string(), f64::INFINITY),
            ]
            .into_iter()
            .collect(),
            texts: [("coordinate".to_string(), c.name.clone())].into_iter().collect(),
            vectors: Default::default(),
            nested_scalars: Default::default(),
            functions: Default::default(),
            path: Vec::new(),
            wraps: Vec::new(),
            coordinate: Some(CoordIndex(i)),
            ..Default::default()
        })
        .collect())
}

/// The forces applying force (model and `extra`) that [`build`] leaves out
/// because Sinew's static optimisation does not model them: muscle types
/// without a Hill model here and force elements other than the actuators
/// and passive forces of the module table.
pub fn unsupported_forces(model: &Model, extra: &[ForceElement]) -> Vec<sinew_model::Unsupported> {
    model
        .forces()
        .iter()
        .chain(extra)
        .filter(|f| f.applies_force)
        .filter(|f| {
            !sinew_muscle::hill::is_supported_muscle(&f.type_name)
                && !matches!(f.type_name.as_str(), "CoordinateActuator" | "PointActuator" | "TorqueActuator" | "PathActuator")
                && !sinew_id::force_elements::is_passive(&f.type_name)
        })
        .map(|f| {
            let what = if f.type_name.contains("Muscle") { "muscle model" } else { "force element" };
            sinew_model::Unsupported::force(
                f,
                format!("{what} not modelled by Sinew's static optimisation; without it the muscle forces would not be OpenSim's"),
            )
        })
        .collect()
}

/// Build the actuators from the model's forces (those applying force) and
/// extra force elements (reserves), in that order, as OpenSim lists them;
/// also returns the passive elements (applied, not optimised) and notes.
/// `deprecated_thelen`: treat `Thelen2003Muscle` as `Thelen2003Muscle_Deprecated`.
pub fn build(model: &Model, extra: &[ForceElement], deprecated_thelen: bool) -> Result<(Vec<ActuatorEntry>, PassiveForces, Vec<String>), SoError> {
    let mut acts = Vec::new();
    let mut passive = Vec::new();
    let mut ignored = Vec::new();
    for f in model.forces().iter().chain(extra) {
        if !f.applies_force {
            continue;
        }
        let t = f.type_name.as_str();
        if sinew_muscle::hill::is_supported_muscle(t) {
            let kind =
                if deprecated_thelen && t == "Thelen2003Muscle" { MuscleKind::Thelen2003Deprecated } else { MuscleKind::from_type_name(t).expect("supported") };
            let m = Muscle::from_force_element_as(f, kind).map_err(|source| SoError::Muscle { muscle: f.name.clone(), source })?;
            let path = MusclePath::new(model, f)?;
            let (lower, upper) = m.control_bounds();
            push_unique(
                &mut acts,
                &mut ignored,
                ActuatorEntry { name: f.name.clone(), lower, upper, actuator: Actuator::Muscle { path, model: m, work: PathWorkspace::new() } },
            );
            continue;
        }
        let (lower, upper) = (scalar(f, "min_control", f64::NEG_INFINITY), scalar(f, "max_control", f64::INFINITY));
        let optimal_force = scalar(f, "optimal_force", 1.0);
        let actuator = match t {
            "CoordinateActuator" => {
                let coord = f.coordinate.ok_or_else(|| incomplete(f, "coordinate"))?;
                Actuator::Coordinate { coord, optimal_force }
            }
            "PathActuator" => {
                let path = MusclePath::new(model, f)?;
                Actuator::Path { path, work: PathWorkspace::new(), optimal_force }
            }
            "PointActuator" => {
                let body = match f.bodies.first() {
                    Some(b) => *b,
                    None => body_by_text(model, f, &["body", "socket_body"])?.ok_or_else(|| incomplete(f, "body"))?,
                };
                Actuator::Point {
                    body,
                    point: vec3(f, "point", Vector3::zeros()),
                    point_is_global: flag(f, "point_is_global", false),
                    direction: vec3(f, "direction", Vector3::x()),
                    force_is_global: flag(f, "force_is_global", false),
                    optimal_force,
                }
            }
            "TorqueActuator" => {
                let body_a = body_by_text(model, f, &["bodyA", "socket_bodyA"])?.ok_or_else(|| incomplete(f, "bodyA"))?;
                let body_b = body_by_text(model, f, &["bodyB", "socket_bodyB"])?.unwrap_or(BodyIndex::GROUND);
                Actuator::Torque { body_a, body_b, axis: vec3(f, "axis", Vector3::x()), torque_is_global: flag(f, "torque_is_global", true), optimal_force }
            }
            t if sinew_id::force_elements::is_passive(t) => {
                passive.push(f);
                continue;
            }
            // Any other element is one of [`unsupported_forces`]: the tool
            // refuses it before building unless it was allowed to leave it
            // out (and records it then).
            _ => continue,
        };
        push_unique(&mut acts, &mut ignored, ActuatorEntry { name: f.name.clone(), lower, upper, actuator });
    }
    let passive = PassiveForces::from_elements(model, passive)?;
    Ok((acts, passive, ignored))
}

/// Add an actuator; one with the name of an earlier one (a force-set file
/// repeating the model's reserves) replaces it in place, so every name
/// appears once, as in OpenSim's output.
fn push_unique(acts: &mut Vec<ActuatorEntry>, notes: &mut Vec<String>, e: ActuatorEntry) {
    match acts.iter().position(|a| a.name == e.name) {
        Some(i) => {
            notes.push(format!("actuator '{}' is defined twice (model and force-set file); the later definition is used", e.name));
            acts[i] = e;
        }
        None => acts.push(e),
    }
}

/// Angular-velocity Jacobian row contribution: `J_ω(body)ᵀ n` added into `col`.
fn add_angular(model: &Model, ws: &Workspace, body: BodyIndex, n: &Vector3<f64>, scale: f64, col: &mut [f64]) {
    for &ji in model.support(body) {
        for c in &ws.columns[ji] {
            col[c.coord] += scale * c.w.dot(n);
        }
    }
}

/// Fill column `i` of `a` (nq × n_act, all coordinates) for each actuator at
/// the current kinematics (`ws` evaluated at `q`), and return per muscle the
/// force at full activation (N; 0 for other actuators: their optimal force
/// is in the matrix).
///
/// With `passive`, the generalised forces of the muscles' passive fibre
/// forces (rigid tendon, `F₀ f_PE cos α` along the tendon) are added into it.
#[allow(clippy::too_many_arguments)]
pub fn fill_matrix(
    model: &Model,
    ws: &Workspace,
    q: &[f64],
    qd: &[f64],
    acts: &mut [ActuatorEntry],
    a: &mut DMatrix<f64>,
    unit_force: &mut [f64],
    scratch: &mut Vec<f64>,
    mut passive: Option<&mut [f64]>,
) {
    let nq = model.nq();
    a.fill(0.0);
    // One buffer, allocated on the first frame: the path-speed scratch and
    // the generalised-force column of the actuator at hand.
    scratch.resize(2 * nq, 0.0);
    let (speed_scratch, col) = scratch.split_at_mut(nq);
    for (i, e) in acts.iter_mut().enumerate() {
        col.iter_mut().for_each(|v| *v = 0.0);
        match &mut e.actuator {
            Actuator::Muscle { path, model: m, work } => {
                let l = path.update(ws, work);
                // OpenSim: the fibre speed from its getLengtheningSpeed and the
                // forces from its computeMomentArm, both with the wrap tangent
                // points held. (The exact path derivative differs on paths that
                // wrap over two or more objects: on das3_simplified it moved
                // Sinew's SO cost 4.4e-4 away from OpenSim's.)
                let v = path.lengthening_speed(model, ws, work, qd, MomentArmConvention::OpenSim, speed_scratch);
                path.moment_arms(model, ws, work, MomentArmConvention::OpenSim, col);
                let f = m.so_force_per_activation(l, v);
                if let Some(p) = passive.as_deref_mut() {
                    let fp = m.rigid_tendon(l, v).passive_force_along_tendon_n;
                    for k in 0..nq {
                        p[k] += col[k] * fp;
                    }
                }
                unit_force[i] = f;
                col.iter_mut().for_each(|r| *r *= f);
            }
            Actuator::Coordinate { coord, optimal_force } => {
                col[*coord] = *optimal_force;
                unit_force[i] = *optimal_force;
            }
            Actuator::Path { path, work, optimal_force } => {
                // OpenSim's PathActuator: tension = control × optimal_force
                // along the path, generalised force r_k × tension.
                path.update(ws, work);
                path.moment_arms(model, ws, work, MomentArmConvention::OpenSim, col);
                col.iter_mut().for_each(|r| *r *= *optimal_force);
                unit_force[i] = *optimal_force;
            }
            Actuator::Point { body, point, point_is_global, direction, force_is_global, optimal_force } => {
                let x = &ws.x_gb[*body];
                let p = if *point_is_global { *point } else { x.transform_point(&(*point).into()).coords };
                let d = if *force_is_global { *direction } else { x.rotation * *direction };
                let d = d * *optimal_force;
                for &ji in model.support(*body) {
                    let r = p - ws.o_m[ji];
                    for c in &ws.columns[ji] {
                        col[c.coord] += (c.w.cross(&r) + c.v).dot(&d);
                    }
                }
                unit_force[i] = *optimal_force;
            }
            Actuator::Torque { body_a, body_b, axis, torque_is_global, optimal_force } => {
                let n = if *torque_is_global { *axis } else { ws.x_gb[*body_a].rotation * *axis };
                add_angular(model, ws, *body_a, &n, *optimal_force, col);
                add_angular(model, ws, *body_b, &n, -*optimal_force, col);
                unit_force[i] = *optimal_force;
            }
        }
        let _ = q;
        for k in 0..nq {
            a[(k, i)] = col[k];
        }
    }
}
