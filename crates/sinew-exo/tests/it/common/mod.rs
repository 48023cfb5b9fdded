//! Shared set-up: the bundled study file (a copy in this crate's test data), and a
//! one-body pendulum model.
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};
use sinew_model::*;

pub fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The bundled study file with a reduced gain sweep.
pub fn config(sweep: &[f64]) -> sinew_exo::experiment::ExperimentConfig {
    let mut cfg = sinew_exo::experiment::ExperimentConfig::read(&repo("tests/data/studies/exo_load_carriage.toml")).unwrap();
    cfg.controller.sweep_kp = sweep.to_vec();
    cfg
}

/// A point-mass-like pendulum: one body of mass `m` (kg) whose centre of
/// mass hangs `l` (m) below a pin about z at the ground origin, with central
/// inertia `i_c` (kg·m²) about each axis; coordinate `theta`.
pub fn pendulum(m: f64, l: f64, i_c: f64) -> Model {
    let mut b = ModelBuilder::new("pendulum");
    b.add_body(Body {
        name: "bob".into(),
        mass_kg: m,
        mass_center_m: Vector3::new(0.0, -l, 0.0),
        inertia_com: Matrix3::from_diagonal(&Vector3::new(i_c, i_c, i_c)),
    })
    .unwrap();
    b.coordinates = vec![Coordinate {
        name: "theta".into(),
        motion_type: MotionType::Rotational,
        default_value: 0.0,
        range: [-4.0, 4.0],
        clamped: false,
        locked: false,
        joint: 0,
    }];
    b.joints = vec![Joint {
        name: "pin".into(),
        kind: JointKind::Transform("PinJoint".into()),
        parent: BodyIndex::GROUND,
        child: BodyIndex(1),
        x_parent_f: Isometry3::identity(),
        x_child_m: Isometry3::identity(),
        axes: vec![TransformAxis {
            kind: AxisKind::Rotation,
            axis: Unit::new_normalize(Vector3::z()),
            coordinate: Some(CoordIndex(0)),
            function: Function::Linear { slope: 1.0, intercept: 0.0 },
        }],
        coordinates: vec![CoordIndex(0)],
    }];
    b.build().unwrap()
}
