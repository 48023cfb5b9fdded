//! Hill-type muscle models against OpenSim 4.6.
//!
//! References: `tests/data/hill/*.json`, made by
//! `tools/opensim_ref/hill_refs.py` with the `opensim` 4.6 Python package
//! (see its docstring for the sampling). Muscles are built from the
//! `ForceElement`s `sinew_io` reads from the same `.osim` files, so the
//! property names and OpenSim defaults are exercised too.
//!
//! Tolerance: 1e-9 relative (to max(|reference|, 1), or to F₀ for forces in
//! newtons) wherever both sides evaluate the same closed form or Bézier
//! curve — OpenSim solves the Bézier parameter u to |x(u) − x| ≤ 2.2e-14 and
//! Thelen's f_V inverse by Newton's method to |Δṽ| < 1e-6 followed by one
//! more Newton step (quadratic convergence, so ≲ 1e-12), and Sinew solves
//! both to machine precision. The exception is the deprecated Thelen
//! muscle, whose isometric equilibrium OpenSim iterates only until tendon and
//! fibre forces agree within 0.01 N (`ERROR_LIMIT`), so its SO force is
//! compared to 0.02 N.

use std::path::{Path, PathBuf};

use serde_json::Value;
use sinew_model::{ForceElement, Model};
use sinew_muscle::hill::curves::{ActiveForceLengthCurve, FiberForceLengthCurve, ForceVelocityCurve, TendonForceLengthCurve};
use sinew_muscle::hill::{DeGroote2016, Millard2012, Muscle, MuscleKind, SmoothSegmentedFunction, Thelen2003};

const REL: f64 = 1e-9;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn json(name: &str) -> Value {
    let p = root().join("tests/data/hill").join(name);
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))).unwrap()
}

fn model(path: &str) -> Model {
    sinew_io::osim::load(&root().join(path)).unwrap_or_else(|e| panic!("{e}"))
}

fn force<'a>(m: &'a Model, name: &str) -> &'a ForceElement {
    m.forces().iter().find(|f| f.name == name).unwrap_or_else(|| panic!("muscle {name} missing"))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(|r| r.as_array().unwrap().iter().map(f).collect()).collect()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(f).collect()
}

/// Largest |a − b| / max(|b|, scale) seen, with a label for the report.
#[derive(Default)]
struct MaxErr {
    err: f64,
    at: String,
}

impl MaxErr {
    fn add(&mut self, ours: f64, theirs: f64, scale: f64, at: impl FnOnce() -> String) {
        let e = (ours - theirs).abs() / theirs.abs().max(scale);
        if e.is_nan() || e > self.err {
            self.err = if e.is_nan() { f64::INFINITY } else { e };
            self.at = format!("{} (ours {ours:e}, OpenSim {theirs:e})", at());
        }
    }
    fn check(&self, what: &str, tol: f64) {
        println!("{what}: max error {:.3e}{}", self.err, if self.err > 0.0 { format!(" at {}", self.at) } else { String::new() });
        assert!(self.err <= tol, "{what}: error {:e} > {tol:e} at {}", self.err, self.at);
    }
}

fn param(p: &Value, k: &str) -> Option<f64> {
    p.get(k).map(f)
}

