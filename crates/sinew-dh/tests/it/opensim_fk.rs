//! DH chains against OpenSim 4.6: the `.osim` files written by
//! `sinew_dh::osim_export` were evaluated by OpenSim
//! (`tools/opensim_ref/dh_arm_ref.py`), and the DH forward kinematics, Sinew's
//! own FK on `Chain::to_model`, and Sinew's FK on the `.osim` read back by
//! `sinew_io::osim::load` must all reproduce OpenSim's marker positions and
//! body poses.
//!
//! Set `SINEW_UPDATE_GOLDEN=1` to rewrite this crate's `.osim` copies from
//! the chain files; then copy them over the repository's originals (the
//! repository's `crate_test_data` test fails until they agree) and re-run
//! the Python script.

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};
use serde_json::Value;
use sinew_dh::chain::{Chain, position, rotation};
use sinew_dh::osim_export::to_osim;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// (chain file, committed .osim, OpenSim reference json)
const CASES: [(&str, &str, &str); 2] = [
    ("tests/data/models/upper_limb_arm.dh.toml", "tests/data/models/upper_limb_arm.osim", "tests/data/dh/upper_limb_arm_fk_opensim.json"),
    ("tests/data/dh/std_prismatic.dh.toml", "tests/data/dh/std_prismatic.osim", "tests/data/dh/std_prismatic_fk_opensim.json"),
];

/// Positions agree to 1e-9 m and rotation entries to 1e-9.
const TOL: f64 = 1e-9;

fn vec3(v: &Value) -> Vector3<f64> {
    let a = v.as_array().expect("array");
    Vector3::new(a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap())
}

fn pose12(v: &Value) -> (Vector3<f64>, Matrix3<f64>) {
    let a: Vec<f64> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    (Vector3::new(a[0], a[1], a[2]), Matrix3::from_row_slice(&a[3..12]))
}

fn reference(rel: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(repo(rel)).unwrap()).unwrap()
}

#[test]
fn committed_osim_files_are_current() {
    for (chain, osim, _) in CASES {
        let text = to_osim(&Chain::load(repo(chain)).unwrap());
        if std::env::var_os("SINEW_UPDATE_GOLDEN").is_some_and(|v| v == "1") {
            std::fs::write(repo(osim), &text).unwrap();
        }
        let committed = std::fs::read_to_string(repo(osim)).unwrap();
        assert!(committed == text, "{osim} is stale: regenerate with `sinew dh to-osim {chain} {osim}`");
    }
}

#[test]
fn dh_fk_and_sinew_model_fk_match_opensim() {
    for (chain_rel, _, json) in CASES {
        let chain = Chain::load(repo(chain_rel)).unwrap();
        let r = reference(json);
        let names: Vec<&str> = r["coordinates"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        assert_eq!(names, chain.coordinate_names(), "{json}: coordinate order");
        let model = chain.to_model().unwrap();
        let mut ws = sinew_model::Workspace::new(&model);
        let (mut max_dh, mut max_rot, mut max_model) = (0.0f64, 0.0f64, 0.0f64);
        let cases = r["cases"].as_array().unwrap();
        assert!(cases.len() >= 10);
        for c in cases {
            let q: Vec<f64> = c["q"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            let pose = chain.fk(&q).unwrap();
            ws.forward_kinematics(&model, &q).unwrap();
            let mut sinew_markers = Vec::new();
            ws.marker_positions(&model, &mut sinew_markers);
            for (name, p) in c["markers"].as_object().unwrap() {
                let want = vec3(p);
                let dh = chain.marker_position(&pose, name).unwrap_or_else(|| panic!("no marker {name}"));
                max_dh = max_dh.max((dh - want).amax());
                let mi = model.marker_index(name).unwrap();
                max_model = max_model.max((sinew_markers[mi] - want).amax());
            }
            for (name, b) in c["bodies"].as_object().unwrap() {
                let (p, rm) = pose12(b);
                let k = chain.joints.iter().position(|j| &j.body == name).unwrap() + 1;
                max_dh = max_dh.max((position(&pose.frames[k]) - p).amax());
                max_rot = max_rot.max((rotation(&pose.frames[k]) - rm).amax());
                let bi = model.body_index(name).unwrap();
                let iso = ws.x_gb[bi].to_homogeneous();
                max_model = max_model.max((position(&iso) - p).amax()).max((rotation(&iso) - rm).amax());
            }
        }
        println!(
            "{chain_rel}: {} poses; max |DH - OpenSim| position {max_dh:.2e} m, rotation {max_rot:.2e}; max |Sinew model - OpenSim| {max_model:.2e}",
            cases.len()
        );
        assert!(max_dh < TOL && max_rot < TOL && max_model < TOL, "{chain_rel}: {max_dh:e} {max_rot:e} {max_model:e}");
    }
}

/// The committed `.osim` read by Sinew's own OpenSim reader gives the same
/// markers and bodies as OpenSim.
#[test]
fn osim_read_back_by_sinew_io_matches_opensim() {
    for (_, osim, json) in CASES {
        let model = sinew_io::osim::load(&repo(osim)).unwrap();
        let r = reference(json);
        let names: Vec<&str> = r["coordinates"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        let idx: Vec<sinew_model::CoordIndex> = names.iter().map(|n| model.coordinate_index(n).unwrap()).collect();
        let mut ws = sinew_model::Workspace::new(&model);
        let mut markers = Vec::new();
        let mut max = 0.0f64;
        for c in r["cases"].as_array().unwrap() {
            let mut q = model.default_q();
            for (k, v) in c["q"].as_array().unwrap().iter().enumerate() {
                q[idx[k]] = v.as_f64().unwrap();
            }
            ws.forward_kinematics(&model, &q).unwrap();
            ws.marker_positions(&model, &mut markers);
            for (name, p) in c["markers"].as_object().unwrap() {
                let mi = model.marker_index(name).unwrap();
                max = max.max((markers[mi] - vec3(p)).amax());
            }
            for (name, b) in c["bodies"].as_object().unwrap() {
                let (p, rm) = pose12(b);
                let iso = ws.x_gb[model.body_index(name).unwrap()].to_homogeneous();
                max = max.max((position(&iso) - p).amax()).max((rotation(&iso) - rm).amax());
            }
        }
        println!("{osim} via sinew_io::osim::load: max |Sinew - OpenSim| {max:.2e}");
        assert!(max < TOL, "{osim}: {max:e}");
    }
}
