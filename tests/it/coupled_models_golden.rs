//! IK → ID → SO against OpenSim 4.6 on two public models whose joints are
//! driven by `CoordinateCouplerConstraint`s:
//!
//! * **Leg39** (`tests/data/models/leg39/leg39.osim`): knee translations and
//!   the patella (five SimmSpline couplers of the knee angle), 9
//!   Thelen2003Muscle;
//! * **WristModel** (`tests/data/wrist/wrist_mass.osim`, the public model
//!   with masses and markers added): carpal rows driven by wrist flexion and
//!   deviation (four couplers), 25 Schutte1993Muscle_Deprecated.
//!
//! Inputs and OpenSim's outputs in `tests/data/{leg39,wrist}/`, made by
//! `tools/opensim_ref/coupled_models_refs.py`: a 1 s smooth movement, the
//! model's markers at its poses plus 1 mm noise, OpenSim's IK run to
//! accuracy 1e-10, its ID and SO (IPOPT to 1e-8) on OpenSim's IK output.
//!
//! Tolerances:
//! * IK: each coordinate within 0.05° (rotational) / 0.05 mm (translational)
//!   of OpenSim's at every frame, and Sinew's objective never above OpenSim's
//!   by more than 1e-9 relative;
//! * ID on OpenSim's IK output: 1e-6 N·m (OpenSim prints 8 decimals);
//! * SO on OpenSim's IK output: OpenSim's regression tolerances (column
//!   RMS ≤ 0.025 activation, ≤ 2.5 N force) and the much tighter figures
//!   measured, asserted below with their reasons. Frames where OpenSim's
//!   IPOPT reports failure (at most one per run here: a frame where three
//!   Leg39 muscles are at full activation) are left out: OpenSim writes the
//!   failed iterate there.

use std::path::{Path, PathBuf};

use sinew_ik::{IkOptions, IkProblem, IkSolver, MarkerTask};
use sinew_io::storage::{self, StorageTable};
use sinew_model::{Model, MotionType};

fn data(case: &str, p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(case).join(p)
}

