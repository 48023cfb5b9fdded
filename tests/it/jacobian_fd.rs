//! Analytic point Jacobians against central finite differences of forward
//! kinematics, on every bundled OpenSim model (spline-coupled knees, the
//! scapulothoracic joint, old file formats). Step 1e-6; tolerance 1e-7 m/rad,
//! the truncation plus rounding error of a central difference at that step.

use std::path::Path;

use nalgebra::Matrix3xX;
use sinew_model::BodyIndex;
use sinew_model::Workspace;
use sinew_model::jacobian::point_jacobian;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64)
}

fn check(model_file: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = sinew_io::osim::load(&root.join(model_file)).unwrap();
    let nq = model.nq();
    let mut ws = Workspace::new(&model);
    let mut wsp = Workspace::new(&model);
    let mut seed = 7u64;
    let mut jac = Matrix3xX::zeros(nq);
    // Points: markers, or body centres of mass when the model has none.
    let points: Vec<(BodyIndex, nalgebra::Vector3<f64>)> = if model.markers().is_empty() {
        (1..model.bodies().len()).map(|b| (BodyIndex(b), model.bodies()[b].mass_center_m)).collect()
    } else {
        model.markers().iter().map(|m| (m.body, m.location_m)).collect()
    };
    let mut worst: f64 = 0.0;
    for _ in 0..5 {
        let q: Vec<f64> = model
            .coordinates()
            .iter()
            .map(|c| {
                let (lo, hi) = (c.range[0].max(-3.0), c.range[1].min(3.0));
                lo + (hi - lo) * lcg(&mut seed)
            })
            .collect();
        ws.forward_kinematics(&model, &q).unwrap();
        for (body, local) in &points {
            let p = ws.point_in_ground(*body, local);
            point_jacobian(&model, &ws, *body, &p, &mut jac);
            for k in 0..nq {
                let h = 1e-6;
                let mut qp = q.clone();
                qp[k] += h;
                wsp.forward_kinematics(&model, &qp).unwrap();
                let pp = wsp.point_in_ground(*body, local);
                qp[k] -= 2.0 * h;
                wsp.forward_kinematics(&model, &qp).unwrap();
                let pm = wsp.point_in_ground(*body, local);
                let fd = (pp - pm) / (2.0 * h);
                worst = worst.max((fd - jac.column(k)).amax());
            }
        }
    }
    eprintln!("{model_file}: max |J - J_fd| = {worst:.2e}");
    assert!(worst < 1e-7, "{model_file}: {worst:e}");
}

#[test]
fn gait2392() {
    check("tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim");
}

#[test]
fn gait10dof18musc() {
    check("tests/data/models/gait10dof18musc/subject01.osim");
}

#[test]
fn thoracoscapular() {
    check("tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim");
}

#[test]
fn arm26_old_format() {
    check("tests/data/models/arm26/arm26_IDtest_v10901.osim");
}
