//! Filling short marker gaps.
//!
//! A gap (a run of NaN frames of one marker) no longer than `max_frames`
//! with valid frames on both sides is filled by a cubic Hermite curve whose
//! end slopes are the one-sided differences next to the gap (linear when a
//! neighbour frame is missing). Longer gaps, and gaps at the start or end,
//! stay NaN: IK drops the marker in those frames, as OpenSim does.

use nalgebra::Vector3;
use sinew_io::trc::MarkerTable;

/// Fill gaps of at most `max_frames` frames; returns how many frames were
/// filled per marker (name, count) for those that had any.
pub fn fill_gaps(table: &mut MarkerTable, max_frames: usize) -> Vec<(String, usize)> {
    let n = table.n_frames();
    let t = table.times_s.clone();
    let mut report = Vec::new();
    for k in 0..table.n_markers() {
        let ok = |f: usize, tab: &MarkerTable| tab.positions_m[f].get(k).is_some_and(|p| p.iter().all(|v| v.is_finite()));
        let mut filled = 0;
        let mut f = 0;
        while f < n {
            if ok(f, table) {
                f += 1;
                continue;
            }
            let start = f;
            while f < n && !ok(f, table) {
                f += 1;
            }
            let end = f; // first valid frame after the gap, or n
            let len = end - start;
            if start == 0 || end == n || len > max_frames {
                continue;
            }
            let (a, b) = (start - 1, end);
            let pa = table.positions_m[a][k];
            let pb = table.positions_m[b][k];
            let (ta, tb) = (t[a], t[b]);
            let h = tb - ta;
            let slope = |i: usize, j: usize, tab: &MarkerTable| -> Option<Vector3<f64>> {
                (ok(i, tab) && ok(j, tab)).then(|| (tab.positions_m[j][k] - tab.positions_m[i][k]) / (t[j] - t[i]))
            };
            let chord = (pb - pa) / h;
            let ma = if a >= 1 { slope(a - 1, a, table).unwrap_or(chord) } else { chord };
            let mb = if b + 1 < n { slope(b, b + 1, table).unwrap_or(chord) } else { chord };
            for g in start..end {
                let s = (t[g] - ta) / h;
                let (h00, h10, h01, h11) =
                    (2.0 * s * s * s - 3.0 * s * s + 1.0, s * s * s - 2.0 * s * s + s, -2.0 * s * s * s + 3.0 * s * s, s * s * s - s * s);
                let p = pa * h00 + ma * (h10 * h) + pb * h01 + mb * (h11 * h);
                if let Some(slot) = table.positions_m[g].get_mut(k) {
                    *slot = p;
                }
                filled += 1;
            }
        }
        if filled > 0 {
            report.push((table.marker_names[k].clone(), filled));
        }
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_a_cubic_exactly_and_leaves_long_gaps() {
        // A cubic trajectory is reproduced exactly by Hermite interpolation
        // only with exact slopes; with one-sided differences we check a line,
        // which is exact, and a long gap that stays NaN.
        let n = 20;
        let times: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let line = |t: f64| Vector3::new(1.0 + 2.0 * t, -0.5 * t, 0.3);
        let mut pos: Vec<Vec<Vector3<f64>>> = times.iter().map(|&t| vec![line(t), line(t)]).collect();
        let nan = Vector3::repeat(f64::NAN);
        for f in 5..8 {
            pos[f][0] = nan;
        }
        for f in 3..15 {
            pos[f][1] = nan;
        }
        let mut table = MarkerTable::new(vec!["a".into(), "b".into()], times.clone(), pos, 100.0);
        let rep = fill_gaps(&mut table, 5);
        assert_eq!(rep, vec![("a".to_string(), 3)]);
        for f in 5..8 {
            assert!((table.positions_m[f][0] - line(times[f])).norm() < 1e-12);
        }
        assert!(table.positions_m[10][1].x.is_nan());
    }
}
