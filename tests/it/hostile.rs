//! The hostile suite through the `sinew` binary: each case is a
//! reproduction that once destroyed files, aborted a batch, reported NaN or
//! a unit mix-up as "ok", or exited 0 with failed jobs. Every case must now
//! end in a clear error (or a correct result) with the documented exit code
//! (README, "Exit codes"): 0 ok, 1 error, 2 usage, 3 jobs failed, 4 locked.
//! `tools/hostile/run.sh` runs the same cases against any binary and counts.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

struct Out {
    code: i32,
    text: String,
    stdout: String,
}

fn sinew(args: &[&str]) -> Out {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).env("CI", "1").output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    Out { code: o.status.code().unwrap_or(-1), text: format!("{stdout}{}", String::from_utf8_lossy(&o.stderr)), stdout }
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

const ARM: &str = "tests/data/models/arm26/arm26.osim";
const ARM_TRC: &str = "motions/arm26_elbow_flex.trc";
const GAIT: &str = "tests/data/models/gait10dof18musc/subject01.osim";
const GAIT_Q: &str = "tests/data/id/gait10dof18musc/subject01_walk_IK_os46.mot";
const GRF: &str = "motions/subject01_walk_grf.mot";
const GRF_XML: &str = "motions/subject01_walk_grf.xml";

fn study(dir: &Path, body: &str) -> PathBuf {
    let s = format!(
        "name = \"s\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"ik\"]\n[models.arm]\nfile = \"{}\"\n[models.gait]\nfile = \"{}\"\n{body}",
        root().join(ARM).display(),
        root().join(GAIT).display()
    );
    let f = dir.join("study.toml");
    std::fs::write(&f, s).unwrap();
    f
}

fn arm_trial(name: &str) -> String {
    format!("[[trials]]\nname = \"{name}\"\nmodel = \"arm\"\nmarkers = \"{}\"\n", root().join(ARM_TRC).display())
}

/// A GRF table with the force columns scaled by `force`, the point columns
/// by `point`, and the time shifted by `dt`.
fn edited_grf(dir: &Path, name: &str, force: f64, point: f64, dt: f64) -> PathBuf {
    let text = std::fs::read_to_string(root().join(GRF)).unwrap();
    let mut out = String::new();
    let mut labels: Vec<String> = Vec::new();
    for l in text.lines() {
        if labels.is_empty() {
            if l.starts_with("time") {
                labels = l.split('\t').map(String::from).collect();
            }
            out.push_str(l);
        } else {
            let cells: Vec<String> = l
                .split('\t')
                .enumerate()
                .map(|(j, c)| {
                    let v: f64 = c.trim().parse().unwrap();
                    let lab = &labels[j];
                    let v = if j == 0 {
                        v + dt
                    } else if lab.contains("force_v") {
                        v * force
                    } else if lab.contains("force_p") {
                        v * point
                    } else {
                        v
                    };
                    format!("{v}")
                })
                .collect();
            out.push_str(&cells.join("\t"));
        }
        out.push('\n');
    }
    let f = dir.join(format!("{name}.mot"));
    std::fs::write(&f, out).unwrap();
    let xml = std::fs::read_to_string(root().join(GRF_XML)).unwrap().replace("subject01_walk_grf.mot", &format!("{name}.mot"));
    std::fs::write(dir.join(format!("{name}.xml")), xml).unwrap();
    f
}

// 1 --------------------------------------------------------------------

#[test]
fn a_trial_named_dot_is_rejected_and_destroys_nothing() {
    let d = scratch("dot");
    let keep = d.join("out/s/earlier_result.sto");
    std::fs::create_dir_all(keep.parent().unwrap()).unwrap();
    std::fs::write(&keep, "precious").unwrap();
    for bad in [".", "..", "-x", "a/../../b"] {
        let s = study(&d, &format!("{}{}", arm_trial("good"), arm_trial(bad)));
        let c = sinew(&["check", p(&s)]);
        assert_eq!(c.code, 1, "check {bad}: {}", c.text);
        assert!(c.text.contains("trial name"), "{}", c.text);
        let r = sinew(&["run", p(&s)]);
        assert_eq!(r.code, 1, "run {bad}: {}", r.text);
        assert!(r.text.contains("trial name"), "{}", r.text);
    }
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious");
    let _ = std::fs::remove_dir_all(&d);
}

// 2 --------------------------------------------------------------------

