//! Muscle path geometry: path points, wrapping, musculotendon length,
//! lengthening speed and moment arms, following OpenSim 4.6's
//! `GeometryPath`.
//!
//! A [`MusclePath`] is built once from a [`ForceElement`] (its path points
//! and path wraps, resolved against the model's wrap objects). Each pose is
//! evaluated into a [`PathWorkspace`] (one per worker thread, reusable for
//! every path of the model) from a [`Workspace`] that holds the forward
//! kinematics of that pose:
//!
//! ```no_run
//! # fn demo(model: &sinew_model::Model, q: &[f64]) -> Result<(), Box<dyn std::error::Error>> {
//! use sinew_muscle::path::{MomentArmConvention, MusclePath, PathWorkspace};
//! let paths = MusclePath::all(model)?;
//! let mut kin = sinew_model::Workspace::new(model);
//! kin.forward_kinematics(model, q)?;
//! let mut pw = PathWorkspace::new();
//! let mut r = vec![0.0; model.nq()];
//! for path in &paths {
//!     let length_m = path.update(&kin, &mut pw);
//!     path.moment_arms(model, &kin, &pw, MomentArmConvention::Exact, &mut r);
//!     println!("{}: L = {length_m} m, r = {r:?}", path.name());
//! }
//! # Ok(()) }
//! ```
//!
//! ## Path at a pose
//!
//! 1. Active points, in order: fixed points, conditional points whose
//!    coordinate is in range, moving points at their function values
//!    ([`points`]).
//! 2. Wrapping (OpenSim's `GeometryPath::applyWrapObjects`): each path wrap
//!    in turn removes its previous tangent points, then — if its wrap object
//!    is active — tries every segment between the first and last active
//!    points of its range (`range` is 1-based over all path points; values
//!    below 1 mean the first/last point), skipping segments between two
//!    tangent points of the same wrap object. A `Mandatory` wrap is taken at
//!    once; among `Wrapped` results the one that lengthens the path least is
//!    kept. The two tangent points are inserted into the path. With two or
//!    more path wraps this repeats up to 8 times until the length changes by
//!    less than 0.5 mm, and if after the first pass wrap 1 did not wrap and
//!    wrap 2 had a point inside its object, their order is swapped.
//! 3. Length: the straight segments plus the surface length of each wrap.
//!    On multi-wrap paths OpenSim measures the straight segments with the
//!    tangent points' first positions; Sinew does the same by default
//!    ([`MusclePath::set_opensim_stale_tangent_points`]).
//!
//! Lengths, moment arms and speeds match OpenSim 4.6 to ~1e-15 m on every
//! muscle of arm26, gait10dof18musc, gait2392 and the thoracoscapular
//! shoulder at 21 poses each, wrapped paths included (`tests/it/path_golden.rs`).
//!
//! Wrap algorithms: [`wrap_cylinder`], [`wrap_ellipsoid`], [`wrap_sphere`],
//! [`wrap_torus`] (with OpenSim's MINPACK `lmdif` iterates for its closest
//! point). Moment arms and lengthening speed: see [`moment_arm`].
//!
//! Units: metres, radians; moment arms in m/rad (m/m for translational
//! coordinates), positive when the path shortens as the coordinate
//! increases (OpenSim's `computeMomentArm` sign).

pub mod forces;
pub mod moment_arm;
pub mod points;
pub mod wrap;
pub mod wrap_cylinder;
pub mod wrap_ellipsoid;
pub mod wrap_sphere;
pub mod wrap_torus;

mod lmdif;

pub use moment_arm::{MomentArmConvention, fold_couplers_row, qdot_from_opensim_speeds, to_opensim_coupled_moment_arms, to_opensim_speed_basis};
pub use points::DerivativeRule;
pub use wrap::{Quadrant, WrapCode};

use nalgebra::{Isometry3, Vector3};
use sinew_model::{BodyIndex, ForceElement, Model, Workspace};

use points::PointSpec;
use wrap::WrapLine;

/// Errors building a muscle path.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum PathError {
    #[error("force '{force}': path has {count} points; a path needs at least 2")]
    TooFewPoints { force: String, count: usize },
    #[error("force '{force}': path wrap {index} refers to wrap object '{wrap}', which the model does not define")]
    UnknownWrapObject { force: String, index: usize, wrap: String },
    #[error("force '{force}': wrap object '{wrap}' has type {type_name}, which Sinew does not support (WrapCylinder, WrapEllipsoid, WrapSphere, WrapTorus)")]
    UnsupportedWrap { force: String, wrap: String, type_name: String },
    #[error("wrap object '{wrap}' ({type_name}): {msg}")]
    BadWrapObject { wrap: String, type_name: String, msg: String },
    #[error("force '{force}': path wrap {index} ('{wrap}') has range [{lo}, {hi}] but the path has {count} points")]
    BadWrapRange { force: String, index: usize, wrap: String, lo: i32, hi: i32, count: usize },
    #[error("force '{force}': path point '{point}' refers to body {body}, which the model does not have")]
    BadBody { force: String, point: String, body: BodyIndex },
}

/// How a path wrap chooses the ellipsoid wrapping plane (OpenSim
/// `PathWrap::method`; only ellipsoids use it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapMethod {
    Hybrid,
    Midpoint,
    Axial,
}

