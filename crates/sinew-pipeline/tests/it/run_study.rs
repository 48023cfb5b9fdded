//! A whole study as one library call (no subprocess): `run_study` on the
//! arm26 elbow movement through ID and SO, in process. The job's files must
//! hold the numbers of the stage tools called directly on the same inputs
//! (`sinew so --setup` runs `sinew_so::setup`), and its SO must match
//! OpenSim 4.6's StaticOptimization within OpenSim's own regression
//! tolerance (column RMS ≤ 0.025 activation, ≤ 2.5 N force).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use sinew_pipeline::batch::Outcome;
use sinew_pipeline::study::Study;
use sinew_pipeline::{JobEvent, RunOptions, run_study};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn column_rms(got: &sinew_io::storage::StorageTable, want: &sinew_io::storage::StorageTable) -> f64 {
    let mut worst: f64 = 0.0;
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
        worst = worst.max((s / n as f64).sqrt());
    }
    worst
}

#[test]
fn study_runs_as_a_library_call_with_the_stage_tools_numbers() {
    let dir = std::env::temp_dir().join(format!("sinew-run-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let root = repo();
    let model = root.join("tests/data/models/arm26/arm26.osim");
    let coords = root.join("tests/data/id/arm26/arm26_InverseKinematics_os46.mot");
    let text = format!(
        "name = \"lib\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"id\", \"so\"]\nlowpass_hz = 6.0\ntime = [0.0, 1.0]\n[models.arm]\nfile = \"{}\"\n[[trials]]\nname = \"elbow\"\nmodel = \"arm\"\ncoordinates = \"{}\"\n",
        model.display(),
        coords.display()
    );
    let file = dir.join("lib.toml");
    std::fs::write(&file, &text).unwrap();
    let study = Study::load(&file).unwrap();
    let events = Mutex::new(Vec::new());
    let progress = |e: JobEvent<'_>| match e {
        JobEvent::RunStarted { jobs, .. } => events.lock().unwrap().push(format!("run {}", jobs.len())),
        JobEvent::JobStarted { job } => events.lock().unwrap().push(format!("start {}", job.name)),
        JobEvent::JobFinished { outcome, done, total } => {
            events.lock().unwrap().push(format!("done {} {done}/{total} {}", outcome.job.name, matches!(outcome.outcome, Outcome::Done(_))))
        }
        _ => {}
    };
    let r = run_study(&study, &RunOptions { progress: Some(&progress), ..Default::default() }).unwrap();
    assert_eq!(*events.lock().unwrap(), ["run 1", "start elbow", "done elbow 1/1 true"]);
    assert_eq!(r.failed().count(), 0, "{:?}", r.outcomes);
    assert!(r.summary_csv.exists() && r.report.exists());
    let job_dir = &r.outcomes[0].dir;

    // ID: the tool on the same inputs.
    let m = sinew_io::osim::load(&model).unwrap();
    let q = sinew_io::storage::read(&coords).unwrap();
    let prep = sinew_id::preprocess::PrepOptions { lowpass_hz: Some(6.0), time_range_s: [0.0, 1.0], ..Default::default() };
    let id_opts = sinew_id::tool::IdOptions { prep: prep.clone(), forces_to_exclude: vec!["Muscles".into()], ..Default::default() };
    let id = sinew_id::tool::run(&m, &q, None, &id_opts).unwrap().to_storage();
    let id_job = sinew_io::storage::read(&job_dir.join("elbow_id.sto")).unwrap();
    assert_eq!(id_job.labels, id.labels);
    assert_eq!(id_job.time_s.len(), id.time_s.len());
    for (a, b) in id_job.data.iter().flatten().zip(id.data.iter().flatten()) {
        assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "ID {a} vs {b}");
    }

    // SO: the setup path of `sinew so --setup` on the same model, motion,
    // filter and time range.
    let setup = sinew_io::so_setup::read(&root.join("tests/data/so/arm26/setup_SO.xml")).unwrap();
    let so = sinew_pipeline::tools::load_so_setup(&setup, false, false).unwrap().run().unwrap();
    let act_job = sinew_io::storage::read(&job_dir.join("elbow_StaticOptimization_activation.sto")).unwrap();
    let act_tool = so.activation_table();
    assert_eq!(act_job.labels, act_tool.labels);
    assert_eq!(act_job.time_s, act_tool.time_s);
    let worst = act_job.data.iter().flatten().zip(act_tool.data.iter().flatten()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-9, "study SO vs `sinew so --setup`: activations differ by {worst:e}");

    // And OpenSim 4.6 on the same inputs.
    let want_a = sinew_io::storage::read(&root.join("tests/data/so/arm26/opensim46_activation.sto")).unwrap();
    let want_f = sinew_io::storage::read(&root.join("tests/data/so/arm26/opensim46_force.sto")).unwrap();
    let force_job = sinew_io::storage::read(&job_dir.join("elbow_StaticOptimization_force.sto")).unwrap();
    let (ra, rf) = (column_rms(&act_job, &want_a), column_rms(&force_job, &want_f));
    eprintln!("study SO vs OpenSim 4.6: worst activation RMS {ra:.2e}, worst force RMS {rf:.3} N");
    assert!(ra <= 0.025, "activation RMS {ra}");
    assert!(rf <= 2.5, "force RMS {rf} N");
    let _ = std::fs::remove_dir_all(&dir);
}
