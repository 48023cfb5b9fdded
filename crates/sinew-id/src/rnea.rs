//! Recursive Newton–Euler inverse dynamics over the general joint model.
//!
//! # Equations
//!
//! A forward sweep ([`MotionWorkspace`]) gives every body's angular velocity
//! `ω`, angular acceleration `α` and the acceleration `a_c` of its centre of
//! mass `c`, through each joint's motion subspace and its time derivative
//! (spline-coupled axes included, by the chain rule of the axis functions).
//! Each body then needs the wrench (about the ground origin `O`, in ground)
//!
//! ```text
//! F_b = m (a_c − g) − Σ F_ext
//! N_b = R (I α_b + ω_b × I ω_b) + c × m (a_c − g) − Σ (p × F_ext + T_ext)
//! ```
//!
//! with `I` the central inertia in body axes, `ω_b = Rᵀω`, `α_b = Rᵀα`, `g`
//! gravity and the external forces `F_ext` applied at ground points `p`
//! (plus pure torques `T_ext`). A backward sweep sums the wrenches of each
//! subtree; the generalised force of coordinate `k` of a joint is the
//! projection of its child subtree's wrench on the joint's motion-subspace
//! column `(wₖ, vₖ)` (angular velocity of `M`, velocity of `M`'s origin
//! `o_M` per unit `q̇ₖ`):
//!
//! ```text
//! τₖ = wₖ · (N − o_M × F) + vₖ · F
//! ```
//!
//! so that `τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − Jᵀ f_ext` (Featherstone 2008,
//! §5.3, written with ground-frame vectors about a fixed point).
//!
//! # OpenSim semantics
//!
//! Like OpenSim's `InverseDynamicsSolver` (Simbody's
//! `calcResidualForceIgnoringConstraints`), constraints are ignored: every
//! coordinate, including the dependent side of a coupler and the pelvis
//! residuals, gets its own generalised force. [`fold_couplers`] turns them
//! into the generalised forces of the independent coordinates if wanted.
//!
//! Reference: R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer
//! 2008; J. Y. S. Luh, M. W. Walker, R. P. C. Paul (1980) "On-line
//! computational scheme for mechanical manipulators", *J. Dyn. Sys. Meas.
//! Control* 102:69–76.

use nalgebra::{Matrix3, Vector3};
use sinew_model::BodyIndex;
use sinew_model::{Kinematics, Model, ModelError};

/// Reusable inverse-dynamics state for one model (allocate once per worker).
#[derive(Debug, Clone)]
pub struct InverseDynamics {
    /// The worker's kinematics: the motion level at the last
    /// [`InverseDynamics::set_state`]; the positions level is the caller's
    /// to fill (passive elements, muscle paths, body forces).
    pub kin: Kinematics,
    /// Gravity in ground, m/s² (the model's by default).
    pub gravity: Vector3<f64>,
    /// External force on each body (ground, N) and its moment about the
    /// ground origin (N·m).
    ext_f: Vec<Vector3<f64>>,
    ext_n: Vec<Vector3<f64>>,
    f: Vec<Vector3<f64>>,
    n: Vec<Vector3<f64>>,
    /// Central inertia and centre of mass of each body (cached from the model).
    inertia: Vec<Matrix3<f64>>,
    com: Vec<Vector3<f64>>,
    mass: Vec<f64>,
}

impl InverseDynamics {
    pub fn new(model: &Model) -> Self {
        let nb = model.bodies().len();
        Self {
            kin: Kinematics::new(model),
            gravity: model.gravity(),
            ext_f: vec![Vector3::zeros(); nb],
            ext_n: vec![Vector3::zeros(); nb],
            f: vec![Vector3::zeros(); nb],
            n: vec![Vector3::zeros(); nb],
            inertia: model.bodies().iter().map(|b| b.inertia_com).collect(),
            com: model.bodies().iter().map(|b| b.mass_center_m).collect(),
            mass: model.bodies().iter().map(|b| b.mass_kg).collect(),
        }
    }

