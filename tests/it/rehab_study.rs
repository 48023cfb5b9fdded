//! Han, Feng & Zhu's study end to end through `sinew run`: the six Brunnstrom
//! movements on `models/das3_simplified.osim`, IK → ID → SO → mechanism
//! comparison, with the study-level mechanism table and the paper report.
//! Checks that the files appear, that the summary's mechanism numbers are
//! those of `sinew_rehab::compare` on the job's own IK output, and that the
//! paper report quotes the same numbers.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

const MOVEMENTS: [&str; 6] =
    ["elbow_flexion", "horizontal_abduction_adduction", "vertical_abduction_adduction", "flexion_extension", "shoulder_rotation", "elbow_rotation"];

fn summary(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    (header, lines.map(|l| l.split(',').map(String::from).collect()).collect())
}

#[test]
fn brunnstrom_study_with_mechanisms_and_paper_report() {
    let dir = std::env::temp_dir().join(format!("sinew-rehab-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // The bundled study with absolute paths and its output in the scratch folder.
    let text = std::fs::read_to_string(root().join("studies/brunnstrom.toml")).unwrap();
    let text = text.replace("output_dir = \"../outputs\"", "output_dir = \"out\"").replace("\"../", &format!("\"{}/", root().display()));
    let study = dir.join("brunnstrom.toml");
    std::fs::write(&study, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("run").arg(&study).env("CI", "1").output().unwrap();
    let log = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{log}");
    let out = dir.join("out/brunnstrom");
    for f in ["mechanisms.md", "mechanisms.csv", "group_rms.md", "han_feng_zhu_vs_study.md", "han_feng_zhu_tables.md", "report.html", "summary.csv"] {
        assert!(out.join(f).exists(), "{f} missing\n{log}");
    }
    let (h, rows) = summary(&out.join("summary.csv"));
    let col = |name: &str| h.iter().position(|x| x == name).unwrap_or_else(|| panic!("no column {name}"));
    let model = sinew_io::osim::load(&root().join("models/das3_simplified.osim")).unwrap();
    let opts = sinew_rehab::MechanismOptions { prep: sinew_id::preprocess::PrepOptions { lowpass_hz: Some(6.0), ..Default::default() }, ..Default::default() };
    for m in MOVEMENTS {
        let r = rows.iter().find(|r| r[0] == m).unwrap_or_else(|| panic!("no row {m}"));
        assert!(r[3].starts_with("ok"), "{m}: {r:?}");
        for f in ["mechanisms.csv", "mechanisms.md", "mechanism_torques.png", "mechanism_paths.svg"] {
            assert!(out.join(m).join(format!("{m}_{f}")).exists(), "{m}_{f}");
        }
        // The stage's numbers are the library's on the job's own IK output.
        let ik = sinew_io::storage::read(&out.join(m).join(format!("{m}_ik.mot"))).unwrap();
        // IK lands on the movement's own angles, not whole turns away (the
        // markers are those of joint angles within ±93.5°).
        for (j, label) in ik.labels.iter().enumerate() {
            let worst = ik.data.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
            assert!(worst <= 93.6, "{m}: {label} reaches {worst}°");
        }
        // Table 8's measure per frame: RMS over time of the per-frame group
        // RMS is the summary's group RMS (both are √(mean over muscles and
        // frames of F²)).
        let gf = sinew_io::storage::read(&out.join(m).join(format!("{m}_group_forces.sto"))).unwrap();
        for (group, label) in [("upper arm", "upper_arm_rms_n"), ("forearm", "forearm_rms_n")] {
            let j = gf.labels.iter().position(|l| l == label).unwrap();
            let rms = (gf.data.iter().map(|r| r[j] * r[j]).sum::<f64>() / gf.n_rows() as f64).sqrt();
            let want: f64 = r[col(&format!("so_group_rms_force_n_{group}"))].parse().unwrap();
            assert!((rms - want).abs() <= 1e-9 * want, "{m} {group}: {rms} vs summary {want}");
        }
        // ID and SO report the data's own frames (no padding row before t₀).
        let id = sinew_io::storage::read(&out.join(m).join(format!("{m}_id.sto"))).unwrap();
        assert_eq!(id.time_s, ik.time_s, "{m}");
        let c = sinew_rehab::compare(&model, &ik, &opts).unwrap();
        let v = |name: &str| r[col(name)].parse::<f64>().unwrap();
        assert!((v("mech_exo_frechet_mm") - 1e3 * c.exoskeleton_fit.frechet_m).abs() < 1e-9, "{m}");
        assert!((v("mech_ee_frechet_mm") - 1e3 * c.end_effector_fit.frechet_m).abs() < 1e-9, "{m}");
        assert!((v("mech_gh_excursion_mm") - 1e3 * c.gh_excursion_m()).abs() < 1e-9, "{m}");
        for p in c.peaks() {
            assert!((v(&format!("mech_exo_peak_abs_nm_{}", p.coordinate)) - p.exoskeleton_nm).abs() < 1e-9, "{m} {}", p.coordinate);
            // The links add weight: the exoskeleton never needs less at the shoulder.
            if p.coordinate == "shoulder_elv" {
                assert!(p.exoskeleton_nm > p.human_nm, "{m}: {p:?}");
            }
        }
        // The muscles' bearing loads are JointReaction on the job's own SO
        // forces (as written: shortest round-trip numbers).
        let so = sinew_io::storage::read(&out.join(m).join(format!("{m}_StaticOptimization_force.sto"))).unwrap();
        let cs =
            sinew_rehab::compare_with_so(&model, &ik, Some(&sinew_rehab::SoForces { model: &model, forces: &so, loads: None, paths: None }), &opts).unwrap();
        assert_eq!(cs.bearing.len(), 4, "{m}");
        for b in &cs.bearing {
            let mu = b.muscles.as_ref().unwrap();
            for (key, want) in [("force_n", mu.peak_force_n()), ("moment_nm", mu.peak_moment_nm())] {
                let got = v(&format!("mech_muscles_bearing_peak_{key}_{}", b.joint));
                assert!((got - want).abs() <= 1e-9 * want, "{m} {} {key}: summary {got} vs {want}", b.joint);
            }
            assert!(mu.peak_force_n() > b.exoskeleton.peak_force_n(), "{m} {}", b.joint);
        }
        // A hinge fixed at the start posture: the exoskeleton's end is off by
        // the glenohumeral excursion, and the Fréchet distance cannot exceed it.
        assert!(c.exoskeleton_fit.frechet_m <= c.gh_excursion_m() + 1e-12, "{m}");
    }
    // Elevation moves the glenohumeral centre (rhythm), so the exoskeleton
    // with a fixed hinge is off the hand path in flexion/extension.
    let fe = rows.iter().find(|r| r[0] == "flexion_extension").unwrap();
    assert!(fe[col("mech_gh_excursion_mm")].parse::<f64>().unwrap() > 10.0);
    // The paper report quotes the summary's numbers and computes every row.
    let paper = std::fs::read_to_string(out.join("han_feng_zhu_vs_study.md")).unwrap();
    assert!(paper.contains(", 0 not computed."), "{paper}");
    let fe_exo = format!("{:.1} mm", fe[col("mech_exo_frechet_mm")].parse::<f64>().unwrap());
    assert!(paper.contains(&format!("| §3.2 Fréchet distance, exoskeleton, flexion/extension | 2 mm (≤ 2 mm) | {fe_exo} |")), "{paper}");
    assert!(paper.contains("## Table 8 time series beside this study's") && out.join("han_feng_zhu_table8_flexion_extension.png").exists(), "{paper}");
    let tables = std::fs::read_to_string(out.join("han_feng_zhu_tables.md")).unwrap();
    assert_eq!(tables, sinew_rehab::han_feng_zhu::report());
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Exoskeleton vs end-effector") && html.contains("claims beside this study"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A `[mechanism]` table naming a body the model lacks is a pre-flight
/// error naming the key, the body and the model's bodies; `sinew run` fails
/// that job with the reason and writes no folder for it.
#[test]
fn mechanism_body_typo_is_reported_before_running() {
    let dir = std::env::temp_dir().join(format!("sinew-rehab-typo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let study = dir.join("s.toml");
    std::fs::write(
        &study,
        format!(
            "name = \"typo\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"mechanism\"]\nlowpass_hz = 6.0\n[models.das3]\nfile = \"{0}/models/das3_simplified.osim\"\n[mechanism]\nhand_body = \"paw\"\n[[trials]]\nname = \"fe\"\nmodel = \"das3\"\ncoordinates = \"{0}/motions/brunnstrom/flexion_extension.mot\"\n",
            root().display()
        ),
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("check").arg(&study).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("[mechanism] hand_body = 'paw' is not a body of the model") && text.contains("humerus"), "{text}");
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("run").arg(&study).env("CI", "1").output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    let (h, rows) = summary(&dir.join("out/typo/summary.csv"));
    let status = h.iter().position(|x| x == "status").unwrap();
    assert!(rows[0][status].starts_with("failed"), "{text}");
    assert!(!dir.join("out/typo/fe").exists(), "a failed job left a folder");
    let _ = std::fs::remove_dir_all(&dir);
}
