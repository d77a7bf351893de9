//! `report.md`: for each study, how it was made, the parameters of the optimum (and which lie
//! on a bound), the objective's metrics and weighted terms, each output's peak, the weighted
//! rms of the objective's weighted signals against the ISO 2631-1 comfort ranges (only when
//! it weights any), and the figures. For the paper's studies, its Tables 4 and 6 with ours beside them and which of
//! our numbers differ from its own and by how much.

use super::figures::{self, Mark};
use super::style;
use crate::atomic;
use crate::comfort::Reaction;
use crate::paper::{self, Published};
use crate::results::{Analysis, Named, Point, Rated, StudyResult, Traces};
use crate::study::Study;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Differences from the paper above this (%) are listed.
const NOTABLE: f64 = 5.0;

fn pct(ours: f64, theirs: f64) -> f64 {
    100.0 * (ours - theirs) / theirs
}

fn reduction(before: f64, after: f64) -> f64 {
    100.0 * (before - after) / before
}

/// The paper's outputs as it prints them: accelerations to 4 decimals, lengths to 5.
fn val(output: &str, v: f64) -> String {
    if output.starts_with('a') {
        format!("{v:.4}")
    } else {
        format!("{v:.5}")
    }
}

/// Five significant digits, in exponent form when very small or large.
fn sig(v: f64) -> String {
    digits(v, 5)
}

/// `n` significant digits, in exponent form when very small or large.
fn digits(v: f64, n: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if !(-5..9).contains(&e) {
        format!("{v:.*e}", (n - 1) as usize)
    } else {
        format!("{v:.*}", (n - 1 - e).max(0) as usize)
    }
}

fn opt(v: Option<String>) -> String {
    v.unwrap_or_else(|| "-".into())
}

fn find(list: &[Named], name: &str) -> Option<f64> {
    list.iter().find(|n| n.name == name).map(|n| n.value)
}

/// Writes the figures of every study and `DIR/report.md`, each file atomically; returns the
/// files written.
pub fn write_report(
    dir: &Path,
    studies: &[(StudyResult, Analysis)],
    command: &str,
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut written = vec![];
    let mut md = String::new();
    let papers = studies
        .iter()
        .all(|(r, _)| paper::published(&r.study).is_some());
    if papers {
        writeln!(md, "# Seat suspension optimisation report\n").unwrap();
    } else {
        writeln!(md, "# Optimisation report\n").unwrap();
    }
    let title = md.trim_start_matches("# ").trim().to_string();
    let mut intro = format!("Made by `{command}`.\n\n");
    if let Some((r, _)) = studies.first() {
        writeln!(
            intro,
            "FMU: `{}` (model `{}`, GUID `{}`).\n",
            r.fmu.path, r.fmu.model_name, r.fmu.guid
        )
        .unwrap();
    }
    md.push_str(&intro);
    writeln!(
        md,
        "The same report to explore (zoom, hover, pick designs of a front): [report.html](report.html), one file that opens offline in any current browser.\n"
    )
    .unwrap();
    let texts: Vec<(String, String)> = studies.iter().map(|(r, an)| study_text(r, an)).collect();
    for ((r, an), text) in studies.iter().zip(&texts) {
        written.extend(study(dir, &mut md, r, an, text)?);
    }
    let path = dir.join("report.md");
    atomic::write_bytes(&path, md.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))?;
    written.push(path);
    written.push(super::html::write(dir, &title, &intro, studies, &texts)?);
    Ok(written)
}

/// How the study was set up and run, as `report.md`'s list gives it (and report.html's).
pub(super) fn setup(r: &StudyResult) -> Vec<String> {
    let s = &r.study;
    let mut out = vec![format!("floor: {}", s.simulation.excitation.describe())];
    out.push(window(s));
    for (i, o) in s.objectives().iter().enumerate() {
        if s.is_pareto() {
            out.push(format!("objective {}: `{o}`", i + 1));
        } else {
            out.push(format!("objective: `{o}`"));
        }
    }
    for c in &s.constraints {
        out.push(format!("subject to: `{c}`"));
    }
    let bounds: Vec<String> = s
        .params
        .iter()
        .map(|p| format!("`{}` in [{}, {}]", p.name, p.lo, p.hi))
        .collect();
    out.push(format!("parameters: {}", bounds.join(", ")));
    out.push(algorithm(s));
    out.push(format!(
        "run: {} after {} generations; {} candidates, {} simulations, {} failed; {:.2} s on {} threads",
        r.termination, r.generations, r.evaluations, r.simulations, r.failures, r.time, r.threads
    ));
    out
}

