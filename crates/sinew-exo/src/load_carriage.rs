//! The three load cases of the study and their joint torques and powers.
//!
//! 1. **Unloaded**: inverse dynamics of the human with the measured ground
//!    reactions (scaled to the subject and transferred to the model, see
//!    [`crate::gait`]).
//! 2. **Human carries the load**: the load welded to the torso
//!    ([`sinew_id::payload::apply_payloads`]). The measured ground reactions
//!    were recorded without it, so — as [`sinew_id::payload`] explains — the
//!    leg torques could not change unless the ground reactions do: the
//!    documented loaded-GRF estimate adds the load's weight and inertial
//!    force `ΔF = m (a_p − g)` to the feet in proportion to their measured
//!    vertical force, at the measured centres of pressure. Kinematics are
//!    those of unloaded walking (no change of gait or posture under load).
//! 3. **Exoskeleton carries the load**: the load sits on the exoskeleton's
//!    back frame and goes to the ground through the exoskeleton's legs
//!    ([`crate::cosim`]); the human walks with the measured (unloaded)
//!    ground reactions plus the reactions of the cuffs (`−F` at each human
//!    cuff point) and of the back frame (on the pelvis), taken from the
//!    co-simulation at the same frames.
//!
//! Joint power is `P = τ q̇` (W); positive and negative work per cycle are
//! `∫ max(P, 0) dt` and `∫ min(P, 0) dt` (trapezoidal rule).

use nalgebra::Vector3;
use sinew_id::InverseDynamics;
use sinew_id::payload::{LoadedGrfEstimate, Payload, apply_payloads};
use sinew_id::preprocess::CoordinateTrajectory;
use sinew_model::Model;

use crate::cosim::Sample;
use crate::gait::GrfFrames;
use crate::{ExoError, Result};

/// A human model with its trajectory and ground reactions at the same frames.
#[derive(Debug, Clone)]
pub struct HumanSetup {
    pub label: String,
    pub model: Model,
    pub traj: CoordinateTrajectory,
    pub grf: GrfFrames,
}

/// The load cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    Unloaded,
    HumanCarries,
    ExoCarries,
}

impl Case {
    pub fn label(&self) -> &'static str {
        match self {
            Case::Unloaded => "unloaded",
            Case::HumanCarries => "load on human",
            Case::ExoCarries => "load on exoskeleton",
        }
    }
    pub fn key(&self) -> &'static str {
        match self {
            Case::Unloaded => "unloaded",
            Case::HumanCarries => "human_carries",
            Case::ExoCarries => "exo_carries",
        }
    }
}

/// Generalised forces of every coordinate at every frame (`[frame][coordinate]`).
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub case: Case,
    pub times_s: Vec<f64>,
    pub tau: Vec<Vec<f64>>,
    pub qd: Vec<Vec<f64>>,
    pub model: Model,
}

impl CaseResult {
    /// Column of coordinate `name` (N·m) over the frames.
    pub fn torque(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.model.coordinate_index(name)?;
        Some(self.tau.iter().map(|r| r[c]).collect())
    }

    /// Power `τ q̇` of coordinate `name` (W).
    pub fn power(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.model.coordinate_index(name)?;
        Some(self.tau.iter().zip(&self.qd).map(|(t, v)| t[c] * v[c]).collect())
    }
}

/// Inverse dynamics over all frames; `extra(frame, id)` adds loads after
/// the ground reactions.
pub fn inverse_dynamics(
    model: &Model,
    traj: &CoordinateTrajectory,
    grf: &GrfFrames,
    mut extra: impl FnMut(usize, &mut InverseDynamics) -> Result<()>,
) -> Result<Vec<Vec<f64>>> {
    if grf.times_s.len() != traj.times_s.len() {
        return Err(ExoError::FrameMismatch { motion: "coordinates", grf_frames: grf.times_s.len(), motion_frames: traj.times_s.len() });
    }
    let mut id = InverseDynamics::new(model);
    let mut tau = vec![0.0; model.nq()];
    let mut out = Vec::with_capacity(traj.times_s.len());
    for f in 0..traj.times_s.len() {
        id.set_state(model, &traj.q[f], &traj.qd[f], &traj.qdd[f])?;
        id.clear_loads();
        grf.apply(model, f, &mut id)?;
        extra(f, &mut id)?;
        id.solve(model, &mut tau);
        out.push(tau.clone());
    }
    Ok(out)
}

/// Case 1.
pub fn unloaded(h: &HumanSetup) -> Result<CaseResult> {
    let tau = inverse_dynamics(&h.model, &h.traj, &h.grf, |_, _| Ok(()))?;
    Ok(CaseResult { case: Case::Unloaded, times_s: h.traj.times_s.clone(), tau, qd: h.traj.qd.clone(), model: h.model.clone() })
}

/// Case 2 (module docs).
pub fn human_carries(h: &HumanSetup, load: &Payload) -> Result<CaseResult> {
    let model = apply_payloads(&h.model, std::slice::from_ref(load))?;
    let est = LoadedGrfEstimate::new(&h.model, std::slice::from_ref(load))?;
    let grf = &h.grf;
    let bodies: Vec<sinew_model::BodyIndex> = grf
        .bodies
        .iter()
        .map(|b| model.body_index(b).ok_or_else(|| ExoError::UnknownBody { model: model.name().to_string(), body: b.clone() }))
        .collect::<Result<_>>()?;
    let tau = inverse_dynamics(&model, &h.traj, grf, |f, id| {
        let extra = est.extra_force(&id.kin.motion, &id.gravity);
        let up = -id.gravity.normalize();
        let s = &grf.samples[f];
        let total: f64 = s.iter().map(|x| x.force.dot(&up).max(0.0)).sum();
        if total > 0.0 {
            for (k, x) in s.iter().enumerate() {
                let share = x.force.dot(&up).max(0.0) / total;
                if share > 0.0 {
                    id.add_force_at_point(bodies[k], &x.point, &(extra * share));
                }
            }
        }
        Ok(())
    })?;
    Ok(CaseResult { case: Case::HumanCarries, times_s: h.traj.times_s.clone(), tau, qd: h.traj.qd.clone(), model })
}

