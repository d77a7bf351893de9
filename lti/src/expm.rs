//! The matrix exponential by scaling and squaring with Padé approximants of degree 3, 5, 7,
//! 9 or 13: Higham, "The scaling and squaring method for the matrix exponential revisited",
//! SIAM J. Matrix Anal. Appl. 26(4), 2005, with the choice of degree and scaling refined by
//! Al-Mohy & Higham, "A new scaling and squaring algorithm for the matrix exponential",
//! SIAM J. Matrix Anal. Appl. 31(3), 2009.
//!
//! Written here rather than taken from nalgebra so that it returns an error instead of
//! panicking, and so that its cost is bounded: the number of squarings grows with
//! `log₂ ‖A‖₁`, and a matrix that would need more than [`MAX_SQUARINGS`] is refused before
//! any squaring.

use crate::product::mul;
use nalgebra::{Const, DimMin, SMatrix};
use std::fmt;

/// The most squarings accepted: `‖Aᵏ‖₁^(1/k)` up to `θ₁₃·2⁶⁴ ≈ 10²⁰`. Far beyond any matrix whose
/// exponential is computed accurately in `f64`, yet bounded in time (each squaring is one
/// matrix product).
pub const MAX_SQUARINGS: u32 = 64;

/// Why `e^A` could not be computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ExpmError {
    /// `A` has a NaN or infinite entry.
    NonFinite,
    /// `‖A‖₁` needs more than [`MAX_SQUARINGS`] squarings.
    TooLarge { norm: f64 },
    /// The Padé denominator `q(A)` is numerically singular.
    Singular { norm: f64 },
    /// The result overflowed (its entries exceed the range of `f64`).
    Overflow { norm: f64 },
}

impl fmt::Display for ExpmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ExpmError::NonFinite => write!(f, "the matrix has a non-finite entry"),
            ExpmError::TooLarge { norm } => write!(
                f,
                "its 1-norm {norm:e} would need more than {MAX_SQUARINGS} squarings"
            ),
            ExpmError::Singular { norm } => write!(
                f,
                "the Padé denominator is singular (1-norm of the matrix {norm:e})"
            ),
            ExpmError::Overflow { norm } => write!(
                f,
                "the exponential overflows f64 (1-norm of the matrix {norm:e})"
            ),
        }
    }
}

impl std::error::Error for ExpmError {}

/// `‖A‖₁`: the largest column sum of absolute values; NaN if any entry is NaN.
pub fn norm1<const D: usize>(a: &SMatrix<f64, D, D>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, |m, c| if c > m || c.is_nan() { c } else { m })
}

/// Degree 3, 5, 7, 9: the largest `‖A‖₁` for which the Padé approximant of that degree is
/// accurate to unit roundoff in backward error (Higham 2005, Table 2.3); 13: the same for
/// the scaled matrix.
const THETA: [(usize, f64); 4] = [
    (3, 1.495585217958292e-2),
    (5, 2.53939833006323e-1),
    (7, 9.504178996162932e-1),
    (9, 2.097847961257068e0),
];
const THETA_13: f64 = 5.371920351148152e0;

/// Coefficients `b₀..b_m` of the degree-`m` Padé numerator `p(x) = Σ bₖ xᵏ`; the denominator
/// is `p(-x)`.
const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [
    17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
];
const B9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// `1/|c₂ₘ₊₁|` = `(2m)! (2m+1)! / (m!)²` for m = 3, 5, 7, 9, 13: the leading coefficient of
/// the backward error of the degree-`m` approximant (Al-Mohy & Higham 2009, eq. 4.1).
const C_RECIP: [(usize, f64); 5] = [
    (3, 100800.0),
    (5, 10059033600.0),
    (7, 4487938430976000.0),
    (9, 5914384781877411840000.0),
    (13, 113250775606021113483283660800000000.0),
];

/// Unit roundoff of `f64`.
const U: f64 = 1.0 / 9007199254740992.0;

/// `‖M^k‖₁^(1/k)`, with overflow or NaN read as infinity (so it can only make the choice
/// more cautious).
fn root_norm<const D: usize>(m: &SMatrix<f64, D, D>, k: i32) -> f64 {
    let n = norm1(m);
    if n.is_finite() {
        n.powf(1.0 / k as f64)
    } else {
        f64::INFINITY
    }
}

