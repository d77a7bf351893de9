//! What a finished study produced, as plain data: the points scored, the run's counts, and
//! what the analysis after the GA found (time histories, peaks, parameters on a bound, the
//! weighted rms of the objective's weighted signals against the comfort ranges, the
//! objective map). [`run`](crate::run) and [`analysis`](crate::analysis) fill it in;
//! [`report`](crate::report) only renders it.

use crate::comfort::{Reaction, Weighting};
use crate::ga::{Record, Termination};
use crate::study::Study;
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct Named {
    pub name: String,
    pub value: f64,
}

/// A point of the search space with its objective.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    pub params: Vec<Named>,
    pub objective: f64,
    /// The objective's additive terms, weighted (labels such as `1.5*peak(a1)`): they sum
    /// to `objective`.
    pub terms: Vec<Named>,
    /// Each distinct metric's raw, unweighted value (labels such as `peak(a1)`), those of
    /// the objective first, then those only the other objectives and the constraints use.
    pub metrics: Vec<Named>,
    /// Every objective's value (labelled by its expression) in a study of several.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub objectives: Vec<Named>,
    /// Each constraint at this point.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<ConstraintValue>,
    /// Whether every constraint holds (true without constraints).
    pub feasible: bool,
    /// The total normalised violation (0 when feasible).
    pub violation: f64,
}

