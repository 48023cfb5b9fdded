//! `sinew motion`: a coordinates file (.mot) on a model's coordinates from a
//! range-of-motion spec.
//!
//! The spec is the `sinew-dh` ROM CSV (`joint,initial_deg,final_deg[,min_deg,
//! max_deg][,label]`), with `joint` a coordinate of the model. Every listed
//! coordinate moves from its initial to its final angle over `--duration`
//! seconds; coordinates not listed keep their default value; coordinates
//! driven by a CoordinateCouplerConstraint (e.g. the scapulohumeral rhythm of
//! `models/das3_simplified.osim`) are set from their independent coordinate.
//! The written file is in degrees for rotational coordinates (metres for
//! translational ones), `inDegrees=yes`, one column per model coordinate in
//! CoordinateSet order.
//!
//! Profiles, with `s = t / T`:
//! * `linear`: `q = q0 + (q1 − q0) s` — Han, Feng & Zhu's Tables 4–5 (the
//!   angle at 1 s, 3 s and 5 s is 20 %, 60 % and 100 % of the range, a
//!   constant rate over the 5 s movement);
//! * `cubic`, `quintic`, `minjerk`: rest-to-rest polynomials of `sinew-dh`
//!   (`3s² − 2s³`, `10s³ − 15s⁴ + 6s⁵`, the latter two identical at rest).
//!
//! ```text
//! sinew motion --model models/das3_simplified.osim --rom motions/brunnstrom/flexion_extension.csv \
//!     --duration 5 --rate 100 --profile linear --out flexion_extension.mot
//! ```

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use sinew_dh::trajectory::{plan, sample};
use sinew_dh::{Profile, RomSpec};
use sinew_io::storage::{self, StorageTable};
use sinew_model::MotionType;

#[derive(Args)]
pub struct MotionArgs {
    /// OpenSim model (.osim) whose coordinates the motion drives.
    #[arg(long)]
    pub model: PathBuf,
    /// Range-of-motion spec (CSV: joint,initial_deg,final_deg[,min_deg,max_deg][,label]); joint = coordinate name.
    #[arg(long)]
    pub rom: PathBuf,
    /// Movement duration, s.
    #[arg(long, default_value_t = 5.0)]
    pub duration: f64,
    /// Sample rate, Hz.
    #[arg(long, default_value_t = 100.0)]
    pub rate: f64,
    /// Time profile: linear (Han, Feng & Zhu, Tables 4–5), cubic, quintic or minjerk.
    #[arg(long, default_value = "linear")]
    pub profile: String,
    /// Output coordinates file (.mot).
    #[arg(long)]
    pub out: PathBuf,
}

/// Joint values `[frame][joint]` (rad) and times for a spec.
pub fn spec_motion(spec: &RomSpec, profile: &str, duration_s: f64, rate_hz: f64) -> anyhow::Result<(Vec<f64>, Vec<Vec<f64>>)> {
    if !(duration_s > 0.0 && duration_s.is_finite()) {
        bail!("duration must be a positive number of seconds, got {duration_s}");
    }
    if !(rate_hz > 0.0 && rate_hz.is_finite()) {
        bail!("rate must be a positive number of Hz, got {rate_hz}");
    }
    if profile.eq_ignore_ascii_case("linear") {
        let n = ((duration_s * rate_hz).round() as usize).max(1) + 1;
        let t: Vec<f64> = (0..n).map(|k| if k + 1 == n { duration_s } else { k as f64 * duration_s / (n - 1) as f64 }).collect();
        let rows = t
            .iter()
            .map(|&tk| {
                let s = tk / duration_s;
                spec.joints.iter().map(|j| j.initial_rad + (j.final_rad - j.initial_rad) * s).collect()
            })
            .collect();
        return Ok((t, rows));
    }
    let p: Profile = profile.parse()?;
    let trajs = plan(spec, p, duration_s)?;
    let s = sample(&trajs, rate_hz)?;
    let rows = (0..s.time_s.len()).map(|k| s.pos.iter().map(|j| j[k]).collect()).collect();
    Ok((s.time_s, rows))
}

