//! Point-to-point joint trajectories: cubic, quintic and minimum-jerk
//! polynomials, their sampling, and peak velocity and acceleration.
//!
//! * **Cubic** (the upper-limb arm paper, eqs. 22–27; Craig 2005 §7.3):
//!   `θ(t) = C0 + C1 t + C2 t² + C3 t³` with `θ(0) = θi`, `θ(T) = θf`,
//!   `θ̇(0) = v0`, `θ̇(T) = vf`:
//!   `C0 = θi`, `C1 = v0`, `C2 = 3Δ/T² − (2v0 + vf)/T`,
//!   `C3 = −2Δ/T³ + (v0 + vf)/T²`, `Δ = θf − θi`. With zero end velocities
//!   and the paper's θ1 (−50° → 130°, T = 10 s): `C2 = 5.4 °/s²`,
//!   `C3 = −0.36 °/s³` (eqs. 26–27).
//! * **Quintic** (Craig 2005 eq. 7.19): `θ(t) = Σ₀⁵ Cₖ tᵏ` matching
//!   position, velocity and acceleration at both ends; `C0..C2` follow from
//!   the start, `C3..C5` solve a 3×3 linear system.
//! * **Minimum jerk** (Flash & Hogan 1985, J. Neurosci. 5:1688, eq. 2): the
//!   rest-to-rest motion minimising `∫ (d³θ/dt³)² dt`,
//!   `θ(t) = θi + Δ (10τ³ − 15τ⁴ + 6τ⁵)`, `τ = t/T`. For rest-to-rest
//!   moves it is the same polynomial as the quintic with zero end velocity
//!   and acceleration (tests check the two constructions agree); the
//!   options differ only in name and in how they are built.
//!
//! Angles are in rad (rad/s, rad/s²) inside; files and plots use degrees.

use crate::error::DhError;
use crate::rom::RomSpec;

/// A polynomial `Σ cₖ tᵏ` (ascending powers).
#[derive(Debug, Clone, PartialEq)]
pub struct Polynomial {
    pub coeffs: Vec<f64>,
}

impl Polynomial {
    /// Value at `t` (Horner).
    pub fn value(&self, t: f64) -> f64 {
        self.coeffs.iter().rev().fold(0.0, |acc, &c| acc * t + c)
    }

    /// The derivative polynomial.
    pub fn derivative(&self) -> Polynomial {
        let coeffs = self.coeffs.iter().enumerate().skip(1).map(|(k, &c)| k as f64 * c).collect::<Vec<_>>();
        Polynomial { coeffs: if coeffs.is_empty() { vec![0.0] } else { coeffs } }
    }

    /// The `n`-th derivative polynomial.
    pub fn nth_derivative(&self, n: usize) -> Polynomial {
        (0..n).fold(self.clone(), |p, _| p.derivative())
    }
}

/// Which profile to plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    /// Cubic with zero end velocities (the paper's eqs. 22–27).
    Cubic,
    /// Quintic with zero end velocities and accelerations.
    Quintic,
    /// Flash–Hogan minimum jerk.
    MinimumJerk,
}

impl std::str::FromStr for Profile {
    type Err = DhError;
    fn from_str(s: &str) -> Result<Self, DhError> {
        match s.to_ascii_lowercase().as_str() {
            "cubic" => Ok(Profile::Cubic),
            "quintic" => Ok(Profile::Quintic),
            "minjerk" | "minimum-jerk" | "min-jerk" => Ok(Profile::MinimumJerk),
            _ => Err(DhError::Argument(format!("unknown profile '{s}'; expected cubic, quintic or minjerk"))),
        }
    }
}

impl std::fmt::Display for Profile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Profile::Cubic => "cubic",
            Profile::Quintic => "quintic",
            Profile::MinimumJerk => "minjerk",
        })
    }
}

fn check_duration(duration_s: f64) -> Result<(), DhError> {
    if duration_s > 0.0 && duration_s.is_finite() {
        Ok(())
    } else {
        Err(DhError::Argument(format!("duration must be a positive number of seconds, got {duration_s}")))
    }
}

