//! The immutable multibody model.
//!
//! A [`Model`] is a tree of rigid bodies rooted at ground (body 0). Each
//! non-ground body has exactly one parent [`Joint`], and joints are stored in
//! topological order (a joint's parent body is ground or the child of an
//! earlier joint), so one forward sweep computes all poses.
//!
//! Every OpenSim joint type is represented by the same general form, the one
//! OpenSim's `CustomJoint` exposes: a parent offset frame `F` (fixed in the
//! parent body), a child offset frame `M` (fixed in the child body) and a
//! spatial transform `X_FM(q)` built from up to three rotations (applied in
//! order, each about its axis in the frame left by the previous ones,
//! i.e. body-fixed) followed by up to three translations along axes fixed in
//! `F`. Each axis carries a [`Function`] of one coordinate. Pin, slider,
//! universal, gimbal, ball, free and planar joints are special cases; the
//! scapulothoracic joint has its own [`JointKind`].
//!
//! Units: SI throughout (m, kg, kg·m², rad).

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};
use std::collections::BTreeMap;

use crate::function::Function;

/// Index of a body in [`Model::bodies`]; [`BodyIndex::GROUND`] is ground.
/// A type of its own so that a body index cannot be used where a
/// coordinate's is meant: slices and `Vec`s of per-body data index by it
/// directly (`x_gb[joint.child]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct BodyIndex(pub usize);

/// Index of a coordinate in [`Model::coordinates`] (and of its entry in a
/// `q` vector); slices, `Vec`s and `DVector`s index by it directly
/// (`q[axis.coordinate]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct CoordIndex(pub usize);

impl BodyIndex {
    /// Ground, body 0 of every model.
    pub const GROUND: BodyIndex = BodyIndex(0);

    /// The index as a plain `usize`.
    pub fn get(self) -> usize {
        self.0
    }

    pub fn is_ground(self) -> bool {
        self.0 == 0
    }
}

impl CoordIndex {
    /// The index as a plain `usize`.
    pub fn get(self) -> usize {
        self.0
    }
}

macro_rules! typed_index {
    ($t:ty) => {
        impl From<$t> for usize {
            fn from(i: $t) -> usize {
                i.0
            }
        }
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                self.0.fmt(f)
            }
        }
        impl<T> std::ops::Index<$t> for [T] {
            type Output = T;
            fn index(&self, i: $t) -> &T {
                &self[i.0]
            }
        }
        impl<T> std::ops::IndexMut<$t> for [T] {
            fn index_mut(&mut self, i: $t) -> &mut T {
                &mut self[i.0]
            }
        }
        impl<T> std::ops::Index<$t> for Vec<T> {
            type Output = T;
            fn index(&self, i: $t) -> &T {
                &self[i.0]
            }
        }
        impl<T> std::ops::IndexMut<$t> for Vec<T> {
            fn index_mut(&mut self, i: $t) -> &mut T {
                &mut self[i.0]
            }
        }
    };
}
typed_index!(BodyIndex);
typed_index!(CoordIndex);

impl std::ops::Index<CoordIndex> for nalgebra::DVector<f64> {
    type Output = f64;
    fn index(&self, i: CoordIndex) -> &f64 {
        &self[i.0]
    }
}
impl std::ops::IndexMut<CoordIndex> for nalgebra::DVector<f64> {
    fn index_mut(&mut self, i: CoordIndex) -> &mut f64 {
        &mut self[i.0]
    }
}

/// Rigid body inertial properties, in the body frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: String,
    pub mass_kg: f64,
    /// Centre of mass in the body frame, m.
    pub mass_center_m: Vector3<f64>,
    /// Inertia about the centre of mass, in body axes, kg·m².
    pub inertia_com: Matrix3<f64>,
}

/// How a coordinate is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionType {
    /// Radians inside Sinew; degrees in files that say `inDegrees=yes`.
    Rotational,
    /// Metres.
    Translational,
    /// Declared `coupled` by OpenSim (drives its joint only through
    /// functions other than `±q`): no unit conversion in files, as OpenSim
    /// converts degrees for rotational coordinates only.
    Coupled,
}

/// A generalised coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    pub name: String,
    pub motion_type: MotionType,
    pub default_value: f64,
    /// `[min, max]`, in rad or m.
    pub range: [f64; 2],
    pub clamped: bool,
    pub locked: bool,
    /// Index of the joint that owns the coordinate.
    pub joint: usize,
}

