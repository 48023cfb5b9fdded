//! Han, Feng & Zhu's tables recomputed: numbers checked against an
//! independent NumPy computation on the same transcribed tables, and the
//! whole report snapshotted.
//!
//! NumPy reference (NumPy 1.x in /work/osimvenv, written separately from
//! this crate): R² per axis `1 − Σ(y−ŷ)²/Σ(y−ȳ)²`, pooled and flattened,
//! `np.corrcoef(...)²`, discrete Fréchet by the textbook O(nm) recursion,
//! `np.sqrt((x**2).mean(0))` for Table 8.

use approx::assert_relative_eq;
use sinew_rehab::han_feng_zhu::{self, Verdict, fit, table6, table7, table8_rms, table9};

#[test]
fn trajectory_fits_match_numpy() {
    let (t6, t7) = (table6(), table7());
    assert_eq!((t6.human.len(), t7.human.len()), (21, 21));
    // (fit, pooled, flattened, R²x, R²y, Pearson r²x, Fréchet m)
    let cases = [
        (fit(&t6.human, &t6.exoskeleton), 0.9977839065953304, 0.9979285901549122, 0.9981596, 0.99605802, 0.9983038677468141, 0.03420073098634005),
        (fit(&t6.human, &t6.end_effector), 0.9906718467120207, 0.9912808600411452, 0.9942619, 0.97417946, 0.9950943928826851, 0.05198663289731313),
        (fit(&t7.human, &t7.exoskeleton), 0.9975414590470625, 0.9987982933560537, 0.99818188, 0.99598232, 0.9984610564567382, 0.03904151636399388),
        (fit(&t7.human, &t7.end_effector), 0.9888366269282376, 0.9945434711701024, 0.99570952, 0.97210416, 0.9976167766524513, 0.04973620411732284),
    ];
    for (f, pooled, flat, rx, ry, px, fr) in cases {
        assert_relative_eq!(f.r2.pooled, pooled, max_relative = 1e-12);
        assert_relative_eq!(f.r2.flattened, flat, max_relative = 1e-12);
        // NumPy per-axis values printed to 8 digits.
        assert_relative_eq!(f.r2.per_axis[0].unwrap(), rx, max_relative = 1e-7);
        assert_relative_eq!(f.r2.per_axis[1].unwrap(), ry, max_relative = 1e-7);
        assert_relative_eq!(f.pearson_r2[0].unwrap(), px, max_relative = 1e-12);
        assert_relative_eq!(f.frechet_m, fr, max_relative = 1e-12);
        assert_eq!(f.frechet_m, f.frechet_linear_memory_m);
        // The endpoint bound alone is ≥ 17 mm for every pair, far above the
        // 1–5 mm the paper prints.
        assert!(f.endpoint_bound_m > 0.017, "{}", f.endpoint_bound_m);
    }
}

#[test]
fn table8_rms_matches_numpy_and_table9_mobility() {
    let numpy = [12.40005991, 19.63032336, 48.37417773, 16.35325364, 45.00844365, 0.69139955, 45.11151263, 10.00009714];
    for (s, n) in table8_rms().iter().zip(numpy) {
        assert_relative_eq!(*s, n, max_relative = 1e-8);
    }
    let t9 = table9();
    assert_eq!((t9[0].recomputed_f, t9[0].printed_f), (2, 2));
    assert_eq!((t9[1].recomputed_f, t9[1].printed_f), (3, 2));
}

#[test]
fn table7_human_swing() {
    // NumPy: atan2 of the first and last human points, degrees.
    let s = han_feng_zhu::table7_swing();
    assert_relative_eq!(s.start_deg, -120.60287114364989, max_relative = 1e-12);
    assert_relative_eq!(s.end_deg, -0.9269004763130627, max_relative = 1e-12);
    assert_relative_eq!(s.progress_1s, 0.1054452979652273, max_relative = 1e-10);
    assert_relative_eq!(s.progress_3s, 0.7009697423756334, max_relative = 1e-10);
    assert!(s.radius_min_m > 0.5498 && s.radius_max_m < 0.5503);
}

#[test]
fn table6_two_link_fit() {
    // A grid search over L1 (0.1 mm); the NumPy exploration (max-error
    // criterion, 0.5 mm grid) found L1 ≈ 0.302 m and progress 0.105 / 0.701.
    let t = han_feng_zhu::table6_two_link();
    assert!((t.upper_arm_m - 0.302).abs() < 0.005, "{}", t.upper_arm_m);
    assert!((t.progress_1s - 0.105).abs() < 0.01 && (t.progress_3s - 0.701).abs() < 0.01, "{t:?}");
    assert!(t.max_residual_m < 0.01, "{t:?}");
}

#[test]
fn disagreements_are_the_expected_ones() {
    let c = han_feng_zhu::comparisons();
    let disagree = |prefix: &str| c.iter().filter(|x| x.quantity.starts_with(prefix)).map(|x| x.verdict == Verdict::Disagrees).collect::<Vec<_>>();
    assert_eq!(disagree("discrete Fréchet distance"), [true; 4]);
    assert_eq!(disagree("mobility"), [false, true]);
    assert_eq!(disagree("shoulder angle, vertical"), [true]);
    assert_eq!(disagree("shoulder angle, horizontal"), [false]);
}

#[test]
fn report_snapshot() {
    insta::assert_snapshot!("han_feng_zhu_report", han_feng_zhu::report());
}
