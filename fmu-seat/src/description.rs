//! The FMU's variables, value references and start values, generated at build time from
//! `modelDescription/modelDescription.xml` (see `build.rs`), so the code cannot drift from it:
//! the generic table the FMI layer checks values against ([`DESCRIPTION`], [`VARIABLES`],
//! [`vr`]), and what each variable is in the seat model ([`KINDS`]).

use crate::model::{Output, Params};
pub use fmi_export::{Causality, Variability, Variable};

/// What a value reference points at in the model.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    Param {
        get: fn(&Params) -> f64,
        set: fn(&mut Params, f64),
    },
    /// A calculated parameter, a function of the parameters (`m_susp`, `sag`).
    Calculated(fn(&Params) -> f64),
    /// `input_mode`: what drives the seat (`crate::model::InputMode`).
    Mode,
    /// Input index: 0 `x_b`, 1 `v_b`, 2 `a_b`.
    Input(usize),
    Output(Output),
    /// The floor's own quantity in acceleration mode: 0 `x_floor`, 1 `v_floor` (continuous
    /// states in Model Exchange), 2 `a_floor` (`v_floor`'s derivative).
    Floor(usize),
}

include!(concat!(env!("OUT_DIR"), "/description.rs"));
include!(concat!(env!("OUT_DIR"), "/seat_kinds.rs"));

/// The variable with value reference `vr` (value references are indices, checked at build).
pub fn variable(vr: u32) -> Option<&'static Variable> {
    DESCRIPTION.variables.get(vr as usize)
}

/// The variable called `name`.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    DESCRIPTION.variables.iter().find(|v| v.name == name)
}