/// The simulated time and the metrics' window, as run.
pub(super) fn window(s: &Study) -> String {
    let w = &s.simulation.window;
    format!(
        "simulated 0 to {} s, communication step {} s; metrics over {} to {} s",
        s.simulation.stop_time, s.step, w.from, w.to
    )
}

/// The algorithm's settings: NSGA-II's for several objectives, else the GA's.
pub(super) fn algorithm(s: &Study) -> String {
    let g = &s.ga;
    match &s.nsga2 {
        Some(ops) => format!(
            "NSGA-II: population {}, {} generations, SBX crossover (eta {}, probability {}), polynomial mutation (eta {}, probability {}); seed {}",
            g.population,
            g.generations,
            ops.crossover_eta,
            ops.crossover_probability,
            ops.mutation_eta,
            ops.mutation_probability
                .map_or(format!("1/{}", s.params.len()), |p| p.to_string()),
            s.seed
        ),
        None => format!(
            "GA: population {}, {} generations, elite {}, crossover fraction {} (heuristic, ratio {}), uniform mutation rate {}, stall {} generations at {:e}; seed {}",
            g.population, g.generations, g.elite, g.crossover_fraction, g.crossover_ratio, g.mutation_rate, g.stall_generations, g.tolerance, s.seed
        ),
    }
}

/// Histories longer than this many samples get a second figure about their largest peak.
const LONG: usize = 2000;

/// For a long history: a window (from, to, s) a tenth of its length about the largest |value|
/// of `names[0]` (passive or optimum, whichever is larger), and that peak's time.
fn largest_peak(tr: &Traces, names: &[String]) -> Option<(f64, f64, f64)> {
    if tr.t.len() <= LONG {
        return None;
    }
    let j = tr.names.iter().position(|n| Some(n) == names.first())?;
    let cols = tr.passive.iter().map(|p| &p[j]).chain([&tr.optimum[j]]);
    let (mut k, mut best) = (0, -1.0);
    for c in cols {
        for (i, v) in c.iter().enumerate() {
            if v.abs() > best {
                (k, best) = (i, v.abs());
            }
        }
    }
    let (t0, t1) = (tr.t[0], tr.t[tr.t.len() - 1]);
    let half = (t1 - t0) / 20.0;
    let at = tr.t[k];
    let from = (at - half).max(t0);
    let to = (from + 2.0 * half).min(t1);
    Some((to - 2.0 * half).max(t0)).map(|from| (from, to, at))
}

/// An expression as an axis title, with its unit from the model description (as the traced
/// outputs carry it): `rms(wk(a1)) (m/s²)`; "(mixed units)" for terms of several units.
pub(super) fn axis(e: &crate::expr::Expr, traces: Option<&Traces>) -> String {
    format!("{e}{}", axis_unit(e, traces))
}

/// An expression's unit as an axis title ends: " (m/s²)", " (ratio)", " (mixed units)".
pub(super) fn axis_unit(e: &crate::expr::Expr, traces: Option<&Traces>) -> String {
    let unit = |n: &str| traces.map(|t| t.unit(n).to_string()).unwrap_or_default();
    match crate::analysis::unit_of(&e.root, &unit) {
        Some(u) if u == "1" => " (ratio)".into(),
        Some(u) => format!(" ({})", figures::unit(&u)),
        None => " (mixed units)".into(),
    }
}

/// " (infeasible)" for a point that violates a constraint, for labels and table heads.
pub(super) fn infeasible(p: &Point) -> &'static str {
    if p.feasible {
        ""
    } else {
        " (infeasible)"
    }
}

/// A study's text sections in Markdown (its heading, set-up, tables), and the notes after
/// its figures (differences from the paper, outputs left out).
pub(super) fn study_text(r: &StudyResult, an: &Analysis) -> (String, String) {
    let mut md = String::new();
    let differences = sections(&mut md, r, an);
    let mut notes = String::new();
    if let Some(pb) = paper::published(&r.study) {
        paper_differences(&mut notes, r, pb, differences);
    }
    // Outputs the figures would show but the FMU lacks.
    if let Some(h) = an.histories.as_ref().filter(|h| !h.missing.is_empty()) {
        writeln!(
            notes,
            "The FMU has no output {}, so the figures and tables leave them out.\n",
            h.missing.join(", ")
        )
        .unwrap();
    }
    if let Some(h) = an.histories.as_ref().filter(|h| h.untraced > 0) {
        writeln!(
            notes,
            "The FMU has {} more outputs, not traced: the tables and figures show the first {}.\n",
            h.untraced,
            h.traces.names.len()
        )
        .unwrap();
    }
    (md, notes)
}