/// Whether a transform axis rotates or translates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisKind {
    Rotation,
    Translation,
}

/// One axis of a joint's spatial transform: rotation about (or translation
/// along) `axis` by `function(q[coordinate])` (rad or m). With no coordinate
/// the function is evaluated at 0 (a constant offset).
#[derive(Debug, Clone, PartialEq)]
pub struct TransformAxis {
    pub kind: AxisKind,
    pub axis: Unit<Vector3<f64>>,
    pub coordinate: Option<CoordIndex>,
    pub function: Function,
}

/// Parameters of OpenSim's `ScapulothoracicJoint` (Seth et al. 2016): the
/// scapula glides on an ellipsoid fixed in the thorax.
#[derive(Debug, Clone, PartialEq)]
pub struct ScapulothoracicParams {
    /// Ellipsoid radii, m.
    pub thoracic_ellipsoid_radii_m: Vector3<f64>,
    /// Winging axis origin in the scapula-joint plane, `[x, y]`, m.
    pub scapula_winging_axis_origin_m: [f64; 2],
    /// Winging axis direction (rad).
    pub scapula_winging_axis_direction_rad: f64,
}

/// The type of a joint as declared in the model file, kept for reporting and
/// for the special joints that are not a plain spatial transform.
#[derive(Debug, Clone, PartialEq)]
pub enum JointKind {
    /// Any joint expressed as the general spatial transform; the string is
    /// the declared type (`PinJoint`, `CustomJoint`, …).
    Transform(String),
    Scapulothoracic(ScapulothoracicParams),
}

/// A joint between a parent body and a child body.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub parent: BodyIndex,
    pub child: BodyIndex,
    /// Pose of the joint's parent frame `F` in the parent body frame.
    pub x_parent_f: Isometry3<f64>,
    /// Pose of the joint's child frame `M` in the child body frame.
    pub x_child_m: Isometry3<f64>,
    /// Rotations first (in order), then translations.
    pub axes: Vec<TransformAxis>,
    /// The coordinates this joint owns, in declaration order.
    pub coordinates: Vec<CoordIndex>,
}

/// A marker fixed on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub name: String,
    pub body: BodyIndex,
    /// Location in the body frame, m.
    pub location_m: Vector3<f64>,
    pub fixed: bool,
}

/// `q[dependent] = function(q[independent])` (OpenSim
/// `CoordinateCouplerConstraint` with one independent coordinate).
#[derive(Debug, Clone, PartialEq)]
pub struct CouplerConstraint {
    pub name: String,
    pub dependent: CoordIndex,
    pub independent: CoordIndex,
    pub function: Function,
    /// `scale_factor` of the OpenSim constraint (multiplies the function).
    pub scale_factor: f64,
}

/// Two body-fixed points held coincident (OpenSim `PointConstraint`).
/// Forward kinematics ignores it; solvers that cannot enforce it say so.
#[derive(Debug, Clone, PartialEq)]
pub struct PointConstraint {
    pub name: String,
    pub body1: BodyIndex,
    pub point1_m: Vector3<f64>,
    pub body2: BodyIndex,
    pub point2_m: Vector3<f64>,
    /// 1-based line of the element in the model file it was read from.
    pub source_line: SourceLine,
}

