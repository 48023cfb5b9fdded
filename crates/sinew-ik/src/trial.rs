//! A whole trial: select the frames of a time range and solve them in
//! order, each warm-started from the previous one; a long trial in
//! segments that run in parallel.
//!
//! # Segments
//!
//! A trial of `n` frames is cut into `S` segments of equal length, `S` the
//! largest power of two (at most [`MAX_SEGMENTS`]) that leaves every segment
//! at least [`TrialOptions::min_segment_frames`] frames. `S` depends on the
//! frames only, never on the threads: the numbers are the same on one
//! thread or eight. Each segment starts from a cold start (as the first
//! frame of a trial does) and goes on warm-started. Where a segment
//! begins, the segment before it also solves that frame warm-started from
//! its own last frames — the answer a run in one piece gives — and the
//! two must agree: both converged, neither flagged, and every coordinate
//! within `10 × accuracy` (rad or m). A cold start that found another
//! minimum, or a seam on a frame without data, fails that check, and the
//! segment is solved again continuing from the one before, exactly as in
//! one piece. Where the check passes, the two answers differ by the
//! convergence tolerance's remainder (on the gait10dof18musc walk 8e-7
//! rad at the seam and about 1e-8 further on, where each run's secant
//! estimate, learnt over its own frames, leaves its own remainder), far
//! below the differences to OpenSim's own answers.

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::Vector3;
use sinew_model::Model;

use crate::{FrameReport, IkError, IkProblem, IkSolver};

/// Most segments a trial is cut into.
pub const MAX_SEGMENTS: usize = 8;

/// A seam's two answers agree when every coordinate is within this many
/// times the accuracy.
const SEAM_TOLERANCE_FACTOR: f64 = 10.0;

/// How a trial is solved. The numbers depend on `min_segment_frames` only,
/// not on `threads`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialOptions {
    /// Also record the model marker positions of every frame.
    pub record_marker_locations: bool,
    /// Worker threads over the segments (None: one per available core; 1:
    /// this thread only).
    pub threads: Option<usize>,
    /// Fewest frames in a segment: a trial shorter than twice this is
    /// solved in one piece (`usize::MAX`: always in one piece).
    pub min_segment_frames: usize,
}

impl Default for TrialOptions {
    fn default() -> Self {
        Self { record_marker_locations: false, threads: None, min_segment_frames: 64 }
    }
}

/// The result of a trial: one row per solved frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    /// Time of each frame, s: the marker data's time column as written.
    pub times_s: Vec<f64>,
    /// Index of each frame in the marker data.
    pub frames: Vec<usize>,
    /// Full coordinate vector of each frame (model order, rad and m).
    pub q: Vec<Vec<f64>>,
    pub reports: Vec<FrameReport>,
    /// Model marker positions in ground (m), `problem.markers` order; empty
    /// unless requested.
    pub marker_locations_m: Vec<Vec<Vector3<f64>>>,
    /// Rows where a segment kept from its own cold start begins (see the
    /// module docs); empty for a trial solved in one piece.
    pub segment_starts: Vec<usize>,
}

impl TrialResult {
    /// Reports of the flagged frames (not converged, too few markers, no data).
    pub fn flagged(&self) -> impl Iterator<Item = &FrameReport> {
        self.reports.iter().filter(|r| r.flagged())
    }
}

/// The first and last frame (inclusive) that OpenSim 4.6's
/// `InverseKinematicsTool` solves for the requested range `[t0, t1]` s: the
/// range is first clipped to the data's time span, then each end snaps to
/// the nearest frame (a tie goes to the later frame, as
/// `TimeSeriesTable::getNearestRowIndexForTime`). Infinite ends mean "from
/// the first" / "to the last" frame.
pub fn frame_range(times_s: &[f64], t0: f64, t1: f64) -> Result<(usize, usize), IkError> {
    let (Some(&first), Some(&last)) = (times_s.first(), times_s.last()) else {
        return Err(IkError::BadMarkerData("no frames".into()));
    };
    let start = if first > t0 { first } else { t0 };
    let end = if last < t1 { last } else { t1 };
    if end.is_nan() || start.is_nan() || end < start {
        return Err(IkError::EmptyTimeRange { t0, t1, first, last });
    }
    Ok((nearest(times_s, start), nearest(times_s, end)))
}

