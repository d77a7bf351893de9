//! The spectral check of a random road, for tests (feature `testing`): a road generator's
//! profiles, measured by Welch's method, against ISO 8608's one-sided `Gd(n)` in octave
//! bands, with the checks that tell the usual mistakes apart. Used by every crate that makes
//! roads from these harmonics (the vehicle FMU's road, the optimiser's `road:` floor).

use crate::{N0, N_HI, N_LO};
use rustfft::{num_complex::Complex, FftPlanner};

/// One-sided PSD (m³) at `k / (m·ds)` cycles/m, `k = 0..=m/2`, of a profile sampled every
/// `ds` metres, averaged over Hann-windowed segments of `m` samples overlapping by half, each
/// with its mean removed: `G = 2·ds·|X|² / Σw²` (the factor 2 folds the negative
/// frequencies in, so `∫ G dn` is the variance). Welch, IEEE Trans. Audio Electroacoust.
/// 15(2), 1967.
pub fn welch(z: &[f64], ds: f64, m: usize) -> Vec<f64> {
    let fft = FftPlanner::new().plan_fft_forward(m);
    let w: Vec<f64> = (0..m)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / m as f64).cos())
        .collect();
    let u: f64 = w.iter().map(|w| w * w).sum();
    let mut g = vec![0.0; m / 2 + 1];
    let (mut segments, mut start) = (0, 0);
    while start + m <= z.len() {
        let seg = &z[start..start + m];
        let mean = seg.iter().sum::<f64>() / m as f64;
        let mut buf: Vec<Complex<f64>> = seg
            .iter()
            .zip(&w)
            .map(|(z, w)| Complex::new((z - mean) * w, 0.0))
            .collect();
        fft.process(&mut buf);
        for (k, g) in g.iter_mut().enumerate() {
            *g += 2.0 * ds * buf[k].norm_sqr() / u;
        }
        segments += 1;
        start += m / 2;
    }
    assert!(
        segments > 0,
        "a profile of {} samples has no segment of {m}",
        z.len()
    );
    g.iter().map(|g| g / segments as f64).collect()
}

/// For each octave band from [`N_LO`] up to [`N_HI`], `(lower edge, 10·log10(measured band
/// mean / target band mean))`, both means over the PSD's bins `k·dn` in the band.
pub fn band_errors_db(g: &[f64], dn: f64, target: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    let mut out = vec![];
    let mut lo = N_LO;
    while lo * 2.0 <= N_HI {
        let hi = lo * 2.0;
        let bins: Vec<usize> = (0..g.len())
            .filter(|&k| (lo..hi).contains(&(k as f64 * dn)))
            .collect();
        let measured: f64 = bins.iter().map(|&k| g[k]).sum::<f64>() / bins.len() as f64;
        let expected: f64 =
            bins.iter().map(|&k| target(k as f64 * dn)).sum::<f64>() / bins.len() as f64;
        out.push((lo, 10.0 * (measured / expected).log10()));
        lo = hi;
    }
    out
}

/// What [`check_spectrum`] measured.
#[derive(Clone, Debug)]
pub struct Spectrum {
    /// The profiles' variance (m²), averaged over them.
    pub variance: f64,
    /// `∫ Gd dn` over the band (m²): what the variance should be.
    pub band_power: f64,
    /// Octave bands: lower edge (cycles/m) and the measured PSD's error (dB).
    pub bands_db: Vec<(f64, f64)>,
}

