//! `sinew id`: inverse dynamics, from an OpenSim setup file or from flags.
//!
//! ```text
//! sinew id --setup SETUP_ID.xml [--out TAU.sto]
//! sinew id --model M.osim --coordinates Q.mot [--external-loads EL.xml] [--lowpass-hz 6]
//!          [--time T0 T1] [--exclude Muscles]... --out TAU.sto
//! common:  [--payload BODY:MASS_KG:X,Y,Z[:IXX,IYY,IZZ]]... [--estimate-loaded-grf]
//!          [--body-force BODY:FX,FY,FZ[:PX,PY,PZ]]...
//! ```
//!
//! Output, as OpenSim 4.6's `InverseDynamicsTool`: one `.sto` with the
//! generalised force of every coordinate (`<coordinate>_moment` N·m for
//! rotational, `<coordinate>_force` N otherwise), in multibody tree order.
//! Without `--setup`, forces named `Muscles` are excluded unless `--exclude`
//! is given, and no filtering is done unless `--lowpass-hz` is given.
//!
//! `--payload` welds a rigid load to a body (centre of mass in the body's
//! frame, m; optional principal inertia about it, kg·m²). With ground
//! reactions measured *without* the load, only the joints between the load
//! and the pelvis, and the pelvis residuals, change; `--estimate-loaded-grf`
//! adds the payload's weight and inertial force to the measured ground
//! reactions, shared between the feet by their vertical force with the
//! centres of pressure unchanged (a labelled estimate, see
//! `sinew_id::payload`). `--body-force` applies a constant force (ground
//! axes, N) at a point of a body (body frame, m; default its origin).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use nalgebra::Vector3;
use sinew_id::external_loads::ExternalLoads;
use sinew_id::payload::{LoadedGrfEstimate, Payload};
use sinew_id::preprocess::PrepOptions;
use sinew_id::tool::{IdOptions, IdResult, LoadedSetup};

#[derive(Args, Debug, Default)]
pub struct IdArgs {
    /// OpenSim ID setup file (InverseDynamicsTool). Paths inside resolve
    /// against its folder.
    #[arg(long, conflicts_with_all = ["model", "coordinates", "external_loads", "lowpass_hz", "exclude"])]
    pub setup: Option<PathBuf>,
    /// Model (.osim), without --setup.
    #[arg(long, requires = "coordinates")]
    pub model: Option<PathBuf>,
    /// Coordinates (.mot/.sto, e.g. IK output), without --setup.
    #[arg(long, requires = "model")]
    pub coordinates: Option<PathBuf>,
    /// ExternalLoads file (.xml) naming the ground-reaction data, without --setup.
    #[arg(long)]
    pub external_loads: Option<PathBuf>,
    /// Low-pass cut-off for the coordinates, Hz (OpenSim's padding and filter).
    #[arg(long)]
    pub lowpass_hz: Option<f64>,
    /// Time range in seconds (overrides the setup's time_range).
    #[arg(long, num_args = 2, value_names = ["T0", "T1"], allow_negative_numbers = true)]
    pub time: Option<Vec<f64>>,
    /// Forces to exclude (names, or the keywords All, Actuators, Muscles);
    /// default Muscles. Without --setup only.
    #[arg(long)]
    pub exclude: Vec<String>,
    /// Rigid payload welded to a body: BODY:MASS_KG:X,Y,Z[:IXX,IYY,IZZ]
    /// (repeatable).
    #[arg(long, allow_hyphen_values = true)]
    pub payload: Vec<String>,
    /// Add the payloads' weight and inertial force to the measured ground
    /// reactions (estimate; see the command's documentation).
    #[arg(long, requires = "payload")]
    pub estimate_loaded_grf: bool,
    /// Constant external force: BODY:FX,FY,FZ[:PX,PY,PZ] (N in ground axes,
    /// point in the body frame, m; repeatable).
    #[arg(long, allow_hyphen_values = true)]
    pub body_force: Vec<String>,
    /// Also write OpenSim's equivalent body forces at these joints (comma-separated names) as body_forces_at_joints.sto beside --out.
    #[arg(long, value_delimiter = ',')]
    pub joints_to_report_body_forces: Vec<String>,
    /// Reproduce OpenSim's InverseDynamicsTool for moving ball/free/ellipsoid/scapulothoracic joints (coordinate rates taken as angular velocities; not the motion in the file).
    #[arg(long)]
    pub opensim_ball_joint_rates: bool,
    /// Worker threads over frames of trials of 400 frames or more (default: one per core). Results are identical for any count.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output generalised forces (.sto). Required without --setup;
    /// overrides the setup's results_directory/output_gen_force_file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run even when the input checks (degrees vs radians, ground reactions
    /// vs body weight, COP units, GRF time range) find errors.
    #[arg(long)]
    pub skip_check: bool,
    /// Also write the design envelope (peak/RMS torque, speed, power, work, torque–speed envelope) into this folder.
    #[arg(long)]
    pub envelope: Option<PathBuf>,
    /// Envelope: only these coordinates (comma-separated).
    #[arg(long, value_delimiter = ',', requires = "envelope")]
    pub envelope_only: Vec<String>,
    /// Envelope: work per cycle between heel strikes of this external force.
    #[arg(long, requires = "envelope")]
    pub envelope_cycles_from_grf: Option<String>,
    /// Envelope: joint reactions (JointReaction output) for the bearing loads.
    #[arg(long, requires = "envelope")]
    pub envelope_reactions: Option<PathBuf>,
    /// Run although the model has elements Sinew cannot simulate faithfully
    /// (refused by default); they are left out and listed in the output header.
    #[arg(long)]
    pub allow_unsupported: bool,
}

