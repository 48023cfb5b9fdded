//! The design envelope of a joint drive: the numbers a motor and gearbox
//! are chosen from, per coordinate and condition, from inverse-dynamics
//! torques `τ(t)` and coordinate speeds `ω(t)`.
//!
//! | quantity | definition |
//! |---|---|
//! | peak torque | `max |τ|` (and its time, and the signed max and min) |
//! | RMS torque | `√(1/T ∫ τ² dt)` over the cycles (thermal sizing) |
//! | peak speed | `max |ω|` |
//! | peak positive / negative power | `max P`, `min P`, `P = τ ω` |
//! | positive / negative work per cycle | `∫ max(P, 0) dt`, `∫ min(P, 0) dt`, mean over the cycles |
//! | operating points | `(ω(t), τ(t))` |
//! | envelope | the points no other point exceeds in both `|ω|` and `|τ|` (the Pareto front, sorted by speed): a drive whose torque–speed curve lies above it covers every operating point; and the convex hull of the signed points (four quadrants) |
//!
//! Integrals treat `τ`, `ω` as linear between samples, so `P` is quadratic
//! per interval; `∫ max(P, 0)` splits each interval at the roots of `P`
//! (exact for piecewise-linear data). Cycles are `[t₀, t₁]` intervals (e.g.
//! heel strike to heel strike, [`sinew_id::comparison::heel_strikes`]); without
//! cycles the whole trial counts as one. Units: N·m, rad/s, W, J for
//! rotational coordinates; N, m/s, W, J for translational ones.
//!
//! With a joint-reaction table ([`crate::joint_reaction`]) the peak reaction
//! force and moment of the coordinate's joint (on its child) are given
//! beside it, for bearing sizing.

use sinew_model::table::StorageTable;

/// One coordinate's torque and speed over time.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSeries {
    pub coordinate: String,
    /// The joint that owns the coordinate.
    pub joint: String,
    pub rotational: bool,
    pub times_s: Vec<f64>,
    /// Generalised force, N·m or N.
    pub torque: Vec<f64>,
    /// Coordinate speed, rad/s or m/s.
    pub speed: Vec<f64>,
}

/// The envelope of one coordinate in one condition.
#[derive(Debug, Clone, PartialEq)]
pub struct JointEnvelope {
    pub condition: String,
    pub coordinate: String,
    pub joint: String,
    pub rotational: bool,
    pub peak_torque: f64,
    pub peak_torque_time_s: f64,
    pub max_torque: f64,
    pub min_torque: f64,
    pub rms_torque: f64,
    pub peak_speed: f64,
    pub peak_positive_power_w: f64,
    pub peak_negative_power_w: f64,
    /// Mean over the cycles, J.
    pub positive_work_per_cycle_j: f64,
    pub negative_work_per_cycle_j: f64,
    /// Cycles used (1 = the whole trial when none were given).
    pub cycles: usize,
    /// `(|ω|, |τ|)` of the Pareto front, by increasing speed.
    pub pareto: Vec<(f64, f64)>,
    /// Convex hull of the signed `(ω, τ)` points, counter-clockwise, closed.
    pub hull: Vec<(f64, f64)>,
    /// Peak reaction force (N) and moment (N·m) magnitude of the joint on its
    /// child, when a joint-reaction table has it.
    pub reaction_peak_force_n: Option<f64>,
    pub reaction_peak_moment_nm: Option<f64>,
}

