//! Spectral estimates of sampled signals by Welch's method (P. D. Welch, IEEE Trans. Audio
//! Electroacoust. 15, 1967): the one-sided power spectral density, the cross spectrum, the H1
//! transfer estimate `H1 = Pxy / Pxx` and the coherence `|Pxy|² / (Pxx Pyy)`. Knows no FMU: it
//! takes samples at a step `h`.
//!
//! The method, as `scipy.signal.welch`/`csd` with `window="hann"`, `noverlap=n/2`,
//! `detrend="constant"`, `scaling="density"`:
//! - segments of `n` samples (`T = n h` seconds, resolution `df = 1/T`), each starting
//!   `n/2` samples after the one before (50 % overlap), from the record's first sample;
//!   samples after the last whole segment are left out;
//! - each segment's mean removed, then a periodic Hann window `w_i = sin²(π i/n)`;
//! - `P_xy(f_k) = 2 / (fs Σw²) · mean over segments of conj(X_k) Y_k` at `f_k = k df`
//!   (not doubled at 0 and at the Nyquist frequency), so that `Σ_k P_xx(f_k) df` is the
//!   variance.
//!
//! A single frequency off the grid is estimated the same way from each segment's transform at
//! that frequency ([`Welch::at`]), so `tf(y, x, f=4.1)` needs no interpolation.
//!
//! Confidence: with `M` segments, a PSD estimate is `P χ²_ν / ν` with
//! `ν = 2M / (1 + 2ρ²)`, `ρ = 0.1667` the Hann window's correlation at 50 % overlap (Welch's
//! eq. 13; exact for `M` → ∞, conservative below), see [`Welch::dof`] and
//! [`Welch::psd_interval`].

use num_complex::Complex64;
use realfft::{RealFftPlanner, RealToComplex};
use std::f64::consts::PI;
use std::sync::Arc;

/// The overlap of consecutive segments (a fraction of a segment).
pub const OVERLAP: f64 = 0.5;
/// The fewest segments a record must hold for an estimate (coherence from one segment is
/// always 1, whatever the signals).
pub const MIN_SEGMENTS: usize = 2;
/// The segments the default resolution aims for (with 50 % overlap, a record of 4.5 segment
/// lengths).
pub const DEFAULT_SEGMENTS: usize = 8;
/// The Hann window's correlation between segments 50 % apart (Welch 1967, table 1).
const HANN_RHO: f64 = 0.1667;

/// Why an estimate cannot be made; each names the limit.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpectralError {
    #[error("the resolution df = {df} Hz needs segments of {t} s, but the record is {len} s long: expected df >= {min} Hz (at least {MIN_SEGMENTS} segments with 50 % overlap)")]
    TooShort { df: f64, t: f64, len: f64, min: f64 },
    #[error("the resolution df = {0} Hz: expected a finite frequency > 0")]
    Resolution(f64),
    #[error("{f} Hz is at or above the Nyquist frequency {nyquist} Hz of the step {h} s")]
    AboveNyquist { f: f64, nyquist: f64, h: f64 },
    #[error("{f} Hz is below the resolution df = {df} Hz (segments of {t} s): expected a frequency >= df, or a finer df")]
    BelowResolution { f: f64, df: f64, t: f64 },
    #[error("the band {from}..{to} Hz is narrower than twice the resolution df = {df} Hz (segments of {t} s): widen it, or give a finer df (a longer run or window)")]
    BandTooNarrow { from: f64, to: f64, df: f64, t: f64 },
}

/// Welch's method for one segment length at one step, with its FFT planned once.
#[derive(Clone)]
pub struct Welch {
    /// Samples a segment.
    pub n: usize,
    /// The step between samples (s).
    pub h: f64,
    window: Vec<f64>,
    /// `2 / (fs Σw²)`.
    scale: f64,
    fft: Arc<dyn RealToComplex<f64>>,
}

impl std::fmt::Debug for Welch {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "Welch {{ n: {}, h: {} }}", self.n, self.h)
    }
}

impl PartialEq for Welch {
    fn eq(&self, o: &Welch) -> bool {
        self.n == o.n && self.h == o.h
    }
}

/// Every segment's windowed transform, at the FFT's frequencies or at one frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct Segments(pub Vec<Vec<Complex64>>);

