//! The parsed expression, and its canonical text (which parses back to the same tree).

use crate::comfort::Weighting;
use std::fmt;

/// A character column in the source, kept for error messages; it never counts in equality,
/// so `1.5*peak(a1)` and `1.5 * peak( a1 )` are the same expression.
#[derive(Clone, Copy, Debug, Default)]
pub struct Col(pub usize);

impl PartialEq for Col {
    fn eq(&self, _: &Col) -> bool {
        true
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl Op {
    /// `a op b`.
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Op::Add => a + b,
            Op::Sub => a - b,
            Op::Mul => a * b,
            Op::Div => a / b,
            Op::Pow => a.powf(b),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    Min,
    Max,
    Abs,
}

impl Func {
    pub fn name(self) -> &'static str {
        match self {
            Func::Min => "min",
            Func::Max => "max",
            Func::Abs => "abs",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MetricKind {
    /// `max |y|`.
    Peak,
    /// `sqrt((1/T) ∫ y² dt)`.
    Rms,
    /// `(∫ y⁴ dt)^(1/4)`, m/s^1.75 for an acceleration.
    Vdv,
    /// The largest 1 s running rms.
    Mtvv,
    /// `peak/rms`.
    Crest,
    /// `100 · rms(wk(y))/rms(wk(exc.a))`, %.
    Seat,
    /// `|H1(f)|` of OUT over IN at `f=` Hz (Welch, [`crate::spectral`]).
    Tf,
    /// The largest `|H1|` over the band `from=`..`to=` Hz.
    PeakTf,
    /// The frequency (Hz) of that largest `|H1|`.
    Resonance,
    /// `sqrt(∫ P_yy df)` over the band `from=`..`to=` Hz: the rms of y in that band.
    BandRms,
}

impl MetricKind {
    pub const ALL: [MetricKind; 10] = [
        MetricKind::Peak,
        MetricKind::Rms,
        MetricKind::Vdv,
        MetricKind::Mtvv,
        MetricKind::Crest,
        MetricKind::Seat,
        MetricKind::Tf,
        MetricKind::PeakTf,
        MetricKind::Resonance,
        MetricKind::BandRms,
    ];

    pub fn name(self) -> &'static str {
        match self {
            MetricKind::Peak => "peak",
            MetricKind::Rms => "rms",
            MetricKind::Vdv => "vdv",
            MetricKind::Mtvv => "mtvv",
            MetricKind::Crest => "crest",
            MetricKind::Seat => "seat",
            MetricKind::Tf => "tf",
            MetricKind::PeakTf => "peak_tf",
            MetricKind::Resonance => "resonance",
            MetricKind::BandRms => "band_rms",
        }
    }

    /// Whether it is estimated from spectra (its `from=`/`to=` are then frequencies).
    pub fn is_frequency(self) -> bool {
        matches!(
            self,
            MetricKind::Tf | MetricKind::PeakTf | MetricKind::Resonance | MetricKind::BandRms
        )
    }

    /// Whether it takes an input signal as its second argument.
    pub fn is_transfer(self) -> bool {
        matches!(
            self,
            MetricKind::Tf | MetricKind::PeakTf | MetricKind::Resonance
        )
    }

    pub fn from_name(name: &str) -> Option<MetricKind> {
        MetricKind::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The excitation's own signals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Exc {
    /// `exc.x`, displacement (m).
    X,
    /// `exc.v`, velocity (m/s).
    V,
    /// `exc.a`, acceleration (m/s²).
    A,
}

impl Exc {
    pub fn name(self) -> &'static str {
        match self {
            Exc::X => "exc.x",
            Exc::V => "exc.v",
            Exc::A => "exc.a",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// An FMU variable by name (an output or calculated parameter).
    Var(String),
    Exc(Exc),
    /// A column of measured data ([`crate::data`]): `data.a1` (`file` is `data`, the study's
    /// one data file) or `FILE.a1` (the file of that stem).
    Data {
        file: String,
        column: String,
    },
    /// A number, as an operand of signal arithmetic (`2*a1`).
    Num(f64),
    /// Signal arithmetic, sample by sample: `a1 - data.a1`.
    Neg(Box<Source>),
    Bin(Op, Box<Source>, Box<Source>),
}

impl Source {
    /// Every leaf that is a signal (not a number), left to right.
    pub fn leaves(&self) -> Vec<&Source> {
        match self {
            Source::Num(_) => vec![],
            Source::Neg(x) => x.leaves(),
            Source::Bin(_, l, r) => {
                let mut v = l.leaves();
                v.extend(r.leaves());
                v
            }
            s => vec![s],
        }
    }

    /// The pairs of signals added or subtracted somewhere in it (for units that must agree).
    pub fn summed(&self) -> Vec<(&Source, &Source)> {
        let mut out = vec![];
        if let Source::Bin(Op::Add | Op::Sub, l, r) = self {
            for a in l.leaves() {
                for b in r.leaves() {
                    out.push((a, b));
                }
            }
        }
        match self {
            Source::Neg(x) => out.extend(x.summed()),
            Source::Bin(_, l, r) => {
                out.extend(l.summed());
                out.extend(r.summed());
            }
            _ => {}
        }
        out
    }

    /// `Var("FILE.NAME")` as data when FILE is one of `files`, everywhere in it.
    pub fn bind_data(&mut self, files: &[String]) {
        match self {
            Source::Var(n) => {
                if let Some((f, c)) = n.split_once('.') {
                    if files.iter().any(|x| x == f) && !c.is_empty() {
                        *self = Source::Data {
                            file: f.into(),
                            column: c.into(),
                        };
                    }
                }
            }
            Source::Neg(x) => x.bind_data(files),
            Source::Bin(_, l, r) => {
                l.bind_data(files);
                r.bind_data(files);
            }
            _ => {}
        }
    }
}

/// A signal, weighted or not.
#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    pub source: Source,
    pub weighting: Option<Weighting>,
    pub col: Col,
}

/// `metric(signal, from=T, to=T)`.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricCall {
    pub kind: MetricKind,
    pub signal: Signal,
    /// The call's own window (s); `None` takes the study's.
    pub from: Option<f64>,
    pub to: Option<f64>,
    pub col: Col,
    /// A frequency metric's arguments (its time window is the study's).
    pub freq: Option<FreqArgs>,
}

/// `tf(OUT, IN, f=HZ)`, `peak_tf(OUT, IN, from=F0, to=F1)`, `resonance(...)`,
/// `band_rms(Y, from=F0, to=F1)`, each with an optional resolution `df=HZ`.
#[derive(Clone, Debug, PartialEq)]
pub struct FreqArgs {
    /// The input of a transfer estimate; `None` for `band_rms`.
    pub input: Option<Signal>,
    /// `f=` (Hz) of `tf`.
    pub f: Option<f64>,
    /// `from=`..`to=` (Hz) of the band metrics.
    pub band: Option<(f64, f64)>,
    /// `df=` (Hz); `None` takes the default for the window ([`crate::spectral::Welch::default_for`]).
    pub df: Option<f64>,
}

/// The value of arithmetic `s` with each name's value from `lookup` (data and the floor's
/// signals have none here).
pub fn eval_arithmetic(
    s: &Source,
    lookup: &mut dyn FnMut(&str) -> Result<f64, String>,
) -> Result<f64, String> {
    Ok(match s {
        Source::Var(n) => lookup(n)?,
        Source::Num(v) => *v,
        Source::Neg(x) => -eval_arithmetic(x, lookup)?,
        Source::Bin(op, l, r) => {
            let a = eval_arithmetic(l, lookup)?;
            op.apply(a, eval_arithmetic(r, lookup)?)
        }
        other => {
            return Err(format!(
                "{other} has no value here: expected parameters and numbers"
            ))
        }
    })
}

/// How `max_case(EXPR)` and `mean_case(EXPR)` aggregate an expression over a study's cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CaseAgg {
    Max,
    Mean,
}

impl CaseAgg {
    pub fn name(self) -> &'static str {
        match self {
            CaseAgg::Max => "max_case",
            CaseAgg::Mean => "mean_case",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    Num(f64),
    Neg(Box<Node>),
    Bin(Op, Box<Node>, Box<Node>),
    Func(Func, Vec<Node>),
    Metric(MetricCall),
    /// `EXPR@case`: its metrics taken in that load case.
    At(Box<Node>, String, Col),
    /// `max_case(EXPR)`, `mean_case(EXPR)`: over every load case.
    Cases(CaseAgg, Box<Node>),
}

/// A number as it prints: integers without a point, very small or large ones with an exponent.
pub fn number(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e15).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn plain_name(name: &str) -> bool {
    !name.starts_with("exc.")
        && matches!(
            super::lexer::lex(name).as_deref(),
            Ok([super::lexer::Token { tok: super::lexer::Tok::Name { text, quoted: false }, .. }, _]) if text == name
        )
}

/// Binding strength of signal arithmetic, as [`strength`].
fn source_strength(s: &Source) -> u8 {
    match s {
        Source::Bin(Op::Add | Op::Sub, ..) => 1,
        Source::Bin(..) => 2,
        Source::Neg(_) => 3,
        _ => 5,
    }
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let wrap = |s: &Source, w: bool| if w { format!("({s})") } else { s.to_string() };
        match self {
            Source::Exc(e) => f.write_str(e.name()),
            Source::Var(n) if plain_name(n) => f.write_str(n),
            Source::Var(n) => write!(f, "\"{n}\""),
            Source::Data { file, column } => write!(f, "{file}.{column}"),
            Source::Num(v) => f.write_str(&number(*v)),
            Source::Neg(x) => write!(f, "-{}", wrap(x, source_strength(x) < 3)),
            Source::Bin(op, l, r) => {
                let (sym, s) = match op {
                    Op::Add => (" + ", 1),
                    Op::Sub => (" - ", 1),
                    Op::Mul => ("*", 2),
                    _ => ("/", 2),
                };
                let (wl, wr) = (source_strength(l) < s, source_strength(r) <= s);
                write!(f, "{}{sym}{}", wrap(l, wl), wrap(r, wr))
            }
        }
    }
}

impl fmt::Display for Signal {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self.weighting {
            Some(w) => write!(f, "{w}({})", self.source),
            None => write!(f, "{}", self.source),
        }
    }
}

impl fmt::Display for MetricCall {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}({}", self.kind.name(), self.signal)?;
        if let Some(q) = &self.freq {
            if let Some(i) = &q.input {
                write!(f, ", {i}")?;
            }
            if let Some(hz) = q.f {
                write!(f, ", f={}", number(hz))?;
            }
            if let Some((a, b)) = q.band {
                write!(f, ", from={}, to={}", number(a), number(b))?;
            }
            if let Some(df) = q.df {
                write!(f, ", df={}", number(df))?;
            }
        }
        if let Some(t) = self.from {
            write!(f, ", from={}", number(t))?;
        }
        if let Some(t) = self.to {
            write!(f, ", to={}", number(t))?;
        }
        f.write_str(")")
    }
}

