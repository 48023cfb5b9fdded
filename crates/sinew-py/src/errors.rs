//! Sinew's error enums as Python exceptions.
//!
//! Every exception derives from `sinew.SinewError` and carries `file`,
//! `line`, `element` (each `None` where the error has none) and `message`
//! (the full text). The typed variants of the Rust enums choose the class and
//! fill the fields; no message is parsed.

use std::path::Path;

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::{PyErr, create_exception};

create_exception!(sinew, SinewError, PyException, "Base class of every error Sinew raises.");
create_exception!(
    sinew,
    FileError,
    SinewError,
    "A file cannot be read or written, or is refused (not a regular file, too large, an output that would replace an input)."
);
create_exception!(sinew, FormatError, FileError, "A file's content is wrong: `line` (text formats) or `element` (XML) says where.");
create_exception!(
    sinew,
    UnsupportedError,
    SinewError,
    "The model has elements Sinew cannot simulate faithfully; pass allow_unsupported=True to run without them."
);
create_exception!(sinew, SettingError, SinewError, "A setting (an option or argument) is not valid.");
create_exception!(sinew, ModelError, SinewError, "The model cannot be built or evaluated.");
create_exception!(sinew, IkError, SinewError, "Inverse kinematics cannot be set up.");
create_exception!(sinew, IdError, SinewError, "Inverse dynamics cannot be run.");
create_exception!(sinew, SoError, SinewError, "Static optimisation cannot be run.");
create_exception!(sinew, ScaleError, SinewError, "Scaling cannot be run.");
create_exception!(sinew, StudyError, SinewError, "A study cannot be read or run.");

/// Where an error points.
#[derive(Default)]
struct At {
    file: Option<String>,
    line: Option<usize>,
    element: Option<String>,
}

fn at_file(path: &Path) -> At {
    At { file: Some(path.display().to_string()), ..At::default() }
}

fn raise<T: pyo3::PyTypeInfo>(py: Python<'_>, message: String, at: At) -> PyErr {
    let err = PyErr::new::<T, _>(message.clone());
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail short of
    // memory exhaustion, which Python reports by itself.
    let _ = value.setattr("file", at.file);
    let _ = value.setattr("line", at.line);
    let _ = value.setattr("element", at.element);
    let _ = value.setattr("message", message);
    err
}

pub fn io(py: Python<'_>, e: &sinew_io::IoError) -> PyErr {
    use sinew_io::IoError as E;
    let msg = e.to_string();
    match e {
        E::Read { path, .. } | E::Write { path, .. } | E::Refused { path, .. } => raise::<FileError>(py, msg, at_file(path)),
        E::Parse { path, line, .. } => raise::<FormatError>(py, msg, At { line: Some(*line), ..at_file(path) }),
        E::Xml { path, element, .. } => raise::<FormatError>(py, msg, At { element: Some(element.clone()), ..at_file(path) }),
        E::Invalid { path, .. } | E::Model { path, .. } => raise::<FormatError>(py, msg, at_file(path)),
        E::Unsupported { path, .. } => raise::<UnsupportedError>(py, msg, at_file(path)),
        E::Setting { .. } => raise::<SettingError>(py, msg, At::default()),
        _ => raise::<SinewError>(py, msg, At::default()),
    }
}

pub fn model(py: Python<'_>, e: &sinew_model::ModelError) -> PyErr {
    raise::<ModelError>(py, e.to_string(), At::default())
}

pub fn ik(py: Python<'_>, e: &sinew_ik::IkError) -> PyErr {
    match e {
        sinew_ik::IkError::Model(m) => model(py, m),
        sinew_ik::IkError::Unsupported { .. } => raise::<UnsupportedError>(py, e.to_string(), At::default()),
        _ => raise::<IkError>(py, e.to_string(), At::default()),
    }
}

pub fn ik_message(py: Python<'_>, message: String) -> PyErr {
    raise::<IkError>(py, message, At::default())
}

pub fn id(py: Python<'_>, e: &sinew_id::IdError) -> PyErr {
    use sinew_id::IdError as E;
    match e {
        E::Model(m) => model(py, m),
        E::Unsupported { .. } => raise::<UnsupportedError>(py, e.to_string(), At::default()),
        E::ExternalForceBody { file, line, force, .. } => raise::<FormatError>(
            py,
            e.to_string(),
            At { file: Some(file.clone()), line: Some(*line), element: Some(format!("ExternalForce name=\"{force}\"")) },
        ),
        _ => raise::<IdError>(py, e.to_string(), At::default()),
    }
}

