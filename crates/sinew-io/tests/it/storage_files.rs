//! `.mot`/`.sto` reader/writer on real OpenSim files (tests/data/formats/).

#![allow(clippy::excessive_precision)] // literals are the files' text, verbatim

use std::path::Path;

use crate::common::{close, data, text, tmp};
use sinew_io::IoError;
use sinew_io::storage::{self, StorageTable};

/// Every cell after the label row equals the file's text, split here on
/// blanks without the crate's parser.
fn assert_matches_text(t: &StorageTable, file_text: &str) {
    let mut after = file_text.lines().skip_while(|l| l.trim() != "endheader").skip(1);
    let labels: Vec<&str> = after.next().unwrap().split_whitespace().collect();
    assert_eq!(labels[0], t.time_label);
    assert_eq!(labels[1..], t.labels[..]);
    let rows: Vec<Vec<f64>> = after.filter(|l| !l.trim().is_empty()).map(|l| l.split_whitespace().map(|c| c.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), t.n_rows());
    for (r, row) in rows.iter().enumerate() {
        assert_eq!(t.time_s[r], row[0]);
        assert_eq!(t.data[r][..], row[1..], "row {r}");
    }
}

struct Expect {
    file: &'static str,
    name: &'static str,
    version: Option<i32>,
    in_degrees: Option<bool>,
    rows: usize,
    cols: usize,
    first_label: &'static str,
    last_label: &'static str,
}

const FILES: [Expect; 8] = [
    Expect {
        file: "subject01_walk_IK.mot",
        name: "Coordinates",
        version: Some(1),
        in_degrees: Some(true),
        rows: 151,
        cols: 10,
        first_label: "pelvis_tilt",
        last_label: "lumbar_extension",
    },
    Expect {
        file: "subject01_walk_grf.mot",
        name: "subject01_walk1_grf.mot",
        version: Some(1),
        in_degrees: Some(true),
        rows: 1501,
        cols: 18,
        first_label: "ground_force_vx",
        last_label: "1_ground_torque_z",
    },
    Expect {
        file: "_ik_marker_errors.sto",
        name: "Model Marker Errors from IK",
        version: Some(1),
        in_degrees: Some(false),
        rows: 151,
        cols: 3,
        first_label: "total_squared_error",
        last_label: "marker_error_max",
    },
    Expect {
        file: "subject01_walk1_Kinematics.sto",
        name: "Coordinates",
        version: Some(1),
        in_degrees: Some(true),
        rows: 1500,
        cols: 23,
        first_label: "pelvis_tilt",
        last_label: "lumbar_rotation",
    },
    Expect {
        file: "arm26_InverseDynamics_filtered.sto",
        name: "Inverse Dynamics",
        version: Some(1),
        in_degrees: Some(false),
        rows: 121,
        cols: 2,
        first_label: "r_shoulder_elev_moment",
        last_label: "r_elbow_flex_moment",
    },
    Expect {
        file: "arm26_InverseKinematics.mot",
        name: "inverse kinematics",
        version: None,
        in_degrees: None,
        rows: 121,
        cols: 11,
        first_label: "r_shoulder_elev",
        last_label: "r_radius_styloid_tz",
    },
    Expect {
        file: "std_arm26_StaticOptimization_force.sto",
        name: "Static Optimization",
        version: None,
        in_degrees: None,
        rows: 121,
        cols: 6,
        first_label: "TRIlong",
        last_label: "BRA",
    },
    Expect {
        file: "ThorascapularShoulderModel_static.mot",
        name: "Default_Position.mot",
        version: Some(1),
        in_degrees: Some(false),
        rows: 6,
        cols: 17,
        first_label: "ground_thorax_rot_x",
        last_label: "pro_sup",
    },
];

#[test]
fn real_files_have_the_right_shape_and_values() {
    for e in &FILES {
        let t = storage::read(&data(e.file)).unwrap_or_else(|err| panic!("{err}"));
        assert_eq!(t.name, e.name, "{}", e.file);
        assert_eq!(t.version, e.version, "{}", e.file);
        assert_eq!(t.in_degrees, e.in_degrees, "{}", e.file);
        assert_eq!((t.n_rows(), t.n_columns()), (e.rows, e.cols), "{}", e.file);
        assert_eq!(t.time_label, "time", "{}", e.file);
        assert_eq!(t.labels.first().map(String::as_str), Some(e.first_label), "{}", e.file);
        assert_eq!(t.labels.last().map(String::as_str), Some(e.last_label), "{}", e.file);
        assert_eq!(t.time_s.len(), t.n_rows());
        assert!(t.data.iter().all(|r| r.len() == e.cols));
        assert_matches_text(&t, &text(e.file));
    }
}

