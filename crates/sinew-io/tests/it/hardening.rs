//! Hostile input to the file layer, each case written from a reproduction
//! that once destroyed data, aborted the process, hung or gave a silently
//! wrong number: deep XML, devices and FIFOs as inputs or outputs, symlinked
//! outputs, outputs that are inputs, non-finite model values, ragged TRC
//! files and corrupt or truncated C3D files. Every case must end in a clear
//! error naming the file (and the line, element or frame), never a panic.

use crate::common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use sinew_io::IoError;

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sinew-hard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run `f` on a thread with the 2 MiB stack of a default worker thread,
/// as a batch worker would.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new().stack_size(2 << 20).spawn(f).unwrap().join().unwrap()
}

fn nested(depth: usize, root: &str, inner: &str) -> String {
    let mut s = String::with_capacity(depth * 8 + 64);
    s.push_str(&format!("<?xml version=\"1.0\"?>\n<{root}>\n"));
    for _ in 0..depth {
        s.push_str("<a>");
    }
    s.push_str(inner);
    for _ in 0..depth {
        s.push_str("</a>");
    }
    s.push_str(&format!("\n</{root}>\n"));
    s
}

fn mkfifo(p: &Path) {
    let ok = std::process::Command::new("mkfifo").arg(p).status().unwrap().success();
    assert!(ok, "mkfifo {}", p.display());
}

// ---------------------------------------------------------------- XML depth

#[test]
fn xml_150k_levels_are_an_error_with_file_and_line_in_every_reader() {
    let deep = nested(150_000, "OpenSimDocument", "");
    let path = Path::new("deep.osim");
    let results: Vec<(String, Result<(), IoError>)> = on_small_stack(move || {
        vec![
            ("xml".to_string(), sinew_io::xml::parse_document(&deep, path).map(|_| ())),
            ("osim".to_string(), sinew_io::osim::parse(&deep, path).map(|_| ())),
            ("ik setup".to_string(), sinew_io::ik_setup::parse(&deep, path).map(|_| ())),
            ("id setup".to_string(), sinew_io::id_setup::parse(&deep, path).map(|_| ())),
            ("so setup".to_string(), sinew_io::so_setup::parse(&deep, path).map(|_| ())),
            ("external loads".to_string(), sinew_io::external_loads::parse(&deep, path).map(|_| ())),
        ]
    });
    for (what, r) in results {
        match r {
            Err(IoError::Parse { path, line, msg }) => {
                assert_eq!(path, Path::new("deep.osim"), "{what}");
                assert_eq!(line, 3, "{what}: the element that crosses the limit starts on line 3");
                assert!(msg.contains("nested") && msg.contains(&sinew_io::xml::MAX_DEPTH.to_string()), "{what}: {msg}");
            }
            other => panic!("{what}: expected a nesting error, got {other:?}"),
        }
    }
}

#[test]
fn xml_nesting_below_the_limit_still_reads() {
    let ok = nested(sinew_io::xml::MAX_DEPTH - 2, "R", "<b>1</b>");
    let root = sinew_io::xml::parse_document(&ok, Path::new("ok.xml")).unwrap();
    let mut e = &root;
    let mut depth = 1;
    while let Some(c) = e.children.first() {
        e = c;
        depth += 1;
    }
    assert_eq!(e.text, "1");
    assert_eq!(depth, sinew_io::xml::MAX_DEPTH);
    let too_deep = nested(sinew_io::xml::MAX_DEPTH, "R", "");
    assert!(sinew_io::xml::parse_document(&too_deep, Path::new("deep.xml")).is_err());
}

#[test]
fn deep_xml_file_from_the_corpus_is_refused() {
    let p = common::corrupt("deep_nesting.osim");
    let e = on_small_stack(move || sinew_io::osim::load(&p).map(|_| ())).unwrap_err().to_string();
    assert!(e.contains("deep_nesting.osim:") && e.contains("nested"), "{e}");
}