/// Parse `BODY:FX,FY,FZ[:PX,PY,PZ]`.
fn parse_body_force(model: &sinew_model::Model, spec: &str) -> anyhow::Result<(sinew_model::BodyIndex, Vector3<f64>, Vector3<f64>)> {
    let parts: Vec<&str> = spec.split(':').collect();
    if parts.len() != 2 && parts.len() != 3 {
        bail!("--body-force '{spec}': expected BODY:FX,FY,FZ[:PX,PY,PZ]");
    }
    let body = model.body_index(parts[0].trim()).with_context(|| format!("--body-force '{spec}': no body '{}' in model '{}'", parts[0], model.name()))?;
    let triple = |s: &str, what: &str| -> anyhow::Result<Vector3<f64>> {
        let v: Vec<f64> = s
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("--body-force '{spec}': {what} must be three numbers"))?;
        if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
            bail!("--body-force '{spec}': {what} must be three finite numbers separated by commas");
        }
        Ok(Vector3::new(v[0], v[1], v[2]))
    };
    let f = triple(parts[1], "the force")?;
    let p = if parts.len() == 3 { triple(parts[2], "the point")? } else { Vector3::zeros() };
    Ok((body, f, p))
}

/// Load everything the arguments name (a setup, or flags), payloads merged.
pub fn load(a: &IdArgs) -> anyhow::Result<(LoadedSetup, PathBuf)> {
    let payloads: Vec<Payload> = a.payload.iter().map(|s| Payload::parse(s)).collect::<Result<_, _>>()?;
    let (mut loaded, out) = if let Some(setup) = &a.setup {
        let s = sinew_io::id_setup::read(setup)?;
        let out = a.out.clone().unwrap_or_else(|| s.output_path());
        let mut inputs: Vec<(&str, &Path)> = vec![("setup file", setup.as_path())];
        for (what, p) in [("model_file", &s.model_file), ("coordinates_file", &s.coordinates_file), ("external_loads_file", &s.external_loads_file)] {
            if let Some(p) = p {
                inputs.push((what, p.as_path()));
            }
        }
        sinew_io::files::check_output_distinct(&out, &inputs)?;
        // The input checks run on the tables as loaded (each file read once).
        let t = (s.time_range_s[0].is_finite() || s.time_range_s[1].is_finite()).then_some(s.time_range_s);
        let checks = (!a.skip_check).then(|| a.time.as_ref().map(|t| [t[0], t[1]]).or(t));
        let (loaded, findings) = sinew_pipeline::tools::load_id_setup_checked(&s, &payloads, a.allow_unsupported, checks)?;
        super::study::report_stage_findings(&findings)?;
        (loaded, out)
    } else {
        let (Some(model_path), Some(coords)) = (&a.model, &a.coordinates) else {
            bail!("give --setup SETUP_ID.xml, or --model M.osim --coordinates Q.mot --out TAU.sto");
        };
        let Some(out) = a.out.clone() else {
            bail!("--out TAU.sto is required without --setup");
        };
        let mut inputs: Vec<(&str, &Path)> = vec![("model", model_path.as_path()), ("coordinates", coords.as_path())];
        if let Some(p) = &a.external_loads {
            inputs.push(("external loads", p.as_path()));
        }
        sinew_io::files::check_output_distinct(&out, &inputs)?;
        let base = sinew_io::osim::load_with(model_path, &sinew_io::osim::LoadOptions { allow_unsupported: a.allow_unsupported })?;
        super::study::check_stage_inputs(
            &base,
            coords,
            a.external_loads.as_deref().map(|p| (p, Path::new("."))),
            a.time.as_ref().map(|t| [t[0], t[1]]),
            a.skip_check,
        )?;
        let model = if payloads.is_empty() { base } else { sinew_id::payload::apply_payloads(&base, &payloads)? };
        let coordinates = sinew_io::storage::read(coords)?;
        let loads = match &a.external_loads {
            None => None,
            Some(p) => {
                let spec = sinew_io::external_loads::read(p)?;
                let table = sinew_io::external_loads::read_data(&spec, Path::new("."))?;
                Some(ExternalLoads::new(&model, &spec, &table)?)
            }
        };
        let exclude = if a.exclude.is_empty() { vec!["Muscles".to_string()] } else { a.exclude.clone() };
        let options = IdOptions {
            prep: PrepOptions { lowpass_hz: a.lowpass_hz, ..Default::default() },
            forces_to_exclude: exclude,
            allow_unsupported: a.allow_unsupported,
            ..Default::default()
        };
        (LoadedSetup { model, coordinates, loads, options }, out)
    };
    loaded.options.opensim_ball_joint_rates = a.opensim_ball_joint_rates;
    loaded.options.threads = a.threads.map(|n| n.clamp(1, sinew_pipeline::batch::MAX_THREADS));
    if !a.joints_to_report_body_forces.is_empty() {
        loaded.options.joints_to_report_body_forces = a.joints_to_report_body_forces.clone();
    }
    if let Some(t) = &a.time {
        if !(t[0] <= t[1]) {
            bail!("--time {} {}: start must not be after end", t[0], t[1]);
        }
        loaded.options.prep.time_range_s = [t[0], t[1]];
    }
    if a.estimate_loaded_grf {
        if loaded.loads.is_none() {
            bail!("--estimate-loaded-grf needs external loads (ground reactions) to scale");
        }
        loaded.options.loaded_grf_estimate = Some(LoadedGrfEstimate::new(&loaded.model, &payloads)?);
    }
    for s in &a.body_force {
        let f = parse_body_force(&loaded.model, s)?;
        loaded.options.constant_forces.push(f);
    }
    Ok((loaded, out))
}

