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
    /// `[Φ Γ₀ Γ₁]`, column-major, for the step's single pass over contiguous columns.
    packed: SMatrix<f64, NSTATE, NAUG>,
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
            packed: x.fixed_view::<NSTATE, NAUG>(0, 0).into_owned(),
        }
    }

    /// `Φ = e^{Ah}`.
    pub fn phi(&self) -> SMatrix<f64, NSTATE, NSTATE> {
        self.packed.fixed_view::<NSTATE, NSTATE>(0, 0).into_owned()
    }

    /// `Γ₀`: the response to inputs held over the step.
    pub fn gamma0(&self) -> SMatrix<f64, NSTATE, NINPUT> {
        self.packed
            .fixed_view::<NSTATE, NINPUT>(0, NSTATE)
            .into_owned()
    }

    /// State after one step from `z`, input `u` at the step's start changing at rate `du`
    /// (`None`: held). The FMU's hot path: one pass `Σⱼ columnⱼ · wⱼ` over the contiguous
    /// columns of `[Φ Γ₀ Γ₁]`, which the compiler vectorises.
    #[inline]
    pub fn step(&self, z: &StateVec, u: &InputVec, du: Option<&InputVec>) -> StateVec {
        let cols = self.packed.as_slice();
        let (phi, gammas) = cols.split_at(NSTATE * NSTATE);
        let (g0, g1) = gammas.split_at(NSTATE * NINPUT);
        let g1 = if du.is_some() { g1 } else { &[] };
        let du = du.map(|d| d.as_slice()).unwrap_or(&[]);
        let next = combine(phi, z.as_slice(), g0, u.as_slice(), g1, du);
        StateVec::from(next)
    }
}

/// `Σⱼ columnⱼ · wⱼ` over the column blocks `(Φ, z)`, `(Γ₀, u)`, `(Γ₁, du)`. Compiled twice,
/// for baseline x86-64 and for AVX2 (chosen at run time); both do the same operations in the
/// same order, so results are bit-identical.
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn combine(phi: &[f64], z: &[f64], g0: &[f64], u: &[f64], g1: &[f64], du: &[f64]) -> [f64; NSTATE] {
    let mut next = [0.0; NSTATE];
    for (cols, w) in [(phi, z), (g0, u), (g1, du)] {
        for (col, &wj) in cols.chunks_exact(NSTATE).zip(w) {
            for (y, c) in next.iter_mut().zip(col) {
                *y += c * wj;
            }
        }
    }
    next
}
