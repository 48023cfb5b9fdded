//! OpenSim 4.6's `AnalyzeTool` on a trial, in memory.
//!
//! Frames are the rows of the prepared coordinates (OpenSim's states
//! storage) from the last row at or before the start time to the last row at
//! or before the end time ([`sinew_id::preprocess`]). Each analysis records
//! at the first and the last frame and at every frame whose row index in
//! that storage is a multiple of its `step_interval` (OpenSim's
//! `Analysis::proceed`). At each frame (see the crate docs for the state):
//!
//! * the muscles' own state gives their forces for the `ForceReporter`,
//!   `MuscleAnalysis` and the accelerations of the kinematic analyses;
//! * each `JointReaction` with a forces table overrides every actuator
//!   whose name is a column of the table (`Storage::getDataAtTime`: linear
//!   interpolation in time) and takes the accelerations of those forces.
//!   As in OpenSim, the table must name every actuator of the model, else
//!   the muscles' own forces are used (with a note).
//!
//! Muscles whose equilibrium fails keep their default fibre length (OpenSim
//! warns and goes on); the frames are listed in the notes.
//!
//! No state passes from one frame to the next (each starts from the
//! muscles' default fibre lengths), so the frames are analysed in chunks
//! over the current rayon pool, each chunk with its own workspaces, and
//! gathered in frame order: the same bits on any number of threads.

use nalgebra::Vector3;
use sinew_id::InverseDynamics;
use sinew_id::external_loads::ExternalLoads;
use sinew_id::force_elements::ElementState;
use sinew_id::preprocess::{self, PrepOptions};
use sinew_model::table::StorageTable;
use sinew_model::{ForceElement, Model, Workspace};
use sinew_muscle::hill::fiber_state::Equilibrium;
use sinew_muscle::path::TrialPaths;

use crate::body_kinematics::BodyKinematicsSpec;
use crate::force_reporter::ForceReporterSpec;
use crate::forward_dynamics::ForwardDynamics;
use crate::joint_reaction::{self, ReactionRequest};
use crate::kinematics::KinematicsSpec;
use crate::model_forces::{ActuatorKind, ForcesWorkspace, LoadBuffer, ModelForces};
use crate::muscle_analysis::MuscleAnalysisSpec;
use crate::point_kinematics::PointKinematicsSpec;
use crate::{Accelerations, AnalyzeError};

/// Settings every analysis has.
#[derive(Debug, Clone, PartialEq)]
pub struct Common {
    /// The analysis's name (part of the output names).
    pub name: String,
    pub on: bool,
    /// Record every n-th storage row (and the first and last).
    pub step_interval: usize,
    pub in_degrees: bool,
}

impl Default for Common {
    fn default() -> Self {
        Self { name: String::new(), on: true, step_interval: 1, in_degrees: true }
    }
}

/// One analysis to run.
#[derive(Debug, Clone, PartialEq)]
pub enum Analysis {
    /// `(joint, apply on "child"/"parent", express in)` per reaction; a
    /// forces table (e.g. static optimisation's `_force.sto`) overrides the
    /// actuators.
    JointReaction {
        common: Common,
        forces: Option<StorageTable>,
        reactions: Vec<(String, String, String)>,
    },
    MuscleAnalysis {
        common: Common,
        muscles: Vec<String>,
        coordinates: Vec<String>,
        compute_moments: bool,
    },
    BodyKinematics {
        common: Common,
        bodies: Vec<String>,
        local_frame: bool,
    },
    PointKinematics {
        common: Common,
        body: String,
        point_m: Vector3<f64>,
        relative_to: String,
        point_name: String,
    },
    Kinematics {
        common: Common,
        coordinates: Vec<String>,
    },
    ForceReporter {
        common: Common,
    },
}

