//! The integration tests of `sinew-exo`, one test binary: each file is a module
//! (`cargo test -p sinew-exo --test it MODULE::` runs one).

mod anthropometry;
mod common;
mod cosim;
mod experiment;
mod fd;
mod load_carriage;
mod paper_muscle;
mod stability;
