//! Mesh readers against hand-made files (a right tetrahedron with legs
//! 1, 2, 3 m: volume 1 m³, four outward faces) and a real OpenSim mesh
//! (`talus.vtp` of opensim-models' Geometry folder, ASCII, and the same mesh
//! written by VTK 9 in its binary layouts by `tools/mesh_ref/vtp_variants.py`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use sinew_io::mesh::{self, TriMesh};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mesh").join(name)
}

/// Every directed edge appears once and its reverse once: a closed,
/// consistently wound surface.
fn assert_closed(m: &TriMesh) {
    let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &edges {
        assert_eq!(n, 1, "edge {a}->{b} used {n} times");
        assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}->{b} has no opposite");
    }
}

fn assert_tetra(m: &TriMesh) {
    assert_eq!(m.positions.len(), 4);
    assert_eq!(m.triangles.len(), 4);
    assert_closed(m);
    assert!((m.signed_volume() - 1.0).abs() < 1e-6, "volume {}", m.signed_volume());
    assert_eq!(m.bounds(), Some(([0.0; 3], [1.0, 2.0, 3.0])));
}

#[test]
fn hand_made_tetrahedron_in_every_format() {
    assert_tetra(&mesh::read(&data("tetra_ascii.vtp")).unwrap());
    assert_tetra(&mesh::read(&data("tetra.obj")).unwrap());
    assert_tetra(&mesh::read(&data("tetra_ascii.stl")).unwrap());
    // Binary STL of the same facets: 80-byte header, count, 50 bytes each.
    let ascii = std::fs::read_to_string(data("tetra_ascii.stl")).unwrap();
    let vertices: Vec<f32> =
        ascii.lines().filter_map(|l| l.trim().strip_prefix("vertex ")).flat_map(|l| l.split_whitespace().map(|v| v.parse::<f32>().unwrap())).collect();
    let mut bin = vec![0u8; 80];
    bin.extend_from_slice(&4u32.to_le_bytes());
    for f in vertices.chunks(9) {
        bin.extend_from_slice(&[0u8; 12]);
        for v in f {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        bin.extend_from_slice(&[0u8; 2]);
    }
    assert_tetra(&mesh::parse_stl(&bin, Path::new("tetra.stl")).unwrap());
}

#[test]
fn real_opensim_vtp_is_a_closed_surface() {
    let m = mesh::read(&data("talus.vtp")).unwrap();
    // The file's Piece: NumberOfPoints="99" NumberOfPolys="194", all triangles.
    assert_eq!((m.positions.len(), m.triangles.len()), (99, 194));
    assert_eq!(m.positions[0], [-0.017_534, -0.005_773, -0.001_672]);
    assert_closed(&m);
    // A talus is a few cm across: volume well above zero and below 50 cm³,
    // triangles facing outwards.
    let v = m.signed_volume();
    assert!(v > 5e-6 && v < 5e-5, "talus volume {v} m³");
}

#[test]
fn vtk_binary_layouts_read_the_same_mesh() {
    let ascii = mesh::read(&data("talus.vtp")).unwrap();
    for f in ["talus_binary_zlib.vtp", "talus_binary.vtp", "talus_appended_raw.vtp", "talus_appended_base64_zlib.vtp", "talus_binary_uint64_zlib.vtp"] {
        let m = mesh::read(&data(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!(m.triangles, ascii.triangles, "{f}");
        for (a, b) in m.positions.iter().zip(&ascii.positions) {
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() <= 1e-6 * b[k].abs().max(1e-3), "{f}: {a:?} vs {b:?}");
            }
        }
    }
}

#[test]
fn bad_files_name_the_file_and_place() {
    let dir = std::env::temp_dir().join(format!("sinew-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "bad_index.obj:4"),
        ("short.obj", "v 0 0\n", "short.obj:1"),
        ("bad.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n", "bad.stl:4"),
        ("not_polydata.vtp", "<VTKFile type=\"UnstructuredGrid\"></VTKFile>", "expected PolyData"),
        (
            "bad_conn.vtp",
            "<VTKFile type=\"PolyData\"><PolyData><Piece NumberOfPoints=\"1\"><Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0</DataArray></Points><Polys><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 0 4</DataArray><DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">3</DataArray></Polys></Piece></PolyData></VTKFile>",
            "point index 4",
        ),
        (
            "bad_b64.vtp",
            "<VTKFile type=\"PolyData\"><PolyData><Piece><Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"binary\">!!!!</DataArray></Points></Piece></PolyData></VTKFile>",
            "base64",
        ),
        ("mesh.ply", "ply\n", "expected a .vtp, .stl or .obj"),
    ];
    for (name, text, expect) in cases {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let e = mesh::read(&p).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(expect), "{name}: {e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
