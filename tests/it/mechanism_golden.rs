//! The exoskeleton vs end-effector numbers of `sinew-rehab` against OpenSim
//! 4.6 (references by `tools/opensim_ref/mechanism_refs.py`, flexion/extension
//! on `models/das3_simplified.osim`, 6 Hz, 501 frames):
//!
//! * the aluminium links (mass, centre of mass, inertia) as computed from
//!   OpenSim's joint frames;
//! * the exoskeleton's joint torques = OpenSim's inverse dynamics with the
//!   links welded to the humerus and radius, then folded onto the
//!   independent coordinates;
//! * the end-effector: OpenSim's inverse dynamics with Sinew's hand force
//!   applied as an ExternalForce at the hand's centre of mass gives the
//!   torques the force leaves to the joints, which must equal Sinew's
//!   `τ̃ − Jᵀ F` (folded).
//!
//! Tolerance 1e-6 N·m: the OpenSim files print 8 decimals.

use std::path::PathBuf;

use sinew_id::preprocess::PrepOptions;
use sinew_io::storage::StorageTable;
use sinew_rehab::{MechanismOptions, compare};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn data(name: &str) -> PathBuf {
    root().join("tests/data/mechanism").join(name)
}

fn json_num(text: &str, key: &str, nth: usize) -> f64 {
    let mut rest = text;
    for _ in 0..=nth {
        let i = rest.find(&format!("\"{key}\"")).unwrap_or_else(|| panic!("no {key}"));
        rest = &rest[i + key.len() + 2..];
    }
    let v = rest.trim_start_matches([':', ' ']);
    let end = v.find([',', '}', '\n', ']']).unwrap();
    v[..end].trim().parse().unwrap()
}

/// OpenSim's columns folded like Sinew's: `[frame][independent coordinate]`.
fn folded(model: &sinew_model::Model, t: &StorageTable, q: &[Vec<f64>]) -> (Vec<String>, Vec<Vec<f64>>) {
    let coords: Vec<sinew_model::CoordIndex> = t.labels.iter().map(|l| model.coordinate_index(l.trim_end_matches("_moment")).unwrap()).collect();
    let (indep, tau) = sinew_rehab::fold::fold_generalised_forces(model, &coords, &t.data, q);
    (indep.iter().map(|&c| model.coordinates()[c].name.clone()).collect(), tau)
}

#[test]
fn mechanisms_match_opensim() {
    let model = sinew_io::osim::load(&root().join("models/das3_simplified.osim")).unwrap();
    let motion = sinew_io::storage::read(&root().join("motions/brunnstrom/flexion_extension.mot")).unwrap();
    let opts = MechanismOptions { prep: PrepOptions { lowpass_hz: Some(6.0), ..Default::default() }, ..Default::default() };
    let c = compare(&model, &motion, &opts).unwrap();

    // Links.
    let links = std::fs::read_to_string(data("links.json")).unwrap();
    for (k, l) in c.links.iter().enumerate() {
        let m = json_num(&links, "mass_kg", k);
        assert!((l.mass_kg - m).abs() < 1e-12, "{}: {} vs OpenSim frames {m}", l.body, l.mass_kg);
        let com: Vec<f64> = (0..3)
            .map(|a| {
                let i = links.match_indices("\"com_m\"").nth(k).unwrap().0;
                let tail = &links[i..];
                let inner = &tail[tail.find('[').unwrap() + 1..tail.find(']').unwrap()];
                inner.split(',').nth(a).unwrap().trim().parse::<f64>().unwrap()
            })
            .collect();
        for a in 0..3 {
            assert!((l.com_m[a] - com[a]).abs() < 1e-12, "{} com", l.body);
        }
        let i = json_num(&links, "inertia_kgm2", k);
        assert!((l.inertia_kgm2.x - i).abs() < 1e-15, "{}", l.body);
    }

    // Frames: the IDs' times equal the comparison's.
    let exo_ref = sinew_io::storage::read(&data("opensim46_ID_exo_links_6Hz.sto")).unwrap();
    let ee_ref = sinew_io::storage::read(&data("opensim46_ID_hand_force_6Hz.sto")).unwrap();
    for t in [&exo_ref, &ee_ref] {
        assert_eq!(t.time_s.len(), c.times_s.len());
        for (a, b) in t.time_s.iter().zip(&c.times_s) {
            assert!((a - b).abs() < 1e-7, "{a} vs {b}");
        }
    }
    let traj = sinew_id::preprocess::prepare(&model, &motion, &opts.prep).unwrap();
    let q: Vec<Vec<f64>> = traj
        .q
        .iter()
        .map(|r| {
            let mut r = r.clone();
            model.apply_couplers(&mut r);
            r
        })
        .collect();

    // Exoskeleton joint torques.
    let (names, exo) = folded(&model, &exo_ref, &q);
    assert_eq!(names, c.coordinates);
    let mut worst: f64 = 0.0;
    for (a, b) in exo.iter().zip(&c.exoskeleton_nm) {
        for (x, y) in a.iter().zip(b) {
            worst = worst.max((x - y).abs());
        }
    }
    println!("exoskeleton torques vs OpenSim with welded links: max |Δ| = {worst:.2e} N·m");
    assert!(worst < 1e-6, "{worst}");

    // End-effector: the hand force of the reference is today's.
    let hf = sinew_io::storage::read(&data("hand_force.mot")).unwrap();
    for (row, f) in hf.data.iter().zip(&c.hand_force_n) {
        for k in 0..3 {
            assert!((row[k] - f[k]).abs() <= 1e-9 * (1.0 + f[k].abs()), "hand force changed: {row:?} vs {f}");
        }
    }
    let (_, left) = folded(&model, &ee_ref, &q);
    let mut worst: f64 = 0.0;
    for (a, b) in left.iter().zip(&c.unsupplied_nm) {
        for (x, y) in a.iter().zip(b) {
            worst = worst.max((x - y).abs());
        }
    }
    println!("end-effector: torques left to the joints vs OpenSim with the hand force applied: max |Δ| = {worst:.2e} N·m");
    assert!(worst < 1e-6, "{worst}");
}
