//! Expressions resolved for one study: against the FMU's observable variables, the floor
//! (the excitation's own signals) and the window.
//!
//! A [`Plan`] holds the distinct metric calls of several expressions (an objective and,
//! later, constraints share one simulation), each made of streaming statistics of a signal
//! over a range of communication points. A simulation starts [`Accumulators`], pushes the
//! FMU's outputs at every communication point (the excitation's signals come from the
//! floor, sampled and weighted once per study), and reads the metric values; each
//! [`Compiled`] expression evaluates from them.
//!
//! Conventions: a sample `t_k = k h` is in a window `[from, to]` when `from ≤ t_k ≤ to`;
//! weighting filters run from `t = 0` at rest whatever the window, so a window leaves out a
//! start-up transient without restarting the filter; `seat(y)` is
//! `100 · rms(wk(y))/rms(wk(exc.a))` over the same window. Frequency metrics (`tf`,
//! `peak_tf`, `resonance`, `band_rms`) record their signals over the study window and take
//! Welch's estimates of them at the end ([`crate::spectral`]); a floor signal's segment
//! transforms are taken once per study.

use super::ast::{CaseAgg, Exc, Func, MetricCall, MetricKind, Node, Op, Signal, Source};
use super::{Expr, ExprError};
use crate::comfort::stats::{max_abs, Integral, Peak, RunningRms};
use crate::comfort::{Filter, Weighting};
use crate::data::Data;
use crate::excitation::Floor;
use crate::spectral::{Segments, Spectra, Welch};
use serde::Serialize;
use std::sync::Arc;

/// The integration time of the running rms behind MTVV (ISO 2631-1 §6.3.1), s.
pub const MTVV_TAU: f64 = 1.0;

/// The study-wide window of every metric (s); a call's `from=`/`to=` replaces either end.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Window {
    pub from: f64,
    pub to: f64,
}

impl Window {
    /// `FROM..TO`, `FROM..` (to the end of the run) or `..TO`; either end may be omitted,
    /// `end` (s) standing for the end of the run.
    pub fn parse(s: &str, end: f64) -> Result<Window, String> {
        let bad = |what: String| {
            format!("--window \"{s}\": {what}; expected FROM..TO in seconds, e.g. 0.5..5 or 0.5..")
        };
        let (a, b) = s
            .split_once("..")
            .ok_or_else(|| bad("no '..' between the ends".into()))?;
        let num = |v: &str, default: f64| -> Result<f64, String> {
            let v = v.trim();
            if v.is_empty() {
                return Ok(default);
            }
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("\"{v}\" is not a finite number")))
        };
        let w = Window {
            from: num(a, 0.0)?,
            to: num(b, end)?,
        };
        w.check(end).map_err(bad)?;
        Ok(w)
    }

    /// The communication points `k0..=k1` it holds (`from ≤ k h ≤ to`, within rounding) in a
    /// run of `steps` steps of `h` (s).
    pub fn samples(&self, h: f64, steps: usize) -> (usize, usize) {
        let k0 = ((self.from / h) - 1e-9).ceil().max(0.0) as usize;
        let k1 = (((self.to / h) + 1e-9).floor() as usize).min(steps);
        (k0, k1)
    }

    /// Within the run `0..end` and not empty.
    pub fn check(&self, end: f64) -> Result<(), String> {
        if self.from < 0.0 {
            return Err(format!(
                "it starts at {} s, before the run starts at 0 s",
                self.from
            ));
        }
        if self.to > end * (1.0 + 1e-12) {
            return Err(format!(
                "it ends at {} s, after the run ends at {end} s",
                self.to
            ));
        }
        if self.from >= self.to {
            return Err(format!(
                "it is empty: from {} s is not before to {} s",
                self.from, self.to
            ));
        }
        Ok(())
    }
}

/// Where a signal's samples come from.
#[derive(Clone, Copy, Debug)]
enum Feed {
    /// `outputs[i]`, through `filters[j]` when weighted.
    Fmu {
        output: usize,
        filter: Option<usize>,
    },
    /// Sampled (and weighted) once per study: `exc[i]` (the floor's signals, measured data).
    Exc(usize),
    /// Signal arithmetic, `derived[i]` evaluated at every sample, through `filters[j]` when
    /// weighted.
    Derived { prog: usize, filter: Option<usize> },
}

/// Signal arithmetic over a sample: the FMU's outputs and the study's sampled signals.
#[derive(Clone, Debug)]
enum Prog {
    Output(usize),
    Exc(usize),
    Num(f64),
    Neg(Box<Prog>),
    Bin(Op, Box<Prog>, Box<Prog>),
}

