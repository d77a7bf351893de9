//! The expression language of objectives (and constraints): arithmetic over metrics of
//! signals, e.g. `1.5*peak(a1) + 1.0*peak(ssws) + 1.1*peak(a_se)` or
//! `rms(wk(a1), from=0.5) + 0.1*max(vdv(wk(a_se)), seat(a_se)/100)`.
//!
//! - [`lexer`] and [`parser`]: text to an [`ast::Node`] tree (the grammar is in [`parser`]);
//!   errors point at the bad token with a caret ([`ExprError`]).
//! - [`plan`]: the expressions resolved against the FMU's variables, the floor and the
//!   window into the distinct metric calls they need, the streaming accumulators that a
//!   simulation feeds, and compiled expressions that evaluate from the metric values.

pub mod ast;
pub mod lexer;
pub mod parser;
pub mod plan;

pub use ast::{MetricCall, MetricKind, Node};
pub use parser::Cmp;
pub use plan::{Accumulators, Compiled, Plan, Window};

use std::fmt;

/// A bad expression: what was expected, and where (a character column of the source).
#[derive(Clone, Debug, PartialEq)]
pub struct ExprError {
    pub source: String,
    /// 0-based character column of the bad token.
    pub col: usize,
    pub message: String,
}

impl ExprError {
    pub fn new(source: &str, col: usize, message: String) -> ExprError {
        ExprError {
            source: source.into(),
            col,
            message,
        }
    }
}

impl fmt::Display for ExprError {
    /// The message, then the expression with a caret under the bad token's column.
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "{} (column {})\n    {}\n    {}^",
            self.message,
            self.col + 1,
            self.source,
            " ".repeat(self.col)
        )
    }
}

impl std::error::Error for ExprError {}

/// A parsed expression and the text it came from (for messages that point into it).
#[derive(Clone)]
pub struct Expr {
    pub root: Node,
    pub source: String,
}

impl PartialEq for Expr {
    /// The same tree, however it was spaced.
    fn eq(&self, other: &Expr) -> bool {
        self.root == other.root
    }
}

impl fmt::Debug for Expr {
    /// The canonical text, so that equal expressions look equal.
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "Expr({:?})", self.root.to_string())
    }
}

impl fmt::Display for Expr {
    /// The canonical text: it parses back to the same expression.
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}", self.root)
    }
}

impl Expr {
    pub fn parse(src: &str) -> Result<Expr, ExprError> {
        let root = parser::Parser::new(src)?.expression(false)?;
        Ok(Expr {
            root,
            source: src.into(),
        })
    }

    /// Arithmetic of names and numbers alone (`-9.80665*(m_se + m1)`), as a signal is
    /// written.
    pub fn parse_arithmetic(src: &str) -> Result<ast::Source, ExprError> {
        parser::Parser::new(src)?.arithmetic()
    }

    /// `LEFT <= RIGHT` or `LEFT >= RIGHT`, as a constraint is written; both sides are
    /// expressions sharing the source text.
    pub fn parse_comparison(src: &str) -> Result<(Expr, Cmp, Expr), ExprError> {
        let mut p = parser::Parser::new(src)?;
        let left = p.expression(true)?;
        let cmp = p.comparison()?;
        let right = p.expression(false)?;
        let e = |root| Expr {
            root,
            source: src.into(),
        };
        Ok((e(left), cmp, e(right)))
    }
    /// The FMU variables the expression reads, in first-use order (the excitation's own
    /// signals `exc.*` and measured data are not the FMU's and are left out).
    pub fn variables(&self) -> Vec<String> {
        let mut calls = vec![];
        self.root.metric_calls(&mut calls);
        let mut out: Vec<String> = vec![];
        for c in calls {
            let input = c.freq.as_ref().and_then(|q| q.input.as_ref());
            for s in std::iter::once(&c.signal).chain(input) {
                for leaf in s.source.leaves() {
                    if let ast::Source::Var(name) = leaf {
                        if !out.contains(name) {
                            out.push(name.clone());
                        }
                    }
                }
            }
        }
        out
    }

    /// Whether it uses a frequency metric (`tf`, `peak_tf`, `resonance`, `band_rms`).
    pub fn uses_frequency(&self) -> bool {
        let mut calls = vec![];
        self.root.metric_calls(&mut calls);
        calls.iter().any(|c| c.kind.is_frequency())
    }

    /// The (output, input) pairs of its transfer metrics, in first-use order, as
    /// `--frequency-response` names them (`a1/exc.a`).
    pub fn transfer_pairs(&self) -> Vec<(ast::Signal, ast::Signal)> {
        let mut calls = vec![];
        self.root.metric_calls(&mut calls);
        let mut out: Vec<(ast::Signal, ast::Signal)> = vec![];
        for c in calls {
            if let Some(i) = c.freq.as_ref().and_then(|q| q.input.clone()) {
                let pair = (c.signal.clone(), i);
                if !out.contains(&pair) {
                    out.push(pair);
                }
            }
        }
        out
    }

    /// Data columns written `FILE.NAME`, `files` the data files' names, made data signals
    /// (`data.NAME` is one already).
    pub fn bind_data(&mut self, files: &[String]) {
        self.root.bind_data(files);
    }

    /// The distinct weighted signals its metrics read, in first-use order: each `wk(y)`,
    /// `wd(y)`, `wf(y)`, and for `seat(y)` the two it divides, `wk(y)` and `wk(exc.a)`.
    pub fn weighted_signals(&self) -> Vec<ast::Signal> {
        let mut calls = vec![];
        self.root.metric_calls(&mut calls);
        let mut out: Vec<ast::Signal> = vec![];
        let mut add = |s: ast::Signal| {
            if !out.contains(&s) {
                out.push(s);
            }
        };
        for c in calls {
            if c.kind == MetricKind::Seat {
                add(ast::Signal {
                    weighting: Some(crate::comfort::Weighting::Wk),
                    ..c.signal.clone()
                });
                add(ast::Signal {
                    source: ast::Source::Exc(ast::Exc::A),
                    weighting: Some(crate::comfort::Weighting::Wk),
                    col: c.signal.col,
                });
            } else if c.signal.weighting.is_some() {
                add(c.signal.clone());
            }
        }
        out
    }

    /// The distinct metric calls in first-use order, by their labels (`peak(a1)`,
    /// `rms(wk(a1), from=0.5)`); a [`Plan`] built from this expression first numbers its
    /// metrics in the same order.
    pub fn metric_labels(&self) -> Vec<String> {
        let mut calls = vec![];
        self.root.metric_calls(&mut calls);
        let mut out: Vec<String> = vec![];
        for c in calls {
            let l = c.to_string();
            if !out.contains(&l) {
                out.push(l);
            }
        }
        out
    }

    /// The labels of the top-level additive terms, signed: `1.5*peak(a1)`, `-0.5*rms(x1)`.
    pub fn term_labels(&self) -> Vec<String> {
        self.root
            .terms()
            .into_iter()
            .map(|(neg, n)| ast::term_label(neg, n))
            .collect()
    }
}

#[cfg(test)]
mod freq_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_signals;
