//! Hill-type muscle models with OpenSim 4.6's parameters and curves, and the
//! rigid-tendon quantities static optimisation needs.
//!
//! | OpenSim type | Sinew type | curves |
//! |---|---|---|
//! | `Thelen2003Muscle` | [`Thelen2003`] | Gaussian f_L, exponential f_PE, Thelen f_V (activation dependent), exponential–linear f_T (Thelen 2003) |
//! | `Thelen2003Muscle_Deprecated` | [`Thelen2003Deprecated`] | the pre-4.0 Thelen formulation (isometric equilibrium with compliant tendon) |
//! | `Millard2012EquilibriumMuscle` | [`Millard2012`] | quintic Bézier curves (Millard et al. 2013), see [`curves`] |
//! | `DeGrooteFregly2016Muscle` | [`DeGroote2016`] | smooth analytic curves (De Groote et al. 2016) |
//! | `Schutte1993Muscle_Deprecated` (`Schutte1993Muscle`) | [`Schutte1993Deprecated`] | SimmSpline f_L, f_PE, f_T properties (Schutte 1993), the deprecated f_V |
//!
//! Every model is built from a [`sinew_model::ForceElement`] whose `scalars`
//! carry the OpenSim property names (`max_isometric_force`,
//! `optimal_fiber_length`, `tendon_slack_length`,
//! `pennation_angle_at_optimal`, `max_contraction_velocity`, …); a missing
//! property takes its OpenSim 4.6 default.
//!
//! # Static optimisation in OpenSim 4.6
//!
//! With `use_muscle_physiology = true`, `StaticOptimizationTarget::
//! prepareToOptimize` takes each muscle's force per unit activation as
//! `calcInextensibleTendonActiveFiberForce(s, 1.0)` and `computeAcceleration`
//! overrides the muscle's tension with `x_i` times that value, so the
//! passive fibre force never enters (the override replaces the whole
//! tension). The state `s` holds only the coordinate values and speeds; each
//! muscle computes from the path length `L_MT` and lengthening speed `V_MT`
//! alone, with a rigid tendon:
//!
//! ```text
//!   l_M = √(h² + (L_MT − l_Ts)²),  h = l_opt sin α_opt,  sin α = h / l_M,
//!   v_M = V_MT cos α,   ṽ_M = v_M / (v_max l_opt),   l̃_M = l_M / l_opt,
//!   F/a = F₀ · f_L(l̃_M) · f_V(ṽ_M) · cos α.
//! ```
//!
//! [`Muscle::so_force_per_activation`] reproduces OpenSim exactly, including
//! three departures from that formula which it documents per model:
//! `Millard2012EquilibriumMuscle` takes the final `cos α` from the
//! *normalised* fibre length (`sin α' = h / l̃_M`, h in metres);
//! `DeGrooteFregly2016Muscle` leaves out `cos α`; and
//! `Thelen2003Muscle_Deprecated` and `Schutte1993Muscle_Deprecated` use
//! their compliant-tendon isometric force (active + passive) times their own
//! f_V. [`Muscle::rigid_tendon`] gives the
//! physically consistent rigid-tendon state for every model, with the
//! passive fibre force along the tendon for a "passive included" mode.
//!
//! References: Thelen (2003) J. Biomech. Eng. 125:70–77; Millard, Uchida,
//! Seth & Delp (2013) J. Biomech. Eng. 135(2):021005; De Groote, Kinney,
//! Rao & Fregly (2016) Ann. Biomed. Eng. 44(10):2922–2936; Zajac (1989)
//! Crit. Rev. Biomed. Eng. 17(4):359–411; Anderson & Pandy (2001) J.
//! Biomech. 34:153–161 (static optimisation).

pub mod curves;
pub mod degroote2016;
pub mod fiber_state;
pub mod millard2012;
pub mod millard2012_compliant;
pub mod pennation;
pub mod schutte1993_deprecated;
pub mod smooth_segmented;
pub mod thelen2003;
pub mod thelen2003_compliant;
pub mod thelen2003_deprecated;

