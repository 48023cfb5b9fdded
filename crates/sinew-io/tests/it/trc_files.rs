//! `.trc` reader/writer on real OpenSim example files (tests/data/formats/).

#![allow(clippy::excessive_precision)] // literals are the files' text, verbatim

use std::path::Path;

use crate::common::{close, data, naive_cells, text, tmp};
use nalgebra::Vector3;
use sinew_io::IoError;
use sinew_io::trc::{self, LengthUnit, MarkerTable};

/// Every coordinate of every data row equals the file's text / 1000 (the
/// files are in mm), split here without the crate's parser.
fn assert_matches_text(t: &MarkerTable, file_text: &str) {
    let rows: Vec<&str> = file_text.lines().skip(5).filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(rows.len(), t.n_frames());
    for (f, line) in rows.iter().enumerate() {
        let cells = naive_cells(line);
        assert_eq!(t.frame_numbers[f], cells[0].parse::<i64>().unwrap());
        assert_eq!(t.times_s[f], cells[1].parse::<f64>().unwrap());
        for m in 0..t.n_markers() {
            for k in 0..3 {
                let mm: f64 = cells[2 + 3 * m + k].parse().unwrap();
                assert_eq!(t.positions_m[f][m][k], mm / 1000.0, "frame {f} marker {m} axis {k}");
            }
        }
    }
}

#[test]
fn gait10dof_walk_shape_and_values() {
    let t = trc::read(&data("subject01_walk.trc")).unwrap();
    assert_eq!(t.n_frames(), 151);
    assert_eq!(t.n_markers(), 41);
    assert_eq!(t.header.num_frames, 151);
    assert_eq!(t.header.num_markers, 41);
    assert_eq!(t.header.units, LengthUnit::Millimetres);
    assert_eq!(t.header.data_rate_hz, 60.0);
    assert_eq!(t.header.camera_rate_hz, 60.0);
    assert_eq!(t.header.orig_data_start_frame, 1);
    assert_eq!(t.header.orig_num_frames, 151);
    assert_eq!(t.header.path_file_type, "PathFileType\t4\t(X/Y/Z)\tsubject01_walk1.trc");
    assert_eq!(t.marker_names[0], "R.ASIS");
    assert_eq!(t.marker_names[40], "Top.Head");
    assert_eq!(t.marker_index("V.Sacral"), Some(2));
    assert!(t.warnings.is_empty(), "{:?}", t.warnings);
    // File line 7: "1	0.000000	617.247620	1055.275020	170.781980 ..."
    assert_eq!(t.positions_m[0][0], Vector3::new(617.247620, 1055.275020, 170.781980) / 1000.0);
    // Line 8 time 0.017000, last line frame 151 at 2.5 s, R.ASIS 597.613650 ...
    assert_eq!(t.times_s[1], 0.017);
    assert_eq!((t.frame_numbers[150], t.times_s[150]), (151, 2.5));
    assert_eq!(t.positions_m[150][0][0], 0.59761365);
    assert_matches_text(&t, &text("subject01_walk.trc"));
}

#[test]
fn arm26_shape_and_values() {
    let t = trc::read(&data("arm26_elbow_flex.trc")).unwrap();
    assert_eq!((t.n_frames(), t.n_markers()), (121, 3));
    assert_eq!(t.marker_names, ["r_acromion", "r_humerus_epicondyle", "r_radius_styloid"]);
    assert_eq!(t.header.data_rate_hz, 120.0);
    assert!(t.warnings.is_empty(), "{:?}", t.warnings);
    // Line 126: "120	0.9916666669999999	-11.96689527	840.5931047300001	170.5931047 ..."
    assert_eq!(t.times_s[119], 0.9916666669999999);
    assert_eq!(t.positions_m[119][0][1], 840.5931047300001 / 1000.0);
    assert_matches_text(&t, &text("arm26_elbow_flex.trc"));
}

fn assert_tables_close(a: &MarkerTable, b: &MarkerTable, rel: f64) {
    assert_eq!(a.marker_names, b.marker_names);
    assert_eq!(a.frame_numbers, b.frame_numbers);
    assert_eq!(a.times_s, b.times_s);
    assert_eq!(a.n_frames(), b.n_frames());
    for (ra, rb) in a.positions_m.iter().zip(&b.positions_m) {
        for (pa, pb) in ra.iter().zip(rb) {
            for k in 0..3 {
                assert!(close(pa[k], pb[k], rel), "{pa} vs {pb}");
            }
        }
    }
}

