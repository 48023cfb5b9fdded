//! Inverse dynamics against OpenSim 4.6 and against identities.
//!
//! References in `tests/data/id/` (see `tests/data/SOURCES.md`): the shared
//! OpenSim 4.6 runs of the gait10dof18musc and arm26 ID setups (6 Hz
//! low-pass, copied verbatim) and, made by `tools/opensim_ref/id_refs.py`,
//! the same setups unfiltered, a torso payload modelled as a welded body,
//! OpenSim's `GCVSpline`, `Storage::pad` + `lowpassIIR`, and
//! `InverseDynamicsSolver` / `calcM` at random states.
//!
//! Run with `--nocapture` to see the per-column error summaries.

use std::path::{Path, PathBuf};

use nalgebra::DMatrix;
use serde_json::Value;
use sinew_id::crba::{bias_forces, mass_matrix};
use sinew_id::payload::Payload;
use sinew_id::spline::NaturalSplineSet;
use sinew_id::tool::{self, IdResult};
use sinew_id::{InverseDynamics, filter};
use sinew_io::storage::{self, StorageTable};
use sinew_model::Model;
use sinew_model::velocity::MotionWorkspace;

fn data(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(p)
}

fn model(p: &str) -> Model {
    sinew_io::osim::load(&data(p)).unwrap()
}

fn json(p: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(data(p)).unwrap()).unwrap()
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// Per-column max |Sinew − OpenSim| after checking labels and times.
/// Returns (label, max abs error, column peak |value|).
fn compare(case: &str, ours: &IdResult, reference: &StorageTable) -> Vec<(String, f64, f64)> {
    assert_eq!(ours.labels, reference.labels, "{case}: column labels/order");
    assert_eq!(ours.times_s.len(), reference.n_rows(), "{case}: number of frames");
    for (a, b) in ours.times_s.iter().zip(&reference.time_s) {
        // OpenSim prints times with 8 decimals.
        assert!((a - b).abs() < 1e-8, "{case}: time {a} vs {b}");
    }
    let mut out = Vec::new();
    for (c, l) in ours.labels.iter().enumerate() {
        let mut err = 0.0f64;
        let mut peak = 0.0f64;
        for (r, row) in reference.data.iter().enumerate() {
            err = err.max((ours.tau[r][c] - row[c]).abs());
            peak = peak.max(row[c].abs());
        }
        out.push((l.clone(), err, peak));
    }
    eprintln!("{case}: max |error| per column (N·m or N) / column peak");
    for (l, e, p) in &out {
        eprintln!("  {l:28} {e:10.3e}   peak {p:9.3}   {:8.2e} of peak", e / p.max(1e-300));
    }
    out
}

fn run_setup(setup: &str, payloads: &[Payload]) -> IdResult {
    let s = sinew_io::id_setup::read(&data(setup)).unwrap();
    let loaded = sinew_pipeline::tools::load_id_setup(&s, payloads, false).unwrap();
    let r = loaded.run().unwrap();
    assert!(r.warnings.is_empty(), "{setup}: unexpected warnings {:?}", r.warnings);
    r
}

fn unfiltered(setup: &str, payloads: &[Payload]) -> IdResult {
    let s = sinew_io::id_setup::read(&data(setup)).unwrap();
    let mut loaded = sinew_pipeline::tools::load_id_setup(&s, payloads, false).unwrap();
    loaded.options.prep.lowpass_hz = None;
    loaded.run().unwrap()
}

/// Also checks 1e-6: Sinew reproduces OpenSim to its print precision
/// (8 decimals, i.e. ≤ 5e-9), so anything above 1e-6 is a real change.
fn assert_abs(case: &str, cols: &[(String, f64, f64)], tol: f64) {
    let tol = tol.min(1e-6);
    for (l, e, _) in cols {
        assert!(*e <= tol, "{case}: column {l}: max |error| {e:e} > {tol:e}");
    }
}

fn assert_rel_peak(case: &str, cols: &[(String, f64, f64)], frac: f64) {
    for (l, e, p) in cols {
        assert!(*e <= frac * p, "{case}: column {l}: max |error| {e:e} > {frac} × peak {p}");
    }
}

// --- Building blocks against OpenSim -------------------------------------

