//! CSV tables, plots (through `sinew-plot`) and the Markdown report of a
//! study run.

use std::fmt::Write;
use std::path::Path;

use sinew_plot::{Figure, Panel, Series};

use crate::Result;
use crate::experiment::{ExperimentResult, JOINTS};
use crate::gait::normalize_cycle;
use crate::load_carriage::Case;

/// Peaks quoted by the paper (Fig. 15 caption), N·m: (joint, unloaded, loaded).
pub const PAPER_PEAKS: [(&str, Option<f64>, Option<f64>); 3] =
    [("hip", Some(45.0), Some(100.0)), ("knee", Some(20.0), Some(60.0)), ("ankle", None, Some(80.0))];

const N_CYCLE: usize = 101;

fn f(v: f64) -> String {
    if v.is_finite() { format!("{v:.6}") } else { "nan".into() }
}

fn cycle_pct() -> Vec<f64> {
    (0..N_CYCLE).map(|i| i as f64 * 100.0 / (N_CYCLE - 1) as f64).collect()
}

/// Per-body inertial parameters of both human models.
pub fn segments_csv(r: &ExperimentResult) -> String {
    let mut o = String::from("model,body,mass_kg,com_x_m,com_y_m,com_z_m,ixx_kgm2,iyy_kgm2,izz_kgm2\n");
    for (label, m) in [("deleva", &r.prepared.deleva.model), ("scaled_gait10dof18musc", &r.prepared.scaled)] {
        for b in crate::anthropometry::summarize(m) {
            let _ = writeln!(
                o,
                "{label},{},{},{},{},{},{},{},{}",
                b.name,
                f(b.mass_kg),
                f(b.com_m.x),
                f(b.com_m.y),
                f(b.com_m.z),
                f(b.inertia_diag_kgm2.x),
                f(b.inertia_diag_kgm2.y),
                f(b.inertia_diag_kgm2.z)
            );
        }
    }
    o
}

