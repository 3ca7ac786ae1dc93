//! PNG of a squared envelope spectrum, marked the way a diagnostics tool
//! marks it: a shaded search band around each kinematic fault frequency,
//! dashed lines at its harmonics, and the located peaks labelled.

use std::path::Path;

use plotters::prelude::*;

use super::envelope::{EnvelopeSpectrum, FaultFrequencies, Report};

const SES_COLOR: RGBColor = RGBColor(40, 40, 40);

/// Colour of each label's family.
fn family_color(label: &str) -> RGBColor {
    let base = label.split(['+', '-']).next().unwrap_or(label);
    match base {
        "BPFO" => RGBColor(214, 39, 40),
        "BPFI" => RGBColor(31, 119, 180),
        "BSF" => RGBColor(148, 103, 189),
        "FTF" => RGBColor(255, 127, 14),
        "shaft" => RGBColor(44, 160, 44),
        _ => RGBColor(23, 190, 207),
    }
}

/// Writes the SES of `report` to `path` (PNG). With `faults`, the search
/// bands (relative half-width `search_window`) and harmonics are marked.
pub fn plot_envelope_spectrum(
    path: &Path,
    ses: &EnvelopeSpectrum,
    report: &Report,
    faults: Option<&FaultFrequencies>,
    search_window: f64,
    title: &str,
) -> Result<(), String> {
    crate::io::plot::ensure_fonts();
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let df = ses.df_hz;
    let available = (ses.amplitude.len().saturating_sub(1)) as f64 * df;
    // Show up to a little beyond the fifth harmonic of the highest fundamental.
    let wanted = match faults {
        Some(f) => 5.3 * f.highest().1 + 2.0 * f.shaft_hz,
        None => report.peaks.iter().map(|p| p.freq_hz).fold(0.0, f64::max) * 1.5,
    };
    let x_max = if wanted > 0.0 { wanted.min(available) } else { available }.max(10.0 * df);
    let last = ((x_max / df) as usize).min(ses.amplitude.len().saturating_sub(1));
    // Skip the lowest bins: the envelope's slow drift would set the scale.
    let first = 3.min(last);
    let y_max = ses.amplitude[first..=last].iter().copied().fold(0.0, f64::max).max(f64::MIN_POSITIVE) * 1.15;

    let root = BitMapBackend::new(path, (1400, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..x_max, 0.0..y_max)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("envelope frequency (Hz)")
        .y_desc(if report.whitened { "SES amplitude (whitened)" } else { "SES amplitude (units²)" })
        .label_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| e.to_string())?;

    if let Some(f) = faults {
        let families = [("BPFO", f.bpfo_hz), ("BPFI", f.bpfi_hz), ("BSF", f.bsf_hz), ("FTF", f.ftf_hz), ("shaft", f.shaft_hz)];
        for (label, hz) in families {
            let color = family_color(label);
            let lo = hz * (1.0 - search_window);
            let hi = hz * (1.0 + search_window);
            chart
                .draw_series(std::iter::once(Rectangle::new([(lo, 0.0), (hi, y_max)], color.mix(0.10).filled())))
                .map_err(|e| e.to_string())?
                .label(format!("{label} {hz:.2} Hz ±{:.0} %", 100.0 * search_window))
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], color.mix(0.5).filled()));
            let harmonics = if matches!(label, "FTF" | "shaft") { 1 } else { 5 };
            for h in 1..=harmonics {
                let x = h as f64 * hz;
                if x > x_max {
                    break;
                }
                chart
                    .draw_series(DashedLineSeries::new([(x, 0.0), (x, y_max)], 6, 4, color.mix(0.45).stroke_width(1)))
                    .map_err(|e| e.to_string())?;
            }
        }
    }

    chart
        .draw_series(LineSeries::new((first..=last).map(|j| (j as f64 * df, ses.amplitude[j])), SES_COLOR.stroke_width(1)))
        .map_err(|e| e.to_string())?
        .label("squared envelope spectrum")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], SES_COLOR.stroke_width(2)));

    // Located lines: the significant ones, labelled.
    for p in report.peaks.iter().filter(|p| p.significant && p.explained_by.is_none() && p.freq_hz <= x_max) {
        let color = family_color(&p.label);
        let y = p.amplitude.min(y_max * 0.97);
        let text = if p.sideband != 0 || p.label == "line" {
            if p.label == "line" {
                format!("{:.2}", p.freq_hz)
            } else {
                String::new()
            }
        } else if p.harmonic == 1 {
            format!("{} {:.2}", p.label, p.freq_hz)
        } else {
            format!("{}×{}", p.harmonic, p.label)
        };
        let font = ("sans-serif", 13).into_font().color(&color);
        let marker = EmptyElement::at((p.freq_hz, y)) + Circle::new((0, 0), 4, color.filled()) + Text::new(text, (6, -16), font);
        chart.draw_series(std::iter::once(marker)).map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.3))
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(())
}