fn build_curve(kind: &str, p: &Value) -> SmoothSegmentedFunction {
    match kind {
        "ActiveForceLengthCurve" => ActiveForceLengthCurve {
            min_norm_active_fiber_length: f(&p["min_norm_active_fiber_length"]),
            transition_norm_fiber_length: f(&p["transition_norm_fiber_length"]),
            max_norm_active_fiber_length: f(&p["max_norm_active_fiber_length"]),
            shallow_ascending_slope: f(&p["shallow_ascending_slope"]),
            minimum_value: f(&p["minimum_value"]),
        }
        .build(),
        "ForceVelocityCurve" => ForceVelocityCurve {
            concentric_slope_at_vmax: f(&p["concentric_slope_at_vmax"]),
            concentric_slope_near_vmax: f(&p["concentric_slope_near_vmax"]),
            isometric_slope: f(&p["isometric_slope"]),
            eccentric_slope_at_vmax: f(&p["eccentric_slope_at_vmax"]),
            eccentric_slope_near_vmax: f(&p["eccentric_slope_near_vmax"]),
            max_eccentric_velocity_force_multiplier: f(&p["max_eccentric_velocity_force_multiplier"]),
            concentric_curviness: f(&p["concentric_curviness"]),
            eccentric_curviness: f(&p["eccentric_curviness"]),
        }
        .build(),
        "FiberForceLengthCurve" => FiberForceLengthCurve {
            strain_at_zero_force: f(&p["strain_at_zero_force"]),
            strain_at_one_norm_force: f(&p["strain_at_one_norm_force"]),
            stiffness_at_low_force: param(p, "stiffness_at_low_force"),
            stiffness_at_one_norm_force: param(p, "stiffness_at_one_norm_force"),
            curviness: param(p, "curviness"),
        }
        .build(),
        "TendonForceLengthCurve" => TendonForceLengthCurve {
            strain_at_one_norm_force: f(&p["strain_at_one_norm_force"]),
            stiffness_at_one_norm_force: param(p, "stiffness_at_one_norm_force"),
            norm_force_at_toe_end: param(p, "norm_force_at_toe_end"),
            curviness: param(p, "curviness"),
        }
        .build(),
        other => panic!("unknown curve {other}"),
    }
    .unwrap()
}

/// Millard's four curves, standalone, value and two derivatives.
#[test]
fn millard_curves_match_opensim() {
    let r = json("millard_curves.json");
    for kind in ["ActiveForceLengthCurve", "ForceVelocityCurve", "FiberForceLengthCurve", "TendonForceLengthCurve"] {
        let (mut e0, mut e1, mut e2) = (MaxErr::default(), MaxErr::default(), MaxErr::default());
        let mut n = 0;
        for c in r["curves"].as_array().unwrap().iter().filter(|c| c["kind"] == kind) {
            let curve = build_curve(kind, &c["params"]);
            let (x, y, dy, d2y) = (floats(&c["x"]), floats(&c["y"]), floats(&c["dy"]), floats(&c["d2y"]));
            for i in 0..x.len() {
                let p = curve.eval(x[i]);
                let at = || format!("{kind} {} x={}", c["params"], x[i]);
                e0.add(p.value, y[i], 1.0, at);
                e1.add(p.d1, dy[i], 1.0, at);
                // d²y/dx² = (y_uu x_u − y_u x_uu)/x_u³ loses digits where
                // x_u is small (corner ends of steep sections) on both sides;
                // scale by the curve's largest curvature instead of 1.
                let scale = d2y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                e2.add(p.d2, d2y[i], scale, at);
                n += 1;
            }
        }
        assert!(n > 400, "{kind}: only {n} samples");
        e0.check(&format!("{kind} value"), REL);
        e1.check(&format!("{kind} dy/dx"), REL);
        e2.check(&format!("{kind} d2y/dx2 (relative to max |d2y|)"), 1e-7);
    }
}

/// Bézier curve derivatives against central differences of the value.
#[test]
fn millard_curve_derivatives_match_finite_differences() {
    let curves = [
        ActiveForceLengthCurve::default().build().unwrap(),
        ForceVelocityCurve::default().build().unwrap(),
        FiberForceLengthCurve::default().build().unwrap(),
        TendonForceLengthCurve::default().build().unwrap(),
    ];
    let ranges = [(0.3, 2.0), (-1.2, 1.2), (0.8, 1.9), (0.98, 1.08)];
    for (c, (a, b)) in curves.iter().zip(ranges) {
        let h = 1e-6 * (b - a);
        // The curvature of a corner rises from zero at its ends with a large
        // third derivative, so its difference quotient needs a smaller step
        // (truncation ~ h |y'''| ~ 1e-5 here, rounding ~ eps |y'| / h ~ 1e-8).
        let h2 = 1e-8 * (b - a);
        // Points off the knots: at a knot the third derivative jumps, so a
        // central difference of y' straddling it is off by O(h |y'''|).
        for i in 0..400 {
            let x = a + (b - a) * (i as f64 + 0.37) / 400.0;
            let p = c.eval(x);
            let fd1 = (c.value(x + h) - c.value(x - h)) / (2.0 * h);
            let fd2 = (c.derivative(x + h2) - c.derivative(x - h2)) / (2.0 * h2);
            assert!((p.d1 - fd1).abs() < 1e-6 * fd1.abs().max(1.0), "x={x}: {} vs {fd1}", p.d1);
            assert!((p.d2 - fd2).abs() < 1e-4 * fd2.abs().max(1.0), "x={x}: {} vs {fd2}", p.d2);
        }
    }
}

