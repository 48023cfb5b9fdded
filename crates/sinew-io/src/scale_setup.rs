//! OpenSim ScaleTool setups (`ScaleTool`), measurement sets
//! (`MeasurementSet`), scale sets (`ScaleSet`) and marker sets
//! (`MarkerSet`), read into plain specs; and the scale-set and marker-set
//! files the tool writes.
//!
//! # Format
//!
//! ```xml
//! <OpenSimDocument Version="20302">
//!   <ScaleTool name="subject01">
//!     <mass> 72.6 </mass>                       <!-- kg; -1 (default): keep the mass -->
//!     <GenericModelMaker>
//!       <model_file> gait2392.osim </model_file>
//!       <marker_set_file> gait2392_Scale_MarkerSet.xml </marker_set_file>
//!     </GenericModelMaker>
//!     <ModelScaler>
//!       <apply> true </apply>
//!       <scaling_order> measurements manualScale </scaling_order>
//!       <MeasurementSet><objects>
//!         <Measurement name="pelvis">
//!           <apply> true </apply>
//!           <MarkerPairSet><objects>
//!             <MarkerPair><markers> R.ASIS L.ASIS </markers></MarkerPair>
//!           </objects></MarkerPairSet>
//!           <BodyScaleSet><objects>
//!             <BodyScale name="pelvis"><axes> X Y Z </axes></BodyScale>
//!           </objects></BodyScaleSet>
//!         </Measurement>
//!       </objects></MeasurementSet>
//!       <ScaleSet><objects>
//!         <Scale><scales> 1.14724 1.14724 1.14724 </scales><segment> femur_r </segment><apply> true </apply></Scale>
//!       </objects></ScaleSet>
//!       <marker_file> subject01_static.trc </marker_file>
//!       <time_range> 1 2 </time_range>
//!       <preserve_mass_distribution> true </preserve_mass_distribution>
//!       <output_model_file> subject01_scaledOnly.osim </output_model_file>
//!       <output_scale_file> subject01_scaleSet_applied.xml </output_scale_file>
//!     </ModelScaler>
//!     <MarkerPlacer>
//!       <apply> true </apply>
//!       <IKTaskSet><objects> … IKMarkerTask / IKCoordinateTask … </objects></IKTaskSet>
//!       <marker_file> subject01_static.trc </marker_file>
//!       <coordinate_file> Unassigned </coordinate_file>
//!       <time_range> 1 2 </time_range>
//!       <output_motion_file> subject01_static_output.mot </output_motion_file>
//!       <output_model_file> subject01_simbody.osim </output_model_file>
//!       <output_marker_file> Unassigned </output_marker_file>
//!       <max_marker_movement> -1 </max_marker_movement>
//!     </MarkerPlacer>
//!   </ScaleTool>
//! </OpenSimDocument>
//! ```
//!
//! * Defaults are OpenSim 4.6's: `mass` −1, `apply` true, `scaling_order`
//!   empty (no step), `time_range` −1 −1 (which selects no frames of a
//!   trial starting at 0: give one), `preserve_mass_distribution` false,
//!   `max_marker_movement` −1 (no limit); Measurement and Scale `apply` true.
//! * A missing `ModelScaler` or `MarkerPlacer` element means the step does
//!   not run, as in OpenSim (`isDefaultModelScaler`).
//! * `MeasurementSet`, `ScaleSet` and `IKTaskSet` may be given as
//!   `<MeasurementSet file="…"/>` (a file holding that set).
//! * Relative file names resolve against the setup file's folder, as OpenSim
//!   does (`getParentDirectory(setup)`); absolute ones are used as given
//!   (OpenSim 4.6 concatenates the folder and an absolute marker file name
//!   into a path that does not exist). Output files also go to the setup's
//!   folder (OpenSim 4.6's MarkerPlacer writes into the folder twice over
//!   when the setup is given with a folder).
//! * `BodyScale/axes` takes `X`, `Y`, `Z` in any case; anything else is an
//!   error (OpenSim ignores it).
//! * Marker-set markers name their body by `<body>` (2.x/3.x) or
//!   `<socket_parent_frame>` (4.x, the path's last segment).
//!
//! Every spec carries an `origin`: the file and the XML element (with its
//! line) it came from, for messages.
//!
//! Reference: opensim-core 4.6 `OpenSim/Tools/ScaleTool.cpp`,
//! `GenericModelMaker.cpp`, `ModelScaler.cpp`, `MarkerPlacer.cpp`,
//! `Measurement.cpp`, `MarkerPair.cpp`, `BodyScale.cpp`,
//! `OpenSim/Common/Scale.cpp`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::IoError;
use crate::ik_setup::{IkTaskSet, parse_task_set_element, read_task_set};
use crate::text::read_text;
use crate::xml::{Element, parse_document, parse_number};

