//! OpenSim `ExternalForce`s evaluated in time and applied to the model.
//!
//! Each force takes three data columns per quantity (force, point, torque;
//! see [`sinew_io::external_loads`]) and, as OpenSim's `ExternalForce` does,
//! interpolates them in time with
//!
//! * a constant for 1 sample,
//! * piecewise-linear interpolation for 2 or 3 samples,
//! * an interpolating natural cubic spline for 4 or more (OpenSim's
//!   `GCVSpline(3, …)` with zero error variance, see [`crate::spline`]).
//!
//! At time `t` the force `F` (and torque `T`) are re-expressed from
//! `force_expressed_in_body` to ground (`F_G = R_GB F`); the point `p`
//! from `point_expressed_in_body` (`p_G = o_B + R_GB p`); without a point the
//! force acts at the origin of `applied_to_body`. The load is applied to
//! `applied_to_body`. Frames that cannot be found fall back to ground with a
//! warning (OpenSim's behaviour); an unknown `applied_to_body` is an error.
//!
//! Reference: opensim-core 4.6 `ExternalForce.cpp`
//! (`extendConnectToModel`, `implProduceForces`).

use nalgebra::Vector3;
use sinew_model::Model;
use sinew_model::loads_spec::{ExternalLoadsSpec, columns_for_identifier};
use sinew_model::table::StorageTable;

use crate::IdError;
use crate::rnea::InverseDynamics;
use crate::spline::NaturalSplineSet;
use sinew_model::BodyIndex;

/// Interpolation of a set of columns sampled at the same times.
#[derive(Debug, Clone)]
enum Interp {
    Constant(Vec<f64>),
    Linear { t: Vec<f64>, cols: Vec<Vec<f64>> },
    Spline(NaturalSplineSet),
}

impl Interp {
    fn new(data_file: &str, t: &[f64], cols: Vec<Vec<f64>>) -> Result<Self, IdError> {
        Ok(match t.len() {
            0 => return Err(IdError::EmptyLoads { data_file: data_file.to_string() }),
            1 => Interp::Constant(cols.iter().map(|c| c[0]).collect()),
            2 | 3 => Interp::Linear { t: t.to_vec(), cols },
            _ => {
                let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
                Interp::Spline(NaturalSplineSet::fit(2, t, &refs)?)
            }
        })
    }

    fn eval(&self, col: usize, x: f64) -> f64 {
        match self {
            Interp::Constant(v) => v[col],
            Interp::Linear { t, cols } => {
                let y = &cols[col];
                let n = t.len();
                let k = if x <= t[0] {
                    0
                } else if x >= t[n - 1] {
                    n - 2
                } else {
                    t.partition_point(|v| *v <= x).saturating_sub(1).min(n - 2)
                };
                y[k] + (y[k + 1] - y[k]) * (x - t[k]) / (t[k + 1] - t[k])
            }
            Interp::Spline(s) => s.eval(col, 0, x),
        }
    }

    fn n_columns(&self) -> usize {
        match self {
            Interp::Constant(v) => v.len(),
            Interp::Linear { cols, .. } => cols.len(),
            Interp::Spline(s) => s.n_columns(),
        }
    }

    /// Every column at `x` into `out` (resized), bit for bit
    /// [`Interp::eval`] of each.
    fn eval_all(&self, x: f64, out: &mut Vec<f64>) {
        match self {
            Interp::Constant(v) => out.clone_from(v),
            Interp::Linear { cols, .. } => {
                out.clear();
                out.extend((0..cols.len()).map(|c| self.eval(c, x)));
            }
            Interp::Spline(s) => {
                out.resize(s.n_columns(), 0.0);
                s.eval_column_range(0, x, 0, out);
            }
        }
    }
}

/// One external force ready to apply.
#[derive(Debug, Clone)]
pub struct AppliedForce {
    pub name: String,
    pub body: BodyIndex,
    /// Body the force (and torque) components are expressed in (0 = ground).
    pub force_frame: usize,
    /// Body the point is expressed in (0 = ground).
    pub point_frame: usize,
    /// Interpolator column of the force x component (y, z follow).
    force_col: Option<usize>,
    point_col: Option<usize>,
    torque_col: Option<usize>,
}

