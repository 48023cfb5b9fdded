//! Study files: which models, trials, load conditions and stages to run.
//!
//! A study is TOML; paths are relative to the study file. Example:
//!
//! ```toml
//! name = "demo"                 # results go to <output_dir>/<name>/
//! output_dir = "../outputs"     # default: "outputs" beside the study file
//!
//! [defaults]
//! stages = ["ik", "id", "so"]
//! lowpass_hz = 6.0              # coordinates low-pass before ID/SO (0 = off)
//! # time = [0.5, 1.5]
//!
//! [models.gait]
//! file = "../models/gait10dof18musc_subject01.osim"
//! ik_tasks = "gait_ik_tasks.xml"        # optional IKTaskSet
//! actuators = "gait_reserves.xml"       # optional SO reserves
//! # auto_reserves = 1.0                 # or: a 1 N·m reserve on every free coordinate
//! # allow_unsupported = true            # run without elements Sinew cannot simulate (recorded)
//!
//! [conditions.unloaded]
//! [conditions.backpack20]
//! payloads = [{ body = "torso", mass_kg = 20.0, com_m = [-0.15, 0.25, 0.0] }]
//! estimate_loaded_grf = true
//!
//! [[trials]]
//! name = "walk"
//! model = "gait"
//! markers = "../motions/subject01_walk.trc"
//! grf = "../motions/subject01_walk_grf.mot"
//! external_loads = "../motions/subject01_walk_grf.xml"
//! conditions = ["unloaded", "backpack20"]
//!
//! [muscle_groups]
//! "upper arm" = ["BIClong", "BICshort", "TRIlong"]
//!
//! # With "analyze" in `stages` (after "so"): OpenSim's analyses on the
//! # job's IK motion, joint reactions from its SO forces (see
//! # `stages::analyze`).
//! [analyze]
//! analyses = ["JointReaction"]
//! joint_reactions = [{ joint = "knee_r", on = "child", in = "child" }]
//! ```
//!
//! Each (trial, condition) pair is a [`Job`], named `<trial>` or
//! `<trial>__<condition>` when the trial has several conditions.
//!
//! # C3D trials
//!
//! `c3d = "walk.c3d"` gives a trial's markers and force plates in one file,
//! read directly (no separate `sinew c3d convert`); `markers = "walk.c3d"`
//! means the same. The plates' columns are named as `sinew c3d convert`
//! names them (`<n>_ground_force_v*`, `<n>_ground_force_p*`,
//! `<n>_ground_torque_*`, plate `n` from 1 in `FORCE_PLATFORM` order):
//!
//! ```toml
//! [defaults]
//! lab_to_opensim = "x:-90"      # Z-up lab → OpenSim's Y-up (default: none)
//! min_vertical_force_n = 20.0   # a plate below this is unloaded (default 20 N)
//!
//! [[trials]]
//! name = "walk"
//! model = "gait"
//! c3d = "../motions/walk.c3d"
//! force_plates = [{ plate = 1, body = "calcn_l" }, { plate = 2, body = "calcn_r" }]
//! # or: external_loads = "walk_grf.xml"  (its <datafile> is ignored)
//! # lab_to_opensim = "x:-90"      # the trial's own; "" = no rotation
//! # min_vertical_force_n = 20.0
//! ```
//!
//! * `lab_to_opensim` (the syntax of `sinew c3d convert --rotate`:
//!   `AXIS:DEG[,AXIS:DEG…]`, applied in order) rotates markers, forces,
//!   centres of pressure and torques alike; lengths are converted from
//!   `POINT:UNITS` to metres when the file is read.
//! * `force_plates` builds the ExternalLoads in memory: each plate's force,
//!   point and torque applied to its body, expressed in ground. Plates not
//!   listed load nothing. `external_loads` instead takes an ExternalLoads
//!   file naming the plates' columns (as `sinew c3d convert` writes its
//!   template). With neither, ID and SO run without ground reactions.
//! * With `grf = "x.mot"` only the markers are read from the C3D file and
//!   the ground reactions come from `grf` and `external_loads` as for a
//!   `.trc` trial. Conversely `grf = "walk.c3d"` beside `markers =
//!   "walk.trc"` takes only the plates from the C3D file (the `.trc` must
//!   already be in OpenSim's frame; `lab_to_opensim` turns the plates).
//! * The job writes `<trial>.trc`, `<trial>_grf.mot` and `<trial>_grf.xml`
//!   (what `sinew c3d convert --rotate` would write, with the bodies set)
//!   into its folder, and its stages read them: see
//!   [`crate::trial_input`]. The low-pass `lowpass_hz` applies to the
//!   coordinates as for any trial; ground reactions are used as measured.
//!
//! Subjects: a trial may name a `[[subjects]]` entry instead of a model.
//! The subject's model is scaled from a generic one by the `scale` stage
//! (OpenSim's ScaleTool, see `stages::scale`), once per run, before the
//! subject's trials, into `<output>/subjects/<subject>/`:
//!
//! ```toml
//! [[subjects]]
//! name = "subject01"
//! mass_kg = 72.6                # overrides the setup's <mass>
//! height_m = 1.8034             # recorded only, as OpenSim's <height>
//! scale_setup = "subject01_Setup_Scale.xml"   # an OpenSim ScaleTool setup
//! # static_trial = "static.trc" # replaces the setup's <marker_file>s
//! # Or, without a setup: generic_model = "gait2392.osim", static_trial,
//! # mass_kg, measurements = "measurements.xml" (default: one measurement
//! # per body from its markers), marker_set = "markers.xml",
//! # marker_placer = true.
//! # time = [1.0, 2.0]           # static-trial window (default: the setup's)
//! # lenient = true              # skip what OpenSim skips (as warnings)
//! ik_tasks = "subject01_Setup_IK.xml"         # as for [models.*]
//! actuators = "residuals.xml"
//!
//! [[trials]]
//! name = "walk"
//! subject = "subject01"         # runs on the subject's scaled model
//! markers = "walk.trc"
//! ```
//!
//! A subject whose scaling fails fails its trials (with the reason); the
//! other subjects' trials still run.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::PipelineError;