#[test]
fn round_trip_in_every_unit() {
    for file in ["subject01_walk.trc", "arm26_elbow_flex.trc"] {
        let t = trc::read(&data(file)).unwrap();
        for units in [LengthUnit::Millimetres, LengthUnit::Centimetres, LengthUnit::Metres] {
            let out = tmp(&format!("{file}.{units}.trc"));
            trc::write(&out, &t, units).unwrap();
            let back = trc::read(&out).unwrap();
            assert_eq!(back.header.units, units);
            assert!(back.warnings.is_empty(), "{:?}", back.warnings);
            assert_eq!(back.header.path_file_type, t.header.path_file_type);
            assert_eq!(back.header.data_rate_hz, t.header.data_rate_hz);
            assert_eq!(back.header.num_frames, t.n_frames());
            // The writer picks digits that read back to the same metres, so
            // mm (the files' unit) and m are exact. In cm, 13% of the values
            // have no such decimal and come back 1 ulp off (measured max
            // 1.7e-16 relative), hence the brief's 1e-12 bound there.
            let rel = if units == LengthUnit::Centimetres { 1e-12 } else { 0.0 };
            assert_tables_close(&t, &back, rel);
        }
    }
}

#[test]
fn mm_to_m_conversion_scales_by_1000() {
    let t = trc::read(&data("arm26_elbow_flex.trc")).unwrap();
    let m = trc::parse(&trc::to_string(&t, LengthUnit::Metres), Path::new("m.trc")).unwrap();
    let cells = naive_cells(trc::to_string(&t, LengthUnit::Metres).lines().nth(6).unwrap());
    // First data row of the file: -13.05452443 mm -> -0.01305452443 m.
    assert_eq!(cells[2], "-0.01305452443");
    assert_eq!(m.positions_m[0][0][0], -13.05452443 / 1000.0);
    let units_line = trc::to_string(&t, LengthUnit::Metres).lines().nth(2).unwrap().to_string();
    assert_eq!(units_line, "120\t120\t121\t3\tm\t120\t1\t121");
}

#[test]
fn crlf_and_trailing_blank_lines_give_the_same_table() {
    let lf = text("arm26_elbow_flex.trc");
    let crlf = lf.replace('\n', "\r\n") + "\r\n\r\n";
    let a = trc::parse(&lf, Path::new("lf.trc")).unwrap();
    let b = trc::parse(&crlf, Path::new("crlf.trc")).unwrap();
    assert_tables_close(&a, &b, 0.0);
    assert_eq!(a.header, b.header);
    assert!(b.warnings.is_empty());
}

#[test]
fn gaps_survive_a_round_trip_and_load_as_empty_cells() {
    let mut t = trc::read(&data("arm26_elbow_flex.trc")).unwrap();
    t.positions_m[3][1] = Vector3::repeat(f64::NAN);
    t.positions_m[5][2] = Vector3::new(0.1, f64::NAN, 0.2); // partial -> whole marker is a gap
    let s = trc::to_string(&t, LengthUnit::Millimetres);
    let line = s.lines().nth(6 + 3).unwrap();
    assert_eq!(naive_cells(line)[5..8], ["", "", ""]);
    let back = trc::parse(&s, Path::new("gap.trc")).unwrap();
    assert!(back.positions_m[3][1].iter().all(|c| c.is_nan()));
    assert!(back.positions_m[5][2].iter().all(|c| c.is_nan()));
    assert_eq!(back.positions_m[3][0], t.positions_m[3][0]);
}

#[test]
fn short_rows_and_frame_count_mismatch_are_errors_unless_allowed() {
    let mut lines: Vec<String> = text("arm26_elbow_flex.trc").lines().map(String::from).collect();
    // Row of frame 1 (line 7): drop the last marker's columns and trailing tab.
    let cells: Vec<&str> = lines[6].split('\t').collect();
    lines[6] = cells[..8].join("\t");
    // Frame 2 (line 8): marker 1 written NaN.
    let mut c2: Vec<String> = lines[7].split('\t').map(String::from).collect();
    for c in &mut c2[2..5] {
        *c = "NaN".into();
    }
    lines[7] = c2.join("\t");
    // Declare 200 frames.
    lines[2] = lines[2].replacen("121", "200", 1);
    match trc::parse(&lines.join("\n"), Path::new("x.trc")) {
        Err(IoError::Parse { line: 7, msg, .. }) => assert!(msg.contains("fewer than") && msg.contains("allow_ragged"), "{msg}"),
        other => panic!("a short row must be an error by default, got {other:?}"),
    }
    let t = trc::parse_with(&lines.join("\n"), Path::new("x.trc"), &trc::TrcOptions { allow_ragged: true }).unwrap();
    assert_eq!(t.n_frames(), 121);
    assert_eq!(t.header.num_frames, 200);
    assert!(t.positions_m[0][2].iter().all(|c| c.is_nan()));
    assert!(!t.positions_m[0][1].iter().any(|c| c.is_nan()));
    assert!(t.positions_m[1][0].iter().all(|c| c.is_nan()));
    assert_eq!(t.warnings.len(), 2, "{:?}", t.warnings);
    assert!(t.warnings.iter().any(|w| w.contains("NumFrames = 200")));
    assert!(t.warnings.iter().any(|w| w.contains("line 7")));
}