/// Cubic from `p0` to `pf` in `duration_s` with end velocities `v0`, `vf`.
pub fn cubic(p0: f64, pf: f64, v0: f64, vf: f64, duration_s: f64) -> Result<Polynomial, DhError> {
    check_duration(duration_s)?;
    let t = duration_s;
    let d = pf - p0;
    Ok(Polynomial { coeffs: vec![p0, v0, 3.0 * d / (t * t) - (2.0 * v0 + vf) / t, -2.0 * d / (t * t * t) + (v0 + vf) / (t * t)] })
}

/// Position, velocity and acceleration at one end of a move.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Boundary {
    pub pos: f64,
    pub vel: f64,
    pub acc: f64,
}

impl Boundary {
    /// At rest at `pos`.
    pub fn rest(pos: f64) -> Self {
        Self { pos, vel: 0.0, acc: 0.0 }
    }
}

/// Quintic matching `start` at `t = 0` and `end` at `t = duration_s`.
pub fn quintic(start: Boundary, end: Boundary, duration_s: f64) -> Result<Polynomial, DhError> {
    check_duration(duration_s)?;
    let t = duration_s;
    let (c0, c1, c2) = (start.pos, start.vel, start.acc / 2.0);
    // Remaining conditions at T on C3, C4, C5.
    let m =
        nalgebra::Matrix3::new(t.powi(3), t.powi(4), t.powi(5), 3.0 * t.powi(2), 4.0 * t.powi(3), 5.0 * t.powi(4), 6.0 * t, 12.0 * t.powi(2), 20.0 * t.powi(3));
    let rhs = nalgebra::Vector3::new(end.pos - (c0 + c1 * t + c2 * t * t), end.vel - (c1 + 2.0 * c2 * t), end.acc - 2.0 * c2);
    let x = m.lu().solve(&rhs).ok_or_else(|| DhError::Argument(format!("quintic boundary system is singular for T = {t}")))?;
    Ok(Polynomial { coeffs: vec![c0, c1, c2, x[0], x[1], x[2]] })
}

/// Flash–Hogan minimum-jerk move from rest at `p0` to rest at `pf`:
/// `p0 + Δ(10τ³ − 15τ⁴ + 6τ⁵)` expanded in powers of `t`.
pub fn minimum_jerk(p0: f64, pf: f64, duration_s: f64) -> Result<Polynomial, DhError> {
    check_duration(duration_s)?;
    let d = pf - p0;
    let t = duration_s;
    Ok(Polynomial { coeffs: vec![p0, 0.0, 0.0, 10.0 * d / t.powi(3), -15.0 * d / t.powi(4), 6.0 * d / t.powi(5)] })
}

/// One joint's planned motion.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTrajectory {
    pub name: String,
    /// Plot title (the spec's label, or the name).
    pub title: String,
    /// Position polynomial, rad.
    pub position: Polynomial,
    pub duration_s: f64,
}

/// Plan every joint of `spec` from its initial to its final angle, at rest
/// at both ends, over `duration_s`.
pub fn plan(spec: &RomSpec, profile: Profile, duration_s: f64) -> Result<Vec<JointTrajectory>, DhError> {
    spec.joints
        .iter()
        .map(|j| {
            let (a, b) = (j.initial_rad, j.final_rad);
            let position = match profile {
                Profile::Cubic => cubic(a, b, 0.0, 0.0, duration_s)?,
                Profile::Quintic => quintic(Boundary::rest(a), Boundary::rest(b), duration_s)?,
                Profile::MinimumJerk => minimum_jerk(a, b, duration_s)?,
            };
            Ok(JointTrajectory { name: j.name.clone(), title: j.title().to_string(), position, duration_s })
        })
        .collect()
}

/// Sampled trajectories: `pos[j][k]` is joint `j` at `time_s[k]` (rad,
/// rad/s, rad/s²).
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    pub names: Vec<String>,
    pub time_s: Vec<f64>,
    pub pos: Vec<Vec<f64>>,
    pub vel: Vec<Vec<f64>>,
    pub acc: Vec<Vec<f64>>,
}

