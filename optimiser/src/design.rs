//! Designs scored alone, without a search (`--evaluate k=5000,c=50`): each design's
//! objective, terms, metrics and constraints from the very simulation the GA runs for a
//! candidate, printed and written to `OUT/NAME-evaluation.json`. To check a design by hand,
//! compare a published one, or hold the optimiser's evaluation against another tool's.

use crate::atomic;
use crate::results::{FmuInfo, Named, Point};
use crate::study::{Binding, ParamRange, Study};
use serde::Serialize;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// `NAME=VALUE,NAME=VALUE` (given with `flag`, for the messages): a finite value for each
/// optimised parameter, each once, in any order; returned in the parameters' order. A value
/// outside the `--param` bounds is allowed (the bounds limit the search, not what may be
/// scored); the FMU checks its own ranges.
pub fn parse(flag: &str, spec: &str, params: &[ParamRange]) -> Result<Vec<f64>, String> {
    let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
    let bad = |what: String| {
        format!(
            "{flag} \"{spec}\": {what}; expected a value for each of {} as NAME=VALUE \
             separated by commas, e.g. {}",
            names.join(", "),
            params
                .iter()
                .map(|p| format!("{}={}", p.name, p.lo))
                .collect::<Vec<_>>()
                .join(",")
        )
    };
    let mut values: Vec<Option<f64>> = vec![None; params.len()];
    for kv in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = kv
            .split_once('=')
            .ok_or_else(|| bad(format!("\"{kv}\" is not NAME=VALUE")))?;
        let name = name.trim();
        let i = names
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| bad(format!("{name} is not an optimised parameter (--param)")))?;
        let v = value
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                bad(format!(
                    "{name} = \"{}\" is not a finite number",
                    value.trim()
                ))
            })?;
        if values[i].replace(v).is_some() {
            return Err(bad(format!("{name} is given twice")));
        }
    }
    let missing: Vec<&str> = names
        .iter()
        .zip(&values)
        .filter(|(_, v)| v.is_none())
        .map(|(n, _)| *n)
        .collect();
    if !missing.is_empty() {
        return Err(bad(format!("no value for {}", missing.join(", "))));
    }
    Ok(values.into_iter().flatten().collect())
}

/// One design's score, or why its simulation failed.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Scored {
    Point(Point),
    Failed { params: Vec<Named>, error: String },
}

/// A study's designs, scored: `OUT/NAME-evaluation.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    pub study: Study,
    pub fmu: FmuInfo,
    /// The FMU's inputs as driven, e.g. `z_r=x`.
    pub inputs: Vec<Binding>,
    pub designs: Vec<Scored>,
}

impl Evaluation {
    pub fn new(
        study: &Study,
        fmu: FmuInfo,
        inputs: Vec<Binding>,
        designs: &[Vec<f64>],
        scored: Vec<Result<Point, String>>,
    ) -> Evaluation {
        let designs = scored
            .into_iter()
            .zip(designs)
            .map(|(r, x)| match r {
                Ok(p) => Scored::Point(p),
                Err(error) => Scored::Failed {
                    params: study
                        .params
                        .iter()
                        .zip(x)
                        .map(|(p, v)| Named {
                            name: p.name.clone(),
                            value: *v,
                        })
                        .collect(),
                    error,
                },
            })
            .collect();
        Evaluation {
            study: study.clone(),
            fmu,
            inputs,
            designs,
        }
    }

    /// Whether every design failed.
    pub fn all_failed(&self) -> bool {
        self.designs
            .iter()
            .all(|d| matches!(d, Scored::Failed { .. }))
    }

    /// Writes `DIR/NAME-evaluation.json`; returns its path.
    pub fn write(&self, dir: &Path) -> io::Result<PathBuf> {
        std::fs::create_dir_all(dir)?;
        let path = dir.join(format!("{}-evaluation.json", self.study.name));
        let text = serde_json::to_string_pretty(self).map_err(io::Error::other)?;
        atomic::write_bytes(&path, (text + "\n").as_bytes())?;
        Ok(path)
    }