impl Prog {
    #[inline]
    fn eval(&self, y: &[f64], exc: &[Vec<f64>], k: usize) -> f64 {
        match self {
            Prog::Output(i) => y[*i],
            Prog::Exc(e) => exc[*e].get(k).copied().unwrap_or(f64::NAN),
            Prog::Num(v) => *v,
            Prog::Neg(x) => -x.eval(y, exc, k),
            Prog::Bin(op, l, r) => op.apply(l.eval(y, exc, k), r.eval(y, exc, k)),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum StatKind {
    Peak,
    Square,
    Fourth,
    Running,
    /// Every sample, for a spectral estimate.
    Record,
}

/// One statistic of one signal over communication points `k0..=k1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct StatPlan {
    signal: usize,
    kind: StatKind,
    k0: usize,
    k1: usize,
}

/// How a metric's value is formed from the statistics.
#[derive(Clone, Copy, Debug)]
enum MetricPlan {
    Peak(usize),
    Rms(usize),
    Vdv(usize),
    Mtvv(usize),
    Crest {
        peak: usize,
        square: usize,
    },
    Seat {
        seat: usize,
        floor: usize,
    },
    /// `freqs[i]`.
    Freq(usize),
}

/// Where a frequency metric's samples come from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Record {
    /// A [`StatKind::Record`] statistic.
    Stat(usize),
    /// `exc[exc][k0..=k1]`.
    Exc { exc: usize, k0: usize, k1: usize },
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum FreqWhat {
    Tf(f64),
    PeakTf(f64, f64),
    Resonance(f64, f64),
    BandRms(f64, f64),
}

/// One frequency metric: its output's and input's records, the estimator, and the input's
/// segment transforms when the input is the floor's (the same for every candidate).
#[derive(Clone, Debug)]
struct FreqPlan {
    what: FreqWhat,
    out: Record,
    input: Option<Record>,
    welch: usize,
    input_segments: Option<Arc<Segments>>,
}

/// The distinct metric calls of some expressions, resolved.
#[derive(Clone, Debug)]
pub struct Plan {
    outputs: Vec<String>,
    signals: Vec<(Source, Option<Weighting>)>,
    feeds: Vec<Feed>,
    /// Prototype filters at rest, one per weighted FMU signal.
    filters: Vec<Filter>,
    exc: Vec<Vec<f64>>,
    derived: Vec<Prog>,
    stats: Vec<StatPlan>,
    metrics: Vec<MetricPlan>,
    labels: Vec<String>,
    freqs: Vec<FreqPlan>,
    welch: Vec<Welch>,
    h: f64,
    running_samples: usize,
    /// Filled in once resolved ([`Plan::finish`]): the output each filter weights (an index
    /// past the outputs is a derived signal's), the statistics by kind as slots of the
    /// sample buffer, and where each statistic went.
    filter_inputs: Vec<usize>,
    /// One per statistic, in its order: which input it reads, over which points.
    ops: Vec<Slot>,
    /// Where each statistic lives in [`Accumulators`].
    placed: Vec<Place>,
}

/// Peaks of outputs as they are (an objective of three peaks, say) take a lean loop of their
/// own; every other statistic the general one.
#[derive(Clone, Copy, Debug)]
enum Place {
    Direct(usize),
    Live(usize),
}

/// A statistic's step: its input (an output as it is, or a slot of the per-sample buffer of
/// weighted outputs and excitation signals), its range of points, its state.
#[derive(Clone, Copy, Debug)]
struct Slot {
    kind: StatKind,
    buffered: bool,
    input: usize,
    k0: usize,
    k1: usize,
}

/// A compiled expression: metric calls replaced by their index among the plan's metrics.
#[derive(Clone, Debug)]
enum Code {
    Num(f64),
    Neg(Box<Code>),
    Bin(Op, Box<Code>, Box<Code>),
    Func(Func, Vec<Code>),
    Metric(usize),
    Mean(Vec<Code>),
}

impl Code {
    fn eval(&self, m: &[f64]) -> f64 {
        match self {
            Code::Num(v) => *v,
            Code::Neg(x) => -x.eval(m),
            Code::Bin(op, l, r) => {
                let (a, b) = (l.eval(m), r.eval(m));
                op.apply(a, b)
            }
            Code::Func(f, args) => {
                let mut vals = args.iter().map(|a| a.eval(m));
                match f {
                    Func::Abs => vals.next().unwrap_or(f64::NAN).abs(),
                    // NaN propagates (f64::min/max would drop it).
                    Func::Min => vals.fold(f64::INFINITY, |acc, v| {
                        if v.is_nan() || acc.is_nan() {
                            f64::NAN
                        } else {
                            acc.min(v)
                        }
                    }),
                    Func::Max => vals.fold(f64::NEG_INFINITY, |acc, v| {
                        if v.is_nan() || acc.is_nan() {
                            f64::NAN
                        } else {
                            acc.max(v)
                        }
                    }),
                }
            }
            Code::Metric(i) => m[*i],
            Code::Mean(args) => args.iter().map(|a| a.eval(m)).sum::<f64>() / args.len() as f64,
        }
    }

    /// Its metric indices moved by `offset` (a case's metrics among all cases').
    fn shift(&mut self, case: &dyn Fn(usize) -> usize) {
        match self {
            Code::Num(_) => {}
            Code::Neg(x) => x.shift(case),
            Code::Bin(_, l, r) => {
                l.shift(case);
                r.shift(case);
            }
            Code::Func(_, args) | Code::Mean(args) => args.iter_mut().for_each(|a| a.shift(case)),
            Code::Metric(i) => *i = case(*i),
        }
    }
}

/// An expression ready to evaluate from a plan's metric values.
#[derive(Clone, Debug)]
pub struct Compiled {
    code: Code,
    /// The top-level additive terms, signed.
    terms: Vec<(String, bool, Code)>,
}

impl Compiled {
    /// The expression's value from the plan's metric values ([`Accumulators::metrics`]).
    pub fn eval(&self, metrics: &[f64]) -> f64 {
        self.code.eval(metrics)
    }

    /// Each top-level term's signed contribution (they add up to [`Compiled::eval`]).
    pub fn terms(&self, metrics: &[f64]) -> Vec<f64> {
        self.terms
            .iter()
            .map(|(_, neg, c)| {
                let v = c.eval(metrics);
                if *neg {
                    -v
                } else {
                    v
                }
            })
            .collect()
    }

    /// Their labels, as [`Expr::term_labels`].
    pub fn term_labels(&self) -> Vec<&str> {
        self.terms.iter().map(|(l, ..)| l.as_str()).collect()
    }
}

/// A few names close to `name` (by Jaro–Winkler similarity), best first.
fn close_names(name: &str, names: &[String]) -> Vec<String> {
    let mut scored: Vec<(f64, &String)> = names
        .iter()
        .map(|n| (strsim::jaro_winkler(name, n), n))
        .filter(|(s, _)| *s > 0.6)
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    scored.into_iter().take(5).map(|(_, n)| n.clone()).collect()
}

struct Builder<'a> {
    plan: Plan,
    observable: &'a [String],
    floor: &'a Floor,
    window: Window,
    data: &'a [Data],
}

/// One load case of a study as the expressions see it: the FMU's observable variables, the
/// floor, the window and the measured data.
#[derive(Clone, Copy)]
pub struct CaseInput<'a> {
    pub name: &'a str,
    pub observable: &'a [String],
    pub floor: &'a Floor,
    pub window: Window,
    pub data: &'a [Data],
}

