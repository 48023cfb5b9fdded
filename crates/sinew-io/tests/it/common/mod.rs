//! Helpers shared by the sinew-io integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// A file in this crate's `tests/data/formats/` (see tests/data/SOURCES.md).
pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/formats").join(name)
}

pub fn text(name: &str) -> String {
    std::fs::read_to_string(data(name)).unwrap()
}

/// A fresh scratch path under cargo's per-crate temporary directory.
pub fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sinew-io-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{}-{name}", std::process::id()));
    let _ = std::fs::remove_file(&p);
    p
}

/// `|a - b| <= rel * max(|a|, |b|)`, or both NaN.
pub fn close(a: f64, b: f64, rel: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= rel * a.abs().max(b.abs())
}

/// Cells of a data line split naively (independent of the crate's parser).
pub fn naive_cells(line: &str) -> Vec<String> {
    line.trim_end_matches(['\r', '\n']).split('\t').map(|c| c.trim().to_string()).collect()
}

/// A file of the corrupt-input corpus, `crates/sinew-io/tests/corrupt/`
/// (see its README.md).
pub fn corrupt(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corrupt").join(name)
}
