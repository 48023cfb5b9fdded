//! OpenSim 4.6's `ModelScaler::processModel`: the per-body scale factors
//! from the steps of `scaling_order`, then [`crate::scale_model`].
//!
//! The scale set starts at (1, 1, 1) for every body. Each step in order:
//!
//! * `measurements`: each applied [`Measurement`] in turn measures its factor
//!   ([`crate::measurement`]) and writes it to the listed axes of its bodies,
//!   so a later measurement naming the same body and axis wins;
//! * `manualScale`: each applied [`ManualScale`] overwrites all three factors
//!   of its body.
//!
//! With `scaling_order = measurements manualScale` (the gait2392 setup) the
//! manual scales override the measurements for the bodies they name.

use sinew_model::Model;

use crate::ScaleError;
use crate::error::closest;
use crate::measurement::{
    MeasurementOptions, MeasurementReport, apply_factor, default_pose_markers, measure, measurement_frames,
};
use crate::scale_model::{ScaleModelOptions, ScaledModel, scale_model};
use crate::scale_set::{ManualScale, Measurement, ScaleSet, ScalingStep};
use crate::static_trial::MarkerFrames;

/// The ModelScaler's settings (OpenSim property names in brackets).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelScalerOptions {
    /// [`scaling_order`]
    pub scaling_order: Vec<ScalingStep>,
    /// [`MeasurementSet`]
    pub measurements: Vec<Measurement>,
    /// [`ScaleSet`]
    pub manual_scales: Vec<ManualScale>,
    /// [`time_range`] of the measurements, s.
    pub time_range_s: [f64; 2],
    /// Where the time range was given, for messages (opaque).
    pub time_range_origin: String,
    /// [`preserve_mass_distribution`] and the subject's `mass`.
    pub scale: ScaleModelOptions,
    pub measurement: MeasurementOptions,
}

impl Default for ModelScalerOptions {
    fn default() -> Self {
        Self {
            scaling_order: vec![ScalingStep::Measurements],
            measurements: Vec::new(),
            manual_scales: Vec::new(),
            time_range_s: [f64::NEG_INFINITY, f64::INFINITY],
            time_range_origin: String::new(),
            scale: ScaleModelOptions::default(),
            measurement: MeasurementOptions::default(),
        }
    }
}

/// The factors and how they came about.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleFactors {
    pub scale_set: ScaleSet,
    /// One report per applied measurement, in order of use.
    pub measurements: Vec<MeasurementReport>,
    /// Bodies whose factors a manual scale set.
    pub manual: Vec<String>,
    /// What a lenient run skipped or ignored.
    pub warnings: Vec<String>,
}

/// The scale set of `model` from `opts` (module docs). `data` is the static
/// trial; it is needed only when an applied measurement is used.
pub fn compute_scale_factors(
    model: &Model,
    data: Option<&MarkerFrames>,
    opts: &ModelScalerOptions,
) -> Result<ScaleFactors, ScaleError> {
    let mut set = ScaleSet::unity(model);
    let mut out =
        ScaleFactors { scale_set: set.clone(), measurements: Vec::new(), manual: Vec::new(), warnings: Vec::new() };
    let markers_default = default_pose_markers(model)?;
    for step in &opts.scaling_order {
        match step {
            ScalingStep::Measurements => {
                let applied: Vec<&Measurement> = opts.measurements.iter().filter(|m| m.apply).collect();
                if applied.is_empty() {
                    continue;
                }
                let data = data.ok_or_else(|| {
                    ScaleError::BadTrial(format!(
                        "measurement '{}' is used but no static trial (marker_file) is given",
                        applied[0].name
                    ))
                })?;
                let frames = measurement_frames(data, opts.time_range_s, &opts.time_range_origin)?;
                for m in applied {
                    let mut report =
                        measure(model, &markers_default, data, frames, m, opts.measurement, &mut out.warnings)?;
                    if let Some(f) = report.factor {
                        apply_factor(&mut set, m, f, opts.measurement, &mut report, &mut out.warnings)?;
                    }
                    out.measurements.push(report);
                }
            }
            ScalingStep::ManualScale => {
                for ms in opts.manual_scales.iter().filter(|m| m.apply) {
                    for v in ms.factors.iter() {
                        if !(v.is_finite() && *v > 0.0) {
                            return Err(ScaleError::BadFactor {
                                origin: ms.origin.clone(),
                                what: format!("manual scale of '{}'", ms.body),
                                value: *v,
                            });
                        }
                    }
                    match set.body_index(&ms.body) {
                        Some(i) => {
                            set.factors[i] = ms.factors;
                            out.manual.push(ms.body.clone());
                        }
                        None => {
                            let e = ScaleError::UnknownManualBody {
                                origin: ms.origin.clone(),
                                body: ms.body.clone(),
                                closest: closest(&ms.body, set.bodies.iter().map(String::as_str)),
                            };
                            if opts.measurement.lenient {
                                out.warnings.push(format!("{e}; ignored (as OpenSim)"));
                            } else {
                                return Err(e);
                            }
                        }
                    }
                }
            }
        }
    }
    out.scale_set = set;
    Ok(out)
}

/// The ModelScaler: factors, then the scaled model.
pub fn process_model(
    model: &Model,
    data: Option<&MarkerFrames>,
    opts: &ModelScalerOptions,
) -> Result<(ScaleFactors, ScaledModel), ScaleError> {
    let factors = compute_scale_factors(model, data, opts)?;
    let scaled = scale_model(model, &factors.scale_set, &opts.scale)?;
    Ok((factors, scaled))
}
