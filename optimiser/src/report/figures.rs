//! The report's figures, with plotters, each as SVG and PNG (text in an embedded DejaVu
//! font, so no system fonts are needed): time histories passive against optimum (the
//! objective's weighted signals too, as they are and weighted), the GA's convergence, and
//! the objective over the two parameters.

use crate::ga::Record;
use crate::results::{HeatMap, Traces};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::error::Error;
use std::path::{Path, PathBuf};
use std::sync::Once;

type Drawn = Result<(), Box<dyn Error>>;

use super::style::{self, Role, Shape};

const FONT: &str = "sans-serif";

pub(super) fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The fonts are valid TrueType files shipped by the dejavu crate.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// The path `stem.EXT`, keeping any dots already in the stem's name.
pub(super) fn with_ext(stem: &Path, ext: &str) -> PathBuf {
    let mut name = stem.file_name().unwrap_or_default().to_os_string();
    name.push(".");
    name.push(ext);
    stem.with_file_name(name)
}

/// Draws `$draw(&root, args)` into `$stem.svg` and `$stem.png`, each written atomically;
/// returns both paths.
macro_rules! render {
    ($stem:expr, $size:expr, $draw:ident ( $($arg:expr),* )) => {{
        fonts();
        let (svg, png) = (with_ext($stem, "svg"), with_ext($stem, "png"));
        let failed = |e: &dyn std::fmt::Display| std::io::Error::other(e.to_string());
        crate::atomic::with_temp(&svg, |tmp| {
            let root = SVGBackend::new(tmp, $size).into_drawing_area();
            $draw(&root $(, $arg)*).map_err(|e| failed(&e))?;
            root.present().map_err(|e| failed(&e))
        })
        .map_err(|e| format!("{}: {e}", svg.display()))?;
        crate::atomic::with_temp(&png, |tmp| {
            let root = BitMapBackend::new(tmp, $size).into_drawing_area();
            $draw(&root $(, $arg)*).map_err(|e| failed(&e))?;
            root.present().map_err(|e| failed(&e))
        })
        .map_err(|e| format!("{}: {e}", png.display()))?;
        Ok::<_, String>(vec![svg, png])
    }};
}
pub(super) use render;

/// A unit as printed: `m/s2` as `m/s²`, `N.s/m` as `N·s/m`.
pub(super) fn unit(u: &str) -> String {
    u.replace("s2", "s²").replace('.', "·")
}

/// A panel title: the output's name and what it is, cut to fit the panel.
fn panel_title(name: &str, label: &str) -> String {
    const FIT: usize = 52;
    let full = if label == name {
        name.to_string()
    } else {
        format!("{name}: {label}")
    };
    if full.chars().count() <= FIT {
        return full;
    }
    let cut: String = full.chars().take(FIT - 1).collect();
    let cut = match cut.rfind(' ') {
        Some(i) if i > name.len() + 2 => cut[..i].to_string(),
        _ => cut,
    };
    format!("{}…", cut.trim_end_matches([',', ' ']))
}

/// Panels of time histories, two columns, passive against optimum; only `names` that the
/// traces hold.
/// `passive` names the passive series in the legends.
pub fn histories(
    stem: &Path,
    title: &str,
    passive: &str,
    traces: &Traces,
    names: &[String],
) -> Result<Vec<PathBuf>, String> {
    windowed(stem, title, passive, traces, names, None)
}

/// The same, with the times outside `window` (s) shaded: what a metric over the window leaves
/// out.
pub fn windowed(
    stem: &Path,
    title: &str,
    passive: &str,
    traces: &Traces,
    names: &[String],
    window: Option<(f64, f64)>,
) -> Result<Vec<PathBuf>, String> {
    labelled(stem, title, (passive, "optimum"), traces, names, window, 2)
}

/// [`windowed`] with both series named, `labels` (passive, optimum), e.g. ("measured",
/// "fitted") for a fit, whose measurement takes the passive series' place, and `across`
/// panels a row (1 or 2).
pub fn labelled(
    stem: &Path,
    title: &str,
    labels: (&str, &str),
    traces: &Traces,
    names: &[String],
    window: Option<(f64, f64)>,
    across: usize,
) -> Result<Vec<PathBuf>, String> {
    let cols: Vec<usize> = names
        .iter()
        .filter_map(|n| traces.names.iter().position(|m| m == n))
        .collect();
    if cols.is_empty() {
        return Ok(vec![]);
    }
    let across = across.clamp(1, 2);
    let rows = cols.len().div_ceil(across) as u32;
    render!(
        stem,
        (1100, 90 + 260 * rows),
        draw_histories(title, labels, traces, &cols, window, across)
    )
}

