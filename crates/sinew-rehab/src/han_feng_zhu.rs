//! Han, Feng & Zhu — H. Han, L. Feng, Q. Zhu, "Design and Analysis of
//! Rehabilitation Training Mechanism Based on Upper Limb Rehabilitation
//! Movements" — its printed tables recomputed from its own numbers.
//!
//! The paper's data are transcribed verbatim: the trajectory Tables 6 and 7
//! and the muscle-force samples of Table 8 as CSV files in
//! `crates/sinew-rehab/data/` (read with [`sinew_io::trajectory::parse_csv`]), the
//! short Tables 1, 2, 4, 5 and 9 and every claimed value as constants here.
//! Nothing is adjusted to the claims: each claim is set beside the value that
//! follows from the paper's own data by the formula the paper names
//! (eq. 1 mobility, eq. 2 R², eq. 3 RMS, discrete Fréchet distance), and a
//! printed number agrees when the recomputed value rounds to it (|Δ| ≤ half
//! a unit of its last printed digit). [`report`] writes the Markdown report
//! (`sinew metrics han-feng-zhu-report`).
//!
//! Trajectory units: the tables print no unit; positions are read as metres
//! (the human hand starts 0.550 m from the origin, which §2.4.1 puts at the
//! shoulder joint centre, i.e. the arm length). Fréchet distances are then
//! metres, reported in mm as the paper does.

use std::fmt::Write as _;
use std::path::Path;

use sinew_io::trajectory::{Trajectory, parse_csv};
use sinew_metrics::fit::{RSquared, Rmse, pearson_r2, pointwise_distance, r_squared, rmse};
use sinew_metrics::frechet::{discrete_frechet, discrete_frechet_linear_memory, endpoint_lower_bound};
use sinew_metrics::mobility;

/// Table 6 (horizontal adduction/abduction trajectory data), verbatim.
pub const TABLE6_CSV: &str = include_str!("../data/han_feng_zhu_table6.csv");
/// Table 7 (flexion/extension trajectory data), verbatim.
pub const TABLE7_CSV: &str = include_str!("../data/han_feng_zhu_table7.csv");
/// Table 8 (muscle force samples, N), verbatim without the RMS row.
pub const TABLE8_CSV: &str = include_str!("../data/han_feng_zhu_table8.csv");

/// One of the paper's trajectory tables: the human hand and the two
/// mechanisms' end points, x–y, sampled every 0.25 s.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryTable {
    pub table: &'static str,
    pub movement: &'static str,
    pub time_s: Vec<f64>,
    pub human: Vec<[f64; 2]>,
    pub exoskeleton: Vec<[f64; 2]>,
    pub end_effector: Vec<[f64; 2]>,
}

fn trajectory_table(csv: &str, file: &str, table: &'static str, movement: &'static str) -> TrajectoryTable {
    let t = parse_csv(csv, Path::new(file)).expect("bundled paper table is valid CSV");
    let pick = |x: &str, y: &str| -> Vec<[f64; 2]> {
        sinew_metrics::trajectory::select(&t, &[x.to_string(), y.to_string()])
            .expect("bundled paper table has its columns")
            .into_iter()
            .map(|p| [p[0], p[1]])
            .collect()
    };
    TrajectoryTable {
        table,
        movement,
        time_s: t.time_s.clone().expect("bundled paper table has a time column"),
        human: pick("human_x", "human_y"),
        exoskeleton: pick("exo_x", "exo_y"),
        end_effector: pick("end_x", "end_y"),
    }
}

/// Table 6, horizontal adduction/abduction.
pub fn table6() -> TrajectoryTable {
    trajectory_table(TABLE6_CSV, "data/han_feng_zhu_table6.csv", "Table 6", "horizontal adduction/abduction")
}

/// Table 7, flexion/extension.
pub fn table7() -> TrajectoryTable {
    trajectory_table(TABLE7_CSV, "data/han_feng_zhu_table7.csv", "Table 7", "flexion/extension")
}

/// Every similarity measure of one mechanism's end point against the human
/// hand (lengths in metres).
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    pub r2: RSquared,
    pub pearson_r2: Vec<Option<f64>>,
    pub rmse: Rmse,
    pub frechet_m: f64,
    pub frechet_linear_memory_m: f64,
    pub endpoint_bound_m: f64,
    pub max_distance_m: f64,
    pub mean_distance_m: f64,
}

/// All measures of `candidate` against `human`.
pub fn fit(human: &[[f64; 2]], candidate: &[[f64; 2]]) -> Fit {
    let (max_distance_m, mean_distance_m) = pointwise_distance(human, candidate).expect("aligned tables");
    Fit {
        r2: r_squared(human, candidate).expect("human trajectory varies"),
        pearson_r2: pearson_r2(human, candidate).expect("aligned tables"),
        rmse: rmse(human, candidate).expect("aligned tables"),
        frechet_m: discrete_frechet(human, candidate).expect("non-empty tables"),
        frechet_linear_memory_m: discrete_frechet_linear_memory(human, candidate).expect("non-empty tables"),
        endpoint_bound_m: endpoint_lower_bound(human, candidate).expect("non-empty tables"),
        max_distance_m,
        mean_distance_m,
    }
}

