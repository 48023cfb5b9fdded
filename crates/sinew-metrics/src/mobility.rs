//! Grübler–Kutzbach (Chebychev–Grübler–Kutzbach) mobility count.
//!
//! # Planar
//!
//! ```text
//! F = 3(N − 1) − 2 P_L − P_H = 3n − 2 P_L − P_H
//! ```
//!
//! `N` counts all links **including** the fixed frame; `n = N − 1` is the
//! number of **moving** links, the convention of Han, Feng & Zhu's eq. (1)
//! and of the mechanism study (`F = 3n − 2P_L − P_H`, n = moving links). [`planar`]
//! takes `n`. `P_L`: lower pairs (revolute, prismatic: 1 freedom, remove 2);
//! `P_H`: higher pairs (cam, gear or rolling contact with slip: 2 freedoms,
//! remove 1).
//!
//! # Spatial
//!
//! ```text
//! F = 6(N − 1) − Σ_i (6 − f_i) = 6n − Σ_i (6 − f_i)
//! ```
//!
//! with `f_i` the freedom of joint `i` (revolute, prismatic, helical 1;
//! cylindrical, universal 2; spherical, planar 3; point contact 5).
//!
//! Both count *all* freedoms, including passive ("idle") ones that move no
//! output link — e.g. a spatial RSSR linkage counts 2: the input–output
//! motion plus the spin of the coupler about the line through its two
//! spherical joints. Both ignore special geometry: overconstrained
//! mechanisms (the Bennett 4R linkage, a planar four-bar counted with the
//! spatial formula, a parallelogram with a redundant link) move although the
//! count is ≤ 0.
//!
//! Reference: J. J. Uicker, G. R. Pennock, J. E. Shigley, *Theory of
//! Machines and Mechanisms*, 5th ed., §1.8–1.9 (Kutzbach criterion);
//! K. J. Waldron, G. L. Kinzel, *Kinematics, Dynamics, and Design of
//! Machinery*, §1.6.

use crate::MetricsError;

/// Planar mobility `F = 3n − 2 P_L − P_H`, `n` = moving links (the frame
/// excluded).
///
/// ```
/// // Four-bar: 3 moving links, 4 revolute joints.
/// assert_eq!(sinew_metrics::mobility::planar(3, 4, 0), 1);
/// ```
pub fn planar(moving_links: u32, lower_pairs: u32, higher_pairs: u32) -> i64 {
    3 * i64::from(moving_links) - 2 * i64::from(lower_pairs) - i64::from(higher_pairs)
}

/// Joint types with their freedom `f` in space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Joint {
    Revolute,
    Prismatic,
    Helical,
    Cylindrical,
    Universal,
    Spherical,
    Planar,
    /// A joint of arbitrary freedom `f`, 1 ≤ f ≤ 5.
    Freedom(u32),
}

impl Joint {
    /// The joint's freedom `f` (relative degrees of freedom it allows).
    pub fn freedom(self) -> u32 {
        match self {
            Joint::Revolute | Joint::Prismatic | Joint::Helical => 1,
            Joint::Cylindrical | Joint::Universal => 2,
            Joint::Spherical | Joint::Planar => 3,
            Joint::Freedom(f) => f,
        }
    }
}

/// Spatial mobility `F = 6n − Σ(6 − f_i)`, `n` = moving links. Errors if a
/// joint's freedom is not 1…5.
///
/// ```
/// use sinew_metrics::mobility::{spatial, Joint::*};
/// // RSSR: 3 moving links; 2 of the freedoms (one idle).
/// assert_eq!(spatial(3, &[Revolute, Spherical, Spherical, Revolute]).unwrap(), 2);
/// ```
pub fn spatial(moving_links: u32, joints: &[Joint]) -> Result<i64, MetricsError> {
    let mut constraints = 0_i64;
    for (i, j) in joints.iter().enumerate() {
        let f = j.freedom();
        if !(1..=5).contains(&f) {
            return Err(MetricsError::Mobility { msg: format!("joint {i} has freedom {f}; a joint allows 1 to 5 relative freedoms") });
        }
        constraints += 6 - i64::from(f);
    }
    Ok(6 * i64::from(moving_links) - constraints)
}
