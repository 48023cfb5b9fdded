//! OpenSim 4.6's `InverseDynamicsTool` on a trial: coordinates prepared by
//! [`crate::preprocess`], external loads from [`crate::external_loads`],
//! model forces per [`crate::forces`], gravity from the model, and one
//! [`InverseDynamics`] solve per frame.
//!
//! The output has one column per coordinate in Simbody's *multibody tree
//! order* (OpenSim's `getCoordinatesInMultibodyTreeOrder`: joints level by
//! level from ground, in model order within a level; each joint's
//! coordinates in declaration order), named `<coordinate>_moment` for
//! rotational and `<coordinate>_force` for other coordinates, as OpenSim
//! names them.
//!
//! # Coupler constraints
//!
//! OpenSim's `InverseDynamicsSolver` calls Simbody's
//! `calcResidualForceIgnoringConstraints`: constraints play no part. Each
//! coordinate, the dependent side of a `CoordinateCouplerConstraint`
//! included, gets the accelerations of its own spline of the file's values
//! (not `s (f' q̈_i + f'' q̇_i²)`) and its own column (e.g. Leg39's
//! `tib_tx_r_force`, the WristModel's carpal `…_moment`s): the force each
//! coordinate would need if it were free, with no constraint force and no
//! folding into the independent coordinate. Sinew's ID reports the same
//! (within 5e-9 N·m of OpenSim on Leg39 and the WristModel,
//! `tests/it/coupled_models_golden.rs`); the torque a coupled joint actually
//! needs about its independent coordinate is `τ_i + Σ s f'(q_i) τ_d`
//! ([`crate::rnea::fold_couplers`]), which is what static optimisation
//! balances (with the constraint's own accelerations, see
//! `sinew_so::tool::constrained_accelerations`).

use nalgebra::Vector3;
use sinew_model::table::StorageTable;
use sinew_model::{Model, MotionType};

use crate::IdError;
use crate::external_loads::ExternalLoads;
use crate::forces;
use crate::payload::LoadedGrfEstimate;
use crate::preprocess::{self, PrepOptions};
use crate::rnea::InverseDynamics;
use sinew_model::BodyIndex;
use sinew_model::CoordIndex;

/// Options of an ID run.
#[derive(Debug, Clone, Default)]
pub struct IdOptions {
    pub prep: PrepOptions,
    /// OpenSim `forces_to_exclude`.
    pub forces_to_exclude: Vec<String>,
    /// Add the loaded-GRF estimate of these payloads to the external forces
    /// (see [`crate::payload`]).
    pub loaded_grf_estimate: Option<LoadedGrfEstimate>,
    /// Constant external forces: `(body, force in ground N, point in body m)`.
    pub constant_forces: Vec<(BodyIndex, Vector3<f64>, Vector3<f64>)>,
    /// Reproduce OpenSim's InverseDynamicsTool for ball-type joints (see
    /// [`opensim_rates`]): it takes the coordinates' time derivatives as the
    /// joints' angular velocity and acceleration, which is not the motion in
    /// the coordinates file while such a joint moves. Off by default: Sinew
    /// computes the motion the coordinates describe.
    pub opensim_ball_joint_rates: bool,
    /// OpenSim `joints_to_report_body_forces`: joints whose equivalent body
    /// forces ([`crate::body_forces`]) are reported.
    pub joints_to_report_body_forces: Vec<String>,
    /// Run although force elements Sinew cannot compute are left on
    /// ([`forces::ForcePlan::unsupported`]); they are left out and listed
    /// in [`IdResult::warnings`] and the output header. Off by default: the
    /// run is refused ([`IdError::Unsupported`]).
    pub allow_unsupported: bool,
    /// Worker threads over frames (None = rayon's default; 1 = this
    /// thread). Frames are independent, so the result is the same for any
    /// count.
    pub threads: Option<usize>,
}

