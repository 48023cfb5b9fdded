//! Plots of each job's results and the study's HTML report.
//!
//! Per job (in its folder): joint angles (IK), joint moments (ID) and muscle
//! forces (SO) against time, as SVG and PNG. Per study: `report.html`, built
//! by `sinew_viewer` from the jobs' files (read in [`crate::job_view`]):
//! quality flags, the 3D view of every job, gait-cycle figures (also in
//! `figures/`), the jobs, peaks, group-RMS and summary tables, and the
//! sections of the registered [`crate::ReportExtension`]s.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use sinew_io::storage::StorageTable;
use sinew_model::{Model, MotionType};
use sinew_plot::{Figure, Panel, Series};

use crate::PipelineError;
use crate::batch::{JobOutcome, Outcome};
use crate::extension::Registry;
use crate::study::Study;
use crate::summary::Summary;

fn read_opt(p: &Path) -> Option<StorageTable> {
    p.exists().then(|| sinew_io::storage::read(p).ok()).flatten()
}

fn col(t: &StorageTable, j: usize) -> Vec<f64> {
    t.data.iter().map(|r| r[j]).collect()
}

/// Angles, moments and muscle-force figures of one job.
pub fn write_job_plots(model: &Model, dir: &Path, stem: &str) -> Result<(), PipelineError> {
    if let Some(q) = read_opt(&dir.join(format!("{stem}_ik.mot"))) {
        let mut p = Panel { title: "joint angles (IK)".into(), x_label: "time (s)".into(), y_label: "angle (deg)".into(), ..Default::default() };
        for (j, l) in q.labels.iter().enumerate() {
            let rot = model.coordinate_index(l).map(|c| model.coordinates()[c].motion_type == MotionType::Rotational).unwrap_or(false);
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
            let is_muscle = model.forces().iter().any(|f| &f.name == l && f.type_name.contains("Muscle"));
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

pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// For any study with muscle groups: the RMS
/// muscle force of each group per job, jobs ranked by the sum over groups
/// (most muscle engagement first), as `group_rms.csv` and `group_rms.md`.
/// Returns the Markdown table, or `None` when no job has group RMS values.
pub fn write_group_rms(study: &Study, summary: &Summary, tag: &str) -> Result<Option<String>, PipelineError> {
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
    let mut md = format!(
        "| rank | job | {} |\n|---|---|{}\n",
        cols.iter().map(|(_, g)| format!("{g} RMS (N)")).collect::<Vec<_>>().join(" | "),
        "---|".repeat(cols.len())
    );
    for (k, (job, v, _)) in rows.iter().enumerate() {
        let cells: Vec<String> = v.iter().map(|x| x.map(|x| format!("{x:.2}")).unwrap_or_default()).collect();
        csv.push_str(&format!("{},{job},{}\n", k + 1, cells.join(",")));
        md.push_str(&format!("| {} | {job} | {} |\n", k + 1, cells.join(" | ")));
    }
    sinew_io::write_atomic(&study.output_root.join(format!("group_rms{tag}.csv")), csv.as_bytes())?;
    sinew_io::write_atomic(&study.output_root.join(format!("group_rms{tag}.md")), md.as_bytes())?;
    Ok(Some(md))
}

/// Every Markdown table of `md` (runs of lines starting with `|`) as an
/// HTML table; bold markers dropped.
pub fn md_table_html(h: &mut String, md: &str) {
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

/// Write `report.html` for the study (quality flags, the 3D view of every
/// job, gait-cycle figures and sortable tables: `sinew_viewer::report`);
/// returns its path. Every study-level file carries `tag` before its
/// extension (a shard writes `report_shard_K_of_N.html`, …).
pub fn write_study_report(study: &Study, outcomes: &[JobOutcome], summary: &Summary, tag: &str, registry: &Registry) -> Result<PathBuf, PipelineError> {
    use sinew_viewer::tables::{Cell, SortableTable};
    let root = &study.output_root;
    use rayon::prelude::*;
    let th = sinew_viewer::quality::QualityThresholds::default();
    // Each finished job's part of the page (its 3D scene encoded, its curves
    // and flags), built in parallel on the current rayon pool (the run's
    // threads) and kept in job order.
    let shown: Vec<&JobOutcome> = outcomes.iter().filter(|o| !matches!(o.outcome, Outcome::Failed(_))).collect();
    let models = crate::job_view::ModelCache::load(shown.iter().map(|o| o.job.model.file.as_path()));
    let parts: Vec<Result<sinew_viewer::report::JobReport, String>> = shown
        .par_iter()
        .map(|o| match models.get(&o.job.model.file) {
            Some(Ok(entry)) => crate::job_view::job_report(&o.job, &o.dir, entry, &th).map_err(|e| format!("{e:#}")),
            Some(Err(e)) => Err(e.to_string()),
            None => Err("its model was not loaded".to_string()),
        })
        .collect();
    drop(models);
    let mut jobs = Vec::new();
    let mut notes = String::new();
    for (o, part) in shown.iter().zip(parts) {
        match part {
            Ok(j) => jobs.push(j),
            Err(e) => {
                let _ = write!(notes, "<li>{}: not shown: {}</li>", esc(&o.job.name), esc(&e));
            }
        }
    }
    let mut sections = Vec::new();
    // Jobs.
    let mut t = SortableTable { id: "jobs".into(), header: ["job", "status", "time (s)", "stages", "plots"].map(String::from).to_vec(), rows: Vec::new() };
    for o in outcomes {
        let (status, secs, stages) = match &o.outcome {
            Outcome::Done(m) | Outcome::Skipped(m) => (
                if matches!(o.outcome, Outcome::Skipped(_)) { "ok (resumed)".to_string() } else { "ok".to_string() },
                Cell::number(m.total_seconds, 3),
                m.stages.iter().map(|s| format!("{} {} frames {:.3} s", s.stage, s.frames, s.seconds)).collect::<Vec<_>>().join("; "),
            ),
            Outcome::Failed(e) => (format!("failed: {e}"), Cell::default(), String::new()),
        };
        let kinds = ["angles", "moments", "muscle_forces"].into_iter().chain(registry.stages().flat_map(|s| s.plot_kinds().iter().copied()));
        let plots: Vec<&str> = kinds.filter(|k| o.dir.join(format!("{}_{k}.png", o.job.trial)).exists()).collect();
        let plots = Cell::text(plots.join(", ")).link(format!("{}/", o.job.name));
        t.rows.push(vec![Cell::text(&o.job.name).link(format!("{}/manifest.json", o.job.name)), Cell::text(status), secs, Cell::text(stages), plots]);
    }
    let mut html = t.to_html();
    if !notes.is_empty() {
        let _ = write!(html, "<ul>{notes}</ul>");
    }
    sections.push(sinew_viewer::Section { id: "jobs".into(), title: "Jobs".into(), html });
    // Peak joint moments.
    let peaks = sinew_viewer::report::peak_moments_table(&jobs);
    if !peaks.rows.is_empty() {
        sections.push(sinew_viewer::Section { id: "peaks".into(), title: "Peak joint moments".into(), html: peaks.to_html() });
    }
    if let Some(md) = write_group_rms(study, summary, tag)? {
        let mut h = format!("<p>Han, Feng & Zhu's Table 8 measure; <a href=\"group_rms{tag}.csv\">group_rms{tag}.csv</a>. Click a column to sort.</p>");
        h.push_str(&md_sortable(&md, "group-rms").to_html());
        sections.push(sinew_viewer::Section { id: "group-rms".into(), title: "Muscle-group RMS forces, jobs ranked by engagement".into(), html: h });
    }
    let cx = crate::extension::ReportContext { study, outcomes, summary, tag };
    for ext in registry.reports() {
        sections.extend(ext.sections(&cx)?);
    }
    if let Some(md) = crate::stages::analyze::peaks_markdown(summary) {
        sinew_io::write_atomic(&study.output_root.join(format!("joint_reactions{tag}.md")), md.as_bytes())?;
        let mut h = format!(
            "<p>Peak resultant joint reactions from the SO forces (JointReaction); <a href=\"joint_reactions{tag}.md\">joint_reactions{tag}.md</a>. Click a column to sort.</p>"
        );
        h.push_str(&md_sortable(&md, "joint-reactions").to_html());
        sections.push(sinew_viewer::Section { id: "joint-reactions".into(), title: "Joint reaction peaks".into(), html: h });
    }
    let mut t = SortableTable { id: "summary".into(), header: summary.header.clone(), rows: Vec::new() };
    for r in &summary.rows {
        t.rows.push(
            r.iter()
                .map(|v| v.parse::<f64>().map(|x| Cell { text: format!("{x:.4}"), value: Some(x), href: None }).unwrap_or_else(|_| Cell::text(v)))
                .collect(),
        );
    }
    sections.push(sinew_viewer::Section {
        id: "summary".into(),
        title: "Summary".into(),
        html: format!("<p><a href=\"summary{tag}.csv\">summary{tag}.csv</a></p>{}", t.to_html()),
    });
    let report = sinew_viewer::report::StudyReport {
        title: format!("Study “{}”", study.spec.name),
        intro_html: format!("<p>Study file: <code>{}</code>. Sinew {}.</p>", esc(&study.file.display().to_string()), env!("CARGO_PKG_VERSION")),
        jobs,
        muscle_groups: study.spec.muscle_groups.iter().map(|(g, m)| (g.clone(), m.clone())).collect(),
        sections,
        max_embedded_bytes: 0,
    };
    let written = report.write(root)?;
    for (p, html) in &written.views {
        sinew_io::write_atomic(p, html.as_bytes())?;
    }
    let path = root.join(format!("report{tag}.html"));
    sinew_io::write_atomic(&path, written.html.as_bytes())?;
    Ok(path)
}

/// A Markdown table (header, rule, rows) as a sortable table; numeric
/// cells sort by value.
pub fn md_sortable(md: &str, id: &str) -> sinew_viewer::tables::SortableTable {
    use sinew_viewer::tables::Cell;
    let cells = |l: &str| l.trim().trim_matches('|').split('|').map(|c| c.trim().trim_matches('*').to_string()).collect::<Vec<String>>();
    let lines: Vec<&str> = md.lines().filter(|l| l.starts_with('|')).collect();
    let header = lines.first().map(|l| cells(l)).unwrap_or_default();
    let rows = lines
        .iter()
        .skip(2)
        .map(|l| {
            cells(l)
                .into_iter()
                .map(|c| match c.parse::<f64>() {
                    Ok(v) => Cell { text: c, value: Some(v), href: None },
                    Err(_) => Cell::text(c),
                })
                .collect()
        })
        .collect();
    sinew_viewer::tables::SortableTable { id: id.into(), header, rows }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_rms_ranks_jobs_by_total_engagement() {
        let dir = std::env::temp_dir().join(format!("sinew-grouprms-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let text = format!(
            "name = \"g\"\noutput_dir = \"{}\"\n[models.m]\nfile = \"m.osim\"\n[[trials]]\nname = \"a\"\nmodel = \"m\"\nmarkers = \"a.trc\"\n",
            dir.display()
        );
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
