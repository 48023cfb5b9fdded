//! The human–exoskeleton co-simulation: the interaction torque is the
//! cuffs' generalised force, both integrators agree, the walking
//! interaction torque falls as 1/(1 + K_p) (Eq. 3), and the linearised
//! critical gain predicts where walking goes unstable.

use crate::common;

use sinew_exo::cosim::{self, CoSim, GroundShares, HumanMotion};
use sinew_exo::stability::Gains;
use sinew_id::InverseDynamics;
use sinew_id::integrators::{self, Flow};

/// `T_hm` of every exoskeleton coordinate equals minus the change of the
/// exoskeleton's inverse dynamics when the cuff forces are applied
/// (`ID = M q̈ + b − Jᵀ f`), at states away from alignment.
#[test]
fn interaction_torque_is_generalized_cuff_force() {
    let cfg = common::config(&[0.0]);
    let d = sinew_exo::anthropometry::build(1.75, 75.0, sinew_exo::anthropometry::Sex::Male).unwrap();
    let exo = cosim::build_exoskeleton(&d, &cfg.exo, None).unwrap();
    let mut qh = d.model.default_q();
    for (n, v) in [("hip_flexion_r", 0.3), ("knee_angle_r", -0.6), ("ankle_angle_r", 0.1), ("hip_flexion_l", -0.2), ("pelvis_tilt", 0.1)] {
        qh[d.model.coordinate_index(n).unwrap()] = v;
    }
    let motion = HumanMotion::frozen(&qh);
    let shares = GroundShares::None;
    let mut sim = CoSim::new(&d.model, &motion, &exo, &shares, Gains { kp: 0.0, kd_s: 0.0 }).unwrap();
    let mut y = sim.aligned_state(0.0).unwrap();
    // Misalign the exoskeleton and give it velocities.
    for (k, dq) in [0.05, -0.08, 0.1, 0.02, 0.04, -0.03].iter().enumerate() {
        y[k] += dq;
        y[6 + k] = 0.5 - k as f64 * 0.2;
    }
    let s = sim.sample(0.0, &y).unwrap();
    let m = &exo.model;
    let mut q = m.default_q();
    let mut qd = vec![0.0; m.nq()];
    for &(e, h) in &exo.prescribed {
        q[e] = qh[h];
    }
    for (k, &(e, _)) in exo.joints.iter().enumerate() {
        q[e] = y[k];
        qd[e] = y[6 + k];
    }
    let zero = vec![0.0; m.nq()];
    let mut id = InverseDynamics::new(m);
    let (mut t0, mut t1) = (vec![0.0; m.nq()], vec![0.0; m.nq()]);
    id.rnea(m, &q, &qd, &zero, &mut t0).unwrap();
    id.set_state(m, &q, &qd, &zero).unwrap();
    id.clear_loads();
    let mut any = 0.0f64;
    for (i, c) in exo.cuffs.iter().enumerate() {
        let f = s.cuff_force_n[i];
        any = any.max(f.norm());
        id.add_force_at_body_point(c.exo_body, &c.exo_point_m, &f);
    }
    id.solve(m, &mut t1);
    assert!(any > 10.0, "cuffs should be loaded, max {any} N");
    for (k, &(e, _)) in exo.joints.iter().enumerate() {
        let want = t0[e] - t1[e];
        assert!((s.t_hm[k] - want).abs() < 1e-9 * want.abs().max(1.0), "{}: {} vs {want}", m.coordinates()[e].name, s.t_hm[k]);
    }
}

/// RK4 with a 0.1 ms step and the error-controlled Dormand–Prince
/// integrator give the same walking co-simulation state after 0.3 s.
#[test]
fn integrators_agree() {
    let cfg = common::config(&[0.0]);
    let p = sinew_exo::experiment::prepare(&cfg).unwrap();
    let exo = cosim::build_exoskeleton(&p.deleva, &cfg.exo, Some(&sinew_exo::experiment::exo_load(&cfg, &p.deleva))).unwrap();
    let motion = HumanMotion::from_trajectory(&p.deleva_setup.traj).unwrap();
    let shares = GroundShares::Measured(p.trial.vertical_by_side().unwrap());
    let g = Gains { kp: 3.0, kd_s: 0.015 };
    let (t0, t1) = (0.6, 0.9);
    let mut sim = CoSim::new(&p.deleva_setup.model, &motion, &exo, &shares, g).unwrap();
    let y0 = sim.aligned_state(t0).unwrap();
    let mut a = Vec::new();
    integrators::rk4(&mut sim, t0, &y0, t1, 1e-4, &[], |_, y| {
        a = y.to_vec();
        Flow::Continue
    })
    .unwrap();
    let mut b = Vec::new();
    let mut tight = cosim::cosim_integrator();
    tight.rtol = 1e-9;
    tight.atol = 1e-11;
    tight
        .integrate(&mut sim, t0, &y0, t1, &[], |_, y| {
            b = y.to_vec();
            Flow::Continue
        })
        .unwrap();
    // Joint angles and rates: measured ≤ 1e-10 relative; sensor and actuator
    // torques ≤ 1e-7; actuator torque rates ≤ 2e-5 (the stance load follows
    // the linearly interpolated force plate data, so the right-hand side has
    // kinks every 1/600 s that the fixed-step RK4 straddles).
    for i in 0..a.len() {
        let tol = if i < 12 {
            1e-9
        } else if i < 20 {
            1e-6
        } else {
            1e-4
        };
        let scale = a[i].abs().max(1.0);
        assert!((a[i] - b[i]).abs() < tol * scale, "state {i}: {} vs {}", a[i], b[i]);
    }
}

