//! Recursive descent over the tokens, one function per level of binding:
//!
//! ```text
//! sum     = product (("+" | "-") product)*
//! product = unary (("*" | "/") unary)*
//! unary   = ("-" | "+") unary | power
//! power   = cased ("^" unary)?                      right-associative: 2^3^2 = 2^9
//! cased   = atom ("@" CASE)?                        the metrics of atom in load case CASE
//! atom    = NUMBER | "(" sum ")" | FUNC "(" sum ("," sum)* ")" | AGG "(" sum ")" | metric
//! metric  = METRIC "(" signal ("," ("from" | "to") "=" NUMBER)* ")"
//!         | TRANSFER "(" signal "," signal ("," KEY "=" NUMBER)* ")"   KEY: f (tf) or from, to; df
//!         | "band_rms" "(" signal ("," KEY "=" NUMBER)* ")"             KEY: from, to; df
//! signal  = WEIGHTING "(" ssum ")" | ssum
//! ssum    = sprod (("+" | "-") sprod)*                signal arithmetic, sample by sample
//! sprod   = sunary (("*" | "/") sunary)*
//! sunary  = "-" sunary | NAME | NUMBER | "(" ssum ")"
//! ```
//!
//! FUNC is `min`, `max` (two or more arguments) or `abs` (one); AGG is `max_case` or
//! `mean_case`; METRIC is `peak`, `rms`, `vdv`, `mtvv`, `crest` or `seat`; TRANSFER is `tf`,
//! `peak_tf` or `resonance` (OUT over IN; their `from`, `to`, `f` and `df` are in Hz, their
//! time window the study's); WEIGHTING is `wk`, `wd` or `wf`; NAME an FMU variable (`a1`,
//! `body.a[1]`, or any text in double quotes), `exc.x`, `exc.v`, `exc.a`, or a column of
//! measured data, `data.a1` or `FILE.a1`. A signal holds at least one NAME; the signals of
//! the frequency metrics are signal expressions too (`tf(a1 - data.a1, exc.a, f=4)`).

use super::ast::{CaseAgg, Col, Exc, Func, MetricCall, MetricKind, Node, Op, Signal, Source};
use super::lexer::{lex, Tok, Token};
use super::ExprError;
use crate::comfort::Weighting;

/// A comparison between two expressions, as a constraint states it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cmp {
    Le,
    Ge,
}

pub struct Parser<'a> {
    src: &'a str,
    toks: Vec<Token>,
    pos: usize,
}

const METRICS: &str = "peak, rms, vdv, mtvv, crest, seat, tf, peak_tf, resonance, band_rms";

