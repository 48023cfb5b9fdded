//! Subject-specific models: OpenSim 4.6's `ScaleTool` on in-memory models
//! and marker data.
//!
//! The ScaleTool makes a subject's model from a generic one in three steps,
//! each reproduced here in OpenSim's order of operations:
//!
//! 1. **GenericModelMaker** ([`marker_set`]): the generic model with the
//!    markers of a marker set replacing or added to its own.
//! 2. **ModelScaler** ([`model_scaler`]): per-body scale factors from
//!    measurements (marker-pair distances in a static trial against the same
//!    distances on the model, [`measurement`]) and manual scales, in
//!    `scaling_order`; then the model scaled by them ([`scale_model`]: frames,
//!    mass centres, markers, path points, wrap objects, spline-based joint
//!    translations, inertias ([`inertia`]), the subject mass, and every
//!    muscle's optimal fibre and tendon slack lengths rescaled with its path
//!    length).
//! 3. **MarkerPlacer** ([`marker_placer`]): the static pose solved by inverse
//!    kinematics, then the model markers moved onto the measured ones.
//!
//! [`tool::run`] chains the three; [`checks`] are the pre-flight checks.
//!
//! The crate knows no file format. `sinew-io` reads ScaleTool setups,
//! measurement sets and marker sets into the option structs here, and writes
//! the scaled model; the `sinew scale` command joins them. A study stage can
//! call [`tool::run`] with a model and trials it already holds.
//!
//! ```no_run
//! # fn demo(generic: &sinew_model::Model, names: &[String], times: &[f64],
//! #         rows: &[Vec<nalgebra::Vector3<f64>>]) -> Result<(), sinew_scale::ScaleError> {
//! use sinew_scale::{tool, MarkerFrames, ModelScalerOptions, MarkerPlacerOptions};
//! let trial = MarkerFrames::new(names, times, rows)?;
//! let opts = tool::ScaleToolOptions {
//!     model_name: Some("subject01".into()),
//!     scaler: Some(ModelScalerOptions { time_range_s: [1.0, 2.0], ..Default::default() }),
//!     placer: Some(MarkerPlacerOptions { time_range_s: [1.0, 2.0], ..Default::default() }),
//! };
//! let input = tool::ScaleToolInput { generic, marker_set: &[], scaler_trial: Some(trial), placer_trial: Some(trial) };
//! let out = tool::run(input, &opts)?;
//! println!("{} kg", out.model().total_mass_kg());
//! # Ok(()) }
//! ```
//!
//! Units: SI (m, kg, s, rad); scale factors are dimensionless.
//!
//! Reference: opensim-core 4.6, `OpenSim/Tools/ScaleTool.cpp`,
//! `GenericModelMaker.cpp`, `ModelScaler.cpp`, `Measurement.cpp`,
//! `MarkerPlacer.cpp`; `OpenSim/Simulation/Model/Model.cpp` (`Model::scale`)
//! and the components' `extendScale` / `extendPostScale`.

pub mod auto_measurements;
pub mod checks;
pub mod error;
pub mod inertia;
pub mod marker_placer;
pub mod marker_set;
pub mod measurement;
pub mod model_scaler;
pub mod scale_model;
pub mod scale_set;
pub mod static_trial;
pub mod tool;

pub use auto_measurements::auto_measurements;
pub use error::ScaleError;
pub use marker_placer::{MarkerPlacerOptions, MovedMarker, PlacedMarkers, place_markers};
pub use marker_set::{MarkerSpec, update_marker_set};
pub use measurement::{MeasurementOptions, MeasurementReport, PairReport};
pub use model_scaler::{ModelScalerOptions, ScaleFactors, compute_scale_factors, process_model};
pub use scale_model::{LengthRescale, ScaleModelOptions, ScaledModel, scale_model};
pub use scale_set::{BodyScale, ManualScale, Measurement, ScaleSet, ScalingStep};
pub use static_trial::MarkerFrames;
