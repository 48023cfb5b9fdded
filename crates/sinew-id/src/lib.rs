//! Inverse dynamics for Sinew models, matching OpenSim 4.6's
//! `InverseDynamicsTool`.
//!
//! * [`rnea`]: recursive Newton–Euler over the general joint model
//!   (`τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − J(q)ᵀ f_ext`, for every coordinate).
//! * [`crba`]: the composite-rigid-body mass matrix `M(q)` and bias forces.
//! * [`spline`], [`filter`], [`preprocess`]: OpenSim's preparation of the
//!   coordinates (padding, third-order Butterworth low-pass run forward and backward,
//!   resampling, interpolating natural quintic splines for `q̇`, `q̈`).
//! * [`external_loads`]: OpenSim `ExternalLoads` evaluated in time.
//! * [`payload`]: rigid loads welded to bodies, and the loaded-GRF estimate.
//! * [`forces`]: which model forces OpenSim's `forces_to_exclude` leaves on.
//! * [`force_elements`]: the passive force elements (springs, bushings,
//!   ligaments, …) applied as OpenSim applies them.
//! * [`tool`]: the whole InverseDynamicsTool run on a trial.
//! * [`study`]: loaded-vs-unloaded curves, gait-cycle normalisation, peaks.

pub mod body_forces;
pub mod comparison;
pub mod crba;
pub mod external_loads;
pub mod filter;
pub mod force_elements;
pub mod forces;
pub mod forward_dynamics;
pub mod integrators;
pub mod passive;
pub mod payload;
pub mod preprocess;
pub mod rnea;
pub mod spline;
pub mod tool;

pub use rnea::InverseDynamics;