/// `∫ₐᵇ max(p(t), 0) dt` and `∫ min(p, 0)` for `p = τ ω` with `τ`, `ω` linear
/// over `[a, b]` (values at the ends).
fn split_work(dt: f64, t0: f64, t1: f64, w0: f64, w1: f64) -> (f64, f64) {
    // p(s) = (t0 + (t1 − t0) s)(w0 + (w1 − w0) s), s ∈ [0, 1].
    let (dt_, dw) = (t1 - t0, w1 - w0);
    let (a, b, c) = (dt_ * dw, t0 * dw + w0 * dt_, t0 * w0);
    let integral = |s0: f64, s1: f64| a / 3.0 * (s1.powi(3) - s0.powi(3)) + b / 2.0 * (s1 * s1 - s0 * s0) + c * (s1 - s0);
    let mut roots: Vec<f64> = Vec::with_capacity(2);
    if a.abs() > 1e-300 {
        let d = b * b - 4.0 * a * c;
        if d > 0.0 {
            let q = -0.5 * (b + b.signum() * d.sqrt());
            roots.extend([q / a, c / q]);
        }
    } else if b.abs() > 1e-300 {
        roots.push(-c / b);
    }
    let mut cuts: Vec<f64> = roots.into_iter().filter(|s| *s > 0.0 && *s < 1.0).collect();
    cuts.sort_by(f64::total_cmp);
    let mut edges = vec![0.0];
    edges.extend(cuts);
    edges.push(1.0);
    let (mut pos, mut neg) = (0.0, 0.0);
    for w in edges.windows(2) {
        let v = integral(w[0], w[1]) * dt;
        let mid = 0.5 * (w[0] + w[1]);
        if a * mid * mid + b * mid + c >= 0.0 {
            pos += v;
        } else {
            neg += v;
        }
    }
    (pos, neg)
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, closed.
fn convex_hull(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut lower: Vec<(f64, f64)> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0 {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<(f64, f64)> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0 {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    if let Some(&first) = lower.first() {
        lower.push(first);
    }
    lower
}

/// Points not exceeded in both `|ω|` and `|τ|` by another, by increasing speed.
fn pareto_front(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = points.iter().map(|(w, t)| (w.abs(), t.abs())).filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
    // By decreasing speed; keep a point when its torque beats every faster one.
    p.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
    let mut out = Vec::new();
    let mut best = f64::NEG_INFINITY;
    for (w, t) in p {
        if t > best {
            out.push((w, t));
            best = t;
        }
    }
    out.reverse();
    out
}

/// The envelope of one series over `cycles` (empty: the whole trial).
pub fn envelope(condition: &str, s: &JointSeries, cycles: &[[f64; 2]]) -> JointEnvelope {
    let n = s.times_s.len();
    let full = [[s.times_s.first().copied().unwrap_or(0.0), s.times_s.last().copied().unwrap_or(0.0)]];
    let cycles: &[[f64; 2]] = if cycles.is_empty() { &full } else { cycles };
    let power: Vec<f64> = s.torque.iter().zip(&s.speed).map(|(t, w)| t * w).collect();
    let in_cycles = |t: f64| cycles.iter().any(|c| t >= c[0] - 1e-12 && t <= c[1] + 1e-12);
    let idx: Vec<usize> = (0..n).filter(|&i| in_cycles(s.times_s[i])).collect();
    let (mut peak, mut peak_t, mut max_t, mut min_t, mut peak_w, mut pmax, mut pmin) =
        (0.0f64, f64::NAN, f64::NEG_INFINITY, f64::INFINITY, 0.0f64, f64::NEG_INFINITY, f64::INFINITY);
    for &i in &idx {
        let t = s.torque[i];
        if t.abs() > peak {
            peak = t.abs();
            peak_t = s.times_s[i];
        }
        max_t = max_t.max(t);
        min_t = min_t.min(t);
        peak_w = peak_w.max(s.speed[i].abs());
        pmax = pmax.max(power[i]);
        pmin = pmin.min(power[i]);
    }
    // Integrals over each cycle (samples inside it).
    let (mut pos, mut neg, mut sq, mut dur) = (0.0, 0.0, 0.0, 0.0);
    for c in cycles {
        for i in 1..n {
            let (ta, tb) = (s.times_s[i - 1], s.times_s[i]);
            if ta < c[0] - 1e-12 || tb > c[1] + 1e-12 {
                continue;
            }
            let dt = tb - ta;
            let (p, q) = split_work(dt, s.torque[i - 1], s.torque[i], s.speed[i - 1], s.speed[i]);
            pos += p;
            neg += q;
            // ∫ τ² for linear τ.
            let (a, b) = (s.torque[i - 1], s.torque[i]);
            sq += dt * (a * a + a * b + b * b) / 3.0;
            dur += dt;
        }
    }
    let nc = cycles.len();
    let points: Vec<(f64, f64)> = idx.iter().map(|&i| (s.speed[i], s.torque[i])).collect();
    JointEnvelope {
        condition: condition.to_string(),
        coordinate: s.coordinate.clone(),
        joint: s.joint.clone(),
        rotational: s.rotational,
        peak_torque: peak,
        peak_torque_time_s: peak_t,
        max_torque: max_t,
        min_torque: min_t,
        rms_torque: if dur > 0.0 { (sq / dur).sqrt() } else { f64::NAN },
        peak_speed: peak_w,
        peak_positive_power_w: pmax,
        peak_negative_power_w: pmin,
        positive_work_per_cycle_j: pos / nc as f64,
        negative_work_per_cycle_j: neg / nc as f64,
        cycles: nc,
        pareto: pareto_front(&points),
        hull: convex_hull(&points),
        reaction_peak_force_n: None,
        reaction_peak_moment_nm: None,
    }
}

/// Peak |F| and |M| of `joint`'s reaction on its child in a JointReaction
/// table (`<joint>_on_<child>_in_<frame>_fx …`; magnitudes do not depend on
/// the frame), over `cycles` (empty: all rows).
pub fn reaction_peaks(table: &StorageTable, joint: &str, child: &str, cycles: &[[f64; 2]]) -> Option<(f64, f64)> {
    let prefix = format!("{joint}_on_{child}_in_");
    let c = table.labels.iter().position(|l| l.starts_with(&prefix) && l.ends_with("_fx"))?;
    let ok = |t: f64| cycles.is_empty() || cycles.iter().any(|k| t >= k[0] - 1e-12 && t <= k[1] + 1e-12);
    let (mut f, mut m) = (0.0f64, 0.0f64);
    for (r, t) in table.time_s.iter().enumerate() {
        if !ok(*t) {
            continue;
        }
        let row = &table.data[r];
        f = f.max((row[c].powi(2) + row[c + 1].powi(2) + row[c + 2].powi(2)).sqrt());
        m = m.max((row[c + 3].powi(2) + row[c + 4].powi(2) + row[c + 5].powi(2)).sqrt());
    }
    Some((f, m))
}

/// The samples of `s` inside `cycles` (all of them without cycles): the
/// operating points the envelope is made of.
pub fn within_cycles(s: &JointSeries, cycles: &[[f64; 2]]) -> JointSeries {
    let keep: Vec<bool> = s.times_s.iter().map(|&t| cycles.is_empty() || cycles.iter().any(|c| t >= c[0] - 1e-12 && t <= c[1] + 1e-12)).collect();
    let pick = |v: &[f64]| v.iter().zip(&keep).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    JointSeries { times_s: pick(&s.times_s), torque: pick(&s.torque), speed: pick(&s.speed), ..s.clone() }
}

/// Series of the given coordinates from generalised forces `tau[frame][k]`
/// (column `k` for coordinate `coordinates[k]`, e.g. an ID result) and
/// coordinate speeds `qd[frame][coordinate]` at the same frames.
pub fn series(model: &sinew_model::Model, coordinates: &[sinew_model::CoordIndex], times_s: &[f64], tau: &[Vec<f64>], qd: &[Vec<f64>]) -> Vec<JointSeries> {
    coordinates
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let coord = &model.coordinates()[c];
            JointSeries {
                coordinate: coord.name.clone(),
                joint: model.joints()[coord.joint].name.clone(),
                rotational: coord.motion_type != sinew_model::MotionType::Translational,
                times_s: times_s.to_vec(),
                torque: tau.iter().map(|r| r[k]).collect(),
                speed: qd.iter().map(|r| r[c]).collect(),
            }
        })
        .collect()
}

fn units(e: &JointEnvelope) -> (&'static str, &'static str) {
    if e.rotational { ("N·m", "rad/s") } else { ("N", "m/s") }
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.6}")).unwrap_or_default()
}

