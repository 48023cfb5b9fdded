//! Plots of each job's results and the study's HTML report.
//!
//! Per job (in its folder): joint angles (IK), joint moments (ID) and muscle
//! forces (SO) against time, as SVG and PNG. Per study: for trials run under
//! several load conditions, the joint moments of every condition overlaid,
//! per gait cycle (mean ± SD over the cycles found from the right foot's
//! vertical ground force crossing 20 N upwards) or, with fewer than one full
//! cycle, against time; and `report.html` linking everything with the
//! summary table.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use sinew_io::storage::StorageTable;
use sinew_model::{Model, MotionType};
use sinew_pipeline::batch::{JobOutcome, Outcome};
use sinew_pipeline::study::Study;
use sinew_pipeline::summary::Summary;
use sinew_plot::{Figure, Panel, Series};

fn read_opt(p: &Path) -> Option<StorageTable> {
    p.exists().then(|| sinew_io::storage::read(p).ok()).flatten()
}

fn col(t: &StorageTable, j: usize) -> Vec<f64> {
    t.data.iter().map(|r| r[j]).collect()
}

/// Angles, moments and muscle-force figures of one job.
pub fn write_job_plots(model: &Model, dir: &Path, stem: &str) -> anyhow::Result<()> {
    if let Some(q) = read_opt(&dir.join(format!("{stem}_ik.mot"))) {
        let mut p = Panel { title: "joint angles (IK)".into(), x_label: "time (s)".into(), y_label: "angle (deg)".into(), ..Default::default() };
        for (j, l) in q.labels.iter().enumerate() {
            let rot = model.coordinate_index(l).map(|c| model.coordinates[c].motion_type == MotionType::Rotational).unwrap_or(false);
            if rot && !l.starts_with("pelvis") {
                p.series.push(Series::new(l.clone(), q.time_s.clone(), col(&q, j)));
            }
        }
        let mut f = Figure::new(format!("{stem}: joint angles"));
        f.panels.push(p);
        f.panel_size = (1000, 520);
        f.write_svg_png(&dir.join(format!("{stem}_angles")))?;
    }
    if let Some(tau) = read_opt(&dir.join(format!("{stem}_id.sto"))) {
        let mut p = Panel { title: "joint moments (ID)".into(), x_label: "time (s)".into(), y_label: "moment (N·m)".into(), ..Default::default() };
        for (j, l) in tau.labels.iter().enumerate() {
            if l.ends_with("_moment") && !l.starts_with("pelvis") {
                p.series.push(Series::new(l.trim_end_matches("_moment"), tau.time_s.clone(), col(&tau, j)));
            }
        }
        let mut f = Figure::new(format!("{stem}: joint moments"));
        f.panels.push(p);
        f.panel_size = (1000, 520);
        f.write_svg_png(&dir.join(format!("{stem}_moments")))?;
    }
    if let Some(force) = read_opt(&dir.join(format!("{stem}_StaticOptimization_force.sto"))) {
        let mut p = Panel { title: "muscle forces (SO)".into(), x_label: "time (s)".into(), y_label: "force (N)".into(), ..Default::default() };
        for (j, l) in force.labels.iter().enumerate() {
            let is_muscle = model.forces.iter().any(|f| &f.name == l && f.type_name.contains("Muscle"));
            if is_muscle {
                p.series.push(Series::new(l.clone(), force.time_s.clone(), col(&force, j)));
            }
        }
        let mut f = Figure::new(format!("{stem}: muscle forces"));
        f.panels.push(p);
        f.panel_size = (1000, 520);
        f.write_svg_png(&dir.join(format!("{stem}_muscle_forces")))?;
    }
    Ok(())
}

/// Times where `fy` rises through `threshold` (heel strikes).
pub fn heel_strikes(t: &[f64], fy: &[f64], threshold: f64) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 1..t.len() {
        if fy[i - 1] < threshold && fy[i] >= threshold {
            let a = (threshold - fy[i - 1]) / (fy[i] - fy[i - 1]);
            out.push(t[i - 1] + a * (t[i] - t[i - 1]));
        }
    }
    out
}

/// Linear interpolation of `y(t)` at `x` (t ascending, at least 2 samples).
pub(crate) fn interp(t: &[f64], y: &[f64], x: f64) -> f64 {
    let i = t.partition_point(|v| *v < x).clamp(1, t.len() - 1);
    let a = (x - t[i - 1]) / (t[i] - t[i - 1]);
    y[i - 1] + a * (y[i] - y[i - 1])
}