/// Solve frames `first..first + out.len()` into the chunk's rows (`bf`,
/// `vertical` and `loaded` are empty when not reported).
fn solve_chunk(
    frames: &mut IdFrames<'_>,
    first: usize,
    out: &mut [Vec<f64>],
    bf: &mut [Vec<f64>],
    vertical: &mut [Vec<f64>],
    loaded: &mut [Vec<crate::external_loads::LoadSample>],
) -> Result<(), IdError> {
    let mut no_bf = [0.0; 0];
    for (i, row) in out.iter_mut().enumerate() {
        let bf_row = match bf.get_mut(i) {
            Some(r) => &mut r[..],
            None => &mut no_bf[..],
        };
        frames.solve_frame(first + i, row, bf_row)?;
        if let Some(row) = vertical.get_mut(i) {
            row.copy_from_slice(frames.vertical_n());
        }
        if let Some(row) = loaded.get_mut(i) {
            row.extend_from_slice(frames.loaded_samples());
        }
    }
    Ok(())
}

/// Trials of fewer frames are solved on the calling thread: starting the
/// workers costs more than they save (151 frames of gait10dof18musc: 6.3 ms
/// serial, 6.5 ms on two threads). The 1500 frames of gait2392 take 15 %
/// less on two threads than on one (whole `sinew id` process, 2 cores).
pub const PARALLEL_MIN_FRAMES: usize = 400;

/// Generalised forces of a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct IdResult {
    pub times_s: Vec<f64>,
    /// Model coordinate index of each output column.
    pub coordinates: Vec<CoordIndex>,
    /// Column labels (`<coordinate>_moment` / `_force`).
    pub labels: Vec<String>,
    /// `[frame][column]`, N·m or N.
    pub tau: Vec<Vec<f64>>,
    /// Informational notes.
    pub notes: Vec<String>,
    /// Things that make the result differ from OpenSim's.
    pub warnings: Vec<String>,
    /// Names of the external forces (empty without loads).
    pub external_forces: Vec<String>,
    /// `[frame][force]`: component of each measured external force along
    /// `−g` (vertical, N), e.g. to find heel strikes.
    pub external_vertical_n: Vec<Vec<f64>>,
    /// Column labels of the equivalent body forces (`<joint>_<child frame>_F{X,Y,Z}`,
    /// `…_M{X,Y,Z}`, ground frame; empty unless joints were asked for).
    pub body_force_labels: Vec<String>,
    /// `[frame][column]`, N and N·m.
    pub body_forces: Vec<Vec<f64>>,
    /// `[frame][force]`, with a loaded-GRF estimate
    /// ([`IdOptions::loaded_grf_estimate`]): each external force as ID
    /// applied it, the payload's share added (ground frame; N, m, N·m).
    /// Empty otherwise. Static optimisation given these sees the same
    /// ground reactions as ID.
    pub loaded_external: Vec<Vec<crate::external_loads::LoadSample>>,
}

/// Coordinates in Simbody's multibody tree order (module docs).
pub fn tree_order(model: &Model) -> Vec<CoordIndex> {
    let mut joints: Vec<usize> = (0..model.joints().len()).collect();
    joints.sort_by_key(|&j| model.support(model.joints()[j].child).len());
    let mut out = Vec::with_capacity(model.nq());
    for j in joints {
        out.extend(model.joints()[j].coordinates.iter().copied());
    }
    // Coordinates not owned by any joint's list (should not happen) last.
    for c in 0..model.nq() {
        if !out.contains(&CoordIndex(c)) {
            out.push(CoordIndex(c));
        }
    }
    out
}

/// OpenSim's output label of a coordinate's generalised force.
pub fn label(model: &Model, coord: CoordIndex) -> String {
    let c = &model.coordinates()[coord];
    let suffix = if c.motion_type == MotionType::Rotational { "_moment" } else { "_force" };
    format!("{}{suffix}", c.name)
}

/// Joints whose first three coordinates are body-fixed X-Y-Z rotations
/// that Simbody drives with the angular velocity as generalised speeds
/// (OpenSim `BallJoint`, `FreeJoint`, `EllipsoidJoint` and the ellipsoid
/// part of `ScapulothoracicJoint`), by the indices of those coordinates.
pub fn angular_velocity_joints(model: &Model) -> Vec<[CoordIndex; 3]> {
    model
        .joints()
        .iter()
        .filter(|j| match &j.kind {
            sinew_model::JointKind::Transform(t) => matches!(t.as_str(), "BallJoint" | "FreeJoint" | "EllipsoidJoint"),
            sinew_model::JointKind::Scapulothoracic(_) => true,
        })
        .filter(|j| j.coordinates.len() >= 3)
        .map(|j| [j.coordinates[0], j.coordinates[1], j.coordinates[2]])
        .collect()
}

