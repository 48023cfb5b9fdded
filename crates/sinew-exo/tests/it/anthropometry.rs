//! The anthropometric model against de Leva (1996) Table 4, its `.osim`
//! export, and uniform scaling against dynamic similarity.

use std::path::PathBuf;

use nalgebra::Vector3;
use sinew_exo::anthropometry::{self, Segment, Sex};
use sinew_id::InverseDynamics;
use sinew_model::MotionType;

fn data(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(p)
}

/// de Leva's table is self-consistent: the segment masses of a whole body
/// (head, trunk, 2 × arm, forearm, hand, thigh, shank, foot) sum to 100 %,
/// and the three trunk sub-segments make up the whole trunk in mass and
/// length.
#[test]
fn table_sums() {
    for sex in [Sex::Male, Sex::Female] {
        let r = |n: &str| anthropometry::table_row(sex, n).unwrap();
        let total = r("head").mass_pct
            + r("trunk").mass_pct
            + 2.0 * (r("upper_arm").mass_pct + r("forearm").mass_pct + r("hand").mass_pct + r("thigh").mass_pct + r("shank").mass_pct + r("foot").mass_pct);
        // The published percentages are rounded to 0.01 %.
        assert!((total - 100.0).abs() <= 0.011, "{sex:?}: {total} %");
        let sub = r("upper_trunk").mass_pct + r("middle_trunk").mass_pct + r("lower_trunk").mass_pct;
        assert!((sub - r("trunk").mass_pct).abs() < 1e-9, "{sex:?}: {sub}");
        let len = r("upper_trunk").length_mm + r("middle_trunk").length_mm + r("lower_trunk").length_mm;
        assert!((len - r("trunk").length_mm).abs() < 0.05, "{sex:?}: {len} mm");
    }
}

/// Lumping the upper, middle and lower trunk (stacked CERV → MIDH) with
/// `Segment::combine` reproduces de Leva's whole-trunk row: radii of
/// gyration to 0.05 percentage points for both sexes, the CoM to 0.01 pp
/// (female) and 0.5 pp (male: the published whole-trunk CoM, 51.38 %, lies
/// 3 mm from its sub-segments' composite, 51.88 %).
#[test]
fn trunk_subsegments_make_the_trunk() {
    for (sex, com_tol) in [(Sex::Male, 0.51), (Sex::Female, 0.01)] {
        let body_mass = 70.0;
        let mut parts = Vec::new();
        let mut top = 0.0; // distance below CERV, m
        for n in ["upper_trunk", "middle_trunk", "lower_trunk"] {
            let r = anthropometry::table_row(sex, n).unwrap();
            let l = r.length_mm / 1000.0;
            parts.push(Segment::from_row(r, l, body_mass, Vector3::new(0.0, -(top + r.com_pct / 100.0 * l), 0.0), false));
            top += l;
        }
        let c = Segment::combine(&parts);
        let t = anthropometry::table_row(sex, "trunk").unwrap();
        let l = t.length_mm / 1000.0;
        assert!((c.mass_kg - t.mass_pct / 100.0 * body_mass).abs() < 1e-12);
        let com_pct = -c.com_m.y / l * 100.0;
        assert!((com_pct - t.com_pct).abs() < com_tol, "{sex:?}: CoM {com_pct} % vs {} %", t.com_pct);
        let r = |i: f64| (i / c.mass_kg).sqrt() / l * 100.0;
        let i = c.inertia_kgm2;
        for (got, want, axis) in
            [(r(i[(0, 0)]), t.r_sag_pct, "sagittal"), (r(i[(2, 2)]), t.r_trans_pct, "transverse"), (r(i[(1, 1)]), t.r_long_pct, "longitudinal")]
        {
            assert!((got - want).abs() < 0.05, "{sex:?} {axis}: {got} % vs {want} %");
        }
    }
}

