//! The upper-limb arm paper's 7-angle upper-limb arm, and a numerical check of the
//! kinematic algebra it prints.
//!
//! The paper (J. Eng. Sci. Technol. Rev. 17(2), 2024,
//! doi:10.25103/jestr.172.02) builds the arm from elementary rotations
//! `R_X`, `R_Y`, `R_Z` (eqs. 1–6, 9–12, 15–18), composed body-fixed as
//!
//! ```text
//! ⁰R = R_Y(−90) R_Z(θ1) R_X(−90) R_Z(θ2) R_Y(−90) R_Z(α2)     (7)
//! ⁵R = R_Y(−90) R_Z(θ3) R_Y(+90) R_Z(α3)                      (13)
//! ⁷R = R_Y(−90) R_Z(θ4) R_Y(+90) R_Z(θ5)                      (19)
//! ⁷T = ⁰T · ⁵T · ⁷T                                           (21)
//! ```
//!
//! and prints closed forms for ⁰R, ⁵R, ⁷R and the transforms (8), (14),
//! (20). [`algebra_check`] evaluates the compositions numerically and
//! compares every printed entry; [`algebra_report`] writes the result as
//! text (`sinew dh paper-check`). The printed matrices are transcribed
//! verbatim in [`PRINTED`]; where they disagree with the compositions the
//! report says so — the code is never adjusted to a printed typo.
//!
//! Link placement (the paper's translation columns are not rigid-body
//! consistent, see the report): each link lies along the `z` axis of the
//! frame that ends its group, i.e. `⁰T = [⁰R, ⁰R·(0,0,L1)]`,
//! `⁵T = [⁵R, ⁵R·(0,0,L2)]`, `⁷T = [⁷R, ⁷R·(0,0,L3)]` — the humerus along
//! the internal-rotation axis α2, the forearm along the pronation axis α3.
//! The bundled chain [`arm_chain`] (`models/upper_limb_arm.dh.toml`) is the
//! same arm as a modified DH table; tests check that its forward kinematics
//! equals `⁰T·⁵T·⁷T` composed here.

use std::fmt::Write as _;

use nalgebra::{Matrix3, Matrix4, Vector3};

use crate::chain::{Chain, position};

/// The bundled chain file `models/upper_limb_arm.dh.toml`.
pub const ARM_CHAIN_TOML: &str = include_str!("../../../models/upper_limb_arm.dh.toml");
/// The bundled Table 2 range-of-motion spec `models/upper_limb_arm_table2_rom.csv`.
pub const TABLE2_ROM_CSV: &str = include_str!("../../../models/upper_limb_arm_table2_rom.csv");

/// Coordinate names in the paper's order (Table 2 columns).
pub const ANGLE_NAMES: [&str; 7] = ["theta1", "theta2", "alpha2", "theta3", "alpha3", "theta4", "theta5"];

/// The paper's arm as a DH chain (parsed from the bundled file).
pub fn arm_chain() -> Chain {
    Chain::from_toml_str(ARM_CHAIN_TOML, "models/upper_limb_arm.dh.toml").expect("bundled chain file is valid")
}

/// Link lengths L1 (shoulder–elbow), L2 (elbow–wrist), L3 (wrist–hand), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lengths {
    pub l1_m: f64,
    pub l2_m: f64,
    pub l3_m: f64,
}

impl Lengths {
    /// The lengths stored in the bundled chain (`d` of α2 and α3, tool `z`).
    pub fn of_bundled_chain() -> Self {
        let c = arm_chain();
        Self { l1_m: c.joints[2].d_m, l2_m: c.joints[4].d_m, l3_m: c.tool[(2, 3)] }
    }
}

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

const D90: f64 = std::f64::consts::FRAC_PI_2;