/// Auto and cross spectra of an input `x` and an output `y` at some frequencies.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectra {
    /// Hz.
    pub f: Vec<f64>,
    /// (unit of x)²/Hz, (unit of y)²/Hz, (unit of x)(unit of y)/Hz.
    pub pxx: Vec<f64>,
    pub pyy: Vec<f64>,
    pub pxy: Vec<Complex64>,
    /// Segments averaged.
    pub segments: usize,
}

impl Spectra {
    /// `H1 = Pxy / Pxx` at index `k` (NaN where `x` has no power).
    pub fn h1(&self, k: usize) -> Complex64 {
        self.pxy[k] / self.pxx[k]
    }

    /// `|Pxy|² / (Pxx Pyy)` at index `k`, in 0..=1.
    pub fn coherence(&self, k: usize) -> f64 {
        self.pxy[k].norm_sqr() / (self.pxx[k] * self.pyy[k])
    }

    /// The largest `|H1|` between `from` and `to` (Hz) and its frequency, refined between
    /// the grid's frequencies by a parabola through the peak and its neighbours (so the
    /// resonance is found to a fraction of `df`); `None` if no frequency of the grid is in
    /// the band.
    pub fn peak(&self, from: f64, to: f64) -> Option<(f64, f64)> {
        let tol = 1e-9 * (self.f.get(1).copied().unwrap_or(1.0));
        let idx: Vec<usize> = (0..self.f.len())
            .filter(|&k| self.f[k] >= from - tol && self.f[k] <= to + tol)
            .collect();
        let mag = |k: usize| self.h1(k).norm();
        let &k = idx.iter().max_by(|&&a, &&b| mag(a).total_cmp(&mag(b)))?;
        let (first, last) = (idx[0], idx[idx.len() - 1]);
        if k == first || k == last {
            return Some((self.f[k], mag(k)));
        }
        // Vertex of the parabola through (-1, a), (0, b), (1, c).
        let (a, b, c) = (mag(k - 1), mag(k), mag(k + 1));
        let den = a - 2.0 * b + c;
        if den >= 0.0 {
            return Some((self.f[k], b));
        }
        let d = (0.5 * (a - c) / den).clamp(-0.5, 0.5);
        let df = self.f[k + 1] - self.f[k];
        Some((self.f[k] + d * df, b - 0.25 * (a - c) * d))
    }

    /// `sqrt(Σ Pyy df)` over the grid's frequencies from `from` to `to` (Hz): the rms of `y`
    /// in that band.
    pub fn band_rms(&self, from: f64, to: f64) -> f64 {
        let df = self.f.get(1).copied().unwrap_or(0.0);
        let tol = 1e-9 * df;
        let p: f64 = (0..self.f.len())
            .filter(|&k| self.f[k] >= from - tol && self.f[k] <= to + tol)
            .map(|k| self.pyy[k])
            .sum();
        (p * df).sqrt()
    }
}

impl Welch {
    /// Segments of `n` samples at step `h` (s).
    pub fn new(n: usize, h: f64) -> Welch {
        let n = n.max(2);
        let window: Vec<f64> = (0..n)
            .map(|i| (PI * i as f64 / n as f64).sin().powi(2))
            .collect();
        let s2: f64 = window.iter().map(|w| w * w).sum();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        Welch {
            n,
            h,
            window,
            scale: 2.0 * h / s2,
            fft,
        }
    }

    /// Segments for a resolution of `df` Hz (rounded to whole samples) over a record of `len`
    /// samples; refused when the record holds fewer than [`MIN_SEGMENTS`].
    pub fn for_resolution(df: f64, h: f64, len: usize) -> Result<Welch, SpectralError> {
        if !(df.is_finite() && df > 0.0) {
            return Err(SpectralError::Resolution(df));
        }
        let n = (1.0 / (df * h)).round().max(2.0) as usize;
        if segments(n, len) < MIN_SEGMENTS {
            let t_rec = (len.saturating_sub(1)) as f64 * h;
            // MIN_SEGMENTS segments at 50 % overlap span (MIN_SEGMENTS + 1)/2 segment lengths.
            let t_max = t_rec * 2.0 / (MIN_SEGMENTS as f64 + 1.0);
            return Err(SpectralError::TooShort {
                df,
                t: n as f64 * h,
                len: t_rec,
                min: round_up(1.0 / t_max),
            });
        }
        Ok(Welch::new(n, h))
    }

