//! Forward dynamics: against OpenSim 4.6, FD∘ID = identity, energy
//! conservation, and the pendulum's closed-form period.

use std::path::PathBuf;

use nalgebra::Vector3;
use sinew_id::InverseDynamics;
use sinew_id::forward_dynamics::{self as fd, ForwardDynamics, MultibodySystem};
use sinew_id::integrators::{self, Dopri5, Flow, OdeSystem};
use sinew_model::*;

use crate::common;

fn data(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(p)
}

/// Deterministic pseudo-random numbers (SplitMix64) in [lo, hi).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn random_q(model: &Model, rng: &mut Rng) -> Vec<f64> {
    model
        .coordinates()
        .iter()
        .map(|c| {
            let lo = c.range[0].max(c.default_value - 1.0);
            let hi = c.range[1].min(c.default_value + 1.0);
            rng.uniform(lo, hi)
        })
        .collect()
}

fn models() -> Vec<(String, Model)> {
    let deleva = sinew_exo::anthropometry::build(1.75, 75.0, sinew_exo::anthropometry::Sex::Male).unwrap().model;
    vec![
        ("gait10dof18musc".into(), sinew_io::osim::load(&data("models/gait10dof18musc/subject01.osim")).unwrap()),
        ("gait2392".into(), sinew_io::osim::load(&data("models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim")).unwrap()),
        ("deleva".into(), deleva),
    ]
}

/// q̈ = FD(q, q̇, τ) then ID(q, q̇, q̈) = τ, on random states, with an
/// external force on a distal body; and the reverse, τ = ID(q̈) then
/// FD(τ) = q̈.
#[test]
fn fd_after_id_is_identity() {
    let mut rng = Rng(42);
    for (name, model) in models() {
        let nq = model.nq();
        let mut fdyn = ForwardDynamics::new(&model);
        let mut id = InverseDynamics::new(&model);
        let foot = model.body_index("calcn_r").unwrap();
        let f_ext = Vector3::new(30.0, 700.0, -20.0);
        let local = Vector3::new(0.1, -0.02, 0.01);
        let mut worst: f64 = 0.0;
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            let qd: Vec<f64> = (0..nq).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let tau: Vec<f64> = (0..nq).map(|_| rng.uniform(-80.0, 80.0)).collect();
            let mut qdd = vec![0.0; nq];
            fdyn.accelerations(&model, &q, &qd, &tau, &mut qdd, |id| id.add_force_at_body_point(foot, &local, &f_ext)).unwrap();
            id.set_state(&model, &q, &qd, &qdd).unwrap();
            id.clear_loads();
            id.add_force_at_body_point(foot, &local, &f_ext);
            let mut back = vec![0.0; nq];
            id.solve(&model, &mut back);
            for c in 0..nq {
                let e = (back[c] - tau[c]).abs() / tau[c].abs().max(1.0);
                worst = worst.max(e);
            }
            // Reverse: random accelerations through ID then FD.
            let qdd0: Vec<f64> = (0..nq).map(|_| rng.uniform(-20.0, 20.0)).collect();
            let mut t = vec![0.0; nq];
            id.rnea(&model, &q, &qd, &qdd0, &mut t).unwrap();
            let mut qdd1 = vec![0.0; nq];
            fdyn.accelerations(&model, &q, &qd, &t, &mut qdd1, |_| {}).unwrap();
            for c in 0..nq {
                worst = worst.max((qdd1[c] - qdd0[c]).abs() / qdd0[c].abs().max(1.0));
            }
        }
        eprintln!("{name}: worst relative FD∘ID error {worst:e}");
        // Measured ≤ 4e-11 (Cholesky of mass matrices with condition numbers
        // up to ~1e6); 1e-9 leaves room for other platforms' rounding.
        assert!(worst < 1e-9, "{name}: worst relative FD∘ID error {worst:e}");
    }
}

