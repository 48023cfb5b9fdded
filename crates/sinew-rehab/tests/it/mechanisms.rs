//! Identities of the mechanism comparison on the project's arm model and a
//! Brunnstrom movement (models/das3_simplified.osim, motions/brunnstrom/).

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3xX, Vector3};
use sinew_id::preprocess::PrepOptions;
use sinew_model::BodyIndex;
use sinew_model::jacobian::{fold_couplers, point_jacobian};
use sinew_model::{Model, Workspace};
use sinew_rehab::end_effector::hand_force;
use sinew_rehab::exoskeleton::ShoulderCentre;
use sinew_rehab::{MechanismOptions, compare};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn das3() -> Model {
    sinew_io::osim::load(&root().join("tests/data/models/das3_simplified.osim")).unwrap()
}

fn movement(name: &str) -> sinew_io::storage::StorageTable {
    sinew_io::storage::read(&root().join(format!("tests/data/motions/brunnstrom/{name}.mot"))).unwrap()
}

fn opts() -> MechanismOptions {
    MechanismOptions { prep: PrepOptions { lowpass_hz: Some(6.0), ..Default::default() }, ..Default::default() }
}

const INDEPENDENT: [&str; 7] = ["plane_elv", "shoulder_elv", "axial_rot", "elbow_flexion", "pro_sup", "wrist_flex", "wrist_dev"];

/// Virtual work: the generalised force of a hand force F is Jᵀ F, the
/// derivative of F·p(q) along each independent coordinate with the rhythm
/// couplers applied (central differences, h = 1e-6).
#[test]
fn jt_f_is_the_virtual_work_of_the_hand_force() {
    let m = das3();
    let hand = m.body_index("hand").unwrap();
    let pt = Vector3::new(0.0, -0.05, 0.01);
    let force = Vector3::new(3.0, -7.0, 2.0);
    let mut q = m.default_q();
    for (name, v) in INDEPENDENT.iter().zip([0.4, 0.7, -0.2, 1.1, 0.3, 0.2, -0.1]) {
        q[m.coordinate_index(name).unwrap()] = v;
    }
    m.apply_couplers(&mut q);
    let mut ws = Workspace::new(&m);
    ws.forward_kinematics(&m, &q).unwrap();
    let mut jac = Matrix3xX::zeros(m.nq());
    let pg = ws.point_in_ground(hand, &pt);
    point_jacobian(&m, &ws, hand, &pg, &mut jac);
    fold_couplers(&m, &q, &mut jac);
    let h = 1e-6;
    for name in INDEPENDENT {
        let c = m.coordinate_index(name).unwrap();
        let mut work = [0.0; 2];
        for (s, w) in [1.0, -1.0].iter().zip(work.iter_mut()) {
            let mut qq = q.clone();
            qq[c] += s * h;
            m.apply_couplers(&mut qq);
            ws.forward_kinematics(&m, &qq).unwrap();
            *w = force.dot(&ws.point_in_ground(hand, &pt));
        }
        let fd = (work[0] - work[1]) / (2.0 * h);
        let jt = jac.column(c.0).dot(&force);
        assert!((fd - jt).abs() < 1e-7, "{name}: Jᵀ F {jt} vs finite difference {fd}");
    }
}

/// A demand that is exactly a hand force (τ = Jᵀ F₀) gives back F₀.
#[test]
fn hand_force_recovers_an_exact_demand() {
    let m = das3();
    let hand = m.body_index("hand").unwrap();
    let mut q = m.default_q();
    q[m.coordinate_index("shoulder_elv").unwrap()] = 0.5;
    q[m.coordinate_index("elbow_flexion").unwrap()] = 1.0;
    m.apply_couplers(&mut q);
    let mut ws = Workspace::new(&m);
    ws.forward_kinematics(&m, &q).unwrap();
    let mut jac = Matrix3xX::zeros(m.nq());
    let pg = ws.point_in_ground(hand, &Vector3::zeros());
    point_jacobian(&m, &ws, hand, &pg, &mut jac);
    fold_couplers(&m, &q, &mut jac);
    let cols: Vec<sinew_model::CoordIndex> = INDEPENDENT.iter().map(|n| m.coordinate_index(n).unwrap()).collect();
    let f0 = Vector3::new(-4.0, 12.0, 5.0);
    let tau: Vec<f64> = cols.iter().map(|&c| jac.column(c.0).dot(&f0)).collect();
    let f = hand_force(&jac, &cols, &tau, 0.0);
    assert!((f - f0).norm() < 1e-9, "{f} vs {f0}");
}