impl WrapMethod {
    /// Parse OpenSim's method names (`hybrid`, `midpoint`, `axial`, any case;
    /// empty or `Unassigned` = hybrid).
    pub fn parse(s: &str) -> Option<WrapMethod> {
        let t = s.trim();
        if t.is_empty() || t == "Unassigned" || t.eq_ignore_ascii_case("hybrid") {
            Some(WrapMethod::Hybrid)
        } else if t.eq_ignore_ascii_case("midpoint") {
            Some(WrapMethod::Midpoint)
        } else if t.eq_ignore_ascii_case("axial") {
            Some(WrapMethod::Axial)
        } else {
            None
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Surface {
    Cylinder { radius: f64, length: f64 },
    Ellipsoid { radii: Vector3<f64> },
    Sphere { radius: f64 },
    Torus { inner_radius: f64, outer_radius: f64 },
}

/// A path wrap resolved against its wrap object.
#[derive(Debug, Clone)]
struct WrapSpec {
    name: String,
    /// Index into `model.wrap_objects` (identity of the wrap object).
    object: usize,
    body: BodyIndex,
    x_body_wrap: Isometry3<f64>,
    surface: Surface,
    quadrant: Quadrant,
    active: bool,
    method: WrapMethod,
    /// 0-based first and last path point of the range.
    first: usize,
    last: usize,
}

/// The geometry of one force element's path, built once.
#[derive(Debug, Clone)]
pub struct MusclePath {
    name: String,
    points: Vec<PointSpec>,
    wraps: Vec<WrapSpec>,
    opensim_stale: bool,
}

/// An entry of the current path: an original path point, or tangent point
/// `which` (0 or 1) of path wrap `wrap`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Entry {
    Point(usize),
    Tangent { wrap: usize, which: u8 },
}

/// Per-worker scratch space holding the last path evaluated with
/// [`MusclePath::update`]. One workspace serves every path of a model (it
/// is resized on use); results refer to the path last updated.
#[derive(Debug, Clone, Default)]
pub struct PathWorkspace {
    /// The last updated path.
    last: PathState,
    /// What an update works with and no query reads.
    scratch: UpdateScratch,
    /// The wraps computed in this update (multi-wrap paths; see
    /// [`WrapMemo`]).
    wrap_memo: WrapMemo,
}

/// A path with several wraps recomputes every wrap in each pass of its
/// iteration, and a wrap whose segment's end points have not moved since an
/// earlier pass gets the same result (a wrap is a function of its object and
/// the two end points in its frame alone). The last [`WRAP_MEMO_SLOTS`]
/// wraps of the current update are kept, keyed by the wrap and the end
/// points' bits, so those repeats are looked up instead.
#[derive(Debug, Clone, Default)]
struct WrapMemo {
    /// `(update, wrap, end points' bits, result)`; a slot counts only in
    /// the update it was written in.
    slots: [Option<(u64, usize, [u64; 6], WrapLine)>; WRAP_MEMO_SLOTS],
    next: usize,
    update: u64,
    /// Tests compare against updates that compute every wrap.
    #[cfg(test)]
    off: bool,
    #[cfg(test)]
    hits: usize,
}

const WRAP_MEMO_SLOTS: usize = 16;

impl WrapMemo {
    /// Start a new update (the old slots no longer count).
    fn clear(&mut self) {
        self.update += 1;
        self.next = 0;
    }

    fn key(p1: &Vector3<f64>, p2: &Vector3<f64>) -> [u64; 6] {
        [p1.x, p1.y, p1.z, p2.x, p2.y, p2.z].map(f64::to_bits)
    }

    fn get(&mut self, wrap: usize, key: &[u64; 6]) -> Option<WrapLine> {
        #[cfg(test)]
        if self.off {
            return None;
        }
        let found = self.slots.iter().flatten().find(|(u, w, k, _)| *u == self.update && *w == wrap && k == key).map(|(_, _, _, line)| *line);
        #[cfg(test)]
        {
            self.hits += usize::from(found.is_some());
        }
        found
    }

    fn put(&mut self, wrap: usize, key: [u64; 6], line: WrapLine) {
        self.slots[self.next] = Some((self.update, wrap, key, line));
        self.next = (self.next + 1) % WRAP_MEMO_SLOTS;
    }
}

impl PathWorkspace {
    pub fn new() -> Self {
        Self::default()
    }

    /// Musculotendon length of the last updated path, m.
    pub fn length_m(&self) -> f64 {
        self.last.length_m
    }

    /// The last updated path, without the workspace's scratch: what its
    /// length, moment arms, lengthening speed and forces read.
    pub fn state(&self) -> PathState {
        self.last.clone()
    }

    /// Make `state` (of the same path, from [`PathWorkspace::state`]) the
    /// last updated path: the path's queries then give the bits they gave
    /// on the workspace it was taken from. The next
    /// [`MusclePath::update`] starts afresh, as after any other.
    pub fn restore(&mut self, state: &PathState) {
        self.last.clone_from(state);
    }
}

/// A path as [`MusclePath::update`] left it at one pose
/// ([`PathWorkspace::state`]), kept so that a later computation at the same
/// pose (joint reactions on static optimisation's forces, after static
/// optimisation evaluated every path) need not wrap it again.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PathState {
    /// Ground position of each path point (moving points evaluated).
    ground: Vec<Vector3<f64>>,
    /// Ground positions of each path wrap's tangent points (valid while
    /// they are in the path).
    tangent_ground: Vec<[Vector3<f64>; 2]>,
    /// The ground position OpenSim's `Point::getLocationInGround` cache
    /// holds for each tangent point: the value at its first use in this
    /// pose (see [`MusclePath::set_opensim_stale_tangent_points`]).
    tangent_seen: Vec<[Option<Vector3<f64>>; 2]>,
    /// Surface length of each path wrap, m.
    wrap_length: Vec<f64>,
    path: Vec<Entry>,
    length_m: f64,
}

/// [`MusclePath::update`]'s working state: which points are active, the
/// order the wraps are tried in and their outcomes.
#[derive(Debug, Clone, Default)]
struct UpdateScratch {
    active: Vec<bool>,
    order: Vec<usize>,
    result: Vec<WrapCode>,
}

/// The paths of a trial's actuators at each frame of a stage that evaluated
/// them all (static optimisation), for a later stage at the same poses.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrialPaths {
    /// Actuator names, in the order of each frame's `paths`.
    pub names: Vec<String>,
    /// In time order.
    pub frames: Vec<PosePaths>,
}