/// Thelen2003Muscle curves, active fibre force and SO force per activation.
#[test]
fn thelen2003_matches_opensim() {
    let r = json("thelen2003.json");
    let (mut fiber, mut fl, mut fpe, mut pen, mut strain, mut ft) =
        (MaxErr::default(), MaxErr::default(), MaxErr::default(), MaxErr::default(), MaxErr::default(), MaxErr::default());
    let (mut so, mut lm_err, mut pen_rigid) = (MaxErr::default(), MaxErr::default(), MaxErr::default());
    let mut n_so = 0;
    for entry in r["models"].as_array().unwrap() {
        let path = entry["model"].as_str().unwrap();
        let mdl = model(path);
        for m in entry["muscles"].as_array().unwrap() {
            let name = m["name"].as_str().unwrap();
            let fe = force(&mdl, name);
            let mus = Thelen2003::from_force_element(fe).unwrap_or_else(|e| panic!("{e}"));
            let f0 = mus.base.max_isometric_force_n;
            let lopt = mus.base.optimal_fiber_length_m;
            let lts = mus.base.tendon_slack_length_m;
            if let Some(rs) = m.get("fiber") {
                for s in rows(rs) {
                    let ours = mus.active_fiber_force_along_tendon(s[0], s[1], s[2]);
                    fiber.add(ours, s[3], f0, || format!("{name} a={} l={} v={}", s[0], s[1], s[2]));
                }
                let l_mt = f(&m["length_m"]);
                for s in rows(&m["state"]) {
                    let lm = s[0];
                    let ln = lm / lopt;
                    let at = || format!("{name} l_M={lm}");
                    fl.add(mus.active_force_length(ln).0, s[1], 1.0, at);
                    fpe.add(mus.passive_force_length(ln).0, s[2], 1.0, at);
                    let alpha = mus.pennation.pennation_angle(lm);
                    pen.add(alpha, s[3], 1.0, at);
                    let eps = (l_mt - lm * alpha.cos()) / lts - 1.0;
                    strain.add(eps, s[4], 1.0, at);
                    ft.add(mus.tendon_force_length(s[4]).0 * f0, s[5], f0, at);
                }
            }
            for s in rows(&m["so"]) {
                let at = || format!("{path} {name} L={} V={}", s[0], s[1]);
                so.add(mus.so_force_per_activation(s[0], s[1]), s[2], f0, at);
                let st = mus.rigid_tendon(s[0], s[1]);
                lm_err.add(mus.pennation.fiber_length(s[0], lts), s[3], 1.0, at);
                if s[3] > mus.pennation.minimum_fiber_length_m {
                    pen_rigid.add(st.pennation_angle_rad, s[4], 1.0, at);
                    // rigid-tendon identity l_M cos α = L_MT − l_Ts
                    assert!((st.fiber_length_m * st.cos_pennation - (s[0] - lts)).abs() < 1e-14);
                }
                // the enum dispatches to the same model
                let any = Muscle::from_force_element(fe).unwrap();
                assert_eq!(any.so_force_per_activation(s[0], s[1]), mus.so_force_per_activation(s[0], s[1]));
                n_so += 1;
            }
        }
    }
    assert!(n_so > 1000);
    fiber.check("Thelen2003 calcActiveFiberForceAlongTendon (F0 a f_L f_V cos α, rel. to F0)", REL);
    fl.check("Thelen2003 f_L", REL);
    fpe.check("Thelen2003 f_PE", REL);
    pen.check("Thelen2003 pennation angle", REL);
    strain.check("Thelen2003 tendon strain", REL);
    ft.check("Thelen2003 f_T (tendon force rel. to F0)", REL);
    lm_err.check("Thelen2003 rigid-tendon fibre length", REL);
    pen_rigid.check("Thelen2003 rigid-tendon pennation", REL);
    so.check("Thelen2003 SO force per activation (rel. to F0)", REL);
}

