//! C3D reading checked against ezc3d 1.7.2 on a public sample file
//! (tests/data/c3d/Qualisys.c3d from pyomeca/ezc3d, MIT; reference JSON by
//! tools/opensim_ref/c3d_ref.py).
#![cfg(feature = "c3d")]

use std::path::PathBuf;

use serde_json::Value;
use sinew_io::c3d;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/c3d").join(name)
}

fn reference() -> Value {
    serde_json::from_str(&std::fs::read_to_string(data("Qualisys_ezc3d.json")).unwrap()).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

#[test]
fn markers_match_ezc3d() {
    let r = reference();
    let t = c3d::read(&data("Qualisys.c3d")).unwrap();
    let m = &t.markers;
    let labels: Vec<String> = r["marker_labels"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().trim().to_string()).collect();
    assert_eq!(m.marker_names, labels);
    assert_eq!(m.n_frames(), r["n_frames"].as_u64().unwrap() as usize);
    assert_eq!(t.point_rate_hz, f(&r["point_rate_hz"]));
    let first0 = r["first_frame_0based"].as_u64().unwrap() as usize;
    assert_eq!(t.first_frame, first0 + 1);
    assert_eq!(m.frame_numbers[0], first0 as i64 + 1);
    assert!((m.times_s[0] - first0 as f64 / 200.0).abs() < 1e-12);
    assert!((m.times_s[339] - (first0 + 339) as f64 / 200.0).abs() < 1e-12);
    assert_eq!(r["point_units"], "mm");
    let gaps = m.positions_m.iter().flatten().filter(|p| p.x.is_nan()).count();
    assert_eq!(gaps, r["n_invalid_point_samples"].as_u64().unwrap() as usize);

    // Sampled frames, every coordinate: metres vs ezc3d's millimetres.
    // 1e-9 relative: both read the same f32 and widen it to f64; Sinew then
    // scales by 1e-3, which costs at most an ulp or two.
    let mut worst = 0.0f64;
    for (k, fr) in r["point_frames"].as_array().unwrap().iter().enumerate() {
        let i = fr.as_u64().unwrap() as usize;
        for (j, xyz) in r["points"][k].as_array().unwrap().iter().enumerate() {
            for a in 0..3 {
                let e = f(&xyz[a]);
                let s = m.positions_m[i][j][a] * 1e3;
                if e.is_nan() {
                    assert!(s.is_nan(), "frame {i} marker {j}: ezc3d NaN, Sinew {s}");
                } else {
                    worst = worst.max(rel(s, e));
                }
            }
        }
    }
    eprintln!("markers: worst relative difference {worst:e}");
    assert!(worst < 1e-9, "worst relative marker difference {worst:e}");
    // Sums over all frames (every frame checked, not only the sampled ones).
    for (j, sums) in r["point_sums"].as_array().unwrap().iter().enumerate() {
        for a in 0..3 {
            let s: f64 = m.positions_m.iter().map(|row| row[j][a]).filter(|v| !v.is_nan()).sum::<f64>() * 1e3;
            let e = f(&sums[a]);
            let scale: f64 = m.positions_m.iter().map(|row| row[j][a].abs()).filter(|v| !v.is_nan()).sum::<f64>() * 1e3;
            assert!((s - e).abs() <= 1e-9 * scale.max(1.0), "marker {j} axis {a}: sum {s} vs ezc3d {e}");
        }
    }
}

#[test]
fn analog_and_force_plates_match_ezc3d() {
    let r = reference();
    let t = c3d::read(&data("Qualisys.c3d")).unwrap();
    assert_eq!(t.analog.rate_hz, f(&r["analog_rate_hz"]));
    assert_eq!(t.analog.data.len(), r["n_analog_samples"].as_u64().unwrap() as usize);
    assert!((t.analog.times_s[10] - (t.markers.times_s[0] + 10.0 / 2000.0)).abs() < 1e-12);
    let samples: Vec<usize> = r["analog_samples"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();

    // Analog channels: same f32 samples times OFFSET/SCALE/GEN_SCALE, both
    // in double precision: 1e-12 relative (observed: exact).
    let mut worst_an = 0.0f64;
    for (k, ch) in r["plate_channels"].as_array().unwrap().iter().enumerate() {
        let ch = ch.as_u64().unwrap() as usize;
        for (n, &i) in samples.iter().enumerate() {
            worst_an = worst_an.max(rel(t.analog.data[i][ch], f(&r["analogs"][k][n])));
        }
    }
    assert!(worst_an < 1e-12, "analog {worst_an:e}");
    for (ch, e) in r["analog_sums"].as_array().unwrap().iter().enumerate() {
        let s: f64 = t.analog.data.iter().map(|row| row[ch]).sum();
        let scale: f64 = t.analog.data.iter().map(|row| row[ch].abs()).sum();
        assert!((s - f(e)).abs() <= 1e-12 * scale.max(1.0), "channel {ch}: sum {s} vs {}", f(e));
    }

    assert_eq!(t.plates.len(), r["platform"].as_array().unwrap().len());
    let grf = c3d::grf_table(&t, "Qualisys_grf", 20.0);
    assert_eq!(grf.labels.len(), 18);
    assert_eq!(grf.time_s.len(), t.analog.data.len());
    let (mut worst_f, mut worst_cop, mut worst_tz, mut n_loaded) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    for (pi, (plate, rp)) in t.plates.iter().zip(r["platform"].as_array().unwrap()).enumerate() {
        assert_eq!(rp["unit_moment"], "Nmm");
        for a in 0..4 {
            for x in 0..3 {
                assert!((plate.corners_m[a][x] * 1e3 - f(&rp["corners"][a][x])).abs() < 1e-9);
            }
        }
        let col = |name: &str| grf.column(&format!("{}_{name}", pi + 1)).unwrap();
        let (vx, px, tz) = (col("ground_force_vx"), col("ground_force_px"), col("ground_torque_z"));
        for (n, &i) in samples.iter().enumerate() {
            let row = &grf.data[i];
            // Forces: R·F from the same channel values and the same f32
            // corners; rotations built in double by both. Absolute 1e-9 N
            // on forces up to ~840 N (observed ~1e-13).
            for a in 0..3 {
                let e = f(&rp["force"][a][n]);
                worst_f = worst_f.max((row[vx + a] - e).abs());
            }
            let fz = f(&rp["force"][2][n]);
            if fz.abs() < 20.0 {
                // Unloaded: Sinew reports the plate centre.
                for a in 0..3 {
                    assert!((row[px + a] - plate.centre_m[a]).abs() < 1e-12);
                }
                continue;
            }
            n_loaded += 1;
            // COP: a moment/force ratio; ezc3d works in mm and N·mm and Sinew
            // in m and N·m, so the two differ by rounding only: 1e-9 m.
            for a in 0..3 {
                let e = f(&rp["center_of_pressure"][a][n]) * 1e-3;
                worst_cop = worst_cop.max((row[px + a] - e).abs());
            }
            // Free moment about the vertical: ezc3d's Tz (N·mm) is along the
            // plate normal, which is lab −Z here.
            let e = f(&rp["Tz"][2][n]) * 1e-3;
            worst_tz = worst_tz.max((row[tz] - e).abs());
        }
    }
    eprintln!("analog rel {worst_an:e}; force {worst_f:e} N; cop {worst_cop:e} m; Tz {worst_tz:e} N·m over {n_loaded} loaded samples");
    // 225 of the 680 sampled plate-samples are loaded (|Fz| >= 20 N).
    assert!(n_loaded > 200, "only {n_loaded} loaded samples compared");
    assert!(worst_f < 1e-9, "force {worst_f:e} N");
    assert!(worst_cop < 1e-9, "cop {worst_cop:e} m");
    assert!(worst_tz < 1e-9, "free moment {worst_tz:e} N·m");
}

/// `markers::read_any` dispatches `.c3d` to the C3D reader, and the `.trc`
/// written by `sinew c3d convert` (file unit mm) reads back to the same
/// metres within the TRC's printed precision.
#[test]
fn read_any_and_trc_round_trip() {
    let p = data("Qualisys.c3d");
    let direct = c3d::read(&p).unwrap().markers;
    let any = sinew_io::markers::read_any(&p).unwrap();
    assert_eq!(any, direct);
    let dir = std::env::temp_dir().join(format!("sinew_c3d_trc_{}", std::process::id()));
    let trc = dir.join("Qualisys.trc");
    sinew_io::trc::write(&trc, &direct, direct.header.units).unwrap();
    let back = sinew_io::markers::read_any(&trc).unwrap();
    assert_eq!(back.marker_names, direct.marker_names);
    assert_eq!(back.frame_numbers, direct.frame_numbers);
    for (a, b) in back.positions_m.iter().flatten().zip(direct.positions_m.iter().flatten()) {
        assert!((a - b).norm() <= 1e-12, "{a} vs {b}");
    }
    for (a, b) in back.times_s.iter().zip(&direct.times_s) {
        assert!((a - b).abs() < 1e-12);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
