//! One movement through both mechanisms (see the crate docs for the model).

use std::fmt::Write as _;

use nalgebra::{Matrix3xX, Vector3};
use sinew_id::payload::{Payload, apply_payloads};
use sinew_id::preprocess::{PrepOptions, prepare};
use sinew_id::tool::{self, IdOptions};
use sinew_io::storage::StorageTable;
use sinew_metrics::RSquared;
use sinew_model::jacobian::{fold_couplers, point_jacobian};
use sinew_model::{Model, Workspace};

use crate::RehabError;
use crate::bearing::{BearingInputs, JointBearing, SoForces, bearing_loads};
use crate::end_effector::{WorkingPlane, hand_force};
use crate::exoskeleton::{ShoulderCentre, end_points, hinge_centres};
use crate::fold::fold_generalised_forces;
use crate::links::{ALUMINIUM_KG_M3, exoskeleton_links, proximal_centre};
use sinew_model::BodyIndex;

/// Han, Feng & Zhu's joint-torque safety threshold, N·m (its section 2.4.3).
pub const PAPER_THRESHOLD_NM: f64 = 40.0;

/// Settings of the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct MechanismOptions {
    /// Body the end-effector holds and whose point is the trajectory point.
    pub hand_body: String,
    /// Traction / trajectory point in the hand's frame, m; `None` = the
    /// hand's centre of mass (the middle of a glove interface).
    pub hand_point_m: Option<Vector3<f64>>,
    /// Upper-arm body (its proximal joint centre is the glenohumeral centre).
    pub upper_arm_body: String,
    /// Forearm body carrying the second link.
    pub forearm_body: String,
    /// Link tube cross-section, m² (default 1.445e-4 m²: a 25 × 2 mm tube).
    pub link_area_m2: f64,
    /// Link density, kg/m³ (default aluminium, 2700).
    pub link_density_kg_m3: f64,
    /// Per-joint safety threshold on |torque|, N·m.
    pub threshold_nm: f64,
    /// Coordinate preprocessing before ID (filter, time range).
    pub prep: PrepOptions,
    /// Exoskeleton shoulder hinge placement.
    pub exo_shoulder: ShoulderCentre,
    /// Placement error of the hinge (ground frame), m.
    pub exo_shoulder_offset_m: Vector3<f64>,
    /// Translational stiffness of an exoskeleton cuff, N/m; when given, the
    /// cuff force of the misalignment (`k |h − c|`) is reported.
    pub cuff_stiffness_n_per_m: Option<f64>,
    /// Damping `λ` of the hand-force least squares, m (see
    /// [`crate::end_effector::hand_force`]); 0 = plain least squares.
    pub hand_force_damping_m: f64,
    /// End-effector end confined to the fitted working plane (a planar
    /// linkage); `false` = a spatial device that follows the hand exactly.
    pub end_effector_planar: bool,
}

impl Default for MechanismOptions {
    fn default() -> Self {
        Self {
            hand_body: "hand".into(),
            hand_point_m: None,
            upper_arm_body: "humerus".into(),
            forearm_body: "radius".into(),
            link_area_m2: 1.445e-4,
            link_density_kg_m3: ALUMINIUM_KG_M3,
            threshold_nm: PAPER_THRESHOLD_NM,
            prep: PrepOptions::default(),
            exo_shoulder: ShoulderCentre::Start,
            exo_shoulder_offset_m: Vector3::zeros(),
            cuff_stiffness_n_per_m: None,
            end_effector_planar: true,
            hand_force_damping_m: 0.01,
        }
    }
}

/// How closely a mechanism's end point follows the human hand.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFit {
    /// Discrete Fréchet distance, m.
    pub frechet_m: f64,
    /// R² against the hand path (per axis and pooled, `sinew_metrics::fit`);
    /// `None` when the hand does not move.
    pub r2: Option<RSquared>,
    /// Largest same-time distance, m.
    pub max_distance_m: f64,
}

/// Peak |torque| of one independent coordinate, N·m.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPeaks {
    pub coordinate: String,
    /// The passive arm's demand.
    pub human_nm: f64,
    /// Exoskeleton joint torque (arm + links).
    pub exoskeleton_nm: f64,
    /// Load the end-effector's hand force puts on the joint, `Jᵀ F`.
    pub end_effector_nm: f64,
    /// What the hand force cannot supply, `τ̃ − Jᵀ F`.
    pub unsupplied_nm: f64,
}