fn nearest(times: &[f64], t: f64) -> usize {
    let i = times.partition_point(|&x| x < t);
    if i == times.len() {
        return times.len() - 1;
    }
    if i == 0 {
        return 0;
    }
    if times[i] - t <= t - times[i - 1] { i } else { i - 1 }
}

/// Solve frames `first..=last` of marker data (`times_s[f]`, `rows[f]` in
/// marker-data column order, metres, NaN gaps) on this thread (see
/// [`solve_trial_with`]). Non-converged or under-determined frames are
/// flagged in their reports; the trial goes on.
pub fn solve_trial(
    model: &Model,
    problem: &IkProblem,
    times_s: &[f64],
    rows: &[Vec<Vector3<f64>>],
    range: (usize, usize),
    record_marker_locations: bool,
) -> Result<TrialResult, IkError> {
    solve_trial_with(model, problem, times_s, rows, range, &TrialOptions { record_marker_locations, threads: Some(1), ..TrialOptions::default() })
}

/// Solve frames `first..=last` in segments (see the module docs), on up to
/// `options.threads` threads.
pub fn solve_trial_with(
    model: &Model,
    problem: &IkProblem,
    times_s: &[f64],
    rows: &[Vec<Vector3<f64>>],
    (first, last): (usize, usize),
    options: &TrialOptions,
) -> Result<TrialResult, IkError> {
    if times_s.len() != rows.len() {
        return Err(IkError::BadMarkerData(format!("{} times for {} frames", times_s.len(), rows.len())));
    }
    if first > last || last >= rows.len() {
        return Err(IkError::BadMarkerData(format!("frame range {first}..={last} outside the {} frames", rows.len())));
    }
    let n = last - first + 1;
    let starts = segment_starts(n, options.min_segment_frames);
    let bounds: Vec<(usize, usize)> = starts.iter().enumerate().map(|(k, &s)| (first + s, first + starts.get(k + 1).map_or(n, |&e| e) - 1)).collect();
    let record = options.record_marker_locations;
    // Each segment, and (but for the last) the next segment's first frame
    // solved warm from its end.
    let go_on = |seg: &mut Segment<'_>, k: usize, from: usize| -> Result<(), IkError> {
        for f in from..=bounds[k].1 {
            let s = seg.solve_one(times_s[f], &rows[f], record)?;
            seg.push(s);
        }
        if let Some(&(next, _)) = bounds.get(k + 1) {
            seg.check = Some(seg.solve_one(times_s[next], &rows[next], record)?);
        }
        Ok(())
    };
    let solve = |k: usize| -> Result<Segment<'_>, IkError> {
        let (a, b) = bounds[k];
        let mut seg = Segment::new(IkSolver::new(model, problem), b - a + 1, record);
        go_on(&mut seg, k, a)?;
        Ok(seg)
    };
    let threads = options.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |t| t.get())).clamp(1, bounds.len());
    let segments: Vec<Result<Segment<'_>, IkError>> = if threads == 1 {
        (0..bounds.len()).map(solve).collect()
    } else {
        let next = AtomicUsize::new(0);
        let mut done: Vec<(usize, Result<Segment<'_>, IkError>)> = std::thread::scope(|s| {
            let workers: Vec<_> = (0..threads)
                .map(|_| {
                    s.spawn(|| {
                        let mut mine = Vec::new();
                        loop {
                            let k = next.fetch_add(1, Ordering::Relaxed);
                            if k >= bounds.len() {
                                return mine;
                            }
                            mine.push((k, solve(k)));
                        }
                    })
                })
                .collect();
            workers.into_iter().flat_map(|w| w.join().unwrap_or_else(|p| std::panic::resume_unwind(p))).collect()
        });
        done.sort_by_key(|(k, _)| *k);
        done.into_iter().map(|(_, r)| r).collect()
    };
    // The first error in frame order is the trial's.
    let mut segments = segments.into_iter().collect::<Result<Vec<_>, _>>()?;
    // Check the seams in order; a segment that fails its check is solved
    // again continuing from the one before.
    let tol = SEAM_TOLERANCE_FACTOR * problem.options.accuracy;
    let mut segment_starts = Vec::new();
    for k in 1..segments.len() {
        let (before, after) = segments.split_at_mut(k);
        let (prev, seg) = (&mut before[k - 1], &mut after[0]);
        let check = prev.check.take().expect("every segment but the last solves the next one's first frame");
        if seam_agrees(&check, seg, tol) {
            segment_starts.push(bounds[k].0 - first);
            continue;
        }
        // One piece from here: the check is that frame's answer, and the
        // previous segment's solver goes on.
        let (a, b) = bounds[k];
        let mut redo = Segment::new(std::mem::replace(&mut prev.solver, IkSolver::new(model, problem)), b - a + 1, record);
        redo.push(check);
        go_on(&mut redo, k, a + 1)?;
        *seg = redo;
    }
    let mut out = TrialResult {
        times_s: Vec::with_capacity(n),
        frames: Vec::with_capacity(n),
        q: Vec::with_capacity(n),
        reports: Vec::with_capacity(n),
        marker_locations_m: Vec::with_capacity(if record { n } else { 0 }),
        segment_starts,
    };
    for (seg, &(a, b)) in segments.into_iter().zip(&bounds) {
        out.frames.extend(a..=b);
        out.times_s.extend_from_slice(&times_s[a..=b]);
        out.q.extend(seg.q);
        out.reports.extend(seg.reports);
        out.marker_locations_m.extend(seg.locations);
    }
    Ok(out)
}

