//! The marker placer on synthetic static trials whose answer is known: the
//! model's own markers at a chosen pose (so the IK recovers the pose and the
//! markers stay where they are), then with measured markers displaced (the
//! non-fixed ones move onto them, the fixed one stays), a marker the trial
//! lacks (deleted) and a gap (not moved).

use std::path::Path;

use nalgebra::Vector3;
use sinew_model::{Marker, Model, Workspace};
use sinew_scale::{MarkerFrames, MarkerPlacerOptions, place_markers};

fn gait() -> Model {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/models/gait10dof18musc/subject01.osim");
    sinew_io::osim::load(&p).unwrap()
}

/// Ten frames of the model's markers at pose `q`, each displaced by `offset(name)`.
fn trial(
    m: &Model,
    q: &[f64],
    offset: impl Fn(&str) -> Vector3<f64>,
) -> (Vec<String>, Vec<f64>, Vec<Vec<Vector3<f64>>>) {
    let mut ws = Workspace::new(m);
    ws.forward_kinematics(m, q).unwrap();
    let names: Vec<String> = m.markers().iter().map(|k| k.name.clone()).collect();
    let row: Vec<Vector3<f64>> =
        m.markers().iter().map(|k| ws.point_in_ground(k.body, &k.location_m) + offset(&k.name)).collect();
    let times: Vec<f64> = (0..10).map(|i| i as f64 * 0.01).collect();
    (names, times, vec![row; 10])
}

fn pose(m: &Model) -> Vec<f64> {
    let mut q = m.default_q();
    for (k, c) in m.coordinates().iter().enumerate() {
        if !c.locked {
            q[k] = 0.3 * c.range[0] + 0.7 * c.range[1].min(c.range[0] + 1.0);
        }
    }
    q[m.coordinate_index("pelvis_tx").unwrap()] = 0.4;
    q[m.coordinate_index("pelvis_ty").unwrap()] = 0.95;
    m.apply_couplers(&mut q);
    q
}

#[test]
fn exact_markers_give_back_the_pose_and_stay() {
    let m = gait();
    let q = pose(&m);
    let (names, times, rows) = trial(&m, &q, |_| Vector3::zeros());
    let data = MarkerFrames::new(&names, &times, &rows).unwrap();
    let out = place_markers(&m, &data, &MarkerPlacerOptions::default()).unwrap();
    assert!(out.report.converged);
    let worst_q = out.q.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst_q < 1e-8, "pose recovered to {worst_q:e}");
    for mv in &out.moved {
        assert!(mv.distance_m() < 1e-9, "{} moved {:e} m", mv.name, mv.distance_m());
    }
    assert!(out.report.rms_error_m < 1e-9);
}

#[test]
fn displaced_markers_move_fixed_ones_stay_missing_ones_go() {
    let mut m = gait();
    let fixed = m.marker_index("R.ASIS").unwrap();
    m.set_marker(Marker { fixed: true, ..m.markers()[fixed].clone() }).unwrap();
    let q = pose(&m);
    let offset = |n: &str| match n {
        "L.Knee.Lat" => Vector3::new(0.01, -0.02, 0.005),
        "R.ASIS" => Vector3::new(0.0, 0.01, 0.0),
        _ => Vector3::zeros(),
    };
    let (mut names, times, mut rows) = trial(&m, &q, offset);
    // The trial lacks one marker (deleted from the model) and has a gap in
    // another in every frame (not moved).
    let drop = names.iter().position(|n| n == "Sternum").unwrap();
    names.remove(drop);
    for r in rows.iter_mut() {
        r.remove(drop);
    }
    let gap = names.iter().position(|n| n == "R.Heel").unwrap();
    for r in rows.iter_mut() {
        r[gap] = Vector3::repeat(f64::NAN);
    }
    let data = MarkerFrames::new(&names, &times, &rows).unwrap();
    let out = place_markers(&m, &data, &MarkerPlacerOptions::default()).unwrap();
    assert_eq!(out.deleted, vec!["Sternum".to_string()]);
    assert!(out.model.marker_index("Sternum").is_none());
    assert!(out.warnings.iter().any(|w| w.contains("'R.Heel'") && w.contains("not moved")), "{:?}", out.warnings);
    // Every moved marker sits on its measured position at the solved pose.
    let mut ws = Workspace::new(&out.model);
    ws.forward_kinematics(&out.model, &out.q).unwrap();
    for mk in out.model.markers() {
        let col = names.iter().position(|n| n == &mk.name).unwrap();
        let target = rows[0][col];
        let at = ws.point_in_ground(mk.body, &mk.location_m);
        if mk.name == "R.ASIS" {
            assert_eq!(mk.location_m, m.markers()[fixed].location_m, "the fixed marker stays");
            assert!((at - target).norm() > 1e-3);
        } else if mk.name == "R.Heel" {
            assert_eq!(mk.location_m, m.markers()[m.marker_index("R.Heel").unwrap()].location_m);
        } else {
            assert!((at - target).norm() < 1e-12, "{}: {:e} m", mk.name, (at - target).norm());
        }
    }
    assert!(out.moved.iter().any(|mv| mv.name == "L.Knee.Lat" && mv.distance_m() > 0.01));
}

#[test]
fn time_range_is_clipped_and_empty_ranges_are_errors() {
    let m = gait();
    let (names, times, rows) = trial(&m, &pose(&m), |_| Vector3::zeros());
    let data = MarkerFrames::new(&names, &times, &rows).unwrap();
    // A range beyond the data is clipped to it, as OpenSim does.
    let opts = MarkerPlacerOptions { time_range_s: [-5.0, 50.0], ..Default::default() };
    assert_eq!(place_markers(&m, &data, &opts).unwrap().time_s, 0.0);
    for r in [[0.05, 0.05], [0.08, 0.02], [1.0, 2.0]] {
        let opts = MarkerPlacerOptions {
            time_range_s: r,
            time_range_origin: "setup.xml: <time_range>".into(),
            ..Default::default()
        };
        let e = place_markers(&m, &data, &opts).unwrap_err().to_string();
        assert!(
            e.starts_with("setup.xml: <time_range>: MarkerPlacer time range") && e.contains("selects no frames"),
            "{e}"
        );
    }
}
