//! Random road profiles after ISO 8608, as sums of harmonics with random phases: the spectrum,
//! the classes and the seeded harmonics, shared by the optimiser's `road:` floor and the
//! vehicle FMU's own road (each evaluates them in its own way). Pure: no FMI, no I/O.
//!
//! **The spectrum.** The displacement PSD is one-sided, in spatial frequency `n` (cycles/m):
//! `Gd(n) = Gd(n0)·(n/n0)^-w`, `n0 = 0.1` cycles/m, waviness `w = 2`, over the band
//! [`N_LO`]..[`N_HI`] = 0.011..2.83 cycles/m and zero outside it. One-sided means the profile's
//! variance is `∫ Gd(n) dn` over positive `n` only (a two-sided PSD would be half as large and
//! spread over ±n). ISO 8608's classes A–H have the geometric means of [`CLASSES`] as `Gd(n0)`,
//! in m³ (m² per cycle/m).
//!
//! **The method.** The band is cut into bins ([`linear_bins`] of equal width, or [`log_bins`]
//! of equal width in `log n`). Bin `[b_i, b_i+1]` gets one cosine `A_i cos(2π n_i s + φ_i)`,
//! `s` the distance (m), with
//! - the frequency `n_i` drawn uniformly inside the bin (so the profile does not repeat, as it
//!   would on a fixed grid),
//! - the phase `φ_i` drawn uniformly in `[0, 2π)`,
//! - the amplitude `A_i = sqrt(2 ∫ Gd dn over the bin) = sqrt(2 Gd(n0) n0² (1/b_i − 1/b_i+1))`,
//!   so that its mean power `A_i²/2` is exactly the bin's share of the variance.
//!
//! The constant [`offset`] `z(0)` is subtracted so the road starts at height 0 (a constant
//! leaves the PSD at `n > 0` unchanged). Driven at speed `V` (m/s), `s = V t` and the temporal
//! frequency is `f = V n`. The random numbers are ChaCha8 from the seed, each uniform draw made
//! here from 53 raw bits, in bin order (frequency, then phase), so a seed gives the same road
//! on any machine and for any window or step.

#[cfg(feature = "testing")]
pub mod testing;

use rand::{Rng as _, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Reference spatial frequency (cycles/m).
pub const N0: f64 = 0.1;
/// The band of the profile (cycles/m).
pub const N_LO: f64 = 0.011;
pub const N_HI: f64 = 2.83;
/// Waviness: the PSD falls as `n^-W`.
pub const W: f64 = 2.0;

/// ISO 8608 road classes and the geometric mean of their `Gd(n0)` (m³).
pub const CLASSES: [(char, f64); 8] = [
    ('A', 16e-6),
    ('B', 64e-6),
    ('C', 256e-6),
    ('D', 1024e-6),
    ('E', 4096e-6),
    ('F', 16384e-6),
    ('G', 65536e-6),
    ('H', 262144e-6),
];

/// `Gd(n0)` (m³) of an ISO 8608 class, `A`..`H` (either case).
pub fn class_gd(class: char) -> Option<f64> {
    let c = class.to_ascii_uppercase();
    CLASSES.iter().find(|(k, _)| *k == c).map(|(_, g)| *g)
}

/// `∫ Gd dn` from `a` to `b` (cycles/m, `0 < a ≤ b`), m², for `w = 2`.
pub fn band_power(gd0: f64, a: f64, b: f64) -> f64 {
    gd0 * N0 * N0 * (1.0 / a - 1.0 / b)
}

/// The target one-sided PSD `Gd(n)` (m³) at `n` cycles/m: zero outside the band.
pub fn psd(gd0: f64, n: f64) -> f64 {
    if (N_LO..=N_HI).contains(&n) {
        gd0 * (n / N0).powf(-W)
    } else {
        0.0
    }
}

/// One harmonic of a profile.
#[derive(Clone, Debug, PartialEq)]
pub struct Harmonic {
    /// Spatial frequency (cycles/m).
    pub n: f64,
    /// Amplitude (m).
    pub amp: f64,
    /// Phase (rad).
    pub phase: f64,
}

/// Bins of width `dn` (cycles/m) from [`N_LO`], the last cut at [`N_HI`].
pub fn linear_bins(dn: f64) -> impl Iterator<Item = (f64, f64)> {
    let bins = ((N_HI - N_LO) / dn).ceil() as usize;
    (0..bins).map(move |i| {
        let lo = N_LO + i as f64 * dn;
        (lo, (lo + dn).min(N_HI))
    })
}

/// `count` bins of equal width in `log n` over the band, the last ending at [`N_HI`] exactly.
pub fn log_bins(count: usize) -> impl Iterator<Item = (f64, f64)> {
    let ratio = (N_HI / N_LO).powf(1.0 / count as f64);
    (0..count).map(move |i| {
        let lo = N_LO * ratio.powi(i as i32);
        let hi = if i + 1 == count {
            N_HI
        } else {
            N_LO * ratio.powi(i as i32 + 1)
        };
        (lo, hi)
    })
}

/// Uniform in `[0, 1)` from 53 raw bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// One harmonic per bin, for `Gd(n0) = gd0` (m³), drawn from `seed` in bin order.
pub fn harmonics(gd0: f64, seed: u64, bins: impl IntoIterator<Item = (f64, f64)>) -> Vec<Harmonic> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    bins.into_iter()
        .map(|(lo, hi)| {
            let n = lo + (hi - lo) * unit(&mut rng);
            let phase = 2.0 * PI * unit(&mut rng);
            Harmonic {
                n,
                amp: (2.0 * band_power(gd0, lo, hi)).sqrt(),
                phase,
            }
        })
        .collect()
}