/// A constraint's value at a point, and how far it is from its limit.
#[derive(Clone, Debug, Serialize)]
pub struct ConstraintValue {
    /// The constraint as written, e.g. `peak(ssws) <= 0.04`.
    pub constraint: String,
    /// The constrained expression's value.
    pub value: f64,
    pub limit: f64,
    /// How far the value lies on the allowed side of the limit (negative: violated), in the
    /// value's units.
    pub margin: f64,
    pub satisfied: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct FmuInfo {
    pub path: String,
    pub guid: String,
    pub model_name: String,
}

impl FmuInfo {
    pub fn of(fmu: &crate::fmu::Fmu) -> FmuInfo {
        FmuInfo {
            path: fmu.path.display().to_string(),
            guid: fmu.description.guid.clone(),
            model_name: fmu.description.model_name.clone(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Bound {
    Lower,
    Upper,
}

/// A parameter of the optimum that lies on one of its bounds (within [`ON_BOUND`],
/// relative): the search would have gone further, so the bounds decide the answer.
#[derive(Clone, Debug, Serialize)]
pub struct OnBound {
    pub name: String,
    pub value: f64,
    pub bound: Bound,
    /// The bound's value.
    pub limit: f64,
}

/// How close to a bound (relative to the larger bound's magnitude) counts as on it.
pub const ON_BOUND: f64 = 1e-9;

impl std::fmt::Display for OnBound {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let which = match self.bound {
            Bound::Lower => "lower",
            Bound::Upper => "upper",
        };
        write!(
            f,
            "{} = {} lies on its {which} bound",
            self.name, self.value
        )?;
        if self.value != self.limit {
            write!(f, " ({})", self.limit)?;
        }
        Ok(())
    }
}

/// Peak |y| of one output over the window, passive and optimum, and the published values
/// beside them where a paper gives them.
#[derive(Clone, Debug, Serialize)]
pub struct Peak {
    pub output: String,
    pub passive: Option<f64>,
    pub optimum: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper_passive: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper_ga: Option<f64>,
}

/// A weighted rms over the study's window and the ISO 2631-1 Annex C comfort ranges it
/// falls in (none when they do not apply to the signal).
#[derive(Clone, Debug, Serialize)]
pub struct Rated {
    pub rms: f64,
    pub ranges: Vec<Reaction>,
}

/// One weighted signal of the objective (`wk(a1)`; `seat(y)` reads `wk(y)` and `wk(exc.a)`):
/// its weighted rms over the study's window, passive and optimum, against the comfort ranges.
#[derive(Clone, Debug, Serialize)]
pub struct Comfort {
    /// As written in expressions, e.g. `wk(a1)`.
    pub signal: String,
    /// The load case it was simulated in ("" for a study without cases).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub case: String,
    /// The unweighted signal's unit, which its weighting keeps ("" when the FMU gives none).
    pub unit: String,
    /// Why the comfort ranges are not given, when they are not (a signal that is not an
    /// acceleration in m/s², or the motion-sickness weighting Wf).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unrated: Option<String>,
    pub passive: Option<Rated>,
    pub optimum: Rated,
}

/// Time histories at every communication point from t = 0.
#[derive(Clone, Debug)]
pub struct Traces {
    pub t: Vec<f64>,
    pub names: Vec<String>,
    /// Each output's unit as the model description gives it ("" when it gives none).
    pub units: Vec<String>,
    /// What each output is, for titles.
    pub labels: Vec<String>,
    /// One column per name; `None` when the study has no passive point.
    pub passive: Option<Vec<Vec<f64>>>,
    pub optimum: Vec<Vec<f64>>,
    /// At the study's reference point, when it has one (drawn in report.html only).
    pub reference: Option<Vec<Vec<f64>>>,
}

impl Traces {
    /// The same histories up to time `until` (s).
    pub fn until(&self, until: f64) -> Traces {
        self.between(f64::NEG_INFINITY, until)
    }

    /// The same histories from time `from` to `to` (s).
    pub fn between(&self, from: f64, to: f64) -> Traces {
        let a = self.t.partition_point(|&t| t < from - 1e-12);
        let n = self.t.partition_point(|&t| t <= to + 1e-12).max(a);
        let cut = |c: &Vec<Vec<f64>>| c.iter().map(|v| v[a..n].to_vec()).collect();
        Traces {
            t: self.t[a..n].to_vec(),
            passive: self.passive.as_ref().map(cut),
            optimum: cut(&self.optimum),
            reference: self.reference.as_ref().map(cut),
            names: self.names.clone(),
            units: self.units.clone(),
            labels: self.labels.clone(),
        }
    }

    /// An output's unit as the model description gives it ("" when unknown or not traced).
    pub fn unit(&self, name: &str) -> &str {
        self.names
            .iter()
            .position(|n| n == name)
            .map_or("", |j| self.units[j].as_str())
    }

    pub fn label<'a>(&'a self, name: &'a str) -> &'a str {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|j| self.labels[j].as_str())
            .unwrap_or(name)
    }
}

/// A figure of time histories: which outputs, under which title and caption.
#[derive(Clone, Debug)]
pub struct Group {
    /// File name part, e.g. `accelerations`.
    pub stem: String,
    /// What the panels show, e.g. "Accelerations".
    pub title: String,
    pub caption: String,
    pub names: Vec<String>,
}

/// The objective's weighted signals, each as it is and weighted, passive and optimum.
#[derive(Clone, Debug)]
pub struct Weighted {
    /// In the order of [`Expr::weighted_signals`](crate::expr::Expr::weighted_signals).
    pub signals: Vec<WeightedSignal>,
    /// Two columns per signal, in its order: the signal as it is (named `a1`), then
    /// weighted (named `wk(a1)`).
    pub traces: Traces,
}

#[derive(Clone, Debug)]
pub struct WeightedSignal {
    /// As written in expressions, e.g. `wk(a1)`.
    pub signal: String,
    pub weighting: Weighting,
    /// Its columns in [`Weighted::traces`]: as it is, weighted.
    pub columns: (usize, usize),
}

/// The objective over a grid of two parameters; `z[i][j]` at `(x[i], y[j])`, +inf where the
/// simulation failed.
#[derive(Clone, Debug)]
pub struct HeatMap {
    pub names: [String; 2],
    pub units: [String; 2],
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<Vec<f64>>,
    pub bounds: [(f64, f64); 2],
    /// `feasible[i][j]`: whether every constraint holds at `(x[i], y[j])`; empty without
    /// constraints.
    pub feasible: Vec<Vec<bool>>,
}

/// What the report draws for one study, beside its [`StudyResult`].
#[derive(Clone, Debug)]
pub struct Histories {
    pub traces: Traces,
    pub groups: Vec<Group>,
    /// Outputs the figures would show but the FMU lacks.
    pub missing: Vec<String>,
    /// Outputs of the FMU left out, past the number traced.
    pub untraced: usize,
    /// The objective's weighted signals; `None` when it has none.
    pub weighted: Option<Weighted>,
    /// Some designs of the Pareto front, for picking in report.html; `None` for one objective
    /// or an empty front.
    pub front: Option<FrontTraces>,
}

/// Time histories of some designs of a Pareto front: its extremes (the lowest of each
/// objective), its compromise and up to [`FRONT_TRACED`](crate::analysis::FRONT_TRACED)
/// spread evenly along it (by the first objective), for the outputs the objectives and
/// constraints read.
#[derive(Clone, Debug)]
pub struct FrontTraces {
    /// Indices into [`StudyResult::front`], ascending.
    pub designs: Vec<usize>,
    pub t: Vec<f64>,
    pub names: Vec<String>,
    pub units: Vec<String>,
    /// `columns[d][j]`: design `designs[d]`, output `names[j]`, at every communication point.
    pub columns: Vec<Vec<Vec<f64>>>,
}

/// What the Nelder–Mead refinement after the GA did ([`crate::refine`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Refinement {
    /// The GA's optimum and its objective, where the refinement started.
    pub from: Vec<f64>,
    pub from_objective: f64,
    pub objective: f64,
    pub iterations: usize,
    /// Co-simulations (designs times load cases), as [`StudyResult::simulations`].
    pub simulations: usize,
    pub converged: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct StudyResult {
    pub study: Study,
    pub fmu: FmuInfo,
    pub threads: usize,
    /// The FMU's inputs as driven: the study's bindings and the defaults.
    pub inputs: Vec<crate::study::Binding>,
    pub optimum: Point,
    /// At the FMU's start values (the "currently used" design), when it has them.
    pub passive: Option<Point>,
    /// At the study's reference point, when it has one (for the paper's studies, the
    /// paper's published optimum).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<Point>,
    pub generations: usize,
    pub termination: Termination,
    /// Candidates the GA asked for.
    pub evaluations: usize,
    /// Co-simulations run: the designs simulated times the load cases, each design being
    /// simulated once in every case (repeated candidates are looked up, not re-simulated).
    pub simulations: usize,
    /// Co-simulations that failed (scored +inf).
    pub failures: usize,
    pub failure_examples: Vec<String>,
    /// Wall time of the GA (s).
    pub time: f64,
    /// Parameters of the optimum that lie on a bound.
    pub on_bounds: Vec<OnBound>,
    /// Peak |y| of the traced outputs, passive and optimum (filled in by the analysis).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub peaks: Vec<Peak>,
    /// The weighted rms of the objective's weighted signals against the comfort ranges
    /// (filled in by the analysis; empty when the objective weights nothing).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub comfort: Vec<Comfort>,
    #[serde(skip)]
    pub records: Vec<Record>,
    /// For several objectives: every feasible design found that no other dominates, by the
    /// first objective. `optimum` is then its compromise design, the one nearest the ideal
    /// point with each objective scaled by its range on the front (or, when nothing
    /// feasible was found, the least violating design).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub front: Vec<Point>,
    /// The hypervolume's reference point and the final front's hypervolume (two objectives).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hypervolume: Option<Hypervolume>,
    #[serde(skip)]
    pub pareto_records: Vec<crate::ga::nsga2::Record>,
    /// The local refinement after the GA (`refine`), when there was one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refinement: Option<Refinement>,
}

impl StudyResult {
    /// The points scored, labelled: the optimum, then the passive and reference points when
    /// there are.
    pub fn points(&self) -> Vec<(&'static str, &Point)> {
        [
            ("optimum", Some(&self.optimum)),
            ("passive", self.passive.as_ref()),
            ("reference", self.reference.as_ref()),
        ]
        .into_iter()
        .filter_map(|(l, p)| p.map(|p| (l, p)))
        .collect()
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Hypervolume {
    pub reference: Vec<f64>,
    pub value: f64,
}

/// A fit's simulated signal against the measured one it is fitted to (an objective's
/// `rms(a1 - data.a1)`): both at the communication points from t = 0 (the measurement
/// interpolated onto them), and the residual over the metric's window.
#[derive(Clone, Debug)]
pub struct Fit {
    /// The simulated output, e.g. `a1`.
    pub output: String,
    /// The measured column as written, e.g. `data.a1`.
    pub data: String,
    /// The output's unit ("" when the FMU gives none).
    pub unit: String,
    pub t: Vec<f64>,
    /// NaN where the file has no sample (outside its times).
    pub measured: Vec<f64>,
    /// At the optimum.
    pub fitted: Vec<f64>,
    /// The window (s) the residual is over.
    pub window: (f64, f64),
    /// `rms(fitted − measured)` over the window (trapezoidal, as the metric `rms`).
    pub residual_rms: f64,
    /// `rms(measured)` over the window.
    pub measured_rms: f64,
}

impl Fit {
    /// The residual over the measurement's rms.
    pub fn normalised(&self) -> f64 {
        self.residual_rms / self.measured_rms
    }
}

/// What the analysis after the GA adds to a study's result for the report.
#[derive(Clone, Debug, Default)]
pub struct Analysis {
    /// `None` when the histories could not be simulated.
    pub histories: Option<Histories>,
    /// `None` without a map (not two parameters, or not asked for).
    pub heat: Option<HeatMap>,
    /// The frequency response, when asked for or when a frequency metric is used.
    pub frequency: Option<crate::response::FrequencyResponse>,
    /// The fits of the objectives and constraints (measured against simulated signals).
    pub fits: Vec<Fit>,
}