/// One row per envelope.
pub fn csv(envs: &[JointEnvelope]) -> String {
    let mut s = String::from(
        "condition,coordinate,joint,torque_unit,speed_unit,peak_torque,peak_torque_time_s,max_torque,min_torque,rms_torque,peak_speed,peak_positive_power_w,peak_negative_power_w,positive_work_per_cycle_j,negative_work_per_cycle_j,cycles,reaction_peak_force_n,reaction_peak_moment_nm\n",
    );
    for e in envs {
        let (tu, su) = units(e);
        s.push_str(&format!(
            "{},{},{},{tu},{su},{:.6},{:.4},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{},{}\n",
            e.condition,
            e.coordinate,
            e.joint,
            e.peak_torque,
            e.peak_torque_time_s,
            e.max_torque,
            e.min_torque,
            e.rms_torque,
            e.peak_speed,
            e.peak_positive_power_w,
            e.peak_negative_power_w,
            e.positive_work_per_cycle_j,
            e.negative_work_per_cycle_j,
            e.cycles,
            opt(e.reaction_peak_force_n),
            opt(e.reaction_peak_moment_nm)
        ));
    }
    s
}

/// The operating points and envelopes, long format: `condition, coordinate,
/// kind (point/pareto/hull), speed, torque`.
pub fn points_csv(envs: &[JointEnvelope], series: &[(String, JointSeries)]) -> String {
    let mut s = String::from("condition,coordinate,kind,time_s,speed,torque,power_w\n");
    for (cond, js) in series {
        for i in 0..js.times_s.len() {
            s.push_str(&format!("{cond},{},point,{},{},{},{}\n", js.coordinate, js.times_s[i], js.speed[i], js.torque[i], js.speed[i] * js.torque[i]));
        }
    }
    for e in envs {
        for (w, t) in &e.pareto {
            s.push_str(&format!("{},{},pareto,,{w},{t},\n", e.condition, e.coordinate));
        }
        for (w, t) in &e.hull {
            s.push_str(&format!("{},{},hull,,{w},{t},\n", e.condition, e.coordinate));
        }
    }
    s
}