fn draw_histories<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    (passive, optimum): (&str, &str),
    tr: &Traces,
    cols: &[usize],
    window: Option<(f64, f64)>,
    across: usize,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(title, (FONT, 26).into_font().style(FontStyle::Bold))?;
    let rows = cols.len().div_ceil(across);
    let panels = root.split_evenly((rows, across));
    let t_end = *tr.t.last().unwrap_or(&1.0);
    let t_start = tr.t.first().copied().unwrap_or(0.0).min(t_end);
    let t_end = if t_end > t_start {
        t_end
    } else {
        t_start + 1.0
    };
    let shade = style::rgb(style::OUTSIDE);
    let (passive_c, optimum_c) = (style::PASSIVE.rgb(), style::OPTIMUM.rgb());
    for (p, &j) in panels.iter().zip(cols) {
        let name = &tr.names[j];
        let series: Vec<(&str, RGBColor, &Vec<f64>)> = tr
            .passive
            .as_ref()
            .map(|c| (passive, passive_c, &c[j]))
            .into_iter()
            .chain([(optimum, optimum_c, &tr.optimum[j])])
            .collect();
        let lo = series
            .iter()
            .flat_map(|s| s.2.iter())
            .fold(0.0f64, |m, v| m.min(*v));
        let hi = series
            .iter()
            .flat_map(|s| s.2.iter())
            .fold(0.0f64, |m, v| m.max(*v));
        let span = if hi > lo { hi - lo } else { 1.0 };
        // Headroom above the curves for the legend.
        let (y0, y1) = (lo - 0.05 * span, hi + 0.4 * span);
        let mut chart = ChartBuilder::on(p)
            .caption(panel_title(name, &tr.labels[j]), (FONT, 19))
            .margin(8)
            .x_label_area_size(38)
            .y_label_area_size(70)
            .build_cartesian_2d(t_start..t_end, y0..y1)?;
        if let Some((from, to)) = window {
            let outside: Vec<(f64, f64)> = [(t_start, from), (to, t_end)]
                .into_iter()
                .filter(|(a, b)| b > a)
                .collect();
            if !outside.is_empty() {
                chart
                    .draw_series(
                        outside
                            .into_iter()
                            .map(|(a, b)| Rectangle::new([(a, y0), (b, y1)], shade.filled())),
                    )?
                    .label("outside the window")
                    .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], shade.filled()));
            }
        }
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(if tr.units[j].is_empty() {
                name.clone()
            } else {
                format!("{name} ({})", unit(&tr.units[j]))
            })
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .x_labels(11)
            .y_labels(7)
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(225, 225, 225))
            .draw()?;
        // One column of the plot a pixel wide: each keeps its samples' lowest and highest
        // (a min/max envelope), so the curve is the same in the SVG and the PNG and every
        // peak stays. Dense curves are drawn 1 px wide: plotters' bitmap backend draws wider
        // lines as polygons whose joins overshoot at the envelope's hairpins, far outside
        // the axes.
        let columns = (chart.plotting_area().get_pixel_range().0.len()).max(1);
        let dense = tr.t.len() > columns;
        let width = if dense { 1 } else { 2 };
        for (lbl, color, values) in &series {
            chart
                .draw_series(LineSeries::new(
                    envelope(&tr.t, values, columns),
                    color.stroke_width(width),
                ))?
                .label(*lbl)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()?;
    }
    Ok(())
}

/// At most `2·buckets` points that keep each bucket's lowest and highest sample, in time
/// order: the curve drawn is the same at a panel's resolution, and every peak stays.
pub(super) fn envelope(t: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let per = y.len().div_ceil(buckets).max(1);
    let mut out = Vec::with_capacity(2 * buckets);
    for (ts, ys) in t.chunks(per).zip(y.chunks(per)) {
        let (mut lo, mut hi) = (0, 0);
        for (i, v) in ys.iter().enumerate() {
            if *v < ys[lo] {
                lo = i;
            }
            if *v > ys[hi] {
                hi = i;
            }
        }
        for i in if lo <= hi { [lo, hi] } else { [hi, lo] } {
            out.push((ts[i], ys[i]));
        }
    }
    out
}

/// Best and mean objective per generation, on a log scale.
/// `unit`: the objective's, as an axis shows it ("" for none).
pub fn convergence(
    stem: &Path,
    title: &str,
    unit: &str,
    records: &[Record],
) -> Result<Vec<PathBuf>, String> {
    if records.is_empty() {
        return Ok(vec![]);
    }
    render!(stem, (1000, 560), draw_convergence(title, unit, records))
}