fn study(
    dir: &Path,
    md: &mut String,
    r: &StudyResult,
    an: &Analysis,
    text: &(String, String),
) -> Result<Vec<PathBuf>, String> {
    md.push_str(&text.0);
    let files = figures(dir, md, r, an)?;
    md.push_str(&text.1);
    Ok(files)
}

/// The heading, set-up and tables; returns the notable differences from the paper.
fn sections(md: &mut String, r: &StudyResult, an: &Analysis) -> Vec<String> {
    let s = &r.study;
    let published = paper::published(s);
    writeln!(md, "## Study `{}`\n", s.name).unwrap();
    for line in setup(r) {
        writeln!(md, "- {line}").unwrap();
    }
    writeln!(md).unwrap();

    match published {
        Some(pb) => paper_settings(md, r, pb),
        None => settings(md, r),
    }
    if !r.on_bounds.is_empty() {
        writeln!(
            md,
            "On a bound (the search would have gone further if the bounds allowed):\n"
        )
        .unwrap();
        for b in &r.on_bounds {
            writeln!(md, "- {b}").unwrap();
        }
        writeln!(md).unwrap();
    }
    objective(md, r);
    constraints(md, r);
    front(md, r);
    let labels = an.histories.as_ref().map(|h| &h.traces);
    let label = |o: &str| labels.map(|t| t.label(o).to_string()).unwrap_or_default();
    let mut differences = vec![];
    if !r.peaks.is_empty() {
        match published {
            Some(_) => paper_peaks(md, r, &label, &mut differences),
            None => peaks(md, r, an),
        }
    }
    if !s.objective.expr.weighted_signals().is_empty() {
        comfort(md, r, an);
    }
    fits(md, an);
    differences
}

/// The fits to measured data: each residual's rms, as it is and over the measurement's.
fn fits(md: &mut String, an: &Analysis) {
    if an.fits.is_empty() {
        return;
    }
    writeln!(
        md,
        "### Fit to the measured data
"
    )
    .unwrap();
    writeln!(
        md,
        "The fitted design's simulated signal against the measurement (interpolated linearly onto the communication points): the residual `fitted − measured`, its rms over the window (trapezoidal rule, as the metric `rms`) and that over the measurement's rms.
"
    )
    .unwrap();
    writeln!(
        md,
        "| simulated | measured | window (s) | residual rms | measured rms | residual / measured rms |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---|---|---|").unwrap();
    for f in &an.fits {
        let u = figures::unit(&f.unit);
        let u = if u.is_empty() { u } else { format!(" {u}") };
        writeln!(
            md,
            "| `{}` | `{}` | {} to {} | {}{u} | {}{u} | {} ({:.3} %) |",
            f.output,
            f.data,
            f.window.0,
            f.window.1,
            digits(f.residual_rms, 7),
            digits(f.measured_rms, 7),
            digits(f.normalised(), 7),
            100.0 * f.normalised()
        )
        .unwrap();
    }
    writeln!(md).unwrap();
}