impl Analysis {
    pub fn common(&self) -> &Common {
        match self {
            Analysis::JointReaction { common, .. }
            | Analysis::MuscleAnalysis { common, .. }
            | Analysis::BodyKinematics { common, .. }
            | Analysis::PointKinematics { common, .. }
            | Analysis::Kinematics { common, .. }
            | Analysis::ForceReporter { common } => common,
        }
    }

    /// OpenSim's class name.
    pub fn type_name(&self) -> &'static str {
        match self {
            Analysis::JointReaction { .. } => "JointReaction",
            Analysis::MuscleAnalysis { .. } => "MuscleAnalysis",
            Analysis::BodyKinematics { .. } => "BodyKinematics",
            Analysis::PointKinematics { .. } => "PointKinematics",
            Analysis::Kinematics { .. } => "Kinematics",
            Analysis::ForceReporter { .. } => "ForceReporter",
        }
    }
}

/// Options of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeOptions {
    /// The tool's name: outputs are `<name>_<analysis>_<what>`.
    pub name: String,
    /// Filter and time range (OpenSim `lowpass_cutoff_frequency_for_coordinates`,
    /// `initial_time`, `final_time`).
    pub prep: PrepOptions,
    /// OpenSim `solve_for_equilibrium_for_auxiliary_states`: fibre lengths
    /// at equilibrium (else `default_fiber_length`).
    pub solve_for_equilibrium: bool,
    pub accelerations: Accelerations,
    /// Force-set files' elements, appended to the model's.
    pub extra_forces: Vec<ForceElement>,
    pub replace_force_set: bool,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        Self {
            name: "analyze".into(),
            prep: PrepOptions::default(),
            solve_for_equilibrium: true,
            accelerations: Accelerations::ForwardDynamics,
            extra_forces: Vec::new(),
            replace_force_set: false,
        }
    }
}

/// One output table, named as OpenSim names its file (without `.sto`).
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// `<tool>_<analysis>_<what>`, e.g. `subject01_JointReaction_ReactionLoads`.
    pub name: String,
    /// Which analysis produced it (index into the request).
    pub analysis: usize,
    pub table: StorageTable,
}

/// The outputs of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeResult {
    pub outputs: Vec<Output>,
    /// Frames evaluated.
    pub frames: usize,
    pub notes: Vec<String>,
}

impl AnalyzeResult {
    /// The output called `name` (`<tool>_<analysis>_<what>`).
    pub fn output(&self, name: &str) -> Option<&StorageTable> {
        self.outputs.iter().find(|o| o.name == name).map(|o| &o.table)
    }
}

/// A forces table resolved against the actuators.
struct Overrides<'a> {
    /// Per actuator: the table column, if any.
    columns: Vec<Option<usize>>,
    table: &'a StorageTable,
}

impl Overrides<'_> {
    /// `Storage::getDataAtTime`: linear interpolation, constant beyond the ends.
    fn at(&self, t: f64, out: &mut [Option<f64>]) {
        let ts = &self.table.time_s;
        let n = ts.len();
        let (i, w) = if t <= ts[0] || n == 1 {
            (0, 0.0)
        } else if t >= ts[n - 1] {
            (n - 2, 1.0)
        } else {
            let k = ts.partition_point(|&x| x <= t).saturating_sub(1).min(n - 2);
            (k, (t - ts[k]) / (ts[k + 1] - ts[k]))
        };
        for (o, c) in out.iter_mut().zip(&self.columns) {
            *o = c.map(|c| {
                let a = self.table.data[i][c];
                if n == 1 {
                    a
                } else {
                    let b = self.table.data[i + 1][c];
                    if w == 0.0 {
                        a
                    } else if w == 1.0 {
                        b
                    } else {
                        a + (b - a) * w
                    }
                }
            });
        }
    }
}

/// Resolved analyses.
enum Spec<'a> {
    Reaction { reqs: Vec<ReactionRequest>, overrides: Option<Overrides<'a>> },
    Muscles(MuscleAnalysisSpec),
    Bodies(BodyKinematicsSpec),
    Point(PointKinematicsSpec),
    Kinematics(KinematicsSpec),
    Forces(ForceReporterSpec),
}

