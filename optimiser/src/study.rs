//! A study: which parameters over which bounds, on which floor, scored how, with which GA
//! settings and seed. The paper's two studies are the default.

pub use crate::constraint::Constraint;
pub use crate::drive::{Binding, Drive, Setting};
use crate::excitation::Excitation;
use crate::expr::Window;
use crate::ga::nsga2::Operators;
use crate::ga::Settings;
use crate::objective::Objective;
use serde::Serialize;

/// One optimised parameter and its bounds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamRange {
    pub name: String,
    pub lo: f64,
    pub hi: f64,
}

impl ParamRange {
    /// `NAME=LO..HI`.
    pub fn parse(s: &str) -> Result<ParamRange, String> {
        let bad = |what: &str| {
            format!("--param \"{s}\": {what}; expected NAME=LO..HI, e.g. k_se=5000..300000")
        };
        let (name, range) = s.split_once('=').ok_or_else(|| bad("no '='"))?;
        let (lo, hi) = range
            .split_once("..")
            .ok_or_else(|| bad("no '..' between the bounds"))?;
        let num = |v: &str| v.trim().parse::<f64>().ok().filter(|x| x.is_finite());
        let (lo, hi) = match (num(lo), num(hi)) {
            (Some(l), Some(h)) => (l, h),
            _ => return Err(bad("a bound is not a finite number")),
        };
        if lo >= hi {
            return Err(bad(&format!(
                "lower bound {lo} is not below upper bound {hi}"
            )));
        }
        let name = name.trim();
        if name.is_empty() {
            return Err(bad("no name"));
        }
        Ok(ParamRange {
            name: name.into(),
            lo,
            hi,
        })
    }
}

/// The default bounds: the paper's Table 2 with its lost digit restored.
pub fn paper_params() -> Vec<ParamRange> {
    vec![
        ParamRange {
            name: "k_se".into(),
            lo: 5000.0,
            hi: 300000.0,
        },
        ParamRange {
            name: "c_se".into(),
            lo: 50.0,
            hi: 1000.0,
        },
    ]
}

#[derive(Clone, Debug, Serialize)]
pub struct Study {
    pub name: String,
    #[serde(serialize_with = "describe")]
    pub excitation: Excitation,
    pub objective: Objective,
    /// The second and later objectives: with any, the study looks for the Pareto front of
    /// all of them with NSGA-II instead of minimising `objective` alone.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub further_objectives: Vec<Objective>,
    /// Every design must satisfy these (Deb's feasibility rules rank those that do not).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<Constraint>,
    pub params: Vec<ParamRange>,
    /// FMU inputs bound explicitly; `x_b = x` and `v_b = v` are added for an FMU that has
    /// those inputs (unless bound here or the excitation is `none`), and any other input keeps
    /// its start value.
    pub inputs: Vec<Binding>,
    /// Parameters held at a value for the study, set before initialisation.
    pub set: Vec<Setting>,
    /// End of the window (s); it starts at 0.
    pub stop_time: f64,
    /// Communication step (s).
    pub step: f64,
    /// The window of every metric (s), `0..stop_time` unless narrowed.
    pub window: Window,
    pub ga: Settings,
    /// NSGA-II's operators, for a study of several objectives.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nsga2: Option<Operators>,
    /// The hypervolume's reference point (one value per objective); `None`: from the first
    /// feasible front found ([`crate::ga::nsga2::Reference::FirstNadir`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hv_reference: Option<Vec<f64>>,
    pub seed: u64,
    /// A point to score beside the optimum (for the paper's studies, its published optimum).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<Reference>,
    /// Measured data, whose columns expressions read as `data.NAME` or `FILE.NAME`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub data: Vec<crate::data::Data>,
    /// Refine the GA's optimum by Nelder–Mead ([`crate::refine`]), for a smooth objective.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub refine: bool,
    /// The load cases, each simulated for every candidate; none: the study is its one case.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cases: Vec<Case>,
}

/// One load case: a simulation setting of the study (its keys are the study's own).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Case {
    pub name: String,
    #[serde(serialize_with = "describe")]
    pub excitation: Excitation,
    pub inputs: Vec<Binding>,
    pub set: Vec<Setting>,
    pub stop_time: f64,
    pub window: Window,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub data: Vec<crate::data::Data>,
}

