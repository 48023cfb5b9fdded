//! Joint reaction loads (OpenSim 4.6 `JointReaction`): the force and moment
//! a joint transmits between its two bodies — the load its bearing carries.
//!
//! # Equations
//!
//! With the accelerations of the state (see [`crate::Accelerations`]) and
//! every applied load (gravity, external loads, muscle and actuator forces,
//! passive elements) on the bodies, the backward pass of recursive
//! Newton–Euler gives, for each joint, the wrench its parent applies to the
//! subtree of its child (Simbody `calcMobilizerReactionForces`):
//!
//! ```text
//! F = Σ_subtree (m (a_c − g) − F_ext),   N_O = Σ_subtree (H_c' + c × m (a_c − g) − p × F_ext − T_ext)
//! ```
//!
//! (about the ground origin; [`sinew_id::InverseDynamics::subtree_wrench`]).
//! The reaction on the child is `F` with moment `N_O − p_M × F` about the
//! origin `p_M` of the joint's child frame `M`; on the parent it is `−F` with
//! moment `−(N_O − p_M × F) + (p_F − p_M) × F` about the origin `p_F` of the
//! joint's parent frame (`findMobilizerReactionOnParentAtFInGround`). Force
//! and moment are re-expressed in the requested frame; the point is the
//! frame origin (`M` or `F`) located in that frame.
//!
//! Because the mobility forces (coordinate actuators, constraint forces)
//! act between parent and child along the joint's motion, they are part of
//! what the joint transmits: the reaction is the whole transmitted load,
//! including what the joint's actuator delivers.
//!
//! # How it differs from ID's `joints_to_report_body_forces`
//!
//! The inverse-dynamics "equivalent body forces" ([`sinew_id::body_forces`])
//! are the spatial force at the joint that produces the joint's *generalised
//! forces* through its motion subspace: a pin-like joint's net moment, with
//! (almost) no force, because ID's generalised forces carry no information
//! about the force the joint holds across its constrained directions. The
//! joint reaction here is the whole load transmitted between the bodies,
//! with gravity, the ground reactions and every muscle's pull along its path
//! (from a static-optimisation `forces_file` or the muscles' states): the
//! load the joint's bearing carries. On the gait2392 walking case
//! (0.7–0.9 s) the knee's ID body force peaks at 5e-13 N and the hip's at 0,
//! while the joint reactions with OpenSim's SO forces reach 2131 N and
//! 1890 N (3.0 and 2.7 body weights).

use nalgebra::{Matrix3, Vector3};
use sinew_id::InverseDynamics;
use sinew_model::Model;
use sinew_model::velocity::MotionWorkspace;

use crate::AnalyzeError;
use sinew_model::BodyIndex;

/// The frame a reaction is expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExpressIn {
    Ground,
    /// A body's frame (the `child`/`parent` keywords are the base bodies of
    /// the joint's child/parent frames).
    Body(BodyIndex),
}

/// One requested reaction.
#[derive(Debug, Clone, PartialEq)]
pub struct ReactionRequest {
    pub joint: usize,
    pub on_child: bool,
    pub express_in: ExpressIn,
    /// `<joint>_on_<body>_in_<frame>`.
    pub label: String,
}

impl ReactionRequest {
    /// Resolve OpenSim's `joint_names`, `apply_on_bodies` (`child`/`parent`)
    /// and `express_in_frame` (`ground`, `child`, `parent`, or a body name)
    /// entry. Lists shorter than `joint_names` repeat their first entry, as
    /// OpenSim does; an empty list means `child` / `ground`.
    pub fn resolve(model: &Model, joint: &str, on: &str, frame: &str) -> Result<Self, AnalyzeError> {
        let ji = model.joint_index(joint).ok_or_else(|| {
            AnalyzeError::Invalid(format!(
                "JointReaction: '{joint}' is not a joint of model '{}' (joints: {})",
                model.name(),
                model.joints().iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", ")
            ))
        })?;
        let j = &model.joints()[ji];
        let on_child = match on.to_ascii_lowercase().as_str() {
            "child" | "" => true,
            "parent" => false,
            other => {
                return Err(AnalyzeError::Invalid(format!("JointReaction: apply_on_bodies entry '{other}' for joint '{joint}' must be 'child' or 'parent'")));
            }
        };
        let ground = &model.bodies()[0].name;
        let express_in = match model.body_index(frame) {
            Some(BodyIndex::GROUND) => ExpressIn::Ground,
            Some(b) => ExpressIn::Body(b),
            None => match frame.to_ascii_lowercase().as_str() {
                "" | "ground" => ExpressIn::Ground,
                "child" => ExpressIn::Body(j.child),
                "parent" => ExpressIn::Body(j.parent),
                _ => {
                    return Err(AnalyzeError::Invalid(format!(
                        "JointReaction: express_in_frame '{frame}' for joint '{joint}' is not a body of model '{}' nor 'ground', 'child' or 'parent' (offset frames are not supported)",
                        model.name()
                    )));
                }
            },
        };
        let on_body = if on_child { j.child } else { j.parent };
        let frame_name = match express_in {
            ExpressIn::Ground => ground.clone(),
            ExpressIn::Body(b) => model.bodies()[b].name.clone(),
        };
        Ok(Self { joint: ji, on_child, express_in, label: format!("{joint}_on_{}_in_{frame_name}", model.bodies()[on_body].name) })
    }

    /// The nine column labels (`_fx … _mz`, `_px … _pz`).
    pub fn labels(&self) -> [String; 9] {
        ["fx", "fy", "fz", "mx", "my", "mz", "px", "py", "pz"].map(|s| format!("{}_{s}", self.label))
    }
}

/// Force (N), moment (N·m) and point (m) of a reaction, in its frame,
/// from `id` after a solve with the state's accelerations and all loads.
pub fn reaction(model: &Model, id: &InverseDynamics, req: &ReactionRequest) -> [f64; 9] {
    let mw: &MotionWorkspace = &id.kin.motion;
    let j = &model.joints()[req.joint];
    let (f, n_o) = id.subtree_wrench(j.child);
    let p_m = mw.o_m[req.joint];
    let m_m = n_o - p_m.cross(&f);
    let (force, moment, point) = if req.on_child {
        (f, m_m, p_m)
    } else {
        let p_f = mw.pos[j.parent] + mw.rot[j.parent] * j.x_parent_f.translation.vector;
        (-f, -m_m + (p_f - p_m).cross(&f), p_f)
    };
    let (r, o): (Matrix3<f64>, Vector3<f64>) = match req.express_in {
        ExpressIn::Ground => (Matrix3::identity(), Vector3::zeros()),
        ExpressIn::Body(b) => (mw.rot[b], mw.pos[b]),
    };
    let (fe, me, pe) = (r.transpose() * force, r.transpose() * moment, r.transpose() * (point - o));
    [fe.x, fe.y, fe.z, me.x, me.y, me.z, pe.x, pe.y, pe.z]
}