/// `A(q)` of [`to_opensim_speeds`] and its partial derivatives in `q₁`, `q₂`.
fn euler_rate_matrices(q1: f64, q2: f64) -> [nalgebra::Matrix3<f64>; 3] {
    let (s1, c1, s2, c2) = (q1.sin(), q1.cos(), q2.sin(), q2.cos());
    [
        nalgebra::Matrix3::new(1.0, 0.0, s2, 0.0, c1, -s1 * c2, 0.0, s1, c1 * c2),
        nalgebra::Matrix3::new(0.0, 0.0, 0.0, 0.0, -s1, -c1 * c2, 0.0, c1, -s1 * c2),
        nalgebra::Matrix3::new(0.0, 0.0, c2, 0.0, 0.0, s1 * s2, 0.0, 0.0, -c1 * s2),
    ]
}

/// OpenSim's InverseDynamicsTool sets each coordinate's speed and
/// acceleration to the time derivatives of its spline, `u = q̇_file`,
/// `u̇ = q̈_file`, also where `u` is an angular velocity (ball-type joints,
/// `u = A(q) q̇`). That is the motion with coordinate rates
/// `q̇' = A⁻¹ u` and `q̈' = A⁻¹ (u̇ − Ȧ q̇')`, `Ȧ = ∂A/∂q₁ q̇'₁ + ∂A/∂q₂ q̇'₂`;
/// this rewrites `qd`, `qdd` to it (in place), so that Sinew's dynamics
/// reproduce OpenSim's numbers.
pub fn opensim_rates(joints: &[[CoordIndex; 3]], q: &[f64], qd: &mut [f64], qdd: &mut [f64]) {
    for &[a, b, c] in joints {
        let [m, da, db] = euler_rate_matrices(q[a], q[b]);
        let Some(inv) = m.try_inverse() else { continue };
        let u = Vector3::new(qd[a], qd[b], qd[c]);
        let ud = Vector3::new(qdd[a], qdd[b], qdd[c]);
        let rates = inv * u;
        let adot = da * rates.x + db * rates.y;
        let acc = inv * (ud - adot * rates);
        for (k, i) in [a, b, c].into_iter().enumerate() {
            qd[i] = rates[k];
            qdd[i] = acc[k];
        }
    }
}

/// OpenSim reports inverse dynamics in the space of Simbody's generalised
/// speeds `u`. For the joints of [`angular_velocity_joints`] the rotational
/// speeds are the angular velocity `ω_FM` in the parent frame, `u = A(q) q̇`
/// with (body-fixed X-Y-Z angles `q₁, q₂, q₃`)
///
/// ```text
/// A = [ 1    0      sin q₂        ]
///     [ 0  cos q₁  −sin q₁ cos q₂ ]
///     [ 0  sin q₁   cos q₁ cos q₂ ]
/// ```
///
/// so equal power `τ_uᵀ u = τ_qᵀ q̇` gives `τ_u = A⁻ᵀ τ_q`. Applied to
/// `tau` (all coordinates) in place; `false` where `A` is singular
/// (`cos q₂ = 0`, gimbal lock), where `τ_q` is kept.
pub fn to_opensim_speeds(joints: &[[CoordIndex; 3]], q: &[f64], tau: &mut [f64]) -> bool {
    let mut ok = true;
    for &[a, b, c] in joints {
        let at = euler_rate_matrices(q[a], q[b])[0].transpose();
        match at.lu().solve(&Vector3::new(tau[a], tau[b], tau[c])) {
            Some(x) if q[b].cos().abs() > 1e-12 => {
                tau[a] = x.x;
                tau[b] = x.y;
                tau[c] = x.z;
            }
            _ => ok = false,
        }
    }
    ok
}