/// A `MarkerPair`.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerPairSpec {
    pub markers: [String; 2],
    pub origin: String,
}

/// A `BodyScale`.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyScaleSpec {
    pub body: String,
    /// X, Y, Z.
    pub axes: [bool; 3],
    pub origin: String,
}

/// A `Measurement`.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurementSpec {
    pub name: String,
    pub apply: bool,
    pub marker_pairs: Vec<MarkerPairSpec>,
    pub body_scales: Vec<BodyScaleSpec>,
    pub origin: String,
}

/// A `Scale` of a `ScaleSet`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleSpec {
    pub segment: String,
    pub scales: Vector3<f64>,
    pub apply: bool,
    pub origin: String,
}

/// One entry of `scaling_order`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalingStepSpec {
    Measurements,
    ManualScale,
}

/// A `Marker` of a marker set, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSetEntry {
    pub name: String,
    pub body: String,
    pub location_m: Vector3<f64>,
    pub fixed: bool,
    pub origin: String,
}

/// `GenericModelMaker`.
#[derive(Debug, Clone, PartialEq)]
pub struct GenericModelMakerSpec {
    pub model_file: Option<PathBuf>,
    pub marker_set_file: Option<PathBuf>,
    pub origin: String,
}

/// `ModelScaler`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelScalerSpec {
    pub apply: bool,
    pub scaling_order: Vec<ScalingStepSpec>,
    pub measurements: Vec<MeasurementSpec>,
    pub scales: Vec<ScaleSpec>,
    pub marker_file: Option<PathBuf>,
    pub time_range_s: [f64; 2],
    /// Where the time range is (the element, or the ModelScaler for the default).
    pub time_range_origin: String,
    pub preserve_mass_distribution: bool,
    pub output_model_file: Option<PathBuf>,
    pub output_scale_file: Option<PathBuf>,
    pub origin: String,
}

/// `MarkerPlacer`.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerPlacerSpec {
    pub apply: bool,
    pub tasks: IkTaskSet,
    pub marker_file: Option<PathBuf>,
    pub coordinate_file: Option<PathBuf>,
    pub time_range_s: [f64; 2],
    pub time_range_origin: String,
    pub output_motion_file: Option<PathBuf>,
    pub output_model_file: Option<PathBuf>,
    pub output_marker_file: Option<PathBuf>,
    /// In the marker file's units (OpenSim compares it before converting);
    /// negative: no limit.
    pub max_marker_movement: f64,
    pub origin: String,
}

/// A `ScaleTool` setup, paths resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleSetup {
    pub path: PathBuf,
    /// The tool's `name`: the scaled model's name.
    pub name: String,
    /// Subject mass, kg; `None` when not positive (OpenSim's −1: keep).
    pub mass_kg: Option<f64>,
    /// Informational only, as in OpenSim.
    pub height_mm: f64,
    pub age: f64,
    pub generic_model_maker: Option<GenericModelMakerSpec>,
    pub model_scaler: Option<ModelScalerSpec>,
    pub marker_placer: Option<MarkerPlacerSpec>,
}