impl<'a> Parser<'a> {
    pub fn new(src: &'a str) -> Result<Parser<'a>, ExprError> {
        Ok(Parser {
            src,
            toks: lex(src)?,
            pos: 0,
        })
    }

    fn peek(&self) -> &Token {
        &self.toks[self.pos]
    }

    fn peek_at(&self, ahead: usize) -> &Tok {
        &self.toks[(self.pos + ahead).min(self.toks.len() - 1)].tok
    }

    fn next(&mut self) -> Token {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    fn error_here(&self, msg: impl Into<String>) -> ExprError {
        ExprError::new(self.src, self.peek().col, msg.into())
    }

    /// "expected X, found Y" at the current token.
    fn expected(&self, what: &str) -> ExprError {
        self.error_here(format!(
            "expected {what}, found {}",
            self.peek().tok.describe()
        ))
    }

    fn eat(&mut self, tok: &Tok) -> bool {
        if &self.peek().tok == tok {
            self.next();
            true
        } else {
            false
        }
    }

    fn expect(&mut self, tok: &Tok, what: &str) -> Result<(), ExprError> {
        if self.eat(tok) {
            Ok(())
        } else {
            Err(self.expected(what))
        }
    }

    /// A whole expression, up to the end or (when `comparison`) a `<=`/`>=`.
    pub fn expression(&mut self, comparison: bool) -> Result<Node, ExprError> {
        let n = self.sum()?;
        match &self.peek().tok {
            Tok::End => Ok(n),
            Tok::Le | Tok::Ge if comparison => Ok(n),
            Tok::Le | Tok::Ge => Err(self.error_here(format!(
                "a comparison ({}) belongs in a constraint, not in an objective",
                self.peek().tok.describe()
            ))),
            Tok::RParen => Err(self.error_here("this ')' closes no '('")),
            _ => Err(self.expected("an operator (+ - * / ^) or the end of the expression")),
        }
    }

    /// `<=` or `>=` after the left side of a comparison.
    pub fn comparison(&mut self) -> Result<Cmp, ExprError> {
        let cmp = match self.peek().tok {
            Tok::Le => Cmp::Le,
            Tok::Ge => Cmp::Ge,
            _ => return Err(self.expected("'<=' or '>=' between the expression and its limit")),
        };
        self.next();
        Ok(cmp)
    }

    fn sum(&mut self) -> Result<Node, ExprError> {
        let mut l = self.product()?;
        loop {
            let op = match self.peek().tok {
                Tok::Plus => Op::Add,
                Tok::Minus => Op::Sub,
                _ => return Ok(l),
            };
            self.next();
            let r = self.product()?;
            l = Node::Bin(op, Box::new(l), Box::new(r));
        }
    }

    fn product(&mut self) -> Result<Node, ExprError> {
        let mut l = self.unary()?;
        loop {
            let op = match self.peek().tok {
                Tok::Star => Op::Mul,
                Tok::Slash => Op::Div,
                _ => return Ok(l),
            };
            self.next();
            let r = self.unary()?;
            l = Node::Bin(op, Box::new(l), Box::new(r));
        }
    }

    fn unary(&mut self) -> Result<Node, ExprError> {
        if self.eat(&Tok::Minus) {
            return Ok(Node::Neg(Box::new(self.unary()?)));
        }
        if self.eat(&Tok::Plus) {
            return self.unary();
        }
        let mut base = self.atom()?;
        if self.eat(&Tok::At) {
            let t = self.peek().clone();
            match &t.tok {
                Tok::Name {
                    text,
                    quoted: false,
                } if !text.contains('.') => {
                    self.next();
                    base = Node::At(Box::new(base), text.clone(), Col(t.col));
                }
                _ => return Err(self.expected("a case name after '@', e.g. rms(wk(a1))@heavy")),
            }
        }
        if self.eat(&Tok::Caret) {
            let exponent = self.unary()?;
            return Ok(Node::Bin(Op::Pow, Box::new(base), Box::new(exponent)));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Node, ExprError> {
        let t = self.peek().clone();
        match &t.tok {
            Tok::Num(v) => {
                self.next();
                Ok(Node::Num(*v))
            }
            Tok::LParen => {
                self.next();
                let n = self.sum()?;
                if !self.eat(&Tok::RParen) {
                    return Err(
                        self.expected(&format!("')' to close the '(' at column {}", t.col + 1))
                    );
                }
                Ok(n)
            }
            Tok::Name {
                text,
                quoted: false,
            } => {
                let call = *self.peek_at(1) == Tok::LParen;
                let func = match text.as_str() {
                    "min" => Some(Func::Min),
                    "max" => Some(Func::Max),
                    "abs" => Some(Func::Abs),
                    _ => None,
                };
                let metric = MetricKind::from_name(text);
                let agg = match text.as_str() {
                    "max_case" => Some(CaseAgg::Max),
                    "mean_case" => Some(CaseAgg::Mean),
                    _ => None,
                };
                if let (true, Some(agg)) = (call, agg) {
                    self.next();
                    self.next(); // '('
                    let inner = self.sum()?;
                    if !self.eat(&Tok::RParen) {
                        return Err(
                            self.expected(&format!("')' after the one argument of {}", agg.name()))
                        );
                    }
                    return Ok(Node::Cases(agg, Box::new(inner)));
                }
                match (call, func, metric) {
                    (true, Some(f), _) => self.function(f),
                    (true, _, Some(m)) => self.metric(m),
                    (false, Some(_), _) | (false, _, Some(_)) => {
                        self.next();
                        Err(self.expected(&format!("'(' after {text}")))
                    }
                    (true, None, None) if Weighting::from_name(text).is_some() => {
                        Err(self.error_here(format!(
                            "a weighted signal {text}(...) is not a number: take a metric of it, e.g. rms({text}(a1))"
                        )))
                    }
                    (true, None, None) => Err(self.error_here(format!(
                        "unknown function '{text}': expected a metric ({METRICS}) or min, max, abs"
                    ))),
                    (false, None, None) => Err(self.error_here(format!(
                        "'{text}' is a signal, not a number: take a metric of it, e.g. peak({text}) or rms({text})"
                    ))),
                }
            }
            Tok::Name { text, quoted: true } => Err(self.error_here(format!(
                "\"{text}\" is a signal, not a number: take a metric of it, e.g. peak(\"{text}\")"
            ))),
            Tok::End => Err(self.expected("a number, a metric such as peak(a1), or '('")),
            _ => Err(self.expected("a number, a metric such as peak(a1), or '('")),
        }
    }

    fn function(&mut self, f: Func) -> Result<Node, ExprError> {
        let name = self.next();
        self.next(); // '('
        let mut args = vec![self.sum()?];
        loop {
            if self.eat(&Tok::Comma) {
                args.push(self.sum()?);
            } else if self.eat(&Tok::RParen) {
                break;
            } else {
                return Err(self.expected(&format!("',' or ')' after an argument of {}", f.name())));
            }
        }
        let ok = match f {
            Func::Abs => args.len() == 1,
            Func::Min | Func::Max => args.len() >= 2,
        };
        if !ok {
            return Err(ExprError::new(
                self.src,
                name.col,
                match f {
                    Func::Abs => format!("abs takes one argument, not {}", args.len()),
                    _ => format!("{} takes two or more arguments, not one", f.name()),
                },
            ));
        }
        Ok(Node::Func(f, args))
    }

    fn metric(&mut self, kind: MetricKind) -> Result<Node, ExprError> {
        if kind.is_frequency() {
            return self.frequency_metric(kind);
        }
        let name = kind.name();
        let col = self.next().col;
        self.next(); // '('
        let signal = self.signal(kind)?;
        let (mut from, mut to) = (None, None);
        while self.eat(&Tok::Comma) {
            let key = self.peek().clone();
            let key_name = match &key.tok {
                Tok::Name {
                    text,
                    quoted: false,
                } if text == "from" || text == "to" => text.clone(),
                _ => return Err(self.expected(&format!("from=T or to=T (s) after ',' in {name}"))),
            };
            let slot = if key_name == "from" {
                &mut from
            } else {
                &mut to
            };
            if slot.is_some() {
                return Err(ExprError::new(
                    self.src,
                    key.col,
                    format!("{key_name} is given twice in {name}"),
                ));
            }
            self.next();
            self.expect(&Tok::Equals, &format!("'=' after {key_name}"))?;
            match self.peek().tok {
                Tok::Num(v) => {
                    *slot = Some(v);
                    self.next();
                }
                _ => {
                    return Err(self.expected(&format!(
                        "a time in seconds (a number ≥ 0) after {key_name}="
                    )))
                }
            }
        }
        if let (Some(f), Some(t)) = (from, to) {
            if f >= t {
                return Err(ExprError::new(
                    self.src,
                    col,
                    format!("the window of {name} is empty: from={f} is not before to={t}"),
                ));
            }
        }
        self.expect(&Tok::RParen, &format!("')' after the arguments of {name}"))?;
        Ok(Node::Metric(MetricCall {
            kind,
            signal,
            from,
            to,
            col: Col(col),
            freq: None,
        }))
    }

    /// `tf(OUT, IN, f=HZ)`, `peak_tf`/`resonance(OUT, IN, from=F0, to=F1)`,
    /// `band_rms(Y, from=F0, to=F1)`, each with an optional `df=HZ`.
    fn frequency_metric(&mut self, kind: MetricKind) -> Result<Node, ExprError> {
        let name = kind.name();
        let col = self.next().col;
        self.next(); // '('
        let signal = self.signal(kind)?;
        let input = if kind.is_transfer() {
            self.expect(
                &Tok::Comma,
                &format!("',' and the input signal after the output of {name}, e.g. {name}(a1, exc.a, ...)"),
            )?;
            if *self.peek_at(1) == Tok::Equals {
                return Err(self.error_here(format!(
                    "expected the input signal (e.g. exc.a) as the second argument of {name}, before its settings"
                )));
            }
            Some(self.signal(kind)?)
        } else {
            None
        };
        let keys: &[&str] = match kind {
            MetricKind::Tf => &["f", "df"],
            _ => &["from", "to", "df"],
        };
        let mut vals: Vec<(String, f64, usize)> = vec![];
        while self.eat(&Tok::Comma) {
            let key = self.peek().clone();
            let k = match &key.tok {
                Tok::Name {
                    text,
                    quoted: false,
                } if keys.contains(&text.as_str()) => text.clone(),
                _ => {
                    return Err(self.expected(&format!(
                        "{} (Hz) after ',' in {name}",
                        keys.iter()
                            .map(|k| format!("{k}="))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )))
                }
            };
            if vals.iter().any(|v| v.0 == k) {
                return Err(ExprError::new(
                    self.src,
                    key.col,
                    format!("{k} is given twice in {name}"),
                ));
            }
            self.next();
            self.expect(&Tok::Equals, &format!("'=' after {k}"))?;
            let at = self.peek().col;
            match self.peek().tok {
                Tok::Num(v) if v > 0.0 => {
                    vals.push((k, v, at));
                    self.next();
                }
                _ => {
                    return Err(
                        self.expected(&format!("a frequency in Hz (a number > 0) after {k}="))
                    )
                }
            }
        }
        self.expect(&Tok::RParen, &format!("')' after the arguments of {name}"))?;
        let get = |k: &str| vals.iter().find(|v| v.0 == k).map(|v| v.1);
        let missing = |what: &str| {
            ExprError::new(
                self.src,
                col,
                format!(
                    "{name} needs {what}, e.g. {}",
                    match kind {
                        MetricKind::Tf => "tf(a1, exc.a, f=4)",
                        MetricKind::BandRms => "band_rms(wk(a1), from=4, to=8)",
                        _ => "peak_tf(a1, exc.a, from=0.5, to=20)",
                    }
                ),
            )
        };
        let (f, band) = if kind == MetricKind::Tf {
            (Some(get("f").ok_or_else(|| missing("f=HZ"))?), None)
        } else {
            let (a, b) = (get("from"), get("to"));
            let (a, b) = a
                .zip(b)
                .ok_or_else(|| missing("a band from=F0, to=F1 (Hz)"))?;
            if a >= b {
                return Err(ExprError::new(
                    self.src,
                    col,
                    format!("the band of {name} is empty: from={a} Hz is not below to={b} Hz"),
                ));
            }
            (None, Some((a, b)))
        };
        Ok(Node::Metric(MetricCall {
            kind,
            signal,
            from: None,
            to: None,
            col: Col(col),
            freq: Some(super::ast::FreqArgs {
                input,
                f,
                band,
                df: get("df"),
            }),
        }))
    }

    fn signal(&mut self, kind: MetricKind) -> Result<Signal, ExprError> {
        let of = kind.name();
        let t = self.peek().clone();
        let expected = |p: &Self| {
            p.expected(&format!(
                "a signal (an FMU output, exc.x, exc.v, exc.a, data.NAME, or wk/wd/wf(...)) as the argument of {of}"
            ))
        };
        if !matches!(
            t.tok,
            Tok::Name { .. } | Tok::Num(_) | Tok::Minus | Tok::LParen
        ) {
            return Err(expected(self));
        }
        if let Tok::Name {
            text,
            quoted: false,
        } = &t.tok
        {
            if *self.peek_at(1) == Tok::LParen {
                let Some(w) = Weighting::from_name(text) else {
                    return Err(self.error_here(format!(
                        "'{text}' is not a weighting: expected wk, wd or wf, or a signal name, as the argument of {of}"
                    )));
                };
                if kind == MetricKind::Seat {
                    return Err(self.error_here(
                        "seat applies the Wk weighting itself: expected an unweighted signal, e.g. seat(a_se)",
                    ));
                }
                self.next();
                self.next(); // '('
                let inner = self.peek().col;
                let source = self.ssum(&format!("{w}(...)"))?;
                if source.leaves().is_empty() {
                    return Err(ExprError::new(
                        self.src,
                        inner,
                        format!("expected a signal name inside {w}(...), not only numbers"),
                    ));
                }
                self.expect(&Tok::RParen, &format!("')' after the signal of {w}"))?;
                return Ok(Signal {
                    source,
                    weighting: Some(w),
                    col: Col(t.col),
                });
            }
        }
        let source = self.ssum(of)?;
        if source.leaves().is_empty() {
            return Err(ExprError::new(
                self.src,
                t.col,
                format!(
                    "expected a signal (an FMU output, exc.x, exc.v, exc.a or data.NAME) as the argument of {of}, not only numbers"
                ),
            ));
        }
        Ok(Signal {
            source,
            weighting: None,
            col: Col(t.col),
        })
    }

    /// Arithmetic of names and numbers to the end of the text.
    pub fn arithmetic(&mut self) -> Result<Source, ExprError> {
        let s = self.ssum("the expression")?;
        if self.peek().tok != Tok::End {
            return Err(self.expected("an operator (+ - * /) or the end of the expression"));
        }
        Ok(s)
    }

    /// Signal arithmetic inside `within` (a metric's or a weighting's argument).
    fn ssum(&mut self, within: &str) -> Result<Source, ExprError> {
        let mut l = self.sprod(within)?;
        loop {
            let op = match self.peek().tok {
                Tok::Plus => Op::Add,
                Tok::Minus => Op::Sub,
                _ => return Ok(l),
            };
            self.next();
            let r = self.sprod(within)?;
            l = Source::Bin(op, Box::new(l), Box::new(r));
        }
    }

    fn sprod(&mut self, within: &str) -> Result<Source, ExprError> {
        let mut l = self.sunary(within)?;
        loop {
            let op = match self.peek().tok {
                Tok::Star => Op::Mul,
                Tok::Slash => Op::Div,
                _ => return Ok(l),
            };
            self.next();
            let r = self.sunary(within)?;
            l = Source::Bin(op, Box::new(l), Box::new(r));
        }
    }

    fn sunary(&mut self, within: &str) -> Result<Source, ExprError> {
        let t = self.peek().clone();
        match &t.tok {
            Tok::Minus => {
                self.next();
                Ok(Source::Neg(Box::new(self.sunary(within)?)))
            }
            Tok::Num(v) => {
                self.next();
                Ok(Source::Num(*v))
            }
            Tok::LParen => {
                self.next();
                let s = self.ssum(within)?;
                if !self.eat(&Tok::RParen) {
                    return Err(
                        self.expected(&format!("')' to close the '(' at column {}", t.col + 1))
                    );
                }
                Ok(s)
            }
            Tok::Name { text, quoted } => {
                if !quoted && *self.peek_at(1) == Tok::LParen {
                    return Err(self.error_here(if Weighting::from_name(text).is_some() {
                        "a signal takes one weighting, of the whole signal: expected a signal name here, e.g. wk(a1 - data.a1)".to_string()
                    } else {
                        format!("'{text}(' inside {within}: expected signal names, numbers and + - * / (a metric is not a signal)")
                    }));
                }
                let s = self.source(text, *quoted, t.col)?;
                self.next();
                Ok(s)
            }
            _ => Err(self.expected(&format!("a signal name or a number in {within}"))),
        }
    }

    fn source(&self, text: &str, quoted: bool, col: usize) -> Result<Source, ExprError> {
        if quoted {
            return Ok(Source::Var(text.into()));
        }
        match text {
            "exc.x" => Ok(Source::Exc(Exc::X)),
            "exc.v" => Ok(Source::Exc(Exc::V)),
            "exc.a" => Ok(Source::Exc(Exc::A)),
            _ if text.starts_with("data.") => Ok(Source::Data {
                file: "data".into(),
                column: text["data.".len()..].into(),
            }),
            _ if text.starts_with("exc.") => Err(ExprError::new(
                self.src,
                col,
                format!("'{text}' is not a signal of the excitation: expected exc.x (m), exc.v (m/s) or exc.a (m/s²) (write \"{text}\" in quotes for an FMU variable of that name)"),
            )),
            _ => Ok(Source::Var(text.into())),
        }
    }
}