/// Result of [`compare`]: per-frame series and their summaries.
#[derive(Debug, Clone, PartialEq)]
pub struct MechanismComparison {
    pub times_s: Vec<f64>,
    /// Independent coordinates (the columns of the torque series).
    pub coordinates: Vec<String>,
    /// `[frame][k]`, N·m: demand, exoskeleton, end-effector `Jᵀ F`, unsupplied.
    pub human_nm: Vec<Vec<f64>>,
    pub exoskeleton_nm: Vec<Vec<f64>>,
    pub end_effector_nm: Vec<Vec<f64>>,
    pub unsupplied_nm: Vec<Vec<f64>>,
    /// End-effector hand force, ground frame, N.
    pub hand_force_n: Vec<Vector3<f64>>,
    /// Ground-frame points, m: human hand, exoskeleton end, end-effector end,
    /// glenohumeral centre, exoskeleton shoulder hinge.
    pub hand_m: Vec<Vector3<f64>>,
    pub exoskeleton_end_m: Vec<Vector3<f64>>,
    pub end_effector_end_m: Vec<Vector3<f64>>,
    pub gh_centre_m: Vec<Vector3<f64>>,
    pub exo_hinge_m: Vec<Vector3<f64>>,
    /// The exoskeleton links added to the arm.
    pub links: Vec<Payload>,
    /// The traction point in the hand's frame, m.
    pub hand_point_m: Vector3<f64>,
    /// Damping of the hand-force least squares, m.
    pub hand_force_damping_m: f64,
    /// End-effector working plane (planar device only).
    pub plane: Option<WorkingPlane>,
    pub exoskeleton_fit: TrajectoryFit,
    pub end_effector_fit: TrajectoryFit,
    pub threshold_nm: f64,
    pub cuff_stiffness_n_per_m: Option<f64>,
    /// Bearing loads (joint reactions) of the joints from the upper arm to
    /// the hand, proximal first ([`crate::bearing`]).
    pub bearing: Vec<JointBearing>,
    /// Notes and warnings from ID and from the comparison.
    pub notes: Vec<String>,
}

fn fit(hand: &[Vector3<f64>], cand: &[Vector3<f64>]) -> Result<TrajectoryFit, RehabError> {
    let a: Vec<[f64; 3]> = hand.iter().map(|p| [p.x, p.y, p.z]).collect();
    let b: Vec<[f64; 3]> = cand.iter().map(|p| [p.x, p.y, p.z]).collect();
    let frechet_m = sinew_metrics::discrete_frechet_linear_memory(&a, &b)?;
    let r2 = sinew_metrics::r_squared(&a, &b).ok();
    let max_distance_m = hand.iter().zip(cand).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max);
    Ok(TrajectoryFit { frechet_m, r2, max_distance_m })
}

fn peak(rows: &[Vec<f64>], k: usize) -> f64 {
    rows.iter().map(|r| r[k].abs()).fold(0.0, f64::max)
}

/// The joints from `upper_arm` down to `hand` (each body's joint from its
/// parent), proximal first; empty when `hand` is not below `upper_arm`.
pub fn arm_chain(model: &Model, upper_arm: BodyIndex, hand: BodyIndex) -> Vec<usize> {
    let mut out = Vec::new();
    let mut b = hand;
    while let Some(j) = model.joints().iter().position(|j| j.child == b) {
        out.push(j);
        if b == upper_arm {
            out.reverse();
            return out;
        }
        b = model.joints()[j].parent;
    }
    Vec::new()
}

/// Both mechanisms on the movement `coordinates` (a .mot/.sto table of the
/// model's coordinates, e.g. IK output) of the arm `model`. Muscles are
/// excluded: the arm is passive. Bearing loads without muscles; see
/// [`compare_with_so`].
pub fn compare(model: &Model, coordinates: &StorageTable, opts: &MechanismOptions) -> Result<MechanismComparison, RehabError> {
    compare_with_so(model, coordinates, None, opts)
}

