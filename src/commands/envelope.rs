//! `sinew envelope`: the design envelope of the joint drives (peak and RMS
//! torque, peak speed, peak power, work per cycle, torque–speed operating
//! points and envelope), from inverse dynamics of one or more conditions.
//!
//! ```text
//! sinew envelope --model M.osim --coordinates Q.mot [--external-loads EL.xml] [--condition NAME]
//!     [--coordinates Q2.mot [--external-loads EL2.xml] --condition NAME2]... [--only q1,q2]
//!     [--cycle T0,T1]... [--cycles-from-grf FORCE] [--reactions JR.sto]... [--lowpass-hz F] --out-dir DIR
//! ```
//!
//! Each condition runs inverse dynamics (as `sinew id` with muscles
//! excluded); the speeds are the coordinates' spline derivatives at the same
//! frames, and the torques are the generalised forces conjugate to them (for
//! ball-type joints, not OpenSim's angular-velocity basis the ID output uses). Writes `envelope.csv`, `envelope.md`, `operating_points.csv` and
//! `torque_speed_<coordinate>.{svg,png}`. `sinew id --envelope DIR` does the
//! same for one run.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::Args;
use sinew_analyze::envelope::{self, JointEnvelope, JointSeries};
use sinew_id::external_loads::ExternalLoads;
use sinew_id::preprocess::{self, PrepOptions};
use sinew_id::tool::{IdOptions, IdResult};
use sinew_io::storage::StorageTable;
use sinew_model::Model;

#[derive(Args, Debug, Default)]
pub struct EnvelopeArgs {
    #[arg(long)]
    pub model: PathBuf,
    /// Coordinates of each condition (.mot/.sto); repeat per condition.
    #[arg(long, required = true)]
    pub coordinates: Vec<PathBuf>,
    /// ExternalLoads of each condition, in the order of --coordinates (give one per condition, or none).
    #[arg(long)]
    pub external_loads: Vec<PathBuf>,
    /// Condition names, in the order of --coordinates (default: the file stems).
    #[arg(long)]
    pub condition: Vec<String>,
    /// JointReaction outputs of each condition, for the bearing loads (in the order of --coordinates).
    #[arg(long)]
    pub reactions: Vec<PathBuf>,
    /// Only these coordinates (comma-separated; default every coordinate).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// A cycle T0,T1 in seconds; repeatable (default: the whole trial as one cycle).
    #[arg(long, allow_hyphen_values = true)]
    pub cycle: Vec<String>,
    /// Cycles from heel strikes of this external force (vertical force rising through 20 N).
    #[arg(long, conflicts_with = "cycle")]
    pub cycles_from_grf: Option<String>,
    #[arg(long)]
    pub lowpass_hz: Option<f64>,
    #[arg(long)]
    pub out_dir: PathBuf,
}

/// Cycles between consecutive heel strikes of external force `name`.
pub fn cycles_from_grf(r: &IdResult, name: &str) -> anyhow::Result<Vec<[f64; 2]>> {
    let k = r
        .external_forces
        .iter()
        .position(|n| n == name)
        .with_context(|| format!("--cycles-from-grf {name}: no external force of that name (have: {})", r.external_forces.join(", ")))?;
    let fz: Vec<f64> = r.external_vertical_n.iter().map(|row| row[k]).collect();
    let hs = sinew_id::comparison::heel_strikes(&r.times_s, &fz, 20.0);
    if hs.len() < 2 {
        bail!("--cycles-from-grf {name}: {} heel strike(s) found; a cycle needs two", hs.len());
    }
    Ok(hs.windows(2).map(|w| [w[0], w[1]]).collect())
}

fn parse_cycle(s: &str) -> anyhow::Result<[f64; 2]> {
    let v: Vec<f64> = s.split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().with_context(|| format!("--cycle '{s}': expected T0,T1"))?;
    if v.len() != 2 || v[0].is_nan() || v[1].is_nan() || v[0] >= v[1] {
        bail!("--cycle '{s}': expected T0,T1 with T0 < T1");
    }
    Ok([v[0], v[1]])
}