pub fn so(py: Python<'_>, e: &sinew_so::SoError) -> PyErr {
    use sinew_so::SoError as E;
    match e {
        E::Unsupported { .. } => raise::<UnsupportedError>(py, e.to_string(), At::default()),
        E::Model(m) => model(py, m),
        E::Id(i) => id(py, i),
        E::Path(p) => path(py, p),
        _ => raise::<SoError>(py, e.to_string(), At::default()),
    }
}

pub fn path(py: Python<'_>, e: &sinew_muscle::path::PathError) -> PyErr {
    raise::<ModelError>(py, e.to_string(), At::default())
}

pub fn scale(py: Python<'_>, e: &sinew_scale::ScaleError) -> PyErr {
    use sinew_scale::ScaleError as E;
    match e {
        E::Ik(i) => ik(py, i),
        E::Path(p) => path(py, p),
        E::Model(m) => model(py, m),
        _ => raise::<ScaleError>(py, e.to_string(), At::default()),
    }
}

pub fn pipeline(py: Python<'_>, e: &sinew_pipeline::PipelineError) -> PyErr {
    use sinew_pipeline::PipelineError as E;
    match e {
        E::Study { file, .. } | E::Input { file, .. } | E::Output { file, .. } | E::Locked { file, .. } => {
            raise::<StudyError>(py, e.to_string(), at_file(file))
        }
        // The lower error keeps its own class (file, line, element).
        E::Io(i) => io(py, i),
        E::Model(m) => model(py, m),
        E::Ik(i) => ik(py, i),
        E::Id(i) => id(py, i),
        E::So(s) => so(py, s),
        E::Scale(s) => scale(py, s),
        E::Context { source, .. } => pipeline(py, source),
        _ => raise::<StudyError>(py, e.to_string(), At::default()),
    }
}

/// A scaling run's error: the file it names (setup, model, trial) with
/// `ScaleError`, the lower errors with their own classes.
pub fn scale_pipeline(py: Python<'_>, e: &sinew_pipeline::PipelineError) -> PyErr {
    use sinew_pipeline::PipelineError as E;
    match e {
        E::Study { file, .. } | E::Input { file, .. } | E::Output { file, .. } => raise::<ScaleError>(py, e.to_string(), at_file(file)),
        E::Context { source, .. } => scale_pipeline(py, source),
        E::Scale(s) => scale(py, s),
        _ => pipeline(py, e),
    }
}

pub fn setting(py: Python<'_>, message: String) -> PyErr {
    raise::<SettingError>(py, message, At::default())
}

pub fn exo(py: Python<'_>, e: &sinew_exo::ExoError) -> PyErr {
    use sinew_exo::ExoError as E;
    match e {
        E::Model(m) => model(py, m),
        E::Io(i) => io(py, i),
        E::Id(i) => id(py, i),
        E::Study { path, .. } => raise::<StudyError>(py, e.to_string(), at_file(path)),
        E::Write { path, .. } => raise::<FileError>(py, e.to_string(), at_file(path)),
        E::Parameter { .. } | E::ScaleFactors { .. } | E::MuscleGains { .. } | E::PassiveJointRange { .. } => {
            raise::<SettingError>(py, e.to_string(), At::default())
        }
        E::ForceColumns { file, line, .. } => raise::<FormatError>(py, e.to_string(), At { line: Some(*line), ..at_file(file) }),
        E::NoForceOnBody { file, .. } | E::FeetForces { file } | E::HeelStrikes { file, .. } => raise::<StudyError>(py, e.to_string(), at_file(file)),
        _ => raise::<StudyError>(py, e.to_string(), At::default()),
    }
}

pub fn add_to(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SinewError", py.get_type::<SinewError>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("FormatError", py.get_type::<FormatError>())?;
    m.add("UnsupportedError", py.get_type::<UnsupportedError>())?;
    m.add("SettingError", py.get_type::<SettingError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("IkError", py.get_type::<IkError>())?;
    m.add("IdError", py.get_type::<IdError>())?;
    m.add("SoError", py.get_type::<SoError>())?;
    m.add("ScaleError", py.get_type::<ScaleError>())?;
    m.add("StudyError", py.get_type::<StudyError>())?;
    Ok(())
}
