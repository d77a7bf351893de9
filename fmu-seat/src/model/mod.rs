//! The seat–driver model as pure mathematics: parameters, the second-order matrices, the
//! first-order state-space system, its exact discretisation (by the `lti` crate), and the
//! stepping simulation. Nothing here knows about FMI.
#![forbid(unsafe_code)]

mod discrete;
mod matrices;
mod mode;
mod params;
mod seat;
mod system;

pub use discrete::{Discrete, Floor};
pub use lti::{expm, DiscretisationError, ExpmError};
pub use matrices::{damping_matrix, input_matrix, mass_matrix, stiffness_matrix, Link, LINKS};
pub use mode::InputMode;
pub use params::{check_value, ParamError, Params};
pub use seat::{Seat, StepError};
pub use system::{Output, System};

/// Standard gravity `g` (m/s²), for the static load (`F_total`, `sag`): a constant of the
/// model, not a parameter.
pub const G: f64 = 9.80665;

/// Degrees of freedom: index 0 is the seat mass `x_se`, index `i` (1..=7) is body segment `xi`.
pub const NDOF: usize = 8;
/// First-order states: displacements then velocities of the [`NDOF`] masses.
pub const NSTATE: usize = 2 * NDOF;
/// Inputs of the exact step map: floor displacement `x_b` (m) and velocity `v_b` (m/s) in
/// displacement mode; in acceleration mode `[a_b, 0]` (m/s², the second unused).
pub const NINPUT: usize = 2;
/// The FMU's inputs: `x_b` (m), `v_b` (m/s), `a_b` (m/s²), in this order.
pub const NFMU_INPUT: usize = 3;
/// The floor's own states in acceleration mode: `[x_b, v_b]` (m, m/s), integrated from `a_b`.
pub const NFLOOR: usize = 2;

/// Name of each degree of freedom's suffix, in index order (`x_se`, `x1`, ..., `x7`).
pub const DOF_SUFFIX: [&str; NDOF] = ["_se", "1", "2", "3", "4", "5", "6", "7"];

pub type Mat8 = nalgebra::SMatrix<f64, NDOF, NDOF>;
pub type StateVec = nalgebra::SVector<f64, NSTATE>;
pub type InputVec = nalgebra::SVector<f64, NINPUT>;
