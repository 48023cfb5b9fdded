//! Rajagopal 2016 walking, IK → ID → SO, against OpenSim 4.6.
//!
//! The most used full-body model (80 muscles, walker knees whose
//! rotations are splines of the knee angle, patella couplers, a left hip
//! whose axes use `LinearFunction`s of slope −1) on its own pipeline's data
//! (opensim-models `Pipelines/Rajagopal`): the model scaled by OpenSim's
//! ScaleTool as the pipeline's scripts do, 0.6 s (61 frames) of the walking
//! markers, the ground reactions. References made by
//! `tools/opensim_ref/rajagopal_refs.py` (attribution in
//! `tests/data/SOURCES.md`). Each case once failed:
//!
//! * the marker file's first line is `PathFileType  4` (blanks, not a tab):
//!   it was refused;
//! * `hip_adduction_l` and `hip_rotation_l` were classed as coupled, so IK
//!   wrote them in radians inside a degrees file and ID read OpenSim's
//!   degrees as radians (pelvis forces 14.6 kN off, columns labelled
//!   `_force` instead of `_moment`);
//! * the knees' velocity-product acceleration term was the exact one, not
//!   Simbody's (`sinew_model::velocity`), 3·10⁻³ N·m per (rad/s)² of knee
//!   speed at the pelvis.
//!
//! Tolerances (the model matrix's, `tools/opensim_ref/model_matrix.md`):
//! IK within 0.05° of OpenSim run to convergence (accuracy 1e-9), ID within
//! 1e-6 N·m on OpenSim's IK output (identical kinematics; OpenSim's file
//! rounding is ~5e-9), SO within 0.025 activation and 2.5 N RMS per column
//! (OpenSim's own regression tolerances; its SO was run to 1e-8).

use std::path::{Path, PathBuf};

use sinew_ik::{CoordinateTarget, CoordinateTask, IkOptions, IkProblem, MarkerTask};
use sinew_io::ik_setup::IkValueType;
use sinew_io::storage::StorageTable;
use sinew_model::MotionType;

fn data(f: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/rajagopal").join(f)
}

/// Largest |a − b| per column label over rows at equal times (1e-6 s).
fn max_column_diff(a: &StorageTable, b: &StorageTable) -> Vec<(String, f64, f64)> {
    assert_eq!(a.labels, b.labels, "column labels");
    let mut rows = 0;
    let mut out: Vec<(String, f64, f64)> = a.labels.iter().map(|l| (l.clone(), 0.0, 0.0)).collect();
    for (i, t) in a.time_s.iter().enumerate() {
        let Some(j) = b.time_s.iter().position(|x| (x - t).abs() < 1e-6) else { continue };
        rows += 1;
        for (k, o) in out.iter_mut().enumerate() {
            o.1 = o.1.max((a.data[i][k] - b.data[j][k]).abs());
            o.2 = o.2.max(b.data[j][k].abs());
        }
    }
    assert!(rows + 1 >= b.n_rows() && rows >= 61, "{rows} common rows of {}", b.n_rows());
    out
}

#[test]
fn motion_types_are_opensims() {
    let m = sinew_io::osim::load(&data("subject_scaled_walk.osim")).unwrap();
    let mt = |n: &str| m.coordinates()[m.coordinate_index(n).unwrap()].motion_type;
    // As OpenSim 4.6 reports them (Coordinate::getMotionType).
    for n in ["hip_adduction_l", "hip_rotation_l", "hip_adduction_r", "knee_angle_r", "knee_angle_l", "pelvis_tilt"] {
        assert_eq!(mt(n), MotionType::Rotational, "{n}");
    }
    for n in ["knee_angle_r_beta", "knee_angle_l_beta"] {
        assert_eq!(mt(n), MotionType::Coupled, "{n}");
    }
    assert_eq!(mt("pelvis_tx"), MotionType::Translational);
}

