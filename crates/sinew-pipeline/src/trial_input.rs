//! A trial's input files as the stages read them: its own `.trc`, `.mot`
//! and ExternalLoads files, or a `.c3d` file converted at the file edge.
//!
//! A C3D trial (`c3d = "walk.c3d"`, see [`crate::study`]) gives markers and
//! force plates in one file. Before the stages run, the job reads it
//! (lengths from `POINT:UNITS` to metres, moments to N·m, see
//! [`sinew_io::c3d`]), rotates the lab frame into OpenSim's
//! (`lab_to_opensim`, the syntax of `sinew c3d convert --rotate`, see
//! [`sinew_io::frame::Rotation`]) and writes into the job's folder what
//! `sinew c3d convert FILE --rotate R` would write:
//!
//! * `<trial>.trc`: the markers, in the file's `POINT:UNITS`;
//! * `<trial>_grf.mot`: the plates' ground reactions at the analog rate
//!   (`<n>_ground_force_v{x,y,z}` N, `<n>_ground_force_p{x,y,z}` m,
//!   `<n>_ground_torque_{x,y,z}` N·m; COP at the plate centre and zero
//!   torque while `|F_vertical| < min_vertical_force_n`);
//! * `<trial>_grf.xml`: the ExternalLoads applying them, built from
//!   `force_plates` (plate `n` → ExternalForce `plate<n>` on its body, in
//!   ground) or the trial's `external_loads` file with its `<datafile>`
//!   set to `<trial>_grf.mot`.
//!
//! The stages then read those files (the manifest lists them among the
//! job's outputs and the `.c3d` among its inputs), so a job on a `.c3d`
//! equals the same study run on the converted files byte for byte, and
//! what the stages used opens in OpenSim as it is.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sinew_io::external_loads::{ExternalForceSpec, ExternalLoadsSpec, columns_for_identifier};
use sinew_io::frame::Rotation;
use sinew_io::storage::StorageTable;
use sinew_io::trc::MarkerTable;

use crate::PipelineError;
use crate::study::{Defaults, Job, TrialSpec};

/// Which body one force plate loads (`force_plates = [{ plate = 1, body =
/// "calcn_r" }]`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateLoad {
    /// 1-based plate number, in `FORCE_PLATFORM` order.
    pub plate: usize,
    /// The model body the plate's ground reaction is applied to.
    pub body: String,
}

/// A job's C3D input: the file and how to read it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct C3dInput {
    pub file: PathBuf,
    /// The study file that gives the trial (errors in `force_plates` name
    /// it).
    #[serde(default)]
    pub study_file: PathBuf,
    /// Rotation of the lab frame into OpenSim's (`x:-90` for a Z-up lab);
    /// `None`: the lab frame is used as it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lab_to_opensim: Option<String>,
    /// Plate → body; empty when the trial's `external_loads` file says it
    /// (or nothing does).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub force_plates: Vec<PlateLoad>,
    /// Vertical force below which a plate counts as unloaded, N.
    pub min_vertical_force_n: f64,
    /// The ground reactions come from the plates (false when the trial
    /// gives its own `grf` file: then only the markers are read).
    pub loads_from_plates: bool,
    /// The markers come from the C3D file (false for `grf = "x.c3d"` with
    /// `markers = "x.trc"`: then only the plates are read).
    pub markers_from_c3d: bool,
}

/// The default plate unloaded threshold, N (as `sinew c3d convert`).
pub const DEFAULT_MIN_VERTICAL_FORCE_N: f64 = 20.0;

fn is_c3d(p: &Path) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case("c3d"))
}

/// Check a `lab_to_opensim` value (`what` names the setting in errors).
pub fn parse_rotation(spec: &str, what: &str) -> Result<Rotation, String> {
    Rotation::parse(spec, what).map_err(|e| e.to_string())
}

/// True when `p` names a C3D file (by its extension).
pub fn is_c3d_path(p: &Path) -> bool {
    is_c3d(p)
}

