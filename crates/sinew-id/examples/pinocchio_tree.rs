//! Export gait2392 as a chain of one-degree-of-freedom joints for a
//! Pinocchio RNEA comparison (`tools/bench_pinocchio/`), with Sinew's RNEA
//! results and timing on the same model.
//!
//! ```text
//! cargo run --release -p sinew-id --example pinocchio_tree -- OUT_DIR
//! ```
//!
//! Pinocchio has no joints whose translations are spline functions of a
//! rotation (the gait2392 knees), so both sides use the *frozen* model: every
//! translation that is a function of a coordinate other than the identity is
//! fixed at its value at the default pose. Everything else — tree, joint
//! frames, axes, masses, centres of mass and inertias — is gait2392's.
//!
//! Each Sinew joint becomes, in Pinocchio, a chain of 1-DoF joints (one per
//! coordinate axis, translations first as in `X_FM = (R, p)`) with massless
//! intermediate links; constant rotations and offsets go into the placements.
//!
//! Writes `OUT_DIR/tree.txt` (see the `write_tree` comments for the format),
//! `OUT_DIR/states.txt` (per state: q, q̇, q̈ and Sinew's τ, Pinocchio joint
//! order) and prints Sinew's RNEA time per call on the frozen model.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use sinew_id::InverseDynamics;
use sinew_model::{AxisKind, Function, JointKind, Model};

fn freeze(model: &Model) -> Model {
    let mut m = model.clone().into_builder();
    for j in &mut m.joints {
        for a in &mut j.axes {
            let keep = a.coordinate.is_none() || a.function.is_identity();
            if !keep {
                assert_eq!(a.kind, AxisKind::Translation, "{}: non-identity rotation functions are not exported", j.name);
                a.function = Function::Constant(a.function.value(model.coordinates()[a.coordinate.unwrap()].default_value));
                a.coordinate = None;
            }
        }
    }
    m.build().expect("freezing a coordinate keeps the tree")
}

fn iso_line(x: &Isometry3<f64>) -> String {
    let r = x.rotation.to_rotation_matrix().into_inner();
    let t = x.translation.vector;
    let mut s = String::new();
    for v in [t.x, t.y, t.z] {
        let _ = write!(s, " {v:.17e}");
    }
    for i in 0..3 {
        for k in 0..3 {
            let _ = write!(s, " {:.17e}", r[(i, k)]);
        }
    }
    s
}

