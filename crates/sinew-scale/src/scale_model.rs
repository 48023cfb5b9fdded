//! Scaling a model by per-body factors: OpenSim 4.6's
//! `Model::scale(state, scaleSet, preserveMassDist, finalMass)` and the
//! `extendScale` / `extendPostScale` of the components Sinew's model holds.
//!
//! Order of operations (opensim-core `Model.cpp`):
//!
//! 1. Pre-scale: the length of every path at the default pose (every
//!    coordinate at its default value, couplers applied).
//! 2. Each component scales itself with the factors `s` of its base body
//!    (elementwise products `⊙`):
//!    * bodies: mass centre `c ⊙ s` (`Body::extendScale`);
//!    * joint frames: the translation of the parent offset frame by the
//!      parent body's factors, of the child offset frame by the child body's
//!      (`OffsetFrame::extendScale`); rotations are kept;
//!    * `CustomJoint` translation axes (`SpatialTransform::scale`): unless the
//!      function is `LinearFunction(1, 0)` (a degree of freedom), it is
//!      multiplied by `|axis| · s_parent` — an existing `MultiplierFunction`
//!      has its scale multiplied, any other function is wrapped in one;
//!    * `ScapulothoracicJoint`: ellipsoid radii `⊙ s_parent`, winging-axis
//!      origin `x ⊙ s_child` (first two factors);
//!    * coupler constraints whose dependent coordinate is translational:
//!      `scale_factor · s_x` of the dependent joint's parent body (non-uniform
//!      factors are an error, as in OpenSim);
//!    * markers and fixed/conditional path points: `location ⊙ s`;
//!      moving path points: each coordinate-driven component's function is
//!      multiplied by that axis's factor (as above);
//!    * wrap objects: translation `⊙ s`; with `R` the wrap frame in the body
//!      and `lᵢ = ‖R eᵢ ⊙ s‖`: cylinder radius `· (l₁ + l₂)/2`, length `· l₃`;
//!      ellipsoid dimensions `· lᵢ`; sphere radius `· (sx + sy + sz)/3`;
//!      torus radii `· (l₁ + l₂)/2`.
//! 3. Inertial properties of each body ([`crate::inertia`]), the mass scaled
//!    by `|sx sy sz|` unless the mass distribution is preserved.
//! 4. With a subject mass `M`, every body's mass and inertia times
//!    `M / Σ mᵢ` (`Body::scaleMass`).
//! 5. Post-scale, at the default pose of the scaled model: for every muscle
//!    (`Thelen2003Muscle`, `Millard2012EquilibriumMuscle`,
//!    `Millard2012AccelerationMuscle`, `DeGrooteFregly2016Muscle`,
//!    `MeyerFregly2016Muscle` and the deprecated `Thelen2003Muscle_Deprecated`,
//!    `Schutte1993Muscle_Deprecated`, `Delp1990Muscle_Deprecated`),
//!    `optimal_fiber_length` and `tendon_slack_length` times the ratio of the
//!    path length after to before; `resting_length` of `Ligament`,
//!    `PathSpring` and `ExpressionBasedPathForce`, `slack_length` of
//!    `Blankevoort1991Ligament` likewise. `RigidTendonMuscle` and path
//!    actuators keep their properties (OpenSim defines no post-scale for
//!    them). A path of length zero before scaling keeps its properties.
//!
//! Not scaled, as in OpenSim: point constraints, point actuators and
//! point-to-point springs, contact geometry, coordinate ranges.
//!
//! Known difference: Sinew's model holds each joint frame, marker and path
//! point relative to its body, with nested or rotated offset frames already
//! composed. OpenSim scales each offset frame's own translation. Both agree
//! for frames directly on a body (every joint frame of the shared models),
//! and for uniform factors; a marker or path point on a *rotated* offset
//! frame of a non-uniformly scaled body moves differently. `CustomJoint`
//! axes are unit vectors here; OpenSim uses the axis as written.

use nalgebra::{Matrix3, Vector3};
use sinew_model::{AxisKind, Function, JointKind, Model, MotionType, PathPointKind, Workspace};
use sinew_muscle::path::{MusclePath, PathWorkspace};