/// The builders of every case, and whether the cases are named (a study with `[[case]]`s):
/// then every metric must say its case (`@case`, `max_case`, `mean_case`).
struct Compiler<'a> {
    cases: Vec<Builder<'a>>,
    names: Vec<&'a str>,
    named: bool,
}

/// Metric indices of case `c` are encoded `c * CASE + i` until every case's count is known.
const CASE: usize = 1 << 32;

impl Compiler<'_> {
    fn compile(&mut self, n: &Node, src: &str, case: Option<usize>) -> Result<Code, ExprError> {
        Ok(match n {
            Node::Num(v) => Code::Num(*v),
            Node::Neg(x) => Code::Neg(Box::new(self.compile(x, src, case)?)),
            Node::Bin(op, l, r) => Code::Bin(
                *op,
                Box::new(self.compile(l, src, case)?),
                Box::new(self.compile(r, src, case)?),
            ),
            Node::Func(f, args) => Code::Func(
                *f,
                args.iter()
                    .map(|a| self.compile(a, src, case))
                    .collect::<Result<_, _>>()?,
            ),
            Node::Metric(m) => {
                let c = match case {
                    Some(c) => c,
                    None if !self.named => 0,
                    None => {
                        return Err(ExprError::new(
                            src,
                            m.col.0,
                            format!(
                                "{m} names no load case, and the study has cases {}: expected                                  {m}@CASE, or max_case(..) or mean_case(..) around it",
                                self.names.join(", ")
                            ),
                        ))
                    }
                };
                Code::Metric(c * CASE + self.cases[c].metric(m, src)?)
            }
            Node::At(x, name, col) => {
                let Some(c) = self
                    .names
                    .iter()
                    .position(|n| n == name)
                    .filter(|_| self.named)
                else {
                    let msg = if self.named {
                        format!(
                            "the study has no case \"{name}\": its cases are {}",
                            self.names.join(", ")
                        )
                    } else {
                        format!("the study has no load cases, so \"@{name}\" names none: add [[case]] tables to the study file or --case")
                    };
                    return Err(ExprError::new(src, col.0, msg));
                };
                self.compile(x, src, Some(c))?
            }
            Node::Cases(agg, x) => {
                let each = (0..self.cases.len())
                    .map(|c| self.compile(x, src, Some(c)))
                    .collect::<Result<Vec<_>, _>>()?;
                match agg {
                    CaseAgg::Max => Code::Func(Func::Max, each),
                    CaseAgg::Mean => Code::Mean(each),
                }
            }
        })
    }
}

/// Resolves `exprs` over the load cases `cases` (each case its own plan; `named`: the
/// study has `[[case]]`s, so every metric must name its case). The compiled expressions
/// evaluate from every case's metrics in one slice, case after case ([`Plan::labels`]
/// of each, in their order).
pub fn compile_cases(
    exprs: &[&Expr],
    cases: &[CaseInput],
    named: bool,
) -> Result<(Vec<Plan>, Vec<Compiled>), ExprError> {
    let mut c = Compiler {
        cases: cases
            .iter()
            .map(|k| Builder {
                plan: Plan::empty(k.floor.h),
                observable: k.observable,
                floor: k.floor,
                window: k.window,
                data: k.data,
            })
            .collect(),
        names: cases.iter().map(|k| k.name).collect(),
        named,
    };
    let mut compiled = vec![];
    for e in exprs {
        let code = c.compile(&e.root, &e.source, None)?;
        let terms = e
            .root
            .terms()
            .into_iter()
            .map(|(neg, n)| {
                Ok((
                    super::ast::term_label(neg, n),
                    neg,
                    c.compile(n, &e.source, None)?,
                ))
            })
            .collect::<Result<_, ExprError>>()?;
        compiled.push(Compiled { code, terms });
    }
    let mut plans: Vec<Plan> = c.cases.into_iter().map(|b| b.plan).collect();
    let mut offsets = vec![0];
    for p in &mut plans {
        p.finish();
        offsets.push(offsets.last().unwrap() + p.metrics.len());
    }
    let shift = |i: usize| offsets[i / CASE] + i % CASE;
    for e in &mut compiled {
        e.code.shift(&shift);
        for (_, _, t) in &mut e.terms {
            t.shift(&shift);
        }
    }
    Ok((plans, compiled))
}

impl Plan {
    /// Resolves `exprs` (the first one's metrics numbered first, in [`Expr::metric_labels`]
    /// order) against the FMU's observable Real variables (`observable`: outputs,
    /// calculated parameters, parameters, in the order an unknown name's message lists
    /// them), the floor and the study-wide window.
    pub fn new(
        exprs: &[&Expr],
        observable: &[String],
        floor: &Floor,
        window: Window,
    ) -> Result<(Plan, Vec<Compiled>), ExprError> {
        let case = CaseInput {
            name: "",
            observable,
            floor,
            window,
            data: &[],
        };
        let (mut plans, compiled) = compile_cases(exprs, &[case], false)?;
        Ok((plans.remove(0), compiled))
    }

