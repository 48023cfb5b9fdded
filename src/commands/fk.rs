//! `sinew fk`: marker trajectories of a model driven by coordinates.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use nalgebra::Vector3;
use sinew_io::trc::{LengthUnit, MarkerTable};
use sinew_model::Workspace;

#[derive(Args)]
pub struct FkArgs {
    /// OpenSim model (.osim).
    #[arg(long)]
    pub model: PathBuf,
    /// Coordinates over time (.mot/.sto; degrees converted as the header says).
    #[arg(long)]
    pub coordinates: PathBuf,
    /// Output marker file (.trc).
    #[arg(long)]
    pub out: PathBuf,
    /// Length unit written to the TRC.
    #[arg(long, default_value = "mm", value_parser = ["mm", "cm", "m"])]
    pub units: String,
}

pub fn run(a: FkArgs) -> anyhow::Result<()> {
    let model = sinew_io::osim::load(&a.model).with_context(|| format!("loading {}", a.model.display()))?;
    sinew_io::files::check_output_distinct(&a.out, &[("model", a.model.as_path()), ("coordinates", a.coordinates.as_path())])?;
    let table = sinew_io::storage::read(&a.coordinates)?;
    let motion = sinew_io::motion::motion_from_table(&model, &table, &a.coordinates)?;
    if !motion.missing.is_empty() {
        eprintln!("warning: {} lacks coordinates {:?}; using their default values", a.coordinates.display(), motion.missing);
    }
    if model.markers().is_empty() {
        anyhow::bail!("{}: the model has no markers", a.model.display());
    }
    let mut ws = Workspace::new(&model);
    let mut frame = Vec::new();
    let mut positions: Vec<Vec<Vector3<f64>>> = Vec::with_capacity(motion.q.len());
    for q in &motion.q {
        ws.forward_kinematics(&model, q)?;
        ws.marker_positions(&model, &mut frame);
        positions.push(frame.clone());
    }
    let rate = data_rate_hz(&motion.time_s);
    let names = model.markers().iter().map(|m| m.name.clone()).collect();
    let table = MarkerTable::new(names, motion.time_s.clone(), positions, rate);
    let units = LengthUnit::parse(&a.units).expect("clap restricts the value");
    sinew_io::trc::write(&a.out, &table, units)?;
    eprintln!("wrote {} frames of {} markers to {}", table.n_frames(), table.n_markers(), a.out.display());
    Ok(())
}

/// Frames per second from the mean time step (1 for a single frame).
pub fn data_rate_hz(t: &[f64]) -> f64 {
    if t.len() < 2 {
        return 1.0;
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    if dt > 0.0 { 1.0 / dt } else { 1.0 }
}