/// Read a ScaleTool setup file.
pub fn read(path: &Path) -> Result<ScaleSetup, IoError> {
    parse(&read_text(path)?, path)
}

/// Interpret ScaleTool setup text; `path` names the file in messages and
/// anchors relative file names.
pub fn parse(text: &str, path: &Path) -> Result<ScaleSetup, IoError> {
    let root = parse_document(text, path)?;
    let tool = find(&root, "ScaleTool").ok_or_else(|| IoError::Xml {
        path: path.to_path_buf(),
        element: root.label(),
        msg: format!("expected a <ScaleTool> (at the root or inside <OpenSimDocument>), found <{}>", root.name),
    })?;
    let dir = base_dir(path);
    let p = P { path, el: tool, chain: tool.label() };
    let mass = p.number("mass", -1.0)?;
    let generic_model_maker = match tool.child("GenericModelMaker") {
        None => None,
        Some(g) => {
            let q = p.sub(g);
            Some(GenericModelMakerSpec { model_file: q.file("model_file", &dir), marker_set_file: q.file("marker_set_file", &dir), origin: q.origin() })
        }
    };
    let model_scaler = match tool.child("ModelScaler") {
        None => None,
        Some(s) => Some(model_scaler(&p.sub(s), &dir)?),
    };
    let marker_placer = match tool.child("MarkerPlacer") {
        None => None,
        Some(m) => Some(marker_placer(&p.sub(m), &dir)?),
    };
    Ok(ScaleSetup {
        path: path.to_path_buf(),
        name: tool.attr("name").unwrap_or("").to_string(),
        mass_kg: if mass > 0.0 && mass.is_finite() { Some(mass) } else { None },
        height_mm: p.number("height", -1.0)?,
        age: p.number("age", -1.0)?,
        generic_model_maker,
        model_scaler,
        marker_placer,
    })
}

fn model_scaler(p: &P, dir: &Path) -> Result<ModelScalerSpec, IoError> {
    let s = p.el;
    let scaling_order = match s.child("scaling_order") {
        None => Vec::new(),
        Some(el) => el
            .text
            .split_whitespace()
            .map(|t| match t {
                "measurements" => Ok(ScalingStepSpec::Measurements),
                "manualScale" => Ok(ScalingStepSpec::ManualScale),
                other => Err(p.err(el, format!("unknown scaling step '{other}': expected 'measurements' or 'manualScale'"))),
            })
            .collect::<Result<_, _>>()?,
    };
    let measurements = match s.child("MeasurementSet") {
        None => Vec::new(),
        Some(ms) => match set_file(ms, dir) {
            Some(f) => read_measurement_set(&f)?,
            None => measurement_set(&p.sub(ms))?,
        },
    };
    let scales = match s.child("ScaleSet") {
        None => Vec::new(),
        Some(ss) => match set_file(ss, dir) {
            Some(f) => read_scale_set(&f)?,
            None => scale_set(&p.sub(ss))?,
        },
    };
    let (time_range_s, time_range_origin) = p.time_range()?;
    Ok(ModelScalerSpec {
        apply: p.boolean("apply", true)?,
        scaling_order,
        measurements,
        scales,
        marker_file: p.file("marker_file", dir),
        time_range_s,
        time_range_origin,
        preserve_mass_distribution: p.boolean("preserve_mass_distribution", false)?,
        output_model_file: p.file("output_model_file", dir),
        output_scale_file: p.file("output_scale_file", dir),
        origin: p.origin(),
    })
}

fn marker_placer(p: &P, dir: &Path) -> Result<MarkerPlacerSpec, IoError> {
    let m = p.el;
    let tasks = match m.child("IKTaskSet") {
        None => IkTaskSet::default(),
        Some(ts) => match set_file(ts, dir) {
            Some(f) => read_task_set(&f)?,
            None => parse_task_set_element(ts, p.path)?,
        },
    };
    let (time_range_s, time_range_origin) = p.time_range()?;
    Ok(MarkerPlacerSpec {
        apply: p.boolean("apply", true)?,
        tasks,
        marker_file: p.file("marker_file", dir),
        coordinate_file: p.file("coordinate_file", dir),
        time_range_s,
        time_range_origin,
        output_motion_file: p.file("output_motion_file", dir),
        output_model_file: p.file("output_model_file", dir),
        output_marker_file: p.file("output_marker_file", dir),
        max_marker_movement: p.number("max_marker_movement", -1.0)?,
        origin: p.origin(),
    })
}

