//! Linear time-invariant systems `ż = A z + B u`, pure Rust: the matrix exponential
//! ([`expm`]) and the exact discretisations over a step `h` of inputs held constant
//! ([`zoh`], zero-order hold) or changing linearly ([`foh`], first-order hold), both from
//! one block exponential (Van Loan 1978).
//!
//! Matrices are nalgebra's fixed-size ones; the block matrix's size is a const parameter
//! checked at compile time (`N + M` for the zero-order hold, `N + 2M` for the first-order
//! hold), as stable Rust cannot yet write it as a sum. Nothing panics on bad numbers: a
//! non-finite matrix, one too large to exponentiate in bounded time, or an overflow is an
//! error naming the step and the norm.
#![forbid(unsafe_code)]

mod expm;
mod hold;
mod product;
#[cfg(test)]
mod rng;

pub use expm::{expm, norm1, ExpmError, MAX_SQUARINGS};
pub use hold::{foh, zoh, DiscretisationError, Foh, Zoh};
