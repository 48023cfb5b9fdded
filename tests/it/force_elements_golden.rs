//! Passive force elements in inverse dynamics against OpenSim 4.6.
//!
//! References: `tests/data/force_elements/` (made by
//! `tools/opensim_ref/force_elements_refs.py`): a 6-coordinate chain with one
//! force element per model file, 20 random states `(q, u, u̇)` and OpenSim's
//! `InverseDynamicsSolver` at full precision (`states.json`), each force's
//! `getRecordValues` there, and the `InverseDynamicsTool` on a 1 s motion
//! (8 printed decimals).
//!
//! Tolerance: 1e-8 N·m (N) per generalised force, at the solver states
//! (measured ~1e-13) and through the whole tool on the motion file (measured
//! 5e-9: OpenSim prints 8 decimals).

use std::path::{Path, PathBuf};

use serde_json::Value;
use sinew_id::InverseDynamics;
use sinew_id::force_elements::{ElementState, GeneralizedForceSink, PassiveForces};
use sinew_model::{Model, Workspace};

fn data(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/force_elements").join(p)
}

fn model(name: &str) -> Model {
    sinew_io::osim::load(&data(&format!("{name}.osim"))).unwrap_or_else(|e| panic!("{e}"))
}

fn states() -> Value {
    serde_json::from_str(&std::fs::read_to_string(data("states.json")).unwrap()).unwrap()
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

const TYPES: &[&str] = &[
    "SpringGeneralizedForce",
    "ExpressionBasedCoordinateForce",
    "PointToPointSpring",
    "BushingForce",
    "ExpressionBasedBushingForce",
    "Ligament",
    "PathSpring",
];

/// τ = ID(q, u, u̇) − (generalised force of the passive elements), as
/// OpenSim's `InverseDynamicsSolver`.
fn sinew_id_at(m: &Model, passive: &mut PassiveForces, q: &[f64], u: &[f64], ud: &[f64]) -> Vec<f64> {
    let mut id = InverseDynamics::new(m);
    let mut tau = vec![0.0; m.nq()];
    id.rnea(m, q, u, ud, &mut tau).unwrap();
    let mut kin = Workspace::new(m);
    kin.forward_kinematics(m, q).unwrap();
    let mut generalized = vec![0.0; m.nq()];
    let state = ElementState { kin: &kin, motion: &id.kin.motion, q, qd: u };
    passive.apply(m, &state, &mut GeneralizedForceSink { model: m, kin: &kin, tau: &mut generalized });
    tau.iter().zip(&generalized).map(|(t, g)| t - g).collect()
}

#[test]
fn each_element_matches_opensim_inverse_dynamics_solver() {
    let r = states();
    let names: Vec<String> = r["coordinates"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect();
    for ty in TYPES.iter().copied().chain(["none", "all_elements"]) {
        let m = model(ty);
        let ours: Vec<&str> = m.coordinates().iter().map(|c| c.name.as_str()).collect();
        assert_eq!(ours, names, "{ty}: coordinate order");
        let plan = sinew_id::forces::plan(&m, &[]);
        assert!(plan.unsupported.is_empty(), "{ty}: {:?}", plan.unsupported);
        let mut passive = PassiveForces::new(&m, &plan.passive).unwrap();
        let mut worst = 0.0f64;
        for (k, s) in r["states"].as_array().unwrap().iter().enumerate() {
            let (q, u, ud) = (nums(&s["q"]), nums(&s["u"]), nums(&s["udot"]));
            let tau = sinew_id_at(&m, &mut passive, &q, &u, &ud);
            let want = &r["id"][ty][k];
            for (i, c) in names.iter().enumerate() {
                worst = worst.max((tau[i] - want[c].as_f64().unwrap()).abs());
            }
        }
        eprintln!("{ty:32} max |τ − OpenSim| = {worst:.2e} N·m");
        assert!(worst < 1e-8, "{ty}: {worst:e}");
    }
}

/// Every value OpenSim's `getRecordValues` reports for each element
/// (forces, torques, points, tensions, the limit force's energy).
#[test]
fn record_values_match_opensim() {
    let r = states();
    let m = model("all_elements");
    let plan = sinew_id::forces::plan(&m, &[]);
    let mut passive = PassiveForces::new(&m, &plan.passive).unwrap();
    let labels = passive.record_labels(&m);
    let mut worst = (String::new(), 0.0f64);
    for (k, s) in r["states"].as_array().unwrap().iter().enumerate() {
        let (q, u) = (nums(&s["q"]), nums(&s["u"]));
        let mut id = InverseDynamics::new(&m);
        id.set_state(&m, &q, &u, &vec![0.0; m.nq()]).unwrap();
        let mut kin = Workspace::new(&m);
        kin.forward_kinematics(&m, &q).unwrap();
        let mut vals = Vec::new();
        passive.record(&m, &ElementState { kin: &kin, motion: &id.kin.motion, q: &q, qd: &u }, &mut vals);
        let want = &r["records"][k];
        assert_eq!(labels.len(), want.as_object().unwrap().len(), "labels {labels:?}");
        for (l, v) in labels.iter().zip(&vals) {
            let w = want[l.as_str()].as_f64().unwrap_or_else(|| panic!("no label {l}"));
            let e = (v - w).abs() / w.abs().max(1.0);
            if e > worst.1 {
                worst = (l.clone(), e);
            }
        }
    }
    eprintln!("record values: worst {} {:.2e}", worst.0, worst.1);
    assert!(worst.1 < 1e-10, "{worst:?}");
}

/// The whole InverseDynamicsTool on a motion file, every element model.
#[test]
fn inverse_dynamics_tool_matches_opensim() {
    let coords = sinew_io::storage::read(&data("motion.mot")).unwrap();
    for ty in TYPES.iter().copied().chain(["none", "all_elements"]) {
        let m = model(ty);
        let res = sinew_id::tool::run(&m, &coords, None, &Default::default()).unwrap_or_else(|e| panic!("{ty}: {e}"));
        let want = sinew_io::storage::read(&data(&format!("{ty}_ID.sto"))).unwrap();
        assert_eq!(res.times_s.len(), want.n_rows());
        let mut worst = 0.0f64;
        for (ci, l) in res.labels.iter().enumerate() {
            let wc = want.column(l).unwrap_or_else(|| panic!("{ty}: no column {l}"));
            for (f, row) in res.tau.iter().enumerate() {
                worst = worst.max((row[ci] - want.data[f][wc]).abs());
            }
        }
        eprintln!("{ty:32} ID tool max |τ − OpenSim| = {worst:.2e} N·m");
        // OpenSim prints 8 decimals: 5e-9 is its rounding.
        assert!(worst < 1e-8, "{ty}: {worst:e}");
    }
}

/// A model with a contact force is refused by name, not run without it.
#[test]
fn contact_forces_are_refused_by_name() {
    let m = model("contact");
    let coords = sinew_io::storage::read(&data("motion.mot")).unwrap();
    let e = sinew_id::tool::run(&m, &coords, None, &Default::default()).unwrap_err().to_string();
    assert!(e.contains("heel_contact") && e.contains("HuntCrossleyForce"), "{e}");
}

/// Static optimisation with passive elements (arm26 + a SpringGeneralizedForce,
/// an ExpressionBasedCoordinateForce and a PathSpring) against OpenSim 4.6's:
/// within OpenSim's regression tolerances (activation RMS 0.025, force RMS
/// 2.5 N, as `so_golden.rs`), while the elements move the solution well beyond
/// them (the same trial without elements, OpenSim's own output).
#[test]
fn static_optimization_applies_the_elements() {
    let s = sinew_io::so_setup::read(&data("setup_SO_arm26_elements.xml")).unwrap();
    let r = sinew_pipeline::tools::load_so_setup(&s, false, false).unwrap().run().unwrap_or_else(|e| panic!("{e}"));
    assert!(r.troubled().next().is_none(), "frames with unmet demand");
    let want = sinew_io::storage::read(&data("arm26_elements_StaticOptimization_activation.sto")).unwrap();
    let want_f = sinew_io::storage::read(&data("arm26_elements_StaticOptimization_force.sto")).unwrap();
    let without = sinew_io::storage::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/so/arm26/opensim46_activation.sto")).unwrap();
    let rms = |ours: &[Vec<f64>], k: usize, t: &sinew_io::storage::StorageTable, label: &str| {
        let c = t.column(label).unwrap();
        let mut sum = 0.0;
        let mut n = 0;
        for (f, time) in r.times_s.iter().enumerate() {
            if let Some(row) = t.time_s.iter().position(|x| (x - time).abs() < 1e-6) {
                sum += (ours[f][k] - t.data[row][c]).powi(2);
                n += 1;
            }
        }
        assert!(n + 2 >= t.n_rows(), "frames did not line up");
        (sum / n as f64).sqrt()
    };
    let (mut worst_a, mut worst_f, mut effect) = (0.0f64, 0.0f64, 0.0f64);
    for (k, name) in r.names.iter().enumerate() {
        worst_a = worst_a.max(rms(&r.activations, k, &want, name));
        worst_f = worst_f.max(rms(&r.forces, k, &want_f, name));
        effect = effect.max(rms(&r.activations, k, &without, name));
    }
    eprintln!("arm26 + passive elements SO: activation RMS {worst_a:.2e}, force RMS {worst_f:.3} N; vs the model without them {effect:.3}");
    assert!(worst_a <= 0.025 && worst_f <= 2.5, "{worst_a} {worst_f}");
    assert!(effect > 4.0 * 0.025, "the elements should matter: {effect}");
}
