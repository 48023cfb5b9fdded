//! C3D trials in studies: `c3d = "Qualisys.c3d"` with `lab_to_opensim` and
//! `force_plates` runs IK and ID on the file directly, and its outputs are
//! byte-identical to the same study run on what `sinew c3d convert
//! --rotate x:-90` writes; the job's ground reactions equal the convert
//! command's rotated ones; the plates' forces reach ID (a foot's residual
//! force with the plates minus without is exactly the plate's force);
//! bad input fails its job alone, with the file and element named.
//!
//! Model: tests/data/c3d/qualisys_free_feet.osim (pelvis and both feet on
//! free joints carrying the file's pelvis and foot markers; made by
//! tools/opensim_ref/c3d_free_feet_model.py).

use std::path::{Path, PathBuf};
use std::process::Command;

use sinew_pipeline::batch::Outcome;
use sinew_pipeline::study::Study;
use sinew_pipeline::{RunOptions, run_study};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn c3d() -> PathBuf {
    root().join("tests/data/c3d/Qualisys.c3d")
}

fn model() -> PathBuf {
    root().join("tests/data/c3d/qualisys_free_feet.osim")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-c3d-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn convert(out: &Path) {
    let o =
        Command::new(env!("CARGO_BIN_EXE_sinew")).args(["c3d", "convert"]).arg(c3d()).arg("--out-dir").arg(out).args(["--rotate", "x:-90"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn study(dir: &Path, name: &str, trials: &str) -> Study {
    let text = format!(
        "name = \"{name}\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"ik\", \"id\"]\nlowpass_hz = 6.0\n[models.feet]\nfile = \"{}\"\n{trials}",
        model().display()
    );
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, &text).unwrap();
    Study::load(&p).unwrap()
}

fn run(s: &Study) -> sinew_pipeline::StudyResult {
    run_study(s, &RunOptions { threads: Some(2), ..Default::default() }).unwrap()
}

fn failure<'a>(r: &'a sinew_pipeline::StudyResult, job: &str) -> &'a str {
    let o = r.outcomes.iter().find(|o| o.job.name == job).unwrap();
    match &o.outcome {
        Outcome::Failed(e) => e,
        _ => panic!("job {job} did not fail"),
    }
}

fn table(p: &Path) -> sinew_io::storage::StorageTable {
    sinew_io::storage::read(p).unwrap()
}

fn col(t: &sinew_io::storage::StorageTable, l: &str) -> usize {
    t.labels.iter().position(|x| x == l).unwrap_or_else(|| panic!("no column {l} in {:?}", t.labels))
}

const PLATES: &str = "force_plates = [{ plate = 1, body = \"calcn_l\" }, { plate = 2, body = \"calcn_r\" }]";

#[test]
fn c3d_trial_equals_the_converted_files() {
    let d = scratch("same");
    let conv = d.join("conv");
    convert(&conv);
    // The convert command's template with the feet that stand on the plates
    // (plate 1: left, plate 2: right, from the centres of pressure).
    let xml = std::fs::read_to_string(conv.join("Qualisys_grf.xml")).unwrap();
    let xml = xml.replace("<applied_to_body>calcn_r</applied_to_body>", "<applied_to_body>LEFT</applied_to_body>");
    let xml = xml.replace("<applied_to_body>calcn_l</applied_to_body>", "<applied_to_body>calcn_r</applied_to_body>").replace("LEFT", "calcn_l");
    std::fs::write(conv.join("Qualisys_grf.xml"), xml).unwrap();
    let files = study(
        &d,
        "files",
        &format!(
            "[[trials]]\nname = \"walk\"\nmodel = \"feet\"\nmarkers = \"{}\"\nexternal_loads = \"{}\"\n",
            conv.join("Qualisys.trc").display(),
            conv.join("Qualisys_grf.xml").display()
        ),
    );
    let c = c3d();
    let direct = study(
        &d,
        "direct",
        &format!(
            "[[trials]]\nname = \"walk\"\nmodel = \"feet\"\nc3d = \"{c}\"\nlab_to_opensim = \"x:-90\"\n{PLATES}\n\
             [[trials]]\nname = \"bare\"\nmodel = \"feet\"\nc3d = \"{c}\"\nlab_to_opensim = \"x:-90\"\n\
             [[trials]]\nname = \"xml\"\nmodel = \"feet\"\nc3d = \"{c}\"\nlab_to_opensim = \"x:-90\"\nexternal_loads = \"{}\"\n\
             [[trials]]\nname = \"split\"\nmodel = \"feet\"\nmarkers = \"{}\"\ngrf = \"{c}\"\nlab_to_opensim = \"x:-90\"\n{PLATES}\n",
            conv.join("Qualisys_grf.xml").display(),
            conv.join("Qualisys.trc").display(),
            c = c.display()
        ),
    );
    // Pre-flight: the markers and plates against the model, no errors.
    let findings = sinew_pipeline::preflight::check_job(&direct.jobs[0]);
    assert!(findings.iter().all(|f| f.severity != sinew_pipeline::check::Severity::Error), "{findings:#?}");
    assert!(findings.iter().any(|f| f.message.contains("45 markers are not on the model")), "{findings:#?}");
    let bare = sinew_pipeline::preflight::check_job(&direct.jobs[1]);
    assert!(bare.iter().any(|f| f.message.contains("does not say which body each loads")), "{bare:#?}");

    let rf = run(&files);
    let rd = run(&direct);
    assert_eq!(rf.failed().count(), 0, "{:?}", rf.outcomes);
    assert_eq!(rd.failed().count(), 0, "{:?}", rd.outcomes);
    let (a, b) = (files.output_root.join("walk"), direct.output_root.join("walk"));
    let mut compared = Vec::new();
    for e in std::fs::read_dir(&a).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name == "manifest.json" {
            continue;
        }
        assert_eq!(std::fs::read(a.join(&name)).unwrap(), std::fs::read(b.join(&name)).unwrap(), "{name} differs");
        compared.push(name);
    }
    for want in ["walk_ik.mot", "walk_ik_marker_errors.sto", "walk_id.sto"] {
        assert!(compared.iter().any(|n| n == want), "{want} not compared: {compared:?}");
    }
    // The ExternalLoads file variant gives the same moments too, and so do
    // the converted markers with the plates of the C3D file (`grf = "x.c3d"`).
    assert_eq!(std::fs::read(b.join("walk_id.sto")).unwrap(), std::fs::read(direct.output_root.join("xml/xml_id.sto")).unwrap());
    for (f, g) in [("walk_id.sto", "split_id.sto"), ("walk_ik.mot", "split_ik.mot")] {
        assert_eq!(std::fs::read(b.join(f)).unwrap(), std::fs::read(direct.output_root.join("split").join(g)).unwrap(), "{g}");
    }
    assert!(!direct.output_root.join("split/split.trc").exists());

    // The job's derived files: the convert command's markers and rotated
    // ground reactions, number for number.
    let m0 = sinew_io::trc::read(&conv.join("Qualisys.trc")).unwrap();
    let m1 = sinew_io::trc::read(&b.join("walk.trc")).unwrap();
    assert_eq!(m0.marker_names, m1.marker_names);
    assert_eq!(m0.times_s, m1.times_s);
    assert!(m0.positions_m.iter().flatten().zip(m1.positions_m.iter().flatten()).all(|(p, q)| p == q || (p.x.is_nan() && q.x.is_nan())));
    let g0 = table(&conv.join("Qualisys_grf.mot"));
    let g1 = table(&b.join("walk_grf.mot"));
    assert_eq!((&g0.labels, &g0.time_s), (&g1.labels, &g1.time_s));
    assert!(g0.data == g1.data, "the job's ground reactions differ from `sinew c3d convert --rotate x:-90`'s");
    // Rotated: the plates' vertical reaction is OpenSim's +Y (peaks above 800 N).
    let peak = |l: &str| g1.data.iter().map(|r| r[col(&g1, l)]).fold(f64::MIN, f64::max);
    assert!(peak("1_ground_force_vy") > 800.0 && peak("2_ground_force_vy") > 800.0);
    assert!(peak("1_ground_force_vz").abs() < 200.0);
    let xml = sinew_io::external_loads::read(&b.join("walk_grf.xml")).unwrap();
    assert_eq!(xml.datafile, "walk_grf.mot");
    assert_eq!(xml.forces.iter().map(|f| f.applied_to_body.as_str()).collect::<Vec<_>>(), ["calcn_l", "calcn_r"]);

    // Manifest: the .c3d is the job's input, the derived files its outputs.
    let m = sinew_pipeline::manifest::read_manifest(&b).unwrap();
    let c3d_hash = sinew_pipeline::manifest::hash_file(&c).unwrap();
    assert!(m.inputs.iter().any(|h| h.path == c && h.sha256 == c3d_hash.sha256 && h.bytes == 1252352), "{:?}", m.inputs);
    for f in ["walk.trc", "walk_grf.mot", "walk_grf.xml"] {
        let h = sinew_pipeline::manifest::hash_file(&b.join(f)).unwrap();
        assert!(m.outputs.iter().any(|o| o.path == Path::new(f) && o.sha256 == h.sha256), "{f}: {:?}", m.outputs);
    }

    // Through ID: a foot's residual force without plates minus with them is
    // the plate's force at the frame (τ = M q̈ + c − g − Jᵀ F); the pelvis,
    // which no plate touches, is unchanged.
    let with = table(&b.join("walk_id.sto"));
    let without = table(&direct.output_root.join("bare/bare_id.sto"));
    assert_eq!(with.time_s, without.time_s);
    let mut checked = 0;
    for (plate, foot) in [(1, "calcn_l"), (2, "calcn_r")] {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let (jw, jo) = (col(&with, &format!("{foot}_t{axis}_force")), col(&without, &format!("{foot}_t{axis}_force")));
            let jg = col(&g1, &format!("{plate}_ground_force_v{axis}"));
            for (i, t) in with.time_s.iter().enumerate() {
                let s = g1.time_s.iter().position(|g| (g - t).abs() < 1e-9).unwrap();
                let f = g1.data[s][jg];
                let diff = without.data[i][jo] - with.data[i][jw];
                // The .sto files carry about 9 significant digits.
                assert!((diff - f).abs() < 1e-6 * f.abs().max(1.0) + 1e-5, "{foot} t{axis} at {t}: {diff} vs plate {plate} {f}");
                if k == 1 && f > 500.0 {
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 40, "{checked} loaded frames");
    for l in with.labels.iter().filter(|l| l.starts_with("pelvis")) {
        let j = col(&with, l);
        assert!(with.data.iter().zip(&without.data).all(|(a, b)| a[j] == b[col(&without, l)]), "{l}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The C3D trial's inverse dynamics against OpenSim 4.6's
/// InverseDynamicsTool on the same coordinates
/// (tests/data/c3d/qualisys_free_feet_ik.mot, an IK result of this trial)
/// with the job's ExternalLoads (tools/opensim_ref/c3d_study_id_ref.py):
/// the forces of every free joint to 1e-6 N; the rotational columns as
/// OpenSim's tool reports them (coordinate rates taken as angular
/// velocities) through `sinew id --opensim-ball-joint-rates` on the job's
/// `_grf.xml`, all to 1e-6. The study's own rotational columns are those
/// of the motion the coordinates describe, a few per cent away.
#[test]
fn c3d_trial_id_matches_opensim() {
    let d = scratch("opensim");
    let coords = root().join("tests/data/c3d/qualisys_free_feet_ik.mot");
    let s = study(
        &d,
        "osim",
        &format!(
            "[[trials]]\nname = \"walk\"\nmodel = \"feet\"\nc3d = \"{}\"\nlab_to_opensim = \"x:-90\"\n{PLATES}\ncoordinates = \"{}\"\nstages = [\"id\"]\n",
            c3d().display(),
            coords.display()
        ),
    );
    let r = run(&s);
    assert_eq!(r.failed().count(), 0, "{:?}", r.outcomes);
    let job = s.output_root.join("walk");
    let reference = table(&root().join("tests/data/c3d/opensim46_ID_qualisys_free_feet_6Hz.sto"));
    let compare = |t: &sinew_io::storage::StorageTable, forces_only: bool| {
        assert_eq!(t.labels, reference.labels);
        assert_eq!(t.n_rows(), reference.n_rows());
        let mut worst = (0.0f64, 0.0f64);
        for (a, b) in t.data.iter().zip(&reference.data) {
            for (j, l) in t.labels.iter().enumerate() {
                let e = (a[j] - b[j]).abs();
                if l.ends_with("_force") {
                    worst.0 = worst.0.max(e);
                } else {
                    worst.1 = worst.1.max(e);
                }
            }
        }
        assert!(worst.0 < 1e-6, "forces: max |Δ| = {:e} N", worst.0);
        if !forces_only {
            assert!(worst.1 < 1e-6, "moments: max |Δ| = {:e} N·m", worst.1);
        }
        worst
    };
    let (f, m) = compare(&table(&job.join("walk_id.sto")), true);
    eprintln!("study vs OpenSim: forces max |Δ| = {f:.1e} N; moments (the motion's angular velocities vs the tool's coordinate rates) {m:.2} N·m");
    assert!(m > 0.1, "the free joints' rate convention should show in the moments ({m})");
    let out = d.join("id_opensim_rates.sto");
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .arg("id")
        .arg("--model")
        .arg(model())
        .arg("--coordinates")
        .arg(&coords)
        .arg("--external-loads")
        .arg(job.join("walk_grf.xml"))
        .args(["--lowpass-hz", "6", "--opensim-ball-joint-rates", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (f, m) = compare(&table(&out), false);
    eprintln!("sinew id --opensim-ball-joint-rates on the job's loads vs OpenSim: forces {f:.1e} N, moments {m:.1e} N·m");
    // The right foot's plate carries ~1.2 body weights (70 kg) at its peak.
    let g = table(&job.join("walk_grf.mot"));
    let weight = 70.0 * 9.80665;
    let peak = g.data.iter().map(|r| r[col(&g, "2_ground_force_vy")]).fold(f64::MIN, f64::max);
    assert!((1.1..1.3).contains(&(peak / weight)), "{peak} N");
    let _ = std::fs::remove_dir_all(&d);
}

/// `FORCE_PLATFORM:USED` of a C3D file set to 0: the same file without
/// force plates.
fn without_plates(bytes: &[u8]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    let start = 512 * (b[0] as usize - 1);
    let mut i = start + 4;
    let mut group = None;
    // Groups first (negative ids), then parameters; the walk is over the
    // records' next-offsets.
    let mut records = Vec::new();
    loop {
        let n = (b[i] as i8).unsigned_abs() as usize;
        if n == 0 {
            break;
        }
        let id = b[i + 1] as i8;
        let name = String::from_utf8_lossy(&b[i + 2..i + 2 + n]).to_string();
        let next = i16::from_le_bytes([b[i + 2 + n], b[i + 3 + n]]) as usize;
        records.push((id, name, i + 2 + n + 2));
        if next == 0 {
            break;
        }
        i = i + 2 + n + next;
    }
    for (id, name, _) in &records {
        if *id < 0 && name == "FORCE_PLATFORM" {
            group = Some(-id);
        }
    }
    let (_, _, data) = records.iter().find(|(id, name, _)| Some(*id) == group && name == "USED").expect("FORCE_PLATFORM:USED");
    // type (i8), dimensions (0: a scalar), then the i16 value.
    assert_eq!((b[*data] as i8, b[data + 1]), (2, 0));
    b[data + 2..data + 4].copy_from_slice(&0i16.to_le_bytes());
    b
}

#[test]
fn bad_c3d_input_fails_only_its_job() {
    let d = scratch("bad");
    let bytes = std::fs::read(c3d()).unwrap();
    std::fs::write(d.join("noplates.c3d"), without_plates(&bytes)).unwrap();
    assert!(sinew_io::c3d::read(&d.join("noplates.c3d")).unwrap().plates.is_empty());
    std::fs::write(d.join("cut.c3d"), &bytes[..bytes.len() / 2]).unwrap();
    let mut corrupt = bytes.clone();
    corrupt[0] = 0;
    std::fs::write(d.join("corrupt.c3d"), corrupt).unwrap();
    std::fs::write(
        d.join("plate3.xml"),
        sinew_io::c3d::external_loads_template("x.mot", &sinew_io::c3d::read(&c3d()).unwrap().plates)
            .replace("plate2\"", "plate3\"")
            .replace("2_ground", "3_ground"),
    )
    .unwrap();
    let c = c3d();
    let trial = |name: &str, file: &Path, extra: &str| {
        format!("[[trials]]\nname = \"{name}\"\nmodel = \"feet\"\nc3d = \"{}\"\nlab_to_opensim = \"x:-90\"\n{extra}\n", file.display())
    };
    let s = study(
        &d,
        "bad",
        &[
            trial("good", &c, PLATES),
            trial("noplates", &d.join("noplates.c3d"), PLATES),
            trial("plate3", &c, "force_plates = [{ plate = 3, body = \"calcn_l\" }]"),
            trial("xml3", &c, "external_loads = \"plate3.xml\""),
            trial("nobody", &c, "force_plates = [{ plate = 1, body = \"calcn_left\" }]"),
            trial("cut", &d.join("cut.c3d"), PLATES),
            trial("corrupt", &d.join("corrupt.c3d"), PLATES),
        ]
        .concat(),
    );
    let r = run(&s);
    assert_eq!(r.failed().count(), 6, "{:#?}", r.outcomes);
    // A plate the file does not have, or a body the model does not have:
    // the study file and trial, the plate and the C3D file.
    let toml = s.file.display().to_string();
    let e = failure(&r, "noplates");
    assert!(e.contains(&format!("{toml}: trial 'noplates': force_plates names plate 1 but ")) && e.contains("noplates.c3d has no force plates"), "{e}");
    let e = failure(&r, "plate3");
    assert!(
        e.contains(&format!("{toml}: trial 'plate3': force_plates names plate 3 but ")) && e.contains("Qualisys.c3d has 2 force plate(s), numbered 1, 2"),
        "{e}"
    );
    let e = failure(&r, "xml3");
    assert!(e.contains("plate3.xml") && e.contains("ExternalForce 'plate3'") && e.contains("'3_ground_force_v'") && e.contains("line "), "{e}");
    let e = failure(&r, "nobody");
    assert!(e.contains(&format!("{toml}: trial 'nobody': force_plates plate 1 is applied to body 'calcn_left', which model 'qualisys_free_feet' does not have; did you mean 'calcn_l'?")), "{e}");
    // `sinew check` reports the same, naming the study file and trial.
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("check").arg(&s.file).output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(!o.status.success());
    assert!(stdout.contains(&format!("error: {toml}: trial 'plate3': force_plates names plate 3")), "{stdout}");
    assert!(stdout.contains(&format!("error: {toml}: trial 'nobody': force_plates plate 1 is applied to body 'calcn_left'")), "{stdout}");
    let e = failure(&r, "cut");
    assert!(e.contains("cut.c3d") && e.contains("truncated") && e.contains("inside frame"), "{e}");
    let e = failure(&r, "corrupt");
    assert!(e.contains("corrupt.c3d") && e.contains("parameter section"), "{e}");
    // Failed jobs leave nothing; the good one is whole.
    for j in ["noplates", "plate3", "xml3", "nobody", "cut", "corrupt"] {
        assert!(!s.output_root.join(j).exists(), "{j} left a folder");
    }
    assert!(s.output_root.join("good/good_id.sto").is_file());
    let leftovers: Vec<_> =
        std::fs::read_dir(&s.output_root).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().starts_with(".partial-")).collect();
    assert!(leftovers.is_empty());

    // A bad rotation is the study file's error, naming the trial and key.
    let text = std::fs::read_to_string(&s.file).unwrap().replacen("lab_to_opensim = \"x:-90\"", "lab_to_opensim = \"x:-90,up\"", 1);
    let e = Study::parse(&text, &s.file).unwrap_err().to_string();
    assert!(e.contains("bad.toml") && e.contains("trial 'good' lab_to_opensim: 'up': expected AXIS:DEGREES"), "{e}");
    let text = std::fs::read_to_string(&s.file).unwrap().replacen("[defaults]\n", "[defaults]\nlab_to_opensim = \"y:ninety\"\n", 1);
    let e = Study::parse(&text, &s.file).unwrap_err().to_string();
    assert!(e.contains("bad.toml") && e.contains("[defaults] lab_to_opensim") && e.contains("not a number"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn z_up_data_without_lab_to_opensim_is_found() {
    let d = scratch("zup");
    let c = c3d();
    let s = study(
        &d,
        "zup",
        &format!(
            "[[trials]]\nname = \"lab\"\nmodel = \"feet\"\nc3d = \"{c}\"\n{PLATES}\n[[trials]]\nname = \"markers\"\nmodel = \"feet\"\nmarkers = \"{c}\"\ngrf = \"none.mot\"\nstages = [\"ik\"]\n[[trials]]\nname = \"upside\"\nmodel = \"feet\"\nc3d = \"{c}\"\nlab_to_opensim = \"x:90\"\n{PLATES}\n",
            c = c.display()
        ),
    );
    let f = sinew_pipeline::preflight::check_job(&s.jobs[0]);
    let z = f.iter().find(|f| f.message.contains("look Z-up")).unwrap_or_else(|| panic!("{f:#?}"));
    assert_eq!(z.severity, sinew_pipeline::check::Severity::Error);
    assert!(z.message.contains("points along +Z") && z.message.contains("set lab_to_opensim = \"x:-90\""), "{}", z.message);
    // From the markers alone (the trial's own grf file): a warning.
    let f = sinew_pipeline::preflight::check_job(&s.jobs[1]);
    let z = f.iter().find(|f| f.message.contains("largest spread")).unwrap_or_else(|| panic!("{f:#?}"));
    assert_eq!(z.severity, sinew_pipeline::check::Severity::Warning);
    assert!(z.message.contains("+Z") && z.message.contains("lab_to_opensim = \"x:-90\""), "{}", z.message);
    // Rotated the wrong way: upside down, fixed by a half turn on top.
    let f = sinew_pipeline::preflight::check_job(&s.jobs[2]);
    let z = f.iter().find(|f| f.message.contains("after lab_to_opensim = \"x:90\"")).unwrap_or_else(|| panic!("{f:#?}"));
    assert!(z.message.contains("points along -Y") && z.message.contains("lab_to_opensim = \"x:90,x:180\""), "{}", z.message);
    // `sinew check` names the C3D file and fails.
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("check").arg(&s.file).output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(!o.status.success(), "{stdout}");
    assert!(stdout.contains(&format!("error: {}: with no lab_to_opensim", c.display())) && stdout.contains("look Z-up"), "{stdout}");
    // The job refuses to run on it.
    let r = run(&Study::load(&s.file).unwrap());
    assert!(failure(&r, "lab").contains("look Z-up"));
    let _ = std::fs::remove_dir_all(&d);
}
