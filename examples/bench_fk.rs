//! Forward-kinematics benchmark: all markers of gait2392, ns per frame.
//!
//! `cargo run --release --example bench_fk [MODEL.osim]`
//!
//! Cycles through 1000 random in-range coordinate vectors; reports the median
//! of 7 timed passes.

use std::time::Instant;

use nalgebra::Vector3;
use sinew_model::Workspace;

fn main() {
    let path = std::env::args().nth(1).unwrap_or_else(|| "tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim".into());
    let model = sinew_io::osim::load(std::path::Path::new(&path)).expect("model");
    let mut seed = 1u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64) / ((1u64 << 53) as f64)
    };
    let qs: Vec<Vec<f64>> = (0..1000).map(|_| model.coordinates().iter().map(|c| c.range[0] + (c.range[1] - c.range[0]) * rnd()).collect()).collect();
    let mut ws = Workspace::new(&model);
    let mut out: Vec<Vector3<f64>> = Vec::with_capacity(model.markers().len());
    let mut sink = 0.0;
    let mut times = Vec::new();
    let reps = 200;
    for _ in 0..7 {
        let t0 = Instant::now();
        for _ in 0..reps {
            for q in &qs {
                ws.forward_kinematics(&model, q).unwrap();
                ws.marker_positions(&model, &mut out);
                sink += out[0].x;
            }
        }
        times.push(t0.elapsed().as_secs_f64() * 1e9 / (reps * qs.len()) as f64);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "FK of {} bodies + {} markers ({}): median {:.0} ns/frame (min {:.0}, max {:.0}) = {:.2} M frames/s  [{}]",
        model.bodies().len() - 1,
        model.markers().len(),
        path,
        times[3],
        times[0],
        times[6],
        1e3 / times[3],
        sink.signum()
    );
}
