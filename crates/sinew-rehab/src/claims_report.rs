//! Study-level report for Han, Feng & Zhu, "Design and Analysis of
//! Rehabilitation Training Mechanism Based on Upper Limb Rehabilitation
//! Movements" (`reports = ["han_feng_zhu"]` in a study file), as a
//! [`sinew_pipeline::ReportExtension`] ([`ClaimsReport`]): the paper's own tables recomputed from its printed data
//! (`han_feng_zhu_tables.md`, `crate::han_feng_zhu`), and each of its
//! claims about movements and mechanisms set beside the number this study
//! computed (`han_feng_zhu_vs_study.md`). Nothing is tuned to match: a claim the
//! study does not reproduce is marked so.
//!
//! Movements are found by trial name: `elbow_flexion`,
//! `horizontal_abduction_adduction`, `vertical_abduction_adduction`,
//! `flexion_extension` (the names of `studies/brunnstrom.toml`).

use std::fmt::Write as _;
use std::path::PathBuf;

use crate::han_feng_zhu::{TABLE8_PRINTED_RMS, claims};
use sinew_pipeline::study::Study;
use sinew_pipeline::summary::Summary;
use sinew_pipeline::{PipelineError, ReportContext, ReportExtension};

/// (trial name, paper's label, Table 8 column prefix).
const MOVEMENTS: [(&str, &str, &str); 4] = [
    ("elbow_flexion", "elbow flexion", "elbow_flexion"),
    ("horizontal_abduction_adduction", "horizontal adduction/abduction", "horizontal"),
    ("vertical_abduction_adduction", "vertical abduction/adduction", "vertical"),
    ("flexion_extension", "flexion/extension", "flexion_extension"),
];
const FE: &str = "flexion_extension";
const HAA: &str = "horizontal_abduction_adduction";

struct Lookup<'a> {
    s: &'a Summary,
}

impl Lookup<'_> {
    fn get(&self, trial: &str, col: &str) -> Option<f64> {
        let j = self.s.header.iter().position(|h| h == col)?;
        self.s.rows.iter().find(|r| r[0] == trial && r[3].starts_with("ok")).and_then(|r| r[j].parse().ok())
    }
    /// Largest of the columns starting with `prefix` for a trial.
    fn max_prefixed(&self, trial: &str, prefix: &str) -> Option<(String, f64)> {
        let mut best: Option<(String, f64)> = None;
        for h in self.s.header.iter().filter(|h| h.starts_with(prefix)) {
            if let Some(v) = self.get(trial, h)
                && best.as_ref().is_none_or(|b| v > b.1)
            {
                best = Some((h[prefix.len()..].to_string(), v));
            }
        }
        best
    }
}

fn verdict(ok: Option<bool>) -> &'static str {
    match ok {
        Some(true) => "agrees",
        Some(false) => "**disagrees**",
        None => "not computed (movement or stage missing from the study)",
    }
}

fn show(v: Option<f64>, decimals: usize, unit: &str) -> String {
    v.map(|x| format!("{x:.decimals$}{unit}")).unwrap_or_else(|| "—".into())
}

