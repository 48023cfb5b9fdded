//! Coordinates → `(q, q̇, q̈)` per frame, as OpenSim 4.6's
//! `InverseDynamicsTool::run` prepares them.
//!
//! 1. The coordinate table is read as stored (degrees stay degrees).
//! 2. If a low-pass cut-off `f_c ≥ 0` is given: every column and the time
//!    are padded by `N/2` samples ([`filter::pad`]); if the padded time step
//!    is not uniform (mean step − smallest step > machine ε), the columns are
//!    resampled onto a uniform grid with the smallest step
//!    ([`filter::resample_quintic`]); then each column is low-pass filtered
//!    ([`filter::lowpass_iir_columns`]). The padded (and resampled) table replaces
//!    the original.
//! 3. Rotational coordinates are converted to radians if the table says
//!    `inDegrees=yes` (only coordinates whose motion type is `Rotational`,
//!    as OpenSim's `convertDegreesToRadians`).
//! 4. Every column named after a model coordinate is fitted with an
//!    interpolating natural quintic spline ([`crate::spline`], OpenSim's
//!    `GCVSplineSet(5, …)`); `q, q̇, q̈` are its value and derivatives.
//!    Coordinates missing from the table keep their default value with zero
//!    rates.
//! 5. The frames reported are the table's (padded/resampled) rows from the
//!    last row at or before `max(t_first, t_start)` to the last row at or
//!    before `min(t_last, t_end)` (OpenSim's `Storage::findIndex`), so with a
//!    filter the reported times are those of the resampled grid.
//!
//! Because the spline interpolates, `q` at a reported frame is the
//! (filtered) table value itself; `q̇`, `q̈` are the spline's derivatives.

use sinew_model::table::StorageTable;
use sinew_model::{Model, MotionType};

use crate::IdError;
use crate::filter;
use crate::spline::NaturalSplineSet;

/// How to prepare the coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct PrepOptions {
    /// Low-pass cut-off, Hz (`None` = no filtering; OpenSim's
    /// `lowpass_cutoff_frequency_for_coordinates < 0`).
    pub lowpass_hz: Option<f64>,
    /// `[t_start, t_end]`, s (infinite bounds = all).
    pub time_range_s: [f64; 2],
    /// `q̈` as OpenSim's AnalyzeTool / StaticOptimization gets it: the
    /// derivative of a second quintic spline fitted through the speeds
    /// sampled from the first (`GCVSplineSet(5, statesStore)` on the states
    /// `q, u`), instead of the second derivative of the coordinate spline
    /// (the InverseDynamicsTool). Both agree on smooth data; they differ
    /// where the data have kinks.
    pub accelerations_from_speed_spline: bool,
    /// Threads for a large table (`None` = rayon's current pool; `Some(1)`
    /// = this thread only): see [`PARALLEL_MIN_VALUES`].
    pub threads: Option<usize>,
    /// Prepare only the frames that an analysis recording every `s`-th
    /// row for some `s` here records: the first and last frame and those at
    /// rows (of the prepared table) that are multiples of `s`, as OpenSim's
    /// analyses count `step_interval`. Empty (the default): every frame.
    pub record_steps: Vec<usize>,
}

impl Default for PrepOptions {
    fn default() -> Self {
        Self {
            lowpass_hz: None,
            time_range_s: [f64::NEG_INFINITY, f64::INFINITY],
            accelerations_from_speed_spline: false,
            threads: None,
            record_steps: Vec::new(),
        }
    }
}

impl PrepOptions {
    /// These options, with a tool's `threads` where they set none (so
    /// that a tool run on one thread prepares on one thread too).
    pub fn with_tool_threads(&self, threads: Option<usize>) -> PrepOptions {
        PrepOptions { threads: self.threads.or(threads), ..self.clone() }
    }
}

