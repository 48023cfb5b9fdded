//! OpenSim model files (`.osim`) into a [`sinew_model::Model`].
//!
//! Reads the 4.0 document format (`Version="40000"`: `Ground`, `BodySet`,
//! `JointSet` with socket frames and `PhysicalOffsetFrame`s) and the older
//! formats OpenSim 4.6 still loads (`30000` and `10901`: joints nested in
//! bodies, `parent_body`, `location_in_parent`, `MusclePoint`s). A minimal
//! 4.0 sample:
//!
//! ```xml
//! <OpenSimDocument Version="40000">
//!   <Model name="pendulum">
//!     <gravity>0 -9.80665 0</gravity>
//!     <Ground name="ground"/>
//!     <BodySet><objects>
//!       <Body name="rod"><mass>1</mass><mass_center>0 -0.5 0</mass_center>
//!         <inertia>0.08 0.001 0.08 0 0 0</inertia></Body>
//!     </objects></BodySet>
//!     <JointSet><objects>
//!       <PinJoint name="hinge">
//!         <socket_parent_frame>ground_offset</socket_parent_frame>
//!         <socket_child_frame>rod_offset</socket_child_frame>
//!         <coordinates><Coordinate name="theta"><range>-3 3</range></Coordinate></coordinates>
//!         <frames>
//!           <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent>
//!             <translation>0 1 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
//!           <PhysicalOffsetFrame name="rod_offset"><socket_parent>/bodyset/rod</socket_parent>
//!             <translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
//!         </frames>
//!       </PinJoint>
//!     </objects></JointSet>
//!     <MarkerSet><objects>
//!       <Marker name="tip"><socket_parent_frame>/bodyset/rod</socket_parent_frame>
//!         <location>0 -1 0</location></Marker>
//!     </objects></MarkerSet>
//!   </Model>
//! </OpenSimDocument>
//! ```
//!
//! Joint types map onto the general spatial transform of
//! [`sinew_model::Joint`]: `PinJoint` = rotation about Z; `SliderJoint` =
//! translation along X; `UniversalJoint` = rotations X, Y; `GimbalJoint` and
//! `BallJoint` = body-fixed X-Y-Z rotations (OpenSim uses Euler angles for
//! ball joints); `FreeJoint` = X-Y-Z rotations then X, Y, Z translations in
//! the parent frame; `PlanarJoint` = rotation Z, translations X, Y;
//! `CustomJoint` = its `SpatialTransform`; `WeldJoint` = none. Frame
//! orientations are body-fixed X-Y-Z angles, as OpenSim writes them.
//!
//! Coordinate motion types follow OpenSim 4.6's `CustomJoint` rule
//! (`CustomJoint::constructCoordinates`): going through the axes in the
//! order rotation1 … translation3, an axis the coordinate drives through a
//! `LinearFunction` of slope +1 or −1 makes it rotational (a rotation axis)
//! or translational (a translation axis), the last such axis winning; a
//! coordinate that drives axes only through other functions (splines,
//! `MultiplierFunction`s, other slopes) is `Coupled`, and OpenSim converts
//! no units for it. A `CustomJoint`'s coordinates are reordered to their
//! order of appearance in its `SpatialTransform`, as OpenSim 4.6 does. For
//! the other joint types the motion type follows the axis. (Checked against
//! OpenSim 4.6's reported motion types in the FK tests and the model matrix,
//! `tools/opensim_ref/model_matrix.md`.)
//!
//! Everything that changes the mechanics and that Sinew does not model is an
//! error naming the element and its line. Display-only content (geometry,
//! appearance) is skipped.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use sinew_model::function::CubicSpline;
use sinew_model::*;

use crate::IoError;
use crate::xml::{Element, parse_document};

/// How to treat model elements Sinew cannot simulate faithfully.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Leave such elements out (recorded in [`Model::dropped`]) instead of
    /// refusing the model ([`IoError::Unsupported`]).
    pub allow_unsupported: bool,
}

/// Read and interpret an `.osim` file, refusing elements Sinew cannot
/// simulate faithfully (see [`load_with`]).
pub fn load(path: &Path) -> Result<Model, IoError> {
    load_with(path, &LoadOptions::default())
}

/// Read and interpret an `.osim` file. Elements that change the model's
/// kinematics or dynamics in every stage and that Sinew does not model —
/// prescribed coordinates, force or other components in the model's
/// `<components>` — are an [`IoError::Unsupported`] naming each by type,
/// name and line, unless `opts.allow_unsupported`, which leaves them out and
/// lists them in [`Model::dropped`]. Enforced constraints other than
/// coordinate couplers (one independent coordinate) and point constraints
/// are listed in [`Model::unsupported_constraints`]: ID ignores them as
/// OpenSim's does, IK and SO refuse them. Force elements are read whatever
/// their type; each stage decides which it can compute.
pub fn load_with(path: &Path, opts: &LoadOptions) -> Result<Model, IoError> {
    let text = crate::files::read_input_string(path)?;
    parse_with(&text, path, opts)
}

/// Read an OpenSim force-set file (`<OpenSimDocument><ForceSet>`, e.g.
/// reserve actuators) against `model`, whose bodies and coordinates its
/// elements refer to.
pub fn load_force_set(path: &Path, model: &Model) -> Result<Vec<ForceElement>, IoError> {
    let text = crate::files::read_input_string(path)?;
    parse_force_set(&text, path, model)
}

/// [`load_force_set`] on text.
pub fn parse_force_set(text: &str, path: &Path, model: &Model) -> Result<Vec<ForceElement>, IoError> {
    let root = parse_document(text, path)?;
    let mut l = Loader::new(path);
    l.version = root.attr("Version").and_then(|v| v.trim().parse().ok()).unwrap_or(40000);
    l.body_names = model.bodies().iter().map(|b| b.name.clone()).collect();
    let set = if root.name == "ForceSet" { Some(&root) } else { root.child("ForceSet") };
    let set = set.ok_or_else(|| l.err(&root, "expected a <ForceSet>"))?;
    set.objects().map(|fe| l.force(fe, model.coordinates())).collect()
}

/// Interpret one function element (`<SimmSpline>`, `<LinearFunction>`, …)
/// as the loader does; `path` is used in messages only.
pub fn parse_function(el: &Element, path: &Path) -> Result<Function, IoError> {
    Loader::new(path).function(el)
}

/// Interpret `.osim` text; `path` is used in messages only.
pub fn parse(text: &str, path: &Path) -> Result<Model, IoError> {
    parse_with(text, path, &LoadOptions::default())
}

