//! Trajectory similarity and mechanism mobility, and the numerical check of
//! Han, Feng & Zhu ("Design and Analysis of Rehabilitation Training Mechanism
//! Based on Upper Limb Rehabilitation Movements").
//!
//! * [`frechet`]: discrete Fréchet distance (full table and linear memory).
//! * [`fit`]: R² (per axis, pooled, flattened), squared Pearson r², RMSE.
//! * [`mobility`]: Grübler–Kutzbach mobility, planar and spatial.
//! * [`trajectory`]: trajectories from CSV, `.sto`/`.mot` and `.trc` files,
//!   with column selection and time alignment checks.
//! * [`han_feng_zhu`]: the paper's Tables 1, 2 and 4–9 transcribed, recomputed,
//!   and the Markdown report that sets each claim beside the recomputed value.
//!
//! Lengths are metres throughout.

pub mod error;
pub mod fit;
pub mod frechet;
pub mod han_feng_zhu;
pub mod mobility;
mod points;
pub mod trajectory;

pub use error::MetricsError;
pub use fit::{RSquared, Rmse, pearson_r2, pointwise_distance, r_squared, r_squared_axis, rmse};
pub use frechet::{discrete_frechet, discrete_frechet_linear_memory, endpoint_lower_bound};
pub use points::euclidean;
