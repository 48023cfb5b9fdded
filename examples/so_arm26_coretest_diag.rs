//! Diagnostics for the opensim-core arm26 SO case (`tests/data/so/arm26/
//! setup_SO_coretest.xml`): per frame, Sinew's musculotendon lengths,
//! moment arms, SO force per unit activation, control bounds and ID demand,
//! for comparison with OpenSim 4.6 (`tools/opensim_ref/so_coretest_diag.py`),
//! and the cost of Sinew's optimum against OpenSim's reference, reading the
//! model's `Thelen2003Muscle` either as itself or as
//! `Thelen2003Muscle_Deprecated`.
//!
//! `cargo run --release --example so_arm26_coretest_diag [frame ...]`

use std::path::Path;

use sinew_id::InverseDynamics;
use sinew_id::preprocess;
use sinew_model::Workspace;
use sinew_muscle::hill::{Muscle, MuscleKind};
use sinew_muscle::path::{MomentArmConvention, MusclePath, PathWorkspace};

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf();
    let setup = sinew_io::so_setup::read(&root.join("tests/data/so/arm26/setup_SO_coretest.xml")).unwrap();
    let act_ref = sinew_io::storage::read(&root.join("tests/data/so/arm26/opensim46_coretest_activation.sto")).unwrap();
    let frames: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let frames = if frames.is_empty() { vec![0, 30, 60] } else { frames };

    for deprecated in [false, true] {
        let loaded = sinew_pipeline::tools::load_so_setup(&setup, deprecated, false).unwrap();
        let r = loaded.run().unwrap();
        let mut worst = f64::NEG_INFINITY;
        for (row, t) in act_ref.time_s.iter().enumerate() {
            if let Some(f) = r.times_s.iter().position(|x| (x - t).abs() < 1e-6) {
                let ours: f64 = act_ref.labels.iter().map(|l| r.activations[f][r.names.iter().position(|n| n == l).unwrap()].powi(2)).sum();
                let theirs: f64 = act_ref.data[row].iter().map(|v| v * v).sum();
                worst = worst.max((ours - theirs) / theirs);
            }
        }
        println!("deprecated_thelen = {deprecated}: largest relative cost excess over OpenSim {worst:.3e}");
    }

    let loaded = sinew_pipeline::tools::load_so_setup(&setup, false, false).unwrap();
    let model = &loaded.model;
    let traj = preprocess::prepare(model, &loaded.coordinates, &loaded.options.prep).unwrap();
    let mut ws = Workspace::new(model);
    let mut id = InverseDynamics::new(model);
    let mut tau = vec![0.0; model.nq()];
    let mut col = vec![0.0; model.nq()];
    let mut scratch = vec![0.0; model.nq()];
    let coords: Vec<usize> = ["r_shoulder_elev", "r_elbow_flex"].iter().map(|n| model.coordinates().iter().position(|c| c.name == *n).unwrap()).collect();
    for &f in &frames {
        let (q, qd, qdd) = (&traj.q[f], &traj.qd[f], &traj.qdd[f]);
        let at = |v: &[f64]| coords.iter().map(|&k| v[k]).collect::<Vec<_>>();
        println!("frame {f} t = {:.8} q = {:?} qd = {:?} qdd = {:?}", traj.times_s[f], at(q), at(qd), at(qdd));
        id.set_state(model, q, qd, qdd).unwrap();
        id.clear_loads();
        id.solve(model, &mut tau);
        println!("  tau = {:?}", coords.iter().map(|&k| tau[k]).collect::<Vec<_>>());
        ws.forward_kinematics(model, q).unwrap();
        println!(
            "  {:9} {:>10} {:>11} {:>10} {:>10} {:>11} {:>11} {:>8} {:>4}",
            "muscle", "L_MT", "V_MT", "r_shoulder", "r_elbow", "F/a", "F/a depr", "min", "max"
        );
        for fe in model.forces().iter().filter(|fe| sinew_muscle::hill::is_supported_muscle(&fe.type_name)) {
            let path = MusclePath::new(model, fe).unwrap();
            let mut work = PathWorkspace::new();
            let l = path.update(&ws, &mut work);
            let v = path.lengthening_speed(model, &ws, &work, qd, MomentArmConvention::Exact, &mut scratch);
            col.iter_mut().for_each(|c| *c = 0.0);
            path.moment_arms(model, &ws, &work, MomentArmConvention::OpenSim, &mut col);
            let m = Muscle::from_force_element(fe).unwrap();
            let md = Muscle::from_force_element_as(fe, MuscleKind::Thelen2003Deprecated).unwrap();
            let (lo, hi) = m.control_bounds();
            println!(
                "  {:9} {:10.7} {:11.7} {:10.7} {:10.7} {:11.5} {:11.5} {:8.1e} {:4}",
                fe.name,
                l,
                v,
                col[coords[0]],
                col[coords[1]],
                m.so_force_per_activation(l, v),
                md.so_force_per_activation(l, v),
                lo,
                hi
            );
        }
    }
}
