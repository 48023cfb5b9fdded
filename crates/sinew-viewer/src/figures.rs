//! The field's gait figures: one small panel per coordinate or muscle,
//! left and right side by side, each condition's mean ± SD over every gait
//! cycle of every trial run under it (cycles from one heel strike to the
//! next of the same foot, time-normalised to 0–100 % at 101 points by
//! linear interpolation), conditions overlaid. A condition without a whole
//! cycle is drawn against time instead.

use sinew_plot::{Figure, Panel, Series};

/// One job's curves and heel strikes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CycleSource {
    pub job: String,
    pub trial: String,
    pub condition: String,
    pub times_s: Vec<f64>,
    /// (column name, values per time).
    pub columns: Vec<(String, Vec<f64>)>,
    /// Heel strikes of each foot, s (e.g. from the vertical ground force).
    pub strikes_right: Vec<f64>,
    pub strikes_left: Vec<f64>,
}

/// Side of a name with an `_r`/`_l` part (`hip_flexion_r`, `glut_max_l`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
    Neither,
}

/// `("hip flexion", Right)` for `hip_flexion_r`.
pub fn side_of(name: &str) -> (String, Side) {
    let parts: Vec<&str> = name.split('_').collect();
    let side = if parts.contains(&"r") {
        Side::Right
    } else if parts.contains(&"l") {
        Side::Left
    } else {
        Side::Neither
    };
    let base: Vec<&str> = parts.into_iter().filter(|p| !matches!(*p, "r" | "l")).collect();
    (base.join(" "), side)
}

/// Rows of panels: names paired as (left, right) by base name in order of
/// first appearance; a name without a side takes the left cell alone.
pub fn rows_left_right(names: &[String]) -> Vec<[Option<String>; 2]> {
    let mut rows: Vec<(String, [Option<String>; 2])> = Vec::new();
    for n in names {
        let (base, side) = side_of(n);
        let k = match side {
            Side::Left | Side::Neither => 0,
            Side::Right => 1,
        };
        match rows.iter_mut().find(|(b, cells)| *b == base && side != Side::Neither && cells[k].is_none()) {
            Some((_, cells)) => cells[k] = Some(n.clone()),
            None => {
                let mut cells = [None, None];
                cells[k] = Some(n.clone());
                rows.push((base, cells));
            }
        }
    }
    // Rows with a right side first, then the others (pelvis, lumbar) two
    // to a row.
    let (mut out, single): (Vec<_>, Vec<_>) = rows.into_iter().map(|(_, c)| c).partition(|c| c[1].is_some());
    let single: Vec<Option<String>> = single.into_iter().map(|[l, _]| l).collect();
    out.extend(single.chunks(2).map(|c| [c[0].clone(), c.get(1).cloned().flatten()]));
    out
}

/// Gait cycles `(start, end)` among `strikes` that lie within the data.
pub fn cycles(times_s: &[f64], strikes: &[f64]) -> Vec<(f64, f64)> {
    let (Some(&t0), Some(&t1)) = (times_s.first(), times_s.last()) else { return Vec::new() };
    strikes.windows(2).map(|w| (w[0], w[1])).filter(|(a, b)| *a >= t0 && *b <= t1 && b > a).collect()
}

/// Mean and SD (population) at 0, 1, …, 100 % over the given curves.
pub fn mean_sd(curves: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let n = curves.len().max(1) as f64;
    let mean: Vec<f64> = (0..=100).map(|k| curves.iter().map(|c| c[k]).sum::<f64>() / n).collect();
    let sd = (0..=100).map(|k| (curves.iter().map(|c| (c[k] - mean[k]).powi(2)).sum::<f64>() / n).sqrt()).collect();
    (mean, sd)
}

/// `y(t)` over one cycle at 101 points.
pub fn normalise_cycle(times_s: &[f64], y: &[f64], (a, b): (f64, f64)) -> Vec<f64> {
    (0..=100).map(|k| sinew_id::comparison::interp(times_s, y, a + (b - a) * k as f64 / 100.0)).collect()
}