/// Coordinates and their rates at the frames ID reports.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateTrajectory {
    pub times_s: Vec<f64>,
    /// `[frame][coordinate]` in model coordinate order, rad or m.
    pub q: Vec<Vec<f64>>,
    /// rad/s or m/s.
    pub qd: Vec<Vec<f64>>,
    /// rad/s² or m/s².
    pub qdd: Vec<Vec<f64>>,
    /// Model coordinates that were not in the table (default value used).
    pub missing: Vec<usize>,
    /// Informational notes (resampling, cut-off lowered, …).
    pub notes: Vec<String>,
    /// Row index of each frame in the prepared (padded, resampled) table
    /// (OpenSim's analyses count `step_interval` in these rows): the rows
    /// of the time range in order, or those of
    /// [`PrepOptions::record_steps`].
    pub rows: Vec<usize>,
}

/// OpenSim's `Storage::findIndex(t)`: the last row whose time is `≤ t`
/// (0 if `t` precedes every row).
fn find_index(times: &[f64], t: f64) -> usize {
    let i = times.iter().position(|&x| t < x).unwrap_or(times.len());
    i.saturating_sub(1)
}

/// Prepare `(q, q̇, q̈)` for `model` from `table` (see module docs).
pub fn prepare(model: &Model, table: &StorageTable, opts: &PrepOptions) -> Result<CoordinateTrajectory, IdError> {
    let mut grouped = false;
    match prepare_in(model, table, opts, opts.threads != Some(1), &mut grouped) {
        // An error found on column groups is reported as one group finds
        // it (its column numbers count in the whole table).
        Err(_) if grouped => prepare_in(model, table, opts, false, &mut false),
        r => r,
    }
}

