//! `sinew scale` (OpenSim's ScaleTool) against OpenSim 4.6.
//!
//! References in `tests/data/scale/<case>/opensim-4.6/`, made by
//! `tools/opensim_ref/scale_refs.py`: OpenSim 4.6's ScaleTool outputs for the
//! same setup (`setup.xml`, run with its folder as working directory), its
//! log (measurement factors at full precision), the MarkerPlacer's static
//! pose redone at accuracy 1e-9 (`accuracy_1e-9/`), and forward kinematics
//! and muscle lengths of OpenSim's models at the default and 24 random poses
//! (`fk.json`).
//!
//! Cases: gait2392 (opensim-models' Gait2392_Simbody subject01: measurements
//! then manual scales, preserve mass distribution, 72.6 kg, 39 weighted
//! marker tasks and 5 coordinate tasks) and arm26 (non-uniform factors,
//! masses scaled with volume then to 2.9 kg, wrap cylinders and ellipsoids).
//!
//! Tolerances (the issue's): scale factors 1e-9; masses and inertias 1e-9
//! relative; marker, mass-centre, frame and path-point locations 1e-9 m;
//! optimal fibre and tendon slack lengths 1e-9 relative; FK 1e-9 m (and
//! muscle lengths 1e-9 m) at 25 poses; the static pose within 0.05° of
//! OpenSim's converged one and placed markers within 1e-5 m.
//!
//! OpenSim's own MarkerPlacer stops its IK at accuracy 1e-4 (it never sets
//! one), short of the minimum by up to 0.58° on gait2392 (on this machine;
//! another CPU stopped elsewhere, see the script). Sinew converges, so the
//! static pose is compared with OpenSim's run at accuracy 1e-9; the distance
//! to OpenSim's own 1e-4 result is printed.

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::Vector3;
use serde_json::Value;
use sinew_model::{Model, PathPointKind, Workspace};
use sinew_muscle::path::{MusclePath, PathWorkspace};

use crate::common;
use common::log_factors;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A scratch copy of a case: inputs at the top, the setup in `run/`.
fn scratch(case: &str, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sinew_scale_{case}_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("run")).unwrap();
    let src = root().join("tests/data/scale").join(case);
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
        }
    }
    std::fs::copy(src.join("opensim-4.6/setup.xml"), dir.join("run/setup.xml")).unwrap();
    dir
}

fn sinew(args: &[&str], cwd: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).current_dir(cwd).output().unwrap()
}

fn ok(out: &std::process::Output) -> String {
    let s = String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "sinew failed:\n{s}");
    s
}

fn json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn load(p: &Path) -> Model {
    sinew_io::osim::load(p).unwrap_or_else(|e| panic!("{e}"))
}

/// Largest differences of two models with the same parts: (masses rel,
/// inertia rel, mass centres m, joint frames m, markers m, path points m,
/// lopt/lts rel, wrap dims rel).
#[derive(Debug, Default)]
struct Diff {
    mass_rel: f64,
    inertia_rel: f64,
    com_m: f64,
    frames_m: f64,
    markers_m: f64,
    path_points_m: f64,
    lengths_rel: f64,
    wrap_m: f64,
    moving_m: f64,
}

