//! Wavefront OBJ: `v x y z` vertices and `f` faces (`i`, `i/t`, `i//n`,
//! `i/t/n`; 1-based, negative indices count back from the last vertex);
//! polygons are fan-triangulated. Texture coordinates, normals, groups and
//! materials are not needed for display and are skipped.

use std::path::Path;

use super::{TriMesh, parse_err};
use crate::IoError;

/// Parse an OBJ file's text.
pub fn parse_obj(text: &str, path: &Path) -> Result<TriMesh, IoError> {
    let mut mesh = TriMesh::default();
    let mut poly: Vec<u32> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        let mut w = line.split_whitespace();
        match w.next() {
            Some("v") => {
                let v: Vec<f32> =
                    w.take(3).map(str::parse::<f32>).collect::<Result<_, _>>().map_err(|_| parse_err(path, i + 1, "v: expected three numbers"))?;
                if v.len() != 3 {
                    return Err(parse_err(path, i + 1, format!("v: expected three numbers, found {}", v.len())));
                }
                mesh.positions.push([v[0], v[1], v[2]]);
            }
            Some("f") => {
                poly.clear();
                let n = mesh.positions.len() as i64;
                for t in w {
                    let idx: i64 = t.split('/').next().unwrap_or("").parse().map_err(|_| parse_err(path, i + 1, format!("f: '{t}' is not a vertex index")))?;
                    let k = if idx > 0 { idx - 1 } else { n + idx };
                    if idx == 0 || k < 0 || k >= n {
                        return Err(parse_err(path, i + 1, format!("f: vertex {idx} does not exist ({n} vertices so far)")));
                    }
                    poly.push(k as u32);
                }
                if poly.len() < 3 {
                    return Err(parse_err(path, i + 1, format!("f: a face needs 3 vertices, found {}", poly.len())));
                }
                mesh.push_polygon(&poly);
            }
            _ => {}
        }
    }
    mesh.validate(path)
}
