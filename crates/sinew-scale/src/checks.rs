//! Pre-flight checks for scaling: everything that would stop the tool or
//! give a doubtful subject model, found before (or right after) scaling and
//! reported all at once rather than one error at a time.
//!
//! * [`check_inputs`]: every measurement marker missing from the model or
//!   the static trial, or with gaps inside the time range (naming the
//!   measurement and marker); body scales and manual scales naming bodies the
//!   model lacks; a time range that selects no frames.
//! * [`check_factors`]: implausible scale factors (outside
//!   [`CheckLimits::factor_range`], by default 0.5 to 2).
//! * [`check_subject_mass`]: the subject mass against the body weight the
//!   walking trials' ground reactions imply.
//! * [`check_marker_placer`]: static-pose marker errors above
//!   [`CheckLimits::marker_rms_m`] / [`CheckLimits::marker_max_m`].

use std::fmt;

use crate::error::{at, closest};
use crate::marker_placer::PlacedMarkers;
use crate::measurement::measurement_frames;
use crate::model_scaler::{ModelScalerOptions, ScaleFactors};
use crate::scale_set::ScalingStep;
use crate::static_trial::MarkerFrames;
use sinew_model::Model;

pub use sinew_model::names::Severity;

/// One finding: where (the item's origin) and what.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    pub severity: Severity,
    pub origin: String,
    pub message: String,
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}{}", self.severity.label(), at(&self.origin), self.message)
    }
}

/// Thresholds of the checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckLimits {
    /// Plausible scale factors, `[min, max]`.
    pub factor_range: [f64; 2],
    /// Largest relative difference between the subject mass and the
    /// GRF-implied mass.
    pub mass_tolerance: f64,
    /// Static-pose marker RMS and largest error above which to warn, m.
    pub marker_rms_m: f64,
    pub marker_max_m: f64,
}

impl Default for CheckLimits {
    fn default() -> Self {
        Self { factor_range: [0.5, 2.0], mass_tolerance: 0.25, marker_rms_m: 0.02, marker_max_m: 0.04 }
    }
}

fn finding(severity: Severity, origin: &str, message: String) -> Finding {
    Finding { severity, origin: origin.to_string(), message }
}

/// Every problem with the ModelScaler's inputs (module docs). Missing
/// bodies are errors unless the options are lenient (then warnings).
pub fn check_inputs(model: &Model, data: Option<&MarkerFrames>, opts: &ModelScalerOptions) -> Vec<Finding> {
    let mut out = Vec::new();
    let lenient = if opts.measurement.lenient { Severity::Warning } else { Severity::Error };
    let uses_measurements = opts.scaling_order.contains(&ScalingStep::Measurements);
    let applied: Vec<_> = opts.measurements.iter().filter(|m| m.apply).collect();
    let frames = match (data, uses_measurements && !applied.is_empty()) {
        (Some(d), true) => match measurement_frames(d, opts.time_range_s, &opts.time_range_origin) {
            Ok(f) => Some(f),
            Err(e) => {
                out.push(finding(Severity::Error, "", e.to_string()));
                None
            }
        },
        (None, true) => {
            out.push(finding(
                Severity::Error,
                "",
                "measurements are used but no static trial (marker_file) is given".into(),
            ));
            None
        }
        _ => None,
    };
    if uses_measurements {
        for m in &applied {
            if m.marker_pairs.is_empty() {
                out.push(finding(Severity::Error, &m.origin, format!("measurement '{}' has no marker pairs", m.name)));
            }
            let mut seen: Vec<&str> = Vec::new();
            for name in m.marker_pairs.iter().flatten() {
                if seen.contains(&name.as_str()) {
                    continue;
                }
                seen.push(name);
                if model.marker_index(name).is_none() {
                    let hint = closest(name, model.markers().iter().map(|x| x.name.as_str()))
                        .map(|c| format!(" (did you mean '{c}'?)"))
                        .unwrap_or_default();
                    out.push(finding(
                        lenient,
                        &m.origin,
                        format!("measurement '{}': marker '{name}' is not in the model{hint}", m.name),
                    ));
                }
                if let Some(d) = data {
                    match d.marker_index(name) {
                        None => {
                            let hint = closest(name, d.names.iter().map(String::as_str))
                                .map(|c| format!(" (did you mean '{c}'?)"))
                                .unwrap_or_default();
                            out.push(finding(
                                lenient,
                                &m.origin,
                                format!("measurement '{}': marker '{name}' is not in the static trial{hint}", m.name),
                            ));
                        }
                        Some(col) => {
                            if let Some((a, b)) = frames {
                                let gaps: Vec<usize> =
                                    (a..=b).filter(|&f| d.positions_m[f][col].iter().any(|v| v.is_nan())).collect();
                                if let Some(&f) = gaps.first() {
                                    out.push(finding(
                                        lenient,
                                        &m.origin,
                                        format!(
                                            "measurement '{}': marker '{name}' has gaps in {} of the {} frames of the time range (first at t = {} s)",
                                            m.name,
                                            gaps.len(),
                                            b - a + 1,
                                            d.times_s[f]
                                        ),
                                    ));
                                }
                            }
                        }
                    }
                }
            }
            for bs in &m.body_scales {
                if model.body_index(&bs.body).is_none() {
                    let origin = if bs.origin.is_empty() { &m.origin } else { &bs.origin };
                    let hint = closest(&bs.body, model.bodies().iter().map(|b| b.name.as_str()))
                        .map(|c| format!(" (did you mean '{c}'?)"))
                        .unwrap_or_default();
                    out.push(finding(
                        lenient,
                        origin,
                        format!(
                            "measurement '{}': BodyScale names body '{}', which the model does not have{hint}",
                            m.name, bs.body
                        ),
                    ));
                }
            }
        }
    }
    if opts.scaling_order.contains(&ScalingStep::ManualScale) {
        for ms in opts.manual_scales.iter().filter(|m| m.apply) {
            if model.body_index(&ms.body).is_none() {
                out.push(finding(
                    lenient,
                    &ms.origin,
                    format!("manual Scale names segment '{}', which the model does not have", ms.body),
                ));
            }
            if ms.factors.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                out.push(finding(
                    Severity::Error,
                    &ms.origin,
                    format!(
                        "manual Scale of '{}' has a factor that is not positive: {:?}",
                        ms.body,
                        ms.factors.as_slice()
                    ),
                ));
            }
        }
    }
    out
}

