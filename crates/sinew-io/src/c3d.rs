//! C3D motion-capture files (feature `c3d`): marker trajectories and
//! force-plate ground reactions, read with the `c3dio` crate and converted
//! to Sinew's types in SI units.
//!
//! * Markers become a [`MarkerTable`] in metres (`POINT:UNITS` gives the
//!   file's unit: `mm`, `cm`, `m`, `in`); a point whose residual word is
//!   negative (the C3D "invalid point" flag) is a gap (NaN). Frame `i`
//!   (0-based) of a file whose first frame is `f` (1-based, from the header)
//!   has frame number `f + i` and time `(f − 1 + i) / POINT:RATE`.
//! * Analog channels are kept at the **analog rate** (`ANALOG:RATE`, an
//!   integer multiple of the point rate), already offset-corrected and
//!   scaled (`(raw − OFFSET)·SCALE·GEN_SCALE`); sample `k` is at time
//!   `(f − 1)/POINT:RATE + k / ANALOG:RATE`. Nothing is resampled, so the
//!   ground reactions have every analog sample (OpenSim's own GRF `.mot`
//!   files are at the analog rate too).
//! * Each force plate of `FORCE_PLATFORM` (types 1, 2 and 4) gives a
//!   ground-reaction force, centre of pressure and free moment in the lab
//!   frame, in OpenSim's GRF `.mot` layout ([`grf_table`]).
//!
//! # Force-plate equations
//!
//! Plate axes from `CORNERS` `c1..c4` (lab coordinates, numbered as in the
//! C3D spec): `x̂ ∥ c1 − c2`, `ẑ ∥ (c1 − c2) × (c1 − c4)`, `ŷ = ẑ × x̂`;
//! `R = [x̂ ŷ ẑ]` maps plate to lab, and the plate centre is
//! `C = (c1 + c2 + c3 + c4)/4` (on the surface). For the usual layout `ẑ`
//! points down into the plate.
//!
//! `ORIGIN` locates the transducer relative to the surface centre, in plate
//! axes. Files disagree on its sign, so, as ezc3d does, it is taken as
//! `r = C − O` (centre minus transducer) with `r_z ≤ 0` (the surface lies
//! above the transducer, i.e. on −ẑ): a file value with `z > 0` is negated.
//!
//! * Type 2 (channels `Fx Fy Fz Mx My Mz` about the transducer origin `O`)
//!   and type 4 (same channels through the 6×6 `CAL_MATRIX`, `[F;M] =
//!   K·raw`): the moment about the surface centre is `M_C = M_O + F × r`,
//!   the centre of pressure on the surface is
//!   `p = (−M_Cy / F_z, M_Cx / F_z, 0)` (plate axes, from `C`), and the
//!   free moment about the COP is `T = M_C + F × p`, whose x and y parts
//!   vanish, leaving the moment about the plate normal.
//! * Type 1 (channels `Fx Fy Fz COPx COPy Tz`, COP relative to the centre):
//!   `p = (COPx, COPy, 0)`, `T = (0, 0, Tz)`.
//!
//! In the lab: `F_lab = R·F`, `COP_lab = C + R·p`, `T_lab = R·T`. The plate
//! channels of AMTI/Bertec-style plates give the force the plate exerts on
//! the subject (F_z < 0 in plate axes when loaded, i.e. upwards), so `F_lab`
//! is the ground reaction OpenSim expects, with no sign change; ezc3d's
//! `extract_forceplat_data` gives the same force.
//!
//! Moments are converted to N·m with the moment channels' `ANALOG:UNITS`
//! (`Nmm`, `N.mm`, `Nm`, `N.m`, `Ncm`); any other unit string falls back to
//! N·(`POINT:UNITS`), as ezc3d assumes. Forces are taken in N.
//! When `|F_z| < min_vertical_force_n` (the plate is not loaded) the COP is
//! undefined: it is reported at the plate centre with zero free moment
//! (the force itself is kept as measured).
//!
//! Lab frame: C3D labs are usually Z-up while OpenSim models are Y-up; the
//! data are written in the lab frame unchanged.
//!
//! References: C3D.org, *The C3D File Format User Guide* (Motion Lab
//! Systems, 2008), chapter "The FORCE_PLATFORM group"; ezc3d
//! `src/modules/ForcePlatforms.cpp` (behaviour, not code).
//!
//! # Sample
//!
//! A C3D file is binary; its relevant parameters look like this (ezc3d
//! dump of `tests/data/c3d/Qualisys.c3d`):
//!
//! ```text
//! POINT:RATE 200   POINT:UNITS "mm"   POINT:USED 55   POINT:SCALE -0.0762
//! ANALOG:RATE 2000 ANALOG:USED 69     ANALOG:UNITS "N" "N" "N" "Nmm" "Nmm" "Nmm" ...
//! FORCE_PLATFORM:USED 2  TYPE 2 2  CHANNEL [58..63] [64..69]
//! FORCE_PLATFORM:CORNERS [[508 464 0] [508 0 0] [0 0 0] [0 464 0]] ...
//! FORCE_PLATFORM:ORIGIN  [-1.524 0.762 34.036] ...
//! ```

