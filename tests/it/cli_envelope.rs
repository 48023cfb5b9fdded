//! `sinew id --envelope` and `sinew envelope`: the design envelope against
//! the ID output and the Kinematics speeds it is made of.

use std::path::PathBuf;
use std::process::{Command, Output};

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn sinew(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().expect("run sinew")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-cli-envelope-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn csv_rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    lines.map(|l| head.iter().cloned().zip(l.split(',').map(str::to_string)).collect()).collect()
}

/// arm26 elbow: the envelope's peak torque is the ID column's peak, its RMS
/// and work agree with a trapezoid over the operating points it writes
/// (to the difference between trapezoid and exact piecewise-linear
/// integration).
#[test]
fn id_envelope_is_consistent_with_its_inputs() {
    let d = tmp("arm26");
    let id_out = d.join("id.sto");
    let o = sinew(&[
        "id",
        "--setup",
        repo("tests/data/id/arm26/setup_ID.xml").to_str().unwrap(),
        "--out",
        id_out.to_str().unwrap(),
        "--envelope",
        d.join("env").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let tau = sinew_io::storage::read(&id_out).unwrap();
    let env = csv_rows(&std::fs::read_to_string(d.join("env/envelope.csv")).unwrap());
    let pts = csv_rows(&std::fs::read_to_string(d.join("env/operating_points.csv")).unwrap());
    for coord in ["r_shoulder_elev", "r_elbow_flex"] {
        let e = env.iter().find(|r| r["coordinate"] == coord).unwrap();
        let f = |k: &str| e[k].parse::<f64>().unwrap();
        let c = tau.column(&format!("{coord}_moment")).unwrap();
        let peak = tau.data.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
        assert!((f("peak_torque") - peak).abs() < 1e-5, "{coord}: {} vs {peak}", f("peak_torque"));
        let p: Vec<(f64, f64, f64)> = pts
            .iter()
            .filter(|r| r["coordinate"] == coord && r["kind"] == "point")
            .map(|r| (r["time_s"].parse().unwrap(), r["torque"].parse().unwrap(), r["power_w"].parse().unwrap()))
            .collect();
        assert_eq!(p.len(), tau.n_rows());
        let (mut pos, mut neg, mut sq) = (0.0, 0.0, 0.0);
        for w in p.windows(2) {
            let dt = w[1].0 - w[0].0;
            pos += 0.5 * dt * (w[0].2.max(0.0) + w[1].2.max(0.0));
            neg += 0.5 * dt * (w[0].2.min(0.0) + w[1].2.min(0.0));
            sq += 0.5 * dt * (w[0].1 * w[0].1 + w[1].1 * w[1].1);
        }
        let dur = p.last().unwrap().0 - p[0].0;
        let scale = f("positive_work_per_cycle_j") - f("negative_work_per_cycle_j");
        assert!((f("positive_work_per_cycle_j") - pos).abs() < 2e-3 * scale, "{coord}: +work {} vs trapezoid {pos}", f("positive_work_per_cycle_j"));
        assert!((f("negative_work_per_cycle_j") - neg).abs() < 2e-3 * scale, "{coord}: −work {} vs trapezoid {neg}", f("negative_work_per_cycle_j"));
        assert!((f("rms_torque") - (sq / dur).sqrt()).abs() < 2e-3 * f("rms_torque"), "{coord}: RMS");
    }
    let md = std::fs::read_to_string(d.join("env/envelope.md")).unwrap();
    assert!(md.contains("| r_elbow_flex |"), "{md}");
    assert!(d.join("env/torque_speed_r_elbow_flex.svg").is_file() && d.join("env/torque_speed_r_elbow_flex.png").is_file());
}

/// `sinew envelope` over two conditions names both, and refuses
/// mismatched lists.
#[test]
fn envelope_of_two_conditions() {
    let d = tmp("two");
    let q = repo("tests/data/id/arm26/arm26_InverseKinematics_os46.mot");
    let m = repo("tests/data/models/arm26/arm26.osim");
    let o = sinew(&[
        "envelope",
        "--model",
        m.to_str().unwrap(),
        "--coordinates",
        q.to_str().unwrap(),
        "--coordinates",
        q.to_str().unwrap(),
        "--condition",
        "a",
        "--condition",
        "b",
        "--lowpass-hz",
        "6",
        "--cycle",
        "0.2,0.8",
        "--out-dir",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let env = csv_rows(&std::fs::read_to_string(d.join("envelope.csv")).unwrap());
    assert_eq!(env.len(), 4);
    let a = env.iter().find(|r| r["condition"] == "a" && r["coordinate"] == "r_elbow_flex").unwrap();
    let b = env.iter().find(|r| r["condition"] == "b" && r["coordinate"] == "r_elbow_flex").unwrap();
    assert_eq!(a["peak_torque"], b["peak_torque"]);
    assert_eq!(a["cycles"], "1");
    let o = sinew(&[
        "envelope",
        "--model",
        m.to_str().unwrap(),
        "--coordinates",
        q.to_str().unwrap(),
        "--condition",
        "a",
        "--condition",
        "b",
        "--out-dir",
        d.to_str().unwrap(),
    ]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--condition is given 2 time(s) for 1 condition"));
}