/// The figures, written beside report.md and embedded in it; returns the files written.
fn figures(
    dir: &Path,
    md: &mut String,
    r: &StudyResult,
    an: &Analysis,
) -> Result<Vec<PathBuf>, String> {
    let s = &r.study;
    let name = &s.name;
    let published = paper::published(s);
    let mut files = vec![];
    let stem = |what: &str| dir.join(format!("{name}-{what}"));
    let mut figure = |md: &mut String, paths: Vec<PathBuf>, caption: &str| {
        if let [svg, png] = &paths[..] {
            let f = |p: &PathBuf| p.file_name().unwrap().to_string_lossy().into_owned();
            writeln!(
                md,
                "![{caption}]({})\n\n*{caption}* ([SVG]({}))\n",
                f(png),
                f(svg)
            )
            .unwrap();
        }
        files.extend(paths);
    };
    writeln!(md, "### Figures\n").unwrap();
    let floor = s.simulation.excitation.name();
    let (passive, against) = if published.is_some() {
        ("passive seat", "passive seat against optimum")
    } else {
        ("passive (FMU start values)", "passive against optimum")
    };
    if let Some(h) = &an.histories {
        for (i, group) in h.groups.iter().enumerate() {
            let drawn = figures::histories(
                &stem(&group.stem),
                &format!("{}, {floor} floor: {against}", group.title),
                passive,
                &h.traces,
                &group.names,
            )?;
            figure(md, drawn, &group.caption);
            let zoom = published
                .is_none()
                .then(|| largest_peak(&h.traces, &group.names));
            if let Some((from, to, at)) = zoom.flatten() {
                // A long history is a band at a page's width: the largest peak drawn large.
                let zoom = figures::histories(
                    &stem(&format!("{}-peak", group.stem)),
                    &format!("{}, {floor} floor, {from:.3} to {to:.3} s", group.title),
                    passive,
                    &h.traces.between(from, to),
                    &group.names,
                )?;
                figure(
                    md,
                    zoom,
                    &format!("The same from {from:.3} to {to:.3} s, about the largest peak of `{}` (at {at:.3} s)", group.names[0]),
                );
            }
            if i == 0 && matches!(floor, "step" | "hump") && s.simulation.stop_time > 0.5 {
                // A transient: the first half second, where the peaks are, drawn large.
                let start = figures::histories(
                    &stem(&format!("{}-start", group.stem)),
                    &format!("{}, {floor} floor, first 0.5 s", group.title),
                    passive,
                    &h.traces.until(0.5),
                    &group.names,
                )?;
                figure(
                    md,
                    start,
                    &format!("The same over the first 0.5 s of the {floor}"),
                );
            }
        }
    } else {
        writeln!(
            md,
            "The time histories could not be simulated, so they are not drawn.\n"
        )
        .unwrap();
    }
    if let Some(w) = an.histories.as_ref().and_then(|h| h.weighted.as_ref()) {
        let drawn = figures::windowed(
            &stem("comfort"),
            &format!("The objective's weighted signals, {floor} floor: {against}"),
            passive,
            &w.traces,
            &w.traces.names,
            Some((s.simulation.window.from, s.simulation.window.to)),
        )?;
        figure(
            md,
            drawn,
            &format!(
                "Each weighted signal of the objective as it is (left) and weighted (right), {floor} floor; the weighted rms is over {} to {} s (times outside it shaded)",
                s.simulation.window.from, s.simulation.window.to
            ),
        );
    }
    for (i, f) in an.fits.iter().enumerate() {
        let traces = Traces {
            t: f.t.clone(),
            names: vec![f.output.clone()],
            units: vec![f.unit.clone()],
            labels: vec![format!("fitted to {}", f.data)],
            passive: Some(vec![f.measured.clone()]),
            optimum: vec![f.fitted.clone()],
            reference: None,
        };
        // Where the file has samples (it may start after 0 or end before the stop time).
        let have: Vec<usize> = (0..f.t.len())
            .filter(|&k| f.measured[k].is_finite())
            .collect();
        let traces = match (have.first(), have.last()) {
            (Some(&a), Some(&b)) => traces.between(f.t[a], f.t[b]),
            _ => continue,
        };
        let drawn = figures::labelled(
            &stem(&if an.fits.len() == 1 {
                "fit".to_string()
            } else {
                format!("fit-{}", i + 1)
            }),
            &format!("{} measured against fitted, {floor} floor", f.output),
            (&format!("measured ({})", f.data), "fitted (optimum)"),
            &traces,
            &traces.names,
            Some(f.window),
            1,
        )?;
        figure(
            md,
            drawn,
            &format!(
                "`{}` of the fitted design against the measurement `{}`; residual rms {} over {} to {} s ({:.3} % of the measurement's), times outside the window shaded",
                f.output,
                f.data,
                digits(f.residual_rms, 5),
                f.window.0,
                f.window.1,
                100.0 * f.normalised()
            ),
        );
    }
    let traces = an.histories.as_ref().map(|h| &h.traces);
    let unit = axis_unit(&s.objective.expr, traces);
    let conv = figures::convergence(
        &stem("convergence"),
        &format!("GA convergence, {floor} floor"),
        &unit,
        &r.records,
    )?;
    figure(md, conv, "Best and mean objective per generation");
    if s.is_pareto() && !r.front.is_empty() {
        let objectives = s.objectives();
        let two = |p: &Point| {
            (p.objectives.len() >= 2).then(|| (p.objectives[0].value, p.objectives[1].value))
        };
        let points: Vec<(f64, f64)> = r.front.iter().filter_map(two).collect();
        let mut marks = vec![];
        if let Some(at) = two(&r.optimum) {
            marks.push(Mark {
                label: "compromise (shown as the optimum)".into(),
                at,
                role: style::OPTIMUM,
            });
        }
        if let Some(p) = &r.passive {
            if let Some(at) = two(p) {
                marks.push(Mark {
                    label: format!("{passive}{}", infeasible(p)),
                    at,
                    role: style::PASSIVE,
                });
            }
        }
        if let (Some(p), Some(rf)) = (&r.reference, &s.reference) {
            if let Some(at) = two(p) {
                marks.push(Mark {
                    label: format!("{}{}", rf.label, infeasible(p)),
                    at,
                    role: style::REFERENCE,
                });
            }
        }
        let (a, b) = (objectives[0].to_string(), objectives[1].to_string());
        let traces = an.histories.as_ref().map(|h| &h.traces);
        let (ax, bx) = (
            axis(&objectives[0].expr, traces),
            axis(&objectives[1].expr, traces),
        );
        let drawn = figures::front(
            &stem("front"),
            &format!("Pareto front, {floor} floor"),
            [&ax, &bx],
            &points,
            &marks,
        )?;
        figure(
            md,
            drawn,
            &format!("The feasible non-dominated designs found, in `{a}` and `{b}`"),
        );
    }
    if let Some(heat) = &an.heat {
        let at = |p: &Point| (p.params[0].value, p.params[1].value);
        let mut marks = vec![Mark {
            label: format!(
                "optimum found ({:.1}, {:.1})",
                r.optimum.params[0].value, r.optimum.params[1].value
            ),
            at: at(&r.optimum),
            role: style::OPTIMUM,
        }];
        if let (Some(p), Some(rf)) = (&r.reference, &s.reference) {
            let (x, y) = at(p);
            let label = match published {
                Some(_) => "paper's optimum",
                None => rf.label.as_str(),
            };
            marks.push(Mark {
                label: format!("{label} ({x}, {y}){}", infeasible(p)),
                at: (x, y),
                role: style::REFERENCE,
            });
        }
        if let Some(p) = &r.passive {
            let (x, y) = at(p);
            marks.push(Mark {
                label: format!("{passive} ({x}, {y}){}", infeasible(p)),
                at: (x, y),
                role: style::PASSIVE,
            });
        }
        let map = figures::objective_map(
            &stem("objective-map"),
            &format!(
                "Objective over ({}, {}), {floor} floor",
                heat.names[0], heat.names[1]
            ),
            heat,
            &marks,
        )?;
        let shaded = if heat.feasible.is_empty() {
            ""
        } else {
            "; grey where a constraint is violated"
        };
        figure(md, map, &format!("The objective on a {}×{} grid, computed with the FMU; the white frame is the bounds{shaded}", heat.x.len(), heat.y.len()));
    }
    if let Some(fr) = &an.frequency {
        let drawn = super::frequency::frequency_response(&stem("frequency-response"), fr)?;
        figure(md, drawn, &super::frequency::caption(fr));
    }

    Ok(files)
}

