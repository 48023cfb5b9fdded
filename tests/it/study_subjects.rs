//! Studies with subjects (`[[subjects]]` and the `scale` stage) through the
//! `sinew` binary.
//!
//! * The bundled study from raw lab data, `studies/gait2392_subject01.toml`
//!   (the Gait2392 pipeline's subject01: generic gait2392 scaled with the
//!   pipeline's ScaleTool setup, then IK → ID → SO on the walk): its scaled
//!   model, scale set and static pose are byte-identical to what
//!   `sinew scale --setup` writes for the same setup; the scale factors are
//!   OpenSim 4.6's (its log, full precision) within 1e-9; the model is
//!   OpenSim's (MarkerPlacer converged, `accuracy_1e-9/`) within 1e-9 in
//!   masses, mass centres and joint frames and 1e-5 m in the placed
//!   markers; the walk's IK, ID and SO are OpenSim 4.6's tools on that model
//!   (`tests/data/scale/gait2392/opensim-4.6/walk/`, made by
//!   `tools/opensim_ref/subject01_walk_refs.py`) within 1e-3°, 5e-3 N (N·m)
//!   and 2e-4 activation.
//! * Resume skips a current subject and redoes one whose settings or inputs
//!   changed or whose outputs are not whole.
//! * Pre-flight (`sinew check`) names the measurement and the marker a
//!   static trial lacks, and flags a subject mass far from the walking
//!   trials' ground reactions.
//! * A subject whose scaling fails fails its own trials, with the reason;
//!   the other subject's trials run.

use std::path::{Path, PathBuf};
use std::process::Command;

use sinew_io::storage::StorageTable;

use crate::common;
use common::log_factors;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-subjects-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// (exit code, stdout + stderr) of `sinew ARGS` run in `cwd`.
fn sinew(args: &[&str], cwd: &Path) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).current_dir(cwd).env("CI", "1").output().unwrap();
    (o.status.code().unwrap_or(-1), format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr)))
}

fn ok(args: &[&str], cwd: &Path) -> String {
    let (code, text) = sinew(args, cwd);
    assert_eq!(code, 0, "sinew {args:?} failed:\n{text}");
    text
}

/// `text` with every `(old, new)` replaced; each `old` must occur.
fn edit(text: &str, edits: &[(&str, &str)]) -> String {
    let mut t = text.to_string();
    for (old, new) in edits {
        assert!(t.contains(old), "{old:?} not found");
        t = t.replace(old, new);
    }
    t
}

/// The bundled study with its paths made absolute, its output in `dir`
/// and `edits` applied; returns the study file.
fn gait_study(dir: &Path, edits: &[(&str, &str)]) -> PathBuf {
    let r = root();
    let text = std::fs::read_to_string(r.join("studies/gait2392_subject01.toml")).unwrap();
    let out = format!("output_dir = \"{}\"", dir.join("out").display());
    let up = format!("\"{}/", r.display());
    let own = format!("\"{}/", r.join("studies/gait2392_subject01").display());
    let mut text = edit(&text, &[("output_dir = \"../outputs\"", &out), ("\"../", &up), ("\"gait2392_subject01/", &own)]);
    text = edit(&text, edits);
    let file = dir.join("study.toml");
    std::fs::write(&file, text).unwrap();
    file
}

/// The study's ScaleTool setup with absolute input paths, in `dir`.
fn gait_setup(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("studies/gait2392_subject01/subject01_Setup_Scale.xml")).unwrap();
    let data = format!("{}/", root().join("tests/data/scale/gait2392").display());
    let file = dir.join("setup.xml");
    std::fs::write(&file, edit(&text, &[("../../tests/data/scale/gait2392/", &data)])).unwrap();
    file
}

fn table(p: &Path) -> StorageTable {
    sinew_io::storage::read(p).unwrap_or_else(|e| panic!("{e}"))
}

fn load(p: &Path) -> sinew_model::Model {
    sinew_io::osim::load(p).unwrap_or_else(|e| panic!("{e}"))
}

