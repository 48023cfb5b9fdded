//! The single-joint model of the paper's Fig. 11–12: Eq. 3, the limit
//! T_hm → 0, and the critical gain checked against a time-domain
//! simulation of the same loop written directly as an ODE.

use nalgebra::Complex;
use sinew_exo::stability::{ControlHardware, Gains, SingleJoint, paper_eq3};
use sinew_id::integrators::{Dopri5, Flow, OdeSystem};

fn knee(with_lags: bool) -> SingleJoint {
    SingleJoint {
        inertia_kgm2: 0.40,
        joint_damping_nms: 0.5,
        gravity_stiffness_nm_per_rad: 9.3,
        coupling_stiffness_nm_per_rad: 2600.0,
        coupling_damping_nms: 28.0,
        hardware: ControlHardware::default(),
        with_lags,
    }
}

/// With an ideal actuator and sensor, no damping in the coupling and no
/// gravity, q/q_h is the paper's Eq. 3 with K_L = K_p / (1 + K_p).
#[test]
fn ideal_loop_is_paper_eq3() {
    let sj = SingleJoint { coupling_damping_nms: 0.0, gravity_stiffness_nm_per_rad: 0.0, ..knee(false) };
    for kp in [0.0, 0.5, 3.0, 40.0] {
        let g = Gains { kp, kd_s: 0.0 };
        let kl = kp / (1.0 + kp);
        for w in [0.5, 6.0, 30.0, 200.0] {
            let a = sj.tracking_response(g, w);
            let b = paper_eq3(sj.coupling_stiffness_nm_per_rad, kl, sj.inertia_kgm2, sj.joint_damping_nms, w);
            assert!((a - b).norm() < 1e-12 * b.norm().max(1.0), "kp {kp}, ω {w}: {a} vs {b}");
        }
        // Stable for every gain (Routh–Hurwitz and the roots agree).
        assert!(sj.is_stable(g));
        assert!(sj.max_real_pole(g) < 0.0);
    }
}

/// T_hm/q_h = H (1 − q/q_h) → (J s² + b s)/(1 + K_p) for large K_p: the
/// interaction torque falls as 1/(1 + K_p) and q → q_h (Eq. 3, K_L → 1).
#[test]
fn interaction_vanishes_as_one_over_one_plus_kp() {
    let sj = SingleJoint { coupling_damping_nms: 0.0, gravity_stiffness_nm_per_rad: 0.0, ..knee(false) };
    let w = 2.0 * std::f64::consts::PI * 1.0; // gait's fundamental ≈ 1 Hz
    let s = Complex::new(0.0, w);
    let plant = (s * s * sj.inertia_kgm2 + s * sj.joint_damping_nms).norm();
    let mut last = f64::INFINITY;
    for kp in [1.0, 10.0, 100.0, 1e4] {
        let t = sj.interaction_response(Gains { kp, kd_s: 0.0 }, w).norm();
        assert!(t < last);
        last = t;
        if kp >= 100.0 {
            assert!((t * (1.0 + kp) / plant - 1.0).abs() < 1e-2, "kp {kp}: {} vs {plant}", t * (1.0 + kp));
        }
        assert!((sj.tracking_response(Gains { kp, kd_s: 0.0 }, w) - 1.0).norm() < 2.0 / (1.0 + kp));
    }
}

/// The loop of `SingleJoint` written directly as an ODE (states q, q̇, T̂,
/// a, ȧ; human at rest, q_h = 0):
/// J q̈ = −b q̇ − k_g q + T_hm + a,  T_hm = −K_h q − B_h q̇,
/// τ_s dT̂/dt = T_hm − T̂,  u = K_p T̂ + K_d (T_hm − T̂)/τ_s + k_g q,
/// ä = ω_a² (u − a) − 2 ζ ω_a ȧ.
struct Loop {
    sj: SingleJoint,
    g: Gains,
}

impl OdeSystem for Loop {
    type Error = sinew_exo::ExoError;
    fn dim(&self) -> usize {
        5
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> sinew_exo::Result<()> {
        let s = &self.sj;
        let (q, v, th, a, ad) = (y[0], y[1], y[2], y[3], y[4]);
        let t_hm = -s.coupling_stiffness_nm_per_rad * q - s.coupling_damping_nms * v;
        let ts = s.hardware.tau_s();
        let w = s.hardware.omega_a();
        let z = s.hardware.actuator_damping_ratio;
        let u = self.g.kp * th + self.g.kd_s * (t_hm - th) / ts + s.gravity_stiffness_nm_per_rad * q;
        dy[0] = v;
        dy[1] = (-s.joint_damping_nms * v - s.gravity_stiffness_nm_per_rad * q + t_hm + a) / s.inertia_kgm2;
        dy[2] = (t_hm - th) / ts;
        dy[3] = ad;
        dy[4] = w * w * (u - a) - 2.0 * z * w * ad;
        Ok(())
    }
}

fn amplitude_growth(sj: SingleJoint, g: Gains) -> f64 {
    let mut sys = Loop { sj, g };
    let y0 = [0.01, 0.0, 0.0, 0.0, 0.0];
    let (mut early, mut late) = (0.0f64, 0.0f64);
    Dopri5::with_tolerances(1e-9, 1e-12)
        .integrate(&mut sys, 0.0, &y0, 6.0, &[], |t, y| {
            if (0.5..1.5).contains(&t) {
                early = early.max(y[0].abs());
            }
            if t >= 5.0 {
                late = late.max(y[0].abs());
            }
            Flow::Continue
        })
        .unwrap();
    late / early
}

/// The critical gain from Routh–Hurwitz on the characteristic polynomial
/// separates decaying from growing free responses of the loop simulated in
/// the time domain, and a pole crosses the imaginary axis there.
#[test]
fn critical_gain_matches_time_domain() {
    let sj = knee(true);
    let kd = 0.005;
    let kc = sj.critical_kp(kd, 1e4).expect("a finite critical gain with lags");
    assert!(kc > 1.0 && kc < 100.0, "{kc}");
    let below = Gains { kp: 0.9 * kc, kd_s: kd * 0.9 * kc };
    let above = Gains { kp: 1.1 * kc, kd_s: kd * 1.1 * kc };
    assert!(sj.max_real_pole(below) < 0.0 && sj.max_real_pole(above) > 0.0);
    let at = sj.max_real_pole(Gains { kp: kc, kd_s: kd * kc });
    assert!(at.abs() < 1e-4, "max real pole at the critical gain: {at}");
    let gb = amplitude_growth(sj, below);
    let ga = amplitude_growth(sj, above);
    assert!(gb < 0.5, "below the critical gain the response should decay: ×{gb}");
    assert!(ga > 2.0, "above the critical gain the response should grow: ×{ga}");
    // Without lags there is no critical gain.
    assert_eq!(knee(false).critical_kp(kd, 1e4), None);
}