/// Case 3: `samples` are the co-simulation diagnostics at the frames of
/// `h.traj` (same times; frames without a sample get no interaction load).
pub fn exo_carries(h: &HumanSetup, samples: &[Sample], cuff_bodies: &[sinew_model::BodyIndex], pelvis: sinew_model::BodyIndex) -> Result<CaseResult> {
    let find = |t: f64| samples.iter().position(|s| (s.t_s - t).abs() < 1e-9);
    let times = h.traj.times_s.clone();
    let tau = inverse_dynamics(&h.model, &h.traj, &h.grf, |f, id| {
        if let Some(k) = find(times[f]) {
            let s = &samples[k];
            for (i, force) in s.cuff_force_n.iter().enumerate() {
                id.add_force_at_point(cuff_bodies[i], &s.cuff_human_point_m[i], &(-force));
            }
            let fb = Vector3::new(s.back_force_n[0], s.back_force_n[1], 0.0);
            id.add_force_at_point(pelvis, &s.pelvis_origin_m, &(-fb));
            id.add_torque(pelvis, &Vector3::new(0.0, 0.0, -s.back_moment_nm));
        }
        Ok(())
    })?;
    Ok(CaseResult { case: Case::ExoCarries, times_s: times, tau, qd: h.traj.qd.clone(), model: h.model.clone() })
}

/// Peaks of one curve over a window.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Peaks {
    pub max: f64,
    pub min: f64,
    pub abs: f64,
}

impl Peaks {
    pub fn of(times: &[f64], v: &[f64], t0: f64, t1: f64) -> Peaks {
        let w: Vec<f64> = times.iter().zip(v).filter(|(t, _)| **t >= t0 - 1e-9 && **t <= t1 + 1e-9).map(|(_, x)| *x).collect();
        if w.is_empty() {
            return Peaks { max: f64::NAN, min: f64::NAN, abs: f64::NAN };
        }
        let max = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = w.iter().copied().fold(f64::INFINITY, f64::min);
        Peaks { max, min, abs: max.abs().max(min.abs()) }
    }
}

/// Positive and negative work (J) of a power curve over `[t0, t1]`
/// (trapezoids on the samples inside the window).
pub fn work(times: &[f64], p: &[f64], t0: f64, t1: f64) -> (f64, f64) {
    let (mut pos, mut neg) = (0.0, 0.0);
    for i in 1..times.len() {
        if times[i - 1] < t0 - 1e-9 || times[i] > t1 + 1e-9 {
            continue;
        }
        let dt = times[i] - times[i - 1];
        pos += 0.5 * dt * (p[i - 1].max(0.0) + p[i].max(0.0));
        neg += 0.5 * dt * (p[i - 1].min(0.0) + p[i].min(0.0));
    }
    (pos, neg)
}

/// Per-joint numbers of one case over the gait cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct JointStats {
    pub coordinate: String,
    pub torque: Peaks,
    pub power: Peaks,
    pub work_pos_j: f64,
    pub work_neg_j: f64,
}

pub fn joint_stats(r: &CaseResult, coordinate: &str, t0: f64, t1: f64) -> Result<JointStats> {
    let unknown = || ExoError::UnknownCoordinate { model: r.model.name().to_string(), coordinate: coordinate.to_string() };
    let tau = r.torque(coordinate).ok_or_else(unknown)?;
    let p = r.power(coordinate).ok_or_else(unknown)?;
    let (wp, wn) = work(&r.times_s, &p, t0, t1);
    Ok(JointStats {
        coordinate: coordinate.into(),
        torque: Peaks::of(&r.times_s, &tau, t0, t1),
        power: Peaks::of(&r.times_s, &p, t0, t1),
        work_pos_j: wp,
        work_neg_j: wn,
    })
}

/// How much a joint's demand grows under load (case 2 vs case 1):
/// changes of the torque extremes in both directions and of the work.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadEffect {
    pub coordinate: String,
    pub d_torque_max: f64,
    pub d_torque_min: f64,
    pub d_work_pos_j: f64,
    pub d_work_neg_j: f64,
    /// `(|Δτ_max| + |Δτ_min|) / (|τ_max| + |τ_min|)` of the unloaded case.
    pub torque_change_rel: f64,
    /// `(|ΔW⁺| + |ΔW⁻|) / (|W⁺| + |W⁻|)` of the unloaded case.
    pub work_change_rel: f64,
}

pub fn load_effect(unloaded: &JointStats, loaded: &JointStats) -> LoadEffect {
    let dmax = loaded.torque.max - unloaded.torque.max;
    let dmin = loaded.torque.min - unloaded.torque.min;
    let dwp = loaded.work_pos_j - unloaded.work_pos_j;
    let dwn = loaded.work_neg_j - unloaded.work_neg_j;
    LoadEffect {
        coordinate: unloaded.coordinate.clone(),
        d_torque_max: dmax,
        d_torque_min: dmin,
        d_work_pos_j: dwp,
        d_work_neg_j: dwn,
        torque_change_rel: (dmax.abs() + dmin.abs()) / (unloaded.torque.max.abs() + unloaded.torque.min.abs()),
        work_change_rel: (dwp.abs() + dwn.abs()) / (unloaded.work_pos_j.abs() + unloaded.work_neg_j.abs()),
    }
}
