//! The integration tests of `sinew-dh`, one test binary: each file is a module
//! (`cargo test -p sinew-dh --test it MODULE::` runs one).

mod mot_rom;
mod opensim_fk;
