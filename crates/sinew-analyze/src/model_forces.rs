//! Everything a model applies at a state, as OpenSim 4.6 does in
//! `realizeDynamics`: muscles along their paths, coordinate, point and
//! torque actuators, and the passive force elements
//! ([`sinew_id::force_elements`]). External loads and gravity are added by
//! the caller ([`crate::tool`]).
//!
//! # Actuators
//!
//! | type | load (actuation `a`) |
//! |---|---|
//! | muscle | tension `a` along the path ([`sinew_muscle::path::MusclePath::equivalent_forces`]) |
//! | `CoordinateActuator` | generalised force `a` on its coordinate |
//! | `PointActuator` | `a d̂` at the point (`d̂`, point in ground or the body) |
//! | `TorqueActuator` | `a n̂` on body A, `−a n̂` on body B |
//!
//! A muscle's actuation is its tendon force at its state (activation, fibre
//! length; [`sinew_muscle::hill::fiber_state`]), unless overridden — as
//! OpenSim's `JointReaction` does with a `forces_file`
//! (`ScalarActuator::setOverrideActuation`). Other actuators have no
//! controls in an analysis, so their actuation is zero unless overridden.

use nalgebra::Vector3;
use sinew_id::InverseDynamics;
use sinew_id::force_elements::{ElementState, ForceSink, PassiveForces};
use sinew_model::velocity::MotionWorkspace;
use sinew_model::{ForceElement, Model, Workspace};
use sinew_muscle::hill::Muscle;
use sinew_muscle::hill::fiber_state::FiberState;
use sinew_muscle::path::{MomentArmConvention, MusclePath, PathWorkspace};

use crate::AnalyzeError;
use sinew_model::BodyIndex;
use sinew_model::CoordIndex;

/// How an actuator applies its actuation.
#[derive(Debug, Clone)]
pub enum ActuatorKind {
    Muscle {
        path: MusclePath,
        muscle: Box<Muscle>,
        /// `default_activation` [0.05].
        default_activation: f64,
        /// `default_fiber_length` [0.1], m.
        default_fiber_length_m: f64,
    },
    Coordinate {
        coord: CoordIndex,
    },
    Point {
        body: BodyIndex,
        point: Vector3<f64>,
        point_is_global: bool,
        direction: Vector3<f64>,
        force_is_global: bool,
    },
    Torque {
        body_a: BodyIndex,
        body_b: BodyIndex,
        axis: Vector3<f64>,
        torque_is_global: bool,
    },
}

/// A named actuator.
#[derive(Debug, Clone)]
pub struct Actuator {
    pub name: String,
    pub type_name: String,
    pub kind: ActuatorKind,
}

impl Actuator {
    pub fn is_muscle(&self) -> bool {
        matches!(self.kind, ActuatorKind::Muscle { .. })
    }
}