fn parse_err(text: &str) -> (usize, String) {
    match trc::parse(text, Path::new("bad.trc")) {
        Err(IoError::Parse { path, line, msg }) => {
            assert_eq!(path, Path::new("bad.trc"));
            (line, msg)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn truncated_header_is_an_error_at_the_missing_line() {
    let full = text("arm26_elbow_flex.trc");
    for keep in 0..5 {
        let cut: String = full.lines().take(keep).map(|l| format!("{l}\n")).collect();
        let (line, msg) = parse_err(&cut);
        assert_eq!(line, keep + 1, "{msg}");
        assert!(msg.contains("header"), "{msg}");
    }
}

#[test]
fn non_numeric_cell_names_line_and_column() {
    let bad = text("arm26_elbow_flex.trc").replacen("839.59935237", "839.5x", 1);
    let (line, msg) = parse_err(&bad);
    assert_eq!(line, 8);
    assert!(msg.contains("column 4") && msg.contains("Y1") && msg.contains("'839.5x'"), "{msg}");
    let bad_time = text("arm26_elbow_flex.trc").replacen("0.008333333", "zero", 1);
    let (line, msg) = parse_err(&bad_time);
    assert_eq!(line, 8);
    assert!(msg.contains("column 2"), "{msg}");
}

#[test]
fn duplicate_marker_name_is_an_error_on_line_4() {
    let bad = text("arm26_elbow_flex.trc").replacen("r_radius_styloid", "r_acromion", 1);
    let (line, msg) = parse_err(&bad);
    assert_eq!(line, 4);
    assert!(msg.contains("duplicate") && msg.contains("r_acromion"), "{msg}");
}

#[test]
fn too_many_columns_is_an_error() {
    let mut lines: Vec<String> = text("arm26_elbow_flex.trc").lines().map(String::from).collect();
    lines[9].push_str("1.0\t");
    let (line, msg) = parse_err(&lines.join("\n"));
    assert_eq!(line, 10);
    assert!(msg.contains("too many columns") && msg.contains("column 12"), "{msg}");
}

#[test]
fn unknown_units_is_an_error_on_line_3() {
    let bad = text("arm26_elbow_flex.trc").replacen("\tmm\t", "\tinch\t", 1);
    let (line, msg) = parse_err(&bad);
    assert_eq!(line, 3);
    assert!(msg.contains("'inch'"), "{msg}");
}

#[test]
fn header_key_value_count_mismatch_is_an_error() {
    let bad = text("arm26_elbow_flex.trc").replacen("120\t120\t121", "120\t121", 1);
    let (line, _) = parse_err(&bad);
    assert_eq!(line, 3);
}

#[test]
fn read_of_missing_file_is_a_read_error() {
    let err = trc::read(Path::new("/nonexistent/x.trc")).unwrap_err();
    assert!(matches!(err, IoError::Read { .. }), "{err:?}");
}

#[test]
fn write_rejects_inconsistent_tables_and_leaves_no_file() {
    let mut t = trc::read(&data("arm26_elbow_flex.trc")).unwrap();
    t.positions_m[4].pop();
    let out = tmp("inconsistent.trc");
    let err = trc::write(&out, &t, LengthUnit::Millimetres).unwrap_err();
    assert!(matches!(err, IoError::Invalid { .. }), "{err:?}");
    assert!(!out.exists());
    let mut t = trc::read(&data("arm26_elbow_flex.trc")).unwrap();
    t.marker_names[1] = "a\tb".into();
    assert!(matches!(trc::write(&out, &t, LengthUnit::Metres), Err(IoError::Invalid { .. })));
}

#[test]
fn new_table_writes_a_default_header() {
    let t = MarkerTable::new(vec!["A".into()], vec![0.0, 0.5], vec![vec![Vector3::new(1.0, 2.0, 3.0)], vec![Vector3::new(-1.0, 0.25, 1e-3)]], 2.0);
    let out = tmp("new.trc");
    trc::write(&out, &t, LengthUnit::Millimetres).unwrap();
    let s = std::fs::read_to_string(&out).unwrap();
    let expected = "PathFileType\t4\t(X/Y/Z)\t".to_string()
        + out.file_name().unwrap().to_str().unwrap()
        + "\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n\
           2\t2\t2\t1\tmm\t2\t1\t2\nFrame#\tTime\tA\t\t\t\n\t\tX1\tY1\tZ1\t\n\n\
           1\t0\t1000\t2000\t3000\t\n2\t0.5\t-1000\t250\t1\t\n";
    assert_eq!(s, expected);
}