/// The inverse of [`to_opensim_speeds`]: generalised forces conjugate to
/// the coordinates, `τ_q = Aᵀ τ_u`, in place.
pub fn from_opensim_speeds(joints: &[[CoordIndex; 3]], q: &[f64], tau: &mut [f64]) {
    for &[a, b, c] in joints {
        let m = euler_rate_matrices(q[a], q[b])[0];
        let x = m.transpose() * Vector3::new(tau[a], tau[b], tau[c]);
        tau[a] = x.x;
        tau[b] = x.y;
        tau[c] = x.z;
    }
}

/// Run inverse dynamics on `coords` (a coordinates table as read from a
/// `.mot`/`.sto` file) with optional external loads.
pub fn run(model: &Model, coords: &StorageTable, loads: Option<&ExternalLoads>, opts: &IdOptions) -> Result<IdResult, IdError> {
    let prep = opts.prep.with_tool_threads(opts.threads);
    let traj = preprocess::prepare(model, coords, &prep)?;
    run_prepared(model, &traj, loads, opts)
}

/// [`run`] on coordinates already prepared by [`preprocess::prepare`] (with
/// `opts.prep`), e.g. to run several models on one trial without filtering
/// and fitting splines again.
pub fn run_prepared(model: &Model, traj: &preprocess::CoordinateTrajectory, loads: Option<&ExternalLoads>, opts: &IdOptions) -> Result<IdResult, IdError> {
    let mut frames = IdFrames::new(model, traj, loads, opts)?;
    let plan = &frames.plan;
    let mut notes = traj.notes.clone();
    notes.extend(plan.notes.iter().cloned());
    if !model.unsupported_constraints().is_empty() {
        notes.push(format!(
            "constraints ignored, as OpenSim's InverseDynamicsTool ignores every constraint: {}",
            model.unsupported_constraints().iter().map(|u| format!("{} '{}'", u.element_type, u.name)).collect::<Vec<_>>().join(", ")
        ));
    }
    let mut warnings: Vec<String> = model.dropped().iter().map(|u| format!("left out of the model (unsupported elements allowed): {u}")).collect();
    warnings.extend(plan.unsupported.iter().map(|u| format!("left out (unsupported elements allowed): {u}")));
    let ang_joints = &frames.ang_joints;
    if !ang_joints.is_empty() {
        notes.push(format!(
            "coordinates {}: generalised forces conjugate to OpenSim's generalised speeds (the angular velocity in the parent frame), as OpenSim reports them",
            ang_joints.iter().flatten().map(|&c| model.coordinates()[c].name.as_str()).collect::<Vec<_>>().join(", ")
        ));
        let moving = traj.qd.iter().any(|r| ang_joints.iter().flatten().any(|&c| r[c].abs() > 1e-9));
        if moving && !opts.opensim_ball_joint_rates {
            notes.push(
                "OpenSim's InverseDynamicsTool takes those coordinates' rates as angular velocities while they move, which is not the motion in the file; \
                 Sinew computes the motion the coordinates describe, so its results differ from OpenSim's there (opensim_ball_joint_rates reproduces OpenSim)"
                    .into(),
            );
        }
    }
    if !traj.missing.is_empty() {
        notes.push(format!(
            "coordinates not in the coordinates file (held at their default values): {}",
            traj.missing.iter().map(|&c| model.coordinates()[c].name.as_str()).collect::<Vec<_>>().join(", ")
        ));
    }
    if let Some(l) = loads {
        warnings.extend(l.warnings.iter().cloned());
        let (a, b) = (traj.times_s[0], traj.times_s[traj.times_s.len() - 1]);
        // Resampled frames may start a rounding error before the data
        // (e.g. −5e-7 s); only warn beyond 1 ms.
        if a < l.time_span_s[0] - 1e-3 || b > l.time_span_s[1] + 1e-3 {
            warnings.push(format!(
                "ID frames span [{a}, {b}] s but the external-load data span [{}, {}] s: loads outside are extrapolated",
                l.time_span_s[0], l.time_span_s[1]
            ));
        }
    }
    if !frames.passive.is_empty() {
        notes.push(format!(
            "applied passive force(s): {}; the generalised forces are what the actuators add to them",
            plan.passive.iter().map(|&i| format!("{} ({})", model.forces()[i].name, model.forces()[i].type_name)).collect::<Vec<_>>().join(", ")
        ));
    }
    let order = frames.order.clone();
    let labels: Vec<String> = order.iter().map(|&c| label(model, c)).collect();
    let mut body_force_labels = Vec::new();
    for &j in &frames.bf_joints {
        let jt = &model.joints()[j];
        // OpenSim labels by the joint's child frame: `<body>_offset` in
        // models upgraded from the 3.0 format and by convention in 4.0 ones
        // (Sinew does not keep frame names, so a 4.0 model whose joint
        // attaches to the body itself gets this label too).
        let frame = format!("{}_offset", model.bodies()[jt.child].name);
        for k in ["FX", "FY", "FZ", "MX", "MY", "MZ"] {
            body_force_labels.push(format!("{}_{frame}_{k}", jt.name));
        }
    }
    // Every output row is allocated before the frames, which allocate nothing.
    let n_frames = traj.times_s.len();
    let mut out = vec![vec![0.0; model.nq()]; n_frames];
    let n_bf = frames.n_body_force_columns();
    let mut body_forces = if n_bf > 0 { vec![vec![0.0; n_bf]; n_frames] } else { Vec::new() };
    let mut vertical = if loads.is_some() { vec![vec![0.0; frames.vertical_n().len()]; n_frames] } else { Vec::new() };
    let estimate = loads.is_some() && opts.loaded_grf_estimate.is_some();
    let n_loads = loads.map_or(0, |l| l.forces.len());
    let mut loaded_external: Vec<Vec<crate::external_loads::LoadSample>> =
        if estimate { (0..n_frames).map(|_| Vec::with_capacity(n_loads)).collect() } else { Vec::new() };
    // One chunk of consecutive frames per worker, each with its own
    // workspace (set up once per worker); frames are independent, so the
    // result is the same for any split. The first error in frame order is
    // the one reported.
    let (gimbal_frames, no_support_frames) = if n_frames < PARALLEL_MIN_FRAMES || opts.threads == Some(1) {
        solve_chunk(&mut frames, 0, &mut out, &mut body_forces, &mut vertical, &mut loaded_external)?;
        (frames.gimbal_frames, frames.no_support_frames)
    } else {
        use rayon::prelude::*;
        let workers = opts.threads.unwrap_or_else(rayon::current_num_threads).max(1);
        let len = n_frames.div_ceil(workers);
        let n_chunks = n_frames.div_ceil(len);
        // Each output's rows in chunks (None for an output not reported).
        fn chunks_of<T>(v: &mut [T], len: usize, n: usize) -> Vec<Option<&mut [T]>> {
            let mut c: Vec<_> = v.chunks_mut(len).map(Some).collect();
            c.resize_with(n, || None);
            c
        }
        let work: Vec<_> = chunks_of(&mut out, len, n_chunks)
            .into_iter()
            .zip(chunks_of(&mut body_forces, len, n_chunks))
            .zip(chunks_of(&mut vertical, len, n_chunks).into_iter().zip(chunks_of(&mut loaded_external, len, n_chunks)))
            .enumerate()
            .collect();
        let run = || -> Vec<Result<(usize, usize), IdError>> {
            work.into_par_iter()
                .map(|(k, ((out, bf), (vertical, loaded)))| {
                    let mut frames = IdFrames::new(model, traj, loads, opts)?;
                    solve_chunk(
                        &mut frames,
                        k * len,
                        out.expect("every chunk has its output rows"),
                        bf.unwrap_or_default(),
                        vertical.unwrap_or_default(),
                        loaded.unwrap_or_default(),
                    )?;
                    Ok((frames.gimbal_frames, frames.no_support_frames))
                })
                .collect()
        };
        let counts = match opts.threads {
            Some(n) => rayon::ThreadPoolBuilder::new().num_threads(n).build()?.install(run),
            None => run(),
        };
        let mut sum = (0, 0);
        for c in counts {
            let (g, s) = c?;
            sum = (sum.0 + g, sum.1 + s);
        }
        sum
    };
    if gimbal_frames > 0 {
        warnings.push(format!(
            "{gimbal_frames} frame(s) at gimbal lock (cos q₂ = 0) of a ball-type joint: generalised forces there are conjugate to the coordinates"
        ));
    }
    if opts.loaded_grf_estimate.is_some() {
        if loads.is_none() {
            warnings.push("loaded-GRF estimate requested without external loads: nothing to scale".into());
        } else if no_support_frames > 0 {
            notes.push(format!("loaded-GRF estimate: {no_support_frames} frame(s) without upward ground force; no payload force added there"));
        }
    }
    Ok(IdResult {
        times_s: traj.times_s.clone(),
        coordinates: order,
        labels,
        tau: out,
        notes,
        warnings,
        external_forces: loads.map(|l| l.forces.iter().map(|f| f.name.clone()).collect()).unwrap_or_default(),
        external_vertical_n: vertical,
        body_force_labels,
        body_forces,
        loaded_external,
    })
}