/// Folding conserves power: with q̇_d = g q̇_i for every coupled coordinate,
/// Σ_i τ̃_i q̇_i over the independent coordinates equals Σ_j τ_j q̇_j over all.
#[test]
fn folding_conserves_power() {
    let m = das3();
    let mut q = m.default_q();
    for (name, v) in INDEPENDENT.iter().zip([0.3, 1.2, 0.1, 0.8, -0.4, 0.2, 0.05]) {
        q[m.coordinate_index(name).unwrap()] = v;
    }
    m.apply_couplers(&mut q);
    let all: Vec<sinew_model::CoordIndex> = (0..m.nq()).map(sinew_model::CoordIndex).collect();
    let tau: Vec<f64> = (0..m.nq()).map(|j| 1.0 + 0.37 * j as f64 - 0.05 * (j * j) as f64).collect();
    let (indep, folded) = sinew_rehab::fold::fold_generalised_forces(&m, &all, std::slice::from_ref(&tau), std::slice::from_ref(&q));
    assert_eq!(indep.len(), 7);
    // Independent speeds, and the dependent ones by finite differences of the couplers.
    let qd_ind: Vec<f64> = (0..indep.len()).map(|k| 0.5 - 0.2 * k as f64).collect();
    let h = 1e-6;
    let mut qp = q.clone();
    let mut qm = q.clone();
    for (k, &c) in indep.iter().enumerate() {
        qp[c] += h * qd_ind[k];
        qm[c] -= h * qd_ind[k];
    }
    m.apply_couplers(&mut qp);
    m.apply_couplers(&mut qm);
    let qd: Vec<f64> = (0..m.nq()).map(|j| (qp[j] - qm[j]) / (2.0 * h)).collect();
    let p_all: f64 = tau.iter().zip(&qd).map(|(t, v)| t * v).sum();
    let p_ind: f64 = folded[0].iter().zip(&qd_ind).map(|(t, v)| t * v).sum();
    assert!(m.couplers().len() >= 2);
    assert!((p_all - p_ind).abs() < 1e-8, "power {p_all} vs folded {p_ind}");
}

/// Massless links change nothing; the links' share is linear in their mass.
#[test]
fn zero_mass_links_change_nothing_and_torques_are_linear_in_link_mass() {
    let m = das3();
    let table = movement("flexion_extension");
    let none = compare(&m, &table, &MechanismOptions { link_density_kg_m3: 0.0, ..opts() }).unwrap();
    for (h, x) in none.human_nm.iter().zip(&none.exoskeleton_nm) {
        for (a, b) in h.iter().zip(x) {
            assert!((a - b).abs() < 1e-10, "massless links: {a} vs {b}");
        }
    }
    // RNEA is linear in the inertial parameters, so the links' share of the
    // exoskeleton torque doubles with their density.
    let one = compare(&m, &table, &opts()).unwrap();
    let two = compare(&m, &table, &MechanismOptions { link_density_kg_m3: 2.0 * opts().link_density_kg_m3, ..opts() }).unwrap();
    let mut worst: f64 = 0.0;
    for f in 0..one.times_s.len() {
        for k in 0..one.coordinates.len() {
            let d1 = one.exoskeleton_nm[f][k] - one.human_nm[f][k];
            let d2 = two.exoskeleton_nm[f][k] - two.human_nm[f][k];
            worst = worst.max((d2 - 2.0 * d1).abs());
        }
    }
    assert!(worst < 1e-9, "link share not linear in mass: {worst}");
    // The links do add load (aluminium tubes of ~0.1 kg each).
    assert!(one.links.iter().all(|l| l.mass_kg > 0.05 && l.mass_kg < 0.2), "{:?}", one.links);
    let p = one.peaks();
    let se = p.iter().find(|j| j.coordinate == "shoulder_elv").unwrap();
    assert!(se.exoskeleton_nm > se.human_nm, "{se:?}");
}