/// The actuators' paths at one frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PosePaths {
    pub time_s: f64,
    /// The coordinates the paths were evaluated at (dependent coordinates
    /// set from their couplers), rad or m.
    pub q: Vec<f64>,
    /// Per actuator, its path's state (`None` for actuators without one).
    pub paths: Vec<Option<PathState>>,
}

impl TrialPaths {
    /// The frame at time `time_s` whose coordinates are `q`, bit for bit
    /// (a frame at another pose would give other paths).
    pub fn at(&self, time_s: f64, q: &[f64]) -> Option<&PosePaths> {
        let k = self.frames.partition_point(|f| f.time_s < time_s);
        let f = self.frames.get(k)?;
        let same = f.time_s.to_bits() == time_s.to_bits() && f.q.len() == q.len() && f.q.iter().zip(q).all(|(a, b)| a.to_bits() == b.to_bits());
        same.then_some(f)
    }
}

impl MusclePath {
    /// Resolve a force element's path. Each path wrap uses the method the
    /// model gives (`hybrid` when unset, OpenSim's default); it can be
    /// changed with [`set_wrap_method`](Self::set_wrap_method).
    pub fn new(model: &Model, force: &ForceElement) -> Result<Self, PathError> {
        let n = force.path.len();
        if n < 2 {
            return Err(PathError::TooFewPoints { force: force.name.clone(), count: n });
        }
        let mut points = Vec::with_capacity(n);
        for p in &force.path {
            if p.body >= BodyIndex(model.bodies().len()) {
                return Err(PathError::BadBody { force: force.name.clone(), point: p.name.clone(), body: p.body });
            }
            points.push(PointSpec::from_model(model, p));
        }
        let mut wraps = Vec::with_capacity(force.wraps.len());
        for (index, pw) in force.wraps.iter().enumerate() {
            let object = model.wrap_objects().iter().position(|w| w.name == pw.wrap_object).ok_or_else(|| PathError::UnknownWrapObject {
                force: force.name.clone(),
                index,
                wrap: pw.wrap_object.clone(),
            })?;
            let wo = &model.wrap_objects()[object];
            let surface = surface_of(force, wo)?;
            let quadrant = Quadrant::parse(&wo.quadrant).ok_or_else(|| PathError::BadWrapObject {
                wrap: wo.name.clone(),
                type_name: wo.type_name.clone(),
                msg: format!("quadrant '{}' is not one of all, x, +x, -x, y, +y, -y, z, +z, -z", wo.quadrant),
            })?;
            let [lo, hi] = pw.range;
            let first = if lo < 1 { 0 } else { (lo - 1) as usize };
            let last = if hi < 1 { n - 1 } else { (hi - 1) as usize };
            if first >= n || last >= n {
                return Err(PathError::BadWrapRange { force: force.name.clone(), index, wrap: pw.wrap_object.clone(), lo, hi, count: n });
            }
            wraps.push(WrapSpec {
                name: wo.name.clone(),
                object,
                body: wo.body,
                x_body_wrap: wo.x_body_wrap,
                surface,
                quadrant,
                active: wo.active,
                method: WrapMethod::parse(&pw.method).ok_or_else(|| PathError::BadWrapObject {
                    wrap: wo.name.clone(),
                    type_name: wo.type_name.clone(),
                    msg: format!("muscle '{}': wrap method '{}' is not one of hybrid, midpoint, axial", force.name, pw.method),
                })?,
                first,
                last,
            });
        }
        Ok(MusclePath { name: force.name.clone(), points, wraps, opensim_stale: true })
    }

