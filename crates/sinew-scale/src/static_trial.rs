//! Marker data of a static trial in memory, and the two ways OpenSim 4.6
//! picks and averages its frames.
//!
//! * [`find_frame_range`] is `MarkerData::findFrameRange`, used by the
//!   ModelScaler's measurements and by the MarkerPlacer's marker moving: the
//!   first frame is the **last** frame at or before `t0`, the last frame the
//!   first frame from there at or after `t1`.
//! * [`average_rows`] is `TimeSeriesTable::averageRow`, used for the
//!   MarkerPlacer's IK targets: the mean of the rows with `t0 ≤ t ≤ t1`; a
//!   gap (NaN) in any of those rows makes that marker's mean NaN (the marker
//!   then drops out of the IK).
//! * [`average_frames`] is `MarkerData::averageFrames`: the mean over the
//!   frames of [`find_frame_range`] of the non-NaN values of each marker
//!   (NaN only if the marker has no data at all), with each marker's largest
//!   extent (max − min over the frames, per axis) for `max_marker_movement`.
//!
//! For a trial without gaps and with a frame at each end of the range, the
//! three agree.

use nalgebra::Vector3;

use crate::ScaleError;

/// Marker positions over time: SI (m, s), NaN for gaps.
#[derive(Debug, Clone, Copy)]
pub struct MarkerFrames<'a> {
    /// Marker names, column order.
    pub names: &'a [String],
    /// Time of each frame, s (increasing).
    pub times_s: &'a [f64],
    /// `[frame][marker]`, m.
    pub positions_m: &'a [Vec<Vector3<f64>>],
}

impl<'a> MarkerFrames<'a> {
    /// Check the shapes; an error names what is inconsistent.
    pub fn new(
        names: &'a [String],
        times_s: &'a [f64],
        positions_m: &'a [Vec<Vector3<f64>>],
    ) -> Result<Self, ScaleError> {
        if times_s.len() != positions_m.len() {
            return Err(ScaleError::BadTrial(format!("{} times for {} frames", times_s.len(), positions_m.len())));
        }
        if times_s.is_empty() {
            return Err(ScaleError::BadTrial("no frames".into()));
        }
        if let Some((f, row)) = positions_m.iter().enumerate().find(|(_, r)| r.len() != names.len()) {
            return Err(ScaleError::BadTrial(format!(
                "frame {f} has {} markers, the trial names {}",
                row.len(),
                names.len()
            )));
        }
        if let Some(w) = times_s.windows(2).position(|w| w[1].is_nan() || w[0].is_nan() || w[1] <= w[0]) {
            return Err(ScaleError::BadTrial(format!(
                "times are not increasing at frame {} ({} s after {} s)",
                w + 1,
                times_s[w + 1],
                times_s[w]
            )));
        }
        Ok(Self { names, times_s, positions_m })
    }

    pub fn marker_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    pub fn first_time_s(&self) -> f64 {
        self.times_s[0]
    }

    pub fn last_time_s(&self) -> f64 {
        self.times_s[self.times_s.len() - 1]
    }
}

/// OpenSim's `MarkerData::findFrameRange(t0, t1)` (module docs), with the
/// cases where OpenSim silently falls back to the first or last frame turned
/// into errors: `t0 > t1`, a NaN end, or a range that does not overlap the
/// data's times at all. `what` and `origin` name the range in the error.
pub fn find_frame_range(
    data: &MarkerFrames,
    t0: f64,
    t1: f64,
    what: &str,
    origin: &str,
) -> Result<(usize, usize), ScaleError> {
    let (first, last) = (data.first_time_s(), data.last_time_s());
    let empty = || ScaleError::EmptyTimeRange { origin: origin.into(), what: what.into(), t0, t1, first, last };
    if t0.is_nan() || t1.is_nan() || t0 > t1 || t1 < first || t0 > last {
        return Err(empty());
    }
    let n = data.times_s.len();
    let start = (0..n).rev().find(|&i| data.times_s[i] <= t0).unwrap_or(0);
    let end = (start..n).find(|&i| data.times_s[i] >= t1).unwrap_or(n - 1);
    Ok((start, end))
}