pub use degroote2016::DeGroote2016;
pub use millard2012::Millard2012;
pub use pennation::FixedWidthPennation;
pub use schutte1993_deprecated::Schutte1993Deprecated;
pub use smooth_segmented::{CurvePoint, SmoothSegmentedFunction};
pub use thelen2003::Thelen2003;
pub use thelen2003_deprecated::Thelen2003Deprecated;

use sinew_model::ForceElement;

/// Errors building a muscle model from its description.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HillError {
    #[error("muscle '{muscle}': property <{property}> is {value}, expected {expected}")]
    InvalidProperty { muscle: String, property: String, value: String, expected: String },
    #[error("muscle '{muscle}': <{curve}>: {message}")]
    Curve { muscle: String, curve: String, message: String },
    /// A curve's function (e.g. the default spline of a muscle type) could
    /// not be built.
    #[error("muscle '{muscle}': <{curve}>: {source}")]
    CurveFunction { muscle: String, curve: String, source: sinew_model::ModelError },
    /// A curve's parameters are inconsistent (no muscle context yet).
    #[error("invalid curve: {0}")]
    InvalidCurve(String),
    #[error(
        "force '{name}' of type {type_name} is not a supported Hill-type muscle (expected Thelen2003Muscle, \
         Thelen2003Muscle_Deprecated, Millard2012EquilibriumMuscle, DeGrooteFregly2016Muscle or \
         Schutte1993Muscle_Deprecated)"
    )]
    UnsupportedType { name: String, type_name: String },
}

/// Properties every OpenSim `Muscle` has (OpenSim 4.6 defaults in brackets).
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleBase {
    pub name: String,
    /// `max_isometric_force` F₀ [1000], N.
    pub max_isometric_force_n: f64,
    /// `optimal_fiber_length` l_opt [0.1], m.
    pub optimal_fiber_length_m: f64,
    /// `tendon_slack_length` l_Ts [0.2], m.
    pub tendon_slack_length_m: f64,
    /// `pennation_angle_at_optimal` α_opt [0], rad.
    pub pennation_angle_at_optimal_rad: f64,
    /// `max_contraction_velocity` v_max [10], optimal fibre lengths per second.
    pub max_contraction_velocity_per_s: f64,
    /// `ignore_tendon_compliance` [false].
    pub ignore_tendon_compliance: bool,
    /// `min_control` (type default: 0, or `minimum_activation`'s default 0.01
    /// for Thelen2003Muscle and Millard2012EquilibriumMuscle).
    pub min_control: f64,
    /// `max_control` [1].
    pub max_control: f64,
}

/// Reads OpenSim properties from a force element, with defaults.
pub(crate) struct Props<'a> {
    pub fe: &'a ForceElement,
}

impl<'a> Props<'a> {
    fn invalid(&self, property: &str, value: impl ToString, expected: &str) -> HillError {
        HillError::InvalidProperty { muscle: self.fe.name.clone(), property: property.to_string(), value: value.to_string(), expected: expected.to_string() }
    }

    /// A finite number, or `default` when absent. A property present as
    /// non-numeric text is an error.
    pub fn num(&self, key: &str, default: f64) -> Result<f64, HillError> {
        match self.fe.scalars.get(key) {
            Some(&v) if v.is_finite() => Ok(v),
            Some(&v) => Err(self.invalid(key, v, "a finite number")),
            None => match self.fe.texts.get(key) {
                Some(t) => Err(self.invalid(key, format!("'{t}'"), "a number")),
                None => Ok(default),
            },
        }
    }

    /// A number > 0 (or > `lower`), default when absent.
    pub fn above(&self, key: &str, default: f64, lower: f64) -> Result<f64, HillError> {
        let v = self.num(key, default)?;
        if v > lower { Ok(v) } else { Err(self.invalid(key, v, &format!("a number > {lower}"))) }
    }