/// [`compare`], with the bearing loads of the arm moving itself from the
/// static-optimisation forces `so` as well ([`crate::bearing`]).
pub fn compare_with_so(
    model: &Model,
    coordinates: &StorageTable,
    so: Option<&SoForces<'_>>,
    opts: &MechanismOptions,
) -> Result<MechanismComparison, RehabError> {
    let hand = model.body_index(&opts.hand_body).ok_or_else(|| RehabError::NoBody(opts.hand_body.clone()))?;
    let ua = model.body_index(&opts.upper_arm_body).ok_or_else(|| RehabError::NoBody(opts.upper_arm_body.clone()))?;
    let gh_local = proximal_centre(model, ua).ok_or_else(|| RehabError::NoProximalJoint(opts.upper_arm_body.clone()))?;
    let hand_point = opts.hand_point_m.unwrap_or(model.bodies()[hand].mass_center_m);
    if !(opts.hand_force_damping_m >= 0.0 && opts.hand_force_damping_m.is_finite()) {
        return Err(RehabError::Option(format!("hand-force damping must be ≥ 0 m, got {}", opts.hand_force_damping_m)));
    }
    if let Some(k) = opts.cuff_stiffness_n_per_m
        && !(k > 0.0 && k.is_finite())
    {
        return Err(RehabError::Option(format!("cuff stiffness must be a positive number of N/m, got {k}")));
    }
    let id_opts = IdOptions { prep: opts.prep.clone(), forces_to_exclude: vec!["Muscles".into()], ..Default::default() };
    let traj = prepare(model, coordinates, &id_opts.prep)?;
    let human = tool::run_prepared(model, &traj, None, &id_opts)?;
    let links = exoskeleton_links(
        model,
        &[opts.upper_arm_body.clone(), opts.forearm_body.clone()],
        opts.link_area_m2,
        opts.link_density_kg_m3,
        Some((hand, hand_point)),
    )?;
    // Massless links (density or area 0) are no load at all.
    let massive: Vec<Payload> = links.iter().filter(|l| l.mass_kg > 0.0).cloned().collect();
    let exo_model = if massive.is_empty() { model.clone() } else { apply_payloads(model, &massive)? };
    let exo = tool::run_prepared(&exo_model, &traj, None, &id_opts)?;
    let n = traj.times_s.len();
    if human.times_s.len() != n || exo.times_s.len() != n {
        return Err(RehabError::Frames { matched: human.times_s.len().min(exo.times_s.len()), frames: n });
    }
    let q: Vec<Vec<f64>> = traj
        .q
        .iter()
        .map(|row| {
            let mut r = row.clone();
            model.apply_couplers(&mut r);
            r
        })
        .collect();
    // ID reports ball-type joints in OpenSim's angular-velocity speeds; the
    // folding and Jᵀ F below work with the coordinates.
    let ang = tool::angular_velocity_joints(model);
    let to_q = |r: &sinew_id::tool::IdResult| -> Vec<Vec<f64>> {
        r.tau
            .iter()
            .zip(&q)
            .map(|(row, qf)| {
                let mut full = vec![0.0; model.nq()];
                for (k, &c) in r.coordinates.iter().enumerate() {
                    full[c] = row[k];
                }
                tool::from_opensim_speeds(&ang, qf, &mut full);
                r.coordinates.iter().map(|&c| full[c]).collect()
            })
            .collect()
    };
    let (indep, human_nm) = fold_generalised_forces(model, &human.coordinates, &to_q(&human), &q);
    let (_, exoskeleton_nm) = fold_generalised_forces(model, &exo.coordinates, &to_q(&exo), &q);
    let mut notes: Vec<String> = human.warnings.iter().chain(&human.notes).cloned().collect();
    notes.dedup();

    let mut ws = Workspace::new(model);
    let mut jac = Matrix3xX::zeros(model.nq());
    let (mut hand_m, mut gh_centre_m, mut hand_force_n) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut end_effector_nm, mut unsupplied_nm) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for (f, qf) in q.iter().enumerate() {
        ws.forward_kinematics(model, qf)?;
        let p = ws.point_in_ground(hand, &hand_point);
        hand_m.push(p);
        gh_centre_m.push(ws.point_in_ground(ua, &gh_local));
        point_jacobian(model, &ws, hand, &p, &mut jac);
        fold_couplers(model, qf, &mut jac);
        let force = hand_force(&jac, &indep, &human_nm[f], opts.hand_force_damping_m);
        let applied: Vec<f64> = indep.iter().map(|&c| jac.column(c.0).dot(&force)).collect();
        unsupplied_nm.push(human_nm[f].iter().zip(&applied).map(|(d, a)| d - a).collect());
        end_effector_nm.push(applied);
        hand_force_n.push(force);
    }
    let exo_hinge_m = hinge_centres(opts.exo_shoulder, &gh_centre_m, &opts.exo_shoulder_offset_m);
    let exoskeleton_end_m = end_points(&hand_m, &gh_centre_m, &exo_hinge_m);
    let plane = if opts.end_effector_planar { WorkingPlane::fit(&hand_m) } else { None };
    let end_effector_end_m: Vec<Vector3<f64>> = match &plane {
        Some(pl) => hand_m.iter().map(|p| pl.project(p)).collect(),
        None => hand_m.clone(),
    };
    let chain = arm_chain(model, ua, hand);
    let bearing = bearing_loads(
        &BearingInputs {
            model,
            exo_model: &exo_model,
            traj: &traj,
            joints: &chain,
            hand_body: hand,
            hand_point_m: hand_point,
            hand_force_n: &hand_force_n,
            so,
        },
        &mut notes,
    )?;
    let exoskeleton_fit = fit(&hand_m, &exoskeleton_end_m)?;
    let end_effector_fit = fit(&hand_m, &end_effector_end_m)?;
    if exoskeleton_fit.r2.is_none() {
        notes.push("the hand point does not move: R² is undefined".into());
    }
    Ok(MechanismComparison {
        times_s: traj.times_s,
        coordinates: indep.iter().map(|&c| model.coordinates()[c].name.clone()).collect(),
        human_nm,
        exoskeleton_nm,
        end_effector_nm,
        unsupplied_nm,
        hand_force_n,
        hand_m,
        exoskeleton_end_m,
        end_effector_end_m,
        gh_centre_m,
        exo_hinge_m,
        links,
        hand_point_m: hand_point,
        hand_force_damping_m: opts.hand_force_damping_m,
        plane,
        exoskeleton_fit,
        end_effector_fit,
        threshold_nm: opts.threshold_nm,
        cuff_stiffness_n_per_m: opts.cuff_stiffness_n_per_m,
        bearing,
        notes,
    })
}