/// With some coordinates prescribed, the free accelerations satisfy
/// the free rows of ID exactly, and the prescribed ones are untouched.
#[test]
fn prescribed_coordinates() {
    let mut rng = Rng(7);
    for (name, model) in models() {
        let nq = model.nq();
        // Prescribe the pelvis (first three/six coordinates of these models).
        let pres: Vec<sinew_model::CoordIndex> = (0..nq).filter(|&c| model.coordinates()[c].name.starts_with("pelvis")).map(sinew_model::CoordIndex).collect();
        let mut fdyn = ForwardDynamics::with_prescribed(&model, &pres).unwrap();
        let mut id = InverseDynamics::new(&model);
        for _ in 0..10 {
            let q = random_q(&model, &mut rng);
            let qd: Vec<f64> = (0..nq).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let tau: Vec<f64> = (0..nq).map(|_| rng.uniform(-50.0, 50.0)).collect();
            let mut qdd: Vec<f64> = (0..nq).map(|_| rng.uniform(-5.0, 5.0)).collect();
            let given = qdd.clone();
            fdyn.accelerations(&model, &q, &qd, &tau, &mut qdd, |_| {}).unwrap();
            let mut back = vec![0.0; nq];
            id.rnea(&model, &q, &qd, &qdd, &mut back).unwrap();
            for c in 0..nq {
                if pres.contains(&sinew_model::CoordIndex(c)) {
                    assert_eq!(qdd[c], given[c]);
                } else {
                    assert!((back[c] - tau[c]).abs() < 1e-8 * tau[c].abs().max(1.0), "{name} {}: {} vs {}", model.coordinates()[c].name, back[c], tau[c]);
                }
            }
        }
    }
    assert!(ForwardDynamics::with_prescribed(&models()[0].1, &[CoordIndex(99)]).is_err());
}

