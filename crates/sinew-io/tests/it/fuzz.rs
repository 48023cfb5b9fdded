//! Property tests for the `.trc` and `.mot`/`.sto` parsers: arbitrary and
//! mutated input never panics, every failure is a `Parse` error at a line
//! that exists, every success is a consistent table; generated tables
//! survive write -> parse.
//!
//! Case counts default to 2000 per property (a few seconds in a debug
//! build); set `PROPTEST_CASES` for a longer session.

use std::path::Path;

use crate::common::{close, text};
use nalgebra::Vector3;
use proptest::prelude::*;
use sinew_io::IoError;
use sinew_io::storage::{self, StorageTable};
use sinew_io::trc::{self, LengthUnit, MarkerTable};

fn config(default_cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default_cases);
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

/// Pieces that matter to the parsers.
const TOKENS: &[&str] = &[
    "\t",
    "\t",
    "\t",
    "\n",
    "\n",
    "\r\n",
    "\r",
    " ",
    "  ",
    "0",
    "1",
    "-",
    "12.5",
    "-3e-4",
    "1e999",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "x",
    "é",
    "\u{feff}",
    "=",
    "#",
    "9999999999999999999999",
    "PathFileType",
    "4",
    "(X/Y/Z)",
    "DataRate",
    "CameraRate",
    "NumFrames",
    "NumMarkers",
    "Units",
    "mm",
    "cm",
    "m",
    "OrigDataRate",
    "OrigDataStartFrame",
    "OrigNumFrames",
    "Frame#",
    "Time",
    "X1",
    "Y1",
    "Z1",
    "A",
    "B",
    "endheader",
    "version=1",
    "nRows=2",
    "nColumns=3",
    "inDegrees=yes",
    "inDegrees=",
    "DataType=double",
    "DataType=Vec3",
    "datarows 3",
    "datacolumns",
    "name",
    "time",
    "a",
    "b",
];

fn token_soup(max: usize) -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(TOKENS), 0..max).prop_map(|v| v.concat())
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete { at: usize, len: usize },
    Insert { at: usize, piece: String },
    Replace { at: usize, byte: u8 },
    DuplicateLine { line: usize },
    DeleteLine { line: usize },
    SwapLines { a: usize, b: usize },
    Truncate { at: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1usize..40).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (any::<usize>(), prop_oneof![prop::sample::select(TOKENS).prop_map(String::from), any::<String>()])
            .prop_map(|(at, piece)| Mutation::Insert { at, piece }),
        (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::Replace { at, byte }),
        any::<usize>().prop_map(|line| Mutation::DuplicateLine { line }),
        any::<usize>().prop_map(|line| Mutation::DeleteLine { line }),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines { a, b }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
    ]
}