use std::path::Path;

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::IoError;
use crate::storage::StorageTable;
use crate::trc::{LengthUnit, MarkerTable};

/// Analog channels at the analog rate, scaled to the channels' units.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalogTable {
    pub labels: Vec<String>,
    /// `ANALOG:UNITS` per channel ("" when absent).
    pub units: Vec<String>,
    pub rate_hz: f64,
    pub times_s: Vec<f64>,
    /// `[sample][channel]`.
    pub data: Vec<Vec<f64>>,
}

/// One force plate: geometry in metres, lab frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ForcePlate {
    /// 1-based plate number (column prefix in the GRF table).
    pub number: usize,
    /// `FORCE_PLATFORM:TYPE` (1, 2, 3 or 4).
    pub plate_type: u8,
    /// 0-based analog channel indices of the plate's signals.
    pub channels: Vec<usize>,
    /// `CORNERS`, metres, lab frame.
    pub corners_m: [Vector3<f64>; 4],
    /// Plate-to-lab rotation `R = [x̂ ŷ ẑ]`.
    pub rotation: Matrix3<f64>,
    /// Surface centre `C` (mean of the corners), metres, lab frame.
    pub centre_m: Vector3<f64>,
    /// `r = C − O` in plate axes, metres, sign-normalised to `r_z ≤ 0`.
    pub centre_from_transducer_m: Vector3<f64>,
    /// `CAL_MATRIX` for type 4 plates.
    pub cal_matrix: Option<Matrix6<f64>>,
    /// Factor from the moment channels' unit to N·m.
    pub moment_to_nm: f64,
    /// Factor from the point unit to metres (type 1 COP channels).
    pub length_to_m: f64,
}

/// Force, centre of pressure and free moment of one plate at one sample,
/// lab frame, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateSample {
    pub force_n: Vector3<f64>,
    /// `None` when the plate is unloaded (`|F_z| < min_vertical_force_n`).
    pub cop_m: Option<Vector3<f64>>,
    /// Free moment about the COP (zero when the COP is undefined).
    pub free_moment_nm: Vector3<f64>,
}

/// Everything read from a C3D file.
#[derive(Debug, Clone, PartialEq)]
pub struct C3dTrial {
    pub markers: MarkerTable,
    pub analog: AnalogTable,
    pub plates: Vec<ForcePlate>,
    pub point_rate_hz: f64,
    /// 1-based number of the first frame (C3D header).
    pub first_frame: usize,
}

fn invalid(path: &Path, msg: impl Into<String>) -> IoError {
    IoError::Invalid { path: path.to_path_buf(), msg: msg.into() }
}

/// Read a C3D file: markers (metres), analog channels and force-plate
/// geometry.
///
/// The header is checked before the file is handed to `c3dio` (which
/// indexes slices directly and sizes its tables from the header): pointers
/// that lie outside the file, a last frame before the first, and a data
/// section shorter than the header's frames (a file truncated mid-data,
/// named by the frame it ends in) are errors. Any panic left in the parser
/// is caught, silently, and reported as an error naming the file.
pub fn read(path: &Path) -> Result<C3dTrial, IoError> {
    let bytes = crate::files::read_input(path)?;
    check_header(&bytes, path)?;
    let c3d = match quietly(|| c3dio::C3d::from_bytes(&bytes)) {
        Some(Ok(c)) => c,
        Some(Err(e)) => return Err(invalid(path, format!("not a readable C3D file: {e}"))),
        None => return Err(invalid(path, "not a readable C3D file (the C3D parser failed on its contents; truncated or corrupt?)")),
    };
    convert(&c3d, path)
}

