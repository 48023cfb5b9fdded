//! Solver tests on the shipped models: the residual Jacobian against
//! central finite differences and against `sinew_model::jacobian`, exact
//! recovery of known poses (with a coupler, a lock and a clamp), and
//! gap handling.

use std::path::PathBuf;

use nalgebra::Vector3;
use sinew_ik::{CoordRole, CoordinateTarget, CoordinateTask, IkError, IkOptions, IkProblem, IkSolver, MarkerTask};
use sinew_model::function::CubicSpline;
use sinew_model::{CouplerConstraint, Function, Model, Workspace};

fn load(rel: &str) -> Model {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/models").join(rel);
    sinew_io::osim::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn gait10() -> Model {
    load("gait10dof18musc/subject01.osim")
}

fn gait2392() -> Model {
    load("gait2392_so/subject01_simbody_adjusted_StaticOp.osim")
}

/// gait10dof18musc with `lumbar_extension = 0.3·sin-like spline(hip_flexion_l)`
/// (a coupler), `pelvis_tilt` locked and `knee_angle_r` clamped to
/// [−1.5, −0.3] rad.
fn gait10_constrained() -> Model {
    let m = gait10();
    let dep = m.coordinate_index("lumbar_extension").unwrap();
    let ind = m.coordinate_index("hip_flexion_l").unwrap();
    let x: Vec<f64> = (0..9).map(|k| -2.0 + 0.5 * k as f64).collect();
    let y: Vec<f64> = x.iter().map(|v| 0.3 * (1.3 * v).sin() - 0.1).collect();
    let mut b = m.clone().into_builder();
    b.couplers.push(CouplerConstraint {
        name: "lumbar_follows_hip".into(),
        dependent: dep,
        independent: ind,
        function: Function::Cubic(CubicSpline::natural(x, y).unwrap()),
        scale_factor: 1.5,
    });
    let tilt = m.coordinate_index("pelvis_tilt").unwrap();
    b.coordinates[tilt].locked = true;
    b.coordinates[tilt].default_value = 0.05;
    let knee = m.coordinate_index("knee_angle_r").unwrap();
    b.coordinates[knee].clamped = true;
    b.coordinates[knee].range = [-1.5, -0.3];
    b.build().unwrap()
}

fn names(m: &Model) -> Vec<String> {
    m.markers().iter().map(|k| k.name.clone()).collect()
}

/// Marker positions of `model` at `q`, in model marker order.
fn markers_at(m: &Model, q: &[f64]) -> Vec<Vector3<f64>> {
    let mut ws = Workspace::new(m);
    ws.forward_kinematics(m, q).unwrap();
    let mut out = Vec::new();
    ws.marker_positions(m, &mut out);
    out
}

/// A pose near the default: default + smooth offsets, inside the ranges.
fn pose(m: &Model, phase: f64) -> Vec<f64> {
    let mut q = m.default_q();
    for (k, c) in m.coordinates().iter().enumerate() {
        let off = 0.25 * (phase + 0.7 * k as f64).sin();
        let [lo, hi] = c.range;
        q[k] = (q[k] + off).clamp(lo.max(-3.0), hi.min(3.0));
    }
    m.apply_couplers(&mut q);
    q
}

fn weighted_tasks(m: &Model) -> Vec<MarkerTask> {
    m.markers().iter().enumerate().map(|(i, k)| MarkerTask { name: k.name.clone(), apply: true, weight: 1.0 + (i % 3) as f64 }).collect()
}

/// Central differences of the residual against the analytic Jacobian, and
/// the marker rows against `point_jacobian` + `fold_couplers`.
fn check_jacobian(m: &Model, options: IkOptions) {
    let q_obs = pose(m, 0.3);
    let mut row = markers_at(m, &q_obs);
    // Observations off the model so residuals are not zero; one gap.
    for (i, p) in row.iter_mut().enumerate() {
        *p += Vector3::new(0.004, -0.003, 0.002) * ((i % 5) as f64 - 2.0);
    }
    row[1] = Vector3::repeat(f64::NAN);
    let coord_tasks = vec![CoordinateTask { name: m.coordinates()[3].name.clone(), apply: true, weight: 2.0, target: CoordinateTarget::Value(0.1) }];
    let problem = IkProblem::new(m, &names(m), &weighted_tasks(m), &coord_tasks, options).unwrap();
    let mut solver = IkSolver::new(m, &problem);
    let q0 = pose(m, 1.1);
    let mut x0 = vec![0.0; problem.n_vars()];
    problem.restrict(&q0, &mut x0);
    let (r0, jac) = solver.residual_and_jacobian(0.0, &row, &x0).unwrap();
    assert_eq!(jac.ncols(), problem.n_vars());
    assert_eq!(jac.nrows(), problem.n_residuals());
    // Rows of the missing marker are zero.
    assert!(jac.rows(3, 3).iter().all(|v| *v == 0.0) && r0.rows(3, 3).iter().all(|v| *v == 0.0));
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for v in 0..problem.n_vars() {
        let mut xp = x0.clone();
        let mut xm = x0.clone();
        xp[v] += h;
        xm[v] -= h;
        let rp = solver.residual_at(&xp).unwrap();
        let rm = solver.residual_at(&xm).unwrap();
        for i in 0..r0.len() {
            let fd = (rp[i] - rm[i]) / (2.0 * h);
            let err = (jac[(i, v)] - fd).abs();
            worst = worst.max(err);
            assert!(err <= 1e-7 * (1.0 + fd.abs()), "d r[{i}] / d x[{v}]: analytic {} vs central {fd}", jac[(i, v)]);
        }
    }
    // Independent path: sinew_model::jacobian on the full q, couplers folded.
    let mut q = vec![0.0; m.nq()];
    problem.expand(m, &x0, &mut q);
    let mut ws = Workspace::new(m);
    ws.forward_kinematics(m, &q).unwrap();
    let mut full = nalgebra::Matrix3xX::zeros(m.nq());
    let w_total: f64 = problem.markers.iter().enumerate().filter(|(i, _)| *i != 1).map(|(_, k)| k.weight).sum();
    for (i, mk) in problem.markers.iter().enumerate() {
        if i == 1 {
            continue;
        }
        let p = ws.point_in_ground(mk.body, &mk.location_m);
        sinew_model::jacobian::point_jacobian(m, &ws, mk.body, &p, &mut full);
        if problem.sqrt_constraint_weight == 0.0 {
            sinew_model::jacobian::fold_couplers(m, &q, &mut full);
        }
        let s = (mk.weight / w_total).sqrt();
        for (v, &k) in problem.vars.iter().enumerate() {
            for a in 0..3 {
                assert!((jac[(3 * i + a, v)] - s * full[(a, k.0)]).abs() <= 1e-12, "marker {} coordinate {k}", mk.name);
            }
        }
    }
    // The normal equations the solver assembles (summed up the tree, never
    // through the Jacobian) are JᵀJ and Jᵀr of that Jacobian, to rounding.
    let (a, g) = solver.normal_equations();
    let jtj = jac.transpose() * &jac;
    let jtr = jac.transpose() * &r0;
    // Rounding bounds: 1e-13 of Σ|Jₖᵢ||Jₖⱼ| and of Σ|Jₖᵢ||rₖ|.
    let (ja, ra) = (jac.abs(), r0.abs());
    let (a_bound, g_bound) = ((ja.transpose() * &ja).amax(), (ja.transpose() * &ra).amax());
    assert!((a - &jtj).amax() <= 1e-13 * a_bound, "A − JᵀJ: {:e} of {a_bound:e}", (a - &jtj).amax());
    assert!((g - &jtr).amax() <= 1e-13 * g_bound, "g − Jᵀr: {:e} of {g_bound:e}", (g - &jtr).amax());
    eprintln!("{}: worst |J − J_fd| = {worst:.2e}", m.name());
}

#[test]
fn jacobian_matches_central_differences_gait10dof() {
    check_jacobian(&gait10(), IkOptions::default());
}

#[test]
fn jacobian_matches_central_differences_gait2392_knee_splines() {
    check_jacobian(&gait2392(), IkOptions::default());
}

#[test]
fn jacobian_matches_central_differences_coupler_lock_clamp() {
    let m = gait10_constrained();
    check_jacobian(&m, IkOptions::default());
    // Finite constraint weight: locks and couplers become penalty rows.
    check_jacobian(&m, IkOptions { constraint_weight: 40.0, ..IkOptions::default() });
}

#[test]
fn recovers_known_poses_gait2392() {
    let m = gait2392();
    let problem = IkProblem::new(&m, &names(&m), &weighted_tasks(&m), &[], IkOptions::default()).unwrap();
    // No marker sits on the toes: the mtp angles cannot be determined and
    // are held at their defaults (with a warning).
    for name in ["mtp_angle_r", "mtp_angle_l"] {
        let k = m.coordinate_index(name).unwrap();
        assert_eq!(problem.roles[k], CoordRole::Fixed(m.coordinates()[k].default_value));
        assert!(problem.warnings.iter().any(|w| w.contains(name)));
    }
    assert_eq!(problem.n_vars(), 21);
    let mut solver = IkSolver::new(&m, &problem);
    for (f, phase) in [0.0, 0.05, 0.1, 0.15].iter().enumerate() {
        let mut q_true = pose(&m, *phase);
        for (k, role) in problem.roles.iter().enumerate() {
            if let CoordRole::Fixed(v) = role {
                q_true[k] = *v;
            }
        }
        let row = markers_at(&m, &q_true);
        let rep = solver.solve_frame(f as f64 * 0.01, &row).unwrap();
        assert!(rep.converged && !rep.flagged(), "{rep:?}");
        assert_eq!(rep.cold_start, f == 0);
        let err = solver.q().iter().zip(&q_true).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 1e-7, "frame {f}: max |q − q_true| = {err:e}");
        assert!(rep.max_error_m < 1e-8, "{rep:?}");
    }
}

