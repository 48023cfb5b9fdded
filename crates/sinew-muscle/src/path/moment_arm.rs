//! Moment arms and lengthening speed of an evaluated path.
//!
//! For a path of points `P₀ … Pₙ` (active points and wrap tangent points),
//! with straight segments `Pⱼ → Pⱼ₊₁` of unit direction `ûⱼ`,
//!
//! ```text
//! ∂L/∂q_k = Σⱼ ûⱼ · (∂Pⱼ₊₁/∂q_k − ∂Pⱼ/∂q_k)        (straight segments)
//! r_k     = −∂L/∂q_k
//! ```
//!
//! `∂P/∂q_k` of a point fixed in body `B` is its point Jacobian
//! (`ω_k × (P − o_M) + v_k` summed over the joints supporting `B`, see
//! [`sinew_model::jacobian`]); a moving point adds `R_GB ∂p_B/∂q_c` for its
//! coordinate `c`. So each segment acts like a unit tension pulling its end
//! points together, and `r_k` is the generalised force of those point forces
//! — OpenSim's `MomentArmSolver` construction (Sherman, Seth & Delp 2013,
//! "What is a moment arm?", ASME IDETC).
//!
//! Wrapped segments: the tangent points are treated as fixed in the wrap
//! object's body and the length on the surface as constant. For a path that
//! is locally length-minimising (a geodesic wrap) this is exact to first
//! order (envelope theorem: sliding the tangent points along the surface
//! does not change the length to first order); OpenSim's cylinder and
//! ellipsoid algorithms are close to, but not exactly, length-minimising, so
//! the result is OpenSim's moment arm and may differ from a finite
//! difference of OpenSim's length by a small amount on wrapped paths.
//!
//! [`MomentArmConvention::OpenSim`] reproduces `computeMomentArm` of OpenSim
//! 4.6 exactly, including its one departure from `−∂L/∂q`: OpenSim skips
//! segments whose end points are on the same body, which is right for
//! body-fixed points but drops the contribution of a `MovingPathPoint`
//! moving relative to a neighbour on its own body (e.g. the latissimus dorsi
//! of the thoracoscapular model), and it takes the moving point's slope at
//! the unclamped coordinate. [`MomentArmConvention::Exact`] includes those
//! terms. The lengthening speed (`Σ_k (−r_k) q̇_k` with exact moment arms)
//! equals OpenSim's `getLengtheningSpeed`, which does include them. On
//! paths with several wrap objects OpenSim takes the segment directions
//! from stale tangent-point positions (see
//! [`MusclePath::set_opensim_stale_tangent_points`](super::MusclePath::set_opensim_stale_tangent_points));
//! the OpenSim convention does the same.
//!
//! Coordinates vs generalized speeds: Sinew's moment arms are per unit
//! change of each *coordinate*. OpenSim reports them per unit of its
//! generalized *speed*, which is the same thing for every joint in the
//! shared models except the `ScapulothoracicJoint`, whose three ellipsoid
//! speeds are an angular velocity; [`to_opensim_speed_basis`] and
//! [`qdot_from_opensim_speeds`] convert.
//!
//! Checked against OpenSim 4.6 `computeMomentArm` and `getLengtheningSpeed`
//! on arm26, gait10dof18musc, gait2392 and the thoracoscapular shoulder
//! (`tests/it/path_golden.rs`): agreement to ~1e-15 m, wrapped paths included.

use nalgebra::Vector3;
use sinew_model::{BodyIndex, CoordIndex, Model, Workspace};

/// Which moment arm to compute (they differ only for moving path points
/// next to a point on the same body, or outside a moving point's
/// coordinate range).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MomentArmConvention {
    /// `r = −∂L/∂q` of the path as evaluated (tangent points fixed on their
    /// wrap bodies).
    Exact,
    /// OpenSim 4.6 `GeometryPath::computeMomentArm`.
    OpenSim,
}

/// `out[k] += f · ∂p/∂q_k` for a point `p` (ground) fixed in `body`.
pub(crate) fn add_point_force(model: &Model, ws: &Workspace, body: BodyIndex, p: &Vector3<f64>, f: &Vector3<f64>, out: &mut [f64]) {
    for &ji in model.support(body) {
        let r = p - ws.o_m[ji];
        // f · (ω × r + v) = ω · (r × f) + v · f
        let rxf = r.cross(f);
        for col in &ws.columns[ji] {
            out[col.coord] += col.w.dot(&rxf) + col.v.dot(f);
        }
    }
}

