//! Measurement-based scale factors, as OpenSim 4.6's
//! `ModelScaler::computeMeasurementScaleFactor`.
//!
//! For a measurement with marker pairs `(a₁, b₁) … (a_n, b_n)`:
//!
//! ```text
//! s = (1/n) Σₖ  d̄ₖ / dₖ
//! dₖ = ‖ p_aₖ − p_bₖ ‖                     model distance, default pose
//! d̄ₖ = (1/F) Σ_f ‖ m̂_bₖ(f) − m̂_aₖ(f) ‖    mean experimental distance
//! ```
//!
//! over the `F` frames of `MarkerData::findFrameRange(t0, t1)`
//! ([`crate::static_trial::find_frame_range`]). The model distance is taken
//! in the default pose (every coordinate at its default value, couplers
//! applied): OpenSim measures `marker1.location − marker2` expressed in
//! marker 1's frame, which is the same distance. The factor goes to the
//! listed axes of every listed body ([`apply_factor`]).
//!
//! Where OpenSim silently skips a measurement (a marker missing from the
//! model or the trial, a gap inside the range: its sum becomes NaN and the
//! bodies stay unscaled) Sinew stops with an error naming the measurement
//! and marker, unless [`MeasurementOptions::lenient`] asks for OpenSim's
//! behaviour, in which case the measurement is skipped with a warning.

use nalgebra::Vector3;
use sinew_model::{Model, Workspace};

use crate::ScaleError;
use crate::error::closest;
use crate::scale_set::{Measurement, ScaleSet};
use crate::static_trial::{MarkerFrames, find_frame_range};

/// How strictly measurements are checked.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MeasurementOptions {
    /// Reproduce OpenSim: skip a measurement whose markers are missing or
    /// have gaps, and ignore body scales naming bodies the model lacks (each
    /// reported as a warning), instead of stopping with an error.
    pub lenient: bool,
}

/// One marker pair of a measurement, as measured.
#[derive(Debug, Clone, PartialEq)]
pub struct PairReport {
    pub markers: [String; 2],
    /// Model distance in the default pose, m.
    pub model_m: f64,
    /// Mean experimental distance over the frames, m.
    pub experimental_m: f64,
}

/// A measurement's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurementReport {
    pub name: String,
    pub pairs: Vec<PairReport>,
    /// The factor (mean of the pair ratios); `None` when skipped (lenient).
    pub factor: Option<f64>,
    /// Bodies that took the factor.
    pub bodies: Vec<String>,
    /// First and last frame used (indices into the trial).
    pub frames: (usize, usize),
}

/// Marker positions of `model` in its default pose, by marker index.
pub fn default_pose_markers(model: &Model) -> Result<Vec<Vector3<f64>>, ScaleError> {
    let mut ws = Workspace::new(model);
    ws.forward_kinematics(model, &model.default_q())?;
    let mut out = Vec::new();
    ws.marker_positions(model, &mut out);
    Ok(out)
}

