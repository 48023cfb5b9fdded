//! `.trc`, `.mot`/`.sto` and `.c3d` through `sinew-io`, as numpy arrays.

use std::path::PathBuf;

use nalgebra::Vector3;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinew_io::storage::StorageTable;
use sinew_io::trc::{LengthUnit, MarkerTable};

use crate::errors;

/// `obj` as a float64 array of `ndim` dimensions: an array (or nested
/// sequence) of real numbers of any integer or floating dtype is converted,
/// anything else (strings, objects, complex, booleans, a wrong number of
/// dimensions) is a `ValueError` naming `what`. A C-contiguous float64 array
/// passes without a copy.
pub fn float_array<'py>(obj: &Bound<'py, PyAny>, ndim: usize, what: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let py = obj.py();
    let a = match obj.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let np = py.import("numpy")?;
            let a = np.call_method1("asarray", (obj,)).map_err(|e| PyValueError::new_err(format!("{what}: expected an array of numbers ({e})")))?;
            let dtype = a.getattr("dtype")?;
            let kind: String = dtype.getattr("kind")?.extract()?;
            if !matches!(kind.as_str(), "i" | "u" | "f") {
                return Err(PyValueError::new_err(format!("{what}: expected real numbers (float64), got an array of dtype {}", dtype.str()?)));
            }
            np.call_method1("ascontiguousarray", (a, "float64"))?.cast_into::<PyArrayDyn<f64>>().map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?
        }
    };
    let shape = a.readonly().as_array().shape().to_vec();
    if shape.len() != ndim {
        return Err(PyValueError::new_err(format!("{what}: expected a {ndim}-D array, got shape {shape:?}")));
    }
    Ok(a)
}

/// `[frame][marker]` positions as one `(n, m, 3)` array (no further copy).
pub fn positions_array<'py>(py: Python<'py>, rows: &[Vec<Vector3<f64>>], n_markers: usize) -> PyResult<Bound<'py, PyAny>> {
    let mut flat = Vec::with_capacity(rows.len() * n_markers * 3);
    for row in rows {
        for p in row {
            flat.extend_from_slice(&[p.x, p.y, p.z]);
        }
    }
    Ok(PyArray1::from_vec(py, flat).reshape([rows.len(), n_markers, 3])?.into_any())
}

/// `[row][column]` as one `(n, k)` array.
pub fn rows_array<'py>(py: Python<'py>, rows: &[Vec<f64>], k: usize) -> PyResult<Bound<'py, PyAny>> {
    let mut flat = Vec::with_capacity(rows.len() * k);
    for r in rows {
        if r.len() != k {
            return Err(PyValueError::new_err(format!("row of {} values where {k} were expected", r.len())));
        }
        flat.extend_from_slice(r);
    }
    Ok(PyArray1::from_vec(py, flat).reshape([rows.len(), k])?.into_any())
}

fn markers_dict<'py>(py: Python<'py>, t: MarkerTable) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("values", positions_array(py, &t.positions_m, t.marker_names.len())?)?;
    d.set_item("times", PyArray1::from_vec(py, t.times_s))?;
    d.set_item("labels", t.marker_names)?;
    d.set_item("rate_hz", t.header.data_rate_hz)?;
    d.set_item("units", t.header.units.as_str())?;
    d.set_item("warnings", t.warnings)?;
    Ok(d)
}

pub fn storage_dict<'py>(py: Python<'py>, t: StorageTable) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("values", rows_array(py, &t.data, t.labels.len())?)?;
    d.set_item("times", PyArray1::from_vec(py, t.time_s))?;
    d.set_item("labels", t.labels)?;
    d.set_item("name", t.name)?;
    d.set_item("in_degrees", t.in_degrees)?;
    d.set_item("header", t.header_lines)?;
    Ok(d)
}

/// Read a `.trc` file: positions in metres.
#[pyfunction]
#[pyo3(signature = (path, allow_ragged=false))]
pub fn read_trc<'py>(py: Python<'py>, path: PathBuf, allow_ragged: bool) -> PyResult<Bound<'py, PyDict>> {
    let t = py.detach(|| sinew_io::trc::read_with(&path, &sinew_io::trc::TrcOptions { allow_ragged })).map_err(|e| errors::io(py, &e))?;
    markers_dict(py, t)
}

