//! The `analyze` study stage: a gait study IK → ID → SO → analyze whose
//! joint reactions equal `sinew analyze` run by hand on the job's own IK and
//! SO outputs (byte for byte), whose summary peaks are the maxima of that
//! file, and whose bad `[analyze]` settings `sinew check` names by file and
//! key.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-analyze-stage-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// (exit code, stdout + stderr).
fn sinew(args: &[&str]) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).env("CI", "1").output().unwrap();
    (o.status.code().unwrap_or(-1), format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr)))
}

fn study(dir: &Path, analyze: &str) -> PathBuf {
    let r = root();
    let text = format!(
        r#"name = "jr"
output_dir = "out"
[defaults]
stages = ["ik", "id", "so", "analyze"]
lowpass_hz = 6.0
time = [0.6, 0.9]
[models.gait]
file = "{model}"
ik_tasks = "{tasks}"
actuators = "{reserves}"
[[trials]]
name = "walk"
model = "gait"
markers = "{trc}"
grf = "{grf}"
external_loads = "{el}"
{analyze}
"#,
        model = r.join("models/gait10dof18musc_subject01.osim").display(),
        tasks = r.join("motions/subject01_walk_Setup_IK.xml").display(),
        reserves = r.join("models/gait10dof18musc_reserves.xml").display(),
        trc = r.join("motions/subject01_walk.trc").display(),
        grf = r.join("motions/subject01_walk_grf.mot").display(),
        el = r.join("motions/subject01_walk_grf.xml").display(),
    );
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    p
}

const ANALYZE: &str = r#"[analyze]
analyses = ["JointReaction"]
joint_reactions = [{ joint = "knee_r", on = "child", in = "child" }, { joint = "hip_r" }]
"#;

#[test]
fn joint_reactions_equal_sinew_analyze_on_the_jobs_outputs() {
    let dir = scratch("run");
    let s = study(&dir, ANALYZE);
    let (code, out) = sinew(&["run", s.to_str().unwrap(), "--threads", "1"]);
    assert_eq!(code, 0, "{out}");
    let job = dir.join("out/jr/walk");
    let stage_file = job.join("walk_JointReaction_ReactionLoads.sto");
    assert!(stage_file.exists(), "{out}");
    // The manifest lists the output with its hash, as the other stages' files.
    let manifest = std::fs::read_to_string(job.join("manifest.json")).unwrap();
    assert!(manifest.contains("walk_JointReaction_ReactionLoads.sto"), "{manifest}");
    assert!(manifest.contains("\"stage\": \"analyze\""), "{manifest}");

    // By hand: the same analysis on the job's IK and SO files.
    let hand = dir.join("hand");
    std::fs::create_dir_all(&hand).unwrap();
    let r = root();
    let p = |x: &str| r.join(x).display().to_string();
    let ik = job.join("walk_ik.mot").display().to_string();
    let so = job.join("walk_StaticOptimization_force.sto").display().to_string();
    let (code, msg) = sinew(&[
        "analyze",
        "--model",
        &p("models/gait10dof18musc_subject01.osim"),
        "--coordinates",
        &ik,
        "--external-loads",
        &p("motions/subject01_walk_grf.xml"),
        "--actuators",
        &p("models/gait10dof18musc_reserves.xml"),
        "--forces-file",
        &so,
        "--joint-reaction",
        "knee_r:child:child",
        "--joint-reaction",
        "hip_r",
        "--lowpass-hz",
        "6",
        "--time",
        "0.6",
        "0.9",
        "--out-dir",
        hand.to_str().unwrap(),
        "--name",
        "walk",
    ]);
    assert_eq!(code, 0, "{msg}");
    let by_hand = std::fs::read(hand.join("walk_JointReaction_ReactionLoads.sto")).unwrap();
    assert_eq!(std::fs::read(&stage_file).unwrap(), by_hand, "the stage's joint reactions differ from `sinew analyze` on the same files");

    // Summary peaks: the maxima over the rows of that file's resultants.
    let table = sinew_io::storage::read(&stage_file).unwrap();
    let csv = std::fs::read_to_string(dir.join("out/jr/summary.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.find(|l| l.starts_with("walk,")).unwrap().split(',').collect();
    let value = |k: &str| -> f64 { row[header.iter().position(|h| *h == k).unwrap_or_else(|| panic!("no column {k} in {header:?}"))].parse().unwrap() };
    let model = sinew_io::osim::load(&r.join("models/gait10dof18musc_subject01.osim")).unwrap();
    let weight_n = model.total_mass_kg() * model.gravity().norm();
    for (prefix, label) in [("knee_r_on_tibia_r_in_tibia_r", "knee_r_on_tibia_r"), ("hip_r_on_femur_r_in_ground", "hip_r_on_femur_r")] {
        let c = table.labels.iter().position(|l| *l == format!("{prefix}_fx")).unwrap();
        let norm = |row: &Vec<f64>, k: usize| (row[k].powi(2) + row[k + 1].powi(2) + row[k + 2].powi(2)).sqrt();
        let f = table.data.iter().map(|r| norm(r, c)).fold(0.0, f64::max);
        let m = table.data.iter().map(|r| norm(r, c + 3)).fold(0.0, f64::max);
        // The summary prints shortest round-trip decimals of the same numbers.
        assert_eq!(value(&format!("jr_peak_force_n_{label}")), f, "{label}");
        assert_eq!(value(&format!("jr_peak_moment_nm_{label}")), m, "{label}");
        assert_eq!(value(&format!("jr_peak_force_bw_{label}")), f / weight_n, "{label}");
        // A walking knee carries a few body weights.
        assert!(f / weight_n > 1.0 && f / weight_n < 10.0, "{label}: {} BW", f / weight_n);
    }
    // The report's table of peaks.
    let md = std::fs::read_to_string(dir.join("out/jr/joint_reactions.md")).unwrap();
    assert!(md.contains("| walk | knee_r_on_tibia_r |") && md.contains("| walk | hip_r_on_femur_r |"), "{md}");
    let html = std::fs::read_to_string(dir.join("out/jr/report.html")).unwrap();
    assert!(html.contains("Joint reaction peaks"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_names_the_study_file_and_key() {
    let dir = scratch("check");
    let s = study(&dir, "[analyze]\nanalyses = [\"JointReaction\"]\njoint_reactions = [{ joint = \"knee_rr\" }]\n");
    let (code, out) = sinew(&["check", s.to_str().unwrap()]);
    assert_ne!(code, 0, "{out}");
    assert!(out.contains(&s.display().to_string()) && out.contains("[analyze] joint_reactions[0].joint = 'knee_rr'"), "{out}");
    let s = study(&dir, "[analyze]\nanalyses = [\"JointReactions\"]\n");
    let (code, out) = sinew(&["check", s.to_str().unwrap()]);
    assert_ne!(code, 0, "{out}");
    assert!(out.contains(&s.display().to_string()) && out.contains("[analyze] analyses = [\"JointReactions\"]: unknown analysis"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}