/// Extra squarings needed so that the degree-`m` approximant is accurate for `A` whose
/// powers' norms underestimate the truncation error (Al-Mohy & Higham 2009, eq. 5.1):
/// `max(⌈log₂(α/u) / 2m⌉, 0)` with `α = |c₂ₘ₊₁| ‖|A|^(2m+1)‖₁ / ‖A‖₁`. The norm of the
/// non-negative power is exact: its column sums are `1ᵀ|A|^(2m+1)`, one row vector times
/// `|A|` 2m+1 times.
#[inline(always)]
fn ell<const D: usize>(a: &SMatrix<f64, D, D>, m: usize) -> f64 {
    // Row `k` of `|A|` is column `k` of `|A|ᵀ`: each product `sᵀ |A|` is then `Σₖ sₖ rowₖ`
    // over whole vectors, in nalgebra's order (`k` in turn, from the first product).
    let rows = a.abs().transpose();
    let mut sums = [1.0; D];
    for _ in 0..2 * m + 1 {
        let mut next = rows.data.0[0].map(|r| sums[0] * r);
        for (k, row) in rows.data.0.iter().enumerate().skip(1) {
            for (x, &r) in next.iter_mut().zip(row) {
                *x += sums[k] * r;
            }
        }
        sums = next;
    }
    let power_norm = sums.iter().copied().fold(0.0, f64::max);
    let c_recip = C_RECIP
        .iter()
        .find(|&&(k, _)| k == m)
        .map_or(f64::INFINITY, |&(_, c)| c);
    if power_norm == 0.0 {
        return 0.0;
    }
    if !power_norm.is_finite() {
        return f64::INFINITY;
    }
    let alpha = power_norm / (norm1(a) * c_recip);
    ((alpha / U).log2() / (2 * m) as f64).ceil().max(0.0)
}

/// `e^A`: Padé degree and scaling as Al-Mohy & Higham 2009 (Algorithm 3.1) choose them, by
/// 1-norm thresholds on `dₖ = ‖Aᵏ‖₁^(1/k)` rather than on `‖A‖₁`. For badly scaled
/// matrices such as this model's (`‖A h‖₁ ≈ 47` at 1 ms, `dₖ` far smaller), `‖A‖₁` would
/// over-scale and lose digits in the squarings. The powers' norms are computed exactly
/// (the matrices are small), not estimated.
///
/// Compiled for AVX2 and AVX-512 as well as baseline x86-64, chosen once at run time: the
/// same operations in the same order on every target (Rust fuses no multiply–add and
/// reorders no sum), so the same bits.
#[multiversion::multiversion(targets("x86_64+avx512f", "x86_64+avx2"))]
pub fn expm<const D: usize>(a: &SMatrix<f64, D, D>) -> Result<SMatrix<f64, D, D>, ExpmError>
where
    Const<D>: DimMin<Const<D>, Output = Const<D>>,
{
    expm_body(a)
}