/// A point of a muscle or ligament path, in its body's frame.
// Kept inline (not boxed): path points are read in every path update, and
// a model has at most a few hundred of them.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum PathPointKind {
    Fixed,
    /// Active while `coordinate` lies in `range` (rad or m).
    Conditional {
        coordinate: CoordIndex,
        range: [f64; 2],
    },
    /// Location components as functions of coordinates (x, y, z); a missing
    /// component keeps `location_m`'s value.
    Moving {
        components: [Option<(CoordIndex, Function)>; 3],
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct PathPoint {
    pub name: String,
    pub body: BodyIndex,
    pub location_m: Vector3<f64>,
    pub kind: PathPointKind,
}

/// A wrap object attached to a body (geometry for muscle-path wrapping).
#[derive(Debug, Clone, PartialEq)]
pub struct WrapObject {
    pub name: String,
    /// `WrapCylinder`, `WrapEllipsoid`, `WrapSphere`, `WrapTorus`.
    pub type_name: String,
    pub body: BodyIndex,
    /// Pose of the wrap object in the body frame.
    pub x_body_wrap: Isometry3<f64>,
    /// `radius`, `length`, `dimensions`, `inner_radius`, `outer_radius`, as
    /// given (m), flattened to numbers.
    pub dimensions: BTreeMap<String, Vec<f64>>,
    /// `all`, `+x`, `-y`, …
    pub quadrant: String,
    pub active: bool,
}

/// A wrap object referenced by a path, with its active point range.
#[derive(Debug, Clone, PartialEq)]
pub struct PathWrap {
    pub wrap_object: String,
    /// Ellipsoid wrapping method as written (`hybrid`, `midpoint`, `axial`;
    /// empty = OpenSim's default, hybrid).
    pub method: String,
    /// 1-based path point range as OpenSim stores it; `[-1, -1]` = whole path.
    pub range: [i32; 2],
}

/// A force element: muscle, actuator, spring, ligament.
///
/// Scalar properties are kept by their OpenSim names (e.g.
/// `max_isometric_force`, `optimal_fiber_length`) for the muscle models to
/// interpret; geometry is resolved into bodies and coordinates.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ForceElement {
    pub name: String,
    /// OpenSim type name (`Thelen2003Muscle`, `CoordinateActuator`, …).
    pub type_name: String,
    pub applies_force: bool,
    /// Numeric scalar properties by name.
    pub scalars: BTreeMap<String, f64>,
    /// Other single-value properties by name (text).
    pub texts: BTreeMap<String, String>,
    /// Numeric properties with several values by name (`point`,
    /// `direction`, `axis`, …).
    pub vectors: BTreeMap<String, Vec<f64>>,
    /// Numeric scalars of nested objects, by the nested element's tag (e.g.
    /// `ActiveForceLengthCurve` → `min_norm_active_fiber_length`), one level
    /// deep, for curve parameters of Millard-type muscles.
    pub nested_scalars: BTreeMap<String, BTreeMap<String, f64>>,
    /// Functions the element holds, by property name (e.g. the
    /// `tendon_force_length_curve` SimmSpline of a Schutte muscle, a
    /// `Ligament`'s `force_length_curve`), whether
    /// written as `<SimmSpline name="tendon_force_length_curve">` (4.0) or
    /// as `<tendon_force_length_curve><NaturalCubicSpline>` (1.x, 2.x).
    pub functions: BTreeMap<String, crate::Function>,
    pub path: Vec<PathPoint>,
    pub wraps: Vec<PathWrap>,
    /// For coordinate actuators and similar: the coordinate driven.
    pub coordinate: Option<CoordIndex>,
    /// For point actuators, bushings, springs: bodies referenced.
    pub bodies: Vec<BodyIndex>,
    /// For two-frame forces (`BushingForce`, `ExpressionBasedBushingForce`):
    /// `frame1`, `frame2`, each as its body and the frame's pose in that
    /// body.
    pub frames: Vec<(BodyIndex, Isometry3<f64>)>,
    /// 1-based line of the element in the model file it was read from.
    pub source_line: SourceLine,
}

/// Where an element was read from: its 1-based line in the model file, for
/// messages. Provenance only, so it takes no part in comparisons: a model
/// written and read back equals the one it was written from although its
/// elements sit on other lines.
#[derive(Debug, Clone, Copy, Default)]
pub struct SourceLine(pub Option<usize>);

impl PartialEq for SourceLine {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// A model element Sinew cannot simulate faithfully (a muscle type, a
/// force, a constraint, a wrap object, …). A stage that meets one refuses
/// to run unless the user allows it explicitly; then the element is left
/// out and recorded in the outputs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unsupported {
    /// OpenSim type name (`ExpressionBasedCoordinateForce`, `WeldConstraint`, …).
    pub element_type: String,
    pub name: String,
    /// 1-based line of the element in the model file, when read from one.
    pub line: Option<usize>,
    /// What Sinew cannot do with it.
    pub reason: String,
}