    /// A number in `[lo, hi]`.
    pub fn within(&self, key: &str, default: f64, lo: f64, hi: f64) -> Result<f64, HillError> {
        let v = self.num(key, default)?;
        if v >= lo && v <= hi { Ok(v) } else { Err(self.invalid(key, v, &format!("a number in [{lo}, {hi}]"))) }
    }

    pub fn boolean(&self, key: &str, default: bool) -> Result<bool, HillError> {
        if let Some(t) = self.fe.texts.get(key) {
            return match t.to_ascii_lowercase().as_str() {
                "true" => Ok(true),
                "false" => Ok(false),
                _ => Err(self.invalid(key, format!("'{t}'"), "true or false")),
            };
        }
        match self.fe.scalars.get(key).copied() {
            None => Ok(default),
            Some(v) if v == 1.0 || v == 0.0 => Ok(v == 1.0),
            Some(v) => Err(self.invalid(key, v, "true or false")),
        }
    }

    /// A scalar inside a nested object (e.g. `ActiveForceLengthCurve` →
    /// `minimum_value`).
    pub fn nested(&self, object: &str, key: &str) -> Option<f64> {
        self.fe.nested_scalars.get(object).and_then(|m| m.get(key)).copied()
    }

    pub fn base(&self, min_control_default: f64) -> Result<MuscleBase, HillError> {
        let alpha = self.num("pennation_angle_at_optimal", 0.0)?;
        if !(0.0..std::f64::consts::FRAC_PI_2 - pennation::SIGNIFICANT_REAL).contains(&alpha) {
            return Err(self.invalid("pennation_angle_at_optimal", alpha, "an angle in [0, π/2) rad"));
        }
        Ok(MuscleBase {
            name: self.fe.name.clone(),
            max_isometric_force_n: self.num("max_isometric_force", 1000.0)?,
            optimal_fiber_length_m: self.above("optimal_fiber_length", 0.1, 0.0)?,
            tendon_slack_length_m: self.num("tendon_slack_length", 0.2)?,
            pennation_angle_at_optimal_rad: alpha,
            max_contraction_velocity_per_s: self.above("max_contraction_velocity", 10.0, 0.0)?,
            ignore_tendon_compliance: self.boolean("ignore_tendon_compliance", false)?,
            min_control: self.num("min_control", min_control_default)?,
            max_control: self.num("max_control", 1.0)?,
        })
    }

    pub fn curve_error(&self, curve: &str, e: HillError) -> HillError {
        match e {
            HillError::InvalidCurve(message) => HillError::Curve { muscle: self.fe.name.clone(), curve: curve.into(), message },
            other => other,
        }
    }
}

/// Rigid-tendon fibre state and forces of a muscle at a given musculotendon
/// length and lengthening speed (`l_T = l_Ts`, `v_T = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidTendonState {
    /// l_M, m (clamped to the model's minimum fibre length where it has one).
    pub fiber_length_m: f64,
    /// l̃_M = l_M / l_opt.
    pub norm_fiber_length: f64,
    /// α, rad.
    pub pennation_angle_rad: f64,
    pub cos_pennation: f64,
    /// v_M = V_MT cos α, m/s (lengthening positive).
    pub fiber_velocity_mps: f64,
    /// ṽ_M = v_M / (v_max l_opt).
    pub norm_fiber_velocity: f64,
    /// f_L(l̃_M).
    pub active_force_length_multiplier: f64,
    /// f_V(ṽ_M) at full activation.
    pub force_velocity_multiplier: f64,
    /// f_PE(l̃_M).
    pub passive_force_multiplier: f64,
    /// F₀ f_L f_V cos α: active fibre force along the tendon per unit
    /// activation, N (zero when the fibre is at or below its minimum length).
    pub active_force_per_activation_n: f64,
    /// F₀ f_PE cos α: elastic passive fibre force along the tendon, N.
    pub passive_force_along_tendon_n: f64,
}

