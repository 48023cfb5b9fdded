//! Range-of-motion (ROM) specs and a checker over joint motions.
//!
//! A spec lists, per joint, the initial and final angle of a planned
//! movement and the safe range. It is read from CSV with a header; `#`
//! starts a comment line:
//!
//! ```text
//! joint,initial_deg,final_deg,min_deg,max_deg,label
//! theta1,-50,130,,,Shoulder flexion
//! theta3,0,140,-5,145,Elbow flexion
//! ```
//!
//! `joint`, `initial_deg` and `final_deg` are required; `min_deg`/`max_deg`
//! (both or neither, per row) give the safe range; where they are absent the
//! range is `[min(initial, final) − 10°, max(initial, final) + 10°]`, after
//! the upper-limb arm paper's Table 2 with its ±10° deviation. `label` (optional) is a
//! human-readable name used in plot titles. Angles are stored in radians.

use std::path::Path;

use crate::error::DhError;

/// The paper's deviation around Table 2's angles, degrees.
pub const DEFAULT_DEVIATION_DEG: f64 = 10.0;

/// One joint of a spec (angles in rad).
#[derive(Debug, Clone, PartialEq)]
pub struct RomJoint {
    pub name: String,
    pub initial_rad: f64,
    pub final_rad: f64,
    pub min_rad: f64,
    pub max_rad: f64,
    pub label: Option<String>,
}

impl RomJoint {
    /// Label if given, else the joint name.
    pub fn title(&self) -> &str {
        self.label.as_deref().unwrap_or(&self.name)
    }
}

/// A range-of-motion spec: joints in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct RomSpec {
    pub joints: Vec<RomJoint>,
}

/// A frame at which a joint is outside its safe range.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// 0-based frame (row) index in the motion.
    pub frame: usize,
    pub time_s: f64,
    pub joint: String,
    /// The joint value, rad (NaN if the motion holds no number).
    pub value_rad: f64,
    pub min_rad: f64,
    pub max_rad: f64,
}

impl Violation {
    /// How far outside the range, rad (positive; NaN for NaN values).
    pub fn excess_rad(&self) -> f64 {
        if self.value_rad > self.max_rad { self.value_rad - self.max_rad } else { self.min_rad - self.value_rad }
    }
}

const COLUMNS: [&str; 6] = ["joint", "initial_deg", "final_deg", "min_deg", "max_deg", "label"];

