//! `sinew id-study`: inverse dynamics of an unloaded and a loaded condition,
//! side by side.
//!
//! ```text
//! sinew id-study --setup SETUP_ID.xml --payload torso:20:-0.15,0.25,0:0.25,0.15,0.3 --out-dir DIR
//!                [--loaded-setup SETUP_ID_LOADED.xml] [--columns C1,C2,...]
//!                [--gait-cycle FORCE] [--grf-threshold-n 20]
//! ```
//!
//! Conditions:
//!
//! * `unloaded`: the setup as it is;
//! * with `--loaded-setup` (a recording made under load, with its own
//!   ground reactions): `loaded (recorded GRF)`, the payloads merged into
//!   that setup's model;
//! * otherwise, with `--payload` on the unloaded recording:
//!   `loaded (measured GRF)` — the physics of ID with unloaded ground
//!   reactions: only the joints between the payload and the pelvis and the
//!   pelvis residuals change, the leg torques cannot — and
//!   `loaded (ESTIMATED GRF)`, the measured ground reactions plus the
//!   payload's weight and inertial force shared between the feet by their
//!   vertical force (centres of pressure unchanged; see `sinew_id::payload`).
//!
//! Writes into `DIR`: `<condition>_ID.sto` per condition, `curves.csv`
//! (torque curves side by side; on the gait-cycle axis with `--gait-cycle`,
//! from the first heel strike of that external force to the next, found
//! where its vertical force rises through `--grf-threshold-n`), `peaks.csv`,
//! `torques.svg`, `torques.png` and `notes.txt`.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use sinew_id::comparison::{self, Axis, Condition};
use sinew_id::payload::{LoadedGrfEstimate, Payload};

#[derive(Args, Debug)]
pub struct IdStudyArgs {
    /// ID setup of the unloaded trial.
    #[arg(long)]
    pub setup: PathBuf,
    /// ID setup of a trial recorded under load (its own ground reactions).
    #[arg(long)]
    pub loaded_setup: Option<PathBuf>,
    /// Payload BODY:MASS_KG:X,Y,Z[:IXX,IYY,IZZ] (repeatable).
    #[arg(long, allow_hyphen_values = true)]
    pub payload: Vec<String>,
    /// Columns to compare, comma separated (default: hip_flexion, knee_angle,
    /// ankle_angle and lumbar_extension moments present in the model).
    #[arg(long, value_delimiter = ',')]
    pub columns: Vec<String>,
    /// Normalise to the gait cycle of this external force (e.g. `right`).
    #[arg(long)]
    pub gait_cycle: Option<String>,
    /// Vertical-force threshold for heel strikes, N.
    #[arg(long, default_value_t = 20.0)]
    pub grf_threshold_n: f64,
    /// Output folder.
    #[arg(long)]
    pub out_dir: PathBuf,
}

