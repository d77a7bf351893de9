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
    pub value: f64,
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
        let value = value
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("\"{}\" is not a finite number", value.trim())))?;
        Ok(Setting {
            name: name.into(),
            value,
        })
    }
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