/// Claimed values of §3.2–3.3, the abstract, §4.1 and §5.
pub mod claims {
    /// §3.2: Fréchet distance, mm: (end-effector FE, end-effector HAA,
    /// exoskeleton FE, exoskeleton HAA).
    pub const FRECHET_END_FE_MM: f64 = 5.0;
    pub const FRECHET_END_HAA_MM: f64 = 3.0;
    pub const FRECHET_EXO_FE_MM: f64 = 2.0;
    pub const FRECHET_EXO_HAA_MM: f64 = 1.0;
    /// Abstract, §4.1, §5: exoskeleton error ≤ 2 mm, end-effector ≤ 5 mm.
    pub const EXO_ERROR_MAX_MM: f64 = 2.0;
    pub const END_ERROR_MAX_MM: f64 = 5.0;
    /// §3.3: "the R² values of the end-effector mechanism in two movements
    /// are 0.9942 and 0.9910 … the exoskeleton … 0.9988 and 0.9975"; the
    /// movements are not named. Listed in the order printed.
    pub const R2_END: [f64; 2] = [0.9942, 0.9910];
    pub const R2_EXO: [f64; 2] = [0.9988, 0.9975];
    /// Abstract, §4.1, §5: exoskeleton R² ≥ 0.9975, end-effector ≥ 0.9910.
    pub const R2_EXO_MIN: f64 = 0.9975;
    pub const R2_END_MIN: f64 = 0.9910;
    /// §3.4: end-effector wrist and elbow torques "> 40 Nm at their peaks"
    /// in flexion/extension, and the wrist "still > 40 Nm" in horizontal
    /// adduction/abduction.
    pub const END_DISTAL_TORQUE_MIN_NM: f64 = 40.0;
    /// §3.4: exoskeleton joint torques "strictly < 40 Nm" in
    /// flexion/extension and "< 30 Nm" in horizontal adduction/abduction.
    pub const EXO_TORQUE_MAX_FE_NM: f64 = 40.0;
    pub const EXO_TORQUE_MAX_HAA_NM: f64 = 30.0;
    /// §3.1: the two movements selected for the mechanism study (highest
    /// upper-arm engagement with full participation).
    pub const SELECTED_MOVEMENTS: [&str; 2] = ["horizontal adduction/abduction", "flexion/extension"];
}

/// Table 8's printed RMS row. The extracted text reads
/// `RMS 12.40 19.20` and, on the next line, `1 0 45.997 15.848 42.840 0.691
/// 42.727 10.010`; the stray `1 0` are taken as wrapped digits of the first
/// two cells and ignored, i.e. those two are compared as printed to 2
/// decimals. (column label, printed text, value, half unit of last digit)
pub const TABLE8_PRINTED_RMS: [(&str, &str, f64, f64); 8] = [
    ("elbow_flexion_upper", "12.40", 12.40, 0.005),
    ("elbow_flexion_forearm", "19.20", 19.20, 0.005),
    ("horizontal_upper", "45.997", 45.997, 0.0005),
    ("horizontal_forearm", "15.848", 15.848, 0.0005),
    ("vertical_upper", "42.840", 42.840, 0.0005),
    ("vertical_forearm", "0.691", 0.691, 0.0005),
    ("flexion_extension_upper", "42.727", 42.727, 0.0005),
    ("flexion_extension_forearm", "10.010", 10.010, 0.0005),
];

/// The movements of Table 8 in column order, for labels.
const TABLE8_MOVEMENTS: [&str; 4] = ["elbow flexion", "horizontal adduction/abduction", "vertical abduction/adduction", "flexion/extension"];

/// Table 8's samples: (time_s, columns), columns as in [`TABLE8_PRINTED_RMS`].
pub fn table8() -> Trajectory {
    parse_csv(TABLE8_CSV, Path::new("data/han_feng_zhu_table8.csv")).expect("bundled Table 8 is valid CSV")
}

/// RMS of each Table 8 column by eq. (3), `√((1/n) Σ x_i²)`, over the n = 21
/// printed samples.
pub fn table8_rms() -> Vec<f64> {
    let t = table8();
    (0..t.labels.len()).map(|c| (t.rows.iter().map(|r| r[c] * r[c]).sum::<f64>() / t.rows.len() as f64).sqrt()).collect()
}

/// A row of Table 9 with the mobility eq. (1) gives.
#[derive(Debug, Clone, PartialEq)]
pub struct MobilityRow {
    pub mechanism: &'static str,
    pub moving_links: u32,
    pub lower_pairs: u32,
    pub higher_pairs: u32,
    pub printed_f: i64,
    pub recomputed_f: i64,
}

/// Table 9, recomputed with `F = 3n − 2P_L − P_H`.
pub fn table9() -> Vec<MobilityRow> {
    [("exoskeleton", 2, 2, 0, 2), ("end-effector", 3, 2, 2, 2)]
        .into_iter()
        .map(|(mechanism, n, pl, ph, f)| MobilityRow {
            mechanism,
            moving_links: n,
            lower_pairs: pl,
            higher_pairs: ph,
            printed_f: f,
            recomputed_f: mobility::planar(n, pl, ph),
        })
        .collect()
}

/// A joint's angle over the 5-s movement in Tables 4/5 and its range in
/// Table 2, degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileRow {
    pub table: &'static str,
    pub joint: &'static str,
    pub movement: &'static str,
    /// Table 2 range (start, end).
    pub rom_deg: (f64, f64),
    /// Printed (start, end) for the intervals 0–1 s, 1–3 s, 3–5 s.
    pub printed_deg: [(f64, f64); 3],
}

/// Tables 4 and 5 with the Table 2 ranges they should run through.
pub fn profile_rows() -> Vec<ProfileRow> {
    let r = |table, joint, movement, rom_deg, printed_deg| ProfileRow { table, joint, movement, rom_deg, printed_deg };
    vec![
        r("Table 4", "shoulder", "elbow flexion", (0.0, 0.0), [(0.0, 0.0), (0.0, 0.0), (0.0, 0.0)]),
        r("Table 4", "shoulder", "horizontal adduction/abduction", (0.0, 91.3), [(0.0, 18.26), (18.26, 54.78), (54.78, 91.3)]),
        r("Table 4", "shoulder", "vertical abduction/adduction", (-30.6, 89.1), [(-30.6, -6.66), (6.66, 41.22), (41.22, 89.1)]),
        r("Table 4", "shoulder", "flexion/extension", (0.0, 92.1), [(0.0, 18.42), (18.42, 55.26), (55.26, 92.1)]),
        r("Table 5", "elbow", "elbow flexion", (0.0, 91.5), [(0.0, 18.3), (18.3, 54.9), (54.9, 91.5)]),
        r("Table 5", "elbow", "horizontal adduction/abduction", (0.0, 93.5), [(0.0, 18.7), (18.7, 56.1), (56.1, 93.5)]),
        r("Table 5", "elbow", "vertical abduction/adduction", (0.0, 0.0), [(0.0, 0.0), (0.0, 0.0), (0.0, 0.0)]),
        r("Table 5", "elbow", "flexion/extension", (0.0, 0.0), [(0.0, 0.0), (0.0, 0.0), (0.0, 0.0)]),
    ]
}