/// The end-effector's applied and unsupplied torques add up to the demand,
/// and a point force at the wrist centre (the hand's origin) cannot turn the
/// wrist.
#[test]
fn end_effector_split_adds_up() {
    let m = das3();
    let c = compare(&m, &movement("horizontal_abduction_adduction"), &MechanismOptions { hand_point_m: Some(Vector3::zeros()), ..opts() }).unwrap();
    let wf = c.coordinates.iter().position(|n| n == "wrist_flex").unwrap();
    for f in 0..c.times_s.len() {
        for k in 0..c.coordinates.len() {
            assert!((c.end_effector_nm[f][k] + c.unsupplied_nm[f][k] - c.human_nm[f][k]).abs() < 1e-12);
        }
        assert!(c.end_effector_nm[f][wf].abs() < 1e-12, "hand origin force turned the wrist");
    }
}

/// Trajectory identities: a self-aligning shoulder and a spatial
/// end-effector reproduce the hand path (Fréchet 0, R² 1); a hinge fixed at
/// the start is off by exactly the glenohumeral excursion, which the
/// scapulohumeral rhythm makes non-zero when the arm elevates; the planar
/// device's end lies in its plane and its same-time error is the hand's
/// distance from that plane.
#[test]
fn trajectory_identities() {
    let m = das3();
    let table = movement("flexion_extension");
    let ideal = compare(&m, &table, &MechanismOptions { exo_shoulder: ShoulderCentre::Follow, end_effector_planar: false, ..opts() }).unwrap();
    for f in [&ideal.exoskeleton_fit, &ideal.end_effector_fit] {
        assert!(f.frechet_m < 1e-15, "{}", f.frechet_m); // p + c − c rounds
        assert!((f.r2.as_ref().unwrap().pooled - 1.0).abs() < 1e-15);
    }
    let c = compare(&m, &table, &opts()).unwrap();
    for f in 0..c.times_s.len() {
        let d = (c.exoskeleton_end_m[f] - c.hand_m[f]).norm();
        let e = (c.gh_centre_m[f] - c.gh_centre_m[0]).norm();
        assert!((d - e).abs() < 1e-15, "frame {f}: exo end off by {d}, GH moved {e}");
    }
    assert!(c.gh_excursion_m() > 0.005, "GH excursion {}", c.gh_excursion_m());
    // Fréchet ≤ the largest same-time distance (the diagonal coupling is admissible).
    assert!(c.exoskeleton_fit.frechet_m <= c.exoskeleton_fit.max_distance_m + 1e-15);
    assert!(c.exoskeleton_fit.frechet_m > 0.0);
    let plane = c.plane.unwrap();
    for (h, e) in c.hand_m.iter().zip(&c.end_effector_end_m) {
        assert!(plane.distance(e).abs() < 1e-14);
        assert!(((h - e).norm() - plane.distance(h).abs()).abs() < 1e-14);
    }
    // A hinge placed 10 mm off shifts the exoskeleton end by 10 mm at the start.
    let off = compare(&m, &table, &MechanismOptions { exo_shoulder_offset_m: Vector3::new(0.0, 0.0, 0.01), ..opts() }).unwrap();
    assert!(((off.exoskeleton_end_m[0] - off.hand_m[0]).norm() - 0.01).abs() < 1e-15);
}

#[test]
fn bad_options_are_errors_naming_the_problem() {
    let m = das3();
    let table = movement("elbow_flexion");
    let e = compare(&m, &table, &MechanismOptions { hand_body: "paw".into(), ..opts() }).unwrap_err();
    assert!(e.to_string().contains("'paw'"), "{e}");
    let e = compare(&m, &table, &MechanismOptions { cuff_stiffness_n_per_m: Some(-3.0), ..opts() }).unwrap_err();
    assert!(e.to_string().contains("cuff stiffness"), "{e}");
    let e = compare(&m, &table, &MechanismOptions { forearm_body: "hand".into(), hand_body: "radius".into(), ..opts() }).unwrap_err();
    assert!(e.to_string().contains("'hand'"), "{e}");
}

