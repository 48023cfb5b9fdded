//! Reports people read: a self-contained HTML page per study (or per job)
//! with a 3D view of each trial and the field's gait figures and tables.
//!
//! # Brief overview
//!
//! * [`scene`]: what a trial's view shows, as plain data — per-frame body
//!   poses with the shapes fixed to each body (meshes, or the skeleton from
//!   the joint frames), experimental and model markers, muscle paths with
//!   activations, forces at their points of application, and curves on the
//!   same time axis.
//! * [`capture`]: a scene from a [`sinew_model::Model`], coordinates and the
//!   trial's results (forward kinematics, muscle paths by `sinew-muscle`).
//! * [`encode`]: the scene as compact JSON (16-bit quantised positions and
//!   quaternions, 8-bit activations, base64 typed arrays).
//! * [`page`]: the HTML page with the viewer; [`report`]: a study's page
//!   (quality flags, views, gait-cycle figures, the caller's tables);
//!   [`figures`]: gait-cycle small multiples (via `sinew-plot`, also SVG and
//!   PNG); [`tables`]: sortable tables; [`quality`]: per-trial flags.
//!
//! Knows no file format: callers (the CLI) read the results and hand them
//! over in memory; the only files written here are the figures.
//!
//! # Why a renderer of its own
//!
//! The page draws with a few hundred lines of plain WebGL 1 in
//! `assets/viewer.js` (one lit shader; unit sphere, cylinder and cone
//! instanced by matrix; meshes uploaded once per scene; grid and error lines
//! as `LINES`) instead of inlining three.js or a similar library: a scene
//! here is rigid bodies, spheres and bars, which needs no scene graph,
//! loaders or materials; the page stays small (the script is ~28 kB against
//! ~650 kB for a minified three.js) so a study with many trials opens quickly from
//! disk; and the project ships no code fetched from elsewhere, so there is
//! no third-party licence or update to carry. WebGL 1 runs in every current
//! browser and in headless Chromium's software renderer, which the browser
//! test uses.

pub mod capture;
pub mod encode;
mod error;
pub mod figures;
pub mod page;
pub mod quality;
pub mod report;
pub mod scene;
pub mod tables;

pub use error::ViewerError;
pub use page::{Page, Section, viewer_page};
pub use scene::Scene;