/// `Σ A_i cos φ_i`: the height at `s = 0` before the offset (m).
pub fn offset(harmonics: &[Harmonic]) -> f64 {
    harmonics.iter().map(|h| h.amp * h.phase.cos()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXACT_C: f64 = 256e-6 * 0.01 * (1.0 / 0.011 - 1.0 / 2.83);

    #[test]
    fn linear_bins_carry_the_band_power_exactly_and_hold_their_harmonics() {
        let h = harmonics(256e-6, 3, linear_bins(0.001));
        let power: f64 = h.iter().map(|h| h.amp * h.amp / 2.0).sum();
        // ∫ Gd dn in closed form, for w = 2: Gd(n0) n0² (1/n_lo − 1/n_hi).
        assert!(
            (power - EXACT_C).abs() < 1e-12 * EXACT_C,
            "{power} {EXACT_C}"
        );
        assert!((band_power(256e-6, N_LO, N_HI) - EXACT_C).abs() < 1e-15);
        for (i, h) in h.iter().enumerate() {
            let lo = N_LO + i as f64 * 0.001;
            assert!(
                h.n >= lo && h.n <= (lo + 0.001).min(N_HI),
                "bin {i}: {}",
                h.n
            );
            assert!((0.0..2.0 * PI).contains(&h.phase));
        }
        assert_eq!(h.len(), 2819);
    }

    #[test]
    fn log_bins_carry_the_band_power_exactly_and_hold_their_harmonics() {
        let h = harmonics(256e-6, 3, log_bins(512));
        let power: f64 = h.iter().map(|h| h.amp * h.amp / 2.0).sum();
        assert!(
            (power - EXACT_C).abs() < 1e-12 * EXACT_C,
            "{power} {EXACT_C}"
        );
        let ratio = (N_HI / N_LO).powf(1.0 / 512.0);
        for (i, h) in h.iter().enumerate() {
            let lo = N_LO * ratio.powi(i as i32);
            assert!(
                h.n >= lo * (1.0 - 1e-12) && h.n <= lo * ratio * (1.0 + 1e-12),
                "bin {i}: {}",
                h.n
            );
            assert!((0.0..2.0 * PI).contains(&h.phase));
        }
        assert_eq!(h.len(), 512);
        assert_eq!(log_bins(512).last(), Some((N_LO * ratio.powi(511), N_HI)));
    }

    #[test]
    fn the_seed_decides_the_harmonics_and_gd_scales_them() {
        let a = harmonics(256e-6, 7, log_bins(64));
        let b = harmonics(1024e-6, 7, log_bins(64));
        assert_eq!(a, harmonics(256e-6, 7, log_bins(64)));
        assert_ne!(a, harmonics(256e-6, 8, log_bins(64)));
        for (a, b) in a.iter().zip(&b) {
            assert_eq!((a.n, a.phase), (b.n, b.phase));
            assert!((b.amp - 2.0 * a.amp).abs() < 1e-15 * b.amp);
        }
        assert!((offset(&b) - 2.0 * offset(&a)).abs() < 1e-14);
    }

    #[test]
    fn classes_and_the_psd() {
        assert_eq!(class_gd('c'), Some(256e-6));
        assert_eq!(class_gd('H'), Some(262144e-6));
        assert_eq!(class_gd('I'), None);
        assert_eq!(psd(256e-6, N0), 256e-6);
        assert!((psd(256e-6, 2.0 * N0) - 64e-6).abs() < 1e-18);
        assert_eq!(psd(256e-6, 0.01), 0.0);
        assert_eq!(psd(256e-6, 3.0), 0.0);
    }
}
