//! The FMU's variables, value references and start values, generated at build time from
//! `modelDescription/modelDescription.xml` (see `build.rs`), so the code cannot drift from it.

use crate::model::{Output, Params};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Continuous,
}

/// What a value reference points at in the model.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    Param {
        get: fn(&Params) -> f64,
        set: fn(&mut Params, f64),
    },
    /// Input index: 0 `x_b`, 1 `v_b`.
    Input(usize),
    Output(Output),
}

#[derive(Clone, Copy, Debug)]
pub struct Variable {
    pub name: &'static str,
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub kind: Kind,
}

include!(concat!(env!("OUT_DIR"), "/description.rs"));

/// The variable with value reference `vr` (value references are indices, checked by build.rs).
pub fn variable(vr: u32) -> Option<&'static Variable> {
    VARIABLES.get(vr as usize)
}
