//! End-to-end runs of `sinew analyze` and `sinew run-tool` on AnalyzeTool
//! setups.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn sinew(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().expect("run sinew")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-cli-analyze-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn max_diff(a: &Path, b: &Path) -> f64 {
    let (a, b) = (sinew_io::storage::read(a).unwrap(), sinew_io::storage::read(b).unwrap());
    assert_eq!(a.labels, b.labels);
    a.data.iter().zip(&b.data).flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs())).fold(0.0, f64::max)
}

/// `run-tool` on an AnalyzeTool setup with an analysis Sinew does not
/// implement fails, naming it (and writes nothing).
#[test]
fn unknown_analysis_fails_with_its_name() {
    let d = tmp("unknown");
    let src = std::fs::read_to_string(repo("tests/data/analyses/gait2392/analyses/setup.xml")).unwrap();
    let bad = src
        .replace(
            "<model_file>subject01_simbody.osim",
            &format!("<model_file>{}", repo("tests/data/analyses/gait2392/analyses/subject01_simbody.osim").display()),
        )
        .replace(
            "<coordinates_file>subject01_walk1_ik.mot",
            &format!("<coordinates_file>{}", repo("tests/data/analyses/gait2392/analyses/subject01_walk1_ik.mot").display()),
        )
        .replace(
            "<PointKinematics name=\"PointKinematics\">",
            "<Actuation name=\"Actuation\"><on>true</on></Actuation><PointKinematics name=\"PointKinematics\">",
        );
    let setup = d.join("setup.xml");
    std::fs::write(&setup, bad).unwrap();
    let o = sinew(&["run-tool", setup.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("Actuation 'Actuation'") && err.contains("not one Sinew can run"), "{err}");
    assert!(!d.join("out").exists(), "nothing is written");
    // An unknown tool is named too.
    let tool = d.join("tool.xml");
    std::fs::write(&tool, "<OpenSimDocument Version=\"40000\"><CMCTool name=\"c\"/></OpenSimDocument>").unwrap();
    let o = sinew(&["run-tool", tool.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("<CMCTool>"), "{err}");
}

/// `sinew analyze --setup` and the same run from flags write identical joint
/// reactions, under OpenSim's file name.
#[test]
fn setup_and_flags_agree() {
    let d = tmp("flags");
    let setup = repo("tests/data/analyses/gait2392/jointreaction/setup.xml");
    let o = sinew(&["analyze", "--setup", setup.to_str().unwrap(), "--out-dir", d.join("a").to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let so = repo("tests/data/so/gait2392");
    let mut args = vec![
        "analyze".to_string(),
        "--model".into(),
        repo("tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim").display().to_string(),
        "--coordinates".into(),
        so.join("subject01_walk1_Kinematics.sto").display().to_string(),
        "--actuators".into(),
        so.join("gait2392_SO_weak_Residual_Actuators.xml").display().to_string(),
        "--external-loads".into(),
        so.join("foot_floor_loads.xml").display().to_string(),
        "--forces-file".into(),
        so.join("subject01_StaticOptimization_force.sto").display().to_string(),
        "--time".into(),
        "0.7".into(),
        "0.9".into(),
        "--step".into(),
        "10".into(),
        "--no-equilibrium".into(),
        "--name".into(),
        "subject01".into(),
        "--out-dir".into(),
        d.join("b").display().to_string(),
    ];
    for r in ["hip_r:child:ground", "knee_r:parent:child", "ankle_l"] {
        args.push("--joint-reaction".into());
        args.push(r.into());
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = sinew(&refs);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ours = sinew_io::storage::read(&d.join("b/subject01_JointReaction_ReactionLoads.sto")).unwrap();
    let full = sinew_io::storage::read(&d.join("a/subject01_JointReaction_ReactionLoads.sto")).unwrap();
    assert_eq!(ours.n_rows(), full.n_rows());
    for (c, l) in ours.labels.iter().enumerate() {
        let k = full.column(l).unwrap_or_else(|| panic!("{l}"));
        for r in 0..ours.n_rows() {
            assert_eq!(ours.data[r][c], full.data[r][k], "{l}");
        }
    }
    assert!(
        max_diff(
            &d.join("a/subject01_JointReaction_ReactionLoads.sto"),
            &repo("tests/data/analyses/gait2392/jointreaction/subject01_JointReaction_ReactionLoads.sto")
        ) < 1e-6
    );
}