impl std::fmt::Display for Unsupported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} '{}'", self.element_type, self.name)?;
        if let Some(l) = self.line {
            write!(f, " (line {l})")?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl Unsupported {
    /// The element of a force, with its file line.
    pub fn force(f: &ForceElement, reason: impl Into<String>) -> Self {
        Self { element_type: f.type_name.clone(), name: f.name.clone(), line: f.source_line.0, reason: reason.into() }
    }
}

/// The model. Immutable after construction; all per-evaluation state lives
/// in a [`crate::Workspace`].
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub(crate) name: String,
    /// Gravity in ground, m/s².
    pub(crate) gravity: Vector3<f64>,
    /// Bodies; index 0 is ground (zero mass).
    pub(crate) bodies: Vec<Body>,
    /// Joints in topological order.
    pub(crate) joints: Vec<Joint>,
    pub(crate) coordinates: Vec<Coordinate>,
    pub(crate) markers: Vec<Marker>,
    pub(crate) couplers: Vec<CouplerConstraint>,
    pub(crate) point_constraints: Vec<PointConstraint>,
    pub(crate) forces: Vec<ForceElement>,
    pub(crate) wrap_objects: Vec<WrapObject>,
    /// For each body, the joint whose child it is (`None` for ground).
    pub(crate) parent_joint: Vec<Option<usize>>,
    /// For each body, the joints between it and ground, root first.
    pub(crate) support: Vec<Vec<usize>>,
    /// `x_child_m⁻¹` of each joint (pose of the child body in `M`), cached.
    pub(crate) x_m_child: Vec<nalgebra::Isometry3<f64>>,
    /// Elements of the model file left out because the user allowed
    /// unsupported elements (empty otherwise: the loader refuses them).
    pub(crate) dropped: Vec<Unsupported>,
    /// The ForceSet's groups (OpenSim `ObjectGroup`s): name and member
    /// force names, as in the file (a tool's `forces_to_exclude` may name
    /// them).
    pub(crate) force_groups: Vec<(String, Vec<String>)>,
    /// Enforced constraints of the model file that Sinew does not model
    /// (neither a coupler nor a point constraint). Inverse dynamics ignores
    /// them as OpenSim's does (it ignores every constraint); IK and SO
    /// refuse to run unless unsupported elements are allowed.
    pub(crate) unsupported_constraints: Vec<Unsupported>,
}