/// [`expm`] for whichever target it is inlined into.
#[inline(always)]
fn expm_body<const D: usize>(a: &SMatrix<f64, D, D>) -> Result<SMatrix<f64, D, D>, ExpmError>
where
    Const<D>: DimMin<Const<D>, Output = Const<D>>,
{
    if !a.iter().all(|x| x.is_finite()) {
        return Err(ExpmError::NonFinite);
    }
    let norm = norm1(a);
    let id = SMatrix::<f64, D, D>::identity();
    // Every product of two matrices by `mul`: nalgebra's bits, on the CPU's vector units.
    let a2 = mul(a, a);
    let a4 = mul(&a2, &a2);
    let a6 = mul(&a4, &a2);
    let (d4, d6) = (root_norm(&a4, 4), root_norm(&a6, 6));
    let eta1 = d4.max(d6);
    if eta1 <= THETA[0].1 && ell(a, 3) == 0.0 {
        let b = &B3;
        return pade_solve(
            mul(a, &(a2 * b[3] + id * b[1])),
            a2 * b[2] + id * b[0],
            norm,
        );
    }
    if eta1 <= THETA[1].1 && ell(a, 5) == 0.0 {
        let b = &B5;
        return pade_solve(
            mul(a, &(a4 * b[5] + a2 * b[3] + id * b[1])),
            a4 * b[4] + a2 * b[2] + id * b[0],
            norm,
        );
    }
    let a8 = mul(&a4, &a4);
    let d8 = root_norm(&a8, 8);
    let eta3 = d6.max(d8);
    if eta3 <= THETA[2].1 && ell(a, 7) == 0.0 {
        let b = &B7;
        return pade_solve(
            mul(a, &(a6 * b[7] + a4 * b[5] + a2 * b[3] + id * b[1])),
            a6 * b[6] + a4 * b[4] + a2 * b[2] + id * b[0],
            norm,
        );
    }
    if eta3 <= THETA[3].1 && ell(a, 9) == 0.0 {
        let b = &B9;
        return pade_solve(
            mul(
                a,
                &(a8 * b[9] + a6 * b[7] + a4 * b[5] + a2 * b[3] + id * b[1]),
            ),
            a8 * b[8] + a6 * b[6] + a4 * b[4] + a2 * b[2] + id * b[0],
            norm,
        );
    }
    // Degree 13 on A/2ˢ, then s squarings. Scaling by a power of two is exact.
    let d10 = root_norm(&mul(&a4, &a6), 10);
    let eta5 = eta3.min(d8.max(d10));
    let mut s = (eta5 / THETA_13).log2().ceil().max(0.0);
    if s <= MAX_SQUARINGS as f64 {
        s += ell(&(a * 2f64.powi(-(s as i32))), 13);
    }
    if s.is_nan() || s > MAX_SQUARINGS as f64 {
        return Err(ExpmError::TooLarge { norm });
    }
    let s = s as i32;
    let scale = 2f64.powi(-s);
    let a1 = a * scale;
    let a2 = a2 * scale.powi(2);
    let a4 = a4 * scale.powi(4);
    let a6 = a6 * scale.powi(6);
    let b = &B13;
    let u = mul(
        &a1,
        &(mul(&a6, &(a6 * b[13] + a4 * b[11] + a2 * b[9]))
            + a6 * b[7]
            + a4 * b[5]
            + a2 * b[3]
            + id * b[1]),
    );
    let v = mul(&a6, &(a6 * b[12] + a4 * b[10] + a2 * b[8]))
        + a6 * b[6]
        + a4 * b[4]
        + a2 * b[2]
        + id * b[0];
    let mut r = pade_solve(u, v, norm)?;
    for _ in 0..s {
        r = mul(&r, &r);
    }
    if r.iter().all(|x| x.is_finite()) {
        Ok(r)
    } else {
        Err(ExpmError::Overflow { norm })
    }
}

