//! Every stage of a study job sees the same inputs as the stage tools: a
//! study's IK honours the coordinate tasks of its `ik_tasks` setup exactly
//! as `sinew ik --setup` does; with `estimate_loaded_grf`, SO takes the
//! loaded ground reactions ID applied.

use std::path::{Path, PathBuf};
use std::process::Command;

use sinew_pipeline::study::Study;
use sinew_pipeline::{RunOptions, run_study};

use crate::common;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-consistency-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_in_process(dir: &Path, text: &str) -> sinew_pipeline::StudyResult {
    let file = dir.join("study.toml");
    std::fs::write(&file, text).unwrap();
    let study = Study::load(&file).unwrap();
    let r = run_study(&study, &RunOptions::default()).unwrap();
    assert_eq!(r.failed().count(), 0, "{:?}", r.outcomes.iter().map(|o| &o.outcome).collect::<Vec<_>>());
    r
}

#[test]
fn study_ik_with_coordinate_tasks_equals_ik_setup() {
    let dir = scratch("ik");
    let setup = root().join("tests/data/ik/gait2392/gait2392_Setup_IK.xml");
    let s = sinew_io::ik_setup::read(&setup).unwrap();
    assert!(s.tasks.coordinate_tasks.iter().filter(|t| t.apply).count() >= 2, "the setup has coordinate tasks");
    // `sinew ik --setup`.
    let cli_out = dir.join("cli_ik.mot");
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["ik", "--setup"])
        .arg(&setup)
        .arg("--out")
        .arg(&cli_out)
        .arg("--results-dir")
        .arg(&dir)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The same setup as a study's ik_tasks.
    let [t0, t1] = s.time_range_s;
    let text = format!(
        "name = \"ik\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"ik\"]\ntime = [{t0}, {t1}]\n[models.m]\nfile = \"{}\"\nik_tasks = \"{}\"\n[[trials]]\nname = \"walk\"\nmodel = \"m\"\nmarkers = \"{}\"\n",
        s.model_file.as_ref().unwrap().display(),
        setup.display(),
        s.marker_file.as_ref().unwrap().display()
    );
    let r = run_in_process(&dir, &text);
    let study_q = sinew_io::storage::read(&r.outcomes[0].dir.join("walk_ik.mot")).unwrap();
    let cli_q = sinew_io::storage::read(&cli_out).unwrap();
    assert_eq!(study_q.labels, cli_q.labels);
    assert_eq!(study_q.time_s, cli_q.time_s);
    assert_eq!(study_q.data, cli_q.data, "study IK and `sinew ik --setup` agree to the last bit");
    // Without the coordinate tasks the answer is different (the tasks count).
    let mut no_coord = s.tasks.clone();
    no_coord.coordinate_tasks.clear();
    let model = sinew_io::osim::load(s.model_file.as_ref().unwrap()).unwrap();
    let (mt, ct) = sinew_pipeline::tools::ik_tasks(&model, &no_coord, None).unwrap();
    assert!(ct.is_empty());
    let markers = sinew_io::trc::read(s.marker_file.as_ref().unwrap()).unwrap();
    let problem = sinew_ik::IkProblem::new(&model, &markers.marker_names, &mt, &ct, sinew_ik::IkOptions::default()).unwrap();
    let range = sinew_ik::frame_range(&markers.times_s, t0, t1).unwrap();
    let without = sinew_ik::solve_trial(&model, &problem, &markers.times_s, &markers.positions_m, range, false).unwrap();
    let j = model.coordinate_index("lumbar_rotation").unwrap();
    let c = study_q.column("lumbar_rotation").unwrap();
    let most = without.q.iter().zip(&study_q.data).map(|(a, b)| (a[j].to_degrees() - b[c]).abs()).fold(0.0, f64::max);
    eprintln!("lumbar_rotation with vs without its coordinate task: up to {most:.3} deg apart");
    assert!(most > 1e-3, "the coordinate task changes lumbar_rotation ({most} deg)");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Column RMS of `got` against `want` over the frames they share (times
/// within 1e-6 s), worst column; only columns of `want` that `got` has.
fn worst_column_rms(got: &sinew_io::storage::StorageTable, want: &sinew_io::storage::StorageTable) -> (String, f64) {
    let mut worst = (String::new(), 0.0);
    for (j, label) in want.labels.iter().enumerate() {
        let Some(i) = got.column(label) else { continue };
        let (mut s, mut n) = (0.0, 0usize);
        for (r, t) in want.time_s.iter().enumerate() {
            if let Some(f) = got.time_s.iter().position(|x| (x - t).abs() < 1e-6) {
                s += (got.data[f][i] - want.data[r][j]).powi(2);
                n += 1;
            }
        }
        assert!(n + 2 >= want.n_rows(), "{label}: only {n} of {} frames line up", want.n_rows());
        let v = (s / n as f64).sqrt();
        if v > worst.1 {
            worst = (label.clone(), v);
        }
    }
    worst
}

fn rms_of(t: &sinew_io::storage::StorageTable, col: &str) -> f64 {
    let j = t.column(col).unwrap_or_else(|| panic!("no column {col}"));
    (t.data.iter().map(|r| r[j] * r[j]).sum::<f64>() / t.n_rows() as f64).sqrt()
}

/// With `estimate_loaded_grf`, SO takes the loaded ground reactions ID
/// applied: the leg muscles work harder than unloaded, and the result is
/// OpenSim 4.6's SO given the same loaded GRF file (the payload welded to
/// the torso) within OpenSim's own regression tolerance (column RMS ≤ 0.025
/// activation, ≤ 2.5 N force; `so_golden.rs`). `SINEW_UPDATE_GOLDEN=1`
/// rewrites the loaded GRF files `tools/opensim_ref/loaded_so_ref.py` reads.
#[test]
fn loaded_so_takes_the_loaded_ground_reactions_of_id() {
    let dir = scratch("loaded");
    let d = root().join("tests/data");
    let text = format!(
        "name = \"loaded\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"id\", \"so\"]\nlowpass_hz = 6.0\ntime = [0.0, 2.5]\n\
         [models.gait]\nfile = \"{}\"\nactuators = \"{}\"\n\
         [conditions.unloaded]\n[conditions.backpack20]\npayloads = [{{ body = \"torso\", mass_kg = 20.0, com_m = [-0.15, 0.25, 0.0], inertia_kg_m2 = [0.25, 0.15, 0.3] }}]\nestimate_loaded_grf = true\n\
         [[trials]]\nname = \"walk\"\nmodel = \"gait\"\ncoordinates = \"{}\"\ngrf = \"{}\"\nexternal_loads = \"{}\"\nconditions = [\"unloaded\", \"backpack20\"]\n",
        d.join("models/gait10dof18musc/subject01.osim").display(),
        d.join("so/gait10dof18musc/gait10dof_Reserve_Actuators.xml").display(),
        d.join("id/gait10dof18musc/subject01_walk_IK_os46.mot").display(),
        d.join("id/gait10dof18musc/subject01_walk_grf.mot").display(),
        d.join("id/gait10dof18musc/subject01_walk_grf.xml").display(),
    );
    let r = run_in_process(&dir, &text);
    let job = |name: &str| r.outcomes.iter().find(|o| o.job.name == name).unwrap().dir.clone();
    let (unloaded, loaded) = (job("walk__unloaded"), job("walk__backpack20"));
    let force = |dir: &Path| sinew_io::storage::read(&dir.join("walk_StaticOptimization_force.sto")).unwrap();
    let (fu, fl) = (force(&unloaded), force(&loaded));
    for m in ["soleus_r", "vasti_r", "glut_max_r", "soleus_l", "vasti_l", "glut_max_l"] {
        let (a, b) = (rms_of(&fu, m), rms_of(&fl, m));
        eprintln!("{m}: RMS force unloaded {a:.1} N, with 20 kg {b:.1} N");
        assert!(b > 1.05 * a, "{m}: the loaded legs carry more ({b} vs {a} N)");
    }
    let grf = loaded.join("walk_loaded_grf.mot");
    assert!(grf.exists() && !unloaded.join("walk_loaded_grf.mot").exists());
    let refs = d.join("so/loaded");
    if common::update_golden() {
        std::fs::create_dir_all(&refs).unwrap();
        for f in ["walk_loaded_grf.mot", "walk_loaded_grf.xml"] {
            std::fs::copy(loaded.join(f), refs.join(f)).unwrap();
        }
    }
    // The GRF OpenSim was given is the one this run made.
    let (now, then) = (sinew_io::storage::read(&grf).unwrap(), sinew_io::storage::read(&refs.join("walk_loaded_grf.mot")).unwrap());
    assert_eq!(now.labels, then.labels);
    assert_eq!(now.time_s.len(), then.time_s.len());
    for (a, b) in now.data.iter().flatten().zip(then.data.iter().flatten()) {
        assert!((a - b).abs() <= 1e-6 * b.abs().max(1.0), "loaded GRF {a} vs the reference's {b}");
    }
    let act = sinew_io::storage::read(&loaded.join("walk_StaticOptimization_activation.sto")).unwrap();
    let want_a = sinew_io::storage::read(&refs.join("opensim46_loaded_activation.sto")).unwrap();
    let want_f = sinew_io::storage::read(&refs.join("opensim46_loaded_force.sto")).unwrap();
    let (wa, wf) = (worst_column_rms(&act, &want_a), worst_column_rms(&fl, &want_f));
    eprintln!("loaded SO vs OpenSim 4.6 on the same loaded GRF: worst activation RMS {:.2e} ({}), worst force RMS {:.3} N ({})", wa.1, wa.0, wf.1, wf.0);
    assert!(wa.1 <= 0.025, "activation RMS {} in {}", wa.1, wa.0);
    assert!(wf.1 <= 2.5, "force RMS {} N in {}", wf.1, wf.0);
    let _ = std::fs::remove_dir_all(&dir);
}
