//! Second-order forward kinematics: poses, velocities and accelerations of
//! all bodies from `(q, q̇, q̈)` through the general joint model.
//!
//! # Joint kinematics (in the joint's parent frame `F`)
//!
//! For a [`JointKind::Transform`] joint, `X_FM = (R₁(f₁) R₂(f₂) R₃(f₃), Σ tₖ gₖ)`
//! with `fₖ = fₖ(q_{c(k)})` (body-fixed rotations about `aₖ`) and translations
//! along `F`-fixed axes `tₖ`. With `Rₖ⁻ = R₁ ⋯ Rₖ₋₁` and `eₖ = Rₖ⁻ aₖ` (axis
//! `k` expressed in `F`), the chain rule through each axis function gives
//!
//! ```text
//! ḟₖ = f'ₖ q̇,   f̈ₖ = f''ₖ q̇² + f'ₖ q̈                     (Function::eval3)
//! ω_FM = Σₖ eₖ ḟₖ                     angular velocity of M in F
//! α_FM = Σₖ (eₖ f̈ₖ + ωₖ⁻ × eₖ ḟₖ),    ωₖ⁻ = Σ_{i<k} eᵢ ḟᵢ   (ėₖ = ωₖ⁻ × eₖ)
//! v_FM = Σₖ tₖ ġₖ,   a_FM = Σₖ tₖ g̈ₖ   velocity / acceleration of M's origin
//! ```
//!
//! (derivatives taken in `F`). The `ωₖ⁻ × eₖ ḟₖ` and `f''ₖ q̇²` terms are the
//! time derivative of the motion subspace, `Ṡ q̇` (Featherstone 2008, §3.5,
//! "`c_J`"). For the scapulothoracic joint the motion subspace `S(q)` in `F`
//! comes from [`scapulothoracic::x_fm`]; `Ṡ q̇` is its directional
//! derivative along `q̇`, taken by a central difference of `S` (step
//! `h = 10⁻⁵ / max(1, |q̇|)` in `q + h q̇`; error `O(h²)`, about 10⁻¹⁰ relative).
//!
//! # Composition in ground
//!
//! With the parent body `P` moving with `(ω_P, α_P)` and its frame `F` origin
//! moving with `(v_F, a_F)`, and `p = R_GF p_FM`:
//!
//! ```text
//! ω_M = ω_P + R_GF ω_FM
//! α_M = α_P + R_GF α_FM + ω_P × (R_GF ω_FM)
//! v_M = v_F + ω_P × p + R_GF v_FM
//! a_M = a_F + α_P × p + ω_P × (ω_P × p) + 2 ω_P × (R_GF v_FM) + R_GF a_FM
//! ```
//!
//! and any point `r` away from a point `o` of the same body moves with
//! `v_o + ω × r`, `a_o + α × r + ω × (ω × r)`.
//!
//! The sweep also records each joint's motion-subspace columns in ground
//! (as [`crate::Workspace::forward_kinematics`] does), which inverse
//! dynamics needs to project body wrenches onto the coordinates.
//!
//! Rotations are kept as 3×3 matrices (cheaper to compose than the
//! quaternions of [`crate::Workspace`]); poses agree with
//! [`crate::Workspace::forward_kinematics`] to rounding.
//!
//! Reference: R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer
//! 2008, ch. 2–5; M. Sherman, A. Seth, S. Delp (2011) "Simbody: multibody
//! dynamics for biomedical research", Procedia IUTAM 2:241–261 (function-based
//! mobilisers).

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use crate::fk::JointColumn;
use crate::model::BodyIndex;
use crate::model::{AxisKind, CoordIndex, JointKind, Model};
use crate::{ModelError, scapulothoracic};

/// One step of a compiled joint transform.
#[derive(Debug, Clone)]
enum RotStep {
    /// A constant rotation (an axis with no coordinate), already evaluated.
    Fixed(Matrix3<f64>),
    /// Rotation about `axis` by `function(q[coord])` of joint axis
    /// `axis_index`; `slot` is its place among the joint's rotation axes
    /// (0, 1, 2 = rotation1, 2, 3) and `mobility` the place of `coord` among
    /// the joint's coordinates.
    Var { axis: Unit<Vector3<f64>>, dir: AxisDir, coord: CoordIndex, axis_index: usize, slot: usize, mobility: usize },
}

/// Coordinate axes get a cheaper `R ← R·R_axis(θ)` (two columns mixed).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum AxisDir {
    X,
    Y,
    Z,
    General,
}

impl AxisDir {
    fn of(a: &Vector3<f64>) -> Self {
        if *a == Vector3::x() {
            AxisDir::X
        } else if *a == Vector3::y() {
            AxisDir::Y
        } else if *a == Vector3::z() {
            AxisDir::Z
        } else {
            AxisDir::General
        }
    }
}

