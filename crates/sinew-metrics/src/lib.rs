//! Trajectory similarity and mechanism mobility, on points in memory.
//!
//! * [`frechet`]: discrete Fréchet distance (full table and linear memory).
//! * [`fit`]: R² (per axis, pooled, flattened), squared Pearson r², RMSE.
//! * [`mobility`]: Grübler–Kutzbach mobility, planar and spatial.
//! * [`trajectory`]: column selection and time alignment of two trajectories
//!   (read from `.csv`, `.sto`/`.mot` and `.trc` files by `sinew-io`).
//!
//! Lengths are metres throughout.

pub mod error;
pub mod fit;
pub mod frechet;
pub mod mobility;
mod points;
pub mod trajectory;

pub use error::MetricsError;
pub use fit::{RSquared, Rmse, pearson_r2, pointwise_distance, r_squared, r_squared_axis, rmse};
pub use frechet::{discrete_frechet, discrete_frechet_linear_memory, endpoint_lower_bound};
pub use points::euclidean;