/// Rows recorded per analysis: one table per output.
struct Recorded {
    times: Vec<f64>,
    tables: Vec<Vec<Vec<f64>>>,
}

/// Run the analyses on `coords` (a coordinates table as read) with optional
/// external loads.
pub fn run(
    model: &Model,
    coords: &StorageTable,
    loads: Option<&ExternalLoads>,
    analyses: &[Analysis],
    opts: &AnalyzeOptions,
) -> Result<AnalyzeResult, AnalyzeError> {
    // Only the frames some analysis records are prepared.
    let record_steps = analyses.iter().map(|a| a.common()).filter(|c| c.on).map(|c| c.step_interval).collect();
    let prep = PrepOptions { accelerations_from_speed_spline: false, record_steps, ..opts.prep.clone() };
    let traj = preprocess::prepare(model, coords, &prep)?;
    run_prepared(model, &traj, loads, analyses, opts)
}

/// [`run`] on coordinates already prepared by [`preprocess::prepare`] (with
/// `accelerations_from_speed_spline` false: the motion's accelerations are
/// the coordinate spline's second derivative), e.g. by a study that also
/// runs inverse dynamics and static optimisation on them. `traj.rows`
/// aligns the analyses' `step_interval` with OpenSim's storage rows.
pub fn run_prepared(
    model: &Model,
    traj: &preprocess::CoordinateTrajectory,
    loads: Option<&ExternalLoads>,
    analyses: &[Analysis],
    opts: &AnalyzeOptions,
) -> Result<AnalyzeResult, AnalyzeError> {
    run_prepared_with_paths(model, traj, loads, analyses, opts, None)
}