/// A Hill-type muscle of any supported kind.
#[derive(Debug, Clone, PartialEq)]
pub enum Muscle {
    Thelen2003(Thelen2003),
    Thelen2003Deprecated(Thelen2003Deprecated),
    /// Boxed: its four Bézier curves make it much larger than the others.
    Millard2012(Box<Millard2012>),
    DeGroote2016(DeGroote2016),
    /// Boxed: its three spline curves make it much larger than the others.
    Schutte1993Deprecated(Box<Schutte1993Deprecated>),
}

/// Which model to build (OpenSim class name).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MuscleKind {
    Thelen2003,
    Thelen2003Deprecated,
    Millard2012,
    DeGroote2016,
    Schutte1993Deprecated,
}

impl MuscleKind {
    /// The kind for an OpenSim type name, if supported.
    pub fn from_type_name(type_name: &str) -> Option<Self> {
        match type_name {
            "Thelen2003Muscle" => Some(Self::Thelen2003),
            "Thelen2003Muscle_Deprecated" => Some(Self::Thelen2003Deprecated),
            "Millard2012EquilibriumMuscle" => Some(Self::Millard2012),
            "DeGrooteFregly2016Muscle" => Some(Self::DeGroote2016),
            // OpenSim 4.6 renames the old type on reading
            // (`Object::renameType` in RegisterTypes_osimActuators).
            "Schutte1993Muscle_Deprecated" | "Schutte1993Muscle" => Some(Self::Schutte1993Deprecated),
            _ => None,
        }
    }

    pub fn type_name(self) -> &'static str {
        match self {
            Self::Thelen2003 => "Thelen2003Muscle",
            Self::Thelen2003Deprecated => "Thelen2003Muscle_Deprecated",
            Self::Millard2012 => "Millard2012EquilibriumMuscle",
            Self::DeGroote2016 => "DeGrooteFregly2016Muscle",
            Self::Schutte1993Deprecated => "Schutte1993Muscle_Deprecated",
        }
    }
}

/// Is this OpenSim type name a muscle Sinew can model?
pub fn is_supported_muscle(type_name: &str) -> bool {
    MuscleKind::from_type_name(type_name).is_some()
}

impl Muscle {
    /// Build from a force element according to its `type_name`.
    pub fn from_force_element(fe: &ForceElement) -> Result<Self, HillError> {
        let kind =
            MuscleKind::from_type_name(&fe.type_name).ok_or_else(|| HillError::UnsupportedType { name: fe.name.clone(), type_name: fe.type_name.clone() })?;
        Self::from_force_element_as(fe, kind)
    }

    /// Build as `kind` whatever the element's type name (OpenSim's
    /// `Object::renameType`, e.g. reading `Thelen2003Muscle` elements as
    /// `Thelen2003Muscle_Deprecated` as opensim-core's SO test does).
    pub fn from_force_element_as(fe: &ForceElement, kind: MuscleKind) -> Result<Self, HillError> {
        Ok(match kind {
            MuscleKind::Thelen2003 => Self::Thelen2003(Thelen2003::from_force_element(fe)?),
            MuscleKind::Thelen2003Deprecated => Self::Thelen2003Deprecated(Thelen2003Deprecated::from_force_element(fe)?),
            MuscleKind::Millard2012 => Self::Millard2012(Box::new(Millard2012::from_force_element(fe)?)),
            MuscleKind::DeGroote2016 => Self::DeGroote2016(DeGroote2016::from_force_element(fe)?),
            MuscleKind::Schutte1993Deprecated => Self::Schutte1993Deprecated(Box::new(Schutte1993Deprecated::from_force_element(fe)?)),
        })
    }

    pub fn kind(&self) -> MuscleKind {
        match self {
            Self::Thelen2003(_) => MuscleKind::Thelen2003,
            Self::Thelen2003Deprecated(_) => MuscleKind::Thelen2003Deprecated,
            Self::Millard2012(_) => MuscleKind::Millard2012,
            Self::DeGroote2016(_) => MuscleKind::DeGroote2016,
            Self::Schutte1993Deprecated(_) => MuscleKind::Schutte1993Deprecated,
        }
    }

