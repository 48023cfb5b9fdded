//! The root package's integration tests, one module per area, linked into
//! one test binary (`cargo test --test it`; one area: `cargo test --test it
//! id_golden::`). Each module reads the repository's `tests/data/` and runs
//! the `sinew` binary where it tests the command line; `common` holds the
//! functions several modules share.

mod common;

mod analyses_golden;
mod cli_analyze;
mod cli_c3d;
mod cli_dh;
mod cli_envelope;
mod cli_metrics;
mod cli_model_fk;
mod cli_scale;
mod cli_unsupported;
mod coupled_models_golden;
mod crate_test_data;
mod das3_golden;
mod fk_golden;
mod force_elements_golden;
mod hostile;
mod id_golden;
mod ik_golden;
mod jacobian_fd;
mod mechanism_golden;
mod osim_write_roundtrip;
mod pipeline_study;
mod rajagopal_golden;
mod rehab_study;
mod report_browser;
mod scale_golden;
mod so_golden;
mod study_analyze;
mod study_c3d;
mod study_consistency;
mod study_subjects;