#[test]
fn coupler_lock_and_clamp_hold() {
    let m = gait10_constrained();
    let problem = IkProblem::new(&m, &names(&m), &[], &[], IkOptions::default()).unwrap();
    let tilt = m.coordinate_index("pelvis_tilt").unwrap();
    let knee = m.coordinate_index("knee_angle_r").unwrap();
    let lumbar = m.coordinate_index("lumbar_extension").unwrap();
    assert_eq!(problem.roles[tilt], CoordRole::Fixed(0.05));
    assert!(matches!(problem.roles[lumbar], CoordRole::Dependent(_)));
    assert_eq!(problem.n_vars(), 8);
    let mut solver = IkSolver::new(&m, &problem);
    // Frame 1: a reachable pose (lock at its value, knee inside its range).
    let mut q_true = pose(&m, 0.4);
    q_true[tilt] = 0.05;
    q_true[knee] = -0.8;
    m.apply_couplers(&mut q_true);
    let rep = solver.solve_frame(0.0, &markers_at(&m, &q_true)).unwrap();
    assert!(rep.converged, "{rep:?}");
    let err = solver.q().iter().zip(&q_true).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(err < 1e-7, "max |q − q_true| = {err:e}");
    // Frame 2: markers of a knee beyond its clamp (−0.1 > −0.3): the knee
    // stops at the bound, the lock holds, the coupler holds exactly.
    let mut q_out = q_true.clone();
    q_out[knee] = -0.1;
    let rep = solver.solve_frame(0.01, &markers_at(&m, &q_out)).unwrap();
    assert!(rep.converged, "{rep:?}");
    let q = solver.q();
    assert_eq!(q[knee], -0.3, "clamped at the upper bound");
    assert_eq!(q[tilt], 0.05, "locked");
    let c = &m.couplers()[0];
    assert!((q[lumbar] - c.scale_factor * c.function.value(q[c.independent])).abs() < 1e-15);
    assert!(rep.max_error_m > 1e-3, "the clamp leaves a marker error");
}