    fn empty(h: f64) -> Plan {
        Plan {
            outputs: vec![],
            signals: vec![],
            feeds: vec![],
            filters: vec![],
            exc: vec![],
            derived: vec![],
            stats: vec![],
            metrics: vec![],
            labels: vec![],
            freqs: vec![],
            welch: vec![],
            h,
            running_samples: RunningRms::window_samples(MTVV_TAU, h),
            filter_inputs: vec![],
            ops: vec![],
            placed: vec![],
        }
    }

    /// Lays the statistics out by kind, reading from one buffer per sample, so that each
    /// sample costs a few tight loops and no dispatch.
    fn finish(&mut self) {
        let n_filters = self.filters.len();
        let (n_exc, n_outputs) = (self.exc.len(), self.outputs.len());
        self.filter_inputs = vec![0; n_filters];
        // (0, output) read as it is; (1, i) from the buffer.
        let inputs: Vec<(usize, usize)> = self
            .feeds
            .iter()
            .map(|f| match *f {
                Feed::Fmu {
                    output,
                    filter: None,
                } => (0, output),
                Feed::Fmu {
                    output,
                    filter: Some(i),
                } => {
                    self.filter_inputs[i] = output;
                    (1, i)
                }
                Feed::Exc(e) => (1, n_filters + e),
                Feed::Derived { prog, filter: None } => (1, n_filters + n_exc + prog),
                Feed::Derived {
                    prog,
                    filter: Some(i),
                } => {
                    self.filter_inputs[i] = n_outputs + prog;
                    (1, i)
                }
            })
            .collect();
        self.ops = self
            .stats
            .iter()
            .map(|s| {
                let (from, input) = inputs[s.signal];
                Slot {
                    kind: s.kind,
                    buffered: from == 1,
                    input,
                    k0: s.k0,
                    k1: s.k1,
                }
            })
            .collect();
        let (mut direct, mut live) = (0, 0);
        self.placed = self
            .ops
            .iter()
            .map(|op| {
                if op.kind == StatKind::Peak && !op.buffered {
                    direct += 1;
                    Place::Direct(direct - 1)
                } else {
                    live += 1;
                    Place::Live(live - 1)
                }
            })
            .collect();
    }

    /// The FMU variables to read at every communication point, in the order
    /// [`Accumulators::push`] takes them.
    pub fn outputs(&self) -> &[String] {
        &self.outputs
    }

    /// The labels of the distinct metric calls (`peak(a1)`), in the order of
    /// [`Accumulators::metrics`].
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// Fresh accumulators for one simulation (filters at rest).
    pub fn start(&self) -> Accumulators<'_> {
        // The points any statistic reads; later ones change no metric.
        let points = self.ops.iter().map(|op| op.k1 + 1).max().unwrap_or(0);
        self.start_as(points * self.outputs.len() <= DEFERRED_VALUES, points)
    }

    /// [`Plan::start`], the points recorded and taken at the end (`deferred`, room for
    /// `points`) or taken as they come.
    pub(super) fn start_as(&self, deferred: bool, points: usize) -> Accumulators<'_> {
        Accumulators {
            plan: self,
            k: 0,
            deferred,
            ys: Vec::with_capacity(if deferred {
                points * self.outputs.len()
            } else {
                0
            }),
            filters: self.filters.clone(),
            buffer: vec![0.0; self.filters.len() + self.exc.len() + self.derived.len()],
            direct: self
                .ops
                .iter()
                .filter(|op| op.kind == StatKind::Peak && !op.buffered)
                .map(|op| Direct {
                    input: op.input as u32,
                    k0: op.k0 as u32,
                    k1: op.k1 as u32,
                    peak: 0.0,
                })
                .collect(),
            live: self
                .ops
                .iter()
                .filter(|op| op.kind != StatKind::Peak || op.buffered)
                .map(|op| Live {
                    buffered: op.buffered,
                    input: op.input as u32,
                    k0: op.k0 as u32,
                    k1: op.k1 as u32,
                    state: match op.kind {
                        StatKind::Peak => State::Peak(Peak::default()),
                        StatKind::Square => State::Integral(Integral::new(2)),
                        StatKind::Fourth => State::Integral(Integral::new(4)),
                        StatKind::Running => State::Running(RunningRms::new(self.running_samples)),
                        StatKind::Record => State::Record(Vec::with_capacity(op.k1 - op.k0 + 1)),
                    },
                })
                .collect(),
        }
    }
}

/// The spectra of an (output, input, estimator), kept for the band metrics that read them.
type CachedSpectra = ((Record, Option<Record>, usize), Spectra);

