//! SVG and PNG plots of sampled joint trajectories, drawn with
//! [`sinew_plot`].
//!
//! * [`plot_joint`]: one joint's position, velocity and acceleration in
//!   three stacked panels against time — the layout of the upper-limb arm paper's
//!   Figs. 5–11.
//! * [`plot_overview`]: one quantity for all joints, one line each.
//!
//! Axes are in degrees (°, °/s, °/s²) and seconds.

use std::path::Path;

use sinew_plot::{Figure, Panel, Series};

use crate::error::DhError;
use crate::trajectory::Samples;

/// Which sampled quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Position,
    Velocity,
    Acceleration,
}

impl Quantity {
    fn axis_label(self) -> &'static str {
        match self {
            Quantity::Position => "position (deg)",
            Quantity::Velocity => "velocity (deg/s)",
            Quantity::Acceleration => "acceleration (deg/s²)",
        }
    }
    fn values(self, s: &Samples, joint: usize) -> Vec<f64> {
        let v = match self {
            Quantity::Position => &s.pos[joint],
            Quantity::Velocity => &s.vel[joint],
            Quantity::Acceleration => &s.acc[joint],
        };
        v.iter().map(|y| y.to_degrees()).collect()
    }
}

const QUANTITIES: [Quantity; 3] = [Quantity::Position, Quantity::Velocity, Quantity::Acceleration];

/// One joint's position, velocity and acceleration (three panels), to an
/// `.svg` or `.png` file (format from the extension).
pub fn plot_joint(path: &Path, s: &Samples, joint: usize, title: &str) -> Result<(), DhError> {
    if joint >= s.names.len() {
        return Err(DhError::Argument(format!("joint index {joint} out of range")));
    }
    let mut f = Figure::new(title);
    f.panel_size = (900, 316);
    for q in QUANTITIES {
        f.panels.push(Panel {
            title: String::new(),
            x_label: "time (s)".into(),
            y_label: q.axis_label().into(),
            series: vec![Series::new(String::new(), s.time_s.clone(), q.values(s, joint))],
            hlines: vec![],
        });
    }
    Ok(f.write(path)?)
}

/// One quantity for all joints, to an `.svg` or `.png` file.
pub fn plot_overview(path: &Path, s: &Samples, q: Quantity, title: &str) -> Result<(), DhError> {
    let mut f = Figure::new(title);
    f.panel_size = (1100, 600);
    f.panels.push(Panel {
        title: String::new(),
        x_label: "time (s)".into(),
        y_label: q.axis_label().into(),
        series: (0..s.names.len()).map(|j| Series::new(s.names[j].clone(), s.time_s.clone(), q.values(s, j))).collect(),
        hlines: vec![],
    });
    Ok(f.write(path)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rom::RomSpec;
    use crate::trajectory::{Profile, plan, sample};

    /// Plots are written in both formats; the PNG decodes as a PNG of the
    /// requested size and is not blank; the SVG carries the title and the
    /// three panels' axis labels.
    #[test]
    fn writes_svg_and_png() {
        let spec = RomSpec::parse_csv(crate::paper::TABLE2_ROM_CSV, "t2.csv").unwrap();
        let s = sample(&plan(&spec, Profile::Cubic, 10.0).unwrap(), 50.0).unwrap();
        let dir = std::env::temp_dir().join(format!("sinew-dh-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let svg = dir.join("theta1.svg");
        let png = dir.join("theta1.png");
        plot_joint(&svg, &s, 0, "Shoulder flexion").unwrap();
        plot_joint(&png, &s, 0, "Shoulder flexion").unwrap();
        plot_overview(&dir.join("velocities.png"), &s, Quantity::Velocity, "Velocities").unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("Shoulder flexion"));
        for label in ["position (deg)", "velocity (deg/s)", "acceleration (deg/s²)", "time (s)"] {
            assert!(text.contains(label), "missing axis label {label}");
        }
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        // IHDR width and height, big-endian.
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w, h), (900, 3 * 316 + 50));
        assert!(bytes.len() > 20_000, "PNG suspiciously small: {} bytes", bytes.len());
        assert!(plot_joint(&dir.join("x.jpg"), &s, 0, "t").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
