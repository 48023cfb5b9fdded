//! End-to-end runs of `sinew metrics` on the bundled tables of Han, Feng & Zhu.

use std::path::PathBuf;
use std::process::{Command, Output};

fn data(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("crates/sinew-rehab/data").join(name).display().to_string()
}

fn sinew(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().expect("run sinew")
}

fn value(out: &Output, key: &str) -> f64 {
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find(|l| l.split('\t').next() == Some(key)).unwrap_or_else(|| panic!("no {key} in {text}"));
    line.split('\t').nth(1).unwrap().parse().unwrap()
}

#[test]
fn frechet_r2_rmse_of_table7_end_effector() {
    let t7 = data("han_feng_zhu_table7.csv");
    let common = ["--reference", &t7, "--candidate", &t7, "--columns", "human_x,human_y", "--candidate-columns", "end_x,end_y"];
    let run = |cmd: &str| {
        let mut args = vec!["metrics", cmd];
        args.extend(common);
        let o = sinew(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        o
    };
    // NumPy on the same table: Fréchet 0.04973620411732284 m, pooled R²
    // 0.9888366269282376, 2-D RMSE 0.04012811625638206 m.
    assert!((value(&run("frechet"), "frechet_m") - 0.04973620411732284).abs() < 1e-14);
    let r2 = run("r2");
    assert!((value(&r2, "r2_pooled") - 0.9888366269282376).abs() < 1e-12);
    assert!((value(&r2, "r2[human_x~end_x]") - 0.99570952).abs() < 1e-8);
    assert!((value(&run("rmse"), "rmse_m") - 0.04012811625638206).abs() < 1e-14);
}

#[test]
fn misaligned_files_are_an_error_naming_both() {
    let dir = std::env::temp_dir().join(format!("sinew-cli-metrics-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let short = dir.join("short.csv");
    std::fs::write(&short, "time,human_x,human_y\n0,0.55,0\n0.25,0.5499,0.0088\n").unwrap();
    let t6 = data("han_feng_zhu_table6.csv");
    let o = sinew(&["metrics", "frechet", "--reference", &t6, "--candidate", short.to_str().unwrap(), "--columns", "human_x,human_y"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("han_feng_zhu_table6.csv has 21 rows") && err.contains("short.csv has 2"), "{err}");
}

#[test]
fn han_feng_zhu_report_is_written() {
    let out = std::env::temp_dir().join(format!("sinew-cli-metrics-report-{}", std::process::id())).join("report.md");
    let o = sinew(&["metrics", "han-feng-zhu-report", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let written = std::fs::read_to_string(&out).unwrap();
    assert_eq!(written, String::from_utf8_lossy(&o.stdout));
    assert_eq!(written, sinew_metrics_report());
}

fn sinew_metrics_report() -> String {
    sinew_rehab::han_feng_zhu::report()
}
