//! OpenSim 4.6's `MarkerPlacer::processModel`: solve the static pose, then
//! move the model's markers onto the measured ones.
//!
//! 1. The time range is clipped to the trial's times.
//! 2. IK targets: the mean of the trial's rows with `t0 ≤ t ≤ t1`
//!    (`TimeSeriesTable::averageRow`; a marker with a gap in any of those
//!    rows has no target and drops out of the IK).
//! 3. Model markers that the trial does not have are deleted
//!    (`Model::deleteUnusedMarkers`).
//! 4. One IK frame at `t0` from the default pose with the marker and
//!    coordinate tasks ([`sinew_ik`], the `InverseKinematicsSolver` objective:
//!    `Σ wᵢ‖mᵢ(q) − m̂ᵢ‖²/W + Σ w_j (q_j − q̂_j)²`, locks and couplers exact).
//! 5. Every marker that is not `fixed` and has data is moved to the mean of
//!    its non-gap positions over the frames of `MarkerData::findFrameRange`
//!    (`MarkerData::averageFrames`), expressed in its body at the solved
//!    pose: `r_B = X_GB⁻¹ m̂`.
//!
//! **Deliberate difference.** OpenSim never sets the solver's accuracy, so
//! its `AssemblySolver` stops at its default 1e-4 and the static pose is not
//! converged (on gait2392 by up to 0.62° in a coordinate and 10 mm in a
//! placed marker). Sinew solves the pose to [`MarkerPlacerOptions::ik`]'s
//! accuracy (1e-10 by default), which OpenSim reaches when its solver is
//! given a tight accuracy.
//!
//! `max_marker_movement` only warns, as in OpenSim: a marker whose extent
//! over the averaged frames exceeds it is named in the warnings.

use nalgebra::Vector3;
use sinew_ik::{CoordinateTask, FrameReport, IkOptions, IkProblem, IkSolver, MarkerTask};
use sinew_model::{Model, Workspace};

use crate::ScaleError;
use crate::static_trial::{MarkerFrames, average_frames, average_rows, find_frame_range};

/// The MarkerPlacer's settings (OpenSim property names in brackets).
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerPlacerOptions {
    /// Marker tasks of the [`IKTaskSet`].
    pub marker_tasks: Vec<MarkerTask>,
    /// Coordinate tasks of the [`IKTaskSet`] (targets: default value, a
    /// value, or a function of time built from [`coordinate_file`]).
    pub coordinate_tasks: Vec<CoordinateTask>,
    /// [`time_range`], s.
    pub time_range_s: [f64; 2],
    /// Where the time range was given, for messages (opaque).
    pub time_range_origin: String,
    /// [`max_marker_movement`], m (`None`: no limit).
    pub max_marker_movement_m: Option<f64>,
    /// Move the markers (OpenSim's `_moveModelMarkers`, always true from a
    /// setup file).
    pub move_markers: bool,
    /// The static-pose solver.
    pub ik: IkOptions,
}

impl Default for MarkerPlacerOptions {
    fn default() -> Self {
        Self {
            marker_tasks: Vec::new(),
            coordinate_tasks: Vec::new(),
            time_range_s: [f64::NEG_INFINITY, f64::INFINITY],
            time_range_origin: String::new(),
            max_marker_movement_m: None,
            move_markers: true,
            ik: IkOptions { accuracy: 1e-10, max_iterations: 1000, max_iterations_cold: 2000, ..IkOptions::default() },
        }
    }
}

/// A model marker the placer moved.
#[derive(Debug, Clone, PartialEq)]
pub struct MovedMarker {
    pub name: String,
    /// Location in its body before and after, m.
    pub from_m: Vector3<f64>,
    pub to_m: Vector3<f64>,
}

impl MovedMarker {
    pub fn distance_m(&self) -> f64 {
        (self.to_m - self.from_m).norm()
    }
}