/// Eq. (7): `R_Y(−90) R_Z(θ1) R_X(−90) R_Z(θ2) R_Y(fifth) R_Z(α2)`, with
/// `fifth_rad = −π/2` as eq. (7) prints it, or `+π/2` as eq. (5) defines
/// ²R{Y}. Angles in rad.
pub fn shoulder_rotation(theta1: f64, theta2: f64, alpha2: f64, fifth_rad: f64) -> Matrix3<f64> {
    ry(-D90) * rz(theta1) * rx(-D90) * rz(theta2) * ry(fifth_rad) * rz(alpha2)
}

/// Eq. (13): `R_Y(−90) R_Z(θ3) R_Y(+90) R_Z(α3)`.
pub fn elbow_rotation(theta3: f64, alpha3: f64) -> Matrix3<f64> {
    ry(-D90) * rz(theta3) * ry(D90) * rz(alpha3)
}

/// Eq. (19): `R_Y(−90) R_Z(θ4) R_Y(+90) R_Z(θ5)`.
pub fn wrist_rotation(theta4: f64, theta5: f64) -> Matrix3<f64> {
    ry(-D90) * rz(theta4) * ry(D90) * rz(theta5)
}

/// `[R, R·(0,0,L)]`: a rotation followed by a link of length `L` along the
/// new `z`.
pub fn link_transform(r: &Matrix3<f64>, length_m: f64) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    let p = r * Vector3::new(0.0, 0.0, length_m);
    t[(0, 3)] = p.x;
    t[(1, 3)] = p.y;
    t[(2, 3)] = p.z;
    t
}

/// Shoulder, elbow and wrist transforms `⁰T, ⁵T, ⁷T` composed from the
/// elementary rotations (eq. 7 as printed) with the links along `z`.
/// `q` = (θ1, θ2, α2, θ3, α3, θ4, θ5), rad.
pub fn composed_transforms(q: &[f64; 7], l: &Lengths) -> [Matrix4<f64>; 3] {
    [
        link_transform(&shoulder_rotation(q[0], q[1], q[2], -D90), l.l1_m),
        link_transform(&elbow_rotation(q[3], q[4]), l.l2_m),
        link_transform(&wrist_rotation(q[5], q[6]), l.l3_m),
    ]
}

/// Hand frame `⁰T·⁵T·⁷T` (eq. 21) from the composed transforms.
pub fn composed_hand(q: &[f64; 7], l: &Lengths) -> Matrix4<f64> {
    let [a, b, c] = composed_transforms(q, l);
    a * b * c
}

/// Sines and cosines of the seven angles, and the link lengths.
#[derive(Debug, Clone, Copy)]
pub struct Vars {
    pub s1: f64,
    pub c1: f64,
    pub s2: f64,
    pub c2: f64,
    pub sa2: f64,
    pub ca2: f64,
    pub s3: f64,
    pub c3: f64,
    pub sa3: f64,
    pub ca3: f64,
    pub s4: f64,
    pub c4: f64,
    pub s5: f64,
    pub c5: f64,
    pub l1: f64,
    pub l2: f64,
    pub l3: f64,
}

impl Vars {
    pub fn new(q: &[f64; 7], l: &Lengths) -> Self {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let (sa2, ca2) = q[2].sin_cos();
        let (s3, c3) = q[3].sin_cos();
        let (sa3, ca3) = q[4].sin_cos();
        let (s4, c4) = q[5].sin_cos();
        let (s5, c5) = q[6].sin_cos();
        Self { s1, c1, s2, c2, sa2, ca2, s3, c3, sa3, ca3, s4, c4, s5, c5, l1: l.l1_m, l2: l.l2_m, l3: l.l3_m }
    }
}

/// One matrix entry: its expression as text and as a function.
#[derive(Clone, Copy)]
pub struct Entry {
    pub text: &'static str,
    pub f: fn(&Vars) -> f64,
}

const fn e(text: &'static str, f: fn(&Vars) -> f64) -> Entry {
    Entry { text, f }
}
const ZERO: Entry = e("0", |_| 0.0);