/// Largest |difference| of the columns `want` has, at its times (rows
/// matched within 1e-6 s), and the label where it is.
fn worst(got: &StorageTable, want: &StorageTable) -> (f64, String) {
    let mut w = (0.0, String::new());
    for (j, label) in want.labels.iter().enumerate() {
        if label == "time" {
            continue;
        }
        let i = got.column(label).unwrap_or_else(|| panic!("no column {label}"));
        for (r, t) in want.time_s.iter().enumerate() {
            let f = got.time_s.iter().position(|x| (x - t).abs() < 1e-6).unwrap_or_else(|| panic!("{label}: no row at t = {t}"));
            let d = (got.data[f][i] - want.data[r][j]).abs();
            if d > w.0 {
                w = (d, label.clone());
            }
        }
    }
    w
}

fn manifest(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// The summary rows: job name → (status, column → value).
fn summary(p: &Path) -> Vec<(String, String, std::collections::BTreeMap<String, String>)> {
    let mut r = csv_rows(&std::fs::read_to_string(p).unwrap());
    let head = r.remove(0);
    r.into_iter().map(|row| (row[0].clone(), row[3].clone(), head.iter().cloned().zip(row).collect())).collect()
}

/// A minimal CSV reader (quoted fields with doubled quotes).
fn csv_rows(text: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let (mut row, mut field, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => row.push(std::mem::take(&mut field)),
            ('\n', false) => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
            }
            (c, _) => field.push(c),
        }
    }
    if !field.is_empty() || !row.is_empty() {
        row.push(field);
        rows.push(row);
    }
    rows
}