/// Read a measurement set file: a `MeasurementSet` at the root or inside
/// `OpenSimDocument`, or the ModelScaler's set of a `ScaleTool` setup.
pub fn read_measurement_set(path: &Path) -> Result<Vec<MeasurementSpec>, IoError> {
    let text = read_text(path)?;
    parse_measurement_set(&text, path)
}

/// [`read_measurement_set`] on text.
pub fn parse_measurement_set(text: &str, path: &Path) -> Result<Vec<MeasurementSpec>, IoError> {
    let root = parse_document(text, path)?;
    if let Some(ms) = find(&root, "MeasurementSet") {
        return measurement_set(&P { path, el: ms, chain: ms.label() });
    }
    if find(&root, "ScaleTool").is_some() {
        let s = parse(text, path)?;
        return Ok(s.model_scaler.map(|m| m.measurements).unwrap_or_default());
    }
    Err(IoError::Xml {
        path: path.to_path_buf(),
        element: root.label(),
        msg: format!("expected a <MeasurementSet> (or a <ScaleTool> holding one), found <{}>", root.name),
    })
}

/// Read a scale set file (`ScaleSet` at the root or inside `OpenSimDocument`).
pub fn read_scale_set(path: &Path) -> Result<Vec<ScaleSpec>, IoError> {
    let text = read_text(path)?;
    let root = parse_document(&text, path)?;
    let ss = find(&root, "ScaleSet").ok_or_else(|| IoError::Xml {
        path: path.to_path_buf(),
        element: root.label(),
        msg: format!("expected a <ScaleSet>, found <{}>", root.name),
    })?;
    scale_set(&P { path, el: ss, chain: ss.label() })
}

fn measurement_set(p: &P) -> Result<Vec<MeasurementSpec>, IoError> {
    let mut out = Vec::new();
    for me in p.el.objects() {
        let q = p.sub(me);
        if me.name != "Measurement" {
            return Err(p.err(me, format!("unknown element <{}> in a MeasurementSet: expected <Measurement>", me.name)));
        }
        let name = me.name_attr().trim().to_string();
        let mut marker_pairs = Vec::new();
        if let Some(ps) = me.child("MarkerPairSet") {
            let qs = q.sub(ps);
            for pe in ps.objects() {
                let qp = qs.sub(pe);
                if pe.name != "MarkerPair" {
                    return Err(qs.err(pe, format!("unknown element <{}> in a MarkerPairSet: expected <MarkerPair>", pe.name)));
                }
                let el = pe.child("markers").ok_or_else(|| qs.err(pe, "MarkerPair without <markers>".into()))?;
                let names: Vec<&str> = el.text.split_whitespace().collect();
                if names.len() != 2 {
                    return Err(qp.err(el, format!("expected 2 marker names, found {}", names.len())));
                }
                marker_pairs.push(MarkerPairSpec { markers: [names[0].to_string(), names[1].to_string()], origin: qp.origin() });
            }
        }
        let mut body_scales = Vec::new();
        if let Some(bs) = me.child("BodyScaleSet") {
            let qs = q.sub(bs);
            for be in bs.objects() {
                let qb = qs.sub(be);
                if be.name != "BodyScale" {
                    return Err(qs.err(be, format!("unknown element <{}> in a BodyScaleSet: expected <BodyScale>", be.name)));
                }
                let body = be.name_attr().trim().to_string();
                if body.is_empty() {
                    return Err(qs.err(be, "BodyScale without a name (the body it scales)".into()));
                }
                let mut axes = [false; 3];
                if let Some(ae) = be.child("axes") {
                    for a in ae.text.split_whitespace() {
                        match a {
                            "x" | "X" => axes[0] = true,
                            "y" | "Y" => axes[1] = true,
                            "z" | "Z" => axes[2] = true,
                            other => return Err(qb.err(ae, format!("unknown axis '{other}': expected X, Y or Z"))),
                        }
                    }
                }
                body_scales.push(BodyScaleSpec { body, axes, origin: qb.origin() });
            }
        }
        out.push(MeasurementSpec { name, apply: q.boolean("apply", true)?, marker_pairs, body_scales, origin: q.origin() });
    }
    Ok(out)
}

