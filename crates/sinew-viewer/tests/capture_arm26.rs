//! A scene of arm26 (the repository's OpenSim model) against forward
//! kinematics and muscle paths computed directly: the skeleton's joint
//! spheres and bars land on the joint centres, muscle paths start at their
//! origin points, inputs are resampled linearly, meshes replace the
//! skeleton of their body, and the encoded positions decode within half a
//! quantisation step.

use std::path::Path;

use base64::Engine;
use nalgebra::Vector3;
use sinew_model::Workspace;
use sinew_muscle::path::{MusclePath, PathWorkspace};
use sinew_viewer::capture::{BodyMesh, Capture, Table, capture};
use sinew_viewer::scene::Shape;

fn arm26() -> sinew_model::Model {
    sinew_io::osim::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/models/arm26/arm26.osim")).unwrap()
}

fn motion(model: &sinew_model::Model) -> (Vec<f64>, Vec<Vec<f64>>) {
    let times: Vec<f64> = (0..21).map(|i| i as f64 * 0.05).collect();
    let q = times
        .iter()
        .map(|t| {
            let mut q = model.default_q();
            q[model.coordinate_index("r_shoulder_elev").unwrap()] = 0.6 * t;
            q[model.coordinate_index("r_elbow_flex").unwrap()] = 0.2 + 1.8 * t;
            q
        })
        .collect();
    (times, q)
}

#[test]
fn skeleton_and_paths_follow_forward_kinematics() {
    let model = arm26();
    let (times, q) = motion(&model);
    let names: Vec<String> = vec!["BIClong".into(), "TRIlong".into()];
    // Activations at half-frame offsets: linear ramps, so resampling is exact.
    let at: Vec<f64> = (0..22).map(|i| i as f64 * 0.05 - 0.025).collect();
    let activations = Table { times_s: at.clone(), names: names.clone(), rows: at.iter().map(|t| vec![0.5 * t + 0.1, 0.9 - 0.4 * t]).collect() };
    let c = Capture { id: "arm".into(), title: "arm".into(), times_s: times.clone(), q: q.clone(), activations: Some(activations), ..Default::default() };
    let scene = capture(&model, &c).unwrap();
    assert_eq!(scene.times_s.len(), 21);
    let mut kin = Workspace::new(&model);
    let mut pw = PathWorkspace::new();
    for (f, qf) in q.iter().enumerate() {
        kin.forward_kinematics(&model, qf).unwrap();
        for (j, joint) in model.joints().iter().enumerate() {
            // Sphere at the joint centre in the child.
            let child = &scene.bodies[joint.child];
            let centre = child.shapes.iter().find_map(|s| match s {
                Shape::Sphere { centre, .. } if (centre - joint.x_child_m.translation.vector).norm() < 1e-15 => Some(*centre),
                _ => None,
            });
            let g = child.poses[f] * nalgebra::Point3::from(centre.expect("joint sphere"));
            assert!((g.coords - kin.o_m[j]).norm() < 1e-12, "joint {} sphere off its centre", joint.name);
        }
        // The humerus bar ends at the elbow centre.
        let hum = model.body_index("r_humerus").unwrap();
        let elbow = model.joint_index("r_elbow").unwrap();
        let bar_end = scene.bodies[hum].shapes.iter().find_map(|s| if let Shape::Cylinder { b, .. } = s { Some(*b) } else { None }).unwrap();
        assert!(((scene.bodies[hum].poses[f] * nalgebra::Point3::from(bar_end)).coords - kin.o_m[elbow]).norm() < 1e-12);
        for m in &scene.muscles {
            let force = model.forces().iter().find(|x| x.name == m.name).unwrap();
            let path = MusclePath::new(&model, force).unwrap();
            path.update(&kin, &mut pw);
            let expect: Vec<Vector3<f64>> = path.current_path_positions(&pw).into_iter().map(|(x, _)| x).collect();
            assert_eq!(m.paths[f], expect, "{}", m.name);
            let origin = kin.point_in_ground(force.path[0].body, &force.path[0].location_m);
            assert!((m.paths[f][0] - origin).norm() < 1e-15);
        }
    }
    let bic = scene.muscles.iter().find(|m| m.name == "BIClong").unwrap();
    for (t, a) in times.iter().zip(&bic.activation) {
        assert!((a - (0.5 * t + 0.1)).abs() < 1e-12, "activation at {t}: {a}");
    }
    assert!(scene.muscles.iter().find(|m| m.name == "BRA").unwrap().activation.iter().all(|a| a.is_nan()), "no activation given: unknown");
    // Model markers only (no experimental ones given).
    assert_eq!(scene.marker_sets.len(), 1);
    assert!(!scene.marker_error_lines);
}

#[test]
fn meshes_replace_the_skeleton_and_encoding_keeps_positions() {
    let model = arm26();
    let (times, q) = motion(&model);
    let hum = model.body_index("r_humerus").unwrap();
    let mesh = BodyMesh { body: hum, positions: vec![[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0, -0.3, 0.0]], triangles: vec![[0, 1, 2]] };
    let scene = capture(&model, &Capture { id: "arm".into(), times_s: times, q, meshes: vec![mesh], ..Default::default() }).unwrap();
    assert!(matches!(scene.bodies[hum].shapes.as_slice(), [Shape::Mesh { .. }]));
    let ulna = model.body_index("r_ulna_radius_hand").unwrap();
    assert!(scene.bodies[ulna].shapes.iter().any(|s| matches!(s, Shape::Cylinder { .. })), "other bodies keep their skeleton");
    // Encoded body origins decode within half a step.
    let json = sinew_viewer::encode::scene_json(&scene);
    let lo: Vec<f64> = json["quant"]["lo"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let step: Vec<f64> = json["quant"]["step"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let b = &json["bodies"][ulna.0];
    let bytes = base64::engine::general_purpose::STANDARD.decode(b["pos"].as_str().unwrap()).unwrap();
    let codes: Vec<i16> = bytes.chunks(2).map(|c| i16::from_le_bytes([c[0], c[1]])).collect();
    assert_eq!(codes.len(), 3 * scene.times_s.len());
    for (f, pose) in scene.bodies[ulna].poses.iter().enumerate() {
        for k in 0..3 {
            let back = lo[k] + step[k] * (codes[3 * f + k] as f64 + 32_767.0);
            assert!((back - pose.translation.vector[k]).abs() <= 0.5 * step[k] + 1e-12);
        }
    }
    let bad = Capture { id: "x".into(), times_s: vec![0.0, 0.0], q: vec![model.default_q(); 2], ..Default::default() };
    assert!(capture(&model, &bad).unwrap_err().to_string().contains("strictly increasing"));
}
