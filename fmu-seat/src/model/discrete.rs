//! The seat's one-step map over a communication step `h`, for inputs held (zero-order
//! hold) or changing linearly (first-order hold) over the step: the exact map from
//! [`lti::foh`] (Van Loan's block exponential), laid out as columns for the FMU's hot path,
//! a fixed-order matrix–vector product that gives the same bits on every target.

use super::{InputMode, InputVec, StateVec, System, NFLOOR, NINPUT, NSTATE};
use lti::DiscretisationError;

/// Columns of `[Φ Γ₀ Γ₁]`.
const NAUG: usize = NSTATE + 2 * NINPUT;
/// Columns used with held inputs: `[Φ Γ₀]`.
const NHOLD: usize = NSTATE + NINPUT;
/// Independent partial sums of the step's product (columns `j ≡ g mod LANES` go to sum `g`):
/// enough that the floating-point add latency is hidden behind the multiplies.
const LANES: usize = 4;
/// Partial sums computed in one pass over the columns, for all rows at once: 16 rows are
/// two AVX-512 or four AVX2 registers, so a pass holds 4 or 8 sums in registers, and each
/// `wⱼ` is broadcast once, for the one pass whose sums take column `j`.
const PASS: usize = 2;

/// `[Φ Γ₀ Γ₁]` as contiguous columns, aligned for whole-register loads.
#[derive(Clone, Debug, PartialEq)]
#[repr(C, align(64))]
struct Columns([[f64; NSTATE]; NAUG]);

/// The exact one-step map for step size `h` (s).
#[derive(Clone, Debug)]
pub struct Discrete {
    pub h: f64,
    cols: Columns,
    /// Acceleration mode: the floor's own map, `[x_b, v_b]` driven by `a_b`.
    floor: Option<Floor>,
}

/// The floor's exact step `f' = Φ f + Γ₀ a_b + Γ₁ ȧ_b`, `f = [x_b, v_b]`, of the double
/// integrator `ẋ_b = v_b`, `v̇_b = a_b`, by the same block exponential as the seat's map
/// (for this nilpotent `A` its series ends: `Φ = [1 h; 0 1]`, `Γ₀ = [h²/2; h]`,
/// `Γ₁ = [h³/6; h²/2]`, to rounding).
#[derive(Clone, Debug, PartialEq)]
pub struct Floor {
    pub phi: [[f64; NFLOOR]; NFLOOR],
    pub gamma0: [f64; NFLOOR],
    pub gamma1: [f64; NFLOOR],
}

impl Floor {
    fn new(h: f64) -> Result<Self, DiscretisationError> {
        let a = nalgebra::SMatrix::<f64, NFLOOR, NFLOOR>::new(0.0, 1.0, 0.0, 0.0);
        let b = nalgebra::SMatrix::<f64, NFLOOR, 1>::new(0.0, 1.0);
        let m = lti::foh::<NFLOOR, 1, { NFLOOR + 2 }>(&a, &b, None, h)?;
        Ok(Floor {
            phi: std::array::from_fn(|r| std::array::from_fn(|c| m.phi[(r, c)])),
            gamma0: std::array::from_fn(|r| m.gamma0[r]),
            gamma1: std::array::from_fn(|r| m.gamma1[r]),
        })
    }

    /// The floor after the step, `a_b` at the step's start changing at rate `da_b`; in a
    /// fixed scalar order, so every target gives the same bits.
    #[inline]
    pub fn step(&self, f: &[f64; NFLOOR], a_b: f64, da_b: f64) -> [f64; NFLOOR] {
        std::array::from_fn(|r| {
            self.phi[r][0] * f[0]
                + self.phi[r][1] * f[1]
                + self.gamma0[r] * a_b
                + self.gamma1[r] * da_b
        })
    }
}