use crate::ScaleError;
use crate::inertia::scale_inertial_properties;
use crate::scale_set::ScaleSet;

/// Options of [`scale_model`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScaleModelOptions {
    /// `preserve_mass_distribution`: keep the masses while scaling lengths
    /// (they then take the subject mass as a whole). OpenSim's default false.
    pub preserve_mass_distribution: bool,
    /// Subject mass, kg: every mass scaled so the total is this. `None`:
    /// masses as step 3 leaves them (OpenSim's `mass` −1).
    pub subject_mass_kg: Option<f64>,
}

/// A property rescaled by a path's length ratio.
#[derive(Debug, Clone, PartialEq)]
pub struct LengthRescale {
    /// Index in `model.forces`.
    pub force: usize,
    pub name: String,
    /// Path length at the default pose before and after scaling, m.
    pub length_before_m: f64,
    pub length_after_m: f64,
    /// Properties multiplied by `after / before`.
    pub properties: Vec<&'static str>,
}

/// The scaled model and what changed.
#[derive(Debug, Clone)]
pub struct ScaledModel {
    pub model: Model,
    /// `M / Σ mᵢ` of step 4, if a subject mass was given.
    pub mass_factor: Option<f64>,
    /// Total mass after step 3 (before the subject-mass factor), kg.
    pub mass_before_subject_kg: f64,
    pub rescaled: Vec<LengthRescale>,
}

/// The length properties a force type rescales after scaling (module docs).
pub fn post_scale_properties(type_name: &str) -> &'static [&'static str] {
    match type_name {
        "Thelen2003Muscle"
        | "Millard2012EquilibriumMuscle"
        | "Millard2012AccelerationMuscle"
        | "DeGrooteFregly2016Muscle"
        | "MeyerFregly2016Muscle"
        | "Thelen2003Muscle_Deprecated"
        | "Schutte1993Muscle_Deprecated"
        | "Delp1990Muscle_Deprecated" => &["optimal_fiber_length", "tendon_slack_length"],
        "Ligament" | "PathSpring" | "ExpressionBasedPathForce" => &["resting_length"],
        "Blankevoort1991Ligament" => &["slack_length"],
        _ => &[],
    }
}

/// `f` multiplied by `k`: an existing multiplier takes the factor, any other
/// function is wrapped (OpenSim's `MultiplierFunction` handling).
pub fn multiply_function(f: &mut Function, k: f64) {
    if let Function::Multiplier { scale, .. } = f {
        *scale *= k;
    } else {
        let inner = std::mem::replace(f, Function::Constant(0.0));
        *f = Function::Multiplier { scale: k, inner: Box::new(inner) };
    }
}

/// Lengths at the default pose of the paths whose force rescales, by force
/// index (`None` for the others).
fn default_pose_lengths(model: &Model) -> Result<Vec<Option<f64>>, ScaleError> {
    let mut kin = Workspace::new(model);
    kin.forward_kinematics(model, &model.default_q())?;
    let mut pw = PathWorkspace::new();
    let mut out = Vec::with_capacity(model.forces().len());
    for f in model.forces() {
        if f.path.is_empty() || post_scale_properties(&f.type_name).is_empty() {
            out.push(None);
            continue;
        }
        let path = MusclePath::new(model, f)?;
        let l = path.update(&kin, &mut pw);
        if !l.is_finite() {
            return Err(ScaleError::NonFinite(format!("path length of '{}' at the default pose", f.name)));
        }
        out.push(Some(l));
    }
    Ok(out)
}

