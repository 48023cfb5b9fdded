//! `sinew model info MODEL.osim`, `sinew model write MODEL.osim --out OUT.osim [--payload …]`.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use clap::Subcommand;
use sinew_model::{JointKind, Model, MotionType};

#[derive(Subcommand)]
pub enum ModelCmd {
    /// Bodies, joints, coordinates (ranges and units), markers, muscles and
    /// actuators, with counts first.
    Info { model: PathBuf },
    /// Write the model as an OpenSim 4.x .osim (its own document edited in
    /// place, so OpenSim opens it with its geometry), with payloads merged
    /// into their bodies: what `sinew id --payload` computes on.
    Write {
        model: PathBuf,
        /// Output model (.osim); never the input.
        #[arg(long)]
        out: PathBuf,
        /// Rigid payload welded to a body: BODY:MASS_KG:X,Y,Z[:IXX,IYY,IZZ]
        /// (m, kg, kg·m²), as `sinew id --payload`.
        #[arg(long)]
        payload: Vec<String>,
    },
}

pub fn run(cmd: ModelCmd) -> anyhow::Result<()> {
    match cmd {
        ModelCmd::Info { model } => {
            // Load everything there is, then say what the stages refuse.
            let m = sinew_io::osim::load_with(&model, &sinew_io::osim::LoadOptions { allow_unsupported: true })
                .with_context(|| format!("loading {}", model.display()))?;
            print!("{}", info_text(&m));
            print!("{}", unsupported_text(&m));
            Ok(())
        }
        ModelCmd::Write { model, out, payload } => {
            let src = sinew_io::osim_write::SourceDocument::read(&model).with_context(|| format!("loading {}", model.display()))?;
            let payloads = payload.iter().map(|p| sinew_id::payload::Payload::parse(p)).collect::<Result<Vec<_>, _>>()?;
            let m = sinew_id::payload::apply_payloads(&src.model, &payloads)?;
            let notes = sinew_io::osim_write::write(&out, &m, Some(&src), &sinew_io::osim_write::WriteOptions::default())?;
            for n in notes {
                eprintln!("note: {n}");
            }
            println!("wrote {} ({} payload(s), total mass {:.4} kg)", out.display(), payloads.len(), m.total_mass_kg());
            Ok(())
        }
    }
}

fn is_muscle(type_name: &str) -> bool {
    type_name.contains("Muscle")
}