fn scale_set(p: &P) -> Result<Vec<ScaleSpec>, IoError> {
    let mut out = Vec::new();
    for se in p.el.objects() {
        let q = p.sub(se);
        if se.name != "Scale" {
            return Err(p.err(se, format!("unknown element <{}> in a ScaleSet: expected <Scale>", se.name)));
        }
        let segment = se.child_text("segment").unwrap_or("").to_string();
        if segment.is_empty() {
            return Err(p.err(se, "Scale without a <segment> (the body it scales)".into()));
        }
        let el = se.child("scales").ok_or_else(|| p.err(se, "Scale without <scales>".into()))?;
        let v = q.numbers(el)?;
        if v.len() != 3 {
            return Err(q.err(el, format!("expected 3 scale factors (X Y Z), found {}", v.len())));
        }
        out.push(ScaleSpec { segment, scales: Vector3::new(v[0], v[1], v[2]), apply: q.boolean("apply", true)?, origin: q.origin() });
    }
    Ok(out)
}

/// Read a marker set file (`MarkerSet` at the root or inside
/// `OpenSimDocument`), in metres (model units).
pub fn read_marker_set(path: &Path) -> Result<Vec<MarkerSetEntry>, IoError> {
    parse_marker_set(&read_text(path)?, path)
}

/// [`read_marker_set`] on text.
pub fn parse_marker_set(text: &str, path: &Path) -> Result<Vec<MarkerSetEntry>, IoError> {
    let root = parse_document(text, path)?;
    let set = find(&root, "MarkerSet").ok_or_else(|| IoError::Xml {
        path: path.to_path_buf(),
        element: root.label(),
        msg: format!("expected a <MarkerSet>, found <{}>", root.name),
    })?;
    let p = P { path, el: set, chain: set.label() };
    let mut out: Vec<MarkerSetEntry> = Vec::new();
    for me in set.objects() {
        let q = p.sub(me);
        if me.name != "Marker" {
            return Err(p.err(me, format!("unsupported marker type <{}>: expected <Marker>", me.name)));
        }
        let name = me.name_attr().trim().to_string();
        if name.is_empty() {
            return Err(p.err(me, "Marker without a name".into()));
        }
        if out.iter().any(|m| m.name == name) {
            return Err(p.err(me, format!("marker '{name}' is defined twice")));
        }
        let frame = me
            .child_text("socket_parent_frame")
            .or_else(|| me.child_text("body"))
            .filter(|t| !t.is_empty())
            .ok_or_else(|| p.err(me, "marker without <socket_parent_frame> or <body>".into()))?;
        let body = frame.trim_end_matches('/').rsplit('/').next().unwrap_or(frame).to_string();
        let location_m = match me.child("location") {
            None => Vector3::zeros(),
            Some(el) => {
                let v = q.numbers(el)?;
                if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
                    return Err(q.err(el, format!("expected 3 finite numbers (m), found '{}'", el.text.trim())));
                }
                Vector3::new(v[0], v[1], v[2])
            }
        };
        out.push(MarkerSetEntry { name, body, location_m, fixed: q.boolean("fixed", false)?, origin: q.origin() });
    }
    Ok(out)
}

/// Shortest text that reads back as the same `f64` (`Inf`, `-Inf`, `NaN`
/// as OpenSim writes them).
pub fn fmt_number(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "Inf".into() } else { "-Inf".into() }
    } else {
        let s = format!("{v:?}");
        s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
    }
}