/// Sample at `rate_hz` from 0 to the (common) duration inclusive: `n =
/// round(T·rate) + 1` frames at `t_k = k·T/(n − 1)`, so the last frame is
/// exactly `T`.
pub fn sample(trajs: &[JointTrajectory], rate_hz: f64) -> Result<Samples, DhError> {
    let first = trajs.first().ok_or_else(|| DhError::Argument("no trajectories to sample".into()))?;
    let dur = first.duration_s;
    if trajs.iter().any(|t| t.duration_s != dur) {
        return Err(DhError::Argument("trajectories have different durations".into()));
    }
    if !(rate_hz > 0.0 && rate_hz.is_finite()) {
        return Err(DhError::Argument(format!("sample rate must be positive, got {rate_hz}")));
    }
    let n = ((dur * rate_hz).round() as usize).max(1) + 1;
    let time_s: Vec<f64> = (0..n).map(|k| if k + 1 == n { dur } else { k as f64 * dur / (n - 1) as f64 }).collect();
    let mut s = Samples { names: Vec::new(), time_s, pos: Vec::new(), vel: Vec::new(), acc: Vec::new() };
    for tr in trajs {
        let v = tr.position.derivative();
        let a = v.derivative();
        s.names.push(tr.name.clone());
        s.pos.push(s.time_s.iter().map(|&t| tr.position.value(t)).collect());
        s.vel.push(s.time_s.iter().map(|&t| v.value(t)).collect());
        s.acc.push(s.time_s.iter().map(|&t| a.value(t)).collect());
    }
    Ok(s)
}

/// Largest |value| of a derivative over the move, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Signed value at the peak (rad/s or rad/s²).
    pub value: f64,
    pub time_s: f64,
}

/// Peak of `|p^(order)(t)|` on `[0, T]`: the largest of the end values and
/// the values at the roots of `p^(order+1)` (found by bracketing on a
/// 512-interval grid and bisection to machine precision). The first of
/// equal peaks wins.
pub fn peak_abs(p: &Polynomial, order: usize, duration_s: f64) -> Peak {
    let f = p.nth_derivative(order);
    let g = f.derivative();
    let mut best = Peak { value: f.value(0.0), time_s: 0.0 };
    let mut consider = |t: f64| {
        let v = f.value(t);
        if v.abs() > best.value.abs() * (1.0 + 1e-12) {
            best = Peak { value: v, time_s: t };
        }
    };
    let n = 512;
    let grid = |k: usize| duration_s * k as f64 / n as f64;
    for k in 0..n {
        let (mut a, mut b) = (grid(k), grid(k + 1));
        let (mut ga, gb) = (g.value(a), g.value(b));
        if ga == 0.0 {
            consider(a);
            continue;
        }
        if ga.signum() == gb.signum() {
            continue;
        }
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            let gm = g.value(m);
            if gm == 0.0 {
                a = m;
                b = m;
                break;
            }
            if gm.signum() == ga.signum() {
                a = m;
                ga = gm;
            } else {
                b = m;
            }
        }
        consider(0.5 * (a + b));
    }
    consider(duration_s);
    best
}

/// Peak velocity and acceleration of one joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPeaks {
    pub name: String,
    pub initial_rad: f64,
    pub final_rad: f64,
    pub velocity: Peak,
    pub acceleration: Peak,
}

/// Peaks of every planned joint.
pub fn peaks(trajs: &[JointTrajectory]) -> Vec<JointPeaks> {
    trajs
        .iter()
        .map(|t| JointPeaks {
            name: t.name.clone(),
            initial_rad: t.position.value(0.0),
            final_rad: t.position.value(t.duration_s),
            velocity: peak_abs(&t.position, 1, t.duration_s),
            acceleration: peak_abs(&t.position, 2, t.duration_s),
        })
        .collect()
}

/// Peaks as CSV (degrees): `joint,initial_deg,final_deg,peak_velocity_deg_s,
/// t_peak_velocity_s,peak_acceleration_deg_s2,t_peak_acceleration_s`.
pub fn peaks_csv(p: &[JointPeaks]) -> String {
    let mut s = String::from("joint,initial_deg,final_deg,peak_velocity_deg_s,t_peak_velocity_s,peak_acceleration_deg_s2,t_peak_acceleration_s\n");
    for j in p {
        s.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            j.name,
            round9(j.initial_rad.to_degrees()),
            round9(j.final_rad.to_degrees()),
            round9(j.velocity.value.to_degrees()),
            round9(j.velocity.time_s),
            round9(j.acceleration.value.to_degrees()),
            round9(j.acceleration.time_s)
        ));
    }
    s
}

