//! The table per study on stdout: the parameters and each metric's raw value, passive
//! against optimum; the objective's weighted terms; the weighted signals' rms against the
//! ISO 2631-1 comfort ranges; the parameters on a bound. For the paper's
//! studies, its published numbers beside ours, like its Tables 4 and 6.

use crate::paper;
use crate::results::{Named, Point, Rated, StudyResult};
use std::io::{self, Write};

/// `; infeasible: it breaks C1, C2` for a design that breaks constraints, else nothing.
fn infeasible(p: &Point) -> String {
    if p.feasible {
        return String::new();
    }
    let broken: Vec<&str> = p
        .constraints
        .iter()
        .filter(|c| !c.satisfied)
        .map(|c| c.constraint.as_str())
        .collect();
    format!("; INFEASIBLE: it breaks {}", broken.join(", "))
}

fn reduction(before: f64, after: f64) -> String {
    if before != 0.0 && before.is_finite() && after.is_finite() {
        format!("{:.2} %", 100.0 * (before - after) / before)
    } else {
        "-".into()
    }
}

fn num(v: Option<f64>) -> String {
    match v {
        Some(v) if v.abs() >= 1000.0 => format!("{v:.1}"),
        Some(v) => format!("{v:.5}"),
        None => "-".into(),
    }
}

/// The value named `name` in a point's list.
fn find(list: &[Named], name: &str) -> Option<f64> {
    list.iter().find(|n| n.name == name).map(|n| n.value)
}