impl Model {
    /// The model's name (OpenSim's `Model` name attribute).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Gravity in ground, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Bodies; index 0 is ground (zero mass).
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Joints in topological order (every joint's parent body is ground or
    /// the child of an earlier joint).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Coordinates, in the order of the model's `q` vectors.
    pub fn coordinates(&self) -> &[Coordinate] {
        &self.coordinates
    }

    pub fn markers(&self) -> &[Marker] {
        &self.markers
    }

    /// Coupler constraints, independent-first (see [`Model::apply_couplers`]).
    pub fn couplers(&self) -> &[CouplerConstraint] {
        &self.couplers
    }

    pub fn point_constraints(&self) -> &[PointConstraint] {
        &self.point_constraints
    }

    /// Force elements (muscles, actuators, passive elements), in file order.
    pub fn forces(&self) -> &[ForceElement] {
        &self.forces
    }

    pub fn wrap_objects(&self) -> &[WrapObject] {
        &self.wrap_objects
    }

    /// The joint whose child `body` is (`None` for ground).
    pub fn parent_joint(&self, body: BodyIndex) -> Option<usize> {
        self.parent_joint[body]
    }

    /// The joints between `body` and ground, root first.
    pub fn support(&self, body: BodyIndex) -> &[usize] {
        &self.support[body]
    }

    /// `x_child_m⁻¹` of joint `joint` (the pose of its child body in its `M`
    /// frame), computed once when the model is built.
    pub fn x_m_child(&self, joint: usize) -> nalgebra::Isometry3<f64> {
        self.x_m_child[joint]
    }

    /// Elements of the model file left out because the user allowed
    /// unsupported elements (empty otherwise: the loader refuses them).
    pub fn dropped(&self) -> &[Unsupported] {
        &self.dropped
    }

    /// The ForceSet's groups (OpenSim `ObjectGroup`s): name and member force
    /// names, as in the file.
    pub fn force_groups(&self) -> &[(String, Vec<String>)] {
        &self.force_groups
    }

    /// Enforced constraints of the model file that Sinew does not model
    /// (neither a coupler nor a point constraint).
    pub fn unsupported_constraints(&self) -> &[Unsupported] {
        &self.unsupported_constraints
    }

    /// Rename the model.
    pub fn set_name(&mut self, name: impl Into<String>) {
        self.name = name.into();
    }

    /// Set a body's mass (kg), centre of mass in the body frame (m) and
    /// inertia about the centre of mass (kg·m²).
    pub fn set_mass_properties(&mut self, body: BodyIndex, mass_kg: f64, mass_center_m: Vector3<f64>, inertia_com: Matrix3<f64>) {
        let b = &mut self.bodies[body];
        b.mass_kg = mass_kg;
        b.mass_center_m = mass_center_m;
        b.inertia_com = inertia_com;
    }

    /// Add `marker`, or replace the marker of the same name (at its place in
    /// the marker set). A body index out of range is an error.
    pub fn set_marker(&mut self, marker: Marker) -> Result<(), crate::ModelError> {
        if marker.body >= BodyIndex(self.bodies.len()) {
            return Err(crate::ModelError::Invalid(format!("marker '{}' on a body index out of range", marker.name)));
        }
        match self.markers.iter_mut().find(|m| m.name == marker.name) {
            Some(m) => *m = marker,
            None => self.markers.push(marker),
        }
        Ok(())
    }

    /// Move marker `marker` to `location_m` in its body's frame.
    pub fn set_marker_location(&mut self, marker: usize, location_m: Vector3<f64>) {
        self.markers[marker].location_m = location_m;
    }

    /// Remove every force element (and the force groups that name them), as
    /// a tool's `replace_force_set` does before adding its own.
    pub fn clear_forces(&mut self) {
        self.forces.clear();
        self.force_groups.clear();
    }

    /// Keep only the markers for which `keep` is true (in their order).
    pub fn retain_markers(&mut self, keep: impl FnMut(&Marker) -> bool) {
        self.markers.retain(keep);
    }

    /// The model's parts, to edit and build again ([`ModelBuilder::build`]
    /// orders the joints, checks the tree and recomputes the cached frames).
    pub fn into_builder(self) -> crate::ModelBuilder {
        crate::ModelBuilder {
            name: self.name,
            gravity: self.gravity,
            bodies: self.bodies,
            joints: self.joints,
            coordinates: self.coordinates,
            markers: self.markers,
            couplers: self.couplers,
            point_constraints: self.point_constraints,
            forces: self.forces,
            wrap_objects: self.wrap_objects,
            dropped: self.dropped,
            unsupported_constraints: self.unsupported_constraints,
            force_groups: self.force_groups,
        }
    }

    pub fn nq(&self) -> usize {
        self.coordinates.len()
    }

    pub fn body_index(&self, name: &str) -> Option<BodyIndex> {
        (self.bodies.iter().position(|b| b.name == name)).map(BodyIndex)
    }

    pub fn coordinate_index(&self, name: &str) -> Option<CoordIndex> {
        (self.coordinates.iter().position(|c| c.name == name)).map(CoordIndex)
    }

    pub fn marker_index(&self, name: &str) -> Option<usize> {
        self.markers.iter().position(|m| m.name == name)
    }

    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Default coordinate values (rad, m), with coupled coordinates computed
    /// from their independent ones.
    pub fn default_q(&self) -> Vec<f64> {
        let mut q: Vec<f64> = self.coordinates.iter().map(|c| c.default_value).collect();
        self.apply_couplers(&mut q);
        q
    }

    /// Overwrite every dependent coordinate with its coupler function of the
    /// independent one. Couplers are applied in order, so a chain of
    /// couplers must be listed independent-first.
    pub fn apply_couplers(&self, q: &mut [f64]) {
        for c in &self.couplers {
            q[c.dependent] = c.scale_factor * c.function.value(q[c.independent]);
        }
    }

    /// True when the coordinate is the dependent side of a coupler.
    pub fn is_dependent(&self, coord: CoordIndex) -> bool {
        self.couplers.iter().any(|c| c.dependent == coord)
    }

    /// Bodies from `body` up to (not including) ground.
    pub fn ancestors(&self, mut body: BodyIndex) -> Vec<BodyIndex> {
        let mut out = Vec::new();
        while let Some(j) = self.parent_joint[body] {
            out.push(body);
            body = self.joints[j].parent;
        }
        out
    }

    /// Total mass of all bodies, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass_kg).sum()
    }
}
