//! After the GA: what the results and the report show beyond the points scored, computed
//! with the FMU: the time histories of the passive design and the optimum, each output's
//! peak, and the objective over a grid of two parameters (in parallel, on the evaluation
//! pool), and for an objective with frequency weightings each weighted signal's history
//! and its weighted rms against the ISO 2631-1 comfort ranges. Produces plain
//! [`results`](crate::results) data; renders nothing.
//!
//! Which outputs are traced: for the paper's studies the outputs of its figures (those the
//! FMU has); for any other study the objective's outputs, then every other Real output of the
//! FMU, one figure per unit. The outputs that the objective weights are always traced.

use crate::comfort::stats::Integral;
use crate::comfort::{reactions, Weighting};
use crate::engine::Engine;
use crate::evaluate::Problem;
use crate::excitation::Floor;
use crate::expr::ast::{Exc, Source};
use crate::expr::ast::{MetricKind, Node, Op};
use crate::fmu::{Causality, Fmu, Instance};
use crate::paper;
use crate::resolved::{FmuIdentity, ResolvedStudy};
use crate::results::{
    Comfort, Fit, FrontTraces, Group, HeatMap, Histories, Peak, Rated, StudyResult, Traces,
    Weighted, WeightedSignal,
};
use std::sync::Arc;

/// Panels per generic figure at most; more outputs of one unit make more figures.
const PANELS: usize = 12;

/// Outputs traced at most for a study that is not the paper's (the objective's first): the
/// histories are held in memory, two columns of every communication point per output.
pub const TRACED: usize = 48;

/// Designs of a Pareto front spread along it whose histories report.html holds, besides the
/// front's extremes and its compromise.
pub const FRONT_TRACED: usize = 20;

/// Simulates the passive design (when the study has one) and the optimum, recording the
/// outputs the report draws at every communication point.
pub fn histories(fmu: &Arc<Fmu>, r: &StudyResult) -> Result<Histories, String> {
    let study = &r.study;
    let problem = crate::resolved::problem(study, fmu.clone(), false)?;
    let md = &fmu.description;
    let has = |n: &str| md.output(n).is_ok();
    let published = paper::published(study);
    let (names, groups, missing, labels): (Vec<String>, Vec<Group>, Vec<String>, Vec<String>);
    let mut untraced = 0;
    if published.is_some() {
        let figures = paper::figures(study.simulation.excitation.name());
        let all: Vec<&str> = figures
            .iter()
            .flat_map(|f| f.outputs.iter().copied())
            .collect();
        names = all
            .iter()
            .filter(|n| has(n))
            .map(|n| n.to_string())
            .collect();
        missing = all
            .iter()
            .filter(|n| !has(n))
            .map(|n| n.to_string())
            .collect();
        labels = names
            .iter()
            .map(|n| paper::segment(n).unwrap_or(n).to_string())
            .collect();
        groups = figures
            .into_iter()
            .map(|f| Group {
                stem: f.stem.into(),
                title: f.title.into(),
                caption: f.caption,
                names: f
                    .outputs
                    .iter()
                    .filter(|n| has(n))
                    .map(|n| n.to_string())
                    .collect(),
            })
            .collect();
    } else {
        let mut all: Vec<String> = study.objective.outputs();
        for v in &md.variables {
            if v.is_real && v.causality == Causality::Output && !all.contains(&v.name) {
                all.push(v.name.clone());
            }
        }
        untraced = all
            .len()
            .saturating_sub(TRACED.max(study.objective.outputs().len()));
        all.truncate(all.len() - untraced);
        names = all;
        missing = vec![];
        labels = names.iter().map(|n| description(fmu, n)).collect();
        groups = by_unit(
            &names,
            &units(fmu, &names),
            study.simulation.excitation.name(),
        );
    }
    let (mut names, mut labels) = (names, labels);
    let weighted = study.objective.expr.weighted_signals();
    for sig in &weighted {
        if let Source::Var(n) = &sig.source {
            if !names.contains(n) {
                labels.push(description(fmu, n));
                names.push(n.clone());
            }
        }
    }
    let units = units(fmu, &names);
    let mut inst = Instance::new(fmu, "analysis", false).map_err(|e| e.to_string())?;
    let x: Vec<f64> = r.optimum.params.iter().map(|p| p.value).collect();
    let optimum = problem.trace(&mut inst, &x, &names)?;
    let mut at = |p: Option<&crate::results::Point>, names: &[String]| match p {
        Some(p) => {
            inst.reset().map_err(|e| e.to_string())?;
            let x: Vec<f64> = p.params.iter().map(|p| p.value).collect();
            problem.trace(&mut inst, &x, names).map(Some)
        }
        None => Ok(None),
    };
    let passive = at(r.passive.as_ref(), &names)?;
    let reference = at(r.reference.as_ref(), &names)?;
    let f = &problem.floor;
    let t: Vec<f64> = (0..f.x.len()).map(|k| k as f64 * f.h).collect();
    // The outputs a front's trade-off is about: those of the objectives and constraints.
    let front = if study.is_pareto() && !r.front.is_empty() {
        let mut outs: Vec<String> = vec![];
        let exprs = study
            .objectives()
            .into_iter()
            .map(|o| o.expr.variables())
            .chain(study.constraints.iter().map(|c| c.expr.variables()));
        for n in exprs.flatten() {
            if !outs.contains(&n) && has(&n) {
                outs.push(n);
            }
        }
        let designs = front_designs(r);
        let mut columns = vec![];
        for &d in &designs {
            columns.push(at(Some(&r.front[d]), &outs)?.unwrap_or_default());
        }
        Some(FrontTraces {
            designs,
            t: t.clone(),
            units: self::units(fmu, &outs),
            names: outs,
            columns,
        })
    } else {
        None
    };
    let traces = Traces {
        t,
        names,
        units,
        labels,
        passive,
        optimum,
        reference,
    };
    let weighted = (!weighted.is_empty())
        .then(|| weigh(&weighted, &traces, f))
        .transpose()?;
    Ok(Histories {
        traces,
        groups,
        missing,
        untraced,
        weighted,
        front,
    })
}

