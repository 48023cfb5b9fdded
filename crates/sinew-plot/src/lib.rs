//! Line charts for reports, as SVG and PNG (plotters).
//!
//! A [`Figure`] is a column of [`Panel`]s; each panel has [`Series`] drawn
//! as lines, optionally with a shaded band (e.g. mean ± SD over gait
//! cycles). Text uses the DejaVu Sans font embedded in the crate
//! (`fonts/DejaVuSans.ttf`, Bitstream Vera licence in
//! `fonts/DejaVu-LICENSE.txt`), so PNGs look the same on every machine.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    #[error("{}: {msg}", path.display())]
    Draw { path: PathBuf, msg: String },
    #[error("{}: plot files must end in .svg or .png", path.display())]
    Format { path: PathBuf },
    /// Writing the picture's file (refused target, full disk, …).
    #[error(transparent)]
    Write(#[from] sinew_io::IoError),
}

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Half-width of a shaded band around `y` (same length), e.g. one SD.
    pub band: Option<Vec<f64>>,
    /// Dashed line (e.g. the second condition of a comparison).
    pub dashed: bool,
}

impl Series {
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self { label: label.into(), x, y, band: None, dashed: false }
    }
}

/// One set of axes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Horizontal reference lines (value, label), e.g. a safety threshold.
    pub hlines: Vec<(f64, String)>,
}

/// Panels under a title, in rows of `columns` (one column: stacked).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Figure {
    pub title: String,
    /// Row by row; a panel without series leaves its cell blank.
    pub panels: Vec<Panel>,
    /// Pixel size of each panel (width, height).
    pub panel_size: (u32, u32),
    /// Panels per row (0 or 1: one column).
    pub columns: usize,
    /// Draw the series legend in the first panel only (small multiples
    /// whose panels share their series).
    pub legend_in_first_panel_only: bool,
}

impl Figure {
    pub fn new(title: impl Into<String>) -> Self {
        Self { title: title.into(), panels: Vec::new(), panel_size: (900, 320), columns: 1, legend_in_first_panel_only: false }
    }

    fn grid(&self) -> (usize, usize) {
        let cols = self.columns.max(1);
        (self.panels.len().max(1).div_ceil(cols), cols)
    }

    fn pixel_size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (self.panel_size.0 * cols as u32, self.panel_size.1 * rows as u32 + 50)
    }

    /// The figure as an SVG document (e.g. to inline in an HTML page).
    pub fn to_svg_string(&self) -> Result<String, PlotError> {
        register_font();
        let mut out = String::new();
        {
            let area = SVGBackend::with_string(&mut out, self.pixel_size()).into_drawing_area();
            self.draw(area, Path::new("<inline svg>"))?;
        }
        Ok(out)
    }

    /// Write as SVG or PNG, chosen by the extension, whole or not at all
    /// ([`sinew_io::files::write_atomic`]: drawn in memory, written to a
    /// temporary file beside `path` and moved onto it only when complete, so
    /// a full disk leaves the old file, or none, never a truncated picture).
    /// An existing `path` that is not a regular file (a device, FIFO or
    /// directory) is refused; a symlink's target is written.
    pub fn write(&self, path: &Path) -> Result<(), PlotError> {
        let bytes = self.render(path)?;
        Ok(sinew_io::files::write_atomic(path, &bytes)?)
    }

    /// The file [`Figure::write`] writes at `path`, in memory.
    fn render(&self, path: &Path) -> Result<Vec<u8>, PlotError> {
        register_font();
        let (w, h) = self.pixel_size();
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        // Drawn in memory, then written with every write error checked
        // (plotters' own file targets flush on drop and lose such errors).
        match ext.as_deref() {
            Some("svg") => {
                let mut svg = String::new();
                self.draw(SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area(), path)?;
                Ok(svg.into_bytes())
            }
            Some("png") => {
                let mut rgb = vec![0u8; (w * h * 3) as usize];
                self.draw(BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(), path)?;
                let mut png_bytes = Vec::new();
                let mut enc = png::Encoder::new(&mut png_bytes, w, h);
                enc.set_color(png::ColorType::Rgb);
                enc.set_depth(png::BitDepth::Eight);
                let e = |x: png::EncodingError| PlotError::Draw { path: path.to_path_buf(), msg: x.to_string() };
                let mut wr = enc.write_header().map_err(e)?;
                wr.write_image_data(&rgb).map_err(e)?;
                wr.finish().map_err(e)?;
                Ok(png_bytes)
            }
            _ => Err(PlotError::Format { path: path.to_path_buf() }),
        }
    }

    /// Write `<stem>.svg` and `<stem>.png`.
    pub fn write_svg_png(&self, stem: &Path) -> Result<(PathBuf, PathBuf), PlotError> {
        let (_, svg, png) = self.write_svg_png_text(stem)?;
        Ok((svg, png))
    }

    /// [`Figure::write_svg_png`], also returning the SVG's text (what
    /// [`Figure::to_svg_string`] gives, for a page that shows the figure
    /// inline), drawn once.
    pub fn write_svg_png_text(&self, stem: &Path) -> Result<(String, PathBuf, PathBuf), PlotError> {
        let svg = stem.with_extension("svg");
        let png = stem.with_extension("png");
        let text = self.render(&svg)?;
        sinew_io::files::write_atomic(&svg, &text)?;
        self.write(&png)?;
        let text = String::from_utf8(text).map_err(|e| PlotError::Draw { path: svg.clone(), msg: format!("SVG text is not UTF-8: {e}") })?;
        Ok((text, svg, png))
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>, path: &Path) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let e = |err: &dyn std::fmt::Display| PlotError::Draw { path: path.to_path_buf(), msg: err.to_string() };
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let root = root.titled(&self.title, ("sans-serif", 24)).map_err(|x| e(&x))?;
        let mut legend_drawn = false;
        for (area, panel) in root.split_evenly(self.grid()).iter().zip(&self.panels) {
            if panel.series.is_empty() && panel.hlines.is_empty() {
                continue;
            }
            draw_panel(area, panel, !self.legend_in_first_panel_only || !legend_drawn).map_err(|x| e(&x))?;
            legend_drawn = true;
        }
        root.present().map_err(|x| e(&x))?;
        Ok(())
    }
}