static PANICS_CAUGHT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

thread_local! {
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// How many panics of the C3D parser [`read`] has caught in this process
/// (each one was reported as an error).
pub fn panics_caught() -> usize {
    PANICS_CAUGHT.load(std::sync::atomic::Ordering::Relaxed)
}

/// Run `f`, catching a panic without printing it (the default hook would
/// print a message and backtrace for an error that is reported anyway).
/// Other threads' panics are printed as before.
fn quietly<T>(f: impl FnOnce() -> T) -> Option<T> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(|q| q.get()) {
                previous(info);
            }
        }));
    });
    QUIET.with(|q| q.set(true));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    QUIET.with(|q| q.set(false));
    match r {
        Ok(v) => Some(v),
        Err(_) => {
            PANICS_CAUGHT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            None
        }
    }
}

/// The header words that size the file, checked against its length.
fn check_header(bytes: &[u8], path: &Path) -> Result<(), IoError> {
    let bad = |m: String| invalid(path, format!("corrupt C3D header: {m}"));
    if bytes.len() < 512 {
        return Err(bad(format!("the file has {} bytes, less than the 512-byte header", bytes.len())));
    }
    let p = bytes[0] as usize;
    if p < 2 {
        return Err(bad(format!("the parameter section pointer (byte 1) is {p}; expected block 2 or later")));
    }
    if bytes.len() < 512 * p {
        return Err(bad(format!("the parameter section (block {p}) starts beyond the end of the {}-byte file", bytes.len())));
    }
    let proc = bytes[512 * (p - 1) + 3];
    let big_endian = match proc {
        0x54 | 0x55 => false,
        0x56 => true,
        other => return Err(bad(format!("processor type {other} in the parameter section; expected 84 (Intel), 85 (DEC) or 86 (MIPS)"))),
    };
    let word = |i: usize| -> usize {
        let b = [bytes[2 * i], bytes[2 * i + 1]];
        (if big_endian { u16::from_be_bytes(b) } else { u16::from_le_bytes(b) }) as usize
    };
    let (n_points, analog_per_frame, first, last, data_block) = (word(1), word(2), word(3), word(4), word(8));
    if data_block <= p {
        return Err(bad(format!("the data section starts at block {data_block}, not after the parameter section (block {p})")));
    }
    if bytes.len() < 512 * data_block {
        return Err(bad(format!("the data section (block {data_block}) starts beyond the end of the {}-byte file", bytes.len())));
    }
    if last < first {
        return Err(bad(format!("last frame {last} is before first frame {first}")));
    }
    // POINT:SCALE sign: negative (or zero) = float data.
    let si = match proc {
        0x54 => 15,
        0x55 => 13,
        _ => 12,
    };
    let zero = (12..16).all(|k| bytes[k] & if k == si { 0x7f } else { 0xff } == 0);
    let float = zero || bytes[si] & 0x80 != 0;
    let w = if float { 4 } else { 2 };
    let bytes_per_frame = (n_points * 4 + analog_per_frame) * w;
    let frames = last - first + 1;
    let data_len = bytes.len() - 512 * (data_block - 1);
    if bytes_per_frame > 0 && data_len < frames * bytes_per_frame {
        let complete = data_len / bytes_per_frame;
        return Err(invalid(
            path,
            format!(
                "the file is truncated: its data end inside frame {} ({} of {frames}); the header declares {n_points} points and {analog_per_frame} analog samples per frame ({bytes_per_frame} bytes a frame, {} bytes of data) but the file holds {data_len}",
                first + complete,
                complete + 1,
                frames * bytes_per_frame
            ),
        ));
    }
    Ok(())
}

fn length_unit(units: &str, path: &Path) -> Result<LengthUnit, IoError> {
    let u = units.trim().to_ascii_lowercase();
    match u.as_str() {
        "in" | "inch" | "inches" => Err(invalid(path, "POINT:UNITS 'in' (inches) is not supported; expected mm, cm or m")),
        _ => LengthUnit::parse(&u).ok_or_else(|| invalid(path, format!("POINT:UNITS '{}' is not a length unit; expected mm, cm or m", units.trim()))),
    }
}