/// Scale `model` by `scale_set` (module docs). `scale_set` must list the
/// model's bodies in order ([`ScaleSet::unity`]).
pub fn scale_model(model: &Model, scale_set: &ScaleSet, opts: &ScaleModelOptions) -> Result<ScaledModel, ScaleError> {
    if scale_set.factors.len() != model.bodies().len()
        || scale_set.bodies.iter().zip(model.bodies()).any(|(a, b)| a != &b.name)
    {
        return Err(ScaleError::BadTrial("internal: the scale set does not list the model's bodies in order".into()));
    }
    for (name, f) in scale_set.bodies.iter().zip(&scale_set.factors) {
        for v in f.iter() {
            if !(v.is_finite() && *v > 0.0) {
                return Err(ScaleError::BadFactor { origin: String::new(), what: format!("body '{name}'"), value: *v });
            }
        }
    }
    if let Some(mass) = opts.subject_mass_kg
        && !(mass.is_finite() && mass > 0.0)
    {
        return Err(ScaleError::BadMass(mass));
    }
    let s = &scale_set.factors;
    let before = default_pose_lengths(model)?;
    let mut m = model.clone().into_builder();

    // 2. Geometry.
    for (b, body) in m.bodies.iter_mut().enumerate() {
        body.mass_center_m.component_mul_assign(&s[b]);
    }
    for j in m.joints.iter_mut() {
        let sp = s[j.parent];
        let sc = s[j.child];
        j.x_parent_f.translation.vector.component_mul_assign(&sp);
        j.x_child_m.translation.vector.component_mul_assign(&sc);
        match &mut j.kind {
            JointKind::Transform(t) if t == "CustomJoint" => {
                for a in j.axes.iter_mut().filter(|a| a.kind == AxisKind::Translation) {
                    if matches!(a.function, Function::Linear { slope, intercept } if slope == 1.0 && intercept == 0.0) {
                        continue;
                    }
                    let k = a.axis.into_inner().abs().dot(&sp);
                    multiply_function(&mut a.function, k);
                }
            }
            JointKind::Transform(_) => {}
            JointKind::Scapulothoracic(p) => {
                p.thoracic_ellipsoid_radii_m.component_mul_assign(&sp);
                p.scapula_winging_axis_origin_m[0] *= sc[0];
                p.scapula_winging_axis_origin_m[1] *= sc[1];
            }
        }
    }
    for c in m.couplers.iter_mut() {
        let dep = &model.coordinates()[c.dependent];
        if dep.motion_type != MotionType::Translational {
            continue;
        }
        let parent = model.joints()[dep.joint].parent;
        let f = s[parent];
        if f[0] != f[1] || f[0] != f[2] {
            return Err(ScaleError::NonUniformCoupler {
                constraint: c.name.clone(),
                body: model.bodies()[parent].name.clone(),
                factors: [f[0], f[1], f[2]],
            });
        }
        c.scale_factor *= f[0];
    }
    for mk in m.markers.iter_mut() {
        mk.location_m.component_mul_assign(&s[mk.body]);
    }
    for f in m.forces.iter_mut() {
        for p in f.path.iter_mut() {
            let sb = s[p.body];
            match &mut p.kind {
                PathPointKind::Fixed | PathPointKind::Conditional { .. } => p.location_m.component_mul_assign(&sb),
                PathPointKind::Moving { components } => {
                    for (k, c) in components.iter_mut().enumerate() {
                        if let Some((_, func)) = c {
                            multiply_function(func, sb[k]);
                        }
                    }
                }
            }
        }
    }
    for w in m.wrap_objects.iter_mut() {
        let sb = s[w.body];
        w.x_body_wrap.translation.vector.component_mul_assign(&sb);
        let r: Matrix3<f64> = w.x_body_wrap.rotation.to_rotation_matrix().into_inner();
        let l: Vec<f64> = (0..3).map(|i| r.column(i).component_mul(&sb).norm()).collect();
        let mut mul = |key: &str, k: &[f64]| {
            if let Some(v) = w.dimensions.get_mut(key) {
                for (x, f) in v.iter_mut().zip(k.iter().cycle()) {
                    *x *= f;
                }
            }
        };
        match w.type_name.as_str() {
            "WrapCylinder" => {
                mul("radius", &[(l[0] + l[1]) * 0.5]);
                mul("length", &[l[2]]);
            }
            "WrapEllipsoid" => mul("dimensions", &l),
            "WrapSphere" => mul("radius", &[sb.sum() / 3.0]),
            "WrapTorus" => {
                let k = (l[0] + l[1]) * 0.5;
                mul("inner_radius", &[k]);
                mul("outer_radius", &[k]);
            }
            _ => {}
        }
    }

    // 3. Inertial properties.
    for (b, body) in m.bodies.iter_mut().enumerate().skip(1) {
        let (mass, inertia) =
            scale_inertial_properties(body.mass_kg, &body.inertia_com, &s[b], !opts.preserve_mass_distribution);
        body.mass_kg = mass;
        body.inertia_com = inertia;
    }
    let mass_before_subject_kg: f64 = m.bodies.iter().map(|b| b.mass_kg).sum();

    // 4. Subject mass.
    let mut mass_factor = None;
    if let Some(target) = opts.subject_mass_kg {
        if mass_before_subject_kg.is_nan() || mass_before_subject_kg <= 0.0 {
            return Err(ScaleError::NoModelMass(mass_before_subject_kg));
        }
        let k = target / mass_before_subject_kg;
        for body in m.bodies.iter_mut() {
            body.mass_kg *= k;
            body.inertia_com *= k;
        }
        mass_factor = Some(k);
    }
    let m = m.build()?;

    // 5. Post-scale.
    let after = default_pose_lengths(&m)?;
    let mut m = m.into_builder();
    let mut rescaled = Vec::new();
    for (i, f) in m.forces.iter_mut().enumerate() {
        let (Some(l0), Some(l1)) = (before[i], after[i]) else { continue };
        if l0.is_nan() || l0 <= 0.0 {
            continue;
        }
        let ratio = l1 / l0;
        let props = post_scale_properties(&f.type_name);
        for p in props {
            if let Some(v) = f.scalars.get_mut(*p) {
                *v *= ratio;
            }
        }
        rescaled.push(LengthRescale {
            force: i,
            name: f.name.clone(),
            length_before_m: l0,
            length_after_m: l1,
            properties: props.to_vec(),
        });
    }
    let m = m.build()?;
    check_finite(&m)?;
    Ok(ScaledModel { model: m, mass_factor, mass_before_subject_kg, rescaled })
}