/// OpenSim's `TimeSeriesTable::averageRow(t0, t1)` (module docs). Errors if
/// no row has `t0 ≤ t ≤ t1` or if `t1 ≤ t0` (OpenSim throws
/// `InvalidTimeRange` then).
pub fn average_rows(
    data: &MarkerFrames,
    t0: f64,
    t1: f64,
    what: &str,
    origin: &str,
) -> Result<Vec<Vector3<f64>>, ScaleError> {
    let (first, last) = (data.first_time_s(), data.last_time_s());
    let empty = || ScaleError::EmptyTimeRange { origin: origin.into(), what: what.into(), t0, t1, first, last };
    if t0.is_nan() || t1.is_nan() || t1 <= t0 {
        return Err(empty());
    }
    let mut sum = vec![Vector3::zeros(); data.names.len()];
    let mut n = 0usize;
    for (t, row) in data.times_s.iter().zip(data.positions_m) {
        if *t >= t0 && *t <= t1 {
            for (s, p) in sum.iter_mut().zip(row) {
                *s += p;
            }
            n += 1;
        }
    }
    if n == 0 {
        return Err(empty());
    }
    Ok(sum.into_iter().map(|s| s / n as f64).collect())
}

/// The mean of each marker over frames `first..=last`, skipping gaps, and
/// its largest per-axis extent over those frames (m); NaN when the marker
/// has no data there. OpenSim's `MarkerData::averageFrames`.
pub fn average_frames(data: &MarkerFrames, (first, last): (usize, usize)) -> Vec<(Vector3<f64>, f64)> {
    (0..data.names.len())
        .map(|m| {
            let mut sum = Vector3::zeros();
            let mut lo = Vector3::repeat(f64::INFINITY);
            let mut hi = Vector3::repeat(f64::NEG_INFINITY);
            let mut n = 0usize;
            for row in &data.positions_m[first..=last] {
                let p = row[m];
                if p.iter().any(|v| v.is_nan()) {
                    continue;
                }
                sum += p;
                lo = lo.inf(&p);
                hi = hi.sup(&p);
                n += 1;
            }
            if n == 0 { (Vector3::repeat(f64::NAN), f64::NAN) } else { (sum / n as f64, (hi - lo).max()) }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial() -> (Vec<String>, Vec<f64>, Vec<Vec<Vector3<f64>>>) {
        // 60 Hz stamps rounded to ms, as the gait2392 static trial.
        let times = vec![0.0, 0.017, 0.033, 0.05, 0.067];
        let rows = times.iter().map(|&t| vec![Vector3::new(t, 0.0, 0.0), Vector3::new(1.0, t, 0.0)]).collect();
        (vec!["A".into(), "B".into()], times, rows)
    }

    #[test]
    fn frame_range_like_marker_data() {
        let (n, t, p) = trial();
        let d = MarkerFrames::new(&n, &t, &p).unwrap();
        // Last frame at or before t0, first from there at or after t1.
        assert_eq!(find_frame_range(&d, 0.02, 0.04, "x", "").unwrap(), (1, 3));
        assert_eq!(find_frame_range(&d, 0.017, 0.05, "x", "").unwrap(), (1, 3));
        assert_eq!(find_frame_range(&d, -1.0, 9.0, "x", "").unwrap(), (0, 4));
        assert!(find_frame_range(&d, 0.05, 0.02, "x", "").is_err());
        assert!(find_frame_range(&d, 1.0, 2.0, "x", "").is_err());
        assert!(find_frame_range(&d, -2.0, -1.0, "x", "").is_err());
    }

    #[test]
    fn averages() {
        let (n, t, mut p) = trial();
        p[2][0].x = f64::NAN;
        let d = MarkerFrames::new(&n, &t, &p).unwrap();
        // Rows with 0.017 <= t <= 0.05: frames 1, 2, 3; the gap poisons A.
        let r = average_rows(&d, 0.017, 0.05, "x", "").unwrap();
        assert!(r[0].x.is_nan());
        assert!((r[1].y - (0.017 + 0.033 + 0.05) / 3.0).abs() < 1e-15);
        assert!(average_rows(&d, 0.05, 0.05, "x", "").is_err());
        // Frames 1..=3 skipping the gap: A's mean of frames 1 and 3.
        let f = average_frames(&d, (1, 3));
        assert!((f[0].0.x - (0.017 + 0.05) / 2.0).abs() < 1e-15);
        assert!((f[0].1 - 0.033).abs() < 1e-15);
        assert!(MarkerFrames::new(&n, &t[..3], &p).is_err());
    }
}