    /// Evaluate the kinematics at `(q, q̇, q̈)` (rad, m, and rates).
    pub fn set_state(&mut self, model: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(), ModelError> {
        self.kin.update_motion(model, q, qd, qdd)
    }

    /// Remove all external loads.
    pub fn clear_loads(&mut self) {
        self.ext_f.iter_mut().for_each(|v| *v = Vector3::zeros());
        self.ext_n.iter_mut().for_each(|v| *v = Vector3::zeros());
    }

    /// Apply `force_n` (ground axes) at the ground point `point_m` to `body`.
    pub fn add_force_at_point(&mut self, body: BodyIndex, point_m: &Vector3<f64>, force_n: &Vector3<f64>) {
        self.ext_f[body] += force_n;
        self.ext_n[body] += point_m.cross(force_n);
    }

    /// Apply `force_n` (ground axes) at the point fixed in `body` at
    /// `local_m` (body frame), using the current kinematics.
    pub fn add_force_at_body_point(&mut self, body: BodyIndex, local_m: &Vector3<f64>, force_n: &Vector3<f64>) {
        let p = self.kin.motion.point(body, local_m);
        self.add_force_at_point(body, &p, force_n);
    }

    /// Apply a pure torque (ground axes, N·m) to `body`.
    pub fn add_torque(&mut self, body: BodyIndex, torque_nm: &Vector3<f64>) {
        self.ext_n[body] += torque_nm;
    }

    /// Generalised forces `τ` (N·m or N per coordinate, written into `tau`,
    /// length nq) for the current state and loads.
    pub fn solve(&mut self, model: &Model, tau: &mut [f64]) {
        let mw = &self.kin.motion;
        let g = self.gravity;
        for b in 0..model.bodies().len() {
            let m = self.mass[b];
            if b == 0 {
                self.f[0] = Vector3::zeros();
                self.n[0] = Vector3::zeros();
                continue;
            }
            let r = mw.rot[b];
            let rc = r * self.com[b];
            let c = mw.pos[b] + rc;
            let w = mw.w[b];
            let a_c = mw.a[b] + mw.alpha[b].cross(&rc) + w.cross(&w.cross(&rc));
            let wb = r.transpose() * w;
            let ab = r.transpose() * mw.alpha[b];
            let i = &self.inertia[b];
            let nb = i * ab + wb.cross(&(i * wb));
            let lin = (a_c - g) * m;
            self.f[b] = lin - self.ext_f[b];
            self.n[b] = r * nb + c.cross(&lin) - self.ext_n[b];
        }
        tau.iter_mut().for_each(|t| *t = 0.0);
        for (ji, joint) in model.joints().iter().enumerate().rev() {
            let cb = joint.child;
            let f = self.f[cb];
            let n = self.n[cb];
            let n_m = n - mw.o_m[ji].cross(&f);
            for col in &mw.columns[ji] {
                tau[col.coord] += col.w.dot(&n_m) + col.v.dot(&f);
            }
            self.f[joint.parent] += f;
            self.n[joint.parent] += n;
        }
    }

    /// After [`InverseDynamics::solve`]: the wrench the joint above `body`
    /// transmits from its parent into `body`'s subtree, `F = Σ m (a_c − g) −
    /// F_ext` over the subtree (ground axes, N) and its moment about the
    /// ground origin (N·m) — the joint's reaction on its child.
    pub fn subtree_wrench(&self, body: BodyIndex) -> (Vector3<f64>, Vector3<f64>) {
        (self.f[body], self.n[body])
    }

    /// `τ = ID(q, q̇, q̈)` with the current gravity and no external loads.
    pub fn rnea(&mut self, model: &Model, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) -> Result<(), ModelError> {
        self.set_state(model, q, qd, qdd)?;
        self.clear_loads();
        self.solve(model, tau);
        Ok(())
    }
}

/// Fold the generalised forces of coupler-dependent coordinates into their
/// independent coordinates (`τ_ind += s f'(q_ind) τ_dep`, `τ_dep = 0`), the
/// generalised forces of the constrained system with the independent
/// coordinates as its coordinates. Couplers are folded last-first so
/// chains resolve.
pub fn fold_couplers(model: &Model, q: &[f64], tau: &mut [f64]) {
    for c in model.couplers().iter().rev() {
        let g = c.scale_factor * c.function.deriv(q[c.independent]);
        tau[c.independent] += g * tau[c.dependent];
        tau[c.dependent] = 0.0;
    }
}

#[cfg(test)]
pub(crate) mod tests_support {
    use nalgebra::{Isometry3, Matrix3, Unit, Vector3};
    use sinew_model::*;

