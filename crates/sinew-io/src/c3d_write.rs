//! Writing `.c3d` files: marker trajectories and force plates.
//!
//! The file is laid out as *The C3D File Format User Guide* (Motion Lab
//! Systems, 2008) describes it: a 512-byte header, the parameter section
//! (groups `POINT`, `ANALOG`, `FORCE_PLATFORM`) from block 2, then the data,
//! Intel byte order, floating-point samples (`POINT:SCALE` −1).
//!
//! * Points: `x y z` in `POINT:UNITS` and the residual word (0 for a
//!   measured sample, −1 for a gap, the C3D "invalid point" flag).
//! * Force plates are written as type 1 plates (channels `Fx Fy Fz COPx COPy
//!   Tz` in plate axes, the centre of pressure relative to the surface
//!   centre), which is exactly what a ground-reaction table holds: force,
//!   centre of pressure and free moment. The plate axes come from `CORNERS`
//!   as the reader ([`crate::c3d`]) takes them, `R = [x̂ ŷ ẑ]` with
//!   `x̂ ∥ c1 − c2`, `ẑ ∥ (c1 − c2) × (c1 − c4)`; each sample is
//!   `F = Rᵀ F_lab`, `p = Rᵀ (COP_lab − C)` (its in-plane part: the centre of
//!   pressure lies on the plate surface), `Tz = (Rᵀ T_lab)_z`. Reading the
//!   file back gives the table again (to single precision).

use std::path::Path;

use nalgebra::{Matrix3, Vector3};

/// A force plate to write: its corners (metres, lab frame) and the ground
/// reactions at the analog rate (`[sample]` of force N, centre of pressure
/// m, free moment N·m, all lab frame).
pub struct PlateData {
    pub corners_m: [Vector3<f64>; 4],
    pub force_n: Vec<Vector3<f64>>,
    pub cop_m: Vec<Vector3<f64>>,
    pub torque_nm: Vec<Vector3<f64>>,
}

/// What [`write`] writes.
pub struct C3dData<'a> {
    pub labels: &'a [String],
    /// `[frame][marker]`, metres; NaN = gap.
    pub positions_m: &'a [Vec<Vector3<f64>>],
    pub rate_hz: f64,
    /// 1-based number of the first frame.
    pub first_frame: usize,
    /// Length unit of the point data: its name and points per metre.
    pub units: (&'a str, f64),
    pub plates: &'a [PlateData],
    /// Analog samples per point frame (1 or more).
    pub analog_per_frame: usize,
}

/// Plate-to-lab rotation and surface centre from the corners, as the reader
/// computes them; `None` for degenerate corners.
fn plate_axes(c: &[Vector3<f64>; 4]) -> Option<(Matrix3<f64>, Vector3<f64>)> {
    let ex = c[0] - c[1];
    let ez = ex.cross(&(c[0] - c[3]));
    if ex.norm() == 0.0 || ez.norm() == 0.0 {
        return None;
    }
    let ey = ez.cross(&ex);
    Some((Matrix3::from_columns(&[ex.normalize(), ey.normalize(), ez.normalize()]), (c[0] + c[1] + c[2] + c[3]) / 4.0))
}

enum Value {
    Int(Vec<i16>),
    Float(Vec<f32>),
    /// Strings padded to one length (dims `[len, count]`, or `[len]` for one).
    Chars(Vec<String>, bool),
}

struct Params {
    bytes: Vec<u8>,
}

impl Params {
    fn group(&mut self, id: i8, name: &str) {
        self.bytes.push(name.len() as u8);
        self.bytes.push((-id) as u8);
        self.bytes.extend(name.as_bytes());
        self.bytes.extend(3u16.to_le_bytes()); // offset word, description length byte
        self.bytes.push(0);
    }

