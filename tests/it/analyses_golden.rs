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

use sinew_analyze::Accelerations;
use sinew_analyze::tool::AnalyzeResult;
use sinew_io::storage::StorageTable;

fn data(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/analyses").join(p)
}

fn run_setup(setup: &str) -> AnalyzeResult {
    let s = sinew_io::analyze_setup::read(&data(setup)).unwrap_or_else(|e| panic!("{e}"));
    let l = sinew_pipeline::analyze_setup::load(&s, Accelerations::ForwardDynamics).unwrap_or_else(|e| panic!("{e}"));
    l.run().unwrap_or_else(|e| panic!("{e}"))
}

/// Max |ours − theirs| per column whose label passes `pick`, worst first,
/// with the column's peak |value|.
fn compare_peak(case: &str, ours: &StorageTable, theirs: &StorageTable, pick: impl Fn(&str) -> bool) -> Vec<(String, f64, f64)> {
    let mut out = Vec::new();
    for (l, e) in compare(case, ours, theirs, &pick) {
        let c = theirs.column(&l).unwrap();
        let peak = theirs.data.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
        out.push((l, e, peak));
    }
    out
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

fn reference(dir: &str, name: &str) -> StorageTable {
    sinew_io::storage::read(&data(&format!("{dir}/{name}.sto"))).unwrap_or_else(|e| panic!("{e}"))
}

/// A tolerance: `|error| ≤ max(abs, rel · peak)` with the column's peak |value|.
#[derive(Clone, Copy, Debug)]
struct Tol {
    abs: f64,
    rel: f64,
}

#[allow(non_snake_case)]
fn Abs(abs: f64) -> Tol {
    Tol { abs, rel: 0.0 }
}

/// Relative to the column's peak (at least `rel` absolute).
#[allow(non_snake_case)]
fn RelPeak(rel: f64) -> Tol {
    Tol { abs: rel, rel }
}

/// Every output of a run against OpenSim's file of the same name, with a
/// tolerance per output name.
fn check_outputs(case: &str, r: &AnalyzeResult, dir: &str, tol: impl Fn(&str) -> Tol) {
    for o in &r.outputs {
        let theirs = reference(dir, &o.name);
        assert_eq!(o.table.labels, theirs.labels, "{case} {}: labels", o.name);
        assert_eq!(o.table.in_degrees, theirs.in_degrees, "{case} {}: inDegrees", o.name);
        let cols = compare_peak(case, &o.table, &theirs, |_| true);
        let t = tol(&o.name);
        let (mut worst, mut what) = (0.0f64, String::new());
        for (l, e, peak) in &cols {
            let rel = e / t.abs.max(t.rel * peak);
            if rel > worst {
                worst = rel;
                what = format!("{l}: {e:.3e} (peak {peak:.3e})");
            }
        }
        eprintln!("{case:10} {:58} {t:?}: worst {what}", o.name);
        assert!(worst <= 1.0, "{case} {}: {what} beyond {t:?}", o.name);
    }
}

/// The brief's tolerances by output: path lengths and moment arms 1e-12 m,
/// fibre and tendon quantities 1e-8, positions 1e-12, velocities 1e-8;
/// accelerations (forward dynamics, up to 4e5 deg/s² for the light toes)
/// 1e-11 of the column's peak. Fibre and tendon powers reach 2.5e5 W where
/// a fibre is clamped at its minimum length (arm26 at 0.6917 s): 1e-8 W or
/// 1e-13 of the peak, their rounding.
fn tolerance(name: &str) -> Tol {
    let what = name.split_once("MuscleAnalysis_").map(|(_, w)| w);
    match what {
        Some(w) if w == "Length" || w.starts_with("MomentArm_") => Abs(1e-12),
        Some(w) if w.contains("Power") => Tol { abs: 1e-8, rel: 1e-13 },
        Some(w) if w.starts_with("Moment_") || w.contains("Force") => Abs(1e-8),
        Some(_) => Abs(1e-8),
        None if name.ends_with("_pos_global") || name.ends_with("_pos") || name.ends_with("Kinematics_q") => Abs(1e-12),
        None if name.contains("_acc") || name.ends_with("_dudt") => RelPeak(1e-11),
        None => Abs(1e-8),
    }
}

#[test]
fn gait2392_analyses_match_opensim() {
    let r = run_setup("gait2392/analyses/setup.xml");
    let names: Vec<&str> = r.outputs.iter().map(|o| o.name.as_str()).collect();
    for want in std::fs::read_dir(data("gait2392/analyses/opensim-4.6")).unwrap() {
        let f = want.unwrap().file_name().to_string_lossy().trim_end_matches(".sto").to_string();
        assert!(names.contains(&f.as_str()), "OpenSim wrote {f}, Sinew did not (Sinew: {names:?})");
    }
    check_outputs("gait2392", &r, "gait2392/analyses/opensim-4.6", tolerance);
}

/// ForceReporter and JointReaction (no forces file: the passive elements'
/// loads, forward-dynamics accelerations) on the chain with every passive
/// force element (`tests/data/force_elements/`).
#[test]
fn force_elements_reporter_and_reactions_match_opensim() {
    let setup = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/force_elements/all_elements_Setup_Analyze.xml");
    let s = sinew_io::analyze_setup::read(&setup).unwrap();
    let r = sinew_pipeline::analyze_setup::load(&s, Accelerations::ForwardDynamics).unwrap().run().unwrap_or_else(|e| panic!("{e}"));
    let dir = "../force_elements";
    check_outputs("elements", &r, dir, |n| if n.contains("Reaction") { RelPeak(1e-10) } else { RelPeak(1e-11) });
}

/// arm26 (`tools/opensim_ref/analyses_refs.py`): 6 Hz filter, every analysis,
/// JointReaction from OpenSim's SO forces (every 2nd row) and from the
/// muscles' own states; one muscle's equilibrium fails at 0.6917 s in both.
#[test]
fn arm26_analyses_match_opensim() {
    let r = run_setup("arm26/setup.xml");
    let names: Vec<&str> = r.outputs.iter().map(|o| o.name.as_str()).collect();
    for want in std::fs::read_dir(data("arm26/opensim-4.6")).unwrap() {
        let f = want.unwrap().file_name().to_string_lossy().to_string();
        if let Some(f) = f.strip_suffix(".sto") {
            assert!(names.contains(&f), "OpenSim wrote {f}, Sinew did not (Sinew: {names:?})");
        }
    }
    for n in &r.notes {
        eprintln!("note: {n}");
    }
    check_outputs("arm26", &r, "arm26/opensim-4.6", |n| if n.contains("JointReaction") { Abs(1e-6) } else { tolerance(n) });
}

/// gait10dof18musc (`tools/opensim_ref/analyses_refs.py`): 18
/// Millard2012EquilibriumMuscle (damped, elastic tendon), reserves, GRF,
/// 6 Hz; JointReaction from OpenSim's SO forces, MuscleAnalysis every 3rd
/// row, ForceReporter with the external loads.
#[test]
fn gait10dof18musc_analyses_match_opensim() {
    let r = run_setup("gait10dof18musc/setup.xml");
    let names: Vec<&str> = r.outputs.iter().map(|o| o.name.as_str()).collect();
    for want in std::fs::read_dir(data("gait10dof18musc/opensim-4.6")).unwrap() {
        let f = want.unwrap().file_name().to_string_lossy().to_string();
        if let Some(f) = f.strip_suffix(".sto") {
            assert!(names.contains(&f), "OpenSim wrote {f}, Sinew did not (Sinew: {names:?})");
        }
    }
    for n in &r.notes {
        eprintln!("note: {n}");
    }
    check_outputs("gait10dof", &r, "gait10dof18musc/opensim-4.6", |n| if n.contains("JointReaction") { Abs(1e-6) } else { tolerance(n) });
}

/// Worst error of `ours` against `theirs` over the reactions (labels
/// `*_fx`), at the rows of `theirs` whose time passes `keep`: force as a
/// fraction of the reaction's peak |F|, moment of max(peak |M|, 1 N·m).
/// Returns `((reaction, force error), (reaction, moment error))`.
fn reaction_errors(ours: &StorageTable, theirs: &StorageTable, keep: impl Fn(f64) -> bool) -> ((String, f64), (String, f64)) {
    let (mut worst_f, mut worst_m) = ((String::new(), 0.0f64), (String::new(), 0.0f64));
    let norm = |t: &StorageTable, r: usize, j: usize| (t.data[r][j].powi(2) + t.data[r][j + 1].powi(2) + t.data[r][j + 2].powi(2)).sqrt();
    for c in (0..theirs.labels.len()).filter(|&c| theirs.labels[c].ends_with("_fx")) {
        let base = theirs.labels[c].trim_end_matches("_fx").to_string();
        let k = ours.column(&theirs.labels[c]).unwrap_or_else(|| panic!("Sinew has no column {}", theirs.labels[c]));
        let peak_f = (0..theirs.n_rows()).map(|r| norm(theirs, r, c)).fold(0.0, f64::max);
        let peak_m = (0..theirs.n_rows()).map(|r| norm(theirs, r, c + 3)).fold(0.0, f64::max);
        for r in 0..theirs.n_rows() {
            if !keep(theirs.time_s[r]) {
                continue;
            }
            let o =
                ours.time_s.iter().position(|t| (t - theirs.time_s[r]).abs() < 1e-9).unwrap_or_else(|| panic!("Sinew has no row at {} s", theirs.time_s[r]));
            for d in 0..3 {
                let ef = (ours.data[o][k + d] - theirs.data[r][c + d]).abs() / peak_f;
                let em = (ours.data[o][k + 3 + d] - theirs.data[r][c + 3 + d]).abs() / peak_m.max(1.0);
                if ef > worst_f.1 {
                    worst_f = (base.clone(), ef);
                }
                if em > worst_m.1 {
                    worst_m = (base.clone(), em);
                }
            }
        }
    }
    (worst_f, worst_m)
}

/// Max |Δ| between two SO force tables over the actuators of `ours`, at the
/// rows of `theirs` whose time passes `keep`: (actuator, N, time).
fn so_force_difference(ours: &StorageTable, theirs: &StorageTable, keep: impl Fn(f64) -> bool) -> (String, f64, f64) {
    let mut worst = (String::new(), 0.0f64, 0.0);
    for (c, l) in ours.labels.iter().enumerate() {
        let k = theirs.column(l).unwrap_or_else(|| panic!("OpenSim's SO has no column {l}"));
        for (r, t) in ours.time_s.iter().enumerate() {
            let Some(row) = theirs.time_s.iter().position(|x| (x - t).abs() < 1e-6) else {
                continue;
            };
            if !keep(*t) {
                continue;
            }
            let d = (ours.data[r][c] - theirs.data[row][k]).abs();
            if d > worst.1 {
                worst = (l.clone(), d, *t);
            }
        }
    }
    worst
}

/// OpenSim's per-frame SO status (`so_status.csv` of
/// `tools/opensim_ref/jr_tight_so_ref.py`): (time, converged, performance).
fn so_status(path: &Path) -> Vec<(f64, bool, f64)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("time_s"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[1] == "true", f[2].parse().unwrap())
        })
        .collect()
}