/// Asserts that `profiles` (each sampled every `ds` m, from different seeds) have ISO 8608's
/// spectrum of `Gd(n0) = gd0` (m³): the mean variance within `variance_tol` (relative) of
/// `∫ Gd dn`, and the Welch PSD (segments of `m` samples, averaged over the profiles) within
/// 1 dB of `Gd(n)` in each of the 8 octave bands. The measurement must also be sharp enough
/// to reject the usual mistakes: a two-sided PSD (half as large, more than 2 dB off in every
/// band) and a waviness of 1.5 or 2.5 (more than 1 dB off in some band). Prints the bands.
pub fn check_spectrum(
    profiles: &[Vec<f64>],
    ds: f64,
    m: usize,
    gd0: f64,
    variance_tol: f64,
) -> Spectrum {
    assert!(!profiles.is_empty(), "no profile to check");
    let count = profiles.len() as f64;
    let mut mean = vec![0.0; m / 2 + 1];
    let mut variance = 0.0;
    for z in profiles {
        let mu = z.iter().sum::<f64>() / z.len() as f64;
        variance += z.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / z.len() as f64 / count;
        for (a, g) in mean.iter_mut().zip(welch(z, ds, m)) {
            *a += g / count;
        }
    }
    // ∫ Gd(n0) (n/n0)^-2 dn over the band, in closed form.
    let exact = gd0 * N0 * N0 * (1.0 / N_LO - 1.0 / N_HI);
    println!("variance {variance:.4e} m², ∫ Gd dn = {exact:.4e} m²");
    assert!(
        (variance / exact - 1.0).abs() < variance_tol,
        "variance {variance} m², expected {exact} m² within {variance_tol}"
    );
    let dn = 1.0 / (m as f64 * ds);
    let iso = |n: f64| gd0 * (n / N0).powi(-2);
    let bands_db = band_errors_db(&mean, dn, iso);
    assert_eq!(bands_db.len(), 8, "{bands_db:?}");
    for (lo, db) in &bands_db {
        println!("{lo:.4}..{:.4} cycles/m: {db:+.3} dB", lo * 2.0);
        assert!(db.abs() < 1.0, "band from {lo} cycles/m: {db:+.3} dB");
    }
    let half = band_errors_db(&mean, dn, |n| iso(n) / 2.0);
    assert!(
        half.iter().all(|(_, db)| *db > 2.0),
        "two-sided not told apart: {half:?}"
    );
    for w in [1.5, 2.5] {
        let wrong = band_errors_db(&mean, dn, |n| gd0 * (n / N0).powf(-w));
        assert!(
            wrong.iter().any(|(_, db)| db.abs() > 1.0),
            "waviness {w} not told apart: {wrong:?}"
        );
    }
    Spectrum {
        variance,
        band_power: exact,
        bands_db,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sine on bin `k0` of the segment: the Hann window puts `A m/4` on `k0` and `A m/8`
    /// on each neighbour, so the PSD is there alone and `Σ G dn` is the sine's power `A²/2`
    /// exactly (Parseval), whatever `ds`.
    #[test]
    fn welch_of_a_sine_holds_its_power_on_its_bin() {
        let (m, k0, amp, ds) = (256, 19, 0.37, 0.23);
        let n0 = k0 as f64 / (m as f64 * ds);
        let z: Vec<f64> = (0..m * 5)
            .map(|i| amp * (2.0 * std::f64::consts::PI * n0 * i as f64 * ds + 0.4).sin())
            .collect();
        let g = welch(&z, ds, m);
        assert_eq!(g.len(), m / 2 + 1);
        let dn = 1.0 / (m as f64 * ds);
        let power: f64 = g.iter().sum::<f64>() * dn;
        assert!((power - amp * amp / 2.0).abs() < 1e-12, "{power}");
        for (k, g) in g.iter().enumerate() {
            let near = (k as i64 - k0 as i64).abs() <= 1;
            assert_eq!(near, *g > 1e-20, "bin {k}: {g}");
        }
        assert!((g[k0] / g[k0 + 1] - 4.0).abs() < 1e-9);
    }

    #[test]
    fn band_errors_are_zero_for_the_target_itself() {
        let dn = 0.001;
        let target = |n: f64| 3.0 * n.powi(-2);
        let g: Vec<f64> = (0..3000).map(|k| target(k as f64 * dn)).collect();
        let bands = band_errors_db(&g, dn, target);
        assert_eq!(bands.len(), 8);
        assert!(bands.iter().all(|(_, db)| db.abs() < 1e-12), "{bands:?}");
        let bands = band_errors_db(&g, dn, |n| target(n) * 2.0);
        assert!(bands
            .iter()
            .all(|(_, db)| (db + 10.0 * 2f64.log10()).abs() < 1e-12));
    }
}