/// Binding strength: sums 1, products 2, unary minus 3, powers 4, atoms 5.
fn strength(n: &Node) -> u8 {
    match n {
        Node::Bin(Op::Add | Op::Sub, ..) => 1,
        Node::Bin(Op::Mul | Op::Div, ..) => 2,
        Node::Neg(_) => 3,
        Node::Bin(Op::Pow, ..) => 4,
        _ => 5,
    }
}

fn wrapped(n: &Node, wrap: bool) -> String {
    if wrap {
        format!("({n})")
    } else {
        n.to_string()
    }
}

impl fmt::Display for Node {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Node::Num(v) => f.write_str(&number(*v)),
            Node::Neg(x) => write!(f, "-{}", wrapped(x, strength(x) < 3)),
            Node::Bin(op, l, r) => {
                let (sym, s) = match op {
                    Op::Add => (" + ", 1),
                    Op::Sub => (" - ", 1),
                    Op::Mul => ("*", 2),
                    Op::Div => ("/", 2),
                    Op::Pow => ("^", 4),
                };
                // Left-associative operators need parentheses on an equal right operand;
                // the power is right-associative and its exponent is a unary expression.
                let (wl, wr) = if *op == Op::Pow {
                    (strength(l) <= 4, strength(r) < 3)
                } else {
                    (strength(l) < s, strength(r) <= s)
                };
                write!(f, "{}{sym}{}", wrapped(l, wl), wrapped(r, wr))
            }
            Node::Func(func, args) => {
                let args: Vec<String> = args.iter().map(Node::to_string).collect();
                write!(f, "{}({})", func.name(), args.join(", "))
            }
            Node::Metric(m) => write!(f, "{m}"),
            Node::At(x, case, _) => write!(f, "{}@{case}", wrapped(x, strength(x) < 5)),
            Node::Cases(agg, x) => write!(f, "{}({x})", agg.name()),
        }
    }
}