    /// Each design with its objective, terms, metrics and constraints, one per line.
    pub fn print(&self, out: &mut impl Write) -> io::Result<()> {
        let s = &self.study;
        writeln!(out, "== study {}: designs evaluated ==", s.name)?;
        writeln!(out, "floor:     {}", s.simulation.excitation.describe())?;
        writeln!(out, "objective: {}", s.objective)?;
        let list = |v: &[Named]| {
            v.iter()
                .map(|n| format!("{} = {}", n.name, n.value))
                .collect::<Vec<_>>()
                .join(", ")
        };
        for d in &self.designs {
            match d {
                Scored::Point(p) => {
                    let feasible = if p.constraints.is_empty() {
                        ""
                    } else if p.feasible {
                        " (feasible)"
                    } else {
                        " (INFEASIBLE: it breaks a constraint)"
                    };
                    writeln!(
                        out,
                        "design {}: objective {}{feasible}",
                        list(&p.params),
                        p.objective
                    )?;
                    writeln!(out, "  terms:   {}", list(&p.terms))?;
                    writeln!(out, "  metrics: {}", list(&p.metrics))?;
                    for c in &p.constraints {
                        writeln!(
                            out,
                            "  {}: {} (margin {}{})",
                            c.constraint,
                            c.value,
                            c.margin,
                            if c.satisfied { "" } else { ", violated" }
                        )?;
                    }
                }
                Scored::Failed { params, error } => {
                    writeln!(out, "design {}: FAILED: {error}", list(params))?
                }
            }
        }
        Ok(())
    }
}

/// `--evaluate` with `--save-histories`: every Real output of the FMU, and every column of
/// the case's measured data, at every communication point of each case for each design, in
/// `DIR/NAME-histories.csv` (`DIR/NAME-CASE-histories.csv` for each load case), headed
/// `a1 design 1 [m/s2]`, `data.a1 [m/s2]`. Simulated in this process, one instance, reset
/// between simulations. Returns the files written.
pub fn write_histories(
    dir: &Path,
    name: &str,
    fmu: &crate::fmu::Fmu,
    problem: &crate::evaluate::Problem,
    data: &[Vec<crate::data::Data>],
    designs: &[Vec<f64>],
) -> Result<Vec<PathBuf>, String> {
    use crate::fmu::{Causality, Instance};
    let md = &fmu.description;
    let outputs: Vec<&crate::fmu::Variable> = md
        .variables
        .iter()
        .filter(|v| v.is_real && v.causality == Causality::Output)
        .collect();
    let names: Vec<String> = outputs.iter().map(|v| v.name.clone()).collect();
    let head = |n: &str, unit: Option<&str>| match unit {
        Some(u) if !u.is_empty() => format!("{n} [{u}]"),
        _ => n.to_string(),
    };
    let mut inst = Instance::new(fmu, "histories", false).map_err(|e| e.to_string())?;
    let mut written = vec![];
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    for (c, case) in problem.case_names().into_iter().enumerate() {
        let floor = problem.case_floor(c);
        let mut columns = vec![];
        let mut header = vec!["time [s]".to_string()];
        for (i, x) in designs.iter().enumerate() {
            if i + c > 0 {
                inst.reset().map_err(|e| e.to_string())?;
            }
            let cols = problem.trace_case(c, &mut inst, x, &names)?;
            for (v, col) in outputs.iter().zip(cols) {
                header.push(head(
                    &format!("{} design {}", v.name, i + 1),
                    v.unit.as_deref(),
                ));
                columns.push(col);
            }
        }
        let files = data.get(c).map(Vec::as_slice).unwrap_or(&[]);
        for d in files {
            let prefix = if files.len() == 1 { "data" } else { &d.name };
            for col in &d.columns {
                header.push(head(&format!("{prefix}.{}", col.name), col.unit.as_deref()));
                columns.push(d.sample(col, floor.h, floor.steps()));
            }
        }
        let path = if case.is_empty() {
            dir.join(format!("{name}-histories.csv"))
        } else {
            dir.join(format!("{name}-{case}-histories.csv"))
        };
        atomic::write(&path, |f| {
            let mut w = csv::Writer::from_writer(f);
            w.write_record(&header)?;
            for k in 0..=floor.steps() {
                let mut row = vec![(k as f64 * floor.h).to_string()];
                row.extend(columns.iter().map(|c| c[k].to_string()));
                w.write_record(&row)?;
            }
            w.flush()
        })
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn designs_name_every_parameter_once() {
        let params: Vec<crate::study::ParamRange> = ["k_se=5000..300000", "c_se=50..1000"]
            .iter()
            .map(|p| crate::study::ParamRange::parse(p).unwrap())
            .collect();
        assert_eq!(
            parse("--evaluate", "c_se=55.5, k_se=5014.1", &params).unwrap(),
            [5014.1, 55.5]
        );
        for (spec, words) in [
            ("k_se=5000", "no value for c_se"),
            ("k_se=5000,c_se=50,k_se=6000", "k_se is given twice"),
            ("k_se=5000,c_se=x", "c_se = \"x\" is not a finite number"),
            ("k_se=5000,c_se=inf", "is not a finite number"),
            ("k_se=5000,c_se=50,m1=3", "m1 is not an optimised parameter"),
            ("k_se", "\"k_se\" is not NAME=VALUE"),
        ] {
            let e = parse("--evaluate", spec, &params).unwrap_err();
            assert!(e.contains(words), "{spec}: {e}");
            assert!(e.contains("e.g. k_se=5000,c_se=50"), "{e}");
        }
    }
}
