//! The `mechanism` stage of a study and its report table, as extensions of
//! the study runner ([`sinew_pipeline::StageExtension`],
//! [`sinew_pipeline::ReportExtension`]): per job, the exoskeleton vs
//! end-effector comparison ([`crate::compare`]) on the job's coordinates,
//! with the settings of the study's `[mechanism]` table; per study, the
//! table of every job that ran it (`mechanisms.csv`, `mechanisms.md`).

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use sinew_id::preprocess::PrepOptions;
use sinew_pipeline::batch::JobResult;
use sinew_pipeline::manifest::StageRecord;
use sinew_pipeline::study::{MechanismSpec, Stage, Study};
use sinew_pipeline::summary::Summary;
use sinew_pipeline::{JobContext, PipelineError, ReportContext, ReportExtension, StageExtension};
use sinew_plot::{Figure, Panel, Series};

use crate::exoskeleton::ShoulderCentre;
use crate::{MechanismComparison, MechanismOptions, RehabError};

/// `start`, `mean` or `follow` as the exoskeleton's shoulder hinge.
pub fn parse_shoulder(s: &str) -> Result<ShoulderCentre, RehabError> {
    Ok(match s {
        "start" => ShoulderCentre::Start,
        "mean" => ShoulderCentre::Mean,
        "follow" => ShoulderCentre::Follow,
        other => return Err(RehabError::Shoulder(other.to_string())),
    })
}

/// The study's `[mechanism]` settings as comparison options.
pub fn mechanism_options(m: &MechanismSpec, prep: PrepOptions) -> Result<MechanismOptions, RehabError> {
    Ok(MechanismOptions {
        hand_body: m.hand_body.clone(),
        hand_point_m: m.hand_point_m.map(nalgebra::Vector3::from),
        upper_arm_body: m.upper_arm_body.clone(),
        forearm_body: m.forearm_body.clone(),
        link_area_m2: m.link_area_m2,
        threshold_nm: m.threshold_nm,
        prep,
        exo_shoulder: parse_shoulder(&m.exo_shoulder)?,
        exo_shoulder_offset_m: nalgebra::Vector3::from(m.exo_shoulder_offset_m),
        cuff_stiffness_n_per_m: m.cuff_stiffness_n_per_m,
        end_effector_planar: m.end_effector != "spatial",
        hand_force_damping_m: m.hand_force_damping_m,
        ..Default::default()
    })
}

/// Write the comparison's CSV, Markdown and figures into `out` as
/// `<stem>_mechanisms.*`; returns the Markdown.
pub fn write_outputs(c: &MechanismComparison, out: &Path, stem: &str) -> Result<String, PipelineError> {
    std::fs::create_dir_all(out).map_err(|e| PipelineError::Output { file: out.to_path_buf(), msg: e.to_string() })?;
    sinew_io::write_atomic(&out.join(format!("{stem}_mechanisms.csv")), c.to_csv().as_bytes())?;
    let md = c.to_markdown(stem);
    sinew_io::write_atomic(&out.join(format!("{stem}_mechanisms.md")), md.as_bytes())?;
    let t = &c.times_s;
    let col = |rows: &[Vec<f64>], k: usize| rows.iter().map(|r| r[k]).collect::<Vec<_>>();
    let mut fig = Figure::new(format!("{stem}: joint torques of the two mechanisms (passive arm)"));
    for (title, rows) in [("exoskeleton joint torques", &c.exoskeleton_nm), ("end-effector: joint loads Jᵀ F of the hand force", &c.end_effector_nm)] {
        let mut p = Panel { title: title.into(), x_label: "time (s)".into(), y_label: "torque (N·m)".into(), ..Default::default() };
        for (k, name) in c.coordinates.iter().enumerate() {
            p.series.push(Series::new(name.clone(), t.clone(), col(rows, k)));
        }
        p.hlines = vec![(c.threshold_nm, format!("+{} N·m", c.threshold_nm)), (-c.threshold_nm, format!("−{} N·m", c.threshold_nm))];
        fig.panels.push(p);
    }
    fig.write_svg_png(&out.join(format!("{stem}_mechanism_torques")))?;
    let mut fig = Figure::new(format!("{stem}: end point of each mechanism vs the human hand (ground frame)"));
    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        let mut p = Panel { title: format!("{name} of the end point"), x_label: "time (s)".into(), y_label: "position (mm)".into(), ..Default::default() };
        for (label, pts, dashed) in
            [("human hand", &c.hand_m, false), ("exoskeleton end", &c.exoskeleton_end_m, true), ("end-effector end", &c.end_effector_end_m, true)]
        {
            let mut s = Series::new(label, t.clone(), pts.iter().map(|p| 1e3 * p[axis]).collect());
            s.dashed = dashed;
            p.series.push(s);
        }
        fig.panels.push(p);
    }
    fig.panel_size = (900, 260);
    fig.write_svg_png(&out.join(format!("{stem}_mechanism_paths")))?;
    Ok(md)
}