    fn param(&mut self, group: i8, name: &str, dims: &[usize], v: Value) -> Result<(), String> {
        let mut body = Vec::new();
        let (kind, dims): (i8, Vec<usize>) = match &v {
            Value::Int(_) => (2, dims.to_vec()),
            Value::Float(_) => (4, dims.to_vec()),
            Value::Chars(s, single) => {
                let len = s.iter().map(|x| x.len()).max().unwrap_or(0).max(1);
                if *single { (-1, vec![len]) } else { (-1, vec![len, s.len()]) }
            }
        };
        body.push(kind as u8);
        body.push(dims.len() as u8);
        for d in &dims {
            body.push(u8::try_from(*d).map_err(|_| format!("{name}: a dimension of {d} does not fit in a C3D parameter (at most 255)"))?);
        }
        match v {
            Value::Int(x) => x.iter().for_each(|i| body.extend(i.to_le_bytes())),
            Value::Float(x) => x.iter().for_each(|f| body.extend(f.to_le_bytes())),
            Value::Chars(s, _) => {
                let len = dims[0];
                for x in s {
                    body.extend(x.as_bytes());
                    body.extend(std::iter::repeat_n(b' ', len - x.len()));
                }
            }
        }
        body.push(0); // no description
        self.bytes.push(name.len() as u8);
        self.bytes.push(group as u8);
        self.bytes.extend(name.as_bytes());
        let offset = u16::try_from(body.len() + 2).map_err(|_| format!("{name}: {} bytes do not fit in a C3D parameter", body.len()))?;
        self.bytes.extend(offset.to_le_bytes());
        self.bytes.extend(body);
        Ok(())
    }
}

fn label(s: &str, what: &str) -> Result<String, String> {
    if !s.is_ascii() {
        return Err(format!("{what} '{s}': C3D labels are ASCII"));
    }
    Ok(s.to_string())
}

