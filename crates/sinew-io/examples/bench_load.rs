//! Time reading model and data files in-process (best of many repeats):
//! the XML tree alone, the whole `.osim` load, and `.trc` / `.mot` reads.
//!
//! ```text
//! cargo run --release -p sinew-io --example bench_load -- FILE...
//! ```
//!
//! Files are told apart by extension (`.osim`, `.trc`, `.mot`/`.sto`, other
//! XML). Targets: gait2392 `.osim` ≤ 3 ms, a 200 KB `.trc` ≤ 1 ms.

use std::path::Path;
use std::time::Instant;

fn best<T>(repeats: usize, mut f: impl FnMut() -> T) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let t = Instant::now();
        std::hint::black_box(f());
        best = best.min(t.elapsed().as_secs_f64());
    }
    best
}

fn main() {
    let files: Vec<String> = std::env::args().skip(1).collect();
    if files.is_empty() {
        eprintln!("usage: bench_load FILE...");
        std::process::exit(2);
    }
    for f in &files {
        let path = Path::new(f);
        let bytes = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        let text = std::fs::read_to_string(path).expect("readable text file");
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        let n = 50;
        let read_s = best(n, || sinew_io::files::read_input_string(path).expect("read"));
        let line = match ext.as_str() {
            "osim" => {
                let tree_s = best(n, || sinew_io::xml::parse_document(&text, path).expect("xml"));
                let opts = sinew_io::osim::LoadOptions { allow_unsupported: true };
                let parse_s = best(n, || sinew_io::osim::parse_with(&text, path, &opts).expect("model"));
                let load_s = best(n, || sinew_io::osim::load_with(path, &opts).expect("model"));
                format!(
                    "read {:.3} ms, XML tree {:.3} ms, model from text {:.3} ms, whole load {:.3} ms",
                    1e3 * read_s,
                    1e3 * tree_s,
                    1e3 * parse_s,
                    1e3 * load_s
                )
            }
            "trc" => {
                let parse_s = best(n, || sinew_io::trc::parse(&text, path).expect("trc"));
                let load_s = best(n, || sinew_io::trc::read(path).expect("trc"));
                format!("read {:.3} ms, parse {:.3} ms, whole read {:.3} ms", 1e3 * read_s, 1e3 * parse_s, 1e3 * load_s)
            }
            "mot" | "sto" => {
                let parse_s = best(n, || sinew_io::storage::parse(&text, path).expect("storage"));
                let table = sinew_io::storage::parse(&text, path).expect("storage");
                let write_s = best(n, || sinew_io::storage::to_string(&table));
                format!("read {:.3} ms, parse {:.3} ms, to text {:.3} ms", 1e3 * read_s, 1e3 * parse_s, 1e3 * write_s)
            }
            _ => {
                let tree_s = best(n, || sinew_io::xml::parse_document(&text, path).expect("xml"));
                format!("read {:.3} ms, XML tree {:.3} ms", 1e3 * read_s, 1e3 * tree_s)
            }
        };
        println!("{f} ({:.0} KB): {line}", bytes as f64 / 1024.0);
    }
}