/// The `mechanism` stage: the comparison on the job's coordinates (the
/// model without payloads), with the muscles' bearing loads from the job's
/// SO forces when it ran SO (on the model with payloads, as SO was),
/// `<trial>_mechanisms.*` and the `mech_*` summary values.
#[derive(Debug, Clone, Copy, Default)]
pub struct MechanismStage;

impl StageExtension for MechanismStage {
    fn stage(&self) -> Stage {
        Stage::Mechanism
    }

    fn plot_kinds(&self) -> &[&str] {
        &["mechanism_torques", "mechanism_paths"]
    }

    /// The muscles' bearing loads are joint reactions at SO's poses.
    fn wants_so_paths(&self) -> bool {
        true
    }

    fn run(&self, cx: &JobContext<'_>, result: &mut JobResult) -> Result<(), PipelineError> {
        let t = Instant::now();
        let ext = |e: RehabError| PipelineError::Extension(Box::new(e));
        let opts = mechanism_options(&cx.job.mechanism, cx.prep.clone()).map_err(ext)?;
        let so = cx.so_forces.map(|forces| crate::bearing::SoForces { model: cx.loaded_model, forces, loads: cx.so_loads, paths: cx.so_paths });
        let c = crate::compare_with_so(cx.model, cx.coordinates, so.as_ref(), &opts).map_err(|e| ext(e).context("mechanism comparison"))?;
        let series = [("human", &c.human_nm), ("exoskeleton", &c.exoskeleton_nm), ("end-effector", &c.end_effector_nm)];
        for (what, rows) in series {
            if let Some((i, _)) = rows.iter().enumerate().find(|(_, r)| r.iter().any(|v| !v.is_finite())) {
                return Err(PipelineError::NonFinite(format!(
                    "mechanism: non-finite {what} torque at t = {} s",
                    c.times_s.get(i).copied().unwrap_or(f64::NAN)
                )));
            }
        }
        if let Some(i) = c.hand_force_n.iter().position(|f| !f.iter().all(|v| v.is_finite())) {
            return Err(PipelineError::NonFinite(format!("mechanism: non-finite hand force at t = {} s", c.times_s.get(i).copied().unwrap_or(f64::NAN))));
        }
        for b in &c.bearing {
            for (what, r) in [("exoskeleton", Some(&b.exoskeleton)), ("end-effector", Some(&b.end_effector)), ("muscles", b.muscles.as_ref())] {
                let Some(r) = r else { continue };
                if let Some(i) = r.force_n.iter().zip(&r.moment_nm).position(|(f, m)| !(f.iter().chain(m.iter()).all(|v| v.is_finite()))) {
                    return Err(PipelineError::NonFinite(format!(
                        "mechanism: non-finite {what} bearing load at joint {} at t = {} s",
                        b.joint,
                        c.times_s.get(i).copied().unwrap_or(f64::NAN)
                    )));
                }
            }
        }
        write_outputs(&c, cx.out_dir, &cx.job.trial)?;
        let mut rec = StageRecord { stage: "mechanism".into(), frames: c.times_s.len(), seconds: t.elapsed().as_secs_f64(), ..Default::default() };
        rec.warnings.extend(c.notes.iter().cloned());
        for p in c.peaks() {
            result.summary.insert(format!("mech_exo_peak_abs_nm_{}", p.coordinate), p.exoskeleton_nm);
            result.summary.insert(format!("mech_ee_peak_abs_nm_{}", p.coordinate), p.end_effector_nm);
        }
        for b in &c.bearing {
            result.summary.insert(format!("mech_exo_bearing_peak_force_n_{}", b.joint), b.exoskeleton.peak_force_n());
            result.summary.insert(format!("mech_ee_bearing_peak_force_n_{}", b.joint), b.end_effector.peak_force_n());
            result.summary.insert(format!("mech_exo_bearing_peak_moment_nm_{}", b.joint), b.exoskeleton.peak_moment_nm());
            result.summary.insert(format!("mech_ee_bearing_peak_moment_nm_{}", b.joint), b.end_effector.peak_moment_nm());
            if let Some(m) = &b.muscles {
                result.summary.insert(format!("mech_muscles_bearing_peak_force_n_{}", b.joint), m.peak_force_n());
                result.summary.insert(format!("mech_muscles_bearing_peak_moment_nm_{}", b.joint), m.peak_moment_nm());
            }
        }
        let (over_x, over_e) = c.over_threshold();
        result.summary.insert("mech_exo_joints_over_threshold".into(), over_x.len() as f64);
        result.summary.insert("mech_ee_joints_over_threshold".into(), over_e.len() as f64);
        result.summary.insert("mech_exo_frechet_mm".into(), 1e3 * c.exoskeleton_fit.frechet_m);
        result.summary.insert("mech_ee_frechet_mm".into(), 1e3 * c.end_effector_fit.frechet_m);
        if let (Some(a), Some(b)) = (&c.exoskeleton_fit.r2, &c.end_effector_fit.r2) {
            result.summary.insert("mech_exo_r2_pooled".into(), a.pooled);
            result.summary.insert("mech_ee_r2_pooled".into(), b.pooled);
        }
        result.summary.insert("mech_gh_excursion_mm".into(), 1e3 * c.gh_excursion_m());
        result.summary.insert("mech_ee_max_hand_force_n".into(), c.max_hand_force_n());
        rec.stats.insert("exo_frechet_m".into(), c.exoskeleton_fit.frechet_m);
        rec.stats.insert("ee_frechet_m".into(), c.end_effector_fit.frechet_m);
        result.stages.push(rec);
        Ok(())
    }
}