/// The bytes of a C3D file holding `d`.
pub fn to_bytes(d: &C3dData<'_>) -> Result<Vec<u8>, String> {
    let n_frames = d.positions_m.len();
    let n_points = d.labels.len();
    let last = d.first_frame + n_frames.max(1) - 1;
    if d.first_frame < 1 || last > u16::MAX as usize || n_points > i16::MAX as usize {
        return Err(format!("frames {}..{last} and {n_points} markers: C3D holds frame numbers up to 65535 and 32767 markers", d.first_frame));
    }
    if !(d.rate_hz > 0.0 && d.rate_hz.is_finite()) {
        return Err(format!("rate_hz {}: expected a positive frame rate", d.rate_hz));
    }
    let spf = d.analog_per_frame.max(1);
    let n_channels = 6 * d.plates.len();
    let mut axes = Vec::with_capacity(d.plates.len());
    for (k, p) in d.plates.iter().enumerate() {
        axes.push(plate_axes(&p.corners_m).ok_or_else(|| format!("plate {}: its corners are coincident or collinear", k + 1))?);
        let n = n_frames * spf;
        if p.force_n.len() != n || p.cop_m.len() != n || p.torque_nm.len() != n {
            return Err(format!("plate {}: {} samples where {n_frames} frames × {spf} were expected", k + 1, p.force_n.len()));
        }
    }
    if n_channels * spf > u16::MAX as usize {
        return Err(format!("{n_channels} analog channels × {spf} samples a frame do not fit in a C3D header"));
    }
    let (unit, per_m) = d.units;

    // Parameters.
    let mut p = Params { bytes: vec![0x01, 0x50, 0, 0x54] };
    p.group(1, "POINT");
    p.group(2, "ANALOG");
    p.group(3, "FORCE_PLATFORM");
    let labels: Vec<String> = d.labels.iter().map(|l| label(l, "marker")).collect::<Result<_, _>>()?;
    p.param(1, "USED", &[], Value::Int(vec![n_points as i16]))?;
    p.param(1, "SCALE", &[], Value::Float(vec![-1.0]))?;
    p.param(1, "RATE", &[], Value::Float(vec![d.rate_hz as f32]))?;
    // DATA_START is patched in once the parameter section's size is known.
    let data_start_at = p.bytes.len() + "DATA_START".len() + 2 + 2 + 2;
    p.param(1, "DATA_START", &[], Value::Int(vec![0]))?;
    p.param(1, "FRAMES", &[], Value::Int(vec![n_frames as u16 as i16]))?;
    p.param(1, "UNITS", &[], Value::Chars(vec![unit.to_string()], true))?;
    if labels.len() > 255 {
        return Err(format!("{} markers: this writer puts at most 255 labels in POINT:LABELS", labels.len()));
    }
    p.param(1, "LABELS", &[], Value::Chars(if labels.is_empty() { vec![String::new()] } else { labels }, false))?;
    let channel_names = ["Fx", "Fy", "Fz", "COPx", "COPy", "Tz"];
    let (alabels, aunits): (Vec<String>, Vec<String>) = (0..d.plates.len())
        .flat_map(|k| channel_names.iter().enumerate().map(move |(j, c)| (format!("{c}{}", k + 1), ["N", "N", "N", unit, unit, "N.m"][j].to_string())))
        .unzip();
    p.param(2, "USED", &[], Value::Int(vec![n_channels as i16]))?;
    if n_channels > 0 {
        if n_channels > 255 {
            return Err(format!("{} plates: this writer puts at most 42 plates in a file", d.plates.len()));
        }
        p.param(2, "RATE", &[], Value::Float(vec![(d.rate_hz * spf as f64) as f32]))?;
        p.param(2, "GEN_SCALE", &[], Value::Float(vec![1.0]))?;
        p.param(2, "SCALE", &[n_channels], Value::Float(vec![1.0; n_channels]))?;
        p.param(2, "OFFSET", &[n_channels], Value::Int(vec![0; n_channels]))?;
        p.param(2, "LABELS", &[], Value::Chars(alabels, false))?;
        p.param(2, "UNITS", &[], Value::Chars(aunits, false))?;
    }
    let np = d.plates.len();
    p.param(3, "USED", &[], Value::Int(vec![np as i16]))?;
    if np > 0 {
        p.param(3, "TYPE", &[np], Value::Int(vec![1; np]))?;
        p.param(3, "ZERO", &[2], Value::Int(vec![1, 0]))?;
        let corners: Vec<f32> =
            d.plates.iter().flat_map(|pl| pl.corners_m.iter().flat_map(|c| (c * per_m).iter().map(|x| *x as f32).collect::<Vec<_>>())).collect();
        p.param(3, "CORNERS", &[3, 4, np], Value::Float(corners))?;
        p.param(3, "ORIGIN", &[3, np], Value::Float(vec![0.0; 3 * np]))?;
        let channels: Vec<i16> = (0..6 * np).map(|c| c as i16 + 1).collect();
        p.param(3, "CHANNEL", &[6, np], Value::Int(channels))?;
    }
    let mut params = p.bytes;
    // Zero bytes after the last parameter end the section (group id 0).
    params.extend([0u8; 2]);
    let blocks = params.len().div_ceil(512);
    params.resize(512 * blocks, 0);
    params[2] = u8::try_from(blocks).map_err(|_| "the parameter section exceeds 255 blocks".to_string())?;
    let data_block = 2 + blocks;
    params[data_start_at..data_start_at + 2].copy_from_slice(&(data_block as u16).to_le_bytes());

    // Header.
    let mut h = vec![0u8; 512];
    h[0] = 2;
    h[1] = 0x50;
    let mut word = |i: usize, v: u16| h[2 * i..2 * i + 2].copy_from_slice(&v.to_le_bytes());
    word(1, n_points as u16);
    word(2, (n_channels * spf) as u16);
    word(3, d.first_frame as u16);
    word(4, last as u16);
    word(8, data_block as u16);
    word(9, spf as u16);
    h[12..16].copy_from_slice(&(-1.0f32).to_le_bytes());
    h[20..24].copy_from_slice(&(d.rate_hz as f32).to_le_bytes());

    // Data.
    let mut out = h;
    out.extend(params);
    out.reserve(n_frames * (4 * n_points + n_channels * spf) * 4);
    let f = |out: &mut Vec<u8>, x: f64| out.extend((x as f32).to_le_bytes());
    for (i, row) in d.positions_m.iter().enumerate() {
        if row.len() != n_points {
            return Err(format!("frame {i}: {} markers where {n_points} were expected", row.len()));
        }
        for q in row {
            if q.iter().all(|x| x.is_finite()) {
                q.iter().for_each(|x| f(&mut out, x * per_m));
                f(&mut out, 0.0);
            } else {
                [0.0, 0.0, 0.0, -1.0].iter().for_each(|x| f(&mut out, *x));
            }
        }
        for s in 0..spf {
            let k = i * spf + s;
            for (pl, (r, c)) in d.plates.iter().zip(&axes) {
                let force = r.transpose() * pl.force_n[k];
                let cop = r.transpose() * (pl.cop_m[k] - c);
                let tz = (r.transpose() * pl.torque_nm[k]).z;
                for x in [force.x, force.y, force.z, cop.x * per_m, cop.y * per_m, tz] {
                    f(&mut out, if x.is_finite() { x } else { 0.0 });
                }
            }
        }
    }
    // The data section fills whole 512-byte blocks, as readers expect.
    out.resize(out.len().div_ceil(512) * 512, 0);
    Ok(out)
}