/// Table 8's time series beside this study's: per movement, the paper's
/// upper-arm and forearm samples (every 0.25 s) and the study's group RMS at
/// the same times (linear interpolation of `<trial>_group_forces.sto`),
/// with the Pearson correlation of the two series and the ratio of their
/// RMS. Writes `han_feng_zhu_table8_<trial>.svg/.png`; returns Markdown.
fn table8_series(study: &Study, tag: &str) -> Result<String, PipelineError> {
    let t8 = crate::han_feng_zhu::table8();
    let times = t8.time_s.clone().unwrap_or_default();
    let mut md = String::from(
        "\n## Table 8 time series beside this study's\n\nGroup force at each time = RMS over the group's muscles (the study's `<movement>_group_forces.sto`), the paper's samples as printed. r = Pearson correlation of the two series over the paper's 21 sample times; ratio = RMS(study) / RMS(paper).\n\n| movement | group | r | ratio | paper at 0 / 2.5 / 5 s (N) | this study at 0 / 2.5 / 5 s (N) |\n|---|---|---|---|---|---|\n",
    );
    let mut any = false;
    for (trial, label, col) in MOVEMENTS {
        let path = study.output_root.join(trial).join(format!("{trial}_group_forces.sto"));
        let Ok(table) = sinew_io::storage::read(&path) else { continue };
        let mut fig = sinew_plot::Figure::new(format!("{label}: Table 8 (paper) vs this study"));
        for (group, key, suffix) in [("upper arm", "upper_arm_rms_n", "upper"), ("forearm", "forearm_rms_n", "forearm")] {
            let (Some(j), Some(k)) = (table.labels.iter().position(|l| l == key), t8.labels.iter().position(|l| *l == format!("{col}_{suffix}"))) else {
                continue;
            };
            let column: Vec<f64> = table.data.iter().map(|row| row[j]).collect();
            if column.len() < 2 {
                continue;
            }
            let ours: Vec<f64> = times.iter().map(|&t| sinew_model::table::interp_linear(&table.time_s, &column, t)).collect();
            let paper: Vec<f64> = t8.rows.iter().map(|r| r[k]).collect();
            let r = sinew_metrics::fit::pearson_r(&paper, &ours);
            let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
            let at = |v: &[f64]| {
                [0.0, 2.5, 5.0].map(|t| times.iter().position(|x| (x - t).abs() < 1e-9).map(|i| format!("{:.1}", v[i])).unwrap_or_default()).join(" / ")
            };
            let _ = writeln!(
                md,
                "| {label} | {group} | {} | {:.2} | {} | {} |",
                r.map(|r| format!("{r:.3}")).unwrap_or_else(|| "—".into()),
                rms(&ours) / rms(&paper),
                at(&paper),
                at(&ours)
            );
            let mut panel = sinew_plot::Panel { title: group.into(), x_label: "time (s)".into(), y_label: "group RMS force (N)".into(), ..Default::default() };
            panel.series.push(sinew_plot::Series::new("this study", table.time_s.clone(), column));
            let mut p = sinew_plot::Series::new("paper, Table 8", times.clone(), paper);
            p.dashed = true;
            panel.series.push(p);
            fig.panels.push(panel);
            any = true;
        }
        if !fig.panels.is_empty() {
            fig.write_svg_png(&study.output_root.join(format!("han_feng_zhu_table8_{trial}{tag}")))?;
        }
    }
    if !any {
        return Ok(String::new());
    }
    md.push_str("\nFigures: `han_feng_zhu_table8_<movement>.png`.\n");
    Ok(md)
}

