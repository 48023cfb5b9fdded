//! OpenSim 4.6's `ScaleTool::run` on data in memory: GenericModelMaker
//! (marker set), ModelScaler (factors and scaled model), MarkerPlacer
//! (static pose and moved markers), in that order, each optional.
//!
//! The scaled model is named after the tool (`ScaleTool::createModel` sets
//! the model's name to the tool's), when a name is given. Nothing here reads
//! or writes files: a front end (the `sinew scale` command, a study's scale
//! stage) loads the model and trials, calls [`run`], and writes what it
//! wants of [`ScaleToolOutput`].

use sinew_model::Model;

use crate::ScaleError;
use crate::marker_placer::{MarkerPlacerOptions, PlacedMarkers, place_markers};
use crate::marker_set::{MarkerSpec, update_marker_set};
use crate::model_scaler::{ModelScalerOptions, ScaleFactors, process_model};
use crate::scale_model::ScaledModel;
use crate::static_trial::MarkerFrames;

/// What to run.
#[derive(Debug, Clone, Default)]
pub struct ScaleToolOptions {
    /// Name for the output model (the ScaleTool's `name`); `None` keeps the
    /// generic model's.
    pub model_name: Option<String>,
    /// The ModelScaler, if it applies.
    pub scaler: Option<ModelScalerOptions>,
    /// The MarkerPlacer, if it applies.
    pub placer: Option<MarkerPlacerOptions>,
}

/// The inputs: the generic model, the marker set that replaces or adds to
/// its markers, and the static trials of the ModelScaler and MarkerPlacer
/// (usually the same data).
#[derive(Debug, Clone, Copy)]
pub struct ScaleToolInput<'a> {
    pub generic: &'a Model,
    pub marker_set: &'a [MarkerSpec],
    pub scaler_trial: Option<MarkerFrames<'a>>,
    pub placer_trial: Option<MarkerFrames<'a>>,
}

/// The results of each step that ran.
#[derive(Debug, Clone)]
pub struct ScaleToolOutput {
    /// The generic model with the marker set applied (and renamed).
    pub generic: Model,
    /// Factors and scaled model, if the ModelScaler ran.
    pub scaled: Option<(ScaleFactors, ScaledModel)>,
    /// The marker-placed model, if the MarkerPlacer ran.
    pub placed: Option<PlacedMarkers>,
}

impl ScaleToolOutput {
    /// The final model: placed, else scaled, else generic.
    pub fn model(&self) -> &Model {
        match (&self.placed, &self.scaled) {
            (Some(p), _) => &p.model,
            (None, Some((_, s))) => &s.model,
            _ => &self.generic,
        }
    }

    /// Every warning of every step, in order.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if let Some((f, _)) = &self.scaled {
            w.extend(f.warnings.iter().cloned());
        }
        if let Some(p) = &self.placed {
            w.extend(p.warnings.iter().cloned());
        }
        w
    }
}

/// Run the tool (module docs).
pub fn run(input: ScaleToolInput, opts: &ScaleToolOptions) -> Result<ScaleToolOutput, ScaleError> {
    let mut generic = update_marker_set(input.generic, input.marker_set)?;
    if let Some(n) = &opts.model_name {
        generic.set_name(n.clone());
    }
    let scaled = match &opts.scaler {
        Some(s) => Some(process_model(&generic, input.scaler_trial.as_ref(), s)?),
        None => None,
    };
    let placed = match &opts.placer {
        Some(p) => {
            let trial = input.placer_trial.ok_or_else(|| {
                ScaleError::BadTrial("the marker placer runs, but no static trial (marker_file) is given".into())
            })?;
            let model = scaled.as_ref().map_or(&generic, |(_, s)| &s.model);
            Some(place_markers(model, &trial, p)?)
        }
        None => None,
    };
    Ok(ScaleToolOutput { generic, scaled, placed })
}
