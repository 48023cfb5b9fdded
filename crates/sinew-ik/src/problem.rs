//! The IK problem of one trial: which coordinates move, which markers and
//! coordinate goals are tracked, with what weights. Built once per trial,
//! immutable afterwards.

use nalgebra::Vector3;
use sinew_model::{CoordIndex, Function, Model};

use crate::IkError;
use sinew_model::BodyIndex;

/// An `IKMarkerTask`: track the model marker `name` with `weight`.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTask {
    pub name: String,
    pub apply: bool,
    /// Dimensionless relative weight (OpenSim's default for a task that
    /// gives none is 0).
    pub weight: f64,
}

/// Where the target value of a coordinate task comes from
/// (`IKCoordinateTask/value_type`).
#[derive(Debug, Clone, PartialEq)]
pub enum CoordinateTarget {
    /// `default_value`: the coordinate's default value in the model.
    DefaultValue,
    /// `manual_value`: a fixed value, rad or m (OpenSim uses the `value`
    /// property as is, without a degree conversion).
    Value(f64),
    /// `from_file`: a function of time (s) giving rad or m. The tool builds
    /// it from the coordinate file.
    Function(Function),
}

/// An `IKCoordinateTask`: keep coordinate `name` near a target with `weight`.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateTask {
    pub name: String,
    pub apply: bool,
    pub weight: f64,
    pub target: CoordinateTarget,
}

/// Solver settings (OpenSim `InverseKinematicsTool` properties where they
/// exist).
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    /// Convergence tolerance (`accuracy`): a frame has converged when the
    /// Gauss–Newton step is at most this in every free coordinate (rad or
    /// m). OpenSim's default 1e-5.
    pub accuracy: f64,
    /// `constraint_weight`: infinity (OpenSim's default) enforces locks and
    /// coupler constraints exactly; a finite value turns them into the
    /// penalty `constraint_weight · Σ c(q)²` of the objective.
    pub constraint_weight: f64,
    /// Iteration limit of a warm-started frame.
    pub max_iterations: usize,
    /// Iteration limit of each attempt of a cold start (the first frame, or
    /// a frame whose warm start failed).
    pub max_iterations_cold: usize,
    /// Solve although the model has constraints Sinew does not model
    /// ([`Model::unsupported_constraints`]); they are left out and listed in
    /// [`IkProblem::warnings`]. Off by default: [`IkError::Unsupported`].
    pub allow_unsupported: bool,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self { accuracy: 1e-5, constraint_weight: f64::INFINITY, max_iterations: 100, max_iterations_cold: 1000, allow_unsupported: false }
    }
}

/// How a model coordinate takes part in the problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoordRole {
    /// An unknown of the problem: index into the variable vector.
    Free(usize),
    /// Held at this value (rad or m): a locked coordinate.
    Fixed(f64),
    /// Computed from its coupler constraint (the model's `couplers[k]`).
    Dependent(usize),
}

/// A marker tracked by the problem.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerInUse {
    pub name: String,
    /// Index in `model.markers`.
    pub model_marker: usize,
    pub body: BodyIndex,
    /// Location in the body frame, m.
    pub location_m: Vector3<f64>,
    pub weight: f64,
    /// Column of the marker in the observation rows (marker-file order).
    pub observation: usize,
}

/// A coordinate goal `w (q_k − q̂_k(t))²`.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateGoal {
    pub name: String,
    pub coordinate: CoordIndex,
    pub weight: f64,
    /// Target as a function of time (s), rad or m.
    pub target: Function,
}

/// √weight of a point constraint when OpenSim's `constraint_weight` is
/// infinite (exact): a penalty of 1e4 per m² (against marker weights of
/// order 1 per m²; stiffer penalties slow Levenberg–Marquardt down and stop
/// it short), made exact by augmented-Lagrangian updates of a per-constraint
/// shift (`IkSolver`) until the points coincide to 1e-10 m; the violation
/// is reported per frame as `FrameReport::constraint_violation_m`.
pub const EXACT_POINT_CONSTRAINT_SQRT_WEIGHT: f64 = 1e2;

/// A soft constraint used when `constraint_weight` is finite: residual
/// `√cw · c(q)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Penalty {
    /// `c = q[coord] − value` (a locked coordinate).
    Lock { coord: CoordIndex, value: f64 },
    /// `c = q[dep] − s·f(q[indep])` (model coupler `k`).
    Coupler(usize),
}

