//! Muscle analysis (OpenSim 4.6 `MuscleAnalysis`): per muscle, its path and
//! fibre quantities at the state, and its moment arms and moments about
//! chosen coordinates.
//!
//! | output | quantity | unit |
//! |---|---|---|
//! | `Length` | path length `L_MT` | m |
//! | `TendonLength`, `FiberLength`, `NormalizedFiberLength` | `l_T`, `l_M`, `l_M/l_opt` | m, m, – |
//! | `PennationAngle` | `α` (radians even with `in_degrees`, as OpenSim writes it) | rad |
//! | `FiberVelocity`, `NormFiberVelocity`, `PennationAngularVelocity` | `v_M`, `v_M/(v_max l_opt)`, `α̇` | m/s, 1/s, rad/s |
//! | `TendonForce` | the muscle's actuation `F_T` | N |
//! | `FiberForce`, `ActiveFiberForce`, `PassiveFiberForce` | `F_M`, `a f_L f_V F₀`, `f_PE F₀` | N |
//! | `ActiveFiberForceAlongTendon`, `PassiveFiberForceAlongTendon` | the last two × `cos α` | N |
//! | `FiberActivePower`, `FiberPassivePower`, `TendonPower`, `MuscleActuatorPower` | see [`sinew_muscle::hill::thelen2003_compliant`] | W |
//! | `MomentArm_<q>` | OpenSim's `computeMomentArm` ([`sinew_muscle::path::moment_arm`]) | m |
//! | `Moment_<q>` | `r F_T` | N·m |
//!
//! The fibre state is the muscle's own (activation, fibre length at
//! equilibrium or its default), never a `forces_file` override.

use sinew_model::{Model, Workspace};
use sinew_muscle::path::{MomentArmConvention, to_opensim_coupled_moment_arms, to_opensim_speed_basis};

use crate::AnalyzeError;
use crate::model_forces::{ActuatorKind, ForcesWorkspace, ModelForces};
use sinew_model::CoordIndex;

/// Quantities recorded per muscle, in OpenSim's storage order (after the
/// moment arms and moments).
pub const QUANTITIES: [&str; 18] = [
    "PennationAngle",
    "Length",
    "FiberLength",
    "NormalizedFiberLength",
    "TendonLength",
    "FiberVelocity",
    "NormFiberVelocity",
    "PennationAngularVelocity",
    "TendonForce",
    "FiberForce",
    "ActiveFiberForce",
    "PassiveFiberForce",
    "ActiveFiberForceAlongTendon",
    "PassiveFiberForceAlongTendon",
    "FiberActivePower",
    "FiberPassivePower",
    "TendonPower",
    "MuscleActuatorPower",
];

#[derive(Debug, Clone, PartialEq)]
pub struct MuscleAnalysisSpec {
    /// Indices into [`ModelForces::actuators`].
    pub muscles: Vec<usize>,
    /// Coordinates for moment arms and moments (empty unless `compute_moments`).
    pub coordinates: Vec<CoordIndex>,
}

impl MuscleAnalysisSpec {
    /// OpenSim's `muscle_list` (`all` or names; names that are not muscles
    /// are left out, as OpenSim does) and `moment_arm_coordinate_list`
    /// (`all` or names; unknown ones are an error here, OpenSim drops them
    /// with a warning).
    pub fn resolve(model: &Model, forces: &ModelForces, muscles: &[String], coordinates: &[String], compute_moments: bool) -> Result<Self, AnalyzeError> {
        let all: Vec<usize> = forces.muscles().collect();
        let list = if muscles.len() == 1 && muscles[0] == "all" {
            all
        } else {
            let mut v = Vec::new();
            for n in muscles {
                match all.iter().find(|&&i| forces.actuators[i].name == *n) {
                    Some(&i) => v.push(i),
                    None => {
                        return Err(AnalyzeError::Invalid(format!("MuscleAnalysis: '{n}' is not a muscle of model '{}'", model.name())));
                    }
                }
            }
            v
        };
        let mut coords = Vec::new();
        if compute_moments {
            if coordinates.first().is_some_and(|c| c.eq_ignore_ascii_case("all")) {
                coords = (0..model.nq()).map(CoordIndex).collect();
            } else {
                for n in coordinates {
                    coords.push(
                        model
                            .coordinate_index(n)
                            .ok_or_else(|| AnalyzeError::Invalid(format!("MuscleAnalysis: coordinate '{n}' is not part of model '{}'", model.name())))?,
                    );
                }
            }
        }
        Ok(Self { muscles: list, coordinates: coords })
    }

    /// Output names in OpenSim's order: `MomentArm_<q>`…, `Moment_<q>`…,
    /// then [`QUANTITIES`].
    pub fn outputs(&self, model: &Model) -> Vec<String> {
        let mut v: Vec<String> = self.coordinates.iter().map(|&c| format!("MomentArm_{}", model.coordinates()[c].name)).collect();
        v.extend(self.coordinates.iter().map(|&c| format!("Moment_{}", model.coordinates()[c].name)));
        v.extend(QUANTITIES.iter().map(|s| s.to_string()));
        v
    }

    /// One row per output (in [`MuscleAnalysisSpec::outputs`] order), one
    /// value per muscle, from the paths and fibre states in `fw` (set from
    /// the muscles' own states) at the pose in `kin`. `r` has length nq.
    pub fn record(&self, model: &Model, forces: &ModelForces, fw: &ForcesWorkspace, kin: &Workspace, r: &mut [f64]) -> Vec<Vec<f64>> {
        let nc = self.coordinates.len();
        let mut rows = vec![Vec::with_capacity(self.muscles.len()); 2 * nc + QUANTITIES.len()];
        for &i in &self.muscles {
            let ActuatorKind::Muscle { path, .. } = &forces.actuators[i].kind else {
                continue;
            };
            let force = fw.actuation[i];
            if nc > 0 {
                path.moment_arms(model, kin, &fw.paths[i], MomentArmConvention::OpenSim, r);
                to_opensim_coupled_moment_arms(model, &kin.q, r);
                to_opensim_speed_basis(model, kin, r);
                for (k, &c) in self.coordinates.iter().enumerate() {
                    rows[k].push(r[c]);
                    rows[nc + k].push(r[c] * force);
                }
            }
            let s = fw.fibers[i].unwrap_or_default();
            let nan = fw.fibers[i].is_none();
            let vals = [
                s.pennation_angle_rad,
                fw.lengths_m[i],
                s.fiber_length_m,
                s.norm_fiber_length,
                s.tendon_length_m,
                s.fiber_velocity_mps,
                s.norm_fiber_velocity,
                s.pennation_angular_velocity_rad_per_s,
                force,
                s.fiber_force_n,
                s.active_fiber_force_n,
                s.passive_fiber_force_n,
                s.active_fiber_force_along_tendon_n(),
                s.passive_fiber_force_along_tendon_n(),
                s.fiber_active_power_w,
                s.fiber_passive_power_w,
                s.tendon_power_w,
                s.muscle_power_w,
            ];
            for (k, v) in vals.iter().enumerate() {
                // Without a fibre state only the length and force are known.
                let keep = !nan || k == 1 || k == 8;
                rows[2 * nc + k].push(if keep { *v } else { f64::NAN });
            }
        }
        rows
    }

    pub fn labels(&self, forces: &ModelForces) -> Vec<String> {
        self.muscles.iter().map(|&i| forces.actuators[i].name.clone()).collect()
    }
}
