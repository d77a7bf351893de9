//! The product of two square matrices, the exponential's inner work: bit for bit
//! nalgebra's `a * b` (each entry's products `a_ik b_kj` summed in the order of `k`, from
//! the first, with no fused multiply–add) on every target. nalgebra's product is compiled
//! for baseline x86-64 (it is not inlined into a multiversioned caller) and goes one column
//! at a time: this one is inlined into [`crate::expm`], compiled for AVX2 and AVX-512 too,
//! and holds two columns of the result in registers over `k`, so each column of `a` is
//! read once for both.

use nalgebra::SMatrix;

/// `a b`, the same bits as nalgebra's `a * b`, compiled for the target of the function it is
/// inlined into ([`crate::expm`] is multiversioned).
#[inline(always)]
pub(crate) fn mul<const D: usize>(
    a: &SMatrix<f64, D, D>,
    b: &SMatrix<f64, D, D>,
) -> SMatrix<f64, D, D> {
    let mut c = SMatrix::<f64, D, D>::zeros();
    body(&a.data.0, &b.data.0, &mut c.data.0);
    c
}

/// `c = a b` over column-major arrays (`a[k]` is column `k`).
#[inline(always)]
fn body<const D: usize>(a: &[[f64; D]; D], b: &[[f64; D]; D], c: &mut [[f64; D]; D]) {
    let mut pairs = c.chunks_exact_mut(2);
    for (cc, bb) in (&mut pairs).zip(b.chunks_exact(2)) {
        let (mut s, mut t) = (first(&a[0], bb[0][0]), first(&a[0], bb[1][0]));
        for (k, ak) in a.iter().enumerate().skip(1) {
            add(&mut s, ak, bb[0][k]);
            add(&mut t, ak, bb[1][k]);
        }
        (cc[0], cc[1]) = (s, t);
    }
    // An odd last column alone.
    if let ([cj], Some(bj)) = (
        pairs.into_remainder(),
        b.chunks_exact(2).remainder().first(),
    ) {
        let mut s = first(&a[0], bj[0]);
        for (k, ak) in a.iter().enumerate().skip(1) {
            add(&mut s, ak, bj[k]);
        }
        *cj = s;
    }
}

#[inline(always)]
fn first<const D: usize>(a0: &[f64; D], b0: f64) -> [f64; D] {
    std::array::from_fn(|i| a0[i] * b0)
}

#[inline(always)]
fn add<const D: usize>(s: &mut [f64; D], ak: &[f64; D], bk: f64) {
    for (x, &y) in s.iter_mut().zip(ak) {
        *x += y * bk;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    type Kernel<const D: usize> = fn(&[[f64; D]; D], &[[f64; D]; D], &mut [[f64; D]; D]);

    /// The body for one target only: `multiversion` falls back to baseline where the CPU
    /// lacks it, so each is at least a valid path on this machine.
    #[multiversion::multiversion(targets("x86_64+avx512f"))]
    fn only_avx512<const D: usize>(a: &[[f64; D]; D], b: &[[f64; D]; D], c: &mut [[f64; D]; D]) {
        body(a, b, c)
    }

    #[multiversion::multiversion(targets("x86_64+avx2"))]
    fn only_avx2<const D: usize>(a: &[[f64; D]; D], b: &[[f64; D]; D], c: &mut [[f64; D]; D]) {
        body(a, b, c)
    }

    #[inline(never)]
    fn baseline<const D: usize>(a: &[[f64; D]; D], b: &[[f64; D]; D], c: &mut [[f64; D]; D]) {
        body(a, b, c)
    }

    /// Entries over eight decades, both signs, a tenth exact zeros.
    fn random<const D: usize>(rng: &mut Rng) -> SMatrix<f64, D, D> {
        SMatrix::from_fn(|_, _| {
            let x = rng.next() * 10f64.powi((4.0 * rng.next()).round() as i32);
            if rng.next() < -0.8 {
                0.0
            } else {
                x
            }
        })
    }

    fn same_bits<const D: usize>(seed: u64) {
        let mut rng = Rng(seed);
        let kernels: [(&str, Kernel<D>); 3] = [
            ("avx512", only_avx512::<D>),
            ("avx2", only_avx2::<D>),
            ("baseline", baseline::<D>),
        ];
        for _ in 0..20 {
            let (a, b) = (random::<D>(&mut rng), random::<D>(&mut rng));
            let want = a * b;
            for (name, kernel) in kernels {
                let mut got = SMatrix::<f64, D, D>::repeat(f64::NAN);
                kernel(&a.data.0, &b.data.0, &mut got.data.0);
                for (g, w) in got.iter().zip(want.iter()) {
                    assert_eq!(
                        g.to_bits(),
                        w.to_bits(),
                        "{name}: {g} against nalgebra's {w}"
                    );
                }
            }
            assert_eq!(mul(&a, &b), want);
        }
    }

    #[test]
    fn products_have_nalgebras_bits_for_even_and_odd_sizes_on_every_target() {
        same_bits::<20>(7);
        same_bits::<1>(11);
        same_bits::<2>(13);
        same_bits::<5>(17);
        same_bits::<16>(19);
    }
}