/// The series of one ID run: every coordinate column (or `only`), speeds
/// from the same preparation of the coordinates.
pub fn id_series(model: &Model, coords: &StorageTable, prep: &PrepOptions, r: &IdResult, only: &[String]) -> anyhow::Result<Vec<JointSeries>> {
    let traj = preprocess::prepare(model, coords, prep)?;
    if traj.times_s.len() != r.times_s.len() {
        bail!("internal: {} ID frames but {} prepared frames", r.times_s.len(), traj.times_s.len());
    }
    let mut cols: Vec<usize> = (0..r.coordinates.len()).collect();
    if !only.is_empty() {
        for o in only {
            if model.coordinate_index(o).is_none() {
                bail!("--only: '{o}' is not a coordinate of model '{}'", model.name());
            }
        }
        cols.retain(|&k| only.contains(&model.coordinates()[r.coordinates[k]].name));
    }
    let coords_idx: Vec<sinew_model::CoordIndex> = cols.iter().map(|&k| r.coordinates[k]).collect();
    // ID reports ball-type joints conjugate to OpenSim's angular-velocity
    // speeds; the envelope pairs torques with coordinate rates, so take the
    // generalised forces conjugate to the coordinates (same power).
    let ang = sinew_id::tool::angular_velocity_joints(model);
    let mut full = vec![0.0; model.nq()];
    let tau: Vec<Vec<f64>> = r
        .tau
        .iter()
        .enumerate()
        .map(|(f, row)| {
            full.iter_mut().for_each(|v| *v = 0.0);
            for (k, &c) in r.coordinates.iter().enumerate() {
                full[c] = row[k];
            }
            sinew_id::tool::from_opensim_speeds(&ang, &traj.q[f], &mut full);
            coords_idx.iter().map(|&c| full[c]).collect()
        })
        .collect();
    Ok(envelope::series(model, &coords_idx, &r.times_s, &tau, &traj.qd))
}