/// The C3D input of a trial, with paths resolved by `rel`: from `c3d`, from
/// `markers` when that names a `.c3d` file (markers and plates), or from
/// `grf` when that does (its plates only; the markers from `markers`).
/// `Ok(None)` for a trial without one (then the C3D keys are refused).
pub fn c3d_input(t: &TrialSpec, defaults: &Defaults, study_file: &Path, rel: &dyn Fn(&Path) -> PathBuf) -> Result<Option<C3dInput>, String> {
    let name = &t.name;
    if t.c3d.is_some() && t.markers.is_some() {
        return Err(format!("trial '{name}' gives both c3d and markers; the c3d file supplies the markers: remove markers"));
    }
    let markers_c3d = t.c3d.as_deref().or(t.markers.as_deref().filter(|p| is_c3d(p)));
    let grf_c3d = t.grf.as_deref().filter(|p| is_c3d(p));
    if let (Some(m), Some(g)) = (markers_c3d, grf_c3d)
        && rel(m) != rel(g)
    {
        return Err(format!(
            "trial '{name}' takes its markers from {} and its ground reactions from another C3D file, {}; one C3D file gives both (c3d = \"…\"), or give the markers as a .trc",
            m.display(),
            g.display()
        ));
    }
    // The ground reactions come from the C3D file unless `grf` names
    // another (OpenSim storage) file.
    let grf_own = t.grf.is_some() && grf_c3d.is_none();
    let Some(file) = markers_c3d.or(grf_c3d) else {
        for (key, given) in [
            ("force_plates", t.force_plates.is_some()),
            ("lab_to_opensim", t.lab_to_opensim.is_some()),
            ("min_vertical_force_n", t.min_vertical_force_n.is_some()),
        ] {
            if given {
                return Err(format!(
                    "trial '{name}': {key} applies to a C3D file, and the trial has none; give c3d = \"walk.c3d\" (.trc and .mot files must already be in OpenSim's frame: `sinew c3d convert --rotate`)"
                ));
            }
        }
        return Ok(None);
    };
    if t.force_plates.is_some() && t.external_loads.is_some() {
        return Err(format!("trial '{name}' gives both force_plates and external_loads; say which body each plate loads in one of them"));
    }
    if t.force_plates.is_some() && grf_own {
        return Err(format!("trial '{name}' gives both force_plates and grf; force_plates applies the C3D file's plates: remove grf"));
    }
    let lab_to_opensim = t.lab_to_opensim.clone().or_else(|| defaults.lab_to_opensim.clone());
    if let Some(r) = &lab_to_opensim {
        let what = if t.lab_to_opensim.is_some() { format!("trial '{name}' lab_to_opensim") } else { "[defaults] lab_to_opensim".into() };
        parse_rotation(r, &what)?;
    }
    let force_plates = t.force_plates.clone().unwrap_or_default();
    let mut seen = std::collections::BTreeSet::new();
    for p in &force_plates {
        if p.plate == 0 {
            return Err(format!("trial '{name}': force_plates plate = 0; plates are numbered from 1 in FORCE_PLATFORM order"));
        }
        if !seen.insert(p.plate) {
            return Err(format!("trial '{name}': force_plates lists plate {} twice", p.plate));
        }
        if p.body.trim().is_empty() {
            return Err(format!("trial '{name}': force_plates plate {} has an empty body name", p.plate));
        }
    }
    let min_vertical_force_n = t.min_vertical_force_n.unwrap_or(defaults.min_vertical_force_n);
    if !(min_vertical_force_n.is_finite() && min_vertical_force_n >= 0.0) {
        return Err(format!("trial '{name}': min_vertical_force_n = {min_vertical_force_n}: expected a force ≥ 0 N"));
    }
    Ok(Some(C3dInput {
        file: rel(file),
        study_file: study_file.to_path_buf(),
        lab_to_opensim,
        force_plates,
        min_vertical_force_n,
        loads_from_plates: !grf_own,
        markers_from_c3d: markers_c3d.is_some(),
    }))
}