/// The text of a scale-set file (OpenSim's `output_scale_file`): one
/// `Scale` per `(segment, factors)`, full precision (OpenSim prints 6
/// significant digits and also lists every offset frame at 1 1 1, which no
/// component uses).
pub fn scale_set_text(scales: &[(String, Vector3<f64>)]) -> String {
    let mut s =
        String::from("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">\n\t<ScaleSet name=\"ScaleSet\">\n\t\t<objects>\n");
    for (seg, f) in scales {
        let _ = writeln!(
            s,
            "\t\t\t<Scale>\n\t\t\t\t<scales> {} {} {}</scales>\n\t\t\t\t<segment>{}</segment>\n\t\t\t\t<apply>true</apply>\n\t\t\t</Scale>",
            fmt_number(f.x),
            fmt_number(f.y),
            fmt_number(f.z),
            escape(seg)
        );
    }
    s.push_str("\t\t</objects>\n\t\t<groups />\n\t</ScaleSet>\n</OpenSimDocument>\n");
    s
}

/// The text of a marker-set file (OpenSim's `output_marker_file`,
/// `Model::writeMarkerFile`): `(name, body, location m, fixed)` in 4.x form.
pub fn marker_set_text(name: &str, markers: &[(String, String, Vector3<f64>, bool)]) -> String {
    let mut s =
        format!("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">\n\t<MarkerSet name=\"{}\">\n\t\t<objects>\n", escape(name));
    for (n, body, loc, fixed) in markers {
        let _ = writeln!(
            s,
            "\t\t\t<Marker name=\"{}\">\n\t\t\t\t<socket_parent_frame>/bodyset/{}</socket_parent_frame>\n\t\t\t\t<location>{} {} {}</location>\n\t\t\t\t<fixed>{}</fixed>\n\t\t\t</Marker>",
            escape(n),
            escape(body),
            fmt_number(loc.x),
            fmt_number(loc.y),
            fmt_number(loc.z),
            fixed
        );
    }
    s.push_str("\t\t</objects>\n\t\t<groups />\n\t</MarkerSet>\n</OpenSimDocument>\n");
    s
}

/// XML text escaping for element text and attribute values.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Property reader of one element, with the label chain for messages.
struct P<'a> {
    path: &'a Path,
    el: &'a Element<'a>,
    chain: String,
}

