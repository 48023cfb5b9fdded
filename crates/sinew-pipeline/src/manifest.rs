//! Run manifests: everything needed to reproduce or trust one job's
//! results — input file hashes, the job's settings, Sinew's version, per
//! stage timings and solver statistics, and output file hashes.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::PipelineError;
use crate::study::Job;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileHash {
    pub path: PathBuf,
    pub sha256: String,
    pub bytes: u64,
}

/// What one stage did.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StageRecord {
    pub stage: String,
    pub seconds: f64,
    pub frames: usize,
    /// Solver statistics (e.g. `mean_iterations`, `max_marker_error_m`,
    /// `unconverged_frames`).
    pub stats: BTreeMap<String, f64>,
    pub warnings: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub sinew_version: String,
    pub job: String,
    pub trial: String,
    pub condition: Option<String>,
    /// SHA-256 of the job's settings (as JSON).
    pub settings_sha256: String,
    pub settings: serde_json::Value,
    pub inputs: Vec<FileHash>,
    pub outputs: Vec<FileHash>,
    pub stages: Vec<StageRecord>,
    /// Numbers for the study summary (peak moments, RMS forces, …).
    pub summary: BTreeMap<String, f64>,
    /// Model elements Sinew cannot simulate that were left out because the
    /// study's model allows it (`allow_unsupported = true`); each also
    /// appears in the headers of the output files it affects.
    #[serde(default)]
    pub unsupported_dropped: Vec<String>,
    pub total_seconds: f64,
    /// Seconds since the Unix epoch when the job finished.
    pub finished_unix_s: u64,
}

pub const MANIFEST_FILE: &str = "manifest.json";

/// SHA-256 of a file, streamed.
pub fn hash_file(path: &Path) -> Result<FileHash, PipelineError> {
    let mut f = std::fs::File::open(path).map_err(|e| PipelineError::Input { file: path.to_path_buf(), msg: format!("cannot open: {e}") })?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = f.read(&mut buf).map_err(|e| PipelineError::Input { file: path.to_path_buf(), msg: format!("cannot read: {e}") })?;
        if n == 0 {
            break;
        }
        bytes += n as u64;
        h.update(&buf[..n]);
    }
    Ok(FileHash { path: path.to_path_buf(), sha256: hex(&h.finalize()), bytes })
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

/// The job's settings as JSON and their hash.
pub fn settings_of(job: &Job) -> (serde_json::Value, String) {
    let v = serde_json::to_value(job).unwrap_or(serde_json::Value::Null);
    let text = serde_json::to_string(&v).unwrap_or_default();
    (v, hex(&Sha256::digest(text.as_bytes())))
}

/// Read a manifest if present and valid JSON.
pub fn read_manifest(dir: &Path) -> Option<Manifest> {
    let text = std::fs::read_to_string(dir.join(MANIFEST_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

/// True when `m` was made by this Sinew version from the same settings and
/// identical input files, so the job need not run again.
pub fn is_current(m: &Manifest, job: &Job) -> bool {
    if m.sinew_version != env!("CARGO_PKG_VERSION") || m.settings_sha256 != settings_of(job).1 {
        return false;
    }
    let inputs = job.inputs();
    if inputs.len() != m.inputs.len() {
        return false;
    }
    inputs.iter().zip(&m.inputs).all(|(p, h)| hash_file(p).map(|x| x.sha256 == h.sha256).unwrap_or(false))
}

/// True when every output file the manifest lists is still in `dir` with
/// the recorded size and SHA-256 (a changed or deleted result means the
/// job must run again).
pub fn outputs_intact(m: &Manifest, dir: &Path) -> bool {
    !m.outputs.is_empty()
        && m.outputs.iter().all(|h| {
            let p = dir.join(&h.path);
            p.parent() == Some(dir) && hash_file(&p).map(|x| x.sha256 == h.sha256 && x.bytes == h.bytes).unwrap_or(false)
        })
}
