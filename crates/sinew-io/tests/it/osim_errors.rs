//! `.osim` loading: the documented sample loads and behaves as a pendulum;
//! each kind of bad input gives an error naming the file and the element.

use std::path::Path;

use sinew_io::{IoError, osim};
use sinew_model::Workspace;

const SAMPLE: &str = r#"<OpenSimDocument Version="40000">
  <Model name="pendulum">
    <gravity>0 -9.80665 0</gravity>
    <Ground name="ground"/>
    <BodySet><objects>
      <Body name="rod"><mass>1</mass><mass_center>0 -0.5 0</mass_center>
        <inertia>0.08 0.001 0.08 0 0 0</inertia></Body>
    </objects></BodySet>
    <JointSet><objects>
      <PinJoint name="hinge">
        <socket_parent_frame>ground_offset</socket_parent_frame>
        <socket_child_frame>rod_offset</socket_child_frame>
        <coordinates><Coordinate name="theta"><range>-3 3</range></Coordinate></coordinates>
        <frames>
          <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent>
            <translation>0 1 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
          <PhysicalOffsetFrame name="rod_offset"><socket_parent>/bodyset/rod</socket_parent>
            <translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
        </frames>
      </PinJoint>
    </objects></JointSet>
    <MarkerSet><objects>
      <Marker name="tip"><socket_parent_frame>/bodyset/rod</socket_parent_frame>
        <location>0 -1 0</location></Marker>
    </objects></MarkerSet>
  </Model>
</OpenSimDocument>
"#;

fn load(text: &str) -> Result<sinew_model::Model, IoError> {
    osim::parse(text, Path::new("bad.osim"))
}

#[test]
fn sample_is_a_pendulum() {
    let m = load(SAMPLE).unwrap();
    let mut ws = Workspace::new(&m);
    // Pin about Z at (0, 1, 0): tip at (sin θ, 1 − cos θ, 0).
    let theta: f64 = 0.7;
    ws.forward_kinematics(&m, &[theta]).unwrap();
    let tip = ws.point_in_ground(m.markers()[0].body, &m.markers()[0].location_m);
    assert!((tip.x - theta.sin()).abs() < 1e-15);
    assert!((tip.y - (1.0 - theta.cos())).abs() < 1e-15);
}

fn expect_xml_error(text: &str, element_part: &str, msg_part: &str) {
    match load(text) {
        Err(IoError::Xml { path, element, msg }) => {
            assert_eq!(path, Path::new("bad.osim"));
            assert!(element.contains(element_part), "element '{element}' should mention '{element_part}'");
            assert!(msg.contains(msg_part), "message '{msg}' should mention '{msg_part}'");
            let shown = IoError::Xml { path, element, msg }.to_string();
            assert!(shown.starts_with("bad.osim: <"), "{shown}");
            assert!(shown.contains("(line "), "{shown}");
        }
        other => panic!("expected an XML error, got {other:?}"),
    }
}

#[test]
fn unknown_joint_type() {
    expect_xml_error(&SAMPLE.replace("PinJoint", "HingeJoint"), "HingeJoint name=\"hinge\"", "unsupported joint type");
}

#[test]
fn missing_body_reference() {
    expect_xml_error(&SAMPLE.replace("/bodyset/rod</socket_parent_frame>", "/bodyset/stick</socket_parent_frame>"), "Marker name=\"tip\"", "stick");
}

#[test]
fn non_numeric_mass() {
    expect_xml_error(&SAMPLE.replace("<mass>1</mass>", "<mass>one</mass>"), "mass", "expected numbers");
}

#[test]
fn duplicate_marker() {
    let dup = SAMPLE.replace(
        "</objects></MarkerSet>",
        "<Marker name=\"tip\"><socket_parent_frame>/bodyset/rod</socket_parent_frame><location>0 0 0</location></Marker></objects></MarkerSet>",
    );
    expect_xml_error(&dup, "Marker name=\"tip\"", "duplicate marker");
}

#[test]
fn unsupported_function() {
    let t = SAMPLE.to_string();
    // A CustomJoint whose axis uses a function Sinew does not know.
    let custom = t.replace(
        "<PinJoint name=\"hinge\">",
        "<CustomJoint name=\"hinge\"><SpatialTransform><TransformAxis name=\"rotation1\"><coordinates>theta</coordinates><axis>0 0 1</axis><function><StepFunction/></function></TransformAxis></SpatialTransform>",
    )
    .replace("</PinJoint>", "</CustomJoint>");
    expect_xml_error(&custom, "StepFunction", "unsupported function type");
}

