//! The source papers' tables, as the command line makes them: the Han, Feng
//! & Zhu recomputation (`sinew metrics han-feng-zhu-report`), the upper-limb
//! arm paper's algebra check (`sinew dh paper-check`) and the lower-limb
//! exoskeleton study (`sinew exo study`). The reports are the library's
//! Markdown text, which the Python half reads into DataFrames; the numbers
//! behind them also cross at full precision (`han_feng_zhu_data`,
//! `upper_limb_arm_algebra`).

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sinew_exo::experiment::{self, ExperimentConfig};
use sinew_rehab::han_feng_zhu as hfz;

use crate::errors;

/// Han, Feng & Zhu's Tables 1, 2, 4–9 recomputed, beside the printed values
/// (`sinew metrics han-feng-zhu-report`), as Markdown.
#[pyfunction]
pub fn han_feng_zhu_report(py: Python<'_>) -> String {
    py.detach(sinew_rehab::han_feng_zhu::report)
}

/// Han, Feng & Zhu's recomputed numbers at full precision: `fits` (one
/// dict per trajectory table and mechanism), `table8_rms`, `table9`,
/// `table7_swing`, `table6_two_link`, `profiles` (Tables 4/5) and
/// `comparisons` (every row of the report's claims table).
#[pyfunction]
pub fn han_feng_zhu_data(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let (t6, t7) = (hfz::table6(), hfz::table7());
    let fits: Vec<(&hfz::TrajectoryTable, &str, hfz::Fit)> = vec![
        (&t6, "exoskeleton", hfz::fit(&t6.human, &t6.exoskeleton)),
        (&t6, "end-effector", hfz::fit(&t6.human, &t6.end_effector)),
        (&t7, "exoskeleton", hfz::fit(&t7.human, &t7.exoskeleton)),
        (&t7, "end-effector", hfz::fit(&t7.human, &t7.end_effector)),
    ];
    let d = PyDict::new(py);
    let rows = PyList::empty(py);
    for (t, mech, f) in &fits {
        let r = PyDict::new(py);
        r.set_item("table", t.table)?;
        r.set_item("movement", t.movement)?;
        r.set_item("mechanism", *mech)?;
        r.set_item("samples", t.human.len())?;
        r.set_item("r2_pooled", f.r2.pooled)?;
        r.set_item("r2_flattened", f.r2.flattened)?;
        r.set_item("r2_x", f.r2.per_axis[0])?;
        r.set_item("r2_y", f.r2.per_axis[1])?;
        r.set_item("pearson_r2_x", f.pearson_r2[0])?;
        r.set_item("pearson_r2_y", f.pearson_r2[1])?;
        r.set_item("rmse_m", f.rmse.euclidean)?;
        r.set_item("frechet_m", f.frechet_m)?;
        r.set_item("frechet_linear_memory_m", f.frechet_linear_memory_m)?;
        r.set_item("endpoint_bound_m", f.endpoint_bound_m)?;
        r.set_item("max_distance_m", f.max_distance_m)?;
        r.set_item("mean_distance_m", f.mean_distance_m)?;
        rows.append(r)?;
    }
    d.set_item("fits", rows)?;
    let t8: Vec<(&str, &str, f64, f64)> =
        hfz::TABLE8_PRINTED_RMS.iter().zip(hfz::table8_rms()).map(|(&(label, text, value, _), rms)| (label, text, value, rms)).collect();
    d.set_item("table8_rms", t8)?;
    let t9: Vec<(&str, u32, u32, u32, i64, i64)> =
        hfz::table9().into_iter().map(|r| (r.mechanism, r.moving_links, r.lower_pairs, r.higher_pairs, r.printed_f, r.recomputed_f)).collect();
    d.set_item("table9", t9)?;
    let s = hfz::table7_swing();
    let sw = PyDict::new(py);
    for (k, v) in [
        ("start_deg", s.start_deg),
        ("end_deg", s.end_deg),
        ("radius_min_m", s.radius_min_m),
        ("radius_max_m", s.radius_max_m),
        ("progress_1s", s.progress_1s),
        ("progress_3s", s.progress_3s),
    ] {
        sw.set_item(k, v)?;
    }
    d.set_item("table7_swing", sw)?;
    let t = hfz::table6_two_link();
    let tl = PyDict::new(py);
    for (k, v) in [
        ("upper_arm_m", t.upper_arm_m),
        ("forearm_m", t.forearm_m),
        ("rms_residual_m", t.rms_residual_m),
        ("max_residual_m", t.max_residual_m),
        ("progress_1s", t.progress_1s),
        ("progress_3s", t.progress_3s),
    ] {
        tl.set_item(k, v)?;
    }
    d.set_item("table6_two_link", tl)?;
    let profiles: Vec<(&str, &str, &str, f64, f64, f64)> =
        hfz::profile_rows().iter().map(|r| (r.table, r.joint, r.movement, r.rom_deg.0, r.rom_deg.1, r.max_deviation_deg())).collect();
    d.set_item("profiles", profiles)?;
    let comparisons: Vec<(&str, String, String, String, String, bool)> =
        hfz::comparisons().into_iter().map(|c| (c.source, c.quantity, c.paper, c.sinew, c.difference, c.verdict == hfz::Verdict::Agrees)).collect();
    d.set_item("comparisons", comparisons)?;
    Ok(d)
}

