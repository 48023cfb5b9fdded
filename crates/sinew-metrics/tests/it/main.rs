//! The integration tests of `sinew-metrics`, one test binary: each file is a module
//! (`cargo test -p sinew-metrics --test it MODULE::` runs one).

mod fit;
mod frechet;
mod han_feng_zhu_report;
mod mobility;
mod trajectory_files;
