//! OpenSim's `ScapulothoracicJoint` (Seth et al. 2016): the scapula glides
//! on an ellipsoid fixed in the thorax, with four rotational coordinates
//! `q = (abduction, elevation, upward rotation, winging)`.
//!
//! # Kinematics
//!
//! OpenSim builds the joint from two Simbody mobilisers in series between
//! the joint's parent frame `F` (thorax) and child frame `M` (scapula):
//! an *ellipsoid* mobiliser carrying an intermediate massless frame `B`,
//! then a *pin* (winging) from `B` to `M`. With `Q = R_z(π/2)` (OpenSim
//! turns the ellipsoid frame a quarter turn about `F`'s z axis so that
//! positive abduction and elevation point the intended way, and swaps the
//! x/y radii accordingly), everything can be written directly in `F`:
//!
//! ```text
//! R_FB = Q · R_x(q₁) R_y(q₂) R_z(q₃) · Qᵀ
//!      = R_{y_F}(q₁) · R_{−x_F}(q₂) · R_z(q₃)       (body-fixed sequence)
//! n    = R_FB e_z                                    (B's z axis in F)
//! p_FB = r ∘ n = (r_x n_x, r_y n_y, r_z n_z)         (r = ellipsoid radii)
//! ```
//!
//! `p_FB` lies on the ellipsoid `Σ (x_i / r_i)² = 1` for all `q₁, q₂`;
//! `q₃` spins `B` about `n`. (As in Simbody's ellipsoid mobiliser, `n` is
//! the surface normal only for a sphere; for an ellipsoid the point is the
//! one with *parametric* direction `n`.) At `q = 0`, `B` is aligned with `F`
//! at `(0, 0, r_z)`.
//!
//! Winging is a rotation by `q₄` about the unit axis
//! `d = (−sin θ, cos θ, 0)` through the point `o = (o_x, o_y, 0)`, both in
//! `B` (`θ` = `scapula_winging_axis_direction`, `(o_x, o_y)` =
//! `scapula_winging_axis_origin`; `d` lies in the plane tangent to the
//! ellipsoid, `θ = 0` is `B`'s y axis):
//!
//! ```text
//! R_BM = R_d(q₄),   p_BM = o − R_d(q₄) o
//! R_FM = R_FB R_BM,  p_FM = p_FB + R_FB p_BM
//! ```
//!
//! # Motion subspace (in `F`, per unit `q̇ₖ`)
//!
//! ```text
//! ω₁ = Q e_x = e_y,  ω₂ = Q R_x(q₁) e_y,  ω₃ = n,  ω₄ = R_FB d
//! vₖ = r ∘ (ωₖ × n) + ωₖ × (R_FB p_BM)         k = 1, 2, 3
//! v₄ = ω₄ × (p_FM − (p_FB + R_FB o))           (rotation about the axis)
//! ```
//!
//! (`v₃` reduces to `ω₃ × R_FB p_BM` since `ω₃ ∥ n`.)
//!
//! References: Seth A, Matias R, Veloso AP, Delp SL (2016) "A biomechanical
//! model of the scapulothoracic joint to accurately capture scapular
//! kinematics during shoulder movements", PLoS ONE 11(1): e0141028;
//! opensim-core `ScapulothoracicJoint.cpp`; Simbody
//! `RigidBodyNodeSpec_Ellipsoid.h` (ellipsoid mobiliser, Euler-angle mode,
//! which OpenSim uses).

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::model::ScapulothoracicParams;

/// Motion-subspace columns `(ωₖ, vₖ)` in `F`, one per coordinate.
pub type SubspaceColumns = [(Vector3<f64>, Vector3<f64>); 4];

