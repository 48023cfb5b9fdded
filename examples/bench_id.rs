//! Inverse-dynamics speed benchmark.
//!
//! ```text
//! cargo run --release --example bench_id           # from the repository root
//! ```
//!
//! Measures
//!
//! 1. RNEA (`InverseDynamics::rnea`: second-order kinematics + Newton–Euler,
//!    gravity, no loads) and CRBA (`crba::mass_matrix`) per call on the
//!    23-coordinate gait2392 model (`tests/data/models/gait2392_so/…`) at
//!    1000 random states, and
//! 2. the ID stage on two trials, in frames per second:
//!    * gait10dof18musc walking (151 frames, measured GRF, 6 Hz low-pass;
//!      `tests/data/id/gait10dof18musc/setup_ID_refIK.xml`),
//!    * gait2392 walking (`tests/data/formats/subject01_walk1_Kinematics.sto`,
//!      1500 frames at 1 kHz, 6 Hz low-pass, time range = the trial's span,
//!      no external loads),
//!
//!    both "solve" (preprocessing + per-frame ID, files already in memory)
//!    and "total" (read model, coordinates and loads, solve, write the .sto).
//!
//! The OpenSim side is `tools/opensim_ref/bench_id_opensim.py`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::DMatrix;
use sinew_id::InverseDynamics;
use sinew_id::crba::mass_matrix;
use sinew_id::preprocess::PrepOptions;
use sinew_id::tool::{IdOptions, LoadedSetup};
use sinew_model::velocity::MotionWorkspace;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// Best of `reps` runs of `f`, seconds.
fn best<F: FnMut()>(reps: usize, mut f: F) -> f64 {
    let mut b = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        f();
        b = b.min(t.elapsed().as_secs_f64());
    }
    b
}

fn main() {
    // 1. RNEA / CRBA per call on gait2392.
    let model = sinew_io::osim::load(&repo("tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim")).unwrap();
    let nq = model.nq();
    let mut seed = 2392u64;
    let states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..1000)
        .map(|_| {
            let q = model
                .coordinates()
                .iter()
                .map(|c| {
                    let (lo, hi) = (c.range[0].max(-3.0), c.range[1].min(3.0));
                    lo + (hi - lo) * 0.5 * (lcg(&mut seed) + 1.0)
                })
                .collect();
            let qd = (0..nq).map(|_| 3.0 * lcg(&mut seed)).collect();
            let qdd = (0..nq).map(|_| 20.0 * lcg(&mut seed)).collect();
            (q, qd, qdd)
        })
        .collect();
    let mut id = InverseDynamics::new(&model);
    let mut tau = vec![0.0; nq];
    let mut sink = 0.0;
    let calls = 200usize;
    let t = best(5, || {
        for _ in 0..calls / 10 {
            for (q, qd, qdd) in &states {
                id.rnea(&model, q, qd, qdd, &mut tau).unwrap();
                sink += tau[0];
            }
        }
    });
    let n = (calls / 10 * states.len()) as f64;
    println!("RNEA gait2392 ({nq} coordinates): {:.0} ns/call", t / n * 1e9);
    let mut mw = MotionWorkspace::new(&model);
    let mut m = DMatrix::zeros(nq, nq);
    let t = best(5, || {
        for (q, _, _) in &states {
            mass_matrix(&model, &mut mw, q, &mut m).unwrap();
            sink += m[(0, 0)];
        }
    });
    println!("CRBA gait2392: {:.0} ns/call", t / states.len() as f64 * 1e9);

    // 2. ID stage.
    let out = std::env::temp_dir().join(format!("sinew_bench_id_{}.sto", std::process::id()));
    let gait_setup = repo("tests/data/id/gait10dof18musc/setup_ID_refIK.xml");
    let setup = sinew_io::id_setup::read(&gait_setup).unwrap();
    let loaded = sinew_pipeline::tools::load_id_setup(&setup, &[], false).unwrap();
    let frames = loaded.run().unwrap().times_s.len();
    let solve = best(20, || {
        sink += loaded.run().unwrap().tau[0][0];
    });
    let total = best(10, || {
        let s = sinew_io::id_setup::read(&gait_setup).unwrap();
        let l = sinew_pipeline::tools::load_id_setup(&s, &[], false).unwrap();
        let r = l.run().unwrap();
        sinew_io::storage::write(&out, &r.to_storage()).unwrap();
    });
    println!(
        "ID gait10dof18musc walk ({frames} frames, GRF, 6 Hz): solve {:.2} ms = {:.0} frames/s; total (read model+data, solve, write) {:.2} ms = {:.0} frames/s",
        solve * 1e3,
        frames as f64 / solve,
        total * 1e3,
        frames as f64 / total
    );

    let model_path = repo("tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim");
    let coords_path = repo("tests/data/formats/subject01_walk1_Kinematics.sto");
    let coords = sinew_io::storage::read(&coords_path).unwrap();
    // The trial's own span (with the default infinite range OpenSim would
    // also report the padded frames).
    let span = [coords.time_s[0], coords.time_s[coords.n_rows() - 1]];
    let options = IdOptions {
        prep: PrepOptions { lowpass_hz: Some(6.0), time_range_s: span, ..Default::default() },
        forces_to_exclude: vec!["Muscles".into()],
        ..Default::default()
    };
    let loaded = LoadedSetup { model: model.clone(), coordinates: coords, loads: None, options: options.clone() };
    let frames = loaded.run().unwrap().times_s.len();
    let solve = best(10, || {
        sink += loaded.run().unwrap().tau[0][0];
    });
    let total = best(5, || {
        let l = LoadedSetup {
            model: sinew_io::osim::load(&model_path).unwrap(),
            coordinates: sinew_io::storage::read(&coords_path).unwrap(),
            loads: None,
            options: options.clone(),
        };
        let r = l.run().unwrap();
        sinew_io::storage::write(&out, &r.to_storage()).unwrap();
    });
    println!(
        "ID gait2392 walk1 ({frames} frames, no GRF, 6 Hz): solve {:.2} ms = {:.0} frames/s; total (read model+data, solve, write) {:.2} ms = {:.0} frames/s",
        solve * 1e3,
        frames as f64 / solve,
        total * 1e3,
        frames as f64 / total
    );
    let _ = std::fs::remove_file(&out);
    if sink == 1.2345 {
        println!();
    }
}
