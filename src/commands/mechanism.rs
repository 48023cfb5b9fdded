//! `sinew mechanism`: the exoskeleton vs end-effector
//! comparison on one movement of an arm model (the model is in
//! `sinew_rehab`; this command reads the files and writes the results).
//! `sinew run` does the same per job when a study lists the `mechanism`
//! stage.
//!
//! ```text
//! sinew mechanism --model models/das3_simplified.osim \
//!     --coordinates motions/brunnstrom/flexion_extension.mot --out outputs/mechanism
//! ```
//!
//! Writes `<stem>_mechanisms.csv` (per frame), `<stem>_mechanisms.md`,
//! `<stem>_mechanism_torques.svg/.png` and `<stem>_mechanism_paths.svg/.png`.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use nalgebra::Vector3;
use sinew_id::preprocess::PrepOptions;
use sinew_rehab::MechanismOptions;

#[derive(Args)]
pub struct MechanismArgs {
    /// OpenSim model (.osim).
    #[arg(long)]
    pub model: PathBuf,
    /// Coordinates over time (.mot/.sto).
    #[arg(long)]
    pub coordinates: PathBuf,
    /// Body the end-effector holds.
    #[arg(long, default_value = "hand")]
    pub body: String,
    /// Traction point in that body's frame, m (x,y,z; default: the body's centre of mass).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub point: Option<Vec<f64>>,
    /// Damping of the hand-force least squares, m (0 = plain least squares).
    #[arg(long, default_value_t = 0.01)]
    pub hand_force_damping: f64,
    /// Upper-arm and forearm bodies carrying the exoskeleton links.
    #[arg(long, value_delimiter = ',', default_values_t = ["humerus".to_string(), "radius".to_string()])]
    pub link_bodies: Vec<String>,
    /// Link cross-section, m².
    #[arg(long, default_value_t = 1.445e-4)]
    pub link_area_m2: f64,
    /// Exoskeleton shoulder hinge: start (fixed where the glenohumeral centre is at the first frame), mean, follow (self-aligning).
    #[arg(long, default_value = "start")]
    pub exo_shoulder: String,
    /// Hinge placement error, m (x,y,z, ground frame).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, default_values_t = [0.0, 0.0, 0.0])]
    pub exo_shoulder_offset: Vec<f64>,
    /// Cuff stiffness, N/m (reports the cuff force of the misalignment).
    #[arg(long)]
    pub cuff_stiffness: Option<f64>,
    /// A spatial end-effector that follows the hand exactly (default: planar linkage).
    #[arg(long)]
    pub spatial_end_effector: bool,
    /// Low-pass cut-off for the coordinates, Hz (negative = none).
    #[arg(long, default_value_t = 6.0)]
    pub lowpass_hz: f64,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

fn vec3(v: &[f64], what: &str) -> anyhow::Result<Vector3<f64>> {
    if v.len() != 3 {
        bail!("{what} needs x,y,z, got {} value(s)", v.len());
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

pub fn run(a: MechanismArgs) -> anyhow::Result<()> {
    if a.link_bodies.len() != 2 {
        bail!("--link-bodies needs the upper-arm and forearm bodies, got {} name(s)", a.link_bodies.len());
    }
    let model = sinew_io::osim::load(&a.model).with_context(|| format!("loading {}", a.model.display()))?;
    let table = sinew_io::storage::read(&a.coordinates)?;
    let opts = MechanismOptions {
        hand_body: a.body.clone(),
        hand_point_m: a.point.as_deref().map(|p| vec3(p, "--point")).transpose()?,
        hand_force_damping_m: a.hand_force_damping,
        upper_arm_body: a.link_bodies[0].clone(),
        forearm_body: a.link_bodies[1].clone(),
        link_area_m2: a.link_area_m2,
        prep: PrepOptions { lowpass_hz: (a.lowpass_hz > 0.0).then_some(a.lowpass_hz), ..Default::default() },
        exo_shoulder: sinew_rehab::study_stage::parse_shoulder(&a.exo_shoulder)?,
        exo_shoulder_offset_m: vec3(&a.exo_shoulder_offset, "--exo-shoulder-offset")?,
        cuff_stiffness_n_per_m: a.cuff_stiffness,
        end_effector_planar: !a.spatial_end_effector,
        ..Default::default()
    };
    let c = sinew_rehab::compare(&model, &table, &opts).with_context(|| format!("mechanism comparison on {}", a.coordinates.display()))?;
    let stem = a.coordinates.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "motion".into());
    let md = sinew_rehab::study_stage::write_outputs(&c, &a.out, &stem)?;
    print!("{md}");
    Ok(())
}
