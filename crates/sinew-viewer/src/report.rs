//! A study's report page: quality flags first (each linking to its frame),
//! the 3D view of every job with its charts, then per model the gait-cycle
//! figures (joint angles, joint moments in N·m/kg and N·m, muscle forces by
//! muscle group; conditions overlaid, left and right side by side), then the
//! caller's sections (tables). Figures are also written as SVG and PNG.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::ViewerError;
use crate::capture::Table;
use crate::encode::EncodedScene;
use crate::figures::{CycleSource, cycle_figure, muscle_group_rows};
use crate::page::{Page, Section, esc};
use crate::quality::QualityFlag;

/// One job's results as the report needs them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JobReport {
    /// The job's name (also its scene's id).
    pub id: String,
    pub trial: String,
    pub condition: String,
    /// Jobs with the same group share figures (e.g. the model's name).
    pub group: String,
    /// Body mass for N·m/kg (the subject's, without carried loads), kg.
    pub body_mass_kg: f64,
    pub scene: Option<EncodedScene>,
    /// Joint angles, deg (columns: coordinate names).
    pub angles_deg: Option<Table>,
    /// Joint moments, N·m (columns: coordinate names).
    pub moments_nm: Option<Table>,
    /// Muscle forces, N (columns: muscle names).
    pub muscle_forces_n: Option<Table>,
    pub strikes_right_s: Vec<f64>,
    pub strikes_left_s: Vec<f64>,
    pub flags: Vec<QualityFlag>,
    /// The checks that ran on this job (said when none flagged).
    pub checks: Vec<String>,
}

/// The whole study page.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudyReport {
    pub title: String,
    pub intro_html: String,
    pub jobs: Vec<JobReport>,
    /// (group, muscles) as the study defines them.
    pub muscle_groups: Vec<(String, Vec<String>)>,
    /// Sections after the figures (tables, links).
    pub sections: Vec<Section>,
    /// Scenes are embedded until their JSON reaches this many bytes; the
    /// rest get their own page in `views/`.
    pub max_embedded_bytes: usize,
}

/// What [`StudyReport::write`] produced.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Written {
    pub html: String,
    /// Figure files written (SVG and PNG).
    pub figures: Vec<PathBuf>,
    /// Separate view pages (scenes over the embedding budget): (path, HTML).
    pub views: Vec<(PathBuf, String)>,
}

fn source(j: &JobReport, t: &Table) -> CycleSource {
    CycleSource {
        job: j.id.clone(),
        trial: j.trial.clone(),
        condition: j.condition.clone(),
        times_s: t.times_s.clone(),
        columns: t.names.iter().enumerate().map(|(k, n)| (n.clone(), t.rows.iter().map(|r| r[k]).collect())).collect(),
        strikes_right: j.strikes_right_s.clone(),
        strikes_left: j.strikes_left_s.clone(),
    }
}

fn union_names<'a>(tables: impl Iterator<Item = &'a Table>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for t in tables {
        for n in &t.names {
            if !out.contains(n) {
                out.push(n.clone());
            }
        }
    }
    out
}

fn file_stem(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect()
}