/// Peaks as a Markdown table (degrees).
pub fn peaks_markdown(p: &[JointPeaks], profile: Profile, duration_s: f64) -> String {
    let mut s = format!(
        "Peak joint velocity and acceleration, {profile} profile over {duration_s} s\n\n\
         | joint | initial (deg) | final (deg) | peak velocity (deg/s) | at t (s) | peak acceleration (deg/s^2) | at t (s) |\n\
         |---|---:|---:|---:|---:|---:|---:|\n"
    );
    for j in p {
        s.push_str(&format!(
            "| {} | {:.1} | {:.1} | {:.3} | {:.3} | {:.3} | {:.3} |\n",
            j.name,
            j.initial_rad.to_degrees(),
            j.final_rad.to_degrees(),
            j.velocity.value.to_degrees(),
            j.velocity.time_s,
            j.acceleration.value.to_degrees(),
            j.acceleration.time_s
        ));
    }
    s
}

/// Round to 9 decimals for tables (hides 1e-15 noise such as 27.000000000000004).
fn round9(v: f64) -> f64 {
    let r = (v * 1e9).round() / 1e9;
    if r == 0.0 { 0.0 } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn deg(v: f64) -> f64 {
        v.to_radians()
    }

    /// Eqs. (25)–(27): θ1 from −50° to 130° over 10 s gives C0 = −50,
    /// C1 = 0, C2 = 5.4, C3 = −0.36 (degrees and seconds).
    #[test]
    fn cubic_coefficients_match_the_paper() {
        let p = cubic(deg(-50.0), deg(130.0), 0.0, 0.0, 10.0).unwrap();
        let c: Vec<f64> = p.coeffs.iter().map(|c| c.to_degrees()).collect();
        assert_relative_eq!(c[0], -50.0, epsilon = 1e-12);
        assert_relative_eq!(c[1], 0.0, epsilon = 1e-12);
        assert_relative_eq!(c[2], 5.4, epsilon = 1e-12);
        assert_relative_eq!(c[3], -0.36, epsilon = 1e-12);
        // Eqs. (26) and (27) themselves.
        assert_relative_eq!(100.0 * c[2] + 1000.0 * c[3], 180.0, epsilon = 1e-10);
        assert_relative_eq!(20.0 * c[2] + 300.0 * c[3], 0.0, epsilon = 1e-10);
    }

    /// Boundary conditions hold for every profile and every Table 2 joint:
    /// position at both ends, zero end velocity, and zero end acceleration
    /// for quintic and minimum jerk; a general quintic meets arbitrary ends.
    #[test]
    fn boundary_conditions() {
        let spec = RomSpec::parse_csv(crate::paper::TABLE2_ROM_CSV, "t2.csv").unwrap();
        for profile in [Profile::Cubic, Profile::Quintic, Profile::MinimumJerk] {
            for tr in plan(&spec, profile, 10.0).unwrap() {
                let j = spec.get(&tr.name).unwrap();
                let v = tr.position.derivative();
                let a = v.derivative();
                assert_relative_eq!(tr.position.value(0.0), j.initial_rad, epsilon = 1e-13);
                assert_relative_eq!(tr.position.value(10.0), j.final_rad, epsilon = 1e-13);
                assert_relative_eq!(v.value(0.0), 0.0, epsilon = 1e-14);
                assert_relative_eq!(v.value(10.0), 0.0, epsilon = 1e-14);
                if profile != Profile::Cubic {
                    assert_relative_eq!(a.value(0.0), 0.0, epsilon = 1e-14);
                    assert_relative_eq!(a.value(10.0), 0.0, epsilon = 1e-14);
                }
            }
        }
        let (s, e) = (Boundary { pos: 0.3, vel: -0.2, acc: 1.5 }, Boundary { pos: -1.0, vel: 0.7, acc: -0.4 });
        let q = quintic(s, e, 2.5).unwrap();
        let (v, a) = (q.derivative(), q.nth_derivative(2));
        for (t, b) in [(0.0, s), (2.5, e)] {
            assert_relative_eq!(q.value(t), b.pos, epsilon = 1e-12);
            assert_relative_eq!(v.value(t), b.vel, epsilon = 1e-12);
            assert_relative_eq!(a.value(t), b.acc, epsilon = 1e-12);
        }
        let c = cubic(0.3, -1.0, -0.2, 0.7, 2.5).unwrap();
        assert_relative_eq!(c.derivative().value(0.0), -0.2, epsilon = 1e-12);
        assert_relative_eq!(c.derivative().value(2.5), 0.7, epsilon = 1e-12);
        assert_relative_eq!(c.value(2.5), -1.0, epsilon = 1e-12);
        assert!(cubic(0.0, 1.0, 0.0, 0.0, 0.0).is_err());
        assert!("septic".parse::<Profile>().is_err());
    }

    /// Flash & Hogan's closed form equals the rest-to-rest quintic solved
    /// from its boundary conditions.
    #[test]
    fn minimum_jerk_equals_rest_to_rest_quintic() {
        let a = minimum_jerk(deg(-80.0), deg(80.0), 7.0).unwrap();
        let b = quintic(Boundary::rest(deg(-80.0)), Boundary::rest(deg(80.0)), 7.0).unwrap();
        for (x, y) in a.coeffs.iter().zip(&b.coeffs) {
            assert_relative_eq!(*x, *y, epsilon = 1e-14, max_relative = 1e-12);
        }
    }

    /// Peaks against closed forms: cubic |v|max = 1.5Δ/T at T/2, |a|max =
    /// 6Δ/T² at the ends; quintic |v|max = 1.875Δ/T at T/2, |a|max =
    /// (10/√3)Δ/T² at τ = 1/2 − √3/6. The paper's θ1: 27 °/s, 10.8 °/s².
    #[test]
    fn peaks_match_closed_forms() {
        let (a, b, t) = (deg(-50.0), deg(130.0), 10.0);
        let d = b - a;
        let c = cubic(a, b, 0.0, 0.0, t).unwrap();
        let v = peak_abs(&c, 1, t);
        assert_relative_eq!(v.value.to_degrees(), 27.0, epsilon = 1e-11);
        assert_relative_eq!(v.time_s, 5.0, epsilon = 1e-9);
        let acc = peak_abs(&c, 2, t);
        assert_relative_eq!(acc.value.to_degrees(), 10.8, epsilon = 1e-11);
        assert_eq!(acc.time_s, 0.0);
        let q = quintic(Boundary::rest(a), Boundary::rest(b), t).unwrap();
        let v = peak_abs(&q, 1, t);
        assert_relative_eq!(v.value, 1.875 * d / t, epsilon = 1e-13);
        assert_relative_eq!(v.time_s, 5.0, epsilon = 1e-9);
        let acc = peak_abs(&q, 2, t);
        assert_relative_eq!(acc.value, 10.0 / 3f64.sqrt() * d / (t * t), epsilon = 1e-13);
        assert_relative_eq!(acc.time_s, t * (0.5 - 3f64.sqrt() / 6.0), epsilon = 1e-9);
        // A decreasing joint has negative signed peaks.
        let n = peak_abs(&cubic(b, a, 0.0, 0.0, t).unwrap(), 1, t);
        assert_relative_eq!(n.value.to_degrees(), -27.0, epsilon = 1e-11);
    }

    /// Sampled peaks never exceed the analytic ones and come within the
    /// sampling error of them; the frames end exactly at T.
    #[test]
    fn sampling_agrees_with_the_polynomials() {
        let spec = RomSpec::parse_csv(crate::paper::TABLE2_ROM_CSV, "t2.csv").unwrap();
        let tr = plan(&spec, Profile::Quintic, 10.0).unwrap();
        let s = sample(&tr, 100.0).unwrap();
        assert_eq!(s.time_s.len(), 1001);
        assert_eq!(*s.time_s.last().unwrap(), 10.0);
        for (j, p) in peaks(&tr).iter().enumerate() {
            let vmax = s.vel[j].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let amax = s.acc[j].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(vmax <= p.velocity.value.abs() * (1.0 + 1e-12));
            assert!(amax <= p.acceleration.value.abs() * (1.0 + 1e-12));
            assert_relative_eq!(vmax, p.velocity.value.abs(), max_relative = 1e-4);
            assert_relative_eq!(amax, p.acceleration.value.abs(), max_relative = 1e-4);
        }
    }
}
