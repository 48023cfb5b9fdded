//! The integration tests of `sinew-pipeline`, one test binary: each file is a module
//! (`cargo test -p sinew-pipeline --test it MODULE::` runs one).
//! frame_allocations.rs stays a binary of its own (see its header).

mod batch;
mod check_real;
mod run_study;