/// arm26 carries the hand on its forearm body: the forearm link ends at the
/// hand point; the shoulder centre is fixed to the (welded) base, so a fixed
/// hinge stays aligned (0 mm), and the links add load at both joints.
#[test]
fn arm26_forearm_link_ends_at_the_hand() {
    let m = sinew_io::osim::load(&root().join("tests/data/models/arm26/arm26.osim")).unwrap();
    let table = sinew_io::storage::read(&root().join("tests/data/id/arm26/arm26_InverseKinematics_os46.mot")).unwrap();
    let o =
        MechanismOptions { hand_body: "r_ulna_radius_hand".into(), upper_arm_body: "r_humerus".into(), forearm_body: "r_ulna_radius_hand".into(), ..opts() };
    let c = compare(&m, &table, &o).unwrap();
    let fore = m.body_index("r_ulna_radius_hand").unwrap();
    let elbow = sinew_rehab::links::proximal_centre(&m, fore).unwrap();
    let l = &c.links[1];
    let len = (c.hand_point_m - elbow).norm();
    assert!((l.mass_kg - 2700.0 * 1.445e-4 * len).abs() < 1e-12, "{l:?}");
    assert!((l.com_m - (elbow + c.hand_point_m) * 0.5).norm() < 1e-15);
    assert!(c.exoskeleton_fit.frechet_m < 1e-12);
    for p in c.peaks() {
        assert!(p.exoskeleton_nm > p.human_nm, "{p:?}");
    }
}

/// Bodies in the subtree of `root` (itself and everything below it).
fn subtree(m: &Model, root: usize) -> Vec<usize> {
    (0..m.bodies().len())
        .filter(|&b| {
            let mut x = b;
            loop {
                if x == root {
                    return true;
                }
                match m.joints().iter().find(|j| j.child == BodyIndex(x)) {
                    Some(j) => x = j.parent.0,
                    None => return false,
                }
            }
        })
        .collect()
}

/// Bearing loads against closed forms. Without links the exoskeleton's
/// bearing force at each joint of the arm is Newton's second law for the
/// subtree it carries, `F = Σ m (a_c − g)`, with the mass centres'
/// accelerations from central differences of their positions (forward
/// kinematics of the prepared coordinates, 100 Hz; O(h²) error); the
/// end-effector's is the same less the hand force, with moment less
/// `(p − o) × F` about the joint's child-frame origin `o`. The joints are the
/// chain from the humerus to the hand.
#[test]
fn bearing_loads_obey_newton_for_the_carried_subtree() {
    let m = das3();
    let table = movement("flexion_extension");
    let o = MechanismOptions { link_density_kg_m3: 0.0, ..opts() };
    let c = compare(&m, &table, &o).unwrap();
    let names: Vec<&str> = c.bearing.iter().map(|b| b.joint.as_str()).collect();
    let chain: Vec<String> = sinew_rehab::compare::arm_chain(&m, m.body_index("humerus").unwrap(), m.body_index("hand").unwrap())
        .iter()
        .map(|&j| m.joints()[j].name.clone())
        .collect();
    assert_eq!(names, chain);
    assert!(names.len() >= 3, "{names:?}");
    assert!(c.bearing.iter().all(|b| b.muscles.is_none()));
    let traj = sinew_id::preprocess::prepare(&m, &table, &o.prep).unwrap();
    let mut ws = Workspace::new(&m);
    let com: Vec<Vec<Vector3<f64>>> = traj
        .q
        .iter()
        .map(|q| {
            let mut q = q.clone();
            m.apply_couplers(&mut q);
            ws.forward_kinematics(&m, &q).unwrap();
            (0..m.bodies().len()).map(|b| ws.point_in_ground(BodyIndex(b), &m.bodies()[b].mass_center_m)).collect()
        })
        .collect();
    let n = traj.times_s.len();
    let hand = m.body_index("hand").unwrap();
    let (mut worst_newton, mut worst_ee) = (0.0f64, 0.0f64);
    let mut weight = 0.0f64;
    for b in &c.bearing {
        let j = m.joint_index(&b.joint).unwrap();
        let sub = subtree(&m, m.joints()[j].child.0);
        assert!(sub.contains(&hand.0));
        weight = weight.max(sub.iter().map(|&k| m.bodies()[k].mass_kg).sum::<f64>() * m.gravity().norm());
        for f in 1..n - 1 {
            let h = traj.times_s[f + 1] - traj.times_s[f];
            assert!((traj.times_s[f] - traj.times_s[f - 1] - h).abs() < 1e-9);
            let expect: Vector3<f64> =
                sub.iter().map(|&k| m.bodies()[k].mass_kg * ((com[f + 1][k] - 2.0 * com[f][k] + com[f - 1][k]) / (h * h) - m.gravity())).sum();
            worst_newton = worst_newton.max((b.exoskeleton.force_n[f] - expect).norm());
        }
        // The hand force's share, at every frame.
        for f in 0..n {
            let mut q = traj.q[f].clone();
            m.apply_couplers(&mut q);
            ws.forward_kinematics(&m, &q).unwrap();
            let p = ws.point_in_ground(hand, &c.hand_point_m);
            let origin = ws.point_in_ground(m.joints()[j].child, &m.joints()[j].x_child_m.translation.vector);
            let fh = c.hand_force_n[f];
            let df = b.end_effector.force_n[f] - (b.exoskeleton.force_n[f] - fh);
            let dm = b.end_effector.moment_nm[f] - (b.exoskeleton.moment_nm[f] - (p - origin).cross(&fh));
            worst_ee = worst_ee.max(df.norm()).max(dm.norm());
        }
    }
    eprintln!("bearing force vs Σ m (a_c − g): max |Δ| {worst_newton:.3e} N (carried weight up to {weight:.1} N); end-effector identity {worst_ee:.1e}");
    assert!(worst_newton < 1e-3 * weight, "{worst_newton} N");
    assert!(worst_ee < 1e-9, "{worst_ee}");
}

