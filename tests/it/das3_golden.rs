//! Sinew vs OpenSim 4.6 on the project's own `models/das3_simplified.osim`
//! (7 independent coordinates, 2 coupled by the scapulohumeral rhythm,
//! 23 Thelen2003 muscles).
//!
//! References in `tests/data/das3/`, made by `tools/opensim_ref/das3_refs.py`:
//! * FK: 25 random poses, body poses and markers in ground; 1e-9 m and 1e-9
//!   on rotation entries (same closed forms in double precision).
//! * ID: `InverseDynamicsTool` on `das3_movement.mot` (6 Hz low-pass);
//!   1e-3 N·m per column (OpenSim prints 8 decimals).
//! * SO: `AnalyzeTool` + `StaticOptimization` on the same movement with the
//!   reserve actuators of `models/das3_simplified_reserves.xml`; OpenSim's own
//!   regression tolerances, column RMS ≤ 0.025 (activation) and ≤ 2.5 N
//!   (force), as in `tests/it/so_golden.rs`.

use std::path::{Path, PathBuf};

use sinew_io::storage::{self, StorageTable};
use sinew_model::Workspace;

fn data(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/das3").join(p)
}

fn model() -> sinew_model::Model {
    sinew_io::osim::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("models/das3_simplified.osim")).unwrap_or_else(|e| panic!("{e}"))
}

