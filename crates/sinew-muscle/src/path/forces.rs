//! The forces a path under tension applies to the bodies it spans
//! (OpenSim 4.6 `GeometryPath::produceForces`).
//!
//! Walking the current path (active points and wrap tangent points), each
//! segment between points on different bodies pulls both ends towards each
//! other with the tension `T` along its unit direction `û` (from the first
//! point to the next):
//!
//! ```text
//! F_j = T (û_j − û_{j−1})      on the body of point j (only the terms of
//!                              segments that cross bodies)
//! ```
//!
//! applied at the point. A `MovingPathPoint` at the start or end of such a
//! segment also does work by moving on its own body; OpenSim adds the
//! generalised force `(R_GB ∂p/∂q) · F_segment` to the coordinate of the
//! point's **x** component (all three components' slopes go to that one
//! coordinate, which is right when they share a coordinate, as in every
//! shared model). Segments between two points on one body apply nothing.
//!
//! The directions use the positions OpenSim's `getLocationInGround` cache
//! holds (the stale tangent points of multi-wrap paths, see
//! [`super::MusclePath::set_opensim_stale_tangent_points`]), as its moment
//! arms do; the forces act at the points' current positions.

use nalgebra::Vector3;
use sinew_model::{BodyIndex, Model, Workspace};

use super::points::{DerivativeRule, Kind};
use super::{Entry, MusclePath, PathWorkspace};

impl MusclePath {
    /// Forces of the last updated path at tension `tension_n` (N): calls
    /// `point_force(body, point in ground m, force in ground N)` once per
    /// loaded path point and adds the moving points' generalised forces
    /// into `mobility` (length `model.nq()`, N·m or N).
    pub fn equivalent_forces(
        &self,
        model: &Model,
        kin: &Workspace,
        pw: &PathWorkspace,
        tension_n: f64,
        mut point_force: impl FnMut(BodyIndex, Vector3<f64>, Vector3<f64>),
        mobility: &mut [f64],
    ) {
        let _ = model;
        let n = pw.last.path.len();
        let mut previous: Option<(BodyIndex, Vector3<f64>)> = None;
        for i in 0..n {
            let cur = pw.last.path[i];
            let body = self.entry_body(cur);
            let mut force = Vector3::zeros();
            if let Some((pb, pd)) = previous
                && pb != body
            {
                force -= pd * tension_n;
            }
            let next = (i + 1 < n).then(|| pw.last.path[i + 1]);
            match next {
                Some(nx) if self.entry_body(nx) != body => {
                    let d = self.seen_ground_ro(pw, nx) - self.seen_ground_ro(pw, cur);
                    let dist = d.norm();
                    let dir = if dist < SIGNIFICANT_REAL { Vector3::repeat(f64::NAN) } else { d / dist };
                    let seg = dir * tension_n;
                    force += seg;
                    self.moving_point_work(kin, cur, &seg, mobility);
                    self.moving_point_work(kin, nx, &(-seg), mobility);
                    previous = Some((body, dir));
                }
                _ => previous = None,
            }
            if force != Vector3::zeros() {
                point_force(body, self.entry_ground(pw, cur), force);
            }
        }
    }

    /// `(R_GB ∂p/∂q) · f` into the x coordinate of a moving point.
    fn moving_point_work(&self, kin: &Workspace, e: Entry, f: &Vector3<f64>, mobility: &mut [f64]) {
        let Entry::Point(i) = e else { return };
        let p = &self.points[i];
        let Kind::Moving { components } = &p.kind else {
            return;
        };
        let Some((x_coord, ..)) = &components[0] else {
            return;
        };
        let rot = kin.x_gb[p.body].rotation;
        let mut dpdq = Vector3::zeros();
        p.for_each_local_derivative(&kin.q, DerivativeRule::OpenSim, |_, d| dpdq += d);
        mobility[*x_coord] += (rot * dpdq).dot(f);
    }
}

/// `SimTK::SignificantReal`.
const SIGNIFICANT_REAL: f64 = 1.8189894035458617e-14;

#[cfg(test)]
mod tests {
    use super::super::moment_arm::{MomentArmConvention, add_point_force};
    use super::*;

    /// The generalised forces of a path's point forces plus its moving
    /// points' terms are `T·r` with OpenSim's moment arms `r` (the moment arm
    /// is the generalised force of a unit tension), on every muscle of
    /// gait10dof18musc (moving and conditional points) and arm26 (wrapping),
    /// at a bent pose.
    #[test]
    fn generalised_forces_of_the_point_forces_are_tension_times_moment_arm() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/models");
        for file in ["gait10dof18musc/gait10dof18musc.osim", "arm26/arm26.osim"] {
            let model = sinew_io::osim::load(&root.join(file)).unwrap();
            let mut q = model.default_q();
            for (k, c) in model.coordinates().iter().enumerate() {
                q[k] = 0.3 * c.range[0] + 0.7 * c.range[1];
            }
            let mut kin = Workspace::new(&model);
            kin.forward_kinematics(&model, &q).unwrap();
            let mut pw = PathWorkspace::new();
            let nq = model.nq();
            let (mut r, mut tau) = (vec![0.0; nq], vec![0.0; nq]);
            for path in MusclePath::all(&model).unwrap() {
                path.update(&kin, &mut pw);
                path.moment_arms(&model, &kin, &pw, MomentArmConvention::OpenSim, &mut r);
                tau.iter_mut().for_each(|v| *v = 0.0);
                let mut forces = Vec::new();
                path.equivalent_forces(&model, &kin, &pw, 250.0, |b, p, f| forces.push((b, p, f)), &mut tau);
                for (b, p, f) in forces {
                    add_point_force(&model, &kin, b, &p, &f, &mut tau);
                }
                for k in 0..nq {
                    assert!((tau[k] - 250.0 * r[k]).abs() < 1e-10, "{file} {}: {} vs {}", path.name(), tau[k], 250.0 * r[k]);
                }
            }
        }
    }
}
