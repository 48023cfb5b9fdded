//! Trajectories from CSV, .sto and .trc files (read by `sinew-io`): the
//! same numbers through every format, and clear errors naming the file and
//! line; alignment errors naming the files, row or column.

use std::path::{Path, PathBuf};

use approx::assert_relative_eq;
use sinew_io::trajectory::{Trajectory, parse_csv, read};
use sinew_metrics::trajectory::{AlignedPair, align};
use sinew_metrics::{MetricsError, discrete_frechet, r_squared};

/// Both files read and aligned (what `sinew metrics` does through
/// `sinew_pipeline::tools::load_aligned`).
fn load_aligned(reference: &Path, candidate: &Path, columns: Option<&[String]>, candidate_columns: Option<&[String]>) -> Result<AlignedPair, MetricsError> {
    align(&read(reference).unwrap(), &read(candidate).unwrap(), columns, candidate_columns)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sinew-metrics-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

const HUMAN: &str = "time,x,y\n0,0.5500,0.0000\n0.25,0.5499,0.0088\n0.5,0.5488,0.0348\n0.75,0.5439,0.0771\n";
const EXO: &str = "# comment lines are skipped\ntime,ex,ey\n0,0.5497,0.0174\n0.25,0.5493,0.0267\n\n0.5,0.5479,0.0459\n0.75,0.5438,0.0778\n";

#[test]
fn csv_with_time_column_and_renamed_candidate_columns() {
    let h = parse_csv(HUMAN, Path::new("h.csv")).unwrap();
    let e = parse_csv(EXO, Path::new("e.csv")).unwrap();
    assert_eq!(h.labels, ["x", "y"]);
    assert_eq!(h.time_s.as_deref(), Some(&[0.0, 0.25, 0.5, 0.75][..]));
    assert_eq!(e.rows[2], [0.5479, 0.0459]);
    let cand = ["ex".to_string(), "ey".to_string()];
    let pair = align(&h, &e, None, Some(&cand)).unwrap();
    assert_eq!(pair.columns, ["x", "y"]);
    // First pair (0.55, 0) vs (0.5497, 0.0174) is the farthest coupled pair here.
    let d = discrete_frechet(&pair.reference, &pair.candidate).unwrap();
    assert_relative_eq!(d, (0.0003f64.powi(2) + 0.0174f64.powi(2)).sqrt(), max_relative = 1e-9);
}

#[test]
fn sto_and_csv_give_the_same_metric() {
    let h = parse_csv(HUMAN, Path::new("h.csv")).unwrap();
    let e = parse_csv(EXO, Path::new("e.csv")).unwrap();
    let to_sto = |t: &Trajectory, path: &Path| {
        let table = sinew_io::storage::StorageTable::new("hand", false, vec!["hand_x".into(), "hand_y".into()], t.time_s.clone().unwrap(), t.rows.clone());
        sinew_io::storage::write(path, &table).unwrap();
    };
    let (hp, ep) = (scratch("human.sto"), scratch("exo.mot"));
    to_sto(&h, &hp);
    to_sto(&e, &ep);
    let from_files = load_aligned(&hp, &ep, Some(&["hand_x".into(), "hand_y".into()]), None).unwrap();
    let cand = ["ex".to_string(), "ey".to_string()];
    let from_csv = align(&h, &e, None, Some(&cand)).unwrap();
    assert_eq!(from_files.reference, from_csv.reference);
    assert_eq!(r_squared(&from_files.reference, &from_files.candidate).unwrap(), r_squared(&from_csv.reference, &from_csv.candidate).unwrap());
}

#[test]
fn trc_markers_become_xyz_columns_in_metres() {
    use nalgebra::Vector3;
    use sinew_io::trc::{LengthUnit, MarkerTable};
    let positions = vec![vec![Vector3::new(0.1, 0.2, 0.3)], vec![Vector3::new(0.4, 0.5, 0.6)]];
    let table = MarkerTable::new(vec!["Hand".into()], vec![0.0, 0.01], positions, 100.0);
    let path = scratch("hand.trc");
    // Written in mm, read back in metres.
    sinew_io::trc::write(&path, &table, LengthUnit::Millimetres).unwrap();
    let t = read(&path).unwrap();
    assert_eq!(t.labels, ["Hand.X", "Hand.Y", "Hand.Z"]);
    assert_relative_eq!(t.rows[1][2], 0.6, max_relative = 1e-12);
    assert_relative_eq!(t.rows[0][0], 0.1, max_relative = 1e-12);
}

#[test]
fn row_count_mismatch_names_both_files() {
    let (a, b) = (scratch("ref_rows.csv"), scratch("cand_rows.csv"));
    std::fs::write(&a, HUMAN).unwrap();
    std::fs::write(&b, "time,x,y\n0,0.55,0\n0.25,0.54,0.01\n").unwrap();
    let e = load_aligned(&a, &b, None, None).unwrap_err();
    assert!(matches!(e, MetricsError::RowCount { reference_rows: 4, candidate_rows: 2, .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("ref_rows.csv") && msg.contains("cand_rows.csv"), "{msg}");
}

#[test]
fn time_mismatch_names_the_row() {
    let h = parse_csv(HUMAN, Path::new("h.csv")).unwrap();
    let shifted = HUMAN.replace("0.5,0.5488", "0.51,0.5488");
    let c = parse_csv(&shifted, Path::new("c.csv")).unwrap();
    let e = align(&h, &c, None, None).unwrap_err();
    assert!(matches!(e, MetricsError::TimeMismatch { row: 3, .. }), "{e}");
    assert!(e.to_string().contains("0.51"), "{e}");
}

#[test]
fn missing_column_lists_the_available_ones() {
    let h = parse_csv(HUMAN, Path::new("h.csv")).unwrap();
    let e = parse_csv(EXO, Path::new("exo.csv")).unwrap();
    let err = align(&h, &e, None, None).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("exo.csv") && msg.contains("no column 'x'") && msg.contains("ex, ey"), "{msg}");
    let one = ["ex".to_string()];
    let err = align(&h, &e, None, Some(&one)).unwrap_err();
    assert!(err.to_string().contains("1 candidate columns were named but 2"), "{err}");
}

#[test]
fn bad_csv_cells_name_line_and_column() {
    let bad = "time,x,y\n0,0.55,0\n0.25,abc,0.01\n";
    let e = parse_csv(bad, Path::new("bad.csv")).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("bad.csv:3:") && msg.contains("column 'x'") && msg.contains("'abc'"), "{msg}");
    let short = "time,x,y\n0,0.55\n";
    let msg = parse_csv(short, Path::new("s.csv")).unwrap_err().to_string();
    assert!(msg.starts_with("s.csv:2:") && msg.contains("expected 3 cells"), "{msg}");
    let msg = parse_csv("time\n0\n", Path::new("t.csv")).unwrap_err().to_string();
    assert!(msg.contains("no data columns"), "{msg}");
    let msg = parse_csv("x,y\n", Path::new("e.csv")).unwrap_err().to_string();
    assert!(msg.contains("no data rows"), "{msg}");
    let msg = parse_csv("x,y\n1,inf\n", Path::new("i.csv")).unwrap_err().to_string();
    assert!(msg.contains("not finite"), "{msg}");
}

#[test]
fn unknown_extension_and_missing_file() {
    let e = read(Path::new("curve.xlsx")).unwrap_err();
    assert!(e.to_string().contains("expected .csv, .sto, .mot or .trc"), "{e}");
    let e = read(Path::new("/nonexistent/dir/h.csv")).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/dir/h.csv"), "{e}");
}