impl Builder<'_> {
    fn metric(&mut self, m: &MetricCall, src: &str) -> Result<usize, ExprError> {
        let label = m.to_string();
        if let Some(i) = self.plan.labels.iter().position(|l| *l == label) {
            return Ok(i);
        }
        let err = |col: usize, msg: String| ExprError::new(src, col, msg);
        let h = self.floor.h;
        let steps = self.floor.steps();
        let end = steps as f64 * h;
        let w = Window {
            from: m.from.unwrap_or(self.window.from),
            to: m.to.unwrap_or(self.window.to),
        };
        w.check(end)
            .map_err(|e| err(m.col.0, format!("the window of {label}: {e}")))?;
        let (k0, k1) = w.samples(h, steps);
        if k1 <= k0 {
            return Err(err(
                m.col.0,
                format!(
                    "the window {}..{} s of {label} holds fewer than two communication points (step {h} s)",
                    w.from, w.to
                ),
            ));
        }
        // Measured data must cover the points the metric reads, from 0 when filtered (a
        // weighting runs from t = 0 at rest).
        let filtered = m.signal.weighting.is_some() || m.kind == MetricKind::Seat;
        for leaf in m.signal.source.leaves() {
            if let Source::Data { file, column } = leaf {
                let (d, _) = self.data_column(file, column, src, m.signal.col.0)?;
                let from = if filtered { 0.0 } else { k0 as f64 * h };
                d.check_covers(from, k1 as f64 * h, h)
                    .map_err(|e| err(m.signal.col.0, format!("{label}: {e}")))?;
            }
        }
        let n = self.plan.running_samples;
        if m.kind == MetricKind::Mtvv && k1 - k0 + 1 < n {
            return Err(err(
                m.col.0,
                format!(
                    "mtvv takes the largest {MTVV_TAU} s running rms, but the window of {label} is {} s: expected a window of at least {MTVV_TAU} s",
                    (k1 - k0) as f64 * h
                ),
            ));
        }
        let stat = |b: &mut Self, sig: &Signal, kind: StatKind| -> Result<usize, ExprError> {
            let signal = b.signal(sig, src)?;
            Ok(b.stat(StatPlan {
                signal,
                kind,
                k0,
                k1,
            }))
        };
        let plan = match m.kind {
            kind if kind.is_frequency() => self.frequency(m, &label, k0, k1, src)?,
            MetricKind::Peak => MetricPlan::Peak(stat(self, &m.signal, StatKind::Peak)?),
            MetricKind::Rms => MetricPlan::Rms(stat(self, &m.signal, StatKind::Square)?),
            MetricKind::Vdv => MetricPlan::Vdv(stat(self, &m.signal, StatKind::Fourth)?),
            MetricKind::Mtvv => MetricPlan::Mtvv(stat(self, &m.signal, StatKind::Running)?),
            MetricKind::Crest => MetricPlan::Crest {
                peak: stat(self, &m.signal, StatKind::Peak)?,
                square: stat(self, &m.signal, StatKind::Square)?,
            },
            MetricKind::Seat => {
                let seat = Signal {
                    weighting: Some(Weighting::Wk),
                    ..m.signal.clone()
                };
                let floor = Signal {
                    source: Source::Exc(Exc::A),
                    weighting: Some(Weighting::Wk),
                    col: m.signal.col,
                };
                let f = stat(self, &floor, StatKind::Square)?;
                // The floor's statistic is known now: it is the same for every candidate.
                let s = self.plan.stats[f];
                if let Feed::Exc(e) = self.plan.feeds[s.signal] {
                    let mut rms = Integral::new(2);
                    self.plan.exc[e][k0..=k1].iter().for_each(|&y| rms.push(y));
                    if rms.rms() == 0.0 {
                        return Err(err(
                            m.col.0,
                            format!("{label} divides by the floor's Wk-weighted rms acceleration, which is 0 over {}..{} s: SEAT is undefined for this floor", w.from, w.to),
                        ));
                    }
                }
                MetricPlan::Seat {
                    seat: stat(self, &seat, StatKind::Square)?,
                    floor: f,
                }
            }
            _ => unreachable!("every metric kind is handled above"),
        };
        self.plan.metrics.push(plan);
        self.plan.labels.push(label);
        Ok(self.plan.metrics.len() - 1)
    }

    /// A frequency metric over the study window's points `k0..=k1`: its estimator (`df=` or
    /// the default for the window), its frequencies checked against the estimator and the
    /// floor, its signals recorded.
    fn frequency(
        &mut self,
        m: &MetricCall,
        label: &str,
        k0: usize,
        k1: usize,
        src: &str,
    ) -> Result<MetricPlan, ExprError> {
        let err = |msg: String| ExprError::new(src, m.col.0, format!("{label}: {msg}"));
        let q = m
            .freq
            .as_ref()
            .expect("a frequency metric has its arguments");
        let h = self.floor.h;
        let len = k1 - k0 + 1;
        let welch = match q.df {
            Some(df) => Welch::for_resolution(df, h, len),
            None => Welch::default_for(len, h),
        }
        .map_err(|e| {
            err(format!(
                "{e} (the study window {}..{} s)",
                self.window.from, self.window.to
            ))
        })?;
        let (what, lo, hi) = match (m.kind, q.f, q.band) {
            (MetricKind::Tf, Some(f), _) => {
                welch.check_frequency(f).map_err(|e| err(e.to_string()))?;
                (FreqWhat::Tf(f), f, f)
            }
            (kind, _, Some((a, b))) => {
                welch.check_band(a, b).map_err(|e| err(e.to_string()))?;
                let what = match kind {
                    MetricKind::PeakTf => FreqWhat::PeakTf(a, b),
                    MetricKind::Resonance => FreqWhat::Resonance(a, b),
                    _ => FreqWhat::BandRms(a, b),
                };
                (what, a, b)
            }
            _ => unreachable!("the parser gives tf its f and the others their band"),
        };
        if m.kind.is_transfer() {
            if let Some(ex) = self.floor.excited {
                ex.check(lo, hi, k0 as f64 * h, k1 as f64 * h, welch.seconds())
                    .map_err(err)?;
            }
        }
        let w = match self.plan.welch.iter().position(|w| *w == welch) {
            Some(i) => i,
            None => {
                self.plan.welch.push(welch);
                self.plan.welch.len() - 1
            }
        };
        let out = self.record(&m.signal, k0, k1, src)?;
        let input = match &q.input {
            Some(s) => Some(self.record(s, k0, k1, src)?),
            None => None,
        };
        let input_segments = match input {
            Some(Record::Exc { exc, k0, k1 }) => {
                let x = &self.plan.exc[exc][k0..=k1];
                let welch = &self.plan.welch[w];
                if x.iter().all(|&v| v == x[0]) {
                    return Err(err(format!(
                        "its input {} does not move over the window: no transfer to estimate",
                        q.input
                            .as_ref()
                            .map(ToString::to_string)
                            .unwrap_or_default()
                    )));
                }
                Some(Arc::new(match what {
                    FreqWhat::Tf(f) => welch.transform_at(x, f),
                    _ => welch.transform(x),
                }))
            }
            _ => None,
        };
        self.plan.freqs.push(FreqPlan {
            what,
            out,
            input,
            welch: w,
            input_segments,
        });
        Ok(MetricPlan::Freq(self.plan.freqs.len() - 1))
    }

    /// A signal's samples over `k0..=k1`: the floor's as sampled, an FMU's recorded.
    fn record(
        &mut self,
        sig: &Signal,
        k0: usize,
        k1: usize,
        src: &str,
    ) -> Result<Record, ExprError> {
        let signal = self.signal(sig, src)?;
        Ok(match self.plan.feeds[signal] {
            Feed::Exc(exc) => Record::Exc { exc, k0, k1 },
            Feed::Fmu { .. } | Feed::Derived { .. } => Record::Stat(self.stat(StatPlan {
                signal,
                kind: StatKind::Record,
                k0,
                k1,
            })),
        })
    }

    fn stat(&mut self, s: StatPlan) -> usize {
        if let Some(i) = self.plan.stats.iter().position(|t| *t == s) {
            return i;
        }
        self.plan.stats.push(s);
        self.plan.stats.len() - 1
    }

    fn signal(&mut self, sig: &Signal, src: &str) -> Result<usize, ExprError> {
        let key = (sig.source.clone(), sig.weighting);
        if let Some(i) = self.plan.signals.iter().position(|s| *s == key) {
            return Ok(i);
        }
        let h = self.floor.h;
        let filter = match sig.weighting {
            Some(w) => {
                crate::comfort::check_step(w, h)
                    .map_err(|e| ExprError::new(src, sig.col.0, e.to_string()))?;
                Some(
                    w.discretise(h)
                        .map_err(|e| ExprError::new(src, sig.col.0, e.to_string()))?,
                )
            }
            None => None,
        };
        let feed = match &sig.source {
            Source::Var(name) => Feed::Fmu {
                output: self.output(name, src, sig.col.0)?,
                filter: filter.map(|f| {
                    self.plan.filters.push(f);
                    self.plan.filters.len() - 1
                }),
            },
            Source::Exc(_) | Source::Data { .. } => {
                let raw = self.series(&sig.source, src, sig.col.0)?;
                let samples = match filter {
                    Some(mut f) => raw.iter().map(|&y| f.push(y)).collect(),
                    None => raw,
                };
                self.plan.exc.push(samples);
                Feed::Exc(self.plan.exc.len() - 1)
            }
            Source::Num(_) | Source::Neg(_) | Source::Bin(..) => {
                let prog = self.prog(&sig.source, src, sig.col.0)?;
                self.plan.derived.push(prog);
                Feed::Derived {
                    prog: self.plan.derived.len() - 1,
                    filter: filter.map(|f| {
                        self.plan.filters.push(f);
                        self.plan.filters.len() - 1
                    }),
                }
            }
        };
        self.plan.signals.push(key);
        self.plan.feeds.push(feed);
        Ok(self.plan.feeds.len() - 1)
    }

    /// Signal arithmetic as a program over a sample.
    fn prog(&mut self, s: &Source, src: &str, col: usize) -> Result<Prog, ExprError> {
        Ok(match s {
            Source::Var(name) => Prog::Output(self.output(name, src, col)?),
            Source::Exc(_) | Source::Data { .. } => {
                let raw = self.series(s, src, col)?;
                self.plan.exc.push(raw);
                Prog::Exc(self.plan.exc.len() - 1)
            }
            Source::Num(v) => Prog::Num(*v),
            Source::Neg(x) => Prog::Neg(Box::new(self.prog(x, src, col)?)),
            Source::Bin(op, l, r) => Prog::Bin(
                *op,
                Box::new(self.prog(l, src, col)?),
                Box::new(self.prog(r, src, col)?),
            ),
        })
    }

    /// The samples of a floor signal or a data column at every communication point.
    fn series(&self, s: &Source, src: &str, col: usize) -> Result<Vec<f64>, ExprError> {
        Ok(match s {
            Source::Exc(e) => match e {
                Exc::X => self.floor.x.clone(),
                Exc::V => self.floor.v.clone(),
                Exc::A => self.floor.a.clone(),
            },
            Source::Data { file, column } => {
                let (d, c) = self.data_column(file, column, src, col)?;
                d.sample(c, self.floor.h, self.floor.steps())
            }
            _ => unreachable!("a sampled signal"),
        })
    }

    fn data_column(
        &self,
        file: &str,
        column: &str,
        src: &str,
        col: usize,
    ) -> Result<(&Data, &crate::data::Column), ExprError> {
        let err = |m: String| ExprError::new(src, col, m);
        let d = crate::data::find(self.data, file).map_err(err)?;
        let c = d.column(column).ok_or_else(|| {
            let names: Vec<&str> = d.columns.iter().map(|c| c.name.as_str()).collect();
            err(format!(
                "data {} (header at line {}) has no column \"{column}\": it has {}",
                d.path.display(),
                d.header_line,
                names.join(", ")
            ))
        })?;
        Ok((d, c))
    }

    /// The index of FMU variable `name` among the outputs read, added if new.
    fn output(&mut self, name: &str, src: &str, col: usize) -> Result<usize, ExprError> {
        if !self.observable.iter().any(|o| o == name) {
            let close = close_names(name, self.observable);
            let hint = if close.is_empty() {
                let mut all: Vec<&str> = self
                    .observable
                    .iter()
                    .take(60)
                    .map(String::as_str)
                    .collect();
                if self.observable.len() > 60 {
                    all.push("...");
                }
                format!("it has {}", all.join(", "))
            } else {
                format!("close names: {}", close.join(", "))
            };
            return Err(ExprError::new(
                src,
                col,
                format!(
                    "the FMU has no Real output, calculated parameter or parameter \"{name}\"; {hint}"
                ),
            ));
        }
        Ok(match self.plan.outputs.iter().position(|o| o == name) {
            Some(i) => i,
            None => {
                self.plan.outputs.push(name.into());
                self.plan.outputs.len() - 1
            }
        })
    }
}

