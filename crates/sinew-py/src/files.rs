//! `.trc`, `.mot`/`.sto` and `.c3d` through `sinew-io`, as numpy arrays.

use std::path::PathBuf;

use nalgebra::Vector3;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinew_io::storage::StorageTable;
use sinew_io::trc::{LengthUnit, MarkerTable};

use crate::errors;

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
    Ok(d)
}