/// Sinew's M(q) and q̈ = −M⁻¹ b(q, q̇) against OpenSim 4.6 (all forces off,
/// only gravity): `tests/data/exo/opensim46_fd_ref.json` from
/// `tools/opensim_ref/exo_refs.py`, including the de Leva model as exported
/// to `.osim` by `osim_export` (so the export is checked too).
#[test]
fn matches_opensim_forward_dynamics() {
    let text = std::fs::read_to_string(data("exo/opensim46_fd_ref.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    // The committed .osim must be what the builder produces now.
    let built = sinew_exo::anthropometry::build(1.75, 75.0, sinew_exo::anthropometry::Sex::Male).unwrap();
    for m in v["models"].as_array().unwrap() {
        let path = m["model"].as_str().unwrap();
        let model = sinew_io::osim::load(&data(path.trim_start_matches("tests/data/"))).unwrap();
        if path.contains("deleva") {
            for (a, b) in model.bodies().iter().zip(built.model.bodies()) {
                assert_eq!(a.name, b.name);
                assert!((a.mass_kg - b.mass_kg).abs() < 1e-12 && (a.mass_center_m - b.mass_center_m).norm() < 1e-12, "{}", a.name);
                assert!((a.inertia_com - b.inertia_com).norm() < 1e-12, "{}", a.name);
            }
        }
        let names: Vec<&str> = m["coordinates"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
        let idx: Vec<sinew_model::CoordIndex> = names.iter().map(|n| model.coordinate_index(n).unwrap()).collect();
        let nq = model.nq();
        assert_eq!(nq, names.len(), "{path}");
        let mut fdyn = ForwardDynamics::new(&model);
        let mut worst_a: f64 = 0.0;
        let mut worst_m: f64 = 0.0;
        for s in m["samples"].as_array().unwrap() {
            let get = |k: &str| -> Vec<f64> { s[k].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };
            let (qo, qdo, qddo) = (get("q"), get("qd"), get("qdd"));
            let mut q = vec![0.0; nq];
            let mut qd = vec![0.0; nq];
            for (k, &c) in idx.iter().enumerate() {
                q[c] = qo[k];
                qd[c] = qdo[k];
            }
            let mut qdd = vec![0.0; nq];
            fdyn.accelerations(&model, &q, &qd, &vec![0.0; nq], &mut qdd, |_| {}).unwrap();
            for (k, &c) in idx.iter().enumerate() {
                worst_a = worst_a.max((qdd[c] - qddo[k]).abs() / qddo[k].abs().max(1.0));
            }
            let mass = fdyn.mass_matrix();
            let mo = s["mass"].as_array().unwrap();
            for (i, &ci) in idx.iter().enumerate() {
                for (j, &cj) in idx.iter().enumerate() {
                    let r = mo[i][j].as_f64().unwrap();
                    worst_m = worst_m.max((mass[(ci.0, cj.0)] - r).abs());
                }
            }
        }
        // Measured: |ΔM| ≤ 2e-13, Δq̈ ≤ 2e-12 relative (rounding, amplified by
        // the conditioning of M: toe inertias ~1e-4 kg·m² next to 70 kg).
        eprintln!("{path}: |ΔM| {worst_m:e}, relative Δq̈ {worst_a:e}");
        assert!(worst_m < 1e-11, "{path}: mass matrix differs by {worst_m:e}");
        assert!(worst_a < 1e-10, "{path}: accelerations differ by {worst_a:e} (relative)");
    }
}

/// A free-falling, spinning gait10dof model (no contact, no damping):
/// kinetic + potential energy is constant to the integrator's accuracy.
/// The de Leva model with its passive joint springs and stiff range
/// limits (damping removed) conserves T + V_gravity + V_springs.
#[test]
fn passive_undamped_systems_conserve_energy() {
    let g = Vector3::new(0.0, -9.80665, 0.0);
    // gait10dof: muscles ignored, all joints free.
    let model = sinew_io::osim::load(&data("models/gait10dof18musc/subject01.osim")).unwrap();
    let nq = model.nq();
    let mut rng = Rng(3);
    let q0: Vec<f64> = model.default_q();
    let qd0: Vec<f64> = (0..nq).map(|_| rng.uniform(-1.5, 1.5)).collect();
    let (t0, v0) = fd::mechanical_energy(&model, &q0, &qd0, &g).unwrap();
    let mut sys = MultibodySystem::new(&model, |_, _, _, _| {});
    let y0: Vec<f64> = q0.iter().chain(&qd0).copied().collect();
    let mut max_drift: f64 = 0.0;
    let e0 = t0 + v0;
    let stats = Dopri5::with_tolerances(1e-11, 1e-12)
        .integrate(&mut sys, 0.0, &y0, 1.0, &[0.25, 0.5, 0.75], |_, y| {
            let (t, v) = fd::mechanical_energy(&model, &y[..nq], &y[nq..], &g).unwrap();
            max_drift = max_drift.max((t + v - e0).abs());
            Flow::Continue
        })
        .unwrap();
    // Energy ~ 10³ J (fall of ~5 m of a 72.6 kg body); relative 1e-8.
    eprintln!("gait10dof: energy {e0} J, drift {max_drift:e} J, {} steps", stats.steps);
    assert!(max_drift < 1e-8 * (t0.abs() + v0.abs()), "gait10dof drift {max_drift:e} J of {e0} J ({} steps)", stats.steps);

    // de Leva model with springs and limits, pelvis free.
    let a = sinew_exo::anthropometry::build(1.75, 75.0, sinew_exo::anthropometry::Sex::Male).unwrap();
    let m = &a.model;
    let passive = a.passive.undamped();
    let nq = m.nq();
    let mut q0 = m.default_q();
    // Start the right knee 10° past its extension limit and the hip at 100°.
    q0[m.coordinate_index("knee_angle_r").unwrap()] = 10f64.to_radians();
    q0[m.coordinate_index("hip_flexion_l").unwrap()] = 100f64.to_radians();
    let qd0: Vec<f64> = (0..nq).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let energy = |q: &[f64], qd: &[f64]| {
        let (t, v) = fd::mechanical_energy(m, q, qd, &g).unwrap();
        t + v + passive.potential(q)
    };
    let e0 = energy(&q0, &qd0);
    let p2 = passive.clone();
    let mut sys = MultibodySystem::new(m, move |_, q, qd, tau| p2.add_torques(q, qd, tau));
    let y0: Vec<f64> = q0.iter().chain(&qd0).copied().collect();
    let mut max_drift: f64 = 0.0;
    let mut hit_limit = false;
    let kr = m.coordinate_index("knee_angle_r").unwrap();
    Dopri5::with_tolerances(1e-11, 1e-12)
        .integrate(&mut sys, 0.0, &y0, 0.5, &[], |_, y| {
            max_drift = max_drift.max((energy(&y[..nq], &y[nq..]) - e0).abs());
            hit_limit |= y[kr] > 0.0;
            Flow::Continue
        })
        .unwrap();
    assert!(hit_limit);
    // The limit spring's potential has a discontinuous second derivative at
    // the limit; the error-controlled steps still hold the energy to 1e-7.
    eprintln!("de Leva: energy {e0} J, drift {max_drift:e} J");
    assert!(max_drift < 1e-7 * e0.abs(), "de Leva drift {max_drift:e} J of {e0} J");
}

/// Period from the zero crossings of θ̇ (every half period), each located
/// by the secant method on single Dormand–Prince steps from the step start.
fn measure_period<S: OdeSystem>(sys: &mut S, y0: &[f64], t_end: f64) -> f64 {
    let mut hist: Vec<(f64, Vec<f64>)> = Vec::new();
    Dopri5::with_tolerances(1e-12, 1e-13)
        .integrate(sys, 0.0, y0, t_end, &[], |t, y| {
            hist.push((t, y.to_vec()));
            Flow::Continue
        })
        .unwrap();
    let mut crossings = Vec::new();
    let mut scratch = integrators::Dopri5Scratch::new(2);
    for w in hist.windows(2) {
        let (ta, ya) = (&w[0].0, &w[0].1);
        let (tb, yb) = (&w[1].0, &w[1].1);
        if ya[1] != 0.0 && ya[1].signum() != yb[1].signum() && *ta > 0.0 {
            // θ̇(ta + δ) by one DP step of size δ from (ta, ya).
            let mut f = |d: f64, sys: &mut S| -> f64 {
                let mut out = vec![0.0; 2];
                let mut k1 = vec![0.0; 2];
                sys.rhs(*ta, ya, &mut k1).unwrap();
                scratch.set_k1(&k1);
                integrators::dopri5_step(sys, *ta, ya, d, &mut scratch, &mut out).unwrap();
                out[1]
            };
            let (mut d0, mut d1) = (0.0, tb - ta);
            let (mut f0, mut f1) = (ya[1], yb[1]);
            for _ in 0..50 {
                let d2 = d1 - f1 * (d1 - d0) / (f1 - f0);
                d0 = d1;
                f0 = f1;
                d1 = d2;
                f1 = f(d1, sys);
                if f1.abs() < 1e-15 || (d1 - d0).abs() < 1e-15 {
                    break;
                }
            }
            crossings.push(ta + d1);
        }
    }
    assert!(crossings.len() >= 3, "{crossings:?}");
    // Crossings of θ̇ are half a period apart.
    let n = crossings.len() - 1;
    2.0 * (crossings[n] - crossings[0]) / n as f64
}

#[test]
fn pendulum_period_matches_closed_form() {
    let g = 9.80665;
    // Point mass, L = 1 m: large amplitude (2.5 rad) against the elliptic-integral period.
    for (m, l, ic, th0) in [(2.0, 1.0, 0.0, 2.5), (1.5, 0.8, 0.04, 1.0)] {
        let model = common::pendulum(m, l, ic);
        let leq = (ic + m * l * l) / (m * l);
        let exact = fd::pendulum_period_s(leq, g, th0);
        let mut sys = MultibodySystem::new(&model, |_, _, _, _| {});
        let t = measure_period(&mut sys, &[th0, 0.0], 3.2 * exact);
        eprintln!("pendulum amplitude {th0}: period {t} s, exact {exact} s");
        assert!((t - exact).abs() < 1e-9 * exact, "amplitude {th0}: {t} vs {exact}");
    }
    // Small amplitude: T → 2π √(L/g) (1 + θ₀²/16 + …).
    let model = common::pendulum(1.0, 1.0, 0.0);
    let th0 = 0.01;
    let mut sys = MultibodySystem::new(&model, |_, _, _, _| {});
    let t = measure_period(&mut sys, &[th0, 0.0], 6.5);
    let t0 = 2.0 * std::f64::consts::PI * (1.0 / g).sqrt();
    assert!((t / t0 - 1.0 - th0 * th0 / 16.0).abs() < 1e-9, "{t} vs {t0}");
}

/// RK4 on the pendulum: error against a tight Dormand–Prince solution
/// falls by 2⁴ = 16 when the step halves.
#[test]
fn rk4_is_fourth_order() {
    let model = common::pendulum(1.0, 1.0, 0.0);
    let y0 = [1.2, 0.0];
    let mut reference = 0.0;
    let mut sys = MultibodySystem::new(&model, |_, _, _, _| {});
    Dopri5::with_tolerances(1e-13, 1e-14)
        .integrate(&mut sys, 0.0, &y0, 2.0, &[], |_, y| {
            reference = y[0];
            Flow::Continue
        })
        .unwrap();
    let mut err = |h: f64| {
        let mut last = 0.0;
        integrators::rk4(&mut sys, 0.0, &y0, 2.0, h, &[], |_, y| {
            last = y[0];
            Flow::Continue
        })
        .unwrap();
        (last - reference).abs()
    };
    let (e1, e2) = (err(0.02), err(0.01));
    let r = e1 / e2;
    eprintln!("RK4 error ratio {r}");
    assert!((r - 16.0).abs() < 1.5, "ratio {r} ({e1:e}, {e2:e})");
}
