//! The objective: a weighted sum of terms, each a metric of one output over the window
//! (every communication point, `t = 0` included). The paper's (SPEC §5):
//! `1.5·peak(a1) + 1.0·peak(ssws) + 1.1·peak(a_se)`.

use serde::Serialize;
use std::fmt;

pub const PAPER: &str = "1.5*peak(a1) + 1.0*peak(ssws) + 1.1*peak(a_se)";

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// `max |y|`.
    Peak,
    /// `sqrt(mean(y²))`.
    Rms,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Term {
    pub weight: f64,
    pub metric: Metric,
    pub output: String,
}

impl fmt::Display for Term {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let m = match self.metric {
            Metric::Peak => "peak",
            Metric::Rms => "rms",
        };
        write!(f, "{}*{m}({})", self.weight, self.output)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Objective {
    pub terms: Vec<Term>,
}

impl fmt::Display for Objective {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let terms: Vec<String> = self.terms.iter().map(Term::to_string).collect();
        write!(f, "{}", terms.join(" + "))
    }
}

#[derive(Debug, thiserror::Error)]
#[error("objective \"{spec}\": {what}; expected terms like 1.5*peak(a1) + rms(ssws)")]
pub struct ObjectiveError {
    spec: String,
    what: String,
}

impl Objective {
    /// `W*metric(output) + ...`; a missing weight is 1.
    pub fn parse(spec: &str) -> Result<Objective, ObjectiveError> {
        let err = |what: String| ObjectiveError {
            spec: spec.into(),
            what,
        };
        let mut terms = vec![];
        for raw in spec.split('+') {
            let term = raw.trim();
            if term.is_empty() {
                return Err(err("an empty term".into()));
            }
            let (weight, call) = match term.split_once('*') {
                Some((w, c)) => {
                    let w: f64 = w
                        .trim()
                        .parse()
                        .map_err(|_| err(format!("weight \"{}\" is not a number", w.trim())))?;
                    (w, c.trim())
                }
                None => (1.0, term),
            };
            if !(weight.is_finite() && weight >= 0.0) {
                return Err(err(format!(
                    "weight {weight} in \"{term}\": expected a finite weight >= 0"
                )));
            }
            let (metric, rest) = call
                .split_once('(')
                .ok_or_else(|| err(format!("\"{term}\" is not METRIC(OUTPUT)")))?;
            let output = rest
                .strip_suffix(')')
                .ok_or_else(|| err(format!("\"{term}\" has no closing parenthesis")))?
                .trim();
            let metric = match metric.trim() {
                "peak" => Metric::Peak,
                "rms" => Metric::Rms,
                m => return Err(err(format!("metric \"{m}\" is not known (peak, rms)"))),
            };
            if output.is_empty() {
                return Err(err(format!("\"{term}\" names no output")));
            }
            terms.push(Term {
                weight,
                metric,
                output: output.into(),
            });
        }
        Ok(Objective { terms })
    }

    /// The distinct outputs the terms need, in first-use order.
    pub fn outputs(&self) -> Vec<String> {
        let mut out: Vec<String> = vec![];
        for t in &self.terms {
            if !out.contains(&t.output) {
                out.push(t.output.clone());
            }
        }
        out
    }

    /// Sum of `weight · value` over the terms' metric values.
    pub fn total(&self, values: &[f64]) -> f64 {
        self.terms
            .iter()
            .zip(values)
            .map(|(t, v)| t.weight * v)
            .sum()
    }
}

/// Running metric of one output over the samples.
#[derive(Clone, Copy, Debug)]
pub struct Accumulator {
    metric: Metric,
    peak: f64,
    sum_sq: f64,
    n: usize,
}

impl Accumulator {
    pub fn new(metric: Metric) -> Self {
        Accumulator {
            metric,
            peak: 0.0,
            sum_sq: 0.0,
            n: 0,
        }
    }

    #[inline]
    pub fn add(&mut self, y: f64) {
        match self.metric {
            Metric::Peak => self.peak = self.peak.max(y.abs()),
            Metric::Rms => self.sum_sq += y * y,
        }
        self.n += 1;
    }

    pub fn value(&self) -> f64 {
        match self.metric {
            Metric::Peak => self.peak,
            Metric::Rms => (self.sum_sq / self.n.max(1) as f64).sqrt(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_papers_objective() {
        let o = Objective::parse(PAPER).unwrap();
        assert_eq!(o.terms.len(), 3);
        assert_eq!(
            o.terms[0],
            Term {
                weight: 1.5,
                metric: Metric::Peak,
                output: "a1".into()
            }
        );
        assert_eq!(
            o.to_string(),
            "1.5*peak(a1) + 1*peak(ssws) + 1.1*peak(a_se)"
        );
        assert_eq!(Objective::parse("rms(x1)").unwrap().terms[0].weight, 1.0);
        assert_eq!(o.total(&[2.0, 1.0, 10.0]), 3.0 + 1.0 + 11.0);
    }

    #[test]
    fn bad_objectives_say_what_is_wrong() {
        for (spec, words) in [
            ("1.5*max(a1)", "metric \"max\""),
            ("x*peak(a1)", "weight \"x\""),
            ("peak(a1", "closing parenthesis"),
            ("peak(a1) + ", "empty term"),
            ("-1*peak(a1)", "weight -1"),
        ] {
            let e = Objective::parse(spec).unwrap_err().to_string();
            assert!(e.contains(words), "{spec}: {e}");
        }
    }

    #[test]
    fn metrics() {
        let mut p = Accumulator::new(Metric::Peak);
        let mut r = Accumulator::new(Metric::Rms);
        for y in [3.0, -4.0, 0.0, 1.0] {
            p.add(y);
            r.add(y);
        }
        assert_eq!(p.value(), 4.0);
        assert!((r.value() - (26.0f64 / 4.0).sqrt()).abs() < 1e-15);
    }
}
