//! R², squared Pearson correlation and RMSE against closed forms and
//! identities.

use approx::assert_relative_eq;
use proptest::prelude::*;
use sinew_metrics::{MetricsError, pearson_r2, pointwise_distance, r_squared, r_squared_axis, rmse};

fn pts(xs: &[f64], ys: &[f64]) -> Vec<[f64; 2]> {
    xs.iter().zip(ys).map(|(&x, &y)| [x, y]).collect()
}

#[test]
fn identical_curves() {
    let y = pts(&[0.55, 0.53, 0.33, 0.06], &[0.0, 0.13, 0.40, 0.48]);
    let r2 = r_squared(&y, &y).unwrap();
    assert_eq!(r2.per_axis, vec![Some(1.0), Some(1.0)]);
    assert_eq!((r2.pooled, r2.flattened), (1.0, 1.0));
    let e = rmse(&y, &y).unwrap();
    assert_eq!((e.per_axis.clone(), e.euclidean), (vec![0.0, 0.0], 0.0));
    for v in pearson_r2(&y, &y).unwrap() {
        assert_relative_eq!(v.unwrap(), 1.0, max_relative = 1e-14);
    }
}

#[test]
fn hand_computed_one_axis() {
    // y = 1, 2, 3; ŷ = 1, 2, 4: SS_res = 1, SS_tot = 2, R² = 1/2.
    // Pearson: Σab = 3, Σa² = 2, Σb² = 42/9, r² = 9 / (2·42/9) = 81/84.
    let y = [[1.0], [2.0], [3.0]];
    let c = [[1.0], [2.0], [4.0]];
    let r2 = r_squared(&y, &c).unwrap();
    assert_relative_eq!(r2.per_axis[0].unwrap(), 0.5, max_relative = 1e-15);
    assert_relative_eq!(r2.pooled, 0.5, max_relative = 1e-15);
    assert_relative_eq!(r2.flattened, 0.5, max_relative = 1e-15);
    assert_relative_eq!(r_squared_axis(&y, &c, 0).unwrap(), 0.5, max_relative = 1e-15);
    assert_relative_eq!(pearson_r2(&y, &c).unwrap()[0].unwrap(), 81.0 / 84.0, max_relative = 1e-14);
    assert_relative_eq!(rmse(&y, &c).unwrap().euclidean, (1.0f64 / 3.0).sqrt(), max_relative = 1e-15);
}

#[test]
fn constant_offset_penalised_by_r2_but_not_pearson() {
    // ŷ = y + d on x: R²_x = 1 − n d² / SS_tot,x; r²_x = 1; RMSE_x = |d|.
    let xs = [0.0, 0.1, 0.3, 0.6, 1.0];
    let ys = [0.0, 0.2, 0.1, 0.4, 0.3];
    let d = 0.05;
    let y = pts(&xs, &ys);
    let c = pts(&xs.map(|x| x + d), &ys);
    let mean = xs.iter().sum::<f64>() / 5.0;
    let ss_tot_x: f64 = xs.iter().map(|x| (x - mean) * (x - mean)).sum();
    let r2 = r_squared(&y, &c).unwrap();
    assert_relative_eq!(r2.per_axis[0].unwrap(), 1.0 - 5.0 * d * d / ss_tot_x, max_relative = 1e-12);
    assert_eq!(r2.per_axis[1], Some(1.0));
    assert_relative_eq!(pearson_r2(&y, &c).unwrap()[0].unwrap(), 1.0, max_relative = 1e-12);
    let e = rmse(&y, &c).unwrap();
    assert_relative_eq!(e.per_axis[0], d, max_relative = 1e-12);
    assert_eq!(e.per_axis[1], 0.0);
    assert_relative_eq!(e.euclidean, d, max_relative = 1e-12);
}

#[test]
fn predicting_the_mean_gives_zero_and_scaling_gives_one_minus_square() {
    let ys = [0.2, -0.1, 0.4, 0.0, 0.3, 0.1];
    let mean = ys.iter().sum::<f64>() / 6.0;
    let y: Vec<[f64; 1]> = ys.iter().map(|&v| [v]).collect();
    let flat: Vec<[f64; 1]> = ys.iter().map(|_| [mean]).collect();
    assert_relative_eq!(r_squared(&y, &flat).unwrap().pooled, 0.0, epsilon = 1e-14);
    // ŷ = ȳ + b (y − ȳ): residual (1 − b)(y − ȳ), R² = 1 − (1 − b)², r² = 1.
    let b = 0.7;
    let scaled: Vec<[f64; 1]> = ys.iter().map(|&v| [mean + b * (v - mean)]).collect();
    assert_relative_eq!(r_squared(&y, &scaled).unwrap().pooled, 1.0 - (1.0 - b) * (1.0 - b), max_relative = 1e-12);
    assert_relative_eq!(pearson_r2(&y, &scaled).unwrap()[0].unwrap(), 1.0, max_relative = 1e-12);
    // Worse than the mean: negative R².
    let opposite: Vec<[f64; 1]> = ys.iter().map(|&v| [2.0 * mean - v]).collect();
    assert_relative_eq!(r_squared(&y, &opposite).unwrap().pooled, -3.0, max_relative = 1e-12);
}

