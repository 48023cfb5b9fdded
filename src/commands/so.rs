//! `sinew so`: static optimisation from an OpenSim setup or from flags.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use sinew_id::preprocess::PrepOptions;
use sinew_so::qp::SoOptions;
use sinew_so::setup::LoadedSo;
use sinew_so::tool::SoToolOptions;

#[derive(Args)]
pub struct SoArgs {
    /// OpenSim AnalyzeTool setup with a StaticOptimization analysis.
    #[arg(long, conflicts_with_all = ["model", "coordinates"])]
    pub setup: Option<PathBuf>,
    #[arg(long, requires = "coordinates")]
    pub model: Option<PathBuf>,
    /// Coordinates (.mot/.sto).
    #[arg(long)]
    pub coordinates: Option<PathBuf>,
    /// OpenSim ExternalLoads XML (its datafile is found beside it).
    #[arg(long)]
    pub external_loads: Option<PathBuf>,
    /// Reserve/residual actuators (OpenSim ForceSet file); repeatable.
    #[arg(long)]
    pub actuators: Vec<PathBuf>,
    /// Add an unbounded reserve CoordinateActuator with this optimal force (N·m or N) on every free coordinate that has none.
    #[arg(long, value_name = "OPTIMAL_FORCE")]
    pub auto_reserves: Option<f64>,
    /// Low-pass cut-off for the coordinates, Hz.
    #[arg(long)]
    pub lowpass_hz: Option<f64>,
    #[arg(long, num_args = 2, value_names = ["T0", "T1"])]
    pub time: Option<Vec<f64>>,
    /// Cost exponent p of Σ|x|^p (OpenSim's activation_exponent).
    #[arg(long, default_value_t = 2.0)]
    pub exponent: f64,
    /// Read Thelen2003Muscle as Thelen2003Muscle_Deprecated (pre-4.0 OpenSim results).
    #[arg(long)]
    pub deprecated_thelen: bool,
    /// Output folder (default: the setup's results_directory, else ".").
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Not in OpenSim: count the muscles' passive fibre forces as known forces.
    #[arg(long)]
    pub include_passive: bool,
    /// Not in OpenSim: weight each muscle's activation cost by its volume (F0·l_opt).
    #[arg(long)]
    pub volume_weighted: bool,
    /// Not in OpenSim: match the joint moments in the least-squares sense with this weight per (N·m)² instead of exactly.
    #[arg(long, value_name = "W")]
    pub moment_matching: Option<f64>,
    /// Worker threads over frames (default: one per core). Results are identical for any count.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Name prefix of the output files (default: the setup's name, else the coordinates file stem).
    #[arg(long)]
    pub name: Option<String>,
    /// Run even when the input checks (degrees vs radians, ground reactions
    /// vs body weight, COP units, GRF time range) find errors.
    #[arg(long)]
    pub skip_check: bool,
    /// Run although the model has elements Sinew cannot simulate faithfully
    /// (refused by default); they are left out and listed in the output headers.
    #[arg(long)]
    pub allow_unsupported: bool,
}