    /// Planar double pendulum in the x–y plane, pins about z, link lengths
    /// l1, l2 along −y, point-ish masses with small central inertia.
    pub fn double_pendulum(m1: f64, m2: f64, l1: f64, l2: f64, izz: [f64; 2]) -> Model {
        let mut b = ModelBuilder::new("double_pendulum");
        for (i, (m, l)) in [(m1, l1), (m2, l2)].into_iter().enumerate() {
            b.add_body(Body {
                name: format!("link{}", i + 1),
                mass_kg: m,
                // Centre of mass at the link's tip.
                mass_center_m: Vector3::new(0.0, -l, 0.0),
                inertia_com: Matrix3::from_diagonal(&Vector3::new(izz[i], izz[i], izz[i])),
            })
            .unwrap();
        }
        let coord = |name: &str, joint: usize| Coordinate {
            name: name.into(),
            motion_type: MotionType::Rotational,
            default_value: 0.0,
            range: [-10.0, 10.0],
            clamped: false,
            locked: false,
            joint,
        };
        b.coordinates = vec![coord("q1", 0), coord("q2", 1)];
        let pin = |name: &str, parent: usize, child: usize, offset: f64, c: usize| Joint {
            name: name.into(),
            kind: JointKind::Transform("PinJoint".into()),
            parent: BodyIndex(parent),
            child: BodyIndex(child),
            x_parent_f: Isometry3::translation(0.0, -offset, 0.0),
            x_child_m: Isometry3::identity(),
            axes: vec![TransformAxis {
                kind: AxisKind::Rotation,
                axis: Unit::new_normalize(Vector3::z()),
                coordinate: Some(CoordIndex(c)),
                function: Function::Linear { slope: 1.0, intercept: 0.0 },
            }],
            coordinates: vec![CoordIndex(c)],
        };
        b.joints = vec![pin("j1", 0, 1, 0.0, 0), pin("j2", 1, 2, l1, 1)];
        b.build().unwrap()
    }
}

#[cfg(test)]
mod tests {
    use super::tests_support::double_pendulum;
    use super::*;

    /// Closed form (Lagrange) for the double pendulum with tip masses and
    /// central inertias I1, I2 about z, angles from the −y axis:
    ///
    /// ```text
    /// M11 = I1 + I2 + m1 l1² + m2 (l1² + l2² + 2 l1 l2 cos q2)
    /// M12 = I2 + m2 (l2² + l1 l2 cos q2),  M22 = I2 + m2 l2²
    /// h   = m2 l1 l2 sin q2
    /// τ1 = M11 q̈1 + M12 q̈2 − h (2 q̇1 q̇2 + q̇2²) + (m1 + m2) g l1 sin q1 + m2 g l2 sin(q1 + q2)
    /// τ2 = M12 q̈1 + M22 q̈2 + h q̇1²             + m2 g l2 sin(q1 + q2)
    /// ```
    #[test]
    fn double_pendulum_matches_closed_form() {
        let (m1, m2, l1, l2, i1, i2) = (2.0, 1.5, 0.7, 0.5, 0.01, 0.02);
        let model = double_pendulum(m1, m2, l1, l2, [i1, i2]);
        let g = 9.80665;
        let mut id = InverseDynamics::new(&model);
        let mut tau = [0.0; 2];
        for (q, qd, qdd) in [([0.3, -0.8], [1.2, -0.4], [0.5, 2.0]), ([-1.1, 2.0], [-3.0, 0.7], [-1.5, 0.2]), ([0.0, 0.0], [0.0, 0.0], [0.0, 0.0])] {
            id.rnea(&model, &q, &qd, &qdd, &mut tau).unwrap();
            let c2 = q[1].cos();
            let m11 = i1 + i2 + m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2);
            let m12 = i2 + m2 * (l2 * l2 + l1 * l2 * c2);
            let m22 = i2 + m2 * l2 * l2;
            let h = m2 * l1 * l2 * q[1].sin();
            let g1 = (m1 + m2) * g * l1 * q[0].sin() + m2 * g * l2 * (q[0] + q[1]).sin();
            let g2 = m2 * g * l2 * (q[0] + q[1]).sin();
            let t1 = m11 * qdd[0] + m12 * qdd[1] - h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) + g1;
            let t2 = m12 * qdd[0] + m22 * qdd[1] + h * qd[0] * qd[0] + g2;
            assert!((tau[0] - t1).abs() < 1e-12, "{} vs {t1}", tau[0]);
            assert!((tau[1] - t2).abs() < 1e-12, "{} vs {t2}", tau[1]);
        }
    }

    /// A horizontal force at the tip of the resting pendulum is held by
    /// `τ = Jᵀ f`'s negative: τ1 = −(p × F)_z about the first pin.
    #[test]
    fn external_force_enters_as_minus_j_transpose_f() {
        let model = double_pendulum(1.0, 1.0, 1.0, 1.0, [0.0, 0.0]);
        let mut id = InverseDynamics::new(&model);
        id.gravity = Vector3::zeros();
        id.set_state(&model, &[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0]).unwrap();
        id.clear_loads();
        // Tip of link 2 at (0, −2, 0); push +x with 10 N.
        id.add_force_at_body_point(BodyIndex(2), &Vector3::new(0.0, -1.0, 0.0), &Vector3::new(10.0, 0.0, 0.0));
        let mut tau = [0.0; 2];
        id.solve(&model, &mut tau);
        // (p × F)_z = (0·0 − (−2)·10) = 20 about the first pin, 10 about the second.
        assert!((tau[0] + 20.0).abs() < 1e-12 && (tau[1] + 10.0).abs() < 1e-12, "{tau:?}");
    }
}
