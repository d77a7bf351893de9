//! A model's description as the layer uses it at run time: identity, capabilities, log
//! categories and the table of variables. An FMU's build.rs generates it from its
//! `modelDescription.xml` (see `build` (feature `build`)), so the code cannot drift from the XML.
#![forbid(unsafe_code)]

use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl Causality {
    /// "a parameter", "an output", ...: for messages.
    pub fn with_article(self) -> &'static str {
        match self {
            Causality::Parameter => "a parameter",
            Causality::CalculatedParameter => "a calculated parameter",
            Causality::Input => "an input",
            Causality::Output => "an output",
            Causality::Local => "a local variable",
            Causality::Independent => "an independent variable",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// One `<ScalarVariable>` with a `<Real>` (the only type the layer supports).
#[derive(Clone, Copy, Debug)]
pub struct Variable {
    pub name: &'static str,
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    /// The unit's name, `""` if none.
    pub unit: &'static str,
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The nominal value (Model Exchange: of a state, for the solver's error weights).
    pub nominal: Option<f64>,
}

/// What the `<CoSimulation>` element declares; the layer refuses what is not declared.
#[derive(Clone, Copy, Debug)]
pub struct Capabilities {
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
    pub can_handle_variable_communication_step_size: bool,
    /// A `<ModelExchange>` element beside `<CoSimulation>` (FMI 2.0 Model Exchange, and
    /// FMI 3.0 Model Exchange in the FMI 3.0 archive).
    pub model_exchange: bool,
}

#[derive(Clone, Copy, Debug)]
pub struct Description {
    pub guid: &'static str,
    pub model_identifier: &'static str,
    pub log_categories: &'static [&'static str],
    /// Indexed by value reference (the generator checks they are 0, 1, 2, ... in order).
    pub variables: &'static [Variable],
    /// `SetRule::table(variables)`: what `fmi2SetReal` accepts for each value reference, in
    /// a dense table made at compile time, so the hot path checks a value in three compares.
    pub set_rules: &'static [SetRule],
    /// Model Exchange: the value references of the continuous states, in the order of the
    /// state vector (`<ModelStructure><Derivatives>`); empty without Model Exchange.
    pub states: &'static [u32],
    /// The value references of the states' derivatives, in the same order.
    pub derivatives: &'static [u32],
    pub capabilities: Capabilities,
}

impl Description {
    #[inline]
    pub fn variable(&self, vr: u32) -> Option<&'static Variable> {
        self.variables.get(vr as usize)
    }

    /// The variables with causality `parameter`, in value-reference order.
    pub fn parameters(&self) -> impl Iterator<Item = &'static Variable> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
    }
}

/// What `fmi2SetReal` accepts for one variable, distilled from its causality, variability
/// and `[min, max]` for the hot path: settable in the stages whose bit is in `stages`, and
/// `lo <= value <= hi`, where `lo`, `hi` are the declared bounds clamped to the finite range,
/// so that the same two compares refuse NaN and ±inf. A value that passes passes every check
/// of the full path ([`Variable::check`] and the causality rules); one that fails takes the
/// full path, which names what is wrong.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SetRule {
    pub lo: f64,
    pub hi: f64,
    /// Bit 0: before `fmi2ExitInitializationMode`; bit 1: after (Co-Simulation, and Model
    /// Exchange's EventMode); bit 2: Model Exchange's ContinuousTimeMode (inputs only).
    pub stages: u8,
}

impl SetRule {
    /// Settable before `fmi2ExitInitializationMode`.
    pub const INITIALIZATION: u8 = 1;
    /// Settable after it.
    pub const SIMULATION: u8 = 2;
    /// Settable while a solver integrates (Model Exchange's ContinuousTimeMode).
    pub const CONTINUOUS_TIME: u8 = 4;

    pub const fn of(v: &Variable) -> SetRule {
        let stages = match (v.causality, v.variability) {
            (Causality::Input, _) => {
                Self::INITIALIZATION | Self::SIMULATION | Self::CONTINUOUS_TIME
            }
            (Causality::Parameter, Variability::Fixed) => Self::INITIALIZATION,
            (Causality::Parameter, _) => Self::INITIALIZATION | Self::SIMULATION,
            _ => 0,
        };
        // `f64::max` ignores a NaN bound, as `Variable::check` does.
        let lo = match v.min {
            Some(m) => m.max(-f64::MAX),
            None => -f64::MAX,
        };
        let hi = match v.max {
            Some(m) => m.min(f64::MAX),
            None => f64::MAX,
        };
        SetRule { lo, hi, stages }
    }

    /// The rule of every variable, indexed like `variables`.
    pub const fn table<const N: usize>(variables: &[Variable; N]) -> [SetRule; N] {
        let mut rules = [SetRule {
            lo: 0.0,
            hi: 0.0,
            stages: 0,
        }; N];
        let mut i = 0;
        while i < N {
            rules[i] = SetRule::of(&variables[i]);
            i += 1;
        }
        rules
    }