impl<'a> P<'a> {
    fn sub(&self, el: &'a Element) -> P<'a> {
        P { path: self.path, el, chain: format!("{}/{}", self.chain, el.label()) }
    }

    /// `file: <parent>/<element>`, the origin of specs made from this
    /// element (the last two labels of the chain, each with its line).
    fn origin(&self) -> String {
        let parts: Vec<&str> = self.chain.split(")/").collect();
        let tail = if parts.len() > 2 { parts[parts.len() - 2..].join(")/") } else { self.chain.clone() };
        format!("{}: <{}>", self.path.display(), tail)
    }

    fn err(&self, child: &Element, msg: String) -> IoError {
        if std::ptr::eq(child, self.el) {
            IoError::Xml { path: self.path.to_path_buf(), element: self.chain.clone(), msg }
        } else {
            IoError::Xml { path: self.path.to_path_buf(), element: format!("{}/{}", self.chain, child.label()), msg }
        }
    }

    fn file(&self, key: &str, dir: &Path) -> Option<PathBuf> {
        let t = self.el.child_text(key)?;
        if t.is_empty() || t == "Unassigned" {
            return None;
        }
        let p = Path::new(t);
        Some(if p.is_absolute() { p.to_path_buf() } else { dir.join(p) })
    }

    fn numbers(&self, el: &Element) -> Result<Vec<f64>, IoError> {
        el.text.split_whitespace().map(|t| parse_number(t).ok_or_else(|| self.err(el, format!("expected numbers, found '{t}'")))).collect()
    }

    fn number(&self, key: &str, default: f64) -> Result<f64, IoError> {
        match self.el.child(key) {
            None => Ok(default),
            Some(el) => {
                let t = el.text.trim();
                if t.is_empty() {
                    return Ok(default);
                }
                parse_number(t).ok_or_else(|| self.err(el, format!("expected a number, found '{t}'")))
            }
        }
    }

    fn boolean(&self, key: &str, default: bool) -> Result<bool, IoError> {
        match self.el.child(key) {
            None => Ok(default),
            Some(el) => match el.text.trim().to_ascii_lowercase().as_str() {
                "" => Ok(default),
                "true" | "1" => Ok(true),
                "false" | "0" => Ok(false),
                t => Err(self.err(el, format!("expected true or false, found '{t}'"))),
            },
        }
    }

    fn time_range(&self) -> Result<([f64; 2], String), IoError> {
        match self.el.child("time_range") {
            None => Ok(([-1.0, -1.0], self.origin())),
            Some(el) => {
                let v = self.numbers(el)?;
                if v.len() != 2 {
                    return Err(self.err(el, format!("expected 2 numbers (start and end time, s), found {}", v.len())));
                }
                Ok(([v[0], v[1]], self.sub(el).origin()))
            }
        }
    }
}

/// `file="…"` of a set property, resolved.
fn set_file(el: &Element, dir: &Path) -> Option<PathBuf> {
    let f = el.attr("file").map(str::trim).filter(|f| !f.is_empty() && *f != "Unassigned")?;
    let p = Path::new(f);
    Some(if p.is_absolute() { p.to_path_buf() } else { dir.join(p) })
}

fn find<'a, 'd>(root: &'a Element<'d>, name: &str) -> Option<&'a Element<'d>> {
    if root.name == name {
        return Some(root);
    }
    if root.name == "OpenSimDocument" {
        return root.child(name);
    }
    None
}

fn base_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SETUP: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="20302">
  <ScaleTool name="subject01">
    <mass> 72.6 </mass>
    <GenericModelMaker name="">
      <model_file> ../gait.osim </model_file>
      <marker_set_file> Unassigned </marker_set_file>
    </GenericModelMaker>
    <ModelScaler name="">
      <scaling_order> measurements manualScale </scaling_order>
      <MeasurementSet name="m">
        <objects>
          <Measurement name="thigh">
            <MarkerPairSet><objects>
              <MarkerPair><markers> R.ASIS R.Knee.Lat </markers></MarkerPair>
            </objects></MarkerPairSet>
            <BodyScaleSet><objects>
              <BodyScale name="femur_r"><axes> X y </axes></BodyScale>
            </objects></BodyScaleSet>
          </Measurement>
        </objects>
      </MeasurementSet>
      <ScaleSet><objects>
        <Scale><scales> 1.1 1.2 1.3 </scales><segment> tibia_r </segment><apply>false</apply></Scale>
      </objects></ScaleSet>
      <marker_file> static.trc </marker_file>
      <time_range> 1 2 </time_range>
      <preserve_mass_distribution> true </preserve_mass_distribution>
      <output_scale_file> out/scales.xml </output_scale_file>
    </ModelScaler>
  </ScaleTool>
</OpenSimDocument>
"#;

