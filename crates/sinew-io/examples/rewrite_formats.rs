//! Read `.trc` / `.mot` / `.sto` files with sinew-io and write them again,
//! for checking the written files with OpenSim
//! (`tools/opensim_ref/check_formats.py`).
//!
//! ```sh
//! cargo run -p sinew-io --example rewrite_formats -- OUT_DIR FILE...
//! ```
//!
//! For every `name.trc` it writes `OUT_DIR/name.trc` (same units as the
//! input), `OUT_DIR/name.m.trc` (metres) and `OUT_DIR/name.gaps.trc` (in the
//! input units, with the gaps listed in `OUT_DIR/name.gaps.txt` as
//! `frame_index marker_index` lines: marker 1 in frame 3, and every marker in
//! the last frame). For every `.mot`/`.sto` it writes `OUT_DIR/<same name>`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use nalgebra::Vector3;
use sinew_io::trc::LengthUnit;
use sinew_io::{storage, trc};

fn run(out: &Path, file: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let name = file.file_name().ok_or("no file name")?.to_string_lossy().into_owned();
    let ext = file.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    if ext == "trc" {
        let t = trc::read(file)?;
        for w in &t.warnings {
            eprintln!("{}: warning: {w}", file.display());
        }
        trc::write(&out.join(&name), &t, t.header.units)?;
        let stem = name.trim_end_matches(".trc");
        trc::write(&out.join(format!("{stem}.m.trc")), &t, LengthUnit::Metres)?;
        let mut g = t.clone();
        let mut gaps = Vec::new();
        if g.n_frames() > 3 && g.n_markers() > 1 {
            g.positions_m[3][1] = Vector3::repeat(f64::NAN);
            gaps.push((3, 1));
        }
        let f = g.n_frames().saturating_sub(1);
        if let Some(last) = g.positions_m.last_mut() {
            for (m, p) in last.iter_mut().enumerate() {
                *p = Vector3::repeat(f64::NAN);
                gaps.push((f, m));
            }
        }
        trc::write(&out.join(format!("{stem}.gaps.trc")), &g, g.header.units)?;
        let list: String = gaps.iter().map(|(f, m)| format!("{f} {m}\n")).collect();
        std::fs::write(out.join(format!("{stem}.gaps.txt")), list)?;
    } else {
        let t = storage::read(file)?;
        storage::write(&out.join(&name), &t)?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    let Some((out, files)) = args.split_first() else {
        eprintln!("usage: rewrite_formats OUT_DIR FILE...");
        return ExitCode::from(2);
    };
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("{}: {e}", out.display());
        return ExitCode::FAILURE;
    }
    let mut ok = true;
    for f in files {
        if let Err(e) = run(out, f) {
            eprintln!("error: {e}");
            ok = false;
        }
    }
    if ok { ExitCode::SUCCESS } else { ExitCode::FAILURE }
}
