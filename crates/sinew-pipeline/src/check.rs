//! Pre-flight checks: problems in a trial's files that would otherwise give
//! silently wrong numbers, found before any solver runs.
//!
//! Each [`Finding`] is a plain sentence naming the file and what to do.
//! The checks:
//! * marker **units**: inter-marker distances in the first complete frame vs
//!   the same distances on the model in its default pose (a ratio near 1000
//!   or 0.001 means mm/m are swapped);
//! * marker **names**: file markers the model lacks (with the closest model
//!   name by edit distance) and model markers the file lacks;
//! * marker **gaps** (NaN runs) per marker, longest run first;
//! * **degrees vs radians** in coordinate files: rotational values beyond
//!   2π in a file that says radians, or a file that says degrees whose
//!   rotational columns all stay within ±π/2 while moving little;
//! * **time ranges**: overlap of markers, GRF and coordinates;
//! * **filter cutoff** vs the Nyquist frequency of the data;
//! * **GRF vs body weight**: mean total vertical ground force over the
//!   trial against the model's weight.
//! * **lab vertical** of C3D data vs the model's (a Z-up lab not rotated
//!   into OpenSim's Y-up frame), from the plates' force or the markers.

use std::fmt;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use sinew_io::storage::StorageTable;
use sinew_io::trc::MarkerTable;
use sinew_model::{Model, MotionType, Workspace};

pub use sinew_model::names::{Severity, closest, edit_distance};

/// One problem found in a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    pub severity: Severity,
    pub file: PathBuf,
    pub message: String,
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}: {}", self.severity.label(), self.file.display(), self.message)
    }
}

fn finding(severity: Severity, file: &Path, message: String) -> Finding {
    Finding { severity, file: file.to_path_buf(), message }
}

/// Marker names, units and gaps of a TRC file against a model.
pub fn check_markers(model: &Model, trc: &MarkerTable, file: &Path) -> Vec<Finding> {
    let mut out = Vec::new();
    for w in &trc.warnings {
        out.push(finding(Severity::Info, file, w.clone()));
    }
    let model_names: Vec<&str> = model.markers().iter().map(|m| m.name.as_str()).collect();
    let mut matched = Vec::new();
    let mut unknown = Vec::new();
    for (k, name) in trc.marker_names.iter().enumerate() {
        match model.marker_index(name) {
            Some(i) => matched.push((k, i)),
            None => {
                // A near miss (a typo or a case difference) is worth a warning;
                // extra markers the model simply lacks are common and only noted.
                let close = model_names
                    .iter()
                    .copied()
                    .filter(|c| trc.marker_index(c).is_none())
                    .map(|c| (edit_distance(name, c), c))
                    .filter(|(d, _)| *d <= 2.min(name.chars().count() / 3).max(usize::from(name.len() > 2)))
                    .min_by_key(|(d, _)| *d);
                match close {
                    Some((_, c)) => out.push(finding(
                        Severity::Warning,
                        file,
                        format!("marker '{name}' is not in model '{}'; did you mean '{c}'? Rename it in the file or the model, or it is ignored", model.name()),
                    )),
                    None => unknown.push(name.as_str()),
                }
            }
        }
    }
    if !unknown.is_empty() {
        out.push(finding(Severity::Info, file, format!("{} markers are not on the model and are ignored: {}", unknown.len(), unknown.join(", "))));
    }
    let missing: Vec<&str> = model_names.iter().copied().filter(|n| trc.marker_index(n).is_none()).collect();
    if !missing.is_empty() {
        out.push(finding(Severity::Info, file, format!("{} model markers are not in the file and will not be tracked: {}", missing.len(), missing.join(", "))));
    }
    if matched.len() < 3 && !model.markers().is_empty() {
        out.push(finding(
            Severity::Error,
            file,
            format!("only {} of the file's markers are on the model; IK needs at least 3 (check the names)", matched.len()),
        ));
    }
    // Units: compare inter-marker distances with the model's.
    if let Some(ratio) = unit_ratio(model, trc, &matched) {
        let declared = trc.header.units.as_str();
        if ratio > 100.0 {
            out.push(finding(
                Severity::Error,
                file,
                format!("marker distances are {ratio:.0}× the model's: the values look like millimetres but the header says Units={declared}; set Units to mm"),
            ));
        } else if ratio < 0.01 {
            out.push(finding(
                Severity::Error,
                file,
                format!("marker distances are {ratio:.4}× the model's: the values look like metres but the header says Units={declared}; set Units to m"),
            ));
        } else if !(0.5..=2.0).contains(&ratio) {
            out.push(finding(Severity::Warning, file, format!("marker distances are {ratio:.2}× the model's: is the model scaled to this subject?")));
        }
    }
    // Gaps.
    let mut gaps: Vec<(usize, usize, String)> = Vec::new();
    for (k, name) in trc.marker_names.iter().enumerate() {
        let (mut total, mut run, mut longest) = (0usize, 0usize, 0usize);
        for f in &trc.positions_m {
            if f.get(k).is_none_or(|p| !p.iter().all(|v| v.is_finite())) {
                total += 1;
                run += 1;
                longest = longest.max(run);
            } else {
                run = 0;
            }
        }
        if total > 0 {
            gaps.push((longest, total, name.clone()));
        }
    }
    gaps.sort_by(|a, b| b.cmp(a));
    for (longest, total, name) in gaps {
        out.push(finding(
            Severity::Info,
            file,
            format!("marker '{name}' is missing in {total} frames (longest gap {longest} frames); IK drops it in those frames, or fill gaps up to N frames with --fill-gaps N"),
        ));
    }
    out
}

