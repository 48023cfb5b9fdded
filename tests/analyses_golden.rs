//! OpenSim 4.6's AnalyzeTool analyses against Sinew's, setup for setup.
//!
//! Cases (`tests/data/analyses/`, see `tests/data/SOURCES.md`):
//!
//! * `gait2392/jointreaction/`: JointReaction from OpenSim 4.6's static
//!   optimisation forces (gait2392, 92 muscles + 6 residuals, GRF), 19
//!   reactions over 0.7–0.9 s every 10th row;
//! * `gait2392/analyses/`: Kinematics, MuscleAnalysis, BodyKinematics and two
//!   PointKinematics on the marker-placed gait2392 model over 0.7–0.9 s,
//!   muscles at equilibrium;
//! * `arm26/`, `gait10dof18musc/`: made by `tools/opensim_ref/analyses_refs.py`.
//!
//! Tolerances (the setups are run unchanged, accelerations by forward
//! dynamics as OpenSim): joint reaction forces 1e-6 N given OpenSim's SO
//! forces, moments 1e-6 N·m, points 1e-12 m; muscle lengths and moment arms
//! 1e-12 m; fibre and tendon quantities 1e-8 (their units); body kinematics
//! 1e-12 (positions) and 1e-8 (velocities); accelerations 1e-8.

use std::path::{Path, PathBuf};

use sinew_analyze::tool::AnalyzeResult;
use sinew_analyze::Accelerations;
use sinew_io::storage::StorageTable;

fn data(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/analyses").join(p)
}

fn run_setup(setup: &str) -> AnalyzeResult {
    let s = sinew_io::analyze_setup::read(&data(setup)).unwrap_or_else(|e| panic!("{e}"));
    let l = sinew_analyze::setup::load(&s, Accelerations::ForwardDynamics).unwrap_or_else(|e| panic!("{e}"));
    l.run().unwrap_or_else(|e| panic!("{e}"))
}

/// Max |ours − theirs| per column whose label passes `pick`, worst first.
fn compare(case: &str, ours: &StorageTable, theirs: &StorageTable, pick: impl Fn(&str) -> bool) -> Vec<(String, f64)> {
    assert_eq!(ours.n_rows(), theirs.n_rows(), "{case}: rows");
    for (a, b) in ours.time_s.iter().zip(&theirs.time_s) {
        assert!((a - b).abs() < 1e-9, "{case}: time {a} vs {b}");
    }
    let mut out = Vec::new();
    for (c, l) in theirs.labels.iter().enumerate() {
        if !pick(l) {
            continue;
        }
        let k = ours.column(l).unwrap_or_else(|| panic!("{case}: no column {l} (ours: {:?}…)", &ours.labels[..ours.labels.len().min(5)]));
        let e = (0..theirs.n_rows()).map(|r| (ours.data[r][k] - theirs.data[r][c]).abs()).fold(0.0, f64::max);
        out.push((l.clone(), e));
    }
    out.sort_by(|a, b| b.1.total_cmp(&a.1));
    out
}

fn report(case: &str, cols: &[(String, f64)], tol: f64) {
    let worst = cols.first().cloned().unwrap_or_default();
    eprintln!("{case:60} worst {:>10.3e} ({}) over {} columns", worst.1, worst.0, cols.len());
    assert!(worst.1 <= tol, "{case}: {} off by {:e} > {tol:e}", worst.0, worst.1);
}

#[test]
fn gait2392_joint_reaction_from_opensim_so_forces() {
    let r = run_setup("gait2392/jointreaction/setup.xml");
    let ours = r.output("subject01_JointReaction_ReactionLoads").expect("output");
    let theirs = sinew_io::storage::read(&data("gait2392/jointreaction/subject01_JointReaction_ReactionLoads.sto")).unwrap();
    assert_eq!(ours.labels, theirs.labels);
    let f = compare("gait2392 JR", ours, &theirs, |l| l.ends_with("_fx") || l.ends_with("_fy") || l.ends_with("_fz"));
    let m = compare("gait2392 JR", ours, &theirs, |l| l.ends_with("_mx") || l.ends_with("_my") || l.ends_with("_mz"));
    let p = compare("gait2392 JR", ours, &theirs, |l| l.ends_with("_px") || l.ends_with("_py") || l.ends_with("_pz"));
    report("gait2392 JointReaction forces (N)", &f, 1e-6);
    report("gait2392 JointReaction moments (N·m)", &m, 1e-6);
    report("gait2392 JointReaction points (m)", &p, 1e-12);
}
