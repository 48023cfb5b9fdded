//! Denavit–Hartenberg (DH) chains: file format, forward kinematics with 4×4
//! homogeneous transforms, and conversion to a [`sinew_model::Model`].
//!
//! # Conventions
//!
//! Each joint `i` (1-based) contributes one link transform `Aᵢ`; the frame
//! after joint `i` is `Tᵢ = B · A₁ · … · Aᵢ`, where `B` is the chain's fixed
//! *base* transform (ground → frame 0), and the tool (hand) frame is
//! `Tₙ · E` with the fixed *tool* transform `E`.
//!
//! * **Standard** DH (Denavit & Hartenberg 1955; Spong, Hutchinson &
//!   Vidyasagar 2006, eq. 3.10):
//!   `Aᵢ = R_z(θᵢ) · T_z(dᵢ) · T_x(aᵢ) · R_x(αᵢ)`
//!
//!   ```text
//!   ⎡ cθ  −sθ·cα   sθ·sα   a·cθ ⎤
//!   ⎢ sθ   cθ·cα  −cθ·sα   a·sθ ⎥
//!   ⎢ 0    sα      cα      d    ⎥
//!   ⎣ 0    0       0       1    ⎦
//!   ```
//! * **Modified** DH (Craig 2005, *Introduction to Robotics*, eq. 3.6), the
//!   form of the upper-limb arm paper's Table 1 (columns `α_{i−1}, a_{i−1}, d_i, θ_i`):
//!   `Aᵢ = R_x(α_{i−1}) · T_x(a_{i−1}) · R_z(θᵢ) · T_z(dᵢ)`
//!
//!   ```text
//!   ⎡ cθ      −sθ      0     a     ⎤
//!   ⎢ sθ·cα    cθ·cα  −sα   −sα·d  ⎥
//!   ⎢ sθ·sα    cθ·sα   cα    cα·d  ⎥
//!   ⎣ 0        0       0     1     ⎦
//!   ```
//!
//! For a revolute joint `θᵢ = θ_offset + qᵢ`; for a prismatic joint
//! `dᵢ = d + qᵢ`. In a chain file the row stores `alpha`, `a` and `d` of that
//! row as the convention defines them (for modified DH, `alpha_deg`/`a_m`
//! are `α_{i−1}`/`a_{i−1}`).
//!
//! # Chain file (TOML, or JSON with the same keys)
//!
//! Angles in degrees, lengths in metres; converted to radians on reading.
//!
//! ```toml
//! name = "two_link"
//! convention = "standard"          # or "modified"
//!
//! [base]                           # optional: ground → frame 0
//! rotations = [{ axis = "y", angle_deg = -90.0 }]  # body-fixed, in order
//! translation_m = [0.0, 0.0, 0.0]  # applied before the rotations
//!
//! [tool]                           # optional: frame n → tool; a marker
//! marker = "hand"                  # of this name sits at the tool origin
//! translation_m = [0.1, 0.0, 0.0]
//!
//! [[joint]]
//! name = "q1"
//! type = "revolute"                # default; or "prismatic"
//! alpha_deg = 0.0
//! a_m = 0.3
//! d_m = 0.0
//! theta_deg = 0.0                  # offset added to q (revolute)
//! min_deg = -90.0                  # range (min_m/max_m for prismatic)
//! max_deg = 90.0
//! body = "upper"                   # optional body name (default link1…)
//! mass_kg = 0.1                    # optional (default 0.1)
//!
//! [[joint]]
//! name = "q2"
//! a_m = 0.25
//!
//! [[marker]]                       # optional extra markers
//! name = "elbow"
//! frame = "q1"                     # frame after this joint, or "base"
//! location_m = [0.0, 0.0, 0.0]
//! ```
//!
//! Reading and evaluating a chain:
//!
//! ```
//! use sinew_dh::Chain;
//! let chain = Chain::from_toml_str(r#"
//! name = "two_link"
//! convention = "standard"
//! [tool]
//! marker = "hand"
//! translation_m = [0.1, 0.0, 0.0]
//! [[joint]]
//! name = "q1"
//! a_m = 0.3
//! [[joint]]
//! name = "q2"
//! a_m = 0.25
//! "#, "two_link.dh.toml")?;
//! // q2 = 90 deg turns the second link and the tool to +y.
//! let pose = chain.fk(&[0.0, std::f64::consts::FRAC_PI_2])?;
//! assert!((pose.tool_position() - nalgebra::Vector3::new(0.3, 0.35, 0.0)).norm() < 1e-12);
//! # Ok::<(), sinew_dh::DhError>(())
//! ```
//!
//! # Sinew model
//!
//! [`Chain::to_model`] turns joint `i` into a Sinew joint with one
//! coordinate between body `i−1` (ground for `i = 1`) and body `i`, whose
//! frame is DH frame `i`. The constant part of `Aᵢ` becomes the joint's
//! offset frames (see [`Chain::joint_frames`]) and the variable part a
//! rotation about (or translation along) `z`, exactly OpenSim's `PinJoint`
//! (or a `CustomJoint` with one translation) — so body poses from
//! `sinew_model::Workspace::forward_kinematics` equal the `Tᵢ` here.

