//! Fibre and tendon state of a muscle with its elastic tendon, for the
//! muscle models that have one in Sinew (analyses such as OpenSim's
//! `MuscleAnalysis` and the forward-dynamics accelerations of its
//! `AnalyzeTool` need them; static optimisation does not).
//!
//! | OpenSim type | state from (a, l_M) | equilibrium |
//! |---|---|---|
//! | `Thelen2003Muscle` | [`super::thelen2003_compliant`] | OpenSim's `initMuscleState` |
//! | `Millard2012EquilibriumMuscle` (elastic tendon) | [`super::millard2012_compliant`] | OpenSim's static `estimateMuscleFiberState` |
//! | others | not yet: [`FiberStateError::Unsupported`] | |

use super::Muscle;
pub use super::thelen2003_compliant::{Equilibrium, FiberState};

/// Why a fibre state is not available.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FiberStateError {
    #[error(
        "muscle '{muscle}' ({type_name}): Sinew does not compute the elastic-tendon fibre state of this muscle type (supported: Thelen2003Muscle, Millard2012EquilibriumMuscle with an elastic tendon)"
    )]
    Unsupported { muscle: String, type_name: String },
}

impl Muscle {
    /// Fibre and tendon quantities at activation `activation`, fibre length
    /// `fiber_length_m`, path length `l_mt_m` and lengthening speed
    /// `v_mt_mps`, as OpenSim computes them from the muscle's states.
    /// `Ok(None)` where OpenSim's evaluation fails (Millard's damped
    /// fibre-velocity solve does not converge; OpenSim reports NaN).
    pub fn fiber_state(&self, activation: f64, fiber_length_m: f64, l_mt_m: f64, v_mt_mps: f64) -> Result<Option<FiberState>, FiberStateError> {
        match self {
            Muscle::Thelen2003(m) => Ok(Some(m.compliant_state(activation, fiber_length_m, l_mt_m, v_mt_mps))),
            Muscle::Millard2012(m) if !m.base.ignore_tendon_compliance => Ok(m.compliant_state(activation, fiber_length_m, l_mt_m, v_mt_mps)),
            #[allow(unreachable_patterns)]
            other => Err(self.unsupported(other)),
        }
    }

    /// The fibre length at which fibre and tendon balance (OpenSim's
    /// `computeInitialFiberEquilibrium`).
    pub fn equilibrium(&self, activation: f64, l_mt_m: f64, v_mt_mps: f64) -> Result<Equilibrium, FiberStateError> {
        match self {
            Muscle::Thelen2003(m) => Ok(m.equilibrium_fiber_length(activation, l_mt_m, v_mt_mps)),
            // OpenSim 4.6 takes Millard's equilibrium static (path speed 0).
            Muscle::Millard2012(m) if !m.base.ignore_tendon_compliance => Ok(m.equilibrium_fiber_length(activation, l_mt_m)),
            #[allow(unreachable_patterns)]
            other => Err(self.unsupported(other)),
        }
    }

    fn unsupported(&self, other: &Muscle) -> FiberStateError {
        FiberStateError::Unsupported { muscle: self.name().to_string(), type_name: other.kind().type_name().to_string() }
    }
}
