//! Display meshes: VTK XML PolyData (`.vtp`, the format of OpenSim's
//! `Geometry/` folder), STL (ASCII and binary) and Wavefront OBJ, read into
//! one triangle list; and the meshes a model attaches to its bodies
//! ([`attached`]).
//!
//! Every polygon is fan-triangulated and triangle strips are unrolled, so a
//! [`TriMesh`] is always a plain triangle list. Coordinates are kept as the
//! file gives them (OpenSim's meshes are in metres, in the frame they are
//! attached to; the model's `scale_factors` are applied by the caller).
//!
//! ```text
//! <VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">
//!   <PolyData><Piece NumberOfPoints="4" NumberOfPolys="2">
//!     <Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">
//!       0 0 0  1 0 0  1 1 0  0 1 0</DataArray></Points>
//!     <Polys>
//!       <DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3  0 2 3</DataArray>
//!       <DataArray type="Int32" Name="offsets" format="ascii">4 7</DataArray>
//!     </Polys>
//!   </Piece></PolyData>
//! </VTKFile>
//! ```

pub mod attached;
mod obj;
mod stl;
mod vtp;

use std::path::{Path, PathBuf};

use crate::IoError;

pub use attached::{AttachedMesh, attached_meshes};
pub use obj::parse_obj;
pub use stl::parse_stl;
pub use vtp::parse_vtp;

/// A triangle mesh: vertex positions and triangles as vertex indices.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions, in the file's units (m for OpenSim's meshes).
    pub positions: Vec<[f32; 3]>,
    /// Triangles, counter-clockwise seen from outside as the file gives them.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Axis-aligned bounds `(min, max)`, or `None` for an empty mesh.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let mut it = self.positions.iter();
        let first = *it.next()?;
        Some(it.fold((first, first), |(mut lo, mut hi), p| {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
            (lo, hi)
        }))
    }

    /// Enclosed volume by the divergence theorem, Σ (a · (b × c)) / 6 over
    /// the triangles: positive for a closed mesh with outward-facing
    /// (counter-clockwise) triangles.
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize].map(f64::from));
                let cross = [b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]];
                (a[0] * cross[0] + a[1] * cross[1] + a[2] * cross[2]) / 6.0
            })
            .sum()
    }

    /// Fan-triangulate polygon `poly` (vertex indices) into `self.triangles`.
    fn push_polygon(&mut self, poly: &[u32]) {
        for k in 1..poly.len().saturating_sub(1) {
            self.triangles.push([poly[0], poly[k], poly[k + 1]]);
        }
    }

    /// Check that every index refers to a vertex and every coordinate is finite.
    fn validate(self, path: &Path) -> Result<TriMesh, IoError> {
        let n = self.positions.len();
        if let Some(t) = self.triangles.iter().find(|t| t.iter().any(|&i| i as usize >= n)) {
            return Err(IoError::Invalid { path: path.to_path_buf(), msg: format!("triangle {t:?} refers to a vertex beyond the {n} vertices") });
        }
        if let Some(i) = self.positions.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
            return Err(IoError::Invalid { path: path.to_path_buf(), msg: format!("vertex {i} has a non-finite coordinate") });
        }
        Ok(self)
    }
}

/// Read a mesh file, the format chosen by its extension (`.vtp`, `.stl`,
/// `.obj`, any case).
pub fn read(path: &Path) -> Result<TriMesh, IoError> {
    let bytes = std::fs::read(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
    let text = || std::str::from_utf8(&bytes).map_err(|e| IoError::Invalid { path: path.to_path_buf(), msg: format!("not UTF-8 text: {e}") });
    match ext.as_str() {
        "vtp" => parse_vtp(&bytes, path),
        "stl" => parse_stl(&bytes, path),
        "obj" => parse_obj(text()?, path),
        _ => Err(IoError::Invalid { path: path.to_path_buf(), msg: "unknown mesh format: expected a .vtp, .stl or .obj file".into() }),
    }
}

/// Where OpenSim looks for a model's mesh file `name`: beside the model,
/// in `Geometry/` beside the model, then in each of `extra_dirs`. Returns
/// the first existing file.
pub fn find_mesh_file(model_path: &Path, name: &str, extra_dirs: &[PathBuf]) -> Option<PathBuf> {
    let dir = model_path.parent().unwrap_or(Path::new("."));
    let mut candidates = vec![dir.join(name), dir.join("Geometry").join(name)];
    candidates.extend(extra_dirs.iter().map(|d| d.join(name)));
    candidates.into_iter().find(|p| p.is_file())
}

/// A parse error at a 1-based line.
fn parse_err(path: &Path, line: usize, msg: impl Into<String>) -> IoError {
    IoError::Parse { path: path.to_path_buf(), line, msg: msg.into() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_cube_volume_and_bounds() {
        // A unit cube as 6 quads, counter-clockwise from outside.
        let mut m = TriMesh { positions: (0..8).map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32]).collect(), triangles: vec![] };
        for q in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
            m.push_polygon(&q);
        }
        assert_eq!(m.triangles.len(), 12);
        assert!((m.signed_volume() - 1.0).abs() < 1e-12);
        assert_eq!(m.bounds(), Some(([0.0; 3], [1.0; 3])));
        let bad = TriMesh { positions: vec![[0.0; 3]], triangles: vec![[0, 0, 1]] };
        assert!(matches!(bad.validate(Path::new("x.obj")), Err(IoError::Invalid { .. })));
    }
}
