//! Pennation at constant thickness (OpenSim's `MuscleFixedWidthPennationModel`).
//!
//! The fibres of length `l_M` sit at the pennation angle `α` to the tendon;
//! the muscle keeps a constant thickness (parallelogram height)
//!
//! ```text
//!     h = l_opt · sin α_opt = l_M · sin α      (so sin α = l_opt sin α_opt / l_M)
//!     l_M cos α = L_MT − l_T                    (fibre length along the tendon)
//! ```
//!
//! With a rigid tendon (`l_T = l_Ts`) the fibre length follows from the path
//! length alone: `l_M = √(h² + (L_MT − l_Ts)²)`, and differentiating
//! `l_M² = h² + (l_M cos α)²` gives the fibre velocity
//! `v_M = (V_MT − v_T) cos α` (`v_T = 0` for the rigid tendon).
//!
//! The angle is capped at `α_max` (OpenSim default `acos(0.1)` ≈ 84.26°),
//! which gives a minimum fibre length `l_min = h / sin α_max` (or
//! `0.01 l_opt` when `α_max` is zero).
//!
//! Reference: Zajac (1989), Crit. Rev. Biomed. Eng. 17(4):359–411; Millard,
//! Uchida, Seth & Delp (2013), J. Biomech. Eng. 135(2):021005, Sec. 2.

/// Machine epsilon, the threshold OpenSim uses (`SimTK::Eps`) to decide that
/// a pennation angle at optimal fibre length is zero.
const EPS: f64 = f64::EPSILON;
/// `SimTK::SignificantReal` (= ε^(7/8)).
pub(crate) const SIGNIFICANT_REAL: f64 = 1.8189894035458617e-14;

/// Constant-thickness pennation geometry of one muscle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedWidthPennation {
    pub optimal_fiber_length_m: f64,
    pub pennation_angle_at_optimal_rad: f64,
    pub maximum_pennation_angle_rad: f64,
    /// `h = l_opt sin α_opt`, m.
    pub height_m: f64,
    /// `sin α_max`.
    pub max_sin_pennation: f64,
    /// `l_min = h / sin α_max` (or `0.01 l_opt` if `α_max ≈ 0`), m.
    pub minimum_fiber_length_m: f64,
    /// `l_min cos α_max`, m.
    pub minimum_fiber_length_along_tendon_m: f64,
}

impl FixedWidthPennation {
    pub fn new(optimal_fiber_length_m: f64, pennation_angle_at_optimal_rad: f64, maximum_pennation_angle_rad: f64) -> Self {
        let height_m = optimal_fiber_length_m * pennation_angle_at_optimal_rad.sin();
        let max_sin_pennation = maximum_pennation_angle_rad.sin();
        let minimum_fiber_length_m = if maximum_pennation_angle_rad > SIGNIFICANT_REAL { height_m / max_sin_pennation } else { 0.01 * optimal_fiber_length_m };
        Self {
            optimal_fiber_length_m,
            pennation_angle_at_optimal_rad,
            maximum_pennation_angle_rad,
            height_m,
            max_sin_pennation,
            minimum_fiber_length_m,
            minimum_fiber_length_along_tendon_m: minimum_fiber_length_m * maximum_pennation_angle_rad.cos(),
        }
    }

    /// Pennation angle α (rad) of a fibre of length `fiber_length_m`:
    /// `asin(h / l_M)`, capped at `α_max`; zero for a parallel-fibred muscle.
    pub fn pennation_angle(&self, fiber_length_m: f64) -> f64 {
        if self.pennation_angle_at_optimal_rad <= EPS {
            return 0.0;
        }
        if fiber_length_m > self.minimum_fiber_length_m {
            let s = self.height_m / fiber_length_m;
            if s < self.max_sin_pennation { s.asin() } else { self.maximum_pennation_angle_rad }
        } else {
            self.maximum_pennation_angle_rad
        }
    }

    /// dα/dl_M = −(h/l_M²) / √(1 − (h/l_M)²), 1/m (zero where α is constant).
    pub fn pennation_angle_derivative(&self, fiber_length_m: f64) -> f64 {
        if self.pennation_angle_at_optimal_rad <= EPS || fiber_length_m <= self.minimum_fiber_length_m {
            return 0.0;
        }
        let s = self.height_m / fiber_length_m;
        if s >= self.max_sin_pennation {
            return 0.0;
        }
        -(s / fiber_length_m) / (1.0 - s * s).sqrt()
    }

    /// `max(l_M, l_min)`.
    pub fn clamp_fiber_length(&self, fiber_length_m: f64) -> f64 {
        fiber_length_m.max(self.minimum_fiber_length_m)
    }

    /// Fibre length from the musculotendon and tendon lengths:
    /// `l_M = √(h² + (L_MT − l_T)²)`, or `l_min` when the fibre length along
    /// the tendon is below `l_min cos α_max`.
    pub fn fiber_length(&self, musculotendon_length_m: f64, tendon_length_m: f64) -> f64 {
        let along = musculotendon_length_m - tendon_length_m;
        if along >= self.minimum_fiber_length_along_tendon_m { (self.height_m * self.height_m + along * along).sqrt() } else { self.minimum_fiber_length_m }
    }

    /// Fibre velocity `v_M = (V_MT − v_T) cos α`, m/s.
    pub fn fiber_velocity(&self, cos_pennation: f64, musculotendon_speed_mps: f64, tendon_speed_mps: f64) -> f64 {
        (musculotendon_speed_mps - tendon_speed_mps) * cos_pennation
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_thickness_identities() {
        let p = FixedWidthPennation::new(0.12, 0.35, 0.1f64.acos());
        for &l in &[0.05, 0.08, 0.12, 0.2] {
            let a = p.pennation_angle(l);
            // l_M sin α = l_opt sin α_opt
            assert!((l * a.sin() - 0.12 * 0.35f64.sin()).abs() < 1e-15);
            // dα/dl against a central difference
            let h = 1e-6;
            let fd = (p.pennation_angle(l + h) - p.pennation_angle(l - h)) / (2.0 * h);
            assert!((p.pennation_angle_derivative(l) - fd).abs() < 1e-7 * fd.abs().max(1.0));
        }
        // rigid tendon: l_M cos α = L_MT − l_Ts
        let (lmt, lts) = (0.4, 0.28);
        let lm = p.fiber_length(lmt, lts);
        assert!((lm * p.pennation_angle(lm).cos() - (lmt - lts)).abs() < 1e-15);
        // below the minimum length along the tendon the fibre is clamped
        assert_eq!(p.fiber_length(0.28, 0.28), p.minimum_fiber_length_m);
        assert_eq!(p.pennation_angle(0.5 * p.minimum_fiber_length_m), p.maximum_pennation_angle_rad);
        // parallel fibres
        let q = FixedWidthPennation::new(0.1, 0.0, 0.1f64.acos());
        assert_eq!(q.pennation_angle(0.07), 0.0);
        assert_eq!(q.minimum_fiber_length_m, 0.0);
    }
}