fn compare(ours: &Model, theirs: &Model) -> Diff {
    let mut d = Diff::default();
    assert_eq!(ours.bodies().len(), theirs.bodies().len());
    for (a, b) in ours.bodies().iter().zip(theirs.bodies()) {
        assert_eq!(a.name, b.name);
        if b.mass_kg > 0.0 {
            d.mass_rel = d.mass_rel.max((a.mass_kg / b.mass_kg - 1.0).abs());
        }
        let scale = b.inertia_com.abs().max().max(f64::MIN_POSITIVE);
        d.inertia_rel = d.inertia_rel.max((a.inertia_com - b.inertia_com).abs().max() / scale);
        d.com_m = d.com_m.max((a.mass_center_m - b.mass_center_m).norm());
    }
    for a in ours.joints() {
        let b = theirs.joints().iter().find(|j| j.name == a.name).unwrap();
        d.frames_m = d.frames_m.max((a.x_parent_f.translation.vector - b.x_parent_f.translation.vector).norm());
        d.frames_m = d.frames_m.max((a.x_child_m.translation.vector - b.x_child_m.translation.vector).norm());
        assert!(a.x_parent_f.rotation.angle_to(&b.x_parent_f.rotation) < 1e-15);
    }
    assert_eq!(ours.markers().len(), theirs.markers().len());
    for a in ours.markers() {
        let b = &theirs.markers()[theirs.marker_index(&a.name).unwrap()];
        assert_eq!(ours.bodies()[a.body].name, theirs.bodies()[b.body].name);
        d.markers_m = d.markers_m.max((a.location_m - b.location_m).norm());
    }
    for (a, b) in ours.forces().iter().zip(theirs.forces()) {
        assert_eq!(a.name, b.name);
        for k in ["optimal_fiber_length", "tendon_slack_length"] {
            if let (Some(x), Some(y)) = (a.scalars.get(k), b.scalars.get(k)) {
                d.lengths_rel = d.lengths_rel.max((x / y - 1.0).abs());
            }
        }
        for (p, q) in a.path.iter().zip(&b.path) {
            match (&p.kind, &q.kind) {
                (PathPointKind::Moving { components: c1 }, PathPointKind::Moving { components: c2 }) => {
                    for (x, y) in c1.iter().zip(c2) {
                        if let (Some((_, f)), Some((_, g))) = (x, y) {
                            for k in 0..=20 {
                                let t = -2.0 + 0.2 * k as f64;
                                d.moving_m = d.moving_m.max((f.value(t) - g.value(t)).abs());
                            }
                        }
                    }
                }
                _ => d.path_points_m = d.path_points_m.max((p.location_m - q.location_m).norm()),
            }
        }
    }
    for (a, b) in ours.wrap_objects().iter().zip(theirs.wrap_objects()) {
        assert_eq!(a.name, b.name);
        d.wrap_m = d.wrap_m.max((a.x_body_wrap.translation.vector - b.x_body_wrap.translation.vector).norm());
        for (k, v) in &a.dimensions {
            for (x, y) in v.iter().zip(&b.dimensions[k]) {
                d.wrap_m = d.wrap_m.max((x - y).abs());
            }
        }
    }
    d
}

fn assert_models_agree(what: &str, d: &Diff) {
    eprintln!("{what}: {d:?}");
    assert!(d.mass_rel < 1e-9, "{what}: masses {:e}", d.mass_rel);
    assert!(d.inertia_rel < 1e-9, "{what}: inertias {:e}", d.inertia_rel);
    assert!(d.com_m < 1e-9, "{what}: mass centres {:e} m", d.com_m);
    assert!(d.frames_m < 1e-9, "{what}: joint frames {:e} m", d.frames_m);
    assert!(d.markers_m < 1e-9, "{what}: markers {:e} m", d.markers_m);
    assert!(d.path_points_m < 1e-9, "{what}: path points {:e} m", d.path_points_m);
    assert!(d.moving_m < 1e-9, "{what}: moving path points {:e} m", d.moving_m);
    assert!(d.lengths_rel < 1e-9, "{what}: optimal fibre / tendon slack lengths {:e}", d.lengths_rel);
    assert!(d.wrap_m < 1e-9, "{what}: wrap objects {:e} m", d.wrap_m);
}

