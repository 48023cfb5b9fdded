//! A [`Scene`] from a model and a trial's results: body poses by forward
//! kinematics at every frame of the coordinates, model markers, muscle paths
//! as `sinew-muscle` computes them (via, conditional and moving points,
//! wrapping: the tangent points OpenSim's `GeometryPath` inserts; a wrap's
//! arc is drawn as the straight line between its tangent points), and the
//! other inputs (experimental markers, activations, forces, curves)
//! resampled linearly onto the coordinates' time axis.
//!
//! Without meshes a body is drawn as its skeleton from the model's joint
//! frames: a sphere at each joint centre (the origin of the joint's frame in
//! the child), a bar from the body's own joint centre to each child joint's
//! centre, and for a body without children a bar towards its mass centre
//! (to twice its offset: the segment's far end for a uniform rod).

use nalgebra::Vector3;
use sinew_model::{Model, Workspace};
use sinew_muscle::path::{MusclePath, PathWorkspace};

use crate::ViewerError;
use crate::scene::{BodyTrack, CurvePanel, ForceTrack, MuscleTrack, PointTrack, Scene, Shape};
use sinew_model::BodyIndex;

/// A mesh fixed to a body: vertices already in the body frame (the mesh's
/// offset frame and scale factors applied), m.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMesh {
    pub body: BodyIndex,
    pub positions: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// Columns over time: `rows[frame][column]`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    pub times_s: Vec<f64>,
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

/// Marker positions over time (m, ground; NaN = gap).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MarkerFrames {
    pub times_s: Vec<f64>,
    pub names: Vec<String>,
    pub positions_m: Vec<Vec<Vector3<f64>>>,
}

/// A force and its point of application over time (ground frame).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ForceFrames {
    pub name: String,
    pub times_s: Vec<f64>,
    pub force_n: Vec<Vector3<f64>>,
    pub point_m: Vec<Vector3<f64>>,
}

/// A chart to put beside the view.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CurveInput {
    pub title: String,
    pub unit: String,
    pub table: Table,
}

/// Everything a trial's view is made of.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Capture {
    pub id: String,
    pub title: String,
    /// Frames of the view, s.
    pub times_s: Vec<f64>,
    /// `[frame][coordinate]`, every model coordinate in model order, rad/m.
    pub q: Vec<Vec<f64>>,
    /// Meshes found for the model's bodies; bodies without one are drawn
    /// as their skeleton.
    pub meshes: Vec<BodyMesh>,
    pub experimental_markers: Option<MarkerFrames>,
    /// Muscle activations by muscle name (e.g. static optimisation's).
    pub activations: Option<Table>,
    pub forces: Vec<ForceFrames>,
    pub curves: Vec<CurveInput>,
}

const BONE: [f32; 3] = [0.90, 0.87, 0.78];
const JOINT: [f32; 3] = [0.55, 0.62, 0.72];

/// Linear interpolation of `y(t)` at `x`, NaN outside `[t₀, tₙ]` by more
/// than half a sample (no extrapolation beyond the data).
fn sample(t: &[f64], y: impl Fn(usize) -> f64, x: f64) -> f64 {
    let n = t.len();
    if n == 0 {
        return f64::NAN;
    }
    if n == 1 {
        return y(0);
    }
    let half = 0.5 * (t[1] - t[0]).abs().max((t[n - 1] - t[n - 2]).abs());
    if x < t[0] - half || x > t[n - 1] + half {
        return f64::NAN;
    }
    let i = t.partition_point(|v| *v <= x).clamp(1, n - 1);
    let (t0, t1) = (t[i - 1], t[i]);
    let a = if t1 > t0 { ((x - t0) / (t1 - t0)).clamp(0.0, 1.0) } else { 0.0 };
    let (y0, y1) = (y(i - 1), y(i));
    if a == 0.0 {
        y0
    } else if a == 1.0 {
        y1
    } else {
        y0 + a * (y1 - y0)
    }
}

fn resample_table(tb: &Table, times: &[f64], col: usize) -> Vec<f64> {
    times.iter().map(|&x| sample(&tb.times_s, |i| tb.rows[i].get(col).copied().unwrap_or(f64::NAN), x)).collect()
}

fn resample_vec(t: &[f64], v: &[Vector3<f64>], x: f64) -> Vector3<f64> {
    Vector3::new(sample(t, |i| v[i].x, x), sample(t, |i| v[i].y, x), sample(t, |i| v[i].z, x))
}

