//! The `analyze` stage: OpenSim's AnalyzeTool analyses (see `sinew-analyze`)
//! on a job's IK motion, with its joint reactions from the job's static
//! optimisation forces (OpenSim's JointReaction with `forces_file`).
//!
//! ```toml
//! [analyze]
//! analyses = ["JointReaction", "BodyKinematics"]   # also MuscleAnalysis, Kinematics, ForceReporter
//! step = 1                                         # record every n-th frame (and the last)
//! accelerations = "forward-dynamics"               # OpenSim's AnalyzeTool; or "motion"
//! joint_reactions = [
//!     { joint = "knee_r", on = "child", in = "child" },   # OpenSim apply_on_bodies / express_in_frame
//!     { joint = "hip_r" },                                 # default: on the child, in ground
//! ]
//! ```
//!
//! Outputs are named as OpenSim names them
//! (`<trial>_JointReaction_ReactionLoads.sto`, …). The peak resultant force
//! and moment of each reaction go to the study summary, the force also in
//! body weights (the model's total mass times |g|).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use sinew_analyze::Accelerations;
use sinew_analyze::tool::{Analysis, AnalyzeOptions, AnalyzeResult, Common};
use sinew_id::external_loads::ExternalLoads;
use sinew_id::preprocess::PrepOptions;
use sinew_io::storage::StorageTable;
use sinew_model::{ForceElement, Model};

use crate::PipelineError;
use crate::check::{Finding, Severity};

/// The analyses the stage knows, by OpenSim class name.
pub const ANALYSES: [&str; 5] = ["JointReaction", "MuscleAnalysis", "BodyKinematics", "Kinematics", "ForceReporter"];

/// One entry of `joint_reactions`: OpenSim's `joint_names`,
/// `apply_on_bodies` and `express_in_frame`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReactionSpec {
    pub joint: String,
    /// `child` or `parent`.
    #[serde(default = "default_on")]
    pub on: String,
    /// `ground`, `child`, `parent` or a body name.
    #[serde(default = "default_in", rename = "in")]
    pub express_in: String,
}

fn default_on() -> String {
    "child".into()
}
fn default_in() -> String {
    "ground".into()
}

/// `[analyze]`: which analyses the `analyze` stage runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalyzeSpec {
    /// OpenSim class names, from [`ANALYSES`].
    pub analyses: Vec<String>,
    #[serde(default)]
    pub joint_reactions: Vec<ReactionSpec>,
    /// OpenSim `step_interval`.
    #[serde(default = "default_step")]
    pub step: usize,
    /// `forward-dynamics` (OpenSim's AnalyzeTool) or `motion`.
    #[serde(default = "default_accelerations")]
    pub accelerations: String,
}

fn default_step() -> usize {
    1
}
fn default_accelerations() -> String {
    "forward-dynamics".into()
}

impl AnalyzeSpec {
    /// Checks that need no model; the message names the key.
    pub fn validate(&self) -> Result<(), String> {
        if self.analyses.is_empty() {
            return Err(format!("[analyze] analyses = []: name at least one of {ANALYSES:?}"));
        }
        for a in &self.analyses {
            if !ANALYSES.contains(&a.as_str()) {
                return Err(format!("[analyze] analyses = [\"{a}\"]: unknown analysis (known: {ANALYSES:?})"));
            }
        }
        let jr = self.analyses.iter().any(|a| a == "JointReaction");
        if jr && self.joint_reactions.is_empty() {
            return Err(
                "[analyze] analyses includes \"JointReaction\" but joint_reactions is empty: add e.g. joint_reactions = [{ joint = \"knee_r\" }]".into()
            );
        }
        if !jr && !self.joint_reactions.is_empty() {
            return Err("[analyze] joint_reactions is given but analyses does not include \"JointReaction\"".into());
        }
        for (i, r) in self.joint_reactions.iter().enumerate() {
            if !["child", "parent"].contains(&r.on.to_ascii_lowercase().as_str()) {
                return Err(format!("[analyze] joint_reactions[{i}].on = '{}': expected \"child\" or \"parent\"", r.on));
            }
        }
        if self.step == 0 {
            return Err("[analyze] step = 0: expected 1 or more".into());
        }
        if !["forward-dynamics", "motion"].contains(&self.accelerations.as_str()) {
            return Err(format!("[analyze] accelerations = '{}': expected \"forward-dynamics\" or \"motion\"", self.accelerations));
        }
        Ok(())
    }