/// Write `d` to `path` (atomically).
pub fn write(path: &Path, d: &C3dData<'_>) -> Result<(), crate::IoError> {
    let bytes = to_bytes(d).map_err(|msg| crate::IoError::Invalid { path: path.to_path_buf(), msg })?;
    crate::write_atomic(path, &bytes)
}

#[cfg(all(test, feature = "c3d"))]
mod tests {
    use super::*;

    /// Markers with a gap and one tilted, offset plate, written and read back
    /// by the reader: positions and ground reactions to single precision (the
    /// samples are stored as 32-bit floats).
    #[test]
    fn written_file_reads_back_as_written() {
        let labels = vec!["A".to_string(), "B".to_string()];
        let n = 20;
        let positions: Vec<Vec<Vector3<f64>>> = (0..n)
            .map(|k| {
                let t = k as f64 / 100.0;
                let b = if k == 7 { Vector3::repeat(f64::NAN) } else { Vector3::new(-0.3, 1.1 + t, 0.05) };
                vec![Vector3::new(0.1 + t, 0.9, -0.2 * t), b]
            })
            .collect();
        // A 0.6 × 0.4 m plate centred at (0.5, 0.2, 0), turned 90° about z.
        let c = Vector3::new(0.5, 0.2, 0.0);
        let corners = [c + Vector3::new(0.2, 0.3, 0.0), c + Vector3::new(0.2, -0.3, 0.0), c + Vector3::new(-0.2, -0.3, 0.0), c + Vector3::new(-0.2, 0.3, 0.0)];
        let spf = 2;
        let m = n * spf;
        let plate = PlateData {
            corners_m: corners,
            force_n: (0..m).map(|k| Vector3::new(10.0 + k as f64, -5.0, 700.0 + 3.0 * k as f64)).collect(),
            cop_m: (0..m).map(|k| c + Vector3::new(0.01 * k as f64, -0.02, 0.0)).collect(),
            torque_nm: (0..m).map(|k| Vector3::new(0.0, 0.0, 0.5 - 0.01 * k as f64)).collect(),
        };
        let d = C3dData {
            labels: &labels,
            positions_m: &positions,
            rate_hz: 100.0,
            first_frame: 1,
            units: ("m", 1.0),
            plates: std::slice::from_ref(&plate),
            analog_per_frame: spf,
        };
        let path = std::env::temp_dir().join(format!("sinew-c3d-write-{}.c3d", std::process::id()));
        write(&path, &d).unwrap();
        let trial = crate::c3d::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert_eq!(trial.markers.marker_names, labels);
        assert_eq!(trial.markers.positions_m.len(), n);
        for (got, want) in trial.markers.positions_m.iter().zip(&positions) {
            for (g, w) in got.iter().zip(want) {
                if w.x.is_nan() {
                    assert!(g.x.is_nan(), "a gap reads back as a gap");
                } else {
                    assert!((g - w).norm() < 1e-6, "{g} vs {w}");
                }
            }
        }
        assert_eq!(trial.plates.len(), 1);
        let p = &trial.plates[0];
        for k in 0..m {
            let s = p.sample(&trial.analog.data[k], 0.0);
            assert!((s.force_n - plate.force_n[k]).norm() < 1e-6 * plate.force_n[k].norm(), "force at {k}: {}", s.force_n);
            assert!((s.cop_m.unwrap() - plate.cop_m[k]).norm() < 1e-6, "centre of pressure at {k}");
            assert!((s.free_moment_nm - plate.torque_nm[k]).norm() < 1e-5, "free moment at {k}: {}", s.free_moment_nm);
        }
    }
}