impl Discrete {
    /// Fails (rather than hanging or returning non-finite maps) when `A·h` has a non-finite
    /// entry or a norm whose exponential cannot be computed in bounded time.
    pub fn new(sys: &System, h: f64) -> Result<Self, DiscretisationError> {
        // No direct feed of the inputs' rates: `v_b` is an input of its own.
        let map = lti::foh::<NSTATE, NINPUT, NAUG>(&sys.a, &sys.b, None, h)?;
        let mut cols = Columns([[0.0; NSTATE]; NAUG]);
        let blocks = [
            (0, map.phi.as_slice()),
            (NSTATE, map.gamma0.as_slice()),
            (NHOLD, map.gamma1.as_slice()),
        ];
        for (j0, block) in blocks {
            for (col, src) in cols.0[j0..].iter_mut().zip(block.chunks_exact(NSTATE)) {
                col.copy_from_slice(src);
            }
        }
        let floor = match sys.mode {
            InputMode::Displacement => None,
            InputMode::Acceleration => Some(Floor::new(h)?),
        };
        Ok(Discrete { h, cols, floor })
    }

    /// The floor's map (acceleration mode only).
    pub fn floor(&self) -> Option<&Floor> {
        self.floor.as_ref()
    }

    fn block<const R: usize, const C: usize>(&self, j0: usize) -> nalgebra::SMatrix<f64, R, C> {
        nalgebra::SMatrix::from_fn(|r, c| self.cols.0[j0 + c][r])
    }

    /// `Φ = e^{Ah}`.
    pub fn phi(&self) -> nalgebra::SMatrix<f64, NSTATE, NSTATE> {
        self.block(0)
    }

    /// `Γ₀`: the response to inputs held over the step.
    pub fn gamma0(&self) -> nalgebra::SMatrix<f64, NSTATE, NINPUT> {
        self.block(NSTATE)
    }

    /// `Γ₁`: the response to inputs changing at a unit rate over the step.
    pub fn gamma1(&self) -> nalgebra::SMatrix<f64, NSTATE, NINPUT> {
        self.block(NHOLD)
    }

    /// Advances `z` by one step, input `u` at the step's start changing at rate `du`
    /// (`None`: held, and `Γ₁` is skipped). Returns false, leaving `z` as it was, if the
    /// result would not be finite. The FMU's hot path.
    #[inline]
    pub fn advance(&self, z: &mut StateVec, u: &InputVec, du: Option<&InputVec>) -> bool {
        let z = z.as_mut_slice();
        let (Ok(z), Ok(u)) = (
            <&mut [f64; NSTATE]>::try_from(z),
            <&[f64; NINPUT]>::try_from(u.as_slice()),
        ) else {
            return false;
        };
        match du.map(|d| <&[f64; NINPUT]>::try_from(d.as_slice())) {
            Some(Ok(du)) => advance_ramp(&self.cols.0, z, u, du),
            Some(Err(_)) => false,
            None => advance_hold(&self.cols.0, z, u),
        }
    }

    /// The state after one step from `z` (see [`Discrete::advance`]), `None` if not finite.
    pub fn step(&self, z: &StateVec, u: &InputVec, du: Option<&InputVec>) -> Option<StateVec> {
        let mut next = *z;
        self.advance(&mut next, u, du).then_some(next)
    }
}

/// `Σⱼ columnⱼ · wⱼ` over the first `N` columns, `w = [z; u; du]`, in a fixed order that
/// every target follows exactly: partial sum `g` (of [`LANES`]) takes the columns
/// `j ≡ g (mod LANES)` in increasing `j`, starting from its first product; then
/// `y = (s₀ + s₁) + (s₂ + s₃)`. Each row's operations are the same scalar multiplies and
/// adds whatever the vector width, and Rust never fuses them into FMA, so all code paths
/// give the same bits.
#[inline(always)]
fn kernel<const N: usize>(
    cols: &[[f64; NSTATE]; NAUG],
    z: &[f64; NSTATE],
    u: &[f64; NINPUT],
    du: &[f64; NINPUT],
) -> [f64; NSTATE] {
    const { assert!(N >= LANES && N <= NAUG && LANES == 2 * PASS) };
    // `w = [z; u; du]` read in place (every index is a constant once unrolled), not copied
    // to the stack first.
    let w = |j: usize| match j {
        ..NSTATE => z[j],
        NSTATE..NHOLD => u[j - NSTATE],
        _ => du[j - NHOLD],
    };
    let (a, b) = (pass::<N>(cols, &w, 0), pass::<N>(cols, &w, PASS));
    std::array::from_fn(|r| a[r] + b[r])
}

