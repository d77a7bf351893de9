//! The frequency-response figure: one row per pair `OUT/IN`, its magnitude on log-log axes
//! and its phase on a log frequency axis, every design a colour (the exact response of a
//! linear FMU dashed beside the estimate), frequencies below coherence 0.9 faded.

use super::figures::{fonts, render, unit, with_ext};
use crate::atomic;
use crate::response::FrequencyResponse;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::error::Error;
use std::path::{Path, PathBuf};

const FONT: &str = "sans-serif";
/// Passive, then the designs, then the reference.
const COLOURS: [RGBColor; 6] = [
    RGBColor(205, 70, 40),
    RGBColor(30, 95, 200),
    RGBColor(40, 150, 70),
    RGBColor(140, 60, 170),
    RGBColor(230, 150, 20),
    RGBColor(90, 90, 90),
];
/// Below this coherence a point is drawn faded: the estimate is not to be trusted there.
pub const TRUSTED: f64 = 0.9;

/// `stem.svg` and `stem.png`.
pub fn frequency_response(stem: &Path, fr: &FrequencyResponse) -> Result<Vec<PathBuf>, String> {
    if fr.f.len() < 2 {
        return Ok(vec![]);
    }
    let rows = fr.pairs.len() as u32;
    render!(stem, (1100, 90 + 300 * rows), draw(fr))
}

/// The figure's caption in the report.
pub fn caption(fr: &FrequencyResponse) -> String {
    let pairs: Vec<String> = fr.pairs.iter().map(|p| format!("`{p}`")).collect();
    format!(
        "Frequency response {} of {}: Welch's H1 estimate over {} to {} s (Hann window, 50 % overlap, {} segments of {} s, resolution {} Hz); faded dots where the coherence is below {TRUSTED}",
        pairs.join(", "),
        fr.designs.join(", "),
        fr.window.0,
        fr.window.1,
        fr.segments,
        fr.segment,
        fr.df
    )
}

/// Tick labels that read as numbers, on a log axis only at 1, 2 and 5 of each decade (0.5,
/// 1, 2, 5, 10, 20, 1e-3), so that they do not crowd.
fn tick(v: &f64) -> String {
    let a = v.abs();
    let mantissa = a / 10f64.powf(a.log10().floor());
    if ![1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6) {
        return String::new();
    }
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fr: &FrequencyResponse,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let title = format!(
        "{}: frequency response (Welch H1, Hann, 50 % overlap, df = {} Hz, {} segments of {} s over {}..{} s)",
        fr.study, fr.df, fr.segments, fr.segment, fr.window.0, fr.window.1
    );
    let root = root.titled(&title, (FONT, 20).into_font().style(FontStyle::Bold))?;
    let panels = root.split_evenly((fr.pairs.len(), 2));
    let (f0, f1) = (fr.f[0], fr.f[fr.f.len() - 1]);
    for (p, pair) in fr.pairs.iter().enumerate() {
        let curves: Vec<_> = fr.curves.iter().filter(|c| c.pair == p).collect();
        let mags = curves.iter().flat_map(|c| {
            c.magnitude
                .iter()
                .copied()
                .chain(c.exact.iter().flatten().map(|h| h.norm()))
        });
        let (lo, hi) = mags
            .filter(|m| m.is_finite() && *m > 0.0)
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), m| {
                (lo.min(m), hi.max(m))
            });
        let (lo, hi) = if lo < hi {
            (lo / 1.5, hi * 3.0)
        } else {
            (1e-3, 1.0)
        };
        let (ou, iu) = &fr.units[p];
        let per = if ou == iu {
            String::new()
        } else {
            let iu = if iu.contains('/') {
                format!("({})", unit(iu))
            } else {
                unit(iu)
            };
            format!(" ({}/{iu})", unit(ou))
        };
        let mut mag = ChartBuilder::on(&panels[2 * p])
            .caption(format!("|{pair}|"), (FONT, 18))
            .margin(8)
            .x_label_area_size(38)
            .y_label_area_size(70)
            .build_cartesian_2d((f0..f1).log_scale(), (lo..hi).log_scale())?;
        mag.configure_mesh()
            .x_desc("frequency (Hz)")
            .y_desc(format!("magnitude{per}"))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()?;
        let mut phase = ChartBuilder::on(&panels[2 * p + 1])
            .caption(format!("phase of {pair}"), (FONT, 18))
            .margin(8)
            .x_label_area_size(38)
            .y_label_area_size(55)
            .build_cartesian_2d((f0..f1).log_scale(), -180.0..180.0)?;
        phase
            .configure_mesh()
            .x_desc("frequency (Hz)")
            .y_desc("phase (°)")
            .x_label_formatter(&tick)
            .y_labels(9)
            .y_label_formatter(&|v: &f64| format!("{v:.0}"))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()?;
        for c in &curves {
            let colour = COLOURS[c.design % COLOURS.len()];
            let faded = colour.mix(0.3);
            let pts = |v: &[f64]| -> Vec<(f64, f64)> {
                fr.f.iter().copied().zip(v.iter().copied()).collect()
            };
            mag.draw_series(LineSeries::new(pts(&c.magnitude), colour.stroke_width(2)))?
                .label(fr.designs[c.design].clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
            mag.draw_series(
                fr.f.iter()
                    .zip(&c.magnitude)
                    .zip(&c.coherence)
                    .filter(|(_, &g)| g < TRUSTED)
                    .map(|((&f, &m), _)| Circle::new((f, m), 3, faded.filled())),
            )?;
            phase.draw_series(LineSeries::new(pts(&c.phase), colour.stroke_width(2)))?;
            if let Some(e) = &c.exact {
                let m: Vec<f64> = e.iter().map(|h| h.norm()).collect();
                let ph: Vec<f64> = e.iter().map(|h| h.arg().to_degrees()).collect();
                mag.draw_series(DashedLineSeries::new(pts(&m), 6, 4, BLACK.stroke_width(1)))?;
                phase.draw_series(DashedLineSeries::new(pts(&ph), 6, 4, BLACK.stroke_width(1)))?;
            }
        }
        if curves.iter().any(|c| c.exact.is_some()) {
            mag.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                .label("exact (dashed)")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], BLACK.stroke_width(1))
                });
        }
        mag.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 13))
            .draw()?;
    }
    Ok(())
}

/// `OUT/NAME-frequency-response.csv`: one row per pair, design and frequency.
pub fn write_frequency_response(dir: &Path, fr: &FrequencyResponse) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("{}-frequency-response.csv", fr.study));
    let exact = fr.curves.iter().any(|c| c.exact.is_some());
    atomic::write(&path, |w| {
        let mut w = csv::Writer::from_writer(w);
        let mut head = vec![
            "pair",
            "design",
            "frequency [Hz]",
            "magnitude",
            "phase [deg]",
            "coherence",
        ];
        if exact {
            head.extend(["exact magnitude", "exact phase [deg]"]);
        }
        w.write_record(&head)?;
        for c in &fr.curves {
            for (k, f) in fr.f.iter().enumerate() {
                let mut row = vec![
                    fr.pairs[c.pair].to_string(),
                    fr.designs[c.design].clone(),
                    f.to_string(),
                    c.magnitude[k].to_string(),
                    c.phase[k].to_string(),
                    c.coherence[k].to_string(),
                ];
                if exact {
                    match &c.exact {
                        Some(e) => {
                            row.push(e[k].norm().to_string());
                            row.push(e[k].arg().to_degrees().to_string());
                        }
                        None => row.extend([String::new(), String::new()]),
                    }
                }
                w.write_record(&row)?;
            }
        }
        w.flush()
    })?;
    Ok(path)
}