/// A closed-form 3×3 rotation or 3×4 `[R p]` transform.
pub type Table = [[Entry; 4]; 3];

/// Closed form of ⁰R printed after eq. (7) (= the rotation block of eq. 8),
/// with eq. (8)'s translation.
pub const PRINTED_0T: Table = [
    [e("Cθ2·Sα2", |v| v.c2 * v.sa2), e("Cθ2·Cα2", |v| v.c2 * v.ca2), e("−Sθ2", |v| -v.s2), ZERO],
    [
        e("−Sθ1·Sθ2·Sα2 + Cθ1·Cα2", |v| -v.s1 * v.s2 * v.sa2 + v.c1 * v.ca2),
        e("−Sθ1·Sθ2·Cα2 − Cθ1·Sα2", |v| -v.s1 * v.s2 * v.ca2 - v.c1 * v.sa2),
        e("−Sθ1·Cθ2", |v| -v.s1 * v.c2),
        e("L1·Cθ1", |v| v.l1 * v.c1),
    ],
    [
        e("−Cθ1·Sθ2·Sα2 − Sθ1·Cα2", |v| -v.c1 * v.s2 * v.sa2 - v.s1 * v.ca2),
        e("−Cθ1·Sθ2·Cα2 + Sθ1·Sα2", |v| -v.c1 * v.s2 * v.ca2 + v.s1 * v.sa2),
        e("−Cθ1·Cθ2", |v| -v.c1 * v.c2),
        ZERO,
    ],
];

/// ⁵R as printed (closed form of eq. 13), with eq. (14)'s translation.
pub const PRINTED_5T: Table = [
    [e("Cα3", |v| v.ca3), e("−Sα3", |v| -v.sa3), ZERO, ZERO],
    [e("Cθ3·Sα3", |v| v.c3 * v.sa3), e("Cθ3·Cα3", |v| v.c3 * v.ca3), e("Sθ3", |v| v.s3), ZERO],
    [e("−Sθ3·Sα3", |v| -v.s3 * v.sa3), e("−Sθ3·Cα3", |v| -v.s3 * v.ca3), e("Cθ3", |v| v.c3), e("L2", |v| v.l2)],
];

/// ⁷R as printed (closed form of eq. 19), with eq. (20)'s translation.
pub const PRINTED_7T: Table = [
    [e("Cθ5", |v| v.c5), e("−Sθ5", |v| -v.s5), ZERO, ZERO],
    [e("Cθ4·Sθ5", |v| v.c4 * v.s5), e("Cθ4·Cθ5", |v| v.c4 * v.c5), e("Sθ4", |v| v.s4), ZERO],
    [e("Sθ4·Sθ5", |v| v.s4 * v.s5), e("−Sθ4·Cθ5", |v| -v.s4 * v.c5), e("Cθ4", |v| v.c4), ZERO],
];

/// The printed matrices with their equation labels.
pub const PRINTED: [(&str, &Table); 3] = [("(8)", &PRINTED_0T), ("(14)", &PRINTED_5T), ("(20)", &PRINTED_7T)];

/// Closed forms of the compositions (derived by hand; tests check them
/// against the numerical products). Eq. (7) as printed, link L1 along z.
pub const DERIVED_0T: Table = [
    [PRINTED_0T[0][0], PRINTED_0T[0][1], PRINTED_0T[0][2], e("−L1·Sθ2", |v| -v.l1 * v.s2)],
    [PRINTED_0T[1][0], PRINTED_0T[1][1], PRINTED_0T[1][2], e("−L1·Sθ1·Cθ2", |v| -v.l1 * v.s1 * v.c2)],
    [PRINTED_0T[2][0], PRINTED_0T[2][1], PRINTED_0T[2][2], e("−L1·Cθ1·Cθ2", |v| -v.l1 * v.c1 * v.c2)],
];

