//! Forward kinematics: poses of all bodies from the coordinates.
//!
//! For joint `j` with parent body `P` and child body `B`:
//!
//! ```text
//! X_GB = X_GP · X_PF · X_FM(q) · X_BM⁻¹
//! X_FM(q) = ( R₁(f₁) R₂(f₂) R₃(f₃),  Σₖ aₖ fₖ )
//! ```
//!
//! where `Rᵢ(fᵢ)` rotates about axis `aᵢ` (expressed in the frame left by
//! the previous rotations, i.e. body-fixed, as OpenSim's `CustomJoint` /
//! Simbody's function-based mobiliser) and the translations are along axes
//! fixed in `F`. The same sweep records each joint's motion-subspace
//! columns in ground, `(ωₖ, vₖ)` per coordinate `k`: the angular velocity of
//! `M` and the velocity of `M`'s origin per unit `q̇ₖ`, which the Jacobians
//! use (Featherstone 2008, §4.4; Sherman et al. 2011 for the mobiliser).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::model::BodyIndex;
use crate::model::{AxisKind, CoordIndex, JointKind, Model};
use crate::{ModelError, scapulothoracic};

/// One motion-subspace column of a joint in ground: angular velocity `w`
/// (rad/s) and velocity `v` of the joint's `M` origin (m/s) per unit rate of
/// coordinate `coord`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointColumn {
    pub coord: CoordIndex,
    pub w: Vector3<f64>,
    pub v: Vector3<f64>,
}

/// Per-worker kinematic state, allocated once per model and reused every
/// frame (Pinocchio's `Data`).
#[derive(Debug, Clone)]
pub struct Workspace {
    /// The coordinates last evaluated (rad, m).
    pub q: Vec<f64>,
    /// Pose of every body in ground.
    pub x_gb: Vec<Isometry3<f64>>,
    /// Origin of each joint's `M` frame in ground, m.
    pub o_m: Vec<Vector3<f64>>,
    /// Motion-subspace columns of each joint, in ground.
    pub columns: Vec<Vec<JointColumn>>,
}

impl Workspace {
    pub fn new(model: &Model) -> Self {
        Self {
            q: vec![0.0; model.nq()],
            x_gb: vec![Isometry3::identity(); model.bodies.len()],
            o_m: vec![Vector3::zeros(); model.joints.len()],
            columns: model.joints.iter().map(|j| Vec::with_capacity(j.axes.len().max(j.coordinates.len()))).collect(),
        }
    }

    /// Evaluate all body poses at `q` (rad, m; every coordinate including
    /// dependent ones, which are used as given).
    pub fn forward_kinematics(&mut self, model: &Model, q: &[f64]) -> Result<(), ModelError> {
        if q.len() != model.nq() {
            return Err(ModelError::WrongQLength { expected: model.nq(), got: q.len() });
        }
        self.q.copy_from_slice(q);
        self.x_gb[0] = Isometry3::identity();
        for (ji, joint) in model.joints.iter().enumerate() {
            let x_gp = self.x_gb[joint.parent];
            let x_gf = x_gp * joint.x_parent_f;
            let cols = &mut self.columns[ji];
            cols.clear();
            let x_fm = match &joint.kind {
                JointKind::Transform(_) => {
                    let mut rot = UnitQuaternion::identity();
                    let mut trans = Vector3::zeros();
                    for axis in &joint.axes {
                        let x = axis.coordinate.map_or(0.0, |c| q[c]);
                        let (f, df, _) = axis.function.eval3(x);
                        if axis.coordinate.is_none() && f == 0.0 {
                            continue; // a constant identity (kept for its position)
                        }
                        match axis.kind {
                            AxisKind::Rotation => {
                                if let Some(c) = axis.coordinate
                                    && df != 0.0
                                {
                                    let w = x_gf.rotation * (rot * axis.axis.into_inner()) * df;
                                    push_col(cols, c, w, Vector3::zeros());
                                }
                                rot *= UnitQuaternion::from_axis_angle(&axis.axis, f);
                            }
                            AxisKind::Translation => {
                                trans += axis.axis.into_inner() * f;
                                if let Some(c) = axis.coordinate
                                    && df != 0.0
                                {
                                    let v = x_gf.rotation * axis.axis.into_inner() * df;
                                    push_col(cols, c, Vector3::zeros(), v);
                                }
                            }
                        }
                    }
                    Isometry3::from_parts(Translation3::from(trans), rot)
                }
                JointKind::Scapulothoracic(p) => {
                    let qs = [q[joint.coordinates[0]], q[joint.coordinates[1]], q[joint.coordinates[2]], q[joint.coordinates[3]]];
                    let (x_fm, sub) = scapulothoracic::x_fm(p, qs);
                    for (k, (w, v)) in sub.iter().enumerate() {
                        push_col(cols, joint.coordinates[k], x_gf.rotation * w, x_gf.rotation * v);
                    }
                    x_fm
                }
            };
            let x_gm = x_gf * x_fm;
            self.o_m[ji] = x_gm.translation.vector;
            self.x_gb[joint.child] = x_gm * model.x_m_child[ji];
        }
        Ok(())
    }

    /// Ground position of a point fixed in `body` at `local_m` (body frame).
    pub fn point_in_ground(&self, body: BodyIndex, local_m: &Vector3<f64>) -> Vector3<f64> {
        self.x_gb[body].transform_vector(local_m) + self.x_gb[body].translation.vector
    }

    /// Ground positions of all markers, in model order.
    pub fn marker_positions(&self, model: &Model, out: &mut Vec<Vector3<f64>>) {
        out.clear();
        out.extend(model.markers.iter().map(|m| self.point_in_ground(m.body, &m.location_m)));
    }
}

fn push_col(cols: &mut Vec<JointColumn>, coord: CoordIndex, w: Vector3<f64>, v: Vector3<f64>) {
    if let Some(c) = cols.iter_mut().find(|c| c.coord == coord) {
        c.w += w;
        c.v += v;
    } else {
        cols.push(JointColumn { coord, w, v });
    }
}