#[test]
fn outputs_never_replace_inputs_devices_or_links() {
    let d = scratch("clobber");
    let trc = d.join("walk.trc");
    std::fs::copy(root().join(ARM_TRC), &trc).unwrap();
    let before = std::fs::read(&trc).unwrap();
    let r = sinew(&["ik", "--model", p(&root().join(ARM)), "--markers", p(&trc), "--out", p(&trc)]);
    assert_eq!(r.code, 1, "{}", r.text);
    assert!(r.text.contains("marker_file") && r.text.contains("walk.trc"), "{}", r.text);
    assert_eq!(std::fs::read(&trc).unwrap(), before, "the marker file is intact");
    // An IK setup whose output_motion_file is its marker_file.
    let setup = d.join("setup_ik.xml");
    std::fs::write(
        &setup,
        format!(
            "<OpenSimDocument Version=\"40000\"><InverseKinematicsTool name=\"t\"><model_file>{}</model_file><marker_file>walk.trc</marker_file><output_motion_file>walk.trc</output_motion_file><IKTaskSet><objects/></IKTaskSet></InverseKinematicsTool></OpenSimDocument>",
            root().join(ARM).display()
        ),
    )
    .unwrap();
    let r = sinew(&["ik", "--setup", p(&setup)]);
    assert_eq!(r.code, 1, "{}", r.text);
    assert!(r.text.contains("marker_file"), "{}", r.text);
    assert_eq!(std::fs::read(&trc).unwrap(), before);
    // An ID whose output is its coordinates file.
    let q = d.join("q.mot");
    std::fs::copy(root().join(GAIT_Q), &q).unwrap();
    let qb = std::fs::read(&q).unwrap();
    let r = sinew(&["id", "--model", p(&root().join(GAIT)), "--coordinates", p(&q), "--out", p(&q)]);
    assert_eq!(r.code, 1, "{}", r.text);
    assert_eq!(std::fs::read(&q).unwrap(), qb);
    // A device node (as /dev/null is) and a FIFO as --out.
    let dev = d.join("null");
    if Command::new("mknod").arg(&dev).args(["c", "1", "3"]).status().map(|s| s.success()).unwrap_or(false) {
        let r = sinew(&["id", "--model", p(&root().join(GAIT)), "--coordinates", p(&q), "--out", p(&dev)]);
        assert_eq!(r.code, 1, "{}", r.text);
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::symlink_metadata(&dev).unwrap().file_type().is_char_device(), "still a device");
    }
    // A symlinked --out: the target is written, the link kept.
    let target = d.join("tau_real.sto");
    let link = d.join("tau.sto");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let r = sinew(&["id", "--model", p(&root().join(GAIT)), "--coordinates", p(&q), "--out", p(&link)]);
    assert_eq!(r.code, 0, "{}", r.text);
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(std::fs::read_to_string(&target).unwrap().contains("hip_flexion_r_moment"));
    let _ = std::fs::remove_dir_all(&d);
}

// 3 --------------------------------------------------------------------

#[test]
fn deep_xml_fails_its_job_not_the_batch() {
    let d = scratch("deep");
    let deep = root().join("crates/sinew-io/tests/corrupt/deep_nesting.osim");
    let r = sinew(&["model", "info", p(&deep)]);
    assert_eq!(r.code, 1, "{}", r.text);
    assert!(r.text.contains("nested more than 256"), "{}", r.text);
    let s = study(
        &d,
        &format!(
            "[models.deep]\nfile = \"{}\"\n{}[[trials]]\nname = \"deep\"\nmodel = \"deep\"\nmarkers = \"{}\"\n",
            deep.display(),
            arm_trial("good"),
            root().join(ARM_TRC).display()
        ),
    );
    // Both in worker processes (the default) and on threads of one process.
    let r = sinew(&["run", p(&s), "--skip-check", "--threads", "2", "--in-process"]);
    assert_eq!(r.code, 3, "{}", r.text);
    let r = sinew(&["run", p(&s), "--skip-check", "--threads", "2"]);
    assert_eq!(r.code, 3, "{}", r.text);
    let out = d.join("out/s");
    assert!(out.join("good/good_ik.mot").exists() && out.join("report.html").exists(), "{}", r.text);
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert!(summary.lines().any(|l| l.starts_with("deep,") && l.contains("failed") && l.contains("nested")), "{summary}");
    assert!(summary.lines().any(|l| l.starts_with("good,") && l.contains(",ok,")), "{summary}");
    let _ = std::fs::remove_dir_all(&d);
}

// 4 --------------------------------------------------------------------

