//! `sinew.Model`: an immutable model with forward kinematics and muscle
//! paths evaluated over many poses at once (frames in parallel, the GIL
//! released).

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use sinew_model::{MotionType, Workspace};
use sinew_muscle::path::moment_arm::MomentArmConvention;
use sinew_muscle::path::{MusclePath, PathWorkspace};

use crate::errors;
use sinew_model::{BodyIndex, CoordIndex};

/// A musculoskeletal model (OpenSim `.osim`), immutable once loaded.
#[pyclass(frozen, module = "sinew._sinew", name = "Model")]
pub struct PyModel {
    pub inner: Arc<sinew_model::Model>,
    pub path: Option<PathBuf>,
    /// Loaded with unsupported elements left out; the stages then run
    /// without them too.
    pub allow_unsupported: bool,
    paths: OnceLock<Result<Vec<MusclePath>, String>>,
}

impl PyModel {
    pub fn new(model: sinew_model::Model, path: Option<PathBuf>, allow_unsupported: bool) -> Self {
        Self { inner: Arc::new(model), path, allow_unsupported, paths: OnceLock::new() }
    }

    fn paths(&self, py: Python<'_>) -> PyResult<&[MusclePath]> {
        let r = self.paths.get_or_init(|| MusclePath::all(&self.inner).map_err(|e| e.to_string()));
        match r {
            Ok(p) => Ok(p),
            // Re-run to raise the typed error (only reached for a model whose
            // paths cannot be built).
            Err(_) => Err(MusclePath::all(&self.inner).map(|_| ()).map_err(|e| errors::path(py, &e)).unwrap_err()),
        }
    }