impl RomSpec {
    /// Read a spec CSV file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, DhError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| DhError::Read { path: path.to_path_buf(), source })?;
        Self::parse_csv(&text, path)
    }

    /// Parse spec CSV text; `path` names the source in errors.
    pub fn parse_csv(text: &str, path: impl AsRef<Path>) -> Result<Self, DhError> {
        let path = path.as_ref();
        let perr = |line: u64, msg: String| DhError::Parse { path: path.to_path_buf(), line: line as usize, msg };
        let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(text.as_bytes());
        let headers = rdr.headers().map_err(|e| perr(e.position().map_or(0, |p| p.line()), e.to_string()))?.clone();
        let header_line = rdr.position().line().saturating_sub(1).max(1);
        let mut col = [None::<usize>; 6];
        for (i, h) in headers.iter().enumerate() {
            match COLUMNS.iter().position(|c| c.eq_ignore_ascii_case(h)) {
                Some(k) if col[k].is_none() => col[k] = Some(i),
                Some(_) => return Err(perr(header_line, format!("column '{h}' appears twice"))),
                None => {
                    return Err(perr(header_line, format!("unknown column '{h}'; expected joint,initial_deg,final_deg[,min_deg,max_deg][,label]")));
                }
            }
        }
        for k in 0..3 {
            if col[k].is_none() {
                return Err(perr(header_line, format!("missing column '{}'", COLUMNS[k])));
            }
        }
        let mut joints: Vec<RomJoint> = Vec::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| perr(e.position().map_or(0, |p| p.line()), e.to_string()))?;
            let line = rec.position().map_or(0, |p| p.line());
            let cell = |k: usize| col[k].and_then(|i| rec.get(i)).unwrap_or("");
            let num = |k: usize| -> Result<Option<f64>, DhError> {
                let s = cell(k);
                if s.is_empty() {
                    return Ok(None);
                }
                match s.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(Some(v)),
                    _ => Err(perr(line, format!("{}: '{s}' is not a finite number (degrees)", COLUMNS[k]))),
                }
            };
            let name = cell(0).to_string();
            if name.is_empty() {
                return Err(perr(line, "joint name is empty".into()));
            }
            if joints.iter().any(|j| j.name == name) {
                return Err(perr(line, format!("joint '{name}' listed twice")));
            }
            let need = |k: usize| num(k)?.ok_or_else(|| perr(line, format!("joint '{name}': {} is empty", COLUMNS[k])));
            let (ini, fin) = (need(1)?, need(2)?);
            let (lo, hi) = match (num(3)?, num(4)?) {
                (Some(a), Some(b)) => (a, b),
                (None, None) => (ini.min(fin) - DEFAULT_DEVIATION_DEG, ini.max(fin) + DEFAULT_DEVIATION_DEG),
                _ => return Err(perr(line, format!("joint '{name}': give both min_deg and max_deg or neither"))),
            };
            if lo > hi {
                return Err(perr(line, format!("joint '{name}': min_deg {lo} > max_deg {hi}")));
            }
            for (what, v) in [("initial_deg", ini), ("final_deg", fin)] {
                if v < lo || v > hi {
                    return Err(perr(line, format!("joint '{name}': {what} {v} lies outside the safe range [{lo}, {hi}]")));
                }
            }
            let label = cell(5);
            joints.push(RomJoint {
                name,
                initial_rad: ini.to_radians(),
                final_rad: fin.to_radians(),
                min_rad: lo.to_radians(),
                max_rad: hi.to_radians(),
                label: (!label.is_empty()).then(|| label.to_string()),
            });
        }
        if joints.is_empty() {
            return Err(DhError::Invalid { path: path.to_path_buf(), msg: "the spec lists no joints".into() });
        }
        Ok(Self { joints })
    }

    pub fn get(&self, name: &str) -> Option<&RomJoint> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// Every (frame, joint) of a motion outside the safe range, ordered by
    /// frame and then by spec joint order. `labels` name the columns of
    /// `rows[frame][column]` (rad; time not included). Bounds are
    /// inclusive; a NaN value counts as outside. Every spec joint must have
    /// a column; extra columns are ignored.
    pub fn check_motion(&self, labels: &[String], time_s: &[f64], rows: &[Vec<f64>]) -> Result<Vec<Violation>, DhError> {
        if time_s.len() != rows.len() {
            return Err(DhError::Argument(format!("{} times but {} rows", time_s.len(), rows.len())));
        }
        let mut cols = Vec::with_capacity(self.joints.len());
        for j in &self.joints {
            let c = labels
                .iter()
                .position(|l| *l == j.name)
                .ok_or_else(|| DhError::Argument(format!("the motion has no column for joint '{}' (columns: {})", j.name, labels.join(", "))))?;
            cols.push(c);
        }
        let mut out = Vec::new();
        for (frame, (row, &t)) in rows.iter().zip(time_s).enumerate() {
            if row.len() != labels.len() {
                return Err(DhError::Argument(format!("frame {frame} has {} values for {} columns", row.len(), labels.len())));
            }
            for (j, &c) in self.joints.iter().zip(&cols) {
                let v = row[c];
                if !(v >= j.min_rad && v <= j.max_rad) {
                    out.push(Violation { frame, time_s: t, joint: j.name.clone(), value_rad: v, min_rad: j.min_rad, max_rad: j.max_rad });
                }
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn table2_default_ranges_are_plus_minus_ten_degrees() {
        let s = RomSpec::parse_csv(crate::paper::TABLE2_ROM_CSV, "table2.csv").unwrap();
        let names: Vec<&str> = s.joints.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(names, crate::paper::ANGLE_NAMES);
        // Table 2: initial, final (deg) -> range [min - 10, max + 10].
        let expect = [
            ("theta1", -50.0, 130.0),
            ("theta2", 0.0, 150.0),
            ("alpha2", -45.0, 45.0),
            ("theta3", 0.0, 140.0),
            ("alpha3", -80.0, 80.0),
            ("theta4", -40.0, 40.0),
            ("theta5", -30.0, 30.0),
        ];
        for (name, a, b) in expect {
            let j = s.get(name).unwrap();
            assert_relative_eq!(j.initial_rad.to_degrees(), a, epsilon = 1e-12);
            assert_relative_eq!(j.final_rad.to_degrees(), b, epsilon = 1e-12);
            assert_relative_eq!(j.min_rad.to_degrees(), a - 10.0, epsilon = 1e-12);
            assert_relative_eq!(j.max_rad.to_degrees(), b + 10.0, epsilon = 1e-12);
        }
        assert_eq!(s.get("theta1").unwrap().title(), "Shoulder forward flexion - hyperextension (Fig. 5)");
    }

    #[test]
    fn explicit_ranges_and_errors() {
        let s = RomSpec::parse_csv("joint,initial_deg,final_deg,min_deg,max_deg\na,0,10,-5,20\nb,1,2,,\n", "s.csv").unwrap();
        assert_relative_eq!(s.joints[0].min_rad, (-5.0f64).to_radians());
        assert_relative_eq!(s.joints[1].max_rad, 12.0f64.to_radians());
        let err = |t: &str| RomSpec::parse_csv(t, "s.csv").unwrap_err().to_string();
        assert_eq!(err("joint,initial_deg\na,0\n"), "s.csv:1: missing column 'final_deg'");
        assert!(err("joint,initial_deg,final_deg,speed\n").contains("unknown column 'speed'"));
        assert_eq!(err("joint,initial_deg,final_deg\na,0,1\na,0,1\n"), "s.csv:3: joint 'a' listed twice");
        assert_eq!(err("# c\njoint,initial_deg,final_deg\na,0,x\n"), "s.csv:3: final_deg: 'x' is not a finite number (degrees)");
        assert!(err("joint,initial_deg,final_deg,min_deg,max_deg\na,0,1,5,\n").contains("both min_deg and max_deg"));
        assert!(err("joint,initial_deg,final_deg,min_deg,max_deg\na,0,30,-5,20\n").contains("final_deg 30 lies outside"));
        assert!(err("joint,initial_deg,final_deg\n").contains("no joints"));
        assert!(err("joint,initial_deg,final_deg\na,0\n").starts_with("s.csv:2:"));
    }

    /// A motion inside the range except for planted violations: the checker
    /// returns exactly the planted (frame, joint) pairs.
    #[test]
    fn checker_finds_exactly_the_planted_violations() {
        let spec = RomSpec::parse_csv(crate::paper::TABLE2_ROM_CSV, "t2.csv").unwrap();
        // Columns in a different order from the spec, plus an extra one.
        let labels: Vec<String> = ["extra", "theta5", "theta4", "alpha3", "theta3", "alpha2", "theta2", "theta1"].map(String::from).to_vec();
        let n = 50;
        let time: Vec<f64> = (0..n).map(|i| i as f64 * 0.1).collect();
        let mut rows: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let s = i as f64 / (n - 1) as f64;
                let mut r = vec![1e3];
                for name in &labels[1..] {
                    let j = spec.get(name).unwrap();
                    r.push(j.initial_rad + s * (j.final_rad - j.initial_rad));
                }
                r
            })
            .collect();
        assert!(spec.check_motion(&labels, &time, &rows).unwrap().is_empty());
        let deg = f64::to_radians;
        let planted = [(3, "theta1", deg(140.5)), (3, "theta5", deg(-40.01)), (17, "alpha2", f64::NAN), (49, "theta3", deg(-10.001))];
        for &(f, name, v) in &planted {
            let c = labels.iter().position(|l| l == name).unwrap();
            rows[f][c] = v;
        }
        // Exactly on the bound is safe.
        rows[20][labels.iter().position(|l| l == "theta2").unwrap()] = deg(160.0);
        let v = spec.check_motion(&labels, &time, &rows).unwrap();
        let got: Vec<(usize, &str)> = v.iter().map(|v| (v.frame, v.joint.as_str())).collect();
        assert_eq!(got, vec![(3, "theta1"), (3, "theta5"), (17, "alpha2"), (49, "theta3")]);
        assert_relative_eq!(v[0].excess_rad().to_degrees(), 0.5, epsilon = 1e-9);
        assert_relative_eq!(v[1].excess_rad().to_degrees(), 0.01, epsilon = 1e-9);
        assert_relative_eq!(v[0].time_s, 0.3);
        let missing: Vec<String> = labels[..7].to_vec();
        let e = spec.check_motion(&missing, &time, &rows).unwrap_err().to_string();
        assert!(e.contains("no column for joint 'theta1'"), "{e}");
    }
}
