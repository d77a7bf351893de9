//! A frequency response as plain data (`--frequency-response a1/exc.a,a_se/exc.a,F_b/exc.a`):
//! for each design and each pair `OUT/IN`, Welch's H1 estimate of OUT over IN over the study
//! window (magnitude, phase, coherence) and, where the FMU could be linearised, the exact
//! response. [`crate::frequency`] computes it with the FMU; the report renders it.

use crate::comfort::Weighting;
use crate::expr::ast::{Signal, Source};
use crate::expr::Expr;
use crate::study::Study;
use num_complex::Complex64;

/// One `OUT/IN`: an FMU output or a floor signal (`exc.x`, `exc.v`, `exc.a`) over another,
/// each as it is or frequency-weighted (`wk(a1)/exc.a`, as a metric `tf(wk(a1), exc.a, ..)`
/// reads it).
#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    pub out: String,
    pub input: String,
    /// The weightings of OUT and IN, when weighted.
    pub weightings: [Option<Weighting>; 2],
}

impl std::fmt::Display for Pair {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let side = |name: &str, w: Option<Weighting>| match w {
            Some(w) => format!("{}({name})", w.name()),
            None => name.to_string(),
        };
        write!(
            f,
            "{}/{}",
            side(&self.out, self.weightings[0]),
            side(&self.input, self.weightings[1])
        )
    }
}

/// `wk(a1)` as (`a1`, Wk); `a1` as it is.
fn weighted(s: &str) -> (&str, Option<Weighting>) {
    if let Some((w, rest)) = s.split_once('(') {
        if let (Some(w), Some(inner)) = (Weighting::from_name(w.trim()), rest.strip_suffix(')')) {
            return (inner.trim(), Some(w));
        }
    }
    (s, None)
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
            let ((o, wo), (i, wi)) = (weighted(o), weighted(i));
            for s in [o, i] {
                if s.starts_with("exc.") && !matches!(s, "exc.x" | "exc.v" | "exc.a") {
                    return Err(bad(format!(
                        "\"{s}\" is not a signal of the floor (exc.x, exc.v, exc.a)"
                    )));
                }
                if s.is_empty() || s.contains(['(', ')']) {
                    return Err(bad(format!(
                        "\"{s}\" is not an output or a floor signal, weighted or not (a1, \
                         wk(a1), exc.a)"
                    )));
                }
            }
            let pair = Pair {
                out: o.into(),
                input: i.into(),
                weightings: [wo, wi],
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
/// the names of their signals with their weightings (`tf(wk(a1), exc.a, f=4)` gives
/// `wk(a1)/exc.a`), in first-use order; and the metrics' pairs left out, as written, for a
/// signal that is neither an output nor the floor's (`a1 - data.a1`: a measurement has no
/// response to estimate beside the model's).
pub fn pairs_of(study: &Study) -> (Vec<Pair>, Vec<String>) {
    let exprs: Vec<&Expr> = study
        .objectives()
        .into_iter()
        .map(|o| &o.expr)
        .chain(study.constraints.iter().map(|c| &c.expr))
        .collect();
    pairs_in(&exprs)
}

/// [`pairs_of`] the expressions `exprs`.
pub fn pairs_in(exprs: &[&Expr]) -> (Vec<Pair>, Vec<String>) {
    let mut pairs = vec![];
    let mut left_out = vec![];
    let name = |s: &Signal| match &s.source {
        Source::Var(n) => Some(n.clone()),
        Source::Exc(e) => Some(e.name().to_string()),
        _ => None,
    };
    for e in exprs {
        for (o, i) in e.transfer_pairs() {
            let (Some(out), Some(input)) = (name(&o), name(&i)) else {
                let s = format!("{o}/{i}");
                if !left_out.contains(&s) {
                    left_out.push(s);
                }
                continue;
            };
            let p = Pair {
                out,
                input,
                weightings: [o.weighting, i.weighting],
            };
            if !pairs.contains(&p) {
                pairs.push(p);
            }
        }
    }
    (pairs, left_out)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(src: &str) -> (Vec<Pair>, Vec<String>) {
        let mut e = Expr::parse(src).unwrap();
        e.bind_data(&["meas".to_string()]);
        pairs_in(&[&e])
    }

    #[test]
    fn a_weighted_metric_s_frequency_pair_keeps_its_weighting() {
        let (p, left) = pairs(
            "tf(wk(a1), exc.a, f=4) + peak_tf(a_se, wd(exc.a), from=1, to=8) + tf(a1, exc.a, f=2)",
        );
        assert!(left.is_empty(), "{left:?}");
        let shown: Vec<String> = p.iter().map(Pair::to_string).collect();
        assert_eq!(shown, ["wk(a1)/exc.a", "a_se/wd(exc.a)", "a1/exc.a"]);
        assert_eq!(p[0].weightings, [Some(Weighting::Wk), None]);
        assert_eq!(p[1].weightings, [None, Some(Weighting::Wd)]);
        // The flag reads what the metrics give back, weightings and all.
        assert_eq!(Pair::parse_list(&shown.join(",")).unwrap(), p);
    }

    #[test]
    fn a_frequency_pair_of_a_residual_is_left_out_and_named() {
        let (p, left) = pairs("tf(a1 - meas.a1, exc.a, f=4) + tf(x1, exc.x, f=4)");
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].to_string(), "x1/exc.x");
        assert_eq!(left, ["a1 - meas.a1/exc.a"]);
    }

    #[test]
    fn a_badly_weighted_frequency_pair_is_refused() {
        for bad in [
            "wk(a1/exc.a",
            "wq(a1)/exc.a",
            "wk()/exc.a",
            "wk(wk(a1))/exc.a",
        ] {
            let e = Pair::parse_list(bad).unwrap_err();
            assert!(e.contains("expected OUT/IN pairs"), "{bad}: {e}");
        }
    }
}
