//! Passive forces along a path ([`sinew_muscle::path`]), applied to the
//! bodies as OpenSim's `GeometryPath::produceForces` does
//! ([`sinew_muscle::path::MusclePath::equivalent_forces`]).
//!
//! * `Ligament`: `T = F_pcsa · f(L/L₀)` for `L > L₀`, else 0 (`pcsa_force`,
//!   `resting_length`, the `force_length_curve` function of the
//!   normalised length).
//! * `PathSpring`: `T = k (L − L₀)₊ (1 + c L̇)` (`stiffness`,
//!   `resting_length`, `dissipation`; `L̇` OpenSim's lengthening speed).
//!
//! Reference: OpenSim 4.6 `Ligament::getTension`, `PathSpring::getTension`.

use sinew_model::{ForceElement, Function, Model};
use sinew_muscle::path::{MomentArmConvention, MusclePath, PathWorkspace};

use super::ElementState;
use crate::IdError;

#[derive(Debug, Clone)]
pub enum PathLaw {
    Ligament { resting_length_m: f64, pcsa_force_n: f64, force_length_curve: Function },
    PathSpring { resting_length_m: f64, stiffness_n_per_m: f64, dissipation_s_per_m: f64 },
}

#[derive(Debug, Clone)]
pub struct PathForce {
    pub path: MusclePath,
    pub law: PathLaw,
}

impl PathForce {
    pub fn from_force_element(model: &Model, f: &ForceElement) -> Result<Self, IdError> {
        let path = MusclePath::new(model, f).map_err(|source| IdError::Path { type_name: f.type_name.clone(), force: f.name.clone(), source })?;
        let s = |k: &str, d: f64| f.scalars.get(k).copied().unwrap_or(d);
        let law = if f.type_name == "Ligament" {
            let curve = f.functions.get("force_length_curve").cloned().ok_or_else(|| IdError::ForceFunction {
                type_name: f.type_name.clone(),
                force: f.name.clone(),
                function: "force_length_curve",
            })?;
            PathLaw::Ligament { resting_length_m: s("resting_length", 0.0), pcsa_force_n: s("pcsa_force", 0.0), force_length_curve: curve }
        } else {
            PathLaw::PathSpring {
                resting_length_m: s("resting_length", 0.0),
                stiffness_n_per_m: s("stiffness", 0.0),
                dissipation_s_per_m: s("dissipation", 0.0),
            }
        };
        Ok(Self { path, law })
    }

    pub fn name(&self) -> &str {
        self.path.name()
    }

    /// `ForceReporter` label: the name (`Ligament`) or `<name>_tension`
    /// (`PathSpring`).
    pub fn record_label(&self) -> String {
        match self.law {
            PathLaw::Ligament { .. } => self.name().to_string(),
            PathLaw::PathSpring { .. } => format!("{}_tension", self.name()),
        }
    }

    /// Updates the path in `pw` to the pose of `s` and returns the tension,
    /// N. `scratch` has length nq.
    pub fn tension(&self, model: &Model, s: &ElementState, pw: &mut PathWorkspace, scratch: &mut [f64]) -> f64 {
        let l = self.path.update(s.kin, pw);
        match &self.law {
            PathLaw::Ligament { resting_length_m, pcsa_force_n, force_length_curve } => {
                if l <= *resting_length_m {
                    0.0
                } else {
                    force_length_curve.value(l / resting_length_m) * pcsa_force_n
                }
            }
            PathLaw::PathSpring { resting_length_m, stiffness_n_per_m, dissipation_s_per_m } => {
                let stretch = if l > *resting_length_m { l - resting_length_m } else { 0.0 };
                let speed = self.path.lengthening_speed(model, s.kin, pw, s.qd, MomentArmConvention::OpenSim, scratch);
                stiffness_n_per_m * stretch * (1.0 + dissipation_s_per_m * speed)
            }
        }
    }
}