/// The factor of one measurement (module docs). `warnings` collects what a
/// lenient run skipped.
pub fn measure(
    model: &Model,
    markers_default: &[Vector3<f64>],
    data: &MarkerFrames,
    frames: (usize, usize),
    m: &Measurement,
    opts: MeasurementOptions,
    warnings: &mut Vec<String>,
) -> Result<MeasurementReport, ScaleError> {
    let mut report =
        MeasurementReport { name: m.name.clone(), pairs: Vec::new(), factor: None, bodies: Vec::new(), frames };
    if m.marker_pairs.is_empty() {
        return Err(ScaleError::NoMarkerPairs { origin: m.origin.clone(), measurement: m.name.clone() });
    }
    let mut sum = 0.0;
    for [a, b] in &m.marker_pairs {
        let skip = |e: ScaleError, warnings: &mut Vec<String>| -> Result<(), ScaleError> {
            if opts.lenient {
                warnings.push(format!("{e}; measurement '{}' not used (as OpenSim)", m.name));
                Ok(())
            } else {
                Err(e)
            }
        };
        let mut model_idx = [0usize; 2];
        let mut data_idx = [0usize; 2];
        for (k, name) in [a, b].into_iter().enumerate() {
            match model.marker_index(name) {
                Some(i) => model_idx[k] = i,
                None => {
                    let e = ScaleError::MarkerNotInModel {
                        origin: m.origin.clone(),
                        measurement: m.name.clone(),
                        marker: name.clone(),
                        closest: closest(name, model.markers().iter().map(|x| x.name.as_str())),
                    };
                    skip(e, warnings)?;
                    return Ok(report);
                }
            }
            match data.marker_index(name) {
                Some(i) => data_idx[k] = i,
                None => {
                    let e = ScaleError::MarkerNotInTrial {
                        origin: m.origin.clone(),
                        measurement: m.name.clone(),
                        marker: name.clone(),
                        closest: closest(name, data.names.iter().map(String::as_str)),
                    };
                    skip(e, warnings)?;
                    return Ok(report);
                }
            }
        }
        let model_m = (markers_default[model_idx[0]] - markers_default[model_idx[1]]).norm();
        if model_m.is_nan() || model_m <= 0.0 {
            return Err(ScaleError::ZeroModelDistance {
                origin: m.origin.clone(),
                measurement: m.name.clone(),
                marker1: a.clone(),
                marker2: b.clone(),
                distance_m: model_m,
            });
        }
        let mut length = 0.0;
        for f in frames.0..=frames.1 {
            let p1 = data.positions_m[f][data_idx[0]];
            let p2 = data.positions_m[f][data_idx[1]];
            let d = (p2 - p1).norm();
            if d.is_nan() {
                let marker = if p1.iter().any(|v| v.is_nan()) { a } else { b };
                let e = ScaleError::MarkerGap {
                    origin: m.origin.clone(),
                    measurement: m.name.clone(),
                    marker: marker.clone(),
                    time_s: data.times_s[f],
                    frame: f,
                };
                skip(e, warnings)?;
                return Ok(report);
            }
            length += d;
        }
        let experimental_m = length / (frames.1 - frames.0 + 1) as f64;
        sum += experimental_m / model_m;
        report.pairs.push(PairReport { markers: [a.clone(), b.clone()], model_m, experimental_m });
    }
    let factor = sum / m.marker_pairs.len() as f64;
    if !(factor.is_finite() && factor > 0.0) {
        return Err(ScaleError::BadFactor {
            origin: m.origin.clone(),
            what: format!("measurement '{}'", m.name),
            value: factor,
        });
    }
    report.factor = Some(factor);
    Ok(report)
}

/// Put a measurement's factor on the listed axes of its bodies
/// (`Measurement::applyScaleFactor`). A body the model lacks is an error,
/// or a warning when lenient (OpenSim ignores it).
pub fn apply_factor(
    scale_set: &mut ScaleSet,
    m: &Measurement,
    factor: f64,
    opts: MeasurementOptions,
    report: &mut MeasurementReport,
    warnings: &mut Vec<String>,
) -> Result<(), ScaleError> {
    for bs in &m.body_scales {
        match scale_set.body_index(&bs.body) {
            Some(i) => {
                for k in 0..3 {
                    if bs.axes[k] {
                        scale_set.factors[i][k] = factor;
                    }
                }
                report.bodies.push(bs.body.clone());
            }
            None => {
                let e = ScaleError::UnknownBody {
                    origin: if bs.origin.is_empty() { m.origin.clone() } else { bs.origin.clone() },
                    measurement: m.name.clone(),
                    body: bs.body.clone(),
                    closest: closest(&bs.body, scale_set.bodies.iter().map(String::as_str)),
                };
                if opts.lenient {
                    warnings.push(format!("{e}; ignored (as OpenSim)"));
                } else {
                    return Err(e);
                }
            }
        }
    }
    Ok(())
}

/// Time range of the measurements as frames of the trial (module docs).
pub fn measurement_frames(
    data: &MarkerFrames,
    time_range_s: [f64; 2],
    origin: &str,
) -> Result<(usize, usize), ScaleError> {
    find_frame_range(data, time_range_s[0], time_range_s[1], "ModelScaler", origin)
}
