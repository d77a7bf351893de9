//! Welch's estimates against closed forms: discrete filters whose frequency responses are
//! known exactly, white noise of known variance, the χ² confidence of a PSD estimate.

use super::*;
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Unit-variance Gaussian white noise (Box–Muller on 53-bit uniforms).
fn white(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut u = || ((rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64);
    (0..n)
        .map(|_| (-2.0 * u().ln()).sqrt() * (2.0 * PI * u()).cos())
        .collect()
}

/// `y_i = α y_(i−1) + (1 − α) x_i`: `H(z) = (1 − α)/(1 − α z⁻¹)`.
fn first_order(x: &[f64], alpha: f64) -> Vec<f64> {
    let mut y = 0.0;
    x.iter()
        .map(|&v| {
            y = alpha * y + (1.0 - alpha) * v;
            y
        })
        .collect()
}

fn first_order_h(alpha: f64, f: f64, h: f64) -> Complex64 {
    let z1 = Complex64::from_polar(1.0, -2.0 * PI * f * h);
    Complex64::new(1.0 - alpha, 0.0) / (1.0 - alpha * z1)
}

#[test]
fn white_noise_through_a_first_order_filter_has_its_psd_within_the_stated_confidence() {
    // Unit-variance white noise at step h has the one-sided PSD 2h; the filter shapes it by
    // |H|². Each bin's estimate lies in the 95 % interval with probability 0.95, so of ~400
    // bins at most a few more than 5 % may fall outside (binomial: 5 % ± 3.3 % at 3σ).
    let (h, alpha) = (1e-3, 0.8);
    let x = white(200_000, 7);
    let y = first_order(&x, alpha);
    let w = Welch::for_resolution(2.0, h, y.len()).unwrap();
    let s = w.estimate(&x, &y);
    let m = s.segments;
    assert_eq!(m, 799);
    let (lo, hi) = Welch::psd_interval(m, 0.95);
    assert!(lo < 1.0 && hi > 1.0 && hi - lo < 0.2, "{lo} {hi}");
    let (mut outside, mut total) = (0, 0);
    for k in 1..s.f.len() - 1 {
        let truth = 2.0 * h * first_order_h(alpha, s.f[k], h).norm_sqr();
        let r = s.pyy[k] / truth;
        total += 1;
        if !(lo..=hi).contains(&r) {
            outside += 1;
        }
        // The input's PSD is flat, 2h.
        assert!((s.pxx[k] / (2.0 * h) - 1.0).abs() < 0.25, "pxx[{k}]");
    }
    let frac = outside as f64 / total as f64;
    assert!(
        frac < 0.085,
        "{outside} of {total} bins outside the 95 % interval"
    );
    assert!(
        frac > 0.01,
        "{outside} of {total}: the interval is too wide to be stated"
    );
    // Parseval: the PSD integrates to the variance.
    let var_y = y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64;
    let integral: f64 = s.pyy.iter().sum::<f64>() * w.df();
    assert!((integral / var_y - 1.0).abs() < 0.02, "{integral} {var_y}");
}

#[test]
fn h1_and_coherence_of_a_known_filter() {
    // y = first-order(x) + 0.3·x delayed by one sample, noise-free: H1 = H, coherence 1 (to
    // the leakage of the filter's memory across the segments' edges).
    let (h, alpha) = (2e-3, 0.9);
    let x = white(60_000, 3);
    let f1 = first_order(&x, alpha);
    let y: Vec<f64> = (0..x.len())
        .map(|i| f1[i] + 0.3 * if i > 0 { x[i - 1] } else { 0.0 })
        .collect();
    let w = Welch::for_resolution(1.0, h, x.len()).unwrap();
    let s = w.estimate(&x, &y);
    // From the second bin: the first takes leakage from the mean removed at 0 Hz.
    for k in 2..s.f.len() - 1 {
        let z1 = Complex64::from_polar(1.0, -2.0 * PI * s.f[k] * h);
        let truth = first_order_h(alpha, s.f[k], h) + 0.3 * z1;
        let e = (s.h1(k) - truth).norm() / truth.norm();
        assert!(e < 0.01, "f = {}: {} vs {truth} ({e})", s.f[k], s.h1(k));
        assert!(s.coherence(k) > 0.99, "coherence {}", s.coherence(k));
    }
    // With noise added to y, the coherence falls to Pyy_signal / Pyy.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let noisy: Vec<f64> = y
        .iter()
        .map(|v| v + 0.5 * (rng.random::<f64>() - 0.5))
        .collect();
    let n = w.estimate(&x, &noisy);
    let k = n.f.iter().position(|&f| f == 100.0).unwrap();
    assert!(
        n.coherence(k) < 0.99 && n.coherence(k) > 0.5,
        "{}",
        n.coherence(k)
    );
}

#[test]
fn a_sine_gives_the_steady_state_ratio_at_any_frequency() {
    // y = g sin(ωt + θ) over x = sin(ωt), f off the grid: H1 = g e^{jθ}, coherence 1.
    let h = 1e-3;
    let (f, g, th) = (3.37, 1.7, -0.6);
    let t: Vec<f64> = (0..20_001).map(|i| i as f64 * h).collect();
    let x: Vec<f64> = t.iter().map(|t| (2.0 * PI * f * t).sin()).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|t| g * (2.0 * PI * f * t + th).sin())
        .collect();
    let w = Welch::default_for(x.len(), h).unwrap();
    assert_eq!(w.df(), 0.25);
    let s = w.at(&x, &y, f);
    let hf = s.h1(0);
    // To the leakage of the negative-frequency image through the window's side lobes.
    assert!((hf.norm() - g).abs() < 1e-6 * g, "{}", hf.norm());
    assert!((hf.arg() - th).abs() < 1e-6, "{}", hf.arg());
    assert!((s.coherence(0) - 1.0).abs() < 1e-9, "{}", s.coherence(0));
}