fn range(vals: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.06).max(1e-9 * hi.abs().max(1.0));
    (lo - pad)..(hi + pad)
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel, legend: bool) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB::ErrorType: 'static,
{
    let xr = range(p.series.iter().flat_map(|s| s.x.iter().copied()));
    let ys = p.series.iter().flat_map(|s| {
        let b = s.band.clone().unwrap_or_else(|| vec![0.0; s.y.len()]);
        s.y.iter().zip(b).flat_map(|(y, d)| [y - d, y + d]).collect::<Vec<_>>()
    });
    let yr = range(ys.chain(p.hlines.iter().map(|h| h.0)));
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 17))
        .margin(10)
        .margin_right(25)
        .x_label_area_size(38)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.clone(), yr)?;
    chart
        .configure_mesh()
        // Tick labels sized to the panel (about one per 80 px across and
        // 40 px up), with a faint grid line between ticks.
        .x_labels((area.dim_in_pixel().0 / 80).clamp(3, 12) as usize)
        .y_labels((area.dim_in_pixel().1 / 40).clamp(3, 12) as usize)
        .max_light_lines(1)
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()?;
    for (i, s) in p.series.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        if let Some(b) = &s.band {
            let mut poly: Vec<(f64, f64)> = s.x.iter().zip(&s.y).zip(b).map(|((x, y), d)| (*x, y + d)).collect();
            poly.extend(s.x.iter().zip(&s.y).zip(b).rev().map(|((x, y), d)| (*x, y - d)));
            chart.draw_series(std::iter::once(Polygon::new(poly, color.mix(0.18).filled())))?;
        }
        let pts: Vec<(f64, f64)> = s.x.iter().copied().zip(s.y.iter().copied()).filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
        let style = color.stroke_width(2);
        let anno = if s.dashed { chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))? } else { chart.draw_series(LineSeries::new(pts, style))? };
        anno.label(s.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    for (v, label) in &p.hlines {
        let l = label.clone();
        chart
            .draw_series(DashedLineSeries::new(vec![(xr.start, *v), (xr.end, *v)], 4, 4, BLACK.stroke_width(1)))?
            .label(l)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    }
    if legend && (p.series.len() + p.hlines.len() > 1 || p.series.iter().any(|s| !s.label.is_empty())) {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_svg_and_png_with_text() {
        let dir = std::env::temp_dir().join(format!("sinew-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let x: Vec<f64> = (0..50).map(|i| i as f64 / 49.0 * 100.0).collect();
        let y: Vec<f64> = x.iter().map(|t| (t / 15.0).sin() * 40.0).collect();
        let mut s = Series::new("hip flexion", x.clone(), y.clone());
        s.band = Some(vec![5.0; x.len()]);
        let mut s2 = Series::new("loaded", x, y.iter().map(|v| v * 1.3).collect());
        s2.dashed = true;
        let mut f = Figure::new("test figure");
        f.panels.push(Panel {
            title: "moment".into(),
            x_label: "gait cycle (%)".into(),
            y_label: "N·m".into(),
            series: vec![s, s2],
            hlines: vec![(40.0, "40 N·m limit".into())],
        });
        let (svg, png) = f.write_svg_png(&dir.join("fig")).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("hip flexion") && text.contains("40 N·m limit"));
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(matches!(f.write(&dir.join("fig.jpg")), Err(PlotError::Format { .. })));
        // The SVG's text returned with the files is the file's and the
        // inline rendering's.
        let (inline, svg2, _) = f.write_svg_png_text(&dir.join("fig2")).unwrap();
        assert_eq!(inline, std::fs::read_to_string(&svg2).unwrap());
        assert_eq!(inline, f.to_svg_string().unwrap());
        // Two columns: a blank first cell, then 3 panels; the legend only in
        // the first panel drawn.
        f.panels.insert(0, Panel::default());
        f.panels.push(Panel { title: "second".into(), ..f.panels[1].clone() });
        f.panels.push(Panel { title: "third".into(), ..f.panels[1].clone() });
        f.columns = 2;
        f.legend_in_first_panel_only = true;
        let inline = f.to_svg_string().unwrap();
        assert!(
            inline.starts_with("<svg")
                && inline.contains(&format!("width=\"{}\"", 2 * f.panel_size.0))
                && inline.contains(&format!("height=\"{}\"", 2 * f.panel_size.1 + 50))
        );
        assert!(inline.contains("third"));
        assert_eq!(inline.matches("40 N·m limit").count(), 1, "legend drawn once");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