#[test]
fn spot_values_from_the_file_text() {
    let ik = storage::read(&data("subject01_walk_IK.mot")).unwrap();
    // "      0.01666667	     10.07837430	      0.61303298 ..."
    assert_eq!(ik.time_s[1], 0.01666667);
    assert_eq!(ik.data[1][ik.column("pelvis_tilt").unwrap()], 10.0783743);
    assert_eq!(ik.data[1][ik.column("pelvis_tx").unwrap()], 0.61303298);
    assert_eq!(ik.header_lines, ["", "Units are S.I. units (second, meters, Newtons, ...)", "Angles are in degrees.", ""]);
    let so = storage::read(&data("std_arm26_StaticOptimization_force.sto")).unwrap();
    // 20-digit text "0.00833312999999491490	0.06984402138917193700	3.00185315882348600000"
    assert_eq!(so.time_s[1], 0.0083331299999949149);
    assert_eq!(so.column_values(so.column("TRIlat").unwrap())[1], 3.001853158823486);
    let simm = storage::read(&data("arm26_InverseKinematics.mot")).unwrap();
    assert!(simm.assumed_in_degrees(), "old files default to degrees like OpenSim 4.6 Storage");
    assert!(simm.header_lines.iter().any(|l| l == "# SIMM Motion File Header:"));
    assert!(simm.header_lines.iter().any(|l| l == "range 0.000000 1.000000"));
    let grf = storage::read(&data("subject01_walk_grf.mot")).unwrap();
    // "0.0017	103.2043876	743.0973413	-46.86966548"
    assert_eq!(grf.time_s[1], 0.0017);
    assert_eq!(grf.data[1][..3], [103.2043876, 743.0973413, -46.86966548]);
}

#[test]
fn round_trip_is_exact() {
    for e in &FILES {
        let t = storage::read(&data(e.file)).unwrap();
        let out = tmp(&format!("rt-{}", e.file));
        storage::write(&out, &t).unwrap();
        let back = storage::read(&out).unwrap();
        // Shortest round-trip text: every number comes back bit for bit.
        assert_eq!(back.labels, t.labels, "{}", e.file);
        assert_eq!(back.time_s, t.time_s, "{}", e.file);
        assert_eq!(back.data, t.data, "{}", e.file);
        assert_eq!(back.name, t.name, "{}", e.file);
        // An undeclared inDegrees is written (as radians) unless the file is
        // old (no version), which is written old.
        let expected = if t.version.is_none() && t.in_degrees.is_none() { None } else { Some(t.assumed_in_degrees()) };
        assert_eq!(back.in_degrees, expected, "{}", e.file);
        assert_eq!(back.assumed_in_degrees_for(&out), t.assumed_in_degrees_for(&data(e.file)), "{}", e.file);
        assert_eq!(back.header_lines, t.header_lines, "{}", e.file);
        assert_eq!(back.version, if expected.is_none() { None } else { Some(1) }, "{}", e.file);
    }
}

#[test]
fn written_header_is_opensim_storage_layout() {
    let t = storage::read(&data("arm26_InverseDynamics_filtered.sto")).unwrap();
    let s = storage::to_string(&t);
    let head: Vec<&str> = s.lines().take(7).collect();
    assert_eq!(
        head,
        ["Inverse Dynamics", "version=1", "nRows=121", "nColumns=3", "inDegrees=no", "endheader", "time\tr_shoulder_elev_moment\tr_elbow_flex_moment"]
    );
    // Text "     -0.00000020	      0.07203129	     -0.00419195" -> shortest form.
    assert_eq!(s.lines().nth(7).unwrap(), "-2e-7\t0.07203129\t-0.00419195");
}

#[test]
fn crlf_and_blank_separated_files_give_the_same_table() {
    let lf = text("subject01_walk_IK.mot");
    let a = storage::parse(&lf, Path::new("lf.mot")).unwrap();
    let b = storage::parse(&lf.replace('\n', "\r\n"), Path::new("crlf.mot")).unwrap();
    assert_eq!(a, b);
    let c = storage::parse(&lf.replace('\t', "  "), Path::new("blanks.mot")).unwrap();
    assert_eq!((&a.labels, &a.time_s, &a.data), (&c.labels, &c.time_s, &c.data));
}

#[test]
fn degree_conversion_of_ik_output() {
    let deg = storage::read(&data("subject01_walk_IK.mot")).unwrap();
    let mut rad = deg.clone();
    let rotational = |l: &str| !l.ends_with("_tx") && !l.ends_with("_ty") && !l.ends_with("_tz");
    rad.convert_to_radians(rotational);
    assert_eq!(rad.in_degrees, Some(false));
    let tilt = deg.column("pelvis_tilt").unwrap();
    let tx = deg.column("pelvis_tx").unwrap();
    for r in 0..deg.n_rows() {
        assert!(close(rad.data[r][tilt], deg.data[r][tilt].to_radians(), 1e-15));
        assert_eq!(rad.data[r][tx], deg.data[r][tx], "translations stay metres");
    }
    // File row 1: pelvis_tilt 10.32995988 deg = 0.18029... rad.
    assert!(close(rad.data[0][tilt], 10.32995988 * std::f64::consts::PI / 180.0, 1e-15));
    let mut again = rad.clone();
    again.convert_to_degrees(rotational);
    for (a, b) in again.data.iter().flatten().zip(deg.data.iter().flatten()) {
        assert!(close(*a, *b, 1e-12));
    }
    // Written radians declare inDegrees=no.
    assert!(storage::to_string(&rad).contains("\ninDegrees=no\n"));
}