/// The comparison rows (quantity, paper, study, verdict) and the report text.
pub fn vs_study(summary: &Summary) -> (Vec<[String; 4]>, String) {
    let l = Lookup { s: summary };
    let mut rows: Vec<[String; 4]> = Vec::new();
    let mut push = |q: String, paper: String, sinew: String, ok: Option<bool>| rows.push([q, paper, sinew, verdict(ok).to_string()]);
    // §3.1 / Table 8: RMS muscle force per group and the ranking.
    for (trial, label, col) in MOVEMENTS {
        for (group, suffix) in [("upper arm", "upper"), ("forearm", "forearm")] {
            let printed = TABLE8_PRINTED_RMS.iter().find(|r| r.0 == format!("{col}_{suffix}")).map(|r| (r.1, r.2, r.3));
            let v = l.get(trial, &format!("so_group_rms_force_n_{group}"));
            if let Some((text, value, half)) = printed {
                push(format!("Table 8 RMS, {label}, {group}"), format!("{text} N"), show(v, 2, " N"), v.map(|x| (x - value).abs() <= half));
            }
        }
    }
    let upper = |trial: &str| l.get(trial, "so_group_rms_force_n_upper arm");
    let mut paper_order: Vec<(&str, f64)> =
        MOVEMENTS.iter().filter_map(|(_, label, col)| TABLE8_PRINTED_RMS.iter().find(|r| r.0 == format!("{col}_upper")).map(|r| (*label, r.2))).collect();
    paper_order.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut ours: Vec<(&str, f64)> = MOVEMENTS.iter().filter_map(|(t, label, _)| upper(t).map(|v| (*label, v))).collect();
    ours.sort_by(|a, b| b.1.total_cmp(&a.1));
    let order = |v: &[(&str, f64)]| v.iter().map(|(m, _)| *m).collect::<Vec<_>>().join(" > ");
    let complete = ours.len() == MOVEMENTS.len();
    push(
        "upper-arm engagement ranking (Table 8 RMS row)".into(),
        order(&paper_order),
        if complete { order(&ours) } else { "—".into() },
        complete.then(|| paper_order.iter().map(|x| x.0).eq(ours.iter().map(|x| x.0))),
    );
    let top2: Vec<&str> = ours.iter().take(2).map(|x| x.0).collect();
    push(
        "§3.1 movements selected (most upper-arm engagement)".into(),
        claims::SELECTED_MOVEMENTS.join(" and "),
        if complete { format!("top two here: {}", top2.join(" and ")) } else { "—".into() },
        complete.then(|| claims::SELECTED_MOVEMENTS.iter().all(|m| top2.contains(m))),
    );
    // §3.2 Fréchet distances and the error bounds.
    for (mech, col, fe, haa, bound) in [
        ("end-effector", "mech_ee_frechet_mm", claims::FRECHET_END_FE_MM, claims::FRECHET_END_HAA_MM, claims::END_ERROR_MAX_MM),
        ("exoskeleton", "mech_exo_frechet_mm", claims::FRECHET_EXO_FE_MM, claims::FRECHET_EXO_HAA_MM, claims::EXO_ERROR_MAX_MM),
    ] {
        for (trial, label, claim) in [(FE, "flexion/extension", fe), (HAA, "horizontal adduction/abduction", haa)] {
            let v = l.get(trial, col);
            push(
                format!("§3.2 Fréchet distance, {mech}, {label}"),
                format!("{claim:.0} mm (≤ {bound:.0} mm)"),
                show(v, 1, " mm"),
                v.map(|x| (x - claim).abs() <= 0.5),
            );
        }
    }
    for (trial, label) in [(FE, "flexion/extension"), (HAA, "horizontal adduction/abduction")] {
        let (x, e) = (l.get(trial, "mech_exo_frechet_mm"), l.get(trial, "mech_ee_frechet_mm"));
        push(
            format!("§4.1 exoskeleton closer to the hand path than the end-effector, {label}"),
            "yes".into(),
            match (x, e) {
                (Some(x), Some(e)) => format!("exoskeleton {x:.1} mm vs end-effector {e:.1} mm"),
                _ => "—".into(),
            },
            // A tie (e.g. both 0 mm) is not "closer": 1 µm margin.
            x.zip(e).map(|(x, e)| x < e - 1e-3),
        );
    }
    // §3.3 R² bounds.
    for (mech, col, min, printed) in
        [("end-effector", "mech_ee_r2_pooled", claims::R2_END_MIN, claims::R2_END), ("exoskeleton", "mech_exo_r2_pooled", claims::R2_EXO_MIN, claims::R2_EXO)]
    {
        for (trial, label) in [(FE, "flexion/extension"), (HAA, "horizontal adduction/abduction")] {
            let v = l.get(trial, col);
            push(format!("§3.3 R², {mech}, {label}"), format!("≥ {min} (printed {} and {})", printed[0], printed[1]), show(v, 5, ""), v.map(|x| x >= min));
        }
    }
    // §3.4 torques.
    for (trial, label, limit) in
        [(FE, "flexion/extension", claims::EXO_TORQUE_MAX_FE_NM), (HAA, "horizontal adduction/abduction", claims::EXO_TORQUE_MAX_HAA_NM)]
    {
        let v = l.max_prefixed(trial, "mech_exo_peak_abs_nm_");
        push(
            format!("§3.4 exoskeleton, largest joint torque, {label}"),
            format!("< {limit:.0} N·m"),
            v.as_ref().map(|(c, x)| format!("{x:.2} N·m ({c})")).unwrap_or_else(|| "—".into()),
            v.map(|(_, x)| x < limit),
        );
        let elbow = l.get(trial, "mech_ee_peak_abs_nm_elbow_flexion");
        let wrist = [l.get(trial, "mech_ee_peak_abs_nm_wrist_flex"), l.get(trial, "mech_ee_peak_abs_nm_wrist_dev")].into_iter().flatten().reduce(f64::max);
        let m = claims::END_DISTAL_TORQUE_MIN_NM;
        push(format!("§3.4 end-effector, wrist torque peak, {label}"), format!("> {m:.0} N·m"), show(wrist, 2, " N·m"), wrist.map(|x| x > m));
        if trial == FE {
            push(format!("§3.4 end-effector, elbow torque peak, {label}"), format!("> {m:.0} N·m"), show(elbow, 2, " N·m"), elbow.map(|x| x > m));
        }
    }
    let agree = rows.iter().filter(|r| r[3] == "agrees").count();
    let disagree = rows.iter().filter(|r| r[3].contains("disagrees")).count();
    let mut md = String::from("# Han, Feng & Zhu: the paper's claims beside this study\n\n");
    let _ = writeln!(
        md,
        "Paper: Han, Feng & Zhu, \"Design and Analysis of Rehabilitation Training Mechanism Based on Upper Limb Rehabilitation Movements\". \
         Study values from `summary.csv` (SO group RMS: RMS over the group's muscles and time; mechanisms: `<movement>_mechanisms.md` of each job). \
         The paper used DAS3 in OpenSim 4.3 and ADAMS mechanism models it does not publish; this study uses `models/das3_simplified.osim` and the \
         mechanism models of `sinew-rehab`, so agreement is not expected everywhere — each row says whether the claim holds here.\n"
    );
    let _ = writeln!(md, "{agree} agree, {disagree} disagree, {} not computed.\n", rows.len() - agree - disagree);
    md.push_str("| quantity | paper | this study | verdict |\n|---|---|---|---|\n");
    for r in &rows {
        let _ = writeln!(md, "| {} | {} | {} | {} |", r[0], r[1], r[2], r[3]);
    }
    md.push_str("\nThe paper's own tables recomputed from its printed numbers: `han_feng_zhu_tables.md`.\n");
    (rows, md)
}

