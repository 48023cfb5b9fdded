//! The bundled study: a TOML file naming the gait data and the subject,
//! load, exoskeleton and controller, run end to end into an output folder.
//!
//! # Study file
//!
//! Paths are relative to the study file. Every section but `[data]` is
//! optional (defaults shown):
//!
//! ```toml
//! name = "exo_load_carriage"
//!
//! [subject]                  # the paper's subject
//! height_cm = 175.0
//! mass_kg = 75.0
//! sex = "male"               # de Leva table
//!
//! [data]                     # the recorded trial and its subject's OpenSim model
//! model = "../models/gait10dof18musc_subject01.osim"
//! coordinates = "../tests/data/exo/subject01_walk_IK.mot"
//! external_loads = "../motions/subject01_walk_grf.xml"
//! lowpass_hz = 6.0           # OpenSim ID's coordinate filter; negative = none
//! # source_mass_kg = 72.6    # default: the model's mass
//! # source_height_cm = 177.5 # default: estimated from its leg length
//! heel_strike_threshold_n = 20.0
//!
//! [load]                     # a backpack
//! mass_kg = 20.0
//! com_m = [-0.15, 0.30, 0.0] # in the torso frame (waist joint), m
//! inertia_kgm2 = [0.35, 0.25, 0.35]
//!
//! [exo]                      # see cosim::ExoParams
//! frame_mass_kg = 5.0
//! [exo.hardware]             # see stability::ControlHardware
//! actuator_bandwidth_hz = 40.0
//!
//! [controller]
//! sweep_kp = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 15]
//! # kp = 4.0                 # gain of the load-carriage case; default: critical / 2
//!
//! [muscle_demo]              # the paper's muscle law on the knee (Eqs. 1-2)
//! p_gain_n_per_m = 2.0e5
//! ```

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::Deserialize;
use sinew_id::payload::Payload;
use sinew_id::preprocess::{self, PrepOptions};
use sinew_model::Model;

use crate::anthropometry::{self, Anthropometric, Sex};
use crate::cosim::{self, ExoParams, Exoskeleton, GroundShares, HumanMotion, Load, RunSummary};
use crate::gait::{GrfFrames, Trial};
use crate::load_carriage::{self, CaseResult, HumanSetup, JointStats, LoadEffect};
use crate::stability::Gains;
use crate::{ExoError, Result};
use sinew_model::{BodyIndex, CoordIndex};