/// Eq. (7) with eq. (5)'s ²R{Y+90} in place of ²R{Y−90}.
pub const DERIVED_0R_EQ5: Table = [
    [e("Cθ2·Sα2", |v| v.c2 * v.sa2), e("Cθ2·Cα2", |v| v.c2 * v.ca2), e("Sθ2", |v| v.s2), ZERO],
    [
        e("−Sθ1·Sθ2·Sα2 − Cθ1·Cα2", |v| -v.s1 * v.s2 * v.sa2 - v.c1 * v.ca2),
        e("−Sθ1·Sθ2·Cα2 + Cθ1·Sα2", |v| -v.s1 * v.s2 * v.ca2 + v.c1 * v.sa2),
        e("Sθ1·Cθ2", |v| v.s1 * v.c2),
        ZERO,
    ],
    [
        e("−Cθ1·Sθ2·Sα2 + Sθ1·Cα2", |v| -v.c1 * v.s2 * v.sa2 + v.s1 * v.ca2),
        e("−Cθ1·Sθ2·Cα2 − Sθ1·Sα2", |v| -v.c1 * v.s2 * v.ca2 - v.s1 * v.sa2),
        e("Cθ1·Cθ2", |v| v.c1 * v.c2),
        ZERO,
    ],
];

/// Eq. (13) with link L2 along z.
pub const DERIVED_5T: Table = [
    [PRINTED_5T[0][0], PRINTED_5T[0][1], PRINTED_5T[0][2], ZERO],
    [PRINTED_5T[1][0], PRINTED_5T[1][1], PRINTED_5T[1][2], e("L2·Sθ3", |v| v.l2 * v.s3)],
    [PRINTED_5T[2][0], PRINTED_5T[2][1], PRINTED_5T[2][2], e("L2·Cθ3", |v| v.l2 * v.c3)],
];

/// Eq. (19) with link L3 along z.
pub const DERIVED_7T: Table = [
    [PRINTED_7T[0][0], PRINTED_7T[0][1], PRINTED_7T[0][2], ZERO],
    [PRINTED_7T[1][0], PRINTED_7T[1][1], PRINTED_7T[1][2], e("L3·Sθ4", |v| v.l3 * v.s4)],
    [e("−Sθ4·Sθ5", |v| -v.s4 * v.s5), PRINTED_7T[2][1], PRINTED_7T[2][2], e("L3·Cθ4", |v| v.l3 * v.c4)],
];

/// Evaluate a closed-form table as a 4×4 transform.
pub fn eval_table(t: &Table, v: &Vars) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    for r in 0..3 {
        for c in 0..4 {
            m[(r, c)] = (t[r][c].f)(v);
        }
    }
    m
}

/// Angle sets used by the check: `n` sets with every angle uniform in
/// [−π, π), from a fixed-seed SplitMix64 (Steele et al. 2014) so the report
/// is reproducible.
pub fn sample_angles(n: usize) -> Vec<[f64; 7]> {
    let mut state: u64 = 0x0000_5eed_0000_0007;
    let mut next = || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 11) as f64 / (1u64 << 53) as f64) * 2.0 * std::f64::consts::PI - std::f64::consts::PI
    };
    (0..n).map(|_| std::array::from_fn(|_| next())).collect()
}

/// Number of angle sets in the check.
pub const N_SAMPLES: usize = 24;
/// Entries agree when they differ by less than this at every angle set.
pub const AGREE_TOL: f64 = 1e-12;

/// One disagreeing entry (1-based row and column).
#[derive(Debug, Clone, PartialEq)]
pub struct EntryDiff {
    pub row: usize,
    pub col: usize,
    /// The printed expression (empty for products evaluated numerically).
    pub printed: String,
    /// The closed form of the composition, where one is derived.
    pub composed: String,
    /// Largest |printed − composed| over the angle sets.
    pub max_abs_diff: f64,
}