#[test]
fn ik_matches_converged_opensim() {
    let s = sinew_io::ik_setup::read(&data("ik_setup_walk.xml")).unwrap();
    let model = sinew_io::osim::load(s.model_file.as_deref().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    // The pipeline's marker file, header `PathFileType  4` and padded cells.
    let markers = sinew_io::trc::read(s.marker_file.as_deref().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    assert!(markers.header.path_file_type.starts_with("PathFileType  4"));
    assert!(markers.warnings.is_empty(), "{:?}", markers.warnings);
    let mt: Vec<MarkerTask> = s.tasks.marker_tasks.iter().map(|t| MarkerTask { name: t.name.clone(), apply: t.apply, weight: t.weight }).collect();
    let ct: Vec<CoordinateTask> = s
        .tasks
        .coordinate_tasks
        .iter()
        .map(|t| CoordinateTask {
            name: t.name.clone(),
            apply: t.apply,
            weight: t.weight,
            target: match t.value_type {
                IkValueType::DefaultValue => CoordinateTarget::DefaultValue,
                IkValueType::ManualValue => CoordinateTarget::Value(t.value),
                IkValueType::FromFile => panic!("no from_file task here"),
            },
        })
        .collect();
    let options = IkOptions { accuracy: s.accuracy, constraint_weight: s.constraint_weight, ..IkOptions::default() };
    let problem = IkProblem::new(&model, &markers.marker_names, &mt, &ct, options).unwrap();
    let range = sinew_ik::frame_range(&markers.times_s, s.time_range_s[0], s.time_range_s[1]).unwrap();
    let r = sinew_ik::solve_trial(&model, &problem, &markers.times_s, &markers.positions_m, range, false).unwrap();
    assert_eq!(r.q.len(), 61);
    let reference = sinew_io::storage::read(&data("opensim46_ik.mot")).unwrap();
    let q_ref = sinew_io::motion::motion_from_table(&model, &reference, &data("opensim46_ik.mot")).unwrap();
    assert!(q_ref.missing.is_empty());
    let (mut worst_deg, mut worst_m) = ((0.0f64, String::new()), 0.0f64);
    for (c, coord) in model.coordinates().iter().enumerate() {
        let d = r.q.iter().zip(&q_ref.q).map(|(a, b)| (a[c] - b[c]).abs()).fold(0.0, f64::max);
        if coord.motion_type == MotionType::Translational {
            worst_m = worst_m.max(d);
        } else if d.to_degrees() > worst_deg.0 {
            worst_deg = (d.to_degrees(), coord.name.clone());
        }
    }
    eprintln!("Rajagopal IK: max |Δq| {:.2e}° ({}), {:.2e} m", worst_deg.0, worst_deg.1, worst_m);
    assert!(worst_deg.0 <= 0.05, "{} differs from OpenSim by {:.4}°", worst_deg.1, worst_deg.0);
    assert!(worst_m <= 1e-4, "translations differ by {worst_m:e} m");
}

#[test]
fn id_matches_opensim_on_identical_kinematics() {
    let s = sinew_io::id_setup::read(&data("id_setup_walk.xml")).unwrap();
    let r = sinew_pipeline::tools::load_id_setup(&s, &[], false).unwrap_or_else(|e| panic!("{e}")).run().unwrap();
    let reference = sinew_io::storage::read(&data("opensim46_id.sto")).unwrap();
    let diffs = max_column_diff(&r.to_storage(), &reference);
    let worst = diffs.iter().cloned().fold((String::new(), 0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    eprintln!("Rajagopal ID: max |Δτ| {:.2e} N·m ({}, peak {:.0})", worst.1, worst.0, worst.2);
    assert!(worst.1 <= 1e-6, "{} differs from OpenSim by {:e} N·m", worst.0, worst.1);
}

#[test]
fn so_matches_opensim() {
    let s = sinew_io::so_setup::read(&data("so_setup_walk.xml")).unwrap();
    let r = sinew_pipeline::tools::load_so_setup(&s, false, false).unwrap_or_else(|e| panic!("{e}")).run().unwrap();
    assert_eq!(r.troubled().count(), 0, "frames with unmet demand");
    let mut worst = [(String::new(), 0.0f64), (String::new(), 0.0f64)];
    for (k, (file, ours)) in
        [("opensim46_so_StaticOptimization_activation.sto", &r.activations), ("opensim46_so_StaticOptimization_force.sto", &r.forces)].into_iter().enumerate()
    {
        let want = sinew_io::storage::read(&data(file)).unwrap();
        for name in &r.names {
            let j = want.column(name).unwrap_or_else(|| panic!("{name} not in OpenSim's {file}"));
            let i = r.names.iter().position(|n| n == name).unwrap();
            let (mut ss, mut n) = (0.0, 0usize);
            for (row, t) in want.time_s.iter().enumerate() {
                if let Some(f) = r.times_s.iter().position(|x| (x - t).abs() < 1e-6) {
                    ss += (ours[f][i] - want.data[row][j]).powi(2);
                    n += 1;
                }
            }
            assert!(n >= 60, "{n} common frames");
            let rms = (ss / n as f64).sqrt();
            if rms > worst[k].1 {
                worst[k] = (name.clone(), rms);
            }
        }
    }
    eprintln!(
        "Rajagopal SO: {} actuators; worst RMS activation {:.2e} ({}), force {:.3} N ({})",
        r.names.len(),
        worst[0].1,
        worst[0].0,
        worst[1].1,
        worst[1].0
    );
    assert!(worst[0].1 <= 0.025, "activation of {} off by {} RMS", worst[0].0, worst[0].1);
    assert!(worst[1].1 <= 2.5, "force of {} off by {} N RMS", worst[1].0, worst[1].1);
}
