//! `sinew c3d convert FILE.c3d --out-dir DIR`: a C3D file to OpenSim inputs.
//!
//! Writes, for `walk.c3d`:
//! * `walk.trc`: the markers, in the C3D file's length unit (POINT:UNITS);
//! * `walk_grf.mot`: the force plates' ground reactions at the analog rate,
//!   OpenSim GRF layout (`<n>_ground_force_v{x,y,z}` N,
//!   `<n>_ground_force_p{x,y,z}` m, `<n>_ground_torque_{x,y,z}` N·m);
//! * `walk_grf.xml`: an ExternalLoads template naming those columns, with
//!   placeholder bodies (`calcn_r`, `calcn_l`) to edit.
//!
//! In the C3D lab frame (usually Z-up; OpenSim models are Y-up) unless
//! `--rotate` is given: `--rotate x:-90` turns a Z-up, X-forward lab into
//! OpenSim's Y-up frame, `(x, y, z) ↦ (x, z, −y)`, for markers, forces,
//! centres of pressure and torques alike (`sinew_io::frame`). See
//! `sinew_io::c3d` for the force-plate equations.
//!
//! ```text
//! sinew c3d convert tests/data/c3d/Qualisys.c3d --out-dir outputs/c3d --rotate x:-90
//! ```

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, Subcommand};
use sinew_io::c3d;

#[derive(Subcommand)]
pub enum C3dCmd {
    /// Convert a C3D file to <stem>.trc, <stem>_grf.mot and an ExternalLoads template <stem>_grf.xml.
    Convert(ConvertArgs),
}

#[derive(Args)]
pub struct ConvertArgs {
    /// The C3D file.
    pub file: PathBuf,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out_dir: PathBuf,
    /// Vertical force below which a plate counts as unloaded (COP at the plate centre, zero torque), N.
    #[arg(long, default_value_t = 20.0)]
    pub min_vertical_force_n: f64,
    /// Rotate the lab frame: AXIS:DEG[,AXIS:DEG…] applied in order (x:-90 = Z-up → OpenSim's Y-up).
    #[arg(long, allow_hyphen_values = true)]
    pub rotate: Option<String>,
}

pub fn run(cmd: C3dCmd) -> anyhow::Result<()> {
    match cmd {
        C3dCmd::Convert(a) => convert(a),
    }
}

fn convert(a: ConvertArgs) -> anyhow::Result<()> {
    let rotation = a.rotate.as_deref().map(|r| sinew_io::frame::Rotation::parse(r, "--rotate")).transpose()?;
    let mut trial = c3d::read(&a.file)?;
    if let Some(r) = &rotation {
        r.apply_to_markers(&mut trial.markers);
    }
    let stem = a.file.file_stem().map(|s| s.to_string_lossy().into_owned()).context("the C3D path has no file name")?;
    std::fs::create_dir_all(&a.out_dir).with_context(|| format!("creating {}", a.out_dir.display()))?;
    for w in &trial.markers.warnings {
        eprintln!("{}: {w}", a.file.display());
    }
    let trc = a.out_dir.join(format!("{stem}.trc"));
    sinew_io::trc::write(&trc, &trial.markers, trial.markers.header.units)?;
    println!("{}: {} markers, {} frames at {} Hz", trc.display(), trial.markers.n_markers(), trial.markers.n_frames(), trial.point_rate_hz);
    if trial.plates.is_empty() {
        println!("no force plates in {}; no GRF written", a.file.display());
        return Ok(());
    }
    let mot_name = format!("{stem}_grf.mot");
    let mot = a.out_dir.join(&mot_name);
    let mut table = c3d::grf_table(&trial, &format!("{stem}_grf"), a.min_vertical_force_n);
    if let Some(r) = &rotation {
        r.apply_to_table(&mut table);
    }
    sinew_io::storage::write(&mot, &table)?;
    println!("{}: {} plate(s), {} samples at {} Hz (analog rate)", mot.display(), trial.plates.len(), table.time_s.len(), trial.analog.rate_hz);
    let xml = a.out_dir.join(format!("{stem}_grf.xml"));
    sinew_io::write_atomic(&xml, c3d::external_loads_template(&mot_name, &trial.plates).as_bytes())?;
    println!("{}: ExternalLoads template; set each plate's applied_to_body", xml.display());
    Ok(())
}