/// The model's force elements, built once.
#[derive(Debug, Clone)]
pub struct ModelForces {
    /// Muscles and actuators in OpenSim's order (model forces, then the
    /// force-set files'; a repeated name replaces the earlier one in place).
    pub actuators: Vec<Actuator>,
    pub passive: PassiveForces,
    /// Names and types of all force elements in the order OpenSim lists
    /// them (for `ForceReporter`): `(is_actuator, index)` into
    /// [`ModelForces::actuators`] or the passive elements.
    pub order: Vec<(bool, usize)>,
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

fn body_named(model: &Model, f: &ForceElement, keys: &[&str]) -> Result<Option<BodyIndex>, AnalyzeError> {
    for k in keys {
        if let Some(t) = f.texts.get(*k) {
            let name = t.trim().trim_end_matches('/').rsplit('/').next().unwrap_or("");
            if name.is_empty() {
                continue;
            }
            return model
                .body_index(name)
                .map(Some)
                .ok_or_else(|| AnalyzeError::Invalid(format!("{} '{}': body '{name}' is not in model '{}'", f.type_name, f.name, model.name())));
        }
    }
    Ok(None)
}

fn unit(v: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n > 0.0 { v / n } else { v }
}

impl ModelForces {
    /// Build from the model's forces that apply force (unless
    /// `replace_force_set`) followed by `extra` (force-set files). A force
    /// Sinew cannot compute is an error naming it.
    pub fn new(model: &Model, extra: &[ForceElement], replace_force_set: bool) -> Result<Self, AnalyzeError> {
        let own: &[ForceElement] = if replace_force_set { &[] } else { model.forces() };
        let mut actuators: Vec<Actuator> = Vec::new();
        let mut passive = Vec::new();
        let mut order = Vec::new();
        for f in own.iter().chain(extra) {
            if !f.applies_force {
                continue;
            }
            let t = f.type_name.as_str();
            let kind = if sinew_muscle::hill::is_supported_muscle(t) {
                let muscle = Muscle::from_force_element(f)?;
                let path = MusclePath::new(model, f)?;
                // OpenSim constructs the property with the optimal fibre length
                // at construction time, i.e. the class default 0.1 m.
                let dfl = scalar(f, "default_fiber_length", 0.1);
                ActuatorKind::Muscle { path, muscle: Box::new(muscle), default_activation: scalar(f, "default_activation", 0.05), default_fiber_length_m: dfl }
            } else {
                match t {
                    "CoordinateActuator" => ActuatorKind::Coordinate {
                        coord: f.coordinate.ok_or_else(|| AnalyzeError::Invalid(format!("CoordinateActuator '{}' names no coordinate", f.name)))?,
                    },
                    "PointActuator" => {
                        let body = match f.bodies.first() {
                            Some(b) => *b,
                            None => body_named(model, f, &["body", "socket_body"])?
                                .ok_or_else(|| AnalyzeError::Invalid(format!("PointActuator '{}' names no body", f.name)))?,
                        };
                        ActuatorKind::Point {
                            body,
                            point: vec3(f, "point", Vector3::zeros()),
                            point_is_global: flag(f, "point_is_global", false),
                            direction: unit(vec3(f, "direction", Vector3::x())),
                            force_is_global: flag(f, "force_is_global", false),
                        }
                    }
                    "TorqueActuator" => ActuatorKind::Torque {
                        body_a: body_named(model, f, &["bodyA", "socket_bodyA"])?
                            .ok_or_else(|| AnalyzeError::Invalid(format!("TorqueActuator '{}' names no bodyA", f.name)))?,
                        body_b: body_named(model, f, &["bodyB", "socket_bodyB"])?.unwrap_or(BodyIndex::GROUND),
                        axis: unit(vec3(f, "axis", Vector3::x())),
                        torque_is_global: flag(f, "torque_is_global", true),
                    },
                    t if sinew_id::force_elements::is_passive(t) => {
                        order.push((false, passive.len()));
                        passive.push(f);
                        continue;
                    }
                    other => {
                        return Err(AnalyzeError::Unsupported(format!(
                            "force '{}' is a {other}, which Sinew's analyses cannot compute (remove it from the model, or set appliesForce false)",
                            f.name
                        )));
                    }
                }
            };
            let a = Actuator { name: f.name.clone(), type_name: f.type_name.clone(), kind };
            match actuators.iter().position(|x| x.name == a.name) {
                Some(i) => actuators[i] = a,
                None => {
                    order.push((true, actuators.len()));
                    actuators.push(a);
                }
            }
        }
        let passive = PassiveForces::from_elements(model, passive)?;
        Ok(Self { actuators, passive, order })
    }

    /// Indices of the muscles in [`ModelForces::actuators`].
    pub fn muscles(&self) -> impl Iterator<Item = usize> + '_ {
        self.actuators.iter().enumerate().filter(|(_, a)| a.is_muscle()).map(|(i, _)| i)
    }
}