/// Interpolating natural splines vs OpenSim's `GCVSplineSet(…, 0)` (degree
/// 5 for coordinates, 3 for loads), inside and outside the data.
#[test]
fn natural_splines_match_opensim_gcvspline() {
    let v = json("id/gcvspline_ref.json");
    for case in v["cases"].as_array().unwrap() {
        let degree = case["degree"].as_u64().unwrap() as usize;
        let x = nums(&case["x"]);
        let y = nums(&case["y"]);
        let s = NaturalSplineSet::fit(degree.div_ceil(2), &x, &[&y]).unwrap();
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = [0.0f64; 3];
        for e in case["evals"].as_array().unwrap() {
            let t = e[0].as_f64().unwrap();
            let r = nums(&e[1]);
            for d in 0..3 {
                // Relative to the size of that derivative over the data.
                worst[d] = worst[d].max((s.eval(0, d, t) - r[d]).abs());
            }
        }
        let dmax: Vec<f64> = (0..3).map(|d| case["evals"].as_array().unwrap().iter().map(|e| e[1][d].as_f64().unwrap().abs()).fold(0.0, f64::max)).collect();
        eprintln!("degree {degree}, n = {}: max |Δ| value {:.2e}, d1 {:.2e}, d2 {:.2e}", x.len(), worst[0], worst[1], worst[2]);
        // GCVSPL stops at a smoothing parameter of 1e-15 relative to its
        // penalty, i.e. interpolation to ~1e-12 of the data scale.
        assert!(worst[0] <= 1e-9 * scale, "value {}", worst[0]);
        assert!(worst[1] <= 1e-9 * dmax[1], "d1 {}", worst[1]);
        assert!(worst[2] <= 1e-9 * dmax[2], "d2 {}", worst[2]);
    }
}

/// `Storage::pad(n/2)` + `lowpassIIR(6)` (with its resampling) vs OpenSim.
#[test]
fn pad_resample_lowpass_match_opensim() {
    let v = json("id/gait10dof18musc/opensim46_refIK_pad_lowpass.json");
    let table = storage::read(&data("id/gait10dof18musc/subject01_walk_IK_reference.mot")).unwrap();
    let n = table.n_rows();
    assert_eq!(v["n_rows_in"].as_u64().unwrap() as usize, n);
    let p = n / 2;
    let t = filter::pad(&table.time_s, p);
    assert_eq!(t.len(), v["n_rows_padded"].as_u64().unwrap() as usize);
    let cols: Vec<Vec<f64>> = (0..table.n_columns()).map(|c| filter::pad(&table.column_values(c), p)).collect();
    let dt = filter::min_time_step(&t);
    let (tn, dn, used) = filter::resample_quintic(&t, &cols, dt).unwrap();
    let ref_t = nums(&v["times"]);
    assert_eq!(tn.len(), ref_t.len(), "resampled rows");
    for (a, b) in tn.iter().zip(&ref_t) {
        assert!((a - b).abs() < 1e-12, "time {a} vs {b}");
    }
    let labels: Vec<&str> = v["labels"].as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect();
    let rows = v["data"].as_array().unwrap();
    let mut worst = 0.0f64;
    for (c, label) in table.labels.iter().enumerate() {
        let k = labels.iter().position(|l| l == label).unwrap();
        let y = filter::lowpass_iir(used, 6.0, &dn[c]).unwrap();
        for (r, row) in rows.iter().enumerate() {
            worst = worst.max((y[r] - row[k].as_f64().unwrap()).abs());
        }
    }
    eprintln!("pad + resample + low-pass: max |Δ| = {worst:e} (degrees / metres)");
    assert!(worst < 1e-9, "{worst}");
}

/// RNEA and CRBA vs OpenSim's `InverseDynamicsSolver` and `calcM` at random
/// states; the multibody tree order of the coordinates.
#[test]
fn rnea_and_mass_matrix_match_opensim() {
    let v = json("id/dynamics_ref.json");
    for m in v["models"].as_array().unwrap() {
        let path = m["model"].as_str().unwrap().trim_start_matches("tests/data/");
        let model = model(path);
        let order: Vec<String> = m["tree_order"].as_array().unwrap().iter().map(|s| s.as_str().unwrap().into()).collect();
        let ours: Vec<String> = tool::tree_order(&model).iter().map(|&c| model.coordinates()[c].name.clone()).collect();
        assert_eq!(ours, order, "{path}: multibody tree order");
        let idx: Vec<sinew_model::CoordIndex> = order.iter().map(|n| model.coordinate_index(n).unwrap()).collect();
        let mut id = InverseDynamics::new(&model);
        let mut mw = MotionWorkspace::new(&model);
        let nq = model.nq();
        let mut mass = DMatrix::zeros(nq, nq);
        let mut tau = vec![0.0; nq];
        let (mut et, mut em) = (0.0f64, 0.0f64);
        for s in m["samples"].as_array().unwrap() {
            let get = |key: &str| -> Vec<f64> { model.coordinates().iter().map(|c| s[key][&c.name].as_f64().unwrap()).collect() };
            let (q, qd, qdd) = (get("q"), get("qd"), get("qdd"));
            id.rnea(&model, &q, &qd, &qdd, &mut tau).unwrap();
            let rt = nums(&s["tau_tree_order"]);
            for (j, &c) in idx.iter().enumerate() {
                et = et.max((tau[c] - rt[j]).abs() / (1.0 + rt[j].abs()));
            }
            mass_matrix(&model, &mut mw, &q, &mut mass).unwrap();
            let rm = s["mass_matrix_tree_order"].as_array().unwrap();
            for (a, &ca) in idx.iter().enumerate() {
                for (b, &cb) in idx.iter().enumerate() {
                    let r = rm[a][b].as_f64().unwrap();
                    em = em.max((mass[(ca.0, cb.0)] - r).abs());
                }
            }
        }
        eprintln!("{path}: RNEA max rel |Δτ| = {et:.2e}, CRBA max |ΔM| = {em:.2e}");
        assert!(et < 1e-9, "{path}: RNEA {et}");
        assert!(em < 1e-10, "{path}: CRBA {em}");
    }
}