/// [`run_prepared`] given the muscles' paths at the trial's frames, as an
/// earlier stage evaluated them on the same model (static optimisation with
/// [`TrialPaths`] kept): at a frame whose time and coordinates they match
/// bit for bit, a muscle's path is taken from them instead of being
/// evaluated again, where the analyses need its geometry only (every
/// analysis recording there a JointReaction with its own forces table, no
/// muscle equilibrium). The outputs are the same bits.
pub fn run_prepared_with_paths(
    model: &Model,
    traj: &preprocess::CoordinateTrajectory,
    loads: Option<&ExternalLoads>,
    analyses: &[Analysis],
    opts: &AnalyzeOptions,
    paths: Option<&TrialPaths>,
) -> Result<AnalyzeResult, AnalyzeError> {
    let forces = ModelForces::new(model, &opts.extra_forces, opts.replace_force_set)?;
    let mut notes = traj.notes.clone();
    if !traj.missing.is_empty() {
        notes.push(format!(
            "coordinates not in the coordinates file (held at their default values): {}",
            traj.missing.iter().map(|&c| model.coordinates()[c].name.as_str()).collect::<Vec<_>>().join(", ")
        ));
    }
    if !model.point_constraints().is_empty() {
        return Err(AnalyzeError::Unsupported(format!(
            "model '{}' has {} point constraint(s); Sinew's forward dynamics enforces coupler constraints and locks only",
            model.name(),
            model.point_constraints().len()
        )));
    }
    if let Some(l) = loads {
        notes.extend(l.warnings.iter().cloned());
    }
    let ang = sinew_id::tool::angular_velocity_joints(model);
    if traj.qd.iter().any(|r| ang.iter().flatten().any(|&c| r[c].abs() > 1e-9)) {
        notes.push(format!(
            "coordinates {} belong to ball-type joints whose OpenSim speeds are angular velocities: OpenSim's AnalyzeTool takes their rates from the file as angular velocities, \
             Sinew uses the motion the coordinates describe, so velocities and accelerations of those joints' bodies differ from OpenSim's while they move",
            ang.iter().flatten().map(|&c| model.coordinates()[c].name.as_str()).collect::<Vec<_>>().join(", ")
        ));
    }
    let acc_note = match opts.accelerations {
        Accelerations::ForwardDynamics => {
            "accelerations (JointReaction, _acc and dudt outputs): forward dynamics of the applied forces at each state, as OpenSim's AnalyzeTool"
        }
        Accelerations::Motion => {
            "accelerations (JointReaction, _acc and dudt outputs): the second derivative of the coordinates' spline (not OpenSim's forward dynamics)"
        }
    };
    notes.push(acc_note.into());

    // Resolve the analyses.
    let mut specs = Vec::new();
    for a in analyses {
        let c = a.common();
        if c.step_interval == 0 {
            return Err(AnalyzeError::Invalid(format!("{} '{}': step_interval must be ≥ 1", a.type_name(), c.name)));
        }
        let spec = match a {
            Analysis::JointReaction { forces: table, reactions, .. } => {
                let mut reqs = Vec::new();
                for (j, on, fr) in reactions {
                    reqs.push(ReactionRequest::resolve(model, j, on, fr)?);
                }
                let overrides = match table {
                    None => None,
                    Some(t) => {
                        if t.n_rows() == 0 {
                            return Err(AnalyzeError::Invalid(format!("JointReaction '{}': the forces table '{}' has no rows", c.name, t.name)));
                        }
                        let columns: Vec<Option<usize>> = forces.actuators.iter().map(|a| t.column(&a.name)).collect();
                        let missing: Vec<&str> = forces.actuators.iter().zip(&columns).filter(|(_, c)| c.is_none()).map(|(a, _)| a.name.as_str()).collect();
                        if missing.is_empty() {
                            let extra = t.labels.len() - columns.len();
                            if extra > 0 {
                                notes.push(format!(
                                    "JointReaction '{}': the forces table has {extra} column(s) that are not actuators of the model (ignored, as OpenSim does)",
                                    c.name
                                ));
                            }
                            Some(Overrides { columns, table: t })
                        } else {
                            notes.push(format!(
                                "JointReaction '{}': the forces table lacks actuator(s) {}; actuator forces come from the states instead, as OpenSim does",
                                c.name,
                                missing.join(", ")
                            ));
                            None
                        }
                    }
                };
                Spec::Reaction { reqs, overrides }
            }
            Analysis::MuscleAnalysis { muscles, coordinates, compute_moments, .. } => {
                Spec::Muscles(MuscleAnalysisSpec::resolve(model, &forces, muscles, coordinates, *compute_moments)?)
            }
            Analysis::BodyKinematics { bodies, local_frame, .. } => Spec::Bodies(BodyKinematicsSpec::resolve(model, bodies, *local_frame, c.in_degrees)?),
            Analysis::PointKinematics { body, point_m, relative_to, point_name, .. } => {
                Spec::Point(PointKinematicsSpec::resolve(model, body, *point_m, relative_to, point_name)?)
            }
            Analysis::Kinematics { coordinates, .. } => Spec::Kinematics(KinematicsSpec::resolve(model, coordinates, c.in_degrees)?),
            Analysis::ForceReporter { .. } => Spec::Forces(ForceReporterSpec::new(model, &forces, loads)),
        };
        specs.push(spec);
    }
    let needs_state_acc = analyses
        .iter()
        .zip(&specs)
        .any(|(a, s)| a.common().on && matches!(s, Spec::Bodies(_) | Spec::Point(_) | Spec::Kinematics(_) | Spec::Reaction { overrides: None, .. }));
    let n_tables = |s: &Spec| match s {
        Spec::Reaction { .. } | Spec::Forces(_) => 1,
        Spec::Muscles(m) => 2 * m.coordinates.len() + crate::muscle_analysis::QUANTITIES.len(),
        Spec::Bodies(_) | Spec::Point(_) | Spec::Kinematics(_) => 3,
    };
    let n_act = forces.actuators.len();
    let activations: Vec<f64> =
        forces.actuators.iter().map(|a| if let ActuatorKind::Muscle { default_activation, .. } = a.kind { default_activation } else { 0.0 }).collect();
    let defaults: Vec<f64> =
        forces.actuators.iter().map(|a| if let ActuatorKind::Muscle { default_fiber_length_m, .. } = a.kind { default_fiber_length_m } else { 0.0 }).collect();
    let nf = traj.times_s.len();
    // The frames at which some analysis records, and which record there.
    let recording = |f: usize| -> Vec<bool> {
        let row = traj.rows[f];
        analyses
            .iter()
            .map(|a| {
                let c = a.common();
                c.on && (f == 0 || f == nf - 1 || row.is_multiple_of(c.step_interval))
            })
            .collect()
    };
    let frames: Vec<(usize, Vec<bool>)> = (0..nf).map(|f| (f, recording(f))).filter(|(_, r)| r.iter().any(|&r| r)).collect();
    // Per actuator, its column of the given paths (muscles only).
    let path_columns: Vec<Option<usize>> = match paths {
        Some(p) => forces.actuators.iter().map(|a| if a.is_muscle() { p.names.iter().position(|n| n == &a.name) } else { None }).collect(),
        None => Vec::new(),
    };
    let given = paths.map(|p| (p, &path_columns[..]));
    let cx = FrameContext { model, traj, loads, analyses, specs: &specs, opts, activations: &activations, defaults: &defaults, n_act, needs_state_acc, given };
    // Frames are independent (no state is carried from one to the next), so
    // they go in chunks over the current rayon pool, each chunk with its own
    // workspaces; the results are gathered in frame order, the same numbers
    // as one frame after another.
    let solve_chunk = |chunk: &[(usize, Vec<bool>)]| -> Result<Vec<FrameRecord>, AnalyzeError> {
        let mut ws = FrameWorkspace::new(model, &forces);
        chunk.iter().map(|(f, records)| solve_frame(&cx, &mut ws, *f, records)).collect()
    };
    let threads = rayon::current_num_threads().max(1);
    let parts: Vec<Result<Vec<FrameRecord>, AnalyzeError>> = if threads == 1 || frames.len() < 2 {
        vec![solve_chunk(&frames)]
    } else {
        use rayon::prelude::*;
        // A few chunks per thread balance frames of unequal cost; each
        // chunk pays for its workspaces once.
        let len = frames.len().div_ceil(4 * threads).max(MIN_CHUNK_FRAMES);
        frames.par_chunks(len).map(solve_chunk).collect()
    };
    let mut rec: Vec<Recorded> = specs.iter().map(|s| Recorded { times: Vec::new(), tables: vec![Vec::new(); n_tables(s)] }).collect();
    let mut failed: Vec<(f64, String)> = Vec::new();
    let mut lower_bound = 0usize;
    let evaluated = frames.len();
    for part in parts {
        for fr in part? {
            failed.extend(fr.failed);
            lower_bound += fr.lower_bound;
            for (k, rows) in fr.rows.into_iter().enumerate() {
                let Some(rows) = rows else { continue };
                rec[k].times.push(fr.t);
                for (tab, r) in rec[k].tables.iter_mut().zip(rows) {
                    tab.push(r);
                }
            }
        }
    }
    if !failed.is_empty() {
        notes.push(format!(
            "{} muscle equilibrium solve(s) failed (default fibre length kept, as OpenSim does); first: {} at t = {} s",
            failed.len(),
            failed[0].1,
            failed[0].0
        ));
    }
    if lower_bound > 0 {
        notes.push(format!("{lower_bound} muscle state(s) at the minimum fibre length (OpenSim warns likewise)"));
    }

    // Tables.
    let mut outputs = Vec::new();
    for (k, (a, s)) in analyses.iter().zip(&specs).enumerate() {
        let c = a.common();
        if !c.on {
            continue;
        }
        let base = format!("{}_{}", opts.name, c.name);
        // Each recorded table goes into its output once (moved, not copied).
        let r = &mut rec[k];
        let mut push = |what: &str, title: &str, deg: bool, labels: Vec<String>, idx: usize, header: &[&str]| {
            let mut table = StorageTable::new(title, deg, labels, r.times.clone(), std::mem::take(&mut r.tables[idx]));
            table.header_lines = header.iter().map(|s| s.to_string()).collect();
            outputs.push(Output { name: format!("{base}_{what}"), analysis: k, table });
        };
        const SI: &str = "Units are S.I. units (second, meters, Newtons, ...)";
        match s {
            Spec::Reaction { reqs, .. } => {
                let labels = reqs.iter().flat_map(|r| r.labels()).collect();
                push(
                    "ReactionLoads",
                    "Joint Reaction Loads",
                    false,
                    labels,
                    0,
                    &[
                        "",
                        "This file contains the reaction forces and moments",
                        "applied to the specified body of a joint pair and expressed  in the specified reference frame.",
                        "",
                        SI,
                    ],
                );
            }
            Spec::Muscles(m) => {
                let labels = m.labels(&forces);
                for (i, out) in m.outputs(model).iter().enumerate() {
                    push(
                        out,
                        out,
                        false,
                        labels.clone(),
                        i,
                        &[
                            "",
                            "This analysis gathers basic information about muscles during a simulation (e.g., forces, tendon lengths, moment arms, etc).",
                            SI,
                        ],
                    );
                }
            }
            Spec::Bodies(b) => {
                let labels = b.labels(model);
                let local = if b.local_frame { "_bodyLocal" } else { "_global" };
                let head = [
                    "",
                    "This file contains the kinematics (positions and orientations,",
                    "velocities and angular velocities, or accelerations and angular accelerations)",
                    "of the centers of mass of the body segments in the model.",
                    "",
                    "Body segment orientations are described using body-fixed X-Y-Z Euler angles.",
                ];
                push("pos_global", "Positions", c.in_degrees, labels.clone(), 0, &head);
                push(&format!("vel{local}"), "Velocities", c.in_degrees, labels.clone(), 1, &head);
                push(&format!("acc{local}"), "Accelerations", c.in_degrees, labels, 2, &head);
            }
            Spec::Point(p) => {
                let labels = p.labels();
                push(&format!("{}_pos", p.point_name), "PointPosition", false, labels.clone(), 0, &["No description."]);
                push(&format!("{}_vel", p.point_name), "PointVelocity", false, labels.clone(), 1, &["No description."]);
                push(&format!("{}_acc", p.point_name), "PointAcceleration", false, labels, 2, &["No description."]);
            }
            Spec::Kinematics(ks) => {
                let labels = ks.labels(model);
                push("q", "Coordinates", c.in_degrees, labels.clone(), 0, &["", SI]);
                push("u", "Speeds", c.in_degrees, labels.clone(), 1, &["", SI]);
                push("dudt", "Accelerations", c.in_degrees, labels, 2, &["", SI]);
            }
            Spec::Forces(fr) => {
                push(
                    "forces",
                    "ModelForces",
                    false,
                    fr.labels.clone(),
                    0,
                    &["", "This file contains the forces exerted on a model during a simulation.", "", SI],
                );
            }
        }
    }
    Ok(AnalyzeResult { outputs, frames: evaluated, notes })
}

