//! The integration tests of `sinew-muscle`, one test binary: each file is a module
//! (`cargo test -p sinew-muscle --test it MODULE::` runs one).

mod hill_golden;
mod path_golden;
mod torus_golden;