    /// Whether `value` may be set in the stage whose bit is `stage`.
    #[inline(always)]
    pub fn accepts(&self, stage: u8, value: f64) -> bool {
        self.stages & stage != 0 && value >= self.lo && value <= self.hi
    }
}

/// A number as a message shows it: plain when of ordinary size, else in exponent form.
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a != 0.0 && a.is_finite() && !(1e-4..1e6).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

impl Variable {
    /// The check fmi2SetReal applies to a value, and deserialisation to every parameter:
    /// finite, and within `[min, max]` where the description gives them.
    #[inline]
    pub fn check(&self, value: f64) -> Result<(), String> {
        let below = self.min.is_some_and(|m| value < m);
        let above = self.max.is_some_and(|m| value > m);
        if !value.is_finite() || below || above {
            return Err(self.refusal(value));
        }
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn refusal(&self, value: f64) -> String {
        if !value.is_finite() {
            return format!("{} = {value}: expected a finite value", self.name);
        }
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let lo = self.min.map_or("-inf".into(), |m| Num(m).to_string());
        let hi = self.max.map_or("inf".into(), |m| Num(m).to_string());
        format!(
            "{} = {}{unit} is outside its valid range [{lo}, {hi}]{unit}",
            self.name,
            Num(value)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn var(
        causality: Causality,
        variability: Variability,
        min: Option<f64>,
        max: Option<f64>,
    ) -> Variable {
        Variable {
            name: "v",
            vr: 0,
            causality,
            variability,
            unit: "",
            start: None,
            min,
            max,
            nominal: None,
        }
    }

    /// The full path's verdict: settable in this stage (the causality rules of
    /// `Instance::set_real`) and `Variable::check`.
    fn full(v: &Variable, stage: u8, value: f64) -> bool {
        let initialization = stage == SetRule::INITIALIZATION;
        let settable = match v.causality {
            Causality::Input => true,
            Causality::Parameter if stage == SetRule::CONTINUOUS_TIME => false,
            Causality::Parameter => v.variability != Variability::Fixed || initialization,
            _ => false,
        };
        settable && v.check(value).is_ok()
    }

    /// The table's three compares give the full checks' verdict on every kind of variable
    /// and every awkward value: non-finite, the bounds themselves and their neighbours, the
    /// ends of the finite range, a NaN bound.
    #[test]
    fn a_set_rule_accepts_exactly_what_the_full_checks_accept() {
        let causalities = [
            Causality::Parameter,
            Causality::CalculatedParameter,
            Causality::Input,
            Causality::Output,
            Causality::Local,
            Causality::Independent,
        ];
        let variabilities = [
            Variability::Constant,
            Variability::Fixed,
            Variability::Tunable,
            Variability::Discrete,
            Variability::Continuous,
        ];
        let bounds = [
            None,
            Some(-3.25),
            Some(0.0),
            Some(17.5),
            Some(f64::NAN),
            Some(f64::INFINITY),
            Some(f64::NEG_INFINITY),
        ];
        let mut values = vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            -f64::MAX,
            0.0,
            -0.0,
            1e-300,
        ];
        for b in [-3.25f64, 17.5] {
            values.extend([b, b.next_up(), b.next_down()]);
        }
        let mut cases = 0;
        for c in causalities {
            for vb in variabilities {
                for min in bounds {
                    for max in bounds {
                        let v = var(c, vb, min, max);
                        let rule = SetRule::of(&v);
                        for &x in &values {
                            for bit in [
                                SetRule::INITIALIZATION,
                                SetRule::SIMULATION,
                                SetRule::CONTINUOUS_TIME,
                            ] {
                                assert_eq!(
                                    rule.accepts(bit, x),
                                    full(&v, bit, x),
                                    "{c:?} {vb:?} [{min:?}, {max:?}], value {x}, stage bit {bit}"
                                );
                                cases += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(cases > 10_000);
    }

    #[test]
    fn the_table_holds_each_variables_rule_in_order() {
        const VARS: [Variable; 2] = [
            Variable {
                name: "a",
                vr: 0,
                causality: Causality::Input,
                variability: Variability::Continuous,
                unit: "",
                start: None,
                min: Some(-1.0),
                max: None,
                nominal: None,
            },
            Variable {
                name: "b",
                vr: 1,
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                unit: "",
                start: None,
                min: None,
                max: Some(2.0),
                nominal: None,
            },
        ];
        const TABLE: [SetRule; 2] = SetRule::table(&VARS);
        assert_eq!(TABLE, [SetRule::of(&VARS[0]), SetRule::of(&VARS[1])]);
        assert_eq!(
            TABLE[0],
            SetRule {
                lo: -1.0,
                hi: f64::MAX,
                stages: 7
            }
        );
        assert_eq!(
            TABLE[1],
            SetRule {
                lo: -f64::MAX,
                hi: 2.0,
                stages: 1
            }
        );
    }
}
