//! Link options of the `sinew` binary.
//!
//! The binary is linked as a position-dependent (non-PIE) executable: a PIE
//! of this size has about 26,000 relocations that the dynamic loader
//! applies at every start, touching some 140 more pages. Without them
//! `sinew --version` starts in 1.38 ms instead of 1.63 ms on the 2-core
//! benchmark machine (`perf stat -r 100`), a saving every command and every
//! worker process of a study pays. The cost is that the binary's own code is
//! not placed at a random address (the libraries, stack and heap still are);
//! for a local analysis tool that reads the user's own files this is the
//! right trade. Only this binary is affected: tests, examples and the Python
//! extension are linked as before.
fn main() {
    println!("cargo:rustc-link-arg-bin=sinew=-no-pie");
}