/// The optimised parameters, start values against optimum.
fn settings(md: &mut String, r: &StudyResult) {
    writeln!(md, "### Parameters\n").unwrap();
    writeln!(
        md,
        "| parameter | FMU start value | optimum | lower bound | upper bound |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---|---|").unwrap();
    for (i, p) in r.study.params.iter().enumerate() {
        let passive = opt(r.passive.as_ref().map(|x| format!("{}", x.params[i].value)));
        writeln!(
            md,
            "| `{}` | {passive} | {} | {} | {} |",
            p.name,
            digits(r.optimum.params[i].value, 7),
            p.lo,
            p.hi
        )
        .unwrap();
    }
    writeln!(md).unwrap();
}

/// The paper's Table 4: the seat settings, ours beside its own.
fn paper_settings(md: &mut String, r: &StudyResult, pb: &Published) {
    writeln!(md, "### Seat settings (the paper's Table 4)\n").unwrap();
    writeln!(
        md,
        "| setting | currently used | our optimum | paper's GA optimum | ours − paper |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---|---|").unwrap();
    for (i, p) in r.study.params.iter().enumerate() {
        let ours = r.optimum.params[i].value;
        let passive = opt(r.passive.as_ref().map(|x| format!("{}", x.params[i].value)));
        let theirs = pb.setting(&p.name).map(|s| s.1).unwrap_or(f64::NAN);
        writeln!(
            md,
            "| `{}` | {passive} | {ours:.1} | {theirs} | {:+.2} % |",
            p.name,
            pct(ours, theirs)
        )
        .unwrap();
    }
    let obj_passive = opt(r.passive.as_ref().map(|p| format!("{:.4}", p.objective)));
    let obj_paper = opt(r.reference.as_ref().map(|p| format!("{:.4}", p.objective)));
    writeln!(
        md,
        "| objective (our model) | {obj_passive} | {:.4} | {obj_paper} | {} |\n",
        r.optimum.objective,
        r.reference
            .as_ref()
            .map(|p| format!("{:+.2} %", pct(r.optimum.objective, p.objective)))
            .unwrap_or_default()
    )
    .unwrap();
}

