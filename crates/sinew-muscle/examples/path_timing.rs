//! Rough timing of muscle-path evaluation: every muscle of a model at many
//! random in-range poses (forward kinematics, path update with wrapping,
//! moment arms about all coordinates).
//!
//! ```text
//! cargo run --release -p sinew-muscle --example path_timing -- \
//!     tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim [POSES]
//! ```

use std::time::Instant;

use sinew_model::Workspace;
use sinew_muscle::path::{MomentArmConvention, MusclePath, PathWorkspace};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let file = args.get(1).expect("usage: path_timing MODEL.osim [POSES]");
    let poses: usize = args.get(2).map(|s| s.parse().expect("POSES")).unwrap_or(2000);
    let model = sinew_io::osim::load(std::path::Path::new(file)).unwrap_or_else(|e| panic!("{e}"));
    let paths = MusclePath::all(&model).unwrap_or_else(|e| panic!("{e}"));
    let nq = model.nq();
    // Deterministic pseudo-random poses (xorshift), uniform in range.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let qs: Vec<Vec<f64>> = (0..poses)
        .map(|_| {
            let mut q: Vec<f64> = model
                .coordinates()
                .iter()
                .map(|c| {
                    let (lo, hi) = (c.range[0].max(-std::f64::consts::PI), c.range[1].min(std::f64::consts::PI));
                    lo + (hi - lo) * next()
                })
                .collect();
            model.apply_couplers(&mut q);
            q
        })
        .collect();
    let mut kin = Workspace::new(&model);
    let mut pw = PathWorkspace::new();
    let mut r = vec![0.0; nq];
    let mut checksum = 0.0;
    let t0 = Instant::now();
    for q in &qs {
        kin.forward_kinematics(&model, q).unwrap();
    }
    let t_fk = t0.elapsed().as_secs_f64() / poses as f64;
    let t0 = Instant::now();
    for q in &qs {
        kin.forward_kinematics(&model, q).unwrap();
        for p in &paths {
            checksum += p.update(&kin, &mut pw);
            p.moment_arms(&model, &kin, &pw, MomentArmConvention::OpenSim, &mut r);
            checksum += r[0];
        }
    }
    let t_all = t0.elapsed().as_secs_f64() / poses as f64;
    println!(
        "{}: {} paths, {} coordinates, {poses} poses: FK {:.2} µs/pose; FK + all lengths + all moment arms {:.1} µs/pose ({:.2} µs per path) [checksum {checksum:.6}]",
        model.name(),
        paths.len(),
        nq,
        t_fk * 1e6,
        t_all * 1e6,
        (t_all - t_fk) * 1e6 / paths.len() as f64
    );
}