fn draw_convergence<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    unit: &str,
    records: &[Record],
) -> Drawn
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let optimum = style::OPTIMUM.rgb();
    let finite = |v: f64| v.is_finite() && v > 0.0;
    let values: Vec<f64> = records
        .iter()
        .flat_map(|r| [r.best, r.mean])
        .filter(|v| finite(*v))
        .collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(0.0, f64::max);
    let (lo, hi) = if lo < hi {
        (lo / 1.2, hi * 1.2)
    } else {
        (lo / 2.0, lo * 2.0)
    };
    let last = records.last().unwrap().generation.max(1);
    let ticks = log_ticks(lo, hi);
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 24).into_font().style(FontStyle::Bold))
        .margin(14)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(0..last, (lo..hi).log_scale().with_key_points(ticks))?;
    chart
        .configure_mesh()
        .x_desc("generation")
        .y_desc(format!("objective{unit}, log scale"))
        .y_label_formatter(&|v| tick(*v))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()?;
    let line = |pick: fn(&Record) -> f64| {
        records
            .iter()
            .filter(move |r| finite(pick(r)))
            .map(move |r| (r.generation, pick(r)))
    };
    chart
        .draw_series(LineSeries::new(
            line(|r| r.mean),
            RGBColor(150, 150, 150).stroke_width(2),
        ))?
        .label("population mean")
        .legend(|(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 24, y)],
                RGBColor(150, 150, 150).stroke_width(3),
            )
        });
    chart
        .draw_series(LineSeries::new(line(|r| r.best), optimum.stroke_width(3)))?
        .label("best")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], optimum.stroke_width(3)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()?;
    Ok(())
}

/// A marked design of the objective map or the front, drawn as its [`Role`] says.
pub struct Mark {
    pub label: String,
    pub at: (f64, f64),
    pub role: Role,
}

/// Draws each mark in its role's shape and colour, with its legend entry.
fn draw_marks<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<DB, Cartesian2d<X, Y>>,
    marks: &[Mark],
) -> Drawn
where
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for m in marks {
        let c = m.role.marker_rgb();
        let s = match m.role.shape {
            Shape::Cross => chart
                .draw_series(std::iter::once(Cross::new(m.at, 11, c.stroke_width(4))))?
                .legend(move |(x, y)| Cross::new((x + 10, y), 7, c.stroke_width(3))),
            Shape::Circle => chart
                .draw_series(std::iter::once(Circle::new(m.at, 10, c.stroke_width(3))))?
                .legend(move |(x, y)| Circle::new((x + 10, y), 7, c.stroke_width(3))),
            Shape::Triangle => chart
                .draw_series(std::iter::once(TriangleMarker::new(m.at, 11, c.filled())))?
                .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 7, c.filled())),
        };
        s.label(m.label.clone());
    }
    Ok(())
}

/// Ticks for a log axis from `lo` to `hi` that always include labelled values: the 1-2-5
/// steps of each decade, all nine digits when that gives fewer than three, and evenly spaced
/// ticks when the span is narrower still.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let within = |mult: &[f64]| -> Vec<f64> {
        let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        (e0..=e1)
            .flat_map(|e| mult.iter().map(move |m| m * 10f64.powi(e)))
            .filter(|v| *v >= lo && *v <= hi)
            .collect()
    };
    for mult in [
        &[1.0][..],
        &[1.0, 2.0, 5.0],
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
    ] {
        let t = within(mult);
        if t.len() >= 3 {
            return t;
        }
    }
    // Less than a digit's step: a nice linear step.
    let raw = (hi - lo) / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(raw);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick's label: four significant digits at most, no trailing zeros.
fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&e) {
        return format!("{v:.2e}");
    }
    let s = format!("{v:.*}", (3 - e).max(0) as usize);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The objective over the grid (log colour scale), the bounds, and the marks.
pub fn objective_map(
    stem: &Path,
    title: &str,
    heat: &HeatMap,
    marks: &[Mark],
) -> Result<Vec<PathBuf>, String> {
    render!(stem, (1000, 760), draw_map(title, heat, marks))
}

