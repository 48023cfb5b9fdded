//! The linearised single-joint human–exoskeleton model (the paper's
//! Fig. 11–12 and Eq. 3) and the stability of the zero-force controller.
//!
//! # Model
//!
//! One exoskeleton link (inertia `J` about its joint, joint damping `b`,
//! linearised gravity stiffness `k_g = m g l_c` for a hanging link) follows
//! a human segment whose angle `q_h` is an input. The two are coupled by
//! the strap/tissue impedance `H(s) = K_h + B_h s` (the paper's `K_h`), so
//! the human–machine torque is `T_hm = H (q_h − q)`. The controller is
//! the paper's `T_act = K_p T_hm + K_d Ṫ_hm + G(q)` with
//!
//! * `T_hm` measured through a first-order sensor filter `F(s) = 1/(τ_s s + 1)`,
//!   whose state also gives the derivative (`Ṫ ≈ s F T_hm`), so
//!   `C(s) = (K_p + K_d s) / (τ_s s + 1)`;
//! * the torque produced through second-order actuator dynamics
//!   `A(s) = ω_a² / (s² + 2ζ_a ω_a s + ω_a²)` (a motor with its current loop);
//! * the gravity term `G(q) = k_g q` commanded through the actuator too.
//!
//! Then `(J s² + b s + k_g) q = H (q_h − q) + A [C H (q_h − q) + k_g q]`, i.e.
//!
//! ```text
//!        q          H (1 + A C)
//!       ─── = ─────────────────────────────────────────
//!       q_h   J s² + b s + k_g (1 − A) + H (1 + A C)
//! ```
//!
//! With an ideal actuator and sensor (`A = 1`, `C = K_p`) this is the
//! paper's Eq. 3, `q/q_h = K_h G_a / (1 − K_L + K_h G_a)` with
//! `G_a = 1/(J s² + b s)` and `K_L = K_p / (1 + K_p)`: raising `K_p` drives
//! `K_L → 1`, `q → q_h` and `T_hm → 0` (tested), and the ideal loop is
//! stable for every `K_p > −1`. The actuator and sensor lags are what make
//! the gain finite: the closed-loop poles are the roots of
//!
//! ```text
//! P(s) = (J s² + b s + k_g) D_A D_C − ω_a² k_g D_C + H (D_A D_C + ω_a² N_C)
//! D_A = s² + 2ζ_a ω_a s + ω_a²,  D_C = τ_s s + 1,  N_C = K_p + K_d s
//! ```
//!
//! (degree 5). [`SingleJoint::is_stable`] applies the Routh–Hurwitz
//! criterion to `P`; [`SingleJoint::critical_kp`] bisects on `K_p` for the
//! first gain at which a pole crosses into the right half plane.

use nalgebra::{Complex, DMatrix};

/// A real polynomial, coefficients in ascending powers: `p(s) = Σ cₖ sᵏ`.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly(pub Vec<f64>);

impl Poly {
    pub fn new(c: &[f64]) -> Self {
        let mut p = Poly(c.to_vec());
        p.trim();
        p
    }

    fn trim(&mut self) {
        while self.0.len() > 1 && self.0.last() == Some(&0.0) {
            self.0.pop();
        }
    }

    pub fn degree(&self) -> usize {
        self.0.len().saturating_sub(1)
    }

    pub fn mul(&self, o: &Poly) -> Poly {
        let mut c = vec![0.0; self.0.len() + o.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in o.0.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(&c)
    }

    pub fn add(&self, o: &Poly) -> Poly {
        let n = self.0.len().max(o.0.len());
        let c: Vec<f64> = (0..n).map(|i| self.0.get(i).unwrap_or(&0.0) + o.0.get(i).unwrap_or(&0.0)).collect();
        Poly::new(&c)
    }

    pub fn scale(&self, k: f64) -> Poly {
        Poly::new(&self.0.iter().map(|c| c * k).collect::<Vec<_>>())
    }

    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        self.0.iter().rev().fold(Complex::new(0.0, 0.0), |acc, c| acc * s + c)
    }

    /// Roots, from the eigenvalues of the companion matrix of the
    /// polynomial in `σ = s / ω₀` with `ω₀ = |c₀/cₙ|^(1/n)` (balances the
    /// coefficients).
    pub fn roots(&self) -> Vec<Complex<f64>> {
        let n = self.degree();
        if n == 0 {
            return Vec::new();
        }
        let c = &self.0;
        let w0 = if c[0] != 0.0 { (c[0] / c[n]).abs().powf(1.0 / n as f64) } else { 1.0 };
        let w0 = if w0.is_finite() && w0 > 0.0 { w0 } else { 1.0 };
        // σ-polynomial coefficients: cₖ ω₀ᵏ, made monic.
        let sc: Vec<f64> = (0..=n).map(|k| c[k] * w0.powi(k as i32)).collect();
        let mut m = DMatrix::zeros(n, n);
        for k in 0..n {
            m[(0, k)] = -sc[n - 1 - k] / sc[n];
        }
        for i in 1..n {
            m[(i, i - 1)] = 1.0;
        }
        m.complex_eigenvalues().iter().map(|z| z * w0).collect()
    }

