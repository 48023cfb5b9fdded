//! Helpers shared by the integration tests that read OpenSim's outputs.

use std::path::Path;

/// Measurement factors from OpenSim's log (`overall scale factor = …`).
pub fn log_factors(p: &Path) -> Vec<(String, f64)> {
    let text = std::fs::read_to_string(p).unwrap();
    let mut out = Vec::new();
    let mut name = String::new();
    for l in text.lines() {
        if let Some(r) = l.split("Measurement '").nth(1) {
            name = r.trim_end_matches('\'').to_string();
        }
        if let Some(v) = l.split("overall scale factor = ").nth(1) {
            out.push((name.clone(), v.trim().parse().unwrap()));
        }
    }
    out
}

/// Whether this run regenerates the committed reference files
/// (`SINEW_UPDATE_GOLDEN=1`; README, "Testing"). Without it no test writes
/// into the repository.
pub fn update_golden() -> bool {
    std::env::var_os("SINEW_UPDATE_GOLDEN").is_some_and(|v| v == "1")
}