/// Mean and SD over gait cycles of `y(t)` at 0..=100 % (101 points), and
/// the number of cycles.
pub fn cycle_mean_sd(t: &[f64], y: &[f64], strikes: &[f64]) -> Option<(Vec<f64>, Vec<f64>, usize)> {
    let cycles: Vec<(f64, f64)> = strikes.windows(2).map(|w| (w[0], w[1])).filter(|(a, b)| *a >= t[0] && *b <= t[t.len() - 1]).collect();
    if cycles.is_empty() {
        return None;
    }
    let mut mean = vec![0.0; 101];
    let mut sd = vec![0.0; 101];
    for k in 0..=100 {
        let vals: Vec<f64> = cycles.iter().map(|(a, b)| interp(t, y, a + (b - a) * k as f64 / 100.0)).collect();
        let m = vals.iter().sum::<f64>() / vals.len() as f64;
        mean[k] = m;
        sd[k] = (vals.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / vals.len() as f64).sqrt();
    }
    Some((mean, sd, cycles.len()))
}

/// Loaded-vs-unloaded (or any conditions) overlay of one trial's moments.
fn conditions_figure(study: &Study, trial: &str, jobs: &[&JobOutcome], tag: &str) -> anyhow::Result<Option<PathBuf>> {
    let wanted = ["hip_flexion_r_moment", "knee_angle_r_moment", "ankle_angle_r_moment", "lumbar_extension_moment"];
    let mut panels: BTreeMap<&str, Panel> = BTreeMap::new();
    let mut normalised = false;
    for o in jobs {
        let Some(tau) = read_opt(&o.dir.join(format!("{}_id.sto", o.job.trial))) else { continue };
        let strikes = o
            .job
            .grf
            .as_ref()
            .and_then(|g| sinew_io::storage::read(g).ok())
            .and_then(|g| {
                let j = g.labels.iter().position(|l| l.ends_with("force_vy"))?;
                Some(heel_strikes(&g.time_s, &col(&g, j), 20.0))
            })
            .unwrap_or_default();
        let cond = o.job.condition.clone().unwrap_or_else(|| "default".into());
        for w in wanted {
            let Some(j) = tau.column(w) else { continue };
            let y = col(&tau, j);
            let p = panels.entry(w).or_insert_with(|| Panel { title: w.trim_end_matches("_moment").replace('_', " "), y_label: "moment (N·m)".into(), ..Default::default() });
            let mut s = match cycle_mean_sd(&tau.time_s, &y, &strikes) {
                Some((m, sd, n)) => {
                    normalised = true;
                    let label = if n > 1 { format!("{cond} (mean ± SD, {n} cycles)") } else { format!("{cond} (1 cycle)") };
                    let mut s = Series::new(label, (0..=100).map(f64::from).collect(), m);
                    s.band = Some(sd);
                    s
                }
                None => Series::new(cond.clone(), tau.time_s.clone(), y),
            };
            s.dashed = p.series.len() % 2 == 1;
            p.series.push(s);
        }
    }
    if panels.is_empty() {
        return Ok(None);
    }
    let mut f = Figure::new(format!("{trial}: joint moments by condition"));
    for (_, mut p) in panels {
        p.x_label = if normalised { "gait cycle (%)".into() } else { "time (s)".into() };
        f.panels.push(p);
    }
    let stem = study.output_root.join(format!("{trial}_conditions_moments{tag}"));
    f.write_svg_png(&stem)?;
    Ok(Some(stem.with_extension("png")))
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Table 8 of seed paper 001, for any study with muscle groups: the RMS
/// muscle force of each group per job, jobs ranked by the sum over groups
/// (most muscle engagement first), as `group_rms.csv` and `group_rms.md`.
/// Returns the Markdown table, or `None` when no job has group RMS values.
pub fn write_group_rms(study: &Study, summary: &Summary, tag: &str) -> anyhow::Result<Option<String>> {
    const P: &str = "so_group_rms_force_n_";
    let cols: Vec<(usize, String)> = summary.header.iter().enumerate().filter_map(|(j, h)| h.strip_prefix(P).map(|g| (j, g.to_string()))).collect();
    if cols.is_empty() {
        return Ok(None);
    }
    let mut rows: Vec<(String, Vec<Option<f64>>, f64)> = summary
        .rows
        .iter()
        .filter(|r| r[3].starts_with("ok"))
        .map(|r| {
            let v: Vec<Option<f64>> = cols.iter().map(|(j, _)| r[*j].parse::<f64>().ok()).collect();
            let total = v.iter().flatten().sum::<f64>();
            (r[0].clone(), v, total)
        })
        .filter(|(_, v, _)| v.iter().any(|x| x.is_some()))
        .collect();
    if rows.is_empty() {
        return Ok(None);
    }
    rows.sort_by(|a, b| b.2.total_cmp(&a.2));
    let mut csv = format!("rank,job,{}\n", cols.iter().map(|(_, g)| g.clone()).collect::<Vec<_>>().join(","));
    let mut md = format!("| rank | job | {} |\n|---|---|{}\n", cols.iter().map(|(_, g)| format!("{g} RMS (N)")).collect::<Vec<_>>().join(" | "), "---|".repeat(cols.len()));
    for (k, (job, v, _)) in rows.iter().enumerate() {
        let cells: Vec<String> = v.iter().map(|x| x.map(|x| format!("{x:.2}")).unwrap_or_default()).collect();
        csv.push_str(&format!("{},{job},{}\n", k + 1, cells.join(",")));
        md.push_str(&format!("| {} | {job} | {} |\n", k + 1, cells.join(" | ")));
    }
    sinew_io::write_atomic(&study.output_root.join(format!("group_rms{tag}.csv")), csv.as_bytes())?;
    sinew_io::write_atomic(&study.output_root.join(format!("group_rms{tag}.md")), md.as_bytes())?;
    Ok(Some(md))
}

/// The mechanism comparison of every job that ran the `mechanism` stage
/// (seed paper 001, sections 3.2–3.4), as `mechanisms.csv` and
/// `mechanisms.md`. Returns the Markdown table, or `None` without such jobs.
pub fn write_mechanisms(study: &Study, summary: &Summary, tag: &str) -> anyhow::Result<Option<String>> {
    let col = |name: &str| summary.header.iter().position(|h| h == name);
    let Some(fx) = col("mech_exo_frechet_mm") else { return Ok(None) };
    let get = |r: &[String], name: &str| col(name).and_then(|j| r[j].parse::<f64>().ok());
    let peak = |r: &[String], prefix: &str| {
        summary
            .header
            .iter()
            .enumerate()
            .filter(|(_, h)| h.starts_with(prefix))
            .filter_map(|(j, h)| r[j].parse::<f64>().ok().map(|v| (h[prefix.len()..].to_string(), v)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    };
    let threshold = study.spec.mechanism.as_ref().map(|m| m.threshold_nm).unwrap_or(40.0);
    let mut csv = String::from("job,exo_max_peak_nm,exo_max_peak_joint,ee_max_peak_nm,ee_max_peak_joint,exo_joints_over_threshold,ee_joints_over_threshold,exo_frechet_mm,ee_frechet_mm,exo_r2_pooled,ee_r2_pooled,gh_excursion_mm,ee_max_hand_force_n\n");
    let mut md = format!(
        "| job | exoskeleton largest peak (N·m) | end-effector largest peak (N·m) | joints > {threshold} N·m exo / end-effector | Fréchet exo / end-effector (mm) | R² exo / end-effector | glenohumeral excursion (mm) | largest hand force (N) |\n|---|---|---|---|---|---|---|---|\n"
    );
    let mut any = false;
    for r in summary.rows.iter().filter(|r| r[3].starts_with("ok") && r[fx].parse::<f64>().is_ok()) {
        any = true;
        let (px, pe) = (peak(r, "mech_exo_peak_abs_nm_"), peak(r, "mech_ee_peak_abs_nm_"));
        let v = |n: &str| get(r, n).map(|x| format!("{x}")).unwrap_or_default();
        let pk = |p: &Option<(String, f64)>| p.as_ref().map(|(c, x)| (format!("{x}"), c.clone())).unwrap_or_default();
        let ((pxv, pxc), (pev, pec)) = (pk(&px), pk(&pe));
        let _ = writeln!(
            csv,
            "{},{pxv},{pxc},{pev},{pec},{},{},{},{},{},{},{},{}",
            r[0],
            v("mech_exo_joints_over_threshold"),
            v("mech_ee_joints_over_threshold"),
            v("mech_exo_frechet_mm"),
            v("mech_ee_frechet_mm"),
            v("mech_exo_r2_pooled"),
            v("mech_ee_r2_pooled"),
            v("mech_gh_excursion_mm"),
            v("mech_ee_max_hand_force_n")
        );
        let f = |n: &str, d: usize| get(r, n).map(|x| format!("{x:.d$}")).unwrap_or_default();
        let pm = |p: &Option<(String, f64)>| p.as_ref().map(|(c, x)| format!("{x:.2} ({c})")).unwrap_or_default();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} / {} | {} / {} | {} / {} | {} | {} |",
            r[0],
            pm(&px),
            pm(&pe),
            f("mech_exo_joints_over_threshold", 0),
            f("mech_ee_joints_over_threshold", 0),
            f("mech_exo_frechet_mm", 2),
            f("mech_ee_frechet_mm", 2),
            f("mech_exo_r2_pooled", 5),
            f("mech_ee_r2_pooled", 5),
            f("mech_gh_excursion_mm", 1),
            f("mech_ee_max_hand_force_n", 1)
        );
    }
    if !any {
        return Ok(None);
    }
    sinew_io::write_atomic(&study.output_root.join(format!("mechanisms{tag}.csv")), csv.as_bytes())?;
    sinew_io::write_atomic(&study.output_root.join(format!("mechanisms{tag}.md")), md.as_bytes())?;
    Ok(Some(md))
}

/// Every Markdown table of `md` (runs of lines starting with `|`) as an
/// HTML table; bold markers dropped.
fn md_table_html(h: &mut String, md: &str) {
    let lines: Vec<&str> = md.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        if !lines[i].starts_with('|') {
            i += 1;
            continue;
        }
        h.push_str("<table>");
        let mut k = 0;
        while i < lines.len() && lines[i].starts_with('|') {
            if k != 1 {
                let cells: Vec<&str> = lines[i].trim_matches('|').split('|').map(str::trim).collect();
                let tag = if k == 0 { "th" } else { "td" };
                h.push_str("<tr>");
                for c in cells {
                    let _ = write!(h, "<{tag}>{}</{tag}>", esc(c.trim_matches('*')));
                }
                h.push_str("</tr>");
            }
            k += 1;
            i += 1;
        }
        h.push_str("</table>");
    }
}

