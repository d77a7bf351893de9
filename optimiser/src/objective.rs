//! The objective: an expression of the [`crate::expr`] language, minimised by the GA, e.g.
//! `rms(wk(a1)) + 10*peak(ssws)`.

use crate::expr::{Expr, ExprError};
use serde::{Deserialize, Serialize};
use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub struct Objective {
    pub expr: Expr,
}

impl Objective {
    pub fn parse(spec: &str) -> Result<Objective, ExprError> {
        Ok(Objective {
            expr: Expr::parse(spec)?,
        })
    }

    /// The FMU variables the objective reads (outputs or calculated parameters), in first-use
    /// order.
    pub fn outputs(&self) -> Vec<String> {
        self.expr.variables()
    }

    /// The top-level additive terms' labels, e.g. `1.5*peak(a1)`.
    pub fn term_labels(&self) -> Vec<String> {
        self.expr.term_labels()
    }

    /// The distinct metric calls' labels, e.g. `peak(a1)`, in the order of an evaluation's
    /// `metrics`.
    pub fn metric_labels(&self) -> Vec<String> {
        self.expr.metric_labels()
    }
}

impl fmt::Display for Objective {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}", self.expr)
    }
}

impl Serialize for Objective {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

/// Read back from its text (what [`Serialize`] writes), parsed again.
impl<'de> Deserialize<'de> for Objective {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Objective, D::Error> {
        let text = String::deserialize(d)?;
        Objective::parse(&text).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_objective_parses_and_prints() {
        let o = Objective::parse("1.5*peak(a1) + 1.0*peak(ssws) + 1.1*peak(a_se)").unwrap();
        assert_eq!(
            o.to_string(),
            "1.5*peak(a1) + 1*peak(ssws) + 1.1*peak(a_se)"
        );
        assert_eq!(
            o.term_labels(),
            ["1.5*peak(a1)", "1*peak(ssws)", "1.1*peak(a_se)"]
        );
        assert_eq!(o.metric_labels(), ["peak(a1)", "peak(ssws)", "peak(a_se)"]);
        // The variables read, each once, in first-use order (what the analysis traces).
        assert_eq!(o.outputs(), ["a1", "ssws", "a_se"]);
        let twice = Objective::parse("rms(wk(y2)) + 3*peak(y1) + vdv(y2)").unwrap();
        assert_eq!(twice.outputs(), ["y2", "y1"]);
        // Spacing does not make another objective.
        assert_eq!(
            o,
            Objective::parse("1.5 * peak( a1 )+1.0*peak(ssws) + 1.1*peak(a_se)").unwrap()
        );
        assert_ne!(
            o,
            Objective::parse("1.5*peak(a1) + 1.0*peak(ssws)").unwrap()
        );
    }
}