impl ProfileRow {
    /// The constant-velocity ramp through the Table 2 range,
    /// `θ(t) = θ_0 + (θ_5 − θ_0) t / 5 s`, at the printed interval ends.
    pub fn ramp_deg(&self) -> [(f64, f64); 3] {
        let (a, b) = self.rom_deg;
        let at = |t: f64| a + (b - a) * t / 5.0;
        [(at(0.0), at(1.0)), (at(1.0), at(3.0)), (at(3.0), at(5.0))]
    }

    /// Largest |printed − ramp|, degrees.
    pub fn max_deviation_deg(&self) -> f64 {
        self.printed_deg.iter().zip(self.ramp_deg()).flat_map(|(p, r)| [(p.0 - r.0).abs(), (p.1 - r.1).abs()]).fold(0.0, f64::max)
    }
}

/// Polar angle (degrees) and radius (m) of the hand about the origin (the
/// shoulder centre, §2.4.1).
fn polar(p: [f64; 2]) -> (f64, f64) {
    (p[1].atan2(p[0]).to_degrees(), p[0].hypot(p[1]))
}

/// Table 7's human hand as a single-joint swing: the angle swept about the
/// shoulder, the radius range, and the progress `s(t) = (φ(t) − φ(0)) /
/// (φ(5 s) − φ(0))` at 1 s and 3 s.
#[derive(Debug, Clone, PartialEq)]
pub struct SwingCheck {
    pub start_deg: f64,
    pub end_deg: f64,
    pub radius_min_m: f64,
    pub radius_max_m: f64,
    pub progress_1s: f64,
    pub progress_3s: f64,
}

fn value_at(time_s: &[f64], values: &[f64], t: f64) -> f64 {
    let i = time_s.iter().position(|&x| (x - t).abs() < 1e-9).expect("sample time is in the table");
    values[i]
}

/// [`SwingCheck`] of Table 7's human hand.
pub fn table7_swing() -> SwingCheck {
    let t = table7();
    let polar: Vec<(f64, f64)> = t.human.iter().map(|&p| polar(p)).collect();
    let phi: Vec<f64> = polar.iter().map(|p| p.0).collect();
    let (start, end) = (phi[0], phi[phi.len() - 1]);
    let s = |time| (value_at(&t.time_s, &phi, time) - start) / (end - start);
    SwingCheck {
        start_deg: start,
        end_deg: end,
        radius_min_m: polar.iter().map(|p| p.1).fold(f64::INFINITY, f64::min),
        radius_max_m: polar.iter().map(|p| p.1).fold(0.0, f64::max),
        progress_1s: s(1.0),
        progress_3s: s(3.0),
    }
}

/// Table 6's human hand fitted by a planar two-link arm (shoulder at the
/// origin, upper arm `L1`, forearm `L2 = L − L1` with `L` the start radius,
/// both links along +x at t = 0), the shoulder and elbow moving through
/// their Tables 4/5 ranges (91.3°, 93.5°) with one common progress `s(t)`.
/// For a given `L1` the elbow angle follows from the hand's radius,
/// `cos θ2 = (r² − L1² − L2²)/(2 L1 L2)`, then `s = θ2/93.5°` and
/// `θ1 = 91.3° s`; `L1` is chosen on a 0.1 mm grid to minimise the RMS
/// distance between the arm's hand and the table.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoLinkCheck {
    pub upper_arm_m: f64,
    pub forearm_m: f64,
    pub rms_residual_m: f64,
    pub max_residual_m: f64,
    pub progress_1s: f64,
    pub progress_3s: f64,
}

/// [`TwoLinkCheck`] of Table 6's human hand.
pub fn table6_two_link() -> TwoLinkCheck {
    let t = table6();
    let (shoulder_end, elbow_end) = (91.3_f64.to_radians(), 93.5_f64.to_radians());
    let length = polar(t.human[0]).1;
    let evaluate = |l1: f64| {
        let l2 = length - l1;
        let mut progress = Vec::with_capacity(t.human.len());
        let mut residuals = Vec::with_capacity(t.human.len());
        for &p in &t.human {
            let r2 = p[0] * p[0] + p[1] * p[1];
            let c = ((r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
            let th2 = c.acos();
            let s = th2 / elbow_end;
            let th1 = shoulder_end * s;
            let hand = [l1 * th1.cos() + l2 * (th1 + th2).cos(), l1 * th1.sin() + l2 * (th1 + th2).sin()];
            residuals.push(sinew_metrics::euclidean(&hand, &p));
            progress.push(s);
        }
        let rms = (residuals.iter().map(|e| e * e).sum::<f64>() / residuals.len() as f64).sqrt();
        (rms, residuals.iter().copied().fold(0.0, f64::max), progress)
    };
    let mut best = (f64::INFINITY, 0.0);
    // L1 from 0.15 m to 0.40 m in 0.1 mm steps.
    for k in 0..=2500 {
        let l1 = 0.15 + 1e-4 * f64::from(k);
        let (rms, _, _) = evaluate(l1);
        if rms < best.0 {
            best = (rms, l1);
        }
    }
    let l1 = best.1;
    let (rms, max, progress) = evaluate(l1);
    TwoLinkCheck {
        upper_arm_m: l1,
        forearm_m: length - l1,
        rms_residual_m: rms,
        max_residual_m: max,
        progress_1s: value_at(&t.time_s, &progress, 1.0),
        progress_3s: value_at(&t.time_s, &progress, 3.0),
    }
}

/// Table 1 (volunteers): (item, printed max, printed min, mean, sd).
pub const TABLE1: [(&str, f64, f64, f64, f64); 3] =
    [("Age (year)", 35.0, 20.0, 26.0, 3.2), ("Height (cm)", 161.0, 184.0, 169.24, 6.41), ("Weight (kg)", 49.0, 82.0, 66.43, 8.23)];

/// The outcome of one comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The recomputed value rounds to the printed one, or the stated bound
    /// or relation holds.
    Agrees,
    /// It does not; the difference is reported.
    Disagrees,
}

/// One claimed value beside the value recomputed from the paper's data.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Where the claim is printed.
    pub source: &'static str,
    pub quantity: String,
    /// The claim, as printed.
    pub paper: String,
    /// What follows from the paper's data.
    pub sinew: String,
    /// The size of the disagreement with its unit (empty when agreeing
    /// and there is nothing to report).
    pub difference: String,
    pub verdict: Verdict,
}