#[test]
fn the_transform_at_a_grid_frequency_is_the_ffts() {
    let h = 1e-3;
    let x = white(9_000, 5);
    let y = first_order(&x, 0.8);
    let w = Welch::for_resolution(4.0, h, x.len()).unwrap();
    let grid = w.estimate(&x, &y);
    for k in [1, 7, 40, 124] {
        let one = w.at(&x, &y, grid.f[k]);
        assert!((one.pxy[0] - grid.pxy[k]).norm() < 1e-12 * grid.pxy[k].norm());
        assert!((one.pxx[0] / grid.pxx[k] - 1.0).abs() < 1e-12);
    }
}

#[test]
fn peak_and_band_rms() {
    // A resonator y'' + 2ζω y' + ω² y sampled: |H| peaks near f_n √(1 − 2ζ²); a sum of
    // harmonics at 0.5 Hz spacing through it. The parabola refines the peak to well inside df.
    let s = Spectra {
        f: (0..41).map(|k| k as f64 * 0.5).collect(),
        pxx: vec![1.0; 41],
        pyy: vec![1.0; 41],
        pxy: (0..41)
            .map(|k| {
                let f = k as f64 * 0.5;
                let (fnat, z) = (6.3, 0.2);
                let r = f / fnat;
                Complex64::new(1.0, 0.0) / Complex64::new(1.0 - r * r, 2.0 * z * r)
            })
            .collect(),
        ..Spectra {
            f: vec![],
            pxx: vec![],
            pyy: vec![],
            pxy: vec![],
            segments: 8,
        }
    };
    let (fp, hp) = s.peak(1.0, 19.0).unwrap();
    let truth_f = 6.3 * (1.0f64 - 2.0 * 0.04).sqrt();
    let truth_h = 1.0 / (2.0 * 0.2 * (1.0f64 - 0.04).sqrt());
    assert!((fp - truth_f).abs() < 0.05, "{fp} {truth_f}");
    assert!((hp - truth_h).abs() < 0.01 * truth_h, "{hp} {truth_h}");
    // A band ending at the peak takes its end.
    assert_eq!(s.peak(1.0, 4.0).unwrap().0, 4.0);
    assert!(s.peak(30.0, 40.0).is_none());
    // Pyy = 1 over 4..8 Hz at 0.5 Hz: 9 bins, rms sqrt(9·0.5).
    assert!((s.band_rms(4.0, 8.0) - 4.5f64.sqrt()).abs() < 1e-12);
}

#[test]
fn limits_are_refused_with_the_limit_named() {
    let h = 1e-3;
    let w = Welch::for_resolution(0.25, h, 20_001).unwrap();
    assert_eq!((w.n, w.segments(20_001)), (4000, 9));
    let e = w.check_frequency(500.0).unwrap_err().to_string();
    assert!(e.contains("Nyquist frequency 500 Hz"), "{e}");
    let e = w.check_frequency(0.1).unwrap_err().to_string();
    assert!(e.contains("below the resolution df = 0.25 Hz"), "{e}");
    let e = w.check_band(4.0, 4.3).unwrap_err().to_string();
    assert!(
        e.contains("narrower than twice the resolution df = 0.25 Hz"),
        "{e}"
    );
    assert!(w.check_band(4.0, 4.5).is_ok());
    let e = Welch::for_resolution(0.05, h, 20_001)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("segments of 20 s") && e.contains("df >= 0.1 Hz"),
        "{e}"
    );
    assert!(Welch::for_resolution(0.1, h, 20_001).is_ok());
    let e = Welch::for_resolution(-1.0, h, 20_001)
        .unwrap_err()
        .to_string();
    assert!(e.contains("df = -1 Hz"), "{e}");
    // Defaults: 8 segments or more on the 1-2-2.5-5 series.
    for (len, df) in [
        (5_001, 1.0),
        (20_001, 0.25),
        (60_001, 0.1),
        (200_001, 0.025),
    ] {
        let d = Welch::default_for(len, h).unwrap();
        assert_eq!(d.df(), df, "{len}");
        assert!(d.segments(len) >= DEFAULT_SEGMENTS);
    }
}

#[test]
fn normal_quantiles() {
    assert!((normal_quantile(0.975) - 1.959963984540054).abs() < 1e-8);
    assert!((normal_quantile(0.001) + 3.090232306167813).abs() < 1e-8);
    assert_eq!(round_up(0.9), 1.0);
    assert_eq!(round_up(0.21), 0.25);
    assert_eq!(round_up(3.0), 5.0);
}
