//! The passive force elements of a model, evaluated as OpenSim 4.6 applies
//! them, for inverse dynamics, static optimisation and the analyses.
//!
//! | OpenSim type | what it applies | file |
//! |---|---|---|
//! | `CoordinateLimitForce` | generalised force on its coordinate | [`crate::passive`] |
//! | `SpringGeneralizedForce` | `−k (q − q₀) − c q̇` on its coordinate | [`coordinate_forces`] |
//! | `ExpressionBasedCoordinateForce` | `f(q, q̇)` on its coordinate | [`coordinate_forces`] |
//! | `PointToPointSpring` | `k (d − d₀)` along the line between two body points | [`point_to_point`] |
//! | `BushingForce` | linear 6-axis spring–damper between two frames | [`bushing`] |
//! | `ExpressionBasedBushingForce` | expression stiffness, linear damping, between two frames | [`bushing`] |
//! | `Ligament` | `F_pcsa f(L/L₀)` along its path (zero when slack) | [`path_forces`] |
//! | `PathSpring` | `k (L − L₀)₊ (1 + c L̇)` along its path | [`path_forces`] |
//!
//! Contact forces (`HuntCrossleyForce`, `ElasticFoundationForce`,
//! `SmoothSphereHalfSpaceForce`, …) and any other non-actuator force are
//! refused by name ([`PassiveForces::new`]): a model that carries them
//! cannot be run without them silently.
//!
//! Every element produces point forces and torques on bodies and
//! generalised forces on coordinates through a [`ForceSink`]; inverse
//! dynamics subtracts them (`τ = M q̈ + b − Jᵀ F_passive − τ_passive`), static
//! optimisation removes them from the demand, and forward dynamics adds them.

pub mod bushing;
pub mod coordinate_forces;
pub mod path_forces;
pub mod point_to_point;

use nalgebra::Vector3;
use sinew_model::velocity::MotionWorkspace;
use sinew_model::{ForceElement, Model, Workspace};
use sinew_muscle::path::PathWorkspace;

use crate::IdError;
use crate::passive::CoordinateLimit;
use sinew_model::BodyIndex;
use sinew_model::CoordIndex;

/// Receives the loads of force elements.
pub trait ForceSink {
    /// Force `force_n` (ground axes, N) at the ground point `point_m` of `body`.
    fn point_force(&mut self, body: BodyIndex, point_m: &Vector3<f64>, force_n: &Vector3<f64>);
    /// Pure torque (ground axes, N·m) on `body`.
    fn torque(&mut self, body: BodyIndex, torque_nm: &Vector3<f64>);
    /// Generalised force (N·m or N) on coordinate `coord`.
    fn generalized(&mut self, coord: CoordIndex, value: f64);
}

/// The state the elements are evaluated at: poses and coordinate values
/// (`kin`, at `q`), body velocities (`motion`: angular velocity and the
/// velocity of each body's origin, in ground) and `q̇`.
#[derive(Clone, Copy)]
pub struct ElementState<'a> {
    pub kin: &'a Workspace,
    pub motion: &'a MotionWorkspace,
    pub q: &'a [f64],
    pub qd: &'a [f64],
}

/// OpenSim types handled here.
pub const PASSIVE_TYPES: &[&str] = &[
    "CoordinateLimitForce",
    "SpringGeneralizedForce",
    "ExpressionBasedCoordinateForce",
    "PointToPointSpring",
    "BushingForce",
    "ExpressionBasedBushingForce",
    "Ligament",
    "PathSpring",
];

/// Is this a passive force element Sinew applies?
pub fn is_passive(type_name: &str) -> bool {
    PASSIVE_TYPES.contains(&type_name)
}

/// One element, ready to evaluate.
#[derive(Debug, Clone)]
pub enum Element {
    CoordinateLimit(CoordinateLimit),
    SpringGeneralized(coordinate_forces::SpringGeneralized),
    ExpressionCoordinate(coordinate_forces::ExpressionCoordinate),
    PointToPoint(point_to_point::PointToPointSpring),
    Bushing(bushing::Bushing),
    Path(path_forces::PathForce),
}

impl Element {
    /// Build from a model force element of one of [`PASSIVE_TYPES`].
    pub fn from_force_element(model: &Model, f: &ForceElement) -> Result<Self, IdError> {
        Ok(match f.type_name.as_str() {
            "CoordinateLimitForce" => Element::CoordinateLimit(CoordinateLimit::from_force_element(model, f)?),
            "SpringGeneralizedForce" => Element::SpringGeneralized(coordinate_forces::SpringGeneralized::from_force_element(f)?),
            "ExpressionBasedCoordinateForce" => Element::ExpressionCoordinate(coordinate_forces::ExpressionCoordinate::from_force_element(f)?),
            "PointToPointSpring" => Element::PointToPoint(point_to_point::PointToPointSpring::from_force_element(model, f)?),
            "BushingForce" | "ExpressionBasedBushingForce" => Element::Bushing(bushing::Bushing::from_force_element(model, f)?),
            "Ligament" | "PathSpring" => Element::Path(path_forces::PathForce::from_force_element(model, f)?),
            other => {
                return Err(IdError::NotPassive { force: f.name.clone(), type_name: other.to_string() });
            }
        })
    }

