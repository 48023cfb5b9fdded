//! `sinew scale`, `sinew run-tool` (ScaleTool), `sinew check SETUP.xml`
//! and `sinew model write`: bad inputs give an error naming the file, the
//! element and what is wrong, and write nothing; the common case without a
//! setup; the pre-flight checks.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A scratch copy of a scale case: inputs at the top, the setup in `run/`,
/// with `edits` (old → new, each must occur) applied to the setup.
fn scratch(case: &str, tag: &str, edits: &[(&str, &str)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sinew_cli_scale_{case}_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("run")).unwrap();
    let src = root().join("tests/data/scale").join(case);
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
        }
    }
    let mut setup = std::fs::read_to_string(src.join("opensim-4.6/setup.xml")).unwrap();
    for (old, new) in edits {
        assert!(setup.contains(old), "{old}");
        setup = setup.replacen(old, new, 1);
    }
    std::fs::write(dir.join("run/setup.xml"), setup).unwrap();
    dir
}

fn sinew(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).current_dir(cwd).output().unwrap()
}

fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr)
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// The run fails, its message contains every `needle`, and `run/` holds
/// only the setup.
fn fails_writing_nothing(dir: &Path, args: &[&str], needles: &[&str]) {
    let before = files(dir);
    let o = sinew(args, dir);
    let t = text(&o);
    assert!(!o.status.success(), "expected a failure:\n{t}");
    for n in needles {
        assert!(t.contains(n), "message lacks {n:?}:\n{t}");
    }
    assert_eq!(files(&dir.join("run")), vec!["setup.xml".to_string()], "{t}");
    assert_eq!(files(dir), before);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn body_scale_naming_a_missing_body() {
    // The shipped gait2392 setup scales patella_r/l, which the model lacks.
    let dir = scratch("gait2392", "body", &[]);
    fails_writing_nothing(
        &dir,
        &["scale", "--setup", "run/setup.xml"],
        &["run/setup.xml", "BodyScale name=\"patella_r\" (line 118)", "body 'patella_r'", "does not have"],
    );
}

#[test]
fn measurement_naming_a_missing_marker() {
    let dir = scratch("arm26", "marker", &[("r_acromion r_humerus_epicondyle", "r_acromion r_humerus_epicondyl")]);
    fails_writing_nothing(
        &dir,
        &["scale", "--setup", "run/setup.xml"],
        &["run/setup.xml", "Measurement name=\"humerus\" (line 13)", "marker 'r_humerus_epicondyl' is not in the model", "did you mean 'r_humerus_epicondyle'"],
    );
    // Also as run-tool, and a marker the static trial lacks.
    let dir = scratch("arm26", "marker2", &[("r_humerus_epicondyle r_radius_styloid", "r_humerus_epicondyle r_acromion_x")]);
    fails_writing_nothing(&dir, &["run-tool", "run/setup.xml"], &["Measurement name=\"forearm\"", "'r_acromion_x' is not in the model"]);
}

#[test]
fn empty_static_time_range() {
    let dir = scratch("arm26", "time", &[("<time_range> 0 0.1</time_range>", "<time_range> 10 11</time_range>")]);
    fails_writing_nothing(
        &dir,
        &["scale", "--setup", "run/setup.xml"],
        &["run/setup.xml", "time_range (line", "ModelScaler time range [10, 11] s selects no frames", "from 0 to 0.1 s"],
    );
    // The marker placer's own range (start after end).
    let dir =
        scratch("arm26", "time2", &[("<time_range> 0 0.1</time_range>\n      <output_motion", "<time_range> 0.1 0.05</time_range>\n      <output_motion")]);
    fails_writing_nothing(&dir, &["scale", "--setup", "run/setup.xml"], &["MarkerPlacer time range [0.1, 0.05] s selects no frames"]);
}

#[test]
fn other_bad_setups_name_their_element() {
    let dir = scratch("arm26", "segment", &[("<segment>base</segment>", "<segment>bass</segment>")]);
    fails_writing_nothing(&dir, &["scale", "--setup", "run/setup.xml"], &["Scale (line", "segment 'bass'", "did you mean 'base'"]);
    let dir = scratch("arm26", "axes", &[("<axes> Y</axes>", "<axes> Q</axes>")]);
    fails_writing_nothing(&dir, &["scale", "--setup", "run/setup.xml"], &["BodyScale name=\"r_ulna_radius_hand\"", "unknown axis 'Q'"]);
    let dir = scratch("arm26", "order", &[("measurements manualScale", "measurements manual_scale")]);
    fails_writing_nothing(&dir, &["scale", "--setup", "run/setup.xml"], &["scaling_order (line", "unknown scaling step 'manual_scale'"]);
    let dir = scratch("arm26", "scales", &[("0.9 1.1 1.0", "0.9 -1.1 1.0")]);
    fails_writing_nothing(&dir, &["scale", "--setup", "run/setup.xml"], &["Scale (line", "-1.1 is not a positive finite number"]);
    let dir = scratch("arm26", "model", &[("../arm26.osim", "../arm27.osim")]);
    fails_writing_nothing(&dir, &["scale", "--setup", "run/setup.xml"], &["arm27.osim", "cannot read"]);
}

#[test]
fn lenient_and_check() {
    // --check on the shipped setup: every problem at once, nothing written.
    let dir = scratch("gait2392", "check", &[]);
    let o = sinew(&["scale", "--setup", "run/setup.xml", "--check"], &dir);
    let t = text(&o);
    assert!(!o.status.success());
    assert!(t.contains("patella_r") && t.contains("patella_l") && t.contains("2 error(s)"), "{t}");
    // Lenient: OpenSim's behaviour, warnings; the checks pass and report
    // the static-pose error and the subject mass against walking GRF.
    let grf = root().join("tests/data/formats/subject01_walk_grf.mot");
    let o = sinew(&["check", "run/setup.xml", "--lenient"], &dir);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("warning:") && t.contains("patella_r") && t.contains("static pose marker error RMS"), "{t}");
    assert!(t.contains("nothing written"), "{t}");
    let o = sinew(&["scale", "--setup", "run/setup.xml", "--check", "--lenient", "--grf", grf.to_str().unwrap()], &dir);
    let t = text(&o);
    assert!(o.status.success() && t.contains("subject mass 72.6 kg vs"), "{t}");
    let o = sinew(&["scale", "--setup", "run/setup.xml", "--check", "--lenient", "--mass-kg", "140", "--grf", grf.to_str().unwrap()], &dir);
    let t = text(&o);
    assert!(t.contains("warning: ") && t.contains("subject mass 140.0 kg vs"), "{t}");
    assert_eq!(files(&dir.join("run")), vec!["setup.xml".to_string()]);
    // Implausible factors: the static trial in cm read as if in m would be
    // caught by units checks elsewhere; here a manual scale of 3.
    let dir2 = scratch("arm26", "factor", &[("1.05 1.15 0.95", "1.05 3.0 0.95")]);
    let o = sinew(&["scale", "--setup", "run/setup.xml", "--check"], &dir2);
    let t = text(&o);
    assert!(o.status.success() && t.contains("body 'r_humerus' scale factors") && t.contains("outside the plausible range"), "{t}");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

#[test]
fn run_tool_equals_scale_setup() {
    let a = scratch("arm26", "rt_a", &[]);
    let b = scratch("arm26", "rt_b", &[]);
    assert!(sinew(&["scale", "--setup", "run/setup.xml"], &a).status.success());
    let o = sinew(&["run-tool", "run/setup.xml"], &b);
    assert!(o.status.success(), "{}", text(&o));
    for f in ["arm26_scaledOnly.osim", "arm26_placed.osim", "arm26_scaleSet_applied.xml", "arm26_static_output.mot"] {
        assert_eq!(std::fs::read(a.join("run").join(f)).unwrap(), std::fs::read(b.join("run").join(f)).unwrap(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn common_case_without_a_setup() {
    let dir = scratch("arm26", "flags", &[]);
    // Automatic measurements (one per body with two markers), masses to 3 kg.
    let o = sinew(
        &["scale", "--model", "arm26.osim", "--static", "arm26_static.trc", "--mass-kg", "3", "--out", "out/s.osim", "--static-pose", "out/pose.mot"],
        &dir,
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let m = sinew_io::osim::load(&dir.join("out/s.osim")).unwrap();
    assert!((m.total_mass_kg() - 3.0).abs() < 1e-12, "{}", m.total_mass_kg());
    assert!(t.contains("measurement r_humerus"), "{t}");
    assert!(dir.join("out/pose.mot").exists());
    // With the setup's measurement set (a ScaleTool file holding one) and
    // no marker placement: the factors are the measurements'.
    let o = sinew(
        &[
            "scale",
            "--model",
            "arm26.osim",
            "--static",
            "arm26_static.trc",
            "--mass-kg",
            "2.9",
            "--measurements",
            "run/setup.xml",
            "--time",
            "0",
            "0.1",
            "--no-place-markers",
            "--out",
            "out/m.osim",
            "--scale-file",
            "out/f.xml",
        ],
        &dir,
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let f = sinew_io::scale_setup::read_scale_set(&dir.join("out/f.xml")).unwrap();
    let hum = f.iter().find(|s| s.segment == "r_humerus").unwrap().scales;
    // OpenSim's humerus measurement factor (tests/data/scale/arm26/opensim-4.6/log.txt).
    assert!((hum.x - 1.0004951151566277).abs() < 1e-12 && hum.x == hum.y && hum.y == hum.z, "{hum:?}");
    // Bad flags: a negative mass, an output over the input.
    let o = sinew(&["scale", "--model", "arm26.osim", "--static", "arm26_static.trc", "--mass-kg", "-3", "--out", "x.osim"], &dir);
    assert!(!o.status.success() && text(&o).contains("--mass-kg -3"));
    let o = sinew(&["scale", "--model", "arm26.osim", "--static", "arm26_static.trc", "--mass-kg", "3", "--out", "arm26.osim"], &dir);
    assert!(!o.status.success() && text(&o).contains("refusing to write an output over an input"), "{}", text(&o));
    assert_eq!(std::fs::read(dir.join("arm26.osim")).unwrap(), std::fs::read(root().join("tests/data/scale/arm26/arm26.osim")).unwrap());
    // A marker set naming a body the model lacks.
    std::fs::write(
        dir.join("ms.xml"),
        "<OpenSimDocument Version=\"40000\"><MarkerSet><objects>\n<Marker name=\"extra\"><socket_parent_frame>/bodyset/r_humerusX</socket_parent_frame><location>0 0 0</location></Marker>\n</objects></MarkerSet></OpenSimDocument>",
    )
    .unwrap();
    let o = sinew(&["scale", "--model", "arm26.osim", "--static", "arm26_static.trc", "--mass-kg", "3", "--marker-set", "ms.xml", "--out", "out/z.osim"], &dir);
    let t = text(&o);
    assert!(!o.status.success() && t.contains("ms.xml") && t.contains("Marker name=\"extra\" (line 2)") && t.contains("body 'r_humerusX'"), "{t}");
    assert!(!dir.join("out/z.osim").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn model_write_with_payload() {
    let dir = std::env::temp_dir().join(format!("sinew_cli_model_write_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let model = root().join("tests/data/models/gait10dof18musc/subject01.osim");
    let out = dir.join("loaded.osim");
    let o = sinew(&["model", "write", model.to_str().unwrap(), "--out", out.to_str().unwrap(), "--payload", "torso:20:-0.15,0.35,0"], &dir);
    assert!(o.status.success(), "{}", text(&o));
    let a = sinew_io::osim::load(&model).unwrap();
    let b = sinew_io::osim::load(&out).unwrap();
    assert!((b.total_mass_kg() - a.total_mass_kg() - 20.0).abs() < 1e-9);
    let t = b.body_index("torso").unwrap();
    assert!((b.bodies()[t].mass_kg - a.bodies()[t].mass_kg - 20.0).abs() < 1e-12);
    // Without payloads the written model reads back as the same model.
    let o = sinew(&["model", "write", model.to_str().unwrap(), "--out", out.to_str().unwrap()], &dir);
    assert!(o.status.success());
    assert!(sinew_io::osim::load(&out).unwrap() == a);
    // Never over the input.
    let copy = dir.join("m.osim");
    std::fs::copy(&model, &copy).unwrap();
    let o = sinew(&["model", "write", copy.to_str().unwrap(), "--out", copy.to_str().unwrap()], &dir);
    assert!(!o.status.success() && text(&o).contains("refusing to write a model over the file it was read from"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn marker_placer_coordinate_file_marker_file_and_movement_limit() {
    let task = r#"<IKMarkerTask name="r_radius_styloid"><apply>true</apply><weight>1</weight></IKMarkerTask>"#;
    let dir = scratch(
        "arm26",
        "coords",
        &[
            (
                task,
                &format!(
                    "{task}<IKCoordinateTask name=\"r_elbow_flex\"><apply>true</apply><weight>1e6</weight><value_type>from_file</value_type></IKCoordinateTask>"
                ),
            ),
            (
                "<output_motion_file>",
                "<coordinate_file>../coords.mot</coordinate_file><output_marker_file>placed_markers.xml</output_marker_file><output_motion_file>",
            ),
            ("<max_marker_movement>-1</max_marker_movement>", "<max_marker_movement>0.001</max_marker_movement>"),
        ],
    );
    std::fs::copy(root().join("tests/data/formats/arm26_InverseKinematics.mot"), dir.join("coords.mot")).unwrap();
    let o = sinew(&["scale", "--setup", "run/setup.xml"], &dir);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    // max_marker_movement (in the trial's mm) only warns, as in OpenSim.
    assert!(t.contains("warning: marker 'r_acromion' moves 1.166 mm") && t.contains("max_marker_movement 0.001 mm"), "{t}");
    // The elbow follows the coordinate file's value at t0 (degrees in the file).
    let model = sinew_io::osim::load(&dir.join("run/arm26_placed.osim")).unwrap();
    let table = sinew_io::storage::read(&dir.join("coords.mot")).unwrap();
    let motion = sinew_io::motion::motion_from_table(&model, &table, &dir.join("coords.mot")).unwrap();
    let k = model.coordinate_index("r_elbow_flex").unwrap();
    let pose = sinew_io::storage::read(&dir.join("run/arm26_static_output.mot")).unwrap();
    let col = pose.column("/jointset/r_elbow/r_elbow_flex/value").unwrap();
    assert_eq!(motion.time_s[0], 0.0);
    let d = (pose.data[0][col] - motion.q[0][k]).abs().to_degrees();
    assert!(d < 1e-3, "static elbow {} vs file {} rad ({d} deg)", pose.data[0][col], motion.q[0][k]);
    // The output marker set holds the placed markers.
    let ms = sinew_io::scale_setup::read_marker_set(&dir.join("run/placed_markers.xml")).unwrap();
    assert_eq!(ms.len(), model.markers().len());
    for m in &ms {
        let mk = &model.markers()[model.marker_index(&m.name).unwrap()];
        assert_eq!((m.location_m, m.body.as_str()), (mk.location_m, model.bodies()[mk.body].name.as_str()));
    }
    // A from_file task without a coordinate file is an error, nothing written.
    let dir2 = scratch(
        "arm26",
        "coords2",
        &[(task, &format!("{task}<IKCoordinateTask name=\"r_elbow_flex\"><weight>1</weight><value_type>from_file</value_type></IKCoordinateTask>"))],
    );
    fails_writing_nothing(&dir2, &["scale", "--setup", "run/setup.xml"], &["from_file", "no <coordinate_file>"]);
    let _ = std::fs::remove_dir_all(&dir);
}