/// `X_FM(q)` and the motion-subspace columns `(ω, v)` in `F` per coordinate
/// (abduction, elevation, upward rotation, winging), as documented in the
/// module header. `q` in rad; radii and winging-axis origin in m.
pub fn x_fm(p: &ScapulothoracicParams, q: [f64; 4]) -> (Isometry3<f64>, SubspaceColumns) {
    let r = p.thoracic_ellipsoid_radii_m;
    let [q1, q2, q3, q4] = q;
    let (s1, c1) = q1.sin_cos();

    // Q = R_z(π/2): (x, y, z) ↦ (−y, x, z).
    let quarter = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let r_ell = Rotation3::from_axis_angle(&Vector3::x_axis(), q1)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), q2)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), q3);
    let r_fb = quarter * r_ell.matrix() * quarter.transpose();
    let n: Vector3<f64> = r_fb.column(2).into_owned();
    let p_fb = r.component_mul(&n);

    // Winging axis in B.
    let theta = p.scapula_winging_axis_direction_rad;
    let d = Unit::new_unchecked(Vector3::new(-theta.sin(), theta.cos(), 0.0));
    let o = Vector3::new(p.scapula_winging_axis_origin_m[0], p.scapula_winging_axis_origin_m[1], 0.0);
    let r_bm = Rotation3::from_axis_angle(&d, q4);
    let p_bm = o - r_bm * o;

    let r_fm = r_fb * r_bm.matrix();
    let arm = r_fb * p_bm; // B origin → M origin, in F
    let p_fm = p_fb + arm;

    // Angular-velocity directions of the ellipsoid angles, in F.
    let w1 = quarter * Vector3::x();
    let w2 = quarter * Vector3::new(0.0, c1, s1);
    let w3 = n;
    let w4 = r_fb * d.into_inner();
    let ell_col = |w: Vector3<f64>| (w, r.component_mul(&w.cross(&n)) + w.cross(&arm));
    let axis_point = p_fb + r_fb * o;
    let cols = [ell_col(w1), ell_col(w2), ell_col(w3), (w4, w4.cross(&(p_fm - axis_point)))];

    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r_fm));
    (Isometry3::from_parts(Translation3::from(p_fm), rot), cols)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::Value;

    /// From `tools/opensim_ref/fk_refs.py`: full coordinate ranges.
    const REF_FK: &str = include_str!("../tests/data/fk/scapulothoracic_xfm.json");
    const REF_WINGING: &str = include_str!("../tests/data/fk/scapulothoracic_xfm_winging.json");

    struct Sample {
        q: [f64; 4],
        position_m: Vector3<f64>,
        rotation: Matrix3<f64>,
    }

    fn nums(v: &Value) -> Vec<f64> {
        v.as_array().expect("array").iter().map(|x| x.as_f64().expect("number")).collect()
    }

    /// Parameters (as OpenSim reports them) and samples of the reference file
    /// written by `tools/opensim_ref/scapulothoracic_xfm.py` (edited winging
    /// axis and radii).
    fn load(text: &str) -> (ScapulothoracicParams, Vec<Sample>) {
        let v: Value = serde_json::from_str(text).expect("reference JSON");
        let pr = &v["params"];
        let radii = nums(&pr["thoracic_ellipsoid_radii_x_y_z"]);
        let origin = nums(&pr["scapula_winging_axis_origin"]);
        let params = ScapulothoracicParams {
            thoracic_ellipsoid_radii_m: Vector3::new(radii[0], radii[1], radii[2]),
            scapula_winging_axis_origin_m: [origin[0], origin[1]],
            scapula_winging_axis_direction_rad: pr["scapula_winging_axis_direction"].as_f64().unwrap(),
        };
        let names: Vec<&str> = v["coordinates"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
        assert_eq!(names, ["scapula_abduction", "scapula_elevation", "scapula_upward_rot", "scapula_winging"]);
        let samples = v["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                let q = [0, 1, 2, 3].map(|k| s["q"][names[k]].as_f64().unwrap());
                let pos = nums(&s["position_m"]);
                let rot = nums(&s["rotation_row_major"]);
                Sample { q, position_m: Vector3::new(pos[0], pos[1], pos[2]), rotation: Matrix3::from_row_slice(&rot) }
            })
            .collect();
        (params, samples)
    }

    /// The `fk_refs.py` layout: `joint_properties_as_loaded`, and per sample
    /// `q` (array in `coordinates` order) and `X_FM` = `[p, R row-major]`.
    fn load_fk(text: &str) -> (ScapulothoracicParams, Vec<Sample>) {
        let v: Value = serde_json::from_str(text).expect("reference JSON");
        assert_eq!(v["joint_type"], "ScapulothoracicJoint");
        let names: Vec<&str> = v["coordinates"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
        assert_eq!(names, ["scapula_abduction", "scapula_elevation", "scapula_upward_rot", "scapula_winging"]);
        let pr = &v["joint_properties_as_loaded"];
        let radii = nums(&pr["thoracic_ellipsoid_radii_x_y_z"]);
        let origin = nums(&pr["scapula_winging_axis_origin"]);
        let params = ScapulothoracicParams {
            thoracic_ellipsoid_radii_m: Vector3::new(radii[0], radii[1], radii[2]),
            scapula_winging_axis_origin_m: [origin[0], origin[1]],
            scapula_winging_axis_direction_rad: pr["scapula_winging_axis_direction"].as_f64().unwrap(),
        };
        let samples = v["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                let q = nums(&s["q"]);
                let x = nums(&s["X_FM"]);
                Sample { q: [q[0], q[1], q[2], q[3]], position_m: Vector3::new(x[0], x[1], x[2]), rotation: Matrix3::from_row_slice(&x[3..12]) }
            })
            .collect();
        (params, samples)
    }

    /// Largest |position error| (m) and |rotation-matrix entry error| over
    /// the reference samples.
    fn max_errors((params, samples): (ScapulothoracicParams, Vec<Sample>)) -> (f64, f64, usize) {
        let (mut ep, mut er) = (0.0f64, 0.0f64);
        for s in &samples {
            let (x, _) = x_fm(&params, s.q);
            ep = ep.max((x.translation.vector - s.position_m).amax());
            er = er.max((x.rotation.to_rotation_matrix().into_inner() - s.rotation).amax());
        }
        (ep, er, samples.len())
    }

    #[test]
    fn x_fm_matches_opensim_full_ranges() {
        let (ep, er, n) = max_errors(load_fk(REF_FK));
        assert_eq!(n, 51);
        eprintln!("max |Δp| = {ep:e} m, max |ΔR| = {er:e}");
        assert!(ep < 1e-9 && er < 1e-9, "position {ep:e} m, rotation {er:e}");
    }

    #[test]
    fn x_fm_matches_opensim_with_winging_axis_offset() {
        let (ep, er, n) = max_errors(load(REF_WINGING));
        assert_eq!(n, 51);
        eprintln!("max |Δp| = {ep:e} m, max |ΔR| = {er:e}");
        assert!(ep < 1e-9 && er < 1e-9, "position {ep:e} m, rotation {er:e}");
    }

    /// Central differences of X_FM: skew(ω) = dR/dq·Rᵀ, v = dp/dq.
    fn fd_column(p: &ScapulothoracicParams, q: [f64; 4], k: usize, h: f64) -> (Vector3<f64>, Vector3<f64>) {
        let mut qp = q;
        let mut qm = q;
        qp[k] += h;
        qm[k] -= h;
        let (xp, _) = x_fm(p, qp);
        let (xm, _) = x_fm(p, qm);
        let (x0, _) = x_fm(p, q);
        let rp = xp.rotation.to_rotation_matrix().into_inner();
        let rm = xm.rotation.to_rotation_matrix().into_inner();
        let r0 = x0.rotation.to_rotation_matrix().into_inner();
        let s = (rp - rm) / (2.0 * h) * r0.transpose();
        let w = Vector3::new(s[(2, 1)] - s[(1, 2)], s[(0, 2)] - s[(2, 0)], s[(1, 0)] - s[(0, 1)]) / 2.0;
        let v = (xp.translation.vector - xm.translation.vector) / (2.0 * h);
        (w, v)
    }

    #[test]
    fn motion_subspace_matches_finite_differences() {
        let mut ew = 0.0f64;
        let mut ev = 0.0f64;
        for (params, samples) in [load(REF_WINGING), load_fk(REF_FK)] {
            for s in &samples {
                let (_, cols) = x_fm(&params, s.q);
                for (k, (w, v)) in cols.iter().enumerate() {
                    let (wf, vf) = fd_column(&params, s.q, k, 1e-6);
                    ew = ew.max((w - wf).amax());
                    ev = ev.max((v - vf).amax());
                }
            }
        }
        eprintln!("finite differences: max |Δω| = {ew:e}, max |Δv| = {ev:e}");
        assert!(ew < 1e-6 && ev < 1e-6, "ω {ew:e} rad, v {ev:e} m");
    }

    /// Closed form: with no winging offset the M origin lies on the
    /// ellipsoid; at q = 0 M is aligned with F at (0, 0, r_z); for a sphere
    /// M's z axis is the outward normal.
    #[test]
    fn origin_on_ellipsoid_and_reference_pose() {
        let (params, samples) = load_fk(REF_FK);
        let r = params.thoracic_ellipsoid_radii_m;
        for s in &samples {
            let q = [s.q[0], s.q[1], s.q[2], 0.0];
            let (x, _) = x_fm(&params, q);
            let e = x.translation.vector.component_div(&r).norm_squared() - 1.0;
            assert!(e.abs() < 1e-12, "{e:e}");
        }
        let (x0, _) = x_fm(&params, [0.0; 4]);
        assert!((x0.translation.vector - Vector3::new(0.0, 0.0, r.z)).amax() < 1e-15);
        assert!(x0.rotation.angle() < 1e-15);

        let sphere = ScapulothoracicParams { thoracic_ellipsoid_radii_m: Vector3::repeat(0.1), ..params };
        let (x, _) = x_fm(&sphere, [0.4, -0.3, 0.2, 0.0]);
        let z = x.rotation * Vector3::z();
        assert!((x.translation.vector - 0.1 * z).amax() < 1e-15);
    }
}