#[test]
fn every_corrupt_corpus_file_is_refused_with_an_error() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corrupt");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let ext = path.extension().map(|x| x.to_string_lossy().into_owned()).unwrap_or_default();
        if ext == "md" {
            continue;
        }
        let p2 = path.clone();
        let r: Result<(), String> = on_small_stack(move || {
            let p = p2.as_path();
            let e = |x: IoError| x.to_string();
            match ext.as_str() {
                "osim" => sinew_io::osim::load(p).map(|_| ()).map_err(e),
                "trc" => sinew_io::trc::read(p).map(|_| ()).map_err(e),
                "c3d" => sinew_io::markers::read_any(p).map(|_| ()).map_err(e),
                "xml" if name.contains("setup_ik") => sinew_io::ik_setup::read(p).map(|_| ()).map_err(e),
                "xml" => sinew_io::external_loads::read(p).map(|_| ()).map_err(e),
                other => panic!("no reader for .{other} in the corpus"),
            }
        });
        let msg = r.expect_err(&format!("{} must be refused", path.display()));
        assert!(msg.contains(path.file_name().unwrap().to_str().unwrap()), "the error names the file: {msg}");
        n += 1;
    }
    assert!(n >= 13, "corpus files checked: {n}");
}

// ------------------------------------------------------------ reading files

