//! The paper's muscle law (Eqs. 1–2) as an actuator: a flexor/extensor
//! pair is a joint PD law, holds a pendulum where the closed-form
//! equilibrium says, and saturates at w·r·F_max.

use sinew_exo::paper_muscle::{LinearPathMuscle, PaperMuscle, f_max_from_pcsa};
use sinew_id::forward_dynamics::MultibodySystem;
use sinew_id::integrators::{Dopri5, Flow};
use sinew_model::*;

use crate::common;

fn pair(p: f64, d: f64, f_max: f64, w: f64, r: f64) -> (LinearPathMuscle, LinearPathMuscle) {
    let m = PaperMuscle::new("m", p, d, f_max, w).unwrap();
    let ext = LinearPathMuscle { muscle: m.clone(), coordinate: 0, moment_arm_m: r, length_at_zero_m: 0.3, q0: 0.0 };
    let flx = LinearPathMuscle { muscle: m, coordinate: 0, moment_arm_m: -r, length_at_zero_m: 0.3, q0: 0.0 };
    (ext, flx)
}

#[test]
fn pair_is_joint_pd_while_unsaturated() {
    let (p, d, r) = (2.0e5, 3.0e3, 0.04);
    let (ext, flx) = pair(p, d, 1e9, 1.0, r);
    let mut n = 0;
    for i in 0..50 {
        let x = i as f64 * 0.37;
        let (q, qd, qdes, qddes) = (x.sin(), (1.3 * x).cos() * 2.0, (0.7 * x).sin() * 0.8, (0.4 * x).cos());
        let tau = ext.generalized_force(q, qd, qdes, qddes) + flx.generalized_force(q, qd, qdes, qddes);
        let pd = r * r * (p * (qdes - q) + d * (qddes - qd));
        // Only one muscle of the pair is stretched; the law is PD when the
        // damping does not push its tension below zero.
        let stretched = if qdes > q { &ext } else { &flx };
        let t1 = stretched.muscle.raw_tension(stretched.length(q), -stretched.moment_arm_m * qd, stretched.length(qdes), -stretched.moment_arm_m * qddes);
        if t1 > 0.0 {
            assert!((tau - pd).abs() < 1e-9 * pd.abs().max(1.0), "{tau} vs {pd}");
            n += 1;
        } else {
            assert_eq!(tau, 0.0);
        }
    }
    assert!(n > 20);
}

fn settle(model: &Model, ext: &LinearPathMuscle, flx: &LinearPathMuscle, q_des: f64) -> f64 {
    let mut sys = MultibodySystem::new(model, |_, q, qd, tau| {
        tau[0] = ext.generalized_force(q[0], qd[0], q_des, 0.0) + flx.generalized_force(q[0], qd[0], q_des, 0.0) - 2.0 * qd[0];
    });
    let mut last = 0.0;
    Dopri5::with_tolerances(1e-10, 1e-12)
        .integrate(&mut sys, 0.0, &[0.0, 0.0], 20.0, &[], |_, y| {
            last = y[0];
            Flow::Continue
        })
        .unwrap();
    last
}

/// Holding a pendulum (m = 3 kg at l = 0.25 m) at q_d = 0.8 rad: the
/// equilibrium solves r² P (q_d − q) = m g l sin q (Newton). Asked for
/// q_d = 2 rad with a 50 % output weight, the stretched muscle saturates
/// (P r (q_d − q) > F_max) and the pendulum hangs where the saturated
/// torque holds it: sin q = w r F_max / (m g l).
#[test]
fn holds_and_saturates_at_closed_form_equilibria() {
    let (m, l, g) = (3.0, 0.25, 9.80665);
    let model = common::pendulum(m, l, 0.0);
    let (p, d, r) = (1.0e4, 500.0, 0.05);
    let f_max = f_max_from_pcsa(6e-4, 0.3e6); // 180 N
    let q_des = 0.8;
    let (ext, flx) = pair(p, d, f_max, 1.0, r);
    let k = r * r * p;
    let mut q = q_des;
    for _ in 0..50 {
        let f = k * (q_des - q) - m * g * l * q.sin();
        let df = -k - m * g * l * q.cos();
        q -= f / df;
    }
    // Unsaturated at equilibrium: tension P (L − L_d) < F_max.
    assert!(p * r * (q_des - q) < f_max);
    let got = settle(&model, &ext, &flx, q_des);
    assert!((got - q).abs() < 1e-6, "{got} vs {q}");
    // Output weight 50 %: max torque 0.5·0.05·180 = 4.5 N·m < m g l = 7.35 N·m.
    let (ext, flx) = pair(p, d, f_max, 0.5, r);
    let q_sat = (0.5 * r * f_max / (m * g * l)).asin();
    assert!(p * r * (2.0 - q_sat) > f_max);
    let got = settle(&model, &ext, &flx, 2.0);
    assert!((got - q_sat).abs() < 1e-6, "{got} vs {q_sat}");
}
