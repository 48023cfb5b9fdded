//! Grübler–Kutzbach mobility of textbook mechanisms (values from Uicker,
//! Pennock & Shigley, Theory of Machines and Mechanisms, ch. 1, and Waldron &
//! Kinzel, §1.6).

use sinew_metrics::MetricsError;
use sinew_metrics::mobility::{Joint::*, planar, spatial};

#[test]
fn planar_textbook_mechanisms() {
    // (moving links n, lower pairs, higher pairs, F)
    let cases = [
        ("four-bar (4R)", 3, 4, 0, 1),
        ("slider-crank (3R + 1P)", 3, 4, 0, 1),
        ("five-bar (5R)", 4, 5, 0, 2),
        ("Stephenson six-bar (7R)", 5, 7, 0, 1),
        ("Watt six-bar (7R)", 5, 7, 0, 1),
        ("cam with flat-faced translating follower", 2, 2, 1, 1),
        // The roller's spin about its pin is an idle freedom.
        ("cam with roller follower", 3, 3, 1, 2),
        ("pair of meshing gears on fixed pivots", 2, 2, 1, 1),
        ("rigid triangle (structure)", 2, 3, 0, 0),
        // Two more pairs than a structure: statically indeterminate, F < 0.
        ("triangle with a redundant binary link", 3, 5, 0, -1),
        ("two-link serial arm (2R)", 2, 2, 0, 2),
        ("three-link serial arm (3R)", 3, 3, 0, 3),
        ("four-bar braced by a binary link (structure)", 4, 6, 0, 0),
    ];
    for (name, n, pl, ph, f) in cases {
        assert_eq!(planar(n, pl, ph), f, "{name}");
    }
    // With N counting the frame, F = 3(N − 1) − 2P_L − P_H is the same count.
    let n_with_frame = 4;
    assert_eq!(planar(n_with_frame - 1, 4, 0), 3 * (4 - 1) - 2 * 4);
}

#[test]
fn spatial_textbook_mechanisms() {
    // RSSR: 1 input–output freedom + the coupler's idle spin about the S–S line.
    assert_eq!(spatial(3, &[Revolute, Spherical, Spherical, Revolute]).unwrap(), 2);
    // RSSR with one spherical joint replaced by a universal joint: idle spin removed.
    assert_eq!(spatial(3, &[Revolute, Spherical, Universal, Revolute]).unwrap(), 1);
    // Serial 6R manipulator.
    assert_eq!(spatial(6, &[Revolute; 6]).unwrap(), 6);
    // Gough–Stewart platform 6-UPS: 6 legs × 2 links + platform = 13 moving links.
    let mut joints = Vec::new();
    for _ in 0..6 {
        joints.extend([Universal, Prismatic, Spherical]);
    }
    assert_eq!(spatial(13, &joints).unwrap(), 6);
    // 6-SPS: each leg gains an idle spin about its own axis, 6 + 6.
    let sps: Vec<_> = (0..6).flat_map(|_| [Spherical, Prismatic, Spherical]).collect();
    assert_eq!(spatial(13, &sps).unwrap(), 12);
    // Overconstrained: the Bennett 4R linkage and a planar four-bar counted in
    // space move with 1 freedom, but the count is 6·3 − 4·5 = −2. The
    // criterion ignores special geometry (documented in the module).
    assert_eq!(spatial(3, &[Revolute; 4]).unwrap(), -2);
    assert_eq!(spatial(2, &[Freedom(1), Freedom(5)]).unwrap(), 6 * 2 - 5 - 1);
}

#[test]
fn impossible_joint_freedom_is_an_error() {
    for f in [0, 6, 7] {
        let e = spatial(1, &[Freedom(f)]).unwrap_err();
        assert!(matches!(e, MetricsError::Mobility { .. }));
        assert!(e.to_string().contains(&format!("freedom {f}")), "{e}");
    }
}
