//! Reads a finished job's files into the in-memory data `sinew_viewer`
//! builds the report from: the 3D scene (model, IK coordinates, markers,
//! activations, ground reactions), the curves for the gait-cycle figures and
//! the quality flags.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::PipelineError;
use crate::study::Job;
use nalgebra::{Point3, Vector3};
use sinew_io::storage::StorageTable;
use sinew_model::BodyIndex;
use sinew_model::{Model, MotionType};
use sinew_viewer::capture::{BodyMesh, Capture, CurveInput, ForceFrames, MarkerFrames, Table};
use sinew_viewer::quality::{self, QualityThresholds};
use sinew_viewer::report::JobReport;

/// Vertical ground force (N) whose upward crossing is a heel strike.
pub const HEEL_STRIKE_N: f64 = 20.0;

/// A model with the meshes found beside it and the notes of its meshes.
pub struct ModelEntry {
    pub model: Model,
    pub meshes: Vec<BodyMesh>,
    pub mesh_notes: Vec<String>,
}

impl ModelEntry {
    /// Load `path` and its meshes.
    pub fn load(path: &Path) -> Result<ModelEntry, PipelineError> {
        let model = sinew_io::osim::load(path)?;
        let (meshes, mesh_notes) = load_meshes(&model, path);
        Ok(ModelEntry { model, meshes, mesh_notes })
    }
}

/// Models and their meshes, loaded once per model file.
#[derive(Default)]
pub struct ModelCache {
    models: HashMap<PathBuf, Result<ModelEntry, String>>,
}

impl ModelCache {
    /// Every model of `files` loaded once, in parallel (on the current rayon
    /// pool); a model that cannot be read keeps its error's text.
    pub fn load<'a>(files: impl IntoIterator<Item = &'a Path>) -> ModelCache {
        use rayon::prelude::*;
        let mut distinct: Vec<&Path> = Vec::new();
        for f in files {
            if !distinct.contains(&f) {
                distinct.push(f);
            }
        }
        let loaded: Vec<_> = distinct.par_iter().map(|p| (p.to_path_buf(), ModelEntry::load(p).map_err(|e| format!("{e:#}")))).collect();
        ModelCache { models: loaded.into_iter().collect() }
    }

    /// The model of `path` as [`ModelCache::load`] left it (`None` when it was
    /// not asked for).
    pub fn get(&self, path: &Path) -> Option<Result<&ModelEntry, &str>> {
        self.models.get(path).map(|r| r.as_ref().map_err(String::as_str))
    }
}

/// The model's attached meshes that are found beside it (see
/// `sinew_io::mesh::find_mesh_file`), in body frames; missing or unreadable
/// files are noted and their bodies drawn as the skeleton.
fn load_meshes(model: &Model, path: &Path) -> (Vec<BodyMesh>, Vec<String>) {
    let mut out = Vec::new();
    let mut notes = Vec::new();
    let attached = match sinew_io::mesh::attached_meshes(path) {
        Ok(a) => a,
        Err(e) => return (out, vec![format!("meshes not read: {e}")]),
    };
    let mut missing = 0;
    for a in &attached {
        let Some(body) = model.body_index(&a.body) else { continue };
        let Some(file) = sinew_io::mesh::find_mesh_file(path, &a.mesh_file, &[]) else {
            missing += 1;
            continue;
        };
        match sinew_io::mesh::read(&file) {
            Ok(m) => {
                let positions = m
                    .positions
                    .iter()
                    .map(|p| {
                        let s = Point3::new(p[0] as f64 * a.scale.x, p[1] as f64 * a.scale.y, p[2] as f64 * a.scale.z);
                        let q = a.x_body_mesh * s;
                        [q.x as f32, q.y as f32, q.z as f32]
                    })
                    .collect();
                out.push(BodyMesh { body, positions, triangles: m.triangles });
            }
            Err(e) => notes.push(format!("mesh not drawn: {e}")),
        }
    }
    if missing > 0 {
        notes.push(format!(
            "{missing} of {} mesh files not found beside the model or in its Geometry folder: bodies drawn from their joint frames",
            attached.len()
        ));
    }
    (out, notes)
}

fn read_opt(p: &Path) -> Option<StorageTable> {
    p.exists().then(|| sinew_io::storage::read(p).ok()).flatten()
}

fn table(t: &StorageTable, cols: &[(usize, String)], scale: f64) -> Table {
    Table {
        times_s: t.time_s.clone(),
        names: cols.iter().map(|(_, n)| n.clone()).collect(),
        rows: t.data.iter().map(|r| cols.iter().map(|(j, _)| r[*j] * scale).collect()).collect(),
    }
}

