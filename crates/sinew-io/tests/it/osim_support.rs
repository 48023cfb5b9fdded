//! What the `.osim` loader decides as OpenSim 4.6 decides it — the motion
//! type of each coordinate (which decides the degree columns of `.mot`
//! files) and the coordinate order of a `CustomJoint` — and the elements it
//! refuses unless unsupported elements are allowed.
//!
//! The expected motion types are those `Coordinate::getMotionType` reports
//! in OpenSim 4.6 (`CustomJoint::constructCoordinates`, checked on the
//! public models by `tools/opensim_ref/model_matrix.py`); the Rajagopal 2016
//! left hip is the case that motivated the rule's slope −1 branch.

use std::path::Path;

use sinew_io::IoError;
use sinew_io::osim::{self, LoadOptions};
use sinew_model::CoordIndex;
use sinew_model::MotionType;

/// A one-body model whose CustomJoint axes are given by `axes` (XML of the
/// `TransformAxis` elements) with coordinates `coords` declared in order.
fn custom(coords: &[&str], axes: &str, extra: &str) -> String {
    let decl: String = coords.iter().map(|c| format!("<Coordinate name=\"{c}\"><range>-1 1</range></Coordinate>")).collect();
    format!(
        r#"<OpenSimDocument Version="40000"><Model name="m"><Ground name="ground"/>
  <BodySet><objects><Body name="b"><mass>1</mass><inertia>1 1 1 0 0 0</inertia></Body></objects></BodySet>
  <JointSet><objects><CustomJoint name="j"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>
    <coordinates>{decl}</coordinates><SpatialTransform>{axes}</SpatialTransform></CustomJoint></objects></JointSet>
  {extra}
</Model></OpenSimDocument>"#
    )
}

fn axis(name: &str, coord: &str, dir: &str, function: &str) -> String {
    format!("<TransformAxis name=\"{name}\"><coordinates>{coord}</coordinates><axis>{dir}</axis>{function}</TransformAxis>")
}

fn linear(slope: f64) -> String {
    format!("<LinearFunction name=\"function\"><coefficients>{slope} 0</coefficients></LinearFunction>")
}

const SPLINE: &str = "<SimmSpline name=\"function\"><x>-1 0 1</x><y>0 0.1 0.3</y></SimmSpline>";

fn types(text: &str) -> Vec<(String, MotionType)> {
    let m = osim::parse(text, Path::new("m.osim")).unwrap_or_else(|e| panic!("{e}"));
    m.coordinates().iter().map(|c| (c.name.clone(), c.motion_type)).collect()
}

#[test]
fn slope_minus_one_is_rotational_as_in_opensim() {
    // Rajagopal 2016 hip_l: adduction and rotation through slope −1.
    let t = custom(
        &["flex", "add", "rot"],
        &[axis("rotation1", "flex", "0 0 1", &linear(1.0)), axis("rotation2", "add", "1 0 0", &linear(-1.0)), axis("rotation3", "rot", "0 1 0", &linear(-1.0))]
            .concat(),
        "",
    );
    assert_eq!(types(&t), vec![("flex".into(), MotionType::Rotational), ("add".into(), MotionType::Rotational), ("rot".into(), MotionType::Rotational)]);
}

#[test]
fn other_slopes_splines_and_multipliers_are_coupled() {
    let mult = format!("<MultiplierFunction name=\"function\"><function>{}</function><scale>1.0</scale></MultiplierFunction>", linear(1.0));
    let t = custom(
        &["a", "b", "c"],
        &[axis("rotation1", "a", "0 0 1", &linear(2.0)), axis("rotation2", "b", "1 0 0", SPLINE), axis("translation1", "c", "1 0 0", &mult)].concat(),
        "",
    );
    assert!(types(&t).iter().all(|(_, m)| *m == MotionType::Coupled), "{:?}", types(&t));
}

#[test]
fn the_last_pure_axis_decides() {
    // `k` drives rotation1 linearly and translation1 linearly: OpenSim's loop
    // over the axes overwrites, so translational. `s` drives a spline
    // rotation and then a pure translation: translational; `r` a pure
    // rotation and then a spline translation: stays rotational.
    let t = custom(
        &["k", "s", "r"],
        &[
            axis("rotation1", "k", "0 0 1", &linear(1.0)),
            axis("rotation2", "s", "1 0 0", SPLINE),
            axis("rotation3", "r", "0 1 0", &linear(-1.0)),
            axis("translation1", "k", "1 0 0", &linear(1.0)),
            axis("translation2", "s", "0 1 0", &linear(1.0)),
            axis("translation3", "r", "0 0 1", SPLINE),
        ]
        .concat(),
        "",
    );
    assert_eq!(types(&t), vec![("k".into(), MotionType::Translational), ("s".into(), MotionType::Translational), ("r".into(), MotionType::Rotational)]);
}