use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::Deserialize;
use sinew_model::{AxisKind, Body, Coordinate, Function, Joint, JointKind, Marker, Model, ModelBuilder, MotionType, TransformAxis};

use crate::error::{DhError, line_of};
use sinew_model::{BodyIndex, CoordIndex};

/// Which DH link transform the rows use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Convention {
    /// `R_z(θ) T_z(d) T_x(a) R_x(α)`.
    Standard,
    /// `R_x(α_{i−1}) T_x(a_{i−1}) R_z(θ) T_z(d)` (Craig).
    Modified,
}

/// Revolute (`q` adds to `θ`) or prismatic (`q` adds to `d`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointType {
    #[default]
    Revolute,
    Prismatic,
}

/// One row of a DH table, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct DhJoint {
    /// Joint and coordinate name.
    pub name: String,
    pub joint_type: JointType,
    /// Twist, rad (`αᵢ` standard, `α_{i−1}` modified).
    pub alpha_rad: f64,
    /// Link length, m (`aᵢ` standard, `a_{i−1}` modified).
    pub a_m: f64,
    /// Link offset, m (plus `q` for a prismatic joint).
    pub d_m: f64,
    /// Joint angle, rad (plus `q` for a revolute joint).
    pub theta_rad: f64,
    /// `[min, max]` of `q`, rad or m.
    pub range: [f64; 2],
    /// Default `q`, rad or m.
    pub default_value: f64,
    /// Name of the body whose frame is DH frame `i`.
    pub body: String,
    pub mass_kg: f64,
}

/// A named point fixed in DH frame `frame` (0 = base frame).
#[derive(Debug, Clone, PartialEq)]
pub struct ChainMarker {
    pub name: String,
    pub frame: usize,
    pub location_m: Vector3<f64>,
}

/// A serial DH chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub name: String,
    pub convention: Convention,
    /// Ground → frame 0.
    pub base: Matrix4<f64>,
    /// Frame n → tool.
    pub tool: Matrix4<f64>,
    /// Name of the marker placed at the tool origin.
    pub tool_marker: String,
    pub joints: Vec<DhJoint>,
    pub markers: Vec<ChainMarker>,
}

/// Poses from [`Chain::fk`], all in ground.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainPose {
    /// `frames[0]` = base frame, `frames[i]` = DH frame `i`.
    pub frames: Vec<Matrix4<f64>>,
    /// Tool (hand) frame.
    pub tool: Matrix4<f64>,
}

impl ChainPose {
    /// Origin of the tool frame in ground, m.
    pub fn tool_position(&self) -> Vector3<f64> {
        position(&self.tool)
    }
}

