//! Bearing loads of the arm's joints under each mechanism: the force and
//! moment each joint transmits between its bodies (OpenSim's
//! `JointReaction`, [`sinew_analyze::joint_reaction`]), as opposed to the
//! generalised forces `τ` of inverse dynamics that the torque tables of
//! [`crate::compare`] report.
//!
//! With the motion's accelerations (the coordinate spline's second
//! derivative, the accelerations inverse dynamics uses) the reaction on the
//! child of a joint is, summed over the child's subtree (Featherstone,
//! *Rigid Body Dynamics Algorithms*, 2008, §5.3, the backward pass of
//! recursive Newton–Euler):
//!
//! ```text
//! F = Σ_subtree (m (a_c − g)) − Σ F_ext,   M_O = Σ_subtree (Ḣ_c + c × m (a_c − g)) − Σ (p × F_ext + T_ext)
//! ```
//!
//! reported about the joint's child-frame origin and expressed in ground.
//! Mobility forces (the exoskeleton's hinge torques, coordinate actuators)
//! act along the joint's own motion and do not change it; loads applied to
//! the bodies do. Hence, for the same movement:
//!
//! * **exoskeleton**: the arm plus its links, no muscle force (the passive
//!   arm), the hinges supplying `τ`: the joint carries the segments' (and
//!   links') weight and inertia only;
//! * **end-effector**: the arm alone with the hand force `F` applied at the
//!   traction point (the remainder `τ − Jᵀ F` is a mobility force of the
//!   passive structures, which changes nothing here): `F` relieves every
//!   joint proximal to the hand by `F`;
//! * **muscles** (when the study has static-optimisation forces): the arm
//!   moving itself, every muscle's pull along its path (SO's force table),
//!   on the model SO ran on (with the study's payloads) and with the
//!   external loads SO balanced;
//!   muscles press the joint surfaces together, so this is usually far
//!   larger than either device's and is the reference for them.
//!
//! Without SO forces the muscles are left out (the passive arm); the
//! muscles' own passive state is not used, as inverse dynamics excludes the
//! muscles too.

use nalgebra::Vector3;
use sinew_analyze::tool::{Analysis, AnalyzeOptions, Common, run_prepared_with_paths};
use sinew_analyze::{Accelerations, model_forces::ModelForces};
use sinew_id::external_loads::ExternalLoads;
use sinew_id::preprocess::CoordinateTrajectory;
use sinew_io::external_loads::{ExternalForceSpec, ExternalLoadsSpec};
use sinew_io::storage::StorageTable;
use sinew_model::Model;
use sinew_muscle::path::TrialPaths;

use crate::RehabError;
use sinew_model::BodyIndex;

/// Force (N) and moment (N·m, about the joint's child-frame origin) on the
/// child body, both in ground, per frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ReactionSeries {
    pub force_n: Vec<Vector3<f64>>,
    pub moment_nm: Vec<Vector3<f64>>,
}

impl ReactionSeries {
    /// Largest |F|, N.
    pub fn peak_force_n(&self) -> f64 {
        self.force_n.iter().map(|f| f.norm()).fold(0.0, f64::max)
    }

    /// Largest |M|, N·m.
    pub fn peak_moment_nm(&self) -> f64 {
        self.moment_nm.iter().map(|m| m.norm()).fold(0.0, f64::max)
    }
}

/// The bearing loads of one joint under each source.
#[derive(Debug, Clone, PartialEq)]
pub struct JointBearing {
    /// The joint's name.
    pub joint: String,
    /// Its child body (the body the reaction acts on).
    pub child_body: String,
    pub exoskeleton: ReactionSeries,
    pub end_effector: ReactionSeries,
    /// With the study's SO forces (`None` without them).
    pub muscles: Option<ReactionSeries>,
}

/// What the bearing loads are computed from.
pub struct BearingInputs<'a> {
    /// The arm as read.
    pub model: &'a Model,
    /// The arm with the exoskeleton's links.
    pub exo_model: &'a Model,
    pub traj: &'a CoordinateTrajectory,
    /// Joints to report (indices into `model.joints`; the links do not add
    /// joints, so they index `exo_model` alike).
    pub joints: &'a [usize],
    /// Body and point (its frame, m) where the end-effector pulls, and the
    /// hand force per frame (ground, N).
    pub hand_body: BodyIndex,
    pub hand_point_m: Vector3<f64>,
    pub hand_force_n: &'a [Vector3<f64>],
    /// Static-optimisation forces and what they were solved on.
    pub so: Option<&'a SoForces<'a>>,
}

/// A static-optimisation result to take the muscles' share from.
#[derive(Debug, Clone, Copy)]
pub struct SoForces<'a> {
    /// The model SO ran on: the arm, or the arm with payloads welded on
    /// (the same bodies and joints, heavier).
    pub model: &'a Model,
    /// The forces, columns named for `model`'s actuators (e.g.
    /// `SoResult::force_table`, `<trial>_StaticOptimization_force.sto`);
    /// columns of actuators `model` lacks (reserves from a force-set file)
    /// are ignored: reserves are coordinate actuators, mobility forces,
    /// which do not change the reaction.
    pub forces: &'a StorageTable,
    /// The external loads SO balanced.
    pub loads: Option<&'a ExternalLoads>,
    /// The muscles' paths SO evaluated at each frame (`SoResult::paths`),
    /// when kept: the muscles' reactions then take the paths from them at
    /// the frames whose pose they match instead of wrapping them again (the
    /// same bits).
    pub paths: Option<&'a TrialPaths>,
}