// --- Identities -----------------------------------------------------------

fn random_state(nq: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    // Small deterministic LCG; values in [-1, 1).
    let mut x = seed;
    let mut next = || {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let q = (0..nq).map(|_| next()).collect();
    let qd = (0..nq).map(|_| 3.0 * next()).collect();
    let qdd = (0..nq).map(|_| 10.0 * next()).collect();
    (q, qd, qdd)
}

/// Columns of `M` from RNEA (`τ(q, 0, eₖ)` with zero gravity) equal CRBA,
/// and RNEA with zero gravity and no loads equals `M q̈ + b(q, q̇)`, on the
/// 23-coordinate gait2392 model (spline-coupled knees).
#[test]
fn mass_matrix_and_bias_identities_gait2392() {
    let model = model("models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim");
    let nq = model.nq();
    let mut id = InverseDynamics::new(&model);
    id.gravity = nalgebra::Vector3::zeros();
    let mut mw = MotionWorkspace::new(&model);
    let mut m = DMatrix::zeros(nq, nq);
    for seed in [1u64, 2, 3] {
        let (q, qd, qdd) = random_state(nq, seed);
        mass_matrix(&model, &mut mw, &q, &mut m).unwrap();
        let zero = vec![0.0; nq];
        let mut col = vec![0.0; nq];
        let mut worst = 0.0f64;
        for k in 0..nq {
            let mut e = zero.clone();
            e[k] = 1.0;
            id.rnea(&model, &q, &zero, &e, &mut col).unwrap();
            for r in 0..nq {
                worst = worst.max((col[r] - m[(r, k)]).abs());
            }
        }
        assert!(worst < 1e-12, "M from RNEA columns vs CRBA: {worst:e}");
        assert!((m.clone() - m.transpose()).amax() < 1e-13);
        let mut bias = vec![0.0; nq];
        bias_forces(&model, &mut id, &q, &qd, &mut bias).unwrap();
        let mut tau = vec![0.0; nq];
        id.rnea(&model, &q, &qd, &qdd, &mut tau).unwrap();
        let mq = &m * nalgebra::DVector::from_vec(qdd.clone());
        let mut e2 = 0.0f64;
        for r in 0..nq {
            e2 = e2.max((tau[r] - (mq[r] + bias[r])).abs());
        }
        assert!(e2 < 1e-11, "RNEA vs M q̈ + b: {e2:e}");
        // M is positive definite.
        assert!(m.clone().cholesky().is_some());
    }
}

// --- Whole-tool accuracy vs OpenSim 4.6 -------------------------------------

#[test]
fn gait10dof18musc_unfiltered_matches_opensim() {
    let r = unfiltered("id/gait10dof18musc/setup_ID_refIK.xml", &[]);
    let reference = storage::read(&data("id/gait10dof18musc/opensim46_ID_refIK_unfiltered.sto")).unwrap();
    let cols = compare("gait10dof18musc, reference IK, unfiltered", &r, &reference);
    assert_abs("gait10dof18musc unfiltered", &cols, 1e-3);
}

#[test]
fn gait10dof18musc_6hz_matches_opensim() {
    let r = run_setup("id/gait10dof18musc/setup_ID_refIK.xml", &[]);
    let reference = storage::read(&data("id/gait10dof18musc/opensim46_ID_refIK_6Hz.sto")).unwrap();
    let cols = compare("gait10dof18musc, reference IK, 6 Hz", &r, &reference);
    assert_rel_peak("gait10dof18musc 6 Hz", &cols, 0.005);
    // In fact the filter is reproduced: hold it to OpenSim's print precision.
    assert_abs("gait10dof18musc 6 Hz", &cols, 1e-3);
}

/// The same with OpenSim 4.6's own IK output as input (ID/ of the shared runs).
#[test]
fn gait10dof18musc_6hz_from_opensim_ik_matches_opensim() {
    let s = sinew_io::id_setup::read(&data("id/gait10dof18musc/setup_ID_refIK.xml")).unwrap();
    let mut loaded = sinew_pipeline::tools::load_id_setup(&s, &[], false).unwrap();
    loaded.coordinates = storage::read(&data("id/gait10dof18musc/subject01_walk_IK_os46.mot")).unwrap();
    let r = loaded.run().unwrap();
    let reference = storage::read(&data("id/gait10dof18musc/opensim46_ID_os46IK_6Hz.sto")).unwrap();
    let cols = compare("gait10dof18musc, OpenSim 4.6 IK, 6 Hz", &r, &reference);
    assert_rel_peak("gait10dof18musc (4.6 IK) 6 Hz", &cols, 0.005);
    assert_abs("gait10dof18musc (4.6 IK) 6 Hz", &cols, 1e-3);
}

#[test]
fn arm26_matches_opensim() {
    for (setup, filtered_ref, unfiltered_ref) in [
        ("id/arm26/setup_ID.xml", "id/arm26/opensim46_ID_6Hz.sto", "id/arm26/opensim46_ID_unfiltered.sto"),
        ("id/arm26/setup_ID_coretest.xml", "id/arm26/opensim46_ID_coretest_6Hz.sto", "id/arm26/opensim46_ID_coretest_unfiltered.sto"),
    ] {
        let r = run_setup(setup, &[]);
        let cols = compare(&format!("{setup} 6 Hz"), &r, &storage::read(&data(filtered_ref)).unwrap());
        assert_abs(setup, &cols, 1e-3);
        let r = unfiltered(setup, &[]);
        let cols = compare(&format!("{setup} unfiltered"), &r, &storage::read(&data(unfiltered_ref)).unwrap());
        assert_abs(setup, &cols, 1e-3);
    }
}

/// A 20 kg torso payload (Sinew merges it into the torso) vs OpenSim with
/// the payload as a welded body; and the physics: with the measured
/// (unloaded) GRF the leg moments do not change at all.
#[test]
fn torso_payload_matches_opensim_welded_body() {
    let payload = Payload::parse("torso:20:-0.15,0.25,0:0.25,0.15,0.3").unwrap();
    for (tag, filtered) in [("unfiltered", false), ("6Hz", true)] {
        let r = if filtered {
            run_setup("id/gait10dof18musc/setup_ID_refIK.xml", std::slice::from_ref(&payload))
        } else {
            unfiltered("id/gait10dof18musc/setup_ID_refIK.xml", std::slice::from_ref(&payload))
        };
        let reference = storage::read(&data(&format!("id/gait10dof18musc/opensim46_ID_refIK_payload_{tag}.sto"))).unwrap();
        let cols = compare(&format!("gait10dof18musc + 20 kg torso payload, {tag}"), &r, &reference);
        assert_abs("payload", &cols, 1e-3);
        // Leg columns identical to the unloaded run; lumbar and pelvis change.
        let base = if filtered { run_setup("id/gait10dof18musc/setup_ID_refIK.xml", &[]) } else { unfiltered("id/gait10dof18musc/setup_ID_refIK.xml", &[]) };
        for (c, l) in r.labels.iter().enumerate() {
            let d = r.tau.iter().zip(&base.tau).map(|(a, b)| (a[c] - b[c]).abs()).fold(0.0, f64::max);
            if l.starts_with("hip") || l.starts_with("knee") || l.starts_with("ankle") {
                assert!(d < 1e-9, "{l} changed by {d}");
            } else {
                assert!(d > 1.0, "{l} should change with a 20 kg torso load (changed by {d})");
            }
        }
    }
}

/// The tutorial references (opensim-models Computed_Muscle_Control
/// OutputReference, made by an older OpenSim from the tutorial's IK) and
/// opensim-core's `std_arm26_InverseDynamics.sto` (testID).
#[test]
fn arm26_tutorial_and_core_test_references() {
    let s = sinew_io::id_setup::read(&data("id/arm26/setup_ID.xml")).unwrap();
    let mut loaded = sinew_pipeline::tools::load_id_setup(&s, &[], false).unwrap();
    loaded.coordinates = storage::read(&data("id/arm26/arm26_InverseKinematics.mot")).unwrap();
    let r = loaded.run().unwrap();
    let cols =
        compare("arm26 tutorial IK, 6 Hz vs tutorial FilteredResults", &r, &storage::read(&data("id/arm26/arm26_InverseDynamics_filtered.sto")).unwrap());
    assert_abs("arm26 tutorial filtered", &cols, 1e-3);
    loaded.options.prep.lowpass_hz = None;
    let r = loaded.run().unwrap();
    let cols = compare(
        "arm26 tutorial IK, unfiltered vs tutorial UnfilteredResults",
        &r,
        &storage::read(&data("id/arm26/arm26_InverseDynamics_unfiltered.sto")).unwrap(),
    );
    assert_abs("arm26 tutorial unfiltered", &cols, 1e-3);
    let r = run_setup("id/arm26/setup_ID_coretest.xml", &[]);
    let std_ref = storage::read(&data("id/arm26/std_arm26_InverseDynamics.sto")).unwrap();
    let cols = compare("arm26 core test, 6 Hz vs std_arm26_InverseDynamics.sto", &r, &std_ref);
    // The standard predates OpenSim 4.6 and 4.6 itself differs from it by up
    // to 1.4e-3 N·m (opensim-core's testID compares with a looser RMS
    // tolerance); Sinew's difference is OpenSim 4.6's, to 1e-7.
    let os46 = storage::read(&data("id/arm26/opensim46_ID_coretest_6Hz.sto")).unwrap();
    for (c, (_, e, _)) in cols.iter().enumerate() {
        let e46 = std_ref.data.iter().zip(&os46.data).map(|(a, b)| (a[c] - b[c]).abs()).fold(0.0, f64::max);
        assert!((e - e46).abs() < 1e-7, "column {c}: Sinew {e:e} vs OpenSim 4.6 {e46:e} from the standard");
        assert!(*e < 2e-3);
    }
}

// --- Command line ------------------------------------------------------------

fn tmp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_id_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sinew(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap()
}

/// `sinew id --setup`, `sinew id` with flags and `sinew run-tool` write what
/// OpenSim 4.6 wrote.
#[test]
fn cli_matches_opensim() {
    let dir = tmp_dir("cli");
    let reference = storage::read(&data("id/gait10dof18musc/opensim46_ID_refIK_6Hz.sto")).unwrap();
    let check = |path: &Path| {
        let t = storage::read(path).unwrap();
        assert_eq!(t.labels, reference.labels);
        assert_eq!(t.name, "Inverse Dynamics Generalized Forces");
        assert_eq!(t.n_rows(), reference.n_rows());
        let e = t.data.iter().zip(&reference.data).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max);
        assert!(e < 1e-6, "{}: {e}", path.display());
    };
    let out = dir.join("setup.sto");
    let setup = data("id/gait10dof18musc/setup_ID_refIK.xml");
    let o = sinew(&["id", "--setup", setup.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check(&out);

    let out = dir.join("flags.sto");
    let g = data("id/gait10dof18musc");
    let o = sinew(&[
        "id",
        "--model",
        data("models/gait10dof18musc/subject01.osim").to_str().unwrap(),
        "--coordinates",
        g.join("subject01_walk_IK_reference.mot").to_str().unwrap(),
        "--external-loads",
        g.join("subject01_walk_grf.xml").to_str().unwrap(),
        "--lowpass-hz",
        "6",
        "--time",
        "0",
        "2.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check(&out);

    // run-tool writes to the setup's results directory: run a copy of the
    // arm26 setup whose paths point back into tests/data.
    let arm = data("id/arm26");
    let text = std::fs::read_to_string(arm.join("setup_ID.xml")).unwrap();
    let text = text
        .replace("../../models/arm26/arm26.osim", data("models/arm26/arm26.osim").to_str().unwrap())
        .replace("arm26_InverseKinematics_os46.mot", arm.join("arm26_InverseKinematics_os46.mot").to_str().unwrap());
    let setup = dir.join("arm26_setup.xml");
    std::fs::write(&setup, text).unwrap();
    let o = sinew(&["run-tool", setup.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = storage::read(&dir.join("results/arm26_InverseDynamics.sto")).unwrap();
    let r = storage::read(&arm.join("opensim46_ID_6Hz.sto")).unwrap();
    let e = t.data.iter().zip(&r.data).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max);
    assert!(e < 1e-6, "run-tool arm26: {e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad input is a clear error naming the file and the problem, not a panic.
#[test]
fn cli_bad_input_is_a_clear_error() {
    let dir = tmp_dir("bad");
    let g = data("id/gait10dof18musc");
    let model = data("models/gait10dof18musc/subject01.osim");
    // An ExternalLoads file whose identifier matches no columns.
    let xml = std::fs::read_to_string(g.join("subject01_walk_grf.xml"))
        .unwrap()
        .replace("<force_identifier>ground_force_v</force_identifier>", "<force_identifier>nonexistent_v</force_identifier>");
    let el = dir.join("grf.xml");
    std::fs::write(&el, xml).unwrap();
    std::fs::copy(g.join("subject01_walk_grf.mot"), dir.join("subject01_walk_grf.mot")).unwrap();
    let out = dir.join("x.sto");
    let o = sinew(&[
        "id",
        "--model",
        model.to_str().unwrap(),
        "--coordinates",
        g.join("subject01_walk_IK_reference.mot").to_str().unwrap(),
        "--external-loads",
        el.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("nonexistent_v") && err.contains("matches 0 columns") && err.contains("grf.xml"), "{err}");
    // Coordinates with no column of the model.
    let o =
        sinew(&["id", "--model", model.to_str().unwrap(), "--coordinates", g.join("subject01_walk_grf.mot").to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("no column named after a coordinate"), "{err}");
    // A payload on a body the model does not have.
    let o = sinew(&[
        "id",
        "--model",
        model.to_str().unwrap(),
        "--coordinates",
        g.join("subject01_walk_IK_reference.mot").to_str().unwrap(),
        "--payload",
        "backpack:10:0,0,0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("body 'backpack' is not in model"), "{err}");
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The loaded-GRF estimate adds exactly the payload's `m (a − g)` to the
/// ground reactions, so the pelvis residual *forces* (the translational
/// columns, net force balance) are those of the unloaded run, while the leg
/// moments grow.
#[test]
fn loaded_grf_estimate_balances_the_payload_force() {
    let payload = Payload::parse("torso:20:-0.15,0.25,0:0.25,0.15,0.3").unwrap();
    let base = run_setup("id/gait10dof18musc/setup_ID_refIK.xml", &[]);
    let s = sinew_io::id_setup::read(&data("id/gait10dof18musc/setup_ID_refIK.xml")).unwrap();
    let mut loaded = sinew_pipeline::tools::load_id_setup(&s, std::slice::from_ref(&payload), false).unwrap();
    loaded.options.loaded_grf_estimate = Some(sinew_id::payload::LoadedGrfEstimate::new(&loaded.model, &[payload]).unwrap());
    let est = loaded.run().unwrap();
    for l in ["pelvis_tx_force", "pelvis_ty_force"] {
        let c = est.column(l).unwrap();
        let d = est.tau.iter().zip(&base.tau).map(|(a, b)| (a[c] - b[c]).abs()).fold(0.0, f64::max);
        assert!(d < 1e-9, "{l}: {d}");
    }
    let c = est.column("ankle_angle_r_moment").unwrap();
    let peak = |r: &IdResult| r.tau.iter().map(|row| row[c].abs()).fold(0.0, f64::max);
    let ratio = peak(&est) / peak(&base);
    // A 20 kg load on a 72 kg subject: the stance ankle moment grows by
    // roughly the load fraction.
    assert!(ratio > 1.15 && ratio < 1.45, "ankle peak ratio {ratio}");
}

/// `sinew id-study` writes the side-by-side curves, the peaks table and
/// the plots; the measured-GRF condition leaves the leg curves unchanged.
#[test]
fn cli_id_study_writes_curves_peaks_and_plots() {
    let dir = tmp_dir("study");
    let setup = data("id/gait10dof18musc/setup_ID_refIK.xml");
    let o = sinew(&[
        "id-study",
        "--setup",
        setup.to_str().unwrap(),
        "--payload",
        "torso:20:-0.15,0.25,0",
        "--gait-cycle",
        "right",
        "--out-dir",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in
        ["curves.csv", "peaks.csv", "torques.svg", "torques.png", "notes.txt", "unloaded_ID.sto", "loaded_measured_grf_ID.sto", "loaded_estimated_grf_ID.sto"]
    {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("curves.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header[0], "gait_cycle_percent");
    assert_eq!(csv.lines().count(), 102);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (a, b) = (col("knee_angle_r_moment [unloaded]"), col("knee_angle_r_moment [loaded (measured GRF)]"));
    for line in csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert!((v[a] - v[b]).abs() < 1e-9);
    }
    let notes = std::fs::read_to_string(dir.join("notes.txt")).unwrap();
    assert!(notes.contains("ONLY the joints between the payload and the pelvis") && notes.contains("ESTIMATE"));
    assert!(std::fs::read(dir.join("torques.png")).unwrap().starts_with(b"\x89PNG"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A passive CoordinateLimitForce (the ankle spring–damper of the SO spring
/// case, up to 218 N·m) stays on in OpenSim's ID: the generalised forces are
/// what the actuators must add to it. Also with the spring excluded by name.
#[test]
fn coordinate_limit_force_is_applied_as_opensim_does() {
    let r = run_setup("id/spring/setup_ID.xml", &[]);
    assert!(r.notes.iter().any(|n| n.contains("AnkleLimitSpringDamper")), "{:?}", r.notes);
    let reference = storage::read(&data("id/spring/opensim46_ID_6Hz.sto")).unwrap();
    let cols = compare("ankle spring model, 6 Hz", &r, &reference);
    // This input has 2537 unevenly spaced rows printed to 8 decimals (deg),
    // which OpenSim resamples before filtering; Sinew's and OpenSim's
    // resampled splines then differ by ~1e-5 of a column's peak in every
    // column — largest on the pelvis, which the spring does not act on —
    // so hold the columns to 1e-5 of peak, and the spring's own column to
    // 2e-6 N·m (of ~218 N·m the spring adds there).
    assert_rel_peak("ankle spring 6 Hz", &cols, 1e-5);
    let ankle = cols.iter().find(|c| c.0 == "ankle_angle_r_moment").unwrap();
    assert!(ankle.1 < 2e-6, "{ankle:?}");
    let r = unfiltered("id/spring/setup_ID.xml", &[]);
    let cols = compare("ankle spring model, unfiltered", &r, &storage::read(&data("id/spring/opensim46_ID_unfiltered.sto")).unwrap());
    assert_rel_peak("ankle spring unfiltered", &cols, 1e-6);
    let ankle = cols.iter().find(|c| c.0 == "ankle_angle_r_moment").unwrap();
    assert!(ankle.1 < 1e-6, "{ankle:?}");
    let s = sinew_io::id_setup::read(&data("id/spring/setup_ID.xml")).unwrap();
    let mut loaded = sinew_pipeline::tools::load_id_setup(&s, &[], false).unwrap();
    loaded.options.prep.lowpass_hz = None;
    loaded.options.forces_to_exclude.push("AnkleLimitSpringDamper".into());
    let r = loaded.run().unwrap();
    let cols = compare("ankle spring excluded, unfiltered", &r, &storage::read(&data("id/spring/opensim46_ID_unfiltered_spring_excluded.sto")).unwrap());
    assert_rel_peak("ankle spring excluded", &cols, 1e-6);
}

/// Joints whose OpenSim generalised speeds are angular velocities
/// (ScapulothoracicJoint, BallJoint, FreeJoint). Sinew reports generalised
/// forces conjugate to those speeds, as OpenSim does, and:
///
/// * at rest (the shared static ThoracoscapularShoulderModel case, verbatim)
///   it matches OpenSim's InverseDynamicsTool;
/// * while such joints move, OpenSim's tool takes the coordinates' rates as
///   the angular velocity (`u = q̇`), which is not the motion in the file.
///   Sinew's default is the motion the coordinates describe, checked against
///   OpenSim's own InverseDynamicsSolver given consistent speeds
///   `u = N⁻¹ q̇` (all-joint-types model, exact sinusoids); with
///   `opensim_ball_joint_rates` Sinew reproduces the tool (thoracoscapular
///   movement unfiltered and 6 Hz, all-joint-types movement), and the two
///   differ by several per cent of the columns' peaks.
#[test]
fn angular_velocity_speeds_match_opensim() {
    let thor = model("models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim");
    let run = |m: &Model, coords: &str, lowpass_hz: Option<f64>, t: [f64; 2], opensim_rates: bool| {
        let table = storage::read(&data(coords)).unwrap();
        let opts = tool::IdOptions {
            prep: sinew_id::preprocess::PrepOptions { lowpass_hz, time_range_s: t, ..Default::default() },
            forces_to_exclude: vec!["Muscles".into()],
            opensim_ball_joint_rates: opensim_rates,
            ..Default::default()
        };
        let r = tool::run(m, &table, None, &opts).unwrap();
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
        assert!(r.notes.iter().any(|n| n.contains("OpenSim's generalised speeds")), "{:?}", r.notes);
        r
    };
    for rates in [false, true] {
        let r = run(&thor, "id/ball_joints/ThorascapularShoulderModel_static.mot", None, [0.01, 0.06], rates);
        let cols = compare(
            "thoracoscapular, static (shared OpenSim 4.6 run)",
            &r,
            &storage::read(&data("id/ball_joints/ThorascapularShoulderModel_ID_output.sto")).unwrap(),
        );
        assert_abs("thoracoscapular static", &cols, 1e-6);
    }
    for (coords, lp, t, reference, m) in [
        ("ik/thoracoscapular/truth.mot", None, [0.0, 1.0], "id/ball_joints/opensim46_ID_thoracoscapular_unfiltered.sto", &thor),
        ("ik/thoracoscapular/truth.mot", Some(6.0), [0.0, 1.0], "id/ball_joints/opensim46_ID_thoracoscapular_6Hz.sto", &thor),
        (
            "id/ball_joints/all_joint_types_movement.mot",
            None,
            [0.0, 2.0],
            "id/ball_joints/opensim46_ID_all_joint_types_unfiltered.sto",
            &model("joints/all_joint_types.osim"),
        ),
    ] {
        let reference = storage::read(&data(reference)).unwrap();
        let cols = compare(&format!("{coords}, OpenSim's rates"), &run(m, coords, lp, t, true), &reference);
        assert_abs(coords, &cols, 1e-6);
        let cols = compare(&format!("{coords}, consistent rates (default)"), &run(m, coords, lp, t, false), &reference);
        let worst = cols.iter().map(|(_, e, p)| e / p.max(1e-9)).fold(0.0, f64::max);
        eprintln!("{coords}: default vs OpenSim's tool: largest difference {:.1} % of a column's peak", 100.0 * worst);
        assert!(worst > 0.01, "{coords}: the tool's convention should matter here ({worst})");
    }
    // Consistent speeds against OpenSim's solver, from the exact sinusoids.
    let all = model("joints/all_joint_types.osim");
    let refs = json("id/ball_joints/opensim46_consistent_speeds_all_joint_types.json");
    let amps = nums(&refs["amplitudes"]);
    let w = refs["omega"].as_f64().unwrap();
    let joints = tool::angular_velocity_joints(&all);
    assert_eq!(joints.len(), 2, "BallJoint and FreeJoint");
    let mut id = InverseDynamics::new(&all);
    let mut tau = vec![0.0; all.nq()];
    let mut worst: f64 = 0.0;
    for fr in refs["frames"].as_array().unwrap() {
        let t = fr["time"].as_f64().unwrap();
        let ph = |i: usize| w * t + 0.9 * i as f64;
        let q: Vec<f64> = all.coordinates().iter().enumerate().map(|(i, c)| c.default_value + amps[i] * ph(i).sin()).collect();
        let qd: Vec<f64> = (0..all.nq()).map(|i| amps[i] * w * ph(i).cos()).collect();
        let qdd: Vec<f64> = (0..all.nq()).map(|i| -amps[i] * w * w * ph(i).sin()).collect();
        id.set_state(&all, &q, &qd, &qdd).unwrap();
        id.clear_loads();
        id.solve(&all, &mut tau);
        assert!(tool::to_opensim_speeds(&joints, &q, &mut tau));
        for (i, c) in all.coordinates().iter().enumerate() {
            let want = fr["tau"][c.name.as_str()].as_f64().unwrap();
            worst = worst.max((tau[i] - want).abs());
        }
    }
    eprintln!("all joint types, consistent speeds vs OpenSim's InverseDynamicsSolver: max |Δ| = {worst:.2e}");
    // The reference's u̇ is a central difference (h = 1e-5 s) of u(t):
    // truncation ~h²·u‴ ≈ 3e-9 rad/s² times inertias of order 10 kg·m².
    assert!(worst < 1e-7, "{worst}");
}

/// `joints_to_report_body_forces`: OpenSim's equivalent body forces at five
/// joints of the gait10dof18musc walk (pin-like, the planar custom pelvis
/// joint, the lumbar joint), 6 Hz, vs OpenSim 4.6's
/// `body_forces_at_joints.sto` (`tests/data/id/body_forces/`).
#[test]
fn body_forces_at_joints_match_opensim() {
    let r = run_setup("id/body_forces/setup_ID.xml", &[]);
    let ours = r.body_forces_storage().expect("joints were asked for");
    let theirs = storage::read(&data("id/body_forces/opensim46_body_forces_at_joints.sto")).unwrap();
    assert_eq!(ours.labels, theirs.labels);
    assert_eq!(ours.n_rows(), theirs.n_rows());
    let mut worst: f64 = 0.0;
    for (a, b) in ours.data.iter().zip(&theirs.data) {
        for (x, y) in a.iter().zip(b) {
            worst = worst.max((x - y).abs());
        }
    }
    eprintln!("equivalent body forces at 5 joints vs OpenSim: max |Δ| = {worst:.2e} (N, N·m)");
    assert!(worst < 1e-6, "{worst}");
    // A joint that is not in the model is an error naming it and the joints.
    let s = sinew_io::id_setup::read(&data("id/body_forces/setup_ID.xml")).unwrap();
    let mut loaded = sinew_pipeline::tools::load_id_setup(&s, &[], false).unwrap();
    loaded.options.joints_to_report_body_forces = vec!["knee".into()];
    let e = loaded.run().unwrap_err().to_string();
    assert!(e.contains("no joint 'knee'") && e.contains("knee_r"), "{e}");
}

/// The same on every joint type (pin, slider, universal, gimbal, ball, free,
/// planar, custom) of the all-joint-types model while it moves; with
/// OpenSim's rate convention for the ball and free joints, as its tool runs.
#[test]
fn body_forces_every_joint_type_match_opensim() {
    let s = sinew_io::id_setup::read(&data("id/body_forces/setup_ID_all_joint_types.xml")).unwrap();
    let mut loaded = sinew_pipeline::tools::load_id_setup(&s, &[], false).unwrap();
    loaded.options.opensim_ball_joint_rates = true;
    let r = loaded.run().unwrap();
    let ours = r.body_forces_storage().unwrap();
    let theirs = storage::read(&data("id/body_forces/opensim46_all_joint_types_body_forces.sto")).unwrap();
    assert_eq!(ours.labels, theirs.labels);
    let mut worst = (0.0f64, String::new());
    for (a, b) in ours.data.iter().zip(&theirs.data) {
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            if (x - y).abs() > worst.0 {
                worst = ((x - y).abs(), ours.labels[k].clone());
            }
        }
    }
    eprintln!("equivalent body forces, all joint types vs OpenSim: max |Δ| = {:.2e} ({})", worst.0, worst.1);
    assert!(worst.0 < 1e-6, "{worst:?}");
}

/// Frames split over worker threads give the same result, bit for bit, as
/// one thread: the 1500-frame gait2392 walk (above the size at which ID
/// starts workers), with body forces at two joints and a payload's
/// loaded-GRF estimate so that every per-frame output is split.
#[test]
fn frames_on_several_threads_equal_one_thread_bit_for_bit() {
    let model = model("models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim");
    let coordinates = storage::read(&data("so/gait2392/subject01_walk1_Kinematics.sto")).unwrap();
    let spec = sinew_io::external_loads::read(&data("so/gait2392/foot_floor_loads.xml")).unwrap();
    let table = sinew_io::external_loads::read_data(&spec, &data("so/gait2392")).unwrap();
    let loads = sinew_id::external_loads::ExternalLoads::new(&model, &spec, &table).unwrap();
    let payload = Payload::parse("torso:5:0,0.2,0").unwrap();
    let options = tool::IdOptions {
        prep: sinew_id::preprocess::PrepOptions { lowpass_hz: Some(6.0), ..Default::default() },
        forces_to_exclude: vec!["Muscles".into()],
        joints_to_report_body_forces: vec!["hip_r".into(), "knee_l".into()],
        loaded_grf_estimate: Some(sinew_id::payload::LoadedGrfEstimate::new(&model, &[payload]).unwrap()),
        ..Default::default()
    };
    let mut loaded = tool::LoadedSetup { model, coordinates, loads: Some(loads), options };
    let runs: Vec<IdResult> = [Some(1), Some(2), Some(3)]
        .into_iter()
        .map(|t| {
            loaded.options.threads = t;
            loaded.run().unwrap()
        })
        .collect();
    assert!(runs[0].times_s.len() >= tool::PARALLEL_MIN_FRAMES, "{} frames", runs[0].times_s.len());
    assert!(!runs[0].body_forces.is_empty() && !runs[0].loaded_external.is_empty());
    for r in &runs[1..] {
        assert_eq!(r, &runs[0]);
    }
}