    /// The default for a record of `len` samples: the finest resolution of the 1-2-2.5-5
    /// series (…, 0.1, 0.2, 0.25, 0.5, 1, … Hz) that gives at least [`DEFAULT_SEGMENTS`]
    /// segments, so that frequencies fall on round numbers (a 20 s record at 1 ms: 0.25 Hz).
    pub fn default_for(len: usize, h: f64) -> Result<Welch, SpectralError> {
        let t_rec = (len.saturating_sub(1)) as f64 * h;
        let t_seg = t_rec * 2.0 / (DEFAULT_SEGMENTS as f64 + 1.0);
        let mut df = round_up(1.0 / t_seg);
        // Rounding to whole samples can lose a segment; step to the next coarser value.
        for _ in 0..4 {
            let n = (1.0 / (df * h)).round() as usize;
            if segments(n, len) >= DEFAULT_SEGMENTS {
                break;
            }
            df = round_up(df * 1.0001);
        }
        Welch::for_resolution(df, h, len)
    }

    /// The resolution `1/(n h)` (Hz).
    pub fn df(&self) -> f64 {
        1.0 / (self.n as f64 * self.h)
    }

    /// Segment length `n h` (s).
    pub fn seconds(&self) -> f64 {
        self.n as f64 * self.h
    }

    pub fn nyquist(&self) -> f64 {
        0.5 / self.h
    }

    /// Segments in a record of `len` samples.
    pub fn segments(&self, len: usize) -> usize {
        segments(self.n, len)
    }

    /// The equivalent degrees of freedom of a PSD estimate from `m` segments.
    pub fn dof(m: usize) -> f64 {
        2.0 * m as f64 / (1.0 + 2.0 * HANN_RHO * HANN_RHO)
    }

    /// The two-sided interval `(lo, hi)` of `P̂/P` that holds with probability `p` (e.g. 0.95)
    /// for `m` segments, from the χ²_ν quantiles by the Wilson–Hilferty approximation.
    pub fn psd_interval(m: usize, p: f64) -> (f64, f64) {
        let nu = Welch::dof(m);
        let z = normal_quantile(0.5 + p / 2.0);
        let q = |z: f64| {
            let c = 2.0 / (9.0 * nu);
            (1.0 - c + z * c.sqrt()).powi(3)
        };
        (q(-z), q(z))
    }

    /// Checks that `f` (Hz) can be estimated: at least `df`, below the Nyquist frequency.
    pub fn check_frequency(&self, f: f64) -> Result<(), SpectralError> {
        if f >= self.nyquist() {
            return Err(SpectralError::AboveNyquist {
                f,
                nyquist: self.nyquist(),
                h: self.h,
            });
        }
        if f < self.df() * (1.0 - 1e-9) {
            return Err(SpectralError::BelowResolution {
                f,
                df: self.df(),
                t: self.seconds(),
            });
        }
        Ok(())
    }

    /// Checks a band `from..to` (Hz): each end can be estimated and it spans two `df`.
    pub fn check_band(&self, from: f64, to: f64) -> Result<(), SpectralError> {
        self.check_frequency(from)?;
        self.check_frequency(to)?;
        if to - from < 2.0 * self.df() * (1.0 - 1e-9) {
            return Err(SpectralError::BandTooNarrow {
                from,
                to,
                df: self.df(),
                t: self.seconds(),
            });
        }
        Ok(())
    }

    /// The FFT's frequencies `k df`, `k = 0..=n/2`.
    pub fn frequencies(&self) -> Vec<f64> {
        (0..=self.n / 2).map(|k| k as f64 * self.df()).collect()
    }

    /// Each segment of `y`, mean removed and windowed, into `buf`.
    fn each_segment(&self, y: &[f64], mut f: impl FnMut(&[f64])) {
        let step = self.n / 2;
        let mut buf = vec![0.0; self.n];
        for s in 0..self.segments(y.len()) {
            let seg = &y[s * step..s * step + self.n];
            let mean = seg.iter().sum::<f64>() / self.n as f64;
            for ((b, &v), &w) in buf.iter_mut().zip(seg).zip(&self.window) {
                *b = (v - mean) * w;
            }
            f(&buf);
        }
    }