/// One worker's inverse dynamics over the frames of a prepared trajectory:
/// the solver, the passive forces and every buffer a frame needs, allocated
/// once in [`IdFrames::new`]; [`IdFrames::solve_frame`] allocates nothing.
pub struct IdFrames<'a> {
    model: &'a Model,
    traj: &'a preprocess::CoordinateTrajectory,
    loads: Option<&'a ExternalLoads>,
    opts: &'a IdOptions,
    plan: forces::ForcePlan,
    ang_joints: Vec<[CoordIndex; 3]>,
    passive: crate::force_elements::PassiveForces,
    /// Whether a frame needs the positions level of `id.kin` (passive
    /// elements that read poses, or equivalent body forces); coordinate-only
    /// elements never read the poses.
    needs_poses: bool,
    passive_tau: Vec<f64>,
    order: Vec<CoordIndex>,
    bf_joints: Vec<usize>,
    id: InverseDynamics,
    tau_all: Vec<f64>,
    qd_os: Vec<f64>,
    qdd_os: Vec<f64>,
    up: Vector3<f64>,
    samples: Vec<crate::external_loads::LoadSample>,
    /// The external loads' data columns at the frame's time.
    load_values: Vec<f64>,
    /// The external forces as applied with the loaded-GRF estimate's share.
    applied: Vec<crate::external_loads::LoadSample>,
    vertical: Vec<f64>,
    /// Frames at gimbal lock of a ball-type joint so far.
    pub gimbal_frames: usize,
    /// Frames without upward ground force (loaded-GRF estimate) so far.
    pub no_support_frames: usize,
}

