//! `sinew model info` and `sinew fk` on every bundled model: the marker
//! file written by `fk` holds the model's markers at the positions the FK
//! golden test checks against OpenSim (default pose, within the TRC's
//! printed precision).

use std::path::{Path, PathBuf};
use std::process::Command;

use sinew_model::Workspace;

const MODELS: &[&str] = &[
    "tests/data/models/arm26/arm26.osim",
    "tests/data/models/arm26/arm26_v30000.osim",
    "tests/data/models/arm26/arm26_IDtest_v10901.osim",
    "tests/data/models/gait10dof18musc/gait10dof18musc.osim",
    "tests/data/models/gait10dof18musc/subject01.osim",
    "tests/data/models/gait10dof18musc_spring_so/subject01_adjusted_spring.osim",
    "tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim",
    "tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim",
    "tests/data/joints/all_joint_types.osim",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn info_and_fk_on_every_model() {
    let dir = std::env::temp_dir().join(format!("sinew-cli-fk-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for m in MODELS {
        let path = root().join(m);
        let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(["model", "info", path.to_str().unwrap()]).output().unwrap();
        assert!(o.status.success(), "{m}: {}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        let model = sinew_io::osim::load(&path).unwrap();
        assert!(text.contains(&format!("{} coordinates", model.nq())), "{m}: {text}");
        if model.markers().is_empty() {
            continue;
        }
        // Two frames of the default pose, in OpenSim's units (degrees).
        let q = model.default_q();
        let table = sinew_io::motion::table_from_motion(&model, "Coordinates", &[0.0, 0.01], &[q.clone(), q.clone()], true);
        let mot = dir.join("q.mot");
        sinew_io::storage::write(&mot, &table).unwrap();
        let trc = dir.join(format!("{}.trc", Path::new(m).file_stem().unwrap().to_string_lossy()));
        let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
            .args(["fk", "--model", path.to_str().unwrap(), "--coordinates", mot.to_str().unwrap(), "--out", trc.to_str().unwrap(), "--units", "m"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{m}: {}", String::from_utf8_lossy(&o.stderr));
        let t = sinew_io::trc::read(&trc).unwrap();
        assert_eq!(t.n_markers(), model.markers().len());
        let mut ws = Workspace::new(&model);
        ws.forward_kinematics(&model, &q).unwrap();
        for (k, mk) in model.markers().iter().enumerate() {
            let p = ws.point_in_ground(mk.body, &mk.location_m);
            assert!((t.positions_m[1][k] - p).amax() < 1e-12, "{m}: marker {}", mk.name);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