/// `s_g0 + s_(g0+1)` of [`kernel`] for every row.
#[inline(always)]
fn pass<const N: usize>(
    cols: &[[f64; NSTATE]; NAUG],
    w: &impl Fn(usize) -> f64,
    g0: usize,
) -> [f64; NSTATE] {
    let mut s = [[0.0; NSTATE]; PASS];
    for (h, sh) in s.iter_mut().enumerate() {
        let g = g0 + h;
        for (x, c) in sh.iter_mut().zip(&cols[g]) {
            *x = c * w(g);
        }
    }
    for q in 1..N / LANES {
        for (h, sh) in s.iter_mut().enumerate() {
            let j = q * LANES + g0 + h;
            for (x, c) in sh.iter_mut().zip(&cols[j]) {
                *x += c * w(j);
            }
        }
    }
    for (h, sh) in s.iter_mut().enumerate() {
        let g = g0 + h;
        if g < N % LANES {
            let j = N / LANES * LANES + g;
            for (x, c) in sh.iter_mut().zip(&cols[j]) {
                *x += c * w(j);
            }
        }
    }
    std::array::from_fn(|r| s[0][r] + s[1][r])
}

/// Whether every entry is finite, without branches (`|y| ≤ f64::MAX` is false for NaN).
#[inline(always)]
fn all_finite(y: &[f64; NSTATE]) -> bool {
    y.iter().fold(true, |ok, v| ok & (v.abs() <= f64::MAX))
}

/// [`kernel`] over `[Φ Γ₀]` into `z` if finite; compiled for baseline x86-64, AVX2 and
/// AVX-512 (chosen once at run time).
#[multiversion::multiversion(targets("x86_64+avx512f", "x86_64+avx2"))]
fn advance_hold(cols: &[[f64; NSTATE]; NAUG], z: &mut [f64; NSTATE], u: &[f64; NINPUT]) -> bool {
    let y = kernel::<NHOLD>(cols, z, u, &[0.0; NINPUT]);
    let ok = all_finite(&y);
    if ok {
        *z = y;
    }
    ok
}

/// [`kernel`] over `[Φ Γ₀ Γ₁]` into `z` if finite.
#[multiversion::multiversion(targets("x86_64+avx512f", "x86_64+avx2"))]
fn advance_ramp(
    cols: &[[f64; NSTATE]; NAUG],
    z: &mut [f64; NSTATE],
    u: &[f64; NINPUT],
    du: &[f64; NINPUT],
) -> bool {
    let y = kernel::<NAUG>(cols, z, u, du);
    let ok = all_finite(&y);
    if ok {
        *z = y;
    }
    ok
}

#[cfg(test)]
mod tests {
    use super::*;

    type Cols = [[f64; NSTATE]; NAUG];

    fn split(w: &[f64; NAUG]) -> (&[f64; NSTATE], &[f64; NINPUT], &[f64; NINPUT]) {
        let (z, rest) = w.split_first_chunk::<NSTATE>().unwrap();
        let (u, du) = rest.split_first_chunk::<NINPUT>().unwrap();
        (z, u, du.try_into().unwrap())
    }

    fn both(cols: &Cols, w: &[f64; NAUG]) -> [[f64; NSTATE]; 2] {
        let (z, u, du) = split(w);
        [
            kernel::<NHOLD>(cols, z, u, du),
            kernel::<NAUG>(cols, z, u, du),
        ]
    }