/// The MarkerPlacer's result.
#[derive(Debug, Clone)]
pub struct PlacedMarkers {
    /// The model with the markers moved (and unused markers deleted).
    pub model: Model,
    /// Time of the static pose (the clipped `t0`), s.
    pub time_s: f64,
    /// The static pose, every coordinate (rad, m).
    pub q: Vec<f64>,
    /// Frames averaged for the markers' new locations.
    pub frames: (usize, usize),
    /// The static-pose IK (errors before the markers moved).
    pub report: FrameReport,
    /// `(marker, error m)` of each marker in use at the static pose, before
    /// the markers moved (OpenSim's log line), in the IK's marker order.
    pub marker_errors_m: Vec<(String, f64)>,
    pub moved: Vec<MovedMarker>,
    /// Model markers deleted because the trial lacks them.
    pub deleted: Vec<String>,
    pub warnings: Vec<String>,
}

/// Run the MarkerPlacer on `model` (the scaled model) with the static trial
/// `data` (module docs).
pub fn place_markers(
    model: &Model,
    data: &MarkerFrames,
    opts: &MarkerPlacerOptions,
) -> Result<PlacedMarkers, ScaleError> {
    let mut warnings = Vec::new();
    let (first, last) = (data.first_time_s(), data.last_time_s());
    let t0 = if opts.time_range_s[0] < first { first } else { opts.time_range_s[0] };
    let t1 = if opts.time_range_s[1] > last { last } else { opts.time_range_s[1] };
    let origin = &opts.time_range_origin;
    let targets = average_rows(data, t0, t1, "MarkerPlacer", origin)?;
    let frames = find_frame_range(data, t0, t1, "MarkerPlacer", origin)?;
    let averaged = average_frames(data, frames);
    if let Some(limit) = opts.max_marker_movement_m
        && limit > 0.0
    {
        for (name, (p, extent)) in data.names.iter().zip(&averaged) {
            if p.x.is_nan() {
                warnings.push(format!("marker '{name}' has no data in the averaged frames; it is not moved"));
            } else if *extent > limit {
                warnings.push(format!(
                    "marker '{name}' moves {:.3} mm in the averaged frames (max_marker_movement {:.3} mm)",
                    extent * 1e3,
                    limit * 1e3
                ));
            }
        }
    }
    let mut m = model.clone();
    let mut deleted = Vec::new();
    m.retain_markers(|mk| {
        let keep = data.names.iter().any(|n| n == &mk.name);
        if !keep {
            deleted.push(mk.name.clone());
        }
        keep
    });
    let problem = IkProblem::new(&m, data.names, &opts.marker_tasks, &opts.coordinate_tasks, opts.ik.clone())?;
    warnings.extend(problem.warnings.iter().cloned());
    let mut solver = IkSolver::new(&m, &problem);
    let report = solver.solve_frame(t0, &targets)?;
    let q = solver.q().to_vec();
    if q.iter().any(|v| !v.is_finite()) {
        return Err(ScaleError::NonFinite("static pose".into()));
    }
    if !report.converged {
        warnings.push(format!(
            "static pose did not converge in {} iterations (objective {:.6e}); markers are placed at the last iterate",
            report.iterations, report.objective
        ));
    }
    let mut ws = Workspace::new(&m);
    ws.forward_kinematics(&m, &q)?;
    let marker_errors_m = problem
        .markers
        .iter()
        .filter_map(|mk| {
            let target = targets[mk.observation];
            if target.iter().any(|v| v.is_nan()) {
                return None;
            }
            Some((mk.name.clone(), (ws.point_in_ground(mk.body, &mk.location_m) - target).norm()))
        })
        .collect();
    let mut moved = Vec::new();
    if opts.move_markers {
        for (i, mk) in m.markers().to_vec().into_iter().enumerate().filter(|(_, mk)| !mk.fixed) {
            let Some(col) = data.marker_index(&mk.name) else { continue };
            let p = averaged[col].0;
            if p.iter().any(|v| v.is_nan()) {
                warnings.push(format!(
                    "marker '{}' has no valid positions in the averaged frames; it is not moved",
                    mk.name
                ));
                continue;
            }
            let to = ws.x_gb[mk.body].inverse_transform_point(&p.into()).coords;
            if !to.iter().all(|v| v.is_finite()) {
                return Err(ScaleError::NonFinite(format!("placed location of marker '{}'", mk.name)));
            }
            moved.push(MovedMarker { name: mk.name.clone(), from_m: mk.location_m, to_m: to });
            m.set_marker_location(i, to);
        }
    }
    Ok(PlacedMarkers { model: m, time_s: t0, q, frames, report, marker_errors_m, moved, deleted, warnings })
}
