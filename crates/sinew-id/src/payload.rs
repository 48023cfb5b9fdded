//! Carried loads: rigid payloads welded to bodies, and an estimate of the
//! ground reactions under load from unloaded recordings.
//!
//! # A payload is a welded body
//!
//! A payload of mass `m₂`, centre of mass `c₂` (in the carrying body's
//! frame) and principal central inertia `diag(Ixx, Iyy, Izz)` (body axes)
//! welded to a body `(m₁, c₁, I₁)` makes one rigid body with
//!
//! ```text
//! m = m₁ + m₂,   c = (m₁ c₁ + m₂ c₂)/m,
//! I = Σᵢ Iᵢ + mᵢ (|dᵢ|² 1 − dᵢ dᵢᵀ),   dᵢ = cᵢ − c
//! ```
//!
//! (parallel-axis theorem). Inverse dynamics of the merged model is exactly
//! that of the model with the payload added as a `WeldJoint`ed body, which
//! is how OpenSim would model it.
//!
//! # What a payload changes in ID
//!
//! ID takes the ground reactions as measured. If they were measured
//! *without* the load, the feet still push with the unloaded force, so the
//! generalised forces of the leg joints (between the feet and the pelvis)
//! cannot change: the payload's weight and inertia appear only in the
//! joints between the payload and the pelvis (e.g. the lumbar joint for a
//! torso load) and in the pelvis residuals (the "missing" ground reaction).
//! Recordings made under load carry their own ground reactions and are used
//! as they are.
//!
//! # Estimated loaded ground reactions ([`LoadedGrfEstimate`])
//!
//! To estimate leg torques under load from unloaded recordings, the force
//! the ground must add to carry the payloads is
//!
//! ```text
//! ΔF = Σ m₂ (a_p − g)          (a_p: acceleration of the payload's centre of mass)
//! ```
//!
//! It is shared between the external forces (the feet) in proportion to
//! their measured vertical (along `−g`) components, `ΔFₖ = ΔF · F⊥ₖ / Σ F⊥`
//! (negative vertical components count as 0), and applied at each force's
//! measured point (centre of pressure unchanged). In frames where no force
//! pushes up, nothing is added. This is an *estimate*: it ignores the
//! moment of the payload's inertial force about the centres of pressure and
//! any change of gait under load.

use nalgebra::{Matrix3, Vector3};
use sinew_model::Model;

use crate::IdError;
use sinew_model::BodyIndex;

/// A rigid load welded to a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Payload {
    pub body: String,
    pub mass_kg: f64,
    /// Centre of mass in the body's frame, m.
    pub com_m: Vector3<f64>,
    /// Principal central inertia in body axes, kg·m².
    pub inertia_kgm2: Vector3<f64>,
}

impl Payload {
    /// Parse `BODY:MASS_KG:X,Y,Z[:IXX,IYY,IZZ]` (m, kg, kg·m²).
    pub fn parse(spec: &str) -> Result<Self, IdError> {
        let parts: Vec<&str> = spec.split(':').collect();
        if parts.len() != 3 && parts.len() != 4 {
            return Err(IdError::PayloadFields { spec: spec.to_string(), found: parts.len() });
        }
        let body = parts[0].trim();
        if body.is_empty() {
            return Err(IdError::PayloadBody { spec: spec.to_string() });
        }
        let bad = |field: &'static str, text: &str, expected: &'static str| IdError::PayloadNumber {
            spec: spec.to_string(),
            field,
            text: text.trim().to_string(),
            expected,
        };
        let mass_kg: f64 = parts[1].trim().parse().map_err(|_| bad("mass", parts[1], "a number"))?;
        let triple = |s: &str, what: &'static str| -> Result<Vector3<f64>, IdError> {
            let v: Vec<f64> = s.split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().unwrap_or_default();
            if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
                return Err(bad(what, s, "three finite numbers separated by commas"));
            }
            Ok(Vector3::new(v[0], v[1], v[2]))
        };
        let com_m = triple(parts[2], "centre of mass")?;
        let inertia_kgm2 = if parts.len() == 4 { triple(parts[3], "inertia")? } else { Vector3::zeros() };
        let p = Payload { body: body.to_string(), mass_kg, com_m, inertia_kgm2 };
        p.check()?;
        Ok(p)
    }

    fn check(&self) -> Result<(), IdError> {
        if !(self.mass_kg > 0.0) || !self.mass_kg.is_finite() {
            return Err(IdError::PayloadMass { body: self.body.clone(), mass_kg: self.mass_kg });
        }
        let i = self.inertia_kgm2;
        if i.iter().any(|x| *x < 0.0 || !x.is_finite()) {
            return Err(IdError::PayloadInertia { body: self.body.clone(), inertia_kgm2: [i.x, i.y, i.z] });
        }
        // Triangle inequality of principal moments (a physical rigid body).
        let tol = 1e-12 * (i.x + i.y + i.z);
        if i.x + i.y < i.z - tol || i.y + i.z < i.x - tol || i.z + i.x < i.y - tol {
            return Err(IdError::PayloadTriangle { body: self.body.clone(), inertia_kgm2: [i.x, i.y, i.z] });
        }
        Ok(())
    }
}