    /// `(n, nq)` coordinates as rows, checked against the model: real
    /// numbers of any dtype, two dimensions, one column per coordinate, else
    /// a `ValueError`.
    fn poses(&self, q: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<f64>>> {
        let a = crate::files::float_array(q, 2, "q (frames, coordinates)")?;
        let ro = a.readonly();
        let v = ro.as_array();
        let k = v.shape()[1];
        if k != self.inner.nq() {
            return Err(PyValueError::new_err(format!(
                "coordinates must have shape (frames, {}) for model '{}', got {:?}",
                self.inner.nq(),
                self.inner.name(),
                v.shape()
            )));
        }
        Ok(v.outer_iter().map(|r| r.iter().copied().collect()).collect())
    }

    /// Run `f` on every pose in parallel with a per-worker workspace; rows
    /// of `width` values each.
    fn per_pose<F>(&self, py: Python<'_>, poses: Vec<Vec<f64>>, width: usize, f: F) -> PyResult<Vec<f64>>
    where
        F: Fn(&Workspace, &mut PathWorkspace, &mut [f64]) + Sync,
    {
        let model = &self.inner;
        let out = py.detach(|| {
            let mut out = vec![0.0; poses.len() * width];
            let r: Result<(), sinew_model::ModelError> = out.par_chunks_mut(width.max(1)).zip(poses.par_iter()).try_for_each_init(
                || (Workspace::new(model), PathWorkspace::new()),
                |(ws, pw), (row, q)| {
                    ws.forward_kinematics(model, q)?;
                    f(ws, pw, row);
                    Ok(())
                },
            );
            r.map(|_| out)
        });
        out.map_err(|e| errors::model(py, &e))
    }
}

fn motion_type_name(m: MotionType) -> &'static str {
    match m {
        MotionType::Rotational => "rotational",
        MotionType::Translational => "translational",
        MotionType::Coupled => "coupled",
    }
}

#[pymethods]
impl PyModel {
    /// Load an OpenSim model (4.x, 3.0 and 1.x layouts).
    #[staticmethod]
    #[pyo3(signature = (path, allow_unsupported=false))]
    fn load(py: Python<'_>, path: PathBuf, allow_unsupported: bool) -> PyResult<Self> {
        let m = py.detach(|| sinew_io::osim::load_with(&path, &sinew_io::osim::LoadOptions { allow_unsupported })).map_err(|e| errors::io(py, &e))?;
        Ok(Self::new(m, Some(path), allow_unsupported))
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }
    /// The file the model was loaded from (None for a model made in memory).
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }
    #[getter]
    fn coordinate_names(&self) -> Vec<String> {
        self.inner.coordinates().iter().map(|c| c.name.clone()).collect()
    }
    /// `(nq, 2)` ranges, rad or m.
    #[getter]
    fn coordinate_ranges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f64> = self.inner.coordinates().iter().flat_map(|c| c.range).collect();
        Ok(PyArray1::from_vec(py, flat).reshape([self.inner.nq(), 2])?.into_any())
    }
    /// `rotational`, `translational` or `coupled` per coordinate.
    #[getter]
    fn motion_types(&self) -> Vec<&'static str> {
        self.inner.coordinates().iter().map(|c| motion_type_name(c.motion_type)).collect()
    }
    /// Default pose (rad, m).
    #[getter]
    fn default_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.default_q())
    }
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.inner.bodies().iter().map(|b| b.name.clone()).collect()
    }
    #[getter]
    fn marker_names(&self) -> Vec<String> {
        self.inner.markers().iter().map(|m| m.name.clone()).collect()
    }
    /// Names of the force elements with a path (muscles, path actuators,
    /// path springs, ligaments), force-set order.
    #[getter]
    fn path_names(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        Ok(self.paths(py)?.iter().map(|p| p.name().to_string()).collect())
    }
    #[getter]
    fn total_mass_kg(&self) -> f64 {
        self.inner.total_mass_kg()
    }
    /// Elements left out when the model was loaded with `allow_unsupported`.
    #[getter]
    fn dropped(&self) -> Vec<String> {
        self.inner.dropped().iter().map(|d| d.to_string()).collect()
    }

    /// A summary: name, counts, mass and per-coordinate details.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.inner;
        let d = PyDict::new(py);
        d.set_item("name", m.name())?;
        d.set_item("path", self.path.as_ref().map(|p| p.display().to_string()))?;
        d.set_item("bodies", m.bodies().len())?;
        d.set_item("joints", m.joints().len())?;
        d.set_item("coordinates", m.nq())?;
        d.set_item("markers", m.markers().len())?;
        d.set_item("forces", m.forces().len())?;
        d.set_item("paths", self.paths(py)?.len())?;
        d.set_item("coupler_constraints", m.couplers().len())?;
        d.set_item("total_mass_kg", m.total_mass_kg())?;
        d.set_item("gravity", [m.gravity().x, m.gravity().y, m.gravity().z])?;
        d.set_item("dropped", self.dropped())?;
        Ok(d)
    }

    fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.inner.coordinate_index(name).map(CoordIndex::get)
    }
    fn body_index(&self, name: &str) -> Option<usize> {
        self.inner.body_index(name).map(BodyIndex::get)
    }
    fn marker_index(&self, name: &str) -> Option<usize> {
        self.inner.marker_index(name)
    }

    /// Marker positions in ground, `(n, markers, 3)` m, for poses `(n, nq)`.
    fn marker_positions<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let poses = self.poses(q)?;
        let n = poses.len();
        let nm = self.inner.markers().len();
        let model = self.inner.clone();
        let out = self.per_pose(py, poses, 3 * nm, move |ws, _, row| {
            for (k, mk) in model.markers().iter().enumerate() {
                let p = ws.point_in_ground(mk.body, &mk.location_m);
                row[3 * k..3 * k + 3].copy_from_slice(&[p.x, p.y, p.z]);
            }
        })?;
        Ok(PyArray1::from_vec(py, out).reshape([n, nm, 3])?.into_any())
    }

    /// Body poses in ground as 4×4 homogeneous transforms `(n, bodies, 4, 4)`
    /// (`v_ground = R v_body + p`), ground included (body 0).
    fn body_transforms<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let poses = self.poses(q)?;
        let n = poses.len();
        let nb = self.inner.bodies().len();
        let out = self.per_pose(py, poses, 16 * nb, |ws, _, row| {
            for (b, x) in ws.x_gb.iter().enumerate() {
                let r = x.rotation.to_rotation_matrix();
                let t = &x.translation.vector;
                let m = &mut row[16 * b..16 * b + 16];
                for i in 0..3 {
                    for j in 0..3 {
                        m[4 * i + j] = r[(i, j)];
                    }
                    m[4 * i + 3] = t[i];
                }
                m[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
            }
        })?;
        Ok(PyArray1::from_vec(py, out).reshape([n, nb, 4, 4])?.into_any())
    }

    /// Path (musculotendon) lengths `(n, paths)` m, in `path_names` order.
    fn path_lengths<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let poses = self.poses(q)?;
        let paths = self.paths(py)?;
        let n = poses.len();
        let np = paths.len();
        let out = self.per_pose(py, poses, np, |ws, pw, row| {
            for (k, p) in paths.iter().enumerate() {
                row[k] = p.update(ws, pw);
            }
        })?;
        Ok(PyArray1::from_vec(py, out).reshape([n, np])?.into_any())
    }

    /// Moment arms `(n, paths, nq)` m or dimensionless (OpenSim 4.6's
    /// `computeMomentArm` convention, every coordinate treated as
    /// independent), or `(n, paths)` about one coordinate when `coordinate`
    /// is given.
    #[pyo3(signature = (q, coordinate=None))]
    fn moment_arms<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, coordinate: Option<&str>) -> PyResult<Bound<'py, PyAny>> {
        let poses = self.poses(q)?;
        let only = match coordinate {
            None => None,
            Some(c) => {
                Some(self.inner.coordinate_index(c).ok_or_else(|| PyKeyError::new_err(format!("model '{}' has no coordinate '{c}'", self.inner.name())))?)
            }
        };
        let paths = self.paths(py)?;
        let n = poses.len();
        let np = paths.len();
        let nq = self.inner.nq();
        let model = self.inner.clone();
        let width = if only.is_some() { np } else { np * nq };
        let out = self.per_pose(py, poses, width, move |ws, pw, row| {
            let mut r = vec![0.0; nq];
            for (k, p) in paths.iter().enumerate() {
                p.update(ws, pw);
                p.moment_arms(&model, ws, pw, MomentArmConvention::OpenSim, &mut r);
                match only {
                    Some(c) => row[k] = r[c],
                    None => row[k * nq..(k + 1) * nq].copy_from_slice(&r),
                }
            }
        })?;
        let a = PyArray1::from_vec(py, out);
        Ok(if only.is_some() { a.reshape([n, np])?.into_any() } else { a.reshape([n, np, nq])?.into_any() })
    }

    /// A copy scaled by per-body factors `{body: (sx, sy, sz)}` (OpenSim's
    /// ScaleTool with a manual ScaleSet: frames, mass centres, markers,
    /// paths, wrap objects, inertias; muscle optimal fibre and tendon slack
    /// lengths rescaled with their path lengths). `mass_kg` scales every mass
    /// to that total; `preserve_mass_distribution` keeps the masses.
    #[pyo3(signature = (factors, mass_kg=None, preserve_mass_distribution=false, name=None))]
    fn scaled(
        &self,
        py: Python<'_>,
        factors: &Bound<'_, PyAny>,
        mass_kg: Option<f64>,
        preserve_mass_distribution: bool,
        name: Option<String>,
    ) -> PyResult<Self> {
        use sinew_scale::{ManualScale, ModelScalerOptions, ScaleModelOptions, ScalingStep};
        // `{body: (sx, sy, sz)}` or `[(body, (sx, sy, sz)), ...]`.
        let items = match factors.cast::<PyDict>() {
            Ok(d) => d.items().into_any(),
            Err(_) => factors.clone(),
        };
        let factors: Vec<(String, [f64; 3])> =
            items.extract().map_err(|e| PyValueError::new_err(format!("factors: expected {{body: (sx, sy, sz)}} or [(body, (sx, sy, sz)), ...] ({e})")))?;
        let opts = sinew_scale::tool::ScaleToolOptions {
            model_name: name,
            scaler: Some(ModelScalerOptions {
                scaling_order: vec![ScalingStep::ManualScale],
                manual_scales: factors.into_iter().map(|(body, f)| ManualScale { body, factors: f.into(), apply: true, origin: "scaled()".into() }).collect(),
                scale: ScaleModelOptions { preserve_mass_distribution, subject_mass_kg: mass_kg },
                ..Default::default()
            }),
            placer: None,
        };
        let generic = &self.inner;
        let out = py
            .detach(|| {
                let input = sinew_scale::tool::ScaleToolInput { generic, marker_set: &[], scaler_trial: None, placer_trial: None };
                sinew_scale::tool::run(input, &opts).map(|o| o.model().clone())
            })
            .map_err(|e| errors::scale(py, &e))?;
        Ok(Self::new(out, None, self.allow_unsupported))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model('{}', {} bodies, {} coordinates, {} markers, {} forces)",
            self.inner.name(),
            self.inner.bodies().len(),
            self.inner.nq(),
            self.inner.markers().len(),
            self.inner.forces().len()
        )
    }
}