    /// The joint reactions take the SO forces.
    pub fn needs_so_forces(&self) -> bool {
        self.analyses.iter().any(|a| a == "JointReaction")
    }

    /// The analyses as `sinew-analyze` requests, the joint reactions with
    /// `so_forces` overriding the actuators.
    pub fn analyses(&self, so_forces: Option<&StorageTable>) -> Vec<Analysis> {
        let common = |name: &str| Common { name: name.into(), on: true, step_interval: self.step.max(1), in_degrees: true };
        self.analyses
            .iter()
            .map(|a| match a.as_str() {
                "JointReaction" => Analysis::JointReaction {
                    common: common(a),
                    forces: so_forces.cloned(),
                    reactions: self.joint_reactions.iter().map(|r| (r.joint.clone(), r.on.clone(), r.express_in.clone())).collect(),
                },
                "MuscleAnalysis" => {
                    Analysis::MuscleAnalysis { common: common(a), muscles: vec!["all".into()], coordinates: vec!["all".into()], compute_moments: true }
                }
                "BodyKinematics" => Analysis::BodyKinematics { common: common(a), bodies: vec!["all".into()], local_frame: false },
                "Kinematics" => Analysis::Kinematics { common: common(a), coordinates: vec!["all".into()] },
                _ => Analysis::ForceReporter { common: common(a) },
            })
            .collect()
    }
}

/// A job's `[analyze]` settings and the study file they come from (named
/// in pre-flight findings).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnalyzeJob {
    pub spec: AnalyzeSpec,
    pub study_file: PathBuf,
}

/// Pre-flight: every joint and frame of `joint_reactions` exists in `model`.
pub fn check(job: &AnalyzeJob, model: &Model) -> Vec<Finding> {
    let mut out = Vec::new();
    for (i, r) in job.spec.joint_reactions.iter().enumerate() {
        if let Err(e) = sinew_analyze::joint_reaction::ReactionRequest::resolve(model, &r.joint, &r.on, &r.express_in) {
            let key = if model.joint_index(&r.joint).is_none() { format!("joint = '{}'", r.joint) } else { format!("in = '{}'", r.express_in) };
            out.push(Finding { severity: Severity::Error, file: job.study_file.clone(), message: format!("[analyze] joint_reactions[{i}].{key}: {e}") });
        }
    }
    out
}

/// Peak resultant reaction of one joint.
#[derive(Debug, Clone, PartialEq)]
pub struct ReactionPeak {
    /// `<joint>_on_<body>` (magnitudes do not depend on the frame).
    pub label: String,
    pub force_n: f64,
    pub moment_nm: f64,
    /// `force_n` over the body weight.
    pub force_bw: f64,
}

/// Outputs of the stage.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeStageResult {
    pub result: AnalyzeResult,
    pub reaction_peaks: Vec<ReactionPeak>,
}

/// Run the analyses of `spec` as `sinew analyze` does on the same files:
/// `coordinates` as read from the job's IK output, `so_forces` as read from
/// its SO force file, the job's extra actuators, filter and time range.
/// Every output is checked finite.
#[allow(clippy::too_many_arguments)]
pub fn run(
    model: &Model,
    coordinates: &StorageTable,
    loads: Option<&ExternalLoads>,
    extra_forces: Vec<ForceElement>,
    so_forces: Option<&StorageTable>,
    spec: &AnalyzeSpec,
    name: &str,
    prep: PrepOptions,
) -> Result<AnalyzeStageResult, PipelineError> {
    let analyses = spec.analyses(so_forces);
    let opts = AnalyzeOptions {
        name: name.to_string(),
        prep,
        solve_for_equilibrium: true,
        accelerations: if spec.accelerations == "motion" { Accelerations::Motion } else { Accelerations::ForwardDynamics },
        extra_forces,
        replace_force_set: false,
    };
    let result = sinew_analyze::tool::run(model, coordinates, loads, &analyses, &opts)?;
    for o in &result.outputs {
        crate::finite::check_table(&format!("analyze {}", o.name), &o.table)
            .map_err(|msg| PipelineError::Output { file: PathBuf::from(format!("{}.sto", o.name)), msg })?;
    }
    let weight_n = model.total_mass_kg() * model.gravity().norm();
    let mut reaction_peaks = Vec::new();
    if let Some(t) = result.output(&format!("{name}_JointReaction_ReactionLoads")) {
        reaction_peaks = peaks(t, weight_n);
    }
    Ok(AnalyzeStageResult { result, reaction_peaks })
}