/// Implausible factors (module docs).
pub fn check_factors(factors: &ScaleFactors, limits: &CheckLimits) -> Vec<Finding> {
    let [lo, hi] = limits.factor_range;
    let mut out = Vec::new();
    for (name, f) in factors.scale_set.bodies.iter().zip(&factors.scale_set.factors) {
        if f.iter().any(|v| *v < lo || *v > hi) {
            let from = factors
                .measurements
                .iter()
                .filter(|m| m.bodies.contains(name))
                .map(|m| {
                    let pairs: Vec<String> = m
                        .pairs
                        .iter()
                        .map(|p| {
                            format!(
                                "{}–{} {:.1}/{:.1} mm",
                                p.markers[0],
                                p.markers[1],
                                p.experimental_m * 1e3,
                                p.model_m * 1e3
                            )
                        })
                        .collect();
                    format!(" (measurement '{}': {})", m.name, pairs.join(", "))
                })
                .next_back()
                .unwrap_or_default();
            out.push(finding(
                Severity::Warning,
                "",
                format!("body '{name}' scale factors [{:.4}, {:.4}, {:.4}] are outside the plausible range {lo}–{hi}{from}: check marker names, units and placement", f.x, f.y, f.z),
            ));
        }
    }
    out
}

/// The subject mass against the walking trials' ground reactions. Per
/// trial, `vertical_force_n` is the total vertical ground force of each frame
/// (N, upwards positive). The GRF-implied mass is the median of the frames
/// carrying at least 20 % of the trial's peak, divided by `g`: in walking the
/// loaded frames' total vertical force averages about the body weight. A
/// difference beyond [`CheckLimits::mass_tolerance`] is a warning.
pub fn check_subject_mass(
    subject_mass_kg: f64,
    g_m_s2: f64,
    trials: &[(String, Vec<f64>)],
    limits: &CheckLimits,
) -> Vec<Finding> {
    let mut out = Vec::new();
    for (origin, f) in trials {
        let peak = f.iter().copied().filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
        if peak.is_nan() || peak <= 0.0 {
            out.push(finding(
                Severity::Warning,
                origin,
                "no upward vertical ground force: cannot compare with the subject mass".into(),
            ));
            continue;
        }
        let mut loaded: Vec<f64> = f.iter().copied().filter(|v| v.is_finite() && *v >= 0.2 * peak).collect();
        loaded.sort_by(|a, b| a.total_cmp(b));
        let median = loaded[loaded.len() / 2];
        let implied = median / g_m_s2;
        let rel = (subject_mass_kg - implied) / implied;
        let msg = format!(
            "subject mass {subject_mass_kg:.1} kg vs {implied:.1} kg implied by the ground reactions (median vertical force {median:.0} N of the loaded frames): {:+.0} %",
            rel * 100.0
        );
        out.push(finding(
            if rel.abs() > limits.mass_tolerance { Severity::Warning } else { Severity::Info },
            origin,
            msg,
        ));
    }
    out
}

/// Static-pose marker errors (module docs); also a static pose that did not
/// converge.
pub fn check_marker_placer(placed: &PlacedMarkers, limits: &CheckLimits) -> Vec<Finding> {
    let mut out = Vec::new();
    let r = &placed.report;
    let worst = placed.marker_errors_m.iter().max_by(|a, b| a.1.total_cmp(&b.1));
    let summary = format!(
        "static pose marker error RMS {:.1} mm, largest {:.1} mm ({})",
        r.rms_error_m * 1e3,
        r.max_error_m * 1e3,
        worst.map_or("-", |w| w.0.as_str())
    );
    if r.rms_error_m > limits.marker_rms_m || r.max_error_m > limits.marker_max_m {
        let mut big: Vec<&(String, f64)> =
            placed.marker_errors_m.iter().filter(|(_, e)| *e > limits.marker_max_m).collect();
        big.sort_by(|a, b| b.1.total_cmp(&a.1));
        let list: Vec<String> = big.iter().map(|(n, e)| format!("{n} {:.1} mm", e * 1e3)).collect();
        out.push(finding(
            Severity::Warning,
            "",
            format!(
                "{summary}, above {:.0} mm RMS / {:.0} mm; markers beyond {:.0} mm: {} (the generic marker set sits far from these markers: check them)",
                limits.marker_rms_m * 1e3,
                limits.marker_max_m * 1e3,
                limits.marker_max_m * 1e3,
                if list.is_empty() { "none".to_string() } else { list.join(", ") }
            ),
        ));
    } else {
        out.push(finding(Severity::Info, "", summary));
    }
    if !r.converged {
        out.push(finding(
            Severity::Warning,
            "",
            format!("the static pose did not converge ({} iterations)", r.iterations),
        ));
    }
    out
}