/// Frames per chunk at least, when frames go over several threads.
const MIN_CHUNK_FRAMES: usize = 4;

/// What every frame of a run reads.
struct FrameContext<'a> {
    model: &'a Model,
    traj: &'a preprocess::CoordinateTrajectory,
    loads: Option<&'a ExternalLoads>,
    analyses: &'a [Analysis],
    specs: &'a [Spec<'a>],
    opts: &'a AnalyzeOptions,
    activations: &'a [f64],
    defaults: &'a [f64],
    n_act: usize,
    needs_state_acc: bool,
    /// Paths evaluated earlier, and each actuator's column in them.
    given: Option<(&'a TrialPaths, &'a [Option<usize>])>,
}

/// One worker's state, allocated once per chunk of frames and reused.
struct FrameWorkspace {
    forces: ModelForces,
    kin: Workspace,
    id: InverseDynamics,
    fd: ForwardDynamics,
    fw: ForcesWorkspace,
    buffer: LoadBuffer,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    over: Vec<Option<f64>>,
    r_scratch: Vec<f64>,
    values: Vec<f64>,
    fiber: Vec<f64>,
    /// The frame's coordinates, dependent ones set from their couplers.
    q: Vec<f64>,
}

impl FrameWorkspace {
    fn new(model: &Model, forces: &ModelForces) -> Self {
        let nq = model.nq();
        Self {
            forces: forces.clone(),
            kin: Workspace::new(model),
            id: InverseDynamics::new(model),
            fd: ForwardDynamics::new(model),
            fw: ForcesWorkspace::new(model, forces),
            buffer: LoadBuffer::new(nq),
            qdd: vec![0.0; nq],
            tau: vec![0.0; nq],
            over: vec![None; forces.actuators.len()],
            r_scratch: vec![0.0; nq],
            values: Vec::new(),
            fiber: vec![0.0; forces.actuators.len()],
            q: vec![0.0; nq],
        }
    }
}

