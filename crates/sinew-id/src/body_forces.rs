//! OpenSim's "equivalent body forces at joints" (InverseDynamicsTool
//! `joints_to_report_body_forces`, `Joint::calcEquivalentSpatialForce`):
//! for a joint with generalised forces `f` (its coordinates' ID values, in
//! OpenSim's speed space), the spatial force on the child at the joint's
//! `M` origin that produces them through the joint's motion subspace
//! `H_FM` (columns `(ω, v)` per generalised speed, in the parent joint frame
//! `F`):
//!
//! ```text
//! F_v = pinv(H_vᵀ) f        F_ω = pinv(H_ωᵀ) f           (minimum-norm least squares)
//! f_v = H_vᵀ F_v            f_ω = H_ωᵀ F_ω
//! ```
//!
//! then whichever of force and torque is "more effective" (`|f_x|/|F_x|`)
//! accounts for `f` first and the other the remainder (`F_v = pinv(H_vᵀ)(f −
//! f_ω)` or `F_ω = pinv(H_ωᵀ)(f − f_v)`); both are re-expressed in ground.
//! This is not the joint's reaction load (which needs every force on the
//! distal bodies); it is OpenSim's output, reproduced for comparison.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use sinew_model::{Model, Workspace};

/// Simbody's `SignificantReal` (ε^(7/8)).
const SIGNIFICANT: f64 = 1.8189894035458617e-14;

/// `pinv(a) b` by SVD (singular values below 1e-12 of the largest are
/// dropped); zero when `a` has no rank.
fn pinv_solve(a: &DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    let svd = a.clone().svd(true, true);
    let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
    if smax <= 0.0 {
        return DVector::zeros(a.ncols());
    }
    svd.solve(b, 1e-12 * smax).unwrap_or_else(|_| DVector::zeros(a.ncols()))
}

/// The equivalent (force, moment) in ground, N and N·m, of joint `joint`
/// under generalised forces `tau` (all model coordinates, OpenSim's speed
/// space), with `ws` holding the kinematics of the frame. For ball-type
/// joints pass their first three coordinates in `ang` (see
/// `crate::tool::angular_velocity_joints`): their speeds are the angular
/// velocity in `F`, so `H` is taken per speed, `H_u = H_q A⁻¹`.
pub fn equivalent_body_force(model: &Model, ws: &Workspace, joint: usize, tau: &[f64], ang: Option<&nalgebra::Matrix3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let j = &model.joints()[joint];
    let coords = &j.coordinates;
    let nu = coords.len();
    if nu == 0 {
        return (Vector3::zeros(), Vector3::zeros());
    }
    let r_gf: Matrix3<f64> = (ws.x_gb[j.parent].rotation * j.x_parent_f.rotation).to_rotation_matrix().into_inner();
    // H columns per coordinate rate, in F.
    let mut hw = vec![Vector3::zeros(); nu];
    let mut hv = vec![Vector3::zeros(); nu];
    for col in &ws.columns[joint] {
        if let Some(k) = coords.iter().position(|&c| c == col.coord) {
            hw[k] += r_gf.transpose() * col.w;
            hv[k] += r_gf.transpose() * col.v;
        }
    }
    if let Some(a) = ang
        && let Some(ainv) = a.try_inverse()
    {
        let (w0, v0) = (hw.clone(), hv.clone());
        for jn in 0..3 {
            hw[jn] = (0..3).map(|k| w0[k] * ainv[(k, jn)]).sum();
            hv[jn] = (0..3).map(|k| v0[k] * ainv[(k, jn)]).sum();
        }
    }
    let f = DVector::from_iterator(nu, coords.iter().map(|&c| tau[c]));
    let hwt = DMatrix::from_fn(nu, 3, |r, c| hw[r][c]);
    let hvt = DMatrix::from_fn(nu, 3, |r, c| hv[r][c]);
    let mut fv = pinv_solve(&hvt, &f);
    let mut fw = pinv_solve(&hwt, &f);
    let gv = &hvt * &fv;
    let gw = &hwt * &fw;
    if gv.norm() > SIGNIFICANT && gw.norm() > SIGNIFICANT {
        if gw.norm() / fw.norm() > gv.norm() / fv.norm() {
            fv = pinv_solve(&hvt, &(&f - &gw));
        } else {
            fw = pinv_solve(&hwt, &(&f - &gv));
        }
    }
    let to_g = |x: &DVector<f64>| r_gf * Vector3::new(x[0], x[1], x[2]);
    (to_g(&fv), to_g(&fw))
}