/// Outputs of fewer numbers than this, in all, are formatted on the
/// calling thread by [`write_outputs`].
const SERIAL_RENDER_NUMBERS: usize = 10_000;

/// Write every output table of `r` into `dir` as `<name>.sto` (the names
/// OpenSim gives them), each whole or not at all. The texts are formatted
/// on a few threads (most of the work); the files are then created one
/// after another, because creating and renaming files in one folder takes
/// that folder's lock and threads queueing for it only burn CPU. With
/// durable writes (`SINEW_FSYNC=1`) each file waits for its flush to the
/// disk, so then the files are written in parallel too.
pub fn write_outputs(r: &AnalyzeResult, dir: &std::path::Path) -> Result<(), PipelineError> {
    let paths: Vec<std::path::PathBuf> = r.outputs.iter().map(|o| dir.join(format!("{}.sto", o.name))).collect();
    let durable = sinew_io::files::durable_writes();
    // A single output, or a few small ones, is formatted here: starting
    // threads costs more than they save (gait2392 JointReaction, one file:
    // 0.2 ms saved; its analyses, 34 files: threads 0.5 ms faster).
    let numbers: usize = r.outputs.iter().map(|o| o.table.n_rows() * (o.table.labels.len() + 1)).sum();
    let threads = if durable {
        8
    } else if r.outputs.len() == 1 || numbers < SERIAL_RENDER_NUMBERS {
        1
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get()).min(4)
    }
    .min(r.outputs.len());
    if threads <= 1 && !durable {
        for (o, p) in r.outputs.iter().zip(&paths) {
            sinew_io::write_atomic(p, sinew_io::storage::render(p, &o.table)?.as_bytes())?;
        }
        return Ok(());
    }
    // The texts are formatted on the worker threads and written here in
    // the outputs' order as each one is ready, so writing overlaps the
    // formatting of the rest and a written text's memory serves the next
    // one. The first error in that order ends the writing (the files before
    // it are written), as one thread writing them in turn would.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let stop = std::sync::atomic::AtomicBool::new(false);
    let (tx, rx) = std::sync::mpsc::channel::<(usize, Result<Option<String>, PipelineError>)>();
    std::thread::scope(|s| {
        for _ in 0..threads {
            let tx = tx.clone();
            let (next, stop, paths) = (&next, &stop, &paths);
            s.spawn(move || {
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(o) = r.outputs.get(i) else {
                        return;
                    };
                    let text = sinew_io::storage::render(&paths[i], &o.table).map_err(PipelineError::from);
                    let res = match text {
                        Ok(t) if durable => sinew_io::write_atomic(&paths[i], t.as_bytes()).map(|()| None).map_err(PipelineError::from),
                        Ok(t) => Ok(Some(t)),
                        Err(e) => Err(e),
                    };
                    if tx.send((i, res)).is_err() {
                        return;
                    }
                }
            });
        }
        drop(tx);
        let mut ready = std::collections::BTreeMap::new();
        let mut want = 0;
        let result = (|| -> Result<(), PipelineError> {
            for (i, res) in &rx {
                ready.insert(i, res);
                while let Some(res) = ready.remove(&want) {
                    if let Some(text) = res? {
                        sinew_io::write_atomic(&paths[want], text.as_bytes())?;
                    }
                    want += 1;
                }
            }
            Ok(())
        })();
        if result.is_err() {
            stop.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        drop(rx);
        result
    })
}