/// The objective: each metric's raw value, then the terms weighted and their sum.
fn objective(md: &mut String, r: &StudyResult) {
    let reference = r.reference.as_ref();
    let at = match (&r.study.reference, paper::published(&r.study)) {
        (_, Some(_)) => "at the paper's optimum".to_string(),
        (Some(rf), None) => format!("at {}", rf.label),
        (None, None) => String::new(),
    };
    let passive = r.passive.as_ref();
    writeln!(md, "### Objective\n").unwrap();
    writeln!(md, "Each metric's raw value:\n").unwrap();
    let pas_head = format!("passive{}", passive.map_or("", infeasible));
    let ref_head = format!("{at}{}", reference.map_or("", infeasible));
    write!(
        md,
        "| metric | {pas_head} | optimum{} | reduction |",
        infeasible(&r.optimum)
    )
    .unwrap();
    if reference.is_some() {
        write!(md, " {ref_head} |").unwrap();
    }
    writeln!(md).unwrap();
    writeln!(
        md,
        "|---|---|---|---|{}",
        if reference.is_some() { "---|" } else { "" }
    )
    .unwrap();
    for m in &r.optimum.metrics {
        let pas = passive.and_then(|p| find(&p.metrics, &m.name));
        write!(
            md,
            "| `{}` | {} | {} | {} |",
            m.name,
            opt(pas.map(sig)),
            sig(m.value),
            opt(pas.map(|a| format!("{:.2} %", reduction(a, m.value))))
        )
        .unwrap();
        if let Some(rf) = reference {
            write!(md, " {} |", opt(find(&rf.metrics, &m.name).map(sig))).unwrap();
        }
        writeln!(md).unwrap();
    }
    writeln!(
        md,
        "\nThe terms, weighted (weight × value), and their sum, the objective:\n"
    )
    .unwrap();
    write!(md, "| term | weighted, {pas_head} | weighted, optimum |").unwrap();
    if reference.is_some() {
        write!(md, " weighted, {ref_head} |").unwrap();
    }
    writeln!(md).unwrap();
    writeln!(
        md,
        "|---|---|---|{}",
        if reference.is_some() { "---|" } else { "" }
    )
    .unwrap();
    for t in &r.optimum.terms {
        write!(
            md,
            "| `{}` | {} | {} |",
            t.name,
            opt(passive.and_then(|p| find(&p.terms, &t.name)).map(sig)),
            sig(t.value)
        )
        .unwrap();
        if let Some(rf) = reference {
            write!(md, " {} |", opt(find(&rf.terms, &t.name).map(sig))).unwrap();
        }
        writeln!(md).unwrap();
    }
    write!(
        md,
        "| objective | {} | {} |",
        opt(passive.map(|p| sig(p.objective))),
        sig(r.optimum.objective)
    )
    .unwrap();
    if let Some(rf) = reference {
        write!(md, " {} |", sig(rf.objective)).unwrap();
    }
    writeln!(md, "\n").unwrap();
}

/// Every traced output's peak, passive against optimum.
fn peaks(md: &mut String, r: &StudyResult, an: &Analysis) {
    let traces = an.histories.as_ref().map(|h| &h.traces);
    let unit = |o: &str| {
        traces
            .and_then(|t| {
                t.names
                    .iter()
                    .position(|n| n == o)
                    .map(|j| t.units[j].clone())
            })
            .unwrap_or_default()
    };
    // A `|` in a description would end its table cell.
    let label = |o: &str| {
        traces
            .map(|t| t.label(o).replace('|', "\\|"))
            .unwrap_or_default()
    };
    writeln!(md, "### Peak responses\n").unwrap();
    writeln!(
        md,
        "| output | what it is | unit | passive | optimum | reduction |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---|---|---|").unwrap();
    for p in &r.peaks {
        let o = &p.output;
        writeln!(
            md,
            "| `{o}` | {} | {} | {} | {} | {} |",
            label(o),
            unit(o),
            opt(p.passive.map(sig)),
            sig(p.optimum),
            opt(p
                .passive
                .map(|a| format!("{:.2} %", reduction(a, p.optimum))))
        )
        .unwrap();
    }
    writeln!(md).unwrap();
}