/// Median ratio of file to model inter-marker distances over the first frame
/// in which the matched markers are all present.
fn unit_ratio(model: &Model, trc: &MarkerTable, matched: &[(usize, usize)]) -> Option<f64> {
    if matched.len() < 2 {
        return None;
    }
    let frame = trc.positions_m.iter().find(|f| matched.iter().all(|(k, _)| f.get(*k).is_some_and(|p| p.iter().all(|v| v.is_finite()))))?;
    let mut ws = Workspace::new(model);
    ws.forward_kinematics(model, &model.default_q()).ok()?;
    let model_pos: Vec<Vector3<f64>> = matched.iter().map(|(_, i)| ws.point_in_ground(model.markers()[*i].body, &model.markers()[*i].location_m)).collect();
    let mut ratios = Vec::new();
    for a in 0..matched.len() {
        for b in a + 1..matched.len() {
            let dm = (model_pos[a] - model_pos[b]).norm();
            let df = (frame[matched[a].0] - frame[matched[b].0]).norm();
            if dm > 0.05 {
                ratios.push(df / dm);
            }
        }
    }
    if ratios.is_empty() {
        return None;
    }
    ratios.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    Some(ratios[ratios.len() / 2])
}

/// Degrees vs radians in a coordinates file.
pub fn check_coordinate_units(model: &Model, table: &StorageTable, file: &Path) -> Vec<Finding> {
    let mut out = Vec::new();
    let degrees = table.assumed_in_degrees();
    let mut rot_cols = Vec::new();
    for (j, l) in table.labels.iter().enumerate() {
        if let Some(i) = model.coordinate_index(sinew_io::motion::coordinate_label(l))
            && model.coordinates()[i].motion_type == MotionType::Rotational
        {
            rot_cols.push(j);
        }
    }
    if rot_cols.is_empty() {
        return out;
    }
    // One pass over the rows: the largest finite |value| and each column's
    // finite range.
    let mut max_abs = 0.0f64;
    let mut range = vec![(f64::INFINITY, f64::NEG_INFINITY); rot_cols.len()];
    for row in &table.data {
        for (&j, (lo, hi)) in rot_cols.iter().zip(range.iter_mut()) {
            let v = row[j];
            if v.is_finite() {
                max_abs = max_abs.max(v.abs());
                *lo = lo.min(v);
                *hi = hi.max(v);
            }
        }
    }
    let max_range = range.iter().map(|(lo, hi)| hi - lo).fold(0.0f64, f64::max);
    if !degrees && max_abs > 2.0 * std::f64::consts::PI {
        out.push(finding(
            Severity::Error,
            file,
            format!("the header says radians (inDegrees=no) but rotational values reach {max_abs:.1}; they look like degrees: set inDegrees=yes"),
        ));
    } else if degrees && table.n_rows() > 10 && max_abs < std::f64::consts::FRAC_PI_2 && max_range < 1.0 {
        out.push(finding(
            Severity::Warning,
            file,
            format!("the header says degrees but no rotational value exceeds {max_abs:.2} and none moves more than {max_range:.2}; if these are radians set inDegrees=no"),
        ));
    }
    out
}

