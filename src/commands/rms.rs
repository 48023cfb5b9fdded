//! `sinew rms`: RMS of muscle forces per muscle and per muscle group over a
//! time window (the measure Han, Feng & Zhu ranks movements by, its Table 8),
//! as CSV and Markdown.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

#[derive(Args)]
pub struct RmsArgs {
    /// Forces table (e.g. `<name>_StaticOptimization_force.sto`).
    #[arg(long)]
    pub forces: PathBuf,
    /// Muscle groups, TOML: `"upper arm" = ["BIClong", "TRIlong"]`.
    #[arg(long)]
    pub groups: Option<PathBuf>,
    #[arg(long, num_args = 2, value_names = ["T0", "T1"])]
    pub time: Option<Vec<f64>>,
    /// Writes `rms.csv` and `rms.md` here; prints the Markdown table.
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
}

/// RMS of each column over rows with `t0 ≤ t ≤ t1`.
pub fn column_rms(t: &[f64], labels: &[String], data: &[Vec<f64>], t0: f64, t1: f64) -> BTreeMap<String, f64> {
    let rows: Vec<&Vec<f64>> = t.iter().zip(data).filter(|(x, _)| **x >= t0 && **x <= t1).map(|(_, r)| r).collect();
    let n = rows.len().max(1) as f64;
    labels.iter().enumerate().map(|(j, l)| (l.clone(), (rows.iter().map(|r| r[j] * r[j]).sum::<f64>() / n).sqrt())).collect()
}

/// Group RMS = RMS over the group's muscles of their RMS forces, i.e. the
/// RMS of all the group's samples pooled.
pub fn group_rms(per: &BTreeMap<String, f64>, members: &[String]) -> Option<f64> {
    let v: Vec<f64> = members.iter().filter_map(|m| per.get(m).copied()).collect();
    (!v.is_empty()).then(|| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt())
}

pub fn run(a: RmsArgs) -> anyhow::Result<()> {
    let t = sinew_io::storage::read(&a.forces)?;
    let (t0, t1) = a.time.as_ref().map(|v| (v[0], v[1])).unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let per = column_rms(&t.time_s, &t.labels, &t.data, t0, t1);
    let groups: BTreeMap<String, Vec<String>> = match &a.groups {
        None => BTreeMap::new(),
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("{}: expected `\"group\" = [\"muscle\", …]` lines", p.display()))?
        }
    };
    let mut csv = String::from("kind,name,rms_force_n\n");
    let mut md = "| | RMS force (N) |\n|---|---|\n".to_string();
    for (g, members) in &groups {
        let missing: Vec<&String> = members.iter().filter(|m| !per.contains_key(*m)).collect();
        if !missing.is_empty() {
            eprintln!("warning: group '{g}': {} not in {}", missing.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", "), a.forces.display());
        }
        if let Some(v) = group_rms(&per, members) {
            let _ = writeln!(csv, "group,{g},{v}");
            let _ = writeln!(md, "| **{g}** | {v:.2} |");
        }
    }
    for (m, v) in &per {
        let _ = writeln!(csv, "muscle,{m},{v}");
        let _ = writeln!(md, "| {m} | {v:.2} |");
    }
    print!("{md}");
    if let Some(d) = &a.out_dir {
        sinew_io::write_atomic(&d.join("rms.csv"), csv.as_bytes())?;
        sinew_io::write_atomic(&d.join("rms.md"), md.as_bytes())?;
        eprintln!("wrote {}/rms.csv and rms.md", d.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_of_a_sine_and_a_constant() {
        // RMS of A sin over whole periods is A/√2; of a constant c it is |c|.
        let t: Vec<f64> = (0..1000).map(|i| i as f64 / 1000.0).collect();
        let data: Vec<Vec<f64>> = t.iter().map(|x| vec![10.0 * (2.0 * std::f64::consts::PI * x).sin(), -3.0]).collect();
        let labels = vec!["a".to_string(), "b".to_string()];
        let r = column_rms(&t, &labels, &data, f64::NEG_INFINITY, f64::INFINITY);
        assert!((r["a"] - 10.0 / 2f64.sqrt()).abs() < 1e-9);
        assert!((r["b"] - 3.0).abs() < 1e-12);
        let g = group_rms(&r, &labels).unwrap();
        assert!((g - ((50.0 + 9.0) / 2.0f64).sqrt()).abs() < 1e-9);
    }
}