#[test]
fn nan_is_never_ok() {
    let d = scratch("nan");
    let model = std::fs::read_to_string(root().join(ARM)).unwrap();
    let i = model.find("<inertia_xx>").map(|i| (i, "<inertia_xx>")).or_else(|| model.find("<inertia>").map(|i| (i, "<inertia>"))).unwrap();
    let j = model[i.0..].find("</").unwrap() + i.0;
    let bad = format!("{}{}inf{}", &model[..i.0], i.1, &model[j..]);
    let m = d.join("inf.osim");
    std::fs::write(&m, bad).unwrap();
    let r = sinew(&["model", "info", p(&m)]);
    assert_eq!(r.code, 1, "{}", r.text);
    assert!(r.text.contains("finite"), "{}", r.text);
    // A NaN coordinate: the ID job fails, it is not "ok".
    let text = std::fs::read_to_string(root().join(GAIT_Q)).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let k = lines.iter().position(|l| l.starts_with("time")).unwrap() + 20;
    let mut cells: Vec<String> = lines[k].split('\t').map(String::from).collect();
    cells[4] = "NaN".into();
    lines[k] = cells.join("\t");
    let q = d.join("nan.mot");
    std::fs::write(&q, lines.join("\n")).unwrap();
    let s = study(&d, &format!("[[trials]]\nname = \"nan\"\nmodel = \"gait\"\ncoordinates = \"{}\"\nstages = [\"id\"]\n", q.display()));
    let r = sinew(&["run", p(&s), "--skip-check"]);
    assert_eq!(r.code, 3, "{}", r.text);
    let summary = std::fs::read_to_string(d.join("out/s/summary.csv")).unwrap();
    assert!(summary.lines().any(|l| l.starts_with("nan,") && l.contains("failed") && l.contains("finite")), "{summary}");
    let r = sinew(&["id", "--model", p(&root().join(GAIT)), "--coordinates", p(&q), "--out", p(&d.join("tau.sto"))]);
    assert_eq!(r.code, 1, "{}", r.text);
    assert!(!d.join("tau.sto").exists());
    let _ = std::fs::remove_dir_all(&d);
}

// 5 --------------------------------------------------------------------

#[test]
fn unit_and_alignment_mistakes_are_caught_in_check_and_single_commands() {
    let d = scratch("units");
    let gait = root().join(GAIT);
    // Degrees without inDegrees=yes.
    let deg = d.join("deg.mot");
    std::fs::write(&deg, std::fs::read_to_string(root().join(GAIT_Q)).unwrap().replace("inDegrees=yes", "inDegrees=no")).unwrap();
    let r = sinew(&["id", "--model", p(&gait), "--coordinates", p(&deg), "--out", p(&d.join("t.sto"))]);
    assert_eq!(r.code, 1, "{}", r.text);
    assert!(r.text.contains("look like degrees"), "{}", r.text);
    // GRF ×10, COP in mm, GRF 100 s late (through the ExternalLoads' own datafile).
    edited_grf(&d, "x10", 10.0, 1.0, 0.0);
    edited_grf(&d, "mm", 1.0, 1000.0, 0.0);
    edited_grf(&d, "late", 1.0, 1.0, 100.0);
    for (name, want) in [("x10", "× the model's weight"), ("mm", "millimetres"), ("late", "without ground reaction data")] {
        let el = d.join(format!("{name}.xml"));
        let r = sinew(&["id", "--model", p(&gait), "--coordinates", p(&root().join(GAIT_Q)), "--external-loads", p(&el), "--out", p(&d.join("t.sto"))]);
        assert_eq!(r.code, 1, "id {name}: {}", r.text);
        assert!(r.text.contains(want), "id {name}: {}", r.text);
        let s = study(
            &d,
            &format!(
                "[[trials]]\nname = \"{name}\"\nmodel = \"gait\"\ncoordinates = \"{}\"\nexternal_loads = \"{}\"\nstages = [\"id\"]\n",
                root().join(GAIT_Q).display(),
                el.display()
            ),
        );
        let c = sinew(&["check", p(&s)]);
        assert_eq!(c.code, 1, "check {name}: {}", c.text);
        assert!(c.text.contains(want), "check {name}: {}", c.text);
        let r = sinew(&["run", p(&s)]);
        assert_eq!(r.code, 3, "run {name}: {}", r.text);
    }
    assert!(!d.join("t.sto").exists());
    // The correct files pass.
    let s = study(
        &d,
        &format!(
            "[[trials]]\nname = \"ok\"\nmodel = \"gait\"\ncoordinates = \"{}\"\nexternal_loads = \"{}\"\nstages = [\"id\"]\n",
            root().join(GAIT_Q).display(),
            root().join(GRF_XML).display()
        ),
    );
    let c = sinew(&["check", p(&s)]);
    assert_eq!(c.code, 0, "{}", c.text);
    // A truncated TRC.
    let full = std::fs::read_to_string(root().join(ARM_TRC)).unwrap();
    let cut = d.join("cut.trc");
    let lines: Vec<&str> = full.lines().collect();
    let keep = lines.len() * 2 / 3;
    let last: Vec<&str> = lines[keep].split('\t').take(10).collect();
    std::fs::write(&cut, format!("{}\n{}", lines[..keep].join("\n"), last.join("\t"))).unwrap();
    let s = study(&d, &format!("[[trials]]\nname = \"cut\"\nmodel = \"arm\"\nmarkers = \"{}\"\n", cut.display()));
    let c = sinew(&["check", p(&s)]);
    assert_eq!(c.code, 1, "{}", c.text);
    assert!(c.text.contains("truncated"), "{}", c.text);
    let r = sinew(&["ik", "--model", p(&root().join(ARM)), "--markers", p(&cut), "--out", p(&d.join("q.mot"))]);
    assert_eq!(r.code, 1, "{}", r.text);
    let r = sinew(&["ik", "--model", p(&root().join(ARM)), "--markers", p(&cut), "--out", p(&d.join("q.mot")), "--allow-ragged-trc"]);
    assert_eq!(r.code, 0, "{}", r.text);
    let _ = std::fs::remove_dir_all(&d);
}

