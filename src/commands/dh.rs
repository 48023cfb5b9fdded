//! `sinew dh …`, `sinew trajectory` and `sinew check-rom`: DH chains, joint
//! trajectory profiles and range-of-motion checks (crate `sinew-dh`, after
//! the upper-limb arm paper).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use sinew_dh::chain::{Chain, JointType};
use sinew_dh::plot::{Quantity, plot_joint, plot_overview};
use sinew_dh::trajectory::{Samples, peaks, peaks_csv, peaks_markdown, plan, sample};
use sinew_dh::{Profile, RomSpec, paper};
use sinew_io::storage::{self, StorageTable};

#[derive(Subcommand)]
pub enum DhCmd {
    /// Forward kinematics of a DH chain file (.dh.toml or .json): tool
    /// (hand) position, its 4x4 transform and the chain's markers.
    Fk {
        chain: PathBuf,
        /// Joint values in chain order, comma-separated: degrees for
        /// revolute joints (radians with --radians), metres for prismatic.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
        angles: Vec<f64>,
        /// Read revolute values as radians.
        #[arg(long)]
        radians: bool,
    },
    /// Check the printed algebra of the upper-limb arm paper (eqs. 7-21) against the
    /// numerical products of its elementary rotations.
    PaperCheck,
    /// Write the chain as an OpenSim 4 model (.osim).
    ToOsim { chain: PathBuf, out: PathBuf },
}

#[derive(Args)]
pub struct TrajectoryArgs {
    /// Range-of-motion spec: CSV with joint,initial_deg,final_deg[,min_deg,max_deg][,label].
    #[arg(long)]
    rom: PathBuf,
    /// Duration of the move, s.
    #[arg(long, default_value_t = 10.0)]
    duration: f64,
    /// cubic (zero end velocities, paper eqs. 22-27), quintic (also zero end
    /// accelerations) or minjerk (Flash-Hogan minimum jerk).
    #[arg(long, default_value = "cubic")]
    profile: String,
    /// Sample rate of the .mot files, Hz.
    #[arg(long, default_value_t = 100.0)]
    rate: f64,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Skip the SVG/PNG plots.
    #[arg(long)]
    no_plots: bool,
}

#[derive(Args)]
pub struct CheckRomArgs {
    /// Motion (.mot/.sto) with one column per spec joint. Frames are
    /// reported numbered from 1 (the first data row).
    motion: PathBuf,
    /// Range-of-motion spec CSV.
    #[arg(long)]
    rom: PathBuf,
}

pub fn run(cmd: DhCmd) -> anyhow::Result<()> {
    match cmd {
        DhCmd::Fk { chain, angles, radians } => fk(&chain, &angles, radians),
        DhCmd::PaperCheck => {
            print!("{}", paper::algebra_report(&paper::Lengths::of_bundled_chain()));
            Ok(())
        }
        DhCmd::ToOsim { chain, out } => {
            let c = Chain::load(&chain)?;
            sinew_io::write_atomic(&out, sinew_dh::osim_export::to_osim(&c).as_bytes())?;
            println!("wrote {}", out.display());
            Ok(())
        }
    }
}

fn fk(path: &Path, values: &[f64], radians: bool) -> anyhow::Result<()> {
    let chain = Chain::load(path)?;
    if values.len() != chain.dof() {
        bail!("{}: the chain has {} joints ({}) but --angles gives {} values", path.display(), chain.dof(), chain.coordinate_names().join(", "), values.len());
    }
    let q: Vec<f64> = chain.joints.iter().zip(values).map(|(j, &v)| if j.joint_type == JointType::Revolute && !radians { v.to_radians() } else { v }).collect();
    let pose = chain.fk(&q)?;
    println!("chain {} ({:?} DH, {} joints)", chain.name, chain.convention, chain.dof());
    for (j, &v) in chain.joints.iter().zip(&q) {
        match j.joint_type {
            JointType::Revolute => println!("  {:<12} {:>12.6} deg", j.name, v.to_degrees()),
            JointType::Prismatic => println!("  {:<12} {:>12.6} m", j.name, v),
        }
    }
    let p = pose.tool_position();
    println!("{} position (m): {:.9} {:.9} {:.9}", chain.tool_marker, p.x, p.y, p.z);
    println!("{} transform in ground (4x4):", chain.tool_marker);
    for r in 0..4 {
        let row: Vec<String> = (0..4).map(|c| format!("{:>13.9}", pose.tool[(r, c)])).collect();
        println!("  {}", row.join(" "));
    }
    for m in &chain.markers {
        if let Some(p) = chain.marker_position(&pose, &m.name) {
            println!("marker {} (m): {:.9} {:.9} {:.9}", m.name, p.x, p.y, p.z);
        }
    }
    Ok(())
}

