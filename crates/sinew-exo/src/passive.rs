//! Passive joint properties: the fields of the paper's Fig. 5 (LifeMOD's
//! "Passive" joint: stiffness, damping, +/− limits and limit stiffness).
//!
//! For a coordinate `q` with neutral angle `q₀`, range `[q_lo, q_hi]`:
//!
//! ```text
//! τ = −k (q − q₀) − c q̇ − k_lim (q − q_hi)  (q > q_hi)
//!                       − k_lim (q − q_lo)  (q < q_lo)
//!                       − c_lim q̇           (outside the range)
//! V = ½ k (q − q₀)² + ½ k_lim (q − q_hi)² [q > q_hi] + ½ k_lim (q − q_lo)² [q < q_lo]
//! ```
//!
//! `V` is the potential of the conservative part, so a model with `c = c_lim = 0`
//! conserves `T + V_gravity + V`.
//!
//! # The numbers (paper's Fig. 5, right hip, sagittal)
//!
//! "Stiffness 17.51; Damping 1.751; +Lim 50.0; −Lim 120.0; Limit Stiff 1.0E+…"
//! (the exponent is cut off in the figure). LifeMOD works in N, mm, s and
//! degrees, so we read them as
//!
//! * `k = 17.51 N·mm/deg = 17.51·10⁻³·180/π = 1.0033 N·m/rad`,
//! * `c = 1.751 N·mm·s/deg = 0.10033 N·m·s/rad`,
//! * range: hip flexion to +120°, extension to −50°,
//! * `k_lim = 1.0·10⁵ N·mm/deg = 5729.6 N·m/rad` (our choice for the cut-off
//!   exponent: 100 N·m per degree past the limit, stiff enough to stop the
//!   limb within a few degrees, soft enough for an explicit integrator),
//! * `c_lim = 0` (the figure has no limit damping field).
//!
//! The paper gives no numbers for the other joints, so [`default_set`]
//! applies the same `k` and `c` to every joint degree of freedom, with
//! ranges from the American Academy of Orthopaedic Surgeons' normal
//! ranges of motion (AAOS 1965, *Joint Motion: Method of Measuring and
//! Recording*): hip adduction 30° / abduction 45°, internal/external
//! rotation 45°/45°, knee flexion 135° / extension 0°, ankle dorsiflexion 20° /
//! plantarflexion 50°, frontal-plane ankle (inversion) 35° / (eversion) 15°,
//! thoracolumbar extension 25° / flexion 80°. Such small `k` and `c` make
//! passive torques well under 1 N·m in gait — negligible next to the joint
//! moments of walking (tens of N·m), which the study reports.

use sinew_model::Model;

use crate::{ExoError, Result};
use sinew_model::CoordIndex;

/// N·m/rad per N·mm/deg.
pub const NMM_PER_DEG_TO_NM_PER_RAD: f64 = 1e-3 * 180.0 / std::f64::consts::PI;

/// Passive properties of one coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct PassiveJoint {
    pub coordinate: String,
    pub stiffness_nm_per_rad: f64,
    pub neutral_rad: f64,
    pub damping_nms_per_rad: f64,
    /// `[q_lo, q_hi]`, rad.
    pub range_rad: [f64; 2],
    pub limit_stiffness_nm_per_rad: f64,
    pub limit_damping_nms_per_rad: f64,
}

impl PassiveJoint {
    /// Passive generalised force at `(q, q̇)`, N·m.
    pub fn torque(&self, q: f64, qd: f64) -> f64 {
        let [lo, hi] = self.range_rad;
        let mut t = -self.stiffness_nm_per_rad * (q - self.neutral_rad) - self.damping_nms_per_rad * qd;
        if q > hi {
            t -= self.limit_stiffness_nm_per_rad * (q - hi) + self.limit_damping_nms_per_rad * qd;
        } else if q < lo {
            t -= self.limit_stiffness_nm_per_rad * (q - lo) + self.limit_damping_nms_per_rad * qd;
        }
        t
    }

    /// Potential energy of the springs at `q`, J.
    pub fn potential(&self, q: f64) -> f64 {
        let [lo, hi] = self.range_rad;
        let mut v = 0.5 * self.stiffness_nm_per_rad * (q - self.neutral_rad).powi(2);
        if q > hi {
            v += 0.5 * self.limit_stiffness_nm_per_rad * (q - hi).powi(2);
        } else if q < lo {
            v += 0.5 * self.limit_stiffness_nm_per_rad * (q - lo).powi(2);
        }
        v
    }
}