/// Thelen2003Muscle_Deprecated (arm26 read as in opensim-core's SO test).
#[test]
fn thelen2003_deprecated_matches_opensim() {
    let r = json("thelen2003_deprecated.json");
    let mdl = model(r["model"].as_str().unwrap());
    let mut worst = 0.0f64;
    let mut n = 0;
    for m in r["muscles"].as_array().unwrap() {
        let name = m["name"].as_str().unwrap();
        let mus = Muscle::from_force_element_as(force(&mdl, name), MuscleKind::Thelen2003Deprecated).unwrap();
        assert_eq!(mus.control_bounds(), (0.0, 1.0));
        for s in rows(&m["so"]) {
            let e = (mus.so_force_per_activation(s[0], s[1]) - s[2]).abs();
            // OpenSim stops its equilibrium iteration once tendon and fibre
            // forces agree within ERROR_LIMIT = 0.01 N; the tendon force then
            // differs from the exact root by less than that, times f_V ≤ 1.8.
            assert!(e < 0.02, "{name} L={} V={}: ours {} OpenSim {}", s[0], s[1], mus.so_force_per_activation(s[0], s[1]), s[2]);
            worst = worst.max(e);
            n += 1;
        }
    }
    assert!(n >= 200);
    println!("Thelen2003Muscle_Deprecated SO force per activation: max |error| {worst:.3e} N over {n} samples");
}