/// One frame's results: per analysis, its rows (one per output table)
/// when it records at this frame.
struct FrameRecord {
    t: f64,
    rows: Vec<Option<Vec<Vec<f64>>>>,
    /// Muscles whose equilibrium failed here (time, name).
    failed: Vec<(f64, String)>,
    /// Muscles at their minimum fibre length here.
    lower_bound: usize,
}

/// Every analysis recording at frame `f` (`records`, per analysis).
fn solve_frame(cx: &FrameContext<'_>, ws: &mut FrameWorkspace, f: usize, records: &[bool]) -> Result<FrameRecord, AnalyzeError> {
    let (model, traj, loads, opts) = (cx.model, cx.traj, cx.loads, cx.opts);
    let FrameWorkspace { forces, kin, id, fd, fw, buffer, qdd, tau, over, r_scratch, values, fiber, q } = ws;
    let q: &[f64] = {
        q.copy_from_slice(&traj.q[f]);
        model.apply_couplers(q);
        q
    };
    let t = traj.times_s[f];
    let mut out = FrameRecord { t, rows: vec![None; cx.analyses.len()], failed: Vec::new(), lower_bound: 0 };
    let u = &traj.qd[f];
    kin.forward_kinematics(model, q)?;
    // The muscles' own state is needed unless every analysis recording
    // here is a JointReaction with its own forces table (then a path is
    // evaluated only for a muscle pulling with a tension other than 0).
    let own_state = cx.specs.iter().zip(records).any(|(s, &r)| r && !matches!(s, Spec::Reaction { overrides: Some(_), .. }));
    if own_state || opts.solve_for_equilibrium {
        fw.update_paths(model, forces, kin, u);
    } else {
        fw.defer_paths();
        if let Some((tp, columns)) = cx.given
            && let Some(pose) = tp.at(t, q)
        {
            for (i, c) in columns.iter().enumerate() {
                if let Some(state) = c.and_then(|c| pose.paths.get(c)).and_then(Option::as_ref) {
                    fw.restore_path(i, state);
                }
            }
        }
    }
    // Muscle states.
    fiber.copy_from_slice(cx.defaults);
    if opts.solve_for_equilibrium {
        for i in 0..cx.n_act {
            if let ActuatorKind::Muscle { muscle, .. } = &forces.actuators[i].kind {
                match muscle.equilibrium(cx.activations[i], fw.lengths_m[i], fw.speeds_mps[i])? {
                    Equilibrium::Converged { fiber_length_m, .. } => fiber[i] = fiber_length_m,
                    Equilibrium::AtLowerBound { fiber_length_m, .. } => {
                        fiber[i] = fiber_length_m;
                        out.lower_bound += 1;
                    }
                    Equilibrium::Failed { .. } => out.failed.push((t, forces.actuators[i].name.clone())),
                }
            }
        }
    }
    // Joint reactions with overridden actuators.
    for (k, s) in cx.specs.iter().enumerate() {
        let Spec::Reaction { reqs, overrides: Some(ov) } = s else {
            continue;
        };
        if !records[k] {
            continue;
        }
        ov.at(t, over);
        fw.set_actuation(forces, cx.activations, fiber, Some(over))?;
        solve_state(model, forces, fw, kin, id, fd, buffer, loads, q, u, &traj.qdd[f], opts.accelerations, t, qdd, tau)?;
        let rowv: Vec<f64> = reqs.iter().flat_map(|r| joint_reaction::reaction(model, id, r)).collect();
        out.rows[k] = Some(vec![rowv]);
    }
    // The muscles' own state, unless every analysis recording here is a
    // JointReaction with its own forces table (recorded above).
    if !own_state {
        return Ok(out);
    }
    fw.set_actuation(forces, cx.activations, fiber, None)?;
    if cx.needs_state_acc {
        solve_state(model, forces, fw, kin, id, fd, buffer, loads, q, u, &traj.qdd[f], opts.accelerations, t, qdd, tau)?;
    } else {
        id.set_state(model, q, u, &traj.qdd[f])?;
    }
    for (k, s) in cx.specs.iter().enumerate() {
        if !records[k] {
            continue;
        }
        let rows: Vec<Vec<f64>> = match s {
            Spec::Reaction { overrides: Some(_), .. } => continue,
            Spec::Reaction { reqs, overrides: None } => vec![reqs.iter().flat_map(|r| joint_reaction::reaction(model, id, r)).collect()],
            Spec::Muscles(m) => m.record(model, forces, fw, kin, r_scratch),
            Spec::Bodies(b) => b.record(model, &id.kin.motion).to_vec(),
            Spec::Point(p) => p.record(&id.kin.motion).to_vec(),
            Spec::Kinematics(kspec) => kspec.record(model, q, u, qdd).to_vec(),
            Spec::Forces(fr) => {
                let state = ElementState { kin, motion: &id.kin.motion, q, qd: u };
                vec![fr.record(model, forces, fw, &state, loads, id, t, values)]
            }
        };
        out.rows[k] = Some(rows);
    }
    Ok(out)
}