/// One trial's IK problem. See the crate docs for the objective.
#[derive(Debug, Clone)]
pub struct IkProblem {
    /// Role of every model coordinate.
    pub roles: Vec<CoordRole>,
    /// Model coordinate of each variable.
    pub vars: Vec<CoordIndex>,
    /// Bounds of each variable (`±∞` unless the coordinate is clamped), rad or m.
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Variables of joints whose parent is ground (used to seed cold starts).
    pub root_vars: Vec<usize>,
    /// Markers in use, in marker-file order (OpenSim's order).
    pub markers: Vec<MarkerInUse>,
    pub coordinate_goals: Vec<CoordinateGoal>,
    pub penalties: Vec<Penalty>,
    /// √constraint_weight (0 when constraints are exact).
    pub sqrt_constraint_weight: f64,
    /// √weight of the model's point constraints, one 3-row residual
    /// `√w (p₁ − p₂)` each: `√constraint_weight`, or
    /// [`EXACT_POINT_CONSTRAINT_SQRT_WEIGHT`] when constraints are exact.
    pub sqrt_point_weight: f64,
    /// Number of the model's point constraints (all are enforced).
    pub n_point_constraints: usize,
    /// Point constraints exact (augmented Lagrangian) rather than penalised.
    pub exact_point_constraints: bool,
    pub options: IkOptions,
    /// Number of columns an observation row must have at least.
    pub n_observed_columns: usize,
    /// Things the user should know (ignored tasks, markers not in the model).
    pub warnings: Vec<String>,
}