#[test]
fn pooled_and_flattened_by_hand() {
    // x = 0, 1, 2 (mean 1, SS_tot 2), y = 10, 10, 13 (mean 11, SS_tot 6).
    // ŷ differs by 1 at x[2] and y[0]: SS_res = 2 on two axes.
    // per axis: 1 − 1/2, 1 − 1/6; pooled 1 − 2/8; grand mean 6,
    // SS_tot,flat = 36 + 25 + 16 + 16 + 16 + 49 = 158, flattened 1 − 2/158.
    let y = pts(&[0.0, 1.0, 2.0], &[10.0, 10.0, 13.0]);
    let c = pts(&[0.0, 1.0, 3.0], &[11.0, 10.0, 13.0]);
    let r2 = r_squared(&y, &c).unwrap();
    assert_relative_eq!(r2.per_axis[0].unwrap(), 0.5, max_relative = 1e-15);
    assert_relative_eq!(r2.per_axis[1].unwrap(), 5.0 / 6.0, max_relative = 1e-15);
    assert_relative_eq!(r2.pooled, 0.75, max_relative = 1e-15);
    assert_relative_eq!(r2.flattened, 1.0 - 2.0 / 158.0, max_relative = 1e-15);
}

#[test]
fn constant_axis_is_undefined_not_an_error_unless_all_are() {
    let y = pts(&[0.0, 1.0, 2.0], &[0.5, 0.5, 0.5]);
    let c = pts(&[0.0, 1.0, 2.5], &[0.5, 0.6, 0.5]);
    let r2 = r_squared(&y, &c).unwrap();
    assert_eq!(r2.per_axis[1], None);
    // pooled = 1 − (0.25 + 0.01)/2
    assert_relative_eq!(r2.pooled, 1.0 - 0.26 / 2.0, max_relative = 1e-14);
    assert!(matches!(r_squared_axis(&y, &c, 1), Err(MetricsError::ZeroVariance { .. })));
    assert!(matches!(r_squared_axis(&y, &c, 2), Err(MetricsError::Dimension { .. })));
    let flat = pts(&[1.0, 1.0], &[2.0, 2.0]);
    let e = r_squared(&flat, &flat).unwrap_err();
    assert!(e.to_string().contains("constant"), "{e}");
}

#[test]
fn misaligned_input_is_an_error() {
    let y = pts(&[0.0, 1.0, 2.0], &[0.0, 1.0, 2.0]);
    let c = pts(&[0.0, 1.0], &[0.0, 1.0]);
    let e = r_squared(&y, &c).unwrap_err();
    assert!(matches!(e, MetricsError::LengthMismatch { reference: 3, candidate: 2, .. }), "{e}");
    assert!(rmse(&y, &c).is_err());
    assert!(pearson_r2(&y, &c).is_err());
    assert!(pointwise_distance(&y, &c).is_err());
}

fn pair() -> impl Strategy<Value = (Vec<Vec<f64>>, Vec<Vec<f64>>)> {
    (1usize..=3, 3usize..15).prop_flat_map(|(d, n)| {
        (prop::collection::vec(prop::collection::vec(-1.0f64..1.0, d), n), prop::collection::vec(prop::collection::vec(-1.0f64..1.0, d), n))
    })
}

proptest! {
    #[test]
    fn r2_identities((y, c) in pair()) {
        let r2 = r_squared(&y, &c).unwrap();
        let pearson = pearson_r2(&y, &c).unwrap();
        let dim = y[0].len();
        let n = y.len() as f64;
        let mut weighted = 0.0;
        let mut total = 0.0;
        for k in 0..dim {
            let mean = y.iter().map(|p| p[k]).sum::<f64>() / n;
            let tot: f64 = y.iter().map(|p| (p[k] - mean).powi(2)).sum();
            if let (Some(rk), Some(pk)) = (r2.per_axis[k], pearson[k]) {
                // R² of the identity map ≤ R² of the best affine map = r².
                prop_assert!(rk <= pk + 1e-12, "R² {} > r² {}", rk, pk);
                prop_assert!(rk <= 1.0);
                weighted += rk * tot;
                total += tot;
            }
        }
        // pooled = SS_tot-weighted mean of the per-axis values.
        prop_assert!((r2.pooled - weighted / total).abs() <= 1e-9 * (1.0 + r2.pooled.abs()));
        // One grand mean can only enlarge SS_tot.
        prop_assert!(r2.flattened >= r2.pooled - 1e-12);
    }

    #[test]
    fn rmse_identities((y, c) in pair()) {
        let e = rmse(&y, &c).unwrap();
        let (max, mean) = pointwise_distance(&y, &c).unwrap();
        let rms_of_distances = (y.iter().zip(&c)
            .map(|(a, b)| a.iter().zip(b).map(|(u, v)| (u - v).powi(2)).sum::<f64>())
            .sum::<f64>() / y.len() as f64).sqrt();
        prop_assert!((e.euclidean - rms_of_distances).abs() <= 1e-12);
        prop_assert!((e.euclidean.powi(2) - e.per_axis.iter().map(|r| r * r).sum::<f64>()).abs() <= 1e-12);
        // mean ≤ RMS ≤ max for the point distances.
        prop_assert!(mean <= e.euclidean + 1e-12 && e.euclidean <= max + 1e-12);
    }
}
