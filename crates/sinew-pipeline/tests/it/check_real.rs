//! Pre-flight checks on the bundled gait trial, and on copies with planted
//! mistakes (wrong units header, a misspelt marker, radians labelled degrees).

use std::path::Path;

use sinew_pipeline::check::*;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn bundled_walk_trial_is_clean_and_planted_errors_are_found() {
    let model = sinew_io::osim::load(&root().join("tests/data/models/gait10dof18musc_subject01.osim")).unwrap();
    let trc_path = root().join("tests/data/motions/subject01_walk.trc");
    let trc = sinew_io::trc::read(&trc_path).unwrap();
    let f = check_markers(&model, &trc, &trc_path);
    assert!(f.iter().all(|x| x.severity < Severity::Error), "{f:#?}");

    // The same numbers declared as metres: distances 1000× the model's.
    let text = std::fs::read_to_string(&trc_path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut fields: Vec<String> = lines[2].split('\t').map(String::from).collect();
    fields[4] = "m".into();
    let mut bad = lines.clone();
    let joined = fields.join("\t");
    bad[2] = &joined;
    let bad_text = bad.join("\n").replace("R.ASIS", "R.ASIS_x");
    let p = Path::new("walk_in_m.trc");
    let bad_trc = sinew_io::trc::parse(&bad_text, p).unwrap();
    let f = check_markers(&model, &bad_trc, p);
    assert!(f.iter().any(|x| x.severity == Severity::Error && x.message.contains("millimetres")), "{f:#?}");
    assert!(f.iter().any(|x| x.severity == Severity::Warning && x.message.contains("'R.ASIS_x'") && x.message.contains("did you mean 'R.ASIS'")), "{f:#?}");
    // Extra markers the model lacks (R.Bicep, ...) are only noted.
    assert!(f.iter().any(|x| x.severity == Severity::Info && x.message.contains("R.Bicep")), "{f:#?}");
    assert!(!f.iter().any(|x| x.severity == Severity::Warning && x.message.contains("R.Bicep")), "{f:#?}");
}

#[test]
fn radians_labelled_as_degrees_and_degrees_labelled_as_radians() {
    let model = sinew_io::osim::load(&root().join("tests/data/models/gait10dof18musc_subject01.osim")).unwrap();
    // Build a coordinates table in degrees from the model's default pose plus motion.
    let labels: Vec<String> = model.coordinates().iter().map(|c| c.name.clone()).collect();
    let time: Vec<f64> = (0..50).map(|i| i as f64 / 50.0).collect();
    let data_deg: Vec<Vec<f64>> = time.iter().map(|t| labels.iter().map(|_| 40.0 * (6.0 * t).sin()).collect()).collect();
    let mut table = sinew_io::storage::StorageTable::new("q", false, labels.clone(), time.clone(), data_deg.clone());
    let f = check_coordinate_units(&model, &table, Path::new("q.mot"));
    assert!(f.iter().any(|x| x.severity == Severity::Error), "{f:#?}");
    table.in_degrees = Some(true);
    assert!(check_coordinate_units(&model, &table, Path::new("q.mot")).is_empty());
    let data_rad: Vec<Vec<f64>> = data_deg.iter().map(|r| r.iter().map(|v| v.to_radians() * 0.5).collect()).collect();
    let table = sinew_io::storage::StorageTable::new("q", true, labels, time, data_rad);
    let f = check_coordinate_units(&model, &table, Path::new("q.mot"));
    assert!(f.iter().any(|x| x.severity == Severity::Warning), "{f:#?}");
}

#[test]
fn grf_against_body_weight() {
    let model = sinew_io::osim::load(&root().join("tests/data/models/gait10dof18musc_subject01.osim")).unwrap();
    let p = root().join("tests/data/motions/subject01_walk_grf.mot");
    let grf = sinew_io::storage::read(&p).unwrap();
    assert!(check_grf_weight(&model, &grf, &p).is_empty());
    let mut kn = grf.clone();
    for r in &mut kn.data {
        for v in r.iter_mut() {
            *v /= 1000.0;
        }
    }
    let f = check_grf_weight(&model, &kn, &p);
    assert!(f.iter().any(|x| x.severity == Severity::Error && x.message.contains("kN")), "{f:#?}");
    // Forces ×10 and ×0.1 of the real ones are errors (ID on them is meaningless).
    for (scale, word) in [(10.0, "too large"), (0.1, "too small")] {
        let mut g = grf.clone();
        for r in &mut g.data {
            for (j, v) in r.iter_mut().enumerate() {
                if g.labels[j].contains("force_v") {
                    *v *= scale;
                }
            }
        }
        let f = check_grf_weight(&model, &g, &p);
        assert!(f.iter().any(|x| x.severity == Severity::Error && x.message.contains(word)), "×{scale}: {f:#?}");
    }
    // Centre of pressure in millimetres.
    assert!(check_cop_units(&grf, &[], &p).is_empty());
    let mut mm = grf.clone();
    for r in &mut mm.data {
        for (j, v) in r.iter_mut().enumerate() {
            if grf.labels[j].contains("force_p") {
                *v *= 1000.0;
            }
        }
    }
    assert_eq!(check_cop_units(&mm, &[], &p)[0].severity, Severity::Error);
    // An unloaded plate's centre of pressure is undefined: whatever a file
    // holds there (opensim-models' Rajagopal trial has -502.7 in rows of
    // zero force) is not a unit error, while the same value under load is.
    let mut unloaded = grf.clone();
    let col = |name: &str| grf.labels.iter().position(|l| l.ends_with(name)).unwrap();
    let (px, vy) = (col("force_px"), col("force_vy"));
    let stem = &grf.labels[px][..grf.labels[px].len() - 2];
    assert!(grf.labels[vy].starts_with(stem), "the first plate's columns: {stem}");
    let (zero, _) = unloaded.data.iter().enumerate().find(|(_, r)| r[vy].abs() < 1.0).expect("a frame with the first plate unloaded");
    unloaded.data[zero][px] = -502.7;
    assert!(check_cop_units(&unloaded, &[], &p).is_empty(), "undefined centre of pressure flagged");
    let (loaded, _) = unloaded.data.iter().enumerate().find(|(_, r)| r[vy] > 100.0).expect("a loaded frame");
    unloaded.data[loaded][px] = -502.7;
    assert_eq!(check_cop_units(&unloaded, &[], &p)[0].severity, Severity::Error);
}
