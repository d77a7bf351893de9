//! How a study drives an FMU besides the parameters it optimises: which of the FMU's inputs
//! follow which of the floor's signals (or a constant), and which parameters it holds at a
//! value. Plain data, checked here as far as it can be without the FMU.

use crate::excitation::Signal;
use serde::{Deserialize, Serialize};

/// An FMU input bound to a floor signal or a constant: `NAME=SIGNAL`, e.g. `z_r=x`.
#[derive(Clone, Debug, PartialEq)]
pub struct Binding {
    pub input: String,
    pub signal: Signal,
}

impl Binding {
    /// `NAME=SIGNAL`, SIGNAL `x`, `v`, `a` or a number.
    pub fn parse(s: &str) -> Result<Binding, String> {
        let bad = |what: &str| {
            format!(
                "--input \"{s}\": {what}; expected NAME=SIGNAL, SIGNAL x (displacement), \
                 v (velocity), a (acceleration) or a number, e.g. z_r=x"
            )
        };
        let (name, signal) = s.split_once('=').ok_or_else(|| bad("no '='"))?;
        let name = name.trim();
        if name.is_empty() {
            return Err(bad("no input name"));
        }
        let signal = Signal::parse(signal).ok_or_else(|| {
            bad(&format!(
                "signal \"{}\" is not x, v, a or a finite number",
                signal.trim()
            ))
        })?;
        Ok(Binding {
            input: name.into(),
            signal,
        })
    }
}

impl std::fmt::Display for Binding {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}={}", self.input, self.signal)
    }
}

impl Serialize for Binding {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

/// Read back from its text (what [`Serialize`] writes), parsed again.
impl<'de> Deserialize<'de> for Binding {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Binding, D::Error> {
        let text = String::deserialize(d)?;
        Binding::parse(&text).map_err(serde::de::Error::custom)
    }
}

/// A parameter held at a value for the whole study (`--set NAME=VALUE`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    pub name: String,
    /// NaN while `expr` is still to be resolved (and then left out of JSON, which has no NaN).
    #[serde(default = "nan", skip_serializing_if = "is_nan")]
    pub value: f64,
    /// An expression of parameters instead of a number (`1.3*m1`), resolved against the
    /// FMU's start values and the other settings ([`resolve`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expr: Option<String>,
}

fn nan() -> f64 {
    f64::NAN
}

fn is_nan(v: &f64) -> bool {
    v.is_nan()
}

impl Setting {
    /// `NAME=VALUE`.
    pub fn parse(s: &str) -> Result<Setting, String> {
        let bad = |what: &str| format!("--set \"{s}\": {what}; expected NAME=VALUE, e.g. m1=80");
        let (name, value) = s.split_once('=').ok_or_else(|| bad("no '='"))?;
        let name = name.trim();
        if name.is_empty() {
            return Err(bad("no parameter name"));
        }
        let text = value.trim();
        if let Ok(v) = text.parse::<f64>() {
            if !v.is_finite() {
                return Err(bad(&format!("\"{text}\" is not a finite number")));
            }
            return Ok(Setting {
                name: name.into(),
                value: v,
                expr: None,
            });
        }
        // An expression of parameters, e.g. m1=1.3*m1 or F_static=-9.80665*(m_se + m1).
        crate::expr::Expr::parse_arithmetic(text).map_err(|e| {
            bad(&format!(
                "\"{text}\" is neither a finite number nor an expression of parameters ({})",
                e.message
            ))
        })?;
        Ok(Setting {
            name: name.into(),
            value: f64::NAN,
            expr: Some(text.into()),
        })
    }
}

