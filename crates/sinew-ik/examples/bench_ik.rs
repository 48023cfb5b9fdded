//! Single-thread IK benchmark on an OpenSim IK setup.
//!
//! ```text
//! cargo run --release -p sinew-ik --example bench_ik -- SETUP_IK.xml [REPEATS]
//! ```
//!
//! Loads the setup's model and marker file, builds the problem as `sinew ik`
//! does (marker and default/manual coordinate tasks; `from_file` tasks are
//! not supported here), then solves the whole time range `REPEATS` times
//! (default 20) with a fresh solver each time, so every repeat includes the
//! cold first frame. Prints frames/s of the solve loop (best and median
//! repeat) and the solution's error summary. Compare with
//! `tools/opensim_ref/bench_ik_opensim.py`, which times OpenSim 4.6's
//! `InverseKinematicsTool.run()` on the same setup.

use std::path::PathBuf;
use std::time::Instant;

use sinew_ik::{CoordinateTarget, CoordinateTask, IkOptions, IkProblem, MarkerTask};
use sinew_io::ik_setup::IkValueType;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let setup_path = PathBuf::from(args.next().ok_or("usage: bench_ik SETUP_IK.xml [REPEATS]")?);
    let repeats: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(20).max(1);
    let setup = sinew_io::ik_setup::read(&setup_path)?;
    let model = sinew_io::osim::load(setup.model_file.as_deref().ok_or("setup has no model_file")?)?;
    let markers = sinew_io::trc::read(setup.marker_file.as_deref().ok_or("setup has no marker_file")?)?;
    let marker_tasks: Vec<MarkerTask> =
        setup.tasks.marker_tasks.iter().map(|t| MarkerTask { name: t.name.clone(), apply: t.apply, weight: t.weight }).collect();
    let mut coordinate_tasks = Vec::new();
    for t in &setup.tasks.coordinate_tasks {
        let target = match t.value_type {
            IkValueType::DefaultValue => CoordinateTarget::DefaultValue,
            IkValueType::ManualValue => CoordinateTarget::Value(t.value),
            IkValueType::FromFile => {
                return Err("from_file coordinate tasks are not supported by this benchmark".into());
            }
        };
        coordinate_tasks.push(CoordinateTask { name: t.name.clone(), apply: t.apply, weight: t.weight, target });
    }
    let options = IkOptions { accuracy: setup.accuracy, constraint_weight: setup.constraint_weight, ..IkOptions::default() };
    let problem = IkProblem::new(&model, &markers.marker_names, &marker_tasks, &coordinate_tasks, options)?;
    let range = sinew_ik::frame_range(&markers.times_s, setup.time_range_s[0], setup.time_range_s[1])?;
    let n = range.1 - range.0 + 1;

    let mut times = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats {
        let t = Instant::now();
        let r = sinew_ik::solve_trial(&model, &problem, &markers.times_s, &markers.positions_m, range, false)?;
        times.push(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    let r = last.expect("at least one repeat");
    times.sort_by(f64::total_cmp);
    let best = times[0];
    let median = times[times.len() / 2];
    let iters: usize = r.reports.iter().map(|x| x.iterations).sum();
    let mean_rms = r.reports.iter().map(|x| x.rms_error_m).sum::<f64>() / n as f64;
    println!("{}: {n} frames, {} markers, {} unknowns, {repeats} repeats", setup_path.display(), problem.markers.len(), problem.n_vars());
    println!(
        "solve: best {:.3} ms ({:.0} frames/s), median {:.3} ms ({:.0} frames/s); {:.2} evaluations/frame",
        1e3 * best,
        n as f64 / best,
        1e3 * median,
        n as f64 / median,
        iters as f64 / n as f64
    );
    let mut its: Vec<usize> = r.reports.iter().map(|x| x.iterations).collect();
    its.sort_unstable();
    println!("evaluations per frame: first {}, min {}, median {}, max {}", r.reports[0].iterations, its[0], its[its.len() / 2], its[its.len() - 1]);
    println!(
        "mean marker RMS {:.3} mm; flagged frames {}; converged {}/{}",
        1e3 * mean_rms,
        r.flagged().count(),
        r.reports.iter().filter(|x| x.converged).count(),
        n
    );
    Ok(())
}