/// Which designs of the front (indices, ascending) get histories: the lowest of each
/// objective, the compromise (the optimum shown) and [`FRONT_TRACED`] spread evenly along the
/// front in the order of the first objective.
pub fn front_designs(r: &StudyResult) -> Vec<usize> {
    let n = r.front.len();
    if n == 0 {
        return vec![];
    }
    let mut order: Vec<usize> = (0..n).collect();
    let key = |i: usize, k: usize| r.front[i].objectives.get(k).map_or(0.0, |o| o.value);
    order.sort_by(|&a, &b| key(a, 0).total_cmp(&key(b, 0)));
    let mut picked: Vec<usize> = (0..FRONT_TRACED.min(n))
        .map(|i| {
            let at = if FRONT_TRACED.min(n) > 1 {
                (i * (n - 1) + (FRONT_TRACED.min(n) - 1) / 2) / (FRONT_TRACED.min(n) - 1)
            } else {
                0
            };
            order[at]
        })
        .collect();
    let m = r.front[0].objectives.len();
    for k in 0..m {
        if let Some(best) = (0..n).min_by(|&a, &b| key(a, k).total_cmp(&key(b, k))) {
            picked.push(best);
        }
    }
    if let Some(c) = compromise(r) {
        picked.push(c);
    }
    picked.sort_unstable();
    picked.dedup();
    picked
}

/// The index of the optimum shown (the compromise) in the front, when it is on it.
pub fn compromise(r: &StudyResult) -> Option<usize> {
    let same = |p: &crate::results::Point| {
        p.params
            .iter()
            .zip(&r.optimum.params)
            .all(|(a, b)| a.value == b.value)
    };
    r.front.iter().position(same)
}