/// The report printed by `sinew model info`.
pub fn info_text(m: &Model) -> String {
    let mut s = String::new();
    let muscles = m.forces().iter().filter(|f| is_muscle(&f.type_name)).count();
    let _ = writeln!(s, "model '{}'", m.name());
    let _ = writeln!(
        s,
        "{} bodies (plus ground), {} joints, {} coordinates, {} markers, {} muscles, {} other forces, {} constraints, total mass {:.3} kg",
        m.bodies().len() - 1,
        m.joints().len(),
        m.nq(),
        m.markers().len(),
        muscles,
        m.forces().len() - muscles,
        m.couplers().len() + m.point_constraints().len(),
        m.total_mass_kg()
    );
    let _ = writeln!(s, "gravity {:?} m/s²", [m.gravity().x, m.gravity().y, m.gravity().z]);
    let _ = writeln!(s, "\nbodies:");
    for b in m.bodies().iter().skip(1) {
        let c = b.mass_center_m;
        let _ = writeln!(s, "  {:<20} mass {:>9.4} kg  com [{:.4}, {:.4}, {:.4}] m", b.name, b.mass_kg, c.x, c.y, c.z);
    }
    let _ = writeln!(s, "\njoints:");
    for j in m.joints() {
        let ty = match &j.kind {
            JointKind::Transform(t) => t.clone(),
            JointKind::Scapulothoracic(_) => "ScapulothoracicJoint".into(),
        };
        let coords: Vec<&str> = j.coordinates.iter().map(|&c| m.coordinates()[c].name.as_str()).collect();
        let _ = writeln!(s, "  {:<20} {:<20} {} -> {}  [{}]", j.name, ty, m.bodies()[j.parent].name, m.bodies()[j.child].name, coords.join(", "));
    }
    let _ = writeln!(s, "\ncoordinates:");
    for c in m.coordinates() {
        // Units as OpenSim converts them in files: degrees for rotational
        // coordinates only; coupled ones are read and written as they are.
        let (unit, k) = match c.motion_type {
            MotionType::Translational => ("m", 1.0),
            MotionType::Rotational => ("deg", 180.0 / std::f64::consts::PI),
            MotionType::Coupled => ("-", 1.0),
        };
        let mut flags = Vec::new();
        if c.locked {
            flags.push("locked");
        }
        if c.clamped {
            flags.push("clamped");
        }
        if m.coordinate_index(&c.name).is_some_and(|k| m.is_dependent(k)) {
            flags.push("dependent");
        }
        let _ = writeln!(
            s,
            "  {:<22} {:<13} range [{:>9.3}, {:>9.3}] {:<3} default {:>9.3} {}",
            c.name,
            format!("{:?}", c.motion_type).to_lowercase(),
            c.range[0] * k,
            c.range[1] * k,
            unit,
            c.default_value * k,
            flags.join(" ")
        );
    }
    if !m.couplers().is_empty() || !m.point_constraints().is_empty() {
        let _ = writeln!(s, "\nconstraints:");
        for c in m.couplers() {
            let _ = writeln!(s, "  {:<20} coupler: {} = f({})", c.name, m.coordinates()[c.dependent].name, m.coordinates()[c.independent].name);
        }
        for c in m.point_constraints() {
            let _ = writeln!(s, "  {:<20} point: {} ~ {}", c.name, m.bodies()[c.body1].name, m.bodies()[c.body2].name);
        }
    }
    let _ = writeln!(s, "\nmarkers:");
    for mk in m.markers() {
        let l = mk.location_m;
        let _ = writeln!(s, "  {:<16} on {:<14} [{:.4}, {:.4}, {:.4}] m", mk.name, m.bodies()[mk.body].name, l.x, l.y, l.z);
    }
    let _ = writeln!(s, "\nmuscles and actuators:");
    for f in m.forces() {
        let mut extra = String::new();
        if let Some(v) = f.scalars.get("max_isometric_force") {
            let _ = write!(extra, " F0 {v:.1} N");
        }
        if let Some(v) = f.scalars.get("optimal_fiber_length") {
            let _ = write!(extra, " lopt {v:.4} m");
        }
        if let Some(v) = f.scalars.get("tendon_slack_length") {
            let _ = write!(extra, " lts {v:.4} m");
        }
        if let Some(c) = f.coordinate {
            let _ = write!(extra, " on {}", m.coordinates()[c].name);
        }
        if !f.path.is_empty() {
            let _ = write!(extra, " ({} path points, {} wraps)", f.path.len(), f.wraps.len());
        }
        let _ = writeln!(s, "  {:<22} {:<30}{}{}", f.name, f.type_name, extra, if f.applies_force { "" } else { " [disabled]" });
    }
    s
}

/// The elements each stage would refuse (run them with
/// `--allow-unsupported` to leave them out).
fn unsupported_text(m: &Model) -> String {
    let mut s = String::new();
    let id = sinew_id::forces::plan(m, &["Muscles".to_string()]).unsupported;
    let so: Vec<_> = sinew_so::tool::unsupported_elements(m, m, &[]).into_iter().filter(|u| !m.unsupported_constraints().contains(u)).collect();
    if m.dropped().is_empty() && m.unsupported_constraints().is_empty() && id.is_empty() && so.is_empty() {
        return s;
    }
    let _ = writeln!(s, "\nelements Sinew cannot simulate faithfully (refused unless --allow-unsupported):");
    for (stage, list) in [("all stages", m.dropped()), ("IK and SO (ID ignores)", m.unsupported_constraints()), ("ID (Muscles excluded)", &id), ("SO", &so)] {
        for u in list.iter() {
            let _ = writeln!(s, "  {stage:<22} {u}");
        }
    }
    s
}