/// A forces table of zeros for every actuator of `model` at `times`: the
/// passive arm (no muscle force).
fn zero_forces(model: &Model, times: &[f64]) -> Result<StorageTable, RehabError> {
    let names: Vec<String> = ModelForces::new(model, &[], false)?.actuators.iter().map(|a| a.name.clone()).collect();
    let n = names.len();
    Ok(StorageTable::new("zero forces", false, names, times.to_vec(), vec![vec![0.0; n]; times.len()]))
}

/// The hand force as an external load on `hand` at `point_m` (force in
/// ground, point in the hand frame).
fn hand_load(model: &Model, hand: BodyIndex, point_m: &Vector3<f64>, times: &[f64], f: &[Vector3<f64>]) -> Result<ExternalLoads, RehabError> {
    let body = model.bodies()[hand].name.clone();
    let spec = ExternalLoadsSpec {
        path: "end-effector hand force".into(),
        name: "end_effector".into(),
        forces: vec![ExternalForceSpec {
            name: "hand_force".into(),
            enabled: true,
            applied_to_body: body.clone(),
            force_expressed_in_body: "ground".into(),
            point_expressed_in_body: body,
            force_identifier: Some("hand_force_v".into()),
            point_identifier: Some("hand_force_p".into()),
            torque_identifier: None,
            data_source_name: None,
            line: 0,
        }],
        datafile: String::new(),
        legacy_kinematics_file: None,
    };
    let labels = ["vx", "vy", "vz", "px", "py", "pz"].iter().map(|s| format!("hand_force_{s}")).collect();
    let data = f.iter().map(|v| vec![v.x, v.y, v.z, point_m.x, point_m.y, point_m.z]).collect();
    let table = StorageTable::new("end-effector hand force", false, labels, times.to_vec(), data);
    Ok(ExternalLoads::new(model, &spec, &table)?)
}

/// Joint reactions on the child of each of `joints` for `model` with the
/// actuator forces `forces` (a table naming every actuator) and `loads`.
fn reactions(
    model: &Model,
    traj: &CoordinateTrajectory,
    joints: &[usize],
    forces: StorageTable,
    loads: Option<&ExternalLoads>,
    paths: Option<&TrialPaths>,
    notes: &mut Vec<String>,
) -> Result<Vec<ReactionSeries>, RehabError> {
    let jr = Analysis::JointReaction {
        common: Common { name: "JointReaction".into(), ..Default::default() },
        forces: Some(forces),
        reactions: joints.iter().map(|&j| (model.joints()[j].name.clone(), "child".to_string(), "ground".to_string())).collect(),
    };
    let opts = AnalyzeOptions { name: "mechanism".into(), solve_for_equilibrium: false, accelerations: Accelerations::Motion, ..Default::default() };
    let r = run_prepared_with_paths(model, traj, loads, &[jr], &opts, paths)?;
    notes.extend(r.notes.iter().filter(|n| n.contains("forces table lacks")).cloned());
    let t = &r.outputs[0].table;
    if t.n_rows() != traj.times_s.len() {
        return Err(RehabError::Frames { matched: t.n_rows(), frames: traj.times_s.len() });
    }
    Ok((0..joints.len())
        .map(|k| {
            let c = 9 * k;
            ReactionSeries {
                force_n: t.data.iter().map(|r| Vector3::new(r[c], r[c + 1], r[c + 2])).collect(),
                moment_nm: t.data.iter().map(|r| Vector3::new(r[c + 3], r[c + 4], r[c + 5])).collect(),
            }
        })
        .collect())
}

/// The bearing loads of `inputs.joints` under each mechanism (and the
/// muscles, with SO forces). Notes (e.g. an SO table that misses an
/// actuator) go to `notes`.
pub fn bearing_loads(inputs: &BearingInputs<'_>, notes: &mut Vec<String>) -> Result<Vec<JointBearing>, RehabError> {
    let (m, traj, joints) = (inputs.model, inputs.traj, inputs.joints);
    let times = &traj.times_s;
    let exo = reactions(inputs.exo_model, traj, joints, zero_forces(inputs.exo_model, times)?, None, None, notes)?;
    let hand = hand_load(m, inputs.hand_body, &inputs.hand_point_m, times, inputs.hand_force_n)?;
    let ee = reactions(m, traj, joints, zero_forces(m, times)?, Some(&hand), None, notes)?;
    let muscles = match inputs.so {
        Some(so) => {
            if so.model.joints().len() != m.joints().len() || joints.iter().any(|&j| so.model.joints()[j].name != m.joints()[j].name) {
                return Err(RehabError::SoForces(format!(
                    "the model SO ran on ('{}') does not have the joints of the arm model '{}'",
                    so.model.name(),
                    m.name()
                )));
            }
            Some(reactions(so.model, traj, joints, so.forces.clone(), so.loads, so.paths, notes)?)
        }
        None => None,
    };
    Ok(joints
        .iter()
        .enumerate()
        .map(|(k, &j)| JointBearing {
            joint: m.joints()[j].name.clone(),
            child_body: m.bodies()[m.joints()[j].child].name.clone(),
            exoskeleton: exo[k].clone(),
            end_effector: ee[k].clone(),
            muscles: muscles.as_ref().map(|s| s[k].clone()),
        })
        .collect())
}
