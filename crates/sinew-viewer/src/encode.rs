//! The scene as compact JSON for the page: per-frame arrays as base64 of
//! little-endian typed arrays. Positions are quantised to 16 bits inside
//! the scene's bounding box (resolution = box size / 65 534: 0.15 mm for a
//! 10 m walkway), orientations as unit quaternions ×32 767, activations to
//! 8 bits; meshes and curves stay `f32`. A 10 s trial at 100 Hz with 20
//! bodies, 80 markers and 40 muscles is about 4 MB.

use base64::Engine;
use nalgebra::Vector3;
use serde_json::{Value, json};

use crate::scene::{Scene, Shape};

/// The missing-value code of quantised arrays.
pub const MISSING_I16: i16 = i16::MIN;
/// The missing-value code of 8-bit activations.
pub const MISSING_U8: u8 = 255;

fn b64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn f32s(v: impl IntoIterator<Item = f32>) -> String {
    b64(&v.into_iter().flat_map(f32::to_le_bytes).collect::<Vec<u8>>())
}

/// Quantiser of positions into `[-32767, 32767]` over a box.
struct Quant {
    lo: Vector3<f64>,
    step: Vector3<f64>,
}

impl Quant {
    fn new(points: impl Iterator<Item = Vector3<f64>>) -> Self {
        let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
        for p in points.filter(|p| p.iter().all(|v| v.is_finite())) {
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
        if !lo.x.is_finite() {
            (lo, hi) = (Vector3::zeros(), Vector3::repeat(1.0));
        }
        let step = (hi - lo).map(|e| (e / 65_534.0).max(1e-7));
        Self { lo, step }
    }

    fn push(&self, p: &Vector3<f64>, out: &mut Vec<u8>) {
        for k in 0..3 {
            let v = if p[k].is_finite() { (((p[k] - self.lo[k]) / self.step[k]).round() - 32_767.0).clamp(-32_767.0, 32_767.0) as i16 } else { MISSING_I16 };
            out.extend_from_slice(&v.to_le_bytes());
        }
    }

    fn json(&self) -> Value {
        // value = lo + step · (q + 32767)
        json!({ "lo": [self.lo.x, self.lo.y, self.lo.z], "step": [self.step.x, self.step.y, self.step.z] })
    }
}

fn v3(v: &Vector3<f64>) -> Value {
    json!([v.x as f32, v.y as f32, v.z as f32])
}

/// A scene encoded once: [`scene_json`] as compact text, with the id and
/// title a page lists it by. Holding the text instead of the [`Scene`] keeps
/// a study's report small in memory (a scene's frames are several times its
/// quantised JSON) and lets each job's scene be encoded on its own thread.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EncodedScene {
    pub id: String,
    pub title: String,
    /// `scene_json(scene).to_string()`.
    pub json: String,
}

impl EncodedScene {
    pub fn new(s: &Scene) -> EncodedScene {
        EncodedScene { id: s.id.clone(), title: s.title.clone(), json: scene_json(s).to_string() }
    }
}