/// [`parse`] on a document already read into an element tree.
pub fn parse_element(root: &Element, path: &Path) -> Result<Model, IoError> {
    Loader::new(path).load(root)
}

/// [`load_with`] on text.
pub fn parse_with(text: &str, path: &Path, opts: &LoadOptions) -> Result<Model, IoError> {
    let root = parse_document(text, path)?;
    let mut l = Loader::new(path);
    l.allow_unsupported = opts.allow_unsupported;
    l.load(&root)
}

/// Components that may sit in a model's `<components>` without changing its
/// mechanics: frames and display geometry.
const PASSIVE_COMPONENTS: &[&str] = &[
    "PhysicalOffsetFrame",
    "OffsetFrame",
    "Station",
    "FrameGeometry",
    "Mesh",
    "Brick",
    "Sphere",
    "Cylinder",
    "Ellipsoid",
    "Cone",
    "Torus",
    "Arrow",
    "Line",
    "LineGeometry",
];

struct FrameDef {
    parent_path: String,
    x: Isometry3<f64>,
}

struct Loader {
    path: PathBuf,
    allow_unsupported: bool,
    /// Elements found that Sinew cannot simulate (refused or dropped at the end).
    unsupported: Vec<Unsupported>,
    version: i64,
    body_names: Vec<String>,
    /// Offset frames by name, global (for paths outside joints).
    frames: HashMap<String, FrameDef>,
}

type R<T> = Result<T, IoError>;

/// Body-fixed X-Y-Z rotation, as OpenSim's `orientation` properties.
pub fn body_fixed_xyz(a: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), a.x)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), a.y)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), a.z)
}

fn iso(translation: Vector3<f64>, xyz: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(translation), UnitQuaternion::from_rotation_matrix(&body_fixed_xyz(&xyz)))
}

/// OpenSim `Function` class names, supported or not (an unsupported one held
/// by a force is an error naming it, never a silently missing curve).
fn is_function_tag(tag: &str) -> bool {
    matches!(
        tag,
        "Constant"
            | "LinearFunction"
            | "PolynomialFunction"
            | "SimmSpline"
            | "NaturalCubicSpline"
            | "GCVSpline"
            | "PiecewiseLinearFunction"
            | "PiecewiseConstantFunction"
            | "MultiplierFunction"
            | "StepFunction"
            | "Sine"
            | "ExpressionBasedFunction"
    )
}

/// Last segment of a component path (`/jointset/knee_r/knee_angle_r` → `knee_angle_r`).
fn last_segment(p: &str) -> &str {
    p.trim().trim_end_matches('/').rsplit('/').next().unwrap_or("")
}

/// Round to 6 significant digits, as C's `%g`.
fn round_g6(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    format!("{v:.5e}").parse().unwrap_or(v)
}

fn parse_bool(s: &str) -> Option<bool> {
    match s.trim().to_ascii_lowercase().as_str() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// The coordinates a `SpatialTransform` uses, in order of appearance
/// (rotation1 … translation3), as OpenSim's
/// `SpatialTransform::getCoordinateNames`.
fn transform_coordinate_names(st: &Element) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for n in ["rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"] {
        if let Some(ae) = st.children.iter().find(|c| c.name == "TransformAxis" && c.name_attr() == n) {
            for cn in ae.child_text("coordinates").unwrap_or("").split_whitespace() {
                if !out.iter().any(|o| o == cn) {
                    out.push(cn.to_string());
                }
            }
        }
    }
    out
}

/// An element of the file Sinew does not model, with its line.
fn unsupported_at(el: &Element, reason: impl Into<String>) -> Unsupported {
    Unsupported { element_type: el.name.to_string(), name: el.name_attr().to_string(), line: Some(el.line), reason: reason.into() }
}

/// OpenSim 4.6's motion-type rule for a coordinate of a `CustomJoint`
/// (`CustomJoint::constructCoordinates`), one transform axis at a time in
/// the order rotation1 … translation3: an axis whose function is a
/// `LinearFunction` of slope +1 or −1 makes the coordinate rotational
/// (`axis_index` 0–2) or translational (3–5), overriding what earlier axes
/// decided; any other function (a spline, a `MultiplierFunction` even of a
/// linear function, a slope of 2) makes it coupled unless an axis already
/// made it rotational or translational. `so_far` is the result of the
/// earlier axes.
fn axis_motion_type(axis_index: usize, function: &Function, so_far: Option<MotionType>) -> MotionType {
    match function {
        Function::Linear { slope, .. } if *slope == 1.0 || *slope == -1.0 => {
            if axis_index < 3 {
                MotionType::Rotational
            } else {
                MotionType::Translational
            }
        }
        _ => so_far.unwrap_or(MotionType::Coupled),
    }
}

impl Loader {
    fn new(path: &Path) -> Self {
        Self { path: path.to_path_buf(), allow_unsupported: false, unsupported: Vec::new(), version: 40000, body_names: Vec::new(), frames: HashMap::new() }
    }

    fn err(&self, el: &Element, msg: impl Into<String>) -> IoError {
        IoError::Xml { path: self.path.clone(), element: el.label(), msg: msg.into() }
    }