/// The unit of an expression's value from its signals' units (`unit` gives an FMU
/// variable's, "" for none): a peak, rms or MTVV keeps its signal's, a VDV of an
/// acceleration is in m/s^1.75, a crest factor has none ("1"), SEAT is in %; a weighted sum
/// of terms of one unit has it. `None` when the terms' units differ or cannot be told.
pub fn unit_of(node: &Node, unit: &dyn Fn(&str) -> String) -> Option<String> {
    match node {
        Node::Metric(m) => {
            let u = match &m.signal.source {
                Source::Var(n) => unit(n),
                Source::Exc(Exc::X) => "m".into(),
                Source::Exc(Exc::V) => "m/s".into(),
                Source::Exc(Exc::A) => "m/s2".into(),
                // A sum or difference of signals keeps their unit (a residual's is its
                // output's); a product, a quotient or measured data alone: not told.
                s @ (Source::Neg(_) | Source::Bin(Op::Add | Op::Sub, ..)) => {
                    match s.leaves().first() {
                        Some(Source::Var(n)) => unit(n),
                        _ => String::new(),
                    }
                }
                Source::Data { .. } | Source::Num(_) | Source::Bin(..) => String::new(),
            };
            match m.kind {
                MetricKind::Peak | MetricKind::Rms | MetricKind::Mtvv => {
                    (!u.is_empty()).then_some(u)
                }
                MetricKind::Vdv => acceleration(&u).then(|| "m/s1.75".into()),
                MetricKind::Crest => Some("1".into()),
                MetricKind::Seat => Some("%".into()),
                // The rms of the signal in a band keeps its unit; a resonance is in Hz; a
                // transfer's unit is OUT's over IN's, not told here.
                MetricKind::BandRms => (!u.is_empty()).then_some(u),
                MetricKind::Resonance => Some("Hz".into()),
                MetricKind::Tf | MetricKind::PeakTf => None,
            }
        }
        Node::Neg(a) => unit_of(a, unit),
        Node::Bin(Op::Mul, a, b) => match (a.as_ref(), b.as_ref()) {
            (Node::Num(_), x) | (x, Node::Num(_)) => unit_of(x, unit),
            _ => None,
        },
        Node::Bin(Op::Div, a, b) if matches!(b.as_ref(), Node::Num(_)) => unit_of(a, unit),
        Node::Bin(Op::Add | Op::Sub, a, b) => {
            let (x, y) = (unit_of(a, unit)?, unit_of(b, unit)?);
            (x == y).then_some(x)
        }
        _ => None,
    }
}

fn description(fmu: &Fmu, name: &str) -> String {
    fmu.description
        .variable(name)
        .and_then(|v| v.description.clone())
        .unwrap_or_else(|| name.to_string())
}

/// Each weighted signal as it is and weighted, passive and optimum: the same discretised
/// filter as the objective's, from t = 0 at rest, over the traced histories (an FMU output)
/// or the floor (`exc.*`, the same for both designs).
fn weigh(
    signals: &[crate::expr::ast::Signal],
    tr: &Traces,
    floor: &Floor,
) -> Result<Weighted, String> {
    let mut out = Weighted {
        signals: vec![],
        traces: Traces {
            t: tr.t.clone(),
            names: vec![],
            units: vec![],
            labels: vec![],
            passive: tr.passive.as_ref().map(|_| vec![]),
            optimum: vec![],
            reference: None,
        },
    };
    for sig in signals {
        let Some(w) = sig.weighting else { continue };
        let name = sig.source.to_string();
        let (unit, label, passive, optimum) = match &sig.source {
            Source::Var(n) => {
                let j = tr
                    .names
                    .iter()
                    .position(|m| m == n)
                    .ok_or_else(|| format!("{n} was not traced"))?;
                (
                    tr.units[j].clone(),
                    tr.labels[j].clone(),
                    tr.passive.as_ref().map(|p| p[j].clone()),
                    tr.optimum[j].clone(),
                )
            }
            Source::Exc(e) => {
                let (unit, what, v) = match e {
                    Exc::X => ("m", "displacement", &floor.x),
                    Exc::V => ("m/s", "velocity", &floor.v),
                    Exc::A => ("m/s2", "acceleration", &floor.a),
                };
                (
                    unit.to_string(),
                    format!("the floor's {what}"),
                    tr.passive.as_ref().map(|_| v.clone()),
                    v.clone(),
                )
            }
            // Measured data and signal arithmetic are not traced.
            _ => continue,
        };
        let filter = w.discretise(floor.h).map_err(|e| e.to_string())?;
        let weigh = |y: &[f64]| {
            let mut f = filter;
            y.iter().map(|&v| f.push(v)).collect::<Vec<f64>>()
        };
        let t = &mut out.traces;
        let first = t.names.len();
        t.names.push(name.clone());
        t.names.push(sig.to_string());
        t.units.push(unit.clone());
        t.units.push(unit);
        t.labels.push(label);
        t.labels
            .push(format!("{name}, {}-weighted ({})", w.symbol(), w.purpose()));
        if let (Some(cols), Some(p)) = (t.passive.as_mut(), passive) {
            let wp = weigh(&p);
            cols.push(p);
            cols.push(wp);
        }
        let wo = weigh(&optimum);
        t.optimum.push(optimum);
        t.optimum.push(wo);
        out.signals.push(WeightedSignal {
            signal: sig.to_string(),
            weighting: w,
            columns: (first, first + 1),
        });
    }
    Ok(out)
}

