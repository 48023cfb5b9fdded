use std::time::Instant;
fn main() {
    for p in std::env::args().skip(1) {
        let mut best = f64::MAX;
        for _ in 0..20 {
            let t = Instant::now();
            if p.ends_with(".osim") {
                let _ = sinew_io::osim::load(std::path::Path::new(&p)).unwrap();
            } else if p.ends_with(".xml") {
                let s = sinew_io::external_loads::read(std::path::Path::new(&p)).unwrap();
                let _ = sinew_io::external_loads::read_data(&s, std::path::Path::new(&p).parent().unwrap()).unwrap();
            } else {
                let _ = sinew_io::storage::read(std::path::Path::new(&p)).unwrap();
            }
            best = best.min(t.elapsed().as_secs_f64());
        }
        println!("{p}: {:.3} ms", best * 1e3);
    }
}