/// FK (bodies, markers) and muscle lengths of `model` against OpenSim's at
/// the poses of `r`. Returns (max position error m, max rotation entry
/// error, max muscle length error m).
fn fk_against(model: &Model, r: &Value) -> (f64, f64, f64) {
    let names: Vec<&str> = r["coordinates"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    let cidx: Vec<sinew_model::CoordIndex> = names.iter().map(|n| model.coordinate_index(n).unwrap()).collect();
    let bodies: Vec<sinew_model::BodyIndex> = r["bodies"].as_array().unwrap().iter().map(|b| model.body_index(b.as_str().unwrap()).unwrap()).collect();
    let markers: Vec<usize> = r["markers"].as_array().unwrap().iter().map(|m| model.marker_index(m.as_str().unwrap()).unwrap()).collect();
    let muscles: Vec<MusclePath> = r["muscles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| MusclePath::new(model, model.forces().iter().find(|f| f.name == m.as_str().unwrap()).unwrap()).unwrap())
        .collect();
    let mut ws = Workspace::new(model);
    let mut pw = PathWorkspace::new();
    let (mut wp, mut wr, mut wl) = (0.0f64, 0.0f64, 0.0f64);
    let samples = r["samples"].as_array().unwrap();
    assert!(samples.len() >= 21, "at least 20 random poses");
    for s in samples {
        let qs = f64s(&s["q"]);
        let mut q = vec![0.0; model.nq()];
        for (k, &i) in cidx.iter().enumerate() {
            q[i] = qs[k];
        }
        ws.forward_kinematics(model, &q).unwrap();
        for (k, &b) in bodies.iter().enumerate() {
            let row = f64s(&s["bodies"][k]);
            let x = &ws.x_gb[b];
            wp = wp.max((x.translation.vector - Vector3::new(row[0], row[1], row[2])).norm());
            let m = x.rotation.to_rotation_matrix();
            for i in 0..3 {
                for j in 0..3 {
                    wr = wr.max((m[(i, j)] - row[3 + 3 * i + j]).abs());
                }
            }
        }
        for (k, &mi) in markers.iter().enumerate() {
            let mk = &model.markers()[mi];
            let p = ws.point_in_ground(mk.body, &mk.location_m);
            let row = f64s(&s["markers"][k]);
            wp = wp.max((p - Vector3::new(row[0], row[1], row[2])).norm());
        }
        let lengths = f64s(&s["muscle_lengths_m"]);
        for (path, l) in muscles.iter().zip(lengths) {
            wl = wl.max((path.update(&ws, &mut pw) - l).abs());
        }
    }
    (wp, wr, wl)
}

/// The static pose of a storage file (first row), rad/m by coordinate.
fn static_pose(p: &Path) -> Vec<(String, f64)> {
    let t = sinew_io::storage::read(p).unwrap();
    t.labels
        .iter()
        .zip(&t.data[0])
        .filter(|(l, _)| l.ends_with("/value"))
        .map(|(l, v)| (l.trim_end_matches("/value").rsplit('/').next().unwrap().to_string(), *v))
        .collect()
}

struct Case {
    name: &'static str,
    scaled: &'static str,
    placed: &'static str,
    scale_file: &'static str,
    motion: &'static str,
    /// measurement (from the log) → bodies that keep its factor; manual
    /// scales from the setup: body → factors.
    measured: &'static [(&'static str, &'static [&'static str])],
    manual: &'static [(&'static str, [f64; 3])],
    lenient: bool,
}