impl IkProblem {
    /// Build the problem of a trial as OpenSim 4.6's `InverseKinematicsTool`
    /// does:
    ///
    /// * tasks with `apply = false` are ignored;
    /// * if at least one marker task applies, only markers with an applied
    ///   task are tracked, with the task weight; otherwise every marker of
    ///   the marker data is tracked with weight 1 (`MarkersReference`'s
    ///   default weight);
    /// * markers of the data that the model lacks are ignored; the markers in
    ///   use keep the marker-data order;
    /// * coordinate tasks on locked coordinates are dropped (the lock wins);
    /// * locked coordinates stay at their default value; coupled
    ///   (dependent) coordinates follow their coupler; clamped coordinates
    ///   stay within their range.
    ///
    /// `observed_names` are the marker names of the marker data, in column
    /// order.
    pub fn new(
        model: &Model,
        observed_names: &[String],
        marker_tasks: &[MarkerTask],
        coordinate_tasks: &[CoordinateTask],
        options: IkOptions,
    ) -> Result<Self, IkError> {
        if !(options.accuracy > 0.0 && options.accuracy.is_finite()) {
            return Err(IkError::BadAccuracy(options.accuracy));
        }
        let cw = options.constraint_weight;
        if cw.is_nan() || cw <= 0.0 {
            return Err(IkError::BadConstraintWeight(cw));
        }
        let exact = cw.is_infinite();
        if !model.unsupported_constraints().is_empty() && !options.allow_unsupported {
            return Err(IkError::Unsupported { model: model.name().to_string(), elements: model.unsupported_constraints().to_vec() });
        }
        let mut warnings: Vec<String> = model.unsupported_constraints().iter().map(|u| format!("left out (unsupported elements allowed): {u}")).collect();
        // Coordinate tasks first: a locked coordinate with a task is locked
        // hard even with a finite constraint weight (OpenSim's lockQ).
        let mut goals = Vec::new();
        let mut hard_locked = vec![false; model.nq()];
        for t in coordinate_tasks.iter().filter(|t| t.apply) {
            if !(t.weight >= 0.0 && t.weight.is_finite()) {
                return Err(IkError::BadWeight { task: t.name.clone(), weight: t.weight });
            }
            let k = model.coordinate_index(&t.name).ok_or_else(|| IkError::UnknownCoordinate { task: t.name.clone() })?;
            let c = &model.coordinates()[k];
            if c.locked {
                hard_locked[k] = true;
                warnings.push(format!("coordinate task '{}' ignored: the coordinate is locked at its default value", t.name));
                continue;
            }
            if t.weight == 0.0 {
                continue;
            }
            let target = match &t.target {
                CoordinateTarget::DefaultValue => Function::Constant(c.default_value),
                CoordinateTarget::Value(v) => Function::Constant(*v),
                CoordinateTarget::Function(f) => f.clone(),
            };
            goals.push(CoordinateGoal { name: t.name.clone(), coordinate: k, weight: t.weight, target });
        }

        // Roles of the coordinates.
        let mut roles = vec![CoordRole::Fixed(0.0); model.nq()];
        let mut vars = Vec::new();
        let mut penalties = Vec::new();
        let dependent_of: Vec<Option<usize>> = (0..model.nq()).map(|k| model.couplers().iter().position(|c| c.dependent == CoordIndex(k))).collect();
        for (k, c) in model.coordinates().iter().enumerate() {
            roles[k] = match dependent_of[k] {
                Some(ci) if exact => {
                    if c.locked {
                        warnings.push(format!("coordinate '{}' is both locked and coupled; it follows its coupler", c.name));
                    }
                    CoordRole::Dependent(ci)
                }
                _ if c.locked && (exact || hard_locked[k]) => CoordRole::Fixed(c.default_value),
                _ => {
                    if c.locked {
                        penalties.push(Penalty::Lock { coord: CoordIndex(k), value: c.default_value });
                    }
                    vars.push(CoordIndex(k));
                    CoordRole::Free(vars.len() - 1)
                }
            };
            if let (Some(ci), false) = (dependent_of[k], exact) {
                penalties.push(Penalty::Coupler(ci));
            }
        }
        // Markers.
        let applied: Vec<&MarkerTask> = marker_tasks.iter().filter(|t| t.apply).collect();
        for t in &applied {
            if !(t.weight >= 0.0 && t.weight.is_finite()) {
                return Err(IkError::BadWeight { task: t.name.clone(), weight: t.weight });
            }
        }
        if applied.is_empty() && !marker_tasks.is_empty() {
            warnings.push("no marker task applies, so every marker of the marker data is tracked with weight 1 (as OpenSim does)".to_string());
        }
        let mut markers = Vec::new();
        for (col, name) in observed_names.iter().enumerate() {
            let weight = if applied.is_empty() {
                1.0
            } else {
                match applied.iter().find(|t| &t.name == name) {
                    Some(t) => t.weight,
                    None => continue,
                }
            };
            if markers.iter().any(|m: &MarkerInUse| &m.name == name) {
                warnings.push(format!("marker '{name}' appears twice in the marker data; the first column is used"));
                continue;
            }
            match model.marker_index(name) {
                Some(mi) => markers.push(MarkerInUse {
                    name: name.clone(),
                    model_marker: mi,
                    body: model.markers()[mi].body,
                    location_m: model.markers()[mi].location_m,
                    weight,
                    observation: col,
                }),
                None => warnings.push(format!("marker '{name}' of the marker data is not in the model; ignored")),
            }
        }
        for t in &applied {
            if !observed_names.iter().any(|n| n == &t.name) {
                warnings.push(format!("marker task '{}' has no data in the marker file; ignored", t.name));
            }
        }
        if markers.is_empty() && goals.is_empty() {
            let why = if applied.is_empty() { "is in the model".to_string() } else { "is both in the model and named by an applied marker task".to_string() };
            return Err(IkError::NoMarkersInUse { observed: observed_names.len(), why });
        }
        // A free coordinate that moves no marker in use and has no goal or
        // penalty (directly or through a coupler) cannot be determined: hold
        // it at its default value, as OpenSim's optimiser leaves it there.
        let mut touched = vec![false; model.nq()];
        let mut body_seen = vec![false; model.bodies().len()];
        for mk in &markers {
            if mk.weight > 0.0 && !body_seen[mk.body] {
                body_seen[mk.body] = true;
                for &ji in model.support(mk.body) {
                    let j = &model.joints()[ji];
                    for &k in &j.coordinates {
                        touched[k] = true;
                    }
                    for k in j.axes.iter().filter_map(|a| a.coordinate) {
                        touched[k] = true;
                    }
                }
            }
        }
        for g in &goals {
            touched[g.coordinate] = true;
        }
        for pc in model.point_constraints() {
            for b in [pc.body1, pc.body2] {
                for &ji in model.support(b) {
                    let j = &model.joints()[ji];
                    for &k in &j.coordinates {
                        touched[k] = true;
                    }
                    for k in j.axes.iter().filter_map(|a| a.coordinate) {
                        touched[k] = true;
                    }
                }
            }
        }
        for pen in &penalties {
            match *pen {
                Penalty::Lock { coord, .. } => touched[coord] = true,
                Penalty::Coupler(ci) => {
                    touched[model.couplers()[ci].dependent] = true;
                    touched[model.couplers()[ci].independent] = true;
                }
            }
        }
        // Dependents pass their influence to their independent coordinate
        // (last coupler first, so chains resolve).
        for c in model.couplers().iter().rev() {
            if matches!(roles[c.dependent], CoordRole::Dependent(_)) && touched[c.dependent] {
                touched[c.independent] = true;
            }
        }
        if vars.iter().any(|&k| !touched[k]) {
            let mut kept = Vec::with_capacity(vars.len());
            for &k in &vars {
                if touched[k] {
                    roles[k] = CoordRole::Free(kept.len());
                    kept.push(k);
                } else {
                    let c = &model.coordinates()[k];
                    warnings.push(format!(
                        "coordinate '{}' moves no tracked marker and has no coordinate task: held at its default value {}",
                        c.name, c.default_value
                    ));
                    roles[k] = CoordRole::Fixed(c.default_value);
                }
            }
            vars = kept;
        }
        let mut lower = Vec::with_capacity(vars.len());
        let mut upper = Vec::with_capacity(vars.len());
        for &k in &vars {
            let c = &model.coordinates()[k];
            let [lo, hi] = c.range;
            if c.clamped && lo <= hi {
                lower.push(lo);
                upper.push(hi);
            } else {
                if c.clamped {
                    warnings.push(format!("coordinate '{}' is clamped but its range [{lo}, {hi}] is empty; not clamped", c.name));
                }
                lower.push(f64::NEG_INFINITY);
                upper.push(f64::INFINITY);
            }
        }
        let root_vars =
            vars.iter().enumerate().filter(|(_, k)| model.joints()[model.coordinates()[**k].joint].parent == BodyIndex::GROUND).map(|(v, _)| v).collect();

        let n_observed_columns = markers.iter().map(|m| m.observation + 1).max().unwrap_or(0);
        Ok(Self {
            roles,
            vars,
            lower,
            upper,
            root_vars,
            markers,
            coordinate_goals: goals,
            penalties,
            sqrt_constraint_weight: if exact { 0.0 } else { cw.sqrt() },
            sqrt_point_weight: if exact { EXACT_POINT_CONSTRAINT_SQRT_WEIGHT } else { cw.sqrt() },
            n_point_constraints: model.point_constraints().len(),
            exact_point_constraints: exact,
            options,
            n_observed_columns,
            warnings,
        })
    }

