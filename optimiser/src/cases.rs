//! Load cases as a user writes them: `[[case]]` tables of a study file and `--case` flags,
//! resolved against the study's own settings (a key a case leaves out is the study's) into
//! [`Case`]s; and what the cases mean for the expressions: `FILE.NAME` bound to data files,
//! constraints without a case made one per case.
//!
//! On the command line a case reads as its table does, its keys separated by `;`:
//!
//! ```text
//! --case "heavy: set m1=7.2, m7=36; excitation road:class=C,speed=20; stop_time 10"
//! ```

use crate::constraint::Constraint;
use crate::data::Data;
use crate::drive::{Binding, Setting};
use crate::excitation::Excitation;
use crate::expr::ast::Node;
use crate::expr::Window;
pub use crate::study::Case;
use serde::Deserialize;
use std::path::PathBuf;

/// The keys of a case, as the study's own.
pub const KEYS: [&str; 7] = [
    "name",
    "set",
    "excitation",
    "input",
    "stop_time",
    "window",
    "data",
];

/// A case as written: every key but the name optional.
#[derive(Deserialize, Debug, Default, Clone)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    pub name: String,
    /// `set = { m1 = 7.2 }` or `set = ["m1=7.2"]`, added to the study's (a case's value wins).
    pub set: Option<toml::Value>,
    pub excitation: Option<String>,
    pub input: Option<Vec<String>>,
    pub stop_time: Option<f64>,
    pub window: Option<String>,
    pub data: Option<OneOrMany>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(untagged)]
pub enum OneOrMany {
    One(PathBuf),
    Many(Vec<PathBuf>),
}

impl OneOrMany {
    pub fn into_vec(self) -> Vec<PathBuf> {
        match self {
            OneOrMany::One(s) => vec![s],
            OneOrMany::Many(v) => v,
        }
    }
}

impl CaseSpec {
    /// `NAME: KEY VALUE; KEY VALUE...` (`KEY=VALUE` reads too; `stop-time` for `stop_time`).
    pub fn parse(s: &str) -> Result<CaseSpec, String> {
        let bad = |what: String| {
            format!(
                "--case \"{s}\": {what}; expected NAME: KEY VALUE; KEY VALUE..., KEY one of {}, \
                 e.g. --case \"heavy: set m1=7.2, m7=36; stop_time 10\"",
                KEYS[1..].join(", ")
            )
        };
        let (name, rest) = s.split_once(':').unwrap_or((s, ""));
        let name = name.trim();
        let mut c = CaseSpec {
            name: name.into(),
            ..CaseSpec::default()
        };
        for part in rest.split(';').map(str::trim).filter(|p| !p.is_empty()) {
            let at = part
                .find(|ch: char| ch.is_whitespace() || ch == '=')
                .ok_or_else(|| bad(format!("\"{part}\" has no value")))?;
            let (key, value) = (part[..at].replace('-', "_"), part[at + 1..].trim());
            if value.is_empty() {
                return Err(bad(format!("{key} has no value")));
            }
            let list = || -> Vec<String> {
                value
                    .split(',')
                    .map(str::trim)
                    .filter(|v| !v.is_empty())
                    .map(String::from)
                    .collect()
            };
            let twice = || bad(format!("{key} is given twice"));
            match key.as_str() {
                "set" => {
                    if c.set.is_some() {
                        return Err(twice());
                    }
                    c.set = Some(toml::Value::Array(
                        list().into_iter().map(toml::Value::String).collect(),
                    ))
                }
                "excitation" if c.excitation.is_none() => c.excitation = Some(value.into()),
                "input" if c.input.is_none() => c.input = Some(list()),
                "window" if c.window.is_none() => c.window = Some(value.into()),
                "data" if c.data.is_none() => {
                    c.data = Some(OneOrMany::Many(
                        list().into_iter().map(PathBuf::from).collect(),
                    ))
                }
                "stop_time" if c.stop_time.is_none() => {
                    c.stop_time = Some(value.parse().map_err(|_| {
                        bad(format!("stop_time \"{value}\" is not a number of seconds"))
                    })?)
                }
                "excitation" | "input" | "window" | "data" | "stop_time" => return Err(twice()),
                k => return Err(bad(format!("a case has no key \"{k}\""))),
            }
        }
        Ok(c)
    }
}