impl<'a> IdFrames<'a> {
    /// Set up for frames of `traj` (prepared with `opts.prep`); refuses
    /// unsupported force elements unless `opts.allow_unsupported`, and
    /// unknown `joints_to_report_body_forces`.
    pub fn new(model: &'a Model, traj: &'a preprocess::CoordinateTrajectory, loads: Option<&'a ExternalLoads>, opts: &'a IdOptions) -> Result<Self, IdError> {
        let plan = forces::plan(model, &opts.forces_to_exclude);
        if !plan.unsupported.is_empty() && !opts.allow_unsupported {
            return Err(IdError::Unsupported { model: model.name().to_string(), elements: plan.unsupported });
        }
        let passive = crate::force_elements::PassiveForces::new(model, &plan.passive)?;
        // Equivalent body forces at joints (OpenSim's joints_to_report_body_forces).
        let mut bf_joints = Vec::new();
        for name in &opts.joints_to_report_body_forces {
            let j = model.joints().iter().position(|j| &j.name == name).ok_or_else(|| IdError::UnknownJoint {
                joint: name.clone(),
                model: model.name().to_string(),
                joints: model.joints().iter().map(|j| j.name.clone()).collect(),
            })?;
            bf_joints.push(j);
        }
        let needs_poses = passive.needs_kinematics() || !bf_joints.is_empty();
        let n_loads = loads.map_or(0, |l| l.forces.len());
        Ok(Self {
            model,
            traj,
            loads,
            opts,
            plan,
            ang_joints: angular_velocity_joints(model),
            passive,
            needs_poses,
            passive_tau: vec![0.0; model.nq()],
            order: tree_order(model),
            bf_joints,
            id: InverseDynamics::new(model),
            tau_all: vec![0.0; model.nq()],
            qd_os: vec![0.0; model.nq()],
            qdd_os: vec![0.0; model.nq()],
            up: if model.gravity().norm() > 0.0 { -model.gravity().normalize() } else { Vector3::y() },
            samples: Vec::with_capacity(n_loads),
            load_values: Vec::with_capacity(loads.map_or(0, |l| l.n_data_columns())),
            applied: Vec::with_capacity(n_loads),
            vertical: vec![0.0; n_loads],
            gimbal_frames: 0,
            no_support_frames: 0,
        })
    }