/// One figure of small panels for `names` (rows from [`rows_left_right`]),
/// values scaled per source by `scale` (e.g. 1/body mass for N·m/kg).
/// `None` when no source has any of the columns.
pub fn cycle_figure(title: &str, y_label: &str, sources: &[CycleSource], names: &[String], scale: &dyn Fn(&CycleSource) -> f64) -> Option<Figure> {
    let names: Vec<String> = names.iter().filter(|n| sources.iter().any(|s| s.columns.iter().any(|(c, _)| c == *n))).cloned().collect();
    if names.is_empty() {
        return None;
    }
    let mut conditions: Vec<&str> = Vec::new();
    for s in sources {
        if !conditions.contains(&s.condition.as_str()) {
            conditions.push(&s.condition);
        }
    }
    let mut fig = Figure::new(title);
    fig.columns = 2;
    fig.panel_size = (380, 230);
    fig.legend_in_first_panel_only = true;
    for row in rows_left_right(&names) {
        for cell in row {
            let Some(name) = cell else {
                fig.panels.push(Panel::default());
                continue;
            };
            let (base, side) = side_of(&name);
            let mut panel = Panel {
                title: match side {
                    Side::Left => format!("{base} (left)"),
                    Side::Right => format!("{base} (right)"),
                    Side::Neither => base.clone(),
                },
                y_label: y_label.into(),
                ..Default::default()
            };
            let mut time_axis = false;
            for (ci, cond) in conditions.iter().enumerate() {
                let mut curves = Vec::new();
                let mut trials = Vec::new();
                let mut fallback = None;
                for s in sources.iter().filter(|s| s.condition == *cond) {
                    let Some((_, y)) = s.columns.iter().find(|(c, _)| *c == name) else { continue };
                    let k = scale(s);
                    let y: Vec<f64> = y.iter().map(|v| v * k).collect();
                    let strikes = match side {
                        Side::Left => &s.strikes_left,
                        Side::Right => &s.strikes_right,
                        Side::Neither => {
                            if s.strikes_right.len() >= 2 {
                                &s.strikes_right
                            } else {
                                &s.strikes_left
                            }
                        }
                    };
                    let cyc = cycles(&s.times_s, strikes);
                    if !cyc.is_empty() && !trials.contains(&s.trial) {
                        trials.push(s.trial.clone());
                    }
                    curves.extend(cyc.into_iter().map(|c| normalise_cycle(&s.times_s, &y, c)));
                    if fallback.is_none() {
                        fallback = Some((s.times_s.clone(), y));
                    }
                }
                let mut series = if !curves.is_empty() {
                    let (m, sd) = mean_sd(&curves);
                    let n = curves.len();
                    let label = if n > 1 {
                        format!("{cond}: mean ± SD, {n} cycles{}", if trials.len() > 1 { format!(", {} trials", trials.len()) } else { String::new() })
                    } else {
                        format!("{cond}: 1 cycle")
                    };
                    let mut s = Series::new(label, (0..=100).map(f64::from).collect(), m);
                    if n > 1 {
                        s.band = Some(sd);
                    }
                    s
                } else if let Some((t, y)) = fallback {
                    time_axis = true;
                    Series::new(format!("{cond} (no whole gait cycle: against time)"), t, y)
                } else {
                    Series::new(cond.to_string(), Vec::new(), Vec::new())
                };
                series.dashed = ci % 2 == 1;
                panel.series.push(series);
            }
            panel.x_label = if time_axis { "time (s)".into() } else { "gait cycle (%)".into() };
            fig.panels.push(panel);
        }
    }
    Some(fig)
}