fn side(body: &str, name: &str) -> Option<bool> {
    let b = body.to_ascii_lowercase();
    let n = name.to_ascii_lowercase();
    if b.ends_with("_r") || n.contains("right") || n == "r" {
        Some(true)
    } else if b.ends_with("_l") || n.contains("left") || n == "l" {
        Some(false)
    } else {
        None
    }
}

/// The ground reactions of a job (force and centre of pressure of each
/// external force given in ground) and the heel strikes of each foot.
fn ground_reactions(files: &crate::trial_input::TrialFiles) -> (Vec<ForceFrames>, Vec<f64>, Vec<f64>) {
    let mut forces = Vec::new();
    let (mut right, mut left) = (Vec::new(), Vec::new());
    let Some(xml) = &files.external_loads else { return (forces, right, left) };
    let Ok(spec) = sinew_io::external_loads::read(xml) else { return (forces, right, left) };
    let data = match &files.grf {
        Some(g) => sinew_io::storage::read(g).ok(),
        None => sinew_io::external_loads::read_data(&spec, xml.parent().unwrap_or(Path::new("."))).ok(),
    };
    let Some(data) = data else { return (forces, right, left) };
    for f in spec.forces.iter().filter(|f| f.enabled && f.force_expressed_in_body == "ground" && f.point_expressed_in_body == "ground") {
        let (Some(fi), Some(pi)) = (&f.force_identifier, &f.point_identifier) else { continue };
        let fc = sinew_io::external_loads::columns_for_identifier(&data, fi);
        let pc = sinew_io::external_loads::columns_for_identifier(&data, pi);
        if fc.len() < 3 || pc.len() < 3 {
            continue;
        }
        let v = |r: &Vec<f64>, c: &[usize]| Vector3::new(r[c[0]], r[c[1]], r[c[2]]);
        let ff = ForceFrames {
            name: f.name.clone(),
            times_s: data.time_s.clone(),
            force_n: data.data.iter().map(|r| v(r, &fc)).collect(),
            point_m: data.data.iter().map(|r| v(r, &pc)).collect(),
        };
        let fy: Vec<f64> = ff.force_n.iter().map(|x| x.y).collect();
        match side(&f.applied_to_body, &f.name) {
            Some(true) => right = sinew_id::comparison::heel_strikes(&data.time_s, &fy, HEEL_STRIKE_N),
            Some(false) => left = sinew_id::comparison::heel_strikes(&data.time_s, &fy, HEEL_STRIKE_N),
            None => {}
        }
        forces.push(ff);
    }
    (forces, right, left)
}

