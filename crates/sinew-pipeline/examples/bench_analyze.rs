//! Time the analyses of an AnalyzeTool setup in memory (files loaded once).
//!
//!     cargo run --release -p sinew-pipeline --example bench_analyze -- tests/data/analyses/gait2392/jointreaction/setup.xml [REPEATS]
//!
//! Prints the median time of `tool::run` (coordinate splines, muscle states,
//! forward dynamics and the analyses, as OpenSim's `tool.run()` minus its
//! file reading) and the frames per second.

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let setup = args.get(1).expect("usage: bench_analyze SETUP.xml [REPEATS]");
    let repeats: usize = args.get(2).map(|s| s.parse().expect("REPEATS")).unwrap_or(20);
    let s = sinew_io::analyze_setup::read(std::path::Path::new(setup)).unwrap_or_else(|e| panic!("{e}"));
    let t = Instant::now();
    let loaded = sinew_pipeline::analyze_setup::load(&s, sinew_analyze::Accelerations::ForwardDynamics).unwrap_or_else(|e| panic!("{e}"));
    let load_s = t.elapsed().as_secs_f64();
    let mut times = Vec::new();
    let mut frames = 0;
    for _ in 0..repeats {
        let t = Instant::now();
        let r = loaded.run().unwrap_or_else(|e| panic!("{e}"));
        times.push(t.elapsed().as_secs_f64());
        frames = r.frames;
    }
    times.sort_by(f64::total_cmp);
    let med = times[times.len() / 2];
    println!("{setup}: load {load_s:.4} s; run median {med:.5} s over {repeats} repeats ({frames} frames, {:.0} frames/s)", frames as f64 / med);
}