    pub fn name(&self) -> &str {
        match self {
            Element::CoordinateLimit(e) => &e.name,
            Element::SpringGeneralized(e) => &e.name,
            Element::ExpressionCoordinate(e) => &e.name,
            Element::PointToPoint(e) => &e.name,
            Element::Bushing(e) => &e.name,
            Element::Path(e) => e.name(),
        }
    }
}

/// A model's passive elements with the scratch space they need (one per
/// worker).
#[derive(Debug, Clone, Default)]
pub struct PassiveForces {
    pub elements: Vec<Element>,
    path_ws: PathWorkspace,
    /// Path lengthening-speed scratch and the moving points' generalised
    /// forces (length nq each).
    scratch: Vec<f64>,
    generalized: Vec<f64>,
}

impl PassiveForces {
    /// The elements among `model.forces[indices]` (every one must be of a
    /// type in [`PASSIVE_TYPES`]; another type is an error naming it).
    pub fn new(model: &Model, indices: &[usize]) -> Result<Self, IdError> {
        Self::from_elements(model, indices.iter().map(|&i| &model.forces()[i]))
    }

    /// [`PassiveForces::new`] on force elements given directly (e.g. from a
    /// force-set file).
    pub fn from_elements<'a>(model: &Model, forces: impl IntoIterator<Item = &'a ForceElement>) -> Result<Self, IdError> {
        let elements = forces.into_iter().map(|f| Element::from_force_element(model, f)).collect::<Result<Vec<_>, _>>()?;
        Ok(Self { elements, path_ws: PathWorkspace::new(), scratch: vec![0.0; model.nq()], generalized: vec![0.0; model.nq()] })
    }

    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// Does any element need body velocities or path geometry (i.e. more
    /// than the coordinates)?
    pub fn needs_kinematics(&self) -> bool {
        self.elements.iter().any(|e| matches!(e, Element::PointToPoint(_) | Element::Bushing(_) | Element::Path(_)))
    }

    /// Apply every element at `state` into `sink`.
    pub fn apply(&mut self, model: &Model, state: &ElementState, sink: &mut dyn ForceSink) {
        for e in &self.elements {
            apply_one(model, e, state, &mut self.path_ws, &mut self.scratch, &mut self.generalized, sink);
        }
    }

    /// Labels of the values [`PassiveForces::record`] gives, in OpenSim's
    /// `ForceReporter` naming (`getRecordLabels`).
    pub fn record_labels(&self, model: &Model) -> Vec<String> {
        let mut out = Vec::new();
        for e in &self.elements {
            record_labels(model, e, &mut out);
        }
        out
    }

    /// The labels of each element separately.
    pub fn record_labels_per_element(&self, model: &Model) -> Vec<Vec<String>> {
        self.elements
            .iter()
            .map(|e| {
                let mut v = Vec::new();
                record_labels(model, e, &mut v);
                v
            })
            .collect()
    }

    /// OpenSim's `getRecordValues` of every element at `state`, appended to
    /// `out`.
    pub fn record(&mut self, model: &Model, state: &ElementState, out: &mut Vec<f64>) {
        for e in &self.elements {
            record_values(model, e, state, &mut self.path_ws, &mut self.scratch, out);
        }
    }
}

fn apply_one(model: &Model, e: &Element, s: &ElementState, pw: &mut PathWorkspace, scratch: &mut [f64], generalized: &mut [f64], sink: &mut dyn ForceSink) {
    match e {
        Element::CoordinateLimit(l) => sink.generalized(l.coord, l.force(s.q[l.coord], s.qd[l.coord])),
        Element::SpringGeneralized(c) => sink.generalized(c.coord, c.force(s.q[c.coord], s.qd[c.coord])),
        Element::ExpressionCoordinate(c) => sink.generalized(c.coord, c.force(s.q[c.coord], s.qd[c.coord])),
        Element::PointToPoint(p) => {
            let (p1, p2, f) = p.force(s);
            sink.point_force(p.body1, &p1, &f);
            sink.point_force(p.body2, &p2, &(-f));
        }
        Element::Bushing(b) => {
            let w = b.wrenches(s);
            sink.point_force(b.body1, &w.origin_f, &w.force_on_f);
            sink.torque(b.body1, &w.torque_on_f);
            sink.point_force(b.body2, &w.origin_m, &w.force_on_m);
            sink.torque(b.body2, &w.torque_on_m);
        }
        Element::Path(p) => {
            let t = p.tension(model, s, pw, scratch);
            generalized.iter_mut().for_each(|v| *v = 0.0);
            p.path.equivalent_forces(model, s.kin, pw, t, |b, pt, f| sink.point_force(b, &pt, &f), generalized);
            for (k, g) in generalized.iter().enumerate() {
                if *g != 0.0 {
                    sink.generalized(CoordIndex(k), *g);
                }
            }
        }
    }
}