impl Node {
    /// Every metric call, depth first, left to right.
    pub fn metric_calls<'a>(&'a self, out: &mut Vec<&'a MetricCall>) {
        match self {
            Node::Num(_) => {}
            Node::Neg(x) => x.metric_calls(out),
            Node::Bin(_, l, r) => {
                l.metric_calls(out);
                r.metric_calls(out);
            }
            Node::Func(_, args) => args.iter().for_each(|a| a.metric_calls(out)),
            Node::Metric(m) => out.push(m),
            Node::At(x, ..) | Node::Cases(_, x) => x.metric_calls(out),
        }
    }

    /// Whether some metric call in it is outside every `@case` and `*_case(..)`.
    pub fn has_uncased_metric(&self) -> bool {
        match self {
            Node::Num(_) => false,
            Node::Neg(x) => x.has_uncased_metric(),
            Node::Bin(_, l, r) => l.has_uncased_metric() || r.has_uncased_metric(),
            Node::Func(_, args) => args.iter().any(Node::has_uncased_metric),
            Node::Metric(_) => true,
            Node::At(..) | Node::Cases(..) => false,
        }
    }

    /// Every `@case` name, with its column, left to right.
    pub fn case_names(&self, out: &mut Vec<(String, usize)>) {
        match self {
            Node::Num(_) | Node::Metric(_) => {}
            Node::Neg(x) | Node::Cases(_, x) => x.case_names(out),
            Node::Bin(_, l, r) => {
                l.case_names(out);
                r.case_names(out);
            }
            Node::Func(_, args) => args.iter().for_each(|a| a.case_names(out)),
            Node::At(x, name, col) => {
                out.push((name.clone(), col.0));
                x.case_names(out);
            }
        }
    }

    /// Data columns written `FILE.NAME` (`files` the data files' names) made data signals.
    pub fn bind_data(&mut self, files: &[String]) {
        match self {
            Node::Num(_) => {}
            Node::Neg(x) | Node::At(x, ..) | Node::Cases(_, x) => x.bind_data(files),
            Node::Bin(_, l, r) => {
                l.bind_data(files);
                r.bind_data(files);
            }
            Node::Func(_, args) => args.iter_mut().for_each(|a| a.bind_data(files)),
            Node::Metric(m) => {
                m.signal.source.bind_data(files);
                if let Some(i) = m.freq.as_mut().and_then(|q| q.input.as_mut()) {
                    i.source.bind_data(files);
                }
            }
        }
    }

    /// The top-level additive terms with their signs: `a + b - c` gives `a`, `b`, `-c`;
    /// a parenthesised sum stays one term.
    pub fn terms(&self) -> Vec<(bool, &Node)> {
        let mut out = vec![];
        let mut n = self;
        let mut rest = vec![];
        while let Node::Bin(op @ (Op::Add | Op::Sub), l, r) = n {
            rest.push((*op == Op::Sub, &**r));
            n = l;
        }
        out.push((false, n));
        out.extend(rest.into_iter().rev());
        out
    }
}

/// How a term is labelled: `1.5*peak(a1)`, `-0.5*rms(x1)`, `(peak(a1) + peak(a2))`.
pub fn term_label(negative: bool, n: &Node) -> String {
    match (negative, strength(n)) {
        (true, s) => format!("-{}", wrapped(n, s < 2)),
        (false, 1) => format!("({n})"),
        (false, _) => n.to_string(),
    }
}