#[test]
fn all_nan_frame_is_flagged_not_a_crash() {
    let m = gait10();
    let problem = IkProblem::new(&m, &names(&m), &[], &[], IkOptions::default()).unwrap();
    let q1 = pose(&m, 0.0);
    let q3 = pose(&m, 0.1);
    let rows = vec![markers_at(&m, &q1), vec![Vector3::repeat(f64::NAN); m.markers().len()], markers_at(&m, &q3)];
    let times = vec![0.0, 0.01, 0.02];
    let res = sinew_ik::solve_trial(&m, &problem, &times, &rows, (0, 2), true).unwrap();
    let r = &res.reports;
    assert!(!r[0].flagged() && !r[2].flagged());
    assert!(r[1].no_data && r[1].flagged() && r[1].n_markers_observed == 0);
    assert_eq!((r[1].total_squared_error_m2, r[1].rms_error_m, r[1].max_error_m), (0.0, 0.0, 0.0));
    assert_eq!(res.q[1], res.q[0], "a frame without data keeps the previous coordinates");
    let err = res.q[2].iter().zip(&q3).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(err < 1e-7, "the trial goes on: frame 3 error {err:e}");
    assert_eq!(res.marker_locations_m.len(), 3);
}

#[test]
fn too_few_markers_is_flagged_underdetermined() {
    let m = gait10();
    let problem = IkProblem::new(&m, &names(&m), &[], &[], IkOptions::default()).unwrap();
    let mut solver = IkSolver::new(&m, &problem);
    let q = pose(&m, 0.2);
    let full = markers_at(&m, &q);
    solver.solve_frame(0.0, &full).unwrap();
    // Only the three pelvis-region markers that happen to be first: fewer
    // residuals than the 10 unknowns.
    let mut row = vec![Vector3::repeat(f64::NAN); full.len()];
    row[..3].copy_from_slice(&full[..3]);
    let rep = solver.solve_frame(0.01, &row).unwrap();
    assert!(rep.underdetermined && rep.flagged(), "{rep:?}");
    assert_eq!(rep.n_markers_observed, 3);
    assert!(solver.q().iter().all(|v| v.is_finite()));
    // Next full frame recovers.
    let rep = solver.solve_frame(0.02, &full).unwrap();
    assert!(!rep.flagged(), "{rep:?}");
}