/// Factor from a moment unit string to N·m; `None` if not recognised.
fn moment_unit_to_nm(unit: &str) -> Option<f64> {
    let u: String = unit.to_ascii_lowercase().chars().filter(|c| !matches!(c, ' ' | '.' | '*' | '·' | '-')).collect();
    match u.as_str() {
        "nm" => Some(1.0),
        "nmm" => Some(1e-3),
        "ncm" => Some(1e-2),
        _ => None,
    }
}

fn convert(c3d: &c3dio::C3d, path: &Path) -> Result<C3dTrial, IoError> {
    let pts = &c3d.points;
    let point_rate_hz = pts.frame_rate as f64;
    if !(point_rate_hz > 0.0) {
        return Err(invalid(path, format!("POINT:RATE is {point_rate_hz}; expected a positive frame rate")));
    }
    let first_frame = (pts.first_frame as usize).max(1);
    let t0 = (first_frame - 1) as f64 / point_rate_hz;
    let (n_frames, n_points) = (pts.points.rows(), pts.points.cols());
    let units_str: String = pts.units.iter().collect();
    let unit = if n_points > 0 || !units_str.trim().is_empty() { length_unit(&units_str, path)? } else { LengthUnit::Metres };
    let to_m = 1.0 / unit.per_metre();

    let mut names = Vec::with_capacity(n_points);
    for j in 0..n_points {
        let l = pts.labels.get(j).map(|s| s.trim().to_string()).unwrap_or_default();
        names.push(if l.is_empty() { format!("M{:03}", j + 1) } else { l });
    }
    let mut warnings = Vec::new();
    if pts.labels.len() < n_points {
        warnings.push(format!("POINT:LABELS has {} names for {n_points} points; the rest are named M<number>", pts.labels.len()));
    }
    // c3dio multiplies the residual word by POINT:SCALE; undo that to test
    // the sign of the residual as stored.
    let scale = pts.scale_factor as f64;
    let mut positions = Vec::with_capacity(n_frames);
    let mut gaps = 0usize;
    for i in 0..n_frames {
        let mut row = Vec::with_capacity(n_points);
        for j in 0..n_points {
            let p = pts.points.get(i, j).ok_or_else(|| invalid(path, format!("point data: frame {i} marker {j} missing")))?;
            let raw_res = if scale != 0.0 { p.residual as f64 / scale } else { p.residual as f64 };
            if raw_res < 0.0 {
                gaps += 1;
                row.push(Vector3::repeat(f64::NAN));
            } else {
                row.push(Vector3::new(p.point[0] as f64, p.point[1] as f64, p.point[2] as f64) * to_m);
            }
        }
        positions.push(row);
    }
    let times: Vec<f64> = (0..n_frames).map(|i| t0 + i as f64 / point_rate_hz).collect();
    let mut markers = MarkerTable::new(names, times, positions, point_rate_hz);
    markers.frame_numbers = (0..n_frames).map(|i| (first_frame + i) as i64).collect();
    markers.header.orig_data_start_frame = first_frame as i64;
    markers.header.units = unit; // unit of the source file; positions are metres
    markers.header.path_file_type =
        format!("PathFileType\t4\t(X/Y/Z)\t{}", path.file_stem().map(|n| format!("{}.trc", n.to_string_lossy())).unwrap_or_default());
    if gaps > 0 {
        warnings.push(format!("{gaps} point sample(s) flagged invalid (negative residual) are gaps"));
    }
    markers.warnings = warnings;

    // Analog channels.
    let an = &c3d.analog;
    let (n_samples, n_channels) = (an.analog.rows(), an.analog.cols());
    let analog_rate_hz = if n_channels > 0 { an.rate as f64 } else { 0.0 };
    if n_channels > 0 && !(analog_rate_hz > 0.0) {
        return Err(invalid(path, format!("ANALOG:RATE is {analog_rate_hz}; expected a positive rate")));
    }
    let mut data = Vec::with_capacity(n_samples);
    for k in 0..n_samples {
        let mut row = Vec::with_capacity(n_channels);
        for ch in 0..n_channels {
            row.push(*an.analog.get(k, ch).ok_or_else(|| invalid(path, format!("analog data: sample {k} channel {ch} missing")))?);
        }
        data.push(row);
    }
    let analog = AnalogTable {
        labels: (0..n_channels).map(|c| an.labels.get(c).map(|s| s.trim().to_string()).unwrap_or_else(|| format!("A{:03}", c + 1))).collect(),
        units: (0..n_channels).map(|c| an.units.get(c).map(|s| s.trim().to_string()).unwrap_or_default()).collect(),
        rate_hz: analog_rate_hz,
        times_s: (0..n_samples).map(|k| t0 + k as f64 / analog_rate_hz.max(f64::MIN_POSITIVE)).collect(),
        data,
    };

    // Force plates.
    let mut plates = Vec::new();
    for (idx, fp) in c3d.forces.iter().enumerate() {
        let number = idx + 1;
        let what = |m: String| invalid(path, format!("FORCE_PLATFORM plate {number}: {m}"));
        let (plate_type, n_ch) = match fp.plate_type {
            c3dio::ForcePlatformType::Type1 => (1u8, 6usize),
            c3dio::ForcePlatformType::Type2 => (2, 6),
            c3dio::ForcePlatformType::Type3 => (3, 8),
            c3dio::ForcePlatformType::Type4 => (4, 6),
        };
        let mut channels = Vec::with_capacity(n_ch);
        for (j, &c) in fp.channels.iter().take(n_ch).enumerate() {
            if c == 0 || c as usize > n_channels {
                return Err(what(format!("CHANNEL {} is {c}; expected an analog channel number 1..={n_channels}", j + 1)));
            }
            channels.push(c as usize - 1);
        }
        let corners_m = [0, 1, 2, 3].map(|k| Vector3::new(fp.corners[k][0] as f64, fp.corners[k][1] as f64, fp.corners[k][2] as f64) * to_m);
        let ex = corners_m[0] - corners_m[1];
        let ey0 = corners_m[0] - corners_m[3];
        let ez = ex.cross(&ey0);
        let ey = ez.cross(&ex);
        if ex.norm() == 0.0 || ez.norm() == 0.0 {
            return Err(what("CORNERS are degenerate (coincident or collinear); expected the four corners of a rectangle".into()));
        }
        let rotation = Matrix3::from_columns(&[ex.normalize(), ey.normalize(), ez.normalize()]);
        let centre_m = corners_m.iter().sum::<Vector3<f64>>() / 4.0;
        let o = Vector3::new(fp.origin[0] as f64, fp.origin[1] as f64, fp.origin[2] as f64) * to_m;
        let mut r = if plate_type == 1 { Vector3::new(0.0, 0.0, o.z) } else { o };
        if r.z > 0.0 {
            r = -r;
        }
        let cal_matrix = match (plate_type, fp.cal_matrix) {
            (4, Some(k)) => Some(Matrix6::from_fn(|i, j| k[i][j] as f64)),
            (4, None) => return Err(what("type 4 plate without CAL_MATRIX".into())),
            _ => None,
        };
        if plate_type == 3 {
            return Err(what("type 3 (Kistler 8-channel) plates are not supported yet; expected type 1, 2 or 4".into()));
        }
        let moment_to_nm = if plate_type == 1 {
            moment_unit_to_nm(&analog.units[channels[5]]).unwrap_or(to_m)
        } else {
            moment_unit_to_nm(&analog.units[channels[3]]).unwrap_or(to_m)
        };
        plates.push(ForcePlate {
            number,
            plate_type,
            channels,
            corners_m,
            rotation,
            centre_m,
            centre_from_transducer_m: r,
            cal_matrix,
            moment_to_nm,
            length_to_m: to_m,
        });
    }
    Ok(C3dTrial { markers, analog, plates, point_rate_hz, first_frame })
}

