//! No silent "ok": a model element Sinew cannot simulate faithfully stops
//! the stage that needs it, naming its type, name and file line; with
//! `--allow-unsupported` (or `allow_unsupported = true` in a study's model)
//! the stage runs without it and says so in every output header and in the
//! manifest.
//!
//! The model is arm26 (tests/data/models/arm26) with two elements added in
//! memory: a `HuntCrossleyForce` (a contact force Sinew does not
//! compute) and a `WeldConstraint` (a constraint it does not
//! model; ID ignores it, as OpenSim's InverseDynamicsTool ignores every
//! constraint, while IK and SO refuse it).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-unsupported-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sinew(args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).env("CI", "1").output().unwrap();
    (o.status.success(), format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr)))
}

/// arm26 with the two unsupported elements; returns the file and the
/// lines of the force and of the constraint.
fn model(dir: &Path, with_constraint: bool) -> (PathBuf, usize, usize) {
    let text = std::fs::read_to_string(root().join("tests/data/models/arm26/arm26.osim")).unwrap();
    let force = "<HuntCrossleyForce name=\"hand_contact\"/>\n";
    let mut text = text.replacen("<ForceSet name=\"forceset\">\n\t\t\t<objects>\n", &format!("<ForceSet name=\"forceset\">\n\t\t\t<objects>\n{force}"), 1);
    assert!(text.contains("hand_contact"), "the force was inserted");
    if with_constraint {
        let weld = "<objects>\n<WeldConstraint name=\"glue\"><socket_frame1>/ground</socket_frame1><socket_frame2>/bodyset/r_humerus</socket_frame2></WeldConstraint></objects>";
        text = text.replacen("<ConstraintSet name=\"constraintset\">\n\t\t\t<objects />", &format!("<ConstraintSet name=\"constraintset\">\n{weld}"), 1);
        assert!(text.contains("name=\"glue\""), "the constraint was inserted");
    }
    let line_of = |s: &str| text.lines().position(|l| l.contains(s)).map(|i| i + 1).unwrap_or(0);
    let (lf, lc) = (line_of("hand_contact"), line_of("name=\"glue\""));
    let p = dir.join("arm26_extra.osim");
    std::fs::write(&p, &text).unwrap();
    (p, lf, lc)
}

