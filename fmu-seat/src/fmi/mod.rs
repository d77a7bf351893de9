//! The FMI 2.0 Co-Simulation C API: a thin, checked shell around [`crate::model::Seat`].
//!
//! - `exports`: the `fmi2*` functions; each checks its arguments' pointers, the calling
//!   sequence, and catches panics, then calls the instance. Nothing else is `unsafe`.
//! - `signatures`: the build fails if an export's type differs from the header's `fmi2…TYPE`.
//! - `instance`: one FMU instance (no global state: many instances, many threads).
//! - `lifecycle`: the calling-sequence state machine as data.
//! - `logger`: messages to the master's logger, by category.
//! - `snapshot`: FMU states, their serialisation.

mod exports;
mod instance;
mod lifecycle;
mod logger;
mod signatures;
mod snapshot;