/// The upper-limb arm paper's algebra check at full precision: per printed
/// matrix (title, entries compared, [(row, col, printed, composed,
/// max |diff|)] of the entries that disagree).
#[pyfunction]
pub fn upper_limb_arm_algebra(py: Python<'_>) -> Vec<(String, usize, Vec<(usize, usize, String, String, f64)>)> {
    let checks = py.detach(|| sinew_dh::paper::algebra_check(&sinew_dh::paper::Lengths::of_bundled_chain()));
    checks
        .into_iter()
        .map(|c| (c.title, c.n_entries, c.disagreements.into_iter().map(|d| (d.row, d.col, d.printed, d.composed, d.max_abs_diff)).collect()))
        .collect()
}

/// The upper-limb arm paper's printed algebra (eqs. 7–21) against the products of
/// its elementary rotations on the bundled chain (`sinew dh paper-check`),
/// as Markdown.
#[pyfunction]
pub fn upper_limb_arm_check(py: Python<'_>) -> String {
    py.detach(|| sinew_dh::paper::algebra_report(&sinew_dh::paper::Lengths::of_bundled_chain()))
}

/// Run the exoskeleton study of `config` (its keys overridden by the
/// arguments given: the command line's flags, and the `[controller]` gain
/// sweep) into `out`; returns the report's path.
#[pyfunction]
#[pyo3(signature = (config, out, height_cm=None, mass_kg=None, load_kg=None, kp=None, sweep_kp=None, bisection_steps=None, plot_kp=None))]
#[allow(clippy::too_many_arguments)]
pub fn exo_study(
    py: Python<'_>,
    config: PathBuf,
    out: PathBuf,
    height_cm: Option<f64>,
    mass_kg: Option<f64>,
    load_kg: Option<f64>,
    kp: Option<f64>,
    sweep_kp: Option<Vec<f64>>,
    bisection_steps: Option<usize>,
    plot_kp: Option<Vec<f64>>,
) -> PyResult<String> {
    let mut cfg = py.detach(|| ExperimentConfig::read(&config)).map_err(|e| errors::exo(py, &e))?;
    if let Some(h) = height_cm {
        cfg.subject.height_cm = h;
    }
    if let Some(m) = mass_kg {
        cfg.subject.mass_kg = m;
    }
    if let Some(l) = load_kg {
        if !(l > 0.0) {
            return Err(errors::setting(py, format!("load_kg must be positive, got {l}")));
        }
        cfg.load.mass_kg = l;
    }
    if let Some(k) = kp {
        if !(k >= 0.0) {
            return Err(errors::setting(py, format!("kp must be ≥ 0, got {k}")));
        }
        cfg.controller.kp = Some(k);
    }
    if let Some(s) = sweep_kp {
        if s.is_empty() || s.iter().any(|k| !(*k >= 0.0)) {
            return Err(errors::setting(py, format!("sweep_kp must be a non-empty list of gains ≥ 0, got {s:?}")));
        }
        cfg.controller.sweep_kp = s;
    }
    if let Some(b) = bisection_steps {
        cfg.controller.bisection_steps = b;
    }
    if let Some(p) = plot_kp {
        cfg.controller.plot_kp = p;
    }
    let report = py.detach(|| experiment::run(cfg).and_then(|r| experiment::write_outputs(&r, &out))).map_err(|e| errors::exo(py, &e))?;
    Ok(report.display().to_string())
}