#[test]
fn id_refuses_an_unmodelled_force_and_runs_when_allowed() {
    let dir = scratch("id");
    let (m, line, _) = model(&dir, false);
    let coords = root().join("tests/data/formats/arm26_InverseKinematics.mot");
    let out = dir.join("id.sto");
    let (ok, text) = sinew(&["id", "--model", m.to_str().unwrap(), "--coordinates", coords.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!ok, "{text}");
    assert!(text.contains(&format!("HuntCrossleyForce 'hand_contact' (line {line})")), "{text}");
    assert!(text.contains("--allow-unsupported"), "{text}");
    assert!(!out.exists(), "no output when refused");

    let (ok, text) =
        sinew(&["id", "--model", m.to_str().unwrap(), "--coordinates", coords.to_str().unwrap(), "--out", out.to_str().unwrap(), "--allow-unsupported"]);
    assert!(ok, "{text}");
    let written = std::fs::read_to_string(&out).unwrap();
    let header = written.split("endheader").next().unwrap();
    assert!(header.contains(&format!("sinew: left out (unsupported elements allowed): HuntCrossleyForce 'hand_contact' (line {line})")), "{header}");
    // Without the force the numbers are the bare model's: the same as ID of
    // arm26 itself.
    let bare = dir.join("bare.sto");
    let (ok, text) = sinew(&[
        "id",
        "--model",
        root().join("tests/data/models/arm26/arm26.osim").to_str().unwrap(),
        "--coordinates",
        coords.to_str().unwrap(),
        "--out",
        bare.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    let a = sinew_io::storage::read(&out).unwrap();
    let b = sinew_io::storage::read(&bare).unwrap();
    assert_eq!(a.labels, b.labels);
    assert_eq!(a.data, b.data);
}

#[test]
fn model_info_lists_what_each_stage_refuses() {
    let dir = scratch("info");
    let (m, lf, lc) = model(&dir, true);
    let (ok, text) = sinew(&["model", "info", m.to_str().unwrap()]);
    assert!(ok, "{text}");
    assert!(text.contains("elements Sinew cannot simulate faithfully"), "{text}");
    assert!(text.contains(&format!("WeldConstraint 'glue' (line {lc})")), "{text}");
    assert!(text.contains(&format!("HuntCrossleyForce 'hand_contact' (line {lf})")), "{text}");
}

#[test]
fn ik_and_so_refuse_an_unmodelled_constraint_id_ignores_it() {
    let dir = scratch("constraint");
    let (m, _, lc) = model(&dir, true);
    let model = sinew_io::osim::load(&m).unwrap();
    assert_eq!(model.unsupported_constraints().len(), 1);
    // IK: refused, named.
    let names: Vec<String> = model.markers().iter().map(|k| k.name.clone()).collect();
    let Err(e) = sinew_ik::IkProblem::new(&model, &names, &[], &[], sinew_ik::IkOptions::default()) else { panic!("IK should refuse") };
    assert!(e.to_string().contains(&format!("WeldConstraint 'glue' (line {lc})")), "{e}");
    let allowed = sinew_ik::IkProblem::new(&model, &names, &[], &[], sinew_ik::IkOptions { allow_unsupported: true, ..Default::default() }).unwrap();
    assert!(allowed.warnings.iter().any(|w| w.contains("WeldConstraint 'glue'")), "{:?}", allowed.warnings);
    // SO: refused (the constraint and the force), named.
    let coords = root().join("tests/data/formats/arm26_InverseKinematics.mot");
    let (ok, text) =
        sinew(&["so", "--model", m.to_str().unwrap(), "--coordinates", coords.to_str().unwrap(), "--auto-reserves", "1", "--out-dir", dir.to_str().unwrap()]);
    assert!(!ok, "{text}");
    assert!(text.contains("WeldConstraint 'glue'") && text.contains("HuntCrossleyForce 'hand_contact'"), "{text}");
    // ID: the constraint is ignored (a note), the force still refused.
    let (ok, text) = sinew(&[
        "id",
        "--model",
        m.to_str().unwrap(),
        "--coordinates",
        coords.to_str().unwrap(),
        "--out",
        dir.join("id.sto").to_str().unwrap(),
        "--exclude",
        "hand_contact",
        "--exclude",
        "Muscles",
    ]);
    assert!(ok, "{text}");
    assert!(text.contains("constraints ignored, as OpenSim's InverseDynamicsTool ignores every constraint: WeldConstraint 'glue'"), "{text}");
}

#[test]
fn a_study_allows_unsupported_elements_only_when_told_and_records_them() {
    let dir = scratch("study");
    let (m, line, _) = model(&dir, false);
    let coords = root().join("tests/data/formats/arm26_InverseKinematics.mot");
    let study = |allow: bool| {
        let p = dir.join(format!("s{allow}.toml"));
        std::fs::write(
            &p,
            format!(
                "name = \"s{allow}\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"id\", \"so\"]\n[models.arm]\nfile = \"{}\"\nauto_reserves = 1.0\n{}\n[[trials]]\nname = \"flex\"\nmodel = \"arm\"\ncoordinates = \"{}\"\n",
                m.display(),
                if allow { "allow_unsupported = true" } else { "" },
                coords.display()
            ),
        )
        .unwrap();
        p
    };
    let (_, text) = sinew(&["run", study(false).to_str().unwrap()]);
    let summary = std::fs::read_to_string(dir.join("out/sfalse/summary.csv")).unwrap_or_default();
    assert!(summary.contains("hand_contact"), "the job fails with the element named: {summary}\n{text}");
    assert!(!dir.join("out/sfalse/flex").exists(), "nothing of the refused job is left");

    let (ok, text) = sinew(&["run", study(true).to_str().unwrap()]);
    assert!(ok, "{text}");
    let manifest: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("out/strue/flex/manifest.json")).unwrap()).unwrap();
    let dropped: Vec<&str> = manifest["unsupported_dropped"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert!(dropped.iter().any(|d| d.starts_with("id: HuntCrossleyForce 'hand_contact'") && d.contains(&format!("(line {line})"))), "{dropped:?}");
    assert!(dropped.iter().any(|d| d.starts_with("so: HuntCrossleyForce 'hand_contact'")), "{dropped:?}");
    for f in ["flex_id.sto", "flex_StaticOptimization_force.sto"] {
        let t = std::fs::read_to_string(dir.join("out/strue/flex").join(f)).unwrap();
        assert!(t.split("endheader").next().unwrap().contains("HuntCrossleyForce 'hand_contact'"), "{f} records what was left out");
    }
}