    /// Every segment's transform at the FFT's frequencies.
    pub fn transform(&self, y: &[f64]) -> Segments {
        let mut out = vec![];
        let mut input = self.fft.make_input_vec();
        let mut scratch = self.fft.make_scratch_vec();
        self.each_segment(y, |seg| {
            input.copy_from_slice(seg);
            let mut spectrum = self.fft.make_output_vec();
            self.fft
                .process_with_scratch(&mut input, &mut spectrum, &mut scratch)
                .expect("buffers of the planned length");
            out.push(spectrum);
        });
        Segments(out)
    }

    /// Every segment's transform at the one frequency `f` (Hz): `Σ_i w_i y_i e^(−j2πf i h)`.
    pub fn transform_at(&self, y: &[f64], f: f64) -> Segments {
        let turn = phasors(self.n, f * self.h);
        let mut out = vec![];
        self.each_segment(y, |seg| {
            let s = seg
                .iter()
                .zip(&turn)
                .fold(Complex64::new(0.0, 0.0), |acc, (&v, &e)| acc + e * v);
            out.push(vec![s]);
        });
        Segments(out)
    }

    /// The auto and cross spectra of input `x` and output `y` from their segments' transforms
    /// (both from [`Welch::transform`], or both from [`Welch::transform_at`] at `f`).
    pub fn spectra(&self, x: &Segments, y: &Segments, f: Option<f64>) -> Spectra {
        let m = x.0.len().min(y.0.len());
        let bins = x.0.first().map_or(0, Vec::len);
        let mut pxx = vec![0.0; bins];
        let mut pyy = vec![0.0; bins];
        let mut pxy = vec![Complex64::new(0.0, 0.0); bins];
        for (xs, ys) in x.0.iter().zip(&y.0).take(m) {
            for k in 0..bins {
                pxx[k] += xs[k].norm_sqr();
                pyy[k] += ys[k].norm_sqr();
                pxy[k] += xs[k].conj() * ys[k];
            }
        }
        let freqs = match f {
            Some(f) => vec![f],
            None => self.frequencies(),
        };
        for k in 0..bins {
            // One-sided: the power at 0 and at the Nyquist frequency is not doubled.
            let edge = f.is_none() && (k == 0 || (self.n.is_multiple_of(2) && k == self.n / 2));
            let s = self.scale / m.max(1) as f64 * if edge { 0.5 } else { 1.0 };
            pxx[k] *= s;
            pyy[k] *= s;
            pxy[k] *= s;
        }
        Spectra {
            f: freqs,
            pxx,
            pyy,
            pxy,
            segments: m,
        }
    }

    /// The spectra of `x` and `y` at the FFT's frequencies.
    pub fn estimate(&self, x: &[f64], y: &[f64]) -> Spectra {
        self.spectra(&self.transform(x), &self.transform(y), None)
    }

    /// The spectra of `x` and `y` at `f` (Hz) alone.
    pub fn at(&self, x: &[f64], y: &[f64], f: f64) -> Spectra {
        self.spectra(&self.transform_at(x, f), &self.transform_at(y, f), Some(f))
    }
}

/// `e^(−j2π c i)`, `i = 0..n`, each computed directly (no recurrence to drift).
fn phasors(n: usize, c: f64) -> Vec<Complex64> {
    (0..n)
        .map(|i| {
            // Reduce the turns first, so that the angle stays small and exact.
            let turns = (c * i as f64).fract();
            Complex64::from_polar(1.0, -2.0 * PI * turns)
        })
        .collect()
}

fn segments(n: usize, len: usize) -> usize {
    if len < n {
        0
    } else {
        (len - n) / (n / 2).max(1) + 1
    }
}

/// The smallest value of the 1-2-2.5-5 series at or above `x` (> 0).
fn round_up(x: f64) -> f64 {
    let e = x.log10().floor();
    let p = 10f64.powf(e);
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&v| v >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

/// The standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

#[cfg(test)]
mod tests;