impl StudyReport {
    /// Build the page and write its figures under `dir/figures/`. The
    /// caller writes the returned HTML (and view pages) where it wants.
    pub fn write(mut self, dir: &Path) -> Result<Written, ViewerError> {
        let mut written = Written::default();
        let mut before = Vec::new();
        // ---- quality flags
        let mut h = String::from("<ul class=\"flags\">");
        for j in &self.jobs {
            if j.flags.is_empty() {
                if !j.checks.is_empty() {
                    let _ = write!(h, "<li class=\"flag-ok\"><b>{}</b>: no flags ({} checked)</li>", esc(&j.id), esc(&j.checks.join(", ")));
                }
                continue;
            }
            for f in &j.flags {
                let link = if j.scene.is_some() { format!(" — <a href=\"{}\">view the worst frame</a>", esc(&f.href())) } else { String::new() };
                let _ = write!(h, "<li class=\"flag-warn\"><b>{}</b>: {}{link}</li>", esc(&j.id), esc(&f.message));
            }
        }
        h.push_str("</ul><p class=\"muted\">Thresholds: RMS marker error 2 cm, pelvis residual force 5 % of body weight (Hicks et al. 2015); unmet demand: a static-optimisation frame whose joint moments the muscles and reserves could not produce.</p>");
        before.push(Section { id: "quality".into(), title: "Quality checks".into(), html: h });
        // ---- scenes (embedded up to the budget)
        let budget = if self.max_embedded_bytes == 0 { 40 << 20 } else { self.max_embedded_bytes };
        let mut used = 0usize;
        let mut scenes = Vec::new();
        let mut linked = Vec::new();
        for j in self.jobs.iter_mut() {
            // The scenes move to the page (the flags above were linked).
            let Some(s) = j.scene.take() else { continue };
            let size = s.json.len();
            if scenes.is_empty() || used + size <= budget {
                used += size;
                scenes.push(s);
            } else {
                let rel = format!("views/{}.html", file_stem(&j.id));
                linked.push((s.title.clone(), rel.clone()));
                written.views.push((dir.join(&rel), crate::page::viewer_page(&format!("{}: {}", self.title, s.title), s)));
            }
        }
        // ---- figures per group
        let mut after = Vec::new();
        let mut groups: Vec<&str> = Vec::new();
        for j in &self.jobs {
            if !groups.contains(&j.group.as_str()) {
                groups.push(&j.group);
            }
        }
        let fig_dir = dir.join("figures");
        for g in groups {
            let jobs: Vec<&JobReport> = self.jobs.iter().filter(|j| j.group == g).collect();
            let mut html = String::new();
            let conds: Vec<&str> = jobs.iter().map(|j| j.condition.as_str()).fold(Vec::new(), |mut v, c| {
                if !v.contains(&c) {
                    v.push(c);
                }
                v
            });
            let trials: Vec<&str> = jobs.iter().map(|j| j.trial.as_str()).fold(Vec::new(), |mut v, c| {
                if !v.contains(&c) {
                    v.push(c);
                }
                v
            });
            let _ = write!(
                html,
                "<p>Trials: {}. Conditions: {} (first solid, second dashed; bands: ± 1 SD over the gait cycles). Each side normalised to its own heel strikes (vertical ground force rising through 20 N).</p>",
                esc(&trials.join(", ")),
                esc(&conds.join(", "))
            );
            let mut figures: Vec<(String, sinew_plot::Figure)> = Vec::new();
            let pick = |f: fn(&JobReport) -> Option<&Table>| -> Vec<CycleSource> { jobs.iter().filter_map(|j| f(j).map(|t| source(j, t))).collect() };
            let angles = pick(|j| j.angles_deg.as_ref());
            let names = union_names(jobs.iter().filter_map(|j| j.angles_deg.as_ref()));
            if let Some(f) = cycle_figure(&format!("{g}: joint angles"), "angle (deg)", &angles, &names, &|_| 1.0) {
                figures.push(("angles".into(), f));
            }
            let moments = pick(|j| j.moments_nm.as_ref());
            let names = union_names(jobs.iter().filter_map(|j| j.moments_nm.as_ref()));
            let mass = |s: &CycleSource| jobs.iter().find(|j| j.id == s.job).map(|j| j.body_mass_kg).filter(|m| *m > 0.0).map(|m| 1.0 / m).unwrap_or(f64::NAN);
            if let Some(f) = cycle_figure(&format!("{g}: joint moments per body mass"), "moment (N·m/kg)", &moments, &names, &mass) {
                figures.push(("moments_per_kg".into(), f));
            }
            if let Some(f) = cycle_figure(&format!("{g}: joint moments"), "moment (N·m)", &moments, &names, &|_| 1.0) {
                figures.push(("moments".into(), f));
            }
            let forces = pick(|j| j.muscle_forces_n.as_ref());
            let names = union_names(jobs.iter().filter_map(|j| j.muscle_forces_n.as_ref()));
            for (gi, (group, members)) in muscle_group_rows(&self.muscle_groups, &names).into_iter().enumerate() {
                if let Some(f) = cycle_figure(&format!("{g}: muscle forces, {group}"), "force (N)", &forces, &members, &|_| 1.0) {
                    figures.push((format!("muscle_forces_{gi}_{}", file_stem(&group)), f));
                }
            }
            if !figures.is_empty() {
                std::fs::create_dir_all(&fig_dir).map_err(|source| ViewerError::Folder { path: fig_dir.clone(), source })?;
            }
            // Drawn in parallel (on the current rayon pool), placed in order.
            use rayon::prelude::*;
            let drawn: Vec<Result<(String, String, PathBuf, PathBuf), ViewerError>> = figures
                .par_iter()
                .map(|(kind, f)| {
                    let stem = fig_dir.join(format!("{}_{kind}", file_stem(g)));
                    let (inline, svg, png) = f.write_svg_png_text(&stem)?;
                    Ok((f.title.clone(), inline, svg, png))
                })
                .collect();
            for d in drawn {
                let (title, inline_svg, svg, png) = d?;
                let rel = |p: &Path| p.strip_prefix(dir).unwrap_or(p).to_string_lossy().replace('\\', "/");
                let _ = write!(
                    html,
                    "<div class=\"fig\"><h3>{}</h3>{}<p class=\"muted\"><a href=\"{}\">SVG</a> · <a href=\"{}\">PNG</a></p></div>",
                    esc(&title),
                    inline_svg,
                    esc(&rel(&svg)),
                    esc(&rel(&png))
                );
                written.figures.push(svg);
                written.figures.push(png);
            }
            after.push(Section { id: format!("figures-{}", file_stem(g)), title: format!("Per gait cycle: {g}"), html });
        }
        after.extend(self.sections);
        written.html = Page { title: self.title, intro_html: self.intro_html, before, scenes, linked_views: linked, after }.render();
        Ok(written)
    }
}