impl ForcePlate {
    /// Force, COP and free moment from one analog sample (`row`: all
    /// channels, in the file's units). See the module docs for the equations.
    pub fn sample(&self, row: &[f64], min_vertical_force_n: f64) -> PlateSample {
        let ch = |j: usize| row[self.channels[j]];
        let unloaded = |fz: f64| !(fz.abs() >= min_vertical_force_n);
        match self.plate_type {
            1 => {
                let f = Vector3::new(ch(0), ch(1), ch(2));
                let p = Vector3::new(ch(3) * self.length_to_m, ch(4) * self.length_to_m, 0.0);
                let t = Vector3::new(0.0, 0.0, ch(5) * self.moment_to_nm);
                self.to_lab(f, (!unloaded(f.z)).then_some((p, t)))
            }
            _ => {
                let mut raw = Vector6::from_fn(|j, _| ch(j));
                if let Some(k) = &self.cal_matrix {
                    raw = k * raw;
                }
                let f = Vector3::new(raw[0], raw[1], raw[2]);
                let m_o = Vector3::new(raw[3], raw[4], raw[5]) * self.moment_to_nm;
                let m_c = m_o + f.cross(&self.centre_from_transducer_m);
                let cop = if unloaded(f.z) {
                    None
                } else {
                    let p = Vector3::new(-m_c.y / f.z, m_c.x / f.z, 0.0);
                    Some((p, m_c + f.cross(&p)))
                };
                self.to_lab(f, cop)
            }
        }
    }