/// A rigid load welded to a body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    pub body: String,
    pub mass_kg: f64,
    /// Centre of mass in the body's frame, m.
    pub com_m: [f64; 3],
    /// Principal moments of inertia about the centre of mass, kg·m².
    #[serde(default)]
    pub inertia_kg_m2: Option<[f64; 3]>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConditionSpec {
    #[serde(default)]
    pub payloads: Vec<PayloadSpec>,
    /// Estimate the ground reactions under load from unloaded recordings
    /// (see `sinew-id`'s documentation); otherwise the GRF are used as given.
    #[serde(default)]
    pub estimate_loaded_grf: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    pub file: PathBuf,
    #[serde(default)]
    pub ik_tasks: Option<PathBuf>,
    #[serde(default)]
    pub actuators: Option<PathBuf>,
    /// SO: add a reserve CoordinateActuator with this optimal force on
    /// every free coordinate that has none (instead of, or besides, an
    /// `actuators` file).
    #[serde(default)]
    pub auto_reserves: Option<f64>,
    /// Run although the model has elements Sinew cannot simulate faithfully
    /// (refused by default); they are left out and listed in every output
    /// header and in the job's manifest (`unsupported_dropped`).
    #[serde(default)]
    pub allow_unsupported: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialSpec {
    pub name: String,
    /// A `[models.*]` entry; or give `subject`.
    #[serde(default)]
    pub model: Option<String>,
    /// A `[[subjects]]` entry: the trial runs on the subject's scaled model.
    #[serde(default)]
    pub subject: Option<String>,
    #[serde(default)]
    pub markers: Option<PathBuf>,
    /// Coordinates instead of (or besides) markers: IK is skipped when given.
    #[serde(default)]
    pub coordinates: Option<PathBuf>,
    #[serde(default)]
    pub grf: Option<PathBuf>,
    #[serde(default)]
    pub external_loads: Option<PathBuf>,
    #[serde(default)]
    pub conditions: Vec<String>,
    #[serde(default)]
    pub time: Option<[f64; 2]>,
    #[serde(default)]
    pub stages: Option<Vec<Stage>>,
    /// Markers and force plates from one C3D file (see "C3D trials").
    #[serde(default)]
    pub c3d: Option<PathBuf>,
    /// Lab frame → OpenSim's, e.g. `x:-90` (overrides the default's).
    #[serde(default)]
    pub lab_to_opensim: Option<String>,
    /// Which body each force plate of the C3D file loads.
    #[serde(default)]
    pub force_plates: Option<Vec<crate::trial_input::PlateLoad>>,
    /// Vertical force below which a plate is unloaded, N.
    #[serde(default)]
    pub min_vertical_force_n: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Ik,
    Id,
    So,
    /// Han, Feng & Zhu's exoskeleton vs end-effector comparison on the
    /// job's coordinates (settings in the study's `[mechanism]` table).
    Mechanism,
    /// OpenSim's AnalyzeTool analyses on the job's IK motion and SO forces
    /// (settings in the study's `[analyze]` table).
    Analyze,
}

/// `[mechanism]`: settings of the exoskeleton vs end-effector comparison
/// (see `sinew-rehab`). Every field is optional.
///
/// ```toml
/// [mechanism]
/// hand_body = "hand"                 # traction and trajectory body
/// # hand_point_m = [0.0, -0.07, 0.01] # default: the hand's centre of mass
/// upper_arm_body = "humerus"
/// forearm_body = "radius"
/// link_area_m2 = 1.445e-4            # aluminium tube, 25 x 2 mm
/// threshold_nm = 40.0
/// exo_shoulder = "start"             # start | mean | follow
/// exo_shoulder_offset_m = [0.0, 0.0, 0.0]
/// # cuff_stiffness_n_per_m = 2000.0
/// end_effector = "planar"            # planar | spatial
/// hand_force_damping_m = 0.01
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanismSpec {
    #[serde(default = "default_hand")]
    pub hand_body: String,
    #[serde(default)]
    pub hand_point_m: Option<[f64; 3]>,
    #[serde(default = "default_upper_arm")]
    pub upper_arm_body: String,
    #[serde(default = "default_forearm")]
    pub forearm_body: String,
    #[serde(default = "default_link_area")]
    pub link_area_m2: f64,
    #[serde(default = "default_threshold")]
    pub threshold_nm: f64,
    #[serde(default = "default_exo_shoulder")]
    pub exo_shoulder: String,
    #[serde(default)]
    pub exo_shoulder_offset_m: [f64; 3],
    #[serde(default)]
    pub cuff_stiffness_n_per_m: Option<f64>,
    #[serde(default = "default_end_effector")]
    pub end_effector: String,
    #[serde(default = "default_damping")]
    pub hand_force_damping_m: f64,
}

fn default_hand() -> String {
    "hand".into()
}
fn default_upper_arm() -> String {
    "humerus".into()
}
fn default_forearm() -> String {
    "radius".into()
}
fn default_link_area() -> f64 {
    1.445e-4
}
fn default_threshold() -> f64 {
    40.0
}
fn default_exo_shoulder() -> String {
    "start".into()
}
fn default_end_effector() -> String {
    "planar".into()
}
fn default_damping() -> f64 {
    0.01
}

impl Default for MechanismSpec {
    fn default() -> Self {
        toml::from_str("").expect("every field has a default")
    }
}

impl MechanismSpec {
    fn validate(&self) -> Result<(), String> {
        if !["start", "mean", "follow"].contains(&self.exo_shoulder.as_str()) {
            return Err(format!("[mechanism] exo_shoulder = '{}': expected \"start\", \"mean\" or \"follow\"", self.exo_shoulder));
        }
        if !["planar", "spatial"].contains(&self.end_effector.as_str()) {
            return Err(format!("[mechanism] end_effector = '{}': expected \"planar\" or \"spatial\"", self.end_effector));
        }
        Ok(())
    }
}

/// `[so]`: options of static optimisation, as `sinew so` has them. The
/// defaults are OpenSim's; each other value makes the result differ from
/// OpenSim's by design. Reserves are the model's (`actuators`,
/// `auto_reserves` of `[models.*]`).
///
/// ```toml
/// [so]
/// activation_exponent = 2.0          # p of the cost Σ aᵢᵖ (≥ 1)
/// include_passive_force = false      # passive fibre forces in the moment balance
/// volume_weighted = false            # cost weighted by muscle volume
/// # moment_matching_weight = 1e6     # least-squares moment matching instead of equality
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoSpec {
    #[serde(default = "default_exponent")]
    pub activation_exponent: f64,
    #[serde(default)]
    pub include_passive_force: bool,
    #[serde(default)]
    pub volume_weighted: bool,
    #[serde(default)]
    pub moment_matching_weight: Option<f64>,
}

fn default_exponent() -> f64 {
    2.0
}

impl Default for SoSpec {
    fn default() -> Self {
        Self { activation_exponent: default_exponent(), include_passive_force: false, volume_weighted: false, moment_matching_weight: None }
    }
}

impl SoSpec {
    /// OpenSim's SO (every option at its default)?
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    fn validate(&self) -> Result<(), String> {
        if !(self.activation_exponent.is_finite() && self.activation_exponent >= 1.0) {
            return Err(format!("[so] activation_exponent = {}: expected a number ≥ 1", self.activation_exponent));
        }
        if let Some(w) = self.moment_matching_weight
            && !(w.is_finite() && w > 0.0)
        {
            return Err(format!("[so] moment_matching_weight = {w}: expected a positive number"));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Defaults {
    #[serde(default = "default_stages")]
    pub stages: Vec<Stage>,
    #[serde(default)]
    pub lowpass_hz: f64,
    #[serde(default)]
    pub time: Option<[f64; 2]>,
    /// Fill marker gaps up to this many frames before IK (0 = never).
    #[serde(default)]
    pub fill_gaps_frames: usize,
    /// Read `.trc` files with short rows, fewer rows than `NumFrames` or a
    /// `NumMarkers` that disagrees with the names (as warnings; by default
    /// these are errors: the marks of a truncated file).
    #[serde(default)]
    pub allow_ragged_trc: bool,
    /// C3D trials: the rotation of the lab frame into OpenSim's (see
    /// "C3D trials"); `None`: none.
    #[serde(default)]
    pub lab_to_opensim: Option<String>,
    /// C3D trials: the plate unloaded threshold, N.
    #[serde(default = "default_min_vertical_force")]
    pub min_vertical_force_n: f64,
}

fn default_min_vertical_force() -> f64 {
    crate::trial_input::DEFAULT_MIN_VERTICAL_FORCE_N
}

fn default_stages() -> Vec<Stage> {
    vec![Stage::Ik, Stage::Id, Stage::So]
}

impl Default for Defaults {
    fn default() -> Self {
        Self {
            stages: default_stages(),
            lowpass_hz: 0.0,
            time: None,
            fill_gaps_frames: 0,
            allow_ragged_trc: false,
            lab_to_opensim: None,
            min_vertical_force_n: default_min_vertical_force(),
        }
    }
}

/// `[[subjects]]`: a subject scaled from a generic model by the `scale`
/// stage, once, before the subject's trials (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubjectSpec {
    pub name: String,
    /// Subject mass, kg: required with `generic_model`; with `scale_setup`
    /// it overrides the setup's `<mass>`.
    #[serde(default)]
    pub mass_kg: Option<f64>,
    /// Height, m: recorded, not used by scaling (as OpenSim's `<height>`).
    #[serde(default)]
    pub height_m: Option<f64>,
    /// Static trial (.trc or .c3d): required with `generic_model`; with
    /// `scale_setup` it replaces the setup's `<marker_file>`s.
    #[serde(default)]
    pub static_trial: Option<PathBuf>,
    /// An OpenSim ScaleTool setup (its paths relative to its own folder).
    #[serde(default)]
    pub scale_setup: Option<PathBuf>,
    /// Or: the generic model (.osim) …
    #[serde(default)]
    pub generic_model: Option<PathBuf>,
    /// … a MeasurementSet file (or a setup holding one; default: one
    /// automatic measurement per body from the markers on it) …
    #[serde(default)]
    pub measurements: Option<PathBuf>,
    /// … a marker set replacing or adding to the model's markers …
    #[serde(default)]
    pub marker_set: Option<PathBuf>,
    /// … and whether the marker placer runs (every marker at weight 1).
    #[serde(default = "default_true")]
    pub marker_placer: bool,
    /// Time range of the static trial, s (default: the setup's, or the
    /// whole trial).
    #[serde(default)]
    pub time: Option<[f64; 2]>,
    /// Do as OpenSim where a measurement marker is missing or a body scale
    /// names a body the model lacks: skip or ignore it (recorded as a
    /// warning); by default an error.
    #[serde(default)]
    pub lenient: bool,
    /// IK tasks, SO actuators and reserves of the subject's trials, as for
    /// `[models.*]`.
    #[serde(default)]
    pub ik_tasks: Option<PathBuf>,
    #[serde(default)]
    pub actuators: Option<PathBuf>,
    #[serde(default)]
    pub auto_reserves: Option<f64>,
    #[serde(default)]
    pub allow_unsupported: bool,
}

fn default_true() -> bool {
    true
}

/// A subject with every path resolved: what the scale stage runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SubjectJob {
    pub name: String,
    pub mass_kg: Option<f64>,
    pub height_m: Option<f64>,
    pub static_trial: Option<PathBuf>,
    pub scale_setup: Option<PathBuf>,
    pub generic_model: Option<PathBuf>,
    pub measurements: Option<PathBuf>,
    pub marker_set: Option<PathBuf>,
    pub marker_placer: bool,
    pub time: Option<[f64; 2]>,
    pub lenient: bool,
    /// The study file (for messages).
    pub study_file: PathBuf,
}

/// The parsed study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    pub name: String,
    #[serde(default)]
    pub output_dir: Option<PathBuf>,
    #[serde(default)]
    pub defaults: Defaults,
    #[serde(default)]
    pub models: BTreeMap<String, ModelSpec>,
    /// Subjects scaled by the `scale` stage.
    #[serde(default)]
    pub subjects: Vec<SubjectSpec>,
    #[serde(default)]
    pub conditions: BTreeMap<String, ConditionSpec>,
    pub trials: Vec<TrialSpec>,
    #[serde(default)]
    pub muscle_groups: BTreeMap<String, Vec<String>>,
    /// Settings of the `mechanism` stage.
    #[serde(default)]
    pub mechanism: Option<MechanismSpec>,
    /// Options of the SO stage (`[so]`).
    #[serde(default)]
    pub so: SoSpec,
    /// Settings of the `analyze` stage.
    #[serde(default)]
    pub analyze: Option<crate::stages::analyze::AnalyzeSpec>,
    /// Study-level reports to write besides the summary, e.g.
    /// `["han_feng_zhu"]`: Han, Feng & Zhu's tables recomputed, and its claims set
    /// beside this study's numbers.
    #[serde(default)]
    pub reports: Vec<String>,
}

/// One unit of work: a trial under one condition, with every path resolved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Job {
    pub name: String,
    pub trial: String,
    pub condition: Option<String>,
    pub model_name: String,
    pub model: ModelSpec,
    /// The subject whose scaled model (`model.file`, made by the scale
    /// stage) the job runs on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subject: Option<String>,
    pub markers: Option<PathBuf>,
    pub coordinates: Option<PathBuf>,
    pub grf: Option<PathBuf>,
    pub external_loads: Option<PathBuf>,
    pub payloads: Vec<PayloadSpec>,
    pub estimate_loaded_grf: bool,
    pub stages: Vec<Stage>,
    pub lowpass_hz: f64,
    pub time: Option<[f64; 2]>,
    pub fill_gaps_frames: usize,
    /// See [`Defaults::allow_ragged_trc`].
    pub allow_ragged_trc: bool,
    pub muscle_groups: BTreeMap<String, Vec<String>>,
    /// Settings of the `mechanism` stage (defaults when the study has no
    /// `[mechanism]` table).
    pub mechanism: MechanismSpec,
    /// Options of the SO stage (left out of the job's settings record
    /// while they are OpenSim's defaults).
    #[serde(default, skip_serializing_if = "SoSpec::is_default")]
    pub so: SoSpec,
    /// Settings of the `analyze` stage (only when the job runs it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analyze: Option<crate::stages::analyze::AnalyzeJob>,
    /// The trial's C3D file and how to read it (its markers then are not
    /// in `markers`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c3d: Option<crate::trial_input::C3dInput>,
}

