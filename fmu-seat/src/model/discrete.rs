//! Exact discretisation of the linear system over one communication step `h`, for inputs
//! that are held (zero-order hold) or change linearly (first-order hold) over the step.
//!
//! Method: the block matrix exponential of the augmented system (Van Loan, "Computing
//! integrals involving the matrix exponential", IEEE TAC 1978). With `ż = Az + Bu`, `u̇ = w`,
//! `ẇ = 0`, `exp([[A, B, 0], [0, 0, I], [0, 0, 0]] h) = [[Φ, Γ₀, Γ₁], [0, I, hI], [0, 0, I]]`,
//! so `z(h) = Φ z(0) + Γ₀ u(0) + Γ₁ u̇` exactly.

use super::{InputVec, StateVec, System, NINPUT, NSTATE};
use nalgebra::SMatrix;

const NAUG: usize = NSTATE + 2 * NINPUT;

/// The exact one-step map for step size `h` (s).
#[derive(Clone, Debug)]
pub struct Discrete {
    pub h: f64,
    pub phi: SMatrix<f64, NSTATE, NSTATE>,
    pub gamma0: SMatrix<f64, NSTATE, NINPUT>,
    pub gamma1: SMatrix<f64, NSTATE, NINPUT>,
}

impl Discrete {
    pub fn new(sys: &System, h: f64) -> Self {
        let mut e = SMatrix::<f64, NAUG, NAUG>::zeros();
        e.fixed_view_mut::<NSTATE, NSTATE>(0, 0)
            .copy_from(&(sys.a * h));
        e.fixed_view_mut::<NSTATE, NINPUT>(0, NSTATE)
            .copy_from(&(sys.b * h));
        e.fixed_view_mut::<NINPUT, NINPUT>(NSTATE, NSTATE + NINPUT)
            .copy_from(&(SMatrix::<f64, NINPUT, NINPUT>::identity() * h));
        let x = e.exp();
        Discrete {
            h,
            phi: x.fixed_view::<NSTATE, NSTATE>(0, 0).into_owned(),
            gamma0: x.fixed_view::<NSTATE, NINPUT>(0, NSTATE).into_owned(),
            gamma1: x
                .fixed_view::<NSTATE, NINPUT>(0, NSTATE + NINPUT)
                .into_owned(),
        }
    }

    /// State after one step from `z`, input `u` at the step's start changing at rate `du`.
    #[inline]
    pub fn step(&self, z: &StateVec, u: &InputVec, du: Option<&InputVec>) -> StateVec {
        let mut next = self.phi * z;
        next.gemv(1.0, &self.gamma0, u, 1.0);
        if let Some(du) = du {
            next.gemv(1.0, &self.gamma1, du, 1.0);
        }
        next
    }
}