/// One printed matrix against its composition.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub title: String,
    /// Entries compared (9 for a rotation, 12 for `[R p]`).
    pub n_entries: usize,
    pub disagreements: Vec<EntryDiff>,
}

fn compare(
    title: &str,
    cols: usize,
    samples: &[[f64; 7]],
    l: &Lengths,
    printed: impl Fn(&Vars, &[f64; 7]) -> Matrix4<f64>,
    composed: impl Fn(&[f64; 7]) -> Matrix4<f64>,
    texts: Option<(&Table, &Table)>,
) -> Comparison {
    let mut max = [[0.0f64; 4]; 3];
    for q in samples {
        let v = Vars::new(q, l);
        let (p, c) = (printed(&v, q), composed(q));
        for r in 0..3 {
            for k in 0..cols {
                max[r][k] = max[r][k].max((p[(r, k)] - c[(r, k)]).abs());
            }
        }
    }
    let mut disagreements = Vec::new();
    for r in 0..3 {
        for k in 0..cols {
            if max[r][k] >= AGREE_TOL {
                let (printed, composed) = match texts {
                    Some((p, d)) => (p[r][k].text.to_string(), d[r][k].text.to_string()),
                    None => (String::new(), String::new()),
                };
                disagreements.push(EntryDiff { row: r + 1, col: k + 1, printed, composed, max_abs_diff: max[r][k] });
            }
        }
    }
    Comparison { title: title.to_string(), n_entries: 3 * cols, disagreements }
}

/// Compare every printed matrix with its composition at
/// [`N_SAMPLES`] angle sets.
pub fn algebra_check(l: &Lengths) -> Vec<Comparison> {
    let s = sample_angles(N_SAMPLES);
    let r4 = |m: Matrix3<f64>| link_transform(&m, 0.0);
    let ct = |q: &[f64; 7]| composed_transforms(q, l);
    vec![
        compare(
            "printed ⁰R (closed form of eq. 7)  vs  eq. (7) as printed, ²R{Y−90}",
            3,
            &s,
            l,
            |v, _| eval_table(&PRINTED_0T, v),
            |q| r4(shoulder_rotation(q[0], q[1], q[2], -D90)),
            Some((&PRINTED_0T, &DERIVED_0T)),
        ),
        compare(
            "printed ⁰R (closed form of eq. 7)  vs  eq. (7) with ²R{Y+90} as eq. (5) defines it",
            3,
            &s,
            l,
            |v, _| eval_table(&PRINTED_0T, v),
            |q| r4(shoulder_rotation(q[0], q[1], q[2], D90)),
            Some((&PRINTED_0T, &DERIVED_0R_EQ5)),
        ),
        compare("⁰T eq. (8)  vs  [⁰R  ⁰R·(0,0,L1)]", 4, &s, l, |v, _| eval_table(&PRINTED_0T, v), |q| ct(q)[0], Some((&PRINTED_0T, &DERIVED_0T))),
        compare(
            "printed ⁵R (closed form of eq. 13)  vs  eq. (13)",
            3,
            &s,
            l,
            |v, _| eval_table(&PRINTED_5T, v),
            |q| r4(elbow_rotation(q[3], q[4])),
            Some((&PRINTED_5T, &DERIVED_5T)),
        ),
        compare("⁵T eq. (14)  vs  [⁵R  ⁵R·(0,0,L2)]", 4, &s, l, |v, _| eval_table(&PRINTED_5T, v), |q| ct(q)[1], Some((&PRINTED_5T, &DERIVED_5T))),
        compare(
            "printed ⁷R (closed form of eq. 19)  vs  eq. (19)",
            3,
            &s,
            l,
            |v, _| eval_table(&PRINTED_7T, v),
            |q| r4(wrist_rotation(q[5], q[6])),
            Some((&PRINTED_7T, &DERIVED_7T)),
        ),
        compare("⁷T eq. (20)  vs  [⁷R  ⁷R·(0,0,L3)]", 4, &s, l, |v, _| eval_table(&PRINTED_7T, v), |q| ct(q)[2], Some((&PRINTED_7T, &DERIVED_7T))),
        compare(
            "eq. (21) ⁰T·⁵T·⁷T of the printed (8), (14), (20)  vs  the composed chain",
            4,
            &s,
            l,
            |v, _| eval_table(&PRINTED_0T, v) * eval_table(&PRINTED_5T, v) * eval_table(&PRINTED_7T, v),
            |q| composed_hand(q, l),
            None,
        ),
    ]
}

