//! Sinew's forward kinematics, inverse dynamics and muscle lengths of a
//! model at given states, as JSON — the Sinew side of
//! `tools/opensim_ref/check_written_osim.py`, which computes the same with
//! OpenSim 4.6 on the same file.
//!
//! `cargo run --release --example model_numbers -- MODEL.osim STATES.json`
//!
//! `STATES.json`: `{"coordinates": [names], "samples": [{"q": [..], "qd":
//! [..], "qdd": [..]}]}` (rad, m, per second), values in the order of
//! `coordinates`. Printed: `{"bodies": [names], "muscles": [names],
//! "samples": [{"bodies": [[px, py, pz, r00 .. r22]], "tau": [..],
//! "muscle_lengths_m": [..]}]}`, `tau` in the order of `coordinates`
//! (N·m or N; multibody dynamics and gravity only, no forces).

use std::path::Path;

use serde_json::{Value, json};
use sinew_id::rnea::InverseDynamics;
use sinew_model::Workspace;
use sinew_muscle::path::{MusclePath, PathWorkspace};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        eprintln!("usage: model_numbers MODEL.osim STATES.json");
        std::process::exit(2);
    }
    let model = sinew_io::osim::load(Path::new(&args[1])).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
    let states: Value = serde_json::from_str(&std::fs::read_to_string(&args[2]).expect("states file")).expect("JSON");
    let names: Vec<&str> = states["coordinates"].as_array().expect("coordinates").iter().map(|v| v.as_str().unwrap()).collect();
    let idx: Vec<sinew_model::CoordIndex> =
        names.iter().map(|n| model.coordinate_index(n).unwrap_or_else(|| panic!("coordinate {n} not in the model"))).collect();
    let muscles: Vec<MusclePath> = model
        .forces()
        .iter()
        .filter(|f| f.type_name.contains("Muscle") && !f.path.is_empty())
        .map(|f| MusclePath::new(&model, f).expect("muscle path"))
        .collect();
    let mut ws = Workspace::new(&model);
    let mut pw = PathWorkspace::new();
    let mut id = InverseDynamics::new(&model);
    let nq = model.nq();
    let mut out = Vec::new();
    for s in states["samples"].as_array().expect("samples") {
        let get = |k: &str| -> Vec<f64> {
            let v: Vec<f64> = s[k].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            let mut full = vec![0.0; nq];
            for (j, &i) in idx.iter().enumerate() {
                full[i] = v[j];
            }
            full
        };
        let (q, qd, qdd) = (get("q"), get("qd"), get("qdd"));
        ws.forward_kinematics(&model, &q).expect("fk");
        let bodies: Vec<Vec<f64>> = ws
            .x_gb
            .iter()
            .skip(1)
            .map(|x| {
                let p = x.translation.vector;
                let r = x.rotation.to_rotation_matrix();
                let mut row = vec![p.x, p.y, p.z];
                for i in 0..3 {
                    for j in 0..3 {
                        row.push(r[(i, j)]);
                    }
                }
                row
            })
            .collect();
        let mut tau = vec![0.0; nq];
        id.rnea(&model, &q, &qd, &qdd, &mut tau).expect("rnea");
        let tau: Vec<f64> = idx.iter().map(|&i| tau[i]).collect();
        let lengths: Vec<f64> = muscles.iter().map(|p| p.update(&ws, &mut pw)).collect();
        out.push(json!({"bodies": bodies, "tau": tau, "muscle_lengths_m": lengths}));
    }
    let doc = json!({
        "bodies": model.bodies().iter().skip(1).map(|b| b.name.clone()).collect::<Vec<_>>(),
        "muscles": muscles.iter().map(|m| m.name().to_string()).collect::<Vec<_>>(),
        "samples": out,
    });
    println!("{doc}");
}