/// Peak joint moments of every job: |τ| in N·m and N·m/kg per coordinate,
/// with the time of the peak linking to that frame in the view.
pub fn peak_moments_table(jobs: &[JobReport]) -> crate::tables::SortableTable {
    use crate::tables::{Cell, SortableTable};
    let mut t = SortableTable {
        id: "peak-moments".into(),
        header: ["job", "condition", "coordinate", "peak |moment| (N·m)", "peak (N·m/kg)", "at (s)"].map(String::from).to_vec(),
        rows: Vec::new(),
    };
    for j in jobs {
        let Some(m) = &j.moments_nm else { continue };
        for (k, name) in m.names.iter().enumerate() {
            let Some((time, v)) =
                m.times_s.iter().zip(&m.rows).map(|(t, r)| (*t, r[k].abs())).filter(|(_, v)| v.is_finite()).max_by(|a, b| a.1.total_cmp(&b.1))
            else {
                continue;
            };
            let at = Cell::number(time, 3);
            let at = if j.scene.is_some() { at.link(format!("#view={}&t={time:.4}", j.id)) } else { at };
            t.rows.push(vec![
                Cell::text(&j.id),
                Cell::text(&j.condition),
                Cell::text(name),
                Cell::number(v, 1),
                Cell::number(if j.body_mass_kg > 0.0 { v / j.body_mass_kg } else { f64::NAN }, 3),
                at,
            ]);
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    fn job(id: &str, condition: &str, frames: usize) -> JobReport {
        let t: Vec<f64> = (0..frames).map(|i| i as f64 * 0.01).collect();
        let moments = Table { times_s: t.clone(), names: vec!["knee_angle_r".into()], rows: t.iter().map(|x| vec![-40.0 * (6.0 * x).sin()]).collect() };
        JobReport {
            id: id.into(),
            trial: "walk".into(),
            condition: condition.into(),
            group: "gait".into(),
            body_mass_kg: 80.0,
            scene: Some(EncodedScene::new(&Scene { id: id.into(), title: id.into(), times_s: t, ..Default::default() })),
            moments_nm: Some(moments),
            strikes_right_s: vec![0.1, 1.1, 2.1],
            ..Default::default()
        }
    }

    #[test]
    fn scenes_over_budget_get_their_own_page_and_figures_are_written() {
        let dir = std::env::temp_dir().join(format!("sinew-viewer-report-{}", std::process::id()));
        let report =
            StudyReport { title: "s".into(), jobs: vec![job("a", "unloaded", 250), job("b", "loaded", 250)], max_embedded_bytes: 10, ..Default::default() };
        let w = report.write(&dir).unwrap();
        assert_eq!(w.views.len(), 1, "the first scene is always embedded, the second is over budget");
        assert!(w.views[0].0.ends_with("views/b.html") && w.views[0].1.contains("id=\"sw-data\""));
        assert!(w.html.contains("href=\"views/b.html\""));
        // Moments: N·m/kg and N·m figures, each SVG + PNG.
        assert_eq!(w.figures.len(), 4);
        assert!(w.figures.iter().all(|p| p.exists()));
        assert!(w.html.contains("knee angle (right)") && w.html.contains("unloaded: mean ± SD, 2 cycles") && w.html.contains("moment (N·m/kg)"));
        // Peaks: 40 N·m = 0.5 N·m/kg, linked to its frame.
        let peaks = peak_moments_table(&[job("a", "unloaded", 250)]);
        assert_eq!(peaks.rows.len(), 1);
        let r = &peaks.rows[0];
        assert!((r[3].value.unwrap() - 40.0).abs() < 0.05 && (r[4].value.unwrap() - 0.5).abs() < 1e-3);
        assert_eq!(r[5].href.as_deref(), Some(format!("#view=a&t={:.4}", r[5].value.unwrap()).as_str()));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