/// The study's own simulation, the defaults of its cases.
pub struct Defaults<'a> {
    pub simulation: &'a crate::simulation::Simulation,
    /// Whether the study's window was given (else a case's window follows its stop time).
    pub window_given: bool,
}

/// Checks a case name: a name of the expression language, given once.
fn check_name(name: &str, seen: &[Case]) -> Result<(), String> {
    let plain = !name.is_empty()
        && name
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !plain {
        return Err(format!(
            "case \"{name}\": expected a name of letters, digits and _ (starting with a letter), \
             as expressions name it (rms(a1)@{name})"
        ));
    }
    if seen.iter().any(|c| c.name == name) {
        return Err(format!("case \"{name}\" is given twice"));
    }
    Ok(())
}

/// Resolves `spec` against the study's settings; `held` reads a case's `set` as the study's
/// does.
pub fn resolve(
    spec: CaseSpec,
    d: &Defaults,
    seen: &[Case],
    held: &dyn Fn(toml::Value) -> Result<Vec<String>, String>,
) -> Result<Case, String> {
    check_name(&spec.name, seen)?;
    let name = spec.name.clone();
    let ctx = |e: String| format!("case {name}: {e}");
    let base = d.simulation;
    let excitation = match &spec.excitation {
        Some(e) => Excitation::parse(e).map_err(|e| ctx(e.to_string()))?,
        None => base.excitation.clone(),
    };
    let inputs = match spec.input {
        Some(i) => i
            .iter()
            .map(|b| Binding::parse(b))
            .collect::<Result<Vec<_>, _>>()
            .map_err(ctx)?,
        None => base.inputs.clone(),
    };
    let mut set = base.set.clone();
    if let Some(v) = spec.set {
        for s in held(v).map_err(ctx)? {
            let s = Setting::parse(&s).map_err(ctx)?;
            match set.iter_mut().find(|t| t.name == s.name) {
                Some(t) => *t = s,
                None => set.push(s),
            }
        }
    }
    let stop_time = match (spec.stop_time, excitation.last_time(), &spec.excitation) {
        (Some(s), ..) => s,
        // A case's own CSV floor sets its length, as a study's does.
        (None, Some(last), Some(_)) => last,
        _ => base.stop_time,
    };
    if !(stop_time.is_finite() && stop_time > 0.0) {
        return Err(ctx(format!(
            "stop_time {stop_time}: expected a finite time > 0 s"
        )));
    }
    let window = match &spec.window {
        Some(w) => Window::parse(w, stop_time).map_err(ctx)?,
        None if d.window_given || spec.stop_time.is_none() && spec.excitation.is_none() => {
            base.window
        }
        None => Window {
            from: 0.0,
            to: stop_time,
        },
    };
    window
        .check(stop_time)
        .map_err(|e| ctx(format!("window {}..{}: {e}", window.from, window.to)))?;
    let data = match spec.data {
        Some(files) => files
            .into_vec()
            .iter()
            .map(|p| Data::read(p))
            .collect::<Result<Vec<_>, _>>()
            .map_err(ctx)?,
        None => base.data.clone(),
    };
    crate::data::check_names(&data).map_err(ctx)?;
    Ok(Case {
        name,
        simulation: crate::simulation::Simulation {
            excitation,
            inputs,
            set,
            stop_time,
            window,
            data,
        },
    })
}

/// The names expressions give data files: every file of the study and its cases.
pub fn data_names<'a>(data: impl IntoIterator<Item = &'a Data>) -> Vec<String> {
    let mut out: Vec<String> = vec![];
    for d in data {
        if !out.contains(&d.name) {
            out.push(d.name.clone());
        }
    }
    out
}