/// `r ← r · R(axis, θ)` given `(sin θ, cos θ)`.
#[inline]
fn post_rotate(r: &mut Matrix3<f64>, dir: AxisDir, axis: &Unit<Vector3<f64>>, angle: f64) {
    // Columns (i, j) mixed by a rotation about the third axis k:
    // R_k(θ) e_i = c e_i + s e_j, R_k(θ) e_j = −s e_i + c e_j.
    let (i, j) = match dir {
        AxisDir::X => (1, 2),
        AxisDir::Y => (2, 0),
        AxisDir::Z => (0, 1),
        AxisDir::General => {
            *r *= Rotation3::from_axis_angle(axis, angle).into_inner();
            return;
        }
    };
    let (s, c) = angle.sin_cos();
    let ci = r.column(i).into_owned();
    let cj = r.column(j).into_owned();
    r.set_column(i, &(ci * c + cj * s));
    r.set_column(j, &(cj * c - ci * s));
}

#[derive(Debug, Clone)]
struct TransStep {
    axis: Vector3<f64>,
    coord: CoordIndex,
    axis_index: usize,
}

/// A joint's transform compiled once per model: constant axes folded.
#[derive(Debug, Clone)]
struct JointPlan {
    rot: Vec<RotStep>,
    trans_const: Vector3<f64>,
    trans: Vec<TransStep>,
    /// `X_PF`: rotation and origin of `F` in the parent body.
    r_pf: Matrix3<f64>,
    p_pf: Vector3<f64>,
    /// `X_MB`: the child body's frame in `M`.
    r_mb: Matrix3<f64>,
    p_mb: Vector3<f64>,
    /// `r_pf` / `r_mb` are exactly the identity (skip the products).
    pf_identity: bool,
    mb_identity: bool,
    /// Use Simbody's function-based acceleration term (see
    /// [`simbody_function_based`]) instead of the exact one: a `CustomJoint`
    /// where the two differ.
    simbody_hdot: bool,
    /// Number of the joint's coordinates (Simbody's mobilities).
    n_mobilities: usize,
}

/// Whether Simbody's acceleration term of a `CustomJoint` (OpenSim's
/// function-based mobiliser) differs from the exact one: when some rotation
/// `slot` `k` is driven by a coordinate other than the joint's `k`-th.
fn simbody_differs(rot: &[RotStep]) -> bool {
    rot.iter().any(|r| matches!(r, RotStep::Var { slot, mobility, .. } if slot != mobility))
}

/// Per-worker state of the second-order kinematics. All vectors are in
/// ground; linear quantities refer to each body's origin.
#[derive(Debug, Clone)]
pub struct MotionWorkspace {
    plans: Vec<JointPlan>,
    /// Rotation of each body in ground, `R_GB` (v_G = R_GB v_B).
    pub rot: Vec<Matrix3<f64>>,
    /// Origin of each body in ground, m.
    pub pos: Vec<Vector3<f64>>,
    /// Angular velocity of each body, rad/s.
    pub w: Vec<Vector3<f64>>,
    /// Velocity of each body's origin, m/s.
    pub v: Vec<Vector3<f64>>,
    /// Angular acceleration of each body, rad/s².
    pub alpha: Vec<Vector3<f64>>,
    /// Acceleration of each body's origin, m/s².
    pub a: Vec<Vector3<f64>>,
    /// Origin of each joint's `M` frame in ground, m.
    pub o_m: Vec<Vector3<f64>>,
    /// Motion-subspace columns of each joint in ground (per unit `q̇ₖ`:
    /// angular velocity of `M`, velocity of `M`'s origin).
    pub columns: Vec<Vec<JointColumn>>,
    /// Exact accelerations for every joint (the second derivative of the
    /// poses). Off by default: `CustomJoint`s where one coordinate drives
    /// several rotations get Simbody's term instead, as OpenSim computes them
    /// ([`simbody_function_based`]).
    pub exact_function_based: bool,
}

impl MotionWorkspace {
    /// Compile the joints of `model` and allocate the state.
    pub fn new(model: &Model) -> Self {
        let plans = model
            .joints
            .iter()
            .map(|j| {
                let mut rot: Vec<RotStep> = Vec::new();
                let mut trans_const = Vector3::zeros();
                let mut trans = Vec::new();
                let mut slot = 0usize;
                for (ai, axis) in j.axes.iter().enumerate() {
                    let this_slot = slot;
                    if axis.kind == AxisKind::Rotation {
                        slot += 1;
                    }
                    match (axis.kind, axis.coordinate) {
                        (AxisKind::Rotation, None) => {
                            let f = axis.function.value(0.0);
                            if f != 0.0 {
                                let r = Rotation3::from_axis_angle(&axis.axis, f).into_inner();
                                if let Some(RotStep::Fixed(prev)) = rot.last_mut() {
                                    *prev *= r;
                                } else {
                                    rot.push(RotStep::Fixed(r));
                                }
                            }
                        }
                        (AxisKind::Rotation, Some(c)) => rot.push(RotStep::Var {
                            axis: axis.axis,
                            dir: AxisDir::of(&axis.axis.into_inner()),
                            coord: c,
                            axis_index: ai,
                            slot: this_slot,
                            mobility: j.coordinates.iter().position(|&k| k == c).unwrap_or(usize::MAX),
                        }),
                        (AxisKind::Translation, None) => trans_const += axis.axis.into_inner() * axis.function.value(0.0),
                        (AxisKind::Translation, Some(c)) => trans.push(TransStep { axis: axis.axis.into_inner(), coord: c, axis_index: ai }),
                    }
                }
                let x_mb = j.x_child_m.inverse();
                let r_pf = j.x_parent_f.rotation.to_rotation_matrix().into_inner();
                let r_mb = x_mb.rotation.to_rotation_matrix().into_inner();
                let simbody_hdot = matches!(&j.kind, JointKind::Transform(t) if t == "CustomJoint") && simbody_differs(&rot);
                JointPlan {
                    simbody_hdot,
                    n_mobilities: j.coordinates.len(),
                    rot,
                    trans_const,
                    trans,
                    pf_identity: r_pf == Matrix3::identity(),
                    mb_identity: r_mb == Matrix3::identity(),
                    r_pf,
                    p_pf: j.x_parent_f.translation.vector,
                    r_mb,
                    p_mb: x_mb.translation.vector,
                }
            })
            .collect();
        let nb = model.bodies.len();
        let nj = model.joints.len();
        Self {
            plans,
            rot: vec![Matrix3::identity(); nb],
            pos: vec![Vector3::zeros(); nb],
            w: vec![Vector3::zeros(); nb],
            v: vec![Vector3::zeros(); nb],
            alpha: vec![Vector3::zeros(); nb],
            a: vec![Vector3::zeros(); nb],
            o_m: vec![Vector3::zeros(); nj],
            columns: model.joints.iter().map(|j| Vec::with_capacity(j.coordinates.len().max(1))).collect(),
            exact_function_based: false,
        }
    }