#[test]
fn gait2392_subject01_from_raw_lab_data() {
    let dir = scratch("gait");
    let study = gait_study(&dir, &[]);
    let study_s = study.to_str().unwrap();
    let os = root().join("tests/data/scale/gait2392/opensim-4.6");

    // Pre-flight: the subject's scaling is checked with the study.
    let text = ok(&["check", study_s], &dir);
    eprintln!("{text}");
    assert!(text.contains("subject subject01 (scale):"), "{text}");
    assert!(text.contains("measurement 'thigh': BodyScale names body 'patella_r', which the model does not have"), "{text}");
    assert!(text.contains("subject mass 72.6 kg vs 73.7 kg implied by the ground reactions"), "{text}");
    assert!(text.contains("1 job(s) and 1 subject(s) checked, no errors"), "{text}");

    let text = ok(&["run", study_s], &dir);
    eprintln!("{text}");
    assert!(text.contains("subject subject01: scaled in"), "{text}");
    let out = dir.join("out/gait2392_subject01");
    let sub = out.join("subjects/subject01");
    let mut files: Vec<String> = std::fs::read_dir(&sub).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    files.sort();
    assert_eq!(files, ["manifest.json", "subject01_markers.xml", "subject01_scaleSet_applied.xml", "subject01_scaled.osim", "subject01_static_output.mot"]);

    // The scale factors: OpenSim's measurements (its log, full precision)
    // and the setup's manual scales, within 1e-9.
    let sf = sinew_io::scale_setup::read_scale_set(&sub.join("subject01_scaleSet_applied.xml")).unwrap();
    let factor = |b: &str| sf.iter().find(|s| s.segment == b).unwrap_or_else(|| panic!("no factor for {b}")).scales;
    let log = log_factors(&os.join("log.txt"));
    let m = manifest(&sub.join("manifest.json"));
    let mut worst_factor: f64 = 0.0;
    for (name, bodies) in
        [("torso", &["torso"][..]), ("pelvis", &["pelvis"]), ("shank", &["talus_r", "talus_l"]), ("foot", &["calcn_r", "calcn_l", "toes_r", "toes_l"])]
    {
        let want = log.iter().find(|(n, _)| n == name).unwrap().1;
        for b in bodies {
            worst_factor = worst_factor.max((factor(b) - nalgebra::Vector3::repeat(want)).abs().max());
        }
    }
    for (name, want) in &log {
        let got = m["summary"][format!("scale_factor_{name}")].as_f64().unwrap();
        worst_factor = worst_factor.max((got - want).abs());
    }
    for (b, want) in [("femur_r", 1.14724), ("femur_l", 1.14724), ("tibia_r", 0.988523), ("tibia_l", 0.988523)] {
        worst_factor = worst_factor.max((factor(b) - nalgebra::Vector3::repeat(want)).abs().max());
    }
    eprintln!("scale factors vs OpenSim 4.6: max |Δ| = {worst_factor:.2e}");
    assert!(worst_factor < 1e-9, "scale factors differ by {worst_factor:e}");

    // The stage writes what `sinew scale --setup` writes, byte for byte.
    let tool = dir.join("tool");
    std::fs::create_dir_all(&tool).unwrap();
    let setup = gait_setup(&tool);
    ok(&["scale", "--setup", setup.to_str().unwrap(), "--lenient"], &dir);
    for (stage, cli) in [
        ("subject01_scaled.osim", "subject01_simbody.osim"),
        ("subject01_scaleSet_applied.xml", "subject01_scaleSet_applied.xml"),
        ("subject01_static_output.mot", "subject01_static_output.mot"),
    ] {
        assert!(std::fs::read(sub.join(stage)).unwrap() == std::fs::read(tool.join(cli)).unwrap(), "{stage} differs from `sinew scale --setup`'s {cli}");
    }

    // The scaled model against OpenSim's (its MarkerPlacer converged).
    let ours = load(&sub.join("subject01_scaled.osim"));
    let theirs = load(&os.join("accuracy_1e-9/subject01_simbody.osim"));
    assert!((ours.total_mass_kg() - 72.6).abs() < 1e-9);
    let (mut mass, mut com, mut frames, mut markers) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (a, b) in ours.bodies().iter().zip(theirs.bodies()) {
        assert_eq!(a.name, b.name);
        if b.mass_kg > 0.0 {
            mass = mass.max((a.mass_kg / b.mass_kg - 1.0).abs());
        }
        com = com.max((a.mass_center_m - b.mass_center_m).norm());
    }
    for a in ours.joints() {
        let b = theirs.joints().iter().find(|j| j.name == a.name).unwrap();
        frames = frames.max((a.x_parent_f.translation.vector - b.x_parent_f.translation.vector).norm());
        frames = frames.max((a.x_child_m.translation.vector - b.x_child_m.translation.vector).norm());
    }
    assert_eq!(ours.markers().len(), theirs.markers().len());
    for a in ours.markers() {
        let b = &theirs.markers()[theirs.marker_index(&a.name).unwrap()];
        markers = markers.max((a.location_m - b.location_m).norm());
    }
    eprintln!("scaled model vs OpenSim 4.6: masses {mass:.1e} rel, mass centres {com:.1e} m, joint frames {frames:.1e} m, placed markers {markers:.1e} m");
    assert!(mass < 1e-9 && com < 1e-9 && frames < 1e-9, "masses {mass:e}, mass centres {com:e} m, frames {frames:e} m");
    assert!(markers < 1e-5, "placed markers {markers:e} m");

    // The walk on the scaled model against OpenSim 4.6's IK, ID and SO on
    // OpenSim's scaled model.
    let walk = out.join("walk");
    let ref_dir = os.join("walk");
    let (ik, ik_at) = worst(&table(&walk.join("walk_ik.mot")), &table(&ref_dir.join("subject01_walk_ik.mot")));
    let (id, id_at) = worst(&table(&walk.join("walk_id.sto")), &table(&ref_dir.join("subject01_walk_id.sto")));
    let (so, so_at) =
        worst(&table(&walk.join("walk_StaticOptimization_activation.sto")), &table(&ref_dir.join("subject01_walk_StaticOptimization_activation.sto")));
    eprintln!("walk vs OpenSim 4.6: IK {ik:.1e} deg ({ik_at}), ID {id:.1e} ({id_at}), SO activation {so:.1e} ({so_at})");
    assert!(ik < 1e-3, "IK {ik} deg at {ik_at}");
    assert!(id < 5e-3, "ID {id} at {id_at}");
    assert!(so < 2e-4, "SO activation {so} at {so_at}");

    // The subject's numbers are in the summary of its trial.
    let rows = summary(&out.join("summary.csv"));
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0].1, "ok");
    let torso: f64 = rows[0].2["scale_factor_torso"].parse().unwrap();
    assert!((torso - log.iter().find(|(n, _)| n == "torso").unwrap().1).abs() < 1e-9);
    assert_eq!(rows[0].2["scale_model_mass_kg"].parse::<f64>().unwrap(), 72.6);

    // Resume: the subject and its trial are current.
    let before = std::fs::read(sub.join("manifest.json")).unwrap();
    let text = ok(&["run", study_s, "--resume"], &dir);
    assert!(text.contains("subject subject01: scale up to date (resumed)"), "{text}");
    assert!(text.contains("walk up to date (resumed)"), "{text}");
    assert_eq!(std::fs::read(sub.join("manifest.json")).unwrap(), before);

    // A changed subject is scaled again, and its trial redone.
    let study = gait_study(&dir, &[("mass_kg = 72.6", "mass_kg = 70.0")]);
    let text = ok(&["run", study.to_str().unwrap(), "--resume"], &dir);
    assert!(text.contains("subject subject01: scaled in"), "{text}");
    assert!(text.contains("walk ok in"), "{text}");
    assert!((load(&sub.join("subject01_scaled.osim")).total_mass_kg() - 70.0).abs() < 1e-9);

    // An output that is not whole: the subject is scaled again; the model
    // comes out the same, so the trial stays current.
    std::fs::remove_file(sub.join("subject01_static_output.mot")).unwrap();
    let text = ok(&["run", study.to_str().unwrap(), "--resume"], &dir);
    assert!(text.contains("subject subject01: scaled in"), "{text}");
    assert!(text.contains("walk up to date (resumed)"), "{text}");
    assert!(sub.join("subject01_static_output.mot").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_subjects_are_found_before_running() {
    let dir = scratch("preflight");
    let r = root();
    let setup = gait_setup(&dir);
    // A static trial whose R.Knee.Lat is named R.Knee.Lax.
    let trc = std::fs::read_to_string(r.join("tests/data/scale/gait2392/subject01_static.trc")).unwrap();
    assert_eq!(trc.matches("R.Knee.Lat\t").count(), 1);
    std::fs::write(dir.join("static_renamed.trc"), trc.replacen("R.Knee.Lat\t", "R.Knee.Lax\t", 1)).unwrap();
    let walk = |name: &str, subject: &str| {
        format!(
            "[[trials]]\nname = \"{name}\"\nsubject = \"{subject}\"\nmarkers = \"{m}/subject01_walk.trc\"\ngrf = \"{m}/subject01_walk_grf.mot\"\nexternal_loads = \"{m}/subject01_walk_grf.xml\"\n",
            m = r.join("motions").display()
        )
    };
    let text = format!(
        "name = \"bad\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"ik\", \"id\", \"so\"]\n\
         [[subjects]]\nname = \"renamed\"\nscale_setup = \"{s}\"\nstatic_trial = \"static_renamed.trc\"\n\
         [[subjects]]\nname = \"heavy\"\nmass_kg = 110.0\nscale_setup = \"{s}\"\nlenient = true\n{}{}",
        walk("walk_renamed", "renamed"),
        walk("walk_heavy", "heavy"),
        s = setup.display()
    );
    std::fs::write(dir.join("study.toml"), text).unwrap();
    let (code, text) = sinew(&["check", "study.toml"], &dir);
    eprintln!("{text}");
    assert_ne!(code, 0, "{text}");
    // The missing marker, with the measurements that need it.
    for m in ["thigh", "shank"] {
        let needle = format!("measurement '{m}': marker 'R.Knee.Lat' is not in the static trial (did you mean 'R.Knee.Lax'?)");
        let line = text.lines().find(|l| l.contains(&needle)).unwrap_or_else(|| panic!("no finding {needle:?}:\n{text}"));
        assert!(line.trim_start().starts_with("error:") && line.contains("subject 'renamed': <MeasurementSet"), "{line}");
    }
    // Without lenient, the bodies the model lacks are errors too.
    assert!(text.contains("subject 'renamed'") && text.contains("BodyScale names body 'patella_r', which the model does not have"), "{text}");
    // The wrong mass against the walk's ground reactions.
    let line =
        text.lines().find(|l| l.contains("subject 'heavy'") && l.contains("subject mass 110.0 kg vs 73.7 kg implied")).unwrap_or_else(|| panic!("{text}"));
    assert!(line.trim_start().starts_with("warning:") && line.contains("+49 %"), "{line}");
    assert!(text.contains("error(s) found in study.toml"), "{text}");
    assert!(!dir.join("out").exists(), "check writes nothing");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failing_subject_fails_only_its_trials() {
    let dir = scratch("failing");
    let r = root();
    let trc = std::fs::read_to_string(r.join("tests/data/scale/arm26/arm26_static.trc")).unwrap();
    std::fs::write(dir.join("static_renamed.trc"), edit(&trc, &[("r_radius_styloid", "r_radius_styloyd")])).unwrap();
    let setup = r.join("tests/data/scale/arm26/opensim-4.6/setup.xml");
    let flex = r.join("motions/arm26_elbow_flex.trc");
    let study = |bad_static: &str| -> String {
        format!(
            "name = \"arms\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"ik\", \"id\", \"so\"]\n\
             [[subjects]]\nname = \"arm_ok\"\nscale_setup = \"{s}\"\n\
             [[subjects]]\nname = \"arm_bad\"\nscale_setup = \"{s}\"\nstatic_trial = \"{bad_static}\"\n\
             [[trials]]\nname = \"elbow_ok\"\nsubject = \"arm_ok\"\nmarkers = \"{f}\"\n\
             [[trials]]\nname = \"elbow_bad\"\nsubject = \"arm_bad\"\nmarkers = \"{f}\"\n",
            s = setup.display(),
            f = flex.display()
        )
    };
    std::fs::write(dir.join("study.toml"), study("static_renamed.trc")).unwrap();
    let (code, text) = sinew(&["run", "study.toml"], &dir);
    eprintln!("{text}");
    assert_eq!(code, 3, "{text}");
    let reason = "measurement 'forearm': marker 'r_radius_styloid' is not in the static trial (did you mean 'r_radius_styloyd'?)";
    let out = dir.join("out/arms");
    let rows = summary(&out.join("summary.csv"));
    let row = |job: &str| rows.iter().find(|r| r.0 == job).unwrap_or_else(|| panic!("no row {job}"));
    assert_eq!(row("elbow_ok").1, "ok");
    assert_eq!(row("elbow_bad").1, "failed");
    let e = &row("elbow_bad").2["error"];
    assert!(e.starts_with("the scale stage failed: subject 'arm_bad': ") && e.contains(reason), "{e}");
    assert!(out.join("elbow_ok/elbow_ok_ik.mot").is_file());
    assert!(!out.join("elbow_bad").exists());
    assert!(out.join("subjects/arm_ok/arm_ok_scaled.osim").is_file());
    assert!(!out.join("subjects/arm_bad").exists());
    // The good subject's factors are OpenSim's.
    let log = log_factors(&r.join("tests/data/scale/arm26/opensim-4.6/log.txt"));
    assert_eq!(log.len(), 2);
    for (name, want) in &log {
        let got: f64 = row("elbow_ok").2[&format!("scale_factor_{name}")].parse().unwrap();
        assert!((got - want).abs() < 1e-9, "{name}: {got} vs OpenSim {want}");
    }

    // The static trial fixed in place (same path, new contents), resumed:
    // only the failed subject and its trial run.
    std::fs::write(dir.join("static_renamed.trc"), &trc).unwrap();
    let text = ok(&["run", "study.toml", "--resume"], &dir);
    assert!(text.contains("subject arm_ok: scale up to date (resumed)"), "{text}");
    assert!(text.contains("subject arm_bad: scaled in"), "{text}");
    assert!(text.contains("elbow_ok up to date (resumed)") && text.contains("elbow_bad ok in"), "{text}");
    // Both subjects come from the same setup and trial: the same model.
    assert_eq!(
        std::fs::read(out.join("subjects/arm_ok/arm_ok_scaled.osim")).unwrap(),
        std::fs::read(out.join("subjects/arm_bad/arm_bad_scaled.osim")).unwrap()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
