//! `sinew c3d convert --rotate`: the lab-frame rotation moves markers and
//! every force, centre-of-pressure and torque triple exactly as
//! `(x, y, z) ↦ (x, z, −y)` for `x:-90` (Z-up → OpenSim's Y-up), and leaves
//! the vertical ground force in OpenSim's `vy` column.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn convert(out: &Path, extra: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["c3d", "convert"])
        .arg(root().join("tests/data/c3d/Qualisys.c3d"))
        .arg("--out-dir")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn rotate_z_up_to_y_up() {
    let base = std::env::temp_dir().join(format!("sinew-c3d-rot-{}", std::process::id()));
    let (lab, osim) = (base.join("lab"), base.join("osim"));
    convert(&lab, &[]);
    convert(&osim, &["--rotate", "x:-90"]);
    let a = sinew_io::trc::read(&lab.join("Qualisys.trc")).unwrap();
    let b = sinew_io::trc::read(&osim.join("Qualisys.trc")).unwrap();
    assert_eq!(a.marker_names, b.marker_names);
    let mut n = 0;
    for (fa, fb) in a.positions_m.iter().zip(&b.positions_m) {
        for (p, q) in fa.iter().zip(fb) {
            if p.x.is_nan() {
                assert!(q.x.is_nan());
                continue;
            }
            assert_eq!((q.x, q.y, q.z), (p.x, p.z, -p.y));
            n += 1;
        }
    }
    assert!(n > 1000);
    let ga = sinew_io::storage::read(&lab.join("Qualisys_grf.mot")).unwrap();
    let gb = sinew_io::storage::read(&osim.join("Qualisys_grf.mot")).unwrap();
    let col = |t: &sinew_io::storage::StorageTable, l: &str| t.labels.iter().position(|x| x == l).unwrap();
    for plate in [1, 2] {
        for stem in ["ground_force_v", "ground_force_p", "ground_torque_"] {
            let [ax, ay, az] = ["x", "y", "z"].map(|k| col(&ga, &format!("{plate}_{stem}{k}")));
            for (ra, rb) in ga.data.iter().zip(&gb.data) {
                assert_eq!((rb[ax], rb[ay], rb[az]), (ra[ax], ra[az], -ra[ay]), "plate {plate} {stem}");
            }
        }
        // The plates' vertical reaction (C3D +z, up) is OpenSim's +y.
        let vy = col(&gb, &format!("{plate}_ground_force_vy"));
        let peak = gb.data.iter().map(|r| r[vy]).fold(f64::MIN, f64::max);
        assert!(peak > 200.0, "plate {plate}: peak vertical force {peak} N");
    }
    let _ = std::fs::remove_dir_all(&base);
}
