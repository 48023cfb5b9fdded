//! The meshes an OpenSim model attaches to its bodies, read from the
//! `.osim` file: each `Mesh` of an `attached_geometry` list (4.0 format) on a
//! `Body`, on `Ground`, or on a `PhysicalOffsetFrame` (resolved to its body
//! through its `socket_parent` chain, translation and XYZ body-fixed
//! orientation), with its `scale_factors`; and in 3.0/1.x files the
//! `VisibleObject`'s `geometry_files` or `GeometrySet` `DisplayGeometry`
//! entries with their `transform` and `scale_factors`.
//!
//! ```text
//! <Body name="femur_r">
//!   <attached_geometry>
//!     <Mesh name="femur_r_geom_1">
//!       <socket_frame>..</socket_frame>
//!       <scale_factors>1.02 1.02 1.02</scale_factors>
//!       <mesh_file>femur_r.vtp</mesh_file>
//!     </Mesh>
//!   </attached_geometry>
//! ```

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::IoError;
use crate::xml::{Element, parse_document};

/// One mesh fixed to a body.
#[derive(Debug, Clone, PartialEq)]
pub struct AttachedMesh {
    /// The body the mesh moves with (`ground` for the ground frame).
    pub body: String,
    /// Pose of the mesh's frame in the body frame (offset frames folded in).
    pub x_body_mesh: Isometry3<f64>,
    /// Scale factors along the mesh frame's x, y, z.
    pub scale: Vector3<f64>,
    /// The file name as the model gives it (look it up with
    /// [`super::find_mesh_file`]).
    pub mesh_file: String,
    /// The element it came from, for messages: `Mesh name="…" (line n)`.
    pub element: String,
}

struct Offset {
    parent: String,
    x: Isometry3<f64>,
}

fn last_segment(p: &str) -> &str {
    p.trim().trim_end_matches('/').rsplit('/').next().unwrap_or("")
}

/// OpenSim's body-fixed X-Y-Z rotation `R = Rx(a)·Ry(b)·Rz(c)`.
fn body_fixed_xyz(r: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r.x)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), r.y)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), r.z)
}

