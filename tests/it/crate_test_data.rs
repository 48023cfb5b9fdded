//! Each library crate's tests read only files of the crate
//! (`crates/<crate>/tests/data/`): copies of the repository's `tests/data/`,
//! `models/`, `motions/` and `studies/` files they need, at the same
//! relative paths (`tests/data/X` as `X`, the others under their folder's
//! name). A copy must stay what its original is: byte for byte, except the
//! exoskeleton study, whose one data path points at the crate's copy.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// Every file below `dir`, as paths relative to it.
fn files_below(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// The repository's original of a crate's copy at `rel` (relative to the
/// crate's `tests/data/`), if there is one.
fn original(rel: &Path) -> Option<PathBuf> {
    let r = root();
    let mut candidates = vec![r.join("tests/data").join(rel)];
    for top in ["models", "motions", "studies"] {
        if let Ok(rest) = rel.strip_prefix(top) {
            candidates.push(r.join(top).join(rest));
        }
    }
    candidates.into_iter().find(|p| p.is_file())
}

#[test]
fn crate_test_data_are_copies_of_the_repository_files() {
    let mut checked = 0;
    let mut crates_with_data = 0;
    for e in std::fs::read_dir(root().join("crates")).unwrap() {
        let data = e.unwrap().path().join("tests/data");
        if !data.is_dir() {
            continue;
        }
        crates_with_data += 1;
        for rel in files_below(&data) {
            if rel == Path::new("SOURCES.md") {
                continue;
            }
            let copy = data.join(&rel);
            let Some(orig) = original(&rel) else { continue };
            let (a, b) = (std::fs::read(&orig).unwrap(), std::fs::read(&copy).unwrap());
            if rel == Path::new("studies/exo_load_carriage.toml") {
                let want = String::from_utf8(a).unwrap().replace("\"../tests/data/exo/", "\"../exo/");
                assert_eq!(String::from_utf8(b).unwrap(), want, "{}: differs from {} in more than the coordinates path", copy.display(), orig.display());
            } else {
                assert!(a == b, "{} is not a copy of {}: copy the original again", copy.display(), orig.display());
            }
            checked += 1;
        }
        assert!(data.join("SOURCES.md").is_file(), "{}: every crate's test data names its sources in SOURCES.md", data.display());
    }
    // Twelve crates carry copies of about a hundred files.
    assert!(crates_with_data >= 12 && checked >= 90, "{crates_with_data} crates, {checked} copies checked");
}