#[test]
fn custom_joint_coordinates_follow_the_transform_order() {
    // Declared b, a; the transform uses a first: OpenSim 4.6 lists a, b.
    let t = custom(&["b", "a"], &[axis("rotation1", "a", "0 0 1", &linear(1.0)), axis("rotation2", "b", "1 0 0", &linear(1.0))].concat(), "");
    let m = osim::parse(&t, Path::new("m.osim")).unwrap();
    let names: Vec<&str> = m.coordinates().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["a", "b"]);
    // The axes still drive the right coordinates.
    assert_eq!(m.joints()[0].axes[0].coordinate, Some(CoordIndex(0)));
    assert_eq!(m.joints()[0].axes[1].coordinate, Some(CoordIndex(1)));
}

const WELD: &str = r#"<ConstraintSet><objects><WeldConstraint name="glue"><isEnforced>true</isEnforced>
  <socket_frame1>/ground</socket_frame1><socket_frame2>/bodyset/b</socket_frame2></WeldConstraint>
  <WeldConstraint name="off"><isEnforced>false</isEnforced></WeldConstraint></objects></ConstraintSet>"#;

#[test]
fn unmodelled_constraints_are_listed_with_their_line() {
    let t = custom(&["a"], &axis("rotation1", "a", "0 0 1", &linear(1.0)), WELD);
    let m = osim::parse(&t, Path::new("m.osim")).unwrap();
    assert_eq!(m.unsupported_constraints().len(), 1, "the disabled one does nothing");
    let u = &m.unsupported_constraints()[0];
    assert_eq!((u.element_type.as_str(), u.name.as_str()), ("WeldConstraint", "glue"));
    let line = t.lines().position(|l| l.contains("name=\"glue\"")).unwrap() + 1;
    assert_eq!(u.line, Some(line));
    assert!(u.to_string().starts_with(&format!("WeldConstraint 'glue' (line {line}): ")), "{u}");
}

#[test]
fn components_and_prescribed_coordinates_are_refused_unless_allowed() {
    let comp = r#"<components><PhysicalOffsetFrame name="f"><socket_parent>/ground</socket_parent></PhysicalOffsetFrame>
      <PointToPointSpring name="spring"><stiffness>10</stiffness></PointToPointSpring></components>"#;
    let t = custom(&["a"], &axis("rotation1", "a", "0 0 1", &linear(1.0)), comp).replace(
        "<range>-1 1</range></Coordinate>",
        "<range>-1 1</range><prescribed>true</prescribed><prescribed_function><Constant><value>0.2</value></Constant></prescribed_function></Coordinate>",
    );
    match osim::parse(&t, Path::new("m.osim")) {
        Err(e @ IoError::Unsupported { .. }) => {
            let s = e.to_string();
            assert!(s.starts_with("m.osim: 2 element(s)"), "{s}");
            assert!(s.contains("PointToPointSpring 'spring' (line ") && s.contains("Coordinate 'a' (line "), "{s}");
            assert!(s.contains("--allow-unsupported"), "{s}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    let m = osim::parse_with(&t, Path::new("m.osim"), &LoadOptions { allow_unsupported: true }).unwrap();
    let dropped: Vec<&str> = m.dropped().iter().map(|d| d.name.as_str()).collect();
    assert_eq!(dropped, ["spring", "a"]);
}

#[test]
fn force_elements_keep_their_line() {
    let force = r#"<ForceSet><objects>
      <ExpressionBasedCoordinateForce name="knee_spring"><coordinate>a</coordinate><expression>-10*q</expression></ExpressionBasedCoordinateForce>
    </objects></ForceSet>"#;
    let t = custom(&["a"], &axis("rotation1", "a", "0 0 1", &linear(1.0)), force);
    let m = osim::parse(&t, Path::new("m.osim")).unwrap();
    let line = t.lines().position(|l| l.contains("knee_spring")).unwrap() + 1;
    assert_eq!(m.forces()[0].source_line.0, Some(line));
}