/// A scaled model with a non-finite number is a failure.
fn check_finite(m: &Model) -> Result<(), ScaleError> {
    let fin = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
    for b in m.bodies() {
        if !(b.mass_kg.is_finite() && fin(&b.mass_center_m) && b.inertia_com.iter().all(|x| x.is_finite())) {
            return Err(ScaleError::NonFinite(format!("mass properties of body '{}'", b.name)));
        }
    }
    for j in m.joints() {
        if !(fin(&j.x_parent_f.translation.vector) && fin(&j.x_child_m.translation.vector)) {
            return Err(ScaleError::NonFinite(format!("frames of joint '{}'", j.name)));
        }
    }
    for mk in m.markers() {
        if !fin(&mk.location_m) {
            return Err(ScaleError::NonFinite(format!("location of marker '{}'", mk.name)));
        }
    }
    for f in m.forces() {
        for p in post_scale_properties(&f.type_name) {
            if f.scalars.get(*p).is_some_and(|v| !v.is_finite()) {
                return Err(ScaleError::NonFinite(format!("{p} of '{}'", f.name)));
            }
        }
        if let Some(p) = f.path.iter().find(|p| !fin(&p.location_m)) {
            return Err(ScaleError::NonFinite(format!("path point '{}' of '{}'", p.name, f.name)));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use std::path::Path;

    /// A pendulum on a slider with a constant joint offset along X, a
    /// marker, a wrap sphere, a coupler on a translation and a muscle.
    const MODEL: &str = r#"<OpenSimDocument Version="40000"><Model name="m">
      <Ground name="ground"/>
      <BodySet><objects>
        <Body name="a"><mass>2</mass><mass_center>0.1 0.2 0.3</mass_center><inertia>0.1 0.2 0.3 0 0 0</inertia>
          <WrapObjectSet><objects><WrapSphere name="ball"><translation>0.1 0 0</translation><radius>0.05</radius></WrapSphere></objects></WrapObjectSet>
        </Body>
        <Body name="b"><mass>1</mass><mass_center>0 -0.5 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body>
      </objects></BodySet>
      <JointSet><objects>
        <CustomJoint name="j1"><socket_parent_frame>g</socket_parent_frame><socket_child_frame>a0</socket_child_frame>
          <coordinates><Coordinate name="x"><range>-1 1</range></Coordinate><Coordinate name="y"><range>-1 1</range></Coordinate></coordinates>
          <frames><PhysicalOffsetFrame name="g"><socket_parent>/ground</socket_parent><translation>0 1 0</translation></PhysicalOffsetFrame>
                  <PhysicalOffsetFrame name="a0"><socket_parent>/bodyset/a</socket_parent><translation>0.1 0.1 0.1</translation></PhysicalOffsetFrame></frames>
          <SpatialTransform>
            <TransformAxis name="translation1"><coordinates>x</coordinates><axis>1 0 0</axis><LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
            <TransformAxis name="translation2"><coordinates>y</coordinates><axis>0 1 0</axis><LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
          </SpatialTransform></CustomJoint>
        <CustomJoint name="j2"><socket_parent_frame>a1</socket_parent_frame><socket_child_frame>b0</socket_child_frame>
          <coordinates><Coordinate name="t"><range>-3 3</range><default_value>0.2</default_value></Coordinate></coordinates>
          <frames><PhysicalOffsetFrame name="a1"><socket_parent>/bodyset/a</socket_parent><translation>0 -0.2 0.4</translation></PhysicalOffsetFrame>
                  <PhysicalOffsetFrame name="b0"><socket_parent>/bodyset/b</socket_parent><translation>0 0.1 0</translation></PhysicalOffsetFrame></frames>
          <SpatialTransform>
            <TransformAxis name="rotation1"><coordinates>t</coordinates><axis>0 0 1</axis><LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
            <TransformAxis name="translation1"><coordinates></coordinates><axis>1 0 0</axis><Constant name="function"><value>0.05</value></Constant></TransformAxis>
            <TransformAxis name="translation2"><coordinates>t</coordinates><axis>0 1 0</axis><LinearFunction name="function"><coefficients>0.5 0</coefficients></LinearFunction></TransformAxis>
          </SpatialTransform></CustomJoint>
      </objects></JointSet>
      <ConstraintSet><objects><CoordinateCouplerConstraint name="c"><independent_coordinate_names>x</independent_coordinate_names>
        <dependent_coordinate_name>y</dependent_coordinate_name><coupled_coordinates_function><LinearFunction><coefficients>0.5 0</coefficients></LinearFunction></coupled_coordinates_function>
        <scale_factor>1</scale_factor></CoordinateCouplerConstraint></objects></ConstraintSet>
      <ForceSet><objects><Thelen2003Muscle name="mu"><optimal_fiber_length>0.1</optimal_fiber_length><tendon_slack_length>0.2</tendon_slack_length>
        <GeometryPath><PathPointSet><objects>
          <PathPoint name="p1"><socket_parent_frame>/bodyset/a</socket_parent_frame><location>0 0.3 0</location></PathPoint>
          <PathPoint name="p2"><socket_parent_frame>/bodyset/b</socket_parent_frame><location>0 -0.4 0</location></PathPoint>
        </objects></PathPointSet></GeometryPath></Thelen2003Muscle></objects></ForceSet>
      <MarkerSet><objects><Marker name="m1"><socket_parent_frame>/bodyset/b</socket_parent_frame><location>0.1 -0.9 0.2</location></Marker></objects></MarkerSet>
    </Model></OpenSimDocument>"#;

    fn close(a: Vector3<f64>, b: Vector3<f64>) {
        assert!((a - b).norm() < 1e-15, "{a:?} vs {b:?}");
    }

    fn model() -> Model {
        sinew_io::osim::parse(MODEL, Path::new("t.osim")).unwrap()
    }

    fn set(m: &Model, a: [f64; 3], b: [f64; 3]) -> ScaleSet {
        let mut s = ScaleSet::unity(m);
        s.factors[m.body_index("a").unwrap()] = Vector3::from(a);
        s.factors[m.body_index("b").unwrap()] = Vector3::from(b);
        s
    }

    #[test]
    fn components_scale_as_opensim_defines() {
        let m = model();
        let out = scale_model(&m, &set(&m, [2.0, 3.0, 4.0], [1.5, 1.5, 1.5]), &ScaleModelOptions::default()).unwrap();
        let s = &out.model;
        let (a, b) = (s.body_index("a").unwrap(), s.body_index("b").unwrap());
        close(s.bodies()[a].mass_center_m, Vector3::new(0.2, 0.6, 1.2));
        // Masses scale with volume when the distribution is not preserved.
        assert!((s.bodies()[a].mass_kg - 2.0 * 24.0).abs() < 1e-12);
        assert!((s.bodies()[b].mass_kg - 1.5f64.powi(3)).abs() < 1e-12);
        let j2 = &s.joints()[s.joint_index("j2").unwrap()];
        close(j2.x_parent_f.translation.vector, Vector3::new(0.0, -0.6, 1.6));
        close(j2.x_child_m.translation.vector, Vector3::new(0.0, 0.15, 0.0));
        // The constant translation is multiplied by |axis|·s_parent = 2; the
        // linear one of slope 0.5 (not a degree of freedom) by 3.
        let consts: Vec<&Function> =
            j2.axes.iter().filter(|x| x.kind == AxisKind::Translation).map(|x| &x.function).collect();
        assert_eq!(consts[0], &Function::Multiplier { scale: 2.0, inner: Box::new(Function::Constant(0.05)) });
        assert_eq!(
            consts[1],
            &Function::Multiplier { scale: 3.0, inner: Box::new(Function::Linear { slope: 0.5, intercept: 0.0 }) }
        );
        // Slope-1 linear axes (degrees of freedom) are not scaled.
        let j1 = &s.joints()[s.joint_index("j1").unwrap()];
        assert!(j1.axes.iter().all(|x| matches!(x.function, Function::Linear { slope, .. } if slope == 1.0)));
        // The coupler's dependent coordinate is translational: scale_factor
        // times the factor of its joint's parent (ground: 1).
        assert_eq!(s.couplers()[0].scale_factor, 1.0);
        close(s.markers()[0].location_m, Vector3::new(0.15, -1.35, 0.3));
        let w = &s.wrap_objects()[0];
        close(w.x_body_wrap.translation.vector, Vector3::new(0.2, 0.0, 0.0));
        assert!((w.dimensions["radius"][0] - 0.05 * 3.0).abs() < 1e-15);
        // Path lengths at the default pose before and after, and the muscle
        // lengths rescaled by their ratio.
        let r = &out.rescaled[0];
        let k = r.length_after_m / r.length_before_m;
        assert!((s.forces()[0].scalars["optimal_fiber_length"] - 0.1 * k).abs() < 1e-15);
        assert!((s.forces()[0].scalars["tendon_slack_length"] - 0.2 * k).abs() < 1e-15);
        assert!(k > 1.0);
    }

    #[test]
    fn subject_mass_and_preserved_distribution() {
        let m = model();
        let opts = ScaleModelOptions { preserve_mass_distribution: true, subject_mass_kg: Some(6.0) };
        let out = scale_model(&m, &set(&m, [1.1, 1.1, 1.1], [1.2, 1.2, 1.2]), &opts).unwrap();
        assert!((out.model.total_mass_kg() - 6.0).abs() < 1e-12);
        assert_eq!(out.mass_factor, Some(2.0));
        let a = out.model.body_index("a").unwrap();
        assert!((out.model.bodies()[a].mass_kg - 4.0).abs() < 1e-12);
        // Inertia: (length factor)² then the mass factor.
        assert!((out.model.bodies()[a].inertia_com[(0, 0)] - 0.1 * 1.21 * 2.0).abs() < 1e-15);
    }

    #[test]
    fn non_uniform_coupler_and_bad_factors_are_errors() {
        let m = model();
        // The coupler's joint hangs from ground; make ground non-uniform.
        let mut s = ScaleSet::unity(&m);
        s.factors[0] = Vector3::new(1.0, 2.0, 1.0);
        assert!(matches!(
            scale_model(&m, &s, &ScaleModelOptions::default()),
            Err(ScaleError::NonUniformCoupler { .. })
        ));
        s.factors[0] = Vector3::new(1.0, 1.0, 1.0);
        s.factors[1] = Vector3::new(1.0, f64::NAN, 1.0);
        assert!(matches!(scale_model(&m, &s, &ScaleModelOptions::default()), Err(ScaleError::BadFactor { .. })));
        let opts = ScaleModelOptions { subject_mass_kg: Some(-1.0), ..Default::default() };
        assert!(matches!(scale_model(&m, &ScaleSet::unity(&m), &opts), Err(ScaleError::BadMass(_))));
    }
}
