//! Forces on one coordinate.
//!
//! * `SpringGeneralizedForce`: `f = −k (q − q₀) − c q̇` (`stiffness`,
//!   `rest_length`, `viscosity`; SI, per radian for rotations: OpenSim does
//!   not convert these from degrees).
//! * `ExpressionBasedCoordinateForce`: `f = expression(q, q̇)` in OpenSim's
//!   expression syntax ([`sinew_model::expression`]), `q` in rad or m.
//!
//! Reference: OpenSim 4.6 `SpringGeneralizedForce::computeForceMagnitude`,
//! `ExpressionBasedCoordinateForce::calcExpressionForce`.

use sinew_model::expression::Expression;
use sinew_model::{CoordIndex, ForceElement};

use crate::IdError;

fn coordinate(f: &ForceElement) -> Result<CoordIndex, IdError> {
    f.coordinate.ok_or_else(|| IdError::ForceCoordinate { type_name: f.type_name.clone(), force: f.name.clone() })
}

/// `SpringGeneralizedForce`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringGeneralized {
    pub name: String,
    pub coord: CoordIndex,
    /// N·m/rad or N/m.
    pub stiffness: f64,
    /// rad or m.
    pub rest_length: f64,
    /// N·m·s/rad or N·s/m.
    pub viscosity: f64,
}

impl SpringGeneralized {
    pub fn from_force_element(f: &ForceElement) -> Result<Self, IdError> {
        let s = |k: &str| f.scalars.get(k).copied().unwrap_or(0.0);
        Ok(Self { name: f.name.clone(), coord: coordinate(f)?, stiffness: s("stiffness"), rest_length: s("rest_length"), viscosity: s("viscosity") })
    }

    pub fn force(&self, q: f64, qd: f64) -> f64 {
        -self.stiffness * (q - self.rest_length) - self.viscosity * qd
    }
}

/// `ExpressionBasedCoordinateForce`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpressionCoordinate {
    pub name: String,
    pub coord: CoordIndex,
    pub expression: Expression,
}

impl ExpressionCoordinate {
    pub fn from_force_element(f: &ForceElement) -> Result<Self, IdError> {
        // A bare number is stored as a scalar by the loader.
        let text = match (f.texts.get("expression"), f.scalars.get("expression")) {
            (Some(t), _) => t.clone(),
            (None, Some(v)) => v.to_string(),
            (None, None) => "0.0".into(),
        };
        let expression = Expression::parse(&text, &["q", "qdot"])
            .map_err(|source| IdError::Expression { element: format!("ExpressionBasedCoordinateForce '{}'", f.name), source })?;
        Ok(Self { name: f.name.clone(), coord: coordinate(f)?, expression })
    }

    pub fn force(&self, q: f64, qd: f64) -> f64 {
        self.expression.eval(&[q, qd])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spring_and_expression_forces() {
        let mut f = ForceElement { name: "s".into(), type_name: "SpringGeneralizedForce".into(), coordinate: Some(CoordIndex(0)), ..Default::default() };
        f.scalars.extend([("stiffness".into(), 40.0), ("rest_length".into(), 0.35), ("viscosity".into(), 1.5)]);
        let s = SpringGeneralized::from_force_element(&f).unwrap();
        assert!((s.force(0.5, -2.0) - (-40.0 * 0.15 + 3.0)).abs() < 1e-13);
        let mut e =
            ForceElement { name: "e".into(), type_name: "ExpressionBasedCoordinateForce".into(), coordinate: Some(CoordIndex(0)), ..Default::default() };
        e.texts.insert("expression".into(), "-20*q - 0.8*qdot".into());
        assert_eq!(ExpressionCoordinate::from_force_element(&e).unwrap().force(0.1, 2.0), -2.0 - 1.6);
        e.texts.clear();
        e.scalars.insert("expression".into(), 3.5);
        assert_eq!(ExpressionCoordinate::from_force_element(&e).unwrap().force(0.1, 2.0), 3.5);
        e.scalars.clear();
        e.texts.insert("expression".into(), "q*x".into());
        let err = ExpressionCoordinate::from_force_element(&e).unwrap_err().to_string();
        assert!(err.contains("'e'") && err.contains("unknown variable 'x'"), "{err}");
    }
}