    /// Routh–Hurwitz: all roots strictly in the left half plane. A zero
    /// first-column entry (a root on or across the axis) counts as unstable.
    pub fn is_hurwitz(&self) -> bool {
        let n = self.degree();
        let c = &self.0;
        if n == 0 {
            return true;
        }
        let sign = c[n].signum();
        if c.iter().any(|v| v * sign <= 0.0) {
            return false;
        }
        // Rows of the Routh array, highest power first.
        let hi: Vec<f64> = (0..=n).rev().step_by(2).map(|k| c[k] * sign).collect();
        let lo: Vec<f64> = (0..n).rev().step_by(2).map(|k| c[k] * sign).collect();
        let (mut r0, mut r1) = (hi, lo);
        for _ in 0..n {
            if r1.is_empty() {
                break;
            }
            let p = r1[0];
            if !(p > 0.0) {
                return false;
            }
            let mut next = Vec::with_capacity(r0.len());
            for k in 0..r0.len().saturating_sub(1) {
                let a = r0.get(k + 1).copied().unwrap_or(0.0);
                let b = r1.get(k + 1).copied().unwrap_or(0.0);
                next.push((p * a - r0[0] * b) / p);
            }
            while next.last() == Some(&0.0) && next.len() > 1 {
                next.pop();
            }
            if next.is_empty() {
                break;
            }
            r0 = r1;
            r1 = next;
        }
        true
    }
}

/// Controller gains: `T_act = K_p T_hm + K_d Ṫ_hm + G(q)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct Gains {
    pub kp: f64,
    /// `K_d`, s.
    pub kd_s: f64,
}

/// Second-order actuator torque dynamics and the sensor filter.
///
/// Defaults: 40 Hz actuator torque bandwidth with damping ratio 0.7 (a
/// geared electric motor under current/torque control) and a 200 Hz
/// interaction-torque sensor filter — our choices; the paper gives none.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlHardware {
    /// Actuator torque bandwidth (natural frequency), Hz.
    pub actuator_bandwidth_hz: f64,
    pub actuator_damping_ratio: f64,
    /// Interaction-torque sensor filter cut-off, Hz (`τ_s = 1/(2π f)`).
    pub sensor_cutoff_hz: f64,
}

impl Default for ControlHardware {
    fn default() -> Self {
        Self { actuator_bandwidth_hz: 40.0, actuator_damping_ratio: 0.7, sensor_cutoff_hz: 200.0 }
    }
}

impl ControlHardware {
    pub fn omega_a(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.actuator_bandwidth_hz
    }
    pub fn tau_s(&self) -> f64 {
        1.0 / (2.0 * std::f64::consts::PI * self.sensor_cutoff_hz)
    }
}

/// The single-joint model (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingleJoint {
    pub inertia_kgm2: f64,
    pub joint_damping_nms: f64,
    pub gravity_stiffness_nm_per_rad: f64,
    pub coupling_stiffness_nm_per_rad: f64,
    pub coupling_damping_nms: f64,
    pub hardware: ControlHardware,
    /// `false`: ideal actuator and sensor (`A = 1`, `C = K_p + K_d s`).
    pub with_lags: bool,
}

impl SingleJoint {
    fn h(&self) -> Poly {
        Poly::new(&[self.coupling_stiffness_nm_per_rad, self.coupling_damping_nms])
    }

    fn plant(&self) -> Poly {
        Poly::new(&[self.gravity_stiffness_nm_per_rad, self.joint_damping_nms, self.inertia_kgm2])
    }

    /// Closed-loop characteristic polynomial `P(s)` (module docs).
    pub fn characteristic(&self, g: Gains) -> Poly {
        let nc = Poly::new(&[g.kp, g.kd_s]);
        if !self.with_lags {
            // J s² + b s + k_g − k_g + H (1 + K_p + K_d s).
            let one_c = nc.add(&Poly::new(&[1.0]));
            return self.plant().add(&Poly::new(&[-self.gravity_stiffness_nm_per_rad])).add(&self.h().mul(&one_c));
        }
        let w = self.hardware.omega_a();
        let z = self.hardware.actuator_damping_ratio;
        let da = Poly::new(&[w * w, 2.0 * z * w, 1.0]);
        let dc = Poly::new(&[1.0, self.hardware.tau_s()]);
        let dadc = da.mul(&dc);
        self.plant().mul(&dadc).add(&dc.scale(-w * w * self.gravity_stiffness_nm_per_rad)).add(&self.h().mul(&dadc.add(&nc.scale(w * w))))
    }

    pub fn poles(&self, g: Gains) -> Vec<Complex<f64>> {
        self.characteristic(g).roots()
    }