impl Job {
    /// Every input file of the job (for hashing and checks).
    pub fn inputs(&self) -> Vec<PathBuf> {
        let mut v = vec![self.model.file.clone()];
        v.extend(self.model.ik_tasks.clone());
        v.extend(self.model.actuators.clone());
        v.extend(self.c3d.as_ref().map(|c| c.file.clone()));
        v.extend(self.markers.clone());
        v.extend(self.coordinates.clone());
        v.extend(self.grf.clone());
        v.extend(self.external_loads.clone());
        v
    }
}

/// A study: its spec, where it lives and its jobs in a fixed order.
#[derive(Debug, Clone)]
pub struct Study {
    pub spec: StudySpec,
    pub file: PathBuf,
    pub output_root: PathBuf,
    pub jobs: Vec<Job>,
    /// The subjects, in study order.
    pub subjects: Vec<SubjectJob>,
}

impl Study {
    pub fn load(file: &Path) -> Result<Self, PipelineError> {
        let text = std::fs::read_to_string(file).map_err(|e| PipelineError::Study { file: file.to_path_buf(), msg: format!("cannot read: {e}") })?;
        Self::parse(&text, file)
    }

    pub fn parse(text: &str, file: &Path) -> Result<Self, PipelineError> {
        let err = |msg: String| PipelineError::Study { file: file.to_path_buf(), msg };
        let spec: StudySpec = toml::from_str(text).map_err(|e| err(e.to_string()))?;
        let base = file.parent().unwrap_or(Path::new("")).to_path_buf();
        let rel = |p: &Path| if p.is_absolute() { p.to_path_buf() } else { base.join(p) };
        check_name("study", &spec.name).map_err(err)?;
        for c in spec.conditions.keys() {
            check_name("condition", c).map_err(err)?;
        }
        if let Some(m) = &spec.mechanism {
            m.validate().map_err(err)?;
        }
        spec.so.validate().map_err(err)?;
        if let Some(r) = &spec.defaults.lab_to_opensim {
            crate::trial_input::parse_rotation(r, "[defaults] lab_to_opensim").map_err(err)?;
        }
        if let Some(a) = &spec.analyze {
            a.validate().map_err(err)?;
        }
        for r in &spec.reports {
            if r != "han_feng_zhu" {
                return Err(err(format!("reports = [\"{r}\"]: unknown report (known: \"han_feng_zhu\")")));
            }
        }
        let output_root = rel(spec.output_dir.as_deref().unwrap_or(Path::new("outputs"))).join(&spec.name);
        let mut subjects = Vec::new();
        for s in &spec.subjects {
            check_name("subject", &s.name).map_err(err)?;
            if subjects.iter().any(|x: &SubjectJob| x.name == s.name) {
                return Err(err(format!("two [[subjects]] are called '{}': subject names must be unique", s.name)));
            }
            let what = format!("[[subjects]] '{}'", s.name);
            match (&s.scale_setup, &s.generic_model) {
                (Some(_), Some(_)) => {
                    return Err(err(format!(
                        "{what} gives both scale_setup and generic_model; give one (a ScaleTool setup, or a generic model with measurements)"
                    )));
                }
                (None, None) => return Err(err(format!("{what} gives neither scale_setup nor generic_model: nothing to scale"))),
                (None, Some(_)) => {
                    if s.static_trial.is_none() {
                        return Err(err(format!("{what}: generic_model needs static_trial (the static .trc)")));
                    }
                    if s.mass_kg.is_none() {
                        return Err(err(format!("{what}: generic_model needs mass_kg")));
                    }
                }
                (Some(_), None) => {
                    if s.measurements.is_some() || s.marker_set.is_some() {
                        return Err(err(format!("{what}: measurements and marker_set go with generic_model; a scale_setup names its own")));
                    }
                }
            }
            for (key, v) in [("mass_kg", s.mass_kg), ("height_m", s.height_m)] {
                if let Some(v) = v
                    && !(v.is_finite() && v > 0.0)
                {
                    return Err(err(format!("{what}: {key} = {v}: expected a positive number")));
                }
            }
            if let Some([t0, t1]) = s.time
                && !(t0 <= t1)
            {
                return Err(err(format!("{what}: time = [{t0}, {t1}]: the start is after the end")));
            }
            subjects.push(SubjectJob {
                name: s.name.clone(),
                mass_kg: s.mass_kg,
                height_m: s.height_m,
                static_trial: s.static_trial.as_deref().map(rel),
                scale_setup: s.scale_setup.as_deref().map(rel),
                generic_model: s.generic_model.as_deref().map(rel),
                measurements: s.measurements.as_deref().map(rel),
                marker_set: s.marker_set.as_deref().map(rel),
                marker_placer: s.marker_placer,
                time: s.time,
                lenient: s.lenient,
                study_file: file.to_path_buf(),
            });
        }
        let mut jobs = Vec::new();
        let mut seen = std::collections::BTreeSet::new();
        for t in &spec.trials {
            check_name("trial", &t.name).map_err(err)?;
            for c in &t.conditions {
                check_name("condition", c).map_err(err)?;
            }
            let c3d = crate::trial_input::c3d_input(t, &spec.defaults, file, &rel).map_err(err)?;
            let (model_name, model, subject) = match (&t.model, &t.subject) {
                (Some(name), None) => {
                    let m = spec.models.get(name).ok_or_else(|| {
                        err(format!(
                            "trial '{}' uses model '{}', which [models] does not define (defined: {:?})",
                            t.name,
                            name,
                            spec.models.keys().collect::<Vec<_>>()
                        ))
                    })?;
                    let model = ModelSpec {
                        file: rel(&m.file),
                        ik_tasks: m.ik_tasks.as_deref().map(rel),
                        actuators: m.actuators.as_deref().map(rel),
                        auto_reserves: m.auto_reserves,
                        allow_unsupported: m.allow_unsupported,
                    };
                    (name.clone(), model, None)
                }
                (None, Some(name)) => {
                    let s = spec.subjects.iter().find(|s| &s.name == name).ok_or_else(|| {
                        err(format!(
                            "trial '{}' names subject '{name}', which [[subjects]] does not define (defined: {:?})",
                            t.name,
                            spec.subjects.iter().map(|s| s.name.as_str()).collect::<Vec<_>>()
                        ))
                    })?;
                    let model = ModelSpec {
                        file: crate::stages::scale::scaled_model_path(&output_root, &s.name),
                        ik_tasks: s.ik_tasks.as_deref().map(rel),
                        actuators: s.actuators.as_deref().map(rel),
                        auto_reserves: s.auto_reserves,
                        allow_unsupported: s.allow_unsupported,
                    };
                    (format!("subject:{name}"), model, Some(name.clone()))
                }
                (Some(_), Some(_)) => return Err(err(format!("trial '{}' gives both model and subject; give one", t.name))),
                (None, None) => return Err(err(format!("trial '{}' gives neither model (a [models] entry) nor subject (a [[subjects]] entry)", t.name))),
            };
            let conds: Vec<Option<String>> = if t.conditions.is_empty() { vec![None] } else { t.conditions.iter().cloned().map(Some).collect() };
            for c in conds {
                let cond = match &c {
                    None => ConditionSpec::default(),
                    Some(n) => spec
                        .conditions
                        .get(n)
                        .cloned()
                        .ok_or_else(|| err(format!("trial '{}' names condition '{n}', which [conditions] does not define", t.name)))?,
                };
                let name = match (&c, t.conditions.len()) {
                    (Some(n), k) if k > 1 => format!("{}__{n}", t.name),
                    _ => t.name.clone(),
                };
                if !seen.insert(name.clone()) {
                    return Err(err(format!("two jobs would be called '{name}': trial names must be unique")));
                }
                let stages = t.stages.clone().unwrap_or_else(|| spec.defaults.stages.clone());
                if stages.contains(&Stage::Ik) && t.markers.is_none() && !c3d.as_ref().is_some_and(|c| c.markers_from_c3d) && t.coordinates.is_none() {
                    return Err(err(format!("trial '{}' runs IK but gives no markers file", t.name)));
                }
                let analyze = if stages.contains(&Stage::Analyze) {
                    let a =
                        spec.analyze.clone().ok_or_else(|| err(format!("trial '{}' runs the analyze stage but the study has no [analyze] table", t.name)))?;
                    if a.needs_so_forces() && !stages.contains(&Stage::So) {
                        return Err(err(format!("trial '{}': [analyze] joint_reactions use the SO forces, so its stages must include \"so\"", t.name)));
                    }
                    Some(crate::stages::analyze::AnalyzeJob { spec: a, study_file: file.to_path_buf() })
                } else {
                    None
                };
                jobs.push(Job {
                    name,
                    trial: t.name.clone(),
                    condition: c,
                    model_name: model_name.clone(),
                    model: model.clone(),
                    subject: subject.clone(),
                    markers: if c3d.as_ref().is_some_and(|c| c.markers_from_c3d) { None } else { t.markers.as_deref().map(rel) },
                    coordinates: t.coordinates.as_deref().map(rel),
                    grf: t.grf.as_deref().filter(|g| !crate::trial_input::is_c3d_path(g)).map(rel),
                    external_loads: t.external_loads.as_deref().map(rel),
                    payloads: cond.payloads.clone(),
                    estimate_loaded_grf: cond.estimate_loaded_grf,
                    stages,
                    lowpass_hz: spec.defaults.lowpass_hz,
                    time: t.time.or(spec.defaults.time),
                    fill_gaps_frames: spec.defaults.fill_gaps_frames,
                    allow_ragged_trc: spec.defaults.allow_ragged_trc,
                    muscle_groups: spec.muscle_groups.clone(),
                    mechanism: spec.mechanism.clone().unwrap_or_default(),
                    so: spec.so.clone(),
                    analyze,
                    c3d: c3d.clone(),
                });
            }
        }
        if !subjects.is_empty()
            && let Some(j) = jobs.iter().find(|j| j.name == "subjects")
        {
            return Err(err(format!("job '{}': the folder 'subjects' holds the [[subjects]]' scaled models; rename the trial", j.name)));
        }
        Ok(Self { spec, file: file.to_path_buf(), output_root, jobs, subjects })
    }
}

