//! Evaluate a model at given states and print what OpenSim's API reports for
//! the same states, as JSON: coordinate motion types, body poses, marker
//! positions, path lengths and moment arms, and the generalised forces of
//! the bare multibody system. Used by `tools/opensim_ref/model_matrix.py`.
//!
//! `cargo run --release --example model_probe -- REQUEST.json [--allow-unsupported]`
//!
//! The request:
//!
//! ```json
//! {"model": "path/to/model.osim",
//!  "coordinates": ["pelvis_tilt", "..."],
//!  "samples": [{"q": [..], "u": [..], "udot": [..]}]}
//! ```
//!
//! `coordinates` names the entries of `q`, `u` and `udot` (rad, m and their
//! rates; OpenSim's CoordinateSet order, which Sinew must reproduce). The
//! answer holds `load_error` (the loader's refusal, or null), the model's
//! `coordinates` (name, motion type, range), body, marker and path names,
//! and per sample: `bodies` (`[px, py, pz, R row-major]`, `v_G = R v_B + p`),
//! `markers`, `lengths` (path length of every force element that has a
//! path, m), `moment_arms` (rows per path, OpenSim's `computeMomentArm`
//! convention, constraints ignored) and `tau` (`τ = M q̈ + C q̇ + g` of the
//! bodies alone: no forces, no constraints, OpenSim's
//! `InverseDynamicsSolver` with every force disabled) and `accelerations`
//! (per body `[α, a]`: angular acceleration and acceleration of the origin in
//! ground, Simbody's `calcBodyAccelerationFromUDot`).

use std::path::Path;

use serde_json::{Value, json};
use sinew_id::InverseDynamics;
use sinew_id::tool::{angular_velocity_joints, opensim_rates, to_opensim_speeds};
use sinew_model::{Model, MotionType, Workspace};
use sinew_muscle::path::{MomentArmConvention, MusclePath, PathWorkspace};

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()).unwrap_or_default()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(request_path) = args.iter().find(|a| !a.starts_with("--")) else {
        eprintln!("usage: model_probe REQUEST.json [--allow-unsupported]");
        std::process::exit(2);
    };
    let allow_unsupported = args.iter().any(|a| a == "--allow-unsupported");
    let text = std::fs::read_to_string(request_path).unwrap_or_else(|e| {
        eprintln!("{request_path}: {e}");
        std::process::exit(2)
    });
    let req: Value = serde_json::from_str(&text).unwrap_or_else(|e| {
        eprintln!("{request_path}: {e}");
        std::process::exit(2)
    });
    let model_path = req["model"].as_str().unwrap_or_default();
    let opts = sinew_io::osim::LoadOptions { allow_unsupported };
    let model = match sinew_io::osim::load_with(Path::new(model_path), &opts) {
        Ok(m) => m,
        Err(e) => {
            println!("{}", json!({"load_error": e.to_string()}));
            return;
        }
    };
    println!("{}", probe(&model, &req, &model.dropped().iter().map(|d| d.to_string()).collect::<Vec<_>>()));
}

