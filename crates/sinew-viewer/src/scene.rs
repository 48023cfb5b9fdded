//! What one trial's 3D view shows, as plain data: every array is per frame
//! of the scene's time axis, positions in ground (m, OpenSim's Y-up frame).

use nalgebra::{Isometry3, Vector3};

/// One trial in 3D over time, with the curves shown beside it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scene {
    /// Identifier used in links (`#view=<id>&t=<s>`); letters, digits, `_`, `-`.
    pub id: String,
    pub title: String,
    /// The frames' times, s, ascending.
    pub times_s: Vec<f64>,
    pub bodies: Vec<BodyTrack>,
    pub marker_sets: Vec<PointTrack>,
    /// Draw a line from each marker of `marker_sets[0]` to the marker of the
    /// same name in `marker_sets[1]` (the marker error).
    pub marker_error_lines: bool,
    pub muscles: Vec<MuscleTrack>,
    pub forces: Vec<ForceTrack>,
    /// Force arrow length per newton, m/N (e.g. 1 m per body weight).
    pub force_scale_m_per_n: f64,
    pub curves: Vec<CurvePanel>,
    /// What could not be shown and why (e.g. a muscle whose path could not
    /// be built), listed under the view.
    pub notes: Vec<String>,
}

/// A body's pose per frame and the shapes fixed to it.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyTrack {
    pub name: String,
    /// Pose of the body frame in ground, per frame (empty: ground, fixed).
    pub poses: Vec<Isometry3<f64>>,
    pub shapes: Vec<Shape>,
}

/// Display geometry in its body's frame, m.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A triangle mesh (already placed and scaled in the body frame).
    Mesh {
        positions: Vec<[f32; 3]>,
        triangles: Vec<[u32; 3]>,
        color: [f32; 3],
    },
    Sphere {
        centre: Vector3<f64>,
        radius: f64,
        color: [f32; 3],
    },
    /// A round bar from `a` to `b`.
    Cylinder {
        a: Vector3<f64>,
        b: Vector3<f64>,
        radius: f64,
        color: [f32; 3],
    },
}

/// Named points per frame (markers); NaN where a point is missing.
#[derive(Debug, Clone, PartialEq)]
pub struct PointTrack {
    pub label: String,
    pub names: Vec<String>,
    /// `[frame][point]`, m.
    pub positions: Vec<Vec<Vector3<f64>>>,
    pub color: [f32; 3],
    pub radius_m: f64,
}

/// A muscle's path per frame and its activation.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleTrack {
    pub name: String,
    /// `[frame]` → the path's points in ground, m (count may change with
    /// conditional points and wrapping).
    pub paths: Vec<Vec<Vector3<f64>>>,
    /// Activation per frame, 0–1 (NaN: unknown, drawn grey).
    pub activation: Vec<f64>,
}

/// A force applied at a point per frame (a ground reaction at its centre of
/// pressure); NaN where it is not applied.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceTrack {
    pub name: String,
    pub force_n: Vec<Vector3<f64>>,
    pub point_m: Vec<Vector3<f64>>,
}

/// One chart beside the view: series against the scene's time axis.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePanel {
    pub title: String,
    pub unit: String,
    /// (label, value per frame; NaN = gap).
    pub series: Vec<(String, Vec<f64>)>,
}
