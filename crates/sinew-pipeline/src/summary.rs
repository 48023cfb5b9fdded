//! The study summary table: one row per job with its status, timing and
//! summary numbers, as CSV; shard summaries merge into one.

use std::collections::BTreeSet;
use std::path::Path;

use crate::PipelineError;
use crate::batch::{JobOutcome, Outcome};

/// A summary table: fixed leading columns then the union of summary keys.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

const LEAD: [&str; 6] = ["job", "trial", "condition", "status", "seconds", "error"];

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

impl Summary {
    pub fn from_outcomes(outcomes: &[JobOutcome]) -> Self {
        let mut keys = BTreeSet::new();
        for o in outcomes {
            if let Outcome::Done(m) | Outcome::Skipped(m) = &o.outcome {
                keys.extend(m.summary.keys().cloned());
            }
        }
        let mut header: Vec<String> = LEAD.iter().map(|s| s.to_string()).collect();
        header.extend(keys.iter().cloned());
        let rows = outcomes
            .iter()
            .map(|o| {
                let (status, secs, err, m) = match &o.outcome {
                    Outcome::Done(m) => ("ok", format!("{:.3}", m.total_seconds), String::new(), Some(m)),
                    Outcome::Skipped(m) => ("ok (resumed)", format!("{:.3}", m.total_seconds), String::new(), Some(m)),
                    Outcome::Failed(e) => ("failed", String::new(), e.clone(), None),
                };
                let mut r = vec![o.job.name.clone(), o.job.trial.clone(), o.job.condition.clone().unwrap_or_default(), status.to_string(), secs, err];
                for k in &keys {
                    r.push(m.and_then(|m| m.summary.get(k)).map(|v| format!("{v}")).unwrap_or_default());
                }
                r
            })
            .collect();
        Self { header, rows }
    }

    pub fn to_csv(&self) -> String {
        let mut s = String::new();
        let line = |v: &[String]| v.iter().map(|x| csv_field(x)).collect::<Vec<_>>().join(",");
        s.push_str(&line(&self.header));
        s.push('\n');
        for r in &self.rows {
            s.push_str(&line(r));
            s.push('\n');
        }
        s
    }

    pub fn parse_csv(text: &str, file: &Path) -> Result<Self, PipelineError> {
        let mut lines = Vec::new();
        for (i, l) in text.lines().enumerate() {
            if l.trim().is_empty() {
                continue;
            }
            lines.push((i + 1, split_csv(l)));
        }
        let Some((_, header)) = lines.first().cloned() else {
            return Err(PipelineError::Input { file: file.to_path_buf(), msg: "empty summary".into() });
        };
        if header.first().map(String::as_str) != Some("job") {
            return Err(PipelineError::Input { file: file.to_path_buf(), msg: "not a Sinew summary (first column is not 'job')".into() });
        }
        let mut rows = Vec::new();
        for (ln, r) in lines.into_iter().skip(1) {
            if r.len() != header.len() {
                return Err(PipelineError::Input { file: file.to_path_buf(), msg: format!("line {ln}: {} fields, header has {}", r.len(), header.len()) });
            }
            rows.push(r);
        }
        Ok(Self { header, rows })
    }

    /// Combine summaries (e.g. of shards) into one, columns unioned, rows
    /// sorted by job name; a job present twice keeps its last row.
    pub fn merge(parts: &[Summary]) -> Self {
        let mut keys = BTreeSet::new();
        for p in parts {
            keys.extend(p.header.iter().skip(LEAD.len()).cloned());
        }
        let mut header: Vec<String> = LEAD.iter().map(|s| s.to_string()).collect();
        header.extend(keys.iter().cloned());
        let mut by_job = std::collections::BTreeMap::new();
        for p in parts {
            for r in &p.rows {
                let row: Vec<String> = header.iter().map(|h| p.header.iter().position(|x| x == h).map(|j| r[j].clone()).unwrap_or_default()).collect();
                by_job.insert(r[0].clone(), row);
            }
        }
        Self { header, rows: by_job.into_values().collect() }
    }
}

fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_and_merge() {
        let a = Summary {
            header: ["job", "trial", "condition", "status", "seconds", "error", "peak_hip_nm"].iter().map(|s| s.to_string()).collect(),
            rows: vec![vec!["b".into(), "b".into(), "".into(), "ok".into(), "1.0".into(), "".into(), "50".into()]],
        };
        let b = Summary {
            header: ["job", "trial", "condition", "status", "seconds", "error", "rms_n"].iter().map(|s| s.to_string()).collect(),
            rows: vec![vec!["a".into(), "a".into(), "".into(), "failed".into(), "".into(), "bad, \"file\"".into(), "".into()]],
        };
        let back = Summary::parse_csv(&b.to_csv(), Path::new("x.csv")).unwrap();
        assert_eq!(back, b);
        let m = Summary::merge(&[a, b]);
        assert_eq!(m.header.len(), 8);
        assert_eq!(m.rows[0][0], "a");
        assert_eq!(m.rows[1][6], "50");
    }
}