/// The JSON the page's script reads for one scene.
pub fn scene_json(s: &Scene) -> Value {
    let n = s.times_s.len();
    let everything = s
        .bodies
        .iter()
        .flat_map(|b| b.poses.iter().map(|x| x.translation.vector))
        .chain(s.marker_sets.iter().flat_map(|m| m.positions.iter().flatten().copied()))
        .chain(s.muscles.iter().flat_map(|m| m.paths.iter().flatten().copied()))
        .chain(s.forces.iter().flat_map(|f| f.point_m.iter().copied()));
    let q = Quant::new(everything);
    let bodies: Vec<Value> = s
        .bodies
        .iter()
        .map(|b| {
            let mut pos = Vec::with_capacity(6 * b.poses.len());
            let mut rot = Vec::with_capacity(8 * b.poses.len());
            for x in &b.poses {
                q.push(&x.translation.vector, &mut pos);
                let c = x.rotation.coords; // (i, j, k, w)
                for k in 0..4 {
                    rot.extend_from_slice(&(((c[k] * 32_767.0).round().clamp(-32_767.0, 32_767.0)) as i16).to_le_bytes());
                }
            }
            let shapes: Vec<Value> = b
                .shapes
                .iter()
                .map(|sh| match sh {
                    Shape::Sphere { centre, radius, color } => json!({ "k": "sphere", "c": v3(centre), "r": radius, "col": color }),
                    Shape::Cylinder { a, b, radius, color } => json!({ "k": "cyl", "a": v3(a), "b": v3(b), "r": radius, "col": color }),
                    Shape::Mesh { positions, triangles, color } => {
                        let wide = positions.len() > 65_535;
                        let idx: Vec<u8> = if wide {
                            triangles.iter().flatten().flat_map(|i| i.to_le_bytes()).collect()
                        } else {
                            triangles.iter().flatten().flat_map(|&i| (i as u16).to_le_bytes()).collect()
                        };
                        json!({ "k": "mesh", "p": f32s(positions.iter().flatten().copied()), "i": b64(&idx), "wide": wide, "col": color })
                    }
                })
                .collect();
            json!({ "name": b.name, "pos": b64(&pos), "rot": b64(&rot), "shapes": shapes })
        })
        .collect();
    let marker_sets: Vec<Value> = s
        .marker_sets
        .iter()
        .map(|m| {
            let mut bytes = Vec::with_capacity(6 * n * m.names.len());
            for frame in &m.positions {
                for p in frame {
                    q.push(p, &mut bytes);
                }
            }
            json!({ "label": m.label, "names": m.names, "p": b64(&bytes), "col": m.color, "r": m.radius_m })
        })
        .collect();
    let muscles: Vec<Value> = s
        .muscles
        .iter()
        .map(|m| {
            let counts: Vec<u8> = m.paths.iter().map(|p| p.len().min(255) as u8).collect();
            let mut pts = Vec::new();
            for p in &m.paths {
                for x in p.iter().take(255) {
                    q.push(x, &mut pts);
                }
            }
            let act: Vec<u8> = m.activation.iter().map(|a| if a.is_finite() { (a.clamp(0.0, 1.0) * 254.0).round() as u8 } else { MISSING_U8 }).collect();
            json!({ "name": m.name, "n": b64(&counts), "p": b64(&pts), "a": b64(&act) })
        })
        .collect();
    let forces: Vec<Value> = s
        .forces
        .iter()
        .map(|f| {
            let mut pts = Vec::new();
            for p in &f.point_m {
                q.push(p, &mut pts);
            }
            json!({ "name": f.name, "f": f32s(f.force_n.iter().flat_map(|v| [v.x as f32, v.y as f32, v.z as f32])), "p": b64(&pts) })
        })
        .collect();
    let curves: Vec<Value> = s
        .curves
        .iter()
        .map(|c| json!({ "title": c.title, "unit": c.unit, "series": c.series.iter().map(|(l, v)| json!({ "label": l, "v": f32s(v.iter().map(|x| *x as f32)) })).collect::<Vec<_>>() }))
        .collect();
    json!({
        "id": s.id,
        "title": s.title,
        "n": n,
        "t": f32s(s.times_s.iter().map(|t| *t as f32)),
        "t0": s.times_s.first().copied().unwrap_or(0.0),
        "quant": q.json(),
        "bodies": bodies,
        "markers": marker_sets,
        "errorLines": s.marker_error_lines,
        "muscles": muscles,
        "forces": forces,
        "forceScale": s.force_scale_m_per_n,
        "curves": curves,
        "notes": s.notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode_i16(s: &str) -> Vec<i16> {
        base64::engine::general_purpose::STANDARD.decode(s).unwrap().chunks(2).map(|c| i16::from_le_bytes([c[0], c[1]])).collect()
    }

    #[test]
    fn positions_round_trip_within_half_a_step_and_gaps_survive() {
        let pts = [Vector3::new(-1.0, 0.0, 0.5), Vector3::new(4.0, 1.8, -0.5), Vector3::new(0.123_456, 0.987_654, 0.000_1)];
        let q = Quant::new(pts.iter().copied());
        let mut bytes = Vec::new();
        for p in &pts {
            q.push(p, &mut bytes);
        }
        q.push(&Vector3::new(f64::NAN, 0.0, 0.0), &mut bytes);
        let codes = decode_i16(&b64(&bytes));
        for (k, p) in pts.iter().enumerate() {
            for a in 0..3 {
                let back = q.lo[a] + q.step[a] * (codes[3 * k + a] as f64 + 32_767.0);
                assert!((back - p[a]).abs() <= 0.5 * q.step[a] + 1e-12, "{back} vs {}", p[a]);
            }
        }
        assert!(q.step.x < 1e-4, "5 m box: step {} m", q.step.x);
        assert_eq!(codes[9], MISSING_I16);
    }
}
