//! Writing a [`sinew_model::Model`] as an OpenSim 4.x model file
//! (`.osim`, document version 40000).
//!
//! # Two ways, one rule
//!
//! Everything the loader ([`crate::osim`]) reads is written from the model:
//! gravity, bodies (mass, mass centre, inertia), joints (type, frames,
//! coordinates with default, range, clamped and locked, transform axes and
//! their functions, scapulothoracic parameters), markers, coupler and point
//! constraints, wrap objects and forces (scalar, text and vector properties,
//! nested curve parameters, path points and path wraps).
//!
//! * **With the document the model was read from** ([`SourceDocument`], a
//!   4.x file), the writer edits that document in place: each element keeps
//!   its text unless the model's value differs from what the loader read
//!   there, and only then is it rewritten. Everything Sinew does not model —
//!   display geometry and appearance, controllers, probes, contact geometry,
//!   properties of force types Sinew ignores — stays as it was, so OpenSim
//!   loads the file unchanged and a round trip (load → write → load) gives
//!   the same model bit for bit (untouched values keep their original text,
//!   and Euler angles and spline types, which the model keeps only in
//!   derived form, are never re-derived). Edits are those OpenSim makes when
//!   it scales: offset-frame translations, a `MultiplierFunction` wrapped
//!   around (or the scale of an existing one updated for) a joint or
//!   moving-point function, new property values; markers are written in the
//!   model's order (added ones generated, missing ones removed). With
//!   [`WriteOptions::geometry_scale`] the attached geometry's `scale_factors`
//!   are multiplied by each body's factors, as OpenSim's
//!   `Frame::scaleAttachedGeometry` (display only).
//! * **Without a document**, or from a 3.0/1.x file (OpenSim 4.x format is
//!   written in any case), or when bodies, joints, coordinates or forces
//!   differ from the document's, the file is generated from the model:
//!   one `PhysicalOffsetFrame` per joint side, the declared joint type when
//!   its axes are that type's (else a `CustomJoint`), functions by type
//!   (`SimmSpline` when the spline's coefficients are SIMM's, else
//!   `NaturalCubicSpline`). Display geometry of a 3.0 file is not carried
//!   over. [`Written::notes`] says which way was taken and why.
//!
//! Numbers are written in the shortest form that reads back as the same
//! `f64` (`Inf`, `NaN` as OpenSim writes them).
//!
//! Writing over the file the model was read from is refused.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Rotation3, Vector3};
use sinew_model::function::CubicSpline;
use sinew_model::*;

use crate::IoError;
use crate::osim::parse_function;
use crate::scale_setup::fmt_number;
use crate::text::read_text;
use std::borrow::Cow;

use crate::xml::parse_document;
/// The writer's trees own their text.
type Element = crate::xml::Element<'static>;

/// A model file as read, kept to be edited by the writer.
#[derive(Debug, Clone)]
pub struct SourceDocument {
    pub path: PathBuf,
    pub root: Element,
    /// The model the loader read from it.
    pub model: Model,
    /// `OpenSimDocument Version`.
    pub version: i64,
}

impl SourceDocument {
    pub fn read(path: &Path) -> Result<Self, IoError> {
        Self::parse(&read_text(path)?, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Self, IoError> {
        let root = parse_document(text, path)?.into_owned();
        let model = crate::osim::parse_element(&root, path)?;
        let version = root.attr("Version").and_then(|v| v.trim().parse().ok()).unwrap_or(40000);
        Ok(Self { path: path.to_path_buf(), root, model, version })
    }

    /// A 4.x document (the layout the writer edits in place).
    pub fn is_4x(&self) -> bool {
        self.version >= 30500 && self.root.name == "OpenSimDocument"
    }
}

/// Options of [`to_osim`].
#[derive(Debug, Clone, Copy, Default)]
pub struct WriteOptions<'a> {
    /// Per body of the model (index order), factors to multiply the
    /// `scale_factors` of its attached geometry by (display of a scaled
    /// model); `None` leaves geometry as it is.
    pub geometry_scale: Option<&'a [Vector3<f64>]>,
}

/// The text and how it was made.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    pub text: String,
    /// Whether the source document was edited in place, and anything that
    /// was not carried over.
    pub notes: Vec<String>,
}

/// The `.osim` text of `model` (module docs).
pub fn to_osim(model: &Model, source: Option<&SourceDocument>, opts: &WriteOptions) -> Result<Written, IoError> {
    let mut notes = Vec::new();
    if let Some(src) = source {
        if src.is_4x() {
            match structure_mismatch(model, &src.model) {
                None => {
                    let mut root = src.root.clone();
                    let mut ed = Editor { path: &src.path, model, orig: &src.model, notes: &mut notes };
                    ed.edit(&mut root, opts)?;
                    notes.insert(0, format!("edited {} in place", src.path.display()));
                    return Ok(Written { text: serialize(&root), notes });
                }
                Some(why) => notes.push(format!("generated from the model: {why} in {}", src.path.display())),
            }
        } else {
            notes.push(format!(
                "generated from the model: {} is a version-{} file (written as 4.x); its display geometry is not carried over",
                src.path.display(),
                src.version
            ));
        }
    } else {
        notes.push("generated from the model (no source document)".into());
    }
    let root = generate(model, opts);
    Ok(Written { text: serialize(&root), notes })
}

/// Write `model` to `path` whole or not at all ([`crate::write_atomic`]).
/// Returns the notes of [`to_osim`].
pub fn write(path: &Path, model: &Model, source: Option<&SourceDocument>, opts: &WriteOptions) -> Result<Vec<String>, IoError> {
    if let Some(src) = source {
        let same = match (std::fs::canonicalize(path), std::fs::canonicalize(&src.path)) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if same {
            return Err(IoError::Invalid { path: path.to_path_buf(), msg: "refusing to write a model over the file it was read from".into() });
        }
    }
    let w = to_osim(model, source, opts)?;
    crate::write_atomic(path, w.text.as_bytes())?;
    Ok(w.notes)
}

// ------------------------------------------------------------------ text

fn v3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", fmt_number(v.x), fmt_number(v.y), fmt_number(v.z))
}

fn list(v: &[f64]) -> String {
    v.iter().map(|x| fmt_number(*x)).collect::<Vec<_>>().join(" ")
}

fn inertia6(i: &nalgebra::Matrix3<f64>) -> String {
    list(&[i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]])
}

/// Body-fixed X-Y-Z angles of `r` (`R = Rx(a) Ry(b) Rz(c)`), as OpenSim's
/// `orientation` properties.
pub fn euler_xyz(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let b = m[(0, 2)].clamp(-1.0, 1.0).asin();
    if m[(0, 2)].abs() < 1.0 - 1e-12 {
        Vector3::new((-m[(1, 2)]).atan2(m[(2, 2)]), b, (-m[(0, 1)]).atan2(m[(0, 0)]))
    } else {
        Vector3::new(m[(2, 1)].atan2(m[(1, 1)]), b, 0.0)
    }
}

/// Neighbours of `v` within a few units in the last place, nearest first.
fn ulp_neighbours(v: f64) -> [f64; 7] {
    let (mut up, mut down) = (v, v);
    let mut out = [v; 7];
    for k in 0..3 {
        up = up.next_up();
        down = down.next_down();
        out[1 + 2 * k] = up;
        out[2 + 2 * k] = down;
    }
    out
}