/// The gait2392 joint reactions with Sinew's own static optimisation
/// instead of OpenSim's, against two OpenSim references.
///
/// The joint reactions themselves are exact (6.8e-12 N given OpenSim's SO
/// forces, above); what differs is the SO solution.
///
/// * **Tight reference** (`jointreaction/so_tol_1e-5/`,
///   `tools/opensim_ref/jr_tight_so_ref.py`): OpenSim 4.6's SO with
///   `optimizer_convergence_criterion` 1e-5, then OpenSim's JointReaction on
///   those forces. 1e-5 is the tightest criterion OpenSim's IPOPT reaches
///   here: at 1e-6 and 1e-8 it ends in "restoration failure" at nearly every
///   frame; at 1e-5 it converges at 19 of the 21 frames (fails at 0.70 and
///   0.72 s, status recorded in `so_status.csv`). At the converged frames
///   Sinew is held to the target, 1e-3 of each reaction's peak. Measured:
///   forces 6.1e-4 of peak (hip_l), moments 8.3e-4 (knee_r on femur_r);
///   the SO forces differ by up to 0.71 N (glut_med3_l) and Sinew's cost
///   Σ a² is at or below OpenSim's logged performance at every converged
///   frame (by up to 2.2e-6 relative): what remains is OpenSim's IPOPT
///   stopping at 1e-5, not a different problem (same activation and force
///   definitions, residuals and external loads).
/// * **Default reference** (`jointreaction/`, OpenSim's SO at its default
///   1e-4): IPOPT stops early, up to ~3 N per muscle from the optimum, and
///   the reactions differ by 4.8e-3 of peak (hip_l, ~9 N of 1870 N;
///   moments 5.5e-3); held at 6e-3 to catch regressions. Sinew's cost is never above OpenSim's
///   (`so_golden.rs`).
#[test]
fn gait2392_joint_reaction_from_sinew_so_forces() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut so =
        sinew_pipeline::tools::load_so_setup(&sinew_io::so_setup::read(&root.join("tests/data/so/gait2392/setup_SO.xml")).unwrap(), false, false).unwrap();
    so.options.prep.time_range_s = [0.7, 0.9];
    let so_result = so.run().unwrap();
    let forces = so_result.force_table();
    let s = sinew_io::analyze_setup::read(&data("gait2392/jointreaction/setup.xml")).unwrap();
    let mut l = sinew_pipeline::analyze_setup::load(&s, Accelerations::ForwardDynamics).unwrap();
    for a in &mut l.analyses {
        if let sinew_analyze::tool::Analysis::JointReaction { forces: f, .. } = a {
            *f = Some(forces.clone());
        }
    }
    let r = l.run().unwrap();
    let ours = r.output("subject01_JointReaction_ReactionLoads").unwrap();

    // Tight reference, at the frames where OpenSim's SO converged.
    let tight = data("gait2392/jointreaction/so_tol_1e-5");
    let status = so_status(&tight.join("so_status.csv"));
    assert_eq!(status.len(), 21);
    let converged = |t: f64| status.iter().any(|s| (s.0 - t).abs() < 1e-9 && s.1);
    // Sinew's cost Σ a² against OpenSim's logged performance per frame.
    let mut worst_cost = (0.0, 0.0f64);
    for (t, ok, perf) in &status {
        let Some(f) = so_result.times_s.iter().position(|x| (x - t).abs() < 1e-9) else {
            panic!("Sinew's SO has no frame at {t} s");
        };
        let cost: f64 = so_result.activations[f].iter().map(|a| a * a).sum();
        if *ok {
            let rel = (cost - perf) / perf;
            assert!(rel < 1e-7, "Sinew's SO cost {cost} above OpenSim's {perf} at {t} s");
            if rel.abs() > worst_cost.1.abs() {
                worst_cost = (*t, rel);
            }
        }
    }
    eprintln!("Sinew's SO cost vs OpenSim's (criterion 1e-5, converged frames): largest (ours − theirs)/theirs {:+.2e} at {} s", worst_cost.1, worst_cost.0);
    let os_tight = sinew_io::storage::read(&tight.join("subject01_StaticOptimization_force.sto")).unwrap();
    let d = so_force_difference(&forces, &os_tight, converged);
    eprintln!("Sinew's vs OpenSim's SO forces (criterion 1e-5, converged frames): max |Δ| {:.3} N ({} at {} s)", d.1, d.0, d.2);
    let theirs = sinew_io::storage::read(&tight.join("subject01_JointReaction_ReactionLoads.sto")).unwrap();
    let (wf, wm) = reaction_errors(ours, &theirs, converged);
    eprintln!(
        "JR from Sinew's SO vs OpenSim (criterion 1e-5, converged frames): force {:.2e} of peak ({}), moment {:.2e} of max(peak, 1 N·m) ({})",
        wf.1, wf.0, wm.1, wm.0
    );
    let (wf_all, wm_all) = reaction_errors(ours, &theirs, |_| true);
    eprintln!("  all 21 frames (incl. the two where OpenSim's IPOPT failed): force {:.2e} ({}), moment {:.2e} ({})", wf_all.1, wf_all.0, wm_all.1, wm_all.0);
    assert!(wf.1 < 1e-3, "{wf:?}");
    assert!(wm.1 < 1e-3, "{wm:?}");

    // Default-convergence reference, all frames.
    let os_default = sinew_io::storage::read(&root.join("tests/data/so/gait2392/subject01_StaticOptimization_force.sto")).unwrap();
    let d = so_force_difference(&forces, &os_default, |_| true);
    eprintln!("Sinew's vs OpenSim's SO forces (criterion 1e-4): max |Δ| {:.2} N ({} at {} s)", d.1, d.0, d.2);
    let theirs = sinew_io::storage::read(&data("gait2392/jointreaction/subject01_JointReaction_ReactionLoads.sto")).unwrap();
    let (wf, wm) = reaction_errors(ours, &theirs, |_| true);
    eprintln!("JR from Sinew's SO vs OpenSim (criterion 1e-4): force {:.2e} of peak ({}), moment {:.2e} of max(peak, 1 N·m) ({})", wf.1, wf.0, wm.1, wm.0);
    assert!(wf.1 < 6e-3, "{wf:?}");
    assert!(wm.1 < 6e-3, "{wm:?}");
}

