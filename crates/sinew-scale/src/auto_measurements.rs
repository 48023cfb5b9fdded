//! Measurements for the common case without a measurement set.
//!
//! For every body, one measurement named after the body that scales it
//! uniformly (X Y Z), from the model markers the static trial also has:
//! all pairs of markers on the body at least `min_distance_m` apart on the
//! model; if there are none, all pairs of a marker on the body's parent with
//! one on the body (a segment length across the joint, like OpenSim's
//! ASIS–knee thigh measurement). A body without such pairs takes the factor
//! of its nearest ancestor that has them (added to that measurement's body
//! scales), e.g. a marker-less talus scales with the tibia; a body with no
//! such ancestor keeps factor 1 and is named in the returned notes.
//!
//! This is Sinew's choice, not an OpenSim default; a setup's or a file's
//! measurement set replaces it.

use sinew_model::Model;

use crate::ScaleError;
use crate::measurement::default_pose_markers;
use crate::scale_set::{BodyScale, Measurement};
use sinew_model::BodyIndex;

/// The measurements (module docs) and notes on bodies left at factor 1.
pub fn auto_measurements(
    model: &Model,
    trial_names: &[String],
    min_distance_m: f64,
) -> Result<(Vec<Measurement>, Vec<String>), ScaleError> {
    let p = default_pose_markers(model)?;
    let nb = model.bodies().len();
    let mut per_body: Vec<Vec<usize>> = vec![Vec::new(); nb];
    for (i, mk) in model.markers().iter().enumerate() {
        if trial_names.iter().any(|n| n == &mk.name) {
            per_body[mk.body].push(i);
        }
    }
    let mut measured: Vec<Option<usize>> = vec![None; nb];
    let mut out: Vec<Measurement> = Vec::new();
    for b in 1..nb {
        let ms = &per_body[b];
        let far = |i: usize, j: usize| (p[i] - p[j]).norm() >= min_distance_m;
        let name = |i: usize| model.markers()[i].name.clone();
        let mut pairs = Vec::new();
        for (k, &i) in ms.iter().enumerate() {
            for &j in &ms[k + 1..] {
                if far(i, j) {
                    pairs.push([name(i), name(j)]);
                }
            }
        }
        if pairs.is_empty()
            && let Some(j) = model.parent_joint(BodyIndex(b))
        {
            let parent = model.joints()[j].parent;
            for &i in &per_body[parent] {
                for &k in ms {
                    if far(i, k) {
                        pairs.push([name(i), name(k)]);
                    }
                }
            }
        }
        if pairs.is_empty() {
            continue;
        }
        measured[b] = Some(out.len());
        out.push(Measurement {
            name: model.bodies()[b].name.clone(),
            apply: true,
            marker_pairs: pairs,
            body_scales: vec![BodyScale {
                body: model.bodies()[b].name.clone(),
                axes: [true; 3],
                origin: String::new(),
            }],
            origin: format!("automatic measurement of body '{}'", model.bodies()[b].name),
        });
    }
    let mut notes = Vec::new();
    for b in 1..nb {
        if measured[b].is_some() {
            continue;
        }
        let from = model.ancestors(BodyIndex(b)).into_iter().skip(1).find_map(|a| measured[a]);
        match from {
            Some(k) => out[k].body_scales.push(BodyScale {
                body: model.bodies()[b].name.clone(),
                axes: [true; 3],
                origin: String::new(),
            }),
            None => {
                notes.push(format!("body '{}' has no marker pairs on it or above it: factor 1", model.bodies()[b].name))
            }
        }
    }
    Ok((out, notes))
}