/// At most this many output values (8 MiB) a simulation are kept for [`Accumulators`] to
/// take the statistics at the end, one tight loop each; past it, each point is taken as it
/// comes.
const DEFERRED_VALUES: usize = 1 << 20;

/// One simulation's running state: filters and statistics, fed one communication point at
/// a time with no allocation. While the points fit in [`DEFERRED_VALUES`] they are only
/// recorded, and the filters and statistics run at the end, each over its whole column:
/// every one sees the same values in the same order, so the bits are the same either way.
pub struct Accumulators<'p> {
    plan: &'p Plan,
    k: usize,
    /// Whether the points are recorded in `ys` (row `k` at `k n..(k + 1) n`, `n` outputs)
    /// and taken at the end.
    deferred: bool,
    ys: Vec<f64>,
    filters: Vec<Filter>,
    /// This sample's weighted outputs and excitation signals.
    buffer: Vec<f64>,
    /// Peaks of outputs as they are, then every other statistic, each with its input and
    /// range beside its state, so that a sample is a pass over two arrays.
    direct: Vec<Direct>,
    live: Vec<Live>,
}

#[derive(Clone, Debug)]
struct Direct {
    input: u32,
    k0: u32,
    k1: u32,
    peak: f64,
}

#[derive(Clone, Debug)]
struct Live {
    buffered: bool,
    input: u32,
    k0: u32,
    k1: u32,
    state: State,
}