/// Errors of the inverse dynamics crate. Lower crates' errors are kept as
/// sources (`Model`, `Path`, `Expression`, `CoordinateSplines`), so a caller can match on them.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdError {
    #[error(transparent)]
    Model(#[from] sinew_model::ModelError),
    #[error("worker threads could not be started")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
    /// A payload names a body the model lacks.
    #[error("payload: body '{body}' is not in model '{model}'")]
    PayloadBodyNotInModel { body: String, model: String },
    /// An external force is applied to a body the model lacks.
    #[error("external loads: {file} line {line}: ExternalForce '{force}': applied_to_body: body '{body}' is not in model '{model}'")]
    ExternalForceBody { file: String, line: usize, force: String, body: String, model: String },
    /// A path force's geometry (points, wrapping) cannot be built.
    #[error("forces: {type_name} '{force}': {source}")]
    Path {
        type_name: String,
        force: String,
        #[source]
        source: sinew_muscle::path::PathError,
    },
    /// An expression-based force's expression does not parse.
    #[error("forces: {element}: {source}")]
    Expression {
        element: String,
        #[source]
        source: sinew_model::expression::ExpressionError,
    },
    /// The joint-space mass matrix is not positive definite.
    #[error("model '{model}': the mass matrix of coordinates [{}] is not positive definite (massless chain or locked mechanism?)", .coordinates.join(", "))]
    SingularMassMatrix { model: String, coordinates: Vec<String> },
    /// A time integration exceeded its step budget.
    #[error("integration failed at t = {t_s} s: more than {max_steps} steps")]
    IntegrationSteps { t_s: f64, max_steps: usize },
    /// A time integration's step size fell below its minimum (stiff or
    /// unstable system).
    #[error("integration failed at t = {t_s} s: step size {step_s:e} s below the minimum {min_step_s:e} s (stiff or unstable system)")]
    IntegrationStepSize { t_s: f64, step_s: f64, min_step_s: f64 },
    /// A time integration reached a non-finite state (`component`: the
    /// first non-finite entry of the state, when known).
    #[error("integration failed at t = {t_s} s: {}", match component { Some(i) => format!("state component {i} is not finite"), None => "state became non-finite".to_string() })]
    IntegrationNonFinite { t_s: f64, component: Option<usize> },
    /// An integrator's step is not a positive number.
    #[error("{method} step must be positive, got {step_s}")]
    StepSize { method: &'static str, step_s: f64 },
    /// An adaptive integrator's tolerances are not positive.
    #[error("tolerances must be positive (rtol {rtol}, atol {atol})")]
    Tolerances { rtol: f64, atol: f64 },
    /// An initial state of the wrong length.
    #[error("initial state has {got} entries, system has {expected}")]
    StateLength { expected: usize, got: usize },
    /// A coordinate index beyond the model's coordinates.
    #[error("prescribed coordinate index {index} is out of range (model '{model}' has {n_coordinates} coordinates)")]
    CoordinateIndex { index: usize, model: String, n_coordinates: usize },
    /// A filter's sample interval is not a positive number.
    #[error("filter: sample interval must be positive, got {dt_s} s")]
    SampleInterval { dt_s: f64 },
    /// A low-pass cut-off is negative or not a number.
    #[error("filter: low-pass cut-off must be a non-negative number, got {cutoff_hz} Hz")]
    Cutoff { cutoff_hz: f64 },
    /// Too few samples for the filter.
    #[error("filter: too few samples to filter ({samples}; at least {min})")]
    TooFewSamples { samples: usize, min: usize },
    /// A table to be filtered has repeated or decreasing times.
    #[error("filter: table '{table}' has repeated or decreasing times (smallest step {min_step_s} s); cannot filter")]
    FilterTimes { table: String, min_step_s: f64 },
    /// A coordinates table without rows.
    #[error("coordinates: table '{table}' has no rows")]
    EmptyCoordinates { table: String },
    /// A time range that is not `[start, end]` with `start ≤ end`.
    #[error("coordinates: invalid time range [{start_s}, {end_s}]")]
    TimeRange { start_s: f64, end_s: f64 },
    /// A time range outside the coordinates' times.
    #[error("coordinates: time range [{start_s}, {end_s}] s does not overlap the data [{first_s}, {last_s}] s")]
    NoOverlap { start_s: f64, end_s: f64, first_s: f64, last_s: f64 },
    /// No column of a coordinates table names a model coordinate.
    #[error("coordinates: table '{table}' has no column named after a coordinate of model '{model}' (first model coordinate: '{first_coordinate}')")]
    NoCoordinateColumns { table: String, model: String, first_coordinate: String },
    /// A coordinate value that is not a finite number (`row` counts from 1).
    #[error("coordinates: table '{table}', column '{column}' (coordinate '{coordinate}'), row {row} (t = {t_s} s): value is not a finite number")]
    NonFiniteCoordinate { table: String, column: String, coordinate: String, row: usize, t_s: f64 },
    /// The coordinates' splines cannot be fitted.
    #[error("coordinates: table '{table}': {source}")]
    CoordinateSplines {
        table: String,
        #[source]
        source: sinew_model::ModelError,
    },
    /// An external loads data file without rows.
    #[error("external loads: data file '{data_file}' has no rows")]
    EmptyLoads { data_file: String },
    /// An external force's identifier does not pick exactly the x, y, z
    /// columns of the data file.
    #[error("external loads: {file} line {line}: ExternalForce '{force}': {quantity} identifier '{identifier}' matches {} columns of data file '{data_file}' ({}); exactly 3 (x, y, z) are needed", matched.len(), matched.join(", "))]
    LoadColumns { file: String, line: usize, force: String, quantity: &'static str, identifier: String, data_file: String, matched: Vec<String> },
    /// A load value that is not a finite number (`row` counts from 1).
    #[error("external loads: data file '{data_file}', column '{column}', row {row} (t = {t_s} s): value is not a finite number")]
    NonFiniteLoad { data_file: String, column: String, row: usize, t_s: f64 },
    /// An external loads data file whose times do not increase.
    #[error("external loads: data file '{data_file}': times must be strictly increasing")]
    LoadTimes { data_file: String },
    /// A payload specification without the expected fields.
    #[error("payload: '{spec}': {found} ':'-separated field(s), expected 3 or 4 (BODY:MASS_KG:X,Y,Z[:IXX,IYY,IZZ])")]
    PayloadFields { spec: String, found: usize },
    /// A payload specification with an empty body name.
    #[error("payload: '{spec}': no body name (expected BODY:MASS_KG:X,Y,Z[:IXX,IYY,IZZ])")]
    PayloadBody { spec: String },
    /// A payload specification's field that does not read as numbers.
    #[error("payload: '{spec}': {field} '{text}' is not {expected} (expected BODY:MASS_KG:X,Y,Z[:IXX,IYY,IZZ])")]
    PayloadNumber { spec: String, field: &'static str, text: String, expected: &'static str },
    /// A payload's mass is not positive.
    #[error("payload on '{body}': mass must be positive, got {mass_kg} kg")]
    PayloadMass { body: String, mass_kg: f64 },
    /// A payload's principal inertias are negative or not finite.
    #[error("payload on '{body}': principal inertias must be finite and ≥ 0, got {inertia_kgm2:?} kg·m²")]
    PayloadInertia { body: String, inertia_kgm2: [f64; 3] },
    /// A payload's principal inertias violate the triangle inequality.
    #[error("payload on '{body}': principal inertias {inertia_kgm2:?} kg·m² violate the triangle inequality (no rigid body has them)")]
    PayloadTriangle { body: String, inertia_kgm2: [f64; 3] },
    /// A payload welded to ground.
    #[error("payload on '{body}': the body is ground, where a payload has no effect; name a moving body")]
    PayloadOnGround { body: String },
    /// A force element without the two bodies or frames it connects.
    #[error("forces: {type_name} '{force}' needs two {what} ({elements}), found {found}")]
    ForceEnds { type_name: String, force: String, what: &'static str, elements: &'static str, found: usize },
    /// A force element without a function it needs.
    #[error("forces: {type_name} '{force}' has no <{function}> function")]
    ForceFunction { type_name: String, force: String, function: &'static str },
    /// A coordinate force element that names no coordinate.
    #[error("forces: {type_name} '{force}' names no coordinate")]
    ForceCoordinate { type_name: String, force: String },
    /// A force element of a type that is not a passive element Sinew
    /// computes ([`force_elements::PASSIVE_TYPES`]).
    #[error("forces: force '{force}' is a {type_name}, which Sinew cannot compute (supported passive elements: {})", force_elements::PASSIVE_TYPES.join(", "))]
    NotPassive { force: String, type_name: String },
    /// `joints_to_report_body_forces` names a joint the model lacks.
    #[error("joints_to_report_body_forces: no joint '{joint}' in model '{model}' (joints: {})", joints.join(", "))]
    UnknownJoint { joint: String, model: String, joints: Vec<String> },
    /// A comparison without conditions.
    #[error("no conditions to compare")]
    NoConditions,
    /// A compared condition lacks a result column.
    #[error("condition '{condition}' has no column '{column}' (columns: {})", columns.join(", "))]
    ConditionColumn { condition: String, column: String, columns: Vec<String> },
    /// A condition lacks the external force its heel strikes are found on.
    #[error("condition '{condition}': no external force '{force}' to find heel strikes (forces: {})", forces.join(", "))]
    ConditionForce { condition: String, force: String, forces: Vec<String> },
    /// A condition with fewer than two heel strikes (no full gait cycle).
    #[error("condition '{condition}': found {found} heel strike(s) of '{force}' (vertical force rising through {threshold_n} N); a full cycle needs 2")]
    HeelStrikes { condition: String, force: String, found: usize, threshold_n: f64 },
    /// Force elements left on that Sinew cannot compute (refused unless
    /// allowed, [`tool::IdOptions::allow_unsupported`]).
    #[error("{} element(s) of model '{model}' Sinew cannot simulate faithfully in inverse dynamics: {}; exclude them (forces_to_exclude) or allow unsupported elements (--allow-unsupported, or allow_unsupported = true in a study's model) to run without them", elements.len(), elements.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Unsupported { model: String, elements: Vec<sinew_model::Unsupported> },
}