/// Millard2012EquilibriumMuscle: adjusted curve parameters, each muscle's
/// curves, SO force per activation and the rigid-tendon state.
#[test]
fn millard2012_matches_opensim() {
    let r = json("millard2012.json");
    let (mut curves, mut so, mut rigid_f, mut rigid_kin, mut passive) =
        (MaxErr::default(), MaxErr::default(), MaxErr::default(), MaxErr::default(), MaxErr::default());
    let mut n = 0;
    for entry in r["models"].as_array().unwrap() {
        let path = entry["model"].as_str().unwrap();
        let mdl = model(path);
        for m in entry["muscles"].as_array().unwrap() {
            let name = m["name"].as_str().unwrap();
            let mus = Millard2012::from_force_element(force(&mdl, name)).unwrap_or_else(|e| panic!("{e}"));
            let f0 = mus.base.max_isometric_force_n;
            assert_eq!(mus.base.ignore_tendon_compliance, m["ignore_tendon_compliance"].as_bool().unwrap(), "{name}");
            assert_eq!(mus.fiber_damping, f(&m["fiber_damping"]), "{name}");
            assert!((mus.minimum_fiber_length_m - f(&m["minimum_fiber_length_m"])).abs() < 1e-15, "{name}");
            // parameters after OpenSim's finalize-time adjustment
            let p = &m["params"];
            let fal = &mus.active_force_length_params;
            assert_eq!(fal.minimum_value, f(&p["ActiveForceLengthCurve"]["minimum_value"]), "{name}");
            assert_eq!(fal.min_norm_active_fiber_length, f(&p["ActiveForceLengthCurve"]["min_norm_active_fiber_length"]));
            let fv = &mus.force_velocity_params;
            assert_eq!(fv.concentric_slope_at_vmax, f(&p["ForceVelocityCurve"]["concentric_slope_at_vmax"]), "{name}");
            assert_eq!(fv.eccentric_slope_at_vmax, f(&p["ForceVelocityCurve"]["eccentric_slope_at_vmax"]), "{name}");
            assert_eq!(fv.isometric_slope, f(&p["ForceVelocityCurve"]["isometric_slope"]), "{name}");
            assert_eq!(mus.tendon_force_length_params.strain_at_one_norm_force, f(&p["TendonForceLengthCurve"]["strain_at_one_norm_force"]));
            for (key, c) in [("fal", &mus.active_force_length), ("fpe", &mus.fiber_force_length), ("fv", &mus.force_velocity), ("ft", &mus.tendon_force_length)]
            {
                for s in rows(&m["curves"][key]) {
                    curves.add(c.value(s[0]), s[1], 1.0, || format!("{name} {key} x={}", s[0]));
                }
            }
            for s in rows(&m["so"]) {
                let at = || format!("{path} {name} L={} V={}", s[0], s[1]);
                so.add(mus.so_force_per_activation(s[0], s[1]), s[2], f0, at);
                n += 1;
            }
            for s in rows(&m["rigid"]) {
                let st = mus.rigid_tendon(s[0], s[1]);
                let at = || format!("{path} {name} L={} V={}", s[0], s[1]);
                rigid_kin.add(st.fiber_length_m, s[2], 1.0, at);
                rigid_kin.add(st.pennation_angle_rad, s[3], 1.0, at);
                rigid_kin.add(st.fiber_velocity_mps, s[4], 1.0, at);
                rigid_kin.add(st.active_force_length_multiplier, s[5], 1.0, at);
                rigid_kin.add(st.force_velocity_multiplier, s[6], 1.0, at);
                rigid_kin.add(st.passive_force_multiplier, s[7], 1.0, at);
                rigid_f.add(st.active_force_per_activation_n, s[8], f0, at);
                passive.add(st.passive_force_along_tendon_n, s[9], f0, at);
            }
        }
    }
    assert!(n > 500);
    curves.check("Millard2012 per-muscle curves (after OpenSim's adjustments)", REL);
    so.check("Millard2012 SO force per activation (rel. to F0)", REL);
    rigid_kin.check("Millard2012 rigid tendon l_M, α, v_M, f_L, f_V, f_PE", REL);
    rigid_f.check("Millard2012 rigid tendon F0 f_L f_V cos α (rel. to F0)", REL);
    passive.check("Millard2012 rigid tendon F0 f_PE cos α (rel. to F0)", REL);
}