/// Apply the model's loads (actuation set in `fw`), the external loads and
/// gravity at `(q, u)`, get the accelerations, and leave `id` solved with
/// them (for the joint reactions and body kinematics).
#[allow(clippy::too_many_arguments)]
fn solve_state(
    model: &Model,
    forces: &mut ModelForces,
    fw: &mut ForcesWorkspace,
    kin: &Workspace,
    id: &mut InverseDynamics,
    fd: &mut ForwardDynamics,
    buffer: &mut LoadBuffer,
    loads: Option<&ExternalLoads>,
    q: &[f64],
    u: &[f64],
    motion_qdd: &[f64],
    acc: Accelerations,
    t: f64,
    qdd: &mut [f64],
    tau: &mut [f64],
) -> Result<(), AnalyzeError> {
    // The state with zero accelerations (`qdd` is written below).
    qdd.fill(0.0);
    id.set_state(model, q, u, qdd)?;
    id.clear_loads();
    if let Some(l) = loads {
        l.apply(t, id);
    }
    buffer.clear();
    fw.apply(model, forces, kin, &id.kin.motion, q, u, buffer);
    buffer.apply_to(id);
    match acc {
        Accelerations::ForwardDynamics => fd.accelerations(model, id, q, u, &buffer.mobility, qdd, t)?,
        Accelerations::Motion => qdd.copy_from_slice(motion_qdd),
    }
    id.set_state(model, q, u, qdd)?;
    id.solve(model, tau);
    Ok(())
}