/// The weighted rms of each weighted signal over the study's window, passive against
/// optimum, with the comfort ranges of ISO 2631-1 Annex C it falls in.
fn comfort(md: &mut String, r: &StudyResult, an: &Analysis) {
    let w = &r.study.simulation.window;
    writeln!(md, "### Comfort (ISO 2631-1 Annex C)\n").unwrap();
    if r.comfort.is_empty() {
        writeln!(
            md,
            "The time histories could not be simulated, so the weighted rms values are not given.\n"
        )
        .unwrap();
        return;
    }
    let ranges: Vec<String> = Reaction::ALL
        .iter()
        .map(|x| {
            let span = match x.range() {
                (None, Some(hi)) => format!("less than {hi}"),
                (Some(lo), None) => format!("greater than {lo}"),
                (Some(lo), Some(hi)) => format!("{lo} to {hi}"),
                (None, None) => "any".into(),
            };
            format!("{span} {}", x.label())
        })
        .collect();
    writeln!(
        md,
        "The weighted rms `a_w` of each weighted signal of the objective over the study's window, {} to {} s, against the likely reactions of ISO 2631-1 Annex C (`a_w` in m/s²: {}). The ranges overlap: a value in two is given both.\n",
        w.from,
        w.to,
        ranges.join("; ")
    )
    .unwrap();
    let traces = an
        .histories
        .as_ref()
        .and_then(|h| h.weighted.as_ref())
        .map(|w| &w.traces);
    let label = |sig: &str| {
        traces
            .map(|t| t.label(sig).replace('|', "\\|"))
            .unwrap_or_default()
    };
    let reaction = |x: &Rated| {
        if x.ranges.is_empty() {
            "-".to_string()
        } else {
            x.ranges
                .iter()
                .map(|r| r.label())
                .collect::<Vec<_>>()
                .join(" / ")
        }
    };
    writeln!(
        md,
        "| signal | what it is | unit | passive a_w | passive: comfort | optimum a_w | optimum: comfort | reduction |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---|---|---|---|---|").unwrap();
    for c in &r.comfort {
        let o = &c.optimum;
        writeln!(
            md,
            "| `{}{}` | {} | {} | {} | {} | {} | {} | {} |",
            c.signal,
            if c.case.is_empty() {
                String::new()
            } else {
                format!("@{}", c.case)
            },
            label(&c.signal),
            figures::unit(&c.unit),
            opt(c.passive.as_ref().map(|p| sig(p.rms))),
            opt(c.passive.as_ref().map(reaction)),
            sig(o.rms),
            reaction(o),
            opt(c
                .passive
                .as_ref()
                .map(|p| format!("{:.2} %", reduction(p.rms, o.rms))))
        )
        .unwrap();
    }
    writeln!(md).unwrap();
    let first_case = r
        .comfort
        .first()
        .map(|c| c.case.clone())
        .unwrap_or_default();
    for c in r
        .comfort
        .iter()
        .filter(|c| c.unrated.is_some() && c.case == first_case)
    {
        writeln!(
            md,
            "- `{}`: no comfort range, as {}.",
            c.signal,
            c.unrated.as_deref().unwrap_or("")
        )
        .unwrap();
    }
    if r.comfort.iter().any(|c| c.unrated.is_some()) {
        writeln!(md).unwrap();
    }
}

/// The paper's Table 6: every segment's peak, ours beside its own; notable differences are
/// collected into `differences`.
fn paper_peaks(
    md: &mut String,
    r: &StudyResult,
    label: &dyn Fn(&str) -> String,
    differences: &mut Vec<String>,
) {
    writeln!(md, "### Peak responses (the paper's Table 6)\n").unwrap();
    writeln!(md, "| output | segment | passive | optimum | reduction | paper passive | paper GA | paper reduction | passive: ours − paper | optimum: ours − paper |").unwrap();
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|").unwrap();
    for p in &r.peaks {
        let o = &p.output;
        let red = p
            .passive
            .map(|a| format!("{:.2} %", reduction(a, p.optimum)));
        let pr = p
            .paper_passive
            .zip(p.paper_ga)
            .map(|(a, b)| format!("{:.2} %", reduction(a, b)));
        let dp = p.passive.zip(p.paper_passive).map(|(a, b)| pct(a, b));
        let dg = p.paper_ga.map(|b| pct(p.optimum, b));
        writeln!(
            md,
            "| `{o}` | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            label(o),
            opt(p.passive.map(|v| val(o, v))),
            val(o, p.optimum),
            opt(red),
            opt(p.paper_passive.map(|v| val(o, v))),
            opt(p.paper_ga.map(|v| val(o, v))),
            opt(pr),
            opt(dp.map(|d| format!("{d:+.1} %"))),
            opt(dg.map(|d| format!("{d:+.1} %")))
        )
        .unwrap();
        for (what, d, ours, theirs) in [
            ("passive", dp, p.passive, p.paper_passive),
            ("optimum", dg, Some(p.optimum), p.paper_ga),
        ] {
            if let (Some(d), Some(a), Some(b)) = (d, ours, theirs) {
                if d.abs() > NOTABLE {
                    differences.push(format!(
                        "`{o}` ({}), {what}: ours {} against the paper's {} ({d:+.1} %)",
                        label(o),
                        val(o, a),
                        val(o, b)
                    ));
                }
            }
        }
    }
    writeln!(md).unwrap();
}

