//! Forward kinematics against OpenSim 4.6.
//!
//! References: `tests/data/fk/<model>.json`, made by
//! `tools/opensim_ref/fk_refs.py` with the `opensim` 4.6 Python package: the
//! default pose plus 20 random in-range coordinate vectors per model, with
//! every body pose and marker position in ground. Tolerance 1e-9 m for
//! positions and 1e-9 for rotation-matrix entries (both are computed in
//! double precision from the same closed forms; splines included).

use std::path::Path;

use sinew_model::{MotionType, Workspace};

fn check_model(model_file: &str, reference: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = sinew_io::osim::load(&root.join(model_file)).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(root.join(reference)).unwrap();
    let r: serde_json::Value = serde_json::from_str(&text).unwrap();
    let names: Vec<&str> = r["coordinates"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    // Same coordinates in the same order as OpenSim's CoordinateSet.
    let ours: Vec<&str> = model.coordinates().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(ours, names, "{model_file}: coordinate order");
    // Same motion types.
    for (c, mt) in model.coordinates().iter().zip(r["coordinate_motion_types"].as_array().unwrap()) {
        let want = match mt.as_str().unwrap() {
            "rotational" => MotionType::Rotational,
            "translational" => MotionType::Translational,
            _ => MotionType::Coupled,
        };
        assert_eq!(c.motion_type, want, "{model_file}: motion type of {}", c.name);
    }
    let bodies: Vec<sinew_model::BodyIndex> =
        r["bodies"].as_array().unwrap().iter().map(|b| model.body_index(b.as_str().unwrap()).unwrap_or_else(|| panic!("body {b} missing"))).collect();
    let markers: Vec<usize> =
        r["markers"].as_array().unwrap().iter().map(|m| model.marker_index(m.as_str().unwrap()).unwrap_or_else(|| panic!("marker {m} missing"))).collect();
    let mut ws = Workspace::new(&model);
    let mut worst_p: f64 = 0.0;
    let mut worst_r: f64 = 0.0;
    let samples = r["samples"].as_array().unwrap();
    assert!(samples.len() >= 21);
    for s in samples {
        let q: Vec<f64> = s["q"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        ws.forward_kinematics(&model, &q).unwrap();
        for (k, &bi) in bodies.iter().enumerate() {
            let row: Vec<f64> = s["bodies"][k].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            let x = &ws.x_gb[bi];
            for i in 0..3 {
                worst_p = worst_p.max((x.translation.vector[i] - row[i]).abs());
            }
            let rm = x.rotation.to_rotation_matrix();
            for i in 0..3 {
                for j in 0..3 {
                    worst_r = worst_r.max((rm[(i, j)] - row[3 + 3 * i + j]).abs());
                }
            }
        }
        for (k, &mi) in markers.iter().enumerate() {
            let m = &model.markers()[mi];
            let p = ws.point_in_ground(m.body, &m.location_m);
            for i in 0..3 {
                worst_p = worst_p.max((p[i] - s["markers"][k][i].as_f64().unwrap()).abs());
            }
        }
    }
    eprintln!("{model_file}: max |Δp| = {worst_p:.2e} m, max |ΔR| = {worst_r:.2e}");
    assert!(worst_p < 1e-9, "{model_file}: position error {worst_p:e} m");
    assert!(worst_r < 1e-9, "{model_file}: rotation error {worst_r:e}");
}

#[test]
fn arm26() {
    check_model("tests/data/models/arm26/arm26.osim", "tests/data/fk/arm26.json");
}

#[test]
fn arm26_v30000() {
    check_model("tests/data/models/arm26/arm26_v30000.osim", "tests/data/fk/arm26_v30000.json");
}

#[test]
fn arm26_idtest_v10901() {
    check_model("tests/data/models/arm26/arm26_IDtest_v10901.osim", "tests/data/fk/arm26_IDtest_v10901.json");
}

#[test]
fn gait10dof18musc() {
    check_model("tests/data/models/gait10dof18musc/gait10dof18musc.osim", "tests/data/fk/gait10dof18musc.json");
}

#[test]
fn gait10dof18musc_subject01() {
    check_model("tests/data/models/gait10dof18musc/subject01.osim", "tests/data/fk/subject01.json");
}

#[test]
fn gait10dof18musc_spring() {
    check_model("tests/data/models/gait10dof18musc_spring_so/subject01_adjusted_spring.osim", "tests/data/fk/subject01_adjusted_spring.json");
}

#[test]
fn gait2392() {
    check_model("tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim", "tests/data/fk/subject01_simbody_adjusted_StaticOp.json");
}

#[test]
fn thoracoscapular() {
    check_model("tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim", "tests/data/fk/ThoracoscapularShoulderModel.json");
}

/// One of each joint type (Pin, Slider, Universal, Gimbal, Ball, Free,
/// Planar, Weld, Custom with GCVSpline/Polynomial/PiecewiseLinear axes) with
/// oblique offset frames, written by OpenSim 4.6 itself
/// (`tools/opensim_ref/joint_types_ref.py`).
#[test]
fn every_joint_type() {
    check_model("tests/data/joints/all_joint_types.osim", "tests/data/joints/all_joint_types_fk.json");
}
