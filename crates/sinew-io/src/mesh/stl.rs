//! STL, ASCII (`solid … facet normal … outer loop vertex x y z …`) or binary
//! (80-byte header, `u32` triangle count, then per triangle a normal, three
//! vertices as little-endian `f32` and a 2-byte attribute). Vertices are
//! merged when bit-identical, so a closed STL gives a closed mesh.

use std::collections::HashMap;
use std::path::Path;

use super::{TriMesh, parse_err};
use crate::IoError;

/// Parse an STL file's bytes (ASCII or binary, told apart by the binary
/// layout's exact size).
pub fn parse_stl(bytes: &[u8], path: &Path) -> Result<TriMesh, IoError> {
    let binary_size = |n: usize| 84 + 50 * n;
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes(bytes[80..84].try_into().expect("4 bytes")) as usize;
        if bytes.len() == binary_size(n) {
            return parse_binary(bytes, n, path);
        }
    }
    let text = std::str::from_utf8(bytes)
        .map_err(|_| IoError::Invalid { path: path.to_path_buf(), msg: "neither a binary STL (84 + 50 × triangle count bytes) nor ASCII text".into() })?;
    if !text.trim_start().starts_with("solid") {
        return Err(IoError::Invalid {
            path: path.to_path_buf(),
            msg: "neither a binary STL (size does not match its triangle count) nor an ASCII STL (does not start with 'solid')".into(),
        });
    }
    parse_ascii(text, path)
}

#[derive(Default)]
struct Merger {
    mesh: TriMesh,
    index: HashMap<[u32; 3], u32>,
}

impl Merger {
    fn vertex(&mut self, p: [f32; 3]) -> u32 {
        let key = p.map(f32::to_bits);
        let next = self.mesh.positions.len() as u32;
        *self.index.entry(key).or_insert_with(|| {
            self.mesh.positions.push(p);
            next
        })
    }
}

fn parse_binary(bytes: &[u8], n: usize, path: &Path) -> Result<TriMesh, IoError> {
    let mut m = Merger::default();
    for k in 0..n {
        let rec = &bytes[84 + 50 * k..84 + 50 * (k + 1)];
        let f = |i: usize| f32::from_le_bytes(rec[4 * i..4 * i + 4].try_into().expect("4 bytes"));
        let t = [0, 1, 2].map(|v| m.vertex([f(3 + 3 * v), f(4 + 3 * v), f(5 + 3 * v)]));
        m.mesh.triangles.push(t);
    }
    m.mesh.validate(path)
}

fn parse_ascii(text: &str, path: &Path) -> Result<TriMesh, IoError> {
    let mut m = Merger::default();
    let mut facet: Vec<u32> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut w = line.split_whitespace();
        match w.next() {
            Some("vertex") => {
                let v: Vec<f32> =
                    w.map(|t| t.parse::<f32>()).collect::<Result<_, _>>().map_err(|_| parse_err(path, i + 1, "vertex: expected three numbers"))?;
                if v.len() != 3 {
                    return Err(parse_err(path, i + 1, format!("vertex: expected three numbers, found {}", v.len())));
                }
                facet.push(m.vertex([v[0], v[1], v[2]]));
            }
            Some("endfacet") => {
                if facet.len() < 3 {
                    return Err(parse_err(path, i + 1, format!("facet with {} vertices; a facet needs 3", facet.len())));
                }
                m.mesh.push_polygon(&facet);
                facet.clear();
            }
            _ => {}
        }
    }
    m.mesh.validate(path)
}