/// Apply `muts` to `base` at byte level (positions modulo the length);
/// invalid UTF-8 is replaced as the file readers do.
fn mutate(base: &str, muts: &[Mutation]) -> String {
    let mut bytes = base.as_bytes().to_vec();
    for m in muts {
        let n = bytes.len().max(1);
        match m {
            Mutation::Delete { at, len } => {
                let at = at % n;
                let end = (at + len).min(bytes.len());
                if at < end {
                    bytes.drain(at..end);
                }
            }
            Mutation::Insert { at, piece } => {
                let at = (at % n).min(bytes.len());
                bytes.splice(at..at, piece.bytes());
            }
            Mutation::Replace { at, byte } => {
                if !bytes.is_empty() {
                    bytes[at % n] = *byte;
                }
            }
            Mutation::DuplicateLine { line } | Mutation::DeleteLine { line } => {
                let mut lines: Vec<Vec<u8>> = bytes.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
                let i = line % lines.len();
                if matches!(m, Mutation::DuplicateLine { .. }) {
                    let l = lines[i].clone();
                    lines.insert(i, l);
                } else {
                    lines.remove(i);
                }
                bytes = lines.join(&b'\n');
            }
            Mutation::SwapLines { a, b } => {
                let mut lines: Vec<Vec<u8>> = bytes.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
                let k = lines.len();
                lines.swap(a % k, b % k);
                bytes = lines.join(&b'\n');
            }
            Mutation::Truncate { at } => bytes.truncate(at % n),
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// One past the last line, counting `\n` or (in files without `\n`) `\r`
/// line endings.
fn max_line(text: &str) -> usize {
    text.split('\n').count().max(text.split('\r').count()) + 1
}

fn check_trc(text: &str) -> Result<(), TestCaseError> {
    match trc::parse(text, Path::new("fuzz.trc")) {
        Ok(t) => {
            prop_assert_eq!(t.times_s.len(), t.n_frames());
            prop_assert_eq!(t.frame_numbers.len(), t.n_frames());
            prop_assert!(t.positions_m.iter().all(|r| r.len() == t.n_markers()));
            prop_assert!(t.times_s.iter().all(|x| x.is_finite()));
            // Positions are finite or whole-marker gaps.
            prop_assert!(t.positions_m.iter().flatten().all(|p| p.iter().all(|c| c.is_finite()) || p.iter().all(|c| c.is_nan())));
            // Whatever parsed can be written and parsed again.
            let again = trc::parse(&trc::to_string(&t, t.header.units), Path::new("again.trc"));
            prop_assert!(again.is_ok(), "rewrite failed: {:?}", again.err());
        }
        Err(IoError::Parse { line, .. }) => {
            prop_assert!(line >= 1 && line <= max_line(text), "line {}", line)
        }
        Err(e) => prop_assert!(false, "unexpected error kind {e:?}"),
    }
    Ok(())
}

fn check_storage(text: &str) -> Result<(), TestCaseError> {
    match storage::parse(text, Path::new("fuzz.sto")) {
        Ok(t) => {
            prop_assert_eq!(t.time_s.len(), t.n_rows());
            prop_assert!(t.data.iter().all(|r| r.len() == t.labels.len()));
            prop_assert!(t.time_s.iter().all(|x| x.is_finite()));
            let again = storage::parse(&storage::to_string(&t), Path::new("again.sto"));
            prop_assert!(again.is_ok(), "rewrite failed: {:?}", again.err());
        }
        Err(IoError::Parse { line, .. }) => {
            prop_assert!(line >= 1 && line <= max_line(text), "line {}", line)
        }
        Err(e) => prop_assert!(false, "unexpected error kind {e:?}"),
    }
    Ok(())
}

const TRC_HEADER: &str = "PathFileType\t4\t(X/Y/Z)\tf.trc\n\
    DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n\
    100\t100\t2\t2\tmm\t100\t1\t2\nFrame#\tTime\tA\t\t\tB\t\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\t\n\n";
const STO_HEADER: &str = "name\nversion=1\nnRows=2\nnColumns=3\ninDegrees=yes\nendheader\ntime\ta\tb\n";

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn trc_arbitrary_strings(s in any::<String>(), soup in token_soup(120)) {
        check_trc(&s)?;
        check_trc(&soup)?;
        check_trc(&(TRC_HEADER.to_string() + &soup))?;
    }

    #[test]
    fn storage_arbitrary_strings(s in any::<String>(), soup in token_soup(120)) {
        check_storage(&s)?;
        check_storage(&soup)?;
        check_storage(&(STO_HEADER.to_string() + &soup))?;
    }

    #[test]
    fn trc_mutated_real_file(muts in prop::collection::vec(mutation(), 1..8)) {
        let base = text("arm26_elbow_flex.trc");
        check_trc(&mutate(&base, &muts))?;
    }

    #[test]
    fn storage_mutated_real_files(muts in prop::collection::vec(mutation(), 1..8), which in 0usize..3) {
        let file = ["arm26_InverseDynamics_filtered.sto", "ThorascapularShoulderModel_static.mot",
                    "_ik_marker_errors.sto"][which];
        check_storage(&mutate(&text(file), &muts))?;
    }
}

fn marker_table() -> impl Strategy<Value = (MarkerTable, LengthUnit)> {
    (0usize..5, 0usize..12).prop_flat_map(|(n, frames)| {
        (
            prop::collection::vec("[A-Za-z][A-Za-z0-9_. ]{0,6}[A-Za-z0-9]", n),
            prop::collection::vec(
                prop::collection::vec(
                    prop_oneof![
                        9 => (-5.0f64..5.0, -5.0f64..5.0, -5.0f64..5.0).prop_map(|(x, y, z)| Vector3::new(x, y, z)),
                        1 => Just(Vector3::repeat(f64::NAN)),
                    ],
                    n,
                ),
                frames,
            ),
            prop::collection::vec(1e-4f64..1.0, frames),
            prop::sample::select(vec![LengthUnit::Millimetres, LengthUnit::Centimetres, LengthUnit::Metres]),
            1.0f64..2000.0,
        )
            .prop_map(|(names, positions, steps, units, rate)| {
                // Unique names: suffix the index.
                let names = names.into_iter().enumerate().map(|(i, s)| format!("{s}{i}")).collect();
                let times = steps
                    .iter()
                    .scan(0.0, |t, dt| {
                        let now = *t;
                        *t += dt;
                        Some(now)
                    })
                    .collect();
                (MarkerTable::new(names, times, positions, rate), units)
            })
    })
}

fn storage_table() -> impl Strategy<Value = StorageTable> {
    (0usize..6, 0usize..10).prop_flat_map(|(n, rows)| {
        (
            "[A-Za-z][A-Za-z0-9 _]{0,10}[A-Za-z]",
            prop::option::of(any::<bool>()),
            prop::option::of(-3i32..5),
            prop::collection::vec(prop_oneof![Just(String::new()), "# [A-Za-z0-9 #.,()=_]{0,20}[a-z]"], 0..4),
            prop::collection::vec("[A-Za-z][A-Za-z0-9_.]{0,8}", n),
            prop::collection::vec(-1e6f64..1e6, rows),
            prop::collection::vec(prop::collection::vec(any::<f64>(), n), rows),
        )
            .prop_map(|(name, in_degrees, version, header_lines, labels, time_s, data)| StorageTable {
                name,
                version,
                in_degrees,
                header_lines,
                labels: labels.into_iter().enumerate().map(|(i, s)| format!("{s}_{i}")).collect(),
                time_label: "time".into(),
                time_s,
                data,
            })
    })
}

proptest! {
    #![proptest_config(config(500))]

    #[test]
    fn trc_generated_tables_round_trip((table, units) in marker_table()) {
        let back = trc::parse(&trc::to_string(&table, units), Path::new("rt.trc")).unwrap();
        prop_assert_eq!(&back.marker_names, &table.marker_names);
        prop_assert_eq!(&back.frame_numbers, &table.frame_numbers);
        prop_assert_eq!(&back.times_s, &table.times_s);
        prop_assert_eq!(back.header.data_rate_hz, table.header.data_rate_hz);
        prop_assert_eq!(back.header.units, units);
        prop_assert!(back.warnings.is_empty(), "{:?}", back.warnings);
        for (ra, rb) in table.positions_m.iter().zip(&back.positions_m) {
            for (a, b) in ra.iter().zip(rb) {
                for k in 0..3 {
                    prop_assert!(close(a[k], b[k], 1e-12), "{} vs {}", a, b);
                }
            }
        }
    }

    #[test]
    fn storage_generated_tables_round_trip(table in storage_table()) {
        let back = storage::parse(&storage::to_string(&table), Path::new("rt.sto")).unwrap();
        prop_assert_eq!(&back.name, &table.name);
        let old = table.version.is_none() && table.in_degrees.is_none();
        prop_assert_eq!(back.in_degrees, if old { None } else { Some(table.assumed_in_degrees()) });
        prop_assert_eq!(back.version, if old { None } else { Some(1) });
        prop_assert_eq!(back.assumed_in_degrees(), table.assumed_in_degrees());
        prop_assert_eq!(&back.header_lines, &table.header_lines);
        prop_assert_eq!(&back.labels, &table.labels);
        prop_assert_eq!(&back.time_s, &table.time_s);
        for (ra, rb) in table.data.iter().zip(&back.data) {
            for (a, b) in ra.iter().zip(rb) {
                // Bit-exact, NaN included.
                prop_assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{} vs {}", a, b);
            }
        }
    }
}

// ------------------------------------------------------ XML depth and C3D

/// Nested elements, some written as `<e/>`, some with text, to `depth`.
fn nested_xml(depth: usize, empty_leaf: bool, text: &str) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n");
    for k in 0..depth {
        s.push_str(&format!("<e{}>", k % 7));
    }
    if empty_leaf {
        s.push_str("<leaf/>");
    }
    s.push_str(text);
    for k in (0..depth).rev() {
        s.push_str(&format!("</e{}>", k % 7));
    }
    s
}

fn qualisys() -> &'static [u8] {
    static BYTES: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    BYTES.get_or_init(|| std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/c3d/Qualisys.c3d")).unwrap())
}

proptest! {
    #![proptest_config(config(300))]

    /// Any nesting depth: a tree when within the limit, else a `Parse`
    /// error at a line of the file, never a stack overflow (run on a 2 MiB
    /// stack, a worker's default).
    #[test]
    fn xml_depth_is_limited(depth in 1usize..3000, empty_leaf in any::<bool>(), text in "[a-z0-9 ]{0,8}") {
        let doc = nested_xml(depth, empty_leaf, &text);
        let r = std::thread::Builder::new().stack_size(2 << 20).spawn(move || {
            sinew_io::xml::parse_document(&doc, Path::new("d.xml")).map(|_| ()).map_err(|e| e.to_string())
        }).unwrap().join().expect("no panic, no overflow");
        let deepest = depth + usize::from(empty_leaf);
        if deepest <= sinew_io::xml::MAX_DEPTH {
            prop_assert!(r.is_ok(), "depth {deepest}: {r:?}");
        } else {
            let e = r.unwrap_err();
            prop_assert!(e.starts_with("d.xml:2:") && e.contains("nested"), "{e}");
        }
    }

    /// Any values in the header words that size a C3D file (parameter and
    /// data pointers, point and analog counts, first and last frame, scale)
    /// and the processor byte: an error or a table, never a panic (not even
    /// a caught one) and never an allocation beyond the file's size.
    #[test]
    fn c3d_header_words_never_panic(
        edits in prop::collection::vec((prop::sample::select(vec![0usize, 2, 4, 6, 8, 12, 14, 16, 18, 20, 22, 1024 + 3]), any::<u16>()), 1..6),
        cut in prop::option::of(0usize..1_300_000),
    ) {
        let mut b = qualisys().to_vec();
        for (at, v) in &edits {
            if *at == 1024 + 3 {
                b[*at] = (*v % 256) as u8;
            } else if *at == 0 {
                b[0] = (*v % 256) as u8;
            } else {
                b[*at..*at + 2].copy_from_slice(&v.to_le_bytes());
            }
        }
        if let Some(c) = cut {
            b.truncate(c);
        }
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sinew-c3d-fuzz");
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join(format!("h{}-{:?}.c3d", std::process::id(), std::thread::current().id()));
        std::fs::write(&f, &b).unwrap();
        let before = sinew_io::c3d::panics_caught();
        let r = sinew_io::c3d::read(&f);
        prop_assert_eq!(sinew_io::c3d::panics_caught(), before, "the parser panicked on {:?} (cut {:?}): {:?}", edits, cut, r.as_ref().err().map(|e| e.to_string()));
        if let Err(e) = r {
            prop_assert!(e.to_string().contains(".c3d"), "{}", e);
        }
    }
}