/// Overlap of the time ranges of several files. `ranges`: (file, t0, t1), s.
pub fn check_time_overlap(ranges: &[(PathBuf, f64, f64)], requested: Option<[f64; 2]>) -> Vec<Finding> {
    let mut out = Vec::new();
    if ranges.is_empty() {
        return out;
    }
    let lo = ranges.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
    let hi = ranges.iter().map(|r| r.2).fold(f64::INFINITY, f64::min);
    let list = ranges.iter().map(|(f, a, b)| format!("{} [{a:.3}, {b:.3}] s", f.display())).collect::<Vec<_>>().join(", ");
    if lo >= hi {
        out.push(finding(Severity::Error, &ranges[0].0, format!("the files do not overlap in time: {list}")));
        return out;
    }
    if let Some([t0, t1]) = requested
        && (t0 < lo - 1e-9 || t1 > hi + 1e-9)
    {
        out.push(finding(
            Severity::Error,
            &ranges[0].0,
            format!("the requested time range [{t0:.3}, {t1:.3}] s is not covered by all files (common range [{lo:.3}, {hi:.3}] s): {list}"),
        ));
    }
    out
}

/// A low-pass cutoff against the data's Nyquist frequency.
pub fn check_filter(cutoff_hz: f64, rate_hz: f64, file: &Path) -> Vec<Finding> {
    let nyq = rate_hz / 2.0;
    if cutoff_hz <= 0.0 {
        return vec![];
    }
    if cutoff_hz >= nyq {
        vec![finding(
            Severity::Error,
            file,
            format!(
                "the low-pass cutoff {cutoff_hz} Hz is at or above the Nyquist frequency {nyq} Hz of the {rate_hz} Hz data; choose a cutoff below {nyq} Hz"
            ),
        )]
    } else if cutoff_hz > 0.5 * nyq {
        vec![finding(
            Severity::Warning,
            file,
            format!("the low-pass cutoff {cutoff_hz} Hz is close to the Nyquist frequency {nyq} Hz; the filter will barely smooth"),
        )]
    } else {
        vec![]
    }
}