/// DeGrooteFregly2016Muscle curves and SO force per activation.
#[test]
fn degroote2016_matches_opensim() {
    let r = json("degroote2016.json");
    let (mut fl, mut dfl, mut fpe, mut dfpe, mut ft, mut dft, mut fv, mut finv, mut so) = Default::default();
    let mk = |scalars: &[(&str, f64)], texts: &[(&str, &str)]| ForceElement {
        name: "m".into(),
        type_name: "DeGrooteFregly2016Muscle".into(),
        applies_force: true,
        scalars: scalars.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        texts: texts.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
        nested_scalars: Default::default(),
        functions: Default::default(),
        vectors: Default::default(),
        path: Vec::new(),
        wraps: Vec::new(),
        coordinate: None,
        ..Default::default()
    };
    for c in r["curves"].as_array().unwrap() {
        let p = &c["params"];
        let ignore = if c["ignore_passive_fiber_force"].as_bool().unwrap() { "true" } else { "false" };
        let fe = mk(
            &[
                ("active_force_width_scale", f(&p["active_force_width_scale"])),
                ("passive_fiber_strain_at_one_norm_force", f(&p["passive_fiber_strain_at_one_norm_force"])),
                ("tendon_strain_at_one_norm_force", f(&p["tendon_strain_at_one_norm_force"])),
            ],
            &[("ignore_passive_fiber_force", ignore)],
        );
        let m = DeGroote2016::from_force_element(&fe).unwrap();
        for s in rows(&c["fl"]) {
            let (v, d) = m.active_force_length(s[0]);
            MaxErr::add(&mut fl, v, s[1], 1.0, || format!("{p} x={}", s[0]));
            MaxErr::add(&mut dfl, d, s[2], 1.0, || format!("{p} x={}", s[0]));
        }
        for s in rows(&c["fpe"]) {
            let (v, d) = m.passive_force_length(s[0]);
            MaxErr::add(&mut fpe, v, s[1], 1.0, || format!("{p} x={}", s[0]));
            MaxErr::add(&mut dfpe, d, s[2], 1.0, || format!("{p} x={}", s[0]));
        }
        for s in rows(&c["ft"]) {
            let (v, d) = m.tendon_force_length(s[0]);
            MaxErr::add(&mut ft, v, s[1], 1.0, || format!("{p} x={}", s[0]));
            MaxErr::add(&mut dft, d, s[2], 1.0, || format!("{p} x={}", s[0]));
        }
        for s in rows(&c["fv"]) {
            let v = DeGroote2016::force_velocity(s[0]).0;
            MaxErr::add(&mut fv, v, s[1], 1.0, || format!("v={}", s[0]));
            MaxErr::add(&mut finv, DeGroote2016::force_velocity_inverse(s[1]), s[2], 1.0, || format!("v={}", s[0]));
        }
    }
    for m in r["muscles"].as_array().unwrap() {
        let sc: Vec<(String, f64)> = m["scalars"].as_object().unwrap().iter().map(|(k, v)| (k.clone(), f(v))).collect();
        let sc: Vec<(&str, f64)> = sc.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        let mus = Muscle::from_force_element(&mk(&sc, &[])).unwrap();
        let f0 = mus.base().max_isometric_force_n;
        for s in rows(&m["so"]) {
            MaxErr::add(&mut so, mus.so_force_per_activation(s[0], s[1]), s[2], f0, || format!("{} L={} V={}", m["name"], s[0], s[1]));
        }
    }
    fl.check("DeGroote2016 f_L", REL);
    dfl.check("DeGroote2016 df_L/dl", REL);
    fpe.check("DeGroote2016 f_PE", REL);
    dfpe.check("DeGroote2016 df_PE/dl", REL);
    ft.check("DeGroote2016 f_T", REL);
    dft.check("DeGroote2016 df_T/dl", REL);
    fv.check("DeGroote2016 f_V", REL);
    finv.check("DeGroote2016 f_V inverse", REL);
    so.check("DeGroote2016 SO force per activation (rel. to F0)", REL);
}

/// Unsupported types and bad properties give errors naming the muscle.
#[test]
fn bad_input_is_reported() {
    let mdl = model("tests/data/models/arm26/arm26.osim");
    let mut fe = force(&mdl, "BIClong").clone();
    fe.type_name = "Delp1990Muscle_Deprecated".into();
    let e = Muscle::from_force_element(&fe).unwrap_err().to_string();
    assert!(e.contains("BIClong") && e.contains("Delp1990Muscle_Deprecated"), "{e}");
    let mut fe = force(&mdl, "BIClong").clone();
    fe.scalars.insert("optimal_fiber_length".into(), -0.1);
    let e = Muscle::from_force_element(&fe).unwrap_err().to_string();
    assert!(e.contains("BIClong") && e.contains("optimal_fiber_length"), "{e}");
    let mut fe = force(&mdl, "BIClong").clone();
    fe.texts.insert("ignore_tendon_compliance".into(), "maybe".into());
    let e = Muscle::from_force_element(&fe).unwrap_err().to_string();
    assert!(e.contains("ignore_tendon_compliance") && e.contains("maybe"), "{e}");
}

