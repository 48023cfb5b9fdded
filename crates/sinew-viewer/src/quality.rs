//! Per-trial quality flags, each pointing at the worst frame: marker RMS
//! error above a threshold (IK), frames where static optimisation could not
//! meet the demand, and the pelvis residual force above a fraction of body
//! weight (ID). Thresholds after Hicks et al. 2015, *J. Biomech. Eng.*
//! 137(2):020905 ("Is my model good enough?"): RMS marker error under 2 cm,
//! residual forces under 5 % of body weight.

/// Thresholds of the flags.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualityThresholds {
    /// RMS marker error per frame, m.
    pub marker_rms_m: f64,
    /// Pelvis residual force as a fraction of body weight.
    pub residual_force_fraction: f64,
}

impl Default for QualityThresholds {
    fn default() -> Self {
        Self { marker_rms_m: 0.02, residual_force_fraction: 0.05 }
    }
}

/// One flag of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct QualityFlag {
    /// The scene (job) it belongs to.
    pub scene: String,
    pub kind: &'static str,
    /// What was found, e.g. "marker RMS error above 20 mm in 12 of 150 frames (largest 31.2 mm)".
    pub message: String,
    /// Frames over the threshold, and the trial's frame count.
    pub frames: usize,
    pub of_frames: usize,
    /// The worst frame's time, s (the link's target).
    pub time_s: f64,
}

impl QualityFlag {
    /// The link to the worst frame in the view.
    pub fn href(&self) -> String {
        format!("#view={}&t={:.4}", self.scene, self.time_s)
    }
}

/// Frames where `value > threshold` (non-finite values count as over), and
/// the worst (largest) one.
fn over(times_s: &[f64], value: &[f64], threshold: f64) -> Option<(usize, f64, f64)> {
    let mut count = 0;
    let mut worst: Option<(f64, f64)> = None;
    for (t, v) in times_s.iter().zip(value) {
        let v = if v.is_finite() { *v } else { f64::INFINITY };
        if v > threshold {
            count += 1;
            if worst.is_none_or(|(_, w)| v > w) {
                worst = Some((*t, v));
            }
        }
    }
    worst.map(|(t, v)| (count, t, v))
}

/// RMS marker error per frame (m) above `thresholds.marker_rms_m`.
pub fn marker_rms(scene: &str, times_s: &[f64], rms_m: &[f64], th: &QualityThresholds) -> Option<QualityFlag> {
    let (n, t, v) = over(times_s, rms_m, th.marker_rms_m)?;
    Some(QualityFlag {
        scene: scene.into(),
        kind: "marker error",
        message: format!("marker RMS error above {:.0} mm in {n} of {} frames (largest {:.1} mm at {t:.3} s)", 1e3 * th.marker_rms_m, times_s.len(), 1e3 * v),
        frames: n,
        of_frames: times_s.len(),
        time_s: t,
    })
}

/// Frames whose static optimisation left demand unmet (`unmet[i]`: the
/// coordinates, empty when met).
pub fn unmet_demand(scene: &str, times_s: &[f64], unmet: &[String]) -> Option<QualityFlag> {
    let idx: Vec<usize> = unmet.iter().enumerate().filter(|(_, u)| !u.trim().is_empty()).map(|(i, _)| i).collect();
    let first = *idx.first()?;
    Some(QualityFlag {
        scene: scene.into(),
        kind: "unmet demand",
        message: format!(
            "static optimisation could not meet the joint moments in {} of {} frames (first at {:.3} s: {})",
            idx.len(),
            times_s.len(),
            times_s[first],
            unmet[first].trim()
        ),
        frames: idx.len(),
        of_frames: times_s.len(),
        time_s: times_s[first],
    })
}

/// Residual force magnitude per frame (N) above a fraction of body weight.
pub fn residual_force(scene: &str, times_s: &[f64], residual_n: &[f64], body_weight_n: f64, th: &QualityThresholds) -> Option<QualityFlag> {
    let limit = th.residual_force_fraction * body_weight_n;
    let (n, t, v) = over(times_s, residual_n, limit)?;
    Some(QualityFlag {
        scene: scene.into(),
        kind: "residual force",
        message: format!(
            "pelvis residual force above {:.0} % of body weight ({limit:.0} N) in {n} of {} frames (largest {v:.0} N = {:.1} % at {t:.3} s)",
            100.0 * th.residual_force_fraction,
            times_s.len(),
            100.0 * v / body_weight_n
        ),
        frames: n,
        of_frames: times_s.len(),
        time_s: t,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_count_frames_and_point_at_the_worst() {
        let t = [0.0, 0.01, 0.02, 0.03];
        let th = QualityThresholds::default();
        assert!(marker_rms("a", &t, &[0.01, 0.015, 0.019, 0.0], &th).is_none());
        let f = marker_rms("a", &t, &[0.01, 0.025, 0.031, 0.021], &th).unwrap();
        assert_eq!((f.frames, f.time_s), (3, 0.02));
        assert_eq!(f.href(), "#view=a&t=0.0200");
        assert!(f.message.contains("3 of 4 frames") && f.message.contains("31.0 mm"), "{}", f.message);
        // 5 % of 700 N = 35 N.
        let r = residual_force("b", &t, &[10.0, 36.0, 34.0, f64::NAN], 700.0, &th).unwrap();
        assert_eq!(r.frames, 2, "36 N and the non-finite frame");
        let u = unmet_demand("c", &t, &["".into(), "".into(), "knee_angle_r".into(), "".into()]).unwrap();
        assert_eq!((u.frames, u.time_s), (1, 0.02));
        assert!(unmet_demand("c", &t, &[(); 4].map(|_| String::new())).is_none());
    }
}