/// Ground reactions against body weight. The vertical axis is the one
/// gravity points along; force columns are those whose label ends in
/// `force_v<axis>` (OpenSim's `ground_force_vy`, `1_ground_force_vy`, …).
///
/// * The peak total vertical ground force beyond 10× body weight or below
///   0.2× (with ground-force columns, i.e. labels containing `ground`) is an
///   error: forces in the wrong unit (×10, ×0.1, N vs kN) or the wrong
///   model, and ID on them is meaningless (walking peaks near 1.2×, running
///   3×, landing from a jump 5×).
/// * A mean over the trial outside 0.5–2× is a warning (plates missed part
///   of the trial, or the model mass is off).
pub fn check_grf_weight(model: &Model, grf: &StorageTable, file: &Path) -> Vec<Finding> {
    let g = model.gravity();
    let axis = (0..3).max_by(|a, b| g[*a].abs().partial_cmp(&g[*b].abs()).unwrap_or(std::cmp::Ordering::Equal)).unwrap_or(1);
    let suffix = format!("force_v{}", ["x", "y", "z"][axis]);
    let cols: Vec<usize> = grf.labels.iter().enumerate().filter(|(_, l)| l.ends_with(&suffix)).map(|(j, _)| j).collect();
    let weight = model.total_mass_kg() * g.norm();
    if cols.is_empty() {
        return vec![finding(Severity::Info, file, format!("no columns ending in '{suffix}': cannot compare ground forces with body weight"))];
    }
    if weight <= 0.0 || grf.n_rows() == 0 {
        return vec![];
    }
    let totals: Vec<f64> = grf.data.iter().map(|r| cols.iter().map(|&j| r[j]).filter(|v| v.is_finite()).sum::<f64>()).collect();
    let mean: f64 = totals.iter().sum::<f64>() / grf.n_rows() as f64;
    let peak = totals.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let ground = cols.iter().all(|&j| grf.labels[j].contains("ground"));
    let ratio = mean.abs() / weight;
    let peak_ratio = peak / weight;
    if ground && !(0.2..=10.0).contains(&peak_ratio) {
        let hint = if peak_ratio > 10.0 {
            "too large: forces in the wrong unit (×10, N·10, or kN read as N?) or a model far too light"
        } else {
            "too small: forces in the wrong unit (×0.1, kN?), plates not loaded, or a model far too heavy"
        };
        return vec![finding(
            Severity::Error,
            file,
            format!(
                "peak total vertical ground force {peak:.0} N is {peak_ratio:.2}× the model's weight {weight:.0} N (mean {mean:.0} N, {ratio:.2}×): {hint}; ID on these forces would be meaningless"
            ),
        )];
    }
    if !(0.5..=2.0).contains(&ratio) {
        vec![finding(
            Severity::Warning,
            file,
            format!(
                "mean total vertical ground force {mean:.0} N is {ratio:.2}× the model's weight {weight:.0} N (peak {peak_ratio:.2}×): check force units (N vs kN), plate assignment, or the model mass"
            ),
        )]
    } else {
        vec![]
    }
}

/// Centre-of-pressure columns (`…force_p{x,y,z}`, or the point identifiers
/// of an ExternalLoads file) in millimetres: values beyond 20 m cannot be a
/// point on a lab's floor. Only rows where the point's force is applied
/// count: an unloaded plate's centre of pressure is undefined, and exported
/// files carry whatever the software left there (opensim-models' Rajagopal
/// walking trial has −502.7 in rows of zero force). The force of a point
/// column `<prefix>p<axis>` is `<prefix>v{x,y,z}` (OpenSim's naming); where
/// those columns do not exist, every row counts.
pub fn check_cop_units(grf: &StorageTable, point_prefixes: &[String], file: &Path) -> Vec<Finding> {
    const MAX_M: f64 = 20.0;
    /// Below this force magnitude a centre of pressure is not checked.
    const LOADED_N: f64 = 10.0;
    let is_point = |l: &str| {
        if point_prefixes.is_empty() {
            ["force_px", "force_py", "force_pz"].iter().any(|s| l.ends_with(s))
        } else {
            point_prefixes.iter().any(|p| !p.is_empty() && l.starts_with(p.as_str()))
        }
    };
    let cols: Vec<usize> = grf.labels.iter().enumerate().filter(|(_, l)| is_point(l)).map(|(j, _)| j).collect();
    let force_cols = |j: usize| -> Option<[usize; 3]> {
        let l = &grf.labels[j];
        let stem = l.get(..l.len().checked_sub(2)?)?;
        let mut out = [0; 3];
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            out[k] = grf.labels.iter().position(|c| c.len() == l.len() && c.starts_with(stem) && c.ends_with(&format!("v{axis}")))?;
        }
        Some(out)
    };
    let mut max = 0.0f64;
    for &j in &cols {
        let f = force_cols(j);
        for r in &grf.data {
            let loaded = f.is_none_or(|[a, b, c]| (r[a] * r[a] + r[b] * r[b] + r[c] * r[c]).sqrt() > LOADED_N);
            if loaded && r[j].is_finite() {
                max = max.max(r[j].abs());
            }
        }
    }
    if max > MAX_M {
        let names: Vec<&str> = cols.iter().map(|&j| grf.labels[j].as_str()).collect();
        vec![finding(
            Severity::Error,
            file,
            format!(
                "centre-of-pressure columns ({}) reach {max:.1}: beyond {MAX_M} m, so they look like millimetres; OpenSim expects metres (divide by 1000)",
                names.join(", ")
            ),
        )]
    } else {
        vec![]
    }
}