/// Peak |F| and |M| of every reaction of a JointReaction table (columns
/// `<joint>_on_<body>_in_<frame>_fx … _mz`).
pub fn peaks(table: &StorageTable, weight_n: f64) -> Vec<ReactionPeak> {
    let mut out = Vec::new();
    for (c, l) in table.labels.iter().enumerate() {
        let Some(stem) = l.strip_suffix("_fx") else {
            continue;
        };
        if c + 5 >= table.labels.len() || table.labels[c + 5] != format!("{stem}_mz") {
            continue;
        }
        let label = match stem.rfind("_in_") {
            Some(k) => stem[..k].to_string(),
            None => stem.to_string(),
        };
        let norm = |r: &Vec<f64>, k: usize| (r[k] * r[k] + r[k + 1] * r[k + 1] + r[k + 2] * r[k + 2]).sqrt();
        let force_n = table.data.iter().map(|r| norm(r, c)).fold(0.0, f64::max);
        let moment_nm = table.data.iter().map(|r| norm(r, c + 3)).fold(0.0, f64::max);
        out.push(ReactionPeak { label, force_n, moment_nm, force_bw: force_n / weight_n });
    }
    out
}

/// The summary columns of the peaks.
pub fn summary_entries(peaks: &[ReactionPeak]) -> Vec<(String, f64)> {
    peaks
        .iter()
        .flat_map(|p| {
            [
                (format!("jr_peak_force_n_{}", p.label), p.force_n),
                (format!("jr_peak_force_bw_{}", p.label), p.force_bw),
                (format!("jr_peak_moment_nm_{}", p.label), p.moment_nm),
            ]
        })
        .collect()
}