    /// Paths of every force element that has one (muscles, path actuators,
    /// path springs, ligaments), in force-set order, with their names.
    pub fn all(model: &Model) -> Result<Vec<MusclePath>, PathError> {
        model.forces().iter().filter(|f| !f.path.is_empty()).map(|f| MusclePath::new(model, f)).collect()
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of path wraps.
    pub fn n_wraps(&self) -> usize {
        self.wraps.len()
    }

    /// Wrap object name of path wrap `index`.
    pub fn wrap_object_name(&self, index: usize) -> &str {
        &self.wraps[index].name
    }

    /// Set the ellipsoid wrapping method of path wrap `index` (OpenSim
    /// `PathWrap::method`).
    pub fn set_wrap_method(&mut self, index: usize, method: WrapMethod) {
        self.wraps[index].method = method;
    }

    /// Reproduce (default) or not a quirk of OpenSim 4.6 that matters for
    /// paths with two or more wrap objects. OpenSim caches each point's
    /// ground position the first time it is asked for in a state
    /// (`Point::getLocationInGround`), and a wrap tangent point's cache is
    /// not refreshed when a later wrapping iteration moves the point. So
    /// after the first pass of `applyWrapObjects`, the straight-segment
    /// lengths (in the path length, in the length-change comparison between
    /// candidate segments, and in the force directions behind
    /// `computeMomentArm` and `getLengtheningSpeed`) use the tangent points'
    /// first positions, while the wrap algorithms and the surface lengths
    /// use the current ones. In arm26's `TRIlong` (three wrap objects) this
    /// changes the length by up to ~5 mm. With the quirk off, every
    /// distance uses the current tangent points. Single-wrap paths are not
    /// affected.
    pub fn set_opensim_stale_tangent_points(&mut self, on: bool) {
        self.opensim_stale = on;
    }

    /// Evaluate the path at the pose held by `kin` (after
    /// [`Workspace::forward_kinematics`]): active points, wrapping and
    /// length. Returns the length, m.
    pub fn update(&self, kin: &Workspace, pw: &mut PathWorkspace) -> f64 {
        let q = &kin.q;
        let nw = self.wraps.len();
        pw.last.ground.clear();
        pw.scratch.active.clear();
        for p in &self.points {
            let loc = p.local(q);
            pw.last.ground.push(kin.point_in_ground(p.body, &loc));
            pw.scratch.active.push(p.is_active(q));
        }
        pw.last.tangent_ground.clear();
        pw.last.tangent_ground.resize(nw, [Vector3::zeros(); 2]);
        pw.last.tangent_seen.clear();
        pw.last.tangent_seen.resize(nw, [None; 2]);
        pw.last.wrap_length.clear();
        pw.last.wrap_length.resize(nw, 0.0);
        pw.last.path.clear();
        for (i, &a) in pw.scratch.active.iter().enumerate() {
            if a {
                pw.last.path.push(Entry::Point(i));
            }
        }
        self.apply_wraps(kin, pw);
        pw.last.length_m = self.path_length(pw);
        pw.last.length_m
    }

    /// Body and ground position of a path entry.
    fn entry_body(&self, e: Entry) -> BodyIndex {
        match e {
            Entry::Point(i) => self.points[i].body,
            Entry::Tangent { wrap, .. } => self.wraps[wrap].body,
        }
    }

    fn entry_ground(&self, pw: &PathWorkspace, e: Entry) -> Vector3<f64> {
        match e {
            Entry::Point(i) => pw.last.ground[i],
            Entry::Tangent { wrap, which } => pw.last.tangent_ground[wrap][which as usize],
        }
    }

    /// Ground position of an entry as OpenSim's distance computations see
    /// it: tangent points keep the position of their first use in this pose
    /// (when the quirk is on).
    fn seen_ground(&self, pw: &mut PathWorkspace, e: Entry) -> Vector3<f64> {
        match e {
            Entry::Tangent { wrap, which } if self.opensim_stale => {
                let fresh = pw.last.tangent_ground[wrap][which as usize];
                *pw.last.tangent_seen[wrap][which as usize].get_or_insert(fresh)
            }
            _ => self.entry_ground(pw, e),
        }
    }

    /// Read-only [`seen_ground`](Self::seen_ground) (after `update`, every
    /// entry of the path has been seen).
    fn seen_ground_ro(&self, pw: &PathWorkspace, e: Entry) -> Vector3<f64> {
        match e {
            Entry::Tangent { wrap, which } if self.opensim_stale => {
                pw.last.tangent_seen[wrap][which as usize].unwrap_or(pw.last.tangent_ground[wrap][which as usize])
            }
            _ => self.entry_ground(pw, e),
        }
    }

    /// The wrap object an entry is a tangent point of.
    fn entry_object(&self, e: Entry) -> Option<usize> {
        match e {
            Entry::Point(_) => None,
            Entry::Tangent { wrap, .. } => Some(self.wraps[wrap].object),
        }
    }

    /// True when the segment `a → b` lies on the surface of one wrap object.
    fn on_surface(&self, a: Entry, b: Entry) -> bool {
        matches!((self.entry_object(a), self.entry_object(b)), (Some(x), Some(y)) if x == y)
    }

    fn remove_tangents(pw: &mut PathWorkspace, wrap: usize) {
        if let Some(j) = pw.last.path.iter().position(|e| *e == Entry::Tangent { wrap, which: 0 }) {
            pw.last.path.drain(j..(j + 2).min(pw.last.path.len()));
        }
    }

    fn apply_wraps(&self, kin: &Workspace, pw: &mut PathWorkspace) {
        let nw = self.wraps.len();
        if nw == 0 {
            return;
        }
        pw.scratch.order.clear();
        pw.scratch.order.extend(0..nw);
        pw.scratch.result.clear();
        pw.scratch.result.resize(nw, WrapCode::NoWrap);
        let max_iterations = if nw < 2 { 1 } else { 8 };
        let single = nw == 1;
        if !single {
            pw.wrap_memo.clear();
        }
        let mut last_length = f64::INFINITY;
        for kk in 0..max_iterations {
            for i in 0..nw {
                pw.scratch.result[i] = WrapCode::NoWrap;
                let w = pw.scratch.order[i];
                let spec = &self.wraps[w];
                Self::remove_tangents(pw, w);
                if !spec.active {
                    continue;
                }
                // First and last active original points of the range, and
                // their places in the current path.
                let Some(jf) = (spec.first..=spec.last).find(|&j| pw.scratch.active[j]) else { return };
                let Some(jr) = (spec.first..=spec.last).rev().find(|&j| pw.scratch.active[j]) else { return };
                let start = pw.last.path.iter().position(|e| *e == Entry::Point(jf));
                let end = pw.last.path.iter().position(|e| *e == Entry::Point(jr));
                let (Some(start), Some(end)) = (start, end) else { return };
                let x_gw = kin.x_gb[spec.body] * spec.x_body_wrap;
                let x_wg = x_gw.inverse();
                let mut best: Option<(usize, WrapLine)> = None;
                let mut min_change = f64::INFINITY;
                for pt1 in start..end {
                    let (a, b) = (pw.last.path[pt1], pw.last.path[pt1 + 1]);
                    if self.on_surface(a, b) {
                        continue;
                    }
                    // The wrap sees the current positions; the length
                    // change uses OpenSim's cached ones.
                    let pa = x_wg * nalgebra::Point3::from(self.entry_ground(pw, a));
                    let pb = x_wg * nalgebra::Point3::from(self.entry_ground(pw, b));
                    let line = if single {
                        self.wrap_line(spec, &pa.coords, &pb.coords, single)
                    } else {
                        let key = WrapMemo::key(&pa.coords, &pb.coords);
                        pw.wrap_memo.get(w, &key).unwrap_or_else(|| {
                            let line = self.wrap_line(spec, &pa.coords, &pb.coords, single);
                            pw.wrap_memo.put(w, key, line);
                            line
                        })
                    };
                    pw.scratch.result[i] = line.code;
                    match line.code {
                        WrapCode::Mandatory => {
                            best = Some((pt1, line));
                            break;
                        }
                        WrapCode::Wrapped => {
                            let ga = self.seen_ground(pw, a);
                            let gb = self.seen_ground(pw, b);
                            let r1 = (x_gw * nalgebra::Point3::from(line.r1)).coords;
                            let r2 = (x_gw * nalgebra::Point3::from(line.r2)).coords;
                            let change = (ga - r1).norm() + line.length + (r2 - gb).norm() - (ga - gb).norm();
                            if change < min_change {
                                min_change = change;
                                best = Some((pt1, line));
                            }
                        }
                        _ => {}
                    }
                }
                if let Some((pt1, line)) = best {
                    // Tangent points in ground (fixed in the wrap body).
                    for (k, r) in [line.r1, line.r2].iter().enumerate() {
                        pw.last.tangent_ground[w][k] = (x_gw * nalgebra::Point3::from(*r)).coords;
                    }
                    pw.last.wrap_length[w] = line.length;
                    pw.last.path.insert(pt1 + 1, Entry::Tangent { wrap: w, which: 0 });
                    pw.last.path.insert(pt1 + 2, Entry::Tangent { wrap: w, which: 1 });
                }
            }
            let length = self.path_length(pw);
            if (length - last_length).abs() < 0.0005 {
                break;
            }
            last_length = length;
            if kk == 0 && nw > 1 && pw.scratch.result[0] == WrapCode::NoWrap && pw.scratch.result[1] == WrapCode::InsideRadius {
                pw.scratch.order[0] = 1;
                pw.scratch.order[1] = 0;
                Self::remove_tangents(pw, 0);
            }
        }
    }

    fn wrap_line(&self, spec: &WrapSpec, p1: &Vector3<f64>, p2: &Vector3<f64>, single: bool) -> WrapLine {
        match spec.surface {
            Surface::Cylinder { radius, length } => wrap_cylinder::wrap_line(p1, p2, radius, length, spec.quadrant, single),
            Surface::Ellipsoid { radii } => wrap_ellipsoid::wrap_line(p1, p2, &radii, spec.quadrant, spec.method),
            Surface::Sphere { radius } => wrap_sphere::wrap_line(p1, p2, radius, spec.quadrant),
            Surface::Torus { inner_radius, outer_radius } => wrap_torus::wrap_line(p1, p2, inner_radius, outer_radius, spec.quadrant, single),
        }
    }

    fn path_length(&self, pw: &mut PathWorkspace) -> f64 {
        let mut length = 0.0;
        for j in 1..pw.last.path.len() {
            let (a, b) = (pw.last.path[j - 1], pw.last.path[j]);
            if self.on_surface(a, b) {
                if let Entry::Tangent { wrap, which: 1 } = b {
                    length += pw.last.wrap_length[wrap];
                }
            } else {
                length += (self.seen_ground(pw, b) - self.seen_ground(pw, a)).norm();
            }
        }
        length
    }

    /// Moment arms `r_k` of the last updated path (`pw` must hold this
    /// path's [`update`](Self::update) at the pose in `kin`) for every
    /// coordinate, written to `out` (length `model.nq()`), treating all
    /// coordinates as independent. See [`moment_arm`] for the definition
    /// and the two conventions. Use [`fold_couplers_row`] for the moment arm
    /// about an independent coordinate of a coupler constraint, and
    /// [`to_opensim_speed_basis`] to compare with OpenSim for models with a
    /// `ScapulothoracicJoint`.
    pub fn moment_arms(&self, model: &Model, kin: &Workspace, pw: &PathWorkspace, convention: MomentArmConvention, out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        let opensim = convention == MomentArmConvention::OpenSim;
        let rule = if opensim { DerivativeRule::OpenSim } else { DerivativeRule::Exact };
        let q = &kin.q;
        for win in pw.last.path.windows(2) {
            let (a, b) = (win[0], win[1]);
            let (ba, bb) = (self.entry_body(a), self.entry_body(b));
            if ba == bb {
                // Body-fixed points on one body: no length change; only a
                // moving point's own motion counts (Exact only).
                if opensim {
                    continue;
                }
                let moving = |e: Entry| matches!(e, Entry::Point(i) if self.points[i].is_moving());
                if !moving(a) && !moving(b) {
                    continue;
                }
            }
            // Forces act at the current points; OpenSim takes their direction
            // from its cached positions.
            let (ga, gb) = (self.entry_ground(pw, a), self.entry_ground(pw, b));
            let d = if opensim { self.seen_ground_ro(pw, b) - self.seen_ground_ro(pw, a) } else { gb - ga };
            let dist = d.norm();
            if dist < 1e-14 {
                // Coincident points (an infeasible wrap): no direction.
                continue;
            }
            let u = d / dist;
            if ba != bb {
                moment_arm::add_point_force(model, kin, ba, &ga, &u, out);
                moment_arm::add_point_force(model, kin, bb, &gb, &(-u), out);
            }
            // Moving points: the location's own rate, R_GB ∂p/∂q.
            for (e, sign) in [(a, 1.0), (b, -1.0)] {
                if let Entry::Point(i) = e {
                    let p = &self.points[i];
                    let rot = kin.x_gb[p.body].rotation;
                    p.for_each_local_derivative(q, rule, |c, dl| out[c] += sign * u.dot(&(rot * dl)));
                }
            }
        }
    }

    /// Lengthening speed `dL/dt`, m/s, of the last updated path for
    /// coordinate rates `qdot` (all coordinates, including dependent ones).
    ///
    /// * [`MomentArmConvention::Exact`]: `Σ_k (−r_k) q̇_k` with the exact
    ///   moment arms.
    /// * [`MomentArmConvention::OpenSim`]: OpenSim's `getLengtheningSpeed`,
    ///   `Σ_segments (v_b − v_a)·û` over all segments (same-body ones
    ///   included) with `û` from OpenSim's cached positions (see
    ///   [`set_opensim_stale_tangent_points`](Self::set_opensim_stale_tangent_points))
    ///   and moving points' slopes at the unclamped coordinate. Equal to the
    ///   exact value except on multi-wrap paths and outside a moving point's
    ///   range.
    ///
    /// `scratch` must have length `model.nq()`.
    pub fn lengthening_speed(
        &self,
        model: &Model,
        kin: &Workspace,
        pw: &PathWorkspace,
        qdot: &[f64],
        convention: MomentArmConvention,
        scratch: &mut [f64],
    ) -> f64 {
        if convention == MomentArmConvention::Exact {
            self.moment_arms(model, kin, pw, MomentArmConvention::Exact, scratch);
            return -scratch.iter().zip(qdot).map(|(r, v)| r * v).sum::<f64>();
        }
        let velocity = |e: Entry| -> Vector3<f64> {
            let (body, g) = (self.entry_body(e), self.entry_ground(pw, e));
            let mut v = Vector3::zeros();
            for &ji in model.support(body) {
                let r = g - kin.o_m[ji];
                for col in &kin.columns[ji] {
                    v += (col.w.cross(&r) + col.v) * qdot[col.coord];
                }
            }
            if let Entry::Point(i) = e {
                let p = &self.points[i];
                let rot = kin.x_gb[p.body].rotation;
                p.for_each_local_derivative(&kin.q, DerivativeRule::OpenSim, |c, dl| v += rot * dl * qdot[c]);
            }
            v
        };
        let mut speed = 0.0;
        // Each entry's velocity once (it ends one segment and starts the next).
        let mut va = pw.last.path.first().map(|&e| velocity(e));
        for win in pw.last.path.windows(2) {
            let (a, b) = (win[0], win[1]);
            let d = self.seen_ground_ro(pw, b) - self.seen_ground_ro(pw, a);
            let vb = velocity(b);
            let dv = vb - va.unwrap_or(vb);
            va = Some(vb);
            let dist = d.norm();
            speed += if dist < f64::EPSILON { dv.norm() } else { dv.dot(&d) / dist };
        }
        speed
    }

    /// `−∂L/∂q_k` for every coordinate by central differences of the path
    /// length with step `h` (rad or m): the derivative of the length exactly
    /// as evaluated, for uses that need it rather than the force-based
    /// moment arm (the two differ on wrapped paths where OpenSim's wrap
    /// construction is not length-minimising, e.g. up to 0.03 m on the
    /// thoracoscapular serratus anterior over the thorax ellipsoid).
    /// Costs `2·nq` forward-kinematics evaluations. `kin` and `pw` are used
    /// as scratch and are left holding the pose `q` and this path.
    pub fn moment_arms_by_length_difference(
        &self,
        model: &Model,
        q: &[f64],
        h: f64,
        kin: &mut Workspace,
        pw: &mut PathWorkspace,
        out: &mut [f64],
    ) -> Result<(), sinew_model::ModelError> {
        let mut qs = q.to_vec();
        for k in 0..q.len() {
            qs[k] = q[k] + h;
            kin.forward_kinematics(model, &qs)?;
            let lp = self.update(kin, pw);
            qs[k] = q[k] - h;
            kin.forward_kinematics(model, &qs)?;
            let lm = self.update(kin, pw);
            qs[k] = q[k];
            out[k] = -(lp - lm) / (2.0 * h);
        }
        kin.forward_kinematics(model, q)?;
        self.update(kin, pw);
        Ok(())
    }

    /// The current path of the last update, as OpenSim's
    /// `GeometryPath::getCurrentPath` lists it: the name of each active path
    /// point, and `~<wrap object>` for each tangent point.
    pub fn current_path_labels(&self, pw: &PathWorkspace) -> Vec<String> {
        pw.last
            .path
            .iter()
            .map(|e| match *e {
                Entry::Point(i) => self.points[i].name.clone(),
                Entry::Tangent { wrap, .. } => format!("~{}", self.wraps[wrap].name),
            })
            .collect()
    }

    /// Ground positions (m) of the entries of [`current_path_labels`](Self::current_path_labels),
    /// and for each the surface length of the wrap that ends there (0 for
    /// path points and first tangent points).
    pub fn current_path_positions(&self, pw: &PathWorkspace) -> Vec<(Vector3<f64>, f64)> {
        pw.last
            .path
            .iter()
            .map(|e| {
                let len = match *e {
                    Entry::Tangent { wrap, which: 1 } => pw.last.wrap_length[wrap],
                    _ => 0.0,
                };
                (self.entry_ground(pw, *e), len)
            })
            .collect()
    }

    /// True when the last update wrapped the path over at least one object.
    pub fn is_wrapped(&self, pw: &PathWorkspace) -> bool {
        pw.last.path.iter().any(|e| matches!(e, Entry::Tangent { .. }))
    }
}

fn dims(wo: &sinew_model::WrapObject, key: &str, count: usize) -> Result<Vec<f64>, PathError> {
    let bad = |msg: String| PathError::BadWrapObject { wrap: wo.name.clone(), type_name: wo.type_name.clone(), msg };
    let v = wo.dimensions.get(key).ok_or_else(|| bad(format!("missing <{key}>")))?;
    if v.len() != count {
        return Err(bad(format!("<{key}> needs {count} number(s), found {}", v.len())));
    }
    if v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
        return Err(bad(format!("<{key}> must be positive, found {v:?}")));
    }
    Ok(v.clone())
}