/// Print notes and warnings of a run.
pub fn report(r: &IdResult) {
    for n in &r.notes {
        eprintln!("note: {n}");
    }
    for w in &r.warnings {
        eprintln!("WARNING: {w}");
    }
}

pub fn run(a: IdArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let (loaded, out) = load(&a)?;
    if !a.payload.is_empty() && !a.estimate_loaded_grf && loaded.loads.is_some() {
        eprintln!(
            "note: payload(s) with the measured ground reactions: the feet still carry the measured (unloaded) force, so \
             only joints between the payload and the pelvis and the pelvis residuals change; use --estimate-loaded-grf \
             for an estimate of the loaded leg torques, or ground reactions recorded under load"
        );
    }
    if a.estimate_loaded_grf {
        eprintln!(
            "note: --estimate-loaded-grf: ground reactions are the measured ones PLUS an ESTIMATE of the payload's weight and \
             inertial force shared between the feet by vertical force (centres of pressure unchanged)"
        );
    }
    let r = loaded.run()?;
    report(&r);
    let tau = r.to_storage();
    sinew_pipeline::finite::check_table("ID", &tau).map_err(anyhow::Error::msg)?;
    sinew_io::storage::write(&out, &tau)?;
    if let Some(t) = r.body_forces_storage() {
        // Beside the generalised forces, under the setup's file name.
        let name = match &a.setup {
            Some(s) => sinew_io::id_setup::read(s)?.output_body_forces_file,
            None => "body_forces_at_joints.sto".to_string(),
        };
        let p = out.parent().unwrap_or(Path::new(".")).join(name);
        sinew_io::storage::write(&p, &t)?;
        eprintln!("equivalent body forces at {} joint(s) -> {}", r.body_force_labels.len() / 6, p.display());
    }
    if let Some(dir) = &a.envelope {
        let cycles = match &a.envelope_cycles_from_grf {
            Some(f) => super::envelope::cycles_from_grf(&r, f)?,
            None => Vec::new(),
        };
        let series = super::envelope::id_series(&loaded.model, &loaded.coordinates, &loaded.options.prep, &r, &a.envelope_only)?;
        let name =
            a.setup.as_ref().or(a.coordinates.as_ref()).and_then(|p| p.file_stem()).map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "id".into());
        let jr = a.envelope_reactions.as_ref().map(|p| sinew_io::storage::read(p)).transpose()?;
        let envs = super::envelope::write(&loaded.model, dir, &[(name, series, jr)], &cycles)?;
        eprintln!("design envelope: {} coordinate(s) -> {}/envelope.{{csv,md}}", envs.len(), dir.display());
    }
    eprintln!("inverse dynamics: {} frames, {} coordinates in {:.3} s -> {}", r.times_s.len(), r.labels.len(), start.elapsed().as_secs_f64(), out.display());
    Ok(())
}
