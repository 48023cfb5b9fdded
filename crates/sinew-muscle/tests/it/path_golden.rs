//! Muscle paths against OpenSim 4.6: lengths, moment arms and lengthening
//! speeds, plus the identities they must satisfy.
//!
//! References: `tests/data/paths/<model>.json`, made by
//! `tools/opensim_ref/path_refs.py` with the `opensim` 4.6 Python package:
//! the default pose plus 20 random poses per model, each with a random
//! `q̇`; for every muscle `getLength`, `getLengtheningSpeed`,
//! `computeMomentArm` about every coordinate, and the current path (which
//! wrap objects were touched).
//!
//! Tolerances: lengths and moment arms within 1e-6 m (m/rad) on
//! paths OpenSim did not wrap at that pose and 1e-4 m on wrapped paths.
//! Speeds use the same split. Moment arms are compared in the
//! `MomentArmConvention::OpenSim` convention (which is what
//! `computeMomentArm` computes); the exact convention differs from it only
//! for moving points next to a point on the same body, checked separately.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use sinew_model::{CouplerConstraint, Function, Model, Workspace};
use sinew_muscle::path::{
    MomentArmConvention, MusclePath, PathWorkspace, WrapMethod, fold_couplers_row, qdot_from_opensim_speeds, to_opensim_coupled_moment_arms,
    to_opensim_speed_basis,
};

const TOL_UNWRAPPED: f64 = 1e-6;
const TOL_WRAPPED: f64 = 1e-4;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