/// The skeleton shapes of each body (see the module docs). A child joint's
/// centre is placed in its parent where it lies at the model's default pose
/// (joints with coordinate-driven translations, such as a knee whose centre
/// slides with flexion, move it slightly in other poses).
pub fn skeleton_shapes(model: &Model) -> Result<Vec<Vec<Shape>>, ViewerError> {
    let mut kin = Workspace::new(model);
    kin.forward_kinematics(model, &model.default_q())?;
    let nb = model.bodies().len();
    let mut shapes: Vec<Vec<Shape>> = vec![Vec::new(); nb];
    let own_centre = |b: BodyIndex| model.parent_joint(b).map(|j| model.joints()[j].x_child_m.translation.vector).unwrap_or_else(Vector3::zeros);
    // Bars thicken with the segment's mass (1.3 cm at 1 kg, 3.5 cm for a
    // 35 kg trunk).
    let bar = |b: BodyIndex| (0.0125 + 0.00065 * model.bodies()[b].mass_kg).clamp(0.008, 0.04);
    let mut has_child = vec![false; nb];
    for (k, j) in model.joints().iter().enumerate() {
        let c = j.x_child_m.translation.vector;
        shapes[j.child].push(Shape::Sphere { centre: c, radius: 0.022, color: JOINT });
        if model.parent_joint(j.parent).is_some() {
            has_child[j.parent] = true;
            let a = own_centre(j.parent);
            let b = kin.x_gb[j.parent].inverse_transform_point(&nalgebra::Point3::from(kin.o_m[k])).coords;
            if (b - a).norm() > 1e-3 {
                shapes[j.parent].push(Shape::Cylinder { a, b, radius: bar(j.parent), color: BONE });
            }
        }
    }
    for b in 0..nb {
        if has_child[b] || model.parent_joint(BodyIndex(b)).is_none() {
            continue;
        }
        let a = own_centre(BodyIndex(b));
        let com = model.bodies()[b].mass_center_m;
        let markers: Vec<Vector3<f64>> = model.markers().iter().filter(|m| m.body == BodyIndex(b)).map(|m| m.location_m).collect();
        let end = if (com - a).norm() > 0.02 {
            Some(a + 2.0 * (com - a))
        } else if !markers.is_empty() {
            Some(markers.iter().sum::<Vector3<f64>>() / markers.len() as f64)
        } else {
            None
        };
        if let Some(e) = end.filter(|e| (e - a).norm() > 1e-3) {
            shapes[b].push(Shape::Cylinder { a, b: e, radius: bar(BodyIndex(b)), color: BONE });
        }
    }
    Ok(shapes)
}