    fn to_lab(&self, f: Vector3<f64>, cop: Option<(Vector3<f64>, Vector3<f64>)>) -> PlateSample {
        let force_n = self.rotation * f;
        match cop {
            Some((p, t)) => PlateSample { force_n, cop_m: Some(self.centre_m + self.rotation * p), free_moment_nm: self.rotation * t },
            None => PlateSample { force_n, cop_m: None, free_moment_nm: Vector3::zeros() },
        }
    }
}

/// Column labels of plate `n` in OpenSim's GRF layout.
pub fn grf_labels(n: usize) -> [String; 9] {
    [
        "ground_force_vx",
        "ground_force_vy",
        "ground_force_vz",
        "ground_force_px",
        "ground_force_py",
        "ground_force_pz",
        "ground_torque_x",
        "ground_torque_y",
        "ground_torque_z",
    ]
    .map(|s| format!("{n}_{s}"))
}

/// Ground reactions of all plates at the analog rate, OpenSim GRF `.mot`
/// layout (per plate `<n>_ground_force_v{x,y,z}` N, `<n>_ground_force_p{x,y,z}`
/// m, `<n>_ground_torque_{x,y,z}` N·m; lab frame). An unloaded plate's COP is
/// its centre and its torque zero.
pub fn grf_table(trial: &C3dTrial, name: &str, min_vertical_force_n: f64) -> StorageTable {
    let labels: Vec<String> = trial.plates.iter().flat_map(|p| grf_labels(p.number)).collect();
    let data = trial
        .analog
        .data
        .iter()
        .map(|row| {
            let mut out = Vec::with_capacity(labels.len());
            for p in &trial.plates {
                let s = p.sample(row, min_vertical_force_n);
                let cop = s.cop_m.unwrap_or(p.centre_m);
                out.extend(s.force_n.iter().chain(cop.iter()).chain(s.free_moment_nm.iter()).copied());
            }
            out
        })
        .collect();
    StorageTable::new(name, false, labels, trial.analog.times_s.clone(), data)
}