    /// Poses, velocities and accelerations of all bodies at `(q, q̇, q̈)`
    /// (rad, m and their rates; every coordinate, dependent ones used as
    /// given). Ground is at rest.
    pub fn update(&mut self, model: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(), ModelError> {
        for x in [q.len(), qd.len(), qdd.len()] {
            if x != model.nq() {
                return Err(ModelError::WrongQLength { expected: model.nq(), got: x });
            }
        }
        self.sweep::<true>(model, q, qd, qdd);
        Ok(())
    }

    /// Poses and motion-subspace columns only (velocities and accelerations
    /// are left untouched).
    pub fn update_positions(&mut self, model: &Model, q: &[f64]) -> Result<(), ModelError> {
        if q.len() != model.nq() {
            return Err(ModelError::WrongQLength { expected: model.nq(), got: q.len() });
        }
        self.sweep::<false>(model, q, q, q);
        Ok(())
    }

    /// Ground position of a point fixed in `body` at `local_m`.
    pub fn point(&self, body: BodyIndex, local_m: &Vector3<f64>) -> Vector3<f64> {
        self.pos[body] + self.rot[body] * local_m
    }

    /// Velocity (m/s) of a point fixed in `body` at `local_m`.
    pub fn point_velocity(&self, body: BodyIndex, local_m: &Vector3<f64>) -> Vector3<f64> {
        self.v[body] + self.w[body].cross(&(self.rot[body] * local_m))
    }

    /// Acceleration (m/s²) of a point fixed in `body` at `local_m`.
    pub fn point_acceleration(&self, body: BodyIndex, local_m: &Vector3<f64>) -> Vector3<f64> {
        let r = self.rot[body] * local_m;
        let w = self.w[body];
        self.a[body] + self.alpha[body].cross(&r) + w.cross(&w.cross(&r))
    }

    fn sweep<const MOTION: bool>(&mut self, model: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) {
        self.rot[0] = Matrix3::identity();
        self.pos[0] = Vector3::zeros();
        self.w[0] = Vector3::zeros();
        self.v[0] = Vector3::zeros();
        self.alpha[0] = Vector3::zeros();
        self.a[0] = Vector3::zeros();
        for (ji, joint) in model.joints.iter().enumerate() {
            let plan = &self.plans[ji];
            let pb = joint.parent;
            let r_gp = self.rot[pb];
            let r_gf = if plan.pf_identity { r_gp } else { r_gp * plan.r_pf };
            let r_pf_g = r_gp * plan.p_pf; // parent origin → F origin
            let o_f = self.pos[pb] + r_pf_g;

            // Joint-local quantities in F.
            let mut r_fm = Matrix3::identity();
            let mut p_fm = plan.trans_const;
            let mut w_fm = Vector3::zeros();
            let mut al_fm = Vector3::zeros();
            let mut v_fm = Vector3::zeros();
            let mut a_fm = Vector3::zeros();
            let cols = &mut self.columns[ji];
            cols.clear();
            let simbody_hdot = plan.simbody_hdot && !self.exact_function_based;
            match &joint.kind {
                JointKind::Transform(_) => {
                    // Per rotation slot: (axis in F, ḟ, mobility), for Simbody's term.
                    let mut slots: [Option<(Vector3<f64>, f64, usize)>; 3] = [None; 3];
                    for step in &plan.rot {
                        match step {
                            RotStep::Fixed(r) => r_fm *= r,
                            RotStep::Var { axis, dir, coord, axis_index, slot, mobility } => {
                                let (f, f1, f2) = joint.axes[*axis_index].function.eval3(q[*coord]);
                                let e = r_fm * axis.into_inner();
                                if f1 != 0.0 {
                                    push_col(cols, *coord, r_gf * (e * f1), Vector3::zeros());
                                }
                                if MOTION {
                                    let (u, ud) = (qd[*coord], qdd[*coord]);
                                    let fd = f1 * u;
                                    let fdd = f2 * u * u + f1 * ud;
                                    if simbody_hdot {
                                        al_fm += e * fdd;
                                        if let Some(s) = slots.get_mut(*slot) {
                                            *s = Some((e, fd, *mobility));
                                        }
                                    } else {
                                        al_fm += e * fdd + w_fm.cross(&e) * fd;
                                    }
                                    w_fm += e * fd;
                                }
                                post_rotate(&mut r_fm, *dir, axis, f);
                            }
                        }
                    }
                    if MOTION && simbody_hdot {
                        al_fm += simbody_function_based(&slots, plan.n_mobilities);
                    }
                    for t in &plan.trans {
                        let (g, g1, g2) = joint.axes[t.axis_index].function.eval3(q[t.coord]);
                        p_fm += t.axis * g;
                        if g1 != 0.0 {
                            push_col(cols, t.coord, Vector3::zeros(), r_gf * (t.axis * g1));
                        }
                        if MOTION {
                            let (u, ud) = (qd[t.coord], qdd[t.coord]);
                            v_fm += t.axis * (g1 * u);
                            a_fm += t.axis * (g2 * u * u + g1 * ud);
                        }
                    }
                }
                JointKind::Scapulothoracic(p) => {
                    let c = &joint.coordinates;
                    let qs = [q[c[0]], q[c[1]], q[c[2]], q[c[3]]];
                    let (x_fm, sub) = scapulothoracic::x_fm(p, qs);
                    r_fm = x_fm.rotation.to_rotation_matrix().into_inner();
                    p_fm = x_fm.translation.vector;
                    for (k, (w, v)) in sub.iter().enumerate() {
                        push_col(cols, c[k], r_gf * w, r_gf * v);
                    }
                    if MOTION {
                        let u = [qd[c[0]], qd[c[1]], qd[c[2]], qd[c[3]]];
                        let speed = u.iter().map(|x| x * x).sum::<f64>().sqrt();
                        // Ṡ q̇ by a central difference along q̇ (module docs).
                        let (mut sd_w, mut sd_v) = (Vector3::zeros(), Vector3::zeros());
                        if speed > 0.0 {
                            let h = 1e-5 / speed.max(1.0);
                            let qp = [0, 1, 2, 3].map(|k| qs[k] + h * u[k]);
                            let qm = [0, 1, 2, 3].map(|k| qs[k] - h * u[k]);
                            let (_, sp) = scapulothoracic::x_fm(p, qp);
                            let (_, sm) = scapulothoracic::x_fm(p, qm);
                            for k in 0..4 {
                                sd_w += (sp[k].0 - sm[k].0) * (u[k] / (2.0 * h));
                                sd_v += (sp[k].1 - sm[k].1) * (u[k] / (2.0 * h));
                            }
                        }
                        for (k, (w, v)) in sub.iter().enumerate() {
                            w_fm += w * u[k];
                            v_fm += v * u[k];
                            al_fm += w * qdd[c[k]];
                            a_fm += v * qdd[c[k]];
                        }
                        al_fm += sd_w;
                        a_fm += sd_v;
                    }
                }
            }

            let r_gm = r_gf * r_fm;
            let p = r_gf * p_fm;
            let o_m = o_f + p;
            self.o_m[ji] = o_m;
            let cb = joint.child;
            let r_mb_g = r_gm * plan.p_mb; // M origin → child origin
            self.rot[cb] = if plan.mb_identity { r_gm } else { r_gm * plan.r_mb };
            self.pos[cb] = o_m + r_mb_g;

            if MOTION {
                let wp = self.w[pb];
                let alp = self.alpha[pb];
                let v_f = self.v[pb] + wp.cross(&r_pf_g);
                let a_f = self.a[pb] + alp.cross(&r_pf_g) + wp.cross(&wp.cross(&r_pf_g));
                let w_rel = r_gf * w_fm;
                let v_rel = r_gf * v_fm;
                let w_m = wp + w_rel;
                let al_m = alp + r_gf * al_fm + wp.cross(&w_rel);
                let v_m = v_f + wp.cross(&p) + v_rel;
                let a_m = a_f + alp.cross(&p) + wp.cross(&wp.cross(&p)) + wp.cross(&v_rel) * 2.0 + r_gf * a_fm;
                self.w[cb] = w_m;
                self.alpha[cb] = al_m;
                self.v[cb] = v_m + w_m.cross(&r_mb_g);
                self.a[cb] = a_m + al_m.cross(&r_mb_g) + w_m.cross(&w_m.cross(&r_mb_g));
            }
        }
    }
}

/// The velocity-product part of a function-based joint's angular
/// acceleration as Simbody computes it (`MobilizedBody::FunctionBasedImpl::
/// buildHdot`, the mobiliser behind OpenSim's `CustomJoint`).
///
/// With `W = [e₁ e₂ e₃]` the rotation axes in `F` and `ḟₖ` their rates,
/// `α_FM = Ẇ ḟ + W f̈`; the exact `Ẇ` has columns `0`, `ω₁⁻ × e₂`,
/// `ω₂⁻ × e₃` with `ωₖ⁻ = Σ_{i≤k} eᵢ ḟᵢ` (the angular velocity of the
/// earlier rotations, module docs). Simbody uses instead the angular
/// velocity of *mobility* 0 alone for column 2, and that of every mobility
/// but the third (all of them when the joint has fewer than three) for
/// column 3 — the same as the exact term when rotation `k` is driven by
/// the joint's `k`-th coordinate, but not when one coordinate drives
/// several rotations, as in the knees of the Rajagopal 2016 family
/// (`walker_knee`: `knee_angle` drives rotation1 linearly and rotation2,
/// rotation3 through splines). There Simbody's body accelerations differ
/// from the second derivative of the positions by a velocity-squared term
/// (~5·10⁻⁵ rad/s² per (rad/s)² on the Rajagopal tibia), and OpenSim's ID
/// and SO include it. Sinew reproduces it for such joints so that its
/// generalised forces are OpenSim's (`MotionWorkspace` applies it to
/// `CustomJoint`s only; Simbody's other mobilisers are exact).
///
/// `slots[k]` = `(eₖ, ḟₖ, mobility)` of rotation `k` when it is driven by
/// a coordinate (`mobility` = the coordinate's place in the joint).
fn simbody_function_based(slots: &[Option<(Vector3<f64>, f64, usize)>; 3], n_mobilities: usize) -> Vector3<f64> {
    let w_of = |keep: &dyn Fn(usize) -> bool| -> Vector3<f64> { slots.iter().flatten().filter(|(_, _, m)| keep(*m)).map(|(e, fd, _)| e * *fd).sum() };
    let mut out = Vector3::zeros();
    if let Some((e, fd, _)) = slots[1] {
        out += w_of(&|m| m == 0).cross(&e) * fd;
    }
    if let Some((e, fd, _)) = slots[2] {
        out += w_of(&|m| n_mobilities <= 2 || m != 2).cross(&e) * fd;
    }
    out
}

fn push_col(cols: &mut Vec<JointColumn>, coord: CoordIndex, w: Vector3<f64>, v: Vector3<f64>) {
    if let Some(c) = cols.iter_mut().find(|c| c.coord == coord) {
        c.w += w;
        c.v += v;
    } else {
        cols.push(JointColumn { coord, w, v });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ModelBuilder;
    use crate::fk::Workspace;
    use crate::function::{CubicSpline, Function};
    use crate::model::*;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    /// A chain with a free-ish root (3 rotations + 3 translations), a joint
    /// whose translations are spline functions of its rotation coordinate
    /// (a knee-like coupling) and an offset pin.
    fn test_model() -> Model {
        let mut b = ModelBuilder::new("chain");
        let inertia = Matrix3::new(0.1, 0.01, 0.0, 0.01, 0.2, 0.02, 0.0, 0.02, 0.15);
        for (i, name) in ["pelvis", "thigh", "shank"].iter().enumerate() {
            b.add_body(Body {
                name: (*name).into(),
                mass_kg: 5.0 + i as f64,
                mass_center_m: Vector3::new(0.01, -0.2, 0.03 * i as f64),
                inertia_com: inertia * (1.0 + i as f64),
            })
            .unwrap();
        }
        let coord = |name: &str, joint: usize, mt: MotionType| Coordinate {
            name: name.into(),
            motion_type: mt,
            default_value: 0.0,
            range: [-3.0, 3.0],
            clamped: false,
            locked: false,
            joint,
        };
        let ident = Function::Linear { slope: 1.0, intercept: 0.0 };
        let rot = |axis: Vector3<f64>, c: Option<usize>, f: Function| TransformAxis {
            kind: AxisKind::Rotation,
            axis: Unit::new_normalize(axis),
            coordinate: c.map(CoordIndex),
            function: f,
        };
        let tr = |axis: Vector3<f64>, c: Option<usize>, f: Function| TransformAxis {
            kind: AxisKind::Translation,
            axis: Unit::new_normalize(axis),
            coordinate: c.map(CoordIndex),
            function: f,
        };
        let iso = |x: f64, y: f64, z: f64, ax: Vector3<f64>, ang: f64| {
            Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_axis_angle(&Unit::new_normalize(ax), ang))
        };
        b.coordinates = vec![
            coord("rz", 0, MotionType::Rotational),
            coord("rx", 0, MotionType::Rotational),
            coord("ry", 0, MotionType::Rotational),
            coord("tx", 0, MotionType::Translational),
            coord("ty", 0, MotionType::Translational),
            coord("tz", 0, MotionType::Translational),
            coord("knee", 1, MotionType::Rotational),
            coord("pin", 2, MotionType::Rotational),
        ];
        let spline_x = Function::Cubic(CubicSpline::natural(vec![-2.0, -1.0, 0.0, 1.0, 2.0], vec![0.01, -0.02, 0.0, 0.015, 0.03]).unwrap());
        let spline_y = Function::Cubic(CubicSpline::simm(vec![-2.0, -1.0, 0.0, 1.0, 2.0], vec![-0.40, -0.41, -0.40, -0.395, -0.39]).unwrap());
        b.joints = vec![
            Joint {
                name: "root".into(),
                kind: JointKind::Transform("CustomJoint".into()),
                parent: BodyIndex::GROUND,
                child: BodyIndex(1),
                x_parent_f: iso(0.1, 0.9, 0.0, Vector3::y(), 0.2),
                x_child_m: iso(0.0, 0.05, 0.0, Vector3::x(), -0.1),
                axes: vec![
                    rot(Vector3::z(), Some(0), ident.clone()),
                    rot(Vector3::x(), Some(1), ident.clone()),
                    rot(Vector3::new(0.1, 1.0, 0.2), Some(2), ident.clone()),
                    tr(Vector3::x(), Some(3), ident.clone()),
                    tr(Vector3::y(), Some(4), ident.clone()),
                    tr(Vector3::z(), Some(5), ident.clone()),
                ],
                coordinates: vec![CoordIndex(0), CoordIndex(1), CoordIndex(2), CoordIndex(3), CoordIndex(4), CoordIndex(5)],
            },
            Joint {
                name: "knee".into(),
                kind: JointKind::Transform("CustomJoint".into()),
                parent: BodyIndex(1),
                child: BodyIndex(2),
                x_parent_f: iso(0.0, -0.3, 0.02, Vector3::z(), 0.05),
                x_child_m: iso(0.0, 0.1, 0.0, Vector3::y(), 0.1),
                axes: vec![
                    rot(Vector3::x(), None, Function::Constant(0.3)),
                    rot(Vector3::z(), Some(6), Function::Polynomial(vec![0.1, 1.0, 0.0])),
                    rot(Vector3::y(), None, Function::Constant(-0.2)),
                    tr(Vector3::x(), Some(6), spline_x),
                    tr(Vector3::y(), Some(6), spline_y),
                    tr(Vector3::z(), None, Function::Constant(0.01)),
                ],
                coordinates: vec![CoordIndex(6)],
            },
            Joint {
                name: "pin".into(),
                kind: JointKind::Transform("PinJoint".into()),
                parent: BodyIndex(2),
                child: BodyIndex(3),
                x_parent_f: iso(0.02, -0.35, 0.0, Vector3::new(1.0, 1.0, 0.0), 0.4),
                x_child_m: iso(0.01, 0.0, -0.02, Vector3::z(), 0.3),
                axes: vec![rot(Vector3::z(), Some(7), ident)],
                coordinates: vec![CoordIndex(7)],
            },
        ];
        b.build().unwrap()
    }

    fn state(t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        // q(t) = a + b sin(ω t + φ): analytic q̇, q̈.
        let n = 8;
        let mut q = vec![0.0; n];
        let mut qd = vec![0.0; n];
        let mut qdd = vec![0.0; n];
        for i in 0..n {
            let (a, b, w, ph) = (0.1 * i as f64 - 0.3, 0.5 + 0.05 * i as f64, 1.0 + 0.3 * i as f64, 0.2 * i as f64);
            q[i] = a + b * (w * t + ph).sin();
            qd[i] = b * w * (w * t + ph).cos();
            qdd[i] = -b * w * w * (w * t + ph).sin();
        }
        (q, qd, qdd)
    }

    #[test]
    fn poses_and_columns_match_forward_kinematics() {
        let m = test_model();
        let mut ws = Workspace::new(&m);
        let mut mw = MotionWorkspace::new(&m);
        for t in [0.0, 0.37, 1.3] {
            let (q, qd, qdd) = state(t);
            ws.forward_kinematics(&m, &q).unwrap();
            mw.update(&m, &q, &qd, &qdd).unwrap();
            for b in 0..m.bodies.len() {
                let r = ws.x_gb[b].rotation.to_rotation_matrix().into_inner();
                assert!((r - mw.rot[b]).amax() < 1e-14);
                assert!((ws.x_gb[b].translation.vector - mw.pos[b]).amax() < 1e-14);
            }
            for j in 0..m.joints.len() {
                assert!((ws.o_m[j] - mw.o_m[j]).amax() < 1e-14);
                for c in &ws.columns[j] {
                    let d = mw.columns[j].iter().find(|d| d.coord == c.coord).unwrap();
                    assert!((c.w - d.w).amax() < 1e-14 && (c.v - d.v).amax() < 1e-14);
                }
            }
        }
    }

    /// Velocities against central differences of the poses along the
    /// trajectory, and accelerations against differences of velocities.
    #[test]
    fn velocities_and_accelerations_match_finite_differences() {
        let m = test_model();
        let mut mw = MotionWorkspace::new(&m);
        let mut mp = MotionWorkspace::new(&m);
        let mut mm = MotionWorkspace::new(&m);
        let h = 1e-6;
        for t in [0.1, 0.8, 2.2] {
            let (q, qd, qdd) = state(t);
            mw.update(&m, &q, &qd, &qdd).unwrap();
            let (qp, qdp, qddp) = state(t + h);
            let (qm, qdm, qddm) = state(t - h);
            mp.update(&m, &qp, &qdp, &qddp).unwrap();
            mm.update(&m, &qm, &qdm, &qddm).unwrap();
            for b in 1..m.bodies.len() {
                let v_fd = (mp.pos[b] - mm.pos[b]) / (2.0 * h);
                assert!((v_fd - mw.v[b]).amax() < 1e-7, "v body {b}: {} vs {}", v_fd, mw.v[b]);
                let dr = (mp.rot[b] - mm.rot[b]) / (2.0 * h) * mw.rot[b].transpose();
                let w_fd = Vector3::new(dr[(2, 1)] - dr[(1, 2)], dr[(0, 2)] - dr[(2, 0)], dr[(1, 0)] - dr[(0, 1)]) / 2.0;
                assert!((w_fd - mw.w[b]).amax() < 1e-7, "w body {b}");
                let a_fd = (mp.v[b] - mm.v[b]) / (2.0 * h);
                assert!((a_fd - mw.a[b]).amax() < 1e-6, "a body {b}: {} vs {}", a_fd, mw.a[b]);
                let al_fd = (mp.w[b] - mm.w[b]) / (2.0 * h);
                assert!((al_fd - mw.alpha[b]).amax() < 1e-6, "alpha body {b}");
            }
        }
    }

    /// Scapulothoracic joint on a rotating thorax: the directional-derivative
    /// term is checked the same way.
    #[test]
    fn scapulothoracic_motion_matches_finite_differences() {
        let mut b = ModelBuilder::new("shoulder");
        for name in ["thorax", "scapula"] {
            b.add_body(Body { name: name.into(), mass_kg: 1.0, mass_center_m: Vector3::new(0.0, -0.05, 0.0), inertia_com: Matrix3::identity() * 0.01 })
                .unwrap();
        }
        let coord = |name: &str, joint: usize| Coordinate {
            name: name.into(),
            motion_type: MotionType::Rotational,
            default_value: 0.0,
            range: [-3.0, 3.0],
            clamped: false,
            locked: false,
            joint,
        };
        b.coordinates = vec![coord("yaw", 0), coord("abd", 1), coord("elev", 1), coord("rot", 1), coord("wing", 1)];
        b.joints = vec![
            Joint {
                name: "thorax".into(),
                kind: JointKind::Transform("PinJoint".into()),
                parent: BodyIndex::GROUND,
                child: BodyIndex(1),
                x_parent_f: Isometry3::translation(0.0, 1.2, 0.0),
                x_child_m: Isometry3::identity(),
                axes: vec![TransformAxis {
                    kind: AxisKind::Rotation,
                    axis: Vector3::y_axis(),
                    coordinate: Some(CoordIndex(0)),
                    function: Function::Linear { slope: 1.0, intercept: 0.0 },
                }],
                coordinates: vec![CoordIndex(0)],
            },
            Joint {
                name: "st".into(),
                kind: JointKind::Scapulothoracic(ScapulothoracicParams {
                    thoracic_ellipsoid_radii_m: Vector3::new(0.07, 0.15, 0.08),
                    scapula_winging_axis_origin_m: [-0.05, -0.03],
                    scapula_winging_axis_direction_rad: 0.3,
                }),
                parent: BodyIndex(1),
                child: BodyIndex(2),
                x_parent_f: Isometry3::translation(0.0, -0.1, 0.05),
                x_child_m: Isometry3::translation(0.01, 0.0, 0.0),
                axes: vec![],
                coordinates: vec![CoordIndex(1), CoordIndex(2), CoordIndex(3), CoordIndex(4)],
            },
        ];
        let m = b.build().unwrap();
        let traj = |t: f64| {
            let mut q = vec![0.0; 5];
            let mut qd = vec![0.0; 5];
            let mut qdd = vec![0.0; 5];
            for i in 0..5 {
                let (a, w) = (0.4 + 0.1 * i as f64, 1.0 + 0.5 * i as f64);
                q[i] = a * (w * t).sin();
                qd[i] = a * w * (w * t).cos();
                qdd[i] = -a * w * w * (w * t).sin();
            }
            (q, qd, qdd)
        };
        let (mut mw, mut mp, mut mm) = (MotionWorkspace::new(&m), MotionWorkspace::new(&m), MotionWorkspace::new(&m));
        let h = 1e-6;
        for t in [0.3, 1.1] {
            let (q, qd, qdd) = traj(t);
            mw.update(&m, &q, &qd, &qdd).unwrap();
            let (q, qd, qdd) = traj(t + h);
            mp.update(&m, &q, &qd, &qdd).unwrap();
            let (q, qd, qdd) = traj(t - h);
            mm.update(&m, &q, &qd, &qdd).unwrap();
            let a_fd = (mp.v[2] - mm.v[2]) / (2.0 * h);
            let al_fd = (mp.w[2] - mm.w[2]) / (2.0 * h);
            let v_fd = (mp.pos[2] - mm.pos[2]) / (2.0 * h);
            assert!((v_fd - mw.v[2]).amax() < 1e-7);
            assert!((a_fd - mw.a[2]).amax() < 1e-6, "{a_fd} vs {}", mw.a[2]);
            assert!((al_fd - mw.alpha[2]).amax() < 1e-6, "{al_fd} vs {}", mw.alpha[2]);
        }
    }

    /// A `CustomJoint` like the Rajagopal `walker_knee`: one coordinate
    /// drives rotation1 (linearly), rotation2 and rotation3 (through other
    /// functions). With `exact_function_based` the accelerations are the
    /// derivatives of the velocities; by default they carry Simbody's term,
    /// which differs from the exact one by `(e₃ × e₂) ḟ₂ ḟ₃` (in `F`) for a
    /// single-coordinate joint (see `simbody_function_based`).
    #[test]
    fn one_coordinate_driving_several_rotations_exact_and_as_simbody() {
        let mut b = ModelBuilder::new("knee");
        b.add_body(Body { name: "shank".into(), mass_kg: 3.0, mass_center_m: Vector3::new(0.0, -0.2, 0.01), inertia_com: Matrix3::identity() * 0.05 }).unwrap();
        b.coordinates = vec![Coordinate {
            name: "knee".into(),
            motion_type: MotionType::Rotational,
            default_value: 0.0,
            range: [0.0, 2.0],
            clamped: false,
            locked: false,
            joint: 0,
        }];
        let spline = Function::Cubic(CubicSpline::simm(vec![0.0, 0.5, 1.0, 1.5, 2.0], vec![0.0, 0.11, 0.18, 0.2, 0.19]).unwrap());
        let rot = |axis: Vector3<f64>, f: Function| TransformAxis {
            kind: AxisKind::Rotation,
            axis: Unit::new_normalize(axis),
            coordinate: Some(CoordIndex(0)),
            function: f,
        };
        let f2 = Function::Linear { slope: 0.03, intercept: 0.0 };
        b.joints = vec![Joint {
            name: "walker_knee".into(),
            kind: JointKind::Transform("CustomJoint".into()),
            parent: BodyIndex::GROUND,
            child: BodyIndex(1),
            x_parent_f: Isometry3::translation(0.0, 1.0, 0.0),
            x_child_m: Isometry3::identity(),
            axes: vec![rot(Vector3::x(), Function::Linear { slope: 1.0, intercept: 0.0 }), rot(Vector3::z(), f2.clone()), rot(Vector3::y(), spline.clone())],
            coordinates: vec![CoordIndex(0)],
        }];
        let m = b.build().unwrap();
        let traj = |t: f64| (vec![0.8 + 0.5 * (3.0 * t).sin()], vec![1.5 * (3.0 * t).cos()], vec![-4.5 * (3.0 * t).sin()]);
        let (mut exact, mut mp, mut mm, mut simbody) = (MotionWorkspace::new(&m), MotionWorkspace::new(&m), MotionWorkspace::new(&m), MotionWorkspace::new(&m));
        for w in [&mut exact, &mut mp, &mut mm] {
            w.exact_function_based = true;
        }
        let h = 1e-6;
        for t in [0.2, 1.1, 2.0] {
            let (q, qd, qdd) = traj(t);
            exact.update(&m, &q, &qd, &qdd).unwrap();
            simbody.update(&m, &q, &qd, &qdd).unwrap();
            let (a, b2, c) = traj(t + h);
            mp.update(&m, &a, &b2, &c).unwrap();
            let (a, b2, c) = traj(t - h);
            mm.update(&m, &a, &b2, &c).unwrap();
            let al_fd = (mp.w[1] - mm.w[1]) / (2.0 * h);
            assert!((al_fd - exact.alpha[1]).amax() < 1e-7, "{al_fd} vs {}", exact.alpha[1]);
            let a_fd = (mp.v[1] - mm.v[1]) / (2.0 * h);
            assert!((a_fd - exact.a[1]).amax() < 1e-7);
            // Velocities do not depend on the convention.
            assert_eq!(exact.w[1], simbody.w[1]);
            // Simbody's term: (e₃ × e₂) ḟ₂ ḟ₃ more, e₂ = R_x(q) z, e₃ = R_x(q) R_z(f₂) y.
            let r1 = Rotation3::from_axis_angle(&Vector3::x_axis(), q[0]).into_inner();
            let e2 = r1 * Vector3::z();
            let e3 = r1 * Rotation3::from_axis_angle(&Vector3::z_axis(), f2.value(q[0])).into_inner() * Vector3::y();
            let (fd2, fd3) = (f2.deriv(q[0]) * qd[0], spline.deriv(q[0]) * qd[0]);
            let expected = e3.cross(&e2) * (fd2 * fd3);
            let got = simbody.alpha[1] - exact.alpha[1];
            assert!((got - expected).amax() < 1e-15, "{got} vs {expected}");
            assert!(expected.norm() > 1e-4, "the case exercises the term: {expected} at t = {t}");
        }
    }

    #[test]
    fn wrong_lengths_are_errors() {
        let m = test_model();
        let mut mw = MotionWorkspace::new(&m);
        assert!(mw.update(&m, &[0.0; 3], &[0.0; 8], &[0.0; 8]).is_err());
        assert!(mw.update_positions(&m, &[0.0; 9]).is_err());
    }
}