/// Writes the study's table.
pub fn print(r: &StudyResult, out: &mut impl Write) -> io::Result<()> {
    let s = &r.study;
    let g = &s.ga;
    writeln!(out, "== study {} ==", s.name)?;
    writeln!(out, "floor:     {}", s.simulation.excitation.describe())?;
    let inputs: Vec<String> = r.inputs.iter().map(|b| b.to_string()).collect();
    writeln!(
        out,
        "inputs:    {}",
        if inputs.is_empty() {
            "none driven".into()
        } else {
            inputs.join(", ")
        }
    )?;
    if !s.simulation.set.is_empty() {
        let held: Vec<String> = s
            .simulation
            .set
            .iter()
            .map(|p| format!("{} = {}", p.name, p.value))
            .collect();
        writeln!(out, "held:      {}", held.join(", "))?;
    }
    writeln!(out, "window:    {}", super::document::window(s))?;
    writeln!(
        out,
        "FMU:       {} ({}, GUID {})",
        r.fmu.path, r.fmu.model_name, r.fmu.guid
    )?;
    for (i, o) in s.objectives().iter().enumerate() {
        if s.is_pareto() {
            writeln!(out, "objective {}: {o}", i + 1)?;
        } else {
            writeln!(out, "objective: {o}")?;
        }
    }
    for c in &s.constraints {
        writeln!(out, "subject to: {c}")?;
    }
    if let Some(ops) = &s.nsga2 {
        writeln!(
            out,
            "NSGA-II:   population {}, {} generations, SBX eta {} probability {}, polynomial mutation eta {} probability {}, seed {}",
            g.population,
            g.generations,
            ops.crossover_eta,
            ops.crossover_probability,
            ops.mutation_eta,
            ops.mutation_probability
                .map_or(format!("1/{}", s.params.len()), |p| p.to_string()),
            s.seed
        )?;
    } else {
        writeln!(
        out,
        "GA:        population {}, {} generations, elite {}, crossover fraction {} (heuristic, ratio {}), uniform mutation rate {}, stall {} generations at {:e}, seed {}",
        g.population, g.generations, g.elite, g.crossover_fraction, g.crossover_ratio, g.mutation_rate, g.stall_generations, g.tolerance, s.seed
    )?;
    }
    let n_cases = s.cases.len();
    // `simulations` counts designs × cases.
    let simulations = match r.simulations.checked_div(n_cases) {
        Some(designs) => format!(
            "{designs} designs simulated in {n_cases} load cases each ({} simulations)",
            r.simulations
        ),
        None => format!("{} simulations", r.simulations),
    };
    writeln!(
        out,
        "run:       {} after {} generations; {} candidates, {simulations}, {} failed; {:.2} s on {} threads",
        r.termination, r.generations, r.evaluations, r.failures, r.time, r.threads
    )?;
    if let Some(f) = &r.refinement {
        writeln!(
            out,
            "refined:   Nelder-Mead from the GA's optimum (objective {}): {} after {} iterations, {} more simulations{}",
            num(Some(f.from_objective)),
            num(Some(f.objective)),
            f.iterations,
            f.simulations,
            if f.converged { "" } else { " (iteration limit)" }
        )?;
    }
    if n_cases > 0 {
        let names: Vec<&str> = s.cases.iter().map(|c| c.name.as_str()).collect();
        writeln!(
            out,
            "cases:     {} (a metric's @case names its case)",
            names.join(", ")
        )?;
    }
    for f in &r.failure_examples {
        writeln!(out, "           failed {f}")?;
    }
    if let Some(p) = &r.passive {
        writeln!(out, "passive:   the FMU's start values{}", infeasible(p))?;
    }
    let published = paper::published(s);
    let reference = r.reference.as_ref();
    let at_reference = if published.is_some() {
        "ours at paper GA"
    } else {
        "at reference"
    };
    let opt = Some(&r.optimum);
    let passive = r.passive.as_ref();
    let param = |p: Option<&Point>, i: usize| p.map(|p| p.params[i].value);
    let metric = |p: Option<&Point>, name: &str| p.and_then(|p| find(&p.metrics, name));
    let term = |p: Option<&Point>, name: &str| p.and_then(|p| find(&p.terms, name));

    // Parameters and raw metrics.
    writeln!(out)?;
    write!(
        out,
        "{:<22} {:>12} {:>12} {:>10}",
        "", "passive", "optimum", "reduction"
    )?;
    if published.is_some() {
        write!(
            out,
            "  | {:>12} {:>12} {:>10}",
            "paper passive", "paper GA", "reduction"
        )?;
    }
    if reference.is_some() {
        write!(out, "  | {at_reference:>16}")?;
    }
    writeln!(out)?;
    struct Row<'a> {
        label: &'a str,
        passive: Option<f64>,
        optimum: Option<f64>,
        paper: Option<(f64, f64)>,
        reference: Option<f64>,
        reduction: bool,
    }
    let row = |out: &mut dyn Write, r: Row| -> io::Result<()> {
        let rd = match (r.reduction, r.passive, r.optimum) {
            (true, Some(a), Some(b)) => reduction(a, b),
            _ => String::new(),
        };
        write!(
            out,
            "{:<22} {:>12} {:>12} {rd:>10}",
            r.label,
            num(r.passive),
            num(r.optimum)
        )?;
        if published.is_some() {
            let prd = match (r.reduction, r.paper) {
                (true, Some((a, b))) => reduction(a, b),
                _ => String::new(),
            };
            write!(
                out,
                "  | {:>12} {:>12} {prd:>10}",
                num(r.paper.map(|p| p.0)),
                num(r.paper.map(|p| p.1))
            )?;
        }
        if reference.is_some() {
            write!(out, "  | {:>16}", num(r.reference))?;
        }
        writeln!(out)
    };
    for (i, p) in s.params.iter().enumerate() {
        row(
            out,
            Row {
                label: &p.name,
                passive: param(passive, i),
                optimum: param(opt, i),
                paper: published.and_then(|pb| pb.setting(&p.name)),
                reference: param(reference, i),
                reduction: false,
            },
        )?;
    }
    for m in &r.optimum.metrics {
        row(
            out,
            Row {
                label: &m.name,
                passive: metric(passive, &m.name),
                optimum: Some(m.value),
                paper: published.and_then(|pb| pb.metric(&m.name)),
                reference: metric(reference, &m.name),
                reduction: true,
            },
        )?;
    }
    let objective = |p: Option<&Point>| p.map(|p| p.objective);
    row(
        out,
        Row {
            label: "objective",
            passive: objective(passive),
            optimum: objective(opt),
            paper: None,
            reference: objective(reference),
            reduction: true,
        },
    )?;

    // The objective's terms, weighted.
    writeln!(
        out,
        "\nobjective terms, weighted (weight × value; they sum to the objective):"
    )?;
    write!(out, "{:<22} {:>12} {:>12}", "", "weighted", "weighted")?;
    if reference.is_some() {
        write!(out, "  {:>16}", "weighted")?;
    }
    writeln!(out)?;
    write!(out, "{:<22} {:>12} {:>12}", "term", "passive", "optimum")?;
    if reference.is_some() {
        write!(out, "  {at_reference:>16}")?;
    }
    writeln!(out)?;
    for t in &r.optimum.terms {
        write!(
            out,
            "{:<22} {:>12} {:>12}",
            t.name,
            num(term(passive, &t.name)),
            num(Some(t.value))
        )?;
        if reference.is_some() {
            write!(out, "  {:>16}", num(term(reference, &t.name)))?;
        }
        writeln!(out)?;
    }

    if !r.comfort.is_empty() {
        let over = if r.comfort.iter().any(|c| !c.case.is_empty()) {
            "each load case's window".to_string()
        } else {
            let w = &r.study.simulation.window;
            format!("{} to {} s", w.from, w.to)
        };
        writeln!(
            out,
            "\ncomfort: weighted rms over {over}, against ISO 2631-1 Annex C:"
        )?;
        let rated = |x: &Rated, unit: &str| {
            let ranges: Vec<&str> = x.ranges.iter().map(|r| r.label()).collect();
            let unit = super::figures::unit(unit);
            if ranges.is_empty() {
                format!("{} {unit}", num(Some(x.rms)))
            } else {
                format!("{} {unit}: {}", num(Some(x.rms)), ranges.join(" / "))
            }
        };
        if r.comfort.iter().any(|c| !c.case.is_empty()) {
            comfort_cases(r, out, &rated)?;
        }
        for c in r.comfort.iter().filter(|c| c.case.is_empty()) {
            let mut first = true;
            let mut line = |out: &mut dyn Write, what: &str, x: &Rated| -> io::Result<()> {
                let lead = if first { c.signal.as_str() } else { "" };
                first = false;
                writeln!(out, "{lead:<22} {what:<8} {}", rated(x, &c.unit))
            };
            if let Some(p) = &c.passive {
                line(out, "passive", p)?;
            }
            line(out, "optimum", &c.optimum)?;
            if let Some(why) = &c.unrated {
                writeln!(out, "{:<22} no comfort range: {why}", "")?;
            }
        }
    }
    constraints(r, out)?;
    front(r, out)?;

    if r.passive.as_ref().is_some_and(|p| !p.feasible) {
        writeln!(
            out,
            "(the reduction is against the passive design, which is infeasible: it breaks a \
             constraint, so a feasible seat need not achieve it)"
        )?;
    }
    if !r.on_bounds.is_empty() {
        writeln!(out)?;
        for b in &r.on_bounds {
            writeln!(out, "optimum: {b}")?;
        }
    }
    if let Some(p) = reference {
        let ours = r.optimum.objective;
        let label = s.reference.as_ref().map(|r| r.label.as_str()).unwrap_or("");
        writeln!(
            out,
            "\nour optimum's objective is {} below our objective at {label} ({} vs {})",
            reduction(p.objective, ours),
            num(Some(ours)),
            num(Some(p.objective))
        )?;
        if !p.feasible {
            writeln!(
                out,
                "({label} violates the constraints: its objective is not a feasible design's)"
            )?;
        }
    }
    writeln!(out)
}