fn nums(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn model_has_the_issue_8_structure() {
    let m = model();
    // 7 independent + 2 rhythm coordinates, both rhythm ones driven by shoulder_elv.
    assert_eq!(m.coordinates().len(), 9);
    assert_eq!(m.couplers().len(), 2);
    let elv = m.coordinate_index("shoulder_elv").unwrap();
    for c in m.couplers() {
        assert_eq!(c.independent, elv);
    }
    let muscles = m.forces().iter().filter(|f| f.type_name == "Thelen2003Muscle").count();
    assert!(muscles >= 20, "{muscles} muscles");
    // de Leva (1996) male upper arm 2.71 % and hand 0.61 % of 75 kg.
    let hum = m.body_index("humerus").unwrap();
    assert!((m.bodies()[hum].mass_kg - 0.0271 * 75.0).abs() < 1e-12);
    let hand = m.body_index("hand").unwrap();
    assert!((m.bodies()[hand].mass_kg - 0.0061 * 75.0).abs() < 1e-12);
}

#[test]
fn fk_matches_opensim() {
    let m = model();
    let text = std::fs::read_to_string(data("fk_ref.json")).unwrap();
    let r: serde_json::Value = serde_json::from_str(&text).unwrap();
    let names: Vec<&str> = r["coordinates"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    let ours: Vec<&str> = m.coordinates().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(ours, names);
    let poses = r["poses"].as_array().unwrap();
    assert!(poses.len() >= 20);
    let mut ws = Workspace::new(&m);
    let (mut worst_p, mut worst_r, mut worst_m) = (0.0f64, 0.0f64, 0.0f64);
    let mut marker_pos = Vec::new();
    for p in poses {
        let q = nums(&p["q"]);
        // The reference sets the rhythm coordinates from the couplers; Sinew's
        // own coupler evaluation must give the same values.
        let mut q2 = q.clone();
        m.apply_couplers(&mut q2);
        for (a, b) in q.iter().zip(&q2) {
            assert!((a - b).abs() < 1e-12, "coupler value {a} vs {b}");
        }
        ws.forward_kinematics(&m, &q).unwrap();
        for (name, b) in p["bodies"].as_object().unwrap() {
            let bi = m.body_index(name).unwrap_or_else(|| panic!("body {name}"));
            let x = &ws.x_gb[bi];
            let pw = nums(&b["p"]);
            for i in 0..3 {
                worst_p = worst_p.max((x.translation.vector[i] - pw[i]).abs());
            }
            let rm = x.rotation.to_rotation_matrix();
            for (i, row) in b["r"].as_array().unwrap().iter().enumerate() {
                for (j, v) in nums(row).iter().enumerate() {
                    worst_r = worst_r.max((rm[(i, j)] - v).abs());
                }
            }
        }
        ws.marker_positions(&m, &mut marker_pos);
        for (name, want) in p["markers"].as_object().unwrap() {
            let mi = m.marker_index(name).unwrap_or_else(|| panic!("marker {name}"));
            let w = nums(want);
            for i in 0..3 {
                worst_m = worst_m.max((marker_pos[mi][i] - w[i]).abs());
            }
        }
    }
    eprintln!("das3 FK: worst body position {worst_p:.2e} m, rotation {worst_r:.2e}, marker {worst_m:.2e} m over {} poses", poses.len());
    assert!(worst_p < 1e-9 && worst_m < 1e-9 && worst_r < 1e-9);
}

#[test]
fn id_matches_opensim() {
    let s = sinew_io::id_setup::read(&data("setup_ID.xml")).unwrap();
    let loaded = sinew_pipeline::tools::load_id_setup(&s, &[], false).unwrap_or_else(|e| panic!("{e}"));
    let r = loaded.run().unwrap();
    let want = storage::read(&data("opensim46_ID_6Hz.sto")).unwrap();
    assert_eq!(r.labels, want.labels, "ID column labels/order");
    assert_eq!(r.times_s.len(), want.n_rows());
    let mut worst = (String::new(), 0.0f64, 0.0f64);
    for (c, l) in r.labels.iter().enumerate() {
        let mut err = 0.0f64;
        let mut peak = 0.0f64;
        for (row, w) in want.data.iter().enumerate() {
            err = err.max((r.tau[row][c] - w[c]).abs());
            peak = peak.max(w[c].abs());
        }
        eprintln!("  {l:24} max |error| {err:.3e} N·m (peak {peak:.3})");
        if err > worst.1 {
            worst = (l.clone(), err, peak);
        }
    }
    eprintln!("das3 ID: worst column {} {:.3e} N·m", worst.0, worst.1);
    assert!(worst.1 <= 1e-3, "ID column {} differs by {} N·m", worst.0, worst.1);
}

fn column_rms(times: &[f64], names: &[String], got: &[Vec<f64>], want: &StorageTable) -> (String, f64) {
    let mut worst = (String::new(), 0.0f64);
    let mut compared = 0;
    for (j, label) in want.labels.iter().enumerate() {
        let Some(i) = names.iter().position(|n| n == label) else { continue };
        compared += 1;
        let (mut s, mut n) = (0.0, 0usize);
        for (r, t) in want.time_s.iter().enumerate() {
            if let Some(f) = times.iter().position(|x| (x - t).abs() < 1e-6) {
                let d = got[f][i] - want.data[r][j];
                s += d * d;
                n += 1;
            }
        }
        assert!(n + 2 >= want.n_rows(), "frames did not line up for {label}");
        let rms = (s / n as f64).sqrt();
        if rms > worst.1 {
            worst = (label.clone(), rms);
        }
    }
    assert_eq!(compared, names.len(), "every Sinew actuator must be in OpenSim's output");
    worst
}

#[test]
fn so_matches_opensim() {
    let s = sinew_io::so_setup::read(&data("setup_SO.xml")).unwrap();
    let loaded = sinew_pipeline::tools::load_so_setup(&s, false, false).unwrap_or_else(|e| panic!("{e}"));
    let r = loaded.run().unwrap();
    let troubled: Vec<_> = r.troubled().collect();
    assert!(troubled.is_empty(), "frames with unmet demand: {troubled:?}");
    let act = storage::read(&data("opensim46_SO_activation.sto")).unwrap();
    let force = storage::read(&data("opensim46_SO_force.sto")).unwrap();
    let wa = column_rms(&r.times_s, &r.names, &r.activations, &act);
    let wf = column_rms(&r.times_s, &r.names, &r.forces, &force);
    eprintln!("das3 SO: worst activation RMS {:.3e} ({}), worst force RMS {:.3e} N ({}), {} frames", wa.1, wa.0, wf.1, wf.0, r.times_s.len());
    // Σ a² per frame against OpenSim's IPOPT run to 1e-8 (das3_refs.py):
    // Sinew's exact optimum must not cost more. This caught the fibre speed
    // on the four muscles that wrap over two objects: OpenSim takes it from
    // getLengtheningSpeed with the tangent points held; the exact path
    // derivative had put the costs 4.4e-4 apart.
    let mut worst_excess = f64::NEG_INFINITY;
    for (row, t) in act.time_s.iter().enumerate() {
        let f = r.times_s.iter().position(|x| (x - t).abs() < 1e-6).expect("frame");
        let ours: f64 = act.labels.iter().map(|l| r.names.iter().position(|n| n == l).unwrap()).map(|i| r.activations[f][i].powi(2)).sum();
        let theirs: f64 = act.data[row].iter().map(|v| v * v).sum();
        worst_excess = worst_excess.max((ours - theirs) / theirs);
    }
    eprintln!("das3 SO: largest relative excess of Sinew's cost over OpenSim's {worst_excess:.2e}");
    assert!(worst_excess < 1e-5, "Sinew's SO cost exceeds OpenSim's by {worst_excess:e}");
    assert!(wa.1 <= 0.025, "activation RMS {} in {}", wa.1, wa.0);
    assert!(wf.1 <= 2.5, "force RMS {} in {}", wf.1, wf.0);
}

/// `auto_reserves = 1.0` (`sinew so --auto-reserves 1`) builds the same 7
/// reserves as the bundled `models/das3_simplified_reserves.xml` (one per
/// independent coordinate, none on the two rhythm-driven ones), so SO gives
/// the same answer — the one checked against OpenSim above — to 1e-12.
#[test]
fn auto_reserves_equal_the_bundled_reserve_file() {
    let s = sinew_io::so_setup::read(&data("setup_SO.xml")).unwrap();
    let with_file = sinew_pipeline::tools::load_so_setup(&s, false, false).unwrap();
    let mut auto = sinew_pipeline::tools::load_so_setup(&s, false, false).unwrap();
    auto.options.extra_forces.clear();
    let r = sinew_so::actuators::reserve_actuators(&auto.model, auto.model.forces(), 1.0).unwrap();
    let names: Vec<&str> = r.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "reserve_plane_elv",
            "reserve_shoulder_elv",
            "reserve_axial_rot",
            "reserve_elbow_flexion",
            "reserve_pro_sup",
            "reserve_wrist_flex",
            "reserve_wrist_dev"
        ]
    );
    // A coordinate that already has a CoordinateActuator gets none.
    assert!(sinew_so::actuators::reserve_actuators(&auto.model, &with_file.options.extra_forces, 1.0).unwrap().is_empty());
    assert!(sinew_so::actuators::reserve_actuators(&auto.model, &[], 0.0).unwrap_err().to_string().contains("positive"));
    auto.options.extra_forces = r;
    let (a, b) = (with_file.run().unwrap(), auto.run().unwrap());
    assert_eq!(a.names, b.names);
    let worst = a.forces.iter().zip(&b.forces).flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs())).fold(0.0, f64::max);
    assert!(worst < 1e-12, "{worst}");
}