fn draw_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    h: &HeatMap,
    marks: &[Mark],
) -> Drawn
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(title, (FONT, 24).into_font().style(FontStyle::Bold))?;
    let (main, bar) = root.split_horizontally(860);
    let finite: Vec<f64> =
        h.z.iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite() && *v > 0.0)
            .collect();
    let zlo = finite.iter().copied().fold(f64::INFINITY, f64::min).ln();
    let zhi = finite.iter().copied().fold(0.0, f64::max).ln();
    let shade = |v: f64| {
        if !(v.is_finite() && v > 0.0) {
            return RGBColor(255, 255, 255);
        }
        let f = if zhi > zlo {
            (v.ln() - zlo) / (zhi - zlo)
        } else {
            0.5
        };
        ViridisRGB::get_color(f as f32)
    };
    let (dx, dy) = (h.x[1] - h.x[0], h.y[1] - h.y[0]);
    let (x0, x1) = (h.x[0] - dx / 2.0, h.x[h.x.len() - 1] + dx / 2.0);
    let (y0, y1) = (h.y[0] - dy / 2.0, h.y[h.y.len() - 1] + dy / 2.0);
    let axis = |k: usize| {
        if h.units[k].is_empty() {
            h.names[k].clone()
        } else {
            format!("{} ({})", h.names[k], unit(&h.units[k]))
        }
    };
    let mut chart = ChartBuilder::on(&main)
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(axis(0))
        .y_desc(axis(1))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .draw()?;
    chart.draw_series(h.x.iter().enumerate().flat_map(|(i, &x)| {
        let shade = &shade;
        h.y.iter().enumerate().map(move |(j, &y)| {
            Rectangle::new(
                [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
                shade(h.z[i][j]).filled(),
            )
        })
    }))?;
    // The infeasible region, shaded grey over the objective.
    if !h.feasible.is_empty() {
        let grey = RGBColor(120, 120, 120).mix(0.75);
        chart
            .draw_series(h.x.iter().enumerate().flat_map(|(i, &x)| {
                h.y.iter()
                    .enumerate()
                    .filter(move |(j, _)| !h.feasible[i][*j])
                    .map(move |(_, &y)| {
                        Rectangle::new(
                            [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
                            grey.filled(),
                        )
                    })
            }))?
            .label("infeasible (a constraint violated)")
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], grey.filled()));
    }
    let [(bx0, bx1), (by0, by1)] = h.bounds;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(bx0, by0), (bx1, by1)],
            WHITE.stroke_width(2),
        )))?
        .label("bounds")
        .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], BLACK.stroke_width(2)));
    draw_marks(&mut chart, marks)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()?;

    // Colour bar: objective on the same log scale.
    let (zmin, zmax) = (zlo.exp(), zhi.exp().max(zlo.exp() * 1.0001));
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(12)
        .margin_bottom(62)
        .margin_right(20)
        .y_label_area_size(0)
        .right_y_label_area_size(72)
        .build_cartesian_2d(
            0.0..1.0,
            (zmin..zmax)
                .log_scale()
                .with_key_points(log_ticks(zmin, zmax)),
        )?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&|v| tick(*v))
        .y_desc("objective (log scale)")
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()?;
    let steps = 120;
    cb.draw_series((0..steps).map(|i| {
        let (a, b) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
        let v0 = (zlo + a * (zhi - zlo)).exp();
        let v1 = (zlo + b * (zhi - zlo)).exp();
        Rectangle::new(
            [(0.0, v0), (1.0, v1)],
            ViridisRGB::get_color(a as f32).filled(),
        )
    }))?;
    Ok(())
}

/// The Pareto front in the first two objectives, with marked designs (passive, reference,
/// the compromise).
pub fn front(
    stem: &Path,
    title: &str,
    axes: [&str; 2],
    points: &[(f64, f64)],
    marks: &[Mark],
) -> Result<Vec<PathBuf>, String> {
    if points.is_empty() {
        return Ok(vec![]);
    }
    render!(stem, (1000, 700), draw_front(title, axes, points, marks))
}

fn draw_front<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    axes: [&str; 2],
    points: &[(f64, f64)],
    marks: &[Mark],
) -> Drawn
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let front = style::FRONT.rgb();
    let all: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .chain(marks.iter().map(|m| m.at))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let span = |f: fn(&(f64, f64)) -> f64| {
        let lo = all.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = all.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        let pad = if hi > lo { 0.06 * (hi - lo) } else { 1.0 };
        (lo - pad)..(hi + pad)
    };
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 24).into_font().style(FontStyle::Bold))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d(span(|p| p.0), span(|p| p.1))?;
    chart
        .configure_mesh()
        .x_desc(axes[0])
        .y_desc(axes[1])
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()?;
    chart
        .draw_series(points.iter().map(|&p| Circle::new(p, 4, front.filled())))?
        .label(format!("Pareto front ({} designs)", points.len()))
        .legend(move |(x, y)| Circle::new((x + 10, y), 4, front.filled()));
    draw_marks(&mut chart, marks)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()?;
    Ok(())
}