/// Each constraint's value and margin at the optimum, passive and reference points, whether
/// each point is feasible, and a plain statement when no feasible design was found.
fn constraints(r: &StudyResult, out: &mut impl Write) -> io::Result<()> {
    let s = &r.study;
    if s.constraints.is_empty() {
        return Ok(());
    }
    let points = r.points();
    writeln!(
        out,
        "\nconstraints (value; margin to the limit, negative when violated):"
    )?;
    write!(out, "{:<32}", "")?;
    for (l, _) in &points {
        write!(out, " {l:>24}")?;
    }
    writeln!(out)?;
    for (i, c) in s.constraints.iter().enumerate() {
        write!(out, "{:<32}", c.to_string())?;
        for (_, p) in &points {
            let cell = p.constraints.get(i).map_or("-".into(), |v| {
                format!(
                    "{} ({}{})",
                    num(Some(v.value)),
                    if v.margin >= 0.0 { "+" } else { "" },
                    num(Some(v.margin))
                )
            });
            write!(out, " {cell:>24}")?;
        }
        writeln!(out)?;
    }
    write!(out, "{:<32}", "feasible")?;
    for (_, p) in &points {
        let f = if p.feasible {
            "yes".to_string()
        } else {
            format!("no (violation {})", num(Some(p.violation)))
        };
        write!(out, " {f:>24}")?;
    }
    writeln!(out)?;
    if !r.optimum.feasible {
        writeln!(
            out,
            "\nNO FEASIBLE DESIGN FOUND: no design evaluated satisfies every constraint; the \
             optimum shown is the least violating one (total normalised violation {})",
            num(Some(r.optimum.violation))
        )?;
    }
    Ok(())
}

