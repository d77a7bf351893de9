//! `seat.fmu`: the 8-DOF seated-driver + seat-suspension model (a 7-DOF human body on a
//! 1-DOF seat) as an FMI 2.0 Co-Simulation FMU.
//!
//! - [`model`]: the mathematics, pure Rust, no FFI.
//! - [`description`]: the variables, generated from `modelDescription/modelDescription.xml`.
//! - `fmi`: the thin, checked FMI 2.0 C API shell around [`model::Seat`].

pub mod description;
mod fmi;
pub mod model;