/// Marker positions `(n, m, 3)` (m) and times `(n,)` as a `MarkerTable`.
pub fn marker_table(times: &PyReadonlyArray1<f64>, labels: Vec<String>, values: &PyReadonlyArray3<f64>, rate_hz: f64) -> PyResult<MarkerTable> {
    let v = values.as_array();
    let (n, m, three) = v.dim();
    if three != 3 || m != labels.len() || times.len()? != n {
        return Err(PyValueError::new_err(format!(
            "marker values must have shape (frames, markers, 3) = ({}, {}, 3), got {:?}",
            times.len()?,
            labels.len(),
            v.shape()
        )));
    }
    let rows = (0..n).map(|i| (0..m).map(|j| Vector3::new(v[[i, j, 0]], v[[i, j, 1]], v[[i, j, 2]])).collect()).collect();
    Ok(MarkerTable::new(labels, times.as_array().to_vec(), rows, rate_hz))
}

/// Write a `.trc` file (atomically) from positions in metres.
#[pyfunction]
#[pyo3(signature = (path, times, labels, values, rate_hz, units="mm"))]
pub fn write_trc(
    py: Python<'_>,
    path: PathBuf,
    times: PyReadonlyArray1<f64>,
    labels: Vec<String>,
    values: PyReadonlyArray3<f64>,
    rate_hz: f64,
    units: &str,
) -> PyResult<()> {
    let units = LengthUnit::parse(units).ok_or_else(|| PyValueError::new_err(format!("units '{units}': expected mm, cm or m")))?;
    let table = marker_table(&times, labels, &values, rate_hz)?;
    py.detach(|| sinew_io::trc::write(&path, &table, units)).map_err(|e| errors::io(py, &e))
}

/// Read a `.mot`/`.sto` file as written (no unit conversion).
#[pyfunction]
pub fn read_storage<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let t = py.detach(|| sinew_io::storage::read(&path)).map_err(|e| errors::io(py, &e))?;
    storage_dict(py, t)
}

/// A `StorageTable` from arrays.
pub fn storage_table(
    name: String,
    times: &PyReadonlyArray1<f64>,
    labels: Vec<String>,
    values: &PyReadonlyArray2<f64>,
    in_degrees: Option<bool>,
    header: Vec<String>,
) -> PyResult<StorageTable> {
    let v = values.as_array();
    let (n, k) = v.dim();
    if k != labels.len() || times.len()? != n {
        return Err(PyValueError::new_err(format!("values must have shape (rows, labels) = ({}, {}), got {:?}", times.len()?, labels.len(), v.shape())));
    }
    let data = v.outer_iter().map(|r| r.to_vec()).collect();
    let mut t = StorageTable::new(name, in_degrees.unwrap_or(false), labels, times.as_array().to_vec(), data);
    t.in_degrees = in_degrees;
    t.header_lines = header;
    Ok(t)
}

/// Write a `.mot`/`.sto` file (atomically).
#[pyfunction]
#[pyo3(signature = (path, times, labels, values, name="", in_degrees=None, header=Vec::new()))]
#[allow(clippy::too_many_arguments)]
pub fn write_storage(
    py: Python<'_>,
    path: PathBuf,
    times: PyReadonlyArray1<f64>,
    labels: Vec<String>,
    values: PyReadonlyArray2<f64>,
    name: &str,
    in_degrees: Option<bool>,
    header: Vec<String>,
) -> PyResult<()> {
    let t = storage_table(name.to_string(), &times, labels, &values, in_degrees, header)?;
    py.detach(|| sinew_io::storage::write(&path, &t)).map_err(|e| errors::io(py, &e))
}