/// For several objectives: the front's size and extent, its hypervolume and the compromise
/// design shown as the optimum.
fn front(r: &StudyResult, out: &mut impl Write) -> io::Result<()> {
    let s = &r.study;
    if !s.is_pareto() {
        return Ok(());
    }
    writeln!(out)?;
    if r.front.is_empty() {
        return writeln!(
            out,
            "Pareto front: empty, no feasible design found; the optimum column is the least violating design"
        );
    }
    writeln!(
        out,
        "Pareto front: {} feasible non-dominated designs (written to the -pareto.csv); the optimum column is its compromise design (nearest the ideal point, each objective scaled by its range on the front)",
        r.front.len()
    )?;
    for (k, o) in s.objectives().iter().enumerate() {
        let v: Vec<f64> = r.front.iter().map(|p| p.objectives[k].value).collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        writeln!(out, "  {o}: {} to {}", num(Some(lo)), num(Some(hi)))?;
    }
    if let Some(h) = &r.hypervolume {
        let refs: Vec<String> = h.reference.iter().map(|v| num(Some(*v))).collect();
        writeln!(
            out,
            "  hypervolume {} (reference point {})",
            num(Some(h.value)),
            refs.join(", ")
        )?;
    }
    Ok(())
}

/// The comfort of a study with load cases: one row per weighted signal and case.
fn comfort_cases(
    r: &StudyResult,
    out: &mut dyn Write,
    rated: &dyn Fn(&Rated, &str) -> String,
) -> io::Result<()> {
    let width = r
        .comfort
        .iter()
        .map(|c| c.case.chars().count())
        .max()
        .unwrap_or(0)
        .max(4);
    let passive = r.comfort.iter().any(|c| c.passive.is_some());
    write!(out, "{:<22} {:<width$}", "signal", "case")?;
    if passive {
        write!(out, "  {:<40}", "passive")?;
    }
    writeln!(out, "  optimum")?;
    let mut said: Vec<&str> = vec![];
    for c in &r.comfort {
        write!(out, "{:<22} {:<width$}", c.signal, c.case)?;
        if passive {
            let p = c.passive.as_ref().map_or("-".into(), |p| rated(p, &c.unit));
            write!(out, "  {p:<40}")?;
        }
        writeln!(out, "  {}", rated(&c.optimum, &c.unit))?;
    }
    for c in &r.comfort {
        if let Some(why) = &c.unrated {
            if !said.contains(&c.signal.as_str()) {
                said.push(&c.signal);
                writeln!(out, "{:<22} no comfort range: {why}", c.signal)?;
            }
        }
    }
    Ok(())
}
