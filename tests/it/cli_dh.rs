//! End-to-end runs of `sinew dh`, `sinew trajectory` and `sinew check-rom`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn sinew(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().expect("run sinew")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-cli-dh-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn dh_fk_zero_pose_is_the_straight_arm() {
    let chain = repo("models/upper_limb_arm.dh.toml");
    let o = sinew(&["dh", "fk", chain.to_str().unwrap(), "--angles", "0,0,0,0,0,0,0"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = stdout(&o);
    // L1 + L2 + L3 = 0.3255 + 0.2555 + 0.189 m along -z.
    assert!(out.contains("-0.770000000"), "{out}");
    assert!(out.contains("transform in ground (4x4)"), "{out}");
    // θ3 = 90° (degrees by default): hand at (L2 + L3, 0, -L1).
    let o = sinew(&["dh", "fk", chain.to_str().unwrap(), "--angles", "0,0,0,90,0,0,0"]);
    let out = stdout(&o);
    let line = out.lines().find(|l| l.starts_with("hand position")).unwrap();
    let v: Vec<f64> = line.split(':').nth(1).unwrap().split_whitespace().map(|x| x.parse().unwrap()).collect();
    assert!((v[0] - 0.4445).abs() < 1e-9 && v[1].abs() < 1e-9 && (v[2] + 0.3255).abs() < 1e-9, "{line}");
    let bad = sinew(&["dh", "fk", chain.to_str().unwrap(), "--angles", "0,0"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("7 joints"));
}

#[test]
fn dh_paper_check_prints_the_report() {
    let o = sinew(&["dh", "paper-check"]);
    assert!(o.status.success());
    assert_eq!(stdout(&o), sinew_dh::paper::algebra_report(&sinew_dh::paper::Lengths::of_bundled_chain()));
}

fn peak_row(dir: &Path, joint: &str) -> Vec<f64> {
    let csv = std::fs::read_to_string(dir.join("peaks.csv")).unwrap();
    let line = csv.lines().find(|l| l.starts_with(&format!("{joint},"))).unwrap();
    line.split(',').skip(1).map(|x| x.parse().unwrap()).collect()
}

#[test]
fn trajectory_then_check_rom() {
    let dir = tmp("traj");
    let rom = repo("models/upper_limb_arm_table2_rom.csv");
    let o = sinew(&["trajectory", "--rom", rom.to_str().unwrap(), "--duration", "10", "--profile", "cubic", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["positions.mot", "velocities.mot", "accelerations.mot", "peaks.csv", "peaks.md", "theta1.svg", "theta1.png", "velocities.png"] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    // θ1 cubic over 10 s: peak velocity 1.5·180/10 = 27 deg/s at 5 s, peak
    // acceleration 6·180/100 = 10.8 deg/s² at 0 s.
    assert_eq!(peak_row(&dir, "theta1"), vec![-50.0, 130.0, 27.0, 5.0, 10.8, 0.0]);
    let pos = sinew_io::storage::read(&dir.join("positions.mot")).unwrap();
    assert_eq!(pos.in_degrees, Some(true));
    assert_eq!(pos.n_rows(), 1001);
    let c = pos.column("theta1").unwrap();
    assert_eq!(pos.data[0][c], -50.0);
    assert!((pos.data[1000][c] - 130.0).abs() < 1e-12);
    // θ1(5 s) = −50 + 5.4·25 − 0.36·125 = 40 deg (eq. 22).
    assert!((pos.data[500][c] - 40.0).abs() < 1e-12);

    let mot = dir.join("positions.mot");
    let ok = sinew(&["check-rom", mot.to_str().unwrap(), "--rom", rom.to_str().unwrap()]);
    assert!(ok.status.success(), "{}{}", stdout(&ok), String::from_utf8_lossy(&ok.stderr));

    let mut t = pos.clone();
    t.data[42][c] = 141.0;
    let bad_path = dir.join("bad.mot");
    sinew_io::storage::write(&bad_path, &t).unwrap();
    let bad = sinew(&["check-rom", bad_path.to_str().unwrap(), "--rom", rom.to_str().unwrap()]);
    assert!(!bad.status.success());
    let out = stdout(&bad);
    assert_eq!(out.lines().count(), 1, "{out}");
    assert!(out.starts_with("frame 43 (t = 0.42 s): theta1 = 141.0000 deg outside [-60.0000, 140.0000] deg by 1.0000 deg"), "{out}");
    std::fs::remove_dir_all(&dir).unwrap();
}