// 6 --------------------------------------------------------------------

#[test]
fn corrupt_c3d_is_an_error_without_a_backtrace() {
    let d = scratch("c3d");
    let base = std::fs::read(root().join("tests/data/c3d/Qualisys.c3d")).unwrap();
    let mut b = base.clone();
    b[2..4].copy_from_slice(&32767u16.to_le_bytes());
    let f = d.join("points.c3d");
    std::fs::write(&f, &b).unwrap();
    let mut b = base.clone();
    b[0] = 0;
    let g = d.join("param0.c3d");
    std::fs::write(&g, &b).unwrap();
    let h = d.join("cut.c3d");
    std::fs::write(&h, &base[..base.len() / 2]).unwrap();
    for (file, want) in [(&f, "32767"), (&g, "parameter"), (&h, "truncated")] {
        let r = sinew(&["c3d", "convert", p(file), "--out-dir", p(&d.join("o"))]);
        assert_eq!(r.code, 1, "{}", r.text);
        assert!(r.text.contains(want), "{}", r.text);
        assert!(!r.text.contains("panicked") && !r.text.contains("backtrace"), "{}", r.text);
    }
    assert!(!d.join("o").join("cut.trc").exists(), "no partial conversion");
    let _ = std::fs::remove_dir_all(&d);
}

// 7 --------------------------------------------------------------------

#[test]
fn resources_are_bounded() {
    let d = scratch("bounded");
    let s = study(&d, &arm_trial("good"));
    let r = sinew(&["run", p(&s), "--threads", "100000"]);
    assert_eq!(r.code, 0, "{}", r.text);
    assert!(r.text.contains("more than the maximum of 256"), "{}", r.text);
    // /dev/zero as the GRF datafile.
    let el = d.join("zero.xml");
    std::fs::write(&el, std::fs::read_to_string(root().join(GRF_XML)).unwrap().replace("subject01_walk_grf.mot", "/dev/zero")).unwrap();
    let s = study(
        &d,
        &format!(
            "[[trials]]\nname = \"zero\"\nmodel = \"gait\"\ncoordinates = \"{}\"\nexternal_loads = \"{}\"\nstages = [\"id\"]\n",
            root().join(GAIT_Q).display(),
            el.display()
        ),
    );
    let t = std::time::Instant::now();
    let c = sinew(&["check", p(&s)]);
    assert_eq!(c.code, 1, "{}", c.text);
    assert!(c.text.contains("/dev/zero") && c.text.contains("not a regular file"), "{}", c.text);
    assert!(t.elapsed().as_secs() < 30);
    let _ = std::fs::remove_dir_all(&d);
}

// 8 --------------------------------------------------------------------