/// The built model: masses, centres of mass and inertias are the table's
/// percentages of the subject's mass and stature; the standing pose puts
/// the soles on the floor; the Fig. 1 degrees of freedom are there.
#[test]
fn model_from_stature_and_mass() {
    let (h, m) = (1.75, 75.0);
    let a = anthropometry::build(h, m, Sex::Male).unwrap();
    let model = &a.model;
    assert!((model.total_mass_kg() - m).abs() < 1e-9, "{}", model.total_mass_kg());
    let s = h / 1.741;
    let b = |n: &str| &model.bodies()[model.body_index(n).unwrap()];
    // Thigh: 14.16 % of the mass, CoM 40.95 % of 422.2 mm below the hip, r = 32.9 / 14.9 %.
    let th = b("femur_r");
    let l = 0.4222 * s;
    assert!((th.mass_kg - 0.1416 * m).abs() < 1e-12);
    assert!((th.mass_center_m.y + 0.4095 * l).abs() < 1e-12);
    assert!((th.inertia_com[(2, 2)] - th.mass_kg * (0.329 * l).powi(2)).abs() < 1e-12);
    assert!((th.inertia_com[(1, 1)] - th.mass_kg * (0.149 * l).powi(2)).abs() < 1e-12);
    // Shank 4.33 %, foot 1.37 %, pelvis = lower trunk 11.17 %.
    assert!((b("tibia_l").mass_kg - 0.0433 * m).abs() < 1e-12);
    assert!((b("calcn_r").mass_kg - 0.0137 * m).abs() < 1e-12);
    assert!((b("pelvis").mass_kg - 0.1117 * m).abs() < 1e-12);
    // Torso = middle + upper trunk + head + arms = 49.11 % (Gurchiek's
    // "customUpperBodyLBM1" from the same table lists 0.4911).
    assert!((b("torso").mass_kg - 0.4911 * m).abs() < 1e-9, "{}", b("torso").mass_kg);
    // Degrees of freedom: hip 3, knee 1, ankle 2, waist 1 per the paper's Fig. 1 (+ 6 for the pelvis).
    let dof = |j: &str| model.joints()[model.joint_index(j).unwrap()].coordinates.len();
    assert_eq!((dof("hip_r"), dof("knee_r"), dof("ankle_r"), dof("waist"), dof("ground_pelvis")), (3, 1, 2, 1, 6));
    assert_eq!(model.nq(), 19);
    // Standing: the heel (calcn origin, on the sole) at y = 0; ankle at 0.039 H.
    let mut ws = sinew_model::Workspace::new(model);
    ws.forward_kinematics(model, &model.default_q()).unwrap();
    for foot in ["calcn_r", "calcn_l"] {
        let y = ws.x_gb[model.body_index(foot).unwrap()].translation.vector.y;
        assert!(y.abs() < 1e-12, "{foot} at {y}");
    }
    let ankle = ws.point_in_ground(model.body_index("tibia_r").unwrap(), &Vector3::new(0.0, -a.dims.shank_m, 0.0));
    assert!((ankle.y - 0.039 * h).abs() < 1e-12);
    // Vertex: ankle height + shank + thigh + lower, middle, upper trunk + head.
    let v = 0.039 * h + (440.3 + 422.2 + 145.7 + 215.5 + 242.1 + 242.9) / 1000.0 * s;
    assert!((a.dims.vertex_height_m - v).abs() < 1e-12);
    // The stature estimate from the leg inverts the construction.
    let est = anthropometry::estimate_stature_m(model, "femur_r", "calcn_r", Sex::Male);
    assert!(est.is_ok());
    let d_leg = anthropometry::estimate_stature_m(model, "femur_r", "tibia_r", Sex::Male).unwrap();
    // femur→tibia origins is only the thigh: (422.2/862.5) of the leg.
    assert!((d_leg - h * 422.2 / 862.5).abs() < 1e-9, "{d_leg}");
    // Bad input.
    assert!(anthropometry::build(0.2, 75.0, Sex::Male).is_err());
    assert!(anthropometry::build(1.75, -1.0, Sex::Male).is_err());
}