/// A constraint that names no case holds in every case: one constraint per case, its
/// uncased metrics taken in that case. One that names its cases stays as it is.
pub fn per_case(constraints: Vec<Constraint>, cases: &[Case]) -> Vec<Constraint> {
    if cases.is_empty() {
        return constraints;
    }
    let mut out = vec![];
    for c in constraints {
        if !c.expr.root.has_uncased_metric() {
            out.push(c);
            continue;
        }
        for case in cases {
            let mut one = c.clone();
            one.expr.root = Node::At(
                Box::new(c.expr.root.clone()),
                case.name.clone(),
                Default::default(),
            );
            out.push(one);
        }
    }
    out
}

/// Gives `study` its load cases (resolved against its own settings), binds `FILE.NAME` in
/// its expressions to its data files, and makes its constraints without a case one per case.
pub fn apply(
    study: &mut crate::study::Study,
    specs: &[CaseSpec],
    window_given: bool,
    held: &dyn Fn(toml::Value) -> Result<Vec<String>, String>,
) -> Result<(), String> {
    let mut cases: Vec<Case> = vec![];
    for spec in specs {
        let d = Defaults {
            simulation: &study.simulation,
            window_given,
        };
        let c = resolve(spec.clone(), &d, &cases, held)?;
        cases.push(c);
    }
    study.cases = cases;
    let names = data_names(
        study
            .simulation
            .data
            .iter()
            .chain(study.cases.iter().flat_map(|c| &c.simulation.data)),
    );
    if !names.is_empty() {
        study.objective.expr.bind_data(&names);
        for o in &mut study.further_objectives {
            o.expr.bind_data(&names);
        }
        for c in &mut study.constraints {
            c.expr.bind_data(&names);
        }
    }
    study.constraints = per_case(std::mem::take(&mut study.constraints), &study.cases);
    Ok(())
}

/// A unit as written, normalised for comparison: `m/s^2`, `m/s²` and `m/s2` are one.
fn unit_key(u: &str) -> String {
    u.trim()
        .replace(['^', ' '], "")
        .replace('²', "2")
        .replace('³', "3")
        .replace("·", ".")
}

/// What deserves a warning (the study still runs): a data column no expression reads, and a
/// data column added to or subtracted from an FMU variable of another unit (`unit` gives an
/// FMU variable's unit, when it has one).
pub fn warnings(
    exprs: &[&crate::expr::Expr],
    files: &[Data],
    unit: &dyn Fn(&str) -> Option<String>,
) -> Vec<String> {
    use crate::expr::ast::Source;
    let mut calls = vec![];
    for e in exprs {
        e.root.metric_calls(&mut calls);
    }
    let mut out = vec![];
    let read = |d: &Data, col: &str| {
        calls.iter().any(|c| {
            c.signal.source.leaves().iter().any(|l| {
                matches!(l, Source::Data { file, column }
                    if column == col && crate::data::find(files, file).is_ok_and(|f| f.path == d.path))
            })
        })
    };
    for d in files {
        for c in &d.columns {
            if !read(d, &c.name) {
                out.push(format!(
                    "data {}: its column \"{}\" is never used (no expression reads {}.{})",
                    d.path.display(),
                    c.name,
                    if files.len() == 1 { "data" } else { &d.name },
                    c.name
                ));
            }
        }
    }
    for call in &calls {
        for (a, b) in call.signal.source.summed() {
            let (var, (file, column)) = match (a, b) {
                (Source::Var(v), Source::Data { file, column })
                | (Source::Data { file, column }, Source::Var(v)) => (v, (file, column)),
                _ => continue,
            };
            let Ok(d) = crate::data::find(files, file) else {
                continue;
            };
            let Some(c) = d.column(column) else { continue };
            if let (Some(du), Some(vu)) = (&c.unit, unit(var)) {
                if unit_key(du) != unit_key(&vu) {
                    let msg = format!(
                        "data {}: {file}.{column} is in {du} but {var} is in {vu}, and {call} \
                         adds or subtracts them: expected the same unit",
                        d.path.display()
                    );
                    if !out.contains(&msg) {
                        out.push(msg);
                    }
                }
            }
        }
    }
    out
}