/// Write `report.html` for the study (`report<tag>.html`, and every other
/// study-level file with the same suffix: a shard writes `_shard_K_of_N`);
/// returns its path.
pub fn write_study_report(study: &Study, outcomes: &[JobOutcome], summary: &Summary, tag: &str) -> anyhow::Result<PathBuf> {
    let mut by_trial: BTreeMap<&str, Vec<&JobOutcome>> = BTreeMap::new();
    for o in outcomes {
        by_trial.entry(o.job.trial.as_str()).or_default().push(o);
    }
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>Sinew study {}</title><style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto}}table{{border-collapse:collapse;font-size:13px}}td,th{{border:1px solid #ccc;padding:3px 6px}}img{{max-width:100%}}.failed{{color:#b00}}</style></head><body>",
        esc(&study.spec.name)
    );
    let _ = write!(h, "<h1>Study “{}”</h1><p>Study file: <code>{}</code>. Sinew {}.</p>", esc(&study.spec.name), esc(&study.file.display().to_string()), env!("CARGO_PKG_VERSION"));
    let _ = write!(h, "<h2>Jobs</h2><table><tr><th>job</th><th>status</th><th>time (s)</th><th>stages</th></tr>");
    for o in outcomes {
        let (status, secs, stages) = match &o.outcome {
            Outcome::Done(m) | Outcome::Skipped(m) => (
                if matches!(o.outcome, Outcome::Skipped(_)) { "ok (resumed)".to_string() } else { "ok".to_string() },
                format!("{:.3}", m.total_seconds),
                m.stages.iter().map(|s| format!("{} {} frames {:.3} s", s.stage, s.frames, s.seconds)).collect::<Vec<_>>().join("; "),
            ),
            Outcome::Failed(e) => (format!("<span class=\"failed\">failed: {}</span>", esc(e)), String::new(), String::new()),
        };
        let _ = write!(h, "<tr><td><a href=\"{0}/manifest.json\">{0}</a></td><td>{status}</td><td>{secs}</td><td>{1}</td></tr>", esc(&o.job.name), esc(&stages));
    }
    h.push_str("</table>");
    for (trial, jobs) in &by_trial {
        let _ = write!(h, "<h2>Trial {}</h2>", esc(trial));
        if jobs.len() > 1 {
            if let Some(p) = conditions_figure(study, trial, jobs, tag)? {
                let name = p.file_name().unwrap_or_default().to_string_lossy().into_owned();
                let _ = write!(h, "<h3>Conditions compared</h3><p><img src=\"{name}\" alt=\"{}\"></p>", esc(trial));
            }
        }
        for o in jobs {
            if matches!(o.outcome, Outcome::Failed(_)) {
                continue;
            }
            let _ = write!(h, "<h3>{}</h3>", esc(&o.job.name));
            for kind in ["angles", "moments", "muscle_forces", "mechanism_torques", "mechanism_paths"] {
                let f = format!("{}_{kind}.png", o.job.trial);
                if o.dir.join(&f).exists() {
                    let _ = write!(h, "<p><img src=\"{}/{f}\" alt=\"{kind}\"></p>", esc(&o.job.name));
                }
            }
        }
    }
    if let Some(md) = write_group_rms(study, summary, tag)? {
        let _ = write!(h, "<h2>Muscle-group RMS forces, jobs ranked by engagement</h2><p><a href=\"group_rms{tag}.csv\">group_rms{tag}.csv</a></p>");
        md_table_html(&mut h, &md);
    }
    if let Some(md) = write_mechanisms(study, summary, tag)? {
        let _ = write!(h, "<h2>Exoskeleton vs end-effector</h2><p>Passive arm; per-job details in <code>&lt;job&gt;/&lt;trial&gt;_mechanisms.md</code>. <a href=\"mechanisms{tag}.csv\">mechanisms{tag}.csv</a></p>");
        md_table_html(&mut h, &md);
    }
    if study.spec.reports.iter().any(|r| r == "paper001") {
        let vs = crate::commands::paper_report::write(study, summary, tag)?;
        let md = std::fs::read_to_string(&vs).unwrap_or_default();
        let _ = write!(h, "<h2>Seed paper 001: claims beside this study</h2><p><a href=\"paper001_vs_study{tag}.md\">paper001_vs_study{tag}.md</a>, the paper's tables recomputed: <a href=\"paper001_tables{tag}.md\">paper001_tables{tag}.md</a></p>");
        md_table_html(&mut h, &md);
        for trial in ["elbow_flexion", "horizontal_abduction_adduction", "vertical_abduction_adduction", "flexion_extension"] {
            let f = format!("paper001_table8_{trial}{tag}.png");
            if study.output_root.join(&f).exists() {
                let _ = write!(h, "<p><img src=\"{f}\" alt=\"Table 8 vs this study: {trial}\"></p>");
            }
        }
    }
    let _ = write!(h, "<h2>Summary</h2><p><a href=\"summary{tag}.csv\">summary{tag}.csv</a></p><table><tr>");
    for c in &summary.header {
        let _ = write!(h, "<th>{}</th>", esc(c));
    }
    h.push_str("</tr>");
    for r in &summary.rows {
        h.push_str("<tr>");
        for v in r {
            let shown = v.parse::<f64>().map(|x| format!("{x:.4}")).unwrap_or_else(|_| v.clone());
            let _ = write!(h, "<td>{}</td>", esc(&shown));
        }
        h.push_str("</tr>");
    }
    h.push_str("</table></body></html>\n");
    let path = study.output_root.join(format!("report{tag}.html"));
    sinew_io::write_atomic(&path, h.as_bytes())?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_rms_ranks_jobs_by_total_engagement() {
        let dir = std::env::temp_dir().join(format!("sinew-grouprms-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let text = format!("name = \"g\"\noutput_dir = \"{}\"\n[models.m]\nfile = \"m.osim\"\n[[trials]]\nname = \"a\"\nmodel = \"m\"\nmarkers = \"a.trc\"\n", dir.display());
        let study = Study::parse(&text, &dir.join("s.toml")).unwrap();
        std::fs::create_dir_all(&study.output_root).unwrap();
        let h = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let summary = Summary {
            header: h(&["job", "trial", "condition", "status", "seconds", "error", "so_group_rms_force_n_arm", "so_group_rms_force_n_hand"]),
            rows: vec![
                h(&["slow", "slow", "", "ok", "1", "", "10", "1"]),
                h(&["bad", "bad", "", "failed", "", "x", "", ""]),
                h(&["fast", "fast", "", "ok", "1", "", "20", "2"]),
            ],
        };
        let md = write_group_rms(&study, &summary, "").unwrap().unwrap();
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines[2], "| 1 | fast | 20.00 | 2.00 |");
        assert_eq!(lines[3], "| 2 | slow | 10.00 | 1.00 |");
        assert_eq!(lines.len(), 4, "failed jobs are left out");
        assert!(study.output_root.join("group_rms.csv").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