    pub fn base(&self) -> &MuscleBase {
        match self {
            Self::Thelen2003(m) => &m.base,
            Self::Thelen2003Deprecated(m) => &m.base,
            Self::Millard2012(m) => &m.base,
            Self::DeGroote2016(m) => &m.base,
            Self::Schutte1993Deprecated(m) => &m.base,
        }
    }

    pub fn name(&self) -> &str {
        &self.base().name
    }

    /// OpenSim 4.6's static-optimisation force per unit activation, N:
    /// `calcInextensibleTendonActiveFiberForce(s, 1.0)` for a state with
    /// musculotendon length `l_mt_m` and lengthening speed `v_mt_mps`.
    pub fn so_force_per_activation(&self, l_mt_m: f64, v_mt_mps: f64) -> f64 {
        match self {
            Self::Thelen2003(m) => m.so_force_per_activation(l_mt_m, v_mt_mps),
            Self::Thelen2003Deprecated(m) => m.so_force_per_activation(l_mt_m, v_mt_mps),
            Self::Millard2012(m) => m.so_force_per_activation(l_mt_m, v_mt_mps),
            Self::DeGroote2016(m) => m.so_force_per_activation(l_mt_m, v_mt_mps),
            Self::Schutte1993Deprecated(m) => m.so_force_per_activation(l_mt_m, v_mt_mps),
        }
    }

    /// Physically consistent rigid-tendon state at full activation.
    pub fn rigid_tendon(&self, l_mt_m: f64, v_mt_mps: f64) -> RigidTendonState {
        match self {
            Self::Thelen2003(m) => m.rigid_tendon(l_mt_m, v_mt_mps),
            Self::Thelen2003Deprecated(m) => m.rigid_tendon(l_mt_m, v_mt_mps),
            Self::Millard2012(m) => m.rigid_tendon(l_mt_m, v_mt_mps),
            Self::DeGroote2016(m) => m.rigid_tendon(l_mt_m, v_mt_mps),
            Self::Schutte1993Deprecated(m) => m.rigid_tendon(l_mt_m, v_mt_mps),
        }
    }

    /// `(min_control, max_control)`: OpenSim's SO bounds on activation.
    pub fn control_bounds(&self) -> (f64, f64) {
        let b = self.base();
        (b.min_control, b.max_control)
    }
}

/// Assemble a [`RigidTendonState`] from the fibre kinematics and multipliers.
/// `multipliers` = (f_L, f_V, f_PE); `active` false zeroes the active force.
pub(crate) fn rigid_state(
    base: &MuscleBase,
    fiber_length_m: f64,
    pennation_angle_rad: f64,
    fiber_velocity_mps: f64,
    (fl, fv, fpe): (f64, f64, f64),
    active: bool,
) -> RigidTendonState {
    let c = pennation_angle_rad.cos();
    let f0 = base.max_isometric_force_n;
    RigidTendonState {
        fiber_length_m,
        norm_fiber_length: fiber_length_m / base.optimal_fiber_length_m,
        pennation_angle_rad,
        cos_pennation: c,
        fiber_velocity_mps,
        norm_fiber_velocity: fiber_velocity_mps / (base.max_contraction_velocity_per_s * base.optimal_fiber_length_m),
        active_force_length_multiplier: fl,
        force_velocity_multiplier: fv,
        passive_force_multiplier: fpe,
        active_force_per_activation_n: if active { f0 * fl * fv * c } else { 0.0 },
        passive_force_along_tendon_n: f0 * fpe * c,
    }
}

/// A bare force element for unit tests.
#[cfg(test)]
pub(crate) fn test_element(type_name: &str, scalars: &[(&str, f64)]) -> ForceElement {
    ForceElement {
        name: "m".into(),
        type_name: type_name.into(),
        applies_force: true,
        scalars: scalars.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        texts: Default::default(),
        nested_scalars: Default::default(),
        functions: Default::default(),
        vectors: Default::default(),
        path: Vec::new(),
        wraps: Vec::new(),
        coordinate: None,
        ..Default::default()
    }
}
