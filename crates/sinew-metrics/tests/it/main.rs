//! The integration tests of `sinew-metrics`, one test binary: each file is a module
//! (`cargo test -p sinew-metrics --test it MODULE::` runs one).

mod fit;
mod frechet;
mod mobility;
mod trajectory_files;