/// The constant offset frames of one joint, as a Sinew/OpenSim joint
/// needs them: `X_GB(child) = X_G(parent) · parent_f · Q(q) · child_m⁻¹`
/// with `Q` the rotation about / translation along `z`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointFrames {
    /// Pose of the joint frame `F` in the parent body (ground for joint 1,
    /// where it includes the base transform).
    pub parent_f: Matrix4<f64>,
    /// Pose of the joint frame `M` in the child body.
    pub child_m: Matrix4<f64>,
}

// ---------------------------------------------------------------------------
// Elementary homogeneous transforms.

/// Rotation about `x` by `a` rad, 4×4.
pub fn rot_x(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0)
}

/// Rotation about `y` by `a` rad, 4×4.
pub fn rot_y(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(c, 0.0, s, 0.0, 0.0, 1.0, 0.0, 0.0, -s, 0.0, c, 0.0, 0.0, 0.0, 0.0, 1.0)
}

/// Rotation about `z` by `a` rad, 4×4.
pub fn rot_z(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
}

/// Translation by `v` m, 4×4.
pub fn translation(v: Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m[(0, 3)] = v.x;
    m[(1, 3)] = v.y;
    m[(2, 3)] = v.z;
    m
}

/// Translation column of a homogeneous transform.
pub fn position(t: &Matrix4<f64>) -> Vector3<f64> {
    Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
}