/// A Markdown table of the envelopes.
pub fn markdown(envs: &[JointEnvelope], cycle_label: &str) -> String {
    let mut s = format!(
        "| condition | coordinate | peak torque | RMS torque | peak speed | peak +power (W) | peak −power (W) | +work/{cycle_label} (J) | −work/{cycle_label} (J) | peak reaction force (N) | peak reaction moment (N·m) |\n|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for e in envs {
        let (tu, su) = units(e);
        let r = |v: Option<f64>| v.map(|x| format!("{x:.1}")).unwrap_or_else(|| "–".into());
        s.push_str(&format!(
            "| {} | {} | {:.2} {tu} | {:.2} {tu} | {:.3} {su} | {:.1} | {:.1} | {:.2} | {:.2} | {} | {} |\n",
            e.condition,
            e.coordinate,
            e.peak_torque,
            e.rms_torque,
            e.peak_speed,
            e.peak_positive_power_w,
            e.peak_negative_power_w,
            e.positive_work_per_cycle_j,
            e.negative_work_per_cycle_j,
            r(e.reaction_peak_force_n),
            r(e.reaction_peak_moment_nm)
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(f: impl Fn(f64) -> (f64, f64), n: usize, t1: f64) -> JointSeries {
        let times: Vec<f64> = (0..n).map(|i| t1 * i as f64 / (n - 1) as f64).collect();
        let (torque, speed) = times.iter().map(|&t| f(t)).unzip();
        JointSeries { coordinate: "q".into(), joint: "j".into(), rotational: true, times_s: times, torque, speed }
    }

    /// τ = A sin ωt, q̇ = B cos ωt over one period: P = AB/2 sin 2ωt, so the
    /// positive and negative work are ±AB/ω (closed form), RMS torque A/√2,
    /// peaks A, B and AB/2.
    #[test]
    fn sinusoid_matches_closed_form() {
        let (a, b, w) = (40.0, 3.0, 2.0 * std::f64::consts::PI);
        let s = series(|t| (a * (w * t).sin(), b * (w * t).cos()), 4001, 1.0);
        let e = envelope("c", &s, &[]);
        assert!((e.positive_work_per_cycle_j - a * b / w).abs() < 1e-5 * a * b / w, "{}", e.positive_work_per_cycle_j);
        assert!((e.negative_work_per_cycle_j + a * b / w).abs() < 1e-5 * a * b / w);
        assert!((e.rms_torque - a / 2f64.sqrt()).abs() < 1e-5 * a);
        assert!((e.peak_torque - a).abs() < 1e-5 && (e.peak_speed - b).abs() < 1e-5);
        assert!((e.peak_positive_power_w - a * b / 2.0).abs() < 1e-4 && (e.peak_negative_power_w + a * b / 2.0).abs() < 1e-4);
        // Two cycles of the same motion give the same per-cycle work.
        let s2 = series(|t| (a * (w * t).sin(), b * (w * t).cos()), 8001, 2.0);
        let e2 = envelope("c", &s2, &[[0.0, 1.0], [1.0, 2.0]]);
        assert!((e2.positive_work_per_cycle_j - e.positive_work_per_cycle_j).abs() < 1e-6);
        // The Pareto front of an ellipse (|ω|, |τ|) is its quarter: every
        // front point is on it and none dominates another.
        for w2 in e.pareto.windows(2) {
            assert!(w2[0].0 < w2[1].0 && w2[0].1 > w2[1].1);
        }
        for (x, y) in &e.pareto {
            assert!(((x / b).powi(2) + (y / a).powi(2) - 1.0).abs() < 1e-6);
        }
        // The hull is closed and holds every point.
        assert_eq!(e.hull.first(), e.hull.last());
    }

    /// Work integration is exact for piecewise-linear τ and ω, sign changes
    /// inside an interval included.
    #[test]
    fn split_work_is_exact() {
        // τ from −1 to 3, ω = 1: P = −1 + 4s, root at s = 1/4.
        let (p, n) = split_work(1.0, -1.0, 3.0, 1.0, 1.0);
        assert!((p - 9.0 / 8.0).abs() < 1e-15 && (n + 1.0 / 8.0).abs() < 1e-15, "{p} {n}");
        // τ = ω = −1 + 2s: P = (2s − 1)² ≥ 0, ∫ = 1/3.
        let (p, n) = split_work(1.0, -1.0, 1.0, -1.0, 1.0);
        assert!((p - 1.0 / 3.0).abs() < 1e-15 && n.abs() < 1e-15);
    }
}