/// The study-level table of every job that ran the `mechanism` stage
/// ("Exoskeleton vs end-effector" section of the report).
#[derive(Debug, Clone, Copy, Default)]
pub struct MechanismTable;

impl ReportExtension for MechanismTable {
    fn sections(&self, cx: &ReportContext<'_>) -> Result<Vec<sinew_viewer::Section>, PipelineError> {
        let tag = cx.tag;
        let Some(md) = write_mechanisms(cx.study, cx.summary, tag)? else { return Ok(Vec::new()) };
        let mut h = format!(
            "<p>Passive arm; per-job details in <code>&lt;job&gt;/&lt;trial&gt;_mechanisms.md</code>. <a href=\"mechanisms{tag}.csv\">mechanisms{tag}.csv</a></p>"
        );
        h.push_str(&sinew_pipeline::report::md_sortable(&md, "mechanisms").to_html());
        Ok(vec![sinew_viewer::Section { id: "mechanisms".into(), title: "Exoskeleton vs end-effector".into(), html: h }])
    }
}

/// The mechanism comparison of every job that ran the `mechanism` stage
/// (Han, Feng & Zhu, sections 3.2–3.4), as `mechanisms.csv` and
/// `mechanisms.md`. Returns the Markdown table, or `None` without such jobs.
pub fn write_mechanisms(study: &Study, summary: &Summary, tag: &str) -> Result<Option<String>, PipelineError> {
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
    let mut csv = String::from(
        "job,exo_max_peak_nm,exo_max_peak_joint,ee_max_peak_nm,ee_max_peak_joint,exo_joints_over_threshold,ee_joints_over_threshold,exo_frechet_mm,ee_frechet_mm,exo_r2_pooled,ee_r2_pooled,gh_excursion_mm,ee_max_hand_force_n\n",
    );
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