    #[test]
    fn parses_setup_with_defaults() {
        let s = parse(SETUP, Path::new("/d/setup.xml")).unwrap();
        assert_eq!(s.name, "subject01");
        assert_eq!(s.mass_kg, Some(72.6));
        let g = s.generic_model_maker.unwrap();
        assert_eq!(g.model_file.as_deref(), Some(Path::new("/d/../gait.osim")));
        assert_eq!(g.marker_set_file, None);
        let m = s.model_scaler.unwrap();
        assert!(m.apply);
        assert_eq!(m.scaling_order, vec![ScalingStepSpec::Measurements, ScalingStepSpec::ManualScale]);
        assert_eq!(m.measurements[0].marker_pairs[0].markers, ["R.ASIS".to_string(), "R.Knee.Lat".to_string()]);
        assert_eq!(m.measurements[0].body_scales[0].axes, [true, true, false]);
        assert!(m.measurements[0].body_scales[0].origin.contains("BodyScale name=\"femur_r\" (line 18)"), "{}", m.measurements[0].body_scales[0].origin);
        assert_eq!(m.scales[0].scales, Vector3::new(1.1, 1.2, 1.3));
        assert!(!m.scales[0].apply);
        assert_eq!(m.time_range_s, [1.0, 2.0]);
        assert!(m.preserve_mass_distribution);
        assert_eq!(m.output_scale_file.as_deref(), Some(Path::new("/d/out/scales.xml")));
        assert_eq!(m.output_model_file, None);
        assert!(s.marker_placer.is_none());
    }

    #[test]
    fn bad_elements_are_named() {
        let bad = SETUP.replace("X y", "X w");
        let e = parse(&bad, Path::new("s.xml")).unwrap_err().to_string();
        assert!(e.contains("BodyScale name=\"femur_r\"") && e.contains("unknown axis 'w'"), "{e}");
        let bad = SETUP.replace("R.ASIS R.Knee.Lat", "R.ASIS");
        let e = parse(&bad, Path::new("s.xml")).unwrap_err().to_string();
        assert!(e.contains("MarkerPair") && e.contains("expected 2 marker names"), "{e}");
        let bad = SETUP.replace("measurements manualScale", "measurements manual");
        assert!(parse(&bad, Path::new("s.xml")).unwrap_err().to_string().contains("unknown scaling step 'manual'"));
        let bad = SETUP.replace("<time_range> 1 2 </time_range>", "<time_range> 1 </time_range>");
        assert!(parse(&bad, Path::new("s.xml")).unwrap_err().to_string().contains("expected 2 numbers"));
    }

    #[test]
    fn marker_sets_old_and_new() {
        let t = r#"<OpenSimDocument Version="20302"><MarkerSet><objects>
            <Marker name="A"><body> torso </body><location> 0.07 0.3 0 </location><fixed> true </fixed></Marker>
            <Marker name="B"><socket_parent_frame>/bodyset/pelvis</socket_parent_frame><location>1 2 3</location></Marker>
        </objects></MarkerSet></OpenSimDocument>"#;
        let m = parse_marker_set(t, Path::new("m.xml")).unwrap();
        assert_eq!((m[0].body.as_str(), m[0].fixed, m[0].location_m), ("torso", true, Vector3::new(0.07, 0.3, 0.0)));
        assert_eq!((m[1].body.as_str(), m[1].fixed), ("pelvis", false));
        let e = parse_marker_set(&t.replace("0.07 0.3 0", "0.07 0.3"), Path::new("m.xml")).unwrap_err().to_string();
        assert!(e.contains("Marker name=\"A\"") && e.contains("expected 3 finite numbers"), "{e}");
    }

    #[test]
    fn written_sets_read_back() {
        let t = scale_set_text(&[("pelvis".into(), Vector3::new(1.0245770378331935, 1.0, 0.1))]);
        let dir = std::env::temp_dir().join(format!("sinew_scale_set_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("s.xml");
        std::fs::write(&f, &t).unwrap();
        let s = read_scale_set(&f).unwrap();
        assert_eq!(s[0].scales, Vector3::new(1.0245770378331935, 1.0, 0.1));
        let t = marker_set_text("ms", &[("A".into(), "torso".into(), Vector3::new(0.1, -2e-5, 3.0), true)]);
        let m = parse_marker_set(&t, Path::new("m.xml")).unwrap();
        assert_eq!((m[0].body.as_str(), m[0].location_m, m[0].fixed), ("torso", Vector3::new(0.1, -2e-5, 3.0), true));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(fmt_number(1.0), "1");
        assert_eq!(fmt_number(-0.5), "-0.5");
        assert_eq!(fmt_number(f64::INFINITY), "Inf");
    }
}