/// Everything the report shows of one finished job.
pub fn job_report(job: &Job, dir: &Path, entry: &ModelEntry, th: &QualityThresholds) -> Result<JobReport, PipelineError> {
    let ModelEntry { model, meshes, mesh_notes } = entry;
    let stem = &job.trial;
    let condition = job.condition.clone().unwrap_or_else(|| "default".into());
    let mut r = JobReport {
        id: job.name.clone(),
        trial: job.trial.clone(),
        condition,
        group: job.model_name.clone(),
        body_mass_kg: model.total_mass_kg(),
        checks: Vec::new(),
        ..Default::default()
    };
    let is_rot = |l: &str| model.coordinate_index(l).map(|c| model.coordinates()[c].motion_type == MotionType::Rotational).unwrap_or(false);
    // Coordinates: the IK output, else the job's coordinates file.
    let ik_path = dir.join(format!("{stem}_ik.mot"));
    let q_path = if ik_path.exists() { Some(ik_path) } else { job.coordinates.clone() };
    let q_table = q_path.as_ref().and_then(|p| read_opt(p).map(|t| (t, p.clone())));
    let mut curves = Vec::new();
    if let Some((t, _)) = &q_table {
        let deg = if t.assumed_in_degrees() { 1.0 } else { 180.0 / std::f64::consts::PI };
        let cols: Vec<(usize, String)> = t.labels.iter().enumerate().filter(|(_, l)| is_rot(l)).map(|(j, l)| (j, l.clone())).collect();
        let angles = table(t, &cols, deg);
        curves.push(CurveInput { title: "joint angles".into(), unit: "deg".into(), table: angles.clone() });
        r.angles_deg = Some(angles);
    }
    if let Some(t) = read_opt(&dir.join(format!("{stem}_id.sto"))) {
        let cols: Vec<(usize, String)> = t
            .labels
            .iter()
            .enumerate()
            .filter_map(|(j, l)| l.strip_suffix("_moment").filter(|c| is_rot(c) && !is_root_coordinate(model, c)).map(|c| (j, c.to_string())))
            .collect();
        let moments = table(&t, &cols, 1.0);
        curves.push(CurveInput { title: "joint moments".into(), unit: "N·m".into(), table: moments.clone() });
        r.moments_nm = Some(moments);
        // Pelvis residual force: the root joint's translational coordinates.
        let res: Vec<usize> =
            t.labels.iter().enumerate().filter(|(_, l)| l.strip_suffix("_force").is_some_and(|c| is_root_coordinate(model, c))).map(|(j, _)| j).collect();
        if !res.is_empty() {
            let payload_kg: f64 = job.payloads.iter().map(|p| p.mass_kg).sum();
            let weight = (model.total_mass_kg() + payload_kg) * model.gravity().norm();
            let mag: Vec<f64> = t.data.iter().map(|row| res.iter().map(|&j| row[j] * row[j]).sum::<f64>().sqrt()).collect();
            r.checks.push("pelvis residual force".into());
            r.flags.extend(quality::residual_force(&job.name, &t.time_s, &mag, weight, th));
        }
    }
    let is_muscle = |l: &str| model.forces().iter().any(|f| f.name == l && f.type_name.contains("Muscle"));
    let mut activations = None;
    if let Some(t) = read_opt(&dir.join(format!("{stem}_StaticOptimization_activation.sto"))) {
        let cols: Vec<(usize, String)> = t.labels.iter().enumerate().filter(|(_, l)| is_muscle(l)).map(|(j, l)| (j, l.clone())).collect();
        let a = table(&t, &cols, 1.0);
        curves.push(CurveInput { title: "muscle activations".into(), unit: String::new(), table: a.clone() });
        activations = Some(a);
    }
    if let Some(t) = read_opt(&dir.join(format!("{stem}_StaticOptimization_force.sto"))) {
        let cols: Vec<(usize, String)> = t.labels.iter().enumerate().filter(|(_, l)| is_muscle(l)).map(|(j, l)| (j, l.clone())).collect();
        r.muscle_forces_n = Some(table(&t, &cols, 1.0));
    }
    if let Ok(text) = std::fs::read_to_string(dir.join(format!("{stem}_StaticOptimization_diagnostics.csv"))) {
        let mut times = Vec::new();
        let mut unmet = Vec::new();
        for line in text.lines().skip(1) {
            let f: Vec<&str> = line.splitn(4, ',').collect();
            if let (Some(t), Some(u)) = (f.first().and_then(|t| t.parse::<f64>().ok()), f.get(3)) {
                times.push(t);
                unmet.push(u.to_string());
            }
        }
        r.checks.push("SO demand".into());
        r.flags.extend(quality::unmet_demand(&job.name, &times, &unmet));
    }
    if let Some(t) = read_opt(&dir.join(format!("{stem}_ik_marker_errors.sto")))
        && let Some(j) = t.column("marker_error_RMS")
    {
        let rms: Vec<f64> = t.data.iter().map(|row| row[j]).collect();
        r.checks.push("marker RMS".into());
        r.flags.extend(quality::marker_rms(&job.name, &t.time_s, &rms, th));
        curves.push(CurveInput {
            title: "marker RMS error".into(),
            unit: "mm".into(),
            table: Table { times_s: t.time_s.clone(), names: vec!["RMS".into()], rows: rms.iter().map(|v| vec![v * 1e3]).collect() },
        });
    }
    // The files the stages read (a C3D trial's converted ones in `dir`).
    let files = crate::trial_input::stage_files(job, dir);
    let (forces, right, left) = ground_reactions(&files);
    r.strikes_right_s = right;
    r.strikes_left_s = left;
    // The scene.
    if let Some((t, p)) = &q_table {
        let motion = sinew_io::motion::motion_from_table(model, t, p)?;
        let experimental_markers = files.markers.as_ref().and_then(|m| sinew_io::markers::read_any(m).ok()).map(|m| MarkerFrames {
            times_s: m.times_s,
            names: m.marker_names,
            positions_m: m.positions_m,
        });
        let capture = Capture {
            id: job.name.clone(),
            title: match &job.condition {
                Some(c) => format!("{} ({c})", job.trial),
                None => job.trial.clone(),
            },
            times_s: motion.time_s,
            q: motion.q,
            meshes: meshes.clone(),
            experimental_markers,
            activations,
            forces,
            curves,
        };
        let mut scene = sinew_viewer::capture::capture(model, &capture)?;
        scene.notes.extend(mesh_notes.iter().cloned());
        r.scene = Some(sinew_viewer::encode::EncodedScene::new(&scene));
    }
    Ok(r)
}

/// A coordinate of the joint that attaches the model to ground when that
/// joint moves freely in translation (its residuals are the "pelvis"
/// residuals).
fn is_root_coordinate(model: &Model, name: &str) -> bool {
    let Some(c) = model.coordinate_index(name) else { return false };
    let j = &model.joints()[model.coordinates()[c].joint];
    let translates = j.coordinates.iter().any(|&k| model.coordinates()[k].motion_type == MotionType::Translational);
    model.parent_joint(BodyIndex::GROUND).is_none() && j.parent == BodyIndex::GROUND && translates
}
