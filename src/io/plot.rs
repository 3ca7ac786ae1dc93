//! PNG plots with plotters: stacked panels sharing an x axis, the layout of
//! the paper's Figs. 9–12. The font is embedded, so plots need no system fonts.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

static FONT: Once = Once::new();

/// Registers the embedded DejaVu Sans as "sans-serif" (once per process).
pub fn ensure_fonts() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        for style in [FontStyle::Normal, FontStyle::Bold, FontStyle::Italic, FontStyle::Oblique] {
            let _ = plotters::style::register_font("sans-serif", style, bytes);
        }
    });
}

/// One curve.
pub struct Curve<'a> {
    pub label: String,
    pub y: &'a [f64],
    pub color: RGBColor,
}

/// One panel: its curves share the y axis; an optional horizontal reference line.
pub struct Panel<'a> {
    pub y_label: String,
    pub curves: Vec<Curve<'a>>,
    pub reference: Option<(f64, String)>,
}

pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn range(curves: &[Curve], reference: Option<f64>) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for c in curves {
        for &v in c.y.iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if let Some(r) = reference {
        lo = lo.min(r);
        hi = hi.max(r);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-9 * hi.abs().max(1e-12));
    (lo - pad, hi + pad)
}

/// Stacked panels over a shared x axis, written to `path`.
pub fn stacked(path: &Path, title: &str, x_label: &str, x: &[f64], panels: &[Panel]) -> Result<(), String> {
    ensure_fonts();
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    }
    let height = 60 + 280 * panels.len() as u32;
    let root = BitMapBackend::new(path, (1100, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len(), 1));
    let (x0, x1) = (x.first().copied().unwrap_or(0.0), x.last().copied().unwrap_or(1.0).max(x.first().copied().unwrap_or(0.0) + 1e-12));
    for (area, panel) in areas.iter().zip(panels) {
        let (y0, y1) = range(&panel.curves, panel.reference.as_ref().map(|r| r.0));
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        for c in &panel.curves {
            let color = c.color;
            chart
                .draw_series(LineSeries::new(x.iter().zip(c.y).map(|(a, b)| (*a, *b)), color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(c.label.as_str())
                .legend(move |(px, py)| PathElement::new(vec![(px, py), (px + 20, py)], color.stroke_width(2)));
        }
        if let Some((v, label)) = &panel.reference {
            let v = *v;
            chart
                .draw_series(LineSeries::new([(x0, v), (x1, v)], BLACK.mix(0.6).stroke_width(1)))
                .map_err(|e| e.to_string())?
                .label(label.as_str())
                .legend(|(px, py)| PathElement::new(vec![(px, py), (px + 20, py)], BLACK.mix(0.6)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}