/// The ground reactions must cover the analysed time: the requested range
/// (within the motion), or the whole motion. `motion`: (file, t0, t1).
/// Outside its data a ground reaction is extrapolated, and ID there is
/// meaningless. One GRF sample period of slack.
pub fn check_grf_covers(grf_file: &Path, grf: &StorageTable, motion: (&Path, f64, f64), requested: Option<[f64; 2]>) -> Vec<Finding> {
    let (Some(&g0), Some(&g1)) = (grf.time_s.first(), grf.time_s.last()) else { return vec![] };
    let (mfile, m0, m1) = motion;
    let (a, b) = match requested {
        Some([t0, t1]) => (t0.max(m0), t1.min(m1)),
        None => (m0, m1),
    };
    let dt = if grf.time_s.len() > 1 { (g1 - g0) / (grf.time_s.len() - 1) as f64 } else { 0.0 };
    let tol = dt + 1e-9;
    if a < g0 - tol || b > g1 + tol {
        let mut parts = Vec::new();
        if a < g0 - tol {
            parts.push(format!("[{a:.3}, {:.3}] s", g0.min(b)));
        }
        if b > g1 + tol {
            parts.push(format!("[{:.3}, {b:.3}] s", g1.max(a)));
        }
        vec![finding(
            Severity::Error,
            grf_file,
            format!(
                "the ground reactions cover [{g0:.3}, {g1:.3}] s but the motion ({}) is analysed over [{a:.3}, {b:.3}] s: {} without ground reaction data (ID would use extrapolated forces); check the time columns or set time = [t0, t1] inside the GRF range",
                mfile.display(),
                parts.join(" and ")
            ),
        )]
    } else {
        vec![]
    }
}

