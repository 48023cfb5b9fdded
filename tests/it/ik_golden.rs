//! Inverse kinematics against OpenSim 4.6.
//!
//! Cases (inputs and OpenSim 4.6 outputs in `tests/data/ik/`, see
//! `tests/data/SOURCES.md`):
//!
//! * gait10dof18musc `subject01_walk` with OpenSim's `walk_Setup_IK.xml`
//!   (151 frames, 31 markers, 10 coordinates);
//! * arm26 `arm26_elbow_flex.trc` (121 frames, 3 markers, 2 coordinates);
//! * gait2392 (23 coordinates, knee translations as splines of the knee
//!   angle): markers from `sinew fk` on `subject01_walk1_Kinematics.sto`
//!   at 100 Hz, plus seeded 2 mm noise and gaps, in millimetres; two
//!   coordinate tasks. Made and run through OpenSim by
//!   `tools/opensim_ref/ik_gait2392_ref.py`.
//!
//! For every frame:
//! * the objective OpenSim minimises, evaluated by Sinew at Sinew's and at
//!   OpenSim's coordinates, `Σ wᵢ‖eᵢ‖²/W + Σ w_j (q_j − q̂_j)²`, must not be
//!   worse than OpenSim's by more than 0.1 % (relative);
//! * each coordinate must be within 0.05° RMS over the trial (rotational)
//!   or 0.1 mm RMS (translational) of OpenSim's.
//!
//! The end-to-end test runs the `sinew` binary on the setups and checks the
//! files it writes against OpenSim's (labels, header, values).

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use sinew_ik::{CoordinateTarget, CoordinateTask, IkOptions, IkProblem, IkSolver, MarkerTask, TrialResult};
use sinew_io::ik_setup::IkValueType;
use sinew_io::trc::MarkerTable;
use sinew_model::{Model, MotionType};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

struct Solved {
    model: Model,
    problem: IkProblem,
    markers: MarkerTable,
    result: TrialResult,
}