impl Case {
    /// How the case drives the FMU besides the optimised parameters.
    pub fn drive(&self) -> Drive {
        Drive {
            inputs: self.inputs.clone(),
            set: self.set.clone(),
            floor: self.excitation != Excitation::None,
        }
    }
}

/// A design scored beside the optimum found, e.g. a published one.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reference {
    /// What it is, e.g. "the paper's GA optimum".
    pub label: String,
    /// One value per optimised parameter, in their order.
    pub params: Vec<f64>,
}

fn describe<S: serde::Serializer>(e: &Excitation, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&e.describe())
}

impl Study {
    /// The simulations of one candidate: the load cases, or the study itself as its one
    /// (unnamed) case.
    pub fn simulations(&self) -> Vec<Case> {
        if !self.cases.is_empty() {
            return self.cases.clone();
        }
        vec![Case {
            name: String::new(),
            excitation: self.excitation.clone(),
            inputs: self.inputs.clone(),
            set: self.set.clone(),
            stop_time: self.stop_time,
            window: self.window,
            data: self.data.clone(),
        }]
    }

    /// Whether the study has named load cases.
    pub fn has_cases(&self) -> bool {
        !self.cases.is_empty()
    }

    /// Every objective, the first one first.
    pub fn objectives(&self) -> Vec<&Objective> {
        std::iter::once(&self.objective)
            .chain(&self.further_objectives)
            .collect()
    }

    /// Whether the study looks for a Pareto front (several objectives).
    pub fn is_pareto(&self) -> bool {
        !self.further_objectives.is_empty()
    }

    /// Checks the window: a positive step that divides a positive stop time.
    pub fn check_window(&self) -> Result<(), String> {
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(format!(
                "--step {}: expected a finite step > 0 s",
                self.step
            ));
        }
        for c in self.simulations() {
            let ctx = |e: String| {
                if c.name.is_empty() {
                    e
                } else {
                    format!("case {}: {e}", c.name)
                }
            };
            check_case_window(&c, self.step).map_err(ctx)?;
        }
        Ok(())
    }

    /// How the study drives the FMU besides the optimised parameters.
    pub fn drive(&self) -> Drive {
        Drive {
            inputs: self.inputs.clone(),
            set: self.set.clone(),
            floor: self.excitation != Excitation::None,
        }
    }

    /// Checks the inputs and held parameters against the excitation and the optimised
    /// parameters (what can be checked without the FMU).
    pub fn check_inputs(&self) -> Result<(), String> {
        let params: Vec<String> = self.params.iter().map(|p| p.name.clone()).collect();
        for c in self.simulations() {
            c.drive().check(&params).map_err(|e| {
                if c.name.is_empty() {
                    e
                } else {
                    format!("case {}: {e}", c.name)
                }
            })?;
        }
        Ok(())
    }
}

/// A case's stop time, window and CSV floor against the step.
fn check_case_window(c: &Case, step: f64) -> Result<(), String> {
    if !(c.stop_time.is_finite() && c.stop_time > 0.0) {
        return Err(format!(
            "--stop-time {}: expected a finite time > 0 s",
            c.stop_time
        ));
    }
    if let (Excitation::Csv { path, t, .. }, Some(last)) = (&c.excitation, c.excitation.last_time())
    {
        if c.stop_time > last + 1e-9 * last.abs().max(1.0) {
            return Err(format!(
                "--stop-time {} s is past the end of {} (last time {} s)",
                c.stop_time,
                path.display(),
                crate::table::show(last)
            ));
        }
        if t[0] > 1e-12 {
            return Err(format!(
                "{} starts at {} s: expected its first time at 0 s (the window starts at 0)",
                path.display(),
                crate::table::show(t[0])
            ));
        }
    }
    if !whole_steps(c.stop_time, step) {
        return Err(format!(
            "--stop-time {} is not a whole number of --step {}: expected stop = n·step",
            c.stop_time, step
        ));
    }
    c.window
        .check(c.stop_time)
        .map_err(|e| format!("--window {}..{}: {e}", c.window.from, c.window.to))
}

/// Whether `stop` is a whole number (at least 1) of steps `step`.
pub fn whole_steps(stop: f64, step: f64) -> bool {
    let n = (stop / step).round();
    n >= 1.0 && (n * step - stop).abs() <= 1e-9 * stop
}
