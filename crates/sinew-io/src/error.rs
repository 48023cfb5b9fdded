//! The one error type of `sinew-io`. Every variant names the file and where
//! in it (line, or XML element path) the problem is, and what was expected.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    #[error("{}: cannot read: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{}: cannot write: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
    /// A text format problem at a 1-based line number.
    #[error("{}:{line}: {msg}", path.display())]
    Parse { path: PathBuf, line: usize, msg: String },
    /// An XML problem at an element, given as a path such as
    /// `OpenSimDocument/Model/JointSet/objects/CustomJoint[name=knee_r]`.
    #[error("{}: <{element}>: {msg}", path.display())]
    Xml { path: PathBuf, element: String, msg: String },
    /// A whole-file problem (e.g. a model that is not a tree).
    #[error("{}: {msg}", path.display())]
    Invalid { path: PathBuf, msg: String },
    /// The file's model is not a valid model (`ModelBuilder::build`: the
    /// bodies do not form a tree, an index out of range, …).
    #[error("{}: {source}", path.display())]
    Model { path: PathBuf, source: sinew_model::ModelError },
    /// A file Sinew refuses to read or write: not a regular file, too large,
    /// or an output that would replace an input.
    #[error("{}: {msg}", path.display())]
    Refused { path: PathBuf, msg: String },
    /// Model elements Sinew cannot simulate faithfully (each names its type,
    /// name and line); refused unless unsupported elements are allowed.
    #[error("{}: {} element(s) Sinew cannot simulate faithfully: {}; allow unsupported elements (--allow-unsupported, or allow_unsupported = true in a study's model) to run without them", path.display(), elements.len(), elements.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Unsupported { path: PathBuf, elements: Vec<sinew_model::Unsupported> },
    /// A setting given on the command line or in a study (not a file).
    #[error("{what}: {msg}")]
    Setting { what: String, msg: String },
}