/// A C3D file as a job uses it: markers and ground reactions in OpenSim's
/// frame, and the ExternalLoads applying the plates.
#[derive(Debug, Clone)]
pub struct C3dData {
    pub markers: MarkerTable,
    /// The plates' ground reactions (`None` without plates, or when the
    /// trial's own `grf` file is used).
    pub grf: Option<StorageTable>,
    pub n_plates: usize,
    /// Which body each plate loads (`None` when neither `force_plates` nor
    /// `external_loads` says). Its `datafile` is `<trial>_grf.mot`.
    pub loads: Option<ExternalLoadsSpec>,
}

/// `<trial>_grf.mot`: the name of the job's ground-reaction file.
pub fn grf_file_name(job: &Job) -> String {
    format!("{}_grf.mot", job.trial)
}

/// Read the job's C3D file: markers (m) and plates, rotated into OpenSim's
/// frame, and the plate → body assignment checked against the plates the
/// file has. Errors name the C3D file (or the ExternalLoads file and line,
/// or the study file and trial for `force_plates`) and the element.
pub fn read_c3d(job: &Job, c: &C3dInput) -> Result<C3dData, PipelineError> {
    let rotation = c.lab_to_opensim.as_deref().map(|r| Rotation::parse(r, "lab_to_opensim")).transpose()?;
    let trial = sinew_io::c3d::read(&c.file)?;
    let mut markers = trial.markers.clone();
    if let Some(r) = &rotation {
        r.apply_to_markers(&mut markers);
    }
    markers.header.path_file_type = format!("PathFileType\t4\t(X/Y/Z)\t{}.trc", job.trial);
    let n_plates = trial.plates.len();
    let numbers = || trial.plates.iter().map(|p| p.number.to_string()).collect::<Vec<_>>().join(", ");
    let study = |msg: String| PipelineError::Study { file: c.study_file.clone(), msg: format!("trial '{}': {msg}", job.trial) };
    for p in &c.force_plates {
        if n_plates == 0 {
            return Err(study(format!(
                "force_plates names plate {} but {} has no force plates (FORCE_PLATFORM:USED is 0 or absent)",
                p.plate,
                c.file.display()
            )));
        }
        if !trial.plates.iter().any(|q| q.number == p.plate) {
            return Err(study(format!("force_plates names plate {} but {} has {n_plates} force plate(s), numbered {}", p.plate, c.file.display(), numbers())));
        }
    }
    if !c.loads_from_plates || n_plates == 0 {
        if c.loads_from_plates
            && let Some(el) = &job.external_loads
        {
            return Err(PipelineError::Input {
                file: el.clone(),
                msg: format!("applies force plates, but the trial's C3D file {} has none (FORCE_PLATFORM:USED is 0 or absent)", c.file.display()),
            });
        }
        return Ok(C3dData { markers, grf: None, n_plates, loads: None });
    }
    let mut grf = sinew_io::c3d::grf_table(&trial, &format!("{}_grf", job.trial), c.min_vertical_force_n);
    if let Some(r) = &rotation {
        r.apply_to_table(&mut grf);
    }
    let datafile = grf_file_name(job);
    let loads = if !c.force_plates.is_empty() {
        let forces = c
            .force_plates
            .iter()
            .map(|p| ExternalForceSpec {
                name: format!("plate{}", p.plate),
                enabled: true,
                applied_to_body: p.body.clone(),
                force_expressed_in_body: "ground".into(),
                point_expressed_in_body: "ground".into(),
                force_identifier: Some(format!("{}_ground_force_v", p.plate)),
                point_identifier: Some(format!("{}_ground_force_p", p.plate)),
                torque_identifier: Some(format!("{}_ground_torque_", p.plate)),
                data_source_name: None,
                line: 0,
            })
            .collect();
        Some(ExternalLoadsSpec { path: c.file.clone(), name: "externalloads".into(), forces, datafile, legacy_kinematics_file: None })
    } else if let Some(el) = &job.external_loads {
        let mut spec = sinew_io::external_loads::read(el)?;
        for f in spec.forces.iter().filter(|f| f.enabled) {
            for (tag, id) in [("force_identifier", &f.force_identifier), ("point_identifier", &f.point_identifier), ("torque_identifier", &f.torque_identifier)]
            {
                if let Some(id) = id
                    && columns_for_identifier(&grf, id).len() != 3
                {
                    return Err(PipelineError::Input {
                        file: el.clone(),
                        msg: format!(
                            "line {}: ExternalForce '{}' {tag} '{id}' names no x/y/z columns of the ground reactions of {}, which has {n_plates} force plate(s), numbered {} (columns <n>_ground_force_v, <n>_ground_force_p, <n>_ground_torque_)",
                            f.line,
                            f.name,
                            c.file.display(),
                            numbers()
                        ),
                    });
                }
            }
        }
        spec.datafile = datafile;
        Some(spec)
    } else {
        None
    };
    Ok(C3dData { markers, grf: Some(grf), n_plates, loads })
}