    fn numbers(&self, el: &Element) -> R<Vec<f64>> {
        el.text
            .split_whitespace()
            .map(|t| match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(self.err(el, format!("expected finite numbers, found '{t}'"))),
                Err(_) => Err(self.err(el, format!("expected numbers, found '{t}'"))),
            })
            .collect()
    }

    /// Lengths (`location`, `translation`, `mass_center`, ...) beyond this
    /// are a corrupt file, not a body segment.
    const MAX_LENGTH_M: f64 = 1e3;

    fn child_numbers(&self, el: &Element, name: &str) -> R<Option<Vec<f64>>> {
        el.child(name).map(|c| self.numbers(c)).transpose()
    }

    fn child_f64(&self, el: &Element, name: &str, default: f64) -> R<f64> {
        match el.child(name) {
            None => Ok(default),
            Some(c) => {
                let v = self.numbers(c)?;
                match v.as_slice() {
                    [x] => Ok(*x),
                    [] => Ok(default),
                    _ => Err(self.err(c, format!("expected one number, found {}", v.len()))),
                }
            }
        }
    }

    fn child_vec3(&self, el: &Element, name: &str, default: Vector3<f64>) -> R<Vector3<f64>> {
        match el.child(name) {
            None => Ok(default),
            Some(c) => {
                let v = self.numbers(c)?;
                if v.is_empty() {
                    return Ok(default);
                }
                if v.len() != 3 {
                    return Err(self.err(c, format!("expected 3 numbers, found {}", v.len())));
                }
                let is_length = name == "mass_center" || name.contains("location") || name.contains("translation");
                if is_length && v.iter().any(|x| x.abs() > Self::MAX_LENGTH_M) {
                    return Err(self.err(c, format!("{v:?} m is beyond {} m: not a plausible position (a unit or corrupt value?)", Self::MAX_LENGTH_M)));
                }
                Ok(Vector3::new(v[0], v[1], v[2]))
            }
        }
    }

    fn child_bool(&self, el: &Element, name: &str, default: bool) -> R<bool> {
        match el.child(name) {
            None => Ok(default),
            Some(c) if c.text.trim().is_empty() => Ok(default),
            Some(c) => parse_bool(&c.text).ok_or_else(|| self.err(c, format!("expected true or false, found '{}'", c.text.trim()))),
        }
    }

    // ----------------------------------------------------------- functions

    /// The function held by a property element such as `<function>` or
    /// `<x_location>`: its first element child.
    fn function_in(&self, holder: &Element) -> R<Option<Function>> {
        match holder.children.first() {
            None => Ok(None),
            Some(f) => self.function(f).map(Some),
        }
    }

    fn function(&self, f: &Element) -> R<Function> {
        let xy = |s: &Self| -> R<(Vec<f64>, Vec<f64>)> {
            let x = s.child_numbers(f, "x")?.ok_or_else(|| s.err(f, "missing <x>"))?;
            let y = s.child_numbers(f, "y")?.ok_or_else(|| s.err(f, "missing <y>"))?;
            Ok((x, y))
        };
        let bad = |s: &Self, e: ModelError| s.err(f, e.to_string());
        match &*f.name {
            "Constant" => Ok(Function::Constant(self.child_f64(f, "value", 0.0)?)),
            "LinearFunction" => {
                let c = self.child_numbers(f, "coefficients")?.unwrap_or_else(|| vec![1.0, 0.0]);
                if c.len() != 2 {
                    return Err(self.err(f, format!("LinearFunction needs 2 coefficients (slope intercept), found {}", c.len())));
                }
                Ok(Function::Linear { slope: c[0], intercept: c[1] })
            }
            "PolynomialFunction" => {
                let c = self.child_numbers(f, "coefficients")?.unwrap_or_default();
                if c.is_empty() {
                    return Err(self.err(f, "PolynomialFunction needs coefficients"));
                }
                Ok(Function::Polynomial(c))
            }
            "SimmSpline" => {
                let (x, y) = xy(self)?;
                // OpenSim pads a one-point spline to a flat two-point one.
                let (x, y) = if x.len() == 1 { (vec![x[0], x[0] + 1.0], vec![y[0], y[0]]) } else { (x, y) };
                Ok(Function::Cubic(CubicSpline::simm(x, y).map_err(|e| bad(self, e))?))
            }
            "NaturalCubicSpline" => {
                let (x, y) = xy(self)?;
                Ok(Function::Cubic(CubicSpline::natural(x, y).map_err(|e| bad(self, e))?))
            }
            "PiecewiseLinearFunction" => {
                let (x, y) = xy(self)?;
                Function::piecewise_linear(x, y).map_err(|e| bad(self, e))
            }
            "MultiplierFunction" => {
                let scale = self.child_f64(f, "scale", 1.0)?;
                let inner = match f.child("function") {
                    Some(h) => self.function_in(h)?,
                    None => f.children.iter().find(|c| c.name != "scale").map(|c| self.function(c)).transpose()?,
                }
                .ok_or_else(|| self.err(f, "MultiplierFunction without a function"))?;
                Ok(Function::Multiplier { scale, inner: Box::new(inner) })
            }
            "GCVSpline" => {
                let (x, y) = xy(self)?;
                let ev = self.child_f64(f, "error_variance", 0.0)?;
                if ev != 0.0 {
                    return Err(self.err(f, format!("GCVSpline with error_variance {ev} (a smoothing spline) is not supported; only interpolating GCV splines (error_variance 0)")));
                }
                let m = match f.child("half_order") {
                    Some(_) => self.child_f64(f, "half_order", 3.0)?,
                    None => (self.child_f64(f, "degree", 5.0)? + 1.0) / 2.0,
                };
                if m.fract() != 0.0 || !(1.0..=4.0).contains(&m) {
                    return Err(self.err(f, format!("GCVSpline half order {m} not supported (1 to 4, i.e. degree 1, 3, 5 or 7)")));
                }
                let set = sinew_model::natural_spline::NaturalSplineSet::fit(m as usize, &x, &[&y]).map_err(|e| bad(self, e))?;
                Ok(Function::Gcv(Box::new(set)))
            }
            other => Err(self.err(f, format!("unsupported function type '{other}' (supported: Constant, LinearFunction, PolynomialFunction, SimmSpline, NaturalCubicSpline, GCVSpline, PiecewiseLinearFunction, MultiplierFunction)"))),
        }
    }

    // --------------------------------------------------------------- frames

    /// Resolve a frame path to (body index, pose of the frame in the body).
    fn resolve_frame(&self, at: &Element, p: &str, local: &HashMap<String, FrameDef>, depth: usize) -> R<(BodyIndex, Isometry3<f64>)> {
        let name = last_segment(p);
        if depth > 16 {
            return Err(self.err(at, format!("frame '{p}' is nested too deeply (a cycle?)")));
        }
        if let Some(f) = local.get(name).or_else(|| self.frames.get(name)) {
            // Offset frames take precedence over bodies of the same name only
            // when the path is not explicitly into the body set.
            if !p.contains("bodyset/") || p.trim_end_matches('/').ends_with(&format!("/{name}")) && !self.body_names.iter().any(|b| b == name) {
                let (b, x) = self.resolve_frame(at, &f.parent_path, local, depth + 1)?;
                return Ok((b, x * f.x));
            }
        }
        if let Some(i) = self.body_names.iter().position(|b| b == name) {
            return Ok((BodyIndex(i), Isometry3::identity()));
        }
        Err(self.err(at, format!("refers to frame or body '{p}', which the model does not define")))
    }

    fn offset_frames_in(&self, holder: Option<&Element>, into: &mut HashMap<String, FrameDef>) -> R<()> {
        let Some(h) = holder else { return Ok(()) };
        for f in h.children.iter() {
            if f.name != "PhysicalOffsetFrame" {
                continue;
            }
            let parent_path = f.child_text("socket_parent").ok_or_else(|| self.err(f, "PhysicalOffsetFrame without <socket_parent>"))?.to_string();
            let x = iso(self.child_vec3(f, "translation", Vector3::zeros())?, self.child_vec3(f, "orientation", Vector3::zeros())?);
            into.insert(f.name_attr().to_string(), FrameDef { parent_path, x });
            // Nested components of an offset frame.
            self.offset_frames_in(f.child("components"), into)?;
        }
        Ok(())
    }

    // ---------------------------------------------------------------- model

    fn load(mut self, root: &Element) -> R<Model> {
        if root.name != "OpenSimDocument" {
            return Err(self.err(root, "expected <OpenSimDocument> as the root element"));
        }
        self.version = root.attr("Version").and_then(|v| v.trim().parse().ok()).unwrap_or(40000);
        let m = root.child("Model").ok_or_else(|| self.err(root, "no <Model> element"))?;
        let mut b = ModelBuilder::new(m.name_attr());
        b.gravity = self.child_vec3(m, "gravity", b.gravity)?;

        let bodyset: Vec<&Element> = m.child("BodySet").map(|s| s.objects().collect()).unwrap_or_default();
        let old_format = self.version < 30500;
        // Ground.
        let ground_name = if old_format {
            "ground".to_string()
        } else {
            m.child("Ground").map(|g| g.name_attr().to_string()).filter(|n| !n.is_empty()).unwrap_or_else(|| "ground".into())
        };
        b.bodies[0].name = ground_name.clone();
        self.body_names.push(ground_name.clone());
        for be in &bodyset {
            if be.name != "Body" {
                return Err(self.err(be, format!("unsupported body type '{}'", be.name)));
            }
            if old_format && be.name_attr() == ground_name {
                continue;
            }
            let body = self.body(be)?;
            self.body_names.push(body.name.clone());
            b.add_body(body).map_err(|e| self.err(be, e.to_string()))?;
        }
        // Global offset frames: in bodies' and ground's components, model components.
        let mut frames = HashMap::new();
        for be in &bodyset {
            self.offset_frames_in(be.child("components"), &mut frames)?;
        }
        if let Some(g) = m.child("Ground") {
            self.offset_frames_in(g.child("components"), &mut frames)?;
        }
        self.offset_frames_in(m.child("components"), &mut frames)?;
        if let Some(cs) = m.child("components") {
            for c in &cs.children {
                if !PASSIVE_COMPONENTS.contains(&&*c.name) {
                    self.refuse(c, "component in the model's <components> is not read by Sinew (only frames and geometry are)");
                }
            }
        }
        if let Some(js) = m.child("JointSet") {
            for je in js.objects() {
                self.offset_frames_in(je.child("frames"), &mut frames)?;
            }
        }
        self.frames = frames;

        // Joints.
        let joint_elems: Vec<(&Element, Option<&Element>)> = if old_format {
            let mut v = Vec::new();
            for be in &bodyset {
                if be.name_attr() == ground_name {
                    continue;
                }
                let j = be.child("Joint").and_then(|j| j.children.first());
                match j {
                    Some(j) => v.push((j, Some(*be))),
                    None => return Err(self.err(be, "body has no <Joint>; every body must be connected to the model")),
                }
            }
            v
        } else {
            m.child("JointSet").map(|s| s.objects().map(|j| (j, None)).collect()).unwrap_or_default()
        };
        let mut coord_elems: Vec<&Element> = Vec::new();
        for (ji, (je, owner)) in joint_elems.iter().enumerate() {
            let (joint, coords) = self.joint(je, *owner, ji, b.coordinates.len())?;
            for (c, ce) in coords {
                if b.coordinates.iter().any(|o| o.name == c.name) {
                    return Err(self.err(ce, format!("duplicate coordinate name '{}'", c.name)));
                }
                b.coordinates.push(c);
                coord_elems.push(ce);
            }
            b.joints.push(joint);
        }
        for ce in &coord_elems {
            if self.child_bool(ce, "prescribed", false)? && ce.child("prescribed_function").is_some_and(|f| !f.children.is_empty()) {
                self.refuse(ce, "prescribed coordinate (motion given as a function of time) is not modelled by Sinew");
            }
        }
        let coord_index = |name: &str| b.coordinates.iter().position(|c| c.name == name);

        // Resolve axis coordinates (joints referenced coordinates by name).
        // Done inside joint(); nothing to do here.

        // Markers.
        let mut markers = Vec::new();
        if let Some(ms) = m.child("MarkerSet") {
            for me in ms.objects() {
                if me.name != "Marker" {
                    return Err(self.err(me, format!("unsupported marker type '{}'", me.name)));
                }
                let name = me.name_attr().to_string();
                if markers.iter().any(|x: &Marker| x.name == name) {
                    return Err(self.err(me, format!("duplicate marker name '{name}'")));
                }
                let frame = me
                    .child_text("socket_parent_frame")
                    .or_else(|| me.child_text("body"))
                    .ok_or_else(|| self.err(me, "marker without <socket_parent_frame> or <body>"))?;
                let (body, x) = self.resolve_frame(me, frame, &HashMap::new(), 0)?;
                let loc = self.child_vec3(me, "location", Vector3::zeros())?;
                markers.push(Marker { name, body, location_m: x * loc, fixed: self.child_bool(me, "fixed", false)? });
            }
        }
        b.markers = markers;

        // Constraints.
        if let Some(cs) = m.child("ConstraintSet") {
            for ce in cs.objects() {
                let enforced =
                    if ce.child("isEnforced").is_some() { self.child_bool(ce, "isEnforced", true)? } else { !self.child_bool(ce, "isDisabled", false)? };
                if ce.name == "PointConstraint" && enforced {
                    let side = |k: &str| -> R<(BodyIndex, Vector3<f64>)> {
                        let bt = ce
                            .child_text(&format!("socket_body_{k}"))
                            .or_else(|| ce.child_text(&format!("body_{k}")))
                            .ok_or_else(|| self.err(ce, format!("PointConstraint without body {k}")))?;
                        let (body, x) = self.resolve_frame(ce, bt, &HashMap::new(), 0)?;
                        Ok((body, x * self.child_vec3(ce, &format!("location_body_{k}"), Vector3::zeros())?))
                    };
                    let (body1, point1_m) = side("1")?;
                    let (body2, point2_m) = side("2")?;
                    b.point_constraints.push(PointConstraint {
                        name: ce.name_attr().to_string(),
                        body1,
                        point1_m,
                        body2,
                        point2_m,
                        source_line: sinew_model::SourceLine(Some(ce.line)),
                    });
                    continue;
                }
                if !enforced {
                    continue;
                }
                if ce.name != "CoordinateCouplerConstraint" {
                    b.unsupported_constraints
                        .push(unsupported_at(ce, "constraint type not modelled by Sinew (it models CoordinateCouplerConstraint and PointConstraint)"));
                    continue;
                }
                let ind_names: Vec<&str> = ce.child_text("independent_coordinate_names").unwrap_or("").split_whitespace().collect();
                if ind_names.len() != 1 {
                    b.unsupported_constraints
                        .push(unsupported_at(ce, format!("coupler with {} independent coordinates (Sinew models exactly 1)", ind_names.len())));
                    continue;
                }
                let dep_name = ce.child_text("dependent_coordinate_name").unwrap_or("");
                let independent = coord_index(ind_names[0]).ok_or_else(|| self.err(ce, format!("independent coordinate '{}' does not exist", ind_names[0])))?;
                let dependent = coord_index(dep_name).ok_or_else(|| self.err(ce, format!("dependent coordinate '{dep_name}' does not exist")))?;
                let fh = ce.child("coupled_coordinates_function").ok_or_else(|| self.err(ce, "missing <coupled_coordinates_function>"))?;
                let function = self.function_in(fh)?.ok_or_else(|| self.err(fh, "empty function"))?;
                b.couplers.push(CouplerConstraint {
                    name: ce.name_attr().to_string(),
                    dependent: CoordIndex(dependent),
                    independent: CoordIndex(independent),
                    function,
                    scale_factor: self.child_f64(ce, "scale_factor", 1.0)?,
                });
            }
        }

        // Wrap objects (on bodies and ground).
        let mut wraps = Vec::new();
        for be in bodyset.iter().copied().chain(m.child("Ground")) {
            let body = self.body_names.iter().position(|n| n == be.name_attr()).unwrap_or(0);
            if let Some(ws) = be.child("WrapObjectSet") {
                for we in ws.objects() {
                    wraps.push(self.wrap_object(we, BodyIndex(body))?);
                }
            }
        }
        b.wrap_objects = wraps;

        // Forces.
        let mut forces = Vec::new();
        if let Some(fs) = m.child("ForceSet") {
            for fe in fs.objects() {
                forces.push(self.force(fe, &b.coordinates)?);
            }
            if let Some(gs) = fs.child("groups") {
                for g in gs.children_named("ObjectGroup") {
                    let members = g.child_text("members").unwrap_or("").split_whitespace().map(str::to_string).collect();
                    b.force_groups.push((g.name_attr().to_string(), members));
                }
            }
        }
        b.forces = forces;

        if !self.unsupported.is_empty() {
            if !self.allow_unsupported {
                return Err(IoError::Unsupported { path: self.path.clone(), elements: std::mem::take(&mut self.unsupported) });
            }
            b.dropped = std::mem::take(&mut self.unsupported);
        }
        b.build().map_err(|source| IoError::Model { path: self.path.clone(), source })
    }

    /// Record an element Sinew cannot simulate (see [`load_with`]).
    fn refuse(&mut self, el: &Element, reason: impl Into<String>) {
        self.unsupported.push(unsupported_at(el, reason));
    }

    fn body(&self, be: &Element) -> R<Body> {
        let inertia = if let Some(i) = self.child_numbers(be, "inertia")? {
            if i.len() != 6 {
                return Err(self.err(be.child("inertia").unwrap_or(be), format!("expected 6 inertia values (Ixx Iyy Izz Ixy Ixz Iyz), found {}", i.len())));
            }
            i
        } else {
            let g = |n: &str| self.child_f64(be, n, 0.0);
            vec![g("inertia_xx")?, g("inertia_yy")?, g("inertia_zz")?, g("inertia_xy")?, g("inertia_xz")?, g("inertia_yz")?]
        };
        let mass_kg = self.child_f64(be, "mass", 0.0)?;
        if !(mass_kg >= 0.0) {
            return Err(self.err(be, format!("mass must be non-negative, found {mass_kg}")));
        }
        // Finite is checked by `numbers`; beyond these a value is corrupt.
        const MAX_MASS_KG: f64 = 1e6;
        const MAX_INERTIA_KG_M2: f64 = 1e6;
        if mass_kg > MAX_MASS_KG {
            return Err(self.err(be.child("mass").unwrap_or(be), format!("mass {mass_kg} kg is beyond {MAX_MASS_KG} kg: not a plausible body")));
        }
        if inertia.iter().any(|v| v.abs() > MAX_INERTIA_KG_M2) {
            return Err(
                self.err(be.child("inertia").unwrap_or(be), format!("inertia {inertia:?} kg·m² is beyond {MAX_INERTIA_KG_M2} kg·m²: not a plausible body"))
            );
        }
        Ok(Body {
            name: be.name_attr().to_string(),
            mass_kg,
            mass_center_m: self.child_vec3(be, "mass_center", Vector3::zeros())?,
            inertia_com: Matrix3::new(
                inertia[0], inertia[3], inertia[4], //
                inertia[3], inertia[1], inertia[5], //
                inertia[4], inertia[5], inertia[2],
            ),
        })
    }

    fn coordinate(&self, ce: &Element, joint: usize, motion_type: MotionType) -> R<Coordinate> {
        let range = self.child_numbers(ce, "range")?.unwrap_or_else(|| vec![-std::f64::consts::PI, std::f64::consts::PI]);
        if range.len() != 2 {
            return Err(self.err(ce, format!("<range> needs 2 numbers, found {}", range.len())));
        }
        if range[0] > range[1] {
            return Err(self.err(ce, format!("<range> min {} is greater than max {}", range[0], range[1])));
        }
        Ok(Coordinate {
            name: ce.name_attr().to_string(),
            motion_type,
            default_value: self.child_f64(ce, "default_value", 0.0)?,
            range: [range[0], range[1]],
            clamped: self.child_bool(ce, "clamped", false)?,
            locked: self.child_bool(ce, "locked", false)?,
            joint,
        })
    }

    /// Returns the joint and its coordinates (with the element of each).
    #[allow(clippy::type_complexity)]
    fn joint<'a, 'd>(
        &self,
        je: &'a Element<'d>,
        owner_body: Option<&Element<'_>>,
        joint_index: usize,
        first_coord: usize,
    ) -> R<(Joint, Vec<(Coordinate, &'a Element<'d>)>)> {
        let ty = &*je.name;
        let name = je.name_attr().to_string();
        // Frames.
        let (parent, x_parent_f, child, x_child_m) = if let Some(owner) = owner_body {
            let pname = je.child_text("parent_body").ok_or_else(|| self.err(je, "missing <parent_body>"))?;
            let parent =
                self.body_names.iter().position(|b| b == pname).map(BodyIndex).ok_or_else(|| self.err(je, format!("parent body '{pname}' does not exist")))?;
            let child = self.body_names.iter().position(|b| b == owner.name_attr()).map(BodyIndex).ok_or_else(|| self.err(owner, "body not registered"))?;
            if self.child_bool(je, "reverse", false)? {
                return Err(self.err(je, "reversed joints are not supported"));
            }
            // OpenSim 4.6 upgrades these four properties into offset frames
            // through text with 6 significant digits (`%g`); do the same so
            // poses agree with OpenSim to the last bit rather than to ~1e-7 m.
            let g6 = |v: Vector3<f64>| v.map(round_g6);
            (
                parent,
                iso(g6(self.child_vec3(je, "location_in_parent", Vector3::zeros())?), g6(self.child_vec3(je, "orientation_in_parent", Vector3::zeros())?)),
                child,
                iso(g6(self.child_vec3(je, "location", Vector3::zeros())?), g6(self.child_vec3(je, "orientation", Vector3::zeros())?)),
            )
        } else {
            let mut local = HashMap::new();
            self.offset_frames_in(je.child("frames"), &mut local)?;
            let pf = je.child_text("socket_parent_frame").ok_or_else(|| self.err(je, "missing <socket_parent_frame>"))?;
            let cf = je.child_text("socket_child_frame").ok_or_else(|| self.err(je, "missing <socket_child_frame>"))?;
            let (parent, xp) = self.resolve_frame(je, pf, &local, 0)?;
            let (child, xc) = self.resolve_frame(je, cf, &local, 0)?;
            if self.child_bool(je, "reverse", false)? {
                return Err(self.err(je, "reversed joints are not supported"));
            }
            (parent, xp, child, xc)
        };
        // Coordinates as declared.
        let coord_list: Vec<&Element> = if owner_body.is_some() {
            je.child("CoordinateSet").map(|s| s.objects().filter(|c| c.name == "Coordinate").collect()).unwrap_or_default()
        } else {
            je.child("coordinates").map(|s| s.children_named("Coordinate").collect()).unwrap_or_default()
        };
        let mut coord_list = coord_list;
        if ty == "CustomJoint" {
            // OpenSim 4.6 reorders a CustomJoint's coordinates to their order
            // of appearance in the SpatialTransform
            // (`CustomJoint::constructCoordinates`); declared coordinates no
            // axis uses keep their relative order after those.
            let used = je.child("SpatialTransform").map(transform_coordinate_names).unwrap_or_default();
            let mut reordered: Vec<&Element> = used.iter().filter_map(|n| coord_list.iter().find(|c| c.name_attr() == n).copied()).collect();
            reordered.extend(coord_list.iter().filter(|c| !used.iter().any(|n| n == c.name_attr())).copied());
            coord_list = reordered;
        }
        let declared: Vec<String> = coord_list.iter().map(|c| c.name_attr().to_string()).collect();
        let gidx = |k: usize| CoordIndex(first_coord + k);

        let rot = |axis: Vector3<f64>, c: Option<usize>| TransformAxis {
            kind: AxisKind::Rotation,
            axis: Unit::new_normalize(axis),
            coordinate: c.map(gidx),
            function: if c.is_some() { Function::Linear { slope: 1.0, intercept: 0.0 } } else { Function::Constant(0.0) },
        };
        let tr = |axis: Vector3<f64>, c: Option<usize>| TransformAxis { kind: AxisKind::Translation, ..rot(axis, c) };
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        use MotionType::{Rotational as Ro, Translational as Tr};
        let need = |n: usize| -> R<()> {
            if declared.len() != n { Err(self.err(je, format!("{ty} needs {n} coordinate(s), found {}", declared.len()))) } else { Ok(()) }
        };
        let (kind, axes, motion): (JointKind, Vec<TransformAxis>, Vec<MotionType>) = match ty {
            "WeldJoint" => {
                need(0)?;
                (JointKind::Transform(ty.into()), vec![], vec![])
            }
            "PinJoint" => {
                need(1)?;
                (JointKind::Transform(ty.into()), vec![rot(z, Some(0))], vec![Ro])
            }
            "SliderJoint" => {
                need(1)?;
                (JointKind::Transform(ty.into()), vec![tr(x, Some(0))], vec![Tr])
            }
            "UniversalJoint" => {
                need(2)?;
                (JointKind::Transform(ty.into()), vec![rot(x, Some(0)), rot(y, Some(1))], vec![Ro, Ro])
            }
            "GimbalJoint" | "BallJoint" => {
                need(3)?;
                (JointKind::Transform(ty.into()), vec![rot(x, Some(0)), rot(y, Some(1)), rot(z, Some(2))], vec![Ro; 3])
            }
            "FreeJoint" => {
                need(6)?;
                (
                    JointKind::Transform(ty.into()),
                    vec![rot(x, Some(0)), rot(y, Some(1)), rot(z, Some(2)), tr(x, Some(3)), tr(y, Some(4)), tr(z, Some(5))],
                    vec![Ro, Ro, Ro, Tr, Tr, Tr],
                )
            }
            "PlanarJoint" => {
                need(3)?;
                (JointKind::Transform(ty.into()), vec![rot(z, Some(0)), tr(x, Some(1)), tr(y, Some(2))], vec![Ro, Tr, Tr])
            }
            "ScapulothoracicJoint" => {
                need(4)?;
                let radii = self.child_vec3(je, "thoracic_ellipsoid_radii_x_y_z", Vector3::new(1.0, 1.0, 1.0))?;
                let origin = self.child_numbers(je, "scapula_winging_axis_origin")?.unwrap_or_else(|| vec![0.0, 0.0]);
                if origin.len() != 2 {
                    return Err(self.err(je, "<scapula_winging_axis_origin> needs 2 numbers"));
                }
                let dir = self.child_f64(je, "scapula_winging_axis_direction", 0.0)?;
                (
                    JointKind::Scapulothoracic(ScapulothoracicParams {
                        thoracic_ellipsoid_radii_m: radii,
                        scapula_winging_axis_origin_m: [origin[0], origin[1]],
                        scapula_winging_axis_direction_rad: dir,
                    }),
                    vec![],
                    vec![Ro; 4],
                )
            }
            "CustomJoint" => self.spatial_transform(je, &declared, first_coord)?,
            other => return Err(self.err(je, format!("unsupported joint type '{other}'"))),
        };
        let mut coords = Vec::new();
        for (k, ce) in coord_list.iter().enumerate() {
            coords.push((self.coordinate(ce, joint_index, motion[k])?, *ce));
        }
        let joint = Joint { name, kind, parent, child, x_parent_f, x_child_m, axes, coordinates: (0..coords.len()).map(gidx).collect() };
        Ok((joint, coords))
    }

    /// A `CustomJoint`'s `SpatialTransform`: rotation1..3 then translation1..3.
    fn spatial_transform(&self, je: &Element, declared: &[String], first_coord: usize) -> R<(JointKind, Vec<TransformAxis>, Vec<MotionType>)> {
        let st = je.child("SpatialTransform").ok_or_else(|| self.err(je, "CustomJoint without <SpatialTransform>"))?;
        let names = ["rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"];
        let mut axes = Vec::new();
        let mut motion: Vec<Option<MotionType>> = vec![None; declared.len()];
        for (i, n) in names.iter().enumerate() {
            let Some(ae) = st.children.iter().find(|c| c.name == "TransformAxis" && c.name_attr() == *n) else {
                continue;
            };
            let coord_names: Vec<&str> = ae.child_text("coordinates").unwrap_or("").split_whitespace().collect();
            if coord_names.len() > 1 {
                return Err(self.err(ae, "transform axes driven by more than one coordinate are not supported"));
            }
            let coordinate = match coord_names.first() {
                None => None,
                Some(cn) => {
                    let k = declared
                        .iter()
                        .position(|d| d == cn)
                        .ok_or_else(|| self.err(ae, format!("coordinate '{cn}' is not one of the joint's coordinates {declared:?}")))?;
                    Some(first_coord + k)
                }
            };
            let axis = self.child_vec3(ae, "axis", Vector3::zeros())?;
            if axis.norm() < 1e-12 {
                return Err(self.err(ae, "axis has zero length"));
            }
            let function = match ae.child("function") {
                Some(h) => self.function_in(h)?,
                // Pre-4.0 files may hold the function directly.
                None => ae.children.iter().find(|c| !matches!(&*c.name, "coordinates" | "axis")).map(|c| self.function(c)).transpose()?,
            };
            let function = function.unwrap_or(if coordinate.is_some() { Function::Linear { slope: 1.0, intercept: 0.0 } } else { Function::Constant(0.0) });
            if let Some(c) = coordinate {
                let k = c - first_coord;
                motion[k] = Some(axis_motion_type(i, &function, motion[k]));
            }
            axes.push(TransformAxis {
                kind: if i < 3 { AxisKind::Rotation } else { AxisKind::Translation },
                axis: Unit::new_normalize(axis),
                coordinate: coordinate.map(CoordIndex),
                function,
            });
        }
        // A declared coordinate that drives no axis moves nothing; OpenSim
        // leaves its motion type undefined and converts no units for it.
        let motion = motion.into_iter().map(|m| m.unwrap_or(MotionType::Coupled)).collect();
        Ok((JointKind::Transform("CustomJoint".into()), axes, motion))
    }

    fn wrap_object(&self, we: &Element, body: BodyIndex) -> R<WrapObject> {
        let dims: &[&str] = match &*we.name {
            "WrapCylinder" => &["radius", "length"],
            "WrapEllipsoid" => &["dimensions"],
            "WrapSphere" => &["radius"],
            "WrapTorus" => &["inner_radius", "outer_radius"],
            other => return Err(self.err(we, format!("unsupported wrap object type '{other}'"))),
        };
        let mut dimensions = BTreeMap::new();
        for d in dims {
            if let Some(v) = self.child_numbers(we, d)? {
                dimensions.insert(d.to_string(), v);
            }
        }
        Ok(WrapObject {
            name: we.name_attr().to_string(),
            type_name: we.name.to_string(),
            body,
            x_body_wrap: iso(self.child_vec3(we, "translation", Vector3::zeros())?, self.child_vec3(we, "xyz_body_rotation", Vector3::zeros())?),
            dimensions,
            quadrant: we.child_text("quadrant").unwrap_or("all").to_string(),
            active: self.child_bool(we, "active", true)?,
        })
    }

    fn coord_ref(&self, at: &Element, p: &str, coords: &[Coordinate]) -> R<CoordIndex> {
        let n = last_segment(p);
        coords
            .iter()
            .position(|c| c.name == n)
            .map(CoordIndex)
            .ok_or_else(|| self.err(at, format!("refers to coordinate '{p}', which the model does not define")))
    }

    fn path_point(&self, pe: &Element, coords: &[Coordinate]) -> R<PathPoint> {
        let frame = pe
            .child_text("socket_parent_frame")
            .or_else(|| pe.child_text("body"))
            .ok_or_else(|| self.err(pe, "path point without <socket_parent_frame> or <body>"))?;
        let (body, x) = self.resolve_frame(pe, frame, &HashMap::new(), 0)?;
        let loc = self.child_vec3(pe, "location", Vector3::zeros())?;
        let kind = match &*pe.name {
            "PathPoint" | "MusclePoint" => PathPointKind::Fixed,
            "ConditionalPathPoint" | "MuscleViaPoint" => {
                let c = pe
                    .child_text("socket_coordinate")
                    .or_else(|| pe.child_text("coordinate"))
                    .ok_or_else(|| self.err(pe, "conditional path point without a coordinate"))?;
                let r = self.child_numbers(pe, "range")?.unwrap_or_default();
                if r.len() != 2 {
                    return Err(self.err(pe, "conditional path point needs a 2-number <range>"));
                }
                PathPointKind::Conditional { coordinate: self.coord_ref(pe, c, coords)?, range: [r[0], r[1]] }
            }
            "MovingPathPoint" | "MovingMusclePoint" => {
                let mut comps: [Option<(CoordIndex, Function)>; 3] = [None, None, None];
                for (k, ax) in ["x", "y", "z"].iter().enumerate() {
                    let f = match pe.child(&format!("{ax}_location")) {
                        Some(h) => self.function_in(h)?,
                        None => None,
                    };
                    if let Some(f) = f {
                        let c = pe
                            .child_text(&format!("socket_{ax}_coordinate"))
                            .or_else(|| pe.child_text(&format!("{ax}_coordinate")))
                            .ok_or_else(|| self.err(pe, format!("moving path point has {ax}_location but no {ax} coordinate")))?;
                        comps[k] = Some((self.coord_ref(pe, c, coords)?, f));
                    }
                }
                PathPointKind::Moving { components: comps }
            }
            other => return Err(self.err(pe, format!("unsupported path point type '{other}'"))),
        };
        if (!x.rotation.angle().abs().lt(&1e-15) || x.translation.vector.norm() > 0.0) && matches!(kind, PathPointKind::Moving { .. }) {
            return Err(self.err(pe, "moving path points on offset frames are not supported"));
        }
        Ok(PathPoint { name: pe.name_attr().to_string(), body, location_m: x * loc, kind })
    }

    fn force(&self, fe: &Element, coords: &[Coordinate]) -> R<ForceElement> {
        let mut scalars = BTreeMap::new();
        let mut texts = BTreeMap::new();
        let mut vectors = BTreeMap::new();
        for c in &fe.children {
            if !c.children.is_empty() {
                continue;
            }
            let t = c.text.trim();
            if t.is_empty() {
                continue;
            }
            if t.contains(char::is_whitespace) {
                match t.split_whitespace().map(str::parse::<f64>).collect::<Result<Vec<f64>, _>>() {
                    Ok(v) => {
                        vectors.insert(c.name.to_string(), v);
                    }
                    // Text with blanks, e.g. an expression `-20*q - 0.8*qdot`.
                    Err(_) => {
                        texts.insert(c.name.to_string(), t.to_string());
                    }
                }
                continue;
            }
            match t.parse::<f64>() {
                Ok(v) => {
                    scalars.insert(c.name.to_string(), v);
                }
                Err(_) => {
                    texts.insert(c.name.to_string(), t.to_string());
                }
            }
        }
        let mut nested_scalars = BTreeMap::new();
        for c in &fe.children {
            if c.children.is_empty() || matches!(&*c.name, "GeometryPath" | "MusclePointSet" | "MuscleWrapSet") {
                continue;
            }
            let mut inner = BTreeMap::new();
            for g in &c.children {
                if g.children.is_empty()
                    && let Ok(v) = g.text.trim().parse::<f64>()
                {
                    inner.insert(g.name.to_string(), v);
                }
            }
            if !inner.is_empty() {
                nested_scalars.insert(c.name.to_string(), inner);
            }
        }
        let mut functions = BTreeMap::new();
        for c in &fe.children {
            if is_function_tag(&c.name) && !c.name_attr().is_empty() {
                functions.insert(c.name_attr().to_string(), self.function(c)?);
            } else if let [inner] = c.children.as_slice()
                && is_function_tag(&inner.name)
            {
                functions.insert(c.name.to_string(), self.function(inner)?);
            }
        }
        let applies_force =
            if fe.child("appliesForce").is_some() { self.child_bool(fe, "appliesForce", true)? } else { !self.child_bool(fe, "isDisabled", false)? };
        // Geometry path (4.0/3.0: GeometryPath; 1.x: MusclePointSet on the muscle).
        let gp = fe.child("GeometryPath");
        let point_set = gp.and_then(|g| g.child("PathPointSet")).or_else(|| fe.child("MusclePointSet"));
        let mut path = Vec::new();
        if let Some(ps) = point_set {
            for pe in ps.objects() {
                path.push(self.path_point(pe, coords)?);
            }
        }
        let wrap_set = gp.and_then(|g| g.child("PathWrapSet")).or_else(|| fe.child("MuscleWrapSet"));
        let mut wraps = Vec::new();
        if let Some(ws) = wrap_set {
            for we in ws.objects() {
                let r = self.child_numbers(we, "range")?.unwrap_or_else(|| vec![-1.0, -1.0]);
                wraps.push(PathWrap {
                    wrap_object: we.child_text("wrap_object").unwrap_or("").to_string(),
                    method: we.child_text("method").unwrap_or("").to_string(),
                    range: [r.first().copied().unwrap_or(-1.0) as i32, r.get(1).copied().unwrap_or(-1.0) as i32],
                });
            }
        }
        let coordinate = match fe.child_text("coordinate").or_else(|| fe.child_text("socket_coordinate")) {
            Some(c) if !c.is_empty() => Some(self.coord_ref(fe, c, coords)?),
            _ => None,
        };
        // Offset frames a force carries itself (a 4.0 BushingForce's
        // `<frames>`), for its sockets.
        let mut own_frames = HashMap::new();
        self.offset_frames_in(fe.child("frames"), &mut own_frames)?;
        let mut bodies = Vec::new();
        for key in ["body", "socket_body", "body_1", "body_2", "socket_frame1", "socket_frame2", "body1", "body2", "socket_body1", "socket_body2"] {
            if let Some(t) = fe.child_text(key).filter(|t| !t.is_empty()) {
                bodies.push(self.resolve_frame(fe, t, &own_frames, 0)?.0);
            }
        }
        let frames = self.two_frame_sockets(fe, &own_frames)?;
        Ok(ForceElement {
            name: fe.name_attr().to_string(),
            type_name: fe.name.to_string(),
            applies_force,
            scalars,
            texts,
            vectors,
            nested_scalars,
            functions,
            path,
            wraps,
            coordinate,
            bodies,
            frames,
            source_line: sinew_model::SourceLine(Some(fe.line)),
        })
    }

    /// The two frames of a two-frame force, each as (body, pose in body):
    /// 4.0 `socket_frame1`/`socket_frame2` (offset frames of the force's own
    /// `<frames>` or of the model), or the 3.x `body_1`, `location_body_1`,
    /// `orientation_body_1` (and `_2`), which OpenSim 4.6 upgrades into
    /// offset frames with those poses.
    fn two_frame_sockets(&self, fe: &Element, own: &HashMap<String, FrameDef>) -> R<Vec<(BodyIndex, Isometry3<f64>)>> {
        let mut out = Vec::new();
        if let (Some(a), Some(b)) = (fe.child_text("socket_frame1"), fe.child_text("socket_frame2")) {
            for t in [a, b] {
                out.push(self.resolve_frame(fe, t, own, 0)?);
            }
        } else if let (Some(a), Some(b)) = (fe.child_text("body_1"), fe.child_text("body_2")) {
            for (k, t) in [(1, a), (2, b)] {
                let (body, x) = self.resolve_frame(fe, t, own, 0)?;
                let loc = self.child_vec3(fe, &format!("location_body_{k}"), Vector3::zeros())?;
                let ori = self.child_vec3(fe, &format!("orientation_body_{k}"), Vector3::zeros())?;
                out.push((body, x * iso(loc, ori)));
            }
        }
        Ok(out)
    }
}