fn parse_err(text: &str) -> (usize, String) {
    match storage::parse(text, Path::new("bad.sto")) {
        Err(IoError::Parse { path, line, msg }) => {
            assert_eq!(path, Path::new("bad.sto"));
            (line, msg)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn missing_endheader_is_an_error() {
    let full = text("arm26_InverseDynamics_filtered.sto");
    let header_only: String = full.lines().take(5).map(|l| format!("{l}\n")).collect();
    let (line, msg) = parse_err(&header_only);
    assert_eq!(line, 6);
    assert!(msg.contains("endheader"), "{msg}");
    let no_end = full.replacen("endheader", "", 1);
    let (_, msg) = parse_err(&no_end);
    assert!(msg.contains("endheader"), "{msg}");
    let (line, msg) = parse_err(&(header_only + "endheader\n"));
    assert_eq!(line, 7);
    assert!(msg.contains("column labels"), "{msg}");
}

#[test]
fn wrong_column_count_is_an_error_with_the_line() {
    let mut lines: Vec<String> = text("arm26_InverseDynamics_filtered.sto").lines().map(String::from).collect();
    // Lines 1-6 header, 7 labels, 8.. data; drop a cell from line 10.
    let cells: Vec<&str> = lines[9].split('\t').collect();
    lines[9] = cells[..2].join("\t");
    let (line, msg) = parse_err(&lines.join("\n"));
    assert_eq!(line, 10);
    assert!(msg.contains("found 2 columns") && msg.contains("3"), "{msg}");
    lines[9].push_str("\t1\t2");
    let (line, _) = parse_err(&lines.join("\n"));
    assert_eq!(line, 10);
}

#[test]
fn non_numeric_cell_is_an_error_with_line_and_column() {
    let bad = text("arm26_InverseDynamics_filtered.sto").replacen("0.09611300", "0.0961l300", 1);
    let (line, msg) = parse_err(&bad);
    assert_eq!(line, 9);
    assert!(msg.contains("column 3") && msg.contains("r_elbow_flex_moment") && msg.contains("'0.0961l300'"), "{msg}");
}

#[test]
fn duplicate_label_is_an_error_on_the_label_line() {
    let bad = text("arm26_InverseDynamics_filtered.sto").replacen("r_elbow_flex_moment", "r_shoulder_elev_moment", 1);
    let (line, msg) = parse_err(&bad);
    assert_eq!(line, 7);
    assert!(msg.contains("duplicate") && msg.contains("columns 2 and 3"), "{msg}");
}

#[test]
fn bad_header_values_are_errors() {
    let (line, msg) = parse_err("x\nversion=one\nendheader\ntime\n");
    assert_eq!(line, 2);
    assert!(msg.contains("version"), "{msg}");
    let (line, _) = parse_err("x\ninDegrees=maybe\nendheader\ntime\n");
    assert_eq!(line, 2);
    let (line, _) = parse_err("x\nnRows=-3\nendheader\ntime\n");
    assert_eq!(line, 2);
    let (line, msg) = parse_err("x\nDataType=Vec3\nendheader\ntime\ta\n");
    assert_eq!(line, 2);
    assert!(msg.contains("Vec3"), "{msg}");
}

#[test]
fn write_rejects_inconsistent_tables_and_leaves_no_file() {
    let mut t = storage::read(&data("arm26_InverseDynamics_filtered.sto")).unwrap();
    t.data[3].push(1.0);
    let out = tmp("inconsistent.sto");
    assert!(matches!(storage::write(&out, &t), Err(IoError::Invalid { .. })));
    assert!(!out.exists());
    let mut t = storage::read(&data("arm26_InverseDynamics_filtered.sto")).unwrap();
    t.labels[1] = t.labels[0].clone();
    assert!(matches!(storage::write(&out, &t), Err(IoError::Invalid { .. })));
    assert!(!out.exists());
}

#[test]
fn new_table_writes_nan_and_extremes_readably() {
    let t = StorageTable::new("Results", false, vec!["a".into(), "b".into()], vec![0.0, 1.0 / 3.0], vec![vec![f64::NAN, 1e-300], vec![-1.5e20, 0.1]]);
    let s = storage::to_string(&t);
    assert_eq!(
        s,
        "Results\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\ntime\ta\tb\n\
         0\tNaN\t1e-300\n0.3333333333333333\t-1.5e20\t0.1\n"
    );
    let back = storage::parse(&s, Path::new("new.sto")).unwrap();
    assert!(back.data[0][0].is_nan());
    assert_eq!(back.data[0][1], 1e-300);
    assert_eq!(back.data[1], [-1.5e20, 0.1]);
    assert_eq!(back.time_s[1], 1.0 / 3.0);
}
