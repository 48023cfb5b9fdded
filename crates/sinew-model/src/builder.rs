//! Assembling and validating a [`Model`].

use nalgebra::{Matrix3, Vector3};

use crate::ModelError;
use crate::model::*;

/// The parts of a model before validation. Fill the public fields (body 0
/// must be ground), then call [`ModelBuilder::build`], which orders the
/// joints from the root outwards and checks that the bodies form a tree.
#[derive(Debug, Clone)]
pub struct ModelBuilder {
    pub name: String,
    pub gravity: Vector3<f64>,
    pub bodies: Vec<Body>,
    pub joints: Vec<Joint>,
    pub coordinates: Vec<Coordinate>,
    pub markers: Vec<Marker>,
    pub couplers: Vec<CouplerConstraint>,
    pub point_constraints: Vec<PointConstraint>,
    pub forces: Vec<ForceElement>,
    pub wrap_objects: Vec<WrapObject>,
    /// Elements left out of the model (see [`Model::dropped`]).
    pub dropped: Vec<Unsupported>,
    /// See [`Model::unsupported_constraints`].
    pub unsupported_constraints: Vec<Unsupported>,
    /// See [`Model::force_groups`].
    pub force_groups: Vec<(String, Vec<String>)>,
}

impl ModelBuilder {
    /// A builder holding only ground, with gravity −9.80665 m/s² along Y as
    /// OpenSim's default.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            gravity: Vector3::new(0.0, -9.80665, 0.0),
            bodies: vec![Body { name: "ground".into(), mass_kg: 0.0, mass_center_m: Vector3::zeros(), inertia_com: Matrix3::zeros() }],
            joints: Vec::new(),
            coordinates: Vec::new(),
            markers: Vec::new(),
            couplers: Vec::new(),
            point_constraints: Vec::new(),
            forces: Vec::new(),
            wrap_objects: Vec::new(),
            dropped: Vec::new(),
            unsupported_constraints: Vec::new(),
            force_groups: Vec::new(),
        }
    }

    /// Add a body; returns its index. Names must be unique.
    pub fn add_body(&mut self, body: Body) -> Result<BodyIndex, ModelError> {
        if self.bodies.iter().any(|b| b.name == body.name) {
            return Err(ModelError::Invalid(format!("duplicate body name '{}'", body.name)));
        }
        self.bodies.push(body);
        Ok(BodyIndex(self.bodies.len() - 1))
    }

    /// Validate and order. Errors name the offending body, joint or
    /// coordinate.
    pub fn build(self) -> Result<Model, ModelError> {
        let nb = self.bodies.len();
        let nj = self.joints.len();
        let nq = self.coordinates.len();
        let mut parent_of: Vec<Option<usize>> = vec![None; nb];
        for (ji, j) in self.joints.iter().enumerate() {
            if j.parent >= BodyIndex(nb) || j.child >= BodyIndex(nb) {
                return Err(ModelError::Invalid(format!("joint '{}' refers to a body index out of range", j.name)));
            }
            if j.child == BodyIndex::GROUND {
                return Err(ModelError::Invalid(format!("joint '{}' has ground as its child; Sinew needs ground as the root", j.name)));
            }
            if j.child == j.parent {
                return Err(ModelError::Invalid(format!("joint '{}' connects body '{}' to itself", j.name, self.bodies[j.child].name)));
            }
            if let Some(prev) = parent_of[j.child] {
                return Err(ModelError::Invalid(format!(
                    "body '{}' is the child of two joints ('{}' and '{}'); closed loops need constraints",
                    self.bodies[j.child].name, self.joints[prev].name, j.name
                )));
            }
            parent_of[j.child] = Some(ji);
            for a in &j.axes {
                if let Some(c) = a.coordinate
                    && c >= CoordIndex(nq)
                {
                    return Err(ModelError::Invalid(format!("joint '{}' axis refers to coordinate index {c} out of range", j.name)));
                }
            }
        }
        for (bi, b) in self.bodies.iter().enumerate().skip(1) {
            if parent_of[bi].is_none() {
                return Err(ModelError::Invalid(format!("body '{}' has no joint connecting it to the model", b.name)));
            }
        }
        // Topological order: breadth-first from ground.
        let mut order = Vec::with_capacity(nj);
        let mut placed = vec![false; nb];
        placed[0] = true;
        while order.len() < nj {
            let before = order.len();
            for (ji, j) in self.joints.iter().enumerate() {
                if !placed[j.child] && placed[j.parent] {
                    placed[j.child] = true;
                    order.push(ji);
                }
            }
            if order.len() == before {
                let stuck: Vec<&str> = self.joints.iter().filter(|j| !placed[j.child]).map(|j| j.name.as_str()).collect();
                return Err(ModelError::Invalid(format!("joints {stuck:?} form a loop not connected to ground")));
            }
        }
        let mut new_index = vec![0usize; nj];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }
        // Translation axes that never move (no coordinate, constant zero)
        // are identities: drop them so forward kinematics does not evaluate
        // them every frame. Rotation axes are kept even then: their position
        // (rotation1, 2, 3) matters to Simbody's acceleration terms of
        // function-based joints, which `velocity` reproduces.
        let mut joints: Vec<Option<Joint>> = self
            .joints
            .into_iter()
            .map(|mut j| {
                j.axes.retain(|a| {
                    !(a.kind == AxisKind::Translation
                        && a.coordinate.is_none()
                        && a.function.value(0.0) == 0.0
                        && matches!(a.function, crate::Function::Constant(_) | crate::Function::Multiplier { .. }))
                });
                Some(j)
            })
            .collect();
        let joints: Vec<Joint> = order.iter().map(|&o| joints[o].take().expect("each joint once")).collect();
        let mut coordinates = self.coordinates;
        for c in &mut coordinates {
            if c.joint >= nj {
                return Err(ModelError::Invalid(format!("coordinate '{}' has no joint", c.name)));
            }
            c.joint = new_index[c.joint];
            if !(c.range[0] <= c.range[1]) {
                return Err(ModelError::Invalid(format!("coordinate '{}' has range min > max", c.name)));
            }
        }
        let mut parent_joint = vec![None; nb];
        for (ji, j) in joints.iter().enumerate() {
            parent_joint[j.child] = Some(ji);
        }
        let mut support = vec![Vec::new(); nb];
        for (ji, j) in joints.iter().enumerate() {
            let mut s = support[j.parent].clone();
            s.push(ji);
            support[j.child] = s;
        }
        for m in &self.markers {
            if m.body >= BodyIndex(nb) {
                return Err(ModelError::Invalid(format!("marker '{}' on a body index out of range", m.name)));
            }
        }
        for c in &self.couplers {
            if c.dependent >= CoordIndex(nq) || c.independent >= CoordIndex(nq) {
                return Err(ModelError::Invalid(format!("coupler '{}' refers to a coordinate out of range", c.name)));
            }
        }
        let x_m_child = joints.iter().map(|j| j.x_child_m.inverse()).collect();
        Ok(Model {
            x_m_child,
            name: self.name,
            gravity: self.gravity,
            bodies: self.bodies,
            joints,
            coordinates,
            markers: self.markers,
            couplers: self.couplers,
            point_constraints: self.point_constraints,
            forces: self.forces,
            wrap_objects: self.wrap_objects,
            dropped: self.dropped,
            unsupported_constraints: self.unsupported_constraints,
            force_groups: self.force_groups,
            parent_joint,
            support,
        })
    }
}