/// Which of our numbers differ from the paper's by more than [`NOTABLE`].
fn paper_differences(
    md: &mut String,
    r: &StudyResult,
    pb: &Published,
    mut differences: Vec<String>,
) {
    writeln!(md, "### Where our numbers differ from the paper's\n").unwrap();
    for (i, p) in r.optimum.params.iter().enumerate() {
        if let Some((_, theirs)) = pb.setting(&p.name) {
            let d = pct(p.value, theirs);
            if d.abs() > NOTABLE {
                differences.insert(
                    0,
                    format!(
                        "optimum `{}`: ours {:.1} against the paper's {theirs} ({d:+.1} %)",
                        r.study.params[i].name, p.value
                    ),
                );
            }
        }
    }
    if differences.is_empty() {
        writeln!(md, "No number differs by more than {NOTABLE} %.\n").unwrap();
    } else {
        writeln!(md, "By more than {NOTABLE} %:\n").unwrap();
        for d in &differences {
            writeln!(md, "- {d}").unwrap();
        }
        writeln!(md).unwrap();
    }
    if let Some(p) = &r.reference {
        writeln!(
            md,
            "Our optimum's objective, {:.4}, is {:.2} % below our model's objective at the paper's optimum, {:.4}.\n",
            r.optimum.objective,
            reduction(p.objective, r.optimum.objective),
            p.objective
        )
        .unwrap();
    }
}

/// Each constraint's value and margin at the optimum, passive and reference points; a plain
/// statement when nothing feasible was found.
fn constraints(md: &mut String, r: &StudyResult) {
    let s = &r.study;
    if s.constraints.is_empty() {
        return;
    }
    writeln!(
        md,
        "### Constraints
"
    )
    .unwrap();
    if !r.optimum.feasible {
        writeln!(
            md,
            "**No feasible design was found**: no design evaluated satisfies every constraint. \
             The optimum shown is the least violating design (total normalised violation {}).\n",
            sig(r.optimum.violation)
        )
        .unwrap();
    }
    let points = r.points();
    write!(md, "| constraint |").unwrap();
    for (l, _) in &points {
        write!(md, " {l}: value | margin |").unwrap();
    }
    writeln!(md).unwrap();
    writeln!(md, "|---|{}", "---|---|".repeat(points.len())).unwrap();
    for (i, c) in s.constraints.iter().enumerate() {
        write!(md, "| `{c}` |").unwrap();
        for (_, p) in &points {
            match p.constraints.get(i) {
                Some(v) => write!(md, " {} | {} |", sig(v.value), sig(v.margin)).unwrap(),
                None => write!(md, " - | - |").unwrap(),
            }
        }
        writeln!(md).unwrap();
    }
    write!(md, "| feasible |").unwrap();
    for (_, p) in &points {
        let f = if p.feasible {
            "yes".to_string()
        } else {
            format!("no (violation {})", sig(p.violation))
        };
        write!(md, " {f} | |").unwrap();
    }
    writeln!(
        md,
        "\n\nA margin is how far the value lies inside its limit (negative: violated). The \
         violation adds each constraint's excess divided by |limit| (by 1 for a zero limit).\n"
    )
    .unwrap();
}

/// For several objectives: the front's extent and hypervolume.
fn front(md: &mut String, r: &StudyResult) {
    let s = &r.study;
    if !s.is_pareto() {
        return;
    }
    writeln!(
        md,
        "### Pareto front
"
    )
    .unwrap();
    if r.front.is_empty() {
        writeln!(
            md,
            "**No feasible design was found**, so there is no front; the optimum shown is the least violating design.\n"
        )
        .unwrap();
        return;
    }
    writeln!(
        md,
        "{} feasible non-dominated designs (all in `{}-pareto.csv`). The optimum shown in the \
         tables is the compromise design: nearest the ideal point with each objective scaled by \
         its range on the front.\n",
        r.front.len(),
        s.name
    )
    .unwrap();
    writeln!(
        md,
        "| objective | lowest on the front | highest on the front | compromise |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---|").unwrap();
    for (k, o) in s.objectives().iter().enumerate() {
        let v: Vec<f64> = r.front.iter().map(|p| p.objectives[k].value).collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let c = r
            .optimum
            .objectives
            .get(k)
            .map_or("-".into(), |n| sig(n.value));
        writeln!(md, "| `{o}` | {} | {} | {c} |", sig(lo), sig(hi)).unwrap();
    }
    if let Some(h) = &r.hypervolume {
        let refs: Vec<String> = h.reference.iter().map(|v| sig(*v)).collect();
        writeln!(
            md,
            "\nHypervolume {} against the reference point ({}); per generation in `{}-generations.csv`.\n",
            sig(h.value),
            refs.join(", "),
            s.name
        )
        .unwrap();
    } else {
        writeln!(md).unwrap();
    }
}
