//! The `.osim` writer on every model file of the repository (`models/` and
//! `tests/data/`): load → write → load gives the same model, bit for bit,
//! both ways the writer works (editing the source document in place, and
//! generating from the model).

use std::path::{Path, PathBuf};

use sinew_io::osim;
use sinew_io::osim_write::{SourceDocument, WriteOptions, to_osim};
use sinew_model::BodyIndex;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn model_files() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for dir in ["models", "tests/data"] {
        let mut stack = vec![root().join(dir)];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|x| x == "osim") {
                    out.push(p);
                }
            }
        }
    }
    out.sort();
    assert!(out.len() >= 10, "expected the repository's model files, found {}", out.len());
    out
}

#[test]
fn round_trip_is_exact_for_every_model() {
    for f in model_files() {
        let src = SourceDocument::read(&f).unwrap();
        let m = &src.model;
        for (way, source) in [("in place", Some(&src)), ("generated", None)] {
            let w = to_osim(m, source, &WriteOptions::default()).unwrap();
            let back = osim::parse(&w.text, Path::new("written.osim")).unwrap_or_else(|e| panic!("{} ({way}): {e}", f.display()));
            if way == "generated" && has_gcv(m) {
                // A GCVSpline keeps only its fitted coefficients, so its
                // knot values are re-evaluated (to rounding): the poses
                // agree to rounding instead of bit for bit.
                fk_agree(&back, m, 1e-14);
                continue;
            }
            // A 4.x file keeps ground's wrap objects in <Ground>, which the
            // loader reads after the bodies'; a 1.x file had ground first.
            let mut expected = m.clone().into_builder();
            if way == "generated" || !src.is_4x() {
                expected.wrap_objects.sort_by_key(|w| w.body == BodyIndex::GROUND);
                // 3.0's `isDisabled` is written as 4.x's `appliesForce`.
                for f in expected.forces.iter_mut() {
                    if f.texts.remove("isDisabled").is_some() && !f.applies_force {
                        f.texts.insert("appliesForce".into(), "false".into());
                    }
                }
            }
            let expected = expected.build().unwrap();
            assert!(back == expected, "{} ({way}, {:?}): the model read back differs: {}", f.display(), w.notes, first_difference(&back, &expected));
        }
    }
}

/// The first part of two models that differs, for messages.
fn first_difference(a: &sinew_model::Model, b: &sinew_model::Model) -> String {
    if a.name() != b.name() || a.gravity() != b.gravity() {
        return "name or gravity".into();
    }
    for (x, y) in a.bodies().iter().zip(b.bodies()) {
        if x != y {
            return format!("body {x:?} vs {y:?}");
        }
    }
    for (x, y) in a.joints().iter().zip(b.joints()) {
        if x != y {
            return format!("joint {x:?}\nvs {y:?}");
        }
    }
    for (x, y) in a.coordinates().iter().zip(b.coordinates()) {
        if x != y {
            return format!("coordinate {x:?} vs {y:?}");
        }
    }
    for (x, y) in a.markers().iter().zip(b.markers()) {
        if x != y {
            return format!("marker {x:?} vs {y:?}");
        }
    }
    for (x, y) in a.forces().iter().zip(b.forces()) {
        if x != y {
            return format!("force {x:?}\nvs {y:?}");
        }
    }
    for (x, y) in a.wrap_objects().iter().zip(b.wrap_objects()) {
        if x != y {
            return format!("wrap {x:?} vs {y:?}");
        }
    }
    if a.couplers() != b.couplers() || a.point_constraints() != b.point_constraints() {
        return "constraints".into();
    }
    format!(
        "counts: bodies {} {}, joints {} {}, markers {} {}, forces {} {}, wraps {} {}",
        a.bodies().len(),
        b.bodies().len(),
        a.joints().len(),
        b.joints().len(),
        a.markers().len(),
        b.markers().len(),
        a.forces().len(),
        b.forces().len(),
        a.wrap_objects().len(),
        b.wrap_objects().len()
    )
}

fn has_gcv(m: &sinew_model::Model) -> bool {
    let gcv = |f: &sinew_model::Function| matches!(f, sinew_model::Function::Gcv(_));
    m.joints().iter().flat_map(|j| &j.axes).any(|a| gcv(&a.function)) || m.couplers().iter().any(|c| gcv(&c.function))
}

/// Body poses of two models at 25 seeded random poses agree within `tol` m.
fn fk_agree(a: &sinew_model::Model, b: &sinew_model::Model, tol: f64) {
    let mut wa = sinew_model::Workspace::new(a);
    let mut wb = sinew_model::Workspace::new(b);
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..25 {
        let mut q: Vec<f64> = a.coordinates().iter().map(|c| c.range[0].max(-3.0) + rnd() * (c.range[1].min(3.0) - c.range[0].max(-3.0))).collect();
        a.apply_couplers(&mut q);
        wa.forward_kinematics(a, &q).unwrap();
        wb.forward_kinematics(b, &q).unwrap();
        for (x, y) in wa.x_gb.iter().zip(&wb.x_gb) {
            assert!((x.translation.vector - y.translation.vector).norm() < tol);
            assert!(x.rotation.angle_to(&y.rotation) < tol);
        }
    }
}