fn fmt_r2(r: &Option<RSquared>) -> String {
    r.as_ref().map(|r| format!("{:.5}", r.pooled)).unwrap_or_else(|| "undefined".into())
}

impl MechanismComparison {
    /// Peak |torque| per independent coordinate.
    pub fn peaks(&self) -> Vec<JointPeaks> {
        (0..self.coordinates.len())
            .map(|k| JointPeaks {
                coordinate: self.coordinates[k].clone(),
                human_nm: peak(&self.human_nm, k),
                exoskeleton_nm: peak(&self.exoskeleton_nm, k),
                end_effector_nm: peak(&self.end_effector_nm, k),
                unsupplied_nm: peak(&self.unsupplied_nm, k),
            })
            .collect()
    }

    /// Coordinates whose exoskeleton / end-effector peak exceeds the threshold.
    pub fn over_threshold(&self) -> (Vec<String>, Vec<String>) {
        let p = self.peaks();
        let t = self.threshold_nm;
        (
            p.iter().filter(|j| j.exoskeleton_nm > t).map(|j| j.coordinate.clone()).collect(),
            p.iter().filter(|j| j.end_effector_nm > t).map(|j| j.coordinate.clone()).collect(),
        )
    }

    /// Largest distance between the exoskeleton hinge and the glenohumeral
    /// centre (= the cuff misalignment), m.
    pub fn max_misalignment_m(&self) -> f64 {
        self.gh_centre_m.iter().zip(&self.exo_hinge_m).map(|(c, h)| (h - c).norm()).fold(0.0, f64::max)
    }

