//! Measurements for the common case without a measurement set.
//!
//! For every body that carries at least two model markers that the static
//! trial also has, one measurement named after the body: all pairs of those
//! markers at least `min_distance_m` apart on the model, scaling the body
//! uniformly (X Y Z). A body without such pairs takes the factor of its
//! nearest ancestor that has them (added to that measurement's body
//! scales), e.g. a marker-less talus scales with the tibia; a body with no
//! such ancestor keeps factor 1 and is named in the returned notes.
//!
//! This is Sinew's choice, not an OpenSim default; a setup's or a file's
//! measurement set replaces it.

use sinew_model::Model;

use crate::ScaleError;
use crate::measurement::default_pose_markers;
use crate::scale_set::{BodyScale, Measurement};

/// The measurements (module docs) and notes on bodies left at factor 1.
pub fn auto_measurements(
    model: &Model,
    trial_names: &[String],
    min_distance_m: f64,
) -> Result<(Vec<Measurement>, Vec<String>), ScaleError> {
    let p = default_pose_markers(model)?;
    let nb = model.bodies.len();
    let mut per_body: Vec<Vec<usize>> = vec![Vec::new(); nb];
    for (i, mk) in model.markers.iter().enumerate() {
        if trial_names.iter().any(|n| n == &mk.name) {
            per_body[mk.body].push(i);
        }
    }
    let mut measured: Vec<Option<usize>> = vec![None; nb];
    let mut out: Vec<Measurement> = Vec::new();
    for b in 1..nb {
        let ms = &per_body[b];
        let mut pairs = Vec::new();
        for (k, &i) in ms.iter().enumerate() {
            for &j in &ms[k + 1..] {
                if (p[i] - p[j]).norm() >= min_distance_m {
                    pairs.push([model.markers[i].name.clone(), model.markers[j].name.clone()]);
                }
            }
        }
        if pairs.is_empty() {
            continue;
        }
        measured[b] = Some(out.len());
        out.push(Measurement {
            name: model.bodies[b].name.clone(),
            apply: true,
            marker_pairs: pairs,
            body_scales: vec![BodyScale { body: model.bodies[b].name.clone(), axes: [true; 3], origin: String::new() }],
            origin: format!("automatic measurement of body '{}'", model.bodies[b].name),
        });
    }
    let mut notes = Vec::new();
    for b in 1..nb {
        if measured[b].is_some() {
            continue;
        }
        let from = model.ancestors(b).into_iter().skip(1).find_map(|a| measured[a]);
        match from {
            Some(k) => out[k].body_scales.push(BodyScale {
                body: model.bodies[b].name.clone(),
                axes: [true; 3],
                origin: String::new(),
            }),
            None => {
                notes.push(format!("body '{}' has no marker pairs on it or above it: factor 1", model.bodies[b].name))
            }
        }
    }
    Ok((out, notes))
}