    /// Columns of a body-force row: 6 per joint of `joints_to_report_body_forces`.
    pub fn n_body_force_columns(&self) -> usize {
        6 * self.bf_joints.len()
    }

    /// The measured external forces' vertical components (along `−g`, N)
    /// at the last frame solved, one per external force.
    pub fn vertical_n(&self) -> &[f64] {
        &self.vertical
    }

    /// With a loaded-GRF estimate: each external force at the last frame
    /// solved as applied, the measured one plus its share of the payload's
    /// force (empty without the estimate).
    pub fn loaded_samples(&self) -> &[crate::external_loads::LoadSample] {
        &self.applied
    }

    /// Solve frame `f`: `tau` gets the generalised forces in tree order
    /// (one per coordinate, N·m or N), `body_forces` the equivalent body
    /// forces ([`IdFrames::n_body_force_columns`] values).
    pub fn solve_frame(&mut self, f: usize, tau: &mut [f64], body_forces: &mut [f64]) -> Result<(), IdError> {
        let (model, traj, opts) = (self.model, self.traj, self.opts);
        let ang_joints = &self.ang_joints;
        let id = &mut self.id;
        let t = traj.times_s[f];
        if opts.opensim_ball_joint_rates && !ang_joints.is_empty() {
            self.qd_os.copy_from_slice(&traj.qd[f]);
            self.qdd_os.copy_from_slice(&traj.qdd[f]);
            opensim_rates(ang_joints, &traj.q[f], &mut self.qd_os, &mut self.qdd_os);
            id.set_state(model, &traj.q[f], &self.qd_os, &self.qdd_os)?;
        } else {
            id.set_state(model, &traj.q[f], &traj.qd[f], &traj.qdd[f])?;
        }
        id.clear_loads();
        if let Some(l) = self.loads {
            let samples = &mut self.samples;
            l.sample_all(t, id, &mut self.load_values, samples);
            l.apply_samples(samples, id);
            let up = self.up;
            for (v, s) in self.vertical.iter_mut().zip(samples.iter()) {
                *v = s.force.dot(&up);
            }
            if let Some(est) = &opts.loaded_grf_estimate {
                let extra = est.extra_force(&id.kin.motion, &id.gravity);
                let total: f64 = samples.iter().map(|s| s.force.dot(&up).max(0.0)).sum();
                self.applied.clear();
                self.applied.extend(samples.iter().cloned());
                if total > 0.0 {
                    for (k, s) in samples.iter().enumerate() {
                        let share = s.force.dot(&up).max(0.0) / total;
                        if share > 0.0 {
                            id.add_force_at_point(l.forces[k].body, &s.point, &(extra * share));
                            self.applied[k].force += extra * share;
                        }
                    }
                } else {
                    self.no_support_frames += 1;
                }
            }
        }
        for (b, force, local) in &opts.constant_forces {
            id.add_force_at_body_point(*b, local, force);
        }
        let tau_all = &mut self.tau_all;
        id.solve(model, tau_all);
        if self.needs_poses {
            id.kin.update_positions(model, &traj.q[f])?;
        }
        if !self.passive.is_empty() {
            // The passive elements see the motion ID solves for (OpenSim's
            // rates for ball-type joints when asked).
            let qd_now: &[f64] = if opts.opensim_ball_joint_rates && !ang_joints.is_empty() { &self.qd_os } else { &traj.qd[f] };
            let kin = &id.kin.poses;
            self.passive_tau.iter_mut().for_each(|v| *v = 0.0);
            let state = crate::force_elements::ElementState { kin, motion: &id.kin.motion, q: &traj.q[f], qd: qd_now };
            let mut sink = crate::force_elements::GeneralizedForceSink { model, kin, tau: &mut self.passive_tau };
            self.passive.apply(model, &state, &mut sink);
            for (t, p) in tau_all.iter_mut().zip(&self.passive_tau) {
                *t -= p;
            }
        }
        if !to_opensim_speeds(ang_joints, &traj.q[f], tau_all) {
            self.gimbal_frames += 1;
        }
        if !self.bf_joints.is_empty() {
            let ws = &id.kin.poses;
            for (&j, row) in self.bf_joints.iter().zip(body_forces.chunks_exact_mut(6)) {
                let jc = &model.joints()[j].coordinates;
                let a = ang_joints.iter().find(|aj| jc.len() >= 3 && aj[0] == jc[0]).map(|aj| euler_rate_matrices(traj.q[f][aj[0]], traj.q[f][aj[1]])[0]);
                let (force, moment) = crate::body_forces::equivalent_body_force(model, ws, j, tau_all, a.as_ref());
                for (o, v) in row.iter_mut().zip(force.iter().chain(moment.iter())) {
                    *o = *v;
                }
            }
        }
        for (o, &c) in tau.iter_mut().zip(&self.order) {
            *o = tau_all[c];
        }
        Ok(())
    }
}