/// Frames are analysed in chunks over the rayon pool, each chunk with its
/// own workspaces: every output has the same bits on one thread and on
/// three (a state carried from one frame to the next, or results gathered
/// out of order, would show here). Both gait2392 setups: JointReaction on
/// SO forces, and the muscles at equilibrium with body and point
/// kinematics.
#[test]
fn analyses_have_the_same_bits_on_one_thread_and_on_three() {
    for setup in ["gait2392/jointreaction/setup.xml", "gait2392/analyses/setup.xml"] {
        let on = |threads: usize| rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| run_setup(setup));
        let (one, three) = (on(1), on(3));
        assert_eq!(one.frames, three.frames, "{setup}");
        assert_eq!(one.outputs.len(), three.outputs.len(), "{setup}");
        for (a, b) in one.outputs.iter().zip(&three.outputs) {
            assert_eq!(a.name, b.name, "{setup}");
            assert_eq!(a.table.time_s, b.table.time_s, "{setup} {}", a.name);
            let bits = |t: &StorageTable| t.data.iter().flatten().map(|v| v.to_bits()).collect::<Vec<u64>>();
            assert!(a.table.n_rows() > 1 && bits(&a.table) == bits(&b.table), "{setup} {}: one thread and three differ", a.name);
        }
    }
}