/// Offsets (from the first frame) where the segments of an `n`-frame trial
/// start: `S` equal parts, `S` the largest power of two up to
/// [`MAX_SEGMENTS`] with at least `min_frames` frames in each.
pub fn segment_starts(n: usize, min_frames: usize) -> Vec<usize> {
    let min_frames = min_frames.max(1);
    let mut s = 1;
    while 2 * s <= MAX_SEGMENTS && n / (2 * s) >= min_frames {
        s *= 2;
    }
    (0..s).map(|k| k * n / s).collect()
}

/// One frame's answer.
struct Solved {
    q: Vec<f64>,
    report: FrameReport,
    /// The model marker positions, when recorded.
    locations: Option<Vec<Vector3<f64>>>,
}

/// The frames of one segment and the solver that solved them.
struct Segment<'a> {
    solver: IkSolver<'a>,
    q: Vec<Vec<f64>>,
    reports: Vec<FrameReport>,
    locations: Vec<Vec<Vector3<f64>>>,
    /// The next segment's first frame, warm-started from this one's end.
    check: Option<Solved>,
}

impl<'a> Segment<'a> {
    fn new(solver: IkSolver<'a>, frames: usize, record: bool) -> Self {
        Self {
            solver,
            q: Vec::with_capacity(frames),
            reports: Vec::with_capacity(frames),
            locations: Vec::with_capacity(if record { frames } else { 0 }),
            check: None,
        }
    }

    /// The next frame, warm-started from this segment's last.
    fn solve_one(&mut self, time_s: f64, row: &[Vector3<f64>], record: bool) -> Result<Solved, IkError> {
        let report = self.solver.solve_frame(time_s, row)?;
        let locations = record.then(|| self.solver.model_marker_positions().to_vec());
        Ok(Solved { q: self.solver.q().to_vec(), report, locations })
    }

    fn push(&mut self, s: Solved) {
        self.q.push(s.q);
        self.reports.push(s.report);
        self.locations.extend(s.locations);
    }
}

/// Whether a segment's cold-started first frame is the answer the segment
/// before gives it warm-started (see the module docs).
fn seam_agrees(warm: &Solved, seg: &Segment<'_>, tol: f64) -> bool {
    let (Some(q), Some(r)) = (seg.q.first(), seg.reports.first()) else { return false };
    warm.report.converged && r.converged && !warm.report.flagged() && !r.flagged() && warm.q.iter().zip(q).all(|(a, b)| (a - b).abs() <= tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_range_snaps_like_opensim() {
        // Times rounded to ms as in the gait10dof18musc trial (60 Hz).
        let t = [0.0, 0.017, 0.033, 0.05, 0.067];
        assert_eq!(frame_range(&t, f64::NEG_INFINITY, f64::INFINITY).unwrap(), (0, 4));
        assert_eq!(frame_range(&t, 0.0, 0.05).unwrap(), (0, 3));
        // 0.25 is as far from 0 as from 0.5: the tie goes to the later frame.
        assert_eq!(frame_range(&[0.0, 0.5, 1.0], 0.25, 0.75).unwrap(), (1, 2));
        assert_eq!(frame_range(&t, 0.02, 0.06).unwrap(), (1, 4));
        assert!(matches!(frame_range(&t, 1.0, 2.0), Err(IkError::EmptyTimeRange { .. })));
        assert!(frame_range(&[], 0.0, 1.0).is_err());
    }
}
