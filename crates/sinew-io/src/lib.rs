//! OpenSim file formats, converted to SI at the edge.
//!
//! * [`trc`]: marker trajectories (`.trc`).
//! * [`storage`]: OpenSim storage tables (`.mot`, `.sto`).
//! * [`osim`]: OpenSim models (`.osim`) into a [`sinew_model::Model`].
//! * [`c3d`]: motion-capture files (markers, analog channels, force
//!   plates); [`c3d_write`]: writing markers and type 1 force plates.
//! * [`mesh`]: display meshes (`.vtp`, `.stl`, `.obj`) and the meshes a
//!   model attaches to its bodies.

pub mod error;

pub use error::IoError;
pub use files::write_atomic;
pub mod analyze_setup;
#[cfg(feature = "c3d")]
pub mod c3d;
pub mod c3d_write;
pub mod external_loads;
pub mod files;
pub mod frame;
pub mod id_setup;
pub mod ik_setup;
pub mod markers;
pub mod mesh;
pub mod motion;
pub mod osim;
pub mod osim_write;
pub mod scale_setup;
pub mod so_setup;
pub mod storage;
mod text;
pub mod trajectory;
pub mod trc;
pub mod xml;