/// Where the data's vertical is, against the model's: the summed ground
/// force of the plates (when there are any) or, without plates, the axis
/// along which the markers spread most in a frame (a standing or walking
/// body is taller than it is wide or long). A C3D lab is usually Z-up and
/// OpenSim's models Y-up; data left in the lab frame give meaningless
/// inverse dynamics. With plates, a vertical along another axis than the
/// model's (or pointing down) is an error; from the markers alone, a
/// warning. The message gives the `lab_to_opensim` that fixes it (on top of
/// `rotation`, the one already applied).
pub fn check_lab_vertical(model: &Model, markers: &MarkerTable, grf: Option<&StorageTable>, file: &Path, rotation: Option<&str>) -> Vec<Finding> {
    const AXES: [&str; 3] = ["X", "Y", "Z"];
    let g = model.gravity();
    let k = (0..3).max_by(|a, b| g[*a].abs().partial_cmp(&g[*b].abs()).unwrap_or(std::cmp::Ordering::Equal)).unwrap_or(1);
    if g[k] == 0.0 {
        return vec![];
    }
    let up = -g[k].signum();
    let (what, severity, d, sign, evidence) = if let Some(t) = grf.filter(|t| t.n_rows() > 0) {
        let mut sum = Vector3::zeros();
        for (j, l) in t.labels.iter().enumerate() {
            if let Some(stem) = l.strip_suffix("force_vx")
                && let (Some(y), Some(z)) = (
                    t.labels.iter().position(|c| c.strip_suffix("force_vy") == Some(stem)),
                    t.labels.iter().position(|c| c.strip_suffix("force_vz") == Some(stem)),
                )
            {
                for r in &t.data {
                    let f = Vector3::new(r[j], r[y], r[z]);
                    if f.iter().all(|v| v.is_finite()) {
                        sum += f;
                    }
                }
            }
        }
        let mean = sum / t.n_rows() as f64;
        let d = mean.iamax();
        if mean[d].abs() < 1.0 {
            return vec![];
        }
        let others: Vec<String> = (0..3).filter(|&a| a != d).map(|a| format!("{:.0} N along {}", mean[a], AXES[a])).collect();
        ("the force plates' ground reaction", Severity::Error, d, mean[d].signum(), format!("mean {:.0} N along {}, {}", mean[d], AXES[d], others.join(", ")))
    } else {
        let mut spread: [Vec<f64>; 3] = Default::default();
        for f in &markers.positions_m {
            let pts: Vec<&Vector3<f64>> = f.iter().filter(|p| p.iter().all(|v| v.is_finite())).collect();
            if pts.len() < 3 {
                continue;
            }
            for (a, s) in spread.iter_mut().enumerate() {
                let (lo, hi) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[a]), hi.max(p[a])));
                s.push(hi - lo);
            }
        }
        if spread[0].is_empty() {
            return vec![];
        }
        let med: Vec<f64> = spread
            .iter_mut()
            .map(|s| {
                s.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
                s[s.len() / 2]
            })
            .collect();
        let d = (0..3).max_by(|a, b| med[*a].partial_cmp(&med[*b]).unwrap_or(std::cmp::Ordering::Equal)).unwrap_or(k);
        // Only a clear difference counts (a long stride can be nearly as long
        // as the body is tall).
        if d == k || med[d] < 1.2 * med[k] {
            return vec![];
        }
        let ext = (0..3).map(|a| format!("{:.2} m along {}", med[a], AXES[a])).collect::<Vec<_>>().join(", ");
        ("the markers' largest spread in a frame", Severity::Warning, d, up, format!("median extent {ext}"))
    };
    if d == k && sign == up {
        return vec![];
    }
    // The elementary rotation taking the data's up (sign·e_d) to the model's.
    let target = Vector3::ith(k, up);
    let from = Vector3::ith(d, sign);
    let fix = ["x:-90", "x:90", "y:-90", "y:90", "z:-90", "z:90", "x:180", "z:180", "y:180"]
        .into_iter()
        .find(|r| sinew_io::frame::Rotation::parse(r, "").is_ok_and(|m| (m.matrix * from - target).norm() < 1e-12));
    let fix = match (fix, rotation.filter(|r| !r.trim().is_empty())) {
        (Some(f), Some(r)) => format!("lab_to_opensim = \"{r},{f}\""),
        (Some(f), None) => format!("lab_to_opensim = \"{f}\""),
        (None, _) => "a lab_to_opensim rotation".to_string(),
    };
    let sgn = |s: f64| if s > 0.0 { "+" } else { "-" };
    let now = match rotation.filter(|r| !r.trim().is_empty()) {
        Some(r) => format!("after lab_to_opensim = \"{r}\" "),
        None => "with no lab_to_opensim (the lab frame as recorded) ".to_string(),
    };
    let looks = if d == 2 && sign > 0.0 { "the data look Z-up" } else { "the data's vertical is not the model's" };
    vec![finding(
        severity,
        file,
        format!(
            "{now}{what} points along {}{} ({evidence}) but model '{}' has its vertical along {}{} (gravity {:?}): {looks}; set {fix} on the trial or in [defaults] (the rotation of `sinew c3d convert --rotate`)",
            sgn(sign),
            AXES[d],
            model.name(),
            sgn(up),
            AXES[k],
            [g.x, g.y, g.z]
        ),
    )]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_vs_nyquist() {
        let f = Path::new("t.mot");
        assert_eq!(check_filter(6.0, 60.0, f), vec![]);
        assert_eq!(check_filter(30.0, 60.0, f)[0].severity, Severity::Error);
        assert_eq!(check_filter(20.0, 60.0, f)[0].severity, Severity::Warning);
    }

    #[test]
    fn time_overlap() {
        let r = vec![(PathBuf::from("a.trc"), 0.0, 2.0), (PathBuf::from("b.mot"), 1.0, 3.0)];
        assert!(check_time_overlap(&r, Some([1.2, 1.8])).is_empty());
        assert_eq!(check_time_overlap(&r, Some([0.5, 1.8]))[0].severity, Severity::Error);
        let r = vec![(PathBuf::from("a.trc"), 0.0, 1.0), (PathBuf::from("b.mot"), 2.0, 3.0)];
        assert!(check_time_overlap(&r, None)[0].message.contains("do not overlap"));
    }
}