/// `r = q⁻¹ p` with `p = V + U`, `q = V − U` (the Padé approximant `r_m(A)`).
#[inline(always)]
fn pade_solve<const D: usize>(
    u: SMatrix<f64, D, D>,
    v: SMatrix<f64, D, D>,
    norm: f64,
) -> Result<SMatrix<f64, D, D>, ExpmError>
where
    Const<D>: DimMin<Const<D>, Output = Const<D>>,
{
    let p = v + u;
    let q = v - u;
    match q.lu().solve(&p) {
        Some(r) if r.iter().all(|x| x.is_finite()) => Ok(r),
        Some(_) => Err(ExpmError::Overflow { norm }),
        None => Err(ExpmError::Singular { norm }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use nalgebra::Matrix2;

    fn rel<const D: usize>(x: &SMatrix<f64, D, D>, y: &SMatrix<f64, D, D>) -> f64 {
        (x - y).norm() / y.norm()
    }

    /// `exp([[0, ω], [-ω, 0]]) = [[cos ω, sin ω], [-sin ω, cos ω]]`, for ω reaching every
    /// Padé degree and the scaled degree 13 with many squarings.
    #[test]
    fn rotation_matches_closed_form() {
        for w in [1e-3, 0.01, 0.2, 0.9, 2.0, 5.0, 7.0, 50.0, 1e3] {
            let a = Matrix2::new(0.0, w, -w, 0.0);
            let (s, c) = f64::sin_cos(w);
            let exact = Matrix2::new(c, s, -s, c);
            let e = expm(&a).unwrap();
            // Rotation is norm-preserving, so errors grow only linearly with ω.
            let tol = 1e-15 * (1.0 + w) * 4.0;
            assert!(rel(&e, &exact) < tol, "ω = {w}: {}", rel(&e, &exact));
        }
    }

    /// Damped harmonic oscillator `ẍ + 2ζω ẋ + ω² x = 0`: `exp(A t)` in closed form.
    #[test]
    fn damped_oscillator_matches_closed_form() {
        let (w, zeta): (f64, f64) = (37.0, 0.13);
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let sigma = zeta * w;
        for t in [1e-4f64, 1e-3, 0.01, 0.05, 0.3] {
            let a = Matrix2::new(0.0, 1.0, -w * w, -2.0 * sigma) * t;
            let e = (-sigma * t).exp();
            let (s, c) = f64::sin_cos(wd * t);
            let exact = Matrix2::new(
                e * (c + sigma / wd * s),
                e * s / wd,
                -e * w * w / wd * s,
                e * (c - sigma / wd * s),
            );
            let got = expm(&a).unwrap();
            assert!(rel(&got, &exact) < 1e-13, "t = {t}: {}", rel(&got, &exact));
        }
    }

    /// A stiff undamped oscillator `[[0, t], [-ω²t, 0]]`: `‖·‖₁ = ω²t` is large but the
    /// powers grow like `(ωt)ᵏ`; the closed form is `[[cos ωt, sin ωt / ω], [-ω sin ωt,
    /// cos ωt]]`. Choosing the scaling by `‖A‖₁` alone would square needlessly and lose
    /// accuracy entrywise.
    #[test]
    fn badly_scaled_oscillator_is_accurate_entrywise() {
        for (w, t) in [(300.0f64, 1e-3), (3e3, 1e-4), (50.0, 0.02), (1e4, 1e-3)] {
            let a = Matrix2::new(0.0, t, -w * w * t, 0.0);
            let (s, c) = f64::sin_cos(w * t);
            let exact = Matrix2::new(c, s / w, -w * s, c);
            let e = expm(&a).unwrap();
            for k in 0..4 {
                let err = (e[k] - exact[k]).abs() / exact[k].abs();
                assert!(
                    err < 5e-15 * (1.0 + w * t),
                    "ω = {w}, t = {t}, entry {k}: {err}"
                );
            }
        }
    }

    #[test]
    fn diagonal_matches_closed_form() {
        let mut rng = Rng(7);
        for scale in [1e-3, 0.1, 1.0, 10.0, 30.0] {
            let d: [f64; 6] = std::array::from_fn(|_| rng.next() * scale);
            let a = SMatrix::<f64, 6, 6>::from_diagonal(&d.into());
            let e = expm(&a).unwrap();
            for i in 0..6 {
                for j in 0..6 {
                    let exact = if i == j { d[i].exp() } else { 0.0 };
                    let err = (e[(i, j)] - exact).abs();
                    assert!(
                        err <= 4e-15 * exact.abs() * (1.0 + d[i].abs()),
                        "{i},{j}: {err}"
                    );
                }
            }
        }
    }

    /// `exp(λI + N)` for the nilpotent shift `N`: `e^λ tᵏ/k!` on the k-th superdiagonal.
    #[test]
    fn jordan_block_matches_closed_form() {
        for (lambda, t) in [(0.0, 0.1), (-0.7, 1.0), (0.3, 3.0), (-2.0, 8.0)] {
            let mut a = SMatrix::<f64, 5, 5>::identity() * (lambda * t);
            for i in 0..4 {
                a[(i, i + 1)] = t;
            }
            let e = expm(&a).unwrap();
            let mut fact = 1.0;
            for k in 0..5 {
                if k > 0 {
                    fact *= k as f64;
                }
                let exact = (lambda * t).exp() * t.powi(k as i32) / fact;
                for i in 0..5 - k {
                    let err = (e[(i, i + k)] - exact).abs() / exact.abs();
                    assert!(err < 1e-13, "λ = {lambda}, t = {t}, k = {k}: {err}");
                }
                for i in k + 1..5 {
                    assert_eq!(e[(i, i - k - 1)], 0.0);
                }
            }
        }
    }

    /// `ell` is Al-Mohy & Higham's count of extra squarings written out again: `|c₂ₘ₊₁|`
    /// from its factorials, `|A|^(2m+1)` as a matrix power and its 1-norm (not the row of
    /// column sums the code carries), then `max(⌈log₂(α/u) / 2m⌉, 0)`; for every degree, on
    /// random matrices far from normal, at norms where the count runs from none to many.
    #[test]
    fn extra_squarings_follow_their_definition() {
        fn factorial(n: usize) -> f64 {
            (1..=n).map(|k| k as f64).product()
        }
        let mut rng = Rng(7321);
        let (mut checked, mut counts) = (0, std::collections::BTreeSet::new());
        for target in [0.3, 2.0, 17.0, 150.0, 1.3e3, 2.2e4] {
            for _ in 0..4 {
                // Upper triangular, its off-diagonal part 30 times its diagonal.
                let mut a = SMatrix::<f64, 6, 6>::from_fn(|r, c| match c.cmp(&r) {
                    std::cmp::Ordering::Less => 0.0,
                    std::cmp::Ordering::Equal => rng.next(),
                    std::cmp::Ordering::Greater => 30.0 * rng.next(),
                });
                a *= target / norm1(&a);
                for m in [3usize, 5, 7, 9, 13] {
                    let c = factorial(m).powi(2) / (factorial(2 * m) * factorial(2 * m + 1));
                    let abs = a.abs();
                    let mut power = abs;
                    for _ in 0..2 * m {
                        power *= abs;
                    }
                    let x = (c * norm1(&power) / norm1(&a) / U).log2() / (2 * m) as f64;
                    if (x - x.round()).abs() < 1e-6 {
                        continue; // on a boundary, where rounding decides
                    }
                    let want = x.ceil().max(0.0);
                    assert_eq!(ell(&a, m), want, "‖A‖₁ = {target}, m = {m}");
                    counts.insert(want as i64);
                    checked += 1;
                }
            }
        }
        assert!(
            checked > 100 && counts.len() > 5,
            "{checked} cases, counts {counts:?}"
        );
    }

    /// `ell`'s powers of `|A|` (one row vector times `|A|` in turn) against nalgebra's
    /// products, bit for bit: their norms are what choose the squarings.
    #[test]
    fn ells_row_products_have_nalgebras_bits() {
        let mut rng = Rng(77);
        for target in [0.3, 4.0, 60.0] {
            let mut a = SMatrix::<f64, 20, 20>::from_fn(|_, _| rng.next());
            a *= target / norm1(&a);
            for m in [3usize, 13] {
                let abs = a.abs();
                let mut sums = SMatrix::<f64, 1, 20>::repeat(1.0);
                for _ in 0..2 * m + 1 {
                    sums *= abs;
                }
                let norm = sums.iter().copied().fold(0.0, f64::max);
                let c = C_RECIP.iter().find(|&&(k, _)| k == m).unwrap().1;
                let want = ((norm / (norm1(&a) * c) / U).log2() / (2 * m) as f64)
                    .ceil()
                    .max(0.0);
                assert_eq!(
                    ell(&a, m).to_bits(),
                    want.to_bits(),
                    "‖A‖₁ = {target}, m = {m}"
                );
            }
        }
    }

    /// The body for one target only (`multiversion` falls back to baseline where the CPU
    /// lacks it, so each is at least a valid path on this machine), and the baseline.
    #[multiversion::multiversion(targets("x86_64+avx512f"))]
    fn only_avx512(a: &SMatrix<f64, 20, 20>) -> Result<SMatrix<f64, 20, 20>, ExpmError> {
        expm_body(a)
    }

    #[multiversion::multiversion(targets("x86_64+avx2"))]
    fn only_avx2(a: &SMatrix<f64, 20, 20>) -> Result<SMatrix<f64, 20, 20>, ExpmError> {
        expm_body(a)
    }

    #[inline(never)]
    fn baseline(a: &SMatrix<f64, 20, 20>) -> Result<SMatrix<f64, 20, 20>, ExpmError> {
        expm_body(a)
    }

    /// The exponential has the same bits on every target, at norms across every branch
    /// (and with squarings), for a block matrix shaped as the first-order hold's.
    #[test]
    fn every_target_gives_the_same_bits() {
        let mut rng = Rng(4242);
        for target in [1e-3, 0.1, 0.9, 2.0, 5.0, 40.0, 300.0] {
            let mut a = SMatrix::<f64, 20, 20>::zeros();
            for r in 0..16 {
                for c in 0..18 {
                    a[(r, c)] = rng.next() * 10f64.powi((3.0 * rng.next()).round() as i32);
                }
            }
            a *= target / norm1(&a);
            for k in 0..2 {
                a[(16 + k, 18 + k)] = 1e-3;
            }
            let want = baseline(&a).unwrap();
            for (name, got) in [
                ("dispatched", expm(&a)),
                ("avx512", only_avx512(&a)),
                ("avx2", only_avx2(&a)),
            ] {
                let got = got.unwrap();
                for (g, w) in got.iter().zip(want.iter()) {
                    assert_eq!(g.to_bits(), w.to_bits(), "{name}, ‖A‖₁ = {target}");
                }
            }
        }
    }

    /// Random dense matrices at 1-norms across every branch, against nalgebra's own
    /// exponential (a different algorithm: Al-Mohy & Higham 2009).
    #[test]
    fn random_matrices_match_nalgebra() {
        let mut rng = Rng(2024);
        for target in [1e-3, 0.01, 0.1, 0.5, 1.5, 4.0, 10.0, 40.0] {
            for _ in 0..5 {
                let mut a = SMatrix::<f64, 12, 12>::from_fn(|_, _| rng.next());
                a *= target / norm1(&a);
                let ours = expm(&a).unwrap();
                let theirs = a.exp();
                let err = rel(&ours, &theirs);
                assert!(err < 1e-13, "‖A‖₁ = {target}: {err}");
            }
        }
    }

    #[test]
    fn non_finite_and_huge_inputs_are_errors() {
        let mut a = SMatrix::<f64, 4, 4>::identity();
        a[(1, 2)] = f64::NAN;
        assert_eq!(expm(&a), Err(ExpmError::NonFinite));
        a[(1, 2)] = f64::NEG_INFINITY;
        assert_eq!(expm(&a), Err(ExpmError::NonFinite));
        for big in [1e25, 1e100, 1e300, f64::MAX] {
            let a = SMatrix::<f64, 4, 4>::identity() * -big;
            assert!(matches!(expm(&a), Err(ExpmError::TooLarge { .. })), "{big}");
        }
        // Within the squaring bound but overflowing: e^1000.
        let a = SMatrix::<f64, 3, 3>::identity() * 1000.0;
        assert!(matches!(expm(&a), Err(ExpmError::Overflow { .. })));
        // Decaying fast is fine: e^-1000 underflows to 0, finite.
        let a = SMatrix::<f64, 3, 3>::identity() * -1000.0;
        assert_eq!(expm(&a).unwrap(), SMatrix::<f64, 3, 3>::zeros());
    }

    /// A nilpotent matrix has every `dₖ = 0`, so the lowest Padé degree takes it unscaled;
    /// with an entry near `f64::MAX` its Padé numerator overflows although `e^A = I + A` is
    /// finite. That is an error, never an `Ok` holding infinities or NaN.
    #[test]
    fn an_overflow_inside_the_pade_solve_is_an_error() {
        for big in [1e300, 1e306, 1e307, f64::MAX] {
            let a = Matrix2::new(0.0, big, 0.0, 0.0);
            match expm(&a) {
                Ok(e) => assert!(e.iter().all(|x| x.is_finite()), "{big}: {e}"),
                Err(err) => assert!(matches!(err, ExpmError::Overflow { .. }), "{big}: {err:?}"),
            }
        }
        // Below the overflow, the result is exact: I + A.
        let a = Matrix2::new(0.0, 1e300, 0.0, 0.0);
        assert_eq!(expm(&a).unwrap(), Matrix2::new(1.0, 1e300, 0.0, 1.0));
        let a = Matrix2::new(0.0, f64::MAX, 0.0, 0.0);
        assert!(matches!(expm(&a), Err(ExpmError::Overflow { .. })));
    }
}
