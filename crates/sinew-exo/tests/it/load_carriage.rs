//! Inverse dynamics of the load cases: Sinew's loop against OpenSim 4.6,
//! the ground-reaction transfer, trial scaling, and the loaded-GRF estimate.

use crate::common;

use sinew_exo::gait::{GrfFrames, Trial};
use sinew_exo::load_carriage;
use sinew_id::preprocess::{self, PrepOptions};

/// The study's ID loop (ground reactions sampled per frame, then RNEA) on
/// the unscaled subject01 reproduces OpenSim 4.6's InverseDynamicsTool
/// output (6 Hz filter): measured 1.4e-10 of each column's peak; asserted
/// to 1e-6 (0.5 % is the tolerance with the filter).
#[test]
fn id_loop_matches_opensim() {
    let model = sinew_io::osim::load(&common::repo("tests/data/models/gait10dof18musc/subject01.osim")).unwrap();
    let trial = Trial::load(&common::repo("tests/data/exo/subject01_walk_IK.mot"), &common::repo("tests/data/motions/subject01_walk_grf.xml")).unwrap();
    let traj = preprocess::prepare(&model, &trial.coordinates, &PrepOptions { lowpass_hz: Some(6.0), ..Default::default() }).unwrap();
    let grf = GrfFrames::sample(&model, &trial, &traj).unwrap();
    let h = load_carriage::HumanSetup { label: "subject01".into(), model: model.clone(), traj, grf };
    let r = load_carriage::unloaded(&h).unwrap();
    let reference = sinew_io::storage::read(&common::repo("tests/data/exo/opensim46_subject01_walk_ID.sto")).unwrap();
    assert_eq!(reference.time_s.len(), r.times_s.len());
    let mut worst: f64 = 0.0;
    for (k, label) in reference.labels.iter().enumerate() {
        let name = label.trim_end_matches("_moment").trim_end_matches("_force");
        let c = model.coordinate_index(name).unwrap();
        let col = reference.column_values(k);
        let peak = col.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (f, want) in col.iter().enumerate() {
            assert!((reference.time_s[f] - r.times_s[f]).abs() < 1e-9);
            let e = (r.tau[f][c] - want).abs() / peak;
            worst = worst.max(e);
            assert!(e < 1e-6, "{label} at t = {}: {} vs {want} (peak {peak})", r.times_s[f], r.tau[f][c]);
        }
    }
    eprintln!("worst error: {:.2e} of the column peak", worst);
}

/// Moving the ground reactions to the de Leva model keeps each force's
/// moment about its ankle: (p' − a') × F = (p − a) × F.
#[test]
fn grf_transfer_keeps_ankle_moments() {
    let cfg = common::config(&[0.0]);
    let p = sinew_exo::experiment::prepare(&cfg).unwrap();
    let (o, d) = (&p.osim_setup, &p.deleva_setup);
    for (k, body) in o.grf.bodies.iter().enumerate() {
        let side = if body.ends_with("_r") { "ankle_r" } else { "ankle_l" };
        let a0 = sinew_exo::gait::joint_centres(&o.model, &o.traj, side).unwrap();
        let a1 = sinew_exo::gait::joint_centres(&d.model, &d.traj, side).unwrap();
        for f in 0..o.traj.times_s.len() {
            let (s0, s1) = (&o.grf.samples[f][k], &d.grf.samples[f][k]);
            let m0 = (s0.point - a0[f]).cross(&s0.force);
            let m1 = (s1.point - a1[f]).cross(&s1.force);
            assert!((m0 - m1).norm() < 1e-9 * m0.norm().max(1.0));
            assert_eq!(s0.force, s1.force);
        }
    }
}

/// Trial scaling is dynamically similar: with time also scaled by √s_L
/// (Froude scaling; no low-pass filter, whose cut-off would have to scale
/// too), the scaled trial on the scaled model gives exactly s_m·s_L × the
/// original joint moments. (The natural splines of the coordinates and of
/// the ground reactions are invariant under the time scaling.)
#[test]
fn scaled_trial_is_dynamically_similar() {
    let cfg = common::config(&[0.0]);
    let p = sinew_exo::experiment::prepare(&cfg).unwrap();
    let trial = Trial::load(&common::repo("tests/data/exo/subject01_walk_IK.mot"), &common::repo("tests/data/motions/subject01_walk_grf.xml")).unwrap();
    let opts = PrepOptions::default();
    let run = |model: &sinew_model::Model, t: &Trial| {
        let traj = preprocess::prepare(model, &t.coordinates, &opts).unwrap();
        let grf = GrfFrames::sample(model, t, &traj).unwrap();
        load_carriage::unloaded(&load_carriage::HumanSetup { label: String::new(), model: model.clone(), traj, grf }).unwrap()
    };
    let r0 = run(&p.source, &trial);
    let mut ts = trial.scaled(&p.source, p.s_l, p.s_m).unwrap();
    let c = p.s_l.sqrt();
    ts.coordinates.time_s.iter_mut().for_each(|t| *t *= c);
    ts.grf_table.time_s.iter_mut().for_each(|t| *t *= c);
    let r1 = run(&p.scaled, &ts);
    let k = p.s_m * p.s_l;
    for j in ["hip_flexion_r", "knee_angle_r", "ankle_angle_r", "hip_flexion_l", "knee_angle_l", "ankle_angle_l", "lumbar_extension"] {
        let (a, b) = (r0.torque(j).unwrap(), r1.torque(j).unwrap());
        let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs())) * k;
        let worst = a.iter().zip(&b).map(|(x, y)| (x * k - y).abs()).fold(0.0, f64::max) / peak;
        assert!(worst < 1e-8, "{j}: {worst:e}");
    }
}

/// With the loaded-GRF estimate the extra ground force is exactly the
/// load's `m (a − g)`, so while a foot is on the ground the pelvis's
/// translational residuals do not change when the load is added.
#[test]
fn loaded_grf_estimate_balances_the_load() {
    let cfg = common::config(&[0.0]);
    let p = sinew_exo::experiment::prepare(&cfg).unwrap();
    let h = &p.deleva_setup;
    let u = load_carriage::unloaded(h).unwrap();
    let l = load_carriage::human_carries(h, &sinew_exo::experiment::torso_payload(&cfg)).unwrap();
    let vf = p.trial.vertical_by_side().unwrap();
    let mut n = 0;
    for c in ["pelvis_tx", "pelvis_ty", "pelvis_tz"] {
        let (a, b) = (u.torque(c).unwrap(), l.torque(c).unwrap());
        for f in 0..a.len() {
            let s = vf.shares(u.times_s[f]);
            if s[0] + s[1] > 0.0 && h.grf.samples[f].iter().any(|x| x.force.y > 1.0) {
                assert!((a[f] - b[f]).abs() < 1e-8, "{c} at {}: {} vs {}", u.times_s[f], a[f], b[f]);
                n += 1;
            }
        }
    }
    assert!(n > 300);
    // And the leg moments do change (by the load's share of the ground force).
    let st = load_carriage::joint_stats(&l, "ankle_angle_r", p.cycle_s[0], p.cycle_s[1]).unwrap();
    let su = load_carriage::joint_stats(&u, "ankle_angle_r", p.cycle_s[0], p.cycle_s[1]).unwrap();
    assert!(st.torque.min < su.torque.min - 10.0);
}