/// Whether a unit, as a model description spells it, is an acceleration in m/s².
fn acceleration(unit: &str) -> bool {
    let u: String = unit.chars().filter(|c| !c.is_whitespace()).collect();
    matches!(
        u.as_str(),
        "m/s2" | "m/s^2" | "m/s²" | "m.s-2" | "m·s-2" | "ms-2" | "m/(s*s)" | "m/(s.s)"
    )
}

/// Each weighted signal's rms over the study's window, passive and optimum, and the
/// comfort ranges of ISO 2631-1 Annex C it falls in: for the comfort weightings (Wk, Wd) of
/// an acceleration in m/s²; for any other signal or Wf the rms alone, and why.
pub fn comfort(r: &StudyResult, h: &Histories) -> Vec<Comfort> {
    comfort_over(r, h, &r.study.simulation.window, "")
}

/// For a study with load cases, [`comfort`] in every case, case after case (each row named
/// by its case): the passive design and the optimum simulated in each case's setting and
/// rated over its window. Empty without cases or weightings.
pub fn case_comfort(fmu: &Arc<Fmu>, r: &StudyResult) -> Result<Vec<Comfort>, String> {
    let study = &r.study;
    let signals = study.objective.expr.weighted_signals();
    if !study.has_cases() || signals.is_empty() {
        return Ok(vec![]);
    }
    let problem = crate::resolved::problem(study, fmu.clone(), false)?;
    let mut names: Vec<String> = vec![];
    for s in &signals {
        if let Source::Var(n) = &s.source {
            if !names.contains(n) {
                names.push(n.clone());
            }
        }
    }
    let units = units(fmu, &names);
    let labels: Vec<String> = names.iter().map(|n| description(fmu, n)).collect();
    let mut inst = Instance::new(fmu, "comfort", false).map_err(|e| e.to_string())?;
    let mut fresh = true;
    let mut out = vec![];
    for (i, case) in study.cases.iter().enumerate() {
        let sim = &case.simulation;
        let floor = Floor::sample(&sim.excitation, sim.stop_time, study.step)
            .map_err(|e| case.named(e.to_string()))?;
        let mut at = |p: &crate::results::Point| -> Result<Vec<Vec<f64>>, String> {
            if !fresh {
                inst.reset().map_err(|e| e.to_string())?;
            }
            fresh = false;
            let x: Vec<f64> = p.params.iter().map(|p| p.value).collect();
            problem
                .trace_case(i, &mut inst, &x, &names)
                .map_err(|e| case.named(e))
        };
        let optimum = at(&r.optimum)?;
        let passive = r.passive.as_ref().map(&mut at).transpose()?;
        let traces = Traces {
            t: (0..floor.x.len()).map(|k| k as f64 * floor.h).collect(),
            names: names.clone(),
            units: units.clone(),
            labels: labels.clone(),
            passive,
            optimum,
            reference: None,
        };
        let h = Histories {
            weighted: Some(weigh(&signals, &traces, &floor)?),
            traces,
            groups: vec![],
            missing: vec![],
            untraced: 0,
            front: None,
        };
        out.extend(comfort_over(r, &h, &sim.window, &case.name));
    }
    Ok(out)
}

/// [`comfort`] over `window`, the rows named by `case`.
fn comfort_over(
    r: &StudyResult,
    h: &Histories,
    window: &crate::expr::Window,
    case: &str,
) -> Vec<Comfort> {
    let Some(wt) = &h.weighted else {
        return vec![];
    };
    let tr = &wt.traces;
    let (step, steps) = (r.study.step, tr.t.len().saturating_sub(1));
    let (k0, k1) = window.samples(step, steps);
    let rms = |y: &[f64]| {
        let mut i = Integral::new(2);
        y[k0..=k1].iter().for_each(|&v| i.push(v));
        i.rms()
    };
    wt.signals
        .iter()
        .map(|s| {
            let j = s.columns.1;
            let unit = tr.units[j].clone();
            let unrated = if s.weighting == Weighting::Wf {
                Some(
                    "Wf weights for motion sickness; the comfort ranges are for the comfort weightings (Wk, Wd)"
                        .to_string(),
                )
            } else if !acceleration(&unit) {
                Some(if unit.is_empty() {
                    format!("the FMU gives no unit for {}; the comfort ranges are for accelerations in m/s²", tr.names[s.columns.0])
                } else {
                    format!("{} is in {unit}; the comfort ranges are for accelerations in m/s²", tr.names[s.columns.0])
                })
            } else {
                None
            };
            let rate = |y: &[f64]| {
                let rms = rms(y);
                Rated {
                    rms,
                    ranges: if unrated.is_none() {
                        reactions(rms)
                    } else {
                        vec![]
                    },
                }
            };
            Comfort {
                signal: s.signal.clone(),
                case: case.to_string(),
                unit,
                passive: tr.passive.as_ref().map(|p| rate(&p[j])),
                optimum: rate(&tr.optimum[j]),
                unrated,
            }
        })
        .collect()
}