impl IdResult {
    /// The result as OpenSim writes it (`Inverse Dynamics Generalized
    /// Forces`, `inDegrees=no`).
    pub fn to_storage(&self) -> StorageTable {
        let mut t = StorageTable::new("Inverse Dynamics Generalized Forces", false, self.labels.clone(), self.times_s.clone(), self.tau.clone());
        // What was left out is recorded with the numbers it affects.
        t.header_lines.extend(self.warnings.iter().filter(|w| w.starts_with("left out")).map(|w| format!("sinew: {w}")));
        t
    }

    /// The equivalent body forces as OpenSim's `body_forces_at_joints.sto`
    /// (`None` unless joints were asked for).
    pub fn body_forces_storage(&self) -> Option<StorageTable> {
        (!self.body_force_labels.is_empty()).then(|| {
            StorageTable::new(
                "Inverse Dynamics Body Forces at Specified Joints",
                false,
                self.body_force_labels.clone(),
                self.times_s.clone(),
                self.body_forces.clone(),
            )
        })
    }

    /// Column index of a label.
    pub fn column(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }
}

/// Everything an `InverseDynamicsTool` setup names, loaded (by
/// `sinew_pipeline::tools::load_id_setup`).
#[derive(Debug, Clone)]
pub struct LoadedSetup {
    pub model: Model,
    pub coordinates: StorageTable,
    pub loads: Option<ExternalLoads>,
    pub options: IdOptions,
}

impl LoadedSetup {
    /// Run the tool.
    pub fn run(&self) -> Result<IdResult, IdError> {
        run(&self.model, &self.coordinates, self.loads.as_ref(), &self.options)
    }
}

#[cfg(test)]
mod speed_tests {
    use super::*;

    /// `from_opensim_speeds` undoes `to_opensim_speeds`, and equal power
    /// holds: τ_uᵀ (A q̇) = τ_qᵀ q̇.
    #[test]
    fn opensim_speed_conversion_round_trips_and_keeps_power() {
        let joints = [[CoordIndex(0), CoordIndex(1), CoordIndex(2)]];
        let q = [0.4, -0.7, 1.1];
        let qd = nalgebra::Vector3::new(0.3, -1.2, 0.8);
        let tau_q = [2.0, -3.0, 0.5];
        let mut t = tau_q;
        assert!(to_opensim_speeds(&joints, &q, &mut t));
        let u = euler_rate_matrices(q[0], q[1])[0] * qd;
        let p_u = t[0] * u.x + t[1] * u.y + t[2] * u.z;
        let p_q = tau_q[0] * qd.x + tau_q[1] * qd.y + tau_q[2] * qd.z;
        assert!((p_u - p_q).abs() < 1e-12, "{p_u} vs {p_q}");
        from_opensim_speeds(&joints, &q, &mut t);
        for (a, b) in t.iter().zip(&tau_q) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}
