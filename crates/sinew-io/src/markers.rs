//! Marker trajectories from any supported file, chosen by extension:
//! `.trc` ([`crate::trc`]) or `.c3d` ([`crate::c3d`], feature `c3d`).

use std::path::Path;

use crate::IoError;
use crate::trc::MarkerTable;

/// Read markers from a `.trc` or `.c3d` file (positions in metres, NaN for
/// gaps). The extension is compared case-insensitively; any other extension
/// is read as `.trc`, as before this helper existed.
pub fn read_any(path: &Path) -> Result<MarkerTable, IoError> {
    read_any_with(path, &crate::trc::TrcOptions::default())
}

/// [`read_any`] with the options of the `.trc` reader.
pub fn read_any_with(path: &Path, trc: &crate::trc::TrcOptions) -> Result<MarkerTable, IoError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("c3d") => read_c3d(path),
        _ => crate::trc::read_with(path, trc),
    }
}

#[cfg(feature = "c3d")]
fn read_c3d(path: &Path) -> Result<MarkerTable, IoError> {
    crate::c3d::read(path).map(|c| c.markers)
}

#[cfg(not(feature = "c3d"))]
fn read_c3d(path: &Path) -> Result<MarkerTable, IoError> {
    Err(IoError::Invalid {
        path: path.to_path_buf(),
        msg: "C3D support is not built in (sinew-io feature `c3d` is off); convert the file to .trc first".into(),
    })
}