/// Solve a setup through the library, as `sinew ik --setup` does.
fn solve(setup: &Path) -> Solved {
    let s = sinew_io::ik_setup::read(setup).unwrap_or_else(|e| panic!("{e}"));
    let model = sinew_io::osim::load(s.model_file.as_deref().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let markers = sinew_io::trc::read(s.marker_file.as_deref().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let mt: Vec<MarkerTask> = s.tasks.marker_tasks.iter().map(|t| MarkerTask { name: t.name.clone(), apply: t.apply, weight: t.weight }).collect();
    let ct: Vec<CoordinateTask> = s
        .tasks
        .coordinate_tasks
        .iter()
        .map(|t| CoordinateTask {
            name: t.name.clone(),
            apply: t.apply,
            weight: t.weight,
            target: match t.value_type {
                IkValueType::DefaultValue => CoordinateTarget::DefaultValue,
                IkValueType::ManualValue => CoordinateTarget::Value(t.value),
                IkValueType::FromFile => panic!("no from_file task in the golden cases"),
            },
        })
        .collect();
    let options = IkOptions { accuracy: s.accuracy, constraint_weight: s.constraint_weight, ..IkOptions::default() };
    let problem = IkProblem::new(&model, &markers.marker_names, &mt, &ct, options).unwrap();
    let range = sinew_ik::frame_range(&markers.times_s, s.time_range_s[0], s.time_range_s[1]).unwrap();
    let result = sinew_ik::solve_trial(&model, &problem, &markers.times_s, &markers.positions_m, range, false).unwrap();
    Solved { model, problem, markers, result }
}

/// OpenSim's coordinates (rad, m) from its .mot.
fn reference_q(model: &Model, mot: &Path) -> (Vec<f64>, Vec<Vec<f64>>) {
    let table = sinew_io::storage::read(mot).unwrap_or_else(|e| panic!("{e}"));
    let m = sinew_io::motion::motion_from_table(model, &table, mot).unwrap();
    assert!(m.missing.is_empty(), "{}: missing {:?}", mot.display(), m.missing);
    (m.time_s, m.q)
}

/// `Σ wᵢ‖eᵢ‖²/W + Σ w_j (q_j − q̂_j)²` at coordinates `q` for frame `row`.
fn objective(solver: &mut IkSolver, problem: &IkProblem, t: f64, row: &[Vector3<f64>], q: &[f64]) -> f64 {
    let mut x = vec![0.0; problem.n_vars()];
    problem.restrict(q, &mut x);
    let (r, _) = solver.residual_and_jacobian(t, row, &x).unwrap();
    r.norm_squared()
}

#[allow(dead_code)] // fields are read in some tests, printed in all
struct Summary {
    worst_rel_objective: f64,
    worst_rot_rms_deg: (f64, String),
    worst_trans_rms_m: (f64, String),
}

/// Check objective and coordinates against OpenSim's .mot; coordinate RMS
/// tolerances `rot_tol_deg` (rotational) and 0.1 mm (translational).
fn compare(case: &str, s: &Solved, ref_mot: &Path, rot_tol_deg: f64) -> Summary {
    let (t_ref, q_ref) = reference_q(&s.model, ref_mot);
    let res = &s.result;
    assert_eq!(res.q.len(), q_ref.len(), "{case}: frame count");
    for (a, b) in res.times_s.iter().zip(&t_ref) {
        // OpenSim writes times with 8 decimals.
        assert!((a - b).abs() <= 5.1e-9, "{case}: time {a} vs OpenSim {b}");
    }
    for r in &res.reports {
        assert!(!r.flagged(), "{case}: frame at {} s flagged: {r:?}", r.time_s);
    }
    let mut solver = IkSolver::new(&s.model, &s.problem);
    let mut worst_rel: f64 = f64::NEG_INFINITY;
    for (k, &f) in res.frames.iter().enumerate() {
        let t = s.markers.times_s[f];
        let row = &s.markers.positions_m[f];
        let ours = objective(&mut solver, &s.problem, t, row, &res.q[k]);
        // The solver's own report agrees with an independent evaluation.
        assert!((ours - res.reports[k].objective).abs() <= 1e-12 * ours.max(1e-12), "{case}: objective bookkeeping");
        let theirs = objective(&mut solver, &s.problem, t, row, &q_ref[k]);
        let rel = (ours - theirs) / theirs;
        worst_rel = worst_rel.max(rel);
        assert!(ours <= theirs * (1.0 + 1e-3), "{case}: t = {t} s: objective {ours:e} is worse than OpenSim's {theirs:e} by {:.3} %", 100.0 * rel);
    }
    let n = res.q.len() as f64;
    let mut worst_rot = (0.0, String::new());
    let mut worst_trans = (0.0, String::new());
    for (c, coord) in s.model.coordinates().iter().enumerate() {
        let ms: f64 = res.q.iter().zip(&q_ref).map(|(a, b)| (a[c] - b[c]).powi(2)).sum::<f64>() / n;
        let rms = ms.sqrt();
        if coord.motion_type == MotionType::Translational {
            if rms > worst_trans.0 {
                worst_trans = (rms, coord.name.clone());
            }
            assert!(rms <= 1e-4, "{case}: {} differs from OpenSim by {:.4} mm RMS", coord.name, rms * 1e3);
        } else {
            let deg = rms.to_degrees();
            if deg > worst_rot.0 {
                worst_rot = (deg, coord.name.clone());
            }
            assert!(deg <= rot_tol_deg, "{case}: {} differs from OpenSim by {deg:.4} deg RMS", coord.name);
        }
    }
    eprintln!(
        "{case}: {} frames; objective vs OpenSim: worst relative difference {:+.3e} (negative = Sinew lower); \
         worst coordinate RMS difference {:.5} deg ({}), {:.5} mm ({})",
        res.q.len(),
        worst_rel,
        worst_rot.0,
        worst_rot.1,
        worst_trans.0 * 1e3,
        worst_trans.1
    );
    Summary { worst_rel_objective: worst_rel, worst_rot_rms_deg: worst_rot, worst_trans_rms_m: worst_trans }
}

/// OpenSim's marker-error report against ours: same rows; the errors at
/// Sinew's optimum may differ from OpenSim's by what the optimum differs,
/// so this checks the bookkeeping (RMS² · n = total, max ≥ RMS) and that
/// the RMS errors agree within 1 % of OpenSim's.
fn compare_marker_errors(case: &str, s: &Solved, ref_sto: &Path) {
    let table = sinew_io::storage::read(ref_sto).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(table.labels, ["total_squared_error", "marker_error_RMS", "marker_error_max"]);
    assert_eq!(table.n_rows(), s.result.reports.len());
    let n = s.problem.markers.len() as f64;
    let mut worst: f64 = 0.0;
    for (r, row) in s.result.reports.iter().zip(&table.data) {
        assert!((r.rms_error_m.powi(2) * n - r.total_squared_error_m2).abs() <= 1e-12);
        assert!(r.max_error_m >= r.rms_error_m);
        // OpenSim's file obeys the same RMS = sqrt(total / n_in_use), up to
        // its 8-decimal rounding of the total.
        let rounding = 5e-9 * (1.0 + 2.0 * row[1] * n) * 1.01;
        assert!((row[1].powi(2) * n - row[0]).abs() <= rounding, "{case}: OpenSim RMS bookkeeping");
        let rel = (r.rms_error_m - row[1]).abs() / row[1];
        worst = worst.max(rel);
        assert!(rel <= 0.01, "{case}: t = {} s: marker RMS {} m vs OpenSim {} m", r.time_s, r.rms_error_m, row[1]);
    }
    eprintln!("{case}: marker RMS error within {:.3} % of OpenSim's", 100.0 * worst);
}

#[test]
fn gait10dof18musc_walk() {
    let dir = root().join("tests/data/ik/gait10dof18musc");
    let s = solve(&dir.join("walk_Setup_IK.xml"));
    assert_eq!(s.problem.markers.len(), 31, "39 model markers, 8 with apply=false");
    assert_eq!(s.problem.n_vars(), 10);
    compare("gait10dof18musc", &s, &dir.join("opensim-4.6/subject01_walk_IK.mot"), 0.05);
    compare_marker_errors("gait10dof18musc", &s, &dir.join("opensim-4.6/_ik_marker_errors.sto"));
}

#[test]
fn arm26_elbow_flex() {
    let dir = root().join("tests/data/ik/arm26");
    let s = solve(&dir.join("arm26_Setup_IK.xml"));
    assert_eq!((s.problem.markers.len(), s.problem.n_vars()), (3, 2));
    compare("arm26", &s, &dir.join("opensim-4.6/arm26_InverseKinematics.mot"), 0.05);
    compare_marker_errors("arm26", &s, &dir.join("opensim-4.6/arm26_ik_marker_errors.sto"));
}

#[test]
fn gait2392_noisy_markers_with_gaps_and_coordinate_tasks() {
    let dir = root().join("tests/data/ik/gait2392");
    let s = solve(&dir.join("gait2392_Setup_IK.xml"));
    assert_eq!(s.problem.markers.len(), 37, "39 markers, 2 with apply=false");
    assert_eq!(s.problem.coordinate_goals.len(), 2);
    // Gaps: the frame with five markers missing still has 32 observed.
    let f120 = &s.result.reports[120];
    assert_eq!(f120.n_markers_observed, 32);
    // OpenSim run with the setup's accuracy (1e-5): Sinew's objective is
    // lower in every frame (by up to ~2e-4 relative), because OpenSim's
    // optimiser stops early. On the weakly determined subtalar_angle_l that
    // early stop leaves OpenSim 0.054° RMS from its own converged answer
    // (the accuracy 1e-8 run below), so the coordinate tolerance against
    // this file is loosened to 0.1°.
    compare("gait2392 (OpenSim accuracy 1e-5)", &s, &dir.join("opensim-4.6/subject01_walk1_ik.mot"), 0.1);
    // OpenSim run to accuracy 1e-8: the same minimum as Sinew's; the 0.05°
    // requirement holds with a wide margin (observed < 1e-4°).
    let tight = compare("gait2392 (OpenSim accuracy 1e-8)", &s, &dir.join("opensim-4.6/accuracy_1e-8/subject01_walk1_ik.mot"), 0.05);
    assert!(tight.worst_rot_rms_deg.0 < 0.002, "{:?}", tight.worst_rot_rms_deg);
    assert!(tight.worst_rel_objective < 1e-6);
    compare_marker_errors("gait2392", &s, &dir.join("opensim-4.6/subject01_walk1_ik_marker_errors.sto"));
}

// ---- segments -----------------------------------------------------------------

/// The gait10dof18musc walk's model, markers and problem as `solve` sets
/// them up, for solving again with other trial options.
fn walk_problem() -> (Model, MarkerTable, IkProblem, (usize, usize)) {
    let s = solve(&root().join("tests/data/ik/gait10dof18musc/walk_Setup_IK.xml"));
    let range = (s.result.frames[0], *s.result.frames.last().unwrap());
    (s.model, s.markers, s.problem, range)
}

fn trial(
    model: &Model,
    markers: &MarkerTable,
    rows: &[Vec<Vector3<f64>>],
    problem: &IkProblem,
    range: (usize, usize),
    threads: usize,
    min_segment_frames: usize,
) -> TrialResult {
    let o = sinew_ik::TrialOptions { threads: Some(threads), min_segment_frames, record_marker_locations: true };
    sinew_ik::solve_trial_with(model, problem, &markers.times_s, rows, range, &o).unwrap()
}

#[test]
fn segments_are_the_same_on_any_thread_count_and_agree_with_one_piece() {
    assert_eq!(sinew_ik::segment_starts(127, 64), [0]);
    assert_eq!(sinew_ik::segment_starts(128, 64), [0, 64]);
    assert_eq!(sinew_ik::segment_starts(151, 64), [0, 75]);
    assert_eq!(sinew_ik::segment_starts(501, 64), [0, 125, 250, 375]);
    assert_eq!(sinew_ik::segment_starts(10_000, 64).len(), sinew_ik::MAX_SEGMENTS);
    let (model, markers, problem, range) = walk_problem();
    let rows = &markers.positions_m;
    let one = trial(&model, &markers, rows, &problem, range, 1, usize::MAX);
    let seg1 = trial(&model, &markers, rows, &problem, range, 1, 64);
    let seg2 = trial(&model, &markers, rows, &problem, range, 2, 64);
    let seg8 = trial(&model, &markers, rows, &problem, range, 8, 64);
    // Bit for bit the same, whatever the threads.
    assert_eq!(seg1, seg2);
    assert_eq!(seg1, seg8);
    assert!(one.segment_starts.is_empty());
    assert_eq!(seg1.segment_starts, [75], "151 frames: two segments, the seam kept");
    assert!(seg1.reports[75].cold_start && !one.reports[75].cold_start);
    assert_eq!(seg1.frames, one.frames);
    assert_eq!(seg1.times_s, one.times_s);
    // Before the seam, the same frames solved the same way.
    assert_eq!(seg1.q[..75], one.q[..75]);
    assert_eq!(seg1.reports[..75], one.reports[..75]);
    // From the seam on, two converged answers of each frame: within the seam
    // check's 10 × accuracy (1e-4 rad or m), and observed far closer.
    let worst = seg1.q.iter().zip(&one.q).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max);
    assert!(worst > 0.0, "the seam frame starts cold");
    assert!(worst <= 1e-5, "largest coordinate difference to one piece {worst:e}");
    let last = seg1.q.last().unwrap().iter().zip(one.q.last().unwrap()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    // Each run carries its own secant estimate of the Gauss–Newton step's
    // correction from frame to frame (the segment's starts afresh at the
    // seam), so the remainders below the tolerance stay different: 1.4e-8
    // rad at the last frame here, against 8e-7 at the seam and an accuracy
    // of 1e-5.
    assert!(last <= 1e-7, "the warm starts keep the answer within the tolerance's remainder of one piece's: {last:e} at the last frame");
    assert!(seg1.reports.iter().all(|r| r.converged));
}

#[test]
fn a_seam_that_fails_its_check_is_solved_in_one_piece() {
    // The seam frame without data: its segment's cold start holds the
    // default pose, the warm answer the previous frame's; they disagree, so
    // the second segment is solved continuing from the first.
    let (model, markers, problem, range) = walk_problem();
    let mut rows = markers.positions_m.clone();
    let seam = range.0 + 75;
    rows[seam].iter_mut().for_each(|p| *p = Vector3::repeat(f64::NAN));
    let one = trial(&model, &markers, &rows, &problem, range, 1, usize::MAX);
    let seg = trial(&model, &markers, &rows, &problem, range, 2, 64);
    assert!(one.reports[75].no_data);
    assert!(seg.segment_starts.is_empty(), "the seam was not kept");
    assert_eq!(seg.q, one.q);
    assert_eq!(seg.reports, one.reports);
    assert_eq!(seg.marker_locations_m, one.marker_locations_m);
}

// ---- end to end: the `sinew` binary ------------------------------------------

/// A fresh temporary folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_ik_golden_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Copy a committed setup into `dir`, pointing its inputs at the repository
/// copies (absolute paths); outputs stay relative (`out/...` in `dir`).
fn relocated_setup(setup: &Path, dir: &Path) -> PathBuf {
    let data = root().join("tests/data");
    let text = std::fs::read_to_string(setup).unwrap();
    let text = text.replace("../../models/", &format!("{}/models/", data.display())).replace("../../formats/", &format!("{}/formats/", data.display()));
    let p = dir.join(setup.file_name().unwrap());
    std::fs::write(&p, text).unwrap();
    p
}

fn sinew(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap()
}

/// Header lines up to `endheader` and the label row.
fn header(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let lines: Vec<&str> = text.lines().collect();
    let end = lines.iter().position(|l| l.trim() == "endheader").unwrap();
    lines[..=end + 1].iter().map(|l| l.trim_end().to_string()).collect()
}

/// Largest column RMS difference between two storage files with the same
/// labels and rows (rotational columns in degrees in both).
fn max_column_rms(a: &Path, b: &Path) -> f64 {
    let ta = sinew_io::storage::read(a).unwrap();
    let tb = sinew_io::storage::read(b).unwrap();
    assert_eq!(ta.labels, tb.labels);
    assert_eq!(ta.n_rows(), tb.n_rows());
    (0..ta.n_columns())
        .map(|c| {
            let ms: f64 = ta.data.iter().zip(&tb.data).map(|(x, y)| (x[c] - y[c]).powi(2)).sum::<f64>() / ta.n_rows() as f64;
            ms.sqrt()
        })
        .fold(0.0, f64::max)
}

#[test]
fn cli_run_tool_writes_opensim_files() {
    let dir = temp_dir("run_tool_arm26");
    let setup = relocated_setup(&root().join("tests/data/ik/arm26/arm26_Setup_IK.xml"), &dir);
    let out = sinew(&["run-tool", setup.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let reference = root().join("tests/data/ik/arm26/opensim-4.6");
    for (ours, theirs, tol) in
        [("out/arm26_InverseKinematics.mot", "arm26_InverseKinematics.mot", 0.05), ("out/arm26_ik_marker_errors.sto", "arm26_ik_marker_errors.sto", 1e-5)]
    {
        let (ours, theirs) = (dir.join(ours), reference.join(theirs));
        // Same header (name, version, nRows, nColumns, inDegrees, free text) and labels.
        assert_eq!(header(&ours), header(&theirs), "{}", ours.display());
        let d = max_column_rms(&ours, &theirs);
        assert!(d <= tol, "{}: column RMS difference {d}", ours.display());
    }
    let report = sinew_io::storage::read(&dir.join("out/arm26_ik_solver_report.sto")).unwrap();
    assert_eq!(report.labels[..2], ["iterations".to_string(), "converged".to_string()]);
    assert!(report.data.iter().all(|r| r[1] == 1.0), "every frame converged");
}

#[test]
fn cli_ik_setup_and_flags() {
    let dir = temp_dir("ik_gait10dof");
    let setup = relocated_setup(&root().join("tests/data/ik/gait10dof18musc/walk_Setup_IK.xml"), &dir);
    let out = sinew(&["ik", "--setup", setup.to_str().unwrap(), "--marker-locations"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let reference = root().join("tests/data/ik/gait10dof18musc/opensim-4.6");
    let mot = dir.join("out/subject01_walk_IK.mot");
    assert_eq!(header(&mot), header(&reference.join("subject01_walk_IK.mot")));
    assert!(max_column_rms(&mot, &reference.join("subject01_walk_IK.mot")) <= 0.05);
    // The tool has no name: OpenSim's file is `_ik_marker_errors.sto`.
    let err = dir.join("out/_ik_marker_errors.sto");
    assert_eq!(header(&err), header(&reference.join("_ik_marker_errors.sto")));
    let loc = sinew_io::storage::read(&dir.join("out/_ik_model_marker_locations.sto")).unwrap();
    assert_eq!(loc.name, "Model Marker Locations from IK");
    assert_eq!((loc.n_columns(), loc.n_rows()), (3 * 31, 151));
    assert!(loc.labels[0].ends_with("_tx") && loc.labels[2].ends_with("_tz"));

    // Flags: model, markers, a time range; every marker of the file tracked.
    let data = root().join("tests/data");
    let q = dir.join("flags/arm.mot");
    let out = sinew(&[
        "ik",
        "--model",
        data.join("models/arm26/arm26.osim").to_str().unwrap(),
        "--markers",
        data.join("formats/arm26_elbow_flex.trc").to_str().unwrap(),
        "--time",
        "0.1",
        "0.5",
        "--out",
        q.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let t = sinew_io::storage::read(&q).unwrap();
    assert_eq!(t.labels, ["r_shoulder_elev", "r_elbow_flex"]);
    // 120 Hz: frames 12 (0.1 s) to 60 (0.5 s), the TRC's times as written.
    assert_eq!(t.n_rows(), 49);
    assert!((t.time_s[0] - 0.1).abs() < 1e-8 && (t.time_s[48] - 0.5).abs() < 1e-8);
    assert!(dir.join("flags/arm_ik_marker_errors.sto").exists());
}

#[test]
fn cli_bad_input_is_a_clear_error() {
    let dir = temp_dir("bad_input");
    let missing = dir.join("nope.xml");
    let out = sinew(&["ik", "--setup", missing.to_str().unwrap()]);
    assert!(!out.status.success());
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("nope.xml") && msg.contains("cannot read"), "{msg}");

    let foo = dir.join("foo.xml");
    std::fs::write(&foo, "<OpenSimDocument Version=\"40000\"><FooTool/></OpenSimDocument>").unwrap();
    let out = sinew(&["run-tool", foo.to_str().unwrap()]);
    assert!(!out.status.success());
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("<FooTool>") && msg.contains("InverseKinematicsTool"), "{msg}");

    // A setup whose marker file does not exist names that file.
    let setup = dir.join("ik.xml");
    std::fs::write(
        &setup,
        format!(
            "<OpenSimDocument><InverseKinematicsTool><model_file>{}</model_file><marker_file>gone.trc</marker_file></InverseKinematicsTool></OpenSimDocument>",
            root().join("tests/data/models/arm26/arm26.osim").display()
        ),
    )
    .unwrap();
    let out = sinew(&["run-tool", setup.to_str().unwrap()]);
    assert!(!out.status.success());
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("gone.trc"), "{msg}");
}

#[test]
fn cli_from_file_coordinate_task_follows_the_file() {
    // The elbow angles of OpenSim's arm26 IK shifted by +10°, as a
    // coordinate file; a heavy from_file task on r_elbow_flex must pull the
    // solution onto it (the markers alone want the unshifted angles).
    let dir = temp_dir("from_file");
    let data = root().join("tests/data");
    let mut table = sinew_io::storage::read(&data.join("ik/arm26/opensim-4.6/arm26_InverseKinematics.mot")).unwrap();
    let c = table.column("r_elbow_flex").unwrap();
    for row in &mut table.data {
        row[c] += 10.0;
    }
    let coords = dir.join("shifted.mot");
    sinew_io::storage::write(&coords, &table).unwrap();
    let tasks = dir.join("tasks.xml");
    std::fs::write(
        &tasks,
        "<OpenSimDocument Version=\"40000\"><IKTaskSet><objects>\
         <IKCoordinateTask name=\"r_elbow_flex\"><apply>true</apply><weight>1000</weight>\
         <value_type>from_file</value_type></IKCoordinateTask></objects></IKTaskSet></OpenSimDocument>",
    )
    .unwrap();
    let q = dir.join("arm.mot");
    let out = sinew(&[
        "ik",
        "--model",
        data.join("models/arm26/arm26.osim").to_str().unwrap(),
        "--markers",
        data.join("formats/arm26_elbow_flex.trc").to_str().unwrap(),
        "--tasks",
        tasks.to_str().unwrap(),
        "--coordinates",
        coords.to_str().unwrap(),
        "--out",
        q.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let t = sinew_io::storage::read(&q).unwrap();
    assert_eq!(t.n_rows(), table.n_rows());
    let k = t.column("r_elbow_flex").unwrap();
    let worst = t.data.iter().zip(&table.data).map(|(a, b)| (a[k] - b[c]).abs()).fold(0.0, f64::max);
    assert!(worst < 0.05, "elbow off the shifted file by {worst}°");
}

/// The ThoracoscapularShoulderModel's acromioclavicular PointConstraint is
/// enforced (augmented Lagrangian, exact to 1e-10 m), as OpenSim's IK
/// enforces it (references by `tools/opensim_ref/ik_thoracoscapular_ref.py`):
///
/// * markers of 51 poses that OpenSim assembled to satisfy the constraint:
///   Sinew recovers those poses to 1e-6° (OpenSim, run to accuracy 1e-8,
///   stays up to 1.5° away on the weakly determined glenohumeral angles);
/// * the same markers with 2 mm noise: Sinew's marker objective is never
///   above OpenSim's, the constraint holds, the thorax, clavicle and scapula
///   angles agree with OpenSim's to 0.01° and the humerus orientation to
///   0.05° — its three gimbal angles are compared through the rotation they
///   produce, since near zero elevation plane and axial rotation trade off
///   (their separate values differ by up to ~110° between equally good fits).
#[test]
fn thoracoscapular_point_constraint_is_enforced() {
    let dir = root().join("tests/data/ik/thoracoscapular");
    let s = solve(&dir.join("setup_IK.xml"));
    assert_eq!(s.problem.n_point_constraints, 1);
    assert!(s.problem.warnings.iter().all(|w| !w.contains("point constraint")), "{:?}", s.problem.warnings);
    let (t_truth, q_truth) = reference_q(&s.model, &dir.join("truth.mot"));
    assert_eq!(t_truth.len(), s.result.q.len());
    let mut worst: f64 = 0.0;
    for (q, qt) in s.result.q.iter().zip(&q_truth) {
        for (a, b) in q.iter().zip(qt) {
            worst = worst.max((a - b).abs());
        }
    }
    assert!(worst.to_degrees() < 1e-6, "exact markers: {}° from the assembled poses", worst.to_degrees());
    for r in &s.result.reports {
        assert!(r.constraint_violation_m <= 1e-10, "{r:?}");
    }

    let s = solve(&dir.join("setup_IK_noisy.xml"));
    let (_, q_ref) = reference_q(&s.model, &dir.join("opensim46_ik_noisy.mot"));
    let errors = sinew_io::storage::read(&dir.join("opensim46_ik_noisy_marker_errors.sto")).unwrap();
    let humerus = s.model.body_index("humerus").unwrap();
    let (mut ws_a, mut ws_b) = (sinew_model::Workspace::new(&s.model), sinew_model::Workspace::new(&s.model));
    let (mut worst_girdle, mut worst_humerus, mut worst_violation): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for (k, (q, qr)) in s.result.q.iter().zip(&q_ref).enumerate() {
        let r = &s.result.reports[k];
        worst_violation = worst_violation.max(r.constraint_violation_m);
        // OpenSim prints the total squared error to 8 decimals (m²).
        assert!(r.total_squared_error_m2 <= errors.data[k][0] + 5e-9, "frame {k}: {} vs OpenSim {}", r.total_squared_error_m2, errors.data[k][0]);
        for (c, coord) in s.model.coordinates().iter().enumerate() {
            if coord.joint != s.model.joints().iter().position(|j| j.child == humerus).unwrap() {
                worst_girdle = worst_girdle.max((q[c] - qr[c]).abs());
            }
        }
        ws_a.forward_kinematics(&s.model, q).unwrap();
        ws_b.forward_kinematics(&s.model, qr).unwrap();
        worst_humerus = worst_humerus.max(ws_a.x_gb[humerus].rotation.angle_to(&ws_b.x_gb[humerus].rotation));
    }
    eprintln!(
        "thoracoscapular, 2 mm noise: AC violation ≤ {worst_violation:.1e} m; thorax/clavicle/scapula within {:.2e}° of OpenSim, humerus orientation within {:.2e}°",
        worst_girdle.to_degrees(),
        worst_humerus.to_degrees()
    );
    assert!(worst_violation <= 1e-10);
    assert!(worst_girdle.to_degrees() < 0.01, "{}", worst_girdle.to_degrees());
    assert!(worst_humerus.to_degrees() < 0.05, "{}", worst_humerus.to_degrees());
}

/// `from_file` coordinate tasks: the targets come from OpenSim's
/// interpolating quintic splines of the coordinate file, here a 20 Hz file
/// (every third row of OpenSim's own IK result, knee offset by 8·sin 2πt
/// degrees so the task pulls against the markers) for 60 Hz markers; the
/// targets between its rows are the spline's. Against OpenSim run to
/// accuracy 1e-8 (`tools/opensim_ref/ik_from_file_ref.py`): every rotational
/// coordinate within 1e-4° at every frame (a natural cubic spline, as Sinew
/// used before, was 0.21° off on the knee).
#[test]
fn from_file_coordinate_tasks_match_opensim() {
    let dir = temp_dir("from_file_tasks_vs_opensim");
    let src = root().join("tests/data/ik/from_file");
    let text = std::fs::read_to_string(relocated_setup(&src.join("setup_IK.xml"), &dir)).unwrap();
    let text = text
        .replace("targets.mot", &src.join("targets.mot").display().to_string())
        .replace("<output_motion_file> opensim46_ik.mot", "<output_motion_file> out/ik.mot");
    let setup = dir.join("setup_IK.xml");
    std::fs::write(&setup, text).unwrap();
    let out = sinew(&["ik", "--setup", setup.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let ours = sinew_io::storage::read(&dir.join("out/ik.mot")).unwrap();
    let theirs = sinew_io::storage::read(&src.join("opensim46_ik.mot")).unwrap();
    assert_eq!(ours.labels, theirs.labels);
    assert_eq!(ours.n_rows(), theirs.n_rows());
    let mut worst = (0.0f64, String::new());
    for (c, l) in ours.labels.iter().enumerate() {
        if l.starts_with("pelvis_t") {
            continue; // translations, m
        }
        let d = ours.data.iter().zip(&theirs.data).map(|(a, b)| (a[c] - b[c]).abs()).fold(0.0, f64::max);
        if d > worst.0 {
            worst = (d, l.clone());
        }
    }
    eprintln!("from_file tasks: largest difference from OpenSim {:.2e}° ({})", worst.0, worst.1);
    assert!(worst.0 < 1e-4, "{worst:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