    /// The kernel for one target only: `multiversion` falls back to baseline where the CPU
    /// lacks it, so each is at least a valid path on this machine.
    #[multiversion::multiversion(targets("x86_64+avx512f"))]
    fn only_avx512(cols: &Cols, w: &[f64; NAUG]) -> [[f64; NSTATE]; 2] {
        both(cols, w)
    }

    #[multiversion::multiversion(targets("x86_64+avx2"))]
    fn only_avx2(cols: &Cols, w: &[f64; NAUG]) -> [[f64; NSTATE]; 2] {
        both(cols, w)
    }

    #[inline(never)]
    fn baseline(cols: &Cols, w: &[f64; NAUG]) -> [[f64; NSTATE]; 2] {
        both(cols, w)
    }

    /// What the run-time dispatch picks (AVX-512 or AVX2 on most machines).
    fn dispatched(cols: &Cols, w: &[f64; NAUG]) -> [[f64; NSTATE]; 2] {
        let (z, u, du) = split(w);
        let (mut a, mut b) = (*z, *z);
        assert!(advance_hold(cols, &mut a, u));
        assert!(advance_ramp(cols, &mut b, u, du));
        [a, b]
    }

    /// The documented order written as plain scalar loops.
    fn reference(cols: &Cols, w: &[f64; NAUG], n: usize) -> [f64; NSTATE] {
        std::array::from_fn(|r| {
            let partial = |g: usize| {
                let mut s = cols[g][r] * w[g];
                let mut j = g + LANES;
                while j < n {
                    s += cols[j][r] * w[j];
                    j += LANES;
                }
                s
            };
            (partial(0) + partial(1)) + (partial(2) + partial(3))
        })
    }

    fn bits(y: &[f64; NSTATE]) -> [u64; NSTATE] {
        y.map(f64::to_bits)
    }

    /// Every code path gives the same bits, on values of widely different magnitudes (where
    /// any change of order or fused multiply-add would show in the last bits).
    #[test]
    fn all_code_paths_give_identical_bits() {
        let mut seed = 0x1234_5678_9abc_def0u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let m = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            m * 10f64.powi((seed % 17) as i32 - 8)
        };
        for _ in 0..200 {
            let cols: [[f64; NSTATE]; NAUG] =
                std::array::from_fn(|_| std::array::from_fn(|_| next()));
            let w: [f64; NAUG] = std::array::from_fn(|_| next());
            let want = [reference(&cols, &w, NHOLD), reference(&cols, &w, NAUG)];
            for (name, got) in [
                ("baseline", baseline(&cols, &w)),
                ("avx2", only_avx2(&cols, &w)),
                ("avx512", only_avx512(&cols, &w)),
                ("dispatched", dispatched(&cols, &w)),
            ] {
                for k in 0..2 {
                    assert_eq!(bits(&got[k]), bits(&want[k]), "{name}, case {k}");
                }
            }
        }
    }

    #[test]
    fn a_non_finite_result_leaves_the_state_unchanged() {
        let cols: Cols = [[1.0; NSTATE]; NAUG];
        for (z0, u, du) in [
            ([1e308; NSTATE], [0.0; NINPUT], [0.0; NINPUT]),
            ([1.0; NSTATE], [f64::NAN, 0.0], [0.0; NINPUT]),
            ([1.0; NSTATE], [0.0; NINPUT], [f64::INFINITY, 0.0]),
        ] {
            let mut z = z0;
            let held = advance_hold(&cols, &mut z, &u);
            assert_eq!(held, u.iter().all(|v| v.is_finite()) && z0[0] < 1e300);
            assert_eq!(bits(&z), bits(if held { &z } else { &z0 }));
            let mut z = z0;
            assert!(!advance_ramp(&cols, &mut z, &u, &du));
            assert_eq!(bits(&z), bits(&z0));
        }
    }
}