/// The values of `set` (numbers as they are; an expression from the parameters it names:
/// a name another setting holds takes that setting's value, its own name or any other the
/// FMU's start value `start`), in their order; a cycle or a name without a value is refused.
pub fn resolve(set: &[Setting], start: &dyn Fn(&str) -> Option<f64>) -> Result<Vec<f64>, String> {
    fn value(
        i: usize,
        set: &[Setting],
        start: &dyn Fn(&str) -> Option<f64>,
        done: &mut Vec<Option<f64>>,
        busy: &mut Vec<usize>,
    ) -> Result<f64, String> {
        if let Some(v) = done[i] {
            return Ok(v);
        }
        let s = &set[i];
        let Some(text) = &s.expr else {
            return Ok(s.value);
        };
        if busy.contains(&i) {
            let names: Vec<&str> = busy.iter().map(|&j| set[j].name.as_str()).collect();
            return Err(format!(
                "--set {}={text}: the settings {} refer to each other in a cycle",
                s.name,
                names.join(" -> ")
            ));
        }
        busy.push(i);
        let src = crate::expr::Expr::parse_arithmetic(text).map_err(|e| e.to_string())?;
        let mut lookup = |n: &str| -> Result<f64, String> {
            match set.iter().position(|t| t.name == n).filter(|&j| j != i) {
                Some(j) => value(j, set, start, done, busy),
                None => start(n).ok_or_else(|| {
                    format!(
                        "--set {}={text}: {n} has no value to take (not a parameter of the FMU \
                         with a start value, nor set by the study)",
                        s.name
                    )
                }),
            }
        };
        let v = crate::expr::ast::eval_arithmetic(&src, &mut lookup)?;
        busy.pop();
        if !v.is_finite() {
            return Err(format!("--set {}={text}: it is {v}", s.name));
        }
        done[i] = Some(v);
        Ok(v)
    }
    let mut done = vec![None; set.len()];
    (0..set.len())
        .map(|i| value(i, set, start, &mut done, &mut vec![]))
        .collect()
}

/// The bindings and held parameters of a study, and whether its floor moves (with
/// `--excitation none` it does not: no input may follow `x`, `v` or `a`).
#[derive(Clone, Debug, PartialEq)]
pub struct Drive {
    /// The inputs bound (by `--input`, a study file or the FMU's default studies); an input
    /// left unbound keeps its start value.
    pub inputs: Vec<Binding>,
    /// Parameters held at a value, set before initialisation.
    pub set: Vec<Setting>,
    /// Whether there is a floor motion to bind inputs to.
    pub floor: bool,
}

impl Drive {
    /// Each input bound once, none to the floor when there is none; each parameter held once
    /// and not also among the optimised `params`.
    pub fn check(&self, params: &[String]) -> Result<(), String> {
        for (i, b) in self.inputs.iter().enumerate() {
            if self.inputs[..i].iter().any(|c| c.input == b.input) {
                return Err(format!("--input {}: input {} is bound twice", b, b.input));
            }
            if !self.floor && b.signal.is_floor() {
                return Err(format!(
                    "--input {b}: binds the floor's {}, but --excitation none has no floor \
                     motion: bind a number, or choose an excitation",
                    b.signal
                ));
            }
        }
        for (i, s) in self.set.iter().enumerate() {
            if self.set[..i].iter().any(|t| t.name == s.name) {
                return Err(format!("--set {}: {} is set twice", s.name, s.name));
            }
            if params.contains(&s.name) {
                return Err(format!(
                    "--set {}={}: {} is also optimised by --param; a parameter is either \
                     optimised or held",
                    s.name, s.value, s.name
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_may_be_expressions_of_parameters() {
        let set: Vec<Setting> = ["F=-9.80665*(m_se + m1 + m2)", "m1=1.3*m1", "m2=7", "k=2*k"]
            .iter()
            .map(|s| Setting::parse(s).unwrap())
            .collect();
        let start = |n: &str| match n {
            "m_se" => Some(15.0),
            "m1" => Some(5.55),
            "m2" => Some(6.94),
            "k" => Some(100.0),
            _ => None,
        };
        let v = resolve(&set, &start).unwrap();
        // F follows the masses as set: m1 scaled from its start value, m2 as given.
        assert_eq!(v[1], 1.3 * 5.55);
        assert_eq!(v[0], -9.80665 * (15.0 + 1.3 * 5.55 + 7.0));
        assert_eq!((v[2], v[3]), (7.0, 200.0));
        let cyc: Vec<Setting> = ["a=b+1", "b=2*a"]
            .iter()
            .map(|s| Setting::parse(s).unwrap())
            .collect();
        let e = resolve(&cyc, &|_| Some(1.0)).unwrap_err();
        assert!(e.contains("refer to each other in a cycle"), "{e}");
        let e = resolve(&[Setting::parse("a=2*zz").unwrap()], &start).unwrap_err();
        assert!(e.contains("zz has no value to take"), "{e}");
        let e = Setting::parse("a=2*").unwrap_err();
        assert!(
            e.contains("neither a finite number nor an expression"),
            "{e}"
        );
    }
}