fn fmt_v(v: &Vector3<f64>) -> String {
    // Print 0.0000 rather than -0.0000 for round-off around zero.
    let c = |x: f64| if x.abs() < 5e-5 { 0.0 } else { x };
    format!("({:.4}, {:.4}, {:.4})", c(v.x), c(v.y), c(v.z))
}

/// The paper-algebra report (text; `sinew dh paper-check`).
pub fn algebra_report(l: &Lengths) -> String {
    let mut out = String::new();
    let w = &mut out;
    let _ = writeln!(w, "The upper-limb arm paper (doi:10.25103/jestr.172.02): check of the printed kinematic algebra");
    let _ = writeln!(w);
    let _ = writeln!(w, "Each printed matrix is evaluated at {N_SAMPLES} pseudo-random angle sets (every angle in [-180, 180) deg)");
    let _ = writeln!(w, "and compared entry by entry with the product of the paper's elementary rotations;");
    let _ = writeln!(w, "an entry agrees when |printed - composed| < {AGREE_TOL:e} at every set.");
    let _ = writeln!(w, "Links lie along z of the frame that ends their group: L1 = {} m, L2 = {} m, L3 = {} m.", l.l1_m, l.l2_m, l.l3_m);
    let checks = algebra_check(l);
    let mut total = 0;
    for (i, c) in checks.iter().enumerate() {
        let agree = c.n_entries - c.disagreements.len();
        let _ = writeln!(w);
        let _ = writeln!(w, "[{}] {}: {agree}/{} entries agree", i + 1, c.title, c.n_entries);
        for d in &c.disagreements {
            total += 1;
            if d.printed.is_empty() {
                let _ = writeln!(w, "    ({},{})  max |diff| = {:.4}", d.row, d.col, d.max_abs_diff);
            } else {
                let _ = writeln!(w, "    ({},{})  printed {}   composed {}   max |diff| = {:.4}", d.row, d.col, d.printed, d.composed, d.max_abs_diff);
            }
        }
    }
    let _ = writeln!(w);
    let _ = writeln!(w, "{total} disagreeing entries in total.");

    // Rigid-link test of eq. (8): |p| should equal L1 for every pose.
    let s = sample_angles(N_SAMPLES);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for q in &s {
        let p = position(&eval_table(&PRINTED_0T, &Vars::new(q, l)));
        lo = lo.min(p.norm());
        hi = hi.max(p.norm());
    }
    let _ = writeln!(w);
    let _ = writeln!(w, "Notes");
    let _ = writeln!(w, "- Eq. (5) and its text define 2R{{Y}} as a +90 deg rotation, but eq. (7) uses 2R{{Y-90}}; the printed 0R");
    let _ = writeln!(w, "  matches the -90 deg product (check [1]), so the bundled chain uses -90 deg.");
    let _ = writeln!(w, "- Eq. (8)'s translation (0, L1*Ctheta1, 0) is not a rigid link: its length L1*|Ctheta1| ranges over");
    let _ = writeln!(w, "  {:.4}..{:.4} m at the sampled poses (L1 = {} m).", lo, hi, l.l1_m);
    let _ = writeln!(w, "- Eqs. (14) and (20) give translations independent of theta3 and theta4, so in (21) elbow and wrist flexion");
    let _ = writeln!(w, "  would not move the wrist or hand; L3 appears in no equation (the text of (19)-(20) says L2).");
    // theta5's axis against alpha3's: z of R_Y(-90) R_Z(theta4) R_Y(90) vs z.
    let mut angles = String::new();
    for deg in [0.0f64, 30.0, 60.0] {
        let axis5 = ry(-D90) * rz(deg.to_radians()) * ry(D90) * Vector3::z();
        let ang = axis5.dot(&Vector3::z()).clamp(-1.0, 1.0).acos().to_degrees();
        let _ = write!(angles, " {ang:.1} deg at theta4 = {deg:.0} deg;");
    }
    let _ = writeln!(w, "- In eq. (19) theta5 turns about the hand's long axis, at an angle to the pronation axis alpha3 of");
    let _ = writeln!(w, " {}", angles.trim_end_matches(';'));
    let _ = writeln!(w, "  so at theta4 = 0 theta5 duplicates alpha3 (a singular pose) and moves the hand point not at all; anatomical");
    let _ = writeln!(w, "  radial/ulnar deviation turns about an axis normal to the forearm and the flexion axis.");
    let _ = writeln!(w, "- Table 1 lists 5 joints for the 7 angles, makes alpha2 and alpha3 constant DH twists although they are joint");
    let _ = writeln!(w, "  variables in eqs. (6) and (12), and places L1, L2 as a_2, a_3 (along x), unlike eqs. (8), (14).");

    let _ = writeln!(w);
    let _ = writeln!(w, "Hand position in frame 0 (m), composed chain vs the printed (8)*(14)*(20):");
    for (label, deg) in [
        ("zero pose", [0.0; 7]),
        ("Table 2 initial", [-50.0, 0.0, -45.0, 0.0, -80.0, -40.0, -30.0]),
        ("Table 2 final", [130.0, 150.0, 45.0, 140.0, 80.0, 40.0, 30.0]),
    ] {
        let q: [f64; 7] = deg.map(f64::to_radians);
        let v = Vars::new(&q, l);
        let printed = eval_table(&PRINTED_0T, &v) * eval_table(&PRINTED_5T, &v) * eval_table(&PRINTED_7T, &v);
        let _ = writeln!(w, "  {label:<16} composed {}   printed {}", fmt_v(&position(&composed_hand(&q, l))), fmt_v(&position(&printed)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn lengths() -> Lengths {
        Lengths::of_bundled_chain()
    }

    /// The hand-derived closed forms equal the numerical compositions, so
    /// the "composed" column of the report is right.
    #[test]
    fn derived_closed_forms_equal_compositions() {
        let l = lengths();
        for q in sample_angles(50) {
            let v = Vars::new(&q, &l);
            let [a, b, c] = composed_transforms(&q, &l);
            assert_relative_eq!(eval_table(&DERIVED_0T, &v), a, epsilon = 1e-14);
            assert_relative_eq!(eval_table(&DERIVED_5T, &v), b, epsilon = 1e-14);
            assert_relative_eq!(eval_table(&DERIVED_7T, &v), c, epsilon = 1e-14);
            let r = link_transform(&shoulder_rotation(q[0], q[1], q[2], D90), 0.0);
            assert_relative_eq!(eval_table(&DERIVED_0R_EQ5, &v), r, epsilon = 1e-14);
        }
    }

    /// The bundled modified-DH chain is the paper's composition: frame 7 is
    /// the composed hand frame, and the elbow and wrist markers sit at
    /// `⁰T` and `⁰T·⁵T`.
    #[test]
    fn bundled_chain_equals_paper_composition() {
        let chain = arm_chain();
        let l = lengths();
        assert_eq!(chain.coordinate_names(), ANGLE_NAMES);
        let mut qs = sample_angles(20);
        qs.push([0.0; 7]);
        for q in qs {
            let pose = chain.fk(&q).unwrap();
            let [a, b, _] = composed_transforms(&q, &l);
            assert_relative_eq!(pose.tool, composed_hand(&q, &l), epsilon = 1e-14);
            assert_relative_eq!(chain.marker_position(&pose, "elbow").unwrap(), position(&a), epsilon = 1e-14);
            assert_relative_eq!(chain.marker_position(&pose, "wrist").unwrap(), position(&(a * b)), epsilon = 1e-14);
        }
    }

    /// Hand-computed poses. Zero pose: ⁰R(0) = [[0,1,0],[1,0,0],[0,0,−1]]
    /// and ⁵R = ⁷R = I, so the straight arm points along −z of frame 0.
    /// θ1 turns about −x (R_Y(−90)·z), θ2 about +y; at the zero pose the
    /// elbow and wrist flexion axes are −(first column of ⁰R) = −y; α2, α3
    /// and θ5 turn about the arm's long axis.
    #[test]
    fn hand_computed_poses() {
        let chain = arm_chain();
        let Lengths { l1_m: l1, l2_m: l2, l3_m: l3 } = lengths();
        let lt = l1 + l2 + l3;
        let r90 = std::f64::consts::FRAC_PI_2;
        let hand = |i: Option<usize>| {
            let mut q = [0.0; 7];
            if let Some(i) = i {
                q[i] = r90;
            }
            chain.fk(&q).unwrap().tool_position()
        };
        let eps = 1e-15;
        assert_relative_eq!(hand(None), Vector3::new(0.0, 0.0, -lt), epsilon = eps);
        // θ1 = 90°: R_x(−90)·(0,0,−L) = (0, −L, 0).
        assert_relative_eq!(hand(Some(0)), Vector3::new(0.0, -lt, 0.0), epsilon = eps);
        // θ2 = 90°: R_y(90)·(0,0,−L) = (−L, 0, 0).
        assert_relative_eq!(hand(Some(1)), Vector3::new(-lt, 0.0, 0.0), epsilon = eps);
        // θ3 = 90° about −y: the forearm and hand swing to +x.
        assert_relative_eq!(hand(Some(3)), Vector3::new(l2 + l3, 0.0, -l1), epsilon = eps);
        // θ4 = 90° about −y: the hand swings to +x.
        assert_relative_eq!(hand(Some(5)), Vector3::new(l3, 0.0, -l1 - l2), epsilon = eps);
        // Rotations about the long axis leave the straight arm's hand in place.
        for i in [2, 4, 6] {
            assert_relative_eq!(hand(Some(i)), Vector3::new(0.0, 0.0, -lt), epsilon = eps);
        }
        // ... but do turn the hand frame: α2 = 90° rotates ⁰R about its z.
        let r = crate::chain::rotation(&chain.fk(&[0.0, 0.0, r90, 0.0, 0.0, 0.0, 0.0]).unwrap().tool);
        assert_relative_eq!(r, Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0), epsilon = eps);
    }

    /// The printed ⁷R has exactly one wrong entry, (3,1); the printed ⁰R
    /// matches eq. (7) as printed and not with eq. (5)'s +90.
    #[test]
    fn known_disagreements() {
        let c = algebra_check(&lengths());
        assert!(c[0].disagreements.is_empty());
        assert_eq!(c[1].disagreements.len(), 7);
        assert!(c[3].disagreements.is_empty());
        let w: Vec<(usize, usize)> = c[5].disagreements.iter().map(|d| (d.row, d.col)).collect();
        assert_eq!(w, vec![(3, 1)]);
        // Sθ4·Sθ5 vs −Sθ4·Sθ5 differ by 2|Sθ4·Sθ5| ≤ 2.
        assert!(c[5].disagreements[0].max_abs_diff > 1.0 && c[5].disagreements[0].max_abs_diff <= 2.0);
    }

    #[test]
    fn report_snapshot() {
        insta::assert_snapshot!(algebra_report(&lengths()));
    }
}
