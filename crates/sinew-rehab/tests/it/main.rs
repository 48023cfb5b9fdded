//! The integration tests of `sinew-rehab`, one test binary: each file is a module
//! (`cargo test -p sinew-rehab --test it MODULE::` runs one).

mod han_feng_zhu_report;
mod mechanisms;
