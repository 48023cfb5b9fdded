//! Static optimisation against OpenSim 4.6.
//!
//! Tolerances are OpenSim's own regression tolerances for SO
//! (opensim-core `testStaticOptimization`): column RMS ≤ 0.025 for
//! activations and ≤ 2.5 N for forces. OpenSim solves with IPOPT to a
//! convergence criterion of 1e-4; Sinew's interior-point solution is exact
//! to ~1e-9, so the differences measured here are OpenSim's tolerance.

use std::path::Path;

use sinew_io::storage::StorageTable;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Column RMS differences over the common frames (matched by time within
/// 1e-6 s), per column label of `want`.
/// OpenSim's force file also lists the external loads (e.g.
/// `calcn_r_right_Fx`); only actuator columns are compared, and every
/// Sinew actuator must be in the reference.
fn column_rms(got_t: &[f64], got_names: &[String], got: &[Vec<f64>], want: &StorageTable) -> Vec<(String, f64, usize)> {
    for n in got_names {
        assert!(want.column(n).is_some(), "Sinew actuator {n} is not in OpenSim's output");
    }
    let mut out = Vec::new();
    for (j, label) in want.labels.iter().enumerate() {
        let Some(i) = got_names.iter().position(|n| n == label) else {
            continue;
        };
        let (mut s, mut n) = (0.0, 0usize);
        for (r, t) in want.time_s.iter().enumerate() {
            if let Some(f) = got_t.iter().position(|x| (x - t).abs() < 1e-6) {
                let d = got[f][i] - want.data[r][j];
                s += d * d;
                n += 1;
            }
        }
        out.push((label.clone(), (s / n.max(1) as f64).sqrt(), n));
    }
    out
}

/// Σ x² per matched frame: Sinew's optimum must not cost more than the
/// solution OpenSim reports (OpenSim's IPOPT stops at a 1e-4 tolerance).
fn cost_check(got_t: &[f64], got_names: &[String], got: &[Vec<f64>], want: &StorageTable) -> f64 {
    let idx: Vec<usize> = want.labels.iter().map(|l| got_names.iter().position(|n| n == l).expect("same actuators")).collect();
    let mut worst: f64 = f64::NEG_INFINITY;
    for (r, t) in want.time_s.iter().enumerate() {
        if let Some(f) = got_t.iter().position(|x| (x - t).abs() < 1e-6) {
            let ours: f64 = idx.iter().map(|&i| got[f][i] * got[f][i]).sum();
            let theirs: f64 = want.data[r].iter().map(|v| v * v).sum();
            worst = worst.max((ours - theirs) / theirs);
        }
    }
    worst
}

fn check_case(setup: &str, deprecated: bool, act_ref: &str, force_ref: &str, act_tol: f64, force_tol: f64) {
    let s = sinew_io::so_setup::read(&root().join(setup)).unwrap();
    let loaded = sinew_pipeline::tools::load_so_setup(&s, deprecated, false).unwrap_or_else(|e| panic!("{e}"));
    let r = loaded.run().unwrap();
    let troubled: Vec<_> = r.troubled().collect();
    assert!(troubled.is_empty(), "frames with unmet demand: {troubled:?}");
    let act = sinew_io::storage::read(&root().join(act_ref)).unwrap();
    let force = sinew_io::storage::read(&root().join(force_ref)).unwrap();
    let ra = column_rms(&r.times_s, &r.names, &r.activations, &act);
    let rf = column_rms(&r.times_s, &r.names, &r.forces, &force);
    assert!(ra.iter().all(|(_, _, n)| *n + 2 >= act.n_rows()), "frames did not line up with OpenSim's: {:?} of {}", ra.first(), act.n_rows());
    let worst_a = ra.iter().cloned().fold(("".to_string(), 0.0, 0), |a, b| if b.1 > a.1 { b } else { a });
    let worst_f = rf.iter().cloned().fold(("".to_string(), 0.0, 0), |a, b| if b.1 > a.1 { b } else { a });
    eprintln!(
        "{setup}: worst activation RMS {:.2e} ({}), worst force RMS {:.3} N ({}), {} frames",
        worst_a.1,
        worst_a.0,
        worst_f.1,
        worst_f.0,
        r.times_s.len()
    );
    let excess = cost_check(&r.times_s, &r.names, &r.activations, &act);
    eprintln!("{setup}: largest relative excess of Sinew's cost over OpenSim's: {excess:.2e}");
    assert!(excess < 1e-5, "Sinew's cost exceeds OpenSim's by {excess:e} at some frame");
    assert!(worst_a.1 <= act_tol, "activation RMS {} in {}", worst_a.1, worst_a.0);
    assert!(worst_f.1 <= force_tol, "force RMS {} in {}", worst_f.1, worst_f.0);
}

#[test]
fn gait10dof18musc_walk() {
    check_case(
        "tests/data/so/gait10dof18musc/setup_SO.xml",
        false,
        "tests/data/so/gait10dof18musc/subject01_walk_StaticOptimization_activation.sto",
        "tests/data/so/gait10dof18musc/subject01_walk_StaticOptimization_force.sto",
        0.025,
        2.5,
    );
}

#[test]
fn gait2392_92_muscles() {
    check_case(
        "tests/data/so/gait2392/setup_SO.xml",
        false,
        "tests/data/so/gait2392/subject01_StaticOptimization_activation.sto",
        "tests/data/so/gait2392/subject01_StaticOptimization_force.sto",
        0.025,
        2.5,
    );
}

#[test]
fn gait10dof18musc_ankle_spring() {
    check_case(
        "tests/data/so/spring/setup_SO.xml",
        false,
        "tests/data/so/spring/walk_subject01_ankle_spring_StaticOptimization_activation.sto",
        "tests/data/so/spring/walk_subject01_ankle_spring_StaticOptimization_force.sto",
        0.025,
        // Loosened from 2.5 N: opensim-core's reference was solved to IPOPT's
        // 1e-4 and OpenSim 4.6 itself, run to 1e-8 on the same frames, lies
        // 4.9 N RMS (tib_ant_l) from it; Sinew lies 4.92 N from it and 1.11 N
        // from the converged run (next test). The cost of both solutions
        // agrees to 1e-6 at every frame (checked above): the optimum is flat
        // in the small activations of tib_ant_l (0.01–0.02).
        5.0,
    );
}

/// The ankle-spring case against OpenSim 4.6 run to a convergence
/// criterion of 1e-8 (`tools/opensim_ref/so_spring_ref.py`): the spring is
/// engaged (up to 218 N·m) and Sinew is within OpenSim's regression
/// tolerances, measured 1.11 N RMS (bifemsh_l) and 2.4e-3 activation RMS.
#[test]
fn gait10dof18musc_ankle_spring_converged() {
    check_case(
        "tests/data/so/spring/setup_SO.xml",
        false,
        "tests/data/so/spring/opensim46_tol1e-8_StaticOptimization_activation.sto",
        "tests/data/so/spring/opensim46_tol1e-8_StaticOptimization_force.sto",
        0.025,
        2.5,
    );
}

#[test]
fn arm26_thelen2003() {
    check_case(
        "tests/data/so/arm26/setup_SO.xml",
        false,
        "tests/data/so/arm26/opensim46_activation.sto",
        "tests/data/so/arm26/opensim46_force.sto",
        0.025,
        2.5,
    );
}

#[test]
fn arm26_thelen2003_deprecated() {
    check_case(
        "tests/data/so/arm26/setup_SO.xml",
        true,
        "tests/data/so/arm26/opensim46_deprecated_activation.sto",
        "tests/data/so/arm26/opensim46_deprecated_force.sto",
        0.025,
        2.5,
    );
}

#[test]
fn arm26_opensim_core_test_case() {
    check_case(
        "tests/data/so/arm26/setup_SO_coretest.xml",
        // OpenSim 4.6 refuses this 3.0-format file with the current
        // Thelen2003Muscle (minimum_activation 0 < 0.01); opensim-core's
        // testStaticOptimization, which made this reference, first renames
        // the type to Thelen2003Muscle_Deprecated, so Sinew reads it so too.
        true,
        "tests/data/so/arm26/opensim46_coretest_activation.sto",
        "tests/data/so/arm26/opensim46_coretest_force.sto",
        0.025,
        2.5,
    );
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let s = sinew_io::so_setup::read(&root().join("tests/data/so/gait2392/setup_SO.xml")).unwrap();
    let mut loaded = sinew_pipeline::tools::load_so_setup(&s, false, false).unwrap();
    loaded.options.prep.time_range_s = [0.5, 0.9];
    loaded.options.threads = Some(1);
    let one = loaded.run().unwrap();
    loaded.options.threads = Some(2);
    let two = loaded.run().unwrap();
    assert!(one.times_s.len() > 2 * sinew_so::tool::CHUNK_FRAMES, "several chunks are exercised");
    assert_eq!(one.activations, two.activations, "bitwise identical activations");
    assert_eq!(one.forces, two.forces);
}

/// The options OpenSim lacks, on the gait10dof18musc walk: each runs without
/// unmet frames; moment matching with a large weight converges to the exact
/// solution; volume weighting and passive forces change the sharing.
#[test]
fn options_beyond_opensim() {
    let s = sinew_io::so_setup::read(&root().join("tests/data/so/gait10dof18musc/setup_SO.xml")).unwrap();
    let mut l = sinew_pipeline::tools::load_so_setup(&s, false, false).unwrap();
    l.options.prep.time_range_s = [0.6, 1.2];
    let exact = l.run().unwrap();
    let mut mm = l.clone();
    mm.options.qp.moment_matching_weight = Some(1e8);
    let r_mm = mm.run().unwrap();
    let mut vw = l.clone();
    vw.options.volume_weighted = true;
    let r_vw = vw.run().unwrap();
    let mut ps = l.clone();
    ps.options.include_passive_fiber_force = true;
    let r_ps = ps.run().unwrap();
    for r in [&r_mm, &r_vw, &r_ps] {
        assert_eq!(r.troubled().count(), 0);
        assert_eq!(r.times_s, exact.times_s);
    }
    let max_diff = |a: &sinew_so::tool::SoResult| {
        a.activations.iter().zip(&exact.activations).flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs())).fold(0.0f64, f64::max)
    };
    assert!(max_diff(&r_mm) < 1e-3, "moment matching with W = 1e8 vs exact: {}", max_diff(&r_mm));
    assert!(max_diff(&r_vw) > 1e-3, "volume weighting changes the sharing");
    assert!(max_diff(&r_ps) > 1e-4, "passive forces change the sharing");
}