fn units(fmu: &Fmu, names: &[String]) -> Vec<String> {
    names
        .iter()
        .map(|n| {
            fmu.description
                .variable(n)
                .and_then(|v| v.unit.clone())
                .unwrap_or_default()
        })
        .collect()
}

/// One figure per unit, in the order the units first appear, at most [`PANELS`] panels each.
fn by_unit(names: &[String], units: &[String], floor: &str) -> Vec<Group> {
    let mut seen: Vec<&str> = vec![];
    for u in units {
        if !seen.contains(&u.as_str()) {
            seen.push(u);
        }
    }
    let mut groups = vec![];
    for u in seen {
        let members: Vec<String> = names
            .iter()
            .zip(units)
            .filter(|(_, v)| *v == u)
            .map(|(n, _)| n.clone())
            .collect();
        let slug: String = if u.is_empty() {
            "no-unit".into()
        } else {
            u.chars()
                .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
                .collect()
        };
        let what = if u.is_empty() {
            "Outputs without a unit".to_string()
        } else {
            format!("Outputs in {u}")
        };
        let parts = members.len().div_ceil(PANELS);
        for (i, chunk) in members.chunks(PANELS).enumerate() {
            let (stem, title) = if parts == 1 {
                (format!("outputs-{slug}"), what.clone())
            } else {
                (
                    format!("outputs-{slug}-{}", i + 1),
                    format!("{what} ({} of {parts})", i + 1),
                )
            };
            groups.push(Group {
                caption: format!("{title}: time histories, {floor} floor"),
                stem,
                title,
                names: chunk.to_vec(),
            });
        }
    }
    groups
}

/// The fits its objectives and constraints make (a metric of `OUT - FILE.COL` or
/// `FILE.COL - OUT`, an output against a measured column), each once, at the optimum: the
/// measurement interpolated onto the communication points and the residual's rms over the
/// metric's window. Outputs that were not traced, and data outside the window, give none.
pub fn fits(r: &StudyResult, h: &Histories) -> Vec<Fit> {
    let study = &r.study;
    let tr = &h.traces;
    let mut calls = vec![];
    let exprs: Vec<&crate::expr::Expr> = study
        .objectives()
        .into_iter()
        .map(|o| &o.expr)
        .chain(study.constraints.iter().map(|c| &c.expr))
        .collect();
    for e in &exprs {
        e.root.metric_calls(&mut calls);
    }
    let steps = tr.t.len().saturating_sub(1);
    let mut out: Vec<Fit> = vec![];
    for call in calls {
        let Source::Bin(Op::Sub, a, b) = &call.signal.source else {
            continue;
        };
        let (out_name, file, column) = match (&**a, &**b) {
            (Source::Var(n), Source::Data { file, column })
            | (Source::Data { file, column }, Source::Var(n)) => (n, file, column),
            _ => continue,
        };
        let window = crate::expr::Window {
            from: call.from.unwrap_or(study.simulation.window.from),
            to: call.to.unwrap_or(study.simulation.window.to),
        };
        let data = format!("{file}.{column}");
        if out.iter().any(|f| {
            f.output == *out_name && f.data == data && f.window == (window.from, window.to)
        }) {
            continue;
        }
        let Some(j) = tr.names.iter().position(|n| n == out_name) else {
            continue;
        };
        let Ok(d) = crate::data::find(&study.simulation.data, file) else {
            continue;
        };
        let Some(col) = d.column(column) else {
            continue;
        };
        let measured = d.sample(col, study.step, steps);
        let fitted = tr.optimum[j].clone();
        let (k0, k1) = window.samples(study.step, steps);
        let rms = |y: &mut dyn Iterator<Item = f64>| {
            let mut i = Integral::new(2);
            y.for_each(|v| i.push(v));
            i.rms()
        };
        let residual_rms = rms(&mut (k0..=k1).map(|k| fitted[k] - measured[k]));
        let measured_rms = rms(&mut (k0..=k1).map(|k| measured[k]));
        if !(residual_rms.is_finite() && measured_rms.is_finite()) {
            continue;
        }
        out.push(Fit {
            output: out_name.clone(),
            data,
            unit: tr.units[j].clone(),
            t: tr.t.clone(),
            measured,
            fitted,
            window: (window.from, window.to),
            residual_rms,
            measured_rms,
        });
    }
    out
}