fn probe(model: &Model, req: &Value, dropped: &[String]) -> Value {
    let coords: Vec<Value> = model
        .coordinates()
        .iter()
        .map(|c| {
            let mt = match c.motion_type {
                MotionType::Rotational => "rotational",
                MotionType::Translational => "translational",
                MotionType::Coupled => "coupled",
            };
            json!({"name": c.name, "motion_type": mt, "range": c.range, "default": c.default_value, "locked": c.locked})
        })
        .collect();
    let names: Vec<&str> = req["coordinates"].as_array().map(|a| a.iter().filter_map(|v| v.as_str()).collect()).unwrap_or_default();
    // Map the request's coordinate order onto the model's.
    let map: Vec<Option<usize>> = model.coordinates().iter().map(|c| names.iter().position(|n| *n == c.name)).collect();
    let mut out = json!({
        "load_error": null,
        "dropped": dropped,
        "unsupported_constraints": model.unsupported_constraints().iter().map(|u| u.to_string()).collect::<Vec<_>>(),
        "coordinates": coords,
        "bodies": model.bodies().iter().skip(1).map(|b| b.name.clone()).collect::<Vec<_>>(),
        "markers": model.markers().iter().map(|m| m.name.clone()).collect::<Vec<_>>(),
    });
    if map.iter().any(|m| m.is_none()) || names.len() != model.nq() {
        out["sample_error"] =
            json!(format!("coordinate sets differ: Sinew {:?}, request {:?}", model.coordinates().iter().map(|c| c.name.as_str()).collect::<Vec<_>>(), names));
        return out;
    }
    let mut paths = Vec::new();
    let mut path_info = Vec::new();
    for f in model.forces().iter().filter(|f| !f.path.is_empty()) {
        match MusclePath::new(model, f) {
            Ok(p) => {
                path_info.push(json!({"name": f.name, "type": f.type_name, "error": null}));
                paths.push(Some(p));
            }
            Err(e) => {
                path_info.push(json!({"name": f.name, "type": f.type_name, "error": e.to_string()}));
                paths.push(None);
            }
        }
    }
    out["paths"] = json!(path_info);
    let nq = model.nq();
    let mut kin = Workspace::new(model);
    let mut pw = PathWorkspace::new();
    let mut id = InverseDynamics::new(model);
    let mut mw = sinew_model::velocity::MotionWorkspace::new(model);
    let mut ma = vec![0.0; nq];
    let mut tau = vec![0.0; nq];
    let reorder = |v: &[f64]| -> Vec<f64> { map.iter().map(|m| v.get(m.unwrap()).copied().unwrap_or(f64::NAN)).collect() };
    let ang = angular_velocity_joints(model);
    let mut samples = Vec::new();
    for s in req["samples"].as_array().cloned().unwrap_or_default() {
        let q = reorder(&floats(&s["q"]));
        let u = reorder(&floats(&s["u"]));
        let udot = reorder(&floats(&s["udot"]));
        if let Err(e) = kin.forward_kinematics(model, &q) {
            samples.push(json!({"error": e.to_string()}));
            continue;
        }
        let bodies: Vec<Vec<f64>> = kin
            .x_gb
            .iter()
            .skip(1)
            .map(|x| {
                let r = x.rotation.to_rotation_matrix().into_inner();
                let p = x.translation.vector;
                vec![p.x, p.y, p.z, r[(0, 0)], r[(0, 1)], r[(0, 2)], r[(1, 0)], r[(1, 1)], r[(1, 2)], r[(2, 0)], r[(2, 1)], r[(2, 2)]]
            })
            .collect();
        let markers: Vec<Vec<f64>> = model
            .markers()
            .iter()
            .map(|m| {
                let p = kin.point_in_ground(m.body, &m.location_m);
                vec![p.x, p.y, p.z]
            })
            .collect();
        let mut lengths = Vec::new();
        let mut mas = Vec::new();
        for p in &paths {
            match p {
                Some(p) => {
                    lengths.push(json!(p.update(&kin, &mut pw)));
                    p.moment_arms(model, &kin, &pw, MomentArmConvention::OpenSim, &mut ma);
                    // Back to the request's order.
                    let mut row = vec![0.0; nq];
                    for (k, m) in map.iter().enumerate() {
                        row[m.unwrap()] = ma[k];
                    }
                    mas.push(json!(row));
                }
                None => {
                    lengths.push(Value::Null);
                    mas.push(Value::Null);
                }
            }
        }
        // OpenSim's speeds of ball-type joints are angular velocities: the
        // motion with those speeds, and forces conjugate to them (as
        // `sinew id --opensim-ball-joint-rates`).
        let (mut qd, mut qdd) = (u.clone(), udot.clone());
        opensim_rates(&ang, &q, &mut qd, &mut qdd);
        let tau_out = match id.rnea(model, &q, &qd, &qdd, &mut tau).map(|()| to_opensim_speeds(&ang, &q, &mut tau)) {
            Ok(_) => {
                let mut row = vec![0.0; nq];
                for (k, m) in map.iter().enumerate() {
                    row[m.unwrap()] = tau[k];
                }
                json!(row)
            }
            Err(e) => json!(e.to_string()),
        };
        // Body accelerations (angular, origin; ground) at (q, q̇, q̈).
        let acc: Vec<Vec<f64>> = match mw.update(model, &q, &qd, &qdd) {
            Ok(()) => (1..model.bodies().len()).map(|b| mw.alpha[b].iter().chain(mw.a[b].iter()).copied().collect()).collect(),
            Err(_) => Vec::new(),
        };
        samples.push(json!({"bodies": bodies, "markers": markers, "lengths": lengths, "moment_arms": mas, "tau": tau_out, "accelerations": acc}));
    }
    out["samples"] = json!(samples);
    out
}