fn check_case(c: &Case) {
    let dir = scratch(c.name, "golden");
    let os = root().join("tests/data/scale").join(c.name).join("opensim-4.6");
    let mut args = vec!["scale", "--setup", "run/setup.xml", "--timing"];
    if c.lenient {
        args.push("--lenient");
    }
    let text = ok(&sinew(&args, &dir));
    eprintln!("{text}");

    // Scale factors: Sinew's scale file (full precision) against OpenSim's
    // log and the setup's manual scales.
    let sf = sinew_io::scale_setup::read_scale_set(&dir.join("run").join(c.scale_file)).unwrap();
    let factor = |b: &str| sf.iter().find(|s| s.segment == b).unwrap_or_else(|| panic!("no factor for {b}")).scales;
    let log = log_factors(&os.join("log.txt"));
    let mut worst_factor: f64 = 0.0;
    for (m, bodies) in c.measured {
        let want = log.iter().find(|(n, _)| n == m).unwrap_or_else(|| panic!("{m} not in the log")).1;
        for b in *bodies {
            let f = factor(b);
            for k in 0..3 {
                if f[k] != 1.0 || want == 1.0 {
                    worst_factor = worst_factor.max((f[k] - want).abs());
                }
            }
            assert!(f.iter().any(|v| *v != 1.0), "{b} should carry the {m} factor");
        }
    }
    for (b, want) in c.manual {
        worst_factor = worst_factor.max((factor(b) - Vector3::from(*want)).abs().max());
    }
    eprintln!("{}: scale factors max |Δ| = {worst_factor:.2e}", c.name);
    assert!(worst_factor < 1e-9, "{}: scale factors differ by {worst_factor:e}", c.name);

    // The scaled model against OpenSim's (both read by Sinew's loader).
    let ours = load(&dir.join("run").join(c.scaled));
    let theirs = load(&os.join(c.scaled));
    assert_eq!(ours.name(), theirs.name());
    assert_models_agree(&format!("{} scaled", c.name), &compare(&ours, &theirs));
    assert!((ours.total_mass_kg() - theirs.total_mass_kg()).abs() < 1e-9 * theirs.total_mass_kg());

    // FK and muscle lengths at 25 poses against OpenSim's on its own model.
    let fk = json(&os.join("fk.json"));
    let (p, r, l) = fk_against(&ours, &fk["scaled"]);
    eprintln!("{}: scaled FK max |Δp| = {p:.2e} m, |ΔR| = {r:.2e}, muscle lengths {l:.2e} m", c.name);
    assert!(p < 1e-9 && r < 1e-9 && l < 1e-9, "{}: scaled FK {p:e} m, {r:e}, lengths {l:e} m", c.name);

    // Marker placer: against OpenSim's static pose at accuracy 1e-9.
    let sp = json(&os.join("accuracy_1e-9/static_pose.json"));
    let pose = static_pose(&dir.join("run").join(c.motion));
    let mut worst_deg: f64 = 0.0;
    let mut worst_m: f64 = 0.0;
    let placed = load(&dir.join("run").join(c.placed));
    for (name, v) in &pose {
        let want = sp["q"][name].as_f64().unwrap();
        let k = placed.coordinate_index(name).unwrap();
        match placed.coordinates()[k].motion_type {
            sinew_model::MotionType::Translational => worst_m = worst_m.max((v - want).abs()),
            _ => worst_deg = worst_deg.max((v - want).abs().to_degrees()),
        }
    }
    let mut worst_marker: f64 = 0.0;
    for (name, loc) in sp["placed_markers_m"].as_object().unwrap() {
        let mk = &placed.markers()[placed.marker_index(name).unwrap()];
        worst_marker = worst_marker.max((mk.location_m - Vector3::from_vec(f64s(loc))).norm());
    }
    eprintln!("{}: static pose vs OpenSim at accuracy 1e-9: {worst_deg:.2e} deg, {worst_m:.2e} m; placed markers {worst_marker:.2e} m", c.name);
    assert!(worst_deg < 0.05 && worst_m < 1e-5, "{}: static pose {worst_deg} deg, {worst_m} m", c.name);
    assert!(worst_marker < 1e-5, "{}: placed markers {worst_marker} m", c.name);
    // Everything else of the placed model is the scaled model's.
    let theirs9 = load(&os.join("accuracy_1e-9").join(c.placed));
    let d = compare(&placed, &theirs9);
    assert!(d.mass_rel < 1e-9 && d.path_points_m < 1e-9 && d.lengths_rel < 1e-9 && d.markers_m < 1e-5, "{d:?}");
    let (p, r, l) = fk_against(&placed, &fk["placed_1e-9"]);
    eprintln!("{}: placed FK max |Δp| = {p:.2e} m (markers included), |ΔR| = {r:.2e}, lengths {l:.2e} m", c.name);
    assert!(p < 1e-5 && r < 1e-9 && l < 1e-9);
    // Distance to OpenSim's own (unconverged, accuracy 1e-4) placement.
    let own = load(&os.join(c.placed));
    let d = compare(&placed, &own);
    eprintln!("{}: placed markers vs OpenSim's own MarkerPlacer (accuracy 1e-4): {:.2e} m", c.name, d.markers_m);

    // The static pose file has OpenSim's columns, in its order.
    let ours_mot = sinew_io::storage::read(&dir.join("run").join(c.motion)).unwrap();
    let theirs_mot = sinew_io::storage::read(&os.join(c.motion)).unwrap();
    assert_eq!(ours_mot.labels, theirs_mot.labels);
    assert_eq!(ours_mot.time_s, theirs_mot.time_s);
    assert_eq!(ours_mot.in_degrees, Some(false));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn gait2392_scales_like_opensim() {
    check_case(&Case {
        name: "gait2392",
        scaled: "subject01_scaledOnly.osim",
        placed: "subject01_simbody.osim",
        scale_file: "subject01_scaleSet_applied.xml",
        motion: "subject01_static_output.mot",
        measured: &[("torso", &["torso"]), ("pelvis", &["pelvis"]), ("shank", &["talus_r", "talus_l"]), ("foot", &["calcn_r", "calcn_l", "toes_r", "toes_l"])],
        manual: &[("femur_r", [1.14724; 3]), ("femur_l", [1.14724; 3]), ("tibia_r", [0.988523; 3]), ("tibia_l", [0.988523; 3])],
        // The shipped setup scales patella_r/l, which the model lacks.
        lenient: true,
    });
}

#[test]
fn arm26_non_uniform_scales_like_opensim() {
    check_case(&Case {
        name: "arm26",
        scaled: "arm26_scaledOnly.osim",
        placed: "arm26_placed.osim",
        scale_file: "arm26_scaleSet_applied.xml",
        motion: "arm26_static_output.mot",
        measured: &[("forearm", &["r_ulna_radius_hand"])],
        manual: &[("base", [0.9, 1.1, 1.0]), ("r_humerus", [1.05, 1.15, 0.95])],
        lenient: false,
    });
}