/// A study, trial or condition name becomes a folder or file name: it must
/// be one plain path component that cannot escape the study's output folder
/// or be taken for an option: not empty, not `.` or `..`, without `/`, `\`,
/// NUL or other control characters, not starting with `-`.
pub fn check_name(kind: &str, name: &str) -> Result<(), String> {
    let why = if name.trim().is_empty() {
        Some("is empty")
    } else if name == "." || name == ".." {
        Some("is a relative folder reference")
    } else if name.contains(['/', '\\']) {
        Some("contains a path separator")
    } else if name.chars().any(|c| c.is_control()) {
        Some("contains a NUL or control character")
    } else if name.starts_with('-') {
        Some("starts with '-' (it would be taken for an option)")
    } else if name.starts_with(".partial-") {
        Some("starts with '.partial-' (the prefix of unfinished job folders)")
    } else {
        None
    };
    match why {
        Some(w) => Err(format!("{kind} name {name:?} {w}; use a plain folder name such as \"walk_01\"")),
        None => Ok(()),
    }
}

/// Parse `K/N` (1 ≤ K ≤ N).
pub fn parse_shard(s: &str) -> Option<(usize, usize)> {
    let (k, n) = s.split_once('/')?;
    let (k, n): (usize, usize) = (k.trim().parse().ok()?, n.trim().parse().ok()?);
    (n >= 1 && (1..=n).contains(&k)).then_some((k, n))
}