/// Write `han_feng_zhu_tables.md` and `han_feng_zhu_vs_study.md` into the study's
/// output folder; returns the second path.
pub fn write(study: &Study, summary: &Summary, tag: &str) -> Result<PathBuf, PipelineError> {
    sinew_io::write_atomic(&study.output_root.join(format!("han_feng_zhu_tables{tag}.md")), crate::han_feng_zhu::report().as_bytes())?;
    let (_, mut md) = vs_study(summary);
    md.push_str(&table8_series(study, tag)?);
    let p = study.output_root.join(format!("han_feng_zhu_vs_study{tag}.md"));
    sinew_io::write_atomic(&p, md.as_bytes())?;
    Ok(p)
}

/// The `han_feng_zhu` report: `han_feng_zhu_tables.md`, `han_feng_zhu_vs_study.md`,
/// the Table 8 figures and a report section, for studies that list it in
/// `reports`.
#[derive(Debug, Clone, Copy, Default)]
pub struct ClaimsReport;

impl ReportExtension for ClaimsReport {
    fn sections(&self, cx: &ReportContext<'_>) -> Result<Vec<sinew_viewer::Section>, PipelineError> {
        let (study, tag) = (cx.study, cx.tag);
        if !study.spec.reports.iter().any(|r| r == "han_feng_zhu") {
            return Ok(Vec::new());
        }
        let root = &study.output_root;
        let vs = write(study, cx.summary, tag)?;
        let md = std::fs::read_to_string(&vs).unwrap_or_default();
        let mut h = format!(
            "<p><a href=\"han_feng_zhu_vs_study{tag}.md\">han_feng_zhu_vs_study{tag}.md</a>, the paper's tables recomputed: <a href=\"han_feng_zhu_tables{tag}.md\">han_feng_zhu_tables{tag}.md</a></p>"
        );
        sinew_pipeline::report::md_table_html(&mut h, &md);
        for trial in ["elbow_flexion", "horizontal_abduction_adduction", "vertical_abduction_adduction", "flexion_extension"] {
            let f = format!("han_feng_zhu_table8_{trial}{tag}.png");
            if root.join(&f).exists() {
                let _ = write!(h, "<p><img src=\"{f}\" alt=\"Table 8 vs this study: {trial}\"></p>");
            }
        }
        // The section title is part of the published report text.
        Ok(vec![sinew_viewer::Section { id: "han_feng_zhu".into(), title: "Han, Feng & Zhu: the paper's claims beside this study".into(), html: h }])
    }
}