/// The warnings of `study`'s measured data against the FMU described by `md` (unused
/// columns, clashing units), each case's data against the expressions.
pub fn data_warnings(
    study: &crate::study::Study,
    md: &crate::fmu::ModelDescription,
) -> Vec<String> {
    let mut exprs: Vec<&crate::expr::Expr> = study.objectives().iter().map(|o| &o.expr).collect();
    exprs.extend(study.constraints.iter().map(|c| &c.expr));
    let unit = |v: &str| md.variable(v).and_then(|v| v.unit.clone());
    let mut out = vec![];
    for case in study.simulations() {
        for w in warnings(&exprs, &case.simulation.data, &unit) {
            if !out.contains(&w) {
                out.push(w);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_case_on_the_command_line_reads_as_its_table() {
        let c = CaseSpec::parse(
            "heavy: set m1=7.2, m7=36; excitation road:class=C,speed=20; stop-time 10; window=0.5..",
        )
        .unwrap();
        assert_eq!(c.name, "heavy");
        assert_eq!(c.excitation.as_deref(), Some("road:class=C,speed=20"));
        assert_eq!(c.stop_time, Some(10.0));
        assert_eq!(c.window.as_deref(), Some("0.5.."));
        let toml::Value::Array(set) = c.set.unwrap() else {
            panic!()
        };
        assert_eq!(set.len(), 2);
        for (s, words) in [
            ("heavy: sett m1=1", "a case has no key \"sett\""),
            ("heavy: stop_time x", "stop_time \"x\" is not a number"),
            ("heavy: window 0..1; window 0..2", "window is given twice"),
            ("heavy: set", "\"set\" has no value"),
        ] {
            let e = CaseSpec::parse(s).unwrap_err();
            assert!(e.contains(words), "{s}: {e}");
        }
    }

    #[test]
    fn unused_columns_and_clashing_units_are_warned() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.csv");
        std::fs::write(&p, "time,a1 [m/s^2],x1 [mm],q\n0,0,0,0\n1,1,1,1\n").unwrap();
        let d = Data::read(&p).unwrap();
        let e = crate::expr::Expr::parse("rms(a1 - data.a1) + peak(x1 - data.x1)").unwrap();
        let unit = |v: &str| Some(if v == "a1" { "m/s2" } else { "m" }.to_string());
        let w = warnings(&[&e], &[d], &unit);
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(
            w[0].contains("its column \"q\" is never used (no expression reads data.q)"),
            "{w:?}"
        );
        assert!(w[1].contains("data.x1 is in mm but x1 is in m"), "{w:?}");
    }

    #[test]
    fn constraints_without_a_case_hold_in_every_case() {
        let case = |n: &str| Case {
            name: n.into(),
            simulation: crate::simulation::Simulation {
                excitation: Excitation::None,
                inputs: vec![],
                set: vec![],
                stop_time: 1.0,
                window: Window { from: 0.0, to: 1.0 },
                data: vec![],
            },
        };
        let cs = vec![
            Constraint::parse("peak(sag) <= 0.04").unwrap(),
            Constraint::parse("peak(x1)@light <= 0.1").unwrap(),
        ];
        let out = per_case(cs, &[case("light"), case("heavy")]);
        let text: Vec<String> = out.iter().map(|c| c.to_string()).collect();
        assert_eq!(
            text,
            [
                "peak(sag)@light <= 0.04",
                "peak(sag)@heavy <= 0.04",
                "peak(x1)@light <= 0.1"
            ]
        );
    }
}