    /// Range of the glenohumeral centre over the movement (largest distance
    /// from its first position), m.
    pub fn gh_excursion_m(&self) -> f64 {
        self.gh_centre_m.first().map(|c0| self.gh_centre_m.iter().map(|c| (c - c0).norm()).fold(0.0, f64::max)).unwrap_or(0.0)
    }

    /// Largest end-effector hand force, N.
    pub fn max_hand_force_n(&self) -> f64 {
        self.hand_force_n.iter().map(|f| f.norm()).fold(0.0, f64::max)
    }

    /// The bearing-load series of a joint with their CSV tags: `exo`, `ee`
    /// and, with SO forces, `muscles`.
    fn bearing_sources<'a>(&self, b: &'a JointBearing) -> Vec<(&'static str, &'a crate::bearing::ReactionSeries)> {
        let mut v = vec![("exo", &b.exoskeleton), ("ee", &b.end_effector)];
        if let Some(m) = &b.muscles {
            v.push(("muscles", m));
        }
        v
    }

    /// Per-frame table (CSV, SI units in the column names).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("time_s");
        for p in ["hand", "exo_end", "ee_end", "gh_centre", "exo_hinge"] {
            let _ = write!(s, ",{p}_x_m,{p}_y_m,{p}_z_m");
        }
        s.push_str(",hand_force_x_n,hand_force_y_n,hand_force_z_n");
        for c in &self.coordinates {
            let _ = write!(s, ",{c}_human_nm,{c}_exo_nm,{c}_ee_nm,{c}_ee_unsupplied_nm");
        }
        for b in &self.bearing {
            for src in self.bearing_sources(b) {
                for a in ["fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"] {
                    let _ = write!(s, ",{}_{}_bearing_{a}", b.joint, src.0);
                }
            }
        }
        s.push('\n');
        for f in 0..self.times_s.len() {
            let _ = write!(s, "{}", self.times_s[f]);
            for v in
                [&self.hand_m[f], &self.exoskeleton_end_m[f], &self.end_effector_end_m[f], &self.gh_centre_m[f], &self.exo_hinge_m[f], &self.hand_force_n[f]]
            {
                let _ = write!(s, ",{},{},{}", v.x, v.y, v.z);
            }
            for k in 0..self.coordinates.len() {
                let _ = write!(s, ",{},{},{},{}", self.human_nm[f][k], self.exoskeleton_nm[f][k], self.end_effector_nm[f][k], self.unsupplied_nm[f][k]);
            }
            for b in &self.bearing {
                for (_, r) in self.bearing_sources(b) {
                    let (fo, mo) = (&r.force_n[f], &r.moment_nm[f]);
                    let _ = write!(s, ",{},{},{},{},{},{}", fo.x, fo.y, fo.z, mo.x, mo.y, mo.z);
                }
            }
            s.push('\n');
        }
        s
    }

    /// Human-readable report of one movement.
    pub fn to_markdown(&self, title: &str) -> String {
        let t = self.threshold_nm;
        let mut md = format!("# Exoskeleton vs end-effector: {title}\n\n");
        let links: Vec<String> = self.links.iter().map(|l| format!("{} {:.3} kg", l.body, l.mass_kg)).collect();
        let _ = writeln!(
            md,
            "Passive arm (no muscle force), {} frames. Exoskeleton links: {}. Safety threshold {t} N·m per joint.\n",
            self.times_s.len(),
            links.join(", ")
        );
        let _ = writeln!(
            md,
            "| joint | passive arm demand (N·m) | exoskeleton (N·m) | end-effector Jᵀ F (N·m) | not supplied by the end-effector (N·m) | exo ≤ {t} | end-effector ≤ {t} |"
        );
        md.push_str("|---|---|---|---|---|---|---|\n");
        for p in self.peaks() {
            let _ = writeln!(
                md,
                "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |",
                p.coordinate,
                p.human_nm,
                p.exoskeleton_nm,
                p.end_effector_nm,
                p.unsupplied_nm,
                if p.exoskeleton_nm <= t { "yes" } else { "NO" },
                if p.end_effector_nm <= t { "yes" } else { "NO" }
            );
        }
        let p = &self.hand_point_m;
        let _ = writeln!(
            md,
            "\nThese torques are generalised forces of inverse dynamics (about each coordinate): what the exoskeleton's hinge actuators, or the end-effector's hand force through Jᵀ F, must supply — actuation, not the load on the joint."
        );
        if !self.bearing.is_empty() {
            let so = self.bearing.iter().any(|b| b.muscles.is_some());
            let _ = writeln!(
                md,
                "\nBearing loads: the whole force and moment each joint transmits between its bodies (joint reaction on the child body, in ground, about the child frame's origin; OpenSim's JointReaction with the motion's accelerations). Exoskeleton: arm and links, no muscle force. End-effector: the arm with the hand force. {}\n",
                if so {
                    "Muscles: the arm moving itself with the static-optimisation forces (every muscle's pull on the bones)."
                } else {
                    "No static-optimisation forces in this job: the muscles' share is not computed."
                }
            );
            let mut head = String::from("| joint (on body) | exoskeleton peak force (N) | end-effector peak force (N) |");
            let mut rule = String::from("|---|---|---|");
            if so {
                head.push_str(" muscles peak force (N) |");
                rule.push_str("---|");
            }
            head.push_str(" exoskeleton peak moment (N·m) | end-effector peak moment (N·m) |");
            rule.push_str("---|---|");
            if so {
                head.push_str(" muscles peak moment (N·m) |");
                rule.push_str("---|");
            }
            let _ = writeln!(md, "{head}\n{rule}");
            for b in &self.bearing {
                let mut row = format!("| {} ({}) | {:.2} | {:.2} |", b.joint, b.child_body, b.exoskeleton.peak_force_n(), b.end_effector.peak_force_n());
                if let Some(m) = &b.muscles {
                    let _ = write!(row, " {:.2} |", m.peak_force_n());
                }
                let _ = write!(row, " {:.3} | {:.3} |", b.exoskeleton.peak_moment_nm(), b.end_effector.peak_moment_nm());
                if let Some(m) = &b.muscles {
                    let _ = write!(row, " {:.3} |", m.peak_moment_nm());
                }
                let _ = writeln!(md, "{row}");
            }
        }
        let _ = writeln!(
            md,
            "\nPeak |torque| over the movement. End-effector: traction at ({:.4}, {:.4}, {:.4}) m in the hand frame, largest hand force {:.2} N (damped least squares, λ = {} m).\n",
            p.x,
            p.y,
            p.z,
            self.max_hand_force_n(),
            self.hand_force_damping_m
        );
        let _ = writeln!(md, "| end point vs human hand | discrete Fréchet (mm) | largest same-time distance (mm) | R² (pooled x, y, z) |");
        md.push_str("|---|---|---|---|\n");
        for (name, f) in [("exoskeleton", &self.exoskeleton_fit), ("end-effector", &self.end_effector_fit)] {
            let _ = writeln!(md, "| {name} | {:.3} | {:.3} | {} |", 1e3 * f.frechet_m, 1e3 * f.max_distance_m, fmt_r2(&f.r2));
        }
        let _ = writeln!(
            md,
            "\nGlenohumeral centre excursion {:.1} mm; exoskeleton hinge–centre misalignment up to {:.1} mm{}.",
            1e3 * self.gh_excursion_m(),
            1e3 * self.max_misalignment_m(),
            self.cuff_stiffness_n_per_m.map(|k| format!(" (cuff force up to {:.1} N at {k} N/m)", k * self.max_misalignment_m())).unwrap_or_default()
        );
        if self.gh_excursion_m() < 1e-4 {
            md.push_str("The glenohumeral centre does not move in this movement (under 0.1 mm), so a fixed shoulder hinge stays aligned.\n");
        }
        if self.plane.is_some() && self.end_effector_fit.max_distance_m < 1e-4 {
            md.push_str("The hand path lies in a plane (within 0.1 mm), so a planar end-effector can follow it.\n");
        }
        if let Some(p) = &self.plane {
            let _ = writeln!(
                md,
                "End-effector working plane: normal ({:.4}, {:.4}, {:.4}) through ({:.4}, {:.4}, {:.4}) m.",
                p.normal.x, p.normal.y, p.normal.z, p.origin_m.x, p.origin_m.y, p.origin_m.z
            );
        }
        md
    }
}