/// Build the scene of one trial.
pub fn capture(model: &Model, c: &Capture) -> Result<Scene, ViewerError> {
    let n = c.times_s.len();
    if c.q.len() != n {
        return Err(ViewerError::Input { what: c.id.clone(), msg: format!("{} coordinate rows for {n} times", c.q.len()) });
    }
    if let Some(k) = c.q.iter().position(|r| r.len() != model.nq()) {
        return Err(ViewerError::Input {
            what: c.id.clone(),
            msg: format!("coordinate row {k} has {} values; the model has {} coordinates", c.q[k].len(), model.nq()),
        });
    }
    if c.times_s.windows(2).any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater)) {
        return Err(ViewerError::Input { what: c.id.clone(), msg: "times must be finite and strictly increasing".into() });
    }
    let mut notes = Vec::new();
    // Bodies and their shapes.
    let skeleton = skeleton_shapes(model)?;
    let mut bodies: Vec<BodyTrack> =
        model.bodies().iter().map(|body| BodyTrack { name: body.name.clone(), poses: Vec::with_capacity(n), shapes: Vec::new() }).collect();
    for (b, track) in bodies.iter_mut().enumerate() {
        let meshes: Vec<&BodyMesh> = c.meshes.iter().filter(|m| m.body == BodyIndex(b)).collect();
        if meshes.is_empty() {
            track.shapes = skeleton[b].clone();
        } else {
            track.shapes = meshes.iter().map(|m| Shape::Mesh { positions: m.positions.clone(), triangles: m.triangles.clone(), color: BONE }).collect();
        }
    }
    // Muscles.
    let mut paths = Vec::new();
    for f in model.forces().iter().filter(|f| f.path.len() >= 2) {
        match MusclePath::new(model, f) {
            Ok(p) => paths.push(p),
            Err(e) => notes.push(format!("muscle {} not drawn: {e}", f.name)),
        }
    }
    let act_col: Vec<Option<usize>> = paths.iter().map(|p| c.activations.as_ref().and_then(|a| a.names.iter().position(|n| n == p.name()))).collect();
    let mut muscles: Vec<MuscleTrack> = paths
        .iter()
        .zip(&act_col)
        .map(|(p, col)| MuscleTrack {
            name: p.name().to_string(),
            paths: Vec::with_capacity(n),
            activation: match (col, &c.activations) {
                (Some(j), Some(a)) => resample_table(a, &c.times_s, *j),
                _ => vec![f64::NAN; n],
            },
        })
        .collect();
    // Model markers.
    let mut model_markers = PointTrack {
        label: "model markers".into(),
        names: model.markers().iter().map(|m| m.name.clone()).collect(),
        positions: Vec::with_capacity(n),
        color: [0.95, 0.35, 0.65],
        radius_m: 0.011,
    };
    let mut kin = Workspace::new(model);
    let mut pw = PathWorkspace::new();
    let mut marker_buf = Vec::new();
    for q in &c.q {
        kin.forward_kinematics(model, q)?;
        for (b, track) in bodies.iter_mut().enumerate() {
            track.poses.push(kin.x_gb[b]);
        }
        for (p, m) in paths.iter().zip(muscles.iter_mut()) {
            p.update(&kin, &mut pw);
            m.paths.push(p.current_path_positions(&pw).into_iter().map(|(x, _)| x).collect());
        }
        kin.marker_positions(model, &mut marker_buf);
        model_markers.positions.push(marker_buf.clone());
    }
    let mut marker_sets = Vec::new();
    let mut marker_error_lines = false;
    if let Some(em) = &c.experimental_markers {
        // Only the markers the model has, in the model's order, so the
        // error lines pair by index.
        let idx: Vec<Option<usize>> = model.markers().iter().map(|m| em.names.iter().position(|n| n == &m.name)).collect();
        // Each marker's track, gathered once.
        let tracks: Vec<Option<Vec<Vector3<f64>>>> = idx.iter().map(|k| k.map(|k| em.positions_m.iter().map(|r| r[k]).collect())).collect();
        let positions = c
            .times_s
            .iter()
            .map(|&x| tracks.iter().map(|tr| tr.as_ref().map(|tr| resample_vec(&em.times_s, tr, x)).unwrap_or(Vector3::repeat(f64::NAN))).collect())
            .collect();
        marker_sets.push(PointTrack {
            label: "experimental markers".into(),
            names: model_markers.names.clone(),
            positions,
            color: [0.2, 0.55, 1.0],
            radius_m: 0.014,
        });
        marker_error_lines = true;
    }
    marker_sets.push(model_markers);
    let forces = c
        .forces
        .iter()
        .map(|f| ForceTrack {
            name: f.name.clone(),
            force_n: c.times_s.iter().map(|&x| resample_vec(&f.times_s, &f.force_n, x)).collect(),
            point_m: c.times_s.iter().map(|&x| resample_vec(&f.times_s, &f.point_m, x)).collect(),
        })
        .collect();
    let curves = c
        .curves
        .iter()
        .map(|ci| CurvePanel {
            title: ci.title.clone(),
            unit: ci.unit.clone(),
            series: ci.table.names.iter().enumerate().map(|(j, name)| (name.clone(), resample_table(&ci.table, &c.times_s, j))).collect(),
        })
        .collect();
    let weight_n = model.total_mass_kg() * model.gravity().norm().max(1e-9);
    // Ground is fixed: no poses needed.
    if let Some(g) = bodies.first_mut()
        && model.parent_joint(BodyIndex::GROUND).is_none()
    {
        g.poses.clear();
    }
    Ok(Scene {
        id: c.id.clone(),
        title: c.title.clone(),
        times_s: c.times_s.clone(),
        bodies,
        marker_sets,
        marker_error_lines,
        muscles,
        forces,
        force_scale_m_per_n: if weight_n > 1.0 { 0.8 / weight_n } else { 1e-3 },
        curves,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_interpolates_and_does_not_extrapolate() {
        let t = [0.0, 1.0, 2.0];
        let y = [0.0, 10.0, 30.0];
        assert_eq!(sample(&t, |i| y[i], 0.25), 2.5);
        assert_eq!(sample(&t, |i| y[i], 1.5), 20.0);
        assert_eq!(sample(&t, |i| y[i], 2.4), 30.0, "within half a sample: the end value");
        assert!(sample(&t, |i| y[i], 2.6).is_nan());
        assert!(sample(&t, |i| y[i], -0.6).is_nan());
    }
}