/// The files the job's stages read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrialFiles {
    pub markers: Option<PathBuf>,
    pub grf: Option<PathBuf>,
    pub external_loads: Option<PathBuf>,
}

/// The files a job's stages read, as they are in its folder `dir` once it
/// has run (for a C3D trial, those [`prepare`] wrote; a file its C3D file
/// gave no data for is named but absent).
pub fn stage_files(job: &Job, dir: &Path) -> TrialFiles {
    let own = TrialFiles { markers: job.markers.clone(), grf: job.grf.clone(), external_loads: job.external_loads.clone() };
    let Some(c) = &job.c3d else { return own };
    let markers = if c.markers_from_c3d { Some(dir.join(format!("{}.trc", job.trial))) } else { own.markers.clone() };
    if !c.loads_from_plates {
        return TrialFiles { markers, ..own };
    }
    TrialFiles { markers, grf: Some(dir.join(grf_file_name(job))), external_loads: Some(dir.join(format!("{}_grf.xml", job.trial))) }
}

/// The job's input files for its stages: its own, or, for a C3D trial, the
/// `.trc`, `_grf.mot` and `_grf.xml` converted from it into `out` (see the
/// module docs).
pub fn prepare(job: &Job, out: &Path) -> Result<TrialFiles, PipelineError> {
    let Some(c) = &job.c3d else {
        return Ok(TrialFiles { markers: job.markers.clone(), grf: job.grf.clone(), external_loads: job.external_loads.clone() });
    };
    let data = read_c3d(job, c)?;
    let mut files = TrialFiles { markers: job.markers.clone(), grf: job.grf.clone(), external_loads: job.external_loads.clone() };
    if c.markers_from_c3d {
        let trc = out.join(format!("{}.trc", job.trial));
        sinew_io::trc::write(&trc, &data.markers, data.markers.header.units)?;
        files.markers = Some(trc);
    }
    if c.loads_from_plates {
        files.external_loads = None;
        if let Some(g) = &data.grf {
            let mot = out.join(grf_file_name(job));
            sinew_io::storage::write(&mot, g)?;
            files.grf = Some(mot);
        }
        if let Some(spec) = &data.loads {
            let xml = out.join(format!("{}_grf.xml", job.trial));
            sinew_io::write_atomic(&xml, crate::outputs::external_loads_xml(spec).as_bytes())?;
            files.external_loads = Some(xml);
        }
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(extra: &str) -> TrialSpec {
        toml::from_str(&format!("name = \"walk\"\nmodel = \"m\"\n{extra}")).unwrap()
    }

    fn input(extra: &str) -> Result<Option<C3dInput>, String> {
        c3d_input(&trial(extra), &Defaults::default(), Path::new("/d/s.toml"), &|p: &Path| Path::new("/d").join(p))
    }

    #[test]
    fn c3d_keys() {
        let c = input("c3d = \"w.c3d\"\nlab_to_opensim = \"x:-90\"\nforce_plates = [{ plate = 1, body = \"calcn_r\" }]").unwrap().unwrap();
        assert_eq!(c.file, Path::new("/d/w.c3d"));
        assert_eq!(c.lab_to_opensim.as_deref(), Some("x:-90"));
        assert_eq!(c.force_plates, vec![PlateLoad { plate: 1, body: "calcn_r".into() }]);
        assert_eq!(c.min_vertical_force_n, DEFAULT_MIN_VERTICAL_FORCE_N);
        assert!(c.loads_from_plates);
        // `markers` naming a .c3d is the same input; with `grf` only its markers are used.
        let c = input("markers = \"w.C3D\"\ngrf = \"g.mot\"").unwrap().unwrap();
        assert_eq!(c.file, Path::new("/d/w.C3D"));
        assert!(!c.loads_from_plates && c.markers_from_c3d);
        // `grf` naming a .c3d: its plates, the markers from the .trc.
        let c = input("markers = \"w.trc\"\ngrf = \"w.c3d\"\nforce_plates = [{ plate = 2, body = \"calcn_l\" }]").unwrap().unwrap();
        assert_eq!(c.file, Path::new("/d/w.c3d"));
        assert!(c.loads_from_plates && !c.markers_from_c3d);
        let c = input("c3d = \"w.c3d\"\ngrf = \"w.c3d\"").unwrap().unwrap();
        assert!(c.loads_from_plates && c.markers_from_c3d);
        assert_eq!(input("markers = \"w.trc\"").unwrap(), None);
        // The study's default rotation, the trial's own winning.
        let d = Defaults { lab_to_opensim: Some("x:-90".into()), ..Defaults::default() };
        let c = c3d_input(&trial("c3d = \"w.c3d\""), &d, Path::new("s.toml"), &|p: &Path| p.to_path_buf()).unwrap().unwrap();
        assert_eq!(c.lab_to_opensim.as_deref(), Some("x:-90"));
        let c = c3d_input(&trial("c3d = \"w.c3d\"\nlab_to_opensim = \"\""), &d, Path::new("s.toml"), &|p: &Path| p.to_path_buf()).unwrap().unwrap();
        assert_eq!(c.lab_to_opensim.as_deref(), Some(""));
    }

    #[test]
    fn bad_c3d_keys_name_the_trial_and_key() {
        for (extra, want) in [
            ("c3d = \"w.c3d\"\nmarkers = \"w.trc\"", "both c3d and markers"),
            ("c3d = \"w.c3d\"\nlab_to_opensim = \"q:90\"", "trial 'walk' lab_to_opensim: 'q:90': axis 'q'"),
            ("c3d = \"w.c3d\"\nlab_to_opensim = \"x-90\"", "AXIS:DEGREES"),
            ("c3d = \"w.c3d\"\nforce_plates = [{ plate = 0, body = \"b\" }]", "plate = 0"),
            ("c3d = \"w.c3d\"\nforce_plates = [{ plate = 2, body = \"b\" }, { plate = 2, body = \"c\" }]", "plate 2 twice"),
            ("c3d = \"w.c3d\"\nforce_plates = [{ plate = 1, body = \"b\" }]\nexternal_loads = \"e.xml\"", "both force_plates and external_loads"),
            ("c3d = \"w.c3d\"\nforce_plates = [{ plate = 1, body = \"b\" }]\ngrf = \"g.mot\"", "both force_plates and grf"),
            ("markers = \"a.c3d\"\ngrf = \"b.c3d\"", "another C3D file, b.c3d"),
            ("c3d = \"w.c3d\"\nmin_vertical_force_n = -1.0", "min_vertical_force_n = -1"),
            ("markers = \"w.trc\"\nlab_to_opensim = \"x:-90\"", "lab_to_opensim applies to a C3D file"),
            ("markers = \"w.trc\"\nforce_plates = [{ plate = 1, body = \"b\" }]", "force_plates applies to a C3D file"),
        ] {
            let e = input(extra).unwrap_err();
            assert!(e.contains(want), "{extra}: {e}");
        }
        assert!(toml::from_str::<TrialSpec>("name = \"w\"\nmodel = \"m\"\nforce_plates = [{ plate = 1, bdy = \"b\" }]").is_err());
    }
}