/// Format, one record per line:
/// `joint NAME PARENT_JOINT(-1 = universe) KIND(R|P) AX AY AZ  px py pz r00..r22`
/// (placement of the joint frame in the parent joint's frame, v_parent = R v + p);
/// `body JOINT MASS cx cy cz  Ixx Ixy Ixz Iyy Iyz Izz  px py pz r00..r22`
/// (inertia about the centre of mass in the body frame; placement of the body
/// frame in the joint frame).
fn write_tree(model: &Model, path: &Path) -> Vec<sinew_model::CoordIndex> {
    let mut out = String::new();
    let _ = writeln!(out, "gravity {} {} {}", model.gravity().x, model.gravity().y, model.gravity().z);
    // Pinocchio joint index of the last sub-joint of each Sinew body (-1 = universe).
    let mut body_joint: Vec<i64> = vec![-1; model.bodies().len()];
    // Placement of each body frame in that joint's frame.
    let mut body_in_joint: Vec<Isometry3<f64>> = vec![Isometry3::identity(); model.bodies().len()];
    let mut coord_order = Vec::new();
    let mut n_joints = 0i64;
    for joint in model.joints() {
        let JointKind::Transform(_) = &joint.kind else { panic!("only transform joints") };
        let parent = joint.parent;
        let mut parent_joint = body_joint[parent];
        // Pending placement from the parent joint frame.
        let mut pending = body_in_joint[parent] * joint.x_parent_f;
        // Translations (F-fixed axes) first.
        let mut const_t = Vector3::zeros();
        for a in joint.axes.iter().filter(|a| a.kind == AxisKind::Translation) {
            match a.coordinate {
                None => const_t += a.axis.into_inner() * a.function.value(0.0),
                Some(c) => {
                    let ax = a.axis.into_inner();
                    let _ = writeln!(out, "joint {} {} P {} {} {}{}", model.coordinates()[c].name, parent_joint, ax.x, ax.y, ax.z, iso_line(&pending));
                    parent_joint = n_joints;
                    n_joints += 1;
                    coord_order.push(c);
                    pending = Isometry3::identity();
                }
            }
        }
        // F-fixed constant translation: applies in F, before the rotations.
        // The sub-joint frames of prismatic joints keep F's orientation, so
        // a translation in F is a translation in the current frame.
        pending *= Translation3::from(const_t);
        for a in joint.axes.iter().filter(|a| a.kind == AxisKind::Rotation) {
            match a.coordinate {
                None => {
                    let f = a.function.value(0.0);
                    pending *= UnitQuaternion::from_rotation_matrix(&Rotation3::from_axis_angle(&a.axis, f));
                }
                Some(c) => {
                    let ax = a.axis.into_inner();
                    let _ = writeln!(out, "joint {} {} R {} {} {}{}", model.coordinates()[c].name, parent_joint, ax.x, ax.y, ax.z, iso_line(&pending));
                    parent_joint = n_joints;
                    n_joints += 1;
                    coord_order.push(c);
                    pending = Isometry3::identity();
                }
            }
        }
        let child = joint.child;
        body_joint[child] = parent_joint;
        body_in_joint[child] = pending * joint.x_child_m.inverse();
        let b = &model.bodies()[child];
        let i: Matrix3<f64> = b.inertia_com;
        let _ = writeln!(
            out,
            "body {} {} {} {} {} {} {} {} {} {} {} {}",
            parent_joint,
            b.mass_kg,
            b.mass_center_m.x,
            b.mass_center_m.y,
            b.mass_center_m.z,
            i[(0, 0)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 1)],
            i[(1, 2)],
            i[(2, 2)],
            iso_line(&body_in_joint[child]).trim()
        );
    }
    std::fs::write(path, out).unwrap();
    coord_order
}

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/bench_pinocchio".into()));
    std::fs::create_dir_all(&dir).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let full = sinew_io::osim::load(&root.join("tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim")).unwrap();
    let model = freeze(&full);
    let order = write_tree(&model, &dir.join("tree.txt"));
    assert_eq!(order.len(), model.nq());
    let nq = model.nq();
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut id = InverseDynamics::new(&model);
    let mut tau = vec![0.0; nq];
    let mut text = String::new();
    let mut states = Vec::new();
    for _ in 0..1000 {
        let q: Vec<f64> = (0..nq).map(|_| rnd()).collect();
        let qd: Vec<f64> = (0..nq).map(|_| 3.0 * rnd()).collect();
        let qdd: Vec<f64> = (0..nq).map(|_| 20.0 * rnd()).collect();
        states.push((q, qd, qdd));
    }
    for (q, qd, qdd) in states.iter().take(20) {
        id.rnea(&model, q, qd, qdd, &mut tau).unwrap();
        for v in [q, qd, qdd, &tau] {
            let line: Vec<String> = order.iter().map(|&c| format!("{:.17e}", v[c])).collect();
            let _ = writeln!(text, "{}", line.join(" "));
        }
    }
    std::fs::write(dir.join("states.txt"), text).unwrap();
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..20 {
            for (q, qd, qdd) in &states {
                id.rnea(&model, q, qd, qdd, &mut tau).unwrap();
                sink += tau[3];
            }
        }
        best = best.min(t.elapsed().as_secs_f64() / (20 * states.len()) as f64);
    }
    println!("Sinew RNEA, frozen gait2392 ({nq} coordinates, {} bodies): {:.0} ns/call (sink {sink:.1})", model.bodies().len() - 1, best * 1e9);
    println!("wrote {}/tree.txt and states.txt", dir.display());
}