/// Text of a unit axis that the loader (which normalises what it reads)
/// turns back into exactly `a`, when such a text is near `a`.
fn axis_text(a: &nalgebra::Unit<Vector3<f64>>) -> String {
    let t = a.into_inner();
    // Short decimals first: a file's `0.787 0.605 -0.121` comes back from
    // its normalised axis rounded to 3 significant digits.
    for digits in 1..=17 {
        let round = |v: f64| -> f64 { format!("{v:.*e}", digits - 1).parse().unwrap_or(v) };
        let c = Vector3::new(round(t.x), round(t.y), round(t.z));
        if c.norm() > 0.0 && nalgebra::Unit::new_normalize(c) == *a {
            return v3(&c);
        }
    }
    for k in [1.0, 3.0, 5.0, 7.0, 10.0, 100.0, 1000.0, 1e6] {
        for x in ulp_neighbours(t.x * k) {
            for y in ulp_neighbours(t.y * k) {
                for z in ulp_neighbours(t.z * k) {
                    let c = Vector3::new(x, y, z);
                    if nalgebra::Unit::new_normalize(c) == *a {
                        return v3(&c);
                    }
                }
            }
        }
    }
    v3(&t)
}

/// Euler text for a rotation. The angles are searched within a few units in
/// the last place of [`euler_xyz`] for ones from which the loader rebuilds
/// exactly this quaternion, so a generated file reads back bit for bit
/// whenever such angles exist (they do for every rotation the loader made).
fn orientation_text(r: &nalgebra::UnitQuaternion<f64>) -> String {
    let e = euler_xyz(&r.to_rotation_matrix());
    let rebuild = |a: &Vector3<f64>| nalgebra::UnitQuaternion::from_rotation_matrix(&crate::osim::body_fixed_xyz(a));
    if rebuild(&e) == *r {
        return v3(&e);
    }
    // A file's short decimals (`0.174533 0.261799 -0`) come back from the
    // angles rounded to their significant digits, zeros of either sign.
    // (Significant digits, or decimals: an angle that came back as 1e-17
    // was a 0 in the file.)
    for digits in 1..=34 {
        let round = |v: f64| -> f64 {
            let t = if digits <= 17 { format!("{v:.*e}", digits - 1) } else { format!("{v:.*}", digits - 17) };
            t.parse().unwrap_or(v)
        };
        let a = Vector3::new(round(e.x), round(e.y), round(e.z));
        for signs in 0..8u8 {
            let mut b = a;
            for i in 0..3 {
                if b[i] == 0.0 && signs & (1 << i) != 0 {
                    b[i] = -b[i];
                }
            }
            if rebuild(&b) == *r {
                return v3(&b);
            }
        }
    }
    for x in ulp_neighbours(e.x) {
        for y in ulp_neighbours(e.y) {
            for z in ulp_neighbours(e.z) {
                let a = Vector3::new(x, y, z);
                if rebuild(&a) == *r {
                    return v3(&a);
                }
            }
        }
    }
    v3(&e)
}

fn serialize(root: &Element) -> String {
    let mut s = String::with_capacity(1 << 20);
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n");
    write_element(&mut s, root, 0);
    s
}

/// Append `t` XML-escaped (text and attribute values).
fn push_escaped(out: &mut String, t: &str) {
    if !t.contains(['&', '<', '>', '"']) {
        out.push_str(t);
        return;
    }
    for c in t.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
}

fn write_element(out: &mut String, e: &Element, depth: usize) {
    for _ in 0..depth {
        out.push('\t');
    }
    out.push('<');
    out.push_str(&e.name);
    for (k, v) in &e.attrs {
        out.push(' ');
        out.push_str(k);
        out.push_str("=\"");
        push_escaped(out, v);
        out.push('"');
    }
    if e.children.is_empty() {
        if e.text.trim().is_empty() {
            out.push_str(" />\n");
        } else {
            out.push('>');
            push_escaped(out, &e.text);
            out.push_str("</");
            out.push_str(&e.name);
            out.push_str(">\n");
        }
        return;
    }
    out.push_str(">\n");
    if !e.text.trim().is_empty() {
        for _ in 0..=depth {
            out.push('\t');
        }
        push_escaped(out, e.text.trim());
        out.push('\n');
    }
    for c in &e.children {
        write_element(out, c, depth + 1);
    }
    for _ in 0..depth {
        out.push('\t');
    }
    out.push_str("</");
    out.push_str(&e.name);
    out.push_str(">\n");
}

// -------------------------------------------------------------- elements

fn node(name: &str) -> Element {
    Element::new(name.to_string())
}

fn named(tag: &str, name: &str) -> Element {
    Element { name: tag.to_string().into(), attrs: vec![("name".into(), name.to_string().into())], ..Default::default() }
}

fn leaf(name: &str, text: impl Into<String>) -> Element {
    Element { name: name.to_string().into(), text: Cow::Owned(text.into()), ..Default::default() }
}

fn with(mut e: Element, children: Vec<Element>) -> Element {
    e.children = children;
    e
}

fn set_of(tag: &str, name: &str, objects: Vec<Element>) -> Element {
    with(named(tag, name), vec![with(node("objects"), objects), node("groups")])
}

fn set_name_attr(e: &mut Element, name: &str) {
    match e.attrs.iter_mut().find(|(k, _)| k == "name") {
        Some((_, v)) => *v = name.to_string().into(),
        None => e.attrs.push(("name".into(), name.to_string().into())),
    }
}

fn child_mut<'a>(e: &'a mut Element, name: &str) -> Option<&'a mut Element> {
    e.children.iter_mut().find(|c| c.name == name)
}

fn objects_mut(e: &mut Element) -> impl Iterator<Item = &mut Element> {
    e.children.iter_mut().filter(|c| c.name == "objects").flat_map(|o| o.children.iter_mut())
}

/// Set (or add) the leaf child `name` to `text`.
fn set_child_text(e: &mut Element, name: &str, text: String) {
    match child_mut(e, name) {
        Some(c) => {
            c.children.clear();
            c.text = text.into();
        }
        None => e.children.push(leaf(name, text)),
    }
}

fn last_segment(p: &str) -> &str {
    p.trim().trim_end_matches('/').rsplit('/').next().unwrap_or("")
}

/// The element of a function of type `f`, named `name`.
fn function_element(f: &Function, name: &str) -> Element {
    match f {
        Function::Constant(v) => with(named("Constant", name), vec![leaf("value", fmt_number(*v))]),
        Function::Linear { slope, intercept } => with(named("LinearFunction", name), vec![leaf("coefficients", list(&[*slope, *intercept]))]),
        Function::Polynomial(c) => with(named("PolynomialFunction", name), vec![leaf("coefficients", list(c))]),
        Function::Cubic(cs) => {
            let simm = CubicSpline::simm(cs.x.clone(), cs.y.clone()).ok().is_some_and(|s| s == *cs);
            with(named(if simm { "SimmSpline" } else { "NaturalCubicSpline" }, name), vec![leaf("x", list(&cs.x)), leaf("y", list(&cs.y))])
        }
        Function::PiecewiseLinear { x, y } => with(named("PiecewiseLinearFunction", name), vec![leaf("x", list(x)), leaf("y", list(y))]),
        Function::Multiplier { scale, inner } => {
            with(named("MultiplierFunction", name), vec![with(node("function"), vec![function_element(inner, "function")]), leaf("scale", fmt_number(*scale))])
        }
        Function::Gcv(set) => {
            let x = set.x().to_vec();
            let y: Vec<f64> = x.iter().map(|&t| set.eval(0, 0, t)).collect();
            with(
                named("GCVSpline", name),
                vec![leaf("half_order", set.half_order().to_string()), leaf("error_variance", "0"), leaf("x", list(&x)), leaf("y", list(&y))],
            )
        }
    }
}