pub fn run(a: IdStudyArgs) -> anyhow::Result<()> {
    let payloads: Vec<Payload> = a.payload.iter().map(|s| Payload::parse(s)).collect::<Result<_, _>>()?;
    if payloads.is_empty() && a.loaded_setup.is_none() {
        bail!("give --payload BODY:MASS_KG:X,Y,Z[...] and/or --loaded-setup SETUP.xml for the loaded condition");
    }
    std::fs::create_dir_all(&a.out_dir).with_context(|| format!("cannot create {}", a.out_dir.display()))?;
    let mut notes = String::new();
    let mut conditions = Vec::new();
    let unloaded_setup = sinew_io::id_setup::read(&a.setup)?;
    let unloaded = sinew_pipeline::tools::load_id_setup(&unloaded_setup, &[], false)?;
    conditions.push(("unloaded".to_string(), unloaded.run()?));
    if let Some(ls) = &a.loaded_setup {
        let s = sinew_io::id_setup::read(ls)?;
        let loaded = sinew_pipeline::tools::load_id_setup(&s, &payloads, false)?;
        conditions.push(("loaded (recorded GRF)".to_string(), loaded.run()?));
        let _ = writeln!(notes, "loaded (recorded GRF): {} with its own ground reactions; payloads {:?}", ls.display(), a.payload);
    } else {
        let mut loaded = sinew_pipeline::tools::load_id_setup(&unloaded_setup, &payloads, false)?;
        conditions.push(("loaded (measured GRF)".to_string(), loaded.run()?));
        if loaded.loads.is_none() {
            bail!("{}: no external loads; the loaded-GRF estimate needs ground reactions", a.setup.display());
        }
        loaded.options.loaded_grf_estimate = Some(LoadedGrfEstimate::new(&loaded.model, &payloads)?);
        conditions.push(("loaded (ESTIMATED GRF)".to_string(), loaded.run()?));
        let _ = writeln!(
            notes,
            "loaded (measured GRF): payloads {:?} on the unloaded recording with its measured (unloaded) ground reactions. \
             The feet still push with the measured force, so ONLY the joints between the payload and the pelvis and the \
             pelvis residuals change; the leg torques are unchanged by construction.",
            a.payload
        );
        let _ = writeln!(
            notes,
            "loaded (ESTIMATED GRF): the measured ground reactions PLUS an ESTIMATE of the payload's weight and inertial \
             force, m (a_payload - g), shared between the feet in proportion to their measured vertical force, at the \
             measured centres of pressure. An estimate for unloaded recordings, not a measurement: it ignores the moment \
             of the payload force about the centres of pressure and any change of gait under load."
        );
    }
    for (name, r) in &conditions {
        for w in &r.warnings {
            eprintln!("WARNING [{name}]: {w}");
            let _ = writeln!(notes, "WARNING [{name}]: {w}");
        }
        let file = a.out_dir.join(format!("{}_ID.sto", slug(name)));
        sinew_io::storage::write(&file, &r.to_storage())?;
    }
    let columns: Vec<String> = if a.columns.is_empty() {
        let r = &conditions[0].1;
        let pick: Vec<String> =
            r.labels.iter().filter(|l| ["hip_flexion", "knee_angle", "ankle_angle", "lumbar_extension"].iter().any(|p| l.starts_with(p))).cloned().collect();
        if pick.is_empty() {
            bail!("no hip_flexion/knee_angle/ankle_angle/lumbar_extension columns; choose with --columns");
        }
        pick
    } else {
        a.columns.clone()
    };
    let axis = match &a.gait_cycle {
        None => Axis::Time,
        Some(f) => Axis::GaitCycle { force: f.clone(), threshold_n: a.grf_threshold_n },
    };
    let conds: Vec<Condition> = conditions.into_iter().map(|(name, result)| Condition { name, result }).collect();
    let cmp = comparison::compare(&conds, &columns, &axis)?;
    for (c, cy) in cmp.conditions.iter().zip(&cmp.cycles) {
        let _ = writeln!(notes, "gait cycle [{c}]: heel strikes at {:.4} s and {:.4} s", cy[0], cy[1]);
    }
    sinew_io::write_atomic(&a.out_dir.join("curves.csv"), cmp.curves_csv().as_bytes())?;
    let peaks = cmp.peaks();
    sinew_io::write_atomic(&a.out_dir.join("peaks.csv"), comparison::peaks_csv(&peaks, &cmp.x_label).as_bytes())?;
    sinew_io::write_atomic(&a.out_dir.join("notes.txt"), notes.as_bytes())?;

    let mut fig = sinew_plot::Figure::new("Inverse dynamics: unloaded vs loaded");
    for (j, col) in cmp.columns.iter().enumerate() {
        let unit = if col.ends_with("_moment") { "N·m" } else { "N" };
        let series = cmp
            .conditions
            .iter()
            .enumerate()
            .map(|(c, name)| {
                let mut s = sinew_plot::Series::new(name.clone(), cmp.x[c].clone(), cmp.y[c][j].clone());
                s.dashed = c > 0;
                s
            })
            .collect();
        fig.panels.push(sinew_plot::Panel {
            title: col.clone(),
            x_label: if cmp.x_label == "time_s" { "time (s)".into() } else { "gait cycle (%)".into() },
            y_label: unit.into(),
            series,
            hlines: vec![],
        });
    }
    fig.write_svg_png(&a.out_dir.join("torques"))?;
    print!("{notes}");
    println!("{:28} {:24} {:>10} {:>10}", "column", "condition", "peak |τ|", "change %");
    for p in &peaks {
        println!("{:28} {:24} {:10.2} {:>10}", p.column, p.condition, p.peak_abs, p.change_percent.map_or(String::new(), |c| format!("{c:+.1}")));
    }
    eprintln!("wrote curves.csv, peaks.csv, torques.svg, torques.png, notes.txt and *_ID.sto in {}", a.out_dir.display());
    Ok(())
}

fn slug(s: &str) -> String {
    let mut out = String::new();
    for ch in s.chars() {
        if ch.is_ascii_alphanumeric() {
            out.push(ch.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_string()
}
