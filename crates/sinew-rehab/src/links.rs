//! Exoskeleton links as rigid loads on the arm segments.
//!
//! Each link is a straight aluminium tube from a segment's proximal joint
//! centre to its distal one, strapped to the segment: mass
//! `m = ρ A L` (ρ = 2700 kg/m³ by default, `A` the tube's cross-section),
//! centre of mass at mid-length, thin-rod inertia `m L² / 12` about the
//! transverse axes (taken also about the long axis, a conservative upper
//! bound for a thin tube). Added to the model as payloads (`sinew_id::payload`).

use nalgebra::Vector3;
use sinew_id::payload::Payload;
use sinew_model::Model;

use crate::RehabError;
use sinew_model::BodyIndex;

/// Aluminium density, kg/m³.
pub const ALUMINIUM_KG_M3: f64 = 2700.0;

/// Proximal joint centre of `body` in its own frame, m (the child frame of
/// the joint into it).
pub fn proximal_centre(model: &Model, body: BodyIndex) -> Option<Vector3<f64>> {
    model.joints().iter().find(|j| j.child == body).map(|j| j.x_child_m.translation.vector)
}

/// Distal joint centre of `body` in its own frame, m (the parent frame of
/// the first joint whose parent is `body`).
pub fn distal_centre(model: &Model, body: BodyIndex) -> Option<Vector3<f64>> {
    model.joints().iter().find(|j| j.parent == body).map(|j| j.x_parent_f.translation.vector)
}

/// One link per named body: `area_m2` cross-section, `density_kg_m3`. A
/// body with no child joint (a forearm that carries the hand, as in arm26)
/// ends its link at `hand` = (body, point in it, m) when it is that body.
pub fn exoskeleton_links(
    model: &Model,
    bodies: &[String],
    area_m2: f64,
    density_kg_m3: f64,
    hand: Option<(BodyIndex, Vector3<f64>)>,
) -> Result<Vec<Payload>, RehabError> {
    if !(area_m2 >= 0.0 && density_kg_m3 >= 0.0) {
        return Err(RehabError::Option(format!("link area {area_m2} m² and density {density_kg_m3} kg/m³ must be ≥ 0")));
    }
    let mut out = Vec::new();
    for name in bodies {
        let b = model.body_index(name).ok_or_else(|| RehabError::NoBody(name.clone()))?;
        let prox = proximal_centre(model, b).ok_or_else(|| RehabError::NoProximalJoint(name.clone()))?;
        let dist = match (distal_centre(model, b), hand) {
            (Some(d), _) => d,
            (None, Some((hb, hp))) if hb == b => hp,
            (None, _) => return Err(RehabError::NoDistalJoint(name.clone())),
        };
        let len = (dist - prox).norm();
        let mass = density_kg_m3 * area_m2 * len;
        let it = mass * len * len / 12.0;
        out.push(Payload { body: name.clone(), mass_kg: mass, com_m: (prox + dist) * 0.5, inertia_kgm2: Vector3::new(it, it, it) });
    }
    Ok(out)
}
