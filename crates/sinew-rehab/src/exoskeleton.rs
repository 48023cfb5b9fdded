//! Exoskeleton kinematics with a fixed shoulder hinge.
//!
//! The exoskeleton's hinges are aligned with the anatomical axes and its
//! links follow the upper arm and forearm, so every link keeps the
//! orientation of its segment. Its shoulder hinge, however, is carried by
//! the frame: it is placed at the glenohumeral centre when the device is
//! put on (or at the mean centre of the movement, or anywhere else with an
//! offset) and stays there, while the human glenohumeral centre `c(t)`
//! moves with the clavicle and scapula (the scapulohumeral rhythm). With
//! equal segment and link orientations the whole mechanism is the arm
//! translated by `h(t) − c(t)` (`h` the hinge centre), so its end point is
//!
//! ```text
//! p_exo(t) = p_hand(t) + h(t) − c(t)
//! ```
//!
//! and every strap (cuff) on the arm is displaced from its skin point by the
//! same `|h − c|` — the misalignment that the cuffs or passive joints of a
//! real device must absorb (Han, Feng & Zhu, sections 2.3.1 and 4).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Where the exoskeleton's shoulder hinge is.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShoulderCentre {
    /// Fixed at the glenohumeral centre of the first frame (aligned when the
    /// device is put on, arm at the start posture).
    #[default]
    Start,
    /// Fixed at the mean glenohumeral centre over the movement (the best
    /// fixed placement in the least-squares sense).
    Mean,
    /// Moving with the glenohumeral centre (an ideal self-aligning shoulder
    /// mechanism): no misalignment.
    Follow,
}

/// The hinge centre `h(t)` for glenohumeral centres `gh` (ground, m) plus a
/// constant placement error `offset_m`.
pub fn hinge_centres(choice: ShoulderCentre, gh: &[Vector3<f64>], offset_m: &Vector3<f64>) -> Vec<Vector3<f64>> {
    if gh.is_empty() {
        return Vec::new();
    }
    match choice {
        ShoulderCentre::Start => vec![gh[0] + offset_m; gh.len()],
        ShoulderCentre::Mean => {
            let mean = gh.iter().fold(Vector3::zeros(), |a, p| a + p) / gh.len() as f64;
            vec![mean + offset_m; gh.len()]
        }
        ShoulderCentre::Follow => gh.iter().map(|c| c + offset_m).collect(),
    }
}

/// `p_exo = p_hand + h − c` per frame.
pub fn end_points(hand: &[Vector3<f64>], gh: &[Vector3<f64>], hinge: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    hand.iter().zip(gh).zip(hinge).map(|((p, c), h)| p + h - c).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hinge_placements() {
        let gh = vec![Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.01, 0.02, 0.0), Vector3::new(0.02, 0.04, 0.0)];
        let off = Vector3::new(0.0, 0.0, 0.005);
        let s = hinge_centres(ShoulderCentre::Start, &gh, &off);
        assert!(s.iter().all(|h| (h - Vector3::new(0.0, 0.0, 0.005)).norm() < 1e-15));
        let m = hinge_centres(ShoulderCentre::Mean, &gh, &Vector3::zeros());
        assert!((m[2] - Vector3::new(0.01, 0.02, 0.0)).norm() < 1e-15);
        let f = hinge_centres(ShoulderCentre::Follow, &gh, &Vector3::zeros());
        let hand: Vec<Vector3<f64>> = gh.iter().map(|c| c + Vector3::new(0.3, -0.2, 0.1)).collect();
        // A self-aligning shoulder reproduces the hand path exactly; a fixed
        // one is off by the glenohumeral excursion.
        assert_eq!(end_points(&hand, &gh, &f), hand);
        let e = end_points(&hand, &gh, &hinge_centres(ShoulderCentre::Start, &gh, &Vector3::zeros()));
        assert!(((e[2] - hand[2]).norm() - (gh[2] - gh[0]).norm()).abs() < 1e-15);
    }
}
