//! `sinew mechanism`: seed paper 001's exoskeleton vs end-effector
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

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;
use nalgebra::Vector3;
use sinew_id::preprocess::PrepOptions;
use sinew_plot::{Figure, Panel, Series};
use sinew_rehab::exoskeleton::ShoulderCentre;
use sinew_rehab::{MechanismComparison, MechanismOptions};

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

pub fn parse_shoulder(s: &str) -> anyhow::Result<ShoulderCentre> {
    Ok(match s {
        "start" => ShoulderCentre::Start,
        "mean" => ShoulderCentre::Mean,
        "follow" => ShoulderCentre::Follow,
        other => bail!("exoskeleton shoulder '{other}': expected start, mean or follow"),
    })
}

fn vec3(v: &[f64], what: &str) -> anyhow::Result<Vector3<f64>> {
    if v.len() != 3 {
        bail!("{what} needs x,y,z, got {} value(s)", v.len());
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// Write the comparison's CSV, Markdown and figures into `out` as
/// `<stem>_mechanisms.*`; returns the Markdown.
pub fn write_outputs(c: &MechanismComparison, out: &Path, stem: &str) -> anyhow::Result<String> {
    std::fs::create_dir_all(out)?;
    sinew_io::write_atomic(&out.join(format!("{stem}_mechanisms.csv")), c.to_csv().as_bytes())?;
    let md = c.to_markdown(stem);
    sinew_io::write_atomic(&out.join(format!("{stem}_mechanisms.md")), md.as_bytes())?;
    let t = &c.times_s;
    let col = |rows: &[Vec<f64>], k: usize| rows.iter().map(|r| r[k]).collect::<Vec<_>>();
    let mut fig = Figure::new(format!("{stem}: joint torques of the two mechanisms (passive arm)"));
    for (title, rows) in [("exoskeleton joint torques", &c.exoskeleton_nm), ("end-effector: joint loads Jᵀ F of the hand force", &c.end_effector_nm)] {
        let mut p = Panel { title: title.into(), x_label: "time (s)".into(), y_label: "torque (N·m)".into(), ..Default::default() };
        for (k, name) in c.coordinates.iter().enumerate() {
            p.series.push(Series::new(name.clone(), t.clone(), col(rows, k)));
        }
        p.hlines = vec![(c.threshold_nm, format!("+{} N·m", c.threshold_nm)), (-c.threshold_nm, format!("−{} N·m", c.threshold_nm))];
        fig.panels.push(p);
    }
    fig.write_svg_png(&out.join(format!("{stem}_mechanism_torques")))?;
    let mut fig = Figure::new(format!("{stem}: end point of each mechanism vs the human hand (ground frame)"));
    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        let mut p = Panel { title: format!("{name} of the end point"), x_label: "time (s)".into(), y_label: "position (mm)".into(), ..Default::default() };
        for (label, pts, dashed) in [("human hand", &c.hand_m, false), ("exoskeleton end", &c.exoskeleton_end_m, true), ("end-effector end", &c.end_effector_end_m, true)] {
            let mut s = Series::new(label, t.clone(), pts.iter().map(|p| 1e3 * p[axis]).collect());
            s.dashed = dashed;
            p.series.push(s);
        }
        fig.panels.push(p);
    }
    fig.panel_size = (900, 260);
    fig.write_svg_png(&out.join(format!("{stem}_mechanism_paths")))?;
    Ok(md)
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
        exo_shoulder: parse_shoulder(&a.exo_shoulder)?,
        exo_shoulder_offset_m: vec3(&a.exo_shoulder_offset, "--exo-shoulder-offset")?,
        cuff_stiffness_n_per_m: a.cuff_stiffness,
        end_effector_planar: !a.spatial_end_effector,
        ..Default::default()
    };
    let c = sinew_rehab::compare(&model, &table, &opts).with_context(|| format!("mechanism comparison on {}", a.coordinates.display()))?;
    let stem = a.coordinates.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "motion".into());
    let md = write_outputs(&c, &a.out, &stem)?;
    print!("{md}");
    Ok(())
}