/// An OpenSim ExternalLoads file applying each plate's columns of
/// `datafile` (as written by [`grf_table`]) to a body. The bodies are
/// placeholders (plate 1 → `calcn_r`, plate 2 → `calcn_l`, others
/// `calcn_r`): edit them to the foot that stands on each plate.
pub fn external_loads_template(datafile: &str, plates: &[ForcePlate]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">\n\t<ExternalLoads name=\"externalloads\">\n\t\t<objects>\n",
    );
    for p in plates {
        let n = p.number;
        let body = if n == 2 { "calcn_l" } else { "calcn_r" };
        s.push_str(&format!(
            "\t\t\t<!-- Placeholder: set applied_to_body to the body that contacts force plate {n} in this trial. -->\n\
             \t\t\t<ExternalForce name=\"plate{n}\">\n\
             \t\t\t\t<applied_to_body>{body}</applied_to_body>\n\
             \t\t\t\t<force_expressed_in_body>ground</force_expressed_in_body>\n\
             \t\t\t\t<point_expressed_in_body>ground</point_expressed_in_body>\n\
             \t\t\t\t<force_identifier>{n}_ground_force_v</force_identifier>\n\
             \t\t\t\t<point_identifier>{n}_ground_force_p</point_identifier>\n\
             \t\t\t\t<torque_identifier>{n}_ground_torque_</torque_identifier>\n\
             \t\t\t\t<data_source_name>Unassigned</data_source_name>\n\
             \t\t\t</ExternalForce>\n"
        ));
    }
    s.push_str(&format!("\t\t</objects>\n\t\t<groups />\n\t\t<datafile>{datafile}</datafile>\n\t</ExternalLoads>\n</OpenSimDocument>\n"));
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn plate() -> ForcePlate {
        // Plate on the lab floor, corners as in the Qualisys sample (m).
        let c = [Vector3::new(0.508, 0.464, 0.0), Vector3::new(0.508, 0.0, 0.0), Vector3::zeros(), Vector3::new(0.0, 0.464, 0.0)];
        let ex = (c[0] - c[1]).normalize();
        let ez = ex.cross(&(c[0] - c[3])).normalize();
        let ey = ez.cross(&ex);
        ForcePlate {
            number: 1,
            plate_type: 2,
            channels: (0..6).collect(),
            corners_m: c,
            rotation: Matrix3::from_columns(&[ex, ey, ez]),
            centre_m: Vector3::new(0.254, 0.232, 0.0),
            centre_from_transducer_m: Vector3::new(0.001, -0.002, -0.04),
            cal_matrix: None,
            moment_to_nm: 1e-3,
            length_to_m: 1e-3,
        }
    }

    /// A point force F applied at a known surface point P plus a free
    /// moment τ about the plate normal must come back as (F, P, τ): the
    /// transducer moment is built by hand, M_O = (P − O) × F + τ ẑ.
    #[test]
    fn type2_recovers_point_force_and_free_moment() {
        let p = plate();
        let f = Vector3::new(30.0, -12.0, -700.0); // plate axes, z down: pushing up on the subject
        let p_plate = Vector3::new(0.05, -0.08, 0.0); // COP relative to the centre
        let tau = 2.5; // N·m about ẑ
        let p_from_o = p_plate + p.centre_from_transducer_m;
        let m_o = p_from_o.cross(&f) + Vector3::new(0.0, 0.0, tau);
        let row = [f.x, f.y, f.z, m_o.x * 1e3, m_o.y * 1e3, m_o.z * 1e3]; // N·mm channels
        let s = p.sample(&row, 10.0);
        assert_relative_eq!(s.force_n, p.rotation * f, epsilon = 1e-12);
        assert_relative_eq!(s.cop_m.unwrap(), p.centre_m + p.rotation * p_plate, epsilon = 1e-12);
        assert_relative_eq!(s.free_moment_nm, p.rotation * Vector3::new(0.0, 0.0, tau), epsilon = 1e-12);
        // Upward reaction in the Z-up lab (plate ẑ points down).
        assert!(s.force_n.z > 0.0);
        // Unloaded: no COP, zero torque.
        let s0 = p.sample(&[0.1, 0.0, -3.0, 1.0, 2.0, 3.0], 10.0);
        assert!(s0.cop_m.is_none());
        assert_eq!(s0.free_moment_nm, Vector3::zeros());
    }

    #[test]
    fn template_names_the_plate_columns() {
        let mut p2 = plate();
        p2.number = 2;
        let xml = external_loads_template("walk_grf.mot", &[plate(), p2]);
        let spec = crate::external_loads::parse(&xml, Path::new("walk_grf.xml")).unwrap();
        assert_eq!(spec.forces.len(), 2);
        assert_eq!(spec.forces[1].applied_to_body, "calcn_l");
        assert_eq!(spec.forces[1].force_identifier.as_deref(), Some("2_ground_force_v"));
        assert_eq!(spec.forces[0].torque_identifier.as_deref(), Some("1_ground_torque_"));
        assert_eq!(spec.datafile, "walk_grf.mot");
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        let dir = std::env::temp_dir().join(format!("sinew_c3d_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("bad.c3d");
        std::fs::write(&f, b"this is not a c3d file at all").unwrap();
        let e = read(&f).unwrap_err().to_string();
        assert!(e.contains("bad.c3d") && e.contains("C3D"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