fn table(name: &str, s: &Samples, pick: impl Fn(&Samples) -> &Vec<Vec<f64>>) -> StorageTable {
    let cols = pick(s);
    let data: Vec<Vec<f64>> = (0..s.time_s.len()).map(|k| cols.iter().map(|c| c[k].to_degrees()).collect()).collect();
    StorageTable::new(name, true, s.names.clone(), s.time_s.clone(), data)
}

pub fn run_trajectory(a: TrajectoryArgs) -> anyhow::Result<()> {
    let profile: Profile = a.profile.parse()?;
    let spec = RomSpec::load(&a.rom)?;
    let trajs = plan(&spec, profile, a.duration)?;
    let s = sample(&trajs, a.rate)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("{}: cannot create directory", a.out.display()))?;
    for (file, name, pick) in [
        ("positions.mot", "positions", (|s: &Samples| &s.pos) as fn(&Samples) -> &Vec<Vec<f64>>),
        ("velocities.mot", "velocities", |s: &Samples| &s.vel),
        ("accelerations.mot", "accelerations", |s: &Samples| &s.acc),
    ] {
        storage::write(&a.out.join(file), &table(name, &s, pick))?;
    }
    let pk = peaks(&trajs);
    sinew_io::write_atomic(&a.out.join("peaks.csv"), peaks_csv(&pk).as_bytes())?;
    let md = peaks_markdown(&pk, profile, a.duration);
    sinew_io::write_atomic(&a.out.join("peaks.md"), md.as_bytes())?;
    let mut n_plots = 0;
    if !a.no_plots {
        for ext in ["svg", "png"] {
            for (j, tr) in trajs.iter().enumerate() {
                plot_joint(&a.out.join(format!("{}.{ext}", tr.name)), &s, j, &format!("{} — {profile}", tr.title))?;
                n_plots += 1;
            }
            for (q, stem) in [(Quantity::Position, "positions"), (Quantity::Velocity, "velocities"), (Quantity::Acceleration, "accelerations")] {
                plot_overview(&a.out.join(format!("{stem}.{ext}")), &s, q, &format!("Joint {stem}, {profile} profile over {} s", a.duration))?;
                n_plots += 1;
            }
        }
    }
    print!("{md}");
    println!(
        "\nwrote {}/positions.mot, velocities.mot, accelerations.mot ({} frames, {} joints), peaks.csv, peaks.md and {n_plots} plots",
        a.out.display(),
        s.time_s.len(),
        s.names.len()
    );
    Ok(())
}

pub fn run_check_rom(a: CheckRomArgs) -> anyhow::Result<()> {
    let spec = RomSpec::load(&a.rom)?;
    let mut t = storage::read(&a.motion)?;
    let in_degrees = t.assumed_in_degrees_for(&a.motion);
    if in_degrees {
        // Only the spec's joints are angles we know of; convert those.
        t.in_degrees = Some(true);
        t.convert_to_radians(|l| spec.get(l).is_some());
    }
    let v = spec.check_motion(&t.labels, &t.time_s, &t.data).with_context(|| a.motion.display().to_string())?;
    for x in &v {
        println!(
            "frame {} (t = {} s): {} = {:.4} deg outside [{:.4}, {:.4}] deg by {:.4} deg",
            x.frame + 1,
            x.time_s,
            x.joint,
            x.value_rad.to_degrees(),
            x.min_rad.to_degrees(),
            x.max_rad.to_degrees(),
            x.excess_rad().to_degrees()
        );
    }
    if v.is_empty() {
        println!("{}: all {} frames of {} joints within the safe range", a.motion.display(), t.time_s.len(), spec.joints.len());
        Ok(())
    } else {
        let frames: std::collections::BTreeSet<usize> = v.iter().map(|x| x.frame).collect();
        bail!("{}: {} joint value(s) in {} frame(s) outside the safe range of {}", a.motion.display(), v.len(), frames.len(), a.rom.display())
    }
}
