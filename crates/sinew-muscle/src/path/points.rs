//! Path points: which are active at a pose and where they are.
//!
//! * Fixed points sit at `location_m` in their body.
//! * Conditional points (OpenSim `ConditionalPathPoint`) are in the path only
//!   while their coordinate lies in `[range₀ − 10⁻⁵, range₁ + 10⁻⁵]` (the
//!   slack OpenSim 4.6 allows in `ConditionalPathPoint::isActive`).
//! * Moving points (OpenSim `MovingPathPoint`) have body-frame components
//!   `pᵢ = fᵢ(clamp(q_cᵢ, min, max))`, the coordinate clamped to its range as
//!   `MovingPathPoint::getLocation` does. The location's rate of change is
//!   `∂pᵢ/∂q_cᵢ = fᵢ'(q_cᵢ)` inside the range and 0 outside
//!   ([`DerivativeRule::Exact`]); OpenSim's `getdPointdQ` and `getVelocity`
//!   evaluate `fᵢ'` at the unclamped value ([`DerivativeRule::OpenSim`]). The
//!   two agree everywhere inside the coordinate range.

use nalgebra::Vector3;
use sinew_model::{BodyIndex, CoordIndex, Function, Model, PathPointKind};

/// How the derivative of a moving path point's location is taken outside the
/// coordinate range (inside the range both rules are the same).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeRule {
    /// The derivative of the location actually used (0 where the clamped
    /// coordinate no longer moves the point).
    Exact,
    /// OpenSim 4.6's `MovingPathPoint::getdPointdQ`: the function's slope at
    /// the unclamped coordinate value.
    OpenSim,
}

/// Slack OpenSim adds to a conditional point's range, rad or m.
pub(crate) const CONDITIONAL_SLACK: f64 = 1e-5;

/// A path point resolved for evaluation.
#[derive(Debug, Clone)]
pub(crate) struct PointSpec {
    pub name: String,
    pub body: BodyIndex,
    pub location_m: Vector3<f64>,
    pub kind: Kind,
}

#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // one per path point, built once
pub(crate) enum Kind {
    Fixed,
    Conditional {
        coordinate: CoordIndex,
        lo: f64,
        hi: f64,
    },
    /// Per component: `(coordinate, range min, range max, function)`.
    Moving {
        components: [Option<(CoordIndex, f64, f64, Function)>; 3],
    },
}

impl PointSpec {
    pub(crate) fn from_model(model: &Model, p: &sinew_model::PathPoint) -> Self {
        let kind = match &p.kind {
            PathPointKind::Fixed => Kind::Fixed,
            PathPointKind::Conditional { coordinate, range } => {
                Kind::Conditional { coordinate: *coordinate, lo: range[0] - CONDITIONAL_SLACK, hi: range[1] + CONDITIONAL_SLACK }
            }
            PathPointKind::Moving { components } => {
                let comps = components.clone().map(|c| {
                    c.map(|(ci, f)| {
                        let r = model.coordinates()[ci].range;
                        (ci, r[0], r[1], f)
                    })
                });
                Kind::Moving { components: comps }
            }
        };
        PointSpec { name: p.name.clone(), body: p.body, location_m: p.location_m, kind }
    }

    pub(crate) fn is_active(&self, q: &[f64]) -> bool {
        match &self.kind {
            Kind::Conditional { coordinate, lo, hi } => {
                let v = q[*coordinate];
                v >= *lo && v <= *hi
            }
            _ => true,
        }
    }

    pub(crate) fn is_moving(&self) -> bool {
        matches!(self.kind, Kind::Moving { .. })
    }

    /// Location in the body frame, m.
    pub(crate) fn local(&self, q: &[f64]) -> Vector3<f64> {
        match &self.kind {
            Kind::Moving { components } => {
                let mut p = self.location_m;
                for (k, c) in components.iter().enumerate() {
                    if let Some((ci, lo, hi, f)) = c {
                        p[k] = f.value(q[*ci].clamp(*lo, *hi));
                    }
                }
                p
            }
            _ => self.location_m,
        }
    }

    /// For a moving point, calls `add(coordinate, ∂p_local/∂q_coordinate)`
    /// once per moving component (body frame, m/rad or m/m).
    pub(crate) fn for_each_local_derivative(&self, q: &[f64], rule: DerivativeRule, mut add: impl FnMut(CoordIndex, Vector3<f64>)) {
        if let Kind::Moving { components } = &self.kind {
            for (k, c) in components.iter().enumerate() {
                if let Some((ci, lo, hi, f)) = c {
                    let x = q[*ci];
                    let inside = x >= *lo && x <= *hi;
                    let slope = match rule {
                        DerivativeRule::Exact if !inside => 0.0,
                        _ => f.deriv(x),
                    };
                    if slope != 0.0 {
                        let mut d = Vector3::zeros();
                        d[k] = slope;
                        add(*ci, d);
                    }
                }
            }
        }
    }
}