fn surface_of(force: &ForceElement, wo: &sinew_model::WrapObject) -> Result<Surface, PathError> {
    Ok(match wo.type_name.as_str() {
        "WrapCylinder" => Surface::Cylinder { radius: dims(wo, "radius", 1)?[0], length: dims(wo, "length", 1)?[0] },
        "WrapEllipsoid" => {
            let d = dims(wo, "dimensions", 3)?;
            Surface::Ellipsoid { radii: Vector3::new(d[0], d[1], d[2]) }
        }
        "WrapSphere" => Surface::Sphere { radius: dims(wo, "radius", 1)?[0] },
        "WrapTorus" => {
            let (inner_radius, outer_radius) = (dims(wo, "inner_radius", 1)?[0], dims(wo, "outer_radius", 1)?[0]);
            if outer_radius <= inner_radius {
                // OpenSim's WrapTorus::extendFinalizeFromProperties.
                return Err(PathError::BadWrapObject {
                    wrap: wo.name.clone(),
                    type_name: wo.type_name.clone(),
                    msg: format!("outer_radius {outer_radius} must exceed inner_radius {inner_radius}"),
                });
            }
            Surface::Torus { inner_radius, outer_radius }
        }
        other => return Err(PathError::UnsupportedWrap { force: force.name.clone(), wrap: wo.name.clone(), type_name: other.to_string() }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Multi-wrap paths (the shoulder models' muscles over the thorax
    /// ellipsoid and cylinders) give the same bits with the wrap memo as with
    /// every wrap computed, at the poses of the OpenSim path references, and
    /// one workspace shared by every path gives each path what a fresh
    /// workspace gives it.
    #[test]
    fn wrap_memo_changes_no_bits() {
        let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
        for (file, poses) in [
            ("das3_simplified.osim", "das3_simplified_movement.json"),
            ("das3_simplified.osim", "das3_simplified.json"),
            ("thoracoscapular_shoulder/ThoracoscapularShoulderModel.osim", "ThoracoscapularShoulderModel.json"),
        ] {
            let model = sinew_io::osim::load(&data.join("models").join(file)).unwrap_or_else(|e| panic!("{e}"));
            let paths: Vec<MusclePath> = MusclePath::all(&model).unwrap().into_iter().filter(|p| p.n_wraps() > 1).collect();
            assert!(!paths.is_empty(), "{file}: no multi-wrap path");
            let text = std::fs::read_to_string(data.join("paths").join(poses)).unwrap();
            let reference: serde_json::Value = serde_json::from_str(&text).unwrap();
            let mut kin = Workspace::new(&model);
            let mut shared = PathWorkspace::new();
            for sample in reference["samples"].as_array().unwrap() {
                let q: Vec<f64> = sample["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
                kin.forward_kinematics(&model, &q).unwrap();
                for p in &paths {
                    let with_memo = p.update(&kin, &mut shared);
                    let at_memo = p.current_path_positions(&shared);
                    let mut fresh = PathWorkspace::new();
                    fresh.wrap_memo.off = true;
                    let without = p.update(&kin, &mut fresh);
                    assert_eq!(with_memo.to_bits(), without.to_bits(), "{file}: {} length", p.name());
                    assert_eq!(at_memo, p.current_path_positions(&fresh), "{file}: {} path points", p.name());
                }
            }
            assert!(shared.wrap_memo.hits > 0, "{file} at {poses}: the memo was never used");
        }
    }

    /// A path state taken after an update and restored into another
    /// workspace (one last used for another path at another pose) gives the
    /// length, moment arms, lengthening speed and forces of the workspace it
    /// was taken from, bit for bit: every muscle of das3 (ellipsoid,
    /// cylinder and sphere wraps, several per path, OpenSim's stale tangent
    /// points) at the poses of its trial reference.
    #[test]
    fn restored_path_state_gives_the_same_bits() {
        let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
        let model = sinew_io::osim::load(&data.join("models/das3_simplified.osim")).unwrap_or_else(|e| panic!("{e}"));
        let paths = MusclePath::all(&model).unwrap();
        let text = std::fs::read_to_string(data.join("paths/das3_simplified_movement.json")).unwrap();
        let reference: serde_json::Value = serde_json::from_str(&text).unwrap();
        let nq = model.nq();
        let mut kin = Workspace::new(&model);
        let mut other = PathWorkspace::new();
        let (mut wrapped, mut loaded) = (0, 0);
        let queries = |p: &MusclePath, kin: &Workspace, ws: &PathWorkspace, qd: &[f64]| {
            let (mut r, mut scratch) = (vec![0.0; nq], vec![0.0; nq]);
            p.moment_arms(&model, kin, ws, MomentArmConvention::OpenSim, &mut r);
            let v = p.lengthening_speed(&model, kin, ws, qd, MomentArmConvention::OpenSim, &mut scratch);
            let mut bits: Vec<u64> = r.iter().chain([&ws.length_m(), &v]).map(|x| x.to_bits()).collect();
            let mut mobility = vec![0.0; nq];
            p.equivalent_forces(
                &model,
                kin,
                ws,
                100.0,
                |b, x, f| bits.extend([b.0 as u64].into_iter().chain(x.iter().chain(f.iter()).map(|v| v.to_bits()))),
                &mut mobility,
            );
            bits.extend(mobility.iter().map(|v| v.to_bits()));
            bits
        };
        let samples = reference["samples"].as_array().unwrap();
        for (k, sample) in samples.iter().enumerate() {
            let q: Vec<f64> = sample["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            let qd: Vec<f64> = (0..nq).map(|i| 0.3 + 0.1 * i as f64).collect();
            kin.forward_kinematics(&model, &q).unwrap();
            for (i, p) in paths.iter().enumerate() {
                let mut ws = PathWorkspace::new();
                p.update(&kin, &mut ws);
                let state = ws.state();
                // `other` last held another path at another pose.
                let prev = &paths[(i + 1) % paths.len()];
                if k > 0 {
                    let q0: Vec<f64> = samples[k - 1]["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
                    let mut kin0 = Workspace::new(&model);
                    kin0.forward_kinematics(&model, &q0).unwrap();
                    prev.update(&kin0, &mut other);
                }
                other.restore(&state);
                assert_eq!(queries(p, &kin, &ws, &qd), queries(p, &kin, &other, &qd), "{} at sample {k}", p.name());
                assert_eq!(p.current_path_positions(&ws), p.current_path_positions(&other), "{} at sample {k}", p.name());
                wrapped += usize::from(ws.scratch.result.iter().any(|c| matches!(c, WrapCode::Wrapped | WrapCode::Mandatory)));
                loaded += 1;
            }
        }
        assert!(wrapped > loaded / 4, "only {wrapped} of {loaded} paths wrapped");
    }
}