#[test]
fn a_fifo_or_device_as_input_is_refused_at_once() {
    let d = scratch("fifo-in");
    let fifo = d.join("grf.mot");
    mkfifo(&fifo);
    let t = Instant::now();
    let f2 = fifo.clone();
    // A reader that opened the FIFO would block forever (no writer).
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(sinew_io::storage::read(&f2).map(|_| ()).map_err(|e| e.to_string()));
    });
    let r = rx.recv_timeout(Duration::from_secs(10)).expect("reading a FIFO must not hang");
    let e = r.unwrap_err();
    assert!(e.contains("grf.mot") && e.contains("not a regular file"), "{e}");
    assert!(t.elapsed() < Duration::from_secs(10));
    // /dev/zero would grow without bound.
    for dev in ["/dev/zero", "/dev/null"] {
        let e = sinew_io::storage::read(Path::new(dev)).unwrap_err().to_string();
        assert!(e.contains(dev) && e.contains("not a regular file"), "{e}");
        let e = sinew_io::osim::load(Path::new(dev)).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
        let e = sinew_io::trc::read(Path::new(dev)).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }
    // A directory.
    let e = sinew_io::external_loads::read(&d).unwrap_err().to_string();
    assert!(e.contains("not a regular file") && e.contains("directory"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_ground_reaction_datafile_may_not_be_a_device() {
    let d = scratch("zero-grf");
    let el = d.join("grf.xml");
    std::fs::write(
        &el,
        "<OpenSimDocument Version=\"40000\"><ExternalLoads name=\"x\"><objects/><datafile>/dev/zero</datafile></ExternalLoads></OpenSimDocument>",
    )
    .unwrap();
    let spec = sinew_io::external_loads::read(&el).unwrap();
    let t = Instant::now();
    let e = sinew_io::external_loads::read_data(&spec, &d).unwrap_err().to_string();
    assert!(e.contains("/dev/zero") && e.contains("not a regular file"), "{e}");
    assert!(t.elapsed() < Duration::from_secs(5));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn inputs_beyond_the_size_limit_are_refused_with_the_limit_named() {
    let d = scratch("limit");
    let p = d.join("big.mot");
    std::fs::write(&p, vec![b'0'; 4096]).unwrap();
    let e = sinew_io::files::read_input_limited(&p, 1000).unwrap_err().to_string();
    assert!(e.contains("big.mot") && e.contains("4096 bytes") && e.contains("1000") && e.contains("SINEW_MAX_INPUT_BYTES"), "{e}");
    assert_eq!(sinew_io::files::read_input_limited(&p, 4096).unwrap().len(), 4096);
    assert_eq!(sinew_io::files::parse_byte_size("2G"), Some(2 << 30));
    assert_eq!(sinew_io::files::parse_byte_size("512M"), Some(512 << 20));
    assert_eq!(sinew_io::files::parse_byte_size("1000"), Some(1000));
    assert_eq!(sinew_io::files::parse_byte_size("lots"), None);
    let _ = std::fs::remove_dir_all(&d);
}

// ------------------------------------------------------------ writing files

#[test]
fn writing_refuses_a_fifo_a_directory_and_a_device() {
    let d = scratch("write-special");
    let fifo = d.join("out.sto");
    mkfifo(&fifo);
    let e = sinew_io::write_atomic(&fifo, b"x").unwrap_err().to_string();
    assert!(e.contains("out.sto") && e.contains("FIFO"), "{e}");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo_like(), "the FIFO is still there");
    let sub = d.join("sub.sto");
    std::fs::create_dir(&sub).unwrap();
    let e = sinew_io::write_atomic(&sub, b"x").unwrap_err().to_string();
    assert!(e.contains("directory"), "{e}");
    assert!(sub.is_dir());
    // A character device made here (as root), like /dev/null: never replaced.
    let dev = d.join("null");
    let made = std::process::Command::new("mknod").arg(&dev).args(["c", "1", "3"]).status().map(|s| s.success()).unwrap_or(false);
    if made {
        let e = sinew_io::write_atomic(&dev, b"x").unwrap_err().to_string();
        assert!(e.contains("device"), "{e}");
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::symlink_metadata(&dev).unwrap().file_type().is_char_device(), "the device node is still a device");
    }
    // Nothing else was left in the folder (no temporary files).
    let mut names: Vec<String> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    let mut want = vec!["out.sto".to_string(), "sub.sto".to_string()];
    if made {
        want.insert(0, "null".into());
    }
    assert_eq!(names, want);
    let _ = std::fs::remove_dir_all(&d);
}

trait FifoLike {
    fn is_fifo_like(&self) -> bool;
}
impl FifoLike for std::fs::FileType {
    fn is_fifo_like(&self) -> bool {
        use std::os::unix::fs::FileTypeExt;
        self.is_fifo()
    }
}

#[test]
fn writing_through_a_symlink_writes_its_target_and_keeps_the_link() {
    let d = scratch("write-link");
    let target = d.join("real").join("tau.sto");
    std::fs::create_dir_all(target.parent().unwrap()).unwrap();
    std::fs::write(&target, "old").unwrap();
    let link = d.join("tau_link.sto");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    sinew_io::write_atomic(&link, b"new").unwrap();
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link is still a link");
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
    // A dangling link: the file is created where it points.
    let dangling = d.join("dangling.sto");
    let t2 = d.join("real").join("new.sto");
    std::os::unix::fs::symlink(&t2, &dangling).unwrap();
    sinew_io::write_atomic(&dangling, b"x").unwrap();
    assert!(std::fs::symlink_metadata(&dangling).unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read_to_string(&t2).unwrap(), "x");
    // A link to a FIFO is refused like the FIFO.
    let fifo = d.join("fifo");
    mkfifo(&fifo);
    let lf = d.join("to_fifo.sto");
    std::os::unix::fs::symlink(&fifo, &lf).unwrap();
    assert!(sinew_io::write_atomic(&lf, b"x").is_err());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_output_that_is_an_input_is_refused_before_anything_is_written() {
    let d = scratch("out-is-in");
    let trc = d.join("walk.trc");
    std::fs::write(&trc, "keep").unwrap();
    let other = d.join("walk.mot");
    // The same file by another spelling of the path.
    let spelled = d.join(".").join("walk.trc");
    let e = sinew_io::files::check_output_distinct(&spelled, &[("marker_file", trc.as_path()), ("model_file", other.as_path())]).unwrap_err().to_string();
    assert!(e.contains("walk.trc") && e.contains("marker_file"), "{e}");
    sinew_io::files::check_output_distinct(&other, &[("marker_file", trc.as_path())]).unwrap();
    // Through a symlink.
    let link = d.join("link.mot");
    std::os::unix::fs::symlink(&trc, &link).unwrap();
    assert!(sinew_io::files::check_output_distinct(&link, &[("marker_file", trc.as_path())]).is_err());
    assert_eq!(std::fs::read_to_string(&trc).unwrap(), "keep");
    let _ = std::fs::remove_dir_all(&d);
}

// ------------------------------------------------------ non-finite models

const BODY_MODEL: &str = r#"<OpenSimDocument Version="40000"><Model name="m">
<Ground name="ground"/>
<BodySet><objects><Body name="b"><mass>MASS</mass><mass_center>COM</mass_center><inertia>INERTIA</inertia></Body></objects></BodySet>
<JointSet><objects><PinJoint name="j"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>
<coordinates><Coordinate name="q"/></coordinates></PinJoint></objects></JointSet>
</Model></OpenSimDocument>"#;

fn body_model(mass: &str, com: &str, inertia: &str) -> Result<sinew_model::Model, IoError> {
    let t = BODY_MODEL.replace("MASS", mass).replace("COM", com).replace("INERTIA", inertia);
    sinew_io::osim::parse(&t, Path::new("m.osim"))
}

#[test]
fn non_finite_or_absurd_body_values_are_errors_naming_the_element() {
    body_model("1", "0 0 0", "1 1 1 0 0 0").unwrap();
    for (mass, com, inertia, element, what) in [
        ("1", "0 0 0", "inf 1 1 0 0 0", "inertia", "finite"),
        ("1", "0 0 0", "NaN 1 1 0 0 0", "inertia", "finite"),
        ("1e308", "0 0 0", "1 1 1 0 0 0", "mass", "kg"),
        ("inf", "0 0 0", "1 1 1 0 0 0", "mass", "finite"),
        ("1", "nan 0 0", "1 1 1 0 0 0", "mass_center", "finite"),
        ("1", "1e9 0 0", "1 1 1 0 0 0", "mass_center", "m"),
        ("1", "0 0 0", "1e300 1 1 0 0 0", "inertia", "kg"),
    ] {
        match body_model(mass, com, inertia) {
            Err(IoError::Xml { element: el, msg, .. }) => {
                assert!(el.contains(element), "{mass} {com} {inertia}: element {el}");
                assert!(msg.contains(what), "{mass} {com} {inertia}: {msg}");
            }
            other => panic!("{mass} {com} {inertia}: expected an error, got {:?}", other.map(|m| m.name().to_string())),
        }
    }
}

// ---------------------------------------------------------------- TRC

#[test]
fn a_trc_with_truncated_rows_or_a_wrong_marker_count_is_an_error_unless_allowed() {
    let good = common::text("arm26_elbow_flex.trc");
    sinew_io::trc::parse(&good, Path::new("a.trc")).unwrap();
    // Cut the last data row in the middle.
    let cut = good.trim_end().rsplit_once('\t').unwrap().0.to_string();
    let e = sinew_io::trc::parse(&cut, Path::new("cut.trc")).unwrap_err().to_string();
    assert!(e.contains("cut.trc:") && e.contains("fewer than") && e.contains("allow_ragged"), "{e}");
    let lenient = sinew_io::trc::TrcOptions { allow_ragged: true };
    let t = sinew_io::trc::parse_with(&cut, Path::new("cut.trc"), &lenient).unwrap();
    assert!(t.warnings.iter().any(|w| w.contains("fewer than")), "{:?}", t.warnings);
    // NumMarkers disagrees with the names on line 4.
    let lines: Vec<&str> = good.lines().collect();
    let vals: Vec<&str> = lines[2].split('\t').collect();
    let keys: Vec<&str> = lines[1].split('\t').collect();
    let k = keys.iter().position(|k| k.trim() == "NumMarkers").unwrap();
    let mut v2: Vec<String> = vals.iter().map(|s| s.to_string()).collect();
    v2[k] = "99".into();
    let mut l2: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    l2[2] = v2.join("\t");
    let wrong = l2.join("\n");
    let e = sinew_io::trc::parse(&wrong, Path::new("n.trc")).unwrap_err().to_string();
    assert!(e.contains("n.trc:3") && e.contains("NumMarkers = 99"), "{e}");
    assert!(sinew_io::trc::parse_with(&wrong, Path::new("n.trc"), &lenient).is_ok());
}

// ---------------------------------------------------------------- C3D

#[cfg(feature = "c3d")]
mod c3d {
    use super::*;

    fn qualisys_path() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/c3d/Qualisys.c3d")
    }

    fn qualisys() -> Vec<u8> {
        std::fs::read(qualisys_path()).unwrap()
    }

    fn write(d: &Path, name: &str, bytes: &[u8]) -> PathBuf {
        let p = d.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    /// Panics anywhere in this test's thread are counted by a hook: a
    /// corrupt file must not panic at all (not even a caught panic, which
    /// prints a backtrace).
    fn no_panic<T>(f: impl FnOnce() -> T) -> T {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
        match r {
            Ok(v) => v,
            Err(_) => panic!("the C3D reader panicked"),
        }
    }

    #[test]
    fn corrupt_headers_are_errors_without_a_panic() {
        let d = scratch("c3d-header");
        let base = qualisys();
        // Point count 32767.
        let mut b = base.clone();
        b[2..4].copy_from_slice(&32767u16.to_le_bytes());
        let p = write(&d, "points32767.c3d", &b);
        let e = no_panic(|| sinew_io::c3d::read(&p)).unwrap_err().to_string();
        assert!(e.contains("points32767.c3d") && e.contains("32767"), "{e}");
        assert_eq!(sinew_io::c3d::panics_caught(), 0, "no panic was needed to reject the file");
        // Parameter pointer 0.
        let mut b = base.clone();
        b[0] = 0;
        let p = write(&d, "param0.c3d", &b);
        let e = no_panic(|| sinew_io::c3d::read(&p)).unwrap_err().to_string();
        assert!(e.contains("param0.c3d") && e.contains("parameter"), "{e}");
        // Data start before the parameters.
        let mut b = base.clone();
        b[16..18].copy_from_slice(&1u16.to_le_bytes());
        let p = write(&d, "data1.c3d", &b);
        let e = no_panic(|| sinew_io::c3d::read(&p)).unwrap_err().to_string();
        assert!(e.contains("data1.c3d"), "{e}");
        // Last frame before the first.
        let mut b = base.clone();
        b[6..8].copy_from_slice(&500u16.to_le_bytes());
        b[8..10].copy_from_slice(&3u16.to_le_bytes());
        let p = write(&d, "frames.c3d", &b);
        let e = no_panic(|| sinew_io::c3d::read(&p)).unwrap_err().to_string();
        assert!(e.contains("frames.c3d") && e.contains("frame"), "{e}");
        assert_eq!(sinew_io::c3d::panics_caught(), 0);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_file_truncated_mid_data_is_an_error_naming_the_frame() {
        let d = scratch("c3d-trunc");
        let base = qualisys();
        let full = sinew_io::c3d::read(&qualisys_path()).unwrap();
        let n = full.markers.n_frames();
        // Keep 60 % of the data.
        let cut = base.len() * 6 / 10;
        let p = write(&d, "cut.c3d", &base[..cut]);
        let e = no_panic(|| sinew_io::c3d::read(&p)).unwrap_err().to_string();
        assert!(e.contains("cut.c3d") && e.contains("truncated") && e.contains(&format!("of {n}")), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