fn model_sets(r: &ExperimentResult) -> [(&'static str, &crate::experiment::ModelCases); 2] {
    [("deleva", &r.deleva), ("osim", &r.osim)]
}

/// Torque and power curves over the gait cycle (0–100 %, 101 points).
pub fn curves_csv(r: &ExperimentResult) -> String {
    let [c0, c1] = r.prepared.cycle_s;
    let mut cols: Vec<(String, Vec<f64>)> = vec![("cycle_pct".into(), cycle_pct())];
    for (label, mc) in model_sets(r) {
        for c in &mc.cases {
            for (j, short) in JOINTS {
                let tau = c.torque(j).unwrap_or_default();
                let p = c.power(j).unwrap_or_default();
                cols.push((format!("{label}_{}_{short}_moment_nm", c.case.key()), normalize_cycle(&c.times_s, &tau, c0, c1, N_CYCLE)));
                cols.push((format!("{label}_{}_{short}_power_w", c.case.key()), normalize_cycle(&c.times_s, &p, c0, c1, N_CYCLE)));
            }
        }
    }
    table(&cols)
}

fn table(cols: &[(String, Vec<f64>)]) -> String {
    let mut o = cols.iter().map(|c| c.0.as_str()).collect::<Vec<_>>().join(",");
    o.push('\n');
    let n = cols.iter().map(|c| c.1.len()).max().unwrap_or(0);
    for i in 0..n {
        let row: Vec<String> = cols.iter().map(|c| c.1.get(i).map_or(String::new(), |v| f(*v))).collect();
        o.push_str(&row.join(","));
        o.push('\n');
    }
    o
}

pub fn peaks_csv(r: &ExperimentResult) -> String {
    let mut o = String::from("model,case,joint,torque_max_nm,torque_min_nm,torque_peak_abs_nm,power_max_w,power_min_w,work_pos_j,work_neg_j\n");
    for (label, mc) in model_sets(r) {
        for (c, stats) in mc.cases.iter().zip(&mc.stats) {
            for (s, (_, short)) in stats.iter().zip(JOINTS) {
                let _ = writeln!(
                    o,
                    "{label},{},{short},{},{},{},{},{},{},{}",
                    c.case.key(),
                    f(s.torque.max),
                    f(s.torque.min),
                    f(s.torque.abs),
                    f(s.power.max),
                    f(s.power.min),
                    f(s.work_pos_j),
                    f(s.work_neg_j)
                );
            }
        }
    }
    o
}

fn joint_names(r: &ExperimentResult) -> Vec<String> {
    r.controller.exo.joints.iter().map(|&(e, _)| r.controller.exo.model.coordinates()[e].name.clone()).collect()
}

fn act_names(r: &ExperimentResult) -> Vec<String> {
    r.controller.exo.actuated.iter().map(|&e| r.controller.exo.model.coordinates()[e].name.clone()).collect()
}

pub fn sweep_csv(r: &ExperimentResult) -> String {
    let names = joint_names(r);
    let acts = act_names(r);
    let mut o = String::from("kp,kd_s,k_l,stable,growth_ratio,diverged");
    for n in &names {
        let _ = write!(o, ",rms_thm_{n}_nm");
    }
    for n in &names {
        let _ = write!(o, ",peak_thm_{n}_nm");
    }
    for n in &names {
        let _ = write!(o, ",rms_error_{n}_deg");
    }
    for n in &acts {
        let _ = write!(o, ",peak_actuator_{n}_nm");
    }
    o.push_str(",back_vertical_mean_n,back_vertical_peak_n,steps\n");
    let c = &r.controller;
    for (i, s) in c.summaries.iter().enumerate() {
        let _ = write!(o, "{},{},{},{},{},{}", f(s.kp), f(s.kd_s), f(s.kp / (1.0 + s.kp)), c.stable[i], f(c.growth[i]), s.diverged);
        for v in s.rms_t_hm.iter().chain(&s.peak_t_hm) {
            let _ = write!(o, ",{}", f(*v));
        }
        for v in &s.rms_error_rad {
            let _ = write!(o, ",{}", f(v.to_degrees()));
        }
        for v in &s.peak_t_act {
            let _ = write!(o, ",{}", f(*v));
        }
        let _ = writeln!(o, ",{},{},{}", f(s.mean_back_vertical_n), f(s.peak_back_vertical_n), s.steps);
    }
    o
}

pub fn operating_csv(r: &ExperimentResult) -> String {
    let names = joint_names(r);
    let acts = act_names(r);
    let mut o = String::from("time_s");
    for n in &names {
        let _ = write!(o, ",q_human_{n}_deg,q_exo_{n}_deg,thm_{n}_nm");
    }
    for n in &acts {
        let _ = write!(o, ",t_act_{n}_nm,g_{n}_nm");
    }
    o.push_str(",back_fx_n,back_fy_n,back_mz_nm\n");
    for s in &r.controller.operating_run.samples {
        let _ = write!(o, "{}", f(s.t_s));
        for k in 0..names.len() {
            let _ = write!(o, ",{},{},{}", f(s.q_human[k].to_degrees()), f(s.q_exo[k].to_degrees()), f(s.t_hm[k]));
        }
        for k in 0..acts.len() {
            let _ = write!(o, ",{},{}", f(s.t_act[k]), f(s.g[k]));
        }
        let _ = writeln!(o, ",{},{},{}", f(s.back_force_n[0]), f(s.back_force_n[1]), f(s.back_moment_nm));
    }
    o
}

pub fn stability_csv(r: &ExperimentResult) -> String {
    let c = &r.controller;
    let mut o = String::from("analysis,joint,inertia_kgm2,coupling_stiffness_nm_per_rad,coupling_damping_nms,critical_kp\n");
    for (n, j, k, b, kc) in &c.single_joint {
        let _ = writeln!(o, "single_joint,{n},{},{},{},{}", f(*j), f(*k), f(*b), kc.map_or("none".into(), f));
    }
    let _ = writeln!(o, "linearized_multijoint,all,,,,{}", c.linearized_critical.map_or("none".into(), f));
    match c.critical_bracket {
        Some([a, b]) => {
            let _ = writeln!(o, "cosim_walking_last_stable,all,,,,{}", f(a));
            let _ = writeln!(o, "cosim_walking_first_unstable,all,,,,{}", f(b));
        }
        None => {
            let _ = writeln!(o, "cosim_walking,all,,,,none in sweep");
        }
    }
    o
}

fn cyc(r: &ExperimentResult, t: &[f64], v: &[f64]) -> Vec<f64> {
    let [c0, c1] = r.prepared.cycle_s;
    normalize_cycle(t, v, c0, c1, N_CYCLE)
}

/// All figures, as SVG and PNG.
pub fn plots(r: &ExperimentResult, out: &Path) -> Result<()> {
    let x = cycle_pct();
    // 1. Torques and 2. powers per joint and case.
    for (what, stem, unit) in [("moment", "load_carriage_torques", "N·m"), ("power", "load_carriage_power", "W")] {
        let mut fig = Figure::new(format!("Right-leg joint {what}s: de Leva (solid), scaled OpenSim (dashed)"));
        for (j, short) in JOINTS {
            let mut panel = Panel { title: format!("{short} ({j})"), x_label: "gait cycle (%)".into(), y_label: unit.into(), ..Default::default() };
            for (label, mc) in model_sets(r) {
                for c in &mc.cases {
                    let v = if what == "moment" { c.torque(j) } else { c.power(j) }.unwrap_or_default();
                    let mut s = Series::new(format!("{} ({label})", c.case.label()), x.clone(), cyc(r, &c.times_s, &v));
                    s.dashed = label == "osim";
                    panel.series.push(s);
                }
            }
            if let Some((_, u, l)) = PAPER_PEAKS.iter().find(|p| p.0 == short && what == "moment") {
                {
                    if let Some(u) = u {
                        panel.hlines.push((*u, format!("paper: {u} N·m unloaded")));
                    }
                    if let Some(l) = l {
                        panel.hlines.push((*l, format!("paper: {l} N·m loaded")));
                    }
                }
            }
            fig.panels.push(panel);
        }
        fig.write_svg_png(&out.join(stem))?;
    }
    // 3. Interaction torque vs gain.
    let c = &r.controller;
    let names = joint_names(r);
    let stable_idx: Vec<usize> = (0..c.summaries.len()).filter(|&i| c.stable[i]).collect();
    let kps: Vec<f64> = stable_idx.iter().map(|&i| c.summaries[i].kp).collect();
    let mut fig = Figure::new("Zero-force control: interaction vs gain K_p (walking co-simulation)");
    let mut p1 =
        Panel { title: "RMS interaction torque over the gait cycle (stable runs)".into(), x_label: "K_p".into(), y_label: "N·m".into(), ..Default::default() };
    let mut p2 = Panel { title: "RMS tracking error q − q_h".into(), x_label: "K_p".into(), y_label: "deg".into(), ..Default::default() };
    let mut ymax: f64 = 0.0;
    for k in [0usize, 1] {
        let v: Vec<f64> = stable_idx.iter().map(|&i| c.summaries[i].rms_t_hm[k]).collect();
        ymax = ymax.max(v.iter().copied().fold(0.0, f64::max));
        if let Some(v0) = c.summaries.iter().find(|s| s.kp == 0.0).map(|s| s.rms_t_hm[k]) {
            let mut pred = Series::new(format!("{} at K_p = 0 × 1/(1 + K_p)", names[k]), kps.clone(), kps.iter().map(|kp| v0 / (1.0 + kp)).collect());
            pred.dashed = true;
            p1.series.push(pred);
        }
        p1.series.push(Series::new(names[k].clone(), kps.clone(), v));
        p2.series.push(Series::new(names[k].clone(), kps.clone(), stable_idx.iter().map(|&i| c.summaries[i].rms_error_rad[k].to_degrees()).collect()));
    }
    let vline = |label: String, k: f64, top: f64| {
        let mut s = Series::new(label, vec![k, k], vec![0.0, top]);
        s.dashed = true;
        s
    };
    if let Some([a, b]) = c.critical_bracket {
        p1.series.push(vline(format!("co-simulation critical K_p ∈ [{a:.2}, {b:.2}]"), b, ymax));
    }
    if let Some(k) = c.linearized_critical {
        p1.series.push(vline(format!("linearised multi-joint critical K_p = {k:.2}"), k, ymax));
    }
    fig.panels.push(p1);
    fig.panels.push(p2);
    fig.write_svg_png(&out.join("interaction_vs_gain"))?;
    // 4. Time series at a few gains.
    let mut fig = Figure::new("Interaction torque and tracking at several gains");
    for (k, title) in [(0usize, "right hip interaction torque T_hm"), (1, "right knee interaction torque T_hm")] {
        let mut p = Panel { title: title.into(), x_label: "gait cycle (%)".into(), y_label: "N·m".into(), ..Default::default() };
        for run in &c.runs_for_plot {
            let t: Vec<f64> = run.samples.iter().map(|s| s.t_s).collect();
            let v: Vec<f64> = run.samples.iter().map(|s| s.t_hm[k]).collect();
            p.series.push(Series::new(format!("K_p = {}", run.gains.kp), x.clone(), cyc(r, &t, &v)));
        }
        fig.panels.push(p);
    }
    let mut p =
        Panel { title: "right knee: exoskeleton angle q vs human q_h".into(), x_label: "gait cycle (%)".into(), y_label: "deg".into(), ..Default::default() };
    if let Some(run) = c.runs_for_plot.first() {
        let t: Vec<f64> = run.samples.iter().map(|s| s.t_s).collect();
        let v: Vec<f64> = run.samples.iter().map(|s| s.q_human[1].to_degrees()).collect();
        p.series.push(Series::new("human q_h", x.clone(), cyc(r, &t, &v)));
    }
    for run in &c.runs_for_plot {
        let t: Vec<f64> = run.samples.iter().map(|s| s.t_s).collect();
        let v: Vec<f64> = run.samples.iter().map(|s| s.q_exo[1].to_degrees()).collect();
        let mut s = Series::new(format!("exoskeleton q, K_p = {}", run.gains.kp), x.clone(), cyc(r, &t, &v));
        s.dashed = true;
        p.series.push(s);
    }
    fig.panels.push(p);
    fig.write_svg_png(&out.join("interaction_timeseries"))?;
    // 5. Exoskeleton actuator torques vs the human's.
    let run = &c.operating_run;
    let t: Vec<f64> = run.samples.iter().map(|s| s.t_s).collect();
    let mut fig = Figure::new(format!("Load on the exoskeleton (K_p = {}): actuator and human moments", c.operating_kp));
    for (k, (j, short)) in JOINTS.iter().take(2).enumerate() {
        let mut p = Panel { title: short.to_string(), x_label: "gait cycle (%)".into(), y_label: "N·m".into(), ..Default::default() };
        p.series.push(Series::new(
            format!("exoskeleton actuator ({})", act_names(r)[k]),
            x.clone(),
            cyc(r, &t, &run.samples.iter().map(|s| s.t_act[k]).collect::<Vec<_>>()),
        ));
        for cr in &r.deleva.cases {
            let v = cr.torque(j).unwrap_or_default();
            let mut s = Series::new(format!("human, {}", cr.case.label()), x.clone(), cyc(r, &cr.times_s, &v));
            s.dashed = cr.case != Case::ExoCarries;
            p.series.push(s);
        }
        fig.panels.push(p);
    }
    fig.write_svg_png(&out.join("exo_actuator_torques"))?;
    // 6. Paper muscle demo.
    let m = &r.muscle;
    let mut fig = Figure::new("Paper's muscle law (Eqs. 1–2) driving the knee in swing");
    let mut p = Panel { title: "knee angle".into(), x_label: "time (s)".into(), y_label: "deg".into(), ..Default::default() };
    p.series.push(Series::new("desired (gait data)", m.times_s.clone(), m.desired_rad.iter().map(|v| v.to_degrees()).collect()));
    for (w, q, _, _) in &m.runs {
        let mut s = Series::new(format!("output weight {:.0} %", w * 100.0), m.times_s.clone(), q.iter().map(|v| v.to_degrees()).collect());
        s.dashed = true;
        p.series.push(s);
    }
    fig.panels.push(p);
    fig.write_svg_png(&out.join("paper_muscle_knee"))?;
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{x:.0}"))
}

/// The Markdown report.
pub fn markdown(r: &ExperimentResult) -> String {
    let p = &r.prepared;
    let cfg = &r.cfg;
    let d = &p.deleva.dims;
    let mut o = String::new();
    let _ = writeln!(o, "# Lower-limb exoskeleton study ({})\n", cfg.name);
    let _ = writeln!(
        o,
        "Zhu et al. (*Biomechanical modeling and load-carrying simulation of lower limb exoskeleton*) redone with Sinew: \
         a human model from stature and mass, walking without and with a {:.0} kg load, and an exoskeleton coupled by bushings under the paper's \
         zero-force controller. Generated by `sinew exo study`; all numbers below come from the CSV files next to this report.\n",
        cfg.load.mass_kg
    );
    let _ = writeln!(o, "## 1. Subject and models\n");
    let _ = writeln!(
        o,
        "* Subject: {:.0} cm, {:.0} kg, {:?} (the paper's 175 cm / 75 kg man by default).",
        cfg.subject.height_cm, cfg.subject.mass_kg, cfg.subject.sex
    );
    let _ = writeln!(
        o,
        "* **Anthropometric model** (`human_deleva.osim`): pelvis (lower trunk), torso (middle + upper trunk, head, arms), thighs, shanks, feet with \
         masses, centres of mass and radii of gyration of de Leva (1996, *J Biomech* 29:1223–1230, Table 4) scaled by stature; hip 3 DOF, knee 1, ankle 2, \
         waist 1 (the paper's Fig. 1) plus a free pelvis. Thigh {:.1} mm, shank {:.1} mm, foot {:.1} mm, ankle height {:.1} mm; vertex {:.0} mm above the soles \
         (de Leva's segment lengths sum to {:.1} % of stature).",
        d.thigh_m * 1e3,
        d.shank_m * 1e3,
        d.foot_m * 1e3,
        d.ankle_height_m * 1e3,
        d.vertex_height_m * 1e3,
        d.vertex_height_m / d.stature_m * 100.0
    );
    let _ = writeln!(
        o,
        "* **Comparison model**: `{}` scaled uniformly to the subject (length × {:.4}, mass × {:.4}; recorded subject {:.1} kg, stature {:.3} m). \
         The gait data (OpenSim 4.6 IK of `subject01_walk`, ground reactions of the trial) are scaled the same way, and the ground reactions are moved to the \
         de Leva model's ankles (lever arms about the ankle kept).",
        cfg.data.model.display(),
        p.s_l,
        p.s_m,
        p.source_mass_kg,
        p.source_stature_m
    );
    let _ = writeln!(o, "* Gait cycle analysed: right heel strike {:.3} s → {:.3} s ({:.3} s).\n", p.cycle_s[0], p.cycle_s[1], p.cycle_s[1] - p.cycle_s[0]);
    let _ = writeln!(o, "| body | de Leva mass (kg) | scaled OpenSim mass (kg) | de Leva Izz (kg·m²) | scaled OpenSim Izz (kg·m²) |\n|---|---|---|---|---|");
    let sd = crate::anthropometry::summarize(&p.deleva.model);
    let so = crate::anthropometry::summarize(&p.scaled);
    for b in &sd {
        let other = so.iter().find(|x| x.name == b.name);
        let _ = writeln!(
            o,
            "| {} | {:.2} | {} | {:.4} | {} |",
            b.name,
            b.mass_kg,
            other.map_or("—".into(), |x| format!("{:.2}", x.mass_kg)),
            b.inertia_diag_kgm2.z,
            other.map_or("—".into(), |x| format!("{:.4}", x.inertia_diag_kgm2.z))
        );
    }
    let _ = writeln!(
        o,
        "\nThe OpenSim model also has talus and toe bodies ({:.2} kg together per side) that the de Leva foot includes.\n",
        so.iter().filter(|x| x.name == "talus_r" || x.name == "toes_r").map(|x| x.mass_kg).sum::<f64>()
    );
    let hip = crate::passive::paper_hip_sagittal();
    let _ = writeln!(
        o,
        "**Passive joints** (paper's Fig. 5, read in LifeMOD's N·mm/deg): stiffness {:.3} N·m/rad, damping {:.4} N·m·s/rad, hip range −50°…+120°, \
         limit stiffness {:.0} N·m/rad (the figure's exponent is cut off; 10⁵ N·mm/deg chosen). The same stiffness and damping on every joint, ranges from AAOS \
         normal ranges of motion. In walking these give under 1 N·m.\n",
        hip.stiffness_nm_per_rad, hip.damping_nms_per_rad, hip.limit_stiffness_nm_per_rad
    );

    // Load carriage.
    let _ = writeln!(o, "## 2. Load carriage: peak joint moments\n");
    let _ = writeln!(
        o,
        "Inverse dynamics over the right gait cycle. *Load on human*: {:.0} kg welded to the torso at ({:.2}, {:.2}, {:.2}) m in the torso frame, ground \
         reactions increased by the load's weight and inertial force at the measured centres of pressure (Sinew's documented loaded-GRF estimate; the recording \
         is unloaded). *Load on exoskeleton*: the same load on the exoskeleton's back frame, carried to the ground by the exoskeleton's legs, at K_p = {}; \
         the human's moments then include the cuff and back-frame reactions from the co-simulation. Positive: hip flexion, knee extension, ankle dorsiflexion.\n",
        cfg.load.mass_kg, cfg.load.com_m[0], cfg.load.com_m[1], cfg.load.com_m[2], r.controller.operating_kp
    );
    let _ = writeln!(
        o,
        "| joint | model | unloaded max / min (N·m) | load on human max / min | load on exoskeleton max / min | peak abs: unloaded → human → exo | paper: unloaded → loaded |\n|---|---|---|---|---|---|---|"
    );
    for (ji, (_, short)) in JOINTS.iter().enumerate() {
        for (label, mc) in model_sets(r) {
            let s = |c: usize| mc.stats.get(c).map(|x| &x[ji]);
            let mm = |c: usize| s(c).map_or("—".into(), |x| format!("{:.1} / {:.1}", x.torque.max, x.torque.min));
            let ab = |c: usize| s(c).map_or("—".into(), |x| format!("{:.1}", x.torque.abs));
            let paper = PAPER_PEAKS.iter().find(|p| p.0 == *short).map_or(String::new(), |p| format!("{} → {}", opt(p.1), opt(p.2)));
            let _ = writeln!(
                o,
                "| {short} | {} | {} | {} | {} | {} → {} → {} | {} |",
                if label == "deleva" { "de Leva" } else { "scaled OpenSim" },
                mm(0),
                mm(1),
                mm(2),
                ab(0),
                ab(1),
                ab(2),
                paper
            );
        }
    }
    let st = &r.deleva.stats;
    let pct = |a: f64, b: f64| (b - a) / a.abs() * 100.0;
    let _ = writeln!(o, "\n### Why Sinew's numbers differ from the paper's\n");
    let (hu, hl) = (st[0][0].torque.abs, st[1][0].torque.abs);
    let (ku, kl) = (st[0][1].torque.abs, st[1][1].torque.abs);
    let (au, al) = (st[0][2].torque.abs, st[1][2].torque.abs);
    let _ = writeln!(
        o,
        "* **Unloaded.** Sinew's peaks (de Leva model: hip {hu:.0}, knee {ku:.0}, ankle {au:.0} N·m, i.e. {:.2}, {:.2}, {:.2} N·m/kg) are ordinary inverse-dynamics \
         values for walking; the paper's hip (45 N·m) is close, its knee (20 N·m) is {:.0} % of ours and it quotes no unloaded ankle. The paper's Fig. 5 shows the \
         LifeMOD knee *driven* by a spline and the ankle as a *servo* (P 1000, D 10): the torques it plots are the drivers' torques along its own simulated gait, \
         not inverse dynamics of a recorded trial with measured ground reactions.",
        hu / cfg.subject.mass_kg,
        ku / cfg.subject.mass_kg,
        au / cfg.subject.mass_kg,
        20.0 / ku * 100.0
    );
    let _ = writeln!(
        o,
        "* **Load on the human.** Sinew's peaks grow by {:.0} % (hip), {:.0} % (knee) and {:.0} % (ankle), of the order of the load-to-body-mass ratio ({:.0} %), \
         because the kinematics are those of unloaded walking and the load enters through the ground reactions at unchanged centres of pressure: each joint's \
         moment grows by the extra ground force times its lever arm. The paper reports hip 45 → 100 N·m (+122 %), knee 20 → 60 N·m (+200 %) and an ankle of 80 N·m \
         (below Sinew's unloaded {au:.0} N·m). Such growth needs a different gait under load (more trunk lean and knee flexion, a load far from the body) — the \
         paper's simulated loaded gait, which we cannot reproduce from its text. Nothing here was tuned to match the paper.",
        pct(hu, hl),
        pct(ku, kl),
        pct(au, al),
        cfg.load.mass_kg / cfg.subject.mass_kg * 100.0
    );
    let (he, ke, ae) = (st[2][0].torque.abs, st[2][1].torque.abs, st[2][2].torque.abs);
    let _ = writeln!(
        o,
        "* **Load on the exoskeleton.** The human's peaks return to {:+.0} % (hip), {:+.0} % (knee) and {:+.0} % (ankle) of the unloaded values: the paper's \
         Fig. 17 claim (\"only slight variation\") holds in Sinew's co-simulation, provided the exoskeleton's passive ankle passes its ground force straight through \
         the ankle (no moment on the human foot) and the controller keeps the cuff torques small.\n",
        pct(hu, he),
        pct(ku, ke),
        pct(au, ae)
    );
    let _ = writeln!(o, "## 3. Joint power and where actuation helps\n");
    let _ = writeln!(o, "Change from unloaded to *load on human* (de Leva model, right leg, one cycle):\n");
    let _ = writeln!(
        o,
        "| joint | Δ max moment (N·m) | Δ min moment (N·m) | relative change of moment range | W⁺ unloaded → loaded (J) | W⁻ unloaded → loaded (J) | relative change of work |\n|---|---|---|---|---|---|---|"
    );
    for (k, e) in r.deleva.effects.iter().enumerate() {
        let _ = writeln!(
            o,
            "| {} | {:+.1} | {:+.1} | {:.0} % | {:.1} → {:.1} | {:.1} → {:.1} | {:.0} % |",
            JOINTS[k].1,
            e.d_torque_max,
            e.d_torque_min,
            e.torque_change_rel * 100.0,
            st[0][k].work_pos_j,
            st[1][k].work_pos_j,
            st[0][k].work_neg_j,
            st[1][k].work_neg_j,
            e.work_change_rel * 100.0
        );
    }
    let mut by_torque: Vec<(usize, f64)> = r.deleva.effects.iter().enumerate().map(|(k, e)| (k, e.torque_change_rel)).collect();
    by_torque.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut by_work: Vec<(usize, f64)> = r.deleva.effects.iter().enumerate().map(|(k, e)| (k, e.work_change_rel)).collect();
    by_work.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut by_abs: Vec<(usize, f64)> = r.deleva.effects.iter().enumerate().map(|(k, e)| (k, e.d_torque_max.abs() + e.d_torque_min.abs())).collect();
    by_abs.sort_by(|a, b| b.1.total_cmp(&a.1));
    let rank = |v: &[(usize, f64)]| v.iter().map(|(k, _)| JOINTS[*k].1).collect::<Vec<_>>().join(" > ");
    let knee_change = r.deleva.effects[1].d_torque_max.abs() + r.deleva.effects[1].d_torque_min.abs();
    let ankle_neg = r.deleva.effects[2].d_torque_min;
    let ankle_note = if ankle_neg.abs() >= 0.1 * st[0][2].torque.min.abs() {
        format!(
            "The ankle's negative (plantarflexion) moment, however, grows by {ankle_neg:+.1} N·m ({:.0} % of its unloaded peak; the knee's two extremes together change by {knee_change:.1} N·m), so in this analysis the ankle's negative side does change.",
            ankle_neg.abs() / st[0][2].torque.min.abs() * 100.0
        )
    } else {
        format!("The ankle's negative (plantarflexion) moment changes by only {ankle_neg:+.1} N·m, as the paper says.")
    };
    let _ = writeln!(
        o,
        "\nRanked by relative change of the moment range: {}; of the work: {}; by absolute moment change: {}. The paper placed actuators at the hip and the knee \
         because their torque and power \"have great changes in both directions\" while the ankle's negative side stays unchanged. {}\n",
        rank(&by_torque),
        rank(&by_work),
        rank(&by_abs),
        ankle_note
    );

    // Controller.
    let c = &r.controller;
    let names = joint_names(r);
    let hw = cfg.exo.hardware;
    let _ = writeln!(o, "## 4. Zero-force interaction control\n");
    let _ = writeln!(
        o,
        "Co-simulation: human angles prescribed from the gait data; exoskeleton ({:.1} kg with the load) coupled at mid-thigh, mid-shank ({:.0} N/m, {:.0} N·s/m) \
         and mid-foot ({:.0} N/m); controller `T_act = K_p·T̂_hm + K_d·dT̂_hm/dt + G(q)` at hips and knees with K_d = {:.3} s × K_p, a {:.0} Hz sensor filter and \
         {:.0} Hz second-order actuator dynamics (ζ = {}). All of these are our choices; the paper gives none.\n",
        c.exo.total_mass_kg,
        cfg.exo.cuff_stiffness_n_per_m,
        cfg.exo.cuff_damping_ns_per_m,
        cfg.exo.foot_stiffness_n_per_m,
        cfg.exo.kd_per_kp_s,
        hw.sensor_cutoff_hz,
        hw.actuator_bandwidth_hz,
        hw.actuator_damping_ratio
    );
    let _ = writeln!(
        o,
        "| K_p | K_L = K_p/(1+K_p) | stable | RMS T_hm hip R (N·m) | RMS T_hm knee R (N·m) | RMS T_hm ankle R (N·m) | RMS error hip / knee (deg) | peak actuator hip / knee R (N·m) |\n|---|---|---|---|---|---|---|---|"
    );
    for (i, s) in c.summaries.iter().enumerate() {
        if c.stable[i] {
            let _ = writeln!(
                o,
                "| {} | {:.3} | yes | {:.2} | {:.2} | {:.2} | {:.2} / {:.2} | {:.0} / {:.0} |",
                s.kp,
                s.kp / (1.0 + s.kp),
                s.rms_t_hm[0],
                s.rms_t_hm[1],
                s.rms_t_hm[2],
                s.rms_error_rad[0].to_degrees(),
                s.rms_error_rad[1].to_degrees(),
                s.peak_t_act[0],
                s.peak_t_act[1]
            );
        } else {
            let _ = writeln!(
                o,
                "| {} | {:.3} | **no** ({}) | — | — | — | — | — |",
                s.kp,
                s.kp / (1.0 + s.kp),
                if s.diverged { "diverged".to_string() } else { format!("grew ×{:.1}", c.growth[i]) }
            );
        }
    }
    if let Some(s0) = c.summaries.iter().find(|s| s.kp == 0.0) {
        let _ = writeln!(
            o,
            "\nThe interaction torque follows `T_hm(K_p) ≈ T_hm(0)/(1 + K_p)` (from K_p = 0: hip {:.1} N·m, knee {:.1} N·m RMS), i.e. Eq. 3 with K_L = K_p/(1+K_p) → 1: \
             q → q_h and T_hm → 0 as the gain grows. The passive ankle ({} in the table) is not actuated and keeps its interaction torque.",
            s0.rms_t_hm[0], s0.rms_t_hm[1], names[2]
        );
    }
    let _ = writeln!(o, "\n**Where it goes unstable** (`stability.csv`):\n");
    match c.critical_bracket {
        Some([a, b]) => {
            let _ = writeln!(
                o,
                "* walking co-simulation: stable at K_p = {a:.2}, unstable at K_p = {b:.2} (a run is unstable if it diverges or its interaction torque grows ×{:.1} over the trial);",
                crate::experiment::GROWTH_LIMIT
            );
        }
        None => {
            let _ = writeln!(o, "* walking co-simulation: no instability within the swept gains;");
        }
    }
    let _ = writeln!(
        o,
        "* linearised multi-joint co-simulation (human frozen standing, exoskeleton hanging): K_p = {};",
        c.linearized_critical.map_or("none below 1000".into(), |k| format!("{k:.2}"))
    );
    for (n, j, k, b, kc) in &c.single_joint {
        let _ = writeln!(
            o,
            "* single joint (paper's Fig. 11) for `{n}`: J = {j:.3} kg·m², K_h = {k:.0} N·m/rad, B_h = {b:.1} N·m·s/rad → critical K_p = {} (Routh–Hurwitz on the degree-5 characteristic polynomial);",
            kc.map_or("none".into(), |x| format!("{x:.2}"))
        );
    }
    let preds: Vec<f64> = c.single_joint.iter().take(2).filter_map(|x| x.4).chain(c.linearized_critical).collect();
    let bracket_note = match c.critical_bracket {
        Some([a, b]) if !preds.is_empty() => {
            let lo = preds.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = preds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if lo <= b && hi >= a {
                format!(
                    "The linear predictions ({lo:.2}–{hi:.2}) bracket the walking co-simulation's critical gain ({a:.2}–{b:.2}), so the paper's single-joint analysis is a fair design tool once the lags are in it."
                )
            } else {
                format!(
                    "The linear predictions ({lo:.2}–{hi:.2}) miss the walking co-simulation's critical gain ({a:.2}–{b:.2}) by {:.0} %: the time-varying posture and stance loads matter.",
                    ((0.5 * (a + b)) / (0.5 * (lo + hi)) - 1.0) * 100.0
                )
            }
        }
        _ => String::new(),
    };
    let _ = writeln!(
        o,
        "\nWith an ideal actuator and sensor the loop is stable for every K_p (Eq. 3 has no right-half-plane pole for K_L < 1); the finite critical gain comes from \
         the actuator and sensor lags against the stiff cuff coupling (each exoskeleton link on its cuffs is a {:.0}–{:.0} Hz oscillator). {bracket_note}\n",
        c.single_joint.iter().map(|x| (x.2 / x.1).sqrt() / (2.0 * std::f64::consts::PI)).fold(f64::INFINITY, f64::min),
        c.single_joint.iter().map(|x| (x.2 / x.1).sqrt() / (2.0 * std::f64::consts::PI)).fold(0.0, f64::max)
    );
    let op = crate::cosim::summarize(&c.operating_run, p.cycle_s[0], p.cycle_s[1]);
    let _ = writeln!(
        o,
        "At the operating gain K_p = {} the exoskeleton's actuators peak at {:.0} N·m (hip) and {:.0} N·m (knee); the human gives the back frame a mean vertical \
         force of {:.1} N (peak {:.1} N; negative: the frame pushes the human up) while {:.0} N of load and exoskeleton weight go to the ground through the \
         exoskeleton.\n",
        c.operating_kp,
        op.peak_t_act[0],
        op.peak_t_act[1],
        op.mean_back_vertical_n,
        op.peak_back_vertical_n,
        c.exo.total_mass_kg * 9.80665
    );
    let _ = writeln!(o, "## 5. The paper's muscle law\n");
    let m = &r.muscle;
    let mc = &cfg.muscle_demo;
    let _ = writeln!(
        o,
        "A flexor/extensor pair obeying Eqs. 1–2 (P = {:.0} N/m, D = {:.0} N·s/m, moment arm {:.3} m, F_max = pCSA·σ_max = {:.0} cm² × {:.2} MPa = {:.0} N) drives \
         the de Leva shank and foot about a fixed knee towards the recorded swing-phase knee angle ({:.3}–{:.3} s):\n",
        mc.p_gain_n_per_m, mc.d_gain_ns_per_m, mc.moment_arm_m, mc.pcsa_cm2, mc.max_stress_mpa, m.f_max_n, m.window_s[0], m.window_s[1]
    );
    let _ = writeln!(o, "| output weight | RMS tracking error (deg) | peak muscle force (N) |\n|---|---|---|");
    for (w, _, e, pk) in &m.runs {
        let _ = writeln!(o, "| {:.0} % | {:.2} | {:.0} |", w * 100.0, e.to_degrees(), pk);
    }
    let _ = writeln!(o, "\n## Files\n");
    for (f, what) in [
        ("human_deleva.osim", "the anthropometric model (OpenSim 4.0 format)"),
        ("exoskeleton.osim", "the exoskeleton linkage"),
        ("segments.csv", "inertial parameters of both human models"),
        ("load_carriage_curves.csv", "moments and powers over the gait cycle (0–100 %), all cases and models"),
        ("load_carriage_peaks.csv", "peaks and work per case and joint"),
        ("load_carriage_torques.svg/.png", "moment curves with the paper's quoted peaks"),
        ("load_carriage_power.svg/.png", "power curves"),
        ("cosim_sweep.csv", "gain sweep of the co-simulation"),
        ("cosim_operating_gain.csv", "co-simulation time series at the operating gain"),
        ("stability.csv", "critical gains"),
        ("interaction_vs_gain.svg/.png", "RMS interaction torque and tracking error vs K_p"),
        ("interaction_timeseries.svg/.png", "interaction torque over the cycle at several gains"),
        ("exo_actuator_torques.svg/.png", "exoskeleton actuator torque beside the human's moments"),
        ("paper_muscle_knee.svg/.png", "the paper's muscle law tracking the knee"),
    ] {
        let _ = writeln!(o, "* `{f}`: {what}");
    }
    if !p.notes.is_empty() {
        let _ = writeln!(o, "\n## Notes\n");
        for n in &p.notes {
            let _ = writeln!(o, "* {n}");
        }
    }
    o
}
