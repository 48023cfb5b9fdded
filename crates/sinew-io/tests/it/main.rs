//! The integration tests of `sinew-io`, one test binary: each file is a module
//! (`cargo test -p sinew-io --test it MODULE::` runs one).

mod c3d_golden;
mod common;
mod fuzz;
mod hardening;
mod mesh_files;
mod osim_errors;
mod osim_support;
mod osim_write;
mod storage_files;
mod trc_files;
