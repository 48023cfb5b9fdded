//! `WrapTorus` against OpenSim 4.6: path lengths, moment arms and
//! lengthening speeds on `tests/data/models/torus/torus_wrap.osim`, a test
//! model with three tori (quadrants all, +x, −y; on moving bodies and on
//! ground) and seven paths through them — single-torus paths, a torus +
//! cylinder path, a ranged wrap and a path through two tori.
//!
//! Reference: `tests/data/paths/torus_wrap.json`, made by
//! `tools/opensim_ref/wrap_torus_refs.py` (the default pose and 40 random
//! poses and speeds; OpenSim's `getLength`, `getLengtheningSpeed`,
//! `computeMomentArm`, current path).
//!
//! Tolerance 1e-9 m (m/rad, m/s): OpenSim finds the torus's closest point
//! with MINPACK's `lmdif` stopped at a 1e-4 tolerance, so only a port of its
//! iterates can agree this closely: with the root solved to convergence
//! instead, this sample is 8.8e-6 m off in length and 8.3e-5 m in moment
//! arm (measured).

use std::path::{Path, PathBuf};

use sinew_model::Workspace;
use sinew_muscle::path::{MomentArmConvention, MusclePath, PathWorkspace};

const TOL: f64 = 1e-9;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn torus_wrapping_matches_opensim() {
    let model = sinew_io::osim::load(&root().join("tests/data/models/torus/torus_wrap.osim")).unwrap_or_else(|e| panic!("{e}"));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root().join("tests/data/paths/torus_wrap.json")).unwrap()).unwrap();
    let names: Vec<&str> = r["coordinates"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(model.coordinates().iter().map(|c| c.name.as_str()).collect::<Vec<_>>(), names);
    assert_eq!(model.wrap_objects().iter().filter(|w| w.type_name == "WrapTorus").count(), 3);
    let paths: Vec<MusclePath> = r["muscles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let f = model.forces().iter().find(|f| f.name == m.as_str().unwrap()).unwrap();
            MusclePath::new(&model, f).unwrap_or_else(|e| panic!("{e}"))
        })
        .collect();
    let nq = model.nq();
    let mut kin = Workspace::new(&model);
    let mut pw = PathWorkspace::new();
    let (mut ma, mut scratch) = (vec![0.0; nq], vec![0.0; nq]);
    let (mut worst_len, mut worst_ma, mut worst_speed) = ((0.0f64, String::new()), 0.0f64, 0.0f64);
    let (mut torus_contacts, mut mismatches) = (0usize, 0usize);
    for (si, s) in r["samples"].as_array().unwrap().iter().enumerate() {
        let q = floats(&s["q"]);
        let qdot = floats(&s["qdot"]);
        kin.forward_kinematics(&model, &q).unwrap();
        for (mi, path) in paths.iter().enumerate() {
            let len = path.update(&kin, &mut pw);
            let ref_path: Vec<String> = s["path"][mi].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect();
            if path.current_path_labels(&pw) != ref_path {
                mismatches += 1;
                eprintln!("sample {si} {}: path {:?} vs OpenSim {ref_path:?}", path.name(), path.current_path_labels(&pw));
            }
            torus_contacts += ref_path.iter().filter(|p| p.starts_with("~ring")).count() / 2;
            let e = (len - s["length"][mi].as_f64().unwrap()).abs();
            if e > worst_len.0 {
                worst_len = (e, format!("sample {si} {}", path.name()));
            }
            path.moment_arms(&model, &kin, &pw, MomentArmConvention::OpenSim, &mut ma);
            for (a, b) in ma.iter().zip(floats(&s["moment_arms"][mi])) {
                worst_ma = worst_ma.max((a - b).abs());
            }
            let v = path.lengthening_speed(&model, &kin, &pw, &qdot, MomentArmConvention::OpenSim, &mut scratch);
            worst_speed = worst_speed.max((v - s["speed"][mi].as_f64().unwrap()).abs());
        }
    }
    println!(
        "torus_wrap: {torus_contacts} torus contacts; max |ΔL| {:.2e} m ({}), max |Δr| {worst_ma:.2e} m, max |Δv| {worst_speed:.2e} m/s",
        worst_len.0, worst_len.1
    );
    assert!(torus_contacts >= 100, "the sample must exercise the tori: {torus_contacts} contacts");
    assert_eq!(mismatches, 0, "current paths differ from OpenSim");
    assert!(worst_len.0 <= TOL, "length error {:e} at {}", worst_len.0, worst_len.1);
    assert!(worst_ma <= TOL, "moment-arm error {worst_ma:e}");
    assert!(worst_speed <= TOL, "speed error {worst_speed:e}");
}