fn d_name() -> String {
    "exo_load_carriage".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    #[serde(default = "d_name")]
    pub name: String,
    #[serde(default)]
    pub subject: SubjectCfg,
    pub data: DataCfg,
    #[serde(default)]
    pub load: LoadCfg,
    #[serde(default)]
    pub exo: ExoParams,
    #[serde(default)]
    pub controller: ControllerCfg,
    #[serde(default)]
    pub muscle_demo: MuscleDemoCfg,
    /// Folder of the study file (paths are relative to it).
    #[serde(skip)]
    pub base_dir: PathBuf,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SubjectCfg {
    pub height_cm: f64,
    pub mass_kg: f64,
    pub sex: Sex,
}

impl Default for SubjectCfg {
    fn default() -> Self {
        Self { height_cm: 175.0, mass_kg: 75.0, sex: Sex::Male }
    }
}

fn d_lowpass() -> f64 {
    6.0
}
fn d_threshold() -> f64 {
    20.0
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataCfg {
    pub model: PathBuf,
    pub coordinates: PathBuf,
    pub external_loads: PathBuf,
    #[serde(default = "d_lowpass")]
    pub lowpass_hz: f64,
    #[serde(default)]
    pub source_mass_kg: Option<f64>,
    #[serde(default)]
    pub source_height_cm: Option<f64>,
    #[serde(default = "d_threshold")]
    pub heel_strike_threshold_n: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoadCfg {
    pub mass_kg: f64,
    pub com_m: [f64; 3],
    pub inertia_kgm2: [f64; 3],
}

impl Default for LoadCfg {
    fn default() -> Self {
        Self { mass_kg: 20.0, com_m: [-0.15, 0.30, 0.0], inertia_kgm2: [0.35, 0.25, 0.35] }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerCfg {
    pub sweep_kp: Vec<f64>,
    /// Gain of the load-on-exoskeleton case; `None` = half the co-simulation's critical gain.
    pub kp: Option<f64>,
    /// Bisection runs between the last stable and the first unstable sweep gain.
    pub bisection_steps: usize,
    /// Gains plotted as time series.
    pub plot_kp: Vec<f64>,
}

impl Default for ControllerCfg {
    fn default() -> Self {
        Self {
            sweep_kp: vec![0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 12.0, 15.0],
            kp: None,
            bisection_steps: 4,
            plot_kp: vec![0.0, 1.0, 4.0],
        }
    }
}

/// The paper's muscle law driving the knee (module [`crate::paper_muscle`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MuscleDemoCfg {
    pub p_gain_n_per_m: f64,
    pub d_gain_ns_per_m: f64,
    pub moment_arm_m: f64,
    pub pcsa_cm2: f64,
    pub max_stress_mpa: f64,
    pub weights: Vec<f64>,
}

impl Default for MuscleDemoCfg {
    fn default() -> Self {
        Self { p_gain_n_per_m: 2.0e5, d_gain_ns_per_m: 4.0e3, moment_arm_m: 0.04, pcsa_cm2: 30.0, max_stress_mpa: 0.3, weights: vec![0.5, 1.0, 2.0] }
    }
}

impl ExperimentConfig {
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| ExoError::Study { path: path.to_path_buf(), msg: format!("cannot read: {e}") })?;
        let mut cfg: ExperimentConfig = toml::from_str(&text).map_err(|e| ExoError::Study { path: path.to_path_buf(), msg: e.to_string() })?;
        cfg.base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        cfg.check().map_err(|msg| ExoError::Study { path: path.to_path_buf(), msg })?;
        Ok(cfg)
    }

    fn check(&self) -> std::result::Result<(), String> {
        let s = &self.subject;
        if !(50.0..=260.0).contains(&s.height_cm) {
            return Err(format!("[subject] height_cm must be 50–260, got {}", s.height_cm));
        }
        if !(5.0..=400.0).contains(&s.mass_kg) {
            return Err(format!("[subject] mass_kg must be 5–400, got {}", s.mass_kg));
        }
        if !(self.load.mass_kg > 0.0) {
            return Err(format!("[load] mass_kg must be positive, got {}", self.load.mass_kg));
        }
        if self.controller.sweep_kp.iter().any(|k| !(*k >= 0.0)) || self.controller.sweep_kp.is_empty() {
            return Err("[controller] sweep_kp must be a non-empty list of gains ≥ 0".into());
        }
        Ok(())
    }

    pub fn path(&self, p: &Path) -> PathBuf {
        if p.is_absolute() { p.to_path_buf() } else { self.base_dir.join(p) }
    }
}

/// Models, trajectories and ground reactions of the study.
pub struct Prepared {
    pub deleva: Anthropometric,
    pub source: Model,
    pub scaled: Model,
    pub source_stature_m: f64,
    pub source_mass_kg: f64,
    pub s_l: f64,
    pub s_m: f64,
    pub trial: Trial,
    pub deleva_setup: HumanSetup,
    pub osim_setup: HumanSetup,
    /// Right heel strikes bounding the analysed gait cycle, s.
    pub cycle_s: [f64; 2],
    pub notes: Vec<String>,
}

pub fn prepare(cfg: &ExperimentConfig) -> Result<Prepared> {
    let h = cfg.subject.height_cm / 100.0;
    let m = cfg.subject.mass_kg;
    let source = sinew_io::osim::load(&cfg.path(&cfg.data.model))?;
    let source_mass_kg = cfg.data.source_mass_kg.unwrap_or_else(|| source.total_mass_kg());
    let source_stature_m = match cfg.data.source_height_cm {
        Some(c) => c / 100.0,
        None => anthropometry::estimate_stature_m(&source, "femur_r", "talus_r", cfg.subject.sex)?,
    };
    let (s_l, s_m) = (h / source_stature_m, m / source_mass_kg);
    let scaled = anthropometry::scale_model(&source, s_l, s_m)?;
    let trial0 = Trial::load(&cfg.path(&cfg.data.coordinates), &cfg.path(&cfg.data.external_loads))?;
    let trial = trial0.scaled(&source, s_l, s_m)?;
    let opts = PrepOptions { lowpass_hz: if cfg.data.lowpass_hz >= 0.0 { Some(cfg.data.lowpass_hz) } else { None }, ..Default::default() };
    let traj_o = preprocess::prepare(&scaled, &trial.coordinates, &opts)?;
    let grf_o = GrfFrames::sample(&scaled, &trial, &traj_o)?;
    let deleva = anthropometry::build(h, m, cfg.subject.sex)?;
    let traj_d = preprocess::prepare(&deleva.model, &trial.coordinates, &opts)?;
    let grf_d = grf_o.transfer(&scaled, &traj_o, &deleva.model, &traj_d)?;
    let hs = trial.heel_strikes("calcn_r", cfg.data.heel_strike_threshold_n)?;
    if hs.len() < 2 {
        return Err(ExoError::HeelStrikes { file: cfg.path(&cfg.data.external_loads), found: hs.len(), threshold_n: cfg.data.heel_strike_threshold_n });
    }
    let mut notes = traj_d.notes.clone();
    notes.push(format!(
        "recorded subject: {:.1} kg, stature {:.3} m ({}); scale factors: length {:.4}, mass {:.4}",
        source_mass_kg,
        source_stature_m,
        if cfg.data.source_height_cm.is_some() { "given" } else { "estimated from the hip–ankle distance" },
        s_l,
        s_m
    ));
    Ok(Prepared {
        deleva_setup: HumanSetup { label: "de Leva".into(), model: deleva.model.clone(), traj: traj_d, grf: grf_d },
        osim_setup: HumanSetup { label: "scaled gait10dof18musc".into(), model: scaled.clone(), traj: traj_o, grf: grf_o },
        deleva,
        source,
        scaled,
        source_stature_m,
        source_mass_kg,
        s_l,
        s_m,
        trial,
        cycle_s: [hs[0], hs[1]],
        notes,
    })
}

/// The reported joints (right side; the analysed cycle is the right foot's).
pub const JOINTS: [(&str, &str); 3] = [("hip_flexion_r", "hip"), ("knee_angle_r", "knee"), ("ankle_angle_r", "ankle")];

/// The load-carriage results of one human model.
pub struct ModelCases {
    pub label: String,
    pub cases: Vec<CaseResult>,
    /// `[case][joint]`.
    pub stats: Vec<Vec<JointStats>>,
    /// Human carries vs unloaded, per joint.
    pub effects: Vec<LoadEffect>,
}

fn model_cases(label: &str, cases: Vec<CaseResult>, cycle: [f64; 2]) -> Result<ModelCases> {
    let stats: Vec<Vec<JointStats>> = cases
        .iter()
        .map(|c| JOINTS.iter().map(|(j, _)| load_carriage::joint_stats(c, j, cycle[0], cycle[1])).collect::<Result<Vec<_>>>())
        .collect::<Result<_>>()?;
    let effects = if stats.len() >= 2 { (0..JOINTS.len()).map(|j| load_carriage::load_effect(&stats[0][j], &stats[1][j])).collect() } else { Vec::new() };
    Ok(ModelCases { label: label.into(), cases, stats, effects })
}

/// Controller analysis.
pub struct ControllerResult {
    pub summaries: Vec<RunSummary>,
    /// Growth ratio of each sweep run (max |T̂| in the last 0.5 s over the max in the first second).
    pub growth: Vec<f64>,
    pub stable: Vec<bool>,
    /// Critical gain bracket from the walking co-simulation.
    pub critical_bracket: Option<[f64; 2]>,
    /// Linearised multi-joint (human frozen standing, no ground load).
    pub linearized_critical: Option<f64>,
    /// Single-joint models (`joint name`, inertia, K_h, B_h, critical K_p).
    pub single_joint: Vec<(String, f64, f64, f64, Option<f64>)>,
    pub operating_kp: f64,
    pub runs_for_plot: Vec<cosim::RunResult>,
    pub operating_run: cosim::RunResult,
    pub exo: Exoskeleton,
}

/// Everything the study computed.
pub struct ExperimentResult {
    pub cfg: ExperimentConfig,
    pub prepared: Prepared,
    pub deleva: ModelCases,
    pub osim: ModelCases,
    pub controller: ControllerResult,
    pub muscle: MuscleDemo,
}

/// Max |T̂| of any sensor state in `[a, b]` from the samples.
fn max_thm(r: &cosim::RunResult, a: f64, b: f64) -> f64 {
    r.samples.iter().filter(|s| s.t_s >= a && s.t_s <= b).flat_map(|s| s.t_hm.iter().map(|v| v.abs())).fold(0.0, f64::max)
}

fn growth_ratio(r: &cosim::RunResult, t0: f64, t1: f64) -> f64 {
    if r.diverged {
        return f64::INFINITY;
    }
    let early = max_thm(r, t0 + 0.1, t0 + 1.0);
    let late = max_thm(r, t1 - 0.5, t1);
    late / early.max(1e-9)
}

/// A run counts as unstable when it diverged or its interaction torque grew
/// by more than this factor from the first second to the last half second.
pub const GROWTH_LIMIT: f64 = 1.5;

pub fn controller(p: &Prepared, cfg: &ExperimentConfig) -> Result<ControllerResult> {
    let d = &p.deleva;
    let load = exo_load(cfg, d);
    let exo = cosim::build_exoskeleton(d, &cfg.exo, Some(&load))?;
    let hm = &p.deleva_setup.model;
    let traj = &p.deleva_setup.traj;
    let motion = HumanMotion::from_trajectory(traj)?;
    let shares = GroundShares::Measured(p.trial.vertical_by_side()?);
    let times = &traj.times_s;
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let mut kps = cfg.controller.sweep_kp.clone();
    kps.sort_by(f64::total_cmp);
    kps.dedup();
    let runs = cosim::sweep(hm, &motion, &exo, &shares, &kps, t0, t1, times)?;
    let growth: Vec<f64> = runs.iter().map(|r| growth_ratio(r, t0, t1)).collect();
    let stable: Vec<bool> = growth.iter().map(|g| *g <= GROWTH_LIMIT).collect();
    let summaries: Vec<RunSummary> = runs.iter().map(|r| cosim::summarize(r, p.cycle_s[0], p.cycle_s[1])).collect();
    // Bracket the critical gain, then bisect.
    let mut bracket = None;
    if let Some(i) = stable.iter().position(|s| !s).filter(|&i| i > 0) {
        {
            let (mut a, mut b) = (kps[i - 1], kps[i]);
            for _ in 0..cfg.controller.bisection_steps {
                let m = 0.5 * (a + b);
                let r = cosim::run(hm, &motion, &exo, &shares, Gains { kp: m, kd_s: cfg.exo.kd_per_kp_s * m }, t0, t1, times)?;
                let g = growth_ratio(&r, t0, t1);
                if g <= GROWTH_LIMIT { a = m } else { b = m }
            }
            bracket = Some([a, b]);
        }
    }
    let q_stand = hm.default_q();
    let linearized_critical = cosim::linearized_critical_kp(hm, &q_stand, &exo, 1e3)?;
    let mut single_joint = Vec::new();
    for (k, &(e, _)) in exo.joints.iter().enumerate().take(2) {
        let sj = cosim::single_joint_model(&q_stand, &exo, k)?;
        let name = exo.model.coordinates()[e].name.clone();
        single_joint.push((name, sj.inertia_kgm2, sj.coupling_stiffness_nm_per_rad, sj.coupling_damping_nms, sj.critical_kp(cfg.exo.kd_per_kp_s, 1e3)));
    }
    let operating_kp = match cfg.controller.kp {
        Some(k) => k,
        None => match bracket {
            Some([a, _]) => (0.5 * a * 10.0).round() / 10.0,
            None => kps.iter().copied().zip(&stable).filter(|(_, s)| **s).map(|(k, _)| k).fold(0.0, f64::max) * 0.5,
        },
    };
    let operating_run = cosim::run(hm, &motion, &exo, &shares, Gains { kp: operating_kp, kd_s: cfg.exo.kd_per_kp_s * operating_kp }, t0, t1, times)?;
    if operating_run.diverged {
        return Err(ExoError::Diverged { kp: operating_kp });
    }
    let mut runs_for_plot = Vec::new();
    for &k in &cfg.controller.plot_kp {
        if let Some(i) = kps.iter().position(|x| (*x - k).abs() < 1e-12) {
            runs_for_plot.push(runs[i].clone());
        } else {
            runs_for_plot.push(cosim::run(hm, &motion, &exo, &shares, Gains { kp: k, kd_s: cfg.exo.kd_per_kp_s * k }, t0, t1, times)?);
        }
    }
    Ok(ControllerResult {
        summaries,
        growth,
        stable,
        critical_bracket: bracket,
        linearized_critical,
        single_joint,
        operating_kp,
        runs_for_plot,
        operating_run,
        exo,
    })
}

/// The load on the exoskeleton frame: the backpack of `[load]` at the same
/// place relative to the pelvis as on the upright torso.
pub fn exo_load(cfg: &ExperimentConfig, d: &Anthropometric) -> Load {
    let w = d.dims.waist_m;
    let c = cfg.load.com_m;
    Load { mass_kg: cfg.load.mass_kg, com_m: [w.x + c[0], w.y + c[1], w.z + c[2]], inertia_kgm2: cfg.load.inertia_kgm2 }
}

pub fn torso_payload(cfg: &ExperimentConfig) -> Payload {
    Payload { body: "torso".into(), mass_kg: cfg.load.mass_kg, com_m: Vector3::from(cfg.load.com_m), inertia_kgm2: Vector3::from(cfg.load.inertia_kgm2) }
}

/// The paper's muscle law on the knee: the shank and foot of the de Leva
/// model hanging from a fixed knee, driven by a flexor/extensor pair of
/// paper muscles towards the recorded knee angle of the swing phase.
pub struct MuscleDemo {
    pub times_s: Vec<f64>,
    pub desired_rad: Vec<f64>,
    /// `(weight, angle trajectory, RMS error rad, peak muscle force N)`.
    pub runs: Vec<(f64, Vec<f64>, f64, f64)>,
    pub f_max_n: f64,
    pub window_s: [f64; 2],
}

pub fn muscle_demo(p: &Prepared, cfg: &ExperimentConfig) -> Result<MuscleDemo> {
    use crate::paper_muscle::{LinearPathMuscle, PaperMuscle, f_max_from_pcsa};
    use sinew_id::forward_dynamics::MultibodySystem;
    use sinew_id::integrators::{Dopri5, Flow};
    let d = &p.deleva;
    let hm = &d.model;
    // A pendulum model: shank + foot rigidly, about the knee (thigh vertical and fixed).
    let tib = &hm.bodies()[hm.body_index("tibia_r").ok_or_else(|| ExoError::UnknownBody { model: hm.name().to_string(), body: "tibia_r".into() })?];
    let ft = &hm.bodies()[hm.body_index("calcn_r").ok_or_else(|| ExoError::UnknownBody { model: hm.name().to_string(), body: "calcn_r".into() })?];
    let foot_origin = Vector3::new(-d.dims.heel_to_ankle_m, -d.dims.shank_m - d.dims.ankle_height_m, 0.0);
    let seg = anthropometry::Segment::combine(&[
        anthropometry::Segment { mass_kg: tib.mass_kg, com_m: tib.mass_center_m, inertia_kgm2: tib.inertia_com },
        anthropometry::Segment { mass_kg: ft.mass_kg, com_m: ft.mass_center_m + foot_origin, inertia_kgm2: ft.inertia_com },
    ]);
    let mut b = sinew_model::ModelBuilder::new("paper_muscle_knee");
    b.add_body(sinew_model::Body { name: "shank_foot".into(), mass_kg: seg.mass_kg, mass_center_m: seg.com_m, inertia_com: seg.inertia_kgm2 })?;
    b.coordinates = vec![sinew_model::Coordinate {
        name: "knee_angle_r".into(),
        motion_type: sinew_model::MotionType::Rotational,
        default_value: 0.0,
        range: [-2.5, 0.5],
        clamped: false,
        locked: false,
        joint: 0,
    }];
    b.joints = vec![sinew_model::Joint {
        name: "knee".into(),
        kind: sinew_model::JointKind::Transform("PinJoint".into()),
        parent: BodyIndex::GROUND,
        child: BodyIndex(1),
        x_parent_f: nalgebra::Isometry3::identity(),
        x_child_m: nalgebra::Isometry3::identity(),
        axes: vec![sinew_model::TransformAxis {
            kind: sinew_model::AxisKind::Rotation,
            axis: nalgebra::Unit::new_normalize(Vector3::z()),
            coordinate: Some(CoordIndex(0)),
            function: sinew_model::Function::Linear { slope: 1.0, intercept: 0.0 },
        }],
        coordinates: vec![CoordIndex(0)],
    }];
    let model = b.build()?;
    // Desired: the recorded right knee angle from toe-off to heel strike (swing).
    let traj = &p.deleva_setup.traj;
    let kc =
        hm.coordinate_index("knee_angle_r").ok_or_else(|| ExoError::UnknownCoordinate { model: hm.name().to_string(), coordinate: "knee_angle_r".into() })?;
    let vf = p.trial.vertical_by_side()?;
    // Swing: the right foot unloaded, inside the cycle.
    let swing: Vec<usize> = (0..traj.times_s.len())
        .filter(|&f| {
            let t = traj.times_s[f];
            t > p.cycle_s[0] && t < p.cycle_s[1] && vf.shares(t)[0] == 0.0 && vf.shares(t)[1] > 0.0
        })
        .collect();
    let (Some(&f0), Some(&f1)) = (swing.first(), swing.last()) else {
        return Err(ExoError::NoSwing);
    };
    let motion = HumanMotion::from_trajectory(traj)?;
    let nh = hm.nq();
    let des = move |t: f64| {
        let (mut q, mut qd, mut qdd) = (vec![0.0; nh], vec![0.0; nh], vec![0.0; nh]);
        motion.eval(t, &mut q, &mut qd, &mut qdd);
        (q[kc], qd[kc])
    };
    let mc = &cfg.muscle_demo;
    let f_max = f_max_from_pcsa(mc.pcsa_cm2 * 1e-4, mc.max_stress_mpa * 1e6);
    let (t0, t1) = (traj.times_s[f0], traj.times_s[f1]);
    let times: Vec<f64> = traj.times_s[f0..=f1].to_vec();
    let desired: Vec<f64> = times.iter().map(|&t| des(t).0).collect();
    let mut runs = Vec::new();
    for &w in &mc.weights {
        let m = PaperMuscle::new("knee", mc.p_gain_n_per_m, mc.d_gain_ns_per_m, f_max, w)?;
        let l0 = 0.3;
        // Extensor (quadriceps) shortens as knee_angle grows (extension): r > 0.
        let ext = LinearPathMuscle {
            muscle: PaperMuscle { name: "extensor".into(), ..m.clone() },
            coordinate: 0,
            moment_arm_m: mc.moment_arm_m,
            length_at_zero_m: l0,
            q0: 0.0,
        };
        let flx = LinearPathMuscle {
            muscle: PaperMuscle { name: "flexor".into(), ..m },
            coordinate: 0,
            moment_arm_m: -mc.moment_arm_m,
            length_at_zero_m: l0,
            q0: 0.0,
        };
        let des2 = des.clone();
        let peak = std::cell::Cell::new(0.0f64);
        let mut sys = MultibodySystem::new(&model, |t, q, qd, tau| {
            let (qd_, vd_) = des2(t);
            let a = ext.generalized_force(q[0], qd[0], qd_, vd_);
            let b = flx.generalized_force(q[0], qd[0], qd_, vd_);
            peak.set(peak.get().max((a / ext.moment_arm_m).abs()).max((b / flx.moment_arm_m).abs()));
            tau[0] = a + b;
        });
        let (q0, v0) = des(t0);
        let mut out = Vec::new();
        Dopri5::with_tolerances(1e-8, 1e-10).integrate(&mut sys, t0, &[q0, v0], t1, &times, |t, y| {
            if times.iter().any(|s| (s - t).abs() < 1e-12) {
                out.push(y[0]);
            }
            Flow::Continue
        })?;
        let n = out.len().min(desired.len());
        let rms = (out.iter().zip(&desired).take(n).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n.max(1) as f64).sqrt();
        runs.push((w, out, rms, peak.get()));
    }
    Ok(MuscleDemo { times_s: times, desired_rad: desired, runs, f_max_n: f_max, window_s: [t0, t1] })
}

/// Run the whole study (no files written; see [`write_outputs`]).
pub fn run(cfg: ExperimentConfig) -> Result<ExperimentResult> {
    let p = prepare(&cfg)?;
    let load = torso_payload(&cfg);
    let dc = vec![load_carriage::unloaded(&p.deleva_setup)?, load_carriage::human_carries(&p.deleva_setup, &load)?];
    let oc = vec![load_carriage::unloaded(&p.osim_setup)?, load_carriage::human_carries(&p.osim_setup, &load)?];
    let ctl = controller(&p, &cfg)?;
    let cuff_bodies: Vec<BodyIndex> = ctl.exo.cuffs.iter().map(|c| c.human_body).collect();
    let pelvis =
        p.deleva.model.body_index("pelvis").ok_or_else(|| ExoError::UnknownBody { model: p.deleva.model.name().to_string(), body: "pelvis".into() })?;
    let mut dc = dc;
    dc.push(load_carriage::exo_carries(&p.deleva_setup, &ctl.operating_run.samples, &cuff_bodies, pelvis)?);
    let deleva = model_cases("de Leva model", dc, p.cycle_s)?;
    let osim = model_cases("scaled gait10dof18musc", oc, p.cycle_s)?;
    let muscle = muscle_demo(&p, &cfg)?;
    Ok(ExperimentResult { cfg, prepared: p, deleva, osim, controller: ctl, muscle })
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    sinew_io::write_atomic(path, text.as_bytes())?;
    Ok(())
}

/// Write CSVs, plots, the `.osim` model and the Markdown report into
/// `out`; returns the report's path.
pub fn write_outputs(r: &ExperimentResult, out: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(out).map_err(|e| ExoError::Write { path: out.to_path_buf(), source: e })?;
    let p = &r.prepared;
    crate::osim_export::write(
        &p.deleva.model,
        "Sinew anthropometric model: segment parameters of de Leva (1996) J Biomech 29:1223-1230, Table 4",
        &out.join("human_deleva.osim"),
    )?;
    crate::osim_export::write(&r.controller.exo.model, "Sinew exoskeleton linkage (crates/sinew-exo/src/cosim.rs)", &out.join("exoskeleton.osim"))?;
    write_text(&out.join("segments.csv"), &crate::report::segments_csv(r))?;
    write_text(&out.join("load_carriage_curves.csv"), &crate::report::curves_csv(r))?;
    write_text(&out.join("load_carriage_peaks.csv"), &crate::report::peaks_csv(r))?;
    write_text(&out.join("cosim_sweep.csv"), &crate::report::sweep_csv(r))?;
    write_text(&out.join("cosim_operating_gain.csv"), &crate::report::operating_csv(r))?;
    write_text(&out.join("stability.csv"), &crate::report::stability_csv(r))?;
    crate::report::plots(r, out)?;
    let report = out.join("report.md");
    write_text(&report, &crate::report::markdown(r))?;
    Ok(report)
}