/// What a shard run records beside its summary (`shard_K_of_N.json`), so
/// `sinew merge` can check the set is complete and rebuild the study-level
/// report from the study file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShardInfo {
    /// The study file, absolute.
    pub study_file: std::path::PathBuf,
    pub shard: usize,
    pub of: usize,
    /// The jobs of this shard, in study order.
    pub jobs: Vec<String>,
}

impl ShardInfo {
    pub fn file_name(k: usize, n: usize) -> String {
        format!("shard_{k}_of_{n}.json")
    }

    pub fn write(&self, dir: &Path) -> Result<(), PipelineError> {
        let p = dir.join(Self::file_name(self.shard, self.of));
        let text = serde_json::to_string_pretty(self).map_err(|e| PipelineError::Output { file: p.clone(), msg: e.to_string() })?;
        sinew_io::write_atomic(&p, text.as_bytes()).map_err(|e| PipelineError::Output { file: p, msg: e.to_string() })
    }

    pub fn read(path: &Path) -> Result<Self, PipelineError> {
        let text = std::fs::read_to_string(path).map_err(|e| PipelineError::Input { file: path.to_path_buf(), msg: format!("cannot read: {e}") })?;
        serde_json::from_str(&text).map_err(|e| PipelineError::Input { file: path.to_path_buf(), msg: format!("not a shard record: {e}") })
    }
}

/// `summary_shard_K_of_N.csv` → (K, N).
pub fn shard_of_file_name(path: &Path) -> Option<(usize, usize)> {
    let name = path.file_name()?.to_str()?;
    let rest = name.strip_prefix("summary_shard_")?.strip_suffix(".csv")?;
    let (k, n) = rest.split_once("_of_")?;
    crate::study::parse_shard(&format!("{k}/{n}"))
}

/// Check that `files` are the shard summaries of one complete set (every
/// K of one N exactly once). Returns N. An incomplete set is an error
/// naming the missing shards.
pub fn check_shard_set(files: &[std::path::PathBuf]) -> Result<usize, PipelineError> {
    let first = files.first().ok_or_else(|| PipelineError::Input { file: ".".into(), msg: "no shard summaries given".into() })?;
    let mut n_all = None;
    let mut seen = BTreeSet::new();
    for f in files {
        let (k, n) = shard_of_file_name(f).ok_or_else(|| PipelineError::Input {
            file: f.clone(),
            msg: "not a shard summary: expected a file named summary_shard_K_of_N.csv (as `sinew run --shard K/N` writes)".into(),
        })?;
        match n_all {
            None => n_all = Some(n),
            Some(m) if m != n => {
                return Err(PipelineError::Input {
                    file: f.clone(),
                    msg: format!("shard {k} of {n} mixed with shards of {m}: give the summaries of one sharded run"),
                });
            }
            _ => {}
        }
        if !seen.insert(k) {
            return Err(PipelineError::Input { file: f.clone(), msg: format!("shard {k} of {n} is given twice") });
        }
    }
    let n = n_all.unwrap_or(1);
    let missing: Vec<String> = (1..=n).filter(|k| !seen.contains(k)).map(|k| k.to_string()).collect();
    if !missing.is_empty() {
        return Err(PipelineError::Input {
            file: first.parent().unwrap_or(Path::new(".")).to_path_buf(),
            msg: format!(
                "incomplete set of shards: shard(s) {} of {n} missing ({} of {n} given); run them, or merge only a complete set",
                missing.join(", "),
                seen.len()
            ),
        });
    }
    Ok(n)
}

#[cfg(test)]
mod shard_tests {
    use super::*;

    #[test]
    fn incomplete_shard_sets_are_refused_naming_the_missing_shards() {
        let f = |k: usize| std::path::PathBuf::from(format!("out/summary_shard_{k}_of_4.csv"));
        assert_eq!(check_shard_set(&[f(1), f(2), f(3), f(4)]).unwrap(), 4);
        let e = check_shard_set(&[f(1), f(3)]).unwrap_err().to_string();
        assert!(e.contains("shard(s) 2, 4 of 4 missing"), "{e}");
        assert!(check_shard_set(&[f(1), f(1), f(2), f(3), f(4)]).unwrap_err().to_string().contains("twice"));
        assert!(check_shard_set(&[std::path::PathBuf::from("summary.csv")]).is_err());
        let g = std::path::PathBuf::from("out/summary_shard_1_of_2.csv");
        assert!(check_shard_set(&[f(1), g]).unwrap_err().to_string().contains("mixed"));
    }
}