struct Case {
    model: Model,
    paths: Vec<MusclePath>,
    /// Muscles whose path has a moving point next to a point on the same
    /// body (where the conventions differ).
    same_body_moving: Vec<bool>,
    samples: Vec<serde_json::Value>,
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn load_case(model_file: &str, reference: &str) -> Case {
    let model = sinew_io::osim::load(&root().join(model_file)).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(root().join(reference)).unwrap();
    let r: serde_json::Value = serde_json::from_str(&text).unwrap();
    let names: Vec<&str> = r["coordinates"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    let ours: Vec<&str> = model.coordinates().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(ours, names, "{model_file}: coordinate order");
    let mut paths = Vec::new();
    let mut same_body_moving = Vec::new();
    for m in r["muscles"].as_array().unwrap() {
        let name = m["name"].as_str().unwrap();
        let force = model.forces().iter().find(|f| f.name == name).unwrap_or_else(|| panic!("muscle {name} missing"));
        let path = MusclePath::new(&model, force).unwrap_or_else(|e| panic!("{e}"));
        let wraps = m["wraps"].as_array().unwrap();
        assert_eq!(path.n_wraps(), wraps.len(), "{name}: path wraps");
        for (i, w) in wraps.iter().enumerate() {
            assert_eq!(path.wrap_object_name(i), w["wrap_object"].as_str().unwrap());
            // The model's own method, as loaded from the .osim, is OpenSim's.
            assert_eq!(WrapMethod::parse(&force.wraps[i].method), WrapMethod::parse(w["method"].as_str().unwrap()), "{name}: wrap method");
        }
        let pts = &force.path;
        let moving = |i: usize| matches!(pts[i].kind, sinew_model::PathPointKind::Moving { .. });
        same_body_moving.push((1..pts.len()).any(|i| pts[i].body == pts[i - 1].body && (moving(i) || moving(i - 1))));
        paths.push(path);
    }
    let samples = r["samples"].as_array().unwrap().clone();
    assert!(samples.len() >= 21);
    Case { model, paths, same_body_moving, samples }
}

#[derive(Default, Debug)]
struct Worst {
    length: f64,
    moment_arm: f64,
    speed: f64,
    count: usize,
    /// (muscle, sample, coordinate) of the worst moment arm.
    where_ma: String,
    where_len: String,
}

impl Worst {
    fn update(&mut self, len_err: f64, ma_err: (f64, String), speed_err: f64, at: &str) {
        if len_err > self.length {
            self.length = len_err;
            self.where_len = at.to_string();
        }
        if ma_err.0 > self.moment_arm {
            self.moment_arm = ma_err.0;
            self.where_ma = format!("{at} {}", ma_err.1);
        }
        self.speed = self.speed.max(speed_err);
        self.count += 1;
    }
}

/// Compare every muscle at every sample with OpenSim; returns the worst
/// errors for unwrapped and wrapped paths and the number of current-path
/// mismatches (which wrap objects were touched).
fn compare(case: &Case, label: &str) -> (Worst, Worst, usize) {
    let model = &case.model;
    let nq = model.nq();
    let mut kin = Workspace::new(model);
    let mut pw = PathWorkspace::new();
    let mut ma = vec![0.0; nq];
    let mut scratch = vec![0.0; nq];
    let mut qdot = vec![0.0; nq];
    let (mut plain, mut wrapped) = (Worst::default(), Worst::default());
    let mut path_mismatch = 0;
    for (si, s) in case.samples.iter().enumerate() {
        let q = floats(&s["q"]);
        kin.forward_kinematics(model, &q).unwrap();
        // The reference's speeds are OpenSim generalized speeds u.
        qdot_from_opensim_speeds(model, &kin, &floats(&s["qdot"]), &mut qdot);
        for (mi, path) in case.paths.iter().enumerate() {
            let len = path.update(&kin, &mut pw);
            let ref_path: Vec<String> = s["path"][mi].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect();
            let ours = path.current_path_labels(&pw);
            if ours != ref_path {
                path_mismatch += 1;
                eprintln!("{label} sample {si} {}: path {ours:?} vs OpenSim {ref_path:?}", path.name());
            }
            let is_wrapped = ref_path.iter().any(|p| p.starts_with('~'));
            let len_err = (len - s["length"][mi].as_f64().unwrap()).abs();
            path.moment_arms(model, &kin, &pw, MomentArmConvention::OpenSim, &mut ma);
            to_opensim_speed_basis(model, &kin, &mut ma);
            let ref_ma = floats(&s["moment_arms"][mi]);
            let mut ma_err = (0.0, String::new());
            for k in 0..nq {
                let e = (ma[k] - ref_ma[k]).abs();
                if e > ma_err.0 {
                    ma_err = (e, model.coordinates()[k].name.clone());
                }
            }
            let speed = path.lengthening_speed(model, &kin, &pw, &qdot, MomentArmConvention::OpenSim, &mut scratch);
            let speed_err = (speed - s["speed"][mi].as_f64().unwrap()).abs();
            let at = format!("sample {si} {}", path.name());
            if is_wrapped { &mut wrapped } else { &mut plain }.update(len_err, ma_err, speed_err, &at);
        }
    }
    println!(
        "{label}: unwrapped ({} paths·poses): max |ΔL| = {:.3e} m ({}), max |Δr| = {:.3e} m ({}), max |Δv| = {:.3e} m/s",
        plain.count, plain.length, plain.where_len, plain.moment_arm, plain.where_ma, plain.speed
    );
    println!(
        "{label}: wrapped ({} paths·poses): max |ΔL| = {:.3e} m ({}), max |Δr| = {:.3e} m ({}), max |Δv| = {:.3e} m/s",
        wrapped.count, wrapped.length, wrapped.where_len, wrapped.moment_arm, wrapped.where_ma, wrapped.speed
    );
    println!("{label}: current-path mismatches: {path_mismatch}");
    (plain, wrapped, path_mismatch)
}

fn check_against_opensim(model_file: &str, reference: &str, label: &str) {
    let case = load_case(model_file, reference);
    let (plain, wrapped, mismatches) = compare(&case, label);
    assert_eq!(mismatches, 0, "{label}: current paths differ from OpenSim");
    assert!(plain.length <= TOL_UNWRAPPED, "{label}: unwrapped length error {:.3e} at {}", plain.length, plain.where_len);
    assert!(plain.moment_arm <= TOL_UNWRAPPED, "{label}: unwrapped moment-arm error {:.3e} at {}", plain.moment_arm, plain.where_ma);
    assert!(plain.speed <= TOL_UNWRAPPED, "{label}: unwrapped speed error {:.3e}", plain.speed);
    assert!(wrapped.length <= TOL_WRAPPED, "{label}: wrapped length error {:.3e} at {}", wrapped.length, wrapped.where_len);
    assert!(wrapped.moment_arm <= TOL_WRAPPED, "{label}: wrapped moment-arm error {:.3e} at {}", wrapped.moment_arm, wrapped.where_ma);
    assert!(wrapped.speed <= TOL_WRAPPED, "{label}: wrapped speed error {:.3e}", wrapped.speed);
}

#[test]
fn arm26_matches_opensim() {
    check_against_opensim("tests/data/models/arm26/arm26.osim", "tests/data/paths/arm26.json", "arm26");
}

#[test]
fn gait10dof18musc_matches_opensim() {
    check_against_opensim("tests/data/models/gait10dof18musc/subject01.osim", "tests/data/paths/subject01.json", "gait10dof18musc");
}

#[test]
fn gait2392_matches_opensim() {
    check_against_opensim(
        "tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim",
        "tests/data/paths/subject01_simbody_adjusted_StaticOp.json",
        "gait2392",
    );
}

#[test]
fn thoracoscapular_matches_opensim() {
    check_against_opensim(
        "tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim",
        "tests/data/paths/ThoracoscapularShoulderModel.json",
        "thoracoscapular",
    );
}

/// Exact moment arms vs a central difference of our own length, and the
/// exact lengthening speed vs a central difference along `q̇`.
///
/// Straight-line paths (`h = 1e-6`): the moment arm is the exact
/// derivative, so the bound is the difference's truncation and rounding
/// error (1e-7; the knee splines have knots 1.7e-4 rad apart, hence not
/// tighter).
///
/// Wrapped paths (`h = 1e-4`, larger because the wrap algorithms stop
/// iterating at tolerances, which makes the length piecewise smooth with
/// tiny jumps): OpenSim's moment arm (and ours) treats the tangent points
/// as fixed on the wrap body. That is the derivative of the length only if
/// the wrap is the locally shortest path (envelope theorem) — true for
/// OpenSim's sphere, approximately true for its cylinder and ellipsoid
/// constructions, and not for paths with several wrap objects (OpenSim's
/// tangency nudging of cylinders and stale tangent points). Each category
/// (wrap type touched on a single-wrap path, or any multi-wrap path) is
/// bounded by `tol` (m/rad) on the median and the maximum, over moment arms
/// of crossed coordinates, skipping poses where the set of touched wrap
/// objects changes within ±h. Measured values are printed.
fn check_fd(model_file: &str, reference: &str, label: &str, tol: &[(&str, f64, f64)]) {
    let case = load_case(model_file, reference);
    let model = &case.model;
    let nq = model.nq();
    let mut kin = Workspace::new(model);
    let mut pw = PathWorkspace::new();
    let mut ma = vec![0.0; nq];
    let mut scratch = vec![0.0; nq];
    let (h_plain, h_wrap) = (1e-6, 1e-4);
    let (mut worst_plain, mut worst_speed) = (0.0f64, 0.0f64);
    let mut where_plain = String::new();
    // category -> (errors, worst place)
    let mut wrapped: BTreeMap<String, (Vec<f64>, String)> = BTreeMap::new();
    let types: BTreeMap<&str, &str> = model.wrap_objects().iter().map(|w| (w.name.as_str(), w.type_name.as_str())).collect();
    let eval = |q: &[f64], kin: &mut Workspace, pw: &mut PathWorkspace| -> Vec<(f64, Vec<String>)> {
        kin.forward_kinematics(model, q).unwrap();
        case.paths.iter().map(|p| (p.update(kin, pw), p.current_path_labels(pw))).collect()
    };
    let shifted = |q: &[f64], dir: &[f64], h: f64| -> Vec<f64> { q.iter().zip(dir).map(|(a, b)| a + h * b).collect() };
    for (si, s) in case.samples.iter().enumerate() {
        let q = floats(&s["q"]);
        let qdot = floats(&s["qdot"]);
        // [h index][coordinate] -> (lengths at q + h e_k, at q - h e_k)
        let mut fd_evals = Vec::new();
        for h in [h_plain, h_wrap] {
            let mut per_k = Vec::new();
            for k in 0..nq {
                let mut e = vec![0.0; nq];
                e[k] = 1.0;
                per_k.push((eval(&shifted(&q, &e, h), &mut kin, &mut pw), eval(&shifted(&q, &e, -h), &mut kin, &mut pw)));
            }
            fd_evals.push(per_k);
        }
        let lp = eval(&shifted(&q, &qdot, h_plain), &mut kin, &mut pw);
        let lm = eval(&shifted(&q, &qdot, -h_plain), &mut kin, &mut pw);
        kin.forward_kinematics(model, &q).unwrap();
        for (mi, path) in case.paths.iter().enumerate() {
            path.update(&kin, &mut pw);
            let labels = path.current_path_labels(&pw);
            let touched: std::collections::BTreeSet<&str> = labels.iter().filter_map(|l| l.strip_prefix('~')).collect();
            path.moment_arms(model, &kin, &pw, MomentArmConvention::Exact, &mut ma);
            let (hi, h) = if touched.is_empty() { (0, h_plain) } else { (1, h_wrap) };
            for k in 0..nq {
                let (plus, minus) = (&fd_evals[hi][k].0[mi], &fd_evals[hi][k].1[mi]);
                if plus.1 != labels || minus.1 != labels {
                    continue; // wrap contact changes within ±h: not differentiable here
                }
                let fd = -(plus.0 - minus.0) / (2.0 * h);
                let e = (fd - ma[k]).abs();
                if touched.is_empty() {
                    if e > worst_plain {
                        worst_plain = e;
                        where_plain = format!("sample {si} {} {}: r = {:.9e}, fd = {:.9e}", path.name(), model.coordinates()[k].name, ma[k], fd);
                    }
                } else if ma[k].abs() > 1e-12 || fd.abs() > 1e-6 {
                    let cat = if path.n_wraps() > 1 {
                        "multi-wrap path".to_string()
                    } else {
                        format!("{} (single-wrap path)", types[touched.iter().next().unwrap()])
                    };
                    let entry = wrapped.entry(cat).or_default();
                    if entry.0.iter().all(|&x| e > x) {
                        entry.1 = format!("sample {si} {} {}: r = {:.6e}, fd = {:.6e}", path.name(), model.coordinates()[k].name, ma[k], fd);
                    }
                    entry.0.push(e);
                }
            }
            if touched.is_empty() && lp[mi].1 == labels && lm[mi].1 == labels {
                let speed = path.lengthening_speed(model, &kin, &pw, &qdot, MomentArmConvention::Exact, &mut scratch);
                worst_speed = worst_speed.max((speed - (lp[mi].0 - lm[mi].0) / (2.0 * h_plain)).abs());
            }
        }
    }
    println!(
        "{label}: exact moment arm vs central difference, straight paths: max {worst_plain:.3e} ({where_plain}); speed vs d/dt of length: max {worst_speed:.3e}"
    );
    assert!(worst_plain < 1e-7, "{label}: unwrapped moment arm vs FD {worst_plain:.3e} ({where_plain})");
    assert!(worst_speed < 1e-7, "{label}: speed vs FD {worst_speed:.3e}");
    for (cat, (errs, at)) in &mut wrapped {
        errs.sort_by(f64::total_cmp);
        let max = *errs.last().unwrap();
        let median = errs[errs.len() / 2];
        let p95 = errs[(errs.len() * 95) / 100];
        println!("{label}: wrapped, {cat}: {} moment arms, |r - fd| median {median:.2e}, 95% {p95:.2e}, max {max:.2e} ({at})", errs.len());
        let &(_, tol_median, tol_max) = tol.iter().find(|(c, _, _)| c == cat).unwrap_or_else(|| panic!("{label}: no bound for {cat}"));
        assert!(median <= tol_median, "{label}: {cat}: median |r - fd| {median:.3e} > {tol_median:.1e}");
        assert!(max <= tol_max, "{label}: {cat}: max |r - fd| {max:.3e} > {tol_max:.1e} ({at})");
    }
}

#[test]
fn arm26_moment_arms_are_length_derivatives() {
    // Measured (median, max): cylinder 5.9e-6, 1.5e-4; ellipsoid 4.6e-6,
    // 3.4e-4; multi-wrap (TRIlong) 2.6e-7, 8.2e-3.
    check_fd(
        "tests/data/models/arm26/arm26.osim",
        "tests/data/paths/arm26.json",
        "arm26",
        &[("WrapCylinder (single-wrap path)", 2e-5, 5e-4), ("WrapEllipsoid (single-wrap path)", 2e-5, 1e-3), ("multi-wrap path", 1e-5, 2e-2)],
    );
}

#[test]
fn gait2392_moment_arms_are_length_derivatives() {
    check_fd(
        "tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim",
        "tests/data/paths/subject01_simbody_adjusted_StaticOp.json",
        "gait2392",
        &[],
    );
}

#[test]
fn gait10dof18musc_moment_arms_are_length_derivatives() {
    check_fd("tests/data/models/gait10dof18musc/subject01.osim", "tests/data/paths/subject01.json", "gait10dof18musc", &[]);
}

#[test]
fn thoracoscapular_moment_arms_are_length_derivatives() {
    check_fd(
        "tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim",
        "tests/data/paths/ThoracoscapularShoulderModel.json",
        "thoracoscapular",
        // Measured (median, max): ellipsoid 2.2e-5, 2.7e-2 (serratus anterior
        // over the thorax: OpenSim's hybrid ellipsoid wrap is far from
        // length-minimising there); sphere 2.9e-11, 9.8e-11 (exact tangents:
        // the envelope theorem holds); multi-wrap 4.1e-6, 9.8e-2.
        &[("WrapEllipsoid (single-wrap path)", 1e-4, 5e-2), ("WrapSphere (single-wrap path)", 1e-9, 1e-9), ("multi-wrap path", 2e-5, 2e-1)],
    );
}

/// Where a moving point neighbours a point on its own body, OpenSim's
/// `computeMomentArm` leaves out the moving point's own motion, while its
/// `getLengtheningSpeed` includes it. The exact moment arms reproduce the
/// speed; the OpenSim-convention ones reproduce `computeMomentArm`
/// (checked above). Here: the exact ones must differ from OpenSim's for
/// those muscles (so the distinction is real) and give OpenSim's speed.
#[test]
fn thoracoscapular_same_body_moving_points() {
    let case = load_case("tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim", "tests/data/paths/ThoracoscapularShoulderModel.json");
    let model = &case.model;
    let nq = model.nq();
    let mut kin = Workspace::new(model);
    let mut pw = PathWorkspace::new();
    let mut ma = vec![0.0; nq];
    let mut by_muscle: BTreeMap<String, (f64, f64)> = BTreeMap::new();
    for s in &case.samples {
        let q = floats(&s["q"]);
        let u = floats(&s["qdot"]);
        kin.forward_kinematics(model, &q).unwrap();
        for (mi, path) in case.paths.iter().enumerate() {
            if !case.same_body_moving[mi] {
                continue;
            }
            path.update(&kin, &mut pw);
            path.moment_arms(model, &kin, &pw, MomentArmConvention::Exact, &mut ma);
            to_opensim_speed_basis(model, &kin, &mut ma);
            let ref_ma = floats(&s["moment_arms"][mi]);
            let diff = ma.iter().zip(&ref_ma).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            let speed = -ma.iter().zip(&u).map(|(a, b)| a * b).sum::<f64>();
            let sp_err = (speed - s["speed"][mi].as_f64().unwrap()).abs();
            let e = by_muscle.entry(path.name().to_string()).or_default();
            e.0 = e.0.max(diff);
            e.1 = e.1.max(sp_err);
        }
    }
    assert!(!by_muscle.is_empty());
    for (name, (diff, sp_err)) in &by_muscle {
        println!("{name}: exact vs OpenSim computeMomentArm max diff {diff:.3e} m; exact speed vs OpenSim {sp_err:.3e} m/s");
        assert!(*diff > 1e-5, "{name}: expected the conventions to differ");
        assert!(*sp_err < TOL_WRAPPED, "{name}: speed {sp_err:.3e}");
    }
}

/// Coupler constraints: with `q_elbow = f(q_shoulder)` added to arm26, the
/// folded moment arm about the shoulder equals the central difference of
/// the length along the constraint.
#[test]
fn coupled_coordinates_fold_by_the_chain_rule() {
    let model = sinew_io::osim::load(&root().join("tests/data/models/arm26/arm26.osim")).unwrap();
    let sh = model.coordinate_index("r_shoulder_elev").unwrap();
    let el = model.coordinate_index("r_elbow_flex").unwrap();
    let mut b = model.into_builder();
    b.couplers.push(CouplerConstraint {
        name: "test_coupler".into(),
        dependent: el,
        independent: sh,
        function: Function::Polynomial(vec![0.4, 0.9, 0.6]),
        scale_factor: 1.0,
    });
    let model = b.build().unwrap();
    let paths = MusclePath::all(&model).unwrap();
    let nq = model.nq();
    let mut kin = Workspace::new(&model);
    let mut pw = PathWorkspace::new();
    let mut r = vec![0.0; nq];
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for qs in [-0.3, 0.1, 0.4, 0.8] {
        let at = |x: f64, kin: &mut Workspace, pw: &mut PathWorkspace, p: &MusclePath| {
            let mut q = model.default_q();
            q[sh] = x;
            model.apply_couplers(&mut q);
            kin.forward_kinematics(&model, &q).unwrap();
            (p.update(kin, pw), p.is_wrapped(pw))
        };
        for p in &paths {
            let (lp, wp) = at(qs + h, &mut kin, &mut pw, p);
            let (lm, wm) = at(qs - h, &mut kin, &mut pw, p);
            let (_, w0) = at(qs, &mut kin, &mut pw, p);
            if wp || wm || w0 {
                continue; // straight-line paths only: the identity is exact there
            }
            p.moment_arms(&model, &kin, &pw, MomentArmConvention::Exact, &mut r);
            let mut q = model.default_q();
            q[sh] = qs;
            model.apply_couplers(&mut q);
            fold_couplers_row(&model, &q, &mut r);
            assert_eq!(r[el], 0.0);
            let fd = -(lp - lm) / (2.0 * h);
            worst = worst.max((r[sh] - fd).abs());
            checked += 1;
        }
    }
    println!("coupler chain rule: {checked} checks, max |r - fd| = {worst:.3e}");
    assert!(checked >= 8);
    assert!(worst < 1e-8, "{worst:.3e}");
}

/// The finite-difference moment arm API agrees with the exact moment arms
/// on straight-line paths (gait2392: no wrapping) and leaves the workspace
/// at the pose.
#[test]
fn length_difference_moment_arms_match_exact_on_straight_paths() {
    let case = load_case("tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim", "tests/data/paths/subject01_simbody_adjusted_StaticOp.json");
    let model = &case.model;
    let nq = model.nq();
    let mut kin = Workspace::new(model);
    let mut pw = PathWorkspace::new();
    let (mut fd, mut ma) = (vec![0.0; nq], vec![0.0; nq]);
    let mut worst: f64 = 0.0;
    for s in case.samples.iter().take(5) {
        let q = floats(&s["q"]);
        for path in &case.paths {
            path.moment_arms_by_length_difference(model, &q, 1e-6, &mut kin, &mut pw, &mut fd).unwrap();
            assert_eq!(kin.q, q);
            path.moment_arms(model, &kin, &pw, MomentArmConvention::Exact, &mut ma);
            worst = fd.iter().zip(&ma).map(|(a, b)| (a - b).abs()).fold(worst, f64::max);
        }
    }
    println!("moment_arms_by_length_difference vs exact (gait2392, 5 poses): max {worst:.3e}");
    assert!(worst < 1e-7, "{worst:.3e}");
}

/// Bad path definitions give errors that name the force and what is wrong.
#[test]
fn bad_paths_are_reported() {
    use sinew_muscle::path::PathError;
    let model = sinew_io::osim::load(&root().join("tests/data/models/arm26/arm26.osim")).unwrap();
    let tri = model.forces().iter().find(|f| f.name == "TRIlong").unwrap();

    let mut f = tri.clone();
    f.wraps[0].wrap_object = "nowhere".into();
    let e = MusclePath::new(&model, &f).unwrap_err();
    assert!(matches!(&e, PathError::UnknownWrapObject { force, wrap, .. } if force == "TRIlong" && wrap == "nowhere"), "{e}");

    let mut f = tri.clone();
    f.wraps[0].range = [2, 9];
    let e = MusclePath::new(&model, &f).unwrap_err();
    assert!(e.to_string().contains("range [2, 9]") && e.to_string().contains("5 points"), "{e}");

    let mut f = tri.clone();
    f.path.truncate(1);
    assert!(matches!(MusclePath::new(&model, &f), Err(PathError::TooFewPoints { count: 1, .. })));

    let mut m2 = model.clone().into_builder();
    let w = m2.wrap_objects.iter_mut().find(|w| w.name == "TRI").unwrap();
    w.quadrant = "+w".into();
    let e = MusclePath::new(&m2.clone().build().unwrap(), tri).unwrap_err();
    assert!(e.to_string().contains("quadrant '+w'"), "{e}");

    let mut m2 = model.clone().into_builder();
    let w = m2.wrap_objects.iter_mut().find(|w| w.name == "TRI").unwrap();
    w.dimensions.insert("radius".into(), vec![-0.01]);
    let e = MusclePath::new(&m2.clone().build().unwrap(), tri).unwrap_err();
    assert!(e.to_string().contains("TRI") && e.to_string().contains("positive"), "{e}");

    let mut m2 = model.clone().into_builder();
    let w = m2.wrap_objects.iter_mut().find(|w| w.name == "TRI").unwrap();
    w.type_name = "WrapTorus".into();
    let e = MusclePath::new(&m2.clone().build().unwrap(), tri).unwrap_err();
    assert!(e.to_string().contains("TRI") && e.to_string().contains("missing <inner_radius>"), "{e}");
    let w = m2.wrap_objects.iter_mut().find(|w| w.name == "TRI").unwrap();
    w.dimensions.insert("inner_radius".into(), vec![0.05]);
    w.dimensions.insert("outer_radius".into(), vec![0.04]);
    let e = MusclePath::new(&m2.clone().build().unwrap(), tri).unwrap_err();
    assert!(e.to_string().contains("outer_radius 0.04 must exceed inner_radius 0.05"), "{e}");

    let mut m2 = model.clone().into_builder();
    let w = m2.wrap_objects.iter_mut().find(|w| w.name == "TRI").unwrap();
    w.type_name = "WrapDoubleCylinderObst".into();
    let e = MusclePath::new(&m2.clone().build().unwrap(), tri).unwrap_err();
    assert!(matches!(&e, PathError::UnsupportedWrap { type_name, .. } if type_name == "WrapDoubleCylinderObst"), "{e}");
}

/// arm26 with a `CoordinateCouplerConstraint` (r_elbow_flex = 0.4 s² +
/// 0.9 s + 0.6, s = r_shoulder_elev) against OpenSim 4.6
/// (`tests/data/paths/arm26_coupler.json`): lengths, and `computeMomentArm`
/// about the independent coordinate (chain rule) and the dependent one
/// (per unit motion of the dependent coordinate along the constraint).
#[test]
fn arm26_coupler_matches_opensim() {
    let model = sinew_io::osim::load(&root().join("tests/data/models/arm26/arm26.osim")).unwrap();
    let text = std::fs::read_to_string(root().join("tests/data/paths/arm26_coupler.json")).unwrap();
    let r: serde_json::Value = serde_json::from_str(&text).unwrap();
    let sh = model.coordinate_index("r_shoulder_elev").unwrap();
    let el = model.coordinate_index("r_elbow_flex").unwrap();
    let mut b = model.into_builder();
    b.couplers.push(CouplerConstraint {
        name: "test_coupler".into(),
        dependent: el,
        independent: sh,
        function: Function::Polynomial(floats(&r["coupler"]["PolynomialFunction_coefficients_highest_first"])),
        scale_factor: 1.0,
    });
    let model = b.build().unwrap();
    let names: Vec<&str> = r["muscles"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    let paths: Vec<MusclePath> = names.iter().map(|n| MusclePath::new(&model, model.forces().iter().find(|f| f.name == *n).unwrap()).unwrap()).collect();
    let mut kin = Workspace::new(&model);
    let mut pw = PathWorkspace::new();
    let mut ma = vec![0.0; model.nq()];
    let (mut worst_len, mut worst_ma) = (0.0f64, 0.0f64);
    let samples = r["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 21);
    for s in samples {
        let mut q = floats(&s["q"]);
        let q_el = q[el];
        model.apply_couplers(&mut q);
        assert!((q[el] - q_el).abs() < 1e-12, "coupler function differs from the reference");
        kin.forward_kinematics(&model, &q).unwrap();
        for (mi, p) in paths.iter().enumerate() {
            worst_len = worst_len.max((p.update(&kin, &mut pw) - s["length"][mi].as_f64().unwrap()).abs());
            p.moment_arms(&model, &kin, &pw, MomentArmConvention::OpenSim, &mut ma);
            to_opensim_coupled_moment_arms(&model, &q, &mut ma);
            let want = floats(&s["moment_arms"][mi]);
            worst_ma = worst_ma.max((ma[sh] - want[sh]).abs()).max((ma[el] - want[el]).abs());
        }
    }
    println!("arm26 + coupler: max |ΔL| = {worst_len:.3e} m, max |Δr| (both coordinates) = {worst_ma:.3e} m");
    assert!(worst_len < TOL_UNWRAPPED && worst_ma < TOL_UNWRAPPED, "{worst_len:.3e} {worst_ma:.3e}");
}

#[test]
fn das3_simplified_matches_opensim() {
    check_against_opensim("tests/data/models/das3_simplified.osim", "tests/data/paths/das3_simplified.json", "das3_simplified");
}

/// The same at the poses of the das3 SO trial (every 10th frame of
/// `tests/data/das3/das3_movement.mot`).
#[test]
fn das3_simplified_trial_poses_match_opensim() {
    check_against_opensim("tests/data/models/das3_simplified.osim", "tests/data/paths/das3_simplified_movement.json", "das3_simplified (trial poses)");
}