/// The muscles' bearing loads against OpenSim 4.6's JointReaction with the
/// same static-optimisation forces: OpenSim's SO of the das3 movement (IPOPT
/// tolerance 1e-8, reserves included) fed to both, the glenohumeral, elbow,
/// radioulnar and wrist reactions on the child in ground
/// (tests/data/das3/opensim46_JR_SO_ReactionLoads.sto,
/// tools/opensim_ref/bearing_refs.py). OpenSim's accelerations are forward
/// dynamics of those forces, Sinew's the motion's: they agree as far as SO
/// meets the equations of motion.
#[test]
fn muscle_bearing_loads_match_opensim_joint_reaction_on_so_forces() {
    let m = das3();
    let data = root().join("tests/data/das3");
    let coords = sinew_io::storage::read(&data.join("das3_movement.mot")).unwrap();
    let so = sinew_io::storage::read(&data.join("opensim46_SO_force.sto")).unwrap();
    let reference = sinew_io::storage::read(&data.join("opensim46_JR_SO_ReactionLoads.sto")).unwrap();
    let c = sinew_rehab::compare_with_so(&m, &coords, Some(&sinew_rehab::SoForces { model: &m, forces: &so, loads: None, paths: None }), &opts()).unwrap();
    assert_eq!(c.bearing.iter().map(|b| b.joint.as_str()).collect::<Vec<_>>(), ["glenohumeral", "elbow", "radioulnar", "wrist"]);
    assert_eq!(c.times_s.len(), reference.n_rows());
    for (t, r) in c.times_s.iter().zip(&reference.time_s) {
        assert!((t - r).abs() < 1e-9, "{t} vs {r}");
    }
    for b in &c.bearing {
        let mu = b.muscles.as_ref().unwrap();
        let label = format!("{}_on_{}_in_ground", b.joint, b.child_body);
        let col = |a: &str| reference.column(&format!("{label}_{a}")).unwrap_or_else(|| panic!("{label}_{a}"));
        let (fc, mc) = (["fx", "fy", "fz"].map(col), ["mx", "my", "mz"].map(col));
        let (mut peak_f, mut peak_m, mut err_f, mut err_m) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for (f, row) in reference.data.iter().enumerate() {
            let rf = Vector3::new(row[fc[0]], row[fc[1]], row[fc[2]]);
            let rm = Vector3::new(row[mc[0]], row[mc[1]], row[mc[2]]);
            peak_f = peak_f.max(rf.norm());
            peak_m = peak_m.max(rm.norm());
            err_f = err_f.max((mu.force_n[f] - rf).norm());
            err_m = err_m.max((mu.moment_nm[f] - rm).norm());
        }
        eprintln!(
            "{label}: peak |F| {peak_f:.1} N, max |ΔF| {err_f:.3e} N ({:.1e}); peak |M| {peak_m:.3} N·m, max |ΔM| {err_m:.3e} N·m ({:.1e})",
            err_f / peak_f,
            err_m / peak_m
        );
        assert!(err_f < 1e-5 * peak_f, "{label}: |ΔF| {err_f} N of peak {peak_f} N");
        assert!(err_m < 1e-5 * peak_m, "{label}: |ΔM| {err_m} N·m of peak {peak_m} N·m");
        // The muscles press the joint together: more than the passive arm
        // with the exoskeleton's links carries.
        assert!(peak_f > 2.0 * b.exoskeleton.peak_force_n(), "{label}: {peak_f} vs {}", b.exoskeleton.peak_force_n());
    }
}