impl AppliedForce {
    /// Does the force have force columns (OpenSim `appliesForce`)?
    pub fn applies_force(&self) -> bool {
        self.force_col.is_some()
    }
    /// Does it have torque columns?
    pub fn applies_torque(&self) -> bool {
        self.torque_col.is_some()
    }
    /// Does it name a point (else it acts at the body origin)?
    pub fn specifies_point(&self) -> bool {
        self.point_col.is_some()
    }
}

/// External loads of one data file, interpolated in time.
#[derive(Debug, Clone)]
pub struct ExternalLoads {
    pub forces: Vec<AppliedForce>,
    interp: Interp,
    /// Warnings raised while connecting the loads to the model.
    pub warnings: Vec<String>,
    /// Data time span, s.
    pub time_span_s: [f64; 2],
}

/// Force (ground, N), point (ground, m) and torque (ground, N·m) of one
/// external force at one time; `point` is the applied body's origin when the
/// file gives no point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadSample {
    pub force: Vector3<f64>,
    pub point: Vector3<f64>,
    pub torque: Vector3<f64>,
    pub has_point: bool,
}

impl ExternalLoads {
    /// Connect the enabled forces of `spec` to `model`, with data `table`
    /// (as read; values are used as stored: N, m, N·m).
    pub fn new(model: &Model, spec: &ExternalLoadsSpec, table: &StorageTable) -> Result<Self, IdError> {
        let mut warnings = Vec::new();
        let mut cols: Vec<Vec<f64>> = Vec::new();
        let mut forces = Vec::new();
        let file = spec.path.display().to_string();
        let body_or_ground = |name: &str, what: &str, fname: &str, warnings: &mut Vec<String>| -> usize {
            if name == "ground" {
                return 0;
            }
            match model.body_index(name) {
                Some(b) => b.0,
                None => {
                    warnings.push(format!(
                        "{file}: ExternalForce '{fname}': body '{name}' that the {what} is expressed in was not found; ground is assumed (as OpenSim does)"
                    ));
                    0
                }
            }
        };
        for f in spec.forces.iter().filter(|f| f.enabled) {
            let body = if f.applied_to_body == "ground" {
                BodyIndex::GROUND
            } else {
                model.body_index(&f.applied_to_body).ok_or_else(|| IdError::ExternalForceBody {
                    file: file.to_string(),
                    line: f.line,
                    force: f.name.clone(),
                    body: f.applied_to_body.clone(),
                    model: model.name().to_string(),
                })?
            };
            let force_frame = body_or_ground(&f.force_expressed_in_body, "force", &f.name, &mut warnings);
            let point_frame = if f.point_identifier.is_some() { body_or_ground(&f.point_expressed_in_body, "point", &f.name, &mut warnings) } else { 0 };
            let mut take = |id: &Option<String>, what: &'static str| -> Result<Option<usize>, IdError> {
                let Some(id) = id else { return Ok(None) };
                let found = columns_for_identifier(table, id);
                if found.len() != 3 {
                    return Err(IdError::LoadColumns {
                        file: file.clone(),
                        line: f.line,
                        force: f.name.clone(),
                        quantity: what,
                        identifier: id.clone(),
                        data_file: table.name.clone(),
                        matched: found.iter().map(|&i| table.labels[i].clone()).collect(),
                    });
                }
                let start = cols.len();
                for &k in &found {
                    let c: Vec<f64> = table.data.iter().map(|r| r.get(k).copied().unwrap_or(f64::NAN)).collect();
                    if let Some(i) = c.iter().position(|v| !v.is_finite()) {
                        return Err(IdError::NonFiniteLoad {
                            data_file: table.name.clone(),
                            column: table.labels[k].clone(),
                            row: i + 1,
                            t_s: table.time_s[i],
                        });
                    }
                    cols.push(c);
                }
                Ok(Some(start))
            };
            let force_col = take(&f.force_identifier, "force")?;
            let point_col = take(&f.point_identifier, "point")?;
            let torque_col = take(&f.torque_identifier, "torque")?;
            forces.push(AppliedForce { name: f.name.clone(), body, force_frame, point_frame, force_col, point_col, torque_col });
        }
        if table.time_s.windows(2).any(|w| w[1] <= w[0]) {
            return Err(IdError::LoadTimes { data_file: table.name.clone() });
        }
        let interp = Interp::new(&table.name, &table.time_s, cols)?;
        let span = [table.time_s.first().copied().unwrap_or(0.0), table.time_s.last().copied().unwrap_or(0.0)];
        Ok(Self { forces, interp, warnings, time_span_s: span })
    }

    fn vec3(&self, col: Option<usize>, t: f64) -> Option<Vector3<f64>> {
        col.map(|c| match &self.interp {
            // The three columns at once: one knot-span search, the same bits.
            Interp::Spline(s) => {
                let mut v = [0.0; 3];
                s.eval_column_range(0, t, c, &mut v);
                Vector3::from(v)
            }
            i => Vector3::new(i.eval(c, t), i.eval(c + 1, t), i.eval(c + 2, t)),
        })
    }

    /// Force `k` at time `t`, in ground, using the kinematics in `id`.
    pub fn sample(&self, k: usize, t: f64, id: &InverseDynamics) -> LoadSample {
        self.sample_with(k, id, |col| self.vec3(col, t))
    }

    /// Number of interpolated data columns (the length of
    /// [`ExternalLoads::sample_all`]'s scratch space).
    pub fn n_data_columns(&self) -> usize {
        self.interp.n_columns()
    }

    /// Every force at time `t` into `out` (one per force, in order), bit for
    /// bit [`ExternalLoads::sample`] of each: the data columns are
    /// interpolated once for all forces (`values` is scratch space, reused
    /// from frame to frame).
    pub fn sample_all(&self, t: f64, id: &InverseDynamics, values: &mut Vec<f64>, out: &mut Vec<LoadSample>) {
        self.interp.eval_all(t, values);
        let values = &*values;
        out.clear();
        out.extend((0..self.forces.len()).map(|k| self.sample_with(k, id, |col| col.map(|c| Vector3::new(values[c], values[c + 1], values[c + 2])))));
    }

    /// Force `k` from its interpolated columns (`vec3`: the x, y, z values
    /// of a quantity's first column, `None` for a quantity the force lacks).
    fn sample_with(&self, k: usize, id: &InverseDynamics, vec3: impl Fn(Option<usize>) -> Option<Vector3<f64>>) -> LoadSample {
        let f = &self.forces[k];
        let mw = &id.kin.motion;
        let to_ground = |frame: usize, v: Vector3<f64>| if frame == 0 { v } else { mw.rot[frame] * v };
        let force = vec3(f.force_col).map_or(Vector3::zeros(), |v| to_ground(f.force_frame, v));
        let torque = vec3(f.torque_col).map_or(Vector3::zeros(), |v| to_ground(f.force_frame, v));
        let (point, has_point) = match vec3(f.point_col) {
            Some(p) => (if f.point_frame == 0 { p } else { mw.point(BodyIndex(f.point_frame), &p) }, true),
            None => (mw.pos[f.body], false),
        };
        LoadSample { force, point, torque, has_point }
    }

    /// Apply every force at time `t` to `id` (whose kinematics must be set).
    pub fn apply(&self, t: f64, id: &mut InverseDynamics) {
        for k in 0..self.forces.len() {
            let s = self.sample(k, t, id);
            self.apply_sample(k, &s, id);
        }
    }

    /// Apply the forces sampled by [`ExternalLoads::sample_all`] to `id`
    /// (the same kinematics they were sampled with).
    pub fn apply_samples(&self, samples: &[LoadSample], id: &mut InverseDynamics) {
        for (k, s) in samples.iter().enumerate() {
            self.apply_sample(k, s, id);
        }
    }

    fn apply_sample(&self, k: usize, s: &LoadSample, id: &mut InverseDynamics) {
        let b = self.forces[k].body;
        if self.forces[k].force_col.is_some() {
            id.add_force_at_point(b, &s.point, &s.force);
        }
        if self.forces[k].torque_col.is_some() {
            id.add_torque(b, &s.torque);
        }
    }
}