/// Every muscle of the shared models builds with its file's type (the
/// spring SO model has minimum_activation 0 with the damped Millard model,
/// which OpenSim accepts).
#[test]
fn all_shared_model_muscles_build() {
    let mut n = 0;
    for path in [
        "tests/data/models/arm26/arm26.osim",
        "tests/data/models/gait10dof18musc/subject01.osim",
        "tests/data/models/gait10dof18musc_spring_so/subject01_adjusted_spring.osim",
        "tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim",
        "tests/data/models/thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim",
    ] {
        let mdl = model(path);
        for fe in mdl.forces().iter().filter(|f| sinew_muscle::hill::is_supported_muscle(&f.type_name)) {
            let m = Muscle::from_force_element(fe).unwrap_or_else(|e| panic!("{path}: {e}"));
            let (lo, hi) = m.control_bounds();
            assert!(lo <= hi && hi == 1.0, "{path} {}: bounds {lo} {hi}", fe.name);
            n += 1;
        }
    }
    assert_eq!(n, 6 + 18 + 18 + 92 + 33);
}

/// Schutte1993Muscle_Deprecated against OpenSim 4.6 (`schutte1993.json`,
/// `tools/opensim_ref/schutte_refs.py`): the WristModel's 25 muscles and a
/// test model with default, partly default and pennated muscles.
///
/// * curves: each SimmSpline property (or OpenSim's default spline when the
///   property is absent) on a grid through and beyond its knots, 1e-12
///   (same spline in double precision);
/// * static optimisation: `calcInextensibleTendonActiveFiberForce(s, 1)`
///   from OpenSim's path length and speed, and the fibre length its
///   isometric iteration stops at, 1e-12 relative: Sinew runs OpenSim's
///   iteration step for step (its 0.01 N stopping rule included), so the two
///   agree to rounding, far below that rule.
#[test]
fn schutte1993_matches_opensim() {
    use sinew_muscle::hill::Schutte1993Deprecated;
    let r = json("schutte1993.json");
    let mut curves = MaxErr::default();
    let (mut so, mut lm) = (MaxErr::default(), MaxErr::default());
    let mut n = 0;
    for (path, data) in r["models"].as_object().unwrap() {
        let mdl = model(path);
        for (name, cs) in data["curves"].as_object().unwrap() {
            let m = Schutte1993Deprecated::from_force_element(force(&mdl, name)).unwrap();
            for (cname, c) in cs.as_object().unwrap() {
                let present = force(&mdl, name).functions.contains_key(cname);
                assert_eq!(present, !c["is_default"].as_bool().unwrap(), "{name} {cname}: property present");
                for (x, y) in floats(&c["x"]).iter().zip(floats(&c["y"])) {
                    let ours = match cname.as_str() {
                        "tendon_force_length_curve" => m.tendon_force_length.value(*x),
                        "active_force_length_curve" => m.active_force_length.value(*x),
                        // OpenSim's own default passive spline is only a
                        // property value; the muscle uses the exponential
                        // then (checked through the SO force below).
                        _ => match &m.passive_force_length {
                            Some(f) => f.value(*x),
                            None => continue,
                        },
                    };
                    curves.add(ours, y, 1.0, || format!("{name} {cname} x={x}"));
                }
            }
        }
        for (name, samples) in data["so"].as_object().unwrap() {
            let fe = force(&mdl, name);
            let mus = Muscle::from_force_element(fe).unwrap();
            let Muscle::Schutte1993Deprecated(sm) = &mus else { panic!("{name}: not a Schutte muscle") };
            let f0 = sm.base.max_isometric_force_n;
            for s in rows(samples) {
                let (l, v) = (s[0], s[1]);
                so.add(mus.so_force_per_activation(l, v), s[2], f0, || format!("{name} L={l} V={v}"));
                lm.add(sm.isometric_force(l, 1.0).fiber_length_m, s[3], sm.base.optimal_fiber_length_m, || format!("{name} L={l}"));
                n += 1;
            }
        }
    }
    assert!(n >= 25 * 15 + 3 * 15, "{n} samples");
    curves.check("Schutte1993 curves", 1e-12);
    so.check("Schutte1993 SO force per activation (rel. to F0)", 1e-12);
    lm.check("Schutte1993 isometric fibre length (rel. to l_opt)", 1e-12);
}