    pub fn is_stable(&self, g: Gains) -> bool {
        self.characteristic(g).is_hurwitz()
    }

    /// Largest real part of the closed-loop poles, 1/s.
    pub fn max_real_pole(&self, g: Gains) -> f64 {
        self.poles(g).iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max)
    }

    /// The smallest `K_p ∈ (0, kp_max]` at which the loop (with
    /// `K_d = kd_per_kp · K_p`) is unstable, refined by bisection to a
    /// relative 1e-9; `None` if stable over the whole range (checked on a
    /// logarithmic grid of 400 points first, so a narrow unstable window
    /// could be missed).
    pub fn critical_kp(&self, kd_per_kp_s: f64, kp_max: f64) -> Option<f64> {
        let g = |kp: f64| Gains { kp, kd_s: kd_per_kp_s * kp };
        if !self.is_stable(g(0.0)) {
            return Some(0.0);
        }
        let n = 400;
        let lo0 = 1e-3f64;
        let mut prev = 0.0;
        for i in 0..=n {
            let kp = lo0 * (kp_max / lo0).powf(i as f64 / n as f64);
            if !self.is_stable(g(kp)) {
                let (mut a, mut b) = (prev, kp);
                while b - a > 1e-9 * b {
                    let m = 0.5 * (a + b);
                    if self.is_stable(g(m)) {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                return Some(b);
            }
            prev = kp;
        }
        None
    }

    fn actuator(&self, s: Complex<f64>) -> Complex<f64> {
        if !self.with_lags {
            return Complex::new(1.0, 0.0);
        }
        let w = self.hardware.omega_a();
        let z = self.hardware.actuator_damping_ratio;
        Complex::new(w * w, 0.0) / (s * s + s * (2.0 * z * w) + w * w)
    }

    fn controller(&self, g: Gains, s: Complex<f64>) -> Complex<f64> {
        let n = s * g.kd_s + g.kp;
        if !self.with_lags { n } else { n / (s * self.hardware.tau_s() + 1.0) }
    }

    /// `q / q_h` at `s = jω` (module docs).
    pub fn tracking_response(&self, g: Gains, omega: f64) -> Complex<f64> {
        let s = Complex::new(0.0, omega);
        let h = s * self.coupling_damping_nms + self.coupling_stiffness_nm_per_rad;
        let a = self.actuator(s);
        let num = h * (a * self.controller(g, s) + 1.0);
        let den = s * s * self.inertia_kgm2 + s * self.joint_damping_nms + (Complex::new(1.0, 0.0) - a) * self.gravity_stiffness_nm_per_rad + num;
        num / den
    }

    /// `T_hm / q_h = H (1 − q/q_h)` at `s = jω`, N·m/rad.
    pub fn interaction_response(&self, g: Gains, omega: f64) -> Complex<f64> {
        let s = Complex::new(0.0, omega);
        let h = s * self.coupling_damping_nms + self.coupling_stiffness_nm_per_rad;
        h * (Complex::new(1.0, 0.0) - self.tracking_response(g, omega))
    }
}

/// The paper's Eq. 3: `q/q_h = K_h G_a / (1 − K_L + K_h G_a)` with
/// `G_a(s) = 1/(J s² + b s)` at `s = jω`.
pub fn paper_eq3(k_h: f64, k_l: f64, inertia: f64, damping: f64, omega: f64) -> Complex<f64> {
    let s = Complex::new(0.0, omega);
    let ga = Complex::new(1.0, 0.0) / (s * s * inertia + s * damping);
    let kga = ga * k_h;
    kga / (kga + (1.0 - k_l))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn routh_matches_roots() {
        // (s+1)(s+2)(s+3) stable; (s−1)(s²+s+1) unstable; s³+s²+2s+8 unstable (Routh: 1·2 < 8).
        let p = Poly::new(&[1.0, 1.0]).mul(&Poly::new(&[2.0, 1.0])).mul(&Poly::new(&[3.0, 1.0]));
        assert!(p.is_hurwitz());
        let mut r: Vec<f64> = p.roots().iter().map(|z| z.re).collect();
        r.sort_by(f64::total_cmp);
        assert!((r[0] + 3.0).abs() < 1e-10 && (r[1] + 2.0).abs() < 1e-10 && (r[2] + 1.0).abs() < 1e-10, "{r:?}");
        assert!(!Poly::new(&[-1.0, 1.0]).mul(&Poly::new(&[1.0, 1.0, 1.0])).is_hurwitz());
        let q = Poly::new(&[8.0, 2.0, 1.0, 1.0]);
        assert!(!q.is_hurwitz());
        assert!(q.roots().iter().any(|z| z.re > 0.0));
        // s³ + 2s² + 2s + 1 = (s+1)(s²+s+1): stable.
        assert!(Poly::new(&[1.0, 2.0, 2.0, 1.0]).is_hurwitz());
    }
}