    /// Number of unknowns.
    pub fn n_vars(&self) -> usize {
        self.vars.len()
    }

    /// Number of residual rows: 3 per marker, one per coordinate goal and
    /// penalty, 3 per point constraint (last).
    pub fn n_residuals(&self) -> usize {
        3 * self.markers.len() + self.coordinate_goals.len() + self.penalties.len() + 3 * self.n_point_constraints
    }

    /// Write the full coordinate vector `q` (rad, m) for the unknowns `x`:
    /// free coordinates from `x`, fixed ones at their value, dependent ones
    /// from their couplers (in the model's coupler order).
    pub fn expand(&self, model: &Model, x: &[f64], q: &mut [f64]) {
        for (k, role) in self.roles.iter().enumerate() {
            match *role {
                CoordRole::Free(v) => q[k] = x[v],
                CoordRole::Fixed(value) => q[k] = value,
                CoordRole::Dependent(_) => {}
            }
        }
        for c in model.couplers() {
            if matches!(self.roles[c.dependent], CoordRole::Dependent(_)) {
                q[c.dependent] = c.scale_factor * c.function.value(q[c.independent]);
            }
        }
    }

    /// The unknowns of a full coordinate vector, projected into the bounds.
    pub fn restrict(&self, q: &[f64], x: &mut [f64]) {
        for (v, &k) in self.vars.iter().enumerate() {
            x[v] = q[k].max(self.lower[v]).min(self.upper[v]);
        }
    }
}