pub fn run(a: SoArgs) -> anyhow::Result<()> {
    let (loaded, name, out_dir) = if let Some(s) = &a.setup {
        let setup = sinew_io::so_setup::read(s)?;
        // The input checks run on the tables as loaded (each file read once).
        let t = (setup.time_range_s[0].is_finite() || setup.time_range_s[1].is_finite()).then_some(setup.time_range_s);
        let checks = (!a.skip_check).then(|| a.time.as_ref().map(|t| [t[0], t[1]]).or(t));
        let (mut l, findings) = sinew_pipeline::tools::load_so_setup_checked(&setup, a.deprecated_thelen, a.allow_unsupported, checks)?;
        super::study::report_stage_findings(&findings)?;
        if let Some(t) = &a.time {
            l.options.prep.time_range_s = [t[0], t[1]];
        }
        (l, setup.name.clone(), a.out_dir.clone().unwrap_or(setup.results_directory.clone()))
    } else {
        let mp = a.model.as_ref().context("give --setup, or --model and --coordinates")?;
        let cp = a.coordinates.as_ref().context("--coordinates is required with --model")?;
        let model = sinew_io::osim::load_with(mp, &sinew_io::osim::LoadOptions { allow_unsupported: a.allow_unsupported })?;
        super::study::check_stage_inputs(
            &model,
            cp,
            a.external_loads.as_deref().map(|p| (p, p.parent().unwrap_or(std::path::Path::new(".")))),
            a.time.as_ref().map(|t| [t[0], t[1]]),
            a.skip_check,
        )?;
        let coordinates = sinew_io::storage::read(cp)?;
        let mut extra = Vec::new();
        for f in &a.actuators {
            extra.extend(sinew_io::osim::load_force_set(f, &model)?);
        }
        let loads = match &a.external_loads {
            None => None,
            Some(p) => {
                let spec = sinew_io::external_loads::read(p)?;
                let table = sinew_io::external_loads::read_data(&spec, p.parent().unwrap_or(std::path::Path::new(".")))?;
                Some(sinew_id::external_loads::ExternalLoads::new(&model, &spec, &table)?)
            }
        };
        let options = SoToolOptions {
            prep: PrepOptions {
                lowpass_hz: a.lowpass_hz,
                time_range_s: a.time.as_ref().map(|t| [t[0], t[1]]).unwrap_or([f64::NEG_INFINITY, f64::INFINITY]),
                accelerations_from_speed_spline: true,
                ..Default::default()
            },
            qp: SoOptions { exponent: a.exponent, ..Default::default() },
            extra_forces: extra,
            deprecated_thelen: a.deprecated_thelen,
            allow_unsupported: a.allow_unsupported,
            ..Default::default()
        };
        let name = a.name.clone().unwrap_or_else(|| cp.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "so".into()));
        (LoadedSo { model, coordinates, loads, options }, name, a.out_dir.clone().unwrap_or_else(|| PathBuf::from(".")))
    };
    let mut loaded = loaded;
    // No output may replace an input of the run.
    let mut inputs: Vec<(&str, &std::path::Path)> = Vec::new();
    for (what, p) in [("setup file", &a.setup), ("model", &a.model), ("coordinates", &a.coordinates), ("external loads", &a.external_loads)] {
        if let Some(p) = p {
            inputs.push((what, p.as_path()));
        }
    }
    for f in &a.actuators {
        inputs.push(("actuators", f.as_path()));
    }
    for kind in ["activation", "force"] {
        sinew_io::files::check_output_distinct(&out_dir.join(format!("{name}_StaticOptimization_{kind}.sto")), &inputs)?;
    }
    if let Some(f) = a.auto_reserves {
        let existing: Vec<sinew_model::ForceElement> = loaded.model.forces().iter().chain(&loaded.options.extra_forces).cloned().collect();
        let r = sinew_so::actuators::reserve_actuators(&loaded.model, &existing, f)?;
        println!("auto reserves: {} CoordinateActuator(s), optimal force {f}", r.len());
        loaded.options.extra_forces.extend(r);
    }
    loaded.options.threads = a.threads.map(|n| n.clamp(1, sinew_pipeline::batch::MAX_THREADS));
    loaded.options.include_passive_fiber_force = a.include_passive;
    loaded.options.volume_weighted = a.volume_weighted;
    loaded.options.qp.moment_matching_weight = a.moment_matching;
    for (on, what) in [
        (a.include_passive, "passive fibre forces included"),
        (a.volume_weighted, "volume-weighted cost"),
        (a.moment_matching.is_some(), "moment matching (least squares)"),
    ] {
        if on {
            eprintln!("note: option not in OpenSim: {what}; results differ from OpenSim's SO by design");
        }
    }
    let t0 = std::time::Instant::now();
    let r = loaded.run()?;
    let secs = t0.elapsed().as_secs_f64();
    sinew_pipeline::finite::check_table("SO activations", &r.activation_table()).map_err(anyhow::Error::msg)?;
    sinew_pipeline::finite::check_table("SO forces", &r.force_table()).map_err(anyhow::Error::msg)?;
    sinew_pipeline::outputs::write_so_outputs(&r, &out_dir, &name)?;
    eprintln!(
        "static optimisation: {} frames, {} actuators in {:.3} s ({:.0} frames/s); wrote {}/{name}_StaticOptimization_{{activation,force}}.sto",
        r.times_s.len(),
        r.names.len(),
        secs,
        r.times_s.len() as f64 / secs.max(1e-9),
        out_dir.display()
    );
    for n in &r.notes {
        eprintln!("note: {n}");
    }
    let troubled: Vec<_> = r.troubled().collect();
    if !troubled.is_empty() {
        eprintln!("warning: {} frame(s) could not meet the demand; first:", troubled.len());
        for f in troubled.iter().take(5) {
            match &f.failed {
                Some(m) => eprintln!("  t = {:.4} s: solver failed ({m})", f.time_s),
                None => eprintln!("  t = {:.4} s: {}", f.time_s, f.unmet.iter().map(|(c, v)| format!("{c} short by {v:.3}")).collect::<Vec<_>>().join(", ")),
            }
        }
    }
    Ok(())
}