/// Walking with 20 kg on the exoskeleton: the RMS interaction torque over
/// the gait cycle falls as 1/(1 + K_p) (Eq. 3 with K_L = K_p/(1+K_p)),
/// the tracking error shrinks, and the back frame carries little of the
/// load's weight vertically.
#[test]
fn walking_interaction_falls_as_eq3_predicts() {
    let cfg = common::config(&[0.0]);
    let p = sinew_exo::experiment::prepare(&cfg).unwrap();
    let exo = cosim::build_exoskeleton(&p.deleva, &cfg.exo, Some(&sinew_exo::experiment::exo_load(&cfg, &p.deleva))).unwrap();
    let motion = HumanMotion::from_trajectory(&p.deleva_setup.traj).unwrap();
    let shares = GroundShares::Measured(p.trial.vertical_by_side().unwrap());
    let times = &p.deleva_setup.traj.times_s;
    let (t0, t1) = (0.3, p.cycle_s[1] + 0.05);
    let runs = cosim::sweep(&p.deleva_setup.model, &motion, &exo, &shares, &[0.0, 4.0], t0, t1, times).unwrap();
    let s0 = cosim::summarize(&runs[0], p.cycle_s[0], p.cycle_s[1]);
    let s4 = cosim::summarize(&runs[1], p.cycle_s[0], p.cycle_s[1]);
    assert!(!s0.diverged && !s4.diverged);
    for k in [0usize, 1, 3, 4] {
        // Hips and knees (actuated): within 10 % of the 1/(1 + K_p) law.
        let ratio = s4.rms_t_hm[k] / s0.rms_t_hm[k];
        assert!((ratio * 5.0 - 1.0).abs() < 0.1, "joint {k}: ratio {ratio} (expected 0.2)");
        assert!(s4.rms_error_rad[k] < s0.rms_error_rad[k]);
    }
    assert!(s0.rms_t_hm[0] > 5.0, "the uncontrolled exoskeleton should load the hip: {}", s0.rms_t_hm[0]);
    let weight = exo.total_mass_kg * 9.80665;
    assert!(s4.mean_back_vertical_n.abs() < 0.1 * weight, "back frame carries {} N of {weight} N", s4.mean_back_vertical_n);
}

/// The critical gain of the co-simulation linearised about a standing,
/// swing-like posture predicts the walking co-simulation's: stable at 0.8×,
/// unstable at 1.25×.
#[test]
fn linearized_critical_gain_predicts_walking() {
    let cfg = common::config(&[0.0]);
    let p = sinew_exo::experiment::prepare(&cfg).unwrap();
    let exo = cosim::build_exoskeleton(&p.deleva, &cfg.exo, Some(&sinew_exo::experiment::exo_load(&cfg, &p.deleva))).unwrap();
    let hm = &p.deleva_setup.model;
    let kc = cosim::linearized_critical_kp(hm, &hm.default_q(), &exo, 1e3).unwrap().expect("finite critical gain");
    let motion = HumanMotion::from_trajectory(&p.deleva_setup.traj).unwrap();
    let shares = GroundShares::Measured(p.trial.vertical_by_side().unwrap());
    let times = &p.deleva_setup.traj.times_s;
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let kd = cfg.exo.kd_per_kp_s;
    let growth = |kp: f64| {
        let r = cosim::run(hm, &motion, &exo, &shares, Gains { kp, kd_s: kd * kp }, t0, t1, times).unwrap();
        if r.diverged {
            return f64::INFINITY;
        }
        let m = |a: f64, b: f64| r.samples.iter().filter(|s| s.t_s >= a && s.t_s <= b).flat_map(|s| s.t_hm.clone()).fold(0.0f64, |x, v| x.max(v.abs()));
        m(t1 - 0.5, t1) / m(t0 + 0.1, t0 + 1.0)
    };
    let (below, above) = (growth(0.8 * kc), growth(1.25 * kc));
    assert!(below < sinew_exo::experiment::GROWTH_LIMIT, "K_p = {}: growth {below}", 0.8 * kc);
    assert!(above > sinew_exo::experiment::GROWTH_LIMIT, "K_p = {}: growth {above}", 1.25 * kc);
}
