//! The kinematic state of one worker: everything IK, ID and SO evaluate of a
//! model at a frame, allocated once per worker and reused every frame
//! (Pinocchio's `Data`, Carpentier et al. 2019, "The Pinocchio C++ library").
//!
//! Two levels, each filled by its own sweep over the joints from the root
//! outwards, which a solver runs only when it needs that level:
//!
//! * positions ([`Kinematics::update_positions`], [`crate::fk`]): the pose
//!   of every body as a quaternion isometry `X_GB`, the joints' `M` origins
//!   and motion-subspace columns. IK's residuals and Jacobians, the muscle
//!   paths and moment arms, and the passive elements read these;
//! * motion ([`Kinematics::update_motion`], [`crate::velocity`]): rotation,
//!   position, angular and linear velocity and acceleration of every body
//!   for `(q, q̇, q̈)`, as the recursive Newton–Euler inverse dynamics reads
//!   them (Featherstone 2008, *Rigid Body Dynamics Algorithms*, §5.3).
//!
//! Static optimisation needs both at every frame. The motion sweep keeps
//! rotation matrices, the positions sweep quaternions, each as the
//! algorithms reading it were matched against OpenSim; taking the paths'
//! poses from the motion sweep instead would change their last bits.

use crate::fk::Workspace;
use crate::velocity::MotionWorkspace;
use crate::{Model, ModelError};

/// Per-worker kinematic state (module docs).
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// Positions level: body poses and motion-subspace columns at the `q`
    /// of the last [`Kinematics::update_positions`].
    pub poses: Workspace,
    /// Motion level: body velocities and accelerations at the state of the
    /// last [`Kinematics::update_motion`].
    pub motion: MotionWorkspace,
}

impl Kinematics {
    /// Allocate both levels for `model`.
    pub fn new(model: &Model) -> Self {
        Self { poses: Workspace::new(model), motion: MotionWorkspace::new(model) }
    }

    /// Evaluate the positions level at `q` (rad, m; every coordinate).
    pub fn update_positions(&mut self, model: &Model, q: &[f64]) -> Result<(), ModelError> {
        self.poses.forward_kinematics(model, q)
    }

    /// Evaluate the motion level at `(q, q̇, q̈)` (rad, m and their rates).
    pub fn update_motion(&mut self, model: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(), ModelError> {
        self.motion.update(model, q, qd, qdd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Body, Coordinate, Joint, JointKind, ModelBuilder, MotionType, TransformAxis};
    use nalgebra::{Isometry3, Matrix3, Vector3};

    /// A double pendulum about z: both levels give the same body origins,
    /// and the motion level the closed-form velocity of the distal origin,
    /// `v = ω₁ × r₁ + (ω₁ + ω₂) × r₂` in the plane.
    #[test]
    fn both_levels_describe_the_same_pose_and_motion() {
        let mut b = ModelBuilder::new("double pendulum");
        for name in ["upper", "lower"] {
            b.add_body(Body { name: name.into(), mass_kg: 1.0, mass_center_m: Vector3::new(0.0, -0.5, 0.0), inertia_com: Matrix3::identity() * 0.01 }).unwrap();
        }
        for (k, (parent, child, y)) in [(0usize, 1usize, 0.0), (1, 2, -1.0)].into_iter().enumerate() {
            b.coordinates.push(Coordinate {
                name: format!("q{k}"),
                motion_type: MotionType::Rotational,
                default_value: 0.0,
                range: [-3.0, 3.0],
                clamped: false,
                locked: false,
                joint: k,
            });
            b.joints.push(Joint {
                name: format!("pin{k}"),
                kind: JointKind::Transform("PinJoint".into()),
                parent: crate::BodyIndex(parent),
                child: crate::BodyIndex(child),
                x_parent_f: Isometry3::translation(0.0, y, 0.0),
                x_child_m: Isometry3::identity(),
                axes: vec![TransformAxis {
                    kind: crate::AxisKind::Rotation,
                    axis: Vector3::z_axis(),
                    coordinate: Some(crate::CoordIndex(k)),
                    function: crate::Function::Linear { slope: 1.0, intercept: 0.0 },
                }],
                coordinates: vec![crate::CoordIndex(k)],
            });
        }
        let m = b.build().unwrap();
        let mut kin = Kinematics::new(&m);
        let (q, qd) = ([0.3, -0.8], [1.5, 0.4]);
        kin.update_positions(&m, &q).unwrap();
        kin.update_motion(&m, &q, &qd, &[0.0, 0.0]).unwrap();
        let lower = crate::BodyIndex(2);
        let p_poses = kin.poses.x_gb[lower].translation.vector;
        let p_motion = kin.motion.pos[lower];
        assert!((p_poses - p_motion).norm() < 1e-15, "{p_poses} vs {p_motion}");
        // Origin of the lower body: r₁ = (sin q₁, −cos q₁, 0) from the hinge.
        let expected = Vector3::new(q[0].sin(), -q[0].cos(), 0.0);
        assert!((p_poses - expected).norm() < 1e-15);
        // Its velocity ω₁ × r₁ (the lower body's origin is its hinge).
        let v = Vector3::new(0.0, 0.0, qd[0]).cross(&expected);
        assert!((kin.motion.v[lower] - v).norm() < 1e-14, "{} vs {v}", kin.motion.v[lower]);
        assert!((kin.motion.w[lower] - Vector3::new(0.0, 0.0, qd[0] + qd[1])).norm() < 1e-15);
    }
}