fn numbers(el: &Element, path: &Path, child: &str, n: usize, default: &[f64]) -> Result<Vec<f64>, IoError> {
    let Some(t) = el.child_text(child) else {
        return Ok(default.to_vec());
    };
    let v: Option<Vec<f64>> = t.split_whitespace().map(crate::xml::parse_number).collect();
    match v {
        Some(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(IoError::Xml { path: path.to_path_buf(), element: format!("{}/{child}", el.label()), msg: format!("'{t}': expected {n} finite numbers") }),
    }
}

/// Read the attached meshes of the model file at `path`.
pub fn attached_meshes(path: &Path) -> Result<Vec<AttachedMesh>, IoError> {
    let text = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    parse_attached_meshes(&text, path)
}

/// [`attached_meshes`] of a model file's text.
pub fn parse_attached_meshes(text: &str, path: &Path) -> Result<Vec<AttachedMesh>, IoError> {
    let doc = parse_document(text, path)?;
    let mut offsets = HashMap::new();
    collect_offsets(&doc, path, &mut offsets)?;
    let mut out = Vec::new();
    visit(&doc, None, path, &offsets, &mut out)?;
    Ok(out)
}

fn collect_offsets(el: &Element, path: &Path, into: &mut HashMap<String, Offset>) -> Result<(), IoError> {
    for c in &el.children {
        if c.name == "PhysicalOffsetFrame"
            && let Some(parent) = c.child_text("socket_parent")
        {
            let t = numbers(c, path, "translation", 3, &[0.0; 3])?;
            let r = numbers(c, path, "orientation", 3, &[0.0; 3])?;
            let x = Isometry3::from_parts(Translation3::new(t[0], t[1], t[2]), body_fixed_xyz(&Vector3::new(r[0], r[1], r[2])));
            into.insert(c.name_attr().to_string(), Offset { parent: parent.to_string(), x });
        }
        collect_offsets(c, path, into)?;
    }
    Ok(())
}

/// The body and pose in it of the frame called `name`.
fn resolve(name: &str, offsets: &HashMap<String, Offset>, depth: usize) -> (String, Isometry3<f64>) {
    match offsets.get(name) {
        Some(o) if depth < 16 => {
            let (b, x) = resolve(last_segment(&o.parent), offsets, depth + 1);
            (b, x * o.x)
        }
        _ => (name.to_string(), Isometry3::identity()),
    }
}

fn visit(el: &Element, owner: Option<&Element>, path: &Path, offsets: &HashMap<String, Offset>, out: &mut Vec<AttachedMesh>) -> Result<(), IoError> {
    match &*el.name {
        "attached_geometry" => {
            if let Some(o) = owner {
                let frame = match &*o.name {
                    "Ground" => "ground".to_string(),
                    _ => o.name_attr().to_string(),
                };
                for m in el.children.iter().filter(|m| m.name == "Mesh") {
                    let Some(file) = m.child_text("mesh_file").filter(|f| !f.is_empty()) else {
                        continue;
                    };
                    // `socket_frame` `..` is the owner; another path names a frame.
                    let socket = m.child_text("socket_frame").unwrap_or("..");
                    let target = if socket == ".." || socket.is_empty() { frame.clone() } else { last_segment(socket).to_string() };
                    let (body, x) = resolve(&target, offsets, 0);
                    let s = numbers(m, path, "scale_factors", 3, &[1.0; 3])?;
                    out.push(AttachedMesh { body, x_body_mesh: x, scale: Vector3::new(s[0], s[1], s[2]), mesh_file: file.to_string(), element: m.label() });
                }
            }
            return Ok(());
        }
        // 3.0 and 1.x: <Body><VisibleObject>…</VisibleObject></Body>.
        "VisibleObject" => {
            if let Some(o) = owner.filter(|o| o.name == "Body") {
                let body = o.name_attr().to_string();
                let vis_x = transform6(el, path)?;
                let vis_s = numbers(el, path, "scale_factors", 3, &[1.0; 3])?;
                if let Some(files) = el.child_text("geometry_files") {
                    for f in files.split_whitespace() {
                        out.push(AttachedMesh {
                            body: body.clone(),
                            x_body_mesh: vis_x,
                            scale: Vector3::new(vis_s[0], vis_s[1], vis_s[2]),
                            mesh_file: f.to_string(),
                            element: el.label(),
                        });
                    }
                }
                for g in el.child("GeometrySet").into_iter().flat_map(|s| s.objects()).filter(|g| g.name == "DisplayGeometry") {
                    let Some(file) = g.child_text("geometry_file").filter(|f| !f.is_empty()) else {
                        continue;
                    };
                    let s = numbers(g, path, "scale_factors", 3, &[1.0; 3])?;
                    out.push(AttachedMesh {
                        body: body.clone(),
                        x_body_mesh: vis_x * transform6(g, path)?,
                        scale: Vector3::new(s[0] * vis_s[0], s[1] * vis_s[1], s[2] * vis_s[2]),
                        mesh_file: file.to_string(),
                        element: g.label(),
                    });
                }
            }
            return Ok(());
        }
        _ => {}
    }
    let is_frame = matches!(&*el.name, "Body" | "Ground" | "PhysicalOffsetFrame");
    for c in &el.children {
        visit(c, if is_frame { Some(el) } else { owner }, path, offsets, out)?;
    }
    Ok(())
}

/// A 3.0-format `transform` (rx ry rz x y z, XYZ body-fixed rotation).
fn transform6(el: &Element, path: &Path) -> Result<Isometry3<f64>, IoError> {
    let v = numbers(el, path, "transform", 6, &[0.0; 6])?;
    Ok(Isometry3::from_parts(Translation3::new(v[3], v[4], v[5]), body_fixed_xyz(&Vector3::new(v[0], v[1], v[2]))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meshes_on_bodies_ground_and_offset_frames() {
        let text = r#"<?xml version="1.0"?><OpenSimDocument Version="40000"><Model name="m">
          <ground><attached_geometry><Mesh name="floor"><socket_frame>..</socket_frame><mesh_file>floor.obj</mesh_file></Mesh></attached_geometry></ground>
          <BodySet><objects>
            <Body name="thigh">
              <attached_geometry><Mesh name="thigh_geom"><socket_frame>..</socket_frame><scale_factors>2 2 2</scale_factors><mesh_file>femur.vtp</mesh_file></Mesh></attached_geometry>
              <components><PhysicalOffsetFrame name="knee_cap_frame"><socket_parent>/bodyset/thigh</socket_parent>
                <translation>0 -0.4 0</translation><orientation>0 0 1.5707963267948966</orientation>
                <attached_geometry><Mesh name="patella_geom"><socket_frame>..</socket_frame><mesh_file>patella.stl</mesh_file></Mesh></attached_geometry>
              </PhysicalOffsetFrame></components>
            </Body>
          </objects></BodySet></Model></OpenSimDocument>"#;
        let m = parse_attached_meshes(text, Path::new("m.osim")).unwrap();
        // `<ground>` (lower case) is not a frame element of the 4.0 format.
        assert_eq!(m.iter().map(|a| (a.body.as_str(), a.mesh_file.as_str())).collect::<Vec<_>>(), [("thigh", "femur.vtp"), ("thigh", "patella.stl")]);
        assert_eq!(m[0].scale, Vector3::new(2.0, 2.0, 2.0));
        let p = m[1].x_body_mesh * nalgebra::Point3::new(1.0, 0.0, 0.0);
        assert!((p - nalgebra::Point3::new(0.0, 0.6, 0.0)).norm() < 1e-12, "offset frame rotated 90° about z and moved down 0.4: {p}");
    }

    #[test]
    fn version_30000_visible_objects() {
        let text = r#"<OpenSimDocument Version="30000"><Model name="m"><BodySet><objects>
          <Body name="tibia"><VisibleObject><geometry_files>tibia.vtp fibula.vtp</geometry_files><scale_factors>1 1.5 1</scale_factors>
            <transform>0 0 0 0 0.1 0</transform></VisibleObject></Body>
          <Body name="foot"><VisibleObject><GeometrySet><objects><DisplayGeometry><geometry_file>foot.vtp</geometry_file><transform>0 0 0 0.05 0 0</transform></DisplayGeometry></objects></GeometrySet></VisibleObject></Body>
        </objects></BodySet></Model></OpenSimDocument>"#;
        let m = parse_attached_meshes(text, Path::new("m.osim")).unwrap();
        assert_eq!(m.len(), 3);
        assert_eq!((m[1].body.as_str(), m[1].mesh_file.as_str(), m[1].scale.y), ("tibia", "fibula.vtp", 1.5));
        assert_eq!(m[0].x_body_mesh.translation.vector, Vector3::new(0.0, 0.1, 0.0));
        assert_eq!(m[2].x_body_mesh.translation.vector, Vector3::new(0.05, 0.0, 0.0));
        let bad = text.replace("1 1.5 1", "1 x 1");
        let e = parse_attached_meshes(&bad, Path::new("m.osim")).unwrap_err().to_string();
        assert!(e.contains("m.osim") && e.contains("scale_factors") && e.contains("3 finite numbers"), "{e}");
    }
}