#[test]
fn truncated_file() {
    let cut = &SAMPLE[..SAMPLE.len() / 2];
    match load(cut) {
        Err(IoError::Parse { line, .. }) => assert!(line > 1),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn body_without_joint_is_invalid() {
    let t = SAMPLE.replace("</objects></BodySet>", "<Body name=\"loose\"><mass>1</mass></Body></objects></BodySet>");
    match load(&t) {
        // The model's own error, wrapped with the file.
        Err(e @ IoError::Model { .. }) => assert!(e.to_string().contains("loose"), "{e}"),
        other => panic!("expected invalid-model error, got {other:?}"),
    }
}

#[test]
fn reserve_actuator_force_set() {
    let model = osim::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/models/gait10dof18musc_subject01.osim")).unwrap();
    let text = r#"<OpenSimDocument Version="30000"><ForceSet name="r"><objects>
      <PointActuator name="FX"><isDisabled>false</isDisabled><min_control>-Inf</min_control><max_control>Inf</max_control>
        <body>pelvis</body><point>-0.034 0.0 0</point><point_is_global>false</point_is_global><direction>1 0 0</direction>
        <force_is_global>true</force_is_global><optimal_force>1</optimal_force></PointActuator>
      <CoordinateActuator name="hip_r_reserve"><coordinate>hip_flexion_r</coordinate><optimal_force>5</optimal_force></CoordinateActuator>
    </objects></ForceSet></OpenSimDocument>"#;
    let f = osim::parse_force_set(text, Path::new("reserves.xml"), &model).unwrap();
    assert_eq!(f.len(), 2);
    assert_eq!(f[0].scalars["min_control"], f64::NEG_INFINITY);
    assert_eq!(f[0].vectors["point"], vec![-0.034, 0.0, 0.0]);
    assert_eq!(f[0].texts["point_is_global"], "false");
    assert_eq!(f[0].bodies, vec![model.body_index("pelvis").unwrap()]);
    assert_eq!(f[1].coordinate, model.coordinate_index("hip_flexion_r"));
    let bad = text.replace("<coordinate>hip_flexion_r</coordinate>", "<coordinate>hip_flex_r</coordinate>");
    let e = osim::parse_force_set(&bad, Path::new("reserves.xml"), &model).unwrap_err();
    assert!(e.to_string().contains("hip_flex_r"), "{e}");
}

/// Functions held by a force (Schutte muscle curves) are read in the 4.0
/// layout (`<SimmSpline name="…_curve">`) and the 1.x/2.x one
/// (`<…_curve><NaturalCubicSpline>`); an unknown function type is an error
/// naming it.
#[test]
fn force_functions_in_both_layouts() {
    let muscle = |curves: &str| {
        SAMPLE.replace(
            "<MarkerSet>",
            &format!(
                r#"<ForceSet><objects><Schutte1993Muscle_Deprecated name="m">
                  <GeometryPath><PathPointSet><objects>
                    <PathPoint name="a"><socket_parent_frame>/ground</socket_parent_frame><location>0.1 1.2 0</location></PathPoint>
                    <PathPoint name="b"><socket_parent_frame>/bodyset/rod</socket_parent_frame><location>0.1 -0.5 0</location></PathPoint>
                  </objects></PathPointSet></GeometryPath>
                  {curves}
                </Schutte1993Muscle_Deprecated></objects></ForceSet><MarkerSet>"#
            ),
        )
    };
    let m = load(&muscle(
        r#"<SimmSpline name="active_force_length_curve"><x>0 1 2</x><y>0 1 0</y></SimmSpline>
           <tendon_force_length_curve><NaturalCubicSpline name=""><x>0 0.1</x><y>0 1</y></NaturalCubicSpline></tendon_force_length_curve>"#,
    ))
    .unwrap();
    let f = &m.forces()[0].functions;
    assert_eq!(f.len(), 2, "{:?}", f.keys());
    assert_eq!(f["active_force_length_curve"].value(1.0), 1.0);
    assert!((f["tendon_force_length_curve"].value(0.05) - 0.5).abs() < 1e-12);
    expect_xml_error(
        &muscle(r#"<StepFunction name="passive_force_length_curve"><start_time>0</start_time></StepFunction>"#),
        "StepFunction",
        "unsupported function type",
    );
}