/// A copy of `model` with each payload merged into its body (module docs).
pub fn apply_payloads(model: &Model, payloads: &[Payload]) -> Result<Model, IdError> {
    let mut m = model.clone();
    for p in payloads {
        p.check()?;
        let bi = m.body_index(&p.body).ok_or_else(|| IdError::PayloadBodyNotInModel { body: p.body.clone(), model: model.name().to_string() })?;
        if bi == BodyIndex::GROUND {
            return Err(IdError::PayloadOnGround { body: p.body.clone() });
        }
        let b = &m.bodies()[bi];
        let (m1, c1, i1) = (b.mass_kg, b.mass_center_m, b.inertia_com);
        let (m2, c2, i2) = (p.mass_kg, p.com_m, Matrix3::from_diagonal(&p.inertia_kgm2));
        let mt = m1 + m2;
        let c = (c1 * m1 + c2 * m2) / mt;
        let shift = |mass: f64, d: Vector3<f64>| (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mass;
        m.set_mass_properties(bi, mt, c, i1 + shift(m1, c1 - c) + i2 + shift(m2, c2 - c));
    }
    Ok(m)
}

/// The loaded-ground-reaction estimate (module docs): payloads located in
/// the model's bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedGrfEstimate {
    /// `(body index, mass kg, centre of mass in body frame m)`.
    pub payloads: Vec<(BodyIndex, f64, Vector3<f64>)>,
}

impl LoadedGrfEstimate {
    pub fn new(model: &Model, payloads: &[Payload]) -> Result<Self, IdError> {
        let mut out = Vec::new();
        for p in payloads {
            let bi = model.body_index(&p.body).ok_or_else(|| IdError::PayloadBodyNotInModel { body: p.body.clone(), model: model.name().to_string() })?;
            out.push((bi, p.mass_kg, p.com_m));
        }
        Ok(Self { payloads: out })
    }

    /// `ΔF = Σ m (a_p − g)` at the current kinematics of `mw`, N.
    pub fn extra_force(&self, mw: &sinew_model::velocity::MotionWorkspace, gravity: &Vector3<f64>) -> Vector3<f64> {
        self.payloads.iter().map(|(b, m, c)| (mw.point_acceleration(*b, c) - gravity) * *m).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_payload_specs() {
        let p = Payload::parse("torso:10:0.1,0.2,0").unwrap();
        assert_eq!(p.body, "torso");
        assert_eq!(p.mass_kg, 10.0);
        assert_eq!(p.com_m, Vector3::new(0.1, 0.2, 0.0));
        assert_eq!(p.inertia_kgm2, Vector3::zeros());
        let p = Payload::parse("torso:20:0,0.3,-0.15:0.2,0.15,0.25").unwrap();
        assert_eq!(p.inertia_kgm2, Vector3::new(0.2, 0.15, 0.25));
        let err = |spec: &str| Payload::parse(spec).unwrap_err();
        assert!(matches!(err("torso:10"), IdError::PayloadFields { found: 2, .. }));
        assert!(matches!(err("torso:x:0,0,0"), IdError::PayloadNumber { field: "mass", ref text, .. } if text == "x"));
        assert!(matches!(err(":10:0,0,0"), IdError::PayloadBody { .. }));
        assert!(matches!(err("torso:-1:0,0,0"), IdError::PayloadMass { ref body, mass_kg: -1.0 } if body == "torso"));
        assert!(matches!(err("torso:1:0,0"), IdError::PayloadNumber { field: "centre of mass", ref text, .. } if text == "0,0"));
        assert!(matches!(err("torso:1:0,0,0:-1,1,1"), IdError::PayloadInertia { inertia_kgm2: [-1.0, 1.0, 1.0], .. }));
        let e = err("torso:1:0,0,0:1,1,5");
        assert!(matches!(e, IdError::PayloadTriangle { inertia_kgm2: [1.0, 1.0, 5.0], .. }));
        assert_eq!(e.to_string(), "payload on 'torso': principal inertias [1.0, 1.0, 5.0] kg·m² violate the triangle inequality (no rigid body has them)");
    }

    #[test]
    fn merged_inertia_is_parallel_axis() {
        use sinew_model::*;
        let model = crate::rnea::tests_support::double_pendulum(2.0, 1.0, 1.0, 1.0, [0.1, 0.1]);
        let p = Payload { body: "link1".into(), mass_kg: 2.0, com_m: Vector3::new(0.0, -0.5, 0.0), inertia_kgm2: Vector3::new(0.01, 0.02, 0.03) };
        let m = apply_payloads(&model, &[p]).unwrap();
        let b: &Body = &m.bodies()[1];
        assert_eq!(b.mass_kg, 4.0);
        // c = (2·(0,−1,0) + 2·(0,−0.5,0))/4 = (0, −0.75, 0).
        assert!((b.mass_center_m - Vector3::new(0.0, -0.75, 0.0)).norm() < 1e-15);
        // Izz = 0.1 + 2·0.25² + 0.03 + 2·0.25² = 0.38; Iyy (d ∥ y) = 0.1 + 0.02.
        assert!((b.inertia_com[(2, 2)] - 0.38).abs() < 1e-14);
        assert!((b.inertia_com[(1, 1)] - 0.12).abs() < 1e-14);
        assert!(matches!(
            apply_payloads(&model, &[Payload { body: "nope".into(), ..Payload::parse("a:1:0,0,0").unwrap() }]),
            Err(IdError::PayloadBodyNotInModel { ref body, .. }) if body == "nope"
        ));
        let on_ground = Payload { body: model.bodies()[0].name.clone(), ..Payload::parse("a:1:0,0,0").unwrap() };
        assert!(matches!(apply_payloads(&model, &[on_ground]), Err(IdError::PayloadOnGround { .. })));
    }
}