/// Compute and write the envelope files for `conditions` (name, series,
/// reactions).
pub fn write(
    model: &Model,
    dir: &Path,
    conditions: &[(String, Vec<JointSeries>, Option<StorageTable>)],
    cycles: &[[f64; 2]],
) -> anyhow::Result<Vec<JointEnvelope>> {
    let mut envs = Vec::new();
    let mut all_series = Vec::new();
    for (name, series, reactions) in conditions {
        for s in series {
            let mut e = envelope::envelope(name, s, cycles);
            if let Some(jr) = reactions {
                let child = model.joint_index(&s.joint).map(|j| model.bodies()[model.joints()[j].child].name.clone()).unwrap_or_default();
                if let Some((f, m)) = envelope::reaction_peaks(jr, &s.joint, &child, cycles) {
                    e.reaction_peak_force_n = Some(f);
                    e.reaction_peak_moment_nm = Some(m);
                }
            }
            envs.push(e);
            all_series.push((name.clone(), envelope::within_cycles(s, cycles)));
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    sinew_io::write_atomic(&dir.join("envelope.csv"), envelope::csv(&envs).as_bytes())?;
    let label = if cycles.is_empty() { "trial" } else { "cycle" };
    let md = format!(
        "# Design envelope\n\n{} condition(s); work per {label}{}.\n\n{}",
        conditions.len(),
        if cycles.is_empty() { " (the whole trial)".to_string() } else { format!(" (mean of {} cycle(s))", cycles.len()) },
        envelope::markdown(&envs, label)
    );
    sinew_io::write_atomic(&dir.join("envelope.md"), md.as_bytes())?;
    sinew_io::write_atomic(&dir.join("operating_points.csv"), envelope::points_csv(&envs, &all_series).as_bytes())?;
    // One torque–speed figure per coordinate: the operating trajectory and
    // the hull of each condition.
    let coords: Vec<String> = {
        let mut v: Vec<String> = Vec::new();
        for e in &envs {
            if !v.contains(&e.coordinate) {
                v.push(e.coordinate.clone());
            }
        }
        v
    };
    for c in &coords {
        let mut panel = sinew_plot::Panel { title: format!("{c}: torque–speed operating points and envelope"), ..Default::default() };
        for (name, s) in all_series.iter().filter(|(_, s)| &s.coordinate == c) {
            let (tu, su) = if s.rotational { ("N·m", "rad/s") } else { ("N", "m/s") };
            panel.x_label = format!("speed ({su})");
            panel.y_label = format!("torque ({tu})");
            panel.series.push(sinew_plot::Series::new(name.clone(), s.speed.clone(), s.torque.clone()));
            if let Some(e) = envs.iter().find(|e| &e.condition == name && &e.coordinate == c) {
                let mut hull =
                    sinew_plot::Series::new(format!("{name} envelope (hull)"), e.hull.iter().map(|p| p.0).collect(), e.hull.iter().map(|p| p.1).collect());
                hull.dashed = true;
                panel.series.push(hull);
            }
        }
        let mut fig = sinew_plot::Figure::new(format!("Design envelope: {c}"));
        fig.panel_size = (800, 560);
        fig.panels.push(panel);
        fig.write_svg_png(&dir.join(format!("torque_speed_{c}")))?;
    }
    Ok(envs)
}

pub fn run(a: EnvelopeArgs) -> anyhow::Result<()> {
    let model = sinew_io::osim::load(&a.model)?;
    let n = a.coordinates.len();
    for (what, len) in [("--external-loads", a.external_loads.len()), ("--condition", a.condition.len()), ("--reactions", a.reactions.len())] {
        if len != 0 && len != n {
            bail!("{what} is given {len} time(s) for {n} condition(s) (--coordinates); give it once per condition or not at all");
        }
    }
    let mut cycles: Vec<[f64; 2]> = a.cycle.iter().map(|s| parse_cycle(s)).collect::<Result<_, _>>()?;
    let prep = PrepOptions { lowpass_hz: a.lowpass_hz, ..Default::default() };
    let mut conditions = Vec::new();
    for i in 0..n {
        let coords = sinew_io::storage::read(&a.coordinates[i])?;
        let loads = match a.external_loads.get(i) {
            None => None,
            Some(p) => {
                let spec = sinew_io::external_loads::read(p)?;
                let table = sinew_io::external_loads::read_data(&spec, p.parent().unwrap_or(Path::new(".")))?;
                Some(ExternalLoads::new(&model, &spec, &table)?)
            }
        };
        let opts = IdOptions { prep: prep.clone(), forces_to_exclude: vec!["Muscles".into()], ..Default::default() };
        let r = sinew_id::tool::run(&model, &coords, loads.as_ref(), &opts)?;
        for w in &r.warnings {
            eprintln!("WARNING: {w}");
        }
        if let Some(f) = &a.cycles_from_grf
            && i == 0
        {
            cycles = cycles_from_grf(&r, f)?;
            eprintln!("cycles from '{f}' heel strikes: {}", cycles.iter().map(|c| format!("{:.3}–{:.3} s", c[0], c[1])).collect::<Vec<_>>().join(", "));
        }
        let series = id_series(&model, &coords, &prep, &r, &a.only)?;
        let name = a
            .condition
            .get(i)
            .cloned()
            .unwrap_or_else(|| a.coordinates[i].file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| format!("condition{i}")));
        let jr = a.reactions.get(i).map(|p| sinew_io::storage::read(p)).transpose()?;
        conditions.push((name, series, jr));
    }
    let envs = write(&model, &a.out_dir, &conditions, &cycles)?;
    eprintln!(
        "design envelope: {} coordinate(s) × {} condition(s) -> {}/envelope.{{csv,md}}, operating_points.csv, torque_speed_*.svg/png",
        envs.len() / n.max(1),
        n,
        a.out_dir.display()
    );
    Ok(())
}