/// Per-worker state of [`ModelForces`] at one frame.
#[derive(Debug, Clone)]
pub struct ForcesWorkspace {
    /// One path workspace per actuator (used by muscles only).
    pub paths: Vec<PathWorkspace>,
    /// Path length (m) and OpenSim lengthening speed (m/s) per actuator
    /// (muscles; NaN otherwise), after [`ForcesWorkspace::update_paths`].
    pub lengths_m: Vec<f64>,
    pub speeds_mps: Vec<f64>,
    /// Actuation per actuator (muscle tension N; N·m or N).
    pub actuation: Vec<f64>,
    /// Fibre state per actuator (muscles computed from their states).
    pub fibers: Vec<Option<FiberState>>,
    /// Whether each muscle's path is at the current pose (see
    /// [`ForcesWorkspace::defer_paths`]).
    path_at: Vec<PathAt>,
    scratch: Vec<f64>,
}

/// Where a muscle's path workspace stands at the current pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PathAt {
    /// Evaluated at this pose.
    Current,
    /// Not evaluated yet: evaluated when the muscle pulls.
    Deferred,
    /// Holds this pose's path from an earlier evaluation
    /// ([`ForcesWorkspace::restore_path`]); otherwise as `Deferred`.
    Given,
}

impl ForcesWorkspace {
    pub fn new(model: &Model, forces: &ModelForces) -> Self {
        let n = forces.actuators.len();
        Self {
            paths: vec![PathWorkspace::new(); n],
            lengths_m: vec![f64::NAN; n],
            speeds_mps: vec![f64::NAN; n],
            actuation: vec![0.0; n],
            fibers: vec![None; n],
            path_at: vec![PathAt::Deferred; n],
            scratch: vec![0.0; model.nq()],
        }
    }

    /// Evaluate every muscle path at the pose in `kin` with rates `qd`.
    pub fn update_paths(&mut self, model: &Model, forces: &ModelForces, kin: &Workspace, qd: &[f64]) {
        for (i, a) in forces.actuators.iter().enumerate() {
            if let ActuatorKind::Muscle { path, .. } = &a.kind {
                self.lengths_m[i] = path.update(kin, &mut self.paths[i]);
                self.speeds_mps[i] = path.lengthening_speed(model, kin, &self.paths[i], qd, MomentArmConvention::OpenSim, &mut self.scratch);
                self.path_at[i] = PathAt::Current;
            }
        }
    }

    /// A new pose in `kin` whose muscle states are not needed (every
    /// actuation is given): each muscle's path is evaluated only when
    /// [`ForcesWorkspace::apply`] pulls along it with a tension other than
    /// zero (a path is a function of the pose alone, so the skipped ones
    /// change nothing); lengths and speeds are left unset (NaN).
    pub fn defer_paths(&mut self) {
        self.path_at.iter_mut().for_each(|c| *c = PathAt::Deferred);
        self.lengths_m.iter_mut().for_each(|v| *v = f64::NAN);
        self.speeds_mps.iter_mut().for_each(|v| *v = f64::NAN);
    }

    /// Actuator `i`'s path as `state` left it (the same model's path at
    /// this pose, evaluated earlier: [`sinew_muscle::path::PathState`]),
    /// after [`ForcesWorkspace::defer_paths`].
    pub fn restore_path(&mut self, i: usize, state: &sinew_muscle::path::PathState) {
        self.paths[i].restore(state);
        self.lengths_m[i] = self.paths[i].length_m();
        self.path_at[i] = PathAt::Given;
    }

    /// Set every actuation: `overrides[i]` where given, else a muscle's
    /// tendon force at activation `activations[i]` and fibre length
    /// `fiber_lengths[i]` (after [`ForcesWorkspace::update_paths`]), else 0.
    pub fn set_actuation(
        &mut self,
        forces: &ModelForces,
        activations: &[f64],
        fiber_lengths: &[f64],
        overrides: Option<&[Option<f64>]>,
    ) -> Result<(), AnalyzeError> {
        for (i, a) in forces.actuators.iter().enumerate() {
            let over = overrides.and_then(|o| o[i]);
            self.fibers[i] = None;
            self.actuation[i] = match (&a.kind, over) {
                (ActuatorKind::Muscle { muscle, .. }, None) => {
                    match muscle.fiber_state(activations[i], fiber_lengths[i], self.lengths_m[i], self.speeds_mps[i])? {
                        Some(s) => {
                            self.fibers[i] = Some(s);
                            s.tendon_force_n
                        }
                        None => f64::NAN,
                    }
                }
                (_, Some(v)) => v,
                (_, None) => 0.0,
            };
        }
        Ok(())
    }

