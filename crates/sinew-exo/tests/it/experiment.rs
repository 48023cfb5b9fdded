//! The bundled study end to end (reduced gain sweep), and study-file errors.

use crate::common;

use sinew_exo::experiment::{self, ExperimentConfig};

#[test]
fn study_file_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("sinew-exo-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, text, needle) in [
        ("unknown.toml", "[data]\nmodel = 'a'\ncoordinates = 'b'\nexternal_loads = 'c'\n[subject]\nheight = 1.75\n", "unknown field"),
        ("nodata.toml", "name = 'x'\n", "missing field `data`"),
        ("badmass.toml", "[data]\nmodel = 'a'\ncoordinates = 'b'\nexternal_loads = 'c'\n[subject]\nmass_kg = 1.0\n", "mass_kg"),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let e = ExperimentConfig::read(&p).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(needle), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The whole study with three gains: outputs written; the loaded case
/// raises every joint's peak, the load on the exoskeleton brings them back
/// near the unloaded ones; the two human models agree on the unloaded peaks.
#[test]
fn bundled_study_end_to_end() {
    let mut cfg = common::config(&[0.0, 4.0, 14.0]);
    cfg.controller.bisection_steps = 1;
    cfg.controller.plot_kp = vec![0.0, 4.0];
    let r = experiment::run(cfg).unwrap();
    let out = std::env::temp_dir().join(format!("sinew-exo-out-{}", std::process::id()));
    let report = experiment::write_outputs(&r, &out).unwrap();
    let text = std::fs::read_to_string(&report).unwrap();
    assert!(text.contains("## 2. Load carriage") && text.contains("| hip | de Leva |"));
    for f in
        ["load_carriage_torques.svg", "load_carriage_torques.png", "interaction_vs_gain.png", "cosim_sweep.csv", "human_deleva.osim", "load_carriage_peaks.csv"]
    {
        assert!(out.join(f).exists(), "{f}");
    }
    // The written model loads back.
    assert!(sinew_io::osim::load(&out.join("human_deleva.osim")).is_ok());
    let st = &r.deleva.stats;
    for j in 0..3 {
        assert!(st[1][j].torque.abs > st[0][j].torque.abs, "joint {j}: load on human should raise the peak");
        let rel = (st[2][j].torque.abs - st[0][j].torque.abs).abs() / st[0][j].torque.abs;
        assert!(rel < 0.15, "joint {j}: load on exoskeleton is {rel} away from unloaded");
        let other = r.osim.stats[0][j].torque.abs;
        assert!((st[0][j].torque.abs - other).abs() < 0.25 * other, "joint {j}: {} vs {other}", st[0][j].torque.abs);
    }
    // Gain 14 is past the critical gain; 4 is stable.
    assert!(r.controller.stable[1] && !r.controller.stable[2]);
    let [a, b] = r.controller.critical_bracket.unwrap();
    assert!(a >= 4.0 && b <= 14.0 && a < b);
    let _ = std::fs::remove_dir_all(&out);
}
