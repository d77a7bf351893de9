//! Constraints on a design: `EXPR <= LIMIT` or `EXPR >= LIMIT`, EXPR in the objective's
//! language ([`crate::expr`]), LIMIT a number (or an expression of numbers), e.g.
//! `peak(ssws) <= 0.04` or `peak(sag) <= 0.05` (a calculated parameter is constant, so its
//! peak is its magnitude). They are evaluated in the same simulation as the objectives.
//!
//! A constraint's violation is how far its value lies on the wrong side of the limit,
//! divided by `|LIMIT|` (by 1 when the limit is 0), so constraints in different units add up
//! to one total violation; the GA ranks designs by Deb's feasibility rules on that total
//! ([`crate::ga::feasibility`]).

use crate::expr::ast::{Func, Node};
use crate::expr::{Cmp, Expr, ExprError};
use crate::ga::feasibility;
use serde::{Deserialize, Serialize};
use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    /// The constrained quantity.
    pub expr: Expr,
    pub cmp: Cmp,
    pub limit: f64,
}

impl Constraint {
    pub fn parse(src: &str) -> Result<Constraint, ExprError> {
        let (expr, cmp, right) = Expr::parse_comparison(src)?;
        let limit = constant(&right.root).ok_or_else(|| {
            let col = src.find(['<', '>']).map_or(0, |i| src[..i].chars().count() + 2);
            ExprError::new(
                src,
                col.min(src.chars().count()),
                format!(
                    "the limit {right} is not a number: expected EXPR <= VALUE or EXPR >= VALUE, e.g. peak(ssws) <= 0.04"
                ),
            )
        })?;
        if !limit.is_finite() {
            return Err(ExprError::new(
                src,
                0,
                format!("the limit {right} is {limit}: expected a finite number"),
            ));
        }
        Ok(Constraint { expr, cmp, limit })
    }

    /// How far `value` lies on the wrong side of the limit (≤ 0: satisfied).
    pub fn excess(&self, value: f64) -> f64 {
        match self.cmp {
            Cmp::Le => value - self.limit,
            Cmp::Ge => self.limit - value,
        }
    }

    /// How far `value` lies on the right side of the limit (< 0: violated).
    pub fn margin(&self, value: f64) -> f64 {
        -self.excess(value)
    }

    /// The normalised violation: excess / |limit| (or / 1 for a zero limit), 0 when
    /// satisfied, +inf for a value that is not a number.
    pub fn violation(&self, value: f64) -> f64 {
        if value.is_nan() {
            return f64::INFINITY;
        }
        feasibility::normalised(self.excess(value), self.limit)
    }

    /// The label of its value's column: the constrained expression.
    pub fn label(&self) -> String {
        self.expr.to_string()
    }
}

/// The total normalised violation of `values` (one per constraint).
pub fn total_violation(constraints: &[Constraint], values: &[f64]) -> f64 {
    constraints
        .iter()
        .zip(values)
        .map(|(c, &v)| c.violation(v))
        .sum()
}

/// The value of an expression without metrics; `None` when it has one.
fn constant(n: &Node) -> Option<f64> {
    Some(match n {
        Node::Num(v) => *v,
        Node::Neg(x) => -constant(x)?,
        Node::Bin(op, l, r) => {
            let (a, b) = (constant(l)?, constant(r)?);
            op.apply(a, b)
        }
        Node::Func(f, args) => {
            let v: Vec<f64> = args.iter().map(constant).collect::<Option<_>>()?;
            match f {
                Func::Abs => v.first()?.abs(),
                Func::Min => v.iter().copied().fold(f64::INFINITY, f64::min),
                Func::Max => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            }
        }
        Node::Metric(_) | Node::At(..) | Node::Cases(..) => return None,
    })
}

impl fmt::Display for Constraint {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let op = match self.cmp {
            Cmp::Le => "<=",
            Cmp::Ge => ">=",
        };
        write!(
            f,
            "{} {op} {}",
            self.expr,
            crate::expr::ast::number(self.limit)
        )
    }
}

impl Serialize for Constraint {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

/// Read back from its text (what [`Serialize`] writes), parsed again.
impl<'de> Deserialize<'de> for Constraint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Constraint, D::Error> {
        let text = String::deserialize(d)?;
        Constraint::parse(&text).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_both_directions_and_measures_the_margin() {
        let c = Constraint::parse("peak(ssws) <= 0.04").unwrap();
        assert_eq!(c.to_string(), "peak(ssws) <= 0.04");
        assert_eq!(c.label(), "peak(ssws)");
        assert!((c.margin(0.03) - 0.01).abs() < 1e-15);
        assert_eq!(c.violation(0.03), 0.0);
        assert!((c.violation(0.05) - 0.25).abs() < 1e-12);
        let g = Constraint::parse("rms(wk(a1)) >= 2*0.5").unwrap();
        assert_eq!(g.limit, 1.0);
        assert!((g.violation(0.25) - 0.75).abs() < 1e-15);
        assert!((g.margin(1.5) - 0.5).abs() < 1e-15);
        let z = Constraint::parse("peak(x1) - peak(x2) <= 0").unwrap();
        assert_eq!(z.violation(0.3), 0.3);
        assert_eq!(z.violation(f64::NAN), f64::INFINITY);
        assert!(
            (total_violation(&[c, z], &[0.05, 0.3]) - 0.55).abs() < 1e-12,
            "violations add up"
        );
    }

    #[test]
    fn a_limit_must_be_a_number() {
        let e = Constraint::parse("peak(a1) <= peak(a2)").unwrap_err();
        assert!(e.message.contains("not a number"), "{e}");
        let e = Constraint::parse("peak(a1) 0.04").unwrap_err();
        assert_eq!(e.col, 9, "{e}");
    }
}