    /// Apply the actuators (at their actuation) and the passive elements.
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &mut self,
        model: &Model,
        forces: &mut ModelForces,
        kin: &Workspace,
        motion: &MotionWorkspace,
        q: &[f64],
        qd: &[f64],
        sink: &mut dyn ForceSink,
    ) {
        for (i, a) in forces.actuators.iter().enumerate() {
            let act = self.actuation[i];
            match &a.kind {
                ActuatorKind::Muscle { path, .. } => {
                    if self.path_at[i] != PathAt::Current {
                        // A slack muscle pulls on nothing.
                        if act == 0.0 {
                            continue;
                        }
                        if self.path_at[i] == PathAt::Deferred {
                            path.update(kin, &mut self.paths[i]);
                        }
                        self.path_at[i] = PathAt::Current;
                    }
                    self.scratch.iter_mut().for_each(|v| *v = 0.0);
                    path.equivalent_forces(model, kin, &self.paths[i], act, |b, p, f| sink.point_force(b, &p, &f), &mut self.scratch);
                    for (k, g) in self.scratch.iter().enumerate() {
                        if *g != 0.0 {
                            sink.generalized(CoordIndex(k), *g);
                        }
                    }
                }
                ActuatorKind::Coordinate { coord } => sink.generalized(*coord, act),
                ActuatorKind::Point { body, point, point_is_global, direction, force_is_global } => {
                    let x = &kin.x_gb[*body];
                    let p = if *point_is_global { *point } else { x.transform_point(&(*point).into()).coords };
                    let d = if *force_is_global { *direction } else { x.rotation * direction };
                    sink.point_force(*body, &p, &(d * act));
                }
                ActuatorKind::Torque { body_a, body_b, axis, torque_is_global } => {
                    let n = if *torque_is_global { *axis } else { kin.x_gb[*body_a].rotation * axis };
                    sink.torque(*body_a, &(n * act));
                    sink.torque(*body_b, &(-n * act));
                }
            }
        }
        let state = ElementState { kin, motion, q, qd };
        forces.passive.apply(model, &state, sink);
    }
}

/// A [`ForceSink`] that keeps the loads, to apply them to an
/// [`InverseDynamics`] solve later (its kinematics are borrowed while the
/// loads are produced).
#[derive(Debug, Clone, Default)]
pub struct LoadBuffer {
    pub point_forces: Vec<(BodyIndex, Vector3<f64>, Vector3<f64>)>,
    pub torques: Vec<(BodyIndex, Vector3<f64>)>,
    /// Generalised forces per coordinate.
    pub mobility: Vec<f64>,
}

impl LoadBuffer {
    pub fn new(nq: usize) -> Self {
        Self { point_forces: Vec::new(), torques: Vec::new(), mobility: vec![0.0; nq] }
    }

    pub fn clear(&mut self) {
        self.point_forces.clear();
        self.torques.clear();
        self.mobility.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Add the body loads to `id`'s external loads.
    pub fn apply_to(&self, id: &mut InverseDynamics) {
        for (b, p, f) in &self.point_forces {
            id.add_force_at_point(*b, p, f);
        }
        for (b, t) in &self.torques {
            id.add_torque(*b, t);
        }
    }
}

impl ForceSink for LoadBuffer {
    fn point_force(&mut self, body: BodyIndex, point_m: &Vector3<f64>, force_n: &Vector3<f64>) {
        self.point_forces.push((body, *point_m, *force_n));
    }
    fn torque(&mut self, body: BodyIndex, torque_nm: &Vector3<f64>) {
        self.torques.push((body, *torque_nm));
    }
    fn generalized(&mut self, coord: CoordIndex, value: f64) {
        self.mobility[coord] += value;
    }
}