/// Peak |y| of every traced output, with the paper's values beside them for its studies.
pub fn peaks(r: &StudyResult, h: &Histories) -> Vec<Peak> {
    let published = paper::published(&r.study);
    let peak = |c: &Vec<f64>| c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let tr = &h.traces;
    tr.names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let paper = published.and_then(|p| p.peak(name));
            Peak {
                output: name.clone(),
                passive: tr.passive.as_ref().map(|p| peak(&p[j])),
                optimum: peak(&tr.optimum[j]),
                paper_passive: paper.map(|p| p.0),
                paper_ga: paper.map(|p| p.1),
            }
        })
        .collect()
}

/// The objective over a `grid`×`grid` grid of the study's two parameters (None for another
/// number of parameters): the bounds, widened to show the passive design when it lies
/// outside them. Simulated on `engine`, the FMU being `identity`.
pub fn objective_map(
    fmu: &Arc<Fmu>,
    r: &StudyResult,
    engine: &dyn Engine,
    identity: &FmuIdentity,
    grid: usize,
) -> Result<Option<HeatMap>, String> {
    let study = &r.study;
    if study.params.len() != 2 || grid < 2 {
        return Ok(None);
    }
    let problem: Problem = crate::resolved::problem(study, fmu.clone(), false)?;
    let mut span: Vec<(f64, f64)> = study.params.iter().map(|p| (p.lo, p.hi)).collect();
    if let Some(p) = &r.passive {
        for (k, v) in p.params.iter().enumerate() {
            let (lo, hi) = span[k];
            if v.value > hi {
                span[k].1 = v.value + 0.05 * (v.value - lo);
            } else if v.value < lo {
                span[k].0 = v.value - 0.05 * (hi - v.value);
            }
        }
    }
    let axis = |(lo, hi): (f64, f64)| {
        (0..grid)
            .map(|i| lo + (hi - lo) * i as f64 / (grid - 1) as f64)
            .collect::<Vec<f64>>()
    };
    let (x, y) = (axis(span[0]), axis(span[1]));
    let points: Vec<Vec<f64>> = x
        .iter()
        .flat_map(|&a| y.iter().map(move |&b| vec![a, b]))
        .collect();
    let mut pool = engine.pool(
        Arc::new(problem),
        &ResolvedStudy::new(study, identity.clone()),
    );
    let outcomes = pool.evaluate(&points);
    let values: Vec<f64> = outcomes
        .iter()
        .map(|r| r.as_ref().map(|e| e.objective).unwrap_or(f64::INFINITY))
        .collect();
    let z = values.chunks(y.len()).map(|c| c.to_vec()).collect();
    // The constraints from the same simulations: a failed one counts as infeasible.
    let feasible: Vec<Vec<bool>> = if study.constraints.is_empty() {
        vec![]
    } else {
        let ok: Vec<bool> = outcomes
            .iter()
            .map(|r| {
                r.as_ref().is_ok_and(|e| {
                    crate::constraint::total_violation(&study.constraints, &e.constraints) == 0.0
                })
            })
            .collect();
        ok.chunks(y.len()).map(|c| c.to_vec()).collect()
    };
    let names: Vec<String> = study.params.iter().map(|p| p.name.clone()).collect();
    let units = units(fmu, &names);
    Ok(Some(HeatMap {
        names: [names[0].clone(), names[1].clone()],
        units: [units[0].clone(), units[1].clone()],
        x,
        y,
        z,
        bounds: [
            (study.params[0].lo, study.params[0].hi),
            (study.params[1].lo, study.params[1].hi),
        ],
        feasible,
    }))
}
