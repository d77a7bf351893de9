//! `report.html`: the report to explore, one self-contained file (no network: the plotting
//! library, uPlot, its style sheet, the page's script and every number are inlined). The text
//! and tables are report.md's, rendered by pulldown-cmark, so both say the same; the charts
//! are drawn in the browser from the data embedded as JSON: time histories passive against
//! optimum (and reference), zoomable, every traced output selectable; the Pareto front with
//! each design on hover and its histories on a click; the objective map; the convergence.
//!
//! Histories are stored exactly at their peaks: each series is quantised to a millionth of
//! its largest |value| (so the largest sample decodes to the peak itself) and coded as
//! integers (second differences). A series longer than [`SAMPLES`] keeps each bucket's lowest and highest sample.

use super::document;
use super::style;
use crate::analysis;
use crate::atomic;
use crate::results::{Analysis, FrontTraces, Point, StudyResult, Traces};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

const UPLOT_JS: &str = include_str!("vendor/uplot/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("vendor/uplot/uPlot.min.css");
const UPLOT_VERSION: &str = include_str!("vendor/uplot/VERSION");
const PAGE_JS: &str = include_str!("html/report.js");
const PAGE_CSS: &str = include_str!("html/report.css");

/// Samples of the passive, optimum and reference histories kept whole; longer ones keep each
/// bucket's extremes (2 of every bucket, `SAMPLES` in all).
pub const SAMPLES: usize = 20_000;
/// Samples kept per history of a front design (its bucket extremes beyond).
pub const FRONT_SAMPLES: usize = 2_000;

/// Writes `DIR/report.html`; returns its path.
pub fn write(
    dir: &Path,
    title: &str,
    intro: &str,
    studies: &[(StudyResult, Analysis)],
    texts: &[(String, String)],
) -> Result<PathBuf, String> {
    let mut body = String::new();
    body.push_str(&format!("<header><h1>{}</h1>\n", escape(title)));
    body.push_str(&markdown(intro));
    if studies.len() > 1 {
        body.push_str("<nav>Studies:");
        for (r, _) in studies {
            let n = escape(&r.study.name);
            body.push_str(&format!(" <a href=\"#study-{n}\">{n}</a>"));
        }
        body.push_str("</nav>\n");
    }
    body.push_str("</header>\n");
    let mut data = vec![];
    for (i, ((r, an), (text, notes))) in studies.iter().zip(texts).enumerate() {
        body.push_str(&format!(
            "<section class=\"study\" id=\"study-{}\">\n{}<div class=\"charts\" data-study=\"{i}\"></div>\n{}</section>\n",
            escape(&r.study.name),
            markdown(text),
            markdown(notes)
        ));
        data.push(study(r, an));
    }
    let data = json!({ "style": style::table(), "studies": data });
    // Inside <script>, "</" would end the element: JSON allows "<\/" for it.
    let data = serde_json::to_string(&data)
        .map_err(|e| e.to_string())?
        .replace("</", "<\\/");
    let html = format!(
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<!-- uPlot {version} (MIT licence, (c) Leon Sorokin): https://github.com/leeoniya/uPlot -->\n\
         <style>\n{UPLOT_CSS}\n{PAGE_CSS}\n</style>\n</head>\n<body>\n{body}\
         <script id=\"report-data\" type=\"application/json\">{data}</script>\n\
         <script>\n{UPLOT_JS}\n</script>\n<script>\n{PAGE_JS}\n</script>\n</body>\n</html>\n",
        title = escape(title),
        version = UPLOT_VERSION.trim(),
    );
    let path = dir.join("report.html");
    atomic::write_bytes(&path, html.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Markdown (report.md's sections) as HTML, tables included.
fn markdown(md: &str) -> String {
    use pulldown_cmark::{html, Options, Parser};
    let mut out = String::new();
    html::push_html(&mut out, Parser::new_ext(md, Options::ENABLE_TABLES));
    out
}

/// A history as report.html stores it: `s` the step of the quantisation (a millionth of the
/// largest |value|), `d` the quantised values' second differences (small integers for a
/// smooth signal; the first two are the first value and the first difference).
fn encode(y: &[f64]) -> Value {
    let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let s = peak / 1e6;
    let (mut last, mut slope) = (0i64, 0i64);
    let d: Vec<i64> = y
        .iter()
        .map(|v| {
            let q = if s > 0.0 { (v / s).round() as i64 } else { 0 };
            let d = q - last - slope;
            slope = q - last;
            last = q;
            d
        })
        .collect();
    json!({ "s": s, "d": d })
}

/// The sample indices kept of `n` for at most `max` samples: all of them, or each bucket's
/// first and middle index (a column's extremes are placed there, see [`extremes`]).
fn kept(n: usize, max: usize) -> Option<usize> {
    (n > max).then(|| n.div_ceil(max / 2))
}

/// `y` at the kept samples: all of it, or per bucket of `per` samples its extreme that comes
/// first, then the other, so every peak stays.
fn extremes(y: &[f64], per: Option<usize>) -> Vec<f64> {
    let Some(per) = per else {
        return y.to_vec();
    };
    let mut out = Vec::with_capacity(2 * y.len().div_ceil(per));
    for b in y.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (i, v) in b.iter().enumerate() {
            if *v < b[lo] {
                lo = i;
            }
            if *v > b[hi] {
                hi = i;
            }
        }
        let (a, c) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(b[a]);
        out.push(b[c]);
    }
    out
}

fn times(t: &[f64], per: Option<usize>) -> Vec<f64> {
    match per {
        None => t.to_vec(),
        Some(per) => t.chunks(per).flat_map(|c| [c[0], c[c.len() / 2]]).collect(),
    }
}

fn histories(tr: &Traces, reference_label: Option<&str>) -> Value {
    let per = kept(tr.t.len(), SAMPLES);
    let cols =
        |c: &Vec<Vec<f64>>| -> Vec<Value> { c.iter().map(|y| encode(&extremes(y, per))).collect() };
    json!({
        "t": times(&tr.t, per),
        "bucket": per.unwrap_or(1),
        "names": tr.names,
        "units": tr.units.iter().map(|u| super::figures::unit(u)).collect::<Vec<_>>(),
        "labels": tr.labels,
        "passive": tr.passive.as_ref().map(cols),
        "optimum": cols(&tr.optimum),
        "reference": tr.reference.as_ref().map(cols),
        "reference_label": reference_label,
    })
}

fn front_histories(f: &FrontTraces) -> Value {
    let per = kept(f.t.len(), FRONT_SAMPLES);
    json!({
        "designs": f.designs,
        "t": times(&f.t, per),
        "bucket": per.unwrap_or(1),
        "names": f.names,
        "units": f.units.iter().map(|u| super::figures::unit(u)).collect::<Vec<_>>(),
        "columns": f.columns.iter().map(|d| d.iter().map(|y| encode(&extremes(y, per))).collect::<Vec<_>>()).collect::<Vec<_>>(),
    })
}

fn point(p: &Point) -> Value {
    json!({
        "params": p.params.iter().map(|n| n.value).collect::<Vec<_>>(),
        "objectives": p.objectives.iter().map(|n| n.value).collect::<Vec<_>>(),
        "objective": p.objective,
        "metrics": p.metrics.iter().map(|n| (&n.name, n.value)).collect::<Vec<_>>(),
        "constraints": p.constraints.iter().map(|c| (&c.constraint, c.value, c.margin)).collect::<Vec<_>>(),
        "feasible": p.feasible,
    })
}

fn study(r: &StudyResult, an: &Analysis) -> Value {
    let s = &r.study;
    let traces = an.histories.as_ref().map(|h| &h.traces);
    let ref_label = s.reference.as_ref().map(|x| x.label.as_str());
    let marks: Vec<Value> = [
        ("optimum", Some(&r.optimum)),
        ("passive", r.passive.as_ref()),
        ("reference", r.reference.as_ref()),
    ]
    .into_iter()
    .filter_map(|(role, p)| p.map(|p| (role, p)))
    .map(|(role, p)| {
        let label = match role {
            "optimum" if s.is_pareto() => "compromise".to_string(),
            "reference" => ref_label.unwrap_or("reference").to_string(),
            "passive" => "passive (FMU start values)".to_string(),
            other => other.to_string(),
        };
        json!({ "role": role, "label": label, "point": point(p) })
    })
    .collect();
    let front = (s.is_pareto() && !r.front.is_empty()).then(|| {
        json!({
            "axes": s.objectives().iter().map(|o| document::axis(&o.expr, traces)).collect::<Vec<_>>(),
            "objectives": s.objectives().iter().map(|o| o.to_string()).collect::<Vec<_>>(),
            "points": r.front.iter().map(point).collect::<Vec<_>>(),
            "compromise": analysis::compromise(r),
            "traced": an.histories.as_ref().and_then(|h| h.front.as_ref()).map(front_histories),
        })
    });
    let map = an.heat.as_ref().map(|h| {
        json!({
            "names": h.names,
            "units": h.units.iter().map(|u| super::figures::unit(u)).collect::<Vec<_>>(),
            "x": h.x,
            "y": h.y,
            // +inf (a failed simulation) is not JSON: null.
            "z": h.z.iter().map(|c| c.iter().map(|v| v.is_finite().then_some(*v)).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "feasible": h.feasible,
            "bounds": h.bounds,
        })
    });
    let convergence = if s.is_pareto() {
        let g = &r.pareto_records;
        json!({
            "kind": "nsga2",
            "generation": g.iter().map(|x| x.generation).collect::<Vec<_>>(),
            "hypervolume": g.iter().map(|x| x.hypervolume.is_finite().then_some(x.hypervolume)).collect::<Vec<_>>(),
            "front": g.iter().map(|x| x.front).collect::<Vec<_>>(),
            "feasible": g.iter().map(|x| x.feasible).collect::<Vec<_>>(),
        })
    } else {
        let g = &r.records;
        let fin = |v: f64| v.is_finite().then_some(v);
        json!({
            "kind": "ga",
            "generation": g.iter().map(|x| x.generation).collect::<Vec<_>>(),
            "best": g.iter().map(|x| fin(x.best)).collect::<Vec<_>>(),
            "mean": g.iter().map(|x| fin(x.mean)).collect::<Vec<_>>(),
            "feasible": (!s.constraints.is_empty()).then(|| g.iter().map(|x| x.feasible).collect::<Vec<_>>()),
        })
    };
    json!({
        "name": s.name,
        "floor": s.simulation.excitation.name(),
        "params": s.params.iter().map(|p| &p.name).collect::<Vec<_>>(),
        "param_units": s.params.iter().map(|p| traces.map(|t| t.unit(&p.name).to_string()).unwrap_or_default()).collect::<Vec<_>>(),
        "objective": s.objective.to_string(),
        "objective_axis": document::axis(&s.objective.expr, traces),
        "window": [s.simulation.window.from, s.simulation.window.to],
        "marks": marks,
        "histories": traces.map(|t| histories(t, ref_label)),
        "peaks": r.peaks,
        "front": front,
        "map": map,
        "convergence": convergence,
        "fits": an.fits.iter().map(fit).collect::<Vec<_>>(),
    })
}

/// A fit as the page draws it: measured against fitted (NaN, outside the file's times, as
/// null), and the residual.
fn fit(f: &crate::results::Fit) -> Value {
    let per = kept(f.t.len(), SAMPLES);
    let measured: Vec<Option<f64>> = extremes(&f.measured, per)
        .into_iter()
        .map(|v| v.is_finite().then_some(v))
        .collect();
    json!({
        "output": f.output,
        "data": f.data,
        "unit": super::figures::unit(&f.unit),
        "window": [f.window.0, f.window.1],
        "t": times(&f.t, per),
        "bucket": per.unwrap_or(1),
        "measured": measured,
        "fitted": encode(&extremes(&f.fitted, per)),
        "residual_rms": f.residual_rms,
        "measured_rms": f.measured_rms,
        "normalised": f.normalised(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(v: &Value) -> Vec<f64> {
        let s = v["s"].as_f64().unwrap();
        let (mut acc, mut slope) = (0i64, 0i64);
        v["d"]
            .as_array()
            .unwrap()
            .iter()
            .map(|d| {
                slope += d.as_i64().unwrap();
                acc += slope;
                acc as f64 * s
            })
            .collect()
    }

    #[test]
    fn an_encoded_history_keeps_its_peak_and_a_millionth_of_it_elsewhere() {
        let y: Vec<f64> = (0..5000)
            .map(|k| (k as f64 * 0.0137).sin() * 3.7 - 0.25 * (k as f64 * 0.2).cos())
            .collect();
        let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let back = decode(&encode(&y));
        let got = back.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!((got - peak).abs() <= 1e-15 * peak, "{got} vs {peak}");
        for (a, b) in y.iter().zip(&back) {
            assert!((a - b).abs() <= 0.5e-6 * peak + 1e-15);
        }
        assert_eq!(decode(&encode(&[0.0, 0.0])), vec![0.0, 0.0]);
    }

    #[test]
    fn bucket_extremes_keep_every_bucket_s_lowest_and_highest() {
        let y: Vec<f64> = (0..1003)
            .map(|k| ((k * 7919) % 101) as f64 - 50.0)
            .collect();
        let per = kept(y.len(), 100);
        assert_eq!(per, Some(21));
        let e = extremes(&y, per);
        let t = times(&(0..1003).map(|k| k as f64).collect::<Vec<_>>(), per);
        assert_eq!(e.len(), t.len());
        for (i, b) in y.chunks(21).enumerate() {
            let lo = b.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = b.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let (a, c) = (e[2 * i], e[2 * i + 1]);
            assert_eq!((a.min(c), a.max(c)), (lo, hi));
        }
        assert_eq!(extremes(&y, kept(y.len(), 2000)), y);
    }
}