#[test]
fn batches_tell_the_truth() {
    let d = scratch("truth");
    let corrupt = d.join("corrupt.trc");
    std::fs::write(&corrupt, "PathFileType\t4\n").unwrap();
    let s = study(&d, &format!("{}[[trials]]\nname = \"bad\"\nmodel = \"arm\"\nmarkers = \"{}\"\n", arm_trial("good"), corrupt.display()));
    let r = sinew(&["run", p(&s), "--skip-check"]);
    assert_eq!(r.code, 3, "{}", r.text);
    let last = r.stdout.lines().last().unwrap_or_default();
    assert!(last.contains("1 of 2 job(s) FAILED") && last.contains("exit code 3"), "last line: {last}");
    // Resume re-checks outputs: a changed or deleted result is redone.
    let mot = d.join("out/s/good/good_ik.mot");
    std::fs::write(&mot, "tampered").unwrap();
    let r = sinew(&["run", p(&s), "--resume", "--skip-check"]);
    assert!(r.text.contains("good ok in"), "{}", r.text);
    assert!(std::fs::read_to_string(&mot).unwrap().contains("r_elbow_flex"));
    std::fs::remove_file(d.join("out/s/good/good_ik_marker_errors.sto")).unwrap();
    let r = sinew(&["run", p(&s), "--resume", "--skip-check"]);
    assert!(r.text.contains("good ok in"), "{}", r.text);
    let r = sinew(&["run", p(&s), "--resume", "--skip-check"]);
    assert!(r.text.contains("good up to date (resumed)"), "{}", r.text);
    // Shards: shard-named study files; merge refuses a missing shard and
    // rebuilds the report from a complete set.
    let s3 = study(&d, &format!("{}{}{}", arm_trial("a"), arm_trial("b"), arm_trial("c")));
    for k in 1..=3 {
        let r = sinew(&["run", p(&s3), "--shard", &format!("{k}/3")]);
        assert_eq!(r.code, 0, "{}", r.text);
        assert!(d.join(format!("out/s/report_shard_{k}_of_3.html")).exists());
    }
    let sum = |k: usize| d.join(format!("out/s/summary_shard_{k}_of_3.csv"));
    let merged = d.join("out/s/summary.csv");
    let r = sinew(&["merge", p(&sum(1)), p(&sum(3)), "--out", p(&merged)]);
    assert_eq!(r.code, 1, "{}", r.text);
    assert!(r.text.contains("shard(s) 2 of 3 missing"), "{}", r.text);
    let _ = std::fs::remove_file(d.join("out/s/report.html"));
    let r = sinew(&["merge", p(&sum(1)), p(&sum(2)), p(&sum(3)), "--out", p(&merged)]);
    assert_eq!(r.code, 0, "{}", r.text);
    let html = std::fs::read_to_string(d.join("out/s/report.html")).unwrap();
    for j in ["a", "b", "c"] {
        assert!(html.contains(&format!("<a href=\"{j}/manifest.json\">{j}</a>")), "report covers job {j}");
    }
    // One folder, one run: a held lock refuses a second run. (Last: a test
    // thread that forks meanwhile may hold the lock a moment longer.)
    let lock = std::fs::OpenOptions::new().create(true).truncate(false).write(true).open(d.join("out/s/.sinew.lock")).unwrap();
    lock.try_lock().unwrap();
    let r = sinew(&["run", p(&s)]);
    assert_eq!(r.code, 4, "{}", r.text);
    assert!(r.text.contains("another `sinew run`"), "{}", r.text);
    drop(lock);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_full_disk_fails_clearly_and_leaves_no_truncated_file() {
    let d = scratch("full");
    let s = study(&d, &arm_trial("good"));
    // Files larger than 40 blocks cannot be written (EFBIG, as ENOSPC would).
    let cmd = format!("trap '' XFSZ; ulimit -f 40; exec '{}' run '{}'", env!("CARGO_BIN_EXE_sinew"), s.display());
    let o = Command::new("sh").args(["-c", &cmd]).env("CI", "1").output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert_ne!(o.status.code(), Some(0), "{text}");
    assert!(text.contains("File too large") || text.contains("No space"), "{text}");
    // Every file left is whole: none is exactly at the limit, none is temporary.
    let mut stack = vec![d.join("out")];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
            let path = e.path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = e.file_name().to_string_lossy().into_owned();
            assert!(!name.contains(".tmp"), "temporary file left: {}", path.display());
            let len = std::fs::metadata(&path).unwrap().len();
            assert!(len != 40 * 512 && len != 40 * 1024, "truncated at the limit: {}", path.display());
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}