/// The joint reaction peaks of every job that ran `JointReaction`, one row
/// per job and reaction, as a Markdown table; `None` when no job has any.
pub fn peaks_markdown(summary: &crate::summary::Summary) -> Option<String> {
    const P: &str = "jr_peak_force_n_";
    let labels: Vec<&str> = summary.header.iter().filter_map(|h| h.strip_prefix(P)).collect();
    let col = |k: String| summary.header.iter().position(|h| *h == k);
    let mut md = String::from("| job | reaction | peak force (N) | peak force (BW) | peak moment (N·m) |\n|---|---|---|---|---|\n");
    let mut any = false;
    for r in &summary.rows {
        for l in &labels {
            let get = |k: String| col(k).and_then(|j| r.get(j)).and_then(|v| v.parse::<f64>().ok());
            if let (Some(f), Some(bw), Some(m)) = (get(format!("{P}{l}")), get(format!("jr_peak_force_bw_{l}")), get(format!("jr_peak_moment_nm_{l}"))) {
                md.push_str(&format!("| {} | {l} | {f:.1} | {bw:.2} | {m:.1} |\n", r[0]));
                any = true;
            }
        }
    }
    any.then_some(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> Result<(), String> {
        let s: AnalyzeSpec = toml::from_str(text).map_err(|e| e.to_string())?;
        s.validate()
    }

    /// Outputs formatted on worker threads are written in their order, each
    /// the text `storage::render` gives; at the first output that cannot be
    /// written (a folder stands at its path) the writing stops with its
    /// error, the outputs before it written and none after it.
    #[test]
    fn outputs_are_written_in_order_up_to_the_first_failure() {
        let table = |k: usize| StorageTable {
            name: format!("t{k}"),
            version: Some(1),
            in_degrees: Some(false),
            header_lines: Vec::new(),
            labels: (0..40).map(|c| format!("c{c}")).collect(),
            time_label: "time".into(),
            time_s: (0..200).map(|r| r as f64 * 0.01).collect(),
            data: (0..200).map(|r| (0..40).map(|c| (r * 40 + c + k) as f64 * 0.123_456_789).collect()).collect(),
        };
        let r = AnalyzeResult {
            outputs: (0..12).map(|k| sinew_analyze::tool::Output { name: format!("out{k:02}"), analysis: 0, table: table(k) }).collect(),
            frames: 200,
            notes: Vec::new(),
        };
        assert!(r.outputs.iter().map(|o| o.table.n_rows() * (o.table.labels.len() + 1)).sum::<usize>() >= SERIAL_RENDER_NUMBERS);
        let dir = std::env::temp_dir().join(format!("sinew_write_outputs_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        write_outputs(&r, &dir).unwrap();
        for o in &r.outputs {
            let p = dir.join(format!("{}.sto", o.name));
            assert_eq!(std::fs::read_to_string(&p).unwrap(), sinew_io::storage::render(&p, &o.table).unwrap(), "{}", o.name);
        }
        let again = dir.join("again");
        std::fs::create_dir_all(again.join("out05.sto")).unwrap();
        let e = write_outputs(&r, &again).unwrap_err();
        assert!(e.to_string().contains("out05.sto"), "{e}");
        let written: Vec<bool> = (0..12).map(|k| again.join(format!("out{k:02}.sto")).is_file()).collect();
        assert_eq!(written, (0..12).map(|k| k < 5).collect::<Vec<_>>());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn validation_names_the_key() {
        assert!(spec("analyses = [\"JointReaction\"]\njoint_reactions = [{ joint = \"knee_r\", on = \"child\", in = \"child\" }]").is_ok());
        let e = spec("analyses = [\"JointReactions\"]").unwrap_err();
        assert!(e.contains("[analyze] analyses = [\"JointReactions\"]: unknown analysis"), "{e}");
        let e = spec("analyses = [\"JointReaction\"]").unwrap_err();
        assert!(e.contains("joint_reactions is empty"), "{e}");
        let e = spec("analyses = [\"JointReaction\"]\njoint_reactions = [{ joint = \"knee_r\", on = \"thigh\" }]").unwrap_err();
        assert!(e.contains("joint_reactions[0].on = 'thigh'"), "{e}");
        let e = spec("analyses = [\"Kinematics\"]\naccelerations = \"spline\"").unwrap_err();
        assert!(e.contains("accelerations = 'spline'"), "{e}");
    }

    #[test]
    fn peaks_are_row_maxima_of_the_resultants() {
        let labels = ["fx", "fy", "fz", "mx", "my", "mz", "px", "py", "pz"].map(|s| format!("knee_r_on_tibia_r_in_ground_{s}")).to_vec();
        let data = vec![
            vec![3.0, 4.0, 0.0, 0.0, 0.0, 2.0, 9.0, 9.0, 9.0],
            vec![0.0, 0.0, -12.0, 1.0, 2.0, 2.0, 0.0, 0.0, 0.0],
            vec![1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ];
        let t = StorageTable::new("r", false, labels, vec![0.0, 0.1, 0.2], data);
        let p = peaks(&t, 6.0);
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].label, "knee_r_on_tibia_r");
        assert_eq!(p[0].force_n, 12.0);
        assert_eq!(p[0].moment_nm, 3.0);
        assert_eq!(p[0].force_bw, 2.0);
    }

    #[test]
    fn peaks_table_has_a_row_per_job_and_reaction() {
        let header = [
            "job",
            "trial",
            "condition",
            "status",
            "seconds",
            "error",
            "jr_peak_force_bw_knee_r_on_tibia_r",
            "jr_peak_force_n_knee_r_on_tibia_r",
            "jr_peak_moment_nm_knee_r_on_tibia_r",
        ];
        let summary = crate::summary::Summary {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: vec![
                ["walk", "walk", "", "ok", "1.0", "", "2.5", "1800.26", "40.04"].iter().map(|s| s.to_string()).collect(),
                ["arm", "arm", "", "ok", "1.0", "", "", "", ""].iter().map(|s| s.to_string()).collect(),
            ],
        };
        let md = peaks_markdown(&summary).unwrap();
        assert_eq!(
            md,
            "| job | reaction | peak force (N) | peak force (BW) | peak moment (N·m) |\n|---|---|---|---|---|\n| walk | knee_r_on_tibia_r | 1800.3 | 2.50 | 40.0 |\n"
        );
        let none = crate::summary::Summary { header: header[..6].iter().map(|s| s.to_string()).collect(), rows: vec![] };
        assert!(peaks_markdown(&none).is_none());
    }
}
