//! A frequency response as plain data (`--frequency-response a1/exc.a,a_se/exc.a,F_b/exc.a`):
//! for each design and each pair `OUT/IN`, Welch's H1 estimate of OUT over IN over the study
//! window (magnitude, phase, coherence) and, where the FMU could be linearised, the exact
//! response. [`crate::frequency`] computes it with the FMU; the report renders it.

use crate::study::Study;
use num_complex::Complex64;

/// One `OUT/IN`: an FMU output or a floor signal (`exc.x`, `exc.v`, `exc.a`) over another.
#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    pub out: String,
    pub input: String,
}

impl std::fmt::Display for Pair {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}/{}", self.out, self.input)
    }
}

impl Pair {
    /// `OUT/IN,OUT/IN,...`.
    pub fn parse_list(spec: &str) -> Result<Vec<Pair>, String> {
        let bad = |what: String| {
            format!(
                "--frequency-response \"{spec}\": {what}; expected OUT/IN pairs separated by \
                 commas, e.g. a1/exc.a,a_se/exc.a,F_b/exc.a"
            )
        };
        let mut out: Vec<Pair> = vec![];
        for p in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (o, i) = p
                .split_once('/')
                .map(|(o, i)| (o.trim(), i.trim()))
                .filter(|(o, i)| !o.is_empty() && !i.is_empty())
                .ok_or_else(|| bad(format!("\"{p}\" is not OUT/IN")))?;
            for s in [o, i] {
                if s.starts_with("exc.") && !matches!(s, "exc.x" | "exc.v" | "exc.a") {
                    return Err(bad(format!(
                        "\"{s}\" is not a signal of the floor (exc.x, exc.v, exc.a)"
                    )));
                }
            }
            let pair = Pair {
                out: o.into(),
                input: i.into(),
            };
            if out.contains(&pair) {
                return Err(bad(format!("{pair} is given twice")));
            }
            out.push(pair);
        }
        if out.is_empty() {
            return Err(bad("no pair".into()));
        }
        Ok(out)
    }
}

/// One pair for one design.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Indices into [`FrequencyResponse::pairs`] and [`FrequencyResponse::designs`].
    pub pair: usize,
    pub design: usize,
    /// `|H1|` (unit of OUT per unit of IN), `arg H1` (degrees), coherence (0..1), at
    /// [`FrequencyResponse::f`].
    pub magnitude: Vec<f64>,
    pub phase: Vec<f64>,
    pub coherence: Vec<f64>,
    /// The exact response of a linear FMU at the same frequencies, where it is known.
    pub exact: Option<Vec<Complex64>>,
}

/// A study's frequency response: every pair for every design.
#[derive(Clone, Debug, PartialEq)]
pub struct FrequencyResponse {
    pub study: String,
    /// Hz.
    pub f: Vec<f64>,
    /// The estimator: resolution (Hz), segment (s), segments averaged, window (s).
    pub df: f64,
    pub segment: f64,
    pub segments: usize,
    pub window: (f64, f64),
    pub pairs: Vec<Pair>,
    /// Each pair's units, OUT and IN (`m/s2`, `N`), for the axes.
    pub units: Vec<(String, String)>,
    /// The designs' labels (`passive`, `k=5000, c=50`).
    pub designs: Vec<String>,
    pub curves: Vec<Curve>,
    /// Why there is no exact response beside the estimate, when there is none.
    pub no_exact: Option<String>,
}

/// The (output, input) pairs of a study's transfer metrics (objectives, then constraints), by
/// the names of their signals, in first-use order.
pub fn pairs_of(study: &Study) -> Vec<Pair> {
    let mut pairs = vec![];
    for e in study
        .objectives()
        .into_iter()
        .map(|o| &o.expr)
        .chain(study.constraints.iter().map(|c| &c.expr))
    {
        for (o, i) in e.transfer_pairs() {
            let p = Pair {
                out: o.source.to_string(),
                input: i.source.to_string(),
            };
            if !pairs.contains(&p) {
                pairs.push(p);
            }
        }
    }
    pairs
}

/// A design's label: `k=5000, c=50`.
pub fn label(study: &Study, x: &[f64]) -> String {
    study
        .params
        .iter()
        .zip(x)
        .map(|(p, v)| format!("{}={v}", p.name))
        .collect::<Vec<_>>()
        .join(", ")
}
