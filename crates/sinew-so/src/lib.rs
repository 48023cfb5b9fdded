//! Static optimisation (Anderson & Pandy 2001; OpenSim's `StaticOptimization`).
//!
//! Per frame, find actuator controls `x` (muscle activations, reserve and
//! residual controls) that
//!
//! ```text
//! minimise   Σᵢ |xᵢ|^p
//! subject to Σᵢ A_kᵢ xᵢ = τ_k        for every constrained coordinate k
//!            lᵢ ≤ xᵢ ≤ uᵢ
//! ```
//!
//! where `A_kᵢ` is the generalised force actuator `i` produces on
//! coordinate `k` per unit control (a muscle: `−r_k · F₀ f_L f_V cos α`;
//! a coordinate actuator: its optimal force) and `τ` the generalised forces
//! the measured motion needs (inverse dynamics with the external loads and
//! the model's passive forces). [`qp`] solves it with the interior-point
//! solver Clarabel (Goulart & Chen 2024): `p = 2` as a quadratic program,
//! other `p ≥ 1` through power cones `tᵢ ≥ |xᵢ|^p`. A frame whose demand
//! the bounds cannot meet is re-solved with penalised slack on the
//! equalities and reported coordinate by coordinate; it never aborts the
//! trial.

pub mod actuators;
pub mod qp;
pub mod setup;
pub mod tool;

pub use qp::{SoOptions, SoSolution, SoSolver, SoStatus};

/// Errors from setting up a problem (never from a single frame's data:
/// a frame that does not converge is recorded in its [`SoStatus`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SoError {
    #[error("bounds for actuator {index}: lower {lower} > upper {upper}")]
    Bounds { index: usize, lower: f64, upper: f64 },
    #[error("activation exponent must be ≥ 1, got {0}")]
    Exponent(f64),
    #[error("matrix is {rows}×{cols}, problem needs {expected_rows}×{expected_cols}")]
    Shape { rows: usize, cols: usize, expected_rows: usize, expected_cols: usize },
    #[error("{given} cost weights for {actuators} actuators; there must be one per actuator, all positive")]
    Weights { given: usize, actuators: usize },
    /// The convex solver refused the problem's data or settings.
    #[error("the QP solver could not be set up")]
    Solver(#[source] clarabel::solver::SolverError),
    #[error("reserve optimal force must be a positive number, got {0}")]
    ReserveForce(f64),
    /// An actuator names a body the model does not have.
    #[error("actuator '{actuator}': body '{body}' is not in the model")]
    UnknownBody { actuator: String, body: String },
    /// An actuator lacks the coordinate or body its type needs.
    #[error("{type_name} '{actuator}' names no {what}")]
    Incomplete { type_name: String, actuator: String, what: &'static str },
    /// A muscle's parameters are invalid.
    #[error("muscle '{muscle}'")]
    Muscle {
        muscle: String,
        #[source]
        source: sinew_muscle::hill::HillError,
    },
    #[error(transparent)]
    Path(#[from] sinew_muscle::path::PathError),
    /// Coordinates, passive forces or inverse dynamics of the problem.
    #[error(transparent)]
    Id(#[from] sinew_id::IdError),
    #[error(transparent)]
    Model(#[from] sinew_model::ModelError),
    #[error("worker threads could not be started")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// Forces Sinew's SO cannot model (refused unless allowed,
    /// [`tool::SoToolOptions::allow_unsupported`]).
    #[error("{} element(s) of model '{model}' Sinew cannot simulate faithfully in static optimisation: {}; allow unsupported elements (--allow-unsupported, or allow_unsupported = true in a study's model) to run without them", elements.len(), elements.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Unsupported { model: String, elements: Vec<sinew_model::Unsupported> },
}
