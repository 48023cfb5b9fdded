//! Inverse kinematics: per frame, the coordinates that best fit observed
//! marker positions (and optional coordinate targets), as OpenSim 4.6's
//! `InverseKinematicsSolver`.
//!
//! # Brief overview
//!
//! * [`IkProblem`] (built once per trial from a [`sinew_model::Model`], the
//!   marker names of the data, the tasks and [`IkOptions`]) decides which
//!   coordinates are unknowns and which markers and coordinate goals are
//!   tracked with what weights.
//! * [`IkSolver`] holds all per-worker state (a [`sinew_model::Workspace`],
//!   the iterate, Jacobian and normal equations), allocated once; each
//!   [`IkSolver::solve_frame`] warm-starts from the previous frame.
//! * [`solve_trial`] / [`solve_trial_with`] run the frames of a time range
//!   ([`frame_range`]), in segments on worker threads when it is long, and
//!   collect coordinates and [`FrameReport`]s.
//!
//! The crate knows no file format; `sinew-io` reads setups, `.trc` and
//! `.mot`, and the `sinew ik` command writes OpenSim's output files.
//!
//! # Problem
//!
//! For a frame at time `t` with observed marker positions `m̂ᵢ` (the markers
//! whose data is not NaN in this frame, with weight `wᵢ > 0`) the unknowns
//! `x` are the *free* coordinates, and
//!
//! ```text
//! min_x   Σᵢ wᵢ ‖mᵢ(q) − m̂ᵢ‖² / W  +  Σⱼ wⱼ (q_j − q̂_j(t))²  (+ cw Σ c(q)²)
//! s.t.    lo_k ≤ x_k ≤ hi_k          for clamped coordinates
//!         q = q(x): locked coordinates at their default value,
//!                   dependent coordinates q_d = s·f(q_i) (couplers)
//! ```
//!
//! with `W = Σᵢ wᵢ` over the observed markers. This is, up to a factor 2,
//! the goal Simbody's `Assembler` minimises for OpenSim: its `Markers`
//! condition is `Σ wᵢ‖eᵢ‖² / (2W)` and each `QValue` (coordinate task)
//! `(q − q̂)²/2` times its weight (Simbody `AssemblyCondition_Markers.cpp`,
//! `AssemblyCondition_QValue.h`). The normalisation by `W` matters only when
//! coordinate tasks are present. With `constraint_weight = ∞` (OpenSim's
//! default) locks and couplers hold exactly by elimination; with a finite
//! weight `cw` they become the penalty `cw Σ c(q)²` on the coordinates
//! (`c = q − q_default` for a lock, `c = q_d − s·f(q_i)` for a coupler), as
//! Simbody's weighted system constraints.
//!
//! The model's point constraints (`PointConstraint`: two body points held
//! together, e.g. the acromioclavicular joint of the ThoracoscapularShoulder
//! model) add `c = p₁(q) − p₂(q)`: with a finite weight as the same
//! penalty; with `constraint_weight = ∞` exactly, by an augmented
//! Lagrangian (penalty `1e4 |c + ν/100|²` with multiplier updates until
//! `|c| ≤ 1e-10 m`), reported per frame as
//! [`FrameReport::constraint_violation_m`].
//!
//! The residual vector is `r = (√(wᵢ/W) (mᵢ − m̂ᵢ), √wⱼ (q_j − q̂_j), √cw c)`,
//! so the goal is `½‖r‖²` and `∂r/∂x` comes from the analytic point
//! Jacobians (see [`solver`]).
//!
//! # OpenSim behaviour reproduced
//!
//! * Markers in use: those of the marker data that are in the model and, if
//!   any marker task applies, have an applied task (else all, weight 1); in
//!   marker-data order.
//! * A NaN marker drops out of its frame (and out of `W`); OpenSim reports
//!   its error as zero but still counts it in the RMS denominator
//!   ([`FrameReport`]).
//! * Time stamps are the marker data's time column **as written** (the
//!   gait10dof18musc trial's are rounded to ms, and OpenSim 4.6 writes those
//!   rounded values); the frames solved are those between the rows nearest to
//!   the clipped ends of the time range ([`frame_range`]).
//! * `accuracy` is the convergence tolerance. OpenSim passes it to its
//!   optimiser (IPOPT or L-BFGS); here a frame has converged when the
//!   Gauss–Newton step is at most `accuracy` (rad or m) in every unknown,
//!   and that step is then taken. This is tighter than OpenSim: on the
//!   golden cases Sinew's objective is never higher than OpenSim's, and
//!   OpenSim run with `accuracy` 1e-8 lands on Sinew's answer (< 1e-4°),
//!   while at its default 1e-5 it can stop ~0.05° short on weakly
//!   determined coordinates.
//! * A free coordinate that moves no tracked marker and has no coordinate
//!   task (e.g. a toe joint without toe markers) is held at its default
//!   value, where OpenSim's optimiser also leaves it (zero gradient), with a
//!   warning in [`IkProblem::warnings`].
//!
//! # Robustness
//!
//! The first frame is solved from the default pose twice (root joint first,
//! then all; and all at once) and the better is kept; if neither converges,
//! from the middle of the clamped ranges and from zero. A later frame
//! warm-starts one Gauss–Newton step from the previous solution against
//! its own markers (or, where the markers seen changed, from the previous
//! solutions extrapolated in time), falls back to the previous solution,
//! then to the cold start if it does not converge. A frame with fewer residuals than unknowns, or a
//! singular normal matrix, is flagged `underdetermined` (Levenberg damping
//! keeps the undetermined coordinates at their previous values); a frame
//! with no data keeps the previous solution and is flagged `no_data`.
//! Nothing here panics on bad data.
//!
//! A long trial is solved in segments on worker threads
//! ([`solve_trial_with`]); each starts cold, and a seam whose cold start
//! disagrees with the warm-started answer is solved again in one piece
//! (see [`trial`]). The segments depend on the trial's length only, so the
//! numbers do not depend on the thread count.

pub mod error;
pub mod linalg;
pub mod normal_equations;
pub mod problem;
pub mod secant;
pub mod solver;
pub mod trial;

pub use error::IkError;
pub use problem::{CoordRole, CoordinateGoal, CoordinateTarget, CoordinateTask, IkOptions, IkProblem, MarkerInUse, MarkerTask, Penalty};
pub use solver::{FrameReport, IkSolver};
pub use trial::{MAX_SEGMENTS, TrialOptions, TrialResult, frame_range, segment_starts, solve_trial, solve_trial_with};