/// The paper's Fig. 5 hip values (module docs), in SI.
pub fn paper_hip_sagittal() -> PassiveJoint {
    PassiveJoint {
        coordinate: "hip_flexion".into(),
        stiffness_nm_per_rad: 17.51 * NMM_PER_DEG_TO_NM_PER_RAD,
        neutral_rad: 0.0,
        damping_nms_per_rad: 1.751 * NMM_PER_DEG_TO_NM_PER_RAD,
        range_rad: [-50f64.to_radians(), 120f64.to_radians()],
        limit_stiffness_nm_per_rad: 1.0e5 * NMM_PER_DEG_TO_NM_PER_RAD,
        limit_damping_nms_per_rad: 0.0,
    }
}

/// Passive properties of a model's coordinates, by coordinate index.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PassiveSet {
    pub joints: Vec<(CoordIndex, PassiveJoint)>,
}

impl PassiveSet {
    /// Resolve coordinate names against `model`.
    pub fn new(model: &Model, joints: Vec<PassiveJoint>) -> Result<Self> {
        let mut out = Vec::with_capacity(joints.len());
        for j in joints {
            let c = model
                .coordinate_index(&j.coordinate)
                .ok_or_else(|| ExoError::PassiveJointCoordinate { coordinate: j.coordinate.clone(), model: model.name().to_string() })?;
            if !(j.range_rad[0] <= j.range_rad[1]) {
                return Err(ExoError::PassiveJointRange { coordinate: j.coordinate.clone(), min: j.range_rad[0], max: j.range_rad[1] });
            }
            out.push((c, j));
        }
        Ok(Self { joints: out })
    }

    /// Add the passive generalised forces to `tau`.
    pub fn add_torques(&self, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        for (c, j) in &self.joints {
            tau[*c] += j.torque(q[*c], qd[*c]);
        }
    }

    /// Total spring potential, J.
    pub fn potential(&self, q: &[f64]) -> f64 {
        self.joints.iter().map(|(c, j)| j.potential(q[*c])).sum()
    }

    /// The same set with all damping removed (a conservative system).
    pub fn undamped(&self) -> Self {
        let mut s = self.clone();
        for (_, j) in &mut s.joints {
            j.damping_nms_per_rad = 0.0;
            j.limit_damping_nms_per_rad = 0.0;
        }
        s
    }
}

/// Paper hip stiffness/damping on every joint degree of freedom of the
/// anthropometric model, with AAOS ranges (module docs). Coordinate names
/// are those of [`crate::anthropometry`] (gait2392 names).
pub fn default_set(model: &Model) -> Result<PassiveSet> {
    let hip = paper_hip_sagittal();
    let deg = |lo: f64, hi: f64| [lo.to_radians(), hi.to_radians()];
    let mut joints = Vec::new();
    for side in ["r", "l"] {
        for (name, range) in [
            ("hip_flexion", hip.range_rad),
            ("hip_adduction", deg(-45.0, 30.0)),
            ("hip_rotation", deg(-45.0, 45.0)),
            ("knee_angle", deg(-135.0, 0.0)),
            ("ankle_angle", deg(-50.0, 20.0)),
            ("ankle_adduction", deg(-15.0, 35.0)),
        ] {
            joints.push(PassiveJoint { coordinate: format!("{name}_{side}"), range_rad: range, ..hip.clone() });
        }
    }
    joints.push(PassiveJoint { coordinate: "lumbar_extension".into(), range_rad: deg(-80.0, 25.0), ..hip });
    PassiveSet::new(model, joints)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_conversion_and_limits() {
        let h = paper_hip_sagittal();
        assert!((h.stiffness_nm_per_rad - 1.003_249_1).abs() < 1e-6, "{}", h.stiffness_nm_per_rad);
        assert!((h.damping_nms_per_rad - 0.100_324_9).abs() < 1e-6);
        assert!((h.limit_stiffness_nm_per_rad - 5729.578).abs() < 1e-2);
        // Inside the range: linear spring + damper.
        assert!((h.torque(0.5, 1.0) - (-h.stiffness_nm_per_rad * 0.5 - h.damping_nms_per_rad)).abs() < 1e-12);
        // 1° past +120°: the limit spring adds 100 N·m (1e5 N·mm/deg × 1°).
        let q = 121f64.to_radians();
        let extra = h.torque(q, 0.0) + h.stiffness_nm_per_rad * q;
        assert!((extra + 100.0).abs() < 1e-9, "{extra}");
        // The torque is −dV/dq (finite difference), inside and past both limits.
        for q in [0.3, 2.2, -1.0] {
            let e = 1e-6;
            let dv = (h.potential(q + e) - h.potential(q - e)) / (2.0 * e);
            assert!((dv + h.torque(q, 0.0)).abs() < 1e-4 * dv.abs().max(1.0), "q {q}: {dv} vs {}", h.torque(q, 0.0));
        }
    }
}