/// Export to `.osim` and read back with Sinew's loader: same bodies, and
/// the same forward kinematics at random poses.
#[test]
fn osim_export_round_trip() {
    let a = anthropometry::build(1.68, 62.0, Sex::Female).unwrap();
    let dir = std::env::temp_dir().join(format!("sinew-exo-osim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("f.osim");
    sinew_exo::osim_export::write(&a.model, "test", &p).unwrap();
    let back = sinew_io::osim::load(&p).unwrap();
    assert_eq!(back.nq(), a.model.nq());
    let mut w1 = sinew_model::Workspace::new(&a.model);
    let mut w2 = sinew_model::Workspace::new(&back);
    for k in 0..10 {
        let q: Vec<f64> = (0..a.model.nq()).map(|i| ((i * 7 + k * 13) % 11) as f64 / 11.0 - 0.5).collect();
        let mut q2 = vec![0.0; back.nq()];
        for (i, c) in a.model.coordinates().iter().enumerate() {
            q2[back.coordinate_index(&c.name).unwrap()] = q[i];
        }
        w1.forward_kinematics(&a.model, &q).unwrap();
        w2.forward_kinematics(&back, &q2).unwrap();
        for (bi, b) in a.model.bodies().iter().enumerate().skip(1) {
            let bj = back.body_index(&b.name).unwrap();
            let d = (w1.x_gb[bi].translation.vector - w2.x_gb[bj].translation.vector).norm();
            let r = (w1.x_gb[bi].rotation.to_rotation_matrix().matrix() - w2.x_gb[bj].rotation.to_rotation_matrix().matrix()).norm();
            assert!(d < 1e-12 && r < 1e-12, "{}: {d:e} m, {r:e}", b.name);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Uniform scaling obeys dynamic similarity: with lengths × s_L, masses ×
/// s_m, time × √s_L (so q̇ × 1/√s_L, q̈ × 1/s_L for angles; translations
/// × s_L, their rates × √s_L, accelerations × 1) and external forces × s_m,
/// every rotational generalised force scales by s_m·s_L and every
/// translational one by s_m. gait10dof's knee has spline translations, so
/// this checks the scaled joint functions too.
#[test]
fn uniform_scaling_is_dynamically_similar() {
    let model = sinew_io::osim::load(&data("models/gait10dof18musc/subject01.osim")).unwrap();
    let (sl, sm) = (0.9863, 1.0331);
    let scaled = anthropometry::scale_model(&model, sl, sm).unwrap();
    assert!((scaled.total_mass_kg() - sm * model.total_mass_kg()).abs() < 1e-9);
    let c = sl.sqrt();
    let nq = model.nq();
    let mut id0 = InverseDynamics::new(&model);
    let mut id1 = InverseDynamics::new(&scaled);
    let foot = model.body_index("calcn_r").unwrap();
    for k in 0..10 {
        let f = |i: usize, a: f64| ((i * 31 + k * 17) % 23) as f64 / 23.0 * 2.0 * a - a;
        let q: Vec<f64> = (0..nq).map(|i| f(i, 0.8) + model.coordinates()[i].default_value).collect();
        let qd: Vec<f64> = (0..nq).map(|i| f(i + 5, 2.0)).collect();
        let qdd: Vec<f64> = (0..nq).map(|i| f(i + 9, 10.0)).collect();
        let tr: Vec<bool> = model.coordinates().iter().map(|c| c.motion_type == MotionType::Translational).collect();
        let q1: Vec<f64> = (0..nq).map(|i| if tr[i] { q[i] * sl } else { q[i] }).collect();
        let qd1: Vec<f64> = (0..nq).map(|i| if tr[i] { qd[i] * sl / c } else { qd[i] / c }).collect();
        let qdd1: Vec<f64> = (0..nq).map(|i| if tr[i] { qdd[i] } else { qdd[i] / sl }).collect();
        let force = Vector3::new(80.0, 650.0, -30.0);
        let local = Vector3::new(0.12, -0.01, 0.02);
        let mut t0 = vec![0.0; nq];
        let mut t1 = vec![0.0; nq];
        id0.set_state(&model, &q, &qd, &qdd).unwrap();
        id0.clear_loads();
        id0.add_force_at_body_point(foot, &local, &force);
        id0.solve(&model, &mut t0);
        id1.set_state(&scaled, &q1, &qd1, &qdd1).unwrap();
        id1.clear_loads();
        id1.add_force_at_body_point(foot, &(local * sl), &(force * sm));
        id1.solve(&scaled, &mut t1);
        for i in 0..nq {
            let want = if tr[i] { sm * t0[i] } else { sm * sl * t0[i] };
            assert!((t1[i] - want).abs() < 1e-9 * want.abs().max(1.0), "{}: {} vs {want}", model.coordinates()[i].name, t1[i]);
        }
    }
    assert!(anthropometry::scale_model(&model, 0.0, 1.0).is_err());
}

/// The stature estimate of the recorded subject from its leg length.
#[test]
fn subject01_stature_estimate() {
    let model = sinew_io::osim::load(&data("models/gait10dof18musc/subject01.osim")).unwrap();
    let h = anthropometry::estimate_stature_m(&model, "femur_r", "talus_r", Sex::Male).unwrap();
    // Hip centre 0.9473 m, ankle centre 0.0681 m above the floor at the default pose
    // (OpenSim 4.6 getPositionInGround): 0.8792 m of leg / (862.5 / 1741).
    let leg = (0.947275 - 0.068109f64).hypot(-0.0724378 + 0.0776002);
    assert!((h - leg / (862.5 / 1741.0)).abs() < 2e-5, "{h}");
}
