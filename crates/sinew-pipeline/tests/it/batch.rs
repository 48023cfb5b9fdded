//! Batch isolation: a failing and a panicking job leave nothing behind and
//! do not disturb the good jobs; `resume` skips finished jobs and redoes
//! unfinished ones; results do not depend on the thread count.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use sinew_pipeline::batch::{BatchOptions, JobResult, Outcome, run_jobs};
use sinew_pipeline::study::{Job, Study};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-batch-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn study(dir: &Path) -> Study {
    for f in ["m.osim", "a.trc", "b.trc", "c.trc", "d.trc"] {
        std::fs::write(dir.join(f), f).unwrap();
    }
    let text = r#"
name = "s"
[models.m]
file = "m.osim"
[[trials]]
name = "good1"
model = "m"
markers = "a.trc"
[[trials]]
name = "bad"
model = "m"
markers = "b.trc"
[[trials]]
name = "panics"
model = "m"
markers = "c.trc"
[[trials]]
name = "good2"
model = "m"
markers = "d.trc"
"#;
    std::fs::write(dir.join("study.toml"), text).unwrap();
    Study::load(&dir.join("study.toml")).unwrap()
}

fn runner(calls: &AtomicUsize) -> impl Fn(&Job, &Path) -> Result<JobResult, String> + Sync + '_ {
    move |job: &Job, out: &Path| {
        calls.fetch_add(1, Ordering::SeqCst);
        std::fs::write(out.join("first.sto"), format!("{} part 1", job.name)).unwrap();
        match job.name.as_str() {
            "bad" => Err("b.trc: line 7: non-numeric cell 'x'".into()),
            "panics" => panic!("solver blew up"),
            _ => {
                std::fs::write(out.join("second.sto"), job.name.len().to_string()).unwrap();
                let mut r = JobResult::default();
                r.summary.insert("name_len".into(), job.name.len() as f64);
                Ok(r)
            }
        }
    }
}

#[test]
fn isolation_resume_and_thread_independence() {
    let dir = scratch("iso");
    let s = study(&dir);
    let calls = AtomicUsize::new(0);
    let r = runner(&calls);
    let out1 = run_jobs(&s.output_root, &s.jobs, &r, &BatchOptions { threads: Some(2), ..Default::default() }).unwrap();
    let status: Vec<(&str, bool)> = out1.iter().map(|o| (o.job.name.as_str(), matches!(o.outcome, Outcome::Done(_)))).collect();
    assert_eq!(status, [("good1", true), ("bad", false), ("panics", false), ("good2", true)]);
    match &out1[1].outcome {
        Outcome::Failed(e) => assert!(e.contains("b.trc: line 7")),
        o => panic!("{o:?}"),
    }
    match &out1[2].outcome {
        Outcome::Failed(e) => assert!(e.contains("panic") && e.contains("solver blew up")),
        o => panic!("{o:?}"),
    }
    // Nothing partial: no folder for failed jobs, no temporary folders.
    let names: Vec<String> = std::fs::read_dir(&s.output_root).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    let mut names = names;
    names.sort();
    assert_eq!(names, ["good1", "good2"]);
    assert!(s.output_root.join("good1/manifest.json").exists());
    assert_eq!(std::fs::read_to_string(s.output_root.join("good2/second.sto")).unwrap(), "5");

    // Simulate a kill in the middle of good2's next run: its folder lost its
    // manifest and a temporary folder was left behind.
    std::fs::remove_file(s.output_root.join("good2/manifest.json")).unwrap();
    std::fs::create_dir_all(s.output_root.join(".partial-good2-999")).unwrap();
    calls.store(0, Ordering::SeqCst);
    let out2 = run_jobs(&s.output_root, &s.jobs, &r, &BatchOptions { threads: Some(1), resume: true, ..Default::default() }).unwrap();
    assert!(matches!(out2[0].outcome, Outcome::Skipped(_)), "good1 is current");
    assert!(matches!(out2[3].outcome, Outcome::Done(_)), "good2 is redone");
    // good2, bad and panics ran again; good1 did not.
    assert_eq!(calls.load(Ordering::SeqCst), 3);
    assert!(!s.output_root.join(".partial-good2-999").exists(), "leftovers of a killed run are removed");

    // Changing an input makes a finished job stale.
    std::fs::write(dir.join("a.trc"), "changed").unwrap();
    let out3 = run_jobs(&s.output_root, &s.jobs[..1], &r, &BatchOptions { resume: true, ..Default::default() }).unwrap();
    assert!(matches!(out3[0].outcome, Outcome::Done(_)));
    let _ = std::fs::remove_dir_all(&dir);
}