/// The new element for a function that was `old` (read from `el`) and is
/// now `new`: `el` wrapped in a multiplier, `el`'s multiplier rescaled, or
/// generated.
fn updated_function(el: &Element, old: &Function, new: &Function) -> Element {
    if new == old {
        return el.clone();
    }
    let name = el.attr("name").unwrap_or("function").to_string();
    if let Function::Multiplier { scale, inner } = new {
        if **inner == *old {
            let mut inner_el = el.clone();
            set_name_attr(&mut inner_el, "function");
            return with(named("MultiplierFunction", &name), vec![with(node("function"), vec![inner_el]), leaf("scale", fmt_number(*scale))]);
        }
        if let Function::Multiplier { inner: old_inner, .. } = old
            && old_inner == inner
            && el.name == "MultiplierFunction"
        {
            let mut e = el.clone();
            set_child_text(&mut e, "scale", fmt_number(*scale));
            return e;
        }
    }
    function_element(new, &name)
}

// -------------------------------------------------------------- structure

/// Why the model cannot be written by editing `orig`'s document, if so.
fn structure_mismatch(m: &Model, orig: &Model) -> Option<String> {
    let names = |v: &[Body]| v.iter().map(|b| b.name.clone()).collect::<Vec<_>>();
    if names(m.bodies()) != names(orig.bodies()) {
        return Some("the bodies differ".into());
    }
    if m.joints().len() != orig.joints().len() {
        return Some("the joints differ".into());
    }
    for j in m.joints() {
        let Some(o) = orig.joints().iter().find(|o| o.name == j.name) else {
            return Some(format!("joint '{}' is new", j.name));
        };
        if o.parent != j.parent || o.child != j.child || std::mem::discriminant(&o.kind) != std::mem::discriminant(&j.kind) || o.axes.len() != j.axes.len() {
            return Some(format!("joint '{}' changed its bodies, type or axes", j.name));
        }
    }
    let cn = |v: &[Coordinate]| v.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    if cn(m.coordinates()) != cn(orig.coordinates()) {
        return Some("the coordinates differ".into());
    }
    if m.forces().len() != orig.forces().len() {
        return Some("the forces differ".into());
    }
    for (a, b) in m.forces().iter().zip(orig.forces()) {
        if a.name != b.name || a.type_name != b.type_name || a.path.len() != b.path.len() || a.wraps != b.wraps {
            return Some(format!("force '{}' differs in type or path structure", a.name));
        }
        if a.path.iter().zip(&b.path).any(|(p, q)| p.body != q.body || std::mem::discriminant(&p.kind) != std::mem::discriminant(&q.kind)) {
            return Some(format!("force '{}' has path points on other bodies or of other kinds", a.name));
        }
    }
    let wn = |v: &[WrapObject]| v.iter().map(|w| (w.name.clone(), w.body, w.type_name.clone())).collect::<Vec<_>>();
    if wn(m.wrap_objects()) != wn(orig.wrap_objects()) {
        return Some("the wrap objects differ".into());
    }
    let kn = |v: &[CouplerConstraint]| v.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    let pn = |v: &[PointConstraint]| v.iter().map(|c| (c.name.clone(), c.body1, c.body2)).collect::<Vec<_>>();
    if kn(m.couplers()) != kn(orig.couplers()) || pn(m.point_constraints()) != pn(orig.point_constraints()) {
        return Some("the constraints differ".into());
    }
    None
}

// ----------------------------------------------------------- in place

struct Editor<'a> {
    path: &'a Path,
    model: &'a Model,
    orig: &'a Model,
    notes: &'a mut Vec<String>,
}

/// Where frames are, by name: every `PhysicalOffsetFrame` the loader sees
/// (bodies' and ground's components, model components, joint frames).
fn frame_names(m: &Element) -> HashSet<String> {
    fn collect(holder: Option<&Element>, out: &mut HashSet<String>) {
        let Some(h) = holder else { return };
        for f in h.children.iter().filter(|c| c.name == "PhysicalOffsetFrame") {
            out.insert(f.name_attr().to_string());
            collect(f.child("components"), out);
        }
    }
    let mut out = HashSet::new();
    if let Some(bs) = m.child("BodySet") {
        for b in bs.objects() {
            collect(b.child("components"), &mut out);
        }
    }
    if let Some(g) = m.child("Ground") {
        collect(g.child("components"), &mut out);
    }
    collect(m.child("components"), &mut out);
    if let Some(js) = m.child("JointSet") {
        for j in js.objects() {
            collect(j.child("frames"), &mut out);
        }
    }
    out
}

/// True when a frame path resolves to the body itself (not an offset
/// frame), by the loader's precedence rule.
fn is_body_path(p: &str, body: &str, frames: &HashSet<String>, bodies: &HashSet<String>) -> bool {
    let name = last_segment(p);
    if frames.contains(name) && (!p.contains("bodyset/") || !bodies.contains(name)) {
        return false;
    }
    name == body
}

