//! Writes a sample figure to the path given (for looking at the styling).
use sinew_plot::*;
fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "demo_plot.png".into());
    let x: Vec<f64> = (0..101).map(|i| i as f64).collect();
    let y: Vec<f64> = x.iter().map(|t| (t / 15.0).sin() * 40.0).collect();
    let mut s = Series::new("unloaded", x.clone(), y.clone());
    s.band = Some(vec![5.0; x.len()]);
    let mut s2 = Series::new("20 kg backpack", x.clone(), y.iter().map(|v| v * 1.3).collect());
    s2.dashed = true;
    let mut f = Figure::new("hip flexion moment");
    f.panels.push(Panel {
        title: "hip".into(),
        x_label: "gait cycle (%)".into(),
        y_label: "moment (N·m)".into(),
        series: vec![s, s2],
        hlines: vec![(40.0, "40 N·m".into())],
    });
    f.panels.push(Panel {
        title: "knee".into(),
        x_label: "gait cycle (%)".into(),
        y_label: "moment (N·m)".into(),
        series: vec![Series::new("knee", x, y)],
        hlines: vec![],
    });
    f.write(std::path::Path::new(&out)).unwrap();
}