/// A printed number: value, text, half a unit of its last printed digit,
/// and how to show the recomputed value (one more decimal, unit).
struct Printed {
    value: f64,
    text: String,
    half_unit: f64,
    decimals: usize,
    unit: &'static str,
}

/// A printed bound: `sinew ≤ limit` (`at_most`) or `sinew ≥ limit`.
struct Bound {
    limit: f64,
    at_most: bool,
    text: String,
    unit: &'static str,
    decimals: usize,
}

fn equal_check(source: &'static str, quantity: String, p: Printed, sinew: f64) -> Comparison {
    let d = sinew - p.value;
    // The recomputed value agrees when it rounds to the printed value; a
    // 1e-9 relative slack absorbs binary representation of the decimals.
    let agrees = d.abs() <= p.half_unit * (1.0 + 1e-9);
    let (decimals, unit) = (p.decimals + 1, p.unit);
    Comparison {
        source,
        quantity,
        paper: p.text,
        sinew: format!("{sinew:.decimals$}{unit}"),
        difference: format!("{d:+.decimals$}{unit}"),
        verdict: if agrees { Verdict::Agrees } else { Verdict::Disagrees },
    }
}

fn bound_check(source: &'static str, quantity: String, b: Bound, sinew: f64, sinew_text: String) -> Comparison {
    let holds = if b.at_most { sinew <= b.limit } else { sinew >= b.limit };
    let excess = if b.at_most { sinew - b.limit } else { b.limit - sinew };
    let (decimals, unit) = (b.decimals, b.unit);
    Comparison {
        source,
        quantity,
        paper: b.text,
        sinew: sinew_text,
        difference: if holds { String::new() } else { format!("{} by {excess:.decimals$}{unit}", if b.at_most { "exceeds" } else { "falls short" }) },
        verdict: if holds { Verdict::Agrees } else { Verdict::Disagrees },
    }
}

const MM: f64 = 1000.0;