/// [`prepare`], with large tables split into column groups when `parallel`
/// (`grouped` says whether they were).
fn prepare_in(model: &Model, table: &StorageTable, opts: &PrepOptions, parallel: bool, grouped: &mut bool) -> Result<CoordinateTrajectory, IdError> {
    let n_rows = table.n_rows();
    if n_rows == 0 {
        return Err(IdError::EmptyCoordinates { table: table.name.clone() });
    }
    let [t0, t1] = opts.time_range_s;
    if t0.is_nan() || t1.is_nan() || t0 > t1 {
        return Err(IdError::TimeRange { start_s: t0, end_s: t1 });
    }
    // Model coordinate → table column.
    let mut cols: Vec<(usize, usize)> = Vec::new();
    let mut missing = Vec::new();
    for (ci, c) in model.coordinates().iter().enumerate() {
        match table.column(&c.name) {
            Some(k) => cols.push((ci, k)),
            None => missing.push(ci),
        }
    }
    if cols.is_empty() {
        return Err(IdError::NoCoordinateColumns {
            table: table.name.clone(),
            model: model.name().to_string(),
            first_coordinate: model.coordinates().first().map_or(String::new(), |c| c.name.clone()),
        });
    }
    let mut time = table.time_s.clone();
    let mut data: Vec<Vec<f64>> = cols.iter().map(|&(_, k)| table.data.iter().map(|r| r.get(k).copied().unwrap_or(f64::NAN)).collect()).collect();
    for (j, &(ci, k)) in cols.iter().enumerate() {
        if let Some(i) = data[j].iter().position(|v| !v.is_finite()) {
            return Err(IdError::NonFiniteCoordinate {
                table: table.name.clone(),
                column: table.labels[k].clone(),
                coordinate: model.coordinates()[ci].name.clone(),
                row: i + 1,
                t_s: time[i],
            });
        }
    }
    let mut notes = Vec::new();
    // The data's own span, before any padding: frames never go beyond it
    // (without a time range OpenSim would otherwise run over the padding).
    let data_span = (time[0], time[time.len() - 1]);
    // Repeated time stamps (some OpenSim example files have them) would make
    // the splines singular: keep the first row of each repeated time.
    let dup: Vec<usize> = (1..time.len()).filter(|&i| time[i] == time[i - 1]).collect();
    if !dup.is_empty() {
        notes.push(format!(
            "table '{}': {} row(s) repeat the previous row's time (first at t = {} s); the repeats are dropped",
            table.name,
            dup.len(),
            time[dup[0]]
        ));
        let keep: Vec<bool> = (0..time.len()).map(|i| !dup.contains(&i)).collect();
        let filt = |v: &Vec<f64>| v.iter().zip(&keep).filter(|(_, k)| **k).map(|(x, _)| *x).collect::<Vec<f64>>();
        time = filt(&time);
        for d in &mut data {
            *d = filt(d);
        }
    }

    // The time grid first (padding, resampling), then the columns on it.
    let n_cols = cols.len();
    let mut conditioning = Conditioning { pad: 0, resample: None, lowpass: None };
    if let Some(fc) = opts.lowpass_hz {
        if !(fc >= 0.0) || !fc.is_finite() {
            return Err(IdError::Cutoff { cutoff_hz: fc });
        }
        let p = n_rows / 2;
        conditioning.pad = p;
        time = filter::pad(&time, p);
        let n = time.len();
        let mut dt = filter::min_time_step(&time);
        if !(dt >= f64::EPSILON) {
            return Err(IdError::FilterTimes { table: table.name.clone(), min_step_s: dt });
        }
        let avg = (time[n - 1] - time[0]) / (n - 1) as f64;
        if avg - dt > f64::EPSILON {
            let (tn, used) = filter::resample_grid(&time, dt);
            notes.push(format!(
                "time step not uniform (mean {avg} s, smallest {dt} s): resampled {} → {} rows at {used} s, as OpenSim does",
                time.len(),
                tn.len()
            ));
            conditioning.resample = Some(std::mem::replace(&mut time, tn));
            dt = used;
        }
        if time.len() < 4 {
            return Err(IdError::TooFewSamples { samples: time.len(), min: 4 });
        }
        let fe = filter::effective_cutoff_hz(dt, fc);
        if fe != fc {
            notes.push(format!("cut-off {fc} Hz is not below half the sampling rate; lowered to {fe} Hz as OpenSim does"));
        }
        conditioning.lowpass = Some((dt, fc));
    }
    let to_radians: Vec<bool> =
        cols.iter().map(|&(ci, _)| table.assumed_in_degrees() && model.coordinates()[ci].motion_type == MotionType::Rotational).collect();

    // An open start is the data's first time exactly, as if a setup gave it
    // as `initial_time`: `find_index` ("last row ≤ t") then picks the grid
    // row at (or a rounding below) it, never the padding row a step before.
    let first = time[0].max(data_span.0);
    let last = time[time.len() - 1].min(data_span.1 + 1e-9);
    let start = first.max(t0);
    let end = last.min(t1);
    let i0 = find_index(&time, start);
    let i1 = find_index(&time, end);
    // The columns are independent from here on: large tables are
    // conditioned and fitted in two groups of columns side by side, with
    // the same numbers as in one.
    let rows: Vec<usize> = (i0..=i1.max(i0))
        .filter(|&r| opts.record_steps.is_empty() || r == i0 || r == i1 || opts.record_steps.iter().any(|&s| s > 0 && r.is_multiple_of(s)))
        .collect();
    let frames: Vec<f64> = rows.iter().map(|&r| time[r]).collect();
    let frames = &frames[..];
    // rayon's pool is asked for (and so started) only for a large table.
    let groups = if parallel && n_cols >= 2 && time.len() * n_cols >= PARALLEL_MIN_VALUES && rayon::current_num_threads() > 1 { 2 } else { 1 };
    *grouped = groups > 1;
    let per_group = n_cols.div_ceil(groups);
    let mut data_groups: Vec<Vec<Vec<f64>>> = Vec::with_capacity(groups);
    let mut rest = data;
    while rest.len() > per_group {
        let tail = rest.split_off(per_group);
        data_groups.push(rest);
        rest = tail;
    }
    data_groups.push(rest);
    let fit = |(g, cols): (usize, Vec<Vec<f64>>)| -> Result<FrameValues, IdError> {
        conditioning.fit(&time, cols, &to_radians[g * per_group..], opts.accelerations_from_speed_spline, frames, &table.name)
    };
    let fitted: Vec<Result<FrameValues, IdError>> = if data_groups.len() == 1 {
        data_groups.into_iter().enumerate().map(fit).collect()
    } else {
        use rayon::prelude::*;
        data_groups.into_par_iter().enumerate().map(fit).collect()
    };
    let fitted: Vec<FrameValues> = fitted.into_iter().collect::<Result<_, _>>()?;
    if i1 < i0 || start > end {
        return Err(IdError::NoOverlap { start_s: t0, end_s: t1, first_s: first, last_s: last });
    }
    // OpenSim: Constant(default_value) for coordinates missing from the file.
    let defaults: Vec<f64> = model.coordinates().iter().map(|c| c.default_value).collect();
    let nq = model.nq();
    let nf = frames.len();
    let mut out = CoordinateTrajectory {
        times_s: frames.to_vec(),
        q: Vec::with_capacity(nf),
        qd: Vec::with_capacity(nf),
        qdd: Vec::with_capacity(nf),
        missing,
        notes,
        rows,
    };
    for f in 0..nf {
        let mut q = defaults.clone();
        let mut qd = vec![0.0; nq];
        let mut qdd = vec![0.0; nq];
        for (g, values) in fitted.iter().enumerate() {
            let w = values.n_cols;
            let at = f * w..(f + 1) * w;
            for (j, ((v0, v1), v2)) in values.q[at.clone()].iter().zip(&values.qd[at.clone()]).zip(&values.qdd[at]).enumerate() {
                let ci = cols[g * per_group + j].0;
                q[ci] = *v0;
                qd[ci] = *v1;
                qdd[ci] = *v2;
            }
        }
        out.q.push(q);
        out.qd.push(qd);
        out.qdd.push(qdd);
    }
    Ok(out)
}