/// Rotation block of a homogeneous transform.
pub fn rotation(t: &Matrix4<f64>) -> Matrix3<f64> {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

/// Inverse of a rigid transform `[R p; 0 1]` as `[Rᵀ −Rᵀp; 0 1]`.
pub fn rigid_inverse(t: &Matrix4<f64>) -> Matrix4<f64> {
    let rt = rotation(t).transpose();
    let p = -(rt * position(t));
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
    m[(0, 3)] = p.x;
    m[(1, 3)] = p.y;
    m[(2, 3)] = p.z;
    m
}

/// The rigid transform as a nalgebra isometry (for `sinew_model`).
pub fn to_isometry(t: &Matrix4<f64>) -> Isometry3<f64> {
    let r = Rotation3::from_matrix_unchecked(rotation(t));
    Isometry3::from_parts(Translation3::from(position(t)), UnitQuaternion::from_rotation_matrix(&r))
}

/// Standard DH link transform `R_z(θ) T_z(d) T_x(a) R_x(α)` in closed form.
pub fn standard_dh(theta: f64, d: f64, a: f64, alpha: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    Matrix4::new(
        ct,
        -st * ca,
        st * sa,
        a * ct, //
        st,
        ct * ca,
        -ct * sa,
        a * st, //
        0.0,
        sa,
        ca,
        d, //
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

/// Modified (Craig) DH link transform `R_x(α) T_x(a) R_z(θ) T_z(d)` in
/// closed form.
pub fn modified_dh(alpha: f64, a: f64, theta: f64, d: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    Matrix4::new(
        ct,
        -st,
        0.0,
        a, //
        st * ca,
        ct * ca,
        -sa,
        -sa * d, //
        st * sa,
        ct * sa,
        ca,
        ca * d, //
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

// ---------------------------------------------------------------------------
// Chain file schema.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChainFile {
    name: String,
    convention: Convention,
    #[serde(default)]
    base: Option<FixedFile>,
    #[serde(default)]
    tool: Option<FixedFile>,
    joint: Vec<JointFile>,
    #[serde(default)]
    marker: Vec<MarkerFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FixedFile {
    #[serde(default)]
    marker: Option<String>,
    #[serde(default)]
    rotations: Vec<RotationFile>,
    #[serde(default)]
    translation_m: Option<[f64; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RotationFile {
    axis: String,
    angle_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointFile {
    name: String,
    #[serde(rename = "type", default)]
    joint_type: JointType,
    #[serde(default)]
    alpha_deg: f64,
    #[serde(default)]
    a_m: f64,
    #[serde(default)]
    d_m: f64,
    #[serde(default)]
    theta_deg: f64,
    min_deg: Option<f64>,
    max_deg: Option<f64>,
    default_deg: Option<f64>,
    min_m: Option<f64>,
    max_m: Option<f64>,
    default_m: Option<f64>,
    body: Option<String>,
    mass_kg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MarkerFile {
    name: String,
    frame: String,
    location_m: [f64; 3],
}

/// Default link mass, kg: small, only so that the bodies are not massless.
pub const DEFAULT_LINK_MASS_KG: f64 = 0.1;
/// Radius of gyration used for every link's inertia, m.
pub const LINK_GYRATION_RADIUS_M: f64 = 0.02;

fn fixed_transform(f: &FixedFile, what: &str, path: &Path) -> Result<Matrix4<f64>, DhError> {
    let invalid = |msg: String| DhError::Invalid { path: path.to_path_buf(), msg };
    let t = f.translation_m.unwrap_or([0.0; 3]);
    if t.iter().any(|v| !v.is_finite()) {
        return Err(invalid(format!("[{what}] translation_m must be finite")));
    }
    let mut m = translation(Vector3::from(t));
    for (k, r) in f.rotations.iter().enumerate() {
        if !r.angle_deg.is_finite() {
            return Err(invalid(format!("[{what}] rotation #{}: angle_deg must be finite", k + 1)));
        }
        let a = r.angle_deg.to_radians();
        m *= match r.axis.to_ascii_lowercase().as_str() {
            "x" => rot_x(a),
            "y" => rot_y(a),
            "z" => rot_z(a),
            other => {
                return Err(invalid(format!("[{what}] rotation #{}: axis '{other}', expected x, y or z", k + 1)));
            }
        };
    }
    Ok(m)
}

impl Chain {
    /// Read a chain file: `.json` as JSON, anything else as TOML.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, DhError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| DhError::Read { path: path.to_path_buf(), source })?;
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) { Self::from_json_str(&text, path) } else { Self::from_toml_str(&text, path) }
    }

    /// Parse TOML chain text; `path` is only used in error messages.
    pub fn from_toml_str(text: &str, path: impl AsRef<Path>) -> Result<Self, DhError> {
        let path = path.as_ref();
        let file: ChainFile = toml::from_str(text).map_err(|e| DhError::Parse {
            path: path.to_path_buf(),
            line: e.span().map_or(0, |s| line_of(text, s.start)),
            msg: e.message().to_string(),
        })?;
        Self::from_file(file, path)
    }

    /// Parse JSON chain text (same keys as the TOML form).
    pub fn from_json_str(text: &str, path: impl AsRef<Path>) -> Result<Self, DhError> {
        let path = path.as_ref();
        let file: ChainFile = serde_json::from_str(text).map_err(|e| DhError::Parse { path: path.to_path_buf(), line: e.line(), msg: e.to_string() })?;
        Self::from_file(file, path)
    }

    fn from_file(f: ChainFile, path: &Path) -> Result<Self, DhError> {
        let invalid = |msg: String| DhError::Invalid { path: path.to_path_buf(), msg };
        if f.joint.is_empty() {
            return Err(invalid("the chain has no [[joint]] rows".into()));
        }
        let base = match &f.base {
            Some(b) => {
                if b.marker.is_some() {
                    return Err(invalid("[base] takes no 'marker' (only [tool] does)".into()));
                }
                fixed_transform(b, "base", path)?
            }
            None => Matrix4::identity(),
        };
        let tool = match &f.tool {
            Some(t) => fixed_transform(t, "tool", path)?,
            None => Matrix4::identity(),
        };
        let tool_marker = f.tool.as_ref().and_then(|t| t.marker.clone()).unwrap_or_else(|| "tool".to_string());
        let mut joints = Vec::with_capacity(f.joint.len());
        for (k, j) in f.joint.into_iter().enumerate() {
            let at = format!("joint #{} '{}'", k + 1, j.name);
            let finite = [j.alpha_deg, j.a_m, j.d_m, j.theta_deg];
            if finite.iter().any(|v| !v.is_finite()) {
                return Err(invalid(format!("{at}: alpha_deg, a_m, d_m and theta_deg must be finite")));
            }
            let (range, default_value) = match j.joint_type {
                JointType::Revolute => {
                    if j.min_m.is_some() || j.max_m.is_some() || j.default_m.is_some() {
                        return Err(invalid(format!("{at}: revolute joints take min_deg/max_deg/default_deg, not *_m")));
                    }
                    let r = [j.min_deg.unwrap_or(-360.0).to_radians(), j.max_deg.unwrap_or(360.0).to_radians()];
                    (r, j.default_deg.unwrap_or(0.0).to_radians())
                }
                JointType::Prismatic => {
                    if j.min_deg.is_some() || j.max_deg.is_some() || j.default_deg.is_some() {
                        return Err(invalid(format!("{at}: prismatic joints take min_m/max_m/default_m, not *_deg")));
                    }
                    ([j.min_m.unwrap_or(-1.0), j.max_m.unwrap_or(1.0)], j.default_m.unwrap_or(0.0))
                }
            };
            if !range[0].is_finite() || !range[1].is_finite() || range[0] > range[1] {
                return Err(invalid(format!("{at}: range min must be <= max and finite")));
            }
            let mass_kg = j.mass_kg.unwrap_or(DEFAULT_LINK_MASS_KG);
            if !(mass_kg > 0.0 && mass_kg.is_finite()) {
                return Err(invalid(format!("{at}: mass_kg must be positive")));
            }
            joints.push(DhJoint {
                body: j.body.unwrap_or_else(|| format!("link{}", k + 1)),
                name: j.name,
                joint_type: j.joint_type,
                alpha_rad: j.alpha_deg.to_radians(),
                a_m: j.a_m,
                d_m: j.d_m,
                theta_rad: j.theta_deg.to_radians(),
                range,
                default_value,
                mass_kg,
            });
        }
        let mut markers = Vec::with_capacity(f.marker.len());
        for m in f.marker {
            let frame = if m.frame == "base" {
                0
            } else {
                match joints.iter().position(|j| j.name == m.frame) {
                    Some(i) => i + 1,
                    None => {
                        return Err(invalid(format!("marker '{}': frame '{}' is neither 'base' nor a joint name", m.name, m.frame)));
                    }
                }
            };
            if m.location_m.iter().any(|v| !v.is_finite()) {
                return Err(invalid(format!("marker '{}': location_m must be finite", m.name)));
            }
            markers.push(ChainMarker { name: m.name, frame, location_m: Vector3::from(m.location_m) });
        }
        let chain = Chain { name: f.name, convention: f.convention, base, tool, tool_marker, joints, markers };
        chain.validate().map_err(invalid)?;
        Ok(chain)
    }

    /// Unique names (joints; bodies and `ground`; markers and the tool marker).
    fn validate(&self) -> Result<(), String> {
        for (i, j) in self.joints.iter().enumerate() {
            if self.joints[..i].iter().any(|k| k.name == j.name) {
                return Err(format!("duplicate joint name '{}'", j.name));
            }
            if j.body == "ground" || self.joints[..i].iter().any(|k| k.body == j.body) {
                return Err(format!("joint '{}': body name '{}' is used twice (or is 'ground')", j.name, j.body));
            }
        }
        for (i, m) in self.markers.iter().enumerate() {
            if m.name == self.tool_marker || self.markers[..i].iter().any(|k| k.name == m.name) {
                return Err(format!("duplicate marker name '{}'", m.name));
            }
        }
        Ok(())
    }

    /// Number of joints (= coordinates).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Coordinate names in chain order.
    pub fn coordinate_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// Link transform `Aᵢ(q)` of joint `i` (0-based) in closed form.
    pub fn link_transform(&self, i: usize, q: f64) -> Matrix4<f64> {
        let j = &self.joints[i];
        let (theta, d) = match j.joint_type {
            JointType::Revolute => (j.theta_rad + q, j.d_m),
            JointType::Prismatic => (j.theta_rad, j.d_m + q),
        };
        match self.convention {
            Convention::Standard => standard_dh(theta, d, j.a_m, j.alpha_rad),
            Convention::Modified => modified_dh(j.alpha_rad, j.a_m, theta, d),
        }
    }

    /// Forward kinematics: `Tᵢ = B · A₁(q₁) ⋯ Aᵢ(qᵢ)` and the tool frame
    /// `Tₙ · E`. `q` in rad (revolute) or m (prismatic).
    pub fn fk(&self, q: &[f64]) -> Result<ChainPose, DhError> {
        if q.len() != self.dof() {
            return Err(DhError::Argument(format!("chain '{}' has {} joints but {} values were given", self.name, self.dof(), q.len())));
        }
        let mut frames = Vec::with_capacity(q.len() + 1);
        frames.push(self.base);
        for (i, &qi) in q.iter().enumerate() {
            let t = frames[i] * self.link_transform(i, qi);
            frames.push(t);
        }
        let tool = frames[q.len()] * self.tool;
        Ok(ChainPose { frames, tool })
    }

    /// Ground position of a chain marker (or the tool marker) by name.
    pub fn marker_position(&self, pose: &ChainPose, name: &str) -> Option<Vector3<f64>> {
        if name == self.tool_marker {
            return Some(pose.tool_position());
        }
        let m = self.markers.iter().find(|m| m.name == name)?;
        let t = pose.frames[m.frame];
        Some(rotation(&t) * m.location_m + position(&t))
    }

    /// Constant offset frames of joint `i` (0-based). With `Q(q)` the
    /// rotation `R_z(q)` (revolute) or translation `T_z(q)` (prismatic):
    ///
    /// * modified: `Aᵢ = [R_x(α) T_x(a) R_z(θ) T_z(d)] · Q(q)`, so
    ///   `parent_f = R_x(α) T_x(a) R_z(θ) T_z(d)`, `child_m = I` (`R_z(θ)`
    ///   and `T_z(d)` commute with `Q`);
    /// * standard: `Aᵢ = Q(q) · K`, `K = R_z(θ) T_z(d) T_x(a) R_x(α)`, so
    ///   `parent_f = I`, `child_m = K⁻¹`.
    ///
    /// For `i = 0` the base transform is prepended to `parent_f`.
    pub fn joint_frames(&self, i: usize) -> JointFrames {
        let j = &self.joints[i];
        let (parent_f, child_m) = match self.convention {
            Convention::Modified => (modified_dh(j.alpha_rad, j.a_m, j.theta_rad, j.d_m), Matrix4::identity()),
            Convention::Standard => {
                let k = standard_dh(j.theta_rad, j.d_m, j.a_m, j.alpha_rad);
                (Matrix4::identity(), rigid_inverse(&k))
            }
        };
        let parent_f = if i == 0 { self.base * parent_f } else { parent_f };
        JointFrames { parent_f, child_m }
    }

    /// Location of a chain marker in the Sinew body it is fixed to: body
    /// `frame` (ground for the base frame, where the base transform is
    /// applied).
    fn marker_in_body(&self, m: &ChainMarker) -> Vector3<f64> {
        if m.frame == 0 { rotation(&self.base) * m.location_m + position(&self.base) } else { m.location_m }
    }

    /// The same chain as a Sinew [`Model`]: body `i` carries DH frame `i`,
    /// one coordinate per joint (named as the joint), the tool marker on the
    /// last body and the chain markers on their frames' bodies.
    pub fn to_model(&self) -> Result<Model, DhError> {
        let mut b = ModelBuilder::new(self.name.clone());
        let z = Unit::new_unchecked(Vector3::z());
        for (i, j) in self.joints.iter().enumerate() {
            let gyr2 = LINK_GYRATION_RADIUS_M * LINK_GYRATION_RADIUS_M;
            let child = b.add_body(Body {
                name: j.body.clone(),
                mass_kg: j.mass_kg,
                mass_center_m: Vector3::zeros(),
                inertia_com: Matrix3::identity() * (j.mass_kg * gyr2),
            })?;
            let fr = self.joint_frames(i);
            let (kind, type_name, motion_type) = match j.joint_type {
                JointType::Revolute => (AxisKind::Rotation, "PinJoint", MotionType::Rotational),
                JointType::Prismatic => (AxisKind::Translation, "CustomJoint", MotionType::Translational),
            };
            b.joints.push(Joint {
                name: j.name.clone(),
                kind: JointKind::Transform(type_name.to_string()),
                parent: BodyIndex(i),
                child,
                x_parent_f: to_isometry(&fr.parent_f),
                x_child_m: to_isometry(&fr.child_m),
                axes: vec![TransformAxis { kind, axis: z, coordinate: Some(CoordIndex(i)), function: Function::Linear { slope: 1.0, intercept: 0.0 } }],
                coordinates: vec![CoordIndex(i)],
            });
            b.coordinates.push(Coordinate {
                name: j.name.clone(),
                motion_type,
                default_value: j.default_value,
                range: j.range,
                clamped: false,
                locked: false,
                joint: i,
            });
        }
        b.markers.push(Marker { name: self.tool_marker.clone(), body: BodyIndex(self.dof()), location_m: position(&self.tool), fixed: false });
        for m in &self.markers {
            b.markers.push(Marker { name: m.name.clone(), body: BodyIndex(m.frame), location_m: self.marker_in_body(m), fixed: false });
        }
        Ok(b.build()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const PLANAR_STD: &str = r#"
name = "planar2"
convention = "standard"
[tool]
marker = "tip"
[[joint]]
name = "q1"
a_m = 0.3
[[joint]]
name = "q2"
a_m = 0.25
"#;

    /// Standard DH of a planar 2R arm: tip = (L1 c1 + L2 c12, L1 s1 + L2 s12, 0).
    #[test]
    fn planar_two_link_standard_matches_closed_form() {
        let c = Chain::from_toml_str(PLANAR_STD, "planar.toml").unwrap();
        for &(q1, q2) in &[(0.0, 0.0), (0.3, -1.1), (2.0, 0.7), (-2.5, 3.0)] {
            let p = c.fk(&[q1, q2]).unwrap().tool_position();
            assert_relative_eq!(p.x, 0.3 * f64::cos(q1) + 0.25 * f64::cos(q1 + q2), epsilon = 1e-15);
            assert_relative_eq!(p.y, 0.3 * f64::sin(q1) + 0.25 * f64::sin(q1 + q2), epsilon = 1e-15);
            assert_relative_eq!(p.z, 0.0, epsilon = 1e-15);
        }
    }

    /// The same planar arm in modified DH: the link lengths move one row
    /// down (`a_{i−1}`) and the tip needs a tool offset `L2` along `x`.
    #[test]
    fn planar_two_link_modified_matches_standard() {
        let std = Chain::from_toml_str(PLANAR_STD, "planar.toml").unwrap();
        let modi = Chain::from_toml_str(
            r#"
name = "planar2m"
convention = "modified"
[tool]
marker = "tip"
translation_m = [0.25, 0.0, 0.0]
[[joint]]
name = "q1"
[[joint]]
name = "q2"
a_m = 0.3
"#,
            "planar_m.toml",
        )
        .unwrap();
        for &(q1, q2) in &[(0.1, 0.2), (1.3, -2.2), (-0.7, 2.9)] {
            let a = std.fk(&[q1, q2]).unwrap().tool;
            let b = modi.fk(&[q1, q2]).unwrap().tool;
            assert_relative_eq!(a, b, epsilon = 1e-15);
        }
    }

    /// Closed-form link matrices equal the products of elementary transforms.
    #[test]
    fn closed_form_link_matrices_equal_elementary_products() {
        let (th, d, a, al) = (0.7, 0.12, -0.3, -1.2);
        let std = rot_z(th) * translation(Vector3::new(0.0, 0.0, d)) * translation(Vector3::new(a, 0.0, 0.0)) * rot_x(al);
        assert_relative_eq!(standard_dh(th, d, a, al), std, epsilon = 1e-15);
        let modi = rot_x(al) * translation(Vector3::new(a, 0.0, 0.0)) * rot_z(th) * translation(Vector3::new(0.0, 0.0, d));
        assert_relative_eq!(modified_dh(al, a, th, d), modi, epsilon = 1e-15);
        assert_relative_eq!(rigid_inverse(&std) * std, Matrix4::identity(), epsilon = 1e-15);
    }

    /// Sinew's own FK on the converted model reproduces the DH frames for
    /// both conventions, revolute and prismatic joints, base and tool.
    #[test]
    fn sinew_model_fk_equals_dh_fk() {
        let text = r#"
name = "mixed"
convention = "CONV"
[base]
rotations = [{ axis = "x", angle_deg = 30.0 }, { axis = "y", angle_deg = -90.0 }]
translation_m = [0.1, -0.2, 0.3]
[tool]
marker = "tip"
rotations = [{ axis = "z", angle_deg = 15.0 }]
translation_m = [0.05, 0.01, 0.2]
[[joint]]
name = "a"
alpha_deg = -90.0
a_m = 0.1
d_m = 0.2
theta_deg = 20.0
[[joint]]
name = "b"
type = "prismatic"
alpha_deg = 45.0
a_m = 0.05
d_m = 0.1
theta_deg = -30.0
[[joint]]
name = "c"
alpha_deg = 90.0
a_m = 0.3
theta_deg = 90.0
[[marker]]
name = "mid"
frame = "b"
location_m = [0.01, 0.02, 0.03]
[[marker]]
name = "fixed"
frame = "base"
location_m = [0.0, 0.0, 0.1]
"#;
        for conv in ["standard", "modified"] {
            let chain = Chain::from_toml_str(&text.replace("CONV", conv), "mixed.toml").unwrap();
            let model = chain.to_model().unwrap();
            let mut ws = sinew_model::Workspace::new(&model);
            let mut markers = Vec::new();
            for q in [[0.0, 0.0, 0.0], [0.4, 0.15, -1.3], [-2.0, -0.3, 2.5]] {
                let pose = chain.fk(&q).unwrap();
                ws.forward_kinematics(&model, &q).unwrap();
                for i in 1..=3 {
                    let iso = ws.x_gb[i].to_homogeneous();
                    assert_relative_eq!(iso, pose.frames[i], epsilon = 1e-14);
                }
                ws.marker_positions(&model, &mut markers);
                for (m, p) in model.markers().iter().zip(&markers) {
                    let want = chain.marker_position(&pose, &m.name).unwrap();
                    assert_relative_eq!(*p, want, epsilon = 1e-14);
                }
            }
        }
    }

    #[test]
    fn bad_chain_files_give_clear_errors() {
        let e = Chain::from_toml_str("name = \"x\"\nconvention = \"sideways\"\n[[joint]]\nname=\"a\"\n", "c.toml").unwrap_err().to_string();
        assert!(e.starts_with("c.toml:2:"), "{e}");
        let e = Chain::from_toml_str("name = \"x\"\nconvention = \"standard\"\n[[joint]]\nname=\"a\"\nmin_m = 0.1\n", "c.toml").unwrap_err().to_string();
        assert!(e.contains("joint #1 'a'") && e.contains("min_deg"), "{e}");
        let e = Chain::from_toml_str(
            "name = \"x\"\nconvention = \"standard\"\n[[joint]]\nname=\"a\"\n[[marker]]\nname=\"m\"\nframe=\"zz\"\nlocation_m=[0,0,0]\n",
            "c.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("frame 'zz'"), "{e}");
        let e = Chain::from_toml_str("name = \"x\"\nconvention = \"standard\"\njoint = []\n", "c.toml").unwrap_err().to_string();
        assert!(e.contains("no [[joint]]"), "{e}");
        let c = Chain::from_toml_str(PLANAR_STD, "p.toml").unwrap();
        assert!(c.fk(&[0.0]).is_err());
    }
}