impl Editor<'_> {
    fn err(&self, what: String) -> IoError {
        IoError::Invalid { path: self.path.to_path_buf(), msg: what }
    }

    fn body_path(&self, b: BodyIndex) -> String {
        if b == BodyIndex::GROUND { format!("/{}", self.model.bodies()[0].name) } else { format!("/bodyset/{}", self.model.bodies()[b].name) }
    }

    fn edit(&mut self, root: &mut Element, opts: &WriteOptions) -> Result<(), IoError> {
        let m_el = child_mut(root, "Model").ok_or_else(|| self.err("no <Model> element".into()))?;
        let frames = frame_names(m_el);
        let bodies: HashSet<String> = self.model.bodies().iter().map(|b| b.name.clone()).collect();
        if self.model.name() != self.orig.name() {
            set_name_attr(m_el, self.model.name());
        }
        if self.model.gravity() != self.orig.gravity() {
            set_child_text(m_el, "gravity", v3(&self.model.gravity()));
        }
        self.edit_bodies(m_el, opts)?;
        self.edit_joints(m_el, opts)?;
        self.edit_markers(m_el, &frames, &bodies)?;
        self.edit_constraints(m_el, &frames, &bodies)?;
        self.edit_wraps(m_el);
        self.edit_forces(m_el, &frames, &bodies)?;
        Ok(())
    }

    fn edit_bodies(&mut self, m_el: &mut Element, opts: &WriteOptions) -> Result<(), IoError> {
        let (model, orig) = (self.model, self.orig);
        if let (Some(gs), Some(g)) = (opts.geometry_scale, child_mut(m_el, "Ground")) {
            scale_geometry(g, &gs[0]);
        }
        let Some(bs) = child_mut(m_el, "BodySet") else { return Ok(()) };
        for be in objects_mut(bs) {
            let Some(i) = model.body_index(be.name_attr()) else { continue };
            if i == BodyIndex::GROUND {
                continue;
            }
            let (b, o) = (&model.bodies()[i], &orig.bodies()[i]);
            if b.mass_kg != o.mass_kg {
                set_child_text(be, "mass", fmt_number(b.mass_kg));
            }
            if b.mass_center_m != o.mass_center_m {
                set_child_text(be, "mass_center", v3(&b.mass_center_m));
            }
            if b.inertia_com != o.inertia_com {
                if be.child("inertia").is_some() || be.child("inertia_xx").is_none() {
                    set_child_text(be, "inertia", inertia6(&b.inertia_com));
                } else {
                    let i = &b.inertia_com;
                    for (k, v) in [
                        ("inertia_xx", i[(0, 0)]),
                        ("inertia_yy", i[(1, 1)]),
                        ("inertia_zz", i[(2, 2)]),
                        ("inertia_xy", i[(0, 1)]),
                        ("inertia_xz", i[(0, 2)]),
                        ("inertia_yz", i[(1, 2)]),
                    ] {
                        set_child_text(be, k, fmt_number(v));
                    }
                }
            }
            if let Some(gs) = opts.geometry_scale {
                scale_geometry(be, &gs[i]);
            }
        }
        Ok(())
    }

    fn edit_joints(&mut self, m_el: &mut Element, opts: &WriteOptions) -> Result<(), IoError> {
        let (model, orig) = (self.model, self.orig);
        let Some(js) = child_mut(m_el, "JointSet") else { return Ok(()) };
        for je in objects_mut(js) {
            let Some(ji) = model.joint_index(je.name_attr()) else { continue };
            let j = &model.joints()[ji];
            let o = orig.joints().iter().find(|o| o.name == j.name).expect("checked by structure_mismatch");
            // Geometry attached to the joint's offset frames scales with the
            // frame's base body.
            if let Some(gs) = opts.geometry_scale
                && let Some(fr) = child_mut(je, "frames")
            {
                for f in fr.children.iter_mut().filter(|c| c.name == "PhysicalOffsetFrame") {
                    if let Some(b) = frame_base_body(f, model) {
                        scale_geometry(f, &gs[b]);
                    }
                }
            }
            if j.x_parent_f != o.x_parent_f {
                self.edit_joint_frame(je, "socket_parent_frame", j.parent, &j.x_parent_f, &o.x_parent_f, "parent")?;
            }
            if j.x_child_m != o.x_child_m {
                self.edit_joint_frame(je, "socket_child_frame", j.child, &j.x_child_m, &o.x_child_m, "child")?;
            }
            for &k in &j.coordinates {
                let (c, oc) = (&model.coordinates()[k], &orig.coordinates()[k]);
                if c == oc {
                    continue;
                }
                let ce = child_mut(je, "coordinates")
                    .and_then(|cs| cs.children.iter_mut().find(|e| e.name == "Coordinate" && e.name_attr() == c.name))
                    .ok_or_else(|| IoError::Invalid {
                        path: self.path.to_path_buf(),
                        msg: format!("joint '{}': coordinate '{}' not found in the document", j.name, c.name),
                    })?;
                if c.default_value != oc.default_value {
                    set_child_text(ce, "default_value", fmt_number(c.default_value));
                }
                if c.range != oc.range {
                    set_child_text(ce, "range", list(&c.range));
                }
                if c.clamped != oc.clamped {
                    set_child_text(ce, "clamped", c.clamped.to_string());
                }
                if c.locked != oc.locked {
                    set_child_text(ce, "locked", c.locked.to_string());
                }
            }
            if j.axes != o.axes {
                self.edit_axes(je, j, o)?;
            }
            if let (JointKind::Scapulothoracic(p), JointKind::Scapulothoracic(q)) = (&j.kind, &o.kind) {
                if p.thoracic_ellipsoid_radii_m != q.thoracic_ellipsoid_radii_m {
                    set_child_text(je, "thoracic_ellipsoid_radii_x_y_z", v3(&p.thoracic_ellipsoid_radii_m));
                }
                if p.scapula_winging_axis_origin_m != q.scapula_winging_axis_origin_m {
                    set_child_text(je, "scapula_winging_axis_origin", list(&p.scapula_winging_axis_origin_m));
                }
                if p.scapula_winging_axis_direction_rad != q.scapula_winging_axis_direction_rad {
                    set_child_text(je, "scapula_winging_axis_direction", fmt_number(p.scapula_winging_axis_direction_rad));
                }
            }
        }
        Ok(())
    }

    /// A joint frame whose pose changed: edit its own offset frame in place
    /// when it sits directly on the body, else give the joint a new offset
    /// frame (shared or nested frames stay as they are for their other users).
    fn edit_joint_frame(
        &mut self,
        je: &mut Element,
        socket: &str,
        body: BodyIndex,
        new: &Isometry3<f64>,
        old: &Isometry3<f64>,
        side: &str,
    ) -> Result<(), IoError> {
        let body_name = self.model.bodies()[body].name.clone();
        let target = je.child_text(socket).unwrap_or("").to_string();
        let fname = last_segment(&target).to_string();
        if let Some(fr) = child_mut(je, "frames")
            && let Some(f) = fr.children.iter_mut().find(|c| c.name == "PhysicalOffsetFrame" && c.name_attr() == fname)
            && f.child_text("socket_parent").is_some_and(|p| last_segment(p) == body_name)
        {
            if new.translation != old.translation {
                set_child_text(f, "translation", v3(&new.translation.vector));
            }
            if new.rotation != old.rotation {
                set_child_text(f, "orientation", orientation_text(&new.rotation));
            }
            return Ok(());
        }
        let jname = je.name_attr().to_string();
        let mut name = format!("{jname}_{side}_offset");
        let existing: HashSet<String> = je.child("frames").map(|f| f.children.iter().map(|c| c.name_attr().to_string()).collect()).unwrap_or_default();
        while existing.contains(&name) {
            name.push('_');
        }
        let frame = with(
            named("PhysicalOffsetFrame", &name),
            vec![
                leaf("socket_parent", self.body_path(body)),
                leaf("translation", v3(&new.translation.vector)),
                leaf("orientation", orientation_text(&new.rotation)),
            ],
        );
        match child_mut(je, "frames") {
            Some(fr) => fr.children.push(frame),
            None => je.children.push(with(node("frames"), vec![frame])),
        }
        set_child_text(je, socket, name.clone());
        self.notes.push(format!("joint '{jname}': {side} frame written as the new offset frame '{name}' on '{body_name}'"));
        Ok(())
    }

    /// Transform axes of a `CustomJoint`: pair the model's axes with the
    /// document's `TransformAxis` elements the way the loader read them.
    fn edit_axes(&mut self, je: &mut Element, j: &Joint, o: &Joint) -> Result<(), IoError> {
        let path = self.path.to_path_buf();
        let jname = j.name.clone();
        let Some(st) = child_mut(je, "SpatialTransform") else {
            return Err(self.err(format!("joint '{jname}': its axes changed but it has no <SpatialTransform> to edit")));
        };
        let names = ["rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"];
        let mut k = 0usize;
        for n in names {
            let Some(ae) = st.children.iter_mut().find(|c| c.name == "TransformAxis" && c.name_attr() == n) else {
                continue;
            };
            let has_coord = ae.child_text("coordinates").is_some_and(|t| !t.trim().is_empty());
            let idx = function_index(ae);
            let doc_fn = match idx {
                Some(i) => Some(parse_function(fn_at(ae, i), &path)?),
                None => None,
            };
            let f = doc_fn.clone().unwrap_or(if has_coord { Function::Linear { slope: 1.0, intercept: 0.0 } } else { Function::Constant(0.0) });
            // The builder drops identity translation axes only (rotation
            // axes keep their place for the function-based joint terms).
            let dropped = n.starts_with("translation") && !has_coord && f.value(0.0) == 0.0 && matches!(f, Function::Constant(_) | Function::Multiplier { .. });
            if dropped {
                continue;
            }
            let (Some(na), Some(oa)) = (j.axes.get(k), o.axes.get(k)) else {
                return Err(IoError::Invalid { path, msg: format!("joint '{jname}': the document's axes do not match the model's") });
            };
            k += 1;
            if na == oa {
                continue;
            }
            if na.axis != oa.axis {
                set_child_text(ae, "axis", axis_text(&na.axis));
            }
            if na.coordinate != oa.coordinate {
                let c = na.coordinate.map(|c| self.model.coordinates()[c].name.clone()).unwrap_or_default();
                set_child_text(ae, "coordinates", c);
            }
            if na.function != oa.function {
                match idx {
                    Some(i) => {
                        let new_el = updated_function(fn_at(ae, i), &oa.function, &na.function);
                        *fn_at_mut(ae, i) = new_el;
                    }
                    None => ae.children.push(function_element(&na.function, "function")),
                }
            }
        }
        Ok(())
    }

    fn edit_markers(&mut self, m_el: &mut Element, frames: &HashSet<String>, bodies: &HashSet<String>) -> Result<(), IoError> {
        let (model, orig) = (self.model, self.orig);
        if model.markers() == orig.markers() {
            return Ok(());
        }
        let mut old: Vec<Element> = match child_mut(m_el, "MarkerSet") {
            Some(ms) => match child_mut(ms, "objects") {
                Some(o) => std::mem::take(&mut o.children),
                None => Vec::new(),
            },
            None => Vec::new(),
        };
        let mut out = Vec::with_capacity(model.markers().len());
        for mk in model.markers() {
            let prev = orig.markers().iter().find(|o| o.name == mk.name);
            let pos = old.iter().position(|e| e.name == "Marker" && e.name_attr() == mk.name);
            match (prev, pos) {
                (Some(p), Some(i)) => {
                    let mut e = old.swap_remove(i);
                    if p != mk {
                        let frame = e.child_text("socket_parent_frame").unwrap_or("").to_string();
                        if mk.body != p.body || !is_body_path(&frame, &model.bodies()[mk.body].name, frames, bodies) {
                            e.children.retain(|c| c.name != "body");
                            set_child_text(&mut e, "socket_parent_frame", self.body_path(mk.body));
                            set_child_text(&mut e, "location", v3(&mk.location_m));
                        } else if mk.location_m != p.location_m {
                            set_child_text(&mut e, "location", v3(&mk.location_m));
                        }
                        if mk.fixed != p.fixed {
                            set_child_text(&mut e, "fixed", mk.fixed.to_string());
                        }
                    }
                    out.push(e);
                }
                _ => out.push(self.marker_element(mk)),
            }
        }
        match child_mut(m_el, "MarkerSet") {
            Some(ms) => match child_mut(ms, "objects") {
                Some(o) => o.children = out,
                None => ms.children.insert(0, with(node("objects"), out)),
            },
            None => {
                let set = set_of("MarkerSet", "markerset", out);
                let at = m_el.children.iter().position(|c| c.name == "ForceSet").map(|i| i + 1).unwrap_or(m_el.children.len());
                m_el.children.insert(at, set);
            }
        }
        Ok(())
    }

    fn marker_element(&self, mk: &Marker) -> Element {
        with(
            named("Marker", &mk.name),
            vec![leaf("socket_parent_frame", self.body_path(mk.body)), leaf("location", v3(&mk.location_m)), leaf("fixed", mk.fixed.to_string())],
        )
    }

    fn edit_constraints(&mut self, m_el: &mut Element, frames: &HashSet<String>, bodies: &HashSet<String>) -> Result<(), IoError> {
        let (model, orig) = (self.model, self.orig);
        if model.couplers() == orig.couplers() && model.point_constraints() == orig.point_constraints() {
            return Ok(());
        }
        let Some(cs) = child_mut(m_el, "ConstraintSet") else { return Ok(()) };
        for ce in objects_mut(cs) {
            let name = ce.name_attr().to_string();
            if ce.name == "CoordinateCouplerConstraint" {
                let (Some(c), Some(o)) = (model.couplers().iter().find(|c| c.name == name), orig.couplers().iter().find(|c| c.name == name)) else {
                    continue;
                };
                if c.scale_factor != o.scale_factor {
                    set_child_text(ce, "scale_factor", fmt_number(c.scale_factor));
                }
                if c.function != o.function
                    && let Some(h) = child_mut(ce, "coupled_coordinates_function")
                {
                    let new_el = match h.children.first() {
                        Some(fe) => updated_function(fe, &o.function, &c.function),
                        None => function_element(&c.function, "function"),
                    };
                    h.children = vec![new_el];
                }
                if c.dependent != o.dependent || c.independent != o.independent {
                    set_child_text(ce, "dependent_coordinate_name", model.coordinates()[c.dependent].name.clone());
                    set_child_text(ce, "independent_coordinate_names", model.coordinates()[c.independent].name.clone());
                }
            } else if ce.name == "PointConstraint" {
                let (Some(c), Some(o)) = (model.point_constraints().iter().find(|c| c.name == name), orig.point_constraints().iter().find(|c| c.name == name))
                else {
                    continue;
                };
                for (k, b, p, op) in [("1", c.body1, c.point1_m, o.point1_m), ("2", c.body2, c.point2_m, o.point2_m)] {
                    if p == op {
                        continue;
                    }
                    let sk = format!("socket_body_{k}");
                    let frame = ce.child_text(&sk).or_else(|| ce.child_text(&format!("body_{k}"))).unwrap_or("").to_string();
                    if !is_body_path(&frame, &model.bodies()[b].name, frames, bodies) {
                        set_child_text(ce, &sk, self.body_path(b));
                    }
                    set_child_text(ce, &format!("location_body_{k}"), v3(&p));
                }
            }
        }
        Ok(())
    }

    fn edit_wraps(&mut self, m_el: &mut Element) {
        let (model, orig) = (self.model, self.orig);
        if model.wrap_objects() == orig.wrap_objects() {
            return;
        }
        let mut holders: Vec<&mut Element> = Vec::new();
        for c in m_el.children.iter_mut() {
            if c.name == "Ground" {
                holders.push(c);
            } else if c.name == "BodySet" {
                holders.extend(objects_mut(c));
            }
        }
        for h in holders {
            let body = if h.name == "Ground" { Some(BodyIndex::GROUND) } else { model.body_index(h.name_attr()) };
            let Some(b) = body else { continue };
            let Some(ws) = child_mut(h, "WrapObjectSet") else { continue };
            for we in objects_mut(ws) {
                let name = we.name_attr().to_string();
                let (Some(w), Some(o)) =
                    (model.wrap_objects().iter().find(|w| w.name == name && w.body == b), orig.wrap_objects().iter().find(|w| w.name == name && w.body == b))
                else {
                    continue;
                };
                if w == o {
                    continue;
                }
                if w.x_body_wrap.translation != o.x_body_wrap.translation {
                    set_child_text(we, "translation", v3(&w.x_body_wrap.translation.vector));
                }
                if w.x_body_wrap.rotation != o.x_body_wrap.rotation {
                    set_child_text(we, "xyz_body_rotation", orientation_text(&w.x_body_wrap.rotation));
                }
                for (k, v) in &w.dimensions {
                    if o.dimensions.get(k) != Some(v) {
                        set_child_text(we, k, list(v));
                    }
                }
                if w.quadrant != o.quadrant {
                    set_child_text(we, "quadrant", w.quadrant.clone());
                }
                if w.active != o.active {
                    set_child_text(we, "active", w.active.to_string());
                }
            }
        }
    }

    fn edit_forces(&mut self, m_el: &mut Element, frames: &HashSet<String>, bodies: &HashSet<String>) -> Result<(), IoError> {
        let (model, orig) = (self.model, self.orig);
        let path = self.path.to_path_buf();
        let Some(fs) = child_mut(m_el, "ForceSet") else { return Ok(()) };
        for (i, fe) in objects_mut(fs).enumerate() {
            let (Some(f), Some(o)) = (model.forces().get(i), orig.forces().get(i)) else { break };
            if f.name != fe.name_attr() {
                return Err(IoError::Invalid { path, msg: format!("force '{}' is not where the document has it", f.name) });
            }
            if f == o {
                continue;
            }
            if f.applies_force != o.applies_force {
                fe.children.retain(|c| c.name != "isDisabled");
                set_child_text(fe, "appliesForce", f.applies_force.to_string());
            }
            for (k, v) in &f.scalars {
                if o.scalars.get(k) != Some(v) {
                    set_child_text(fe, k, fmt_number(*v));
                }
            }
            for (k, v) in &f.texts {
                if o.texts.get(k) != Some(v) {
                    set_child_text(fe, k, v.clone());
                }
            }
            for (k, v) in &f.vectors {
                if o.vectors.get(k) != Some(v) {
                    set_child_text(fe, k, list(v));
                }
            }
            for (tag, inner) in &f.nested_scalars {
                if o.nested_scalars.get(tag) == Some(inner) {
                    continue;
                }
                let Some(ne) = child_mut(fe, tag) else { continue };
                for (k, v) in inner {
                    if o.nested_scalars.get(tag).and_then(|x| x.get(k)) != Some(v) {
                        set_child_text(ne, k, fmt_number(*v));
                    }
                }
            }
            if f.path != o.path {
                let ps = if fe.child("GeometryPath").is_some() {
                    child_mut(fe, "GeometryPath").and_then(|g| child_mut(g, "PathPointSet"))
                } else {
                    child_mut(fe, "MusclePointSet")
                };
                let Some(ps) = ps else { continue };
                for (k, pe) in objects_mut(ps).enumerate() {
                    let (Some(p), Some(op)) = (f.path.get(k), o.path.get(k)) else { break };
                    if p == op {
                        continue;
                    }
                    match (&p.kind, &op.kind) {
                        (PathPointKind::Moving { components: nc }, PathPointKind::Moving { components: oc }) => {
                            for (ax, (n, oo)) in ["x", "y", "z"].iter().zip(nc.iter().zip(oc)) {
                                let (Some((_, nf)), Some((_, of))) = (n, oo) else { continue };
                                if nf == of {
                                    continue;
                                }
                                let Some(h) = child_mut(pe, &format!("{ax}_location")) else { continue };
                                let new_el = match h.children.first() {
                                    Some(fe0) => updated_function(fe0, of, nf),
                                    None => function_element(nf, "function"),
                                };
                                h.children = vec![new_el];
                            }
                            if p.location_m != op.location_m {
                                set_child_text(pe, "location", v3(&p.location_m));
                            }
                        }
                        _ => {
                            let frame = pe.child_text("socket_parent_frame").or_else(|| pe.child_text("body")).unwrap_or("").to_string();
                            if !is_body_path(&frame, &model.bodies()[p.body].name, frames, bodies) {
                                pe.children.retain(|c| c.name != "body");
                                set_child_text(pe, "socket_parent_frame", self.body_path(p.body));
                            }
                            if p.location_m != op.location_m {
                                set_child_text(pe, "location", v3(&p.location_m));
                            }
                            if let (PathPointKind::Conditional { range, .. }, PathPointKind::Conditional { range: orange, .. }) = (&p.kind, &op.kind)
                                && range != orange
                            {
                                set_child_text(pe, "range", list(range));
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// Index (into `ae.children`) of a transform axis's function element, as the
/// loader finds it: the `<function>` holder, or the first child that is not
/// `coordinates` or `axis`.
fn function_index(ae: &Element) -> Option<usize> {
    if let Some(i) = ae.children.iter().position(|c| c.name == "function") {
        return if ae.children[i].children.is_empty() { None } else { Some(i) };
    }
    ae.children.iter().position(|c| !matches!(&*c.name, "coordinates" | "axis"))
}

fn fn_at(ae: &Element, i: usize) -> &Element {
    let c = &ae.children[i];
    if c.name == "function" { &c.children[0] } else { c }
}

fn fn_at_mut(ae: &mut Element, i: usize) -> &mut Element {
    let c = &mut ae.children[i];
    if c.name == "function" { &mut c.children[0] } else { c }
}

/// The body an offset frame of a joint hangs from, when its parent is a body.
fn frame_base_body(f: &Element, model: &Model) -> Option<BodyIndex> {
    let p = f.child_text("socket_parent")?;
    model.body_index(last_segment(p))
}

/// Multiply the `scale_factors` of every geometry attached to `frame`
/// (`attached_geometry`, and frames nested in its `components`) by `s`.
fn scale_geometry(frame: &mut Element, s: &Vector3<f64>) {
    if *s == Vector3::new(1.0, 1.0, 1.0) {
        return;
    }
    if let Some(ag) = child_mut(frame, "attached_geometry") {
        for g in ag.children.iter_mut() {
            let old = g
                .child_text("scale_factors")
                .and_then(|t| {
                    let v: Vec<f64> = t.split_whitespace().filter_map(|x| x.parse().ok()).collect();
                    (v.len() == 3).then(|| Vector3::new(v[0], v[1], v[2]))
                })
                .unwrap_or(Vector3::new(1.0, 1.0, 1.0));
            set_child_text(g, "scale_factors", v3(&old.component_mul(s)));
        }
    }
    if let Some(c) = child_mut(frame, "components") {
        for f in c.children.iter_mut().filter(|c| c.name == "PhysicalOffsetFrame") {
            scale_geometry(f, s);
        }
    }
}

// ------------------------------------------------------------ generated

fn generate(model: &Model, opts: &WriteOptions) -> Element {
    let _ = opts;
    let ground = &model.bodies()[0].name;
    let body_path = |b: BodyIndex| if b == BodyIndex::GROUND { format!("/{ground}") } else { format!("/bodyset/{}", model.bodies()[b].name) };
    let wraps_of = |b: BodyIndex| -> Vec<Element> { model.wrap_objects().iter().filter(|w| w.body == b).map(wrap_element).collect() };
    let mut ground_el = named("Ground", ground);
    let gw = wraps_of(BodyIndex::GROUND);
    if !gw.is_empty() {
        ground_el.children.push(set_of("WrapObjectSet", "wrapobjectset", gw));
    }
    let mut m =
        with(named("Model", model.name()), vec![ground_el, leaf("gravity", v3(&model.gravity())), leaf("length_units", "meters"), leaf("force_units", "N")]);
    let bodies: Vec<Element> = model
        .bodies()
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, b)| {
            let mut e = with(
                named("Body", &b.name),
                vec![leaf("mass", fmt_number(b.mass_kg)), leaf("mass_center", v3(&b.mass_center_m)), leaf("inertia", inertia6(&b.inertia_com))],
            );
            let w = wraps_of(BodyIndex(i));
            if !w.is_empty() {
                e.children.push(set_of("WrapObjectSet", "wrapobjectset", w));
            }
            e
        })
        .collect();
    m.children.push(set_of("BodySet", "bodyset", bodies));
    let joints: Vec<Element> = model.joints().iter().map(|j| joint_element(model, j, &body_path)).collect();
    m.children.push(set_of("JointSet", "jointset", joints));
    let mut constraints = Vec::new();
    for c in model.couplers() {
        constraints.push(with(
            named("CoordinateCouplerConstraint", &c.name),
            vec![
                leaf("isEnforced", "true"),
                with(node("coupled_coordinates_function"), vec![function_element(&c.function, "function")]),
                leaf("independent_coordinate_names", model.coordinates()[c.independent].name.clone()),
                leaf("dependent_coordinate_name", model.coordinates()[c.dependent].name.clone()),
                leaf("scale_factor", fmt_number(c.scale_factor)),
            ],
        ));
    }
    for c in model.point_constraints() {
        constraints.push(with(
            named("PointConstraint", &c.name),
            vec![
                leaf("isEnforced", "true"),
                leaf("socket_body_1", body_path(c.body1)),
                leaf("socket_body_2", body_path(c.body2)),
                leaf("location_body_1", v3(&c.point1_m)),
                leaf("location_body_2", v3(&c.point2_m)),
            ],
        ));
    }
    if !constraints.is_empty() {
        m.children.push(set_of("ConstraintSet", "constraintset", constraints));
    }
    let forces: Vec<Element> = model.forces().iter().map(|f| force_element(model, f, &body_path)).collect();
    if !forces.is_empty() {
        let mut set = set_of("ForceSet", "forceset", forces);
        // The ForceSet's groups: `forces_to_exclude` looks names up in them.
        if let Some(groups) = child_mut(&mut set, "groups") {
            groups.children = model.force_groups().iter().map(|(g, members)| with(named("ObjectGroup", g), vec![leaf("members", members.join(" "))])).collect();
        }
        m.children.push(set);
    }
    let markers: Vec<Element> = model
        .markers()
        .iter()
        .map(|mk| {
            with(
                named("Marker", &mk.name),
                vec![leaf("socket_parent_frame", body_path(mk.body)), leaf("location", v3(&mk.location_m)), leaf("fixed", mk.fixed.to_string())],
            )
        })
        .collect();
    if !markers.is_empty() {
        m.children.push(set_of("MarkerSet", "markerset", markers));
    }
    let mut doc = named("OpenSimDocument", "");
    doc.attrs = vec![("Version".into(), "40000".into())];
    doc.children.push(m);
    doc
}

fn wrap_element(w: &WrapObject) -> Element {
    let mut e = with(
        named(&w.type_name, &w.name),
        vec![
            leaf("active", w.active.to_string()),
            leaf("xyz_body_rotation", orientation_text(&w.x_body_wrap.rotation)),
            leaf("translation", v3(&w.x_body_wrap.translation.vector)),
            leaf("quadrant", w.quadrant.clone()),
        ],
    );
    for (k, v) in &w.dimensions {
        e.children.push(leaf(k, list(v)));
    }
    e
}

/// The canonical axes of the joint types Sinew maps onto transforms.
fn canonical(ty: &str) -> Option<Vec<(AxisKind, Vector3<f64>)>> {
    use AxisKind::{Rotation as R, Translation as T};
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    Some(match ty {
        "WeldJoint" => vec![],
        "PinJoint" => vec![(R, z)],
        "SliderJoint" => vec![(T, x)],
        "UniversalJoint" => vec![(R, x), (R, y)],
        "GimbalJoint" | "BallJoint" => vec![(R, x), (R, y), (R, z)],
        "FreeJoint" => vec![(R, x), (R, y), (R, z), (T, x), (T, y), (T, z)],
        "PlanarJoint" => vec![(R, z), (T, x), (T, y)],
        _ => return None,
    })
}

fn joint_element(model: &Model, j: &Joint, body_path: &dyn Fn(BodyIndex) -> String) -> Element {
    let pname = format!("{}_offset", model.bodies()[j.parent].name);
    let mut cname = format!("{}_offset", model.bodies()[j.child].name);
    if cname == pname {
        cname.push_str("_child");
    }
    let frame = |name: &str, b: BodyIndex, x: &Isometry3<f64>| {
        with(
            named("PhysicalOffsetFrame", name),
            vec![leaf("socket_parent", body_path(b)), leaf("translation", v3(&x.translation.vector)), leaf("orientation", orientation_text(&x.rotation))],
        )
    };
    let coords: Vec<Element> = j
        .coordinates
        .iter()
        .map(|&k| {
            let c = &model.coordinates()[k];
            with(
                named("Coordinate", &c.name),
                vec![
                    leaf("default_value", fmt_number(c.default_value)),
                    leaf("range", list(&c.range)),
                    leaf("clamped", c.clamped.to_string()),
                    leaf("locked", c.locked.to_string()),
                ],
            )
        })
        .collect();
    // The declared type when the axes are that type's, with slope-1 linear
    // functions of the joint's coordinates in order.
    let declared = match &j.kind {
        JointKind::Transform(t) => t.clone(),
        JointKind::Scapulothoracic(_) => "ScapulothoracicJoint".into(),
    };
    let native = match (&j.kind, canonical(&declared)) {
        (JointKind::Scapulothoracic(_), _) => true,
        (_, Some(axes)) => {
            axes.len() == j.axes.len()
                && j.coordinates.len() == axes.len()
                && j.axes.iter().zip(&axes).enumerate().all(|(i, (a, (k, v)))| {
                    a.kind == *k
                        && a.axis.into_inner() == *v
                        && a.coordinate == Some(j.coordinates[i])
                        && matches!(a.function, Function::Linear { slope, intercept } if slope == 1.0 && intercept == 0.0)
                })
        }
        _ => false,
    };
    let ty = if native { declared.as_str() } else { "CustomJoint" };
    let mut e = with(
        named(ty, &j.name),
        vec![leaf("socket_parent_frame", pname.clone()), leaf("socket_child_frame", cname.clone()), with(node("coordinates"), coords)],
    );
    if let JointKind::Scapulothoracic(p) = &j.kind {
        e.children.push(leaf("thoracic_ellipsoid_radii_x_y_z", v3(&p.thoracic_ellipsoid_radii_m)));
        e.children.push(leaf("scapula_winging_axis_origin", list(&p.scapula_winging_axis_origin_m)));
        e.children.push(leaf("scapula_winging_axis_direction", fmt_number(p.scapula_winging_axis_direction_rad)));
    }
    e.children.push(with(node("frames"), vec![frame(&pname, j.parent, &j.x_parent_f), frame(&cname, j.child, &j.x_child_m)]));
    if ty == "CustomJoint" {
        e.children.push(spatial_transform(model, j));
    }
    e
}

/// Rotations in order, then translations, each padded to three with
/// constant-zero axes perpendicular to the ones given (OpenSim requires
/// independent axes).
fn spatial_transform(model: &Model, j: &Joint) -> Element {
    let mut out = Vec::new();
    for (kind, prefix) in [(AxisKind::Rotation, "rotation"), (AxisKind::Translation, "translation")] {
        let given: Vec<&TransformAxis> = j.axes.iter().filter(|a| a.kind == kind).collect();
        let mut axes: Vec<nalgebra::Unit<Vector3<f64>>> = given.iter().map(|a| a.axis).collect();
        while axes.len() < 3 {
            let plain: Vec<Vector3<f64>> = axes.iter().map(|a| a.into_inner()).collect();
            axes.push(nalgebra::Unit::new_normalize(pad_axis(&plain)));
        }
        for (i, ax) in axes.iter().enumerate() {
            let (coord, func) = match given.get(i) {
                Some(a) => (a.coordinate.map(|c| model.coordinates()[c].name.clone()).unwrap_or_default(), a.function.clone()),
                None => (String::new(), Function::Constant(0.0)),
            };
            out.push(with(
                named("TransformAxis", &format!("{prefix}{}", i + 1)),
                vec![leaf("coordinates", coord), leaf("axis", axis_text(ax)), function_element(&func, "function")],
            ));
        }
    }
    with(node("SpatialTransform"), out)
}

/// A unit axis independent of `given` (up to two).
fn pad_axis(given: &[Vector3<f64>]) -> Vector3<f64> {
    match given {
        [] => Vector3::x(),
        [a] => {
            let c = [Vector3::x(), Vector3::y(), Vector3::z()].into_iter().min_by(|p, q| a.dot(p).abs().total_cmp(&a.dot(q).abs())).unwrap_or(Vector3::y());
            a.cross(&c).normalize()
        }
        [a, b, ..] => a.cross(b).normalize(),
    }
}

fn force_element(model: &Model, f: &ForceElement, body_path: &dyn Fn(BodyIndex) -> String) -> Element {
    let mut e = named(&f.type_name, &f.name);
    // 4.x reads `appliesForce` (OpenSim converts 3.0's `isDisabled` only in
    // older documents): written when the model read one, or when false.
    if f.texts.contains_key("appliesForce") || !f.applies_force {
        e.children.push(leaf("appliesForce", f.applies_force.to_string()));
    }
    let skip = |k: &str| matches!(k, "appliesForce" | "isDisabled");
    for (k, v) in &f.scalars {
        if !skip(k) {
            e.children.push(leaf(k, fmt_number(*v)));
        }
    }
    // A two-frame force (bushing) carries its frames as offset frames of
    // its own (named as its sockets named them, else `<force>_frame1/2`).
    let own_frame = |k: &str| f.frames.len() == 2 && matches!(k, "socket_frame1" | "socket_frame2" | "body_1" | "body_2");
    for (k, v) in &f.texts {
        if !skip(k) && !own_frame(k) {
            e.children.push(leaf(k, v.clone()));
        }
    }
    if f.frames.len() == 2 {
        let mut frames = Vec::new();
        for (i, (body, x)) in f.frames.iter().enumerate() {
            let socket = format!("socket_frame{}", i + 1);
            let name = match f.texts.get(&socket) {
                Some(t) if !t.is_empty() => last_segment(t).to_string(),
                _ => format!("{}_frame{}", f.name, i + 1),
            };
            e.children.push(leaf(&socket, name.clone()));
            frames.push(with(
                named("PhysicalOffsetFrame", &name),
                vec![
                    leaf("socket_parent", body_path(*body)),
                    leaf("translation", v3(&x.translation.vector)),
                    leaf("orientation", orientation_text(&x.rotation)),
                ],
            ));
        }
        e.children.push(with(node("frames"), frames));
    }
    for (k, v) in &f.vectors {
        e.children.push(leaf(k, list(v)));
    }
    // Function-valued properties, as 4.x writes them: `<SimmSpline name="force_length_curve">`.
    for (k, func) in &f.functions {
        e.children.push(function_element(func, k));
    }
    for (tag, inner) in &f.nested_scalars {
        e.children.push(with(named(tag, tag), inner.iter().map(|(k, v)| leaf(k, fmt_number(*v))).collect()));
    }
    if !f.path.is_empty() {
        let points: Vec<Element> = f
            .path
            .iter()
            .map(|p| {
                let mut pe = match &p.kind {
                    PathPointKind::Fixed => named("PathPoint", &p.name),
                    PathPointKind::Conditional { .. } => named("ConditionalPathPoint", &p.name),
                    PathPointKind::Moving { .. } => named("MovingPathPoint", &p.name),
                };
                pe.children.push(leaf("socket_parent_frame", body_path(p.body)));
                pe.children.push(leaf("location", v3(&p.location_m)));
                match &p.kind {
                    PathPointKind::Fixed => {}
                    PathPointKind::Conditional { coordinate, range } => {
                        pe.children.push(leaf("range", list(range)));
                        pe.children.push(leaf("socket_coordinate", coord_path(model, *coordinate)));
                    }
                    PathPointKind::Moving { components } => {
                        for (ax, c) in ["x", "y", "z"].iter().zip(components) {
                            if let Some((k, func)) = c {
                                pe.children.push(with(node(&format!("{ax}_location")), vec![function_element(func, &format!("{ax}_location"))]));
                                pe.children.push(leaf(&format!("socket_{ax}_coordinate"), coord_path(model, *k)));
                            }
                        }
                    }
                }
                pe
            })
            .collect();
        let wraps: Vec<Element> = f
            .wraps
            .iter()
            .enumerate()
            .map(|(i, w)| {
                let mut we = with(named("PathWrap", &format!("pathwrap{}", i + 1)), vec![leaf("wrap_object", w.wrap_object.clone())]);
                if !w.method.is_empty() {
                    we.children.push(leaf("method", w.method.clone()));
                }
                we.children.push(leaf("range", format!("{} {}", w.range[0], w.range[1])));
                we
            })
            .collect();
        e.children.push(with(named("GeometryPath", "path"), vec![set_of("PathPointSet", "pathpointset", points), set_of("PathWrapSet", "pathwrapset", wraps)]));
    }
    e
}

fn coord_path(model: &Model, k: CoordIndex) -> String {
    let c = &model.coordinates()[k];
    format!("/jointset/{}/{}", model.joints()[c.joint].name, c.name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::osim::body_fixed_xyz;

    #[test]
    fn euler_round_trips_through_the_loader_convention() {
        let a = Vector3::new(0.3, -0.7, 1.9);
        let r = body_fixed_xyz(&a);
        let b = euler_xyz(&r);
        assert!((a - b).norm() < 1e-14, "{a} vs {b}");
    }

    #[test]
    fn function_elements_read_back() {
        let p = Path::new("f.xml");
        let fs = vec![
            Function::Constant(0.25),
            Function::Linear { slope: -2.0, intercept: 1e-3 },
            Function::Polynomial(vec![1.0, 2.0, 3.0]),
            Function::Cubic(CubicSpline::simm(vec![0.0, 1.0, 2.0, 3.5], vec![0.0, 1.0, 0.5, 0.1]).unwrap()),
            Function::Cubic(CubicSpline::natural(vec![0.0, 1.0, 2.0, 3.5], vec![0.0, 1.0, 0.5, 0.1]).unwrap()),
            Function::Multiplier { scale: 1.14724, inner: Box::new(Function::Constant(-0.3)) },
        ];
        for f in fs {
            let mut s = String::new();
            write_element(&mut s, &function_element(&f, "function"), 0);
            let el = parse_document(&s, p).unwrap();
            assert_eq!(parse_function(&el, p).unwrap(), f, "{s}");
        }
    }

    #[test]
    fn wrapping_keeps_the_original_function_text() {
        let p = Path::new("f.xml");
        let text = "<SimmSpline name=\"function\"><x> -2.0944 0 2.0944</x><y> -0.0032 0.00179 0.00411</y></SimmSpline>";
        let el = parse_document(text, p).unwrap();
        let old = parse_function(&el, p).unwrap();
        let new = Function::Multiplier { scale: 1.5, inner: Box::new(old.clone()) };
        let e = updated_function(&el, &old, &new);
        assert_eq!(e.name, "MultiplierFunction");
        assert_eq!(e.children[0].children[0].child_text("x"), Some("-2.0944 0 2.0944"));
        let mut s = String::new();
        write_element(&mut s, &e, 0);
        assert_eq!(parse_function(&parse_document(&s, p).unwrap(), p).unwrap(), new);
        // A multiplier of a multiplier only updates its scale.
        let newer = Function::Multiplier { scale: 3.0, inner: Box::new(old) };
        let e2 = updated_function(&e, &new, &newer);
        assert_eq!(e2.child_text("scale"), Some("3"));
    }
}