/// Joint reactions on static optimisation's forces may take the muscle
/// paths SO evaluated at the same poses (a study's mechanism stage does):
/// the reactions have the bits of wrapping every path again, and the given
/// paths are really used (SO's paths of the next frame, labelled with this
/// frame's pose, change them). The arm26 setup's JointReaction on forces
/// (its muscles wrap the elbow's cylinder).
#[test]
fn joint_reactions_on_so_paths_have_the_same_bits() {
    use sinew_analyze::tool::{Analysis, run_prepared, run_prepared_with_paths};
    use sinew_id::preprocess::{PrepOptions, prepare};
    let s = sinew_io::analyze_setup::read(&data("arm26/setup.xml")).unwrap();
    let l = sinew_pipeline::analyze_setup::load(&s, Accelerations::ForwardDynamics).unwrap();
    let prep = l.options.prep.clone();
    let so_opts = sinew_so::tool::SoToolOptions {
        prep: PrepOptions { accelerations_from_speed_spline: true, ..prep.clone() },
        extra_forces: l.options.extra_forces.clone(),
        keep_paths: true,
        ..Default::default()
    };
    let so = sinew_so::tool::run(&l.model, &l.coordinates, l.loads.as_ref(), &so_opts).unwrap();
    let paths = so.paths.clone().expect("paths kept");
    assert_eq!(paths.frames.len(), so.times_s.len());
    let wrapping = paths.frames[0].paths.iter().flatten().count();
    assert!(wrapping > 0, "no wrapping path kept");
    let traj = prepare(&l.model, &l.coordinates, &PrepOptions { accelerations_from_speed_spline: false, ..prep }).unwrap();
    let mut jr = l.analyses.iter().find(|a| matches!(a, Analysis::JointReaction { .. })).expect("a JointReaction").clone();
    if let Analysis::JointReaction { forces, common, .. } = &mut jr {
        *forces = Some(so.force_table());
        common.step_interval = 1;
    }
    // As the mechanism stage runs it: the muscles' own states are not needed.
    let opts = sinew_analyze::tool::AnalyzeOptions { solve_for_equilibrium: false, ..l.options.clone() };
    let bits = |r: &AnalyzeResult| r.outputs[0].table.data.iter().flatten().map(|v| v.to_bits()).collect::<Vec<u64>>();
    let plain = run_prepared(&l.model, &traj, l.loads.as_ref(), std::slice::from_ref(&jr), &opts).unwrap();
    let given = run_prepared_with_paths(&l.model, &traj, l.loads.as_ref(), std::slice::from_ref(&jr), &opts, Some(&paths)).unwrap();
    assert_eq!(plain.outputs[0].table.n_rows(), traj.times_s.len());
    assert!(bits(&plain) == bits(&given), "reactions on SO's paths differ from wrapping them again");
    let mut shifted = paths.clone();
    for k in 0..shifted.frames.len() - 1 {
        shifted.frames[k].paths = paths.frames[k + 1].paths.clone();
    }
    let wrong = run_prepared_with_paths(&l.model, &traj, l.loads.as_ref(), std::slice::from_ref(&jr), &opts, Some(&shifted)).unwrap();
    assert!(bits(&plain) != bits(&wrong), "the given paths were not used");
    eprintln!("JR on SO's paths: {} frames, {wrapping} wrapping paths per frame, same bits", traj.times_s.len());
}
