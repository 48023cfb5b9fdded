//! Trajectories through OpenSim storage files and back into the ROM
//! checker: degrees at the file edge, radians inside.

use sinew_dh::paper::TABLE2_ROM_CSV;
use sinew_dh::trajectory::{plan, sample};
use sinew_dh::{Profile, RomSpec};
use sinew_io::storage::{self, StorageTable};

fn check_file(spec: &RomSpec, path: &std::path::Path) -> Vec<(usize, String)> {
    let mut t = storage::read(path).unwrap();
    assert!(t.assumed_in_degrees_for(path));
    t.convert_to_radians(|l| spec.get(l).is_some());
    spec.check_motion(&t.labels, &t.time_s, &t.data).unwrap().into_iter().map(|v| (v.frame, v.joint)).collect()
}

#[test]
fn planned_motion_is_safe_and_planted_violations_are_found_after_a_mot_round_trip() {
    let spec = RomSpec::parse_csv(TABLE2_ROM_CSV, "t2.csv").unwrap();
    let dir = std::env::temp_dir().join(format!("sinew-dh-mot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for profile in [Profile::Cubic, Profile::Quintic, Profile::MinimumJerk] {
        let s = sample(&plan(&spec, profile, 10.0).unwrap(), 20.0).unwrap();
        let data: Vec<Vec<f64>> = (0..s.time_s.len()).map(|k| s.pos.iter().map(|c| c[k].to_degrees()).collect()).collect();
        let mut table = StorageTable::new("positions", true, s.names.clone(), s.time_s.clone(), data);
        let path = dir.join(format!("{profile}.mot"));
        storage::write(&path, &table).unwrap();
        // Start and end frames hold Table 2's angles exactly (degrees in the file).
        let back = storage::read(&path).unwrap();
        for (j, name) in back.labels.iter().enumerate() {
            let rj = spec.get(name).unwrap();
            assert!((back.data[0][j] - rj.initial_rad.to_degrees()).abs() < 1e-12);
            assert!((back.data[back.n_rows() - 1][j] - rj.final_rad.to_degrees()).abs() < 1e-12);
        }
        assert!(check_file(&spec, &path).is_empty(), "{profile}: planned motion flagged");
        // theta1's range is [-60, 140] deg, theta4's [-50, 50] deg.
        let c1 = table.column("theta1").unwrap();
        let c4 = table.column("theta4").unwrap();
        table.data[5][c1] = 140.25;
        table.data[150][c4] = -50.5;
        table.data[200][c1] = -60.0; // on the bound: safe
        storage::write(&path, &table).unwrap();
        assert_eq!(check_file(&spec, &path), vec![(5, "theta1".to_string()), (150, "theta4".to_string())]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