/// Chain rule of the model's coupler constraints applied to a gradient
/// row: each dependent entry is added to its independent coordinate's entry
/// times `scale · f'(q_independent)` and zeroed (last coupler first, as
/// [`sinew_model::jacobian::fold_couplers`]).
pub fn fold_couplers_row(model: &Model, q: &[f64], row: &mut [f64]) {
    for c in model.couplers().iter().rev() {
        let g = c.scale_factor * c.function.deriv(q[c.independent]);
        let dep = row[c.dependent];
        row[c.independent] += dep * g;
        row[c.dependent] = 0.0;
    }
}

/// OpenSim's `computeMomentArm` with coupler constraints: about an
/// independent coordinate it is the folded value ([`fold_couplers_row`]:
/// `r_i + Σ_d g_d r_d`, `g_d = scale · f'(q_i)`), and about a dependent
/// coordinate `d` it is the moment arm per unit motion of `d` along the
/// constraint, `r_i(folded) / g_d` (0 where `g_d = 0`, where OpenSim's value
/// is undefined). Couplers with a coupler-dependent independent coordinate
/// (chains) are folded last-first as in [`fold_couplers_row`]; the
/// dependent entries then use the fully folded independent value.
pub fn to_opensim_coupled_moment_arms(model: &Model, q: &[f64], row: &mut [f64]) {
    fold_couplers_row(model, q, row);
    for c in model.couplers() {
        let g = c.scale_factor * c.function.deriv(q[c.independent]);
        row[c.dependent] = if g != 0.0 { row[c.independent] / g } else { 0.0 };
    }
}

/// `E` of each `ScapulothoracicJoint` at the current pose: OpenSim's
/// generalized speeds of the joint's three ellipsoid angles are the angular
/// velocity of the ellipsoid mobiliser expressed in its frame `F₀ = F·R_z(π/2)`
/// (Simbody `MobilizedBody::Ellipsoid`), not the Euler-angle rates:
/// `u = E q̇` with `E_ij = f₀ᵢ · ωⱼ` (`f₀ᵢ` the axes of `F₀`, `ωⱼ` the angular
/// velocity per unit rate of angle `j`, both in ground). Winging and every
/// other OpenSim coordinate have `u = q̇`.
fn scapulothoracic_e(model: &Model, ws: &Workspace, mut each: impl FnMut([CoordIndex; 3], nalgebra::Matrix3<f64>)) {
    use sinew_model::JointKind;
    let quarter = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
    for (ji, joint) in model.joints().iter().enumerate() {
        if !matches!(joint.kind, JointKind::Scapulothoracic(_)) {
            continue;
        }
        let x_gf = ws.x_gb[joint.parent] * joint.x_parent_f;
        let f0 = x_gf.rotation.to_rotation_matrix() * quarter;
        let coords = [joint.coordinates[0], joint.coordinates[1], joint.coordinates[2]];
        let mut e = nalgebra::Matrix3::zeros();
        for (j, c) in coords.iter().enumerate() {
            if let Some(col) = ws.columns[ji].iter().find(|col| col.coord == *c) {
                for i in 0..3 {
                    e[(i, j)] = f0.matrix().column(i).dot(&col.w);
                }
            }
        }
        each(coords, e);
    }
}

/// Re-express a row of moment arms (or any generalised forces) `τ_q` in the
/// basis of OpenSim's generalized speeds, `τ_u = E⁻ᵀ τ_q` — what OpenSim's
/// `computeMomentArm` reports for the `ScapulothoracicJoint` ellipsoid
/// coordinates (see `scapulothoracic_e`). Other coordinates are unchanged.
pub fn to_opensim_speed_basis(model: &Model, ws: &Workspace, row: &mut [f64]) {
    scapulothoracic_e(model, ws, |c, e| {
        if let Some(inv_t) = e.transpose().try_inverse() {
            let tau = inv_t * Vector3::new(row[c[0]], row[c[1]], row[c[2]]);
            for k in 0..3 {
                row[c[k]] = tau[k];
            }
        }
    });
}

/// Coordinate rates from OpenSim generalized speeds: `q̇ = E⁻¹ u` for the
/// `ScapulothoracicJoint` ellipsoid angles, `q̇ = u` elsewhere.
pub fn qdot_from_opensim_speeds(model: &Model, ws: &Workspace, u: &[f64], qdot: &mut [f64]) {
    qdot.copy_from_slice(u);
    scapulothoracic_e(model, ws, |c, e| {
        if let Some(inv) = e.try_inverse() {
            let v = inv * Vector3::new(u[c[0]], u[c[1]], u[c[2]]);
            for k in 0..3 {
                qdot[c[k]] = v[k];
            }
        }
    });
}