#[test]
fn marker_selection_follows_opensim() {
    let m = gait10();
    let mut observed = names(&m);
    observed.insert(2, "NotInModel".into());
    let t = |n: &str, apply: bool, w: f64| MarkerTask { name: n.into(), apply, weight: w };
    // Applied tasks select markers, in marker-data order.
    let tasks = vec![t("R.Heel", true, 2.0), t("Sternum", true, 1.0), t("L.Heel", false, 5.0), t("NotInModel", true, 1.0)];
    let p = IkProblem::new(&m, &observed, &tasks, &[], IkOptions::default()).unwrap();
    let got: Vec<(&str, f64, usize)> = p.markers.iter().map(|k| (k.name.as_str(), k.weight, k.observation)).collect();
    let heel_col = observed.iter().position(|n| n == "R.Heel").unwrap();
    assert_eq!(got, vec![("Sternum", 1.0, 0), ("R.Heel", 2.0, heel_col)]);
    assert!(p.warnings.iter().any(|w| w.contains("NotInModel")));
    // No applied marker task: every marker of the data in the model, weight 1.
    let p = IkProblem::new(&m, &observed, &[t("R.Heel", false, 2.0)], &[], IkOptions::default()).unwrap();
    assert_eq!(p.markers.len(), m.markers().len());
    assert!(p.markers.iter().all(|k| k.weight == 1.0));
    // Errors.
    let bad = CoordinateTask { name: "nope".into(), apply: true, weight: 1.0, target: CoordinateTarget::DefaultValue };
    assert!(matches!(IkProblem::new(&m, &observed, &[], &[bad], IkOptions::default()), Err(IkError::UnknownCoordinate { .. })));
    assert!(matches!(IkProblem::new(&m, &observed, &[t("Sternum", true, -1.0)], &[], IkOptions::default()), Err(IkError::BadWeight { .. })));
    assert!(matches!(IkProblem::new(&m, &["x".to_string()], &[], &[], IkOptions::default()), Err(IkError::NoMarkersInUse { .. })));
    assert!(matches!(IkProblem::new(&m, &observed, &[], &[], IkOptions { accuracy: 0.0, ..IkOptions::default() }), Err(IkError::BadAccuracy(_))));
    // A short observation row is an error, not a panic.
    let p = IkProblem::new(&m, &observed, &[], &[], IkOptions::default()).unwrap();
    let mut solver = IkSolver::new(&m, &p);
    assert!(matches!(solver.solve_frame(0.0, &[Vector3::zeros()]), Err(IkError::WrongObservationCount { .. })));
}

#[test]
fn coordinate_task_pulls_with_opensim_weighting() {
    // One marker-consistent pose plus a coordinate task on an otherwise
    // determined coordinate: the optimum trades Σ wᵢ‖eᵢ‖²/W against
    // w (q − q̂)². Check first-order optimality of that objective (the
    // gradient JᵀrScaled vanishes) rather than a number.
    let m = gait10();
    let k = m.coordinate_index("hip_flexion_r").unwrap();
    let task = CoordinateTask { name: "hip_flexion_r".into(), apply: true, weight: 0.01, target: CoordinateTarget::Value(0.6) };
    let p = IkProblem::new(&m, &names(&m), &[], &[task], IkOptions { accuracy: 1e-10, ..IkOptions::default() }).unwrap();
    let mut solver = IkSolver::new(&m, &p);
    let q_true = pose(&m, 0.5);
    let row = markers_at(&m, &q_true);
    let rep = solver.solve_frame(0.0, &row).unwrap();
    assert!(rep.converged);
    let q = solver.q().to_vec();
    assert!(q[k] > q_true[k] && q[k] < 0.6, "pulled toward the target: {} in ({}, 0.6)", q[k], q_true[k]);
    let mut x = vec![0.0; p.n_vars()];
    p.restrict(&q, &mut x);
    let (r, jac) = solver.residual_and_jacobian(0.0, &row, &x).unwrap();
    let grad = jac.transpose() * &r;
    assert!(grad.amax() < 1e-12, "gradient at the optimum {:e}", grad.amax());
    assert!((rep.objective - r.norm_squared()).abs() < 1e-15);
}
