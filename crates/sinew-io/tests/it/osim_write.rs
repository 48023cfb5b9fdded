//! The `.osim` writer on arm26 (this crate's copy): in-place editing keeps
//! what Sinew does not model, and changed values are written, nothing else.
//! (Every model file of the repository round-trips in the repository's
//! `tests/it/osim_write_roundtrip.rs`.)

use std::path::{Path, PathBuf};

use sinew_io::osim;
use sinew_io::osim_write::{SourceDocument, WriteOptions, to_osim};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

#[test]
fn in_place_keeps_what_sinew_does_not_model() {
    let f = root().join("tests/data/models/arm26/arm26.osim");
    let src = SourceDocument::read(&f).unwrap();
    let w = to_osim(&src.model, Some(&src), &WriteOptions::default()).unwrap();
    assert!(w.notes[0].starts_with("edited"), "{:?}", w.notes);
    let orig = std::fs::read_to_string(&f).unwrap();
    // Display geometry and appearance survive.
    for needle in ["<attached_geometry>", "mesh_file", "<Appearance>"] {
        assert_eq!(orig.matches(needle).count(), w.text.matches(needle).count(), "{needle}");
    }
}

#[test]
fn changed_values_are_written_and_nothing_else() {
    let f = root().join("tests/data/models/arm26/arm26.osim");
    let src = SourceDocument::read(&f).unwrap();
    let mut m = src.model.clone().into_builder();
    m.bodies[1].mass_kg = 1.25;
    m.markers[0].location_m.x += 0.01;
    let muscle = m.forces.iter().position(|x| x.scalars.contains_key("optimal_fiber_length")).unwrap();
    *m.forces[muscle].scalars.get_mut("optimal_fiber_length").unwrap() = 0.123;
    m.forces[muscle].path[0].location_m.y = -0.5;
    m.joints[1].x_parent_f.translation.vector.z = 0.042;
    m.name = "renamed".into();
    let m = m.build().unwrap();
    let w = to_osim(&m, Some(&src), &WriteOptions::default()).unwrap();
    let back = osim::parse(&w.text, Path::new("w.osim")).unwrap();
    assert!(back == m, "{:?}", w.notes);
    assert!(w.text.contains("<mass>1.25</mass>"));
    assert!(w.text.contains("<optimal_fiber_length>0.123</optimal_fiber_length>"));
}
