//! End-to-end study runs through the `sinew` binary: a corrupt trial and a
//! trial whose files disagree in time are reported with their reasons and
//! leave nothing behind; the good trial's files are byte-identical to a run
//! of that trial alone; `--resume` redoes only unfinished jobs; shards
//! partition the jobs and `sinew merge` recombines their summaries.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// (exit code, stdout + stderr).
fn sinew(args: &[&str]) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).env("CI", "1").output().unwrap();
    (o.status.code().unwrap_or(-1), format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr)))
}

/// A study with a good arm26 trial, a corrupt TRC and a gait trial whose
/// GRF lies 100 s after its coordinates.
fn make_study(dir: &Path, trials: &[&str]) -> PathBuf {
    let arm = root().join("tests/data/models/arm26/arm26.osim");
    let gait = root().join("tests/data/models/gait10dof18musc/subject01.osim");
    let good = root().join("motions/arm26_elbow_flex.trc");
    let text = std::fs::read_to_string(&good).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[20] = lines[20].replacen('\t', "\tx", 3);
    std::fs::write(dir.join("corrupt.trc"), lines.join("\n")).unwrap();
    let grf = std::fs::read_to_string(root().join("motions/subject01_walk_grf.mot")).unwrap();
    let mut shifted = String::new();
    let mut body = false;
    for l in grf.lines() {
        if body {
            let mut f: Vec<String> = l.split_whitespace().map(String::from).collect();
            if let Ok(t) = f[0].parse::<f64>() {
                f[0] = format!("{}", t + 100.0);
            }
            shifted.push_str(&f.join("\t"));
        } else {
            shifted.push_str(l);
            if l.trim().starts_with("time") {
                body = true;
            }
        }
        shifted.push('\n');
    }
    std::fs::write(dir.join("late_grf.mot"), shifted).unwrap();
    let xml = std::fs::read_to_string(root().join("motions/subject01_walk_grf.xml")).unwrap().replace("subject01_walk_grf.mot", "late_grf.mot");
    std::fs::write(dir.join("late_grf.xml"), xml).unwrap();
    let mut s = format!(
        "name = \"s\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"ik\", \"id\", \"so\"]\nlowpass_hz = 6.0\n[models.arm]\nfile = \"{}\"\n[models.gait]\nfile = \"{}\"\n",
        arm.display(),
        gait.display()
    );
    for t in trials {
        match *t {
            "good" => s += &format!("[[trials]]\nname = \"good\"\nmodel = \"arm\"\nmarkers = \"{}\"\n", good.display()),
            "corrupt" => s += "[[trials]]\nname = \"corrupt\"\nmodel = \"arm\"\nmarkers = \"corrupt.trc\"\n",
            "late" => {
                s += &format!(
                    "[[trials]]\nname = \"late\"\nmodel = \"gait\"\ncoordinates = \"{}\"\ngrf = \"late_grf.mot\"\nexternal_loads = \"late_grf.xml\"\nstages = [\"id\"]\n",
                    root().join("tests/data/id/gait10dof18musc/subject01_walk_IK_os46.mot").display()
                )
            }
            _ => unreachable!(),
        }
    }
    let p = dir.join("study.toml");
    std::fs::write(&p, s).unwrap();
    p
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).map(|r| r.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect()).unwrap_or_default();
    v.sort();
    v
}

#[test]
fn bad_trials_are_isolated_and_good_results_match_a_single_run() {
    let dir = scratch("iso");
    let study = make_study(&dir, &["good", "corrupt", "late"]);
    let (code, out) = sinew(&["run", study.to_str().unwrap(), "--threads", "2"]);
    assert_eq!(code, 3, "failed jobs give exit code 3: {out}");
    assert!(out.contains("1 job(s) ok, 2 failed"), "{out}");
    assert!(out.contains("corrupt.trc:21: column 2 (Time)"), "corrupt trial reason: {out}");
    assert!(out.contains("do not overlap in time"), "time-range reason: {out}");
    let root_out = dir.join("out/s");
    assert_eq!(files(&root_out), [".sinew.lock", "figures", "good", "report.html", "summary.csv", "summary.parquet"], "nothing of the failed jobs is left");
    let summary = std::fs::read_to_string(root_out.join("summary.csv")).unwrap();
    assert!(summary.lines().any(|l| l.starts_with("corrupt,") && l.contains("failed")), "{summary}");

    // The good trial alone gives byte-identical result files.
    let alone = scratch("alone");
    let study2 = make_study(&alone, &["good"]);
    let (code, out2) = sinew(&["run", study2.to_str().unwrap(), "--threads", "1"]);
    assert_eq!(code, 0, "{out2}");
    for f in ["good_ik.mot", "good_id.sto", "good_StaticOptimization_activation.sto", "good_StaticOptimization_force.sto"] {
        let a = std::fs::read(root_out.join("good").join(f)).unwrap();
        let b = std::fs::read(alone.join("out/s/good").join(f)).unwrap();
        assert!(a == b, "{f} differs between the batch and the single run");
    }

    // Resume: nothing to redo for the good job; remove its manifest (as if
    // killed before it finished) and it is redone.
    let (_, out3) = sinew(&["run", study2.to_str().unwrap(), "--resume"]);
    assert!(out3.contains("up to date (resumed)"), "{out3}");
    std::fs::remove_file(alone.join("out/s/good/manifest.json")).unwrap();
    let (_, out4) = sinew(&["run", study2.to_str().unwrap(), "--resume"]);
    assert!(out4.contains("good ok in"), "{out4}");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&alone);
}

#[test]
fn shards_and_merge() {
    let dir = scratch("shard");
    let study = make_study(&dir, &["good", "corrupt", "late"]);
    for k in 1..=2 {
        let (code, out) = sinew(&["run", study.to_str().unwrap(), "--shard", &format!("{k}/2"), "--skip-check"]);
        assert!(code == 0 || code == 3, "{out}");
    }
    let base = dir.join("out/s");
    let a = base.join("summary_shard_1_of_2.csv");
    let b = base.join("summary_shard_2_of_2.csv");
    let merged = base.join("summary.csv");
    let (code, out) = sinew(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert_eq!(code, 3, "the merged study has failed jobs: {out}");
    assert!(out.contains("3 jobs (2 failed)"), "{out}");
    let text = std::fs::read_to_string(&merged).unwrap();
    let jobs: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(jobs, ["corrupt", "good", "late"]);
    let _ = std::fs::remove_dir_all(&dir);
}