fn record_labels(model: &Model, e: &Element, out: &mut Vec<String>) {
    match e {
        Element::CoordinateLimit(l) => {
            out.push(l.name.clone());
            out.push("PotentialEnergy".into());
        }
        Element::SpringGeneralized(c) => out.push(format!("{}_Force", c.name)),
        Element::ExpressionCoordinate(c) => out.push(c.name.clone()),
        Element::PointToPoint(p) => {
            for (b, _) in [(p.body1, 1), (p.body2, 2)] {
                let bn = &model.bodies()[b].name;
                for what in ["force", "point"] {
                    for ax in ["X", "Y", "Z"] {
                        out.push(format!("{}.{bn}.{what}.{ax}", p.name));
                    }
                }
            }
        }
        Element::Bushing(b) => {
            for frame in [&b.frame1_name, &b.frame2_name] {
                for what in ["force", "torque"] {
                    for ax in ["X", "Y", "Z"] {
                        out.push(format!("{}.{frame}.{what}.{ax}", b.name));
                    }
                }
            }
        }
        Element::Path(p) => out.push(p.record_label()),
    }
}

fn record_values(model: &Model, e: &Element, s: &ElementState, pw: &mut PathWorkspace, scratch: &mut [f64], out: &mut Vec<f64>) {
    match e {
        Element::CoordinateLimit(l) => {
            out.push(l.force(s.q[l.coord], s.qd[l.coord]));
            out.push(l.potential_energy(s.q[l.coord]));
        }
        Element::SpringGeneralized(c) => out.push(c.force(s.q[c.coord], s.qd[c.coord])),
        Element::ExpressionCoordinate(c) => out.push(c.force(s.q[c.coord], s.qd[c.coord])),
        Element::PointToPoint(p) => {
            let (p1, p2, f) = p.force(s);
            // Simbody's body forces: the same force on both bodies, opposite
            // signs; the points are the stations in ground.
            out.extend_from_slice(f.as_slice());
            out.extend_from_slice(p1.as_slice());
            out.extend_from_slice((-f).as_slice());
            out.extend_from_slice(p2.as_slice());
        }
        Element::Bushing(b) => b.record(s, out),
        Element::Path(p) => out.push(p.tension(model, s, pw, scratch)),
    }
}

/// A [`ForceSink`] that sums the generalised forces of the loads,
/// `Σ Jᵀ F + τ` (every coordinate, couplers not folded), given the pose's
/// motion-subspace columns.
pub struct GeneralizedForceSink<'a> {
    pub model: &'a Model,
    pub kin: &'a Workspace,
    pub tau: &'a mut [f64],
}

impl ForceSink for GeneralizedForceSink<'_> {
    fn point_force(&mut self, body: BodyIndex, point_m: &Vector3<f64>, force_n: &Vector3<f64>) {
        for &ji in self.model.support(body) {
            let rxf = (point_m - self.kin.o_m[ji]).cross(force_n);
            for col in &self.kin.columns[ji] {
                self.tau[col.coord] += col.w.dot(&rxf) + col.v.dot(force_n);
            }
        }
    }
    fn torque(&mut self, body: BodyIndex, torque_nm: &Vector3<f64>) {
        for &ji in self.model.support(body) {
            for col in &self.kin.columns[ji] {
                self.tau[col.coord] += col.w.dot(torque_nm);
            }
        }
    }
    fn generalized(&mut self, coord: CoordIndex, value: f64) {
        self.tau[coord] += value;
    }
}

/// A [`ForceSink`] that applies the loads as external loads of an
/// [`InverseDynamics`](crate::InverseDynamics) solve and collects the
/// generalised forces in `mobility`.
pub struct InverseDynamicsSink<'a> {
    pub id: &'a mut crate::InverseDynamics,
    pub mobility: &'a mut [f64],
}

impl ForceSink for InverseDynamicsSink<'_> {
    fn point_force(&mut self, body: BodyIndex, point_m: &Vector3<f64>, force_n: &Vector3<f64>) {
        self.id.add_force_at_point(body, point_m, force_n);
    }
    fn torque(&mut self, body: BodyIndex, torque_nm: &Vector3<f64>) {
        self.id.add_torque(body, torque_nm);
    }
    fn generalized(&mut self, coord: CoordIndex, value: f64) {
        self.mobility[coord] += value;
    }
}
