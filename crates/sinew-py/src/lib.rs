//! `sinew._sinew`: the native half of the `sinew` Python package.
//!
//! Thin bindings over the library crates: files through `sinew-io`, models
//! through `sinew-model`/`sinew-muscle`/`sinew-scale`, the stages through
//! `sinew-ik`, `sinew-id`, `sinew-so`, studies through `sinew-pipeline`.
//! Every computation runs with the GIL released; frames run in parallel
//! (rayon) where the stage allows. Arrays cross as numpy arrays built from
//! the result vectors without a further copy. The Python half
//! (`python/sinew`) adds the table classes, pandas/polars conversion and the
//! documented signatures.

use pyo3::prelude::*;

mod errors;
mod files;
mod model;
mod papers;
mod scale;
mod stages;
mod study;

#[pymodule]
fn _sinew(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::add_to(m)?;
    m.add_class::<model::PyModel>()?;
    m.add_function(wrap_pyfunction!(files::read_trc, m)?)?;
    m.add_function(wrap_pyfunction!(files::write_trc, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_storage, m)?)?;
    m.add_function(wrap_pyfunction!(files::write_storage, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_c3d, m)?)?;
    m.add_function(wrap_pyfunction!(files::write_c3d, m)?)?;
    m.add_function(wrap_pyfunction!(stages::ik, m)?)?;
    m.add_function(wrap_pyfunction!(stages::inverse_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(stages::static_optimization, m)?)?;
    m.add_function(wrap_pyfunction!(study::check_study, m)?)?;
    m.add_function(wrap_pyfunction!(study::run_study_in_process, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scale::scale, m)?)?;
    m.add_function(wrap_pyfunction!(papers::han_feng_zhu_report, m)?)?;
    m.add_function(wrap_pyfunction!(papers::upper_limb_arm_check, m)?)?;
    m.add_function(wrap_pyfunction!(papers::han_feng_zhu_data, m)?)?;
    m.add_function(wrap_pyfunction!(papers::upper_limb_arm_algebra, m)?)?;
    m.add_function(wrap_pyfunction!(papers::exo_study, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
