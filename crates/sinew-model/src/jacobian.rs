//! Analytic point Jacobians.
//!
//! For a point `p` (ground) fixed in body `b`, column `k` of
//! `J = ∂p/∂q` is the sum over the joints supporting `b` of
//!
//! ```text
//! ωₖ × (p − o_M) + vₖ
//! ```
//!
//! with the joint's motion-subspace column `(ωₖ, vₖ)` and `M`-origin `o_M`
//! from [`Workspace::forward_kinematics`] (Featherstone 2008, §8.1).
//! Coupled coordinates are folded into their independent coordinates by the
//! chain rule with [`fold_couplers`].

use nalgebra::{Matrix3xX, Vector3};

use crate::fk::Workspace;
use crate::model::BodyIndex;
use crate::model::Model;

/// Write `∂p/∂q` (3 × nq, m/rad or m/m) into `jac` for a point fixed in
/// `body` whose current ground position is `p`. The workspace must hold the
/// kinematics of the current `q`.
pub fn point_jacobian(model: &Model, ws: &Workspace, body: BodyIndex, p: &Vector3<f64>, jac: &mut Matrix3xX<f64>) {
    jac.fill(0.0);
    add_point_jacobian(model, ws, body, p, 1.0, jac);
}

/// `jac += scale · ∂p/∂q`, the accumulating form of [`point_jacobian`].
pub fn add_point_jacobian(model: &Model, ws: &Workspace, body: BodyIndex, p: &Vector3<f64>, scale: f64, jac: &mut Matrix3xX<f64>) {
    for &ji in &model.support[body] {
        let r = p - ws.o_m[ji];
        for col in &ws.columns[ji] {
            let d = (col.w.cross(&r) + col.v) * scale;
            let mut c = jac.column_mut(col.coord.0);
            c += d;
        }
    }
}

/// Apply the chain rule of the model's coupler constraints to a Jacobian
/// with respect to all coordinates: each dependent column is added to its
/// independent column times `scale · f'(q_indep)` and then zeroed. Couplers
/// are folded last-first so chains resolve.
pub fn fold_couplers(model: &Model, q: &[f64], jac: &mut Matrix3xX<f64>) {
    for c in model.couplers.iter().rev() {
        let g = c.scale_factor * c.function.deriv(q[c.independent]);
        let dep = jac.column(c.dependent.0).into_owned();
        let mut ind = jac.column_mut(c.independent.0);
        ind += dep * g;
        jac.column_mut(c.dependent.0).fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::function::CubicSpline;
    use crate::model::*;
    use crate::{Function, ModelBuilder};
    use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

    /// Two pin joints and a translation driven by a spline of the first
    /// coordinate, with the second pin coupled to the first.
    fn coupled_model() -> Model {
        let mut b = ModelBuilder::new("coupled");
        let body = |n: &str| Body { name: n.into(), mass_kg: 1.0, mass_center_m: Vector3::zeros(), inertia_com: Matrix3::identity() };
        let a = b.add_body(body("a")).unwrap();
        let c = b.add_body(body("c")).unwrap();
        let spline = Function::Cubic(CubicSpline::simm(vec![-2.0, -1.0, 0.0, 1.0, 2.0], vec![0.0, 0.02, 0.05, 0.03, -0.01]).unwrap());
        let lin = Function::Linear { slope: 1.0, intercept: 0.0 };
        b.joints.push(Joint {
            name: "j1".into(),
            kind: JointKind::Transform("CustomJoint".into()),
            parent: BodyIndex::GROUND,
            child: a,
            x_parent_f: Isometry3::translation(0.1, 0.2, 0.0),
            x_child_m: Isometry3::identity(),
            axes: vec![
                TransformAxis {
                    kind: AxisKind::Rotation,
                    axis: Unit::new_normalize(Vector3::new(0.0, 0.3, 1.0)),
                    coordinate: Some(CoordIndex(0)),
                    function: lin.clone(),
                },
                TransformAxis { kind: AxisKind::Translation, axis: Vector3::x_axis(), coordinate: Some(CoordIndex(0)), function: spline },
            ],
            coordinates: vec![CoordIndex(0)],
        });
        b.joints.push(Joint {
            name: "j2".into(),
            kind: JointKind::Transform("PinJoint".into()),
            parent: a,
            child: c,
            x_parent_f: Isometry3::translation(0.0, -0.4, 0.05),
            x_child_m: Isometry3::translation(0.0, 0.1, 0.0),
            axes: vec![TransformAxis { kind: AxisKind::Rotation, axis: Vector3::z_axis(), coordinate: Some(CoordIndex(1)), function: lin }],
            coordinates: vec![CoordIndex(1)],
        });
        let coord = |n: &str, j| Coordinate {
            name: n.into(),
            motion_type: MotionType::Rotational,
            default_value: 0.0,
            range: [-2.0, 2.0],
            clamped: false,
            locked: false,
            joint: j,
        };
        b.coordinates = vec![coord("q1", 0), coord("q2", 1)];
        b.couplers.push(CouplerConstraint {
            name: "rhythm".into(),
            dependent: CoordIndex(1),
            independent: CoordIndex(0),
            function: Function::Polynomial(vec![0.3, -0.5, 0.1]),
            scale_factor: 1.5,
        });
        b.build().unwrap()
    }

    #[test]
    fn folded_jacobian_matches_finite_differences_through_the_coupler() {
        let m = coupled_model();
        let local = Vector3::new(0.02, -0.3, 0.01);
        let pos = |q1: f64| {
            let mut q = vec![q1, 0.0];
            m.apply_couplers(&mut q);
            let mut ws = Workspace::new(&m);
            ws.forward_kinematics(&m, &q).unwrap();
            ws.point_in_ground(BodyIndex(2), &local)
        };
        for q1 in [-1.3, -0.2, 0.4, 1.7] {
            let mut q = vec![q1, 0.0];
            m.apply_couplers(&mut q);
            let mut ws = Workspace::new(&m);
            ws.forward_kinematics(&m, &q).unwrap();
            let p = ws.point_in_ground(BodyIndex(2), &local);
            let mut jac = Matrix3xX::zeros(2);
            point_jacobian(&m, &ws, BodyIndex(2), &p, &mut jac);
            fold_couplers(&m, &q, &mut jac);
            let h = 1e-6;
            let fd = (pos(q1 + h) - pos(q1 - h)) / (2.0 * h);
            assert!((fd - jac.column(0)).amax() < 1e-8, "q1 = {q1}: {fd} vs {}", jac.column(0));
            assert_eq!(jac.column(1).amax(), 0.0);
        }
    }
}