/// Every comparison of the report, in report order.
pub fn comparisons() -> Vec<Comparison> {
    let mut out = Vec::new();
    let (t6, t7) = (table6(), table7());
    let (exo6, end6) = (fit(&t6.human, &t6.exoskeleton), fit(&t6.human, &t6.end_effector));
    let (exo7, end7) = (fit(&t7.human, &t7.exoskeleton), fit(&t7.human, &t7.end_effector));

    // §3.2 Fréchet distances.
    for (label, claim, f) in [
        ("end-effector, flexion/extension (Table 7)", claims::FRECHET_END_FE_MM, &end7),
        ("end-effector, horizontal add./abd. (Table 6)", claims::FRECHET_END_HAA_MM, &end6),
        ("exoskeleton, flexion/extension (Table 7)", claims::FRECHET_EXO_FE_MM, &exo7),
        ("exoskeleton, horizontal add./abd. (Table 6)", claims::FRECHET_EXO_HAA_MM, &exo6),
    ] {
        out.push(equal_check(
            "§3.2",
            format!("discrete Fréchet distance, {label}"),
            Printed { value: claim, text: format!("{claim:.0} mm"), half_unit: 0.5, decimals: 0, unit: " mm" },
            f.frechet_m * MM,
        ));
    }
    // Abstract / §4.1 / §5 bounds on the Fréchet "error".
    for (label, bound, a, b) in [("exoskeleton", claims::EXO_ERROR_MAX_MM, &exo6, &exo7), ("end-effector", claims::END_ERROR_MAX_MM, &end6, &end7)] {
        let worst = a.frechet_m.max(b.frechet_m) * MM;
        out.push(bound_check(
            "abstract, §4.1, §5",
            format!("largest Fréchet distance (\"error\"), {label}, both movements"),
            Bound { limit: bound, at_most: true, text: format!("≤ {bound:.0} mm"), unit: " mm", decimals: 1 },
            worst,
            format!("{worst:.1} mm"),
        ));
    }
    // §3.3 R², movements assigned in the order of Tables 6, 7.
    for (mech, claims_pair, fits) in [("end-effector", claims::R2_END, [&end6, &end7]), ("exoskeleton", claims::R2_EXO, [&exo6, &exo7])] {
        for (k, (claim, f)) in claims_pair.iter().zip(fits).enumerate() {
            let table = if k == 0 { "Table 6, horizontal add./abd." } else { "Table 7, flexion/extension" };
            out.push(equal_check(
                "§3.3",
                format!("R² (eq. 2, pooled over x, y), {mech}, {table}"),
                Printed { value: *claim, text: format!("{claim:.4}"), half_unit: 0.00005, decimals: 4, unit: "" },
                f.r2.pooled,
            ));
        }
    }
    for (mech, bound, a, b) in [("exoskeleton", claims::R2_EXO_MIN, &exo6, &exo7), ("end-effector", claims::R2_END_MIN, &end6, &end7)] {
        let worst = a.r2.pooled.min(b.r2.pooled);
        out.push(bound_check(
            "abstract, §4.1, §5",
            format!("smallest R² (pooled), {mech}, both movements"),
            Bound { limit: bound, at_most: false, text: format!("≥ {bound:.4}"), unit: "", decimals: 5 },
            worst,
            format!("{worst:.5}"),
        ));
    }

    // Table 7's human hand vs Tables 2/4.
    let sw = table7_swing();
    let swept = sw.end_deg - sw.start_deg;
    out.push(equal_check(
        "Table 7 vs Tables 2, 4",
        "angle swept by the human hand about the shoulder in Table 7 (flexion/extension, elbow at 0°)".into(),
        Printed { value: 92.1, text: "92.1° (0–92.1°)".into(), half_unit: 0.05, decimals: 1, unit: "°" },
        swept,
    ));
    for (t, printed, s) in [(1.0, 0.2, sw.progress_1s), (3.0, 0.6, sw.progress_3s)] {
        out.push(equal_check(
            "Table 7 vs Table 4",
            format!("fraction of the movement done at {t:.0} s, Table 7 human hand"),
            Printed { value: printed, text: format!("{printed:.1} (Table 4: {:.2}° of 92.1°)", 92.1 * printed), half_unit: 0.005, decimals: 2, unit: "" },
            s,
        ));
    }
    let tl = table6_two_link();
    for (t, printed, s) in [(1.0, 0.2, tl.progress_1s), (3.0, 0.6, tl.progress_3s)] {
        out.push(equal_check(
            "Table 6 vs Tables 4, 5",
            format!("fraction of the movement done at {t:.0} s, Table 6 human hand (two-link arm fit, model-based)"),
            Printed {
                value: printed,
                text: format!("{printed:.1} (Tables 4/5: {:.2}°, {:.2}°)", 91.3 * printed, 93.5 * printed),
                half_unit: 0.005,
                decimals: 2,
                unit: "",
            },
            s,
        ));
    }

    // Tables 4/5 vs Table 2 and a constant-velocity ramp.
    for row in profile_rows() {
        let dev = row.max_deviation_deg();
        let fmt_pairs = |p: [(f64, f64); 3]| p.iter().map(|(a, b)| format!("{}→{}", trim(*a), trim(*b))).collect::<Vec<_>>().join(", ");
        let agrees = dev <= 0.005 + 1e-9;
        out.push(Comparison {
            source: row.table,
            quantity: format!("{} angle, {}: interval ends 0–1, 1–3, 3–5 s vs the Table 2 range on a uniform 5-s ramp", row.joint, row.movement),
            paper: fmt_pairs(row.printed_deg),
            sinew: fmt_pairs(row.ramp_deg()),
            difference: if agrees { String::new() } else { format!("{dev:.2}° (largest)") },
            verdict: if agrees { Verdict::Agrees } else { Verdict::Disagrees },
        });
    }

    // Table 8 RMS row.
    let t8 = table8();
    let rms = table8_rms();
    for (k, (label, text, printed, half)) in TABLE8_PRINTED_RMS.iter().enumerate() {
        debug_assert_eq!(t8.labels[k], *label);
        let decimals = text.split('.').nth(1).map_or(0, str::len);
        out.push(equal_check(
            "Table 8",
            format!("RMS (eq. 3, n = 21), {}", column_title(label)),
            Printed { value: *printed, text: format!("{text} N"), half_unit: *half, decimals, unit: " N" },
            rms[k],
        ));
    }
    // Ranking by upper-arm RMS, as the paper selects movements.
    let rank = |vals: [f64; 4]| {
        let mut idx: Vec<usize> = (0..4).collect();
        idx.sort_by(|&a, &b| vals[b].total_cmp(&vals[a]));
        idx.iter().map(|&i| TABLE8_MOVEMENTS[i]).collect::<Vec<_>>().join(" > ")
    };
    for (group, offset) in [("upper arm", 0), ("forearm", 1)] {
        let printed = [0, 1, 2, 3].map(|m| TABLE8_PRINTED_RMS[2 * m + offset].2);
        let recomputed = [0, 1, 2, 3].map(|m| rms[2 * m + offset]);
        let (p, s) = (rank(printed), rank(recomputed));
        out.push(Comparison {
            source: "Table 8",
            quantity: format!("movements ranked by {group} RMS"),
            verdict: if p == s { Verdict::Agrees } else { Verdict::Disagrees },
            difference: if p == s { String::new() } else { "order differs".into() },
            paper: p,
            sinew: s,
        });
    }
    // §3.1 statements about the curves, checked against the samples.
    let col = |name: &str| -> Vec<f64> {
        let c = t8.labels.iter().position(|l| l == name).expect("Table 8 column");
        t8.rows.iter().map(|r| r[c]).collect()
    };
    let times = t8.time_s.clone().expect("Table 8 has times");
    let peak = |name: &str| -> (f64, f64) {
        let v = col(name);
        let (i, m) = v.iter().enumerate().fold((0, f64::NEG_INFINITY), |acc, (i, &x)| if x > acc.1 { (i, x) } else { acc });
        (m, times[i])
    };
    for (name, claimed, what) in [
        ("horizontal_forearm", 20.16, "horizontal add./abd., forearm peak 20.16 N"),
        ("horizontal_upper", 56.68, "horizontal add./abd., upper-arm peak 56.68 N"),
        ("vertical_upper", 59.98, "vertical abd./add., upper-arm peak 59.98 N"),
        ("flexion_extension_upper", 61.32, "flexion/extension, upper-arm peak 61.32 N"),
        ("elbow_flexion_forearm", 39.23, "elbow flexion, forearm peak 39.23 N at 5 s"),
    ] {
        let (m, at) = peak(name);
        out.push(bound_check(
            "§3.1 vs Table 8",
            format!("{what}: no Table 8 sample may exceed a stated peak"),
            Bound { limit: claimed, at_most: true, text: format!("peak {claimed:.2} N"), unit: " N", decimals: 2 },
            m,
            format!("largest sample {m:.2} N at {at} s"),
        ));
    }
    for (name, claimed, what, from_s) in [
        ("horizontal_forearm", 18.86, "horizontal add./abd., forearm \"stabilizing around 18.86 N\" (t ≥ 2 s)", 2.0),
        ("horizontal_upper", 55.74, "horizontal add./abd., upper arm \"stabilizing around 55.74 N\" (t ≥ 2 s)", 2.0),
        ("elbow_flexion_upper", 12.4, "elbow flexion, upper arm \"relatively stable at approximately 12.4 N\"", 0.0),
        ("vertical_forearm", 0.7, "vertical abd./add., forearm \"negligible (0.7 N)\"", 0.0),
        ("flexion_extension_forearm", 10.0, "flexion/extension, forearm \"constant near 10 N\"", 0.0),
    ] {
        let v: Vec<f64> = col(name).into_iter().zip(&times).filter(|(_, t)| **t >= from_s - 1e-9).map(|(x, _)| x).collect();
        let (lo, hi) = (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        let inside = claimed >= lo && claimed <= hi;
        let gap = if claimed < lo { lo - claimed } else { claimed - hi };
        out.push(Comparison {
            source: "§3.1 vs Table 8",
            quantity: format!("{what}: the stated level lies within the samples' range"),
            paper: format!("{claimed} N"),
            sinew: format!("samples {lo:.2}–{hi:.2} N"),
            difference: if inside { String::new() } else { format!("outside by {gap:.2} N") },
            verdict: if inside { Verdict::Agrees } else { Verdict::Disagrees },
        });
    }

    // Table 9 mobility.
    for row in table9() {
        let d = row.recomputed_f - row.printed_f;
        out.push(Comparison {
            source: "Table 9",
            quantity: format!(
                "mobility F = 3n − 2P_L − P_H, {} (n = {}, P_L = {}, P_H = {})",
                row.mechanism, row.moving_links, row.lower_pairs, row.higher_pairs
            ),
            paper: format!("F = {}", row.printed_f),
            sinew: format!("F = {}", row.recomputed_f),
            difference: if d == 0 { String::new() } else { format!("{d:+}") },
            verdict: if d == 0 { Verdict::Agrees } else { Verdict::Disagrees },
        });
    }
    let end = &table9()[1];
    out.push(Comparison {
        source: "§2.3.2, §3.2 vs Table 9",
        quantity: "end-effector degrees of freedom stated in the text (\"3-DOF linkage system\") vs Table 9".into(),
        paper: format!("text: 3; Table 9: {}", end.printed_f),
        sinew: format!("eq. (1) on Table 9's counts: {}", end.recomputed_f),
        difference: format!("Table 9 − text = {:+}", end.printed_f - 3),
        verdict: if end.printed_f == 3 { Verdict::Agrees } else { Verdict::Disagrees },
    });

    // Table 1 ranges.
    for (item, max, min, mean, _sd) in TABLE1 {
        let ordered = max >= min;
        let (lo, hi) = (max.min(min), max.max(min));
        out.push(Comparison {
            source: "Table 1",
            quantity: format!("{item}: Max ≥ Min, and the mean inside [Min, Max]"),
            paper: format!("Max {}, Min {}, mean {}", trim(max), trim(min), trim(mean)),
            sinew: format!(
                "Max {} Min; mean {} the range {}–{}",
                if ordered { "≥" } else { "<" },
                if mean >= lo && mean <= hi { "inside" } else { "outside" },
                trim(lo),
                trim(hi)
            ),
            difference: if ordered { String::new() } else { format!("Max − Min = {}", trim(max - min)) },
            verdict: if ordered && mean >= lo && mean <= hi { Verdict::Agrees } else { Verdict::Disagrees },
        });
    }
    out
}

/// Shortest decimal text of a printed value (`18.26`, `-6.66`, `0`).
fn trim(v: f64) -> String {
    let s = format!("{:.2}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

fn column_title(label: &str) -> String {
    let (movement, group) = label.rsplit_once('_').expect("label has a group");
    let movement = match movement {
        "elbow_flexion" => "elbow flexion",
        "horizontal" => "horizontal adduction/abduction",
        "vertical" => "vertical abduction/adduction",
        "flexion_extension" => "flexion/extension",
        other => other,
    };
    format!("{movement}, {}", if group == "upper" { "upper arm" } else { "forearm" })
}

fn opt4(v: Option<f64>) -> String {
    v.map_or_else(|| "undefined".into(), |x| format!("{x:.4}"))
}

/// The Markdown report: every claim beside the recomputed value, the full
/// trajectory-fit tables, and what cannot be recomputed.
pub fn report() -> String {
    let comps = comparisons();
    let mut s = String::new();
    let n_dis = comps.iter().filter(|c| c.verdict == Verdict::Disagrees).count();
    let _ = writeln!(s, "# Han, Feng & Zhu: the paper's tables recomputed from its own numbers\n");
    let _ = writeln!(
        s,
        "Paper: H. Han, L. Feng, Q. Zhu, \"Design and Analysis of Rehabilitation Training Mechanism Based on \
         Upper Limb Rehabilitation Movements\". Generated by `sinew metrics han-feng-zhu-report` \
         (crate `sinew-rehab`, module `han_feng_zhu`). The paper's Tables 6, 7 and 8 are transcribed verbatim in \
         `crates/sinew-rehab/data/`; Tables 1, 2, 4, 5, 9 and the claimed values are constants in the module.\n"
    );
    let _ = writeln!(
        s,
        "A printed value **agrees** when the value recomputed from the paper's own data rounds to it (|Δ| ≤ half a \
         unit of its last printed digit); a stated bound agrees when it holds. Nothing is tuned to the claims. \
         Trajectory tables print no unit; positions are read as metres (the hand starts 0.550 m from the shoulder \
         centre, the origin of §2.4.1).\n"
    );
    let _ = writeln!(s, "**{} comparisons, {} agree, {} disagree.**\n", comps.len(), comps.len() - n_dis, n_dis);

    let _ = writeln!(s, "## 1. Every claim beside the recomputed value\n");
    let _ = writeln!(s, "| # | Where | Quantity | Paper | Recomputed (Sinew) | Difference | Verdict |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for (i, c) in comps.iter().enumerate() {
        let verdict = match c.verdict {
            Verdict::Agrees => "agrees",
            Verdict::Disagrees => "**DISAGREES**",
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            i + 1,
            c.source,
            c.quantity,
            c.paper,
            c.sinew,
            if c.difference.is_empty() { "—" } else { &c.difference },
            verdict
        );
    }

    // Trajectory fits in full.
    let _ = writeln!(s, "\n## 2. Tables 6–7: the trajectories compared\n");
    let _ = writeln!(
        s,
        "Human hand (reference `y`) against each mechanism's end point (`ŷ`), the 21 samples printed, x–y. \
         R² per axis is eq. (2) on that axis (`1 − Σ(y − ŷ)²/Σ(y − ȳ)²`, ȳ the human mean on the axis); \
         *pooled* adds the sums over x and y before the ratio (each axis about its own mean); *flattened* treats \
         the 42 numbers as one series about one grand mean (MATLAB `y(:)`); r² is the squared Pearson \
         correlation, which ignores offset and scale errors. Fréchet: the discrete Fréchet distance of the two \
         21-point curves, by the full table and by the linear-memory programme; the endpoint bound \
         `max(‖y_1 − ŷ_1‖, ‖y_21 − ŷ_21‖)` is a lower bound of both the discrete and the continuous Fréchet \
         distance, whatever the sampling.\n"
    );
    let _ = writeln!(
        s,
        "| Table | Mechanism | R² x | R² y | R² pooled | R² flattened | r² x | r² y | RMSE x (mm) | RMSE y (mm) | \
         RMSE 2-D (mm) | max ‖Δ‖ (mm) | Fréchet (mm) | Fréchet, linear memory (mm) | endpoint bound (mm) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for t in [table6(), table7()] {
        for (mech, cand) in [("exoskeleton", &t.exoskeleton), ("end-effector", &t.end_effector)] {
            let f = fit(&t.human, cand);
            let _ = writeln!(
                s,
                "| {} ({}) | {} | {} | {} | {:.4} | {:.4} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
                t.table,
                t.movement,
                mech,
                opt4(f.r2.per_axis[0]),
                opt4(f.r2.per_axis[1]),
                f.r2.pooled,
                f.r2.flattened,
                opt4(f.pearson_r2[0]),
                opt4(f.pearson_r2[1]),
                f.rmse.per_axis[0] * MM,
                f.rmse.per_axis[1] * MM,
                f.rmse.euclidean * MM,
                f.max_distance_m * MM,
                f.frechet_m * MM,
                f.frechet_linear_memory_m * MM,
                f.endpoint_bound_m * MM
            );
        }
    }
    // Which R² definition and movement order come closest to §3.3.
    let _ = writeln!(s, "\n### Which R² the paper appears to use\n");
    let _ = writeln!(
        s,
        "§3.3 prints four R² values without naming the movements. Largest |recomputed − printed| over the four, \
         for each definition and each assignment of the printed pairs to the movements:\n"
    );
    let _ = writeln!(s, "| Definition | printed order = Tables 6, 7 | printed order = Tables 7, 6 |");
    let _ = writeln!(s, "|---|---|---|");
    let (t6, t7) = (table6(), table7());
    let fits = [[fit(&t6.human, &t6.end_effector), fit(&t7.human, &t7.end_effector)], [fit(&t6.human, &t6.exoskeleton), fit(&t7.human, &t7.exoskeleton)]];
    let printed = [claims::R2_END, claims::R2_EXO];
    type Getter = fn(&Fit) -> f64;
    let defs: [(&str, Getter); 2] = [("pooled (Sinew)", |f: &Fit| f.r2.pooled), ("flattened (one grand mean)", |f: &Fit| f.r2.flattened)];
    let mut best: (f64, &str, &str) = (f64::INFINITY, "", "");
    for (name, get) in defs {
        let worst = |swap: bool| {
            let mut w: f64 = 0.0;
            for (mech_fits, mech_printed) in fits.iter().zip(&printed) {
                for (k, claim) in mech_printed.iter().enumerate() {
                    let movement = if swap { 1 - k } else { k };
                    w = w.max((get(&mech_fits[movement]) - claim).abs());
                }
            }
            w
        };
        for (swap, order) in [(false, "Tables 6, 7"), (true, "Tables 7, 6")] {
            if worst(swap) < best.0 {
                best = (worst(swap), name, order);
            }
        }
        let _ = writeln!(s, "| {name} | {:.4} | {:.4} |", worst(false), worst(true));
    }
    let _ = writeln!(
        s,
        "\nRecomputed values (end-effector, exoskeleton): pooled Table 6 {:.4}, {:.4}; Table 7 {:.4}, {:.4}. \
         Flattened Table 6 {:.4}, {:.4}; Table 7 {:.4}, {:.4}. Printed: end-effector 0.9942, 0.9910; \
         exoskeleton 0.9988, 0.9975.\n",
        fits[0][0].r2.pooled,
        fits[1][0].r2.pooled,
        fits[0][1].r2.pooled,
        fits[1][1].r2.pooled,
        fits[0][0].r2.flattened,
        fits[1][0].r2.flattened,
        fits[0][1].r2.flattened,
        fits[1][1].r2.flattened
    );
    // Does any single axis's R² or r² round to a printed value?
    let all_printed = [claims::R2_END, claims::R2_EXO].concat();
    let per_axis_hits = |get: &dyn Fn(&Fit) -> Vec<Option<f64>>| -> Vec<String> {
        let mut hits = Vec::new();
        for (m, mech) in ["end-effector", "exoskeleton"].iter().enumerate() {
            for (t, table) in ["Table 6", "Table 7"].iter().enumerate() {
                for (k, v) in get(&fits[m][t]).iter().enumerate() {
                    if let Some(v) = v
                        && all_printed.iter().any(|p| (v - p).abs() <= 0.00005)
                    {
                        hits.push(format!("{mech} {table} {} = {v:.5}", ["x", "y"][k]));
                    }
                }
            }
        }
        hits
    };
    let describe = |hits: Vec<String>| if hits.is_empty() { "none".to_string() } else { hits.join("; ") };
    let _ = writeln!(
        s,
        "The table of comparisons uses Sinew's pooled definition and the order of Tables 6, 7; the alternatives \
         above are shown so the reader can judge. {} Single-axis values that round to one of the four printed \
         numbers: R² (eq. 2 on one axis): {}; squared Pearson r²: {}.\n",
        if best.0 > 0.00005 {
            format!(
                "No combination reproduces all four printed values to their last digit; the closest is the {} \
                 definition with the printed pairs in the order {}, within {:.4}.",
                best.1, best.2, best.0
            )
        } else {
            format!("The {} definition in the order {} reproduces all four printed values.", best.1, best.2)
        },
        describe(per_axis_hits(&|f: &Fit| f.r2.per_axis.clone())),
        describe(per_axis_hits(&|f: &Fit| f.pearson_r2.clone()))
    );

    let sw = table7_swing();
    let tl = table6_two_link();
    let _ = writeln!(s, "### The human trajectories against Tables 2, 4, 5\n");
    let vertical = profile_rows().into_iter().find(|r| r.movement == "vertical abduction/adduction").expect("row");
    let vertical_range = vertical.rom_deg.1 - vertical.rom_deg.0;
    let hanging_start = -90.0 + vertical.rom_deg.0;
    let hanging_end = -90.0 + vertical.rom_deg.1;
    let _ = writeln!(
        s,
        "* Table 7 (flexion/extension, elbow at 0° by Table 5): the human hand stays {:.4}–{:.4} m from the \
         origin, a single-joint swing, from {:.2}° to {:.2}° — {:.2}° in all, against 92.1° for \
         flexion/extension in Table 4. The vertical abduction/adduction range of Table 2 is {:.1}° ({}° to {}°); \
         with the arm hanging at −90° it runs from {:.1}° to {:.1}°; the table's ends differ from these by \
         {:.2}° and {:.2}°.",
        sw.radius_min_m,
        sw.radius_max_m,
        sw.start_deg,
        sw.end_deg,
        sw.end_deg - sw.start_deg,
        vertical_range,
        trim(vertical.rom_deg.0),
        trim(vertical.rom_deg.1),
        hanging_start,
        hanging_end,
        (sw.start_deg - hanging_start).abs(),
        (sw.end_deg - hanging_end).abs()
    );
    let _ = writeln!(
        s,
        "* Its time profile: {:.3} of the swing is done at 1 s and {:.3} at 3 s; Tables 4–5 print 0.2 and 0.6 \
         (a uniform ramp) for every movement.",
        sw.progress_1s, sw.progress_3s
    );
    let _ = writeln!(
        s,
        "* Table 6 (horizontal adduction/abduction) is fitted by a planar two-link arm, shoulder 0–91.3° and \
         elbow 0–93.5° with one common progress: upper arm {:.4} m, forearm {:.4} m, residual RMS {:.1} mm, \
         largest {:.1} mm (model-based). The progress is {:.3} at 1 s and {:.3} at 3 s, the same slow-start \
         profile as Table 7, not the 0.2 and 0.6 of Tables 4–5.\n",
        tl.upper_arm_m,
        tl.forearm_m,
        tl.rms_residual_m * MM,
        tl.max_residual_m * MM,
        tl.progress_1s,
        tl.progress_3s
    );

    let _ = writeln!(s, "## 3. Table 8: the RMS row\n");
    let t8 = table8();
    let steps = |c: usize| -> Vec<f64> { t8.rows.windows(2).take(6).map(|w| w[1][c] - w[0][c]).collect() };
    let constant_step = |c: usize| {
        let st = steps(c);
        st.iter().all(|d| (d - st[0]).abs() < 1e-9).then_some(st[0])
    };
    let progression = match (constant_step(2), constant_step(3)) {
        (Some(u), Some(f)) => format!(
            " From 0 to 1.5 s the horizontal-movement samples rise by a constant {u:.2} N (upper arm) and \
             {f:.2} N (forearm) per 0.25 s."
        ),
        _ => String::new(),
    };
    let _ = writeln!(
        s,
        "Eq. (3) over the 21 printed samples (0–5 s every 0.25 s). The extracted text of the RMS row reads \
         `RMS 12.40 19.20` and on the next line `1 0 45.997 …`; the stray `1 0` are taken as wrapped digits and \
         the first two cells compared as printed.{progression}\n"
    );
    let _ = writeln!(s, "| Column | Printed RMS | Recomputed RMS | Difference | Mean of samples |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for (k, (label, text, printed, _)) in TABLE8_PRINTED_RMS.iter().enumerate() {
        let rms = table8_rms()[k];
        let mean = t8.rows.iter().map(|r| r[k]).sum::<f64>() / t8.rows.len() as f64;
        let _ = writeln!(s, "| {} | {text} | {rms:.4} | {:+.4} | {mean:.4} |", column_title(label), rms - printed);
    }

    let _ = writeln!(s, "\n## 4. Table 9: mobility\n");
    let _ = writeln!(
        s,
        "Eq. (1), `F = 3n − 2P_L − P_H`, n = moving links (the frame excluded; `3(N − 1)` with N counting the \
         frame is the same number).\n"
    );
    let _ = writeln!(s, "| Mechanism | n | P_L | P_H | F printed | F recomputed |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for r in table9() {
        let _ = writeln!(s, "| {} | {} | {} | {} | {} | {} |", r.mechanism, r.moving_links, r.lower_pairs, r.higher_pairs, r.printed_f, r.recomputed_f);
    }
    let spatial_exo = mobility::spatial(2, &[mobility::Joint::Revolute, mobility::Joint::Revolute]).expect("valid joints");
    let _ = writeln!(
        s,
        "\nThe exoskeleton row read as a spatial serial chain of two revolute joints gives the same: \
         F = 6·2 − 2·5 = {spatial_exo}. The end-effector's higher pairs are not described (cable or steel-band \
         traction, §2.3.2), so its spatial mobility cannot be counted. §2.3.1 describes the exoskeleton as a \
         2-DOF shoulder module plus a 1-DOF elbow module (three revolute pairs; n = 3, P_L = 3 would give \
         F = {}) and as \"5 passive adjustable degrees of freedom … simplified to 2\"; Table 9 counts the \
         simplified 2-joint drive.\n",
        mobility::planar(3, 3, 0)
    );

    let smallest_bound = [table6(), table7()]
        .iter()
        .flat_map(|t| [fit(&t.human, &t.exoskeleton), fit(&t.human, &t.end_effector)])
        .map(|f| f.endpoint_bound_m * MM)
        .fold(f64::INFINITY, f64::min);
    let largest_claim =
        [claims::FRECHET_END_FE_MM, claims::FRECHET_END_HAA_MM, claims::FRECHET_EXO_FE_MM, claims::FRECHET_EXO_HAA_MM].into_iter().fold(0.0, f64::max);
    let bound_sentence = if smallest_bound > largest_claim {
        format!(
            "never below the endpoint bound, whose smallest value ({smallest_bound:.1} mm) already exceeds every \
             printed Fréchet value (at most {largest_claim:.0} mm)"
        )
    } else {
        format!("never below the endpoint bound (smallest {smallest_bound:.1} mm)")
    };
    let _ = writeln!(s, "## 5. What cannot be recomputed from the paper\n");
    let _ = writeln!(
        s,
        "* The trajectories at ADAMS's own resolution: only 21 samples per curve are printed (the data are \
         \"available from the corresponding author upon reasonable request\"). The Fréchet values above are \
         exact for the printed curves; a denser sampling can change them, but {bound_sentence}.\n\
         * The muscle forces themselves (OpenSim static optimisation on DAS3) and any peak between the 0.25-s \
         samples; the peaks of §3.1 can only be checked not to be exceeded by a sample.\n\
         * The joint torques of Fig. 9 and the 40 N·m threshold claims: the paper prints no torque values.\n\
         * Table 3 (model summary) is descriptive. Table 2 labels vertical abduction/adduction as a sagittal \
         and flexion/extension as a coronal shoulder range, the reverse of the definitions in §2.1, and puts \
         shoulder internal/external rotation under \"Elbow coronal plane ROM\"; these are labels, not numbers, \
         and are noted only."
    );
    s
}