/// The study's muscle groups over the muscles present: each group's members
/// with their other-side counterparts added (so left and right sit side by
/// side), then `other muscles` for those in no group.
pub fn muscle_group_rows(groups: &[(String, Vec<String>)], muscles: &[String]) -> Vec<(String, Vec<String>)> {
    let mut used = vec![false; muscles.len()];
    let mut out = Vec::new();
    for (g, members) in groups {
        let bases: Vec<String> = members.iter().map(|m| side_of(m).0).collect();
        let mut cols = Vec::new();
        for b in &bases {
            for (i, m) in muscles.iter().enumerate() {
                if !used[i] && side_of(m).0 == *b {
                    used[i] = true;
                    cols.push(m.clone());
                }
            }
        }
        if !cols.is_empty() {
            out.push((g.clone(), cols));
        }
    }
    let rest: Vec<String> = muscles.iter().zip(&used).filter(|(_, u)| !**u).map(|(m, _)| m.clone()).collect();
    if !rest.is_empty() {
        out.push((if out.is_empty() { "muscles".into() } else { "other muscles".into() }, rest));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_right_rows_pair_by_base_name() {
        let names: Vec<String> = ["hip_flexion_r", "lumbar_extension", "knee_angle_r", "hip_flexion_l", "knee_angle_l"].iter().map(|s| s.to_string()).collect();
        let rows = rows_left_right(&names);
        let s = |x: &str| Some(x.to_string());
        assert_eq!(
            rows,
            vec![[s("hip_flexion_l"), s("hip_flexion_r")], [s("knee_angle_l"), s("knee_angle_r")], [s("lumbar_extension"), None]],
            "unsided rows last"
        );
        assert_eq!(side_of("glut_max_l"), ("glut max".into(), Side::Left));
        let two: Vec<String> = ["pelvis_tilt", "ankle_angle_r", "lumbar_extension"].iter().map(|s| s.to_string()).collect();
        assert_eq!(rows_left_right(&two), vec![[None, s("ankle_angle_r")], [s("pelvis_tilt"), s("lumbar_extension")]], "unsided names share a row");
    }

    #[test]
    fn cycle_mean_and_sd_of_two_phase_shifted_cycles() {
        // y = t on [0, 2] with strikes at 0, 1, 2: each cycle is a ramp
        // offset by 1, so the mean is 1 + k/100 and the SD is 0.5.
        let t: Vec<f64> = (0..=200).map(|i| i as f64 / 100.0).collect();
        let src = CycleSource {
            condition: "u".into(),
            trial: "a".into(),
            times_s: t.clone(),
            columns: vec![("x_r".into(), t.clone())],
            strikes_right: vec![0.0, 1.0, 2.0],
            ..Default::default()
        };
        let fig = cycle_figure("f", "y", std::slice::from_ref(&src), &["x_r".into()], &|_| 2.0).unwrap();
        let s = &fig.panels[1].series[0];
        assert_eq!(fig.panels[0], Panel::default(), "left cell blank");
        assert!(s.label.contains("2 cycles"));
        for k in [0usize, 37, 100] {
            assert!((s.y[k] - 2.0 * (0.5 + k as f64 / 100.0)).abs() < 1e-12, "scaled mean at {k}: {}", s.y[k]);
            assert!((s.band.as_ref().unwrap()[k] - 1.0).abs() < 1e-12);
        }
        // Without a whole cycle: against time.
        let short = CycleSource { strikes_right: vec![0.5], ..src };
        let fig = cycle_figure("f", "y", &[short], &["x_r".into()], &|_| 1.0).unwrap();
        assert_eq!(fig.panels[1].x_label, "time (s)");
    }

    #[test]
    fn groups_take_both_sides_and_leave_the_rest() {
        let m: Vec<String> = ["glut_max_r", "soleus_r", "glut_max_l", "soleus_l", "tib_ant_r"].iter().map(|s| s.to_string()).collect();
        let g = muscle_group_rows(&[("hip".into(), vec!["glut_max_r".into()])], &m);
        assert_eq!(g[0], ("hip".to_string(), vec!["glut_max_r".to_string(), "glut_max_l".to_string()]));
        assert_eq!(g[1].0, "other muscles");
        assert_eq!(g[1].1.len(), 3);
    }
}