/// Read a `.c3d` file: markers (m) and the ground reactions of its force
/// plates as a storage table (`ground_force_*` columns, OpenSim's layout).
#[pyfunction]
#[pyo3(signature = (path, min_vertical_force_n=10.0))]
pub fn read_c3d<'py>(py: Python<'py>, path: PathBuf, min_vertical_force_n: f64) -> PyResult<Bound<'py, PyDict>> {
    let (trial, grf) = py
        .detach(|| {
            sinew_io::c3d::read(&path).map(|t| {
                let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                let g = sinew_io::c3d::grf_table(&t, &name, min_vertical_force_n);
                (t, g)
            })
        })
        .map_err(|e| errors::io(py, &e))?;
    let d = PyDict::new(py);
    d.set_item("markers", markers_dict(py, trial.markers)?)?;
    d.set_item("forces", storage_dict(py, grf)?)?;
    d.set_item("rate_hz", trial.point_rate_hz)?;
    d.set_item("n_plates", trial.plates.len())?;
    let corners: Vec<f64> = trial.plates.iter().flat_map(|p| p.corners_m.iter().flat_map(|c| [c.x, c.y, c.z])).collect();
    d.set_item("plate_corners", PyArray1::from_vec(py, corners).reshape([trial.plates.len(), 4, 3])?)?;
    Ok(d)
}

/// Write a `.c3d` file (atomically): markers `(n, m, 3)` m (NaN = gap) at
/// `rate_hz` from frame `first_frame`, in `units`, and force plates as type 1
/// plates: `corners (p, 4, 3)` m and `forces (n * analog_per_frame, 9 p)` in
/// the GRF layout of `read_c3d` (force N, centre of pressure m, free moment
/// N·m per plate, lab frame).
#[pyfunction]
#[pyo3(signature = (path, labels, values, rate_hz, first_frame=1, units="mm", corners=None, forces=None, analog_per_frame=1))]
#[allow(clippy::too_many_arguments)]
pub fn write_c3d(
    py: Python<'_>,
    path: PathBuf,
    labels: Vec<String>,
    values: PyReadonlyArray3<f64>,
    rate_hz: f64,
    first_frame: usize,
    units: &str,
    corners: Option<PyReadonlyArray3<f64>>,
    forces: Option<PyReadonlyArray2<f64>>,
    analog_per_frame: usize,
) -> PyResult<()> {
    let unit = LengthUnit::parse(units).ok_or_else(|| PyValueError::new_err(format!("units '{units}': expected mm, cm or m")))?;
    let v = values.as_array();
    let (n, m, three) = v.dim();
    if three != 3 || m != labels.len() {
        return Err(PyValueError::new_err(format!("marker values must have shape (frames, {}, 3), got {:?}", labels.len(), v.shape())));
    }
    let rows: Vec<Vec<Vector3<f64>>> = (0..n).map(|i| (0..m).map(|j| Vector3::new(v[[i, j, 0]], v[[i, j, 1]], v[[i, j, 2]])).collect()).collect();
    let plates = match (corners, forces) {
        (None, None) => Vec::new(),
        (Some(c), Some(f)) => {
            let (c, f) = (c.as_array(), f.as_array());
            let np = c.dim().0;
            if c.dim() != (np, 4, 3) || f.dim().1 != 9 * np || f.dim().0 != n * analog_per_frame.max(1) {
                return Err(PyValueError::new_err(format!(
                    "plates: corners must have shape (plates, 4, 3) and forces (frames × analog_per_frame, 9 × plates) = ({}, {}), got {:?} and {:?}",
                    n * analog_per_frame.max(1),
                    9 * np,
                    c.shape(),
                    f.shape()
                )));
            }
            let col =
                |k: usize, j: usize| -> Vec<Vector3<f64>> { f.outer_iter().map(|r| Vector3::new(r[9 * k + j], r[9 * k + j + 1], r[9 * k + j + 2])).collect() };
            (0..np)
                .map(|k| sinew_io::c3d_write::PlateData {
                    corners_m: [0, 1, 2, 3].map(|i| Vector3::new(c[[k, i, 0]], c[[k, i, 1]], c[[k, i, 2]])),
                    force_n: col(k, 0),
                    cop_m: col(k, 3),
                    torque_nm: col(k, 6),
                })
                .collect()
        }
        _ => return Err(PyValueError::new_err("plates: give both the plate corners and the forces, or neither")),
    };
    let data = sinew_io::c3d_write::C3dData {
        labels: &labels,
        positions_m: &rows,
        rate_hz,
        first_frame,
        units: (unit.as_str(), unit.per_metre()),
        plates: &plates,
        analog_per_frame: analog_per_frame.max(1),
    };
    py.detach(|| sinew_io::c3d_write::write(&path, &data)).map_err(|e| errors::io(py, &e))
}