/// Tables of at least this many values (rows × coordinate columns, after
/// padding) are conditioned and fitted in two column groups in parallel:
/// gait2392's 1500 rows of 23 coordinates (69,000 values padded) take
/// 2.6 ms instead of 3.8 ms on the 2-core benchmark machine (best of 200 in
/// one process, rayon's pool running); gait10dof18musc's 151 rows of 10
/// (3,000) would gain nothing.
pub const PARALLEL_MIN_VALUES: usize = 20_000;

/// What happens to each column before its spline is fitted: padding by
/// `pad` samples, resampling from the padded times (`resample`, when the
/// grid was not uniform) onto the prepared grid, and the low-pass
/// `(dt_s, cut-off_hz)`.
struct Conditioning {
    pad: usize,
    resample: Option<Vec<f64>>,
    lowpass: Option<(f64, f64)>,
}

/// `q, q̇, q̈` of a group of columns at the frames, `[frame · n_cols + column]`.
struct FrameValues {
    n_cols: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

impl Conditioning {
    /// Condition the columns `data` onto the grid `time`, convert those
    /// flagged in `to_radians`, fit their quintic splines (and the speed
    /// splines when asked) and evaluate them at `frames`.
    fn fit(&self, time: &[f64], mut data: Vec<Vec<f64>>, to_radians: &[bool], speed_spline: bool, frames: &[f64], table: &str) -> Result<FrameValues, IdError> {
        if let Some((dt, fc)) = self.lowpass {
            for d in &mut data {
                *d = filter::pad(d, self.pad);
            }
            if let Some(padded_time) = &self.resample {
                data = filter::resample_quintic_at(padded_time, &data, time)?;
            }
            filter::lowpass_iir_columns(dt, fc, &mut data)?;
        }
        let k = std::f64::consts::PI / 180.0;
        for (d, _) in data.iter_mut().zip(to_radians).filter(|(_, r)| **r) {
            d.iter_mut().for_each(|v| *v *= k);
        }
        let refs: Vec<&[f64]> = data.iter().map(|d| d.as_slice()).collect();
        let spl = NaturalSplineSet::fit(3, time, &refs).map_err(|e| match e {
            source @ sinew_model::ModelError::BadFunction(_) => IdError::CoordinateSplines { table: table.to_string(), source },
            e => IdError::Model(e),
        })?;
        let n_cols = data.len();
        // Optional second spline through the sampled speeds (see PrepOptions).
        let uspl = if speed_spline {
            let mut u: Vec<Vec<f64>> = vec![vec![0.0; time.len()]; n_cols];
            let mut at = vec![0.0; n_cols];
            for (i, &t) in time.iter().enumerate() {
                spl.eval_columns(1, t, &mut at);
                for (uj, v) in u.iter_mut().zip(&at) {
                    uj[i] = *v;
                }
            }
            let urefs: Vec<&[f64]> = u.iter().map(|d| d.as_slice()).collect();
            Some(NaturalSplineSet::fit(3, time, &urefs)?)
        } else {
            None
        };
        // Every column at once per time (the same numbers as column by column).
        let mut out = FrameValues { n_cols, q: vec![0.0; frames.len() * n_cols], qd: vec![0.0; frames.len() * n_cols], qdd: vec![0.0; frames.len() * n_cols] };
        for (f, &t) in frames.iter().enumerate() {
            let at = f * n_cols..(f + 1) * n_cols;
            spl.eval_columns(0, t, &mut out.q[at.clone()]);
            spl.eval_columns(1, t, &mut out.qd[at.clone()]);
            match &uspl {
                Some(u) => u.eval_columns(1, t, &mut out.qdd[at]),
                None => spl.eval_columns(2, t, &mut out.qdd[at]),
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without a time range the frames are the data's rows, with or without
    /// the filter's padding (which must never leak a frame before t₀).
    #[test]
    fn frames_stay_inside_the_data_without_a_time_range() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
        let model = sinew_io::osim::load(&root.join("models/das3_simplified.osim")).unwrap();
        let table = sinew_io::storage::read(&root.join("motions/brunnstrom/elbow_flexion.mot")).unwrap();
        for lowpass_hz in [None, Some(6.0)] {
            let t = prepare(&model, &table, &PrepOptions { lowpass_hz, ..Default::default() }).unwrap();
            assert_eq!(t.times_s.len(), table.time_s.len(), "{lowpass_hz:?}");
            for (a, b) in t.times_s.iter().zip(&table.time_s) {
                assert!((a - b).abs() < 1e-12, "{lowpass_hz:?}: frame at {a} s, data row at {b} s");
            }
        }
    }

    /// With `record_steps`, the frames are the first, the last and the rows
    /// that are multiples of a step, each with the numbers of the full
    /// preparation at that row, filtered or not and in a time range.
    #[test]
    fn recorded_frames_are_the_full_preparations_rows() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
        let model = sinew_io::osim::load(&root.join("models/das3_simplified.osim")).unwrap();
        let table = sinew_io::storage::read(&root.join("motions/brunnstrom/elbow_flexion.mot")).unwrap();
        let t0 = table.time_s[3];
        for (lowpass_hz, time_range_s) in [(None, [f64::NEG_INFINITY, f64::INFINITY]), (Some(6.0), [t0, f64::INFINITY])] {
            let all = prepare(&model, &table, &PrepOptions { lowpass_hz, time_range_s, ..Default::default() }).unwrap();
            let some = prepare(&model, &table, &PrepOptions { lowpass_hz, time_range_s, record_steps: vec![7, 0, 10], ..Default::default() }).unwrap();
            let (first, last) = (all.rows[0], all.rows[all.rows.len() - 1]);
            assert_eq!(all.rows, (first..=last).collect::<Vec<_>>());
            let expected: Vec<usize> = all.rows.iter().copied().filter(|&r| r == first || r == last || r % 7 == 0 || r % 10 == 0).collect();
            assert!(expected.len() > 2 && expected.len() < all.rows.len() / 2, "{} of {}", expected.len(), all.rows.len());
            assert_eq!(some.rows, expected, "{lowpass_hz:?}");
            for (f, &r) in some.rows.iter().enumerate() {
                let k = r - first;
                assert_eq!(some.times_s[f].to_bits(), all.times_s[k].to_bits());
                for (a, b) in [(&some.q[f], &all.q[k]), (&some.qd[f], &all.qd[k]), (&some.qdd[f], &all.qdd[k])] {
                    assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()), "{lowpass_hz:?}: row {r}");
                }
            }
        }
    }

    #[test]
    fn find_index_is_opensims() {
        let t = [0.0, 0.1, 0.2, 0.3];
        assert_eq!(find_index(&t, -1.0), 0);
        assert_eq!(find_index(&t, 0.0), 0);
        assert_eq!(find_index(&t, 0.15), 1);
        assert_eq!(find_index(&t, 0.3), 3);
        assert_eq!(find_index(&t, 9.0), 3);
    }
}