/// The jobs of shard `k` of `n`: job `i` (in study order) belongs to shard
/// `i mod n + 1`, so every job is in exactly one shard whatever `n` is.
pub fn shard_jobs(jobs: &[Job], k: usize, n: usize) -> Vec<Job> {
    jobs.iter().enumerate().filter(|(i, _)| i % n == k - 1).map(|(_, j)| j.clone()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const STUDY: &str = r#"
name = "t"
[models.gait]
file = "m.osim"
[conditions.unloaded]
[conditions.pack]
payloads = [{ body = "torso", mass_kg = 20.0, com_m = [0.0, 0.3, 0.0] }]
[[trials]]
name = "walk"
model = "gait"
markers = "w.trc"
conditions = ["unloaded", "pack"]
[[trials]]
name = "run"
model = "gait"
markers = "r.trc"
"#;

    const SUBJECTS: &str = r#"
name = "t"
[[subjects]]
name = "s01"
mass_kg = 72.6
scale_setup = "setup.xml"
ik_tasks = "ik.xml"
[[trials]]
name = "walk"
subject = "s01"
markers = "w.trc"
"#;

    #[test]
    fn subjects_and_their_trials() {
        let s = Study::parse(SUBJECTS, Path::new("/data/study.toml")).unwrap();
        assert_eq!(s.subjects.len(), 1);
        assert_eq!(s.subjects[0].scale_setup.as_deref(), Some(Path::new("/data/setup.xml")));
        let j = &s.jobs[0];
        assert_eq!(j.subject.as_deref(), Some("s01"));
        assert_eq!(j.model.file, Path::new("/data/outputs/t/subjects/s01/s01_scaled.osim"));
        assert_eq!(j.model.ik_tasks.as_deref(), Some(Path::new("/data/ik.xml")));
        let bad = |from: &str, to: &str, needle: &str| {
            let text = SUBJECTS.replacen(from, to, 1);
            let e = Study::parse(&text, Path::new("/data/study.toml")).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        };
        bad("subject = \"s01\"", "subject = \"s02\"", "names subject 's02', which [[subjects]] does not define");
        bad("subject = \"s01\"", "subject = \"s01\"\nmodel = \"m\"", "gives both model and subject");
        bad("subject = \"s01\"", "", "gives neither model");
        bad("scale_setup = \"setup.xml\"", "generic_model = \"g.osim\"", "generic_model needs static_trial");
        bad("scale_setup = \"setup.xml\"", "scale_setup = \"setup.xml\"\ngeneric_model = \"g.osim\"", "gives both scale_setup and generic_model");
        bad("mass_kg = 72.6", "mass_kg = -1.0", "mass_kg = -1: expected a positive number");
        bad("name = \"walk\"", "name = \"subjects\"", "the folder 'subjects'");
        bad("[[trials]]", "[[subjects]]\nname = \"s01\"\nscale_setup = \"b.xml\"\n[[trials]]", "two [[subjects]] are called 's01'");
    }

    #[test]
    fn jobs_and_paths() {
        let s = Study::parse(STUDY, Path::new("/data/study.toml")).unwrap();
        let names: Vec<&str> = s.jobs.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(names, ["walk__unloaded", "walk__pack", "run"]);
        assert_eq!(s.jobs[0].markers.as_deref(), Some(Path::new("/data/w.trc")));
        assert_eq!(s.jobs[1].payloads[0].mass_kg, 20.0);
        assert_eq!(s.output_root, Path::new("/data/outputs/t"));
    }

    #[test]
    fn errors_name_the_problem() {
        let e = Study::parse(&STUDY.replace("model = \"gait\"\nmarkers = \"r.trc\"", "model = \"arm\"\nmarkers = \"r.trc\""), Path::new("s.toml")).unwrap_err();
        assert!(e.to_string().contains("model 'arm'"), "{e}");
        let e = Study::parse(&STUDY.replace("mass_kg", "mass"), Path::new("s.toml")).unwrap_err();
        assert!(e.to_string().contains("s.toml"), "{e}");
    }

    #[test]
    fn names_that_could_escape_the_output_folder_are_rejected() {
        for bad in [".", "..", "a/b", "a\\b", "x\0y", "-rf", "", " ", ".partial-x"] {
            let q = format!("\"{}\"", bad.replace('\\', "\\\\").replace('\0', "\\u0000"));
            let t = STUDY.replace("name = \"run\"", &format!("name = {q}"));
            let e = Study::parse(&t, Path::new("s.toml")).unwrap_err().to_string();
            assert!(e.contains("trial name"), "{bad:?}: {e}");
            let t = STUDY.replace("[conditions.pack]", &format!("[conditions.{q}]")).replace("\"pack\"]", &format!("{q}]"));
            let e = Study::parse(&t, Path::new("s.toml")).unwrap_err().to_string();
            assert!(e.contains("condition name"), "{bad:?}: {e}");
            let t = STUDY.replace("name = \"t\"", &format!("name = {q}"));
            let e = Study::parse(&t, Path::new("s.toml")).unwrap_err().to_string();
            assert!(e.contains("study name"), "{bad:?}: {e}");
        }
        assert!(Study::parse(&STUDY.replace("name = \"run\"", "name = \"run.2-b\""), Path::new("s.toml")).is_ok());
    }

    #[test]
    fn mechanism_settings() {
        let s = Study::parse(STUDY, Path::new("s.toml")).unwrap();
        assert_eq!(s.jobs[0].mechanism, MechanismSpec::default());
        assert_eq!(s.jobs[0].mechanism.threshold_nm, 40.0);
        let t = format!("{STUDY}\n[mechanism]\nexo_shoulder = \"follow\"\nthreshold_nm = 30.0\n");
        let s = Study::parse(&t, Path::new("s.toml")).unwrap();
        assert_eq!(s.jobs[2].mechanism.exo_shoulder, "follow");
        assert_eq!(s.jobs[2].mechanism.threshold_nm, 30.0);
        let e = Study::parse(&format!("{STUDY}\n[mechanism]\nexo_shoulder = \"floating\"\n"), Path::new("s.toml")).unwrap_err();
        assert!(e.to_string().contains("exo_shoulder = 'floating'"), "{e}");
        let e = Study::parse(&format!("reports = [\"paper9\"]\n{STUDY}"), Path::new("s.toml")).unwrap_err();
        assert!(e.to_string().contains("paper9"), "{e}");
    }

    #[test]
    fn shards_partition_the_jobs() {
        let s = Study::parse(STUDY, Path::new("s.toml")).unwrap();
        for n in 1..5 {
            let mut all: Vec<String> = (1..=n).flat_map(|k| shard_jobs(&s.jobs, k, n)).map(|j| j.name).collect();
            all.sort();
            let mut want: Vec<String> = s.jobs.iter().map(|j| j.name.clone()).collect();
            want.sort();
            assert_eq!(all, want);
        }
        assert_eq!(parse_shard("2/4"), Some((2, 4)));
        assert_eq!(parse_shard("5/4"), None);
        assert_eq!(parse_shard("0/4"), None);
    }
}