/// Sinew's IK on the case's setup, compared frame by frame with OpenSim's.
/// Returns (worst rotational deg, worst translational m).
fn ik_case(case: &str) -> (f64, f64) {
    let s = sinew_io::ik_setup::read(&data(case, "setup_IK.xml")).unwrap_or_else(|e| panic!("{e}"));
    let model = sinew_io::osim::load(s.model_file.as_deref().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let markers = sinew_io::trc::read(s.marker_file.as_deref().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let tasks: Vec<MarkerTask> = s.tasks.marker_tasks.iter().map(|t| MarkerTask { name: t.name.clone(), apply: t.apply, weight: t.weight }).collect();
    assert!(s.tasks.coordinate_tasks.is_empty());
    let options = IkOptions { accuracy: s.accuracy, constraint_weight: s.constraint_weight, ..IkOptions::default() };
    let problem = IkProblem::new(&model, &markers.marker_names, &tasks, &[], options).unwrap();
    let range = sinew_ik::frame_range(&markers.times_s, s.time_range_s[0], s.time_range_s[1]).unwrap();
    let result = sinew_ik::solve_trial(&model, &problem, &markers.times_s, &markers.positions_m, range, false).unwrap();
    let table = storage::read(&data(case, "opensim46_IK.mot")).unwrap();
    let reference = sinew_io::motion::motion_from_table(&model, &table, &data(case, "opensim46_IK.mot")).unwrap();
    assert_eq!(result.q.len(), reference.q.len());
    let mut solver = IkSolver::new(&model, &problem);
    let objective = |solver: &mut IkSolver, f: usize, q: &[f64]| {
        let mut x = vec![0.0; problem.n_vars()];
        problem.restrict(q, &mut x);
        solver.residual_and_jacobian(markers.times_s[f], &markers.positions_m[f], &x).unwrap().0.norm_squared()
    };
    let (mut worst_rot, mut worst_trans, mut worst_obj) = (0.0f64, 0.0f64, f64::NEG_INFINITY);
    for (k, &f) in result.frames.iter().enumerate() {
        assert!(!result.reports[k].flagged(), "{case}: frame {k} flagged: {:?}", result.reports[k]);
        let ours = objective(&mut solver, f, &result.q[k]);
        let theirs = objective(&mut solver, f, &reference.q[k]);
        worst_obj = worst_obj.max((ours - theirs) / theirs);
        for (c, coord) in model.coordinates().iter().enumerate() {
            let d = (result.q[k][c] - reference.q[k][c]).abs();
            match coord.motion_type {
                MotionType::Translational => worst_trans = worst_trans.max(d),
                _ => worst_rot = worst_rot.max(d.to_degrees()),
            }
        }
        // The couplers hold exactly in Sinew's solution.
        for c in model.couplers() {
            let q = &result.q[k];
            assert!((q[c.dependent] - c.scale_factor * c.function.value(q[c.independent])).abs() < 1e-12, "{case}: coupler {}", c.name);
        }
    }
    eprintln!("{case} IK: {} frames; worst |Δq| {worst_rot:.2e} deg, {:.2e} mm; worst objective excess {worst_obj:+.2e}", result.q.len(), worst_trans * 1e3);
    assert!(worst_obj <= 1e-9, "{case}: IK objective above OpenSim's by {worst_obj:e}");
    (worst_rot, worst_trans)
}

/// Max |Sinew − OpenSim| over ID columns.
fn id_case(case: &str) -> f64 {
    let s = sinew_io::id_setup::read(&data(case, "setup_ID.xml")).unwrap();
    let loaded = sinew_pipeline::tools::load_id_setup(&s, &[], false).unwrap();
    let r = loaded.run().unwrap();
    let reference = storage::read(&data(case, "opensim46_ID.sto")).unwrap();
    assert_eq!(r.labels, reference.labels, "{case}: ID columns");
    assert_eq!(r.times_s.len(), reference.n_rows());
    let mut worst = (0.0f64, String::new());
    for (row, want) in r.tau.iter().zip(&reference.data) {
        for (c, (a, b)) in row.iter().zip(want).enumerate() {
            if (a - b).abs() > worst.0 {
                worst = ((a - b).abs(), r.labels[c].clone());
            }
        }
    }
    eprintln!("{case} ID: {} frames, worst |Δτ| {:.2e} ({})", r.times_s.len(), worst.0, worst.1);
    worst.0
}

struct SoAgreement {
    worst_activation_rms: (f64, String),
    worst_force_rms_n: (f64, String),
    worst_cost_excess: f64,
}

/// Worst column RMS over the frames `keep` (row indices).
fn column_rms(names: &[String], got: &[Vec<f64>], want: &StorageTable, keep: &[usize]) -> (f64, String) {
    let mut worst = (0.0f64, String::new());
    for (i, n) in names.iter().enumerate() {
        let j = want.column(n).unwrap_or_else(|| panic!("{n} not in OpenSim's output"));
        let ms = keep.iter().map(|&r| (got[r][i] - want.data[r][j]).powi(2)).sum::<f64>() / keep.len() as f64;
        if ms.sqrt() > worst.0 {
            worst = (ms.sqrt(), n.clone());
        }
    }
    worst
}

fn so_case(case: &str, tag: &str) -> SoAgreement {
    let s = sinew_io::so_setup::read(&data(case, &format!("setup_SO{tag}.xml"))).unwrap();
    let loaded = sinew_pipeline::tools::load_so_setup(&s, false, false).unwrap_or_else(|e| panic!("{e}"));
    let r = loaded.run().unwrap();
    let troubled: Vec<_> = r.troubled().collect();
    assert!(troubled.is_empty(), "{case}: frames with unmet demand: {troubled:?}");
    assert!(!r.notes.iter().any(|n| n.contains("left out") || n.contains("not enforced")), "{case}: {:?}", r.notes);
    let act = storage::read(&data(case, &format!("opensim46_SO{tag}_activation.sto"))).unwrap();
    let force = storage::read(&data(case, &format!("opensim46_SO{tag}_force.sto"))).unwrap();
    assert_eq!(r.times_s.len(), act.n_rows(), "{case}: SO frames");
    for (a, b) in r.times_s.iter().zip(&act.time_s) {
        assert!((a - b).abs() < 1e-8);
    }
    // Frames where OpenSim's IPOPT gave up ("OPTIMIZATION FAILED"; OpenSim
    // then writes the failed iterate), as logged by the reference script.
    let failed: Vec<f64> =
        std::fs::read_to_string(data(case, &format!("opensim46_SO{tag}_failed.txt"))).unwrap().lines().map(|l| l.trim().parse().unwrap()).collect();
    let keep: Vec<usize> = (0..r.times_s.len()).filter(|&k| !failed.iter().any(|t| (t - r.times_s[k]).abs() < 1e-9)).collect();
    assert!(keep.len() + failed.len() == r.times_s.len() && failed.len() <= 2, "{case}{tag}: OpenSim failed at {failed:?}");
    let worst_activation_rms = column_rms(&r.names, &r.activations, &act, &keep);
    let worst_force_rms_n = column_rms(&r.names, &r.forces, &force, &keep);
    let idx: Vec<usize> = r.names.iter().map(|n| act.column(n).unwrap()).collect();
    let mut worst_force_abs_n = 0.0f64;
    for &k in &keep {
        for (i, n) in r.names.iter().enumerate() {
            worst_force_abs_n = worst_force_abs_n.max((r.forces[k][i] - force.data[k][force.column(n).unwrap()]).abs());
        }
    }
    let mut worst_cost_excess = f64::NEG_INFINITY;
    for &k in &keep {
        let a: f64 = r.activations[k].iter().map(|x| x * x).sum();
        let b: f64 = idx.iter().map(|&j| act.data[k][j] * act.data[k][j]).sum();
        worst_cost_excess = worst_cost_excess.max((a - b) / b);
    }
    eprintln!(
        "{case} SO{tag}: {} frames ({} where OpenSim's IPOPT failed left out), {} actuators; worst activation RMS {:.2e} ({}), worst force RMS {:.2e} N ({}), max |ΔF| {worst_force_abs_n:.2e} N, worst cost excess {worst_cost_excess:+.2e}",
        r.times_s.len(),
        failed.len(),
        r.names.len(),
        worst_activation_rms.0,
        worst_activation_rms.1,
        worst_force_rms_n.0,
        worst_force_rms_n.1
    );
    SoAgreement { worst_activation_rms, worst_force_rms_n, worst_cost_excess }
}

fn muscles(model: &Model, type_name: &str) -> usize {
    model.forces().iter().filter(|f| f.type_name == type_name).count()
}

#[test]
fn leg39_structure() {
    let m = sinew_io::osim::load(&data("models/leg39", "leg39.osim")).unwrap();
    assert_eq!(m.couplers().len(), 5);
    assert_eq!(muscles(&m, "Thelen2003Muscle"), 9);
    let knee = m.coordinate_index("knee_angle_r").unwrap();
    assert!(m.couplers().iter().all(|c| c.independent == knee));
}

#[test]
fn leg39_ik_matches_opensim() {
    let (rot, trans) = ik_case("leg39");
    assert!(rot <= 0.05 && trans <= 5e-5, "{rot} deg, {trans} m");
}

#[test]
fn leg39_id_matches_opensim() {
    assert!(id_case("leg39") <= 1e-6);
}

/// Unfiltered, OpenSim's states are the coordinates themselves (dependent
/// ones assembled onto their couplers), and Sinew's SO is OpenSim's to its
/// print precision. Before the coupler accelerations and the assembly were
/// reproduced (spline accelerations and file values of the dependent
/// coordinates), this case was 4.1 N and 0.08 activation RMS off (2.0 N
/// with the filter).
#[test]
fn leg39_so_unfiltered_matches_opensim_tightly() {
    let a = so_case("leg39", "_unfiltered");
    assert!(a.worst_cost_excess <= 1e-6, "{}", a.worst_cost_excess);
    assert!(a.worst_activation_rms.0 <= 1e-5, "{:?}", a.worst_activation_rms);
    assert!(a.worst_force_rms_n.0 <= 2e-3, "{:?}", a.worst_force_rms_n);
}

/// With OpenSim's 6 Hz filter the filtered dependent coordinates leave
/// their couplers, and at one row of the padded trial OpenSim's assembler
/// misses its tolerance ("Model relaxing constraints and trying again"); it
/// then keeps the relaxed constraint weight (20) for every later row, so its
/// states sit up to 8e-5 rad and 9e-6 m off the filtered coordinates at some
/// frames (checked against `AnalyzeTool::getStatesStorage`), which moves
/// its muscle strengths by up to 1.7e-4 relative. Sinew assembles exactly,
/// hence the looser figures here than unfiltered; both are far inside
/// OpenSim's regression tolerances.
#[test]
fn leg39_so_matches_opensim() {
    let a = so_case("leg39", "");
    assert!(a.worst_cost_excess <= 5e-4, "{}", a.worst_cost_excess);
    assert!(a.worst_activation_rms.0 <= 2e-4, "{:?}", a.worst_activation_rms);
    assert!(a.worst_force_rms_n.0 <= 0.1, "{:?}", a.worst_force_rms_n);
    assert!(a.worst_activation_rms.0 <= 0.025 && a.worst_force_rms_n.0 <= 2.5);
}

#[test]
fn wrist_structure() {
    let m = sinew_io::osim::load(&data("wrist", "wrist_mass.osim")).unwrap();
    assert_eq!(m.couplers().len(), 4);
    assert_eq!(muscles(&m, "Schutte1993Muscle_Deprecated"), 25);
    assert_eq!(m.markers().len(), 16);
    // The public model as published: every muscle is an SO actuator (none
    // left out), with its own curves.
    let public = sinew_io::osim::load(&data("models/wrist", "wrist.osim")).unwrap();
    let (acts, _, ignored) = sinew_so::actuators::build(&public, &[], false).unwrap();
    assert!(ignored.is_empty(), "{ignored:?}");
    assert_eq!(acts.len(), 25);
    assert!(public.forces().iter().all(|f| f.functions.len() == 3), "every muscle has its three curves");
}

#[test]
fn wrist_ik_matches_opensim() {
    let (rot, trans) = ik_case("wrist");
    assert!(rot <= 0.05 && trans <= 5e-5, "{rot} deg, {trans} m");
}

#[test]
fn wrist_id_matches_opensim() {
    assert!(id_case("wrist") <= 1e-6);
}

/// The wrist's couplers are linear, so the filter keeps them and OpenSim's
/// states are the filtered coordinates: Sinew's Schutte1993 muscles and SO
/// are OpenSim's to its print precision.
#[test]
fn wrist_so_matches_opensim() {
    let a = so_case("wrist", "");
    assert!(a.worst_cost_excess <= 1e-6, "{}", a.worst_cost_excess);
    assert!(a.worst_activation_rms.0 <= 1e-5, "{:?}", a.worst_activation_rms);
    assert!(a.worst_force_rms_n.0 <= 1e-3, "{:?}", a.worst_force_rms_n);
}

#[test]
fn wrist_so_unfiltered_matches_opensim() {
    let a = so_case("wrist", "_unfiltered");
    assert!(a.worst_cost_excess <= 1e-6, "{}", a.worst_cost_excess);
    assert!(a.worst_activation_rms.0 <= 1e-5, "{:?}", a.worst_activation_rms);
    assert!(a.worst_force_rms_n.0 <= 1e-3, "{:?}", a.worst_force_rms_n);
}

/// A `PathActuator` (tension = control × optimal force along its path)
/// across the knee, added to Leg39's reserves in the force-set file.
#[test]
fn leg39_so_with_path_actuator_matches_opensim() {
    let a = so_case("leg39", "_path_actuator");
    assert!(a.worst_cost_excess <= 1e-6, "{}", a.worst_cost_excess);
    assert!(a.worst_activation_rms.0 <= 1e-5, "{:?}", a.worst_activation_rms);
    assert!(a.worst_force_rms_n.0 <= 2e-3, "{:?}", a.worst_force_rms_n);
}