pub fn run(a: MotionArgs) -> anyhow::Result<()> {
    let model = sinew_io::osim::load(&a.model).with_context(|| format!("loading {}", a.model.display()))?;
    let spec = RomSpec::load(&a.rom)?;
    let mut cols = Vec::new();
    for j in &spec.joints {
        let Some(c) = model.coordinate_index(&j.name) else {
            bail!("{}: joint '{}' is not a coordinate of {}", a.rom.display(), j.name, a.model.display());
        };
        if model.couplers().iter().any(|k| k.dependent == c) {
            bail!("{}: '{}' is driven by a coupler constraint; give its independent coordinate instead", a.rom.display(), j.name);
        }
        cols.push(c);
    }
    let (time_s, joint_rows) = spec_motion(&spec, &a.profile, a.duration, a.rate)?;
    let q0 = model.default_q();
    let mut data = Vec::with_capacity(time_s.len());
    for r in &joint_rows {
        let mut q = q0.clone();
        for (&c, &v) in cols.iter().zip(r) {
            q[c] = v;
        }
        model.apply_couplers(&mut q);
        let row = model.coordinates().iter().zip(&q).map(|(c, &v)| if c.motion_type == MotionType::Translational { v } else { v.to_degrees() }).collect();
        data.push(row);
    }
    let labels = model.coordinates().iter().map(|c| c.name.clone()).collect();
    let name = a.out.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "motion".into());
    let table = StorageTable::new(name, true, labels, time_s, data);
    storage::write(&a.out, &table)?;
    eprintln!("wrote {} frames of {} coordinates ({} profile, {} s) to {}", table.n_rows(), table.n_columns(), a.profile, a.duration, a.out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The linear profile reproduces Han, Feng & Zhu's Tables 4–5: the
    /// angles printed at 1 s and 3 s of the 5 s movements (2 decimals).
    #[test]
    fn linear_profile_matches_han_feng_zhu_tables_4_and_5() {
        let spec = RomSpec::parse_csv(
            "joint,initial_deg,final_deg\nplane_elv,0,91.3\nelbow_flexion,0,93.5\nshoulder_elv,-30.6,89.1\nflex,0,92.1\nelbow_only,0,91.5\n",
            "han_feng_zhu.csv",
        )
        .unwrap();
        let (t, rows) = spec_motion(&spec, "linear", 5.0, 100.0).unwrap();
        let at = |ts: f64| rows[t.iter().position(|x| (x - ts).abs() < 1e-9).unwrap()].iter().map(|v| v.to_degrees()).collect::<Vec<_>>();
        // Table 4 (shoulder) and Table 5 (elbow), rows "0-1" and "1-3" end values.
        let want_1s = [18.26, 18.7, -6.66, 18.42, 18.3];
        let want_3s = [54.78, 56.1, 41.22, 55.26, 54.9];
        for (got, want) in at(1.0).iter().zip(want_1s) {
            assert!((got - want).abs() < 0.005 + 1e-9, "1 s: {got} vs {want}");
        }
        for (got, want) in at(3.0).iter().zip(want_3s) {
            assert!((got - want).abs() < 0.005 + 1e-9, "3 s: {got} vs {want}");
        }
        let end = at(5.0);
        assert!((end[0] - 91.3).abs() < 1e-9 && (end[2] - 89.1).abs() < 1e-9);
        assert_eq!(t.len(), 501);
    }

    #[test]
    fn bad_arguments_are_errors() {
        let spec = RomSpec::parse_csv("joint,initial_deg,final_deg\na,0,10\n", "x.csv").unwrap();
        assert!(spec_motion(&spec, "linear", 0.0, 100.0).is_err());
        assert!(spec_motion(&spec, "linear", 5.0, -1.0).is_err());
        assert!(spec_motion(&spec, "sideways", 5.0, 100.0).is_err());
    }
}