#[derive(Clone, Debug)]
enum State {
    Peak(Peak),
    Integral(Integral),
    Running(RunningRms),
    Record(Vec<f64>),
}

impl Accumulators<'_> {
    /// The next communication point (`t = k h`, from k = 0): `y[i]` is the value of
    /// [`Plan::outputs`]`[i]`.
    #[inline]
    pub fn push(&mut self, y: &[f64]) {
        if self.deferred {
            self.k += 1;
            // Value by value: `extend_from_slice` calls memcpy for a slice of unknown length.
            self.ys.extend(y.iter().copied());
            return;
        }
        self.push_now(y)
    }

    /// [`Accumulators::push`] taken at once.
    #[inline]
    fn push_now(&mut self, y: &[f64]) {
        let plan = self.plan;
        let k = self.k as u32;
        self.k += 1;
        if !self.buffer.is_empty() {
            let (weighted, rest) = self.buffer.split_at_mut(self.filters.len());
            let (exc, derived) = rest.split_at_mut(plan.exc.len());
            for (d, p) in derived.iter_mut().zip(&plan.derived) {
                *d = p.eval(y, &plan.exc, k as usize);
            }
            let n = y.len();
            for ((w, f), &i) in weighted
                .iter_mut()
                .zip(&mut self.filters)
                .zip(&plan.filter_inputs)
            {
                *w = f.push(if i < n { y[i] } else { derived[i - n] });
            }
            for (v, e) in exc.iter_mut().zip(&plan.exc) {
                *v = e.get(k as usize).copied().unwrap_or(f64::NAN);
            }
        }
        for d in &mut self.direct {
            if k >= d.k0 && k <= d.k1 {
                // As Peak::push: max |y|.
                d.peak = d.peak.max(y[d.input as usize].abs());
            }
        }
        for s in &mut self.live {
            if k < s.k0 || k > s.k1 {
                continue;
            }
            let v = if s.buffered {
                self.buffer[s.input as usize]
            } else {
                y[s.input as usize]
            };
            match &mut s.state {
                State::Peak(p) => p.push(v),
                State::Integral(i) => i.push(v),
                State::Running(r) => r.push(v),
                State::Record(r) => r.push(v),
            }
        }
    }

    /// The recorded points taken column by column: the buffer's signals (derived, then
    /// weighted, then excitation, as [`Accumulators::push_now`] fills them) for every point,
    /// then each statistic over its points.
    fn take_recorded(&mut self) {
        self.deferred = false;
        let plan = self.plan;
        let n = plan.outputs.len();
        let ys = std::mem::take(&mut self.ys);
        let points = self.k;
        if points == 0 {
            return;
        }
        let nf = self.filters.len();
        let mut cols = vec![0.0; self.buffer.len() * points];
        let (weighted, rest) = cols.split_at_mut(nf * points);
        let (exc, derived) = rest.split_at_mut(plan.exc.len() * points);
        let y = |k: usize| &ys[k * n..(k + 1) * n];
        for (col, p) in derived.chunks_exact_mut(points).zip(&plan.derived) {
            for (k, d) in col.iter_mut().enumerate() {
                *d = p.eval(y(k), &plan.exc, k);
            }
        }
        let derived = &*derived;
        for ((col, f), &i) in weighted
            .chunks_exact_mut(points)
            .zip(&mut self.filters)
            .zip(&plan.filter_inputs)
        {
            if i < n {
                f.run(|k| ys[k * n + i], col);
            } else {
                let d = &derived[(i - n) * points..(i - n + 1) * points];
                f.run(|k| d[k], col);
            }
        }
        for (col, e) in exc.chunks_exact_mut(points).zip(&plan.exc) {
            for (k, v) in col.iter_mut().enumerate() {
                *v = e.get(k).copied().unwrap_or(f64::NAN);
            }
        }
        let last = points.saturating_sub(1);
        // Each statistic runs on a copy held in registers: through the `&mut`, every sample
        // would be a store and a load of its sum (a quarter of an evaluation's metrics).
        for d in &mut self.direct {
            let (k0, k1) = (d.k0 as usize, (d.k1 as usize).min(last));
            let input = d.input as usize;
            d.peak = max_abs(d.peak, (k0..=k1).map(|k| ys[k * n + input]));
        }
        for s in &mut self.live {
            let (k0, k1) = (s.k0 as usize, (s.k1 as usize).min(last));
            if k0 > k1 {
                continue;
            }
            let input = s.input as usize;
            let (col, stride, at) = if s.buffered {
                (&cols[input * points..(input + 1) * points], 1, 0)
            } else {
                (&ys[..], n, input)
            };
            let values = (k0..=k1).map(|k| col[k * stride + at]);
            match &mut s.state {
                State::Peak(p) => p.extend(values),
                State::Integral(i) => i.extend(values),
                State::Running(r) => values.for_each(|v| r.push(v)),
                State::Record(r) => r.extend(values),
            }
        }
    }

    /// Each metric's value, in the order of [`Plan::labels`].
    pub fn metrics(&mut self) -> Vec<f64> {
        if self.deferred {
            self.take_recorded();
        }
        let h = self.plan.h;
        let live = |i: usize| match self.plan.placed[i] {
            Place::Live(j) => Some(&self.live[j].state),
            Place::Direct(_) => None,
        };
        let peak = |i: usize| match (self.plan.placed[i], live(i)) {
            (Place::Direct(j), _) => self.direct[j].peak,
            (_, Some(State::Peak(p))) => p.value(),
            _ => f64::NAN,
        };
        let integral = |i: usize| match live(i) {
            Some(State::Integral(s)) => Some(s),
            _ => None,
        };
        let rms = |i: usize| integral(i).map_or(f64::NAN, Integral::rms);
        let mut spectra: Vec<CachedSpectra> = vec![];
        self.plan
            .metrics
            .iter()
            .map(|m| match *m {
                MetricPlan::Freq(i) => self.frequency(i, &mut spectra),
                MetricPlan::Peak(i) => peak(i),
                MetricPlan::Rms(i) => rms(i),
                MetricPlan::Vdv(i) => integral(i).map_or(f64::NAN, |s| s.vdv(h)),
                MetricPlan::Mtvv(i) => match live(i) {
                    Some(State::Running(r)) => r.value(),
                    _ => f64::NAN,
                },
                MetricPlan::Crest { peak: p, square } => peak(p) / rms(square),
                MetricPlan::Seat { seat, floor } => 100.0 * rms(seat) / rms(floor),
            })
            .collect()
    }

    /// A record's samples.
    fn samples(&self, r: Record) -> &[f64] {
        match r {
            Record::Exc { exc, k0, k1 } => &self.plan.exc[exc][k0..=k1],
            Record::Stat(i) => match self.plan.placed[i] {
                Place::Live(j) => match &self.live[j].state {
                    State::Record(v) => v,
                    _ => &[],
                },
                Place::Direct(_) => &[],
            },
        }
    }

    /// Frequency metric `i`'s value; the spectra over the FFT's grid of an (output, input,
    /// estimator) are taken once and shared by the band metrics that read them.
    fn frequency(&self, i: usize, cache: &mut Vec<CachedSpectra>) -> f64 {
        let p = &self.plan.freqs[i];
        let welch = &self.plan.welch[p.welch];
        let y = self.samples(p.out);
        // The input's transforms: the floor's taken once per study, an FMU signal's now.
        let input = |at: Option<f64>, ys: &Segments| -> Option<Segments> {
            match (&p.input_segments, p.input) {
                (Some(_), _) => None,
                (None, Some(r)) => Some(match at {
                    Some(f) => welch.transform_at(self.samples(r), f),
                    None => welch.transform(self.samples(r)),
                }),
                (None, None) => Some(ys.clone()),
            }
        };
        if let FreqWhat::Tf(f) = p.what {
            let ys = welch.transform_at(y, f);
            let own = input(Some(f), &ys);
            let xs = own
                .as_ref()
                .or(p.input_segments.as_deref())
                .expect("an input");
            return welch.spectra(xs, &ys, Some(f)).h1(0).norm();
        }
        let key = (p.out, p.input, p.welch);
        let s = match cache.iter().position(|(k, _)| *k == key) {
            Some(j) => &cache[j].1,
            None => {
                let ys = welch.transform(y);
                let own = input(None, &ys);
                let xs = own
                    .as_ref()
                    .or(p.input_segments.as_deref())
                    .expect("an input");
                cache.push((key, welch.spectra(xs, &ys, None)));
                &cache[cache.len() - 1].1
            }
        };
        match p.what {
            FreqWhat::PeakTf(a, b) => s.peak(a, b).map_or(f64::NAN, |p| p.1),
            FreqWhat::Resonance(a, b) => s.peak(a, b).map_or(f64::NAN, |p| p.0),
            FreqWhat::BandRms(a, b) => s.band_rms(a, b),
            FreqWhat::Tf(_) => unreachable!(),
        }
    }
}
