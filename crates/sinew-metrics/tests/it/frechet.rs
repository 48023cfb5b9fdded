//! Discrete Fréchet distance: closed-form cases, the two programmes agree
//! bit for bit, and metric properties on random curves.

use approx::assert_relative_eq;
use proptest::prelude::*;
use sinew_metrics::{MetricsError, discrete_frechet, discrete_frechet_linear_memory, endpoint_lower_bound, euclidean};

fn both(p: &[Vec<f64>], q: &[Vec<f64>]) -> f64 {
    let a = discrete_frechet(p, q).unwrap();
    let b = discrete_frechet_linear_memory(p, q).unwrap();
    assert_eq!(a.to_bits(), b.to_bits(), "full table {a} vs linear memory {b}");
    a
}

fn curve(points: &[[f64; 2]]) -> Vec<Vec<f64>> {
    points.iter().map(|p| p.to_vec()).collect()
}

#[test]
fn identical_curves_have_distance_zero() {
    let p = curve(&[[0.55, 0.0], [0.5315, 0.1335], [0.1516, 0.474], [-0.26, 0.2751]]);
    assert_eq!(both(&p, &p), 0.0);
}

#[test]
fn constant_offset_gives_its_length() {
    // Every coupling contains (1, 1), at distance ‖v‖; the diagonal coupling
    // has only pairs at ‖v‖. So δ = ‖v‖ = 5 mm here.
    let p = curve(&[[0.55, 0.0], [0.53, 0.13], [0.33, 0.40], [0.06, 0.48], [-0.26, 0.28]]);
    let v = [0.003, -0.004];
    let q: Vec<Vec<f64>> = p.iter().map(|x| vec![x[0] + v[0], x[1] + v[1]]).collect();
    assert_relative_eq!(both(&p, &q), 0.005, max_relative = 1e-12);
}

#[test]
fn hand_computed_table() {
    // c(0,0)=1, c(0,1)=√5, c(1,0)=√2, c(1,1)=√2, c(2,0)=√5, c(2,1)=max(1, min(√2, √2, √5)) = √2.
    let p = curve(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]);
    let q = curve(&[[0.0, 1.0], [2.0, 1.0]]);
    assert_relative_eq!(both(&p, &q), 2f64.sqrt(), max_relative = 1e-15);
    assert_relative_eq!(both(&q, &p), 2f64.sqrt(), max_relative = 1e-15);
}

#[test]
fn single_point_against_curve_is_farthest_point() {
    let p = curve(&[[0.0, 0.0], [3.0, 4.0], [1.0, 0.0]]);
    let q = curve(&[[0.0, 0.0]]);
    assert_eq!(both(&p, &q), 5.0);
}

#[test]
fn reversed_curve_pays_the_endpoints() {
    let p = curve(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]);
    let r: Vec<Vec<f64>> = p.iter().rev().cloned().collect();
    assert_eq!(both(&p, &r), 2.0);
}

#[test]
fn three_dimensional_points() {
    let p = vec![vec![0.0, 0.0, 0.0], vec![1.0, 1.0, 1.0]];
    let q = vec![vec![0.0, 0.0, 2.0], vec![1.0, 1.0, 3.0]];
    assert_eq!(both(&p, &q), 2.0);
}

#[test]
fn bad_input_is_an_error() {
    let p = curve(&[[0.0, 0.0]]);
    let empty: Vec<Vec<f64>> = Vec::new();
    assert!(matches!(discrete_frechet(&p, &empty), Err(MetricsError::Empty { .. })));
    assert!(matches!(discrete_frechet_linear_memory(&empty, &p), Err(MetricsError::Empty { .. })));
    let q3 = vec![vec![0.0, 0.0, 0.0]];
    let e = discrete_frechet(&p, &q3).unwrap_err();
    assert!(matches!(e, MetricsError::Dimension { expected: 2, found: 3, .. }), "{e}");
    let ragged = vec![vec![0.0, 0.0], vec![1.0]];
    let e = discrete_frechet(&ragged, &p).unwrap_err();
    assert!(matches!(e, MetricsError::Dimension { index: 1, expected: 2, found: 1, .. }), "{e}");
    let nan = vec![vec![0.0, f64::NAN]];
    let e = discrete_frechet_linear_memory(&p, &nan).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
}

fn curves(dim: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
    prop::collection::vec(prop::collection::vec(-1.0f64..1.0, dim), 1..12)
}

type Curve = Vec<Vec<f64>>;

fn dim_and_three() -> impl Strategy<Value = (Curve, Curve, Curve)> {
    (2usize..=3).prop_flat_map(|d| (curves(d), curves(d), curves(d)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn linear_memory_equals_full_table((p, q, _r) in dim_and_three()) {
        let a = discrete_frechet(&p, &q).unwrap();
        let b = discrete_frechet_linear_memory(&p, &q).unwrap();
        prop_assert_eq!(a.to_bits(), b.to_bits());
    }

    #[test]
    fn symmetric((p, q, _r) in dim_and_three()) {
        // Same distances, same max/min over a transposed table: exact.
        prop_assert_eq!(discrete_frechet(&p, &q).unwrap(), discrete_frechet(&q, &p).unwrap());
    }

    #[test]
    fn at_least_the_endpoint_distances_and_the_directed_hausdorff((p, q, _r) in dim_and_three()) {
        let d = discrete_frechet(&p, &q).unwrap();
        prop_assert!(d >= endpoint_lower_bound(&p, &q).unwrap());
        prop_assert!(d >= euclidean(&p[0], &q[0]));
        prop_assert!(d >= euclidean(&p[p.len() - 1], &q[q.len() - 1]));
        // Every point of P is coupled to some point of Q.
        for a in &p {
            let nearest = q.iter().map(|b| euclidean(a, b)).fold(f64::INFINITY, f64::min);
            prop_assert!(d >= nearest);
        }
        // And no coupling is worse than the farthest pair.
        let farthest = p.iter().flat_map(|a| q.iter().map(move |b| euclidean(a, b))).fold(0.0, f64::max);
        prop_assert!(d <= farthest);
    }

    #[test]
    fn triangle_inequality((p, q, r) in dim_and_three()) {
        let pr = discrete_frechet(&p, &r).unwrap();
        let pq = discrete_frechet(&p, &q).unwrap();
        let qr = discrete_frechet(&q, &r).unwrap();
        // 1e-12: the three values are rounded separately.
        prop_assert!(pr <= pq + qr + 1e-12, "{} > {} + {}", pr, pq, qr);
    }

    #[test]
    fn translation_adds_nothing_and_scaling_scales(
        (p, q, _r) in dim_and_three(), shift in -2.0f64..2.0, scale in 0.1f64..10.0
    ) {
        let d = discrete_frechet(&p, &q).unwrap();
        let moved = |c: &Vec<Vec<f64>>| c.iter().map(|x| x.iter().map(|v| v + shift).collect()).collect::<Vec<Vec<f64>>>();
        let scaled = |c: &Vec<Vec<f64>>| c.iter().map(|x| x.iter().map(|v| v * scale).collect()).collect::<Vec<Vec<f64>>>();
        let dt = discrete_frechet(&moved(&p), &moved(&q)).unwrap();
        let ds = discrete_frechet(&scaled(&p), &scaled(&q)).unwrap();
        prop_assert!((dt - d).abs() <= 1e-12 * (1.0 + d));
        prop_assert!((ds - scale * d).abs() <= 1e-12 * (1.0 + scale * d));
    }
}
