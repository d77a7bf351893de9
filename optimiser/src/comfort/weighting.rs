//! The frequency weightings of ISO 2631-1:1997 Annex A as analog filters (`s = jω`), and
//! their discretisation for a communication step `h` as second-order sections.
//!
//! Each weighting is the product of
//! - band limiting: high pass `s²/(s² + ω1 s/Q1 + ω1²)` and low pass `ω2²/(s² + ω2 s/Q2 + ω2²)`,
//!   `Q1 = Q2 = 1/√2` (second-order Butterworth);
//! - the acceleration–velocity transition `(1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²)`;
//! - the upward step `(1 + s/(Q5 ω5) + s²/ω5²)/(1 + s/(Q6 ω6) + s²/ω6²)·(ω5/ω6)²`,
//!
//! with `ω_i = 2π f_i` and the parameters of [`Weighting::parameters`].
//!
//! Discretisation: the bilinear transform of each section, with its poles pre-warped at the
//! section's own pole frequency and its zeros at their own frequency
//! (`s → c (1 − z⁻¹)/(1 + z⁻¹)`, `c = ω/tan(ωh/2)`). It keeps the sections' corner
//! frequencies and gains exact, maps the whole axis `0..∞` onto `0..Nyquist` so no aliasing
//! folds back, and keeps the high pass a true high pass (zero gain at 0 Hz) — which impulse
//! invariance does not. Its error grows towards Nyquist: at h = 1 ms the whole weighting
//! departs from the analog one by at most 0.12 dB up to 80 Hz and 0.29 dB at f2 = 100 Hz
//! (see [`max_error_db`]); [`check_step`] refuses steps whose error exceeds
//! [`TOLERANCE_DB`] within the weighting's band.

use num_complex::Complex64;
use std::f64::consts::{PI, SQRT_2};
use std::fmt;

/// The largest departure (dB) of the discrete weighting from the analog one, over the
/// one-third-octave bands from f1 to f2, that [`check_step`] accepts.
pub const TOLERANCE_DB: f64 = 0.5;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Weighting {
    /// Vertical (z) acceleration at the seat surface, for health, comfort and perception.
    Wk,
    /// Horizontal (x, y) acceleration.
    Wd,
    /// Motion sickness (vertical).
    Wf,
}

/// The parameters of Annex A (Hz); `None` is a stage that is absent (`f3 = ∞` makes the
/// transition's numerator 1; no `f5` means no upward step).
#[derive(Clone, Copy, Debug)]
pub struct Parameters {
    pub f1: f64,
    pub f2: f64,
    pub f3: Option<f64>,
    pub f4: f64,
    pub q4: f64,
    /// `(f5, Q5, f6, Q6)`.
    pub step: Option<(f64, f64, f64, f64)>,
}

impl Weighting {
    pub const ALL: [Weighting; 3] = [Weighting::Wk, Weighting::Wd, Weighting::Wf];

    /// The name in expressions: `wk`, `wd`, `wf`.
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wk => "wk",
            Weighting::Wd => "wd",
            Weighting::Wf => "wf",
        }
    }

    /// The standard's symbol: `Wk`, `Wd`, `Wf`.
    pub fn symbol(self) -> &'static str {
        match self {
            Weighting::Wk => "Wk",
            Weighting::Wd => "Wd",
            Weighting::Wf => "Wf",
        }
    }

    /// What the standard weights with it.
    pub fn purpose(self) -> &'static str {
        match self {
            Weighting::Wk => "vertical, comfort",
            Weighting::Wd => "horizontal, comfort",
            Weighting::Wf => "motion sickness",
        }
    }

    pub fn from_name(name: &str) -> Option<Weighting> {
        Weighting::ALL.into_iter().find(|w| w.name() == name)
    }

    /// ISO 2631-1:1997 Table A.2.
    pub fn parameters(self) -> Parameters {
        match self {
            Weighting::Wk => Parameters {
                f1: 0.4,
                f2: 100.0,
                f3: Some(12.5),
                f4: 12.5,
                q4: 0.63,
                step: Some((2.37, 0.91, 3.35, 0.91)),
            },
            Weighting::Wd => Parameters {
                f1: 0.4,
                f2: 100.0,
                f3: Some(2.0),
                f4: 2.0,
                q4: 0.63,
                step: None,
            },
            Weighting::Wf => Parameters {
                f1: 0.08,
                f2: 0.63,
                f3: None,
                f4: 0.25,
                q4: 0.86,
                step: Some((0.0625, 0.80, 0.1, 0.80)),
            },
        }
    }

    /// The analog sections: numerator and denominator in powers of `s` (`p0 + p1 s + p2 s²`)
    /// and the frequencies (rad/s) at which its zeros and poles are pre-warped.
    fn sections(self) -> Vec<Analog> {
        let p = self.parameters();
        let w = |f: f64| 2.0 * PI * f;
        let q = 1.0 / SQRT_2;
        let (w1, w2, w4) = (w(p.f1), w(p.f2), w(p.f4));
        let mut s = vec![
            Analog {
                num: [0.0, 0.0, 1.0 / (w1 * w1)],
                den: [1.0, 1.0 / (q * w1), 1.0 / (w1 * w1)],
                wz: w1,
                wp: w1,
            },
            Analog {
                num: [1.0, 0.0, 0.0],
                den: [1.0, 1.0 / (q * w2), 1.0 / (w2 * w2)],
                wz: w2,
                wp: w2,
            },
            Analog {
                num: [1.0, p.f3.map_or(0.0, |f3| 1.0 / w(f3)), 0.0],
                den: [1.0, 1.0 / (p.q4 * w4), 1.0 / (w4 * w4)],
                wz: p.f3.map_or(w4, w),
                wp: w4,
            },
        ];
        if let Some((f5, q5, f6, q6)) = p.step {
            let (w5, w6) = (w(f5), w(f6));
            let g = (w5 / w6).powi(2);
            s.push(Analog {
                num: [g, g / (q5 * w5), g / (w5 * w5)],
                den: [1.0, 1.0 / (q6 * w6), 1.0 / (w6 * w6)],
                wz: w5,
                wp: w6,
            });
        }
        s
    }

    /// The analog weighting `W(j 2π f)`.
    pub fn analog(self, f: f64) -> Complex64 {
        let s = Complex64::new(0.0, 2.0 * PI * f);
        self.sections()
            .iter()
            .map(|a| poly(&a.num, s) / poly(&a.den, s))
            .product()
    }

    /// Its discretisation for step `h` (s), as a streaming filter at rest.
    pub fn discretise(self, h: f64) -> Result<Filter, StepError> {
        let nyquist = 0.5 / h;
        let f2 = self.parameters().f2;
        if !(h.is_finite() && h > 0.0) || f2 >= nyquist {
            return Err(StepError {
                weighting: self,
                h,
                what: format!(
                    "its band reaches f2 = {f2} Hz, at or above the Nyquist frequency {nyquist} Hz"
                ),
                limit: self.largest_step(),
            });
        }
        self.discretise_unchecked(h).ok_or_else(|| StepError {
            weighting: self,
            h,
            what: "it cannot be discretised".into(),
            limit: self.largest_step(),
        })
    }

    /// One-third-octave band centres `10^(x/10)` Hz from f1 to f2 (inclusive, within 1 %).
    pub fn bands(self) -> Vec<f64> {
        let p = self.parameters();
        (-30..=30)
            .map(|x| 10f64.powf(x as f64 / 10.0))
            .filter(|&f| f >= p.f1 * 0.99 && f <= p.f2 * 1.01)
            .collect()
    }

    /// The largest step (s) whose discrete weighting is within [`TOLERANCE_DB`] of the analog
    /// one over [`Weighting::bands`] (bisection on the error, which grows with `h`).
    pub fn largest_step(self) -> f64 {
        let (mut lo, mut hi) = (1e-6, 0.5 / self.parameters().f2);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if max_error_db(self, mid).is_some_and(|(e, _)| e <= TOLERANCE_DB) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

impl fmt::Display for Weighting {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The step is too coarse for the weighting's band.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{weighting} at communication step {h} s: {what}; expected a step of at most {limit:.3e} s (error within {TOLERANCE_DB} dB up to f2)")]
pub struct StepError {
    pub weighting: Weighting,
    pub h: f64,
    pub what: String,
    pub limit: f64,
}

/// The largest `|20 log10 |W_discrete/W_analog||` (dB) over [`Weighting::bands`] at step `h`,
/// and the band where it occurs; `None` when the step cannot be discretised at all.
pub fn max_error_db(w: Weighting, h: f64) -> Option<(f64, f64)> {
    let filter = w.discretise_unchecked(h)?;
    w.bands()
        .into_iter()
        .map(|f| {
            let e = 20.0 * (filter.response(f, h).norm() / w.analog(f).norm()).log10();
            (e.abs(), f)
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// Refuses a step at which the discrete weighting departs from Annex A by more than
/// [`TOLERANCE_DB`] within its band.
pub fn check_step(w: Weighting, h: f64) -> Result<(), StepError> {
    w.discretise(h)?;
    match max_error_db(w, h) {
        Some((e, _)) if e <= TOLERANCE_DB => Ok(()),
        Some((e, f)) => Err(StepError {
            weighting: w,
            h,
            what: format!(
                "the discrete filter departs from ISO 2631-1 Annex A by {e:.2} dB at {f:.3} Hz"
            ),
            limit: w.largest_step(),
        }),
        None => Err(StepError {
            weighting: w,
            h,
            what: "it cannot be discretised".into(),
            limit: w.largest_step(),
        }),
    }
}

impl Weighting {
    fn discretise_unchecked(self, h: f64) -> Option<Filter> {
        if h.is_nan() || h <= 0.0 || self.parameters().f2 >= 0.5 / h {
            return None;
        }
        let mut f = Filter {
            sections: [Biquad::IDENTITY; 4],
            n: 0,
        };
        for a in self.sections() {
            f.sections[f.n] = a.bilinear(h);
            f.n += 1;
        }
        Some(f)
    }
}

fn poly(p: &[f64; 3], s: Complex64) -> Complex64 {
    p[0] + s * (p[1] + s * p[2])
}

/// One analog second-order section.
struct Analog {
    num: [f64; 3],
    den: [f64; 3],
    /// Pre-warping frequencies (rad/s) of the zeros and the poles.
    wz: f64,
    wp: f64,
}

impl Analog {
    fn bilinear(&self, h: f64) -> Biquad {
        // p0 + p1 s + p2 s², s = c (1 − z⁻¹)/(1 + z⁻¹), times (1 + z⁻¹)².
        let map = |p: &[f64; 3], w: f64| {
            let c = w / (w * h / 2.0).tan();
            [
                p[0] + p[1] * c + p[2] * c * c,
                2.0 * (p[0] - p[2] * c * c),
                p[0] - p[1] * c + p[2] * c * c,
            ]
        };
        let b = map(&self.num, self.wz);
        let a = map(&self.den, self.wp);
        Biquad {
            b: [b[0] / a[0], b[1] / a[0], b[2] / a[0]],
            a: [a[1] / a[0], a[2] / a[0]],
            s: [0.0; 2],
        }
    }
}

/// `y = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²) x`, transposed direct form II.
#[derive(Clone, Copy, Debug)]
pub struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    s: [f64; 2],
}

impl Biquad {
    const IDENTITY: Biquad = Biquad {
        b: [1.0, 0.0, 0.0],
        a: [0.0, 0.0],
        s: [0.0; 2],
    };

    #[inline]
    fn push(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.s[0];
        self.s[0] = self.b[1] * x - self.a[0] * y + self.s[1];
        self.s[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    fn response(&self, z: Complex64) -> Complex64 {
        let zi = z.inv();
        (self.b[0] + zi * (self.b[1] + zi * self.b[2])) / (1.0 + zi * (self.a[0] + zi * self.a[1]))
    }
}

/// A discretised weighting: up to four sections in cascade, one sample at a time, no
/// allocation. It starts at rest (the signal taken as 0 before t = 0).
#[derive(Clone, Copy, Debug)]
pub struct Filter {
    sections: [Biquad; 4],
    n: usize,
}

impl Filter {
    /// The weighted sample for input sample `x`.
    #[inline]
    pub fn push(&mut self, x: f64) -> f64 {
        self.sections[..self.n].iter_mut().fold(x, |y, s| s.push(y))
    }

    /// `out[k]` = the weighted sample for input `x(k)`, `k` from 0: [`Filter::push`] for
    /// every sample in turn (each section the same operations on the same values in the
    /// same order, so the same bits), with the sections held in registers for the whole run
    /// rather than in memory between samples.
    ///
    /// A section's recurrence takes one sample after the other (a multiply and three adds
    /// of latency each), and sample by sample the sections would wait on each other too;
    /// so the loop is skewed: in pass `t` section `j` takes sample `t − j`, and the
    /// sections' chains are independent within a pass (Wk over 5 s at 1 ms: 1.6 times as
    /// fast).
    pub fn run(&mut self, x: impl Fn(usize) -> f64, out: &mut [f64]) {
        #[inline(always)]
        fn go<const N: usize>(s: &mut [Biquad], x: impl Fn(usize) -> f64, out: &mut [f64]) {
            let Ok(s) = <&mut [Biquad; N]>::try_from(s) else {
                return;
            };
            let mut local = *s;
            let n = out.len();
            // `carry[j]`: section j's last output, which section j + 1 takes next pass.
            let mut carry = [0.0; N];
            // One pass, `checked` where some section has no sample (`t < N − 1`, `t >= n`).
            // A macro, not a closure: the states and carries stay in registers.
            macro_rules! pass {
                ($t:expr, $checked:expr) => {{
                    let t: usize = $t;
                    let before = carry;
                    for (j, section) in local.iter_mut().enumerate() {
                        let k = t.wrapping_sub(j);
                        if $checked && k >= n {
                            continue;
                        }
                        let y = section.push(if j == 0 { x(k) } else { before[j - 1] });
                        if j + 1 == N {
                            out[k] = y;
                        } else {
                            carry[j] = y;
                        }
                    }
                }};
            }
            for t in 0..N - 1 {
                pass!(t, true);
            }
            for t in N - 1..n {
                pass!(t, false);
            }
            for t in n.max(N - 1)..n + N - 1 {
                pass!(t, true);
            }
            *s = local;
        }
        let s = &mut self.sections[..self.n];
        match self.n {
            1 => go::<1>(s, x, out),
            2 => go::<2>(s, x, out),
            3 => go::<3>(s, x, out),
            4 => go::<4>(s, x, out),
            _ => out.iter_mut().enumerate().for_each(|(k, o)| *o = x(k)),
        }
    }

    /// The discrete filter's own frequency response at `f` (Hz) for step `h` (s).
    pub fn response(&self, f: f64, h: f64) -> Complex64 {
        let z = Complex64::from_polar(1.0, 2.0 * PI * f * h);
        self.sections[..self.n]
            .iter()
            .map(|s| s.response(z))
            .product()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Filter::run`'s skewed passes against `Filter::push` sample by sample, bit for bit,
    /// for 1 to 4 sections (the first n of Wk's and Wd's) and runs shorter than the skew.
    #[test]
    fn a_run_is_its_push_of_every_sample_in_turn() {
        let mut seed = 0x5eed_u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for (w, h) in [(Weighting::Wk, 1e-3), (Weighting::Wd, 2.5e-3)] {
            let full = w.discretise(h).unwrap();
            for n in 0..=full.n {
                for len in [0, 1, 2, 3, 4, 5, 7, 1000] {
                    let x: Vec<f64> = (0..len).map(|_| 3.0 * next()).collect();
                    let mut pushed = Filter { n, ..full };
                    let want: Vec<u64> = x.iter().map(|&v| pushed.push(v).to_bits()).collect();
                    let mut ran = Filter { n, ..full };
                    let mut out = vec![f64::NAN; len];
                    ran.run(|k| x[k], &mut out);
                    let got: Vec<u64> = out.iter().map(|v| v.to_bits()).collect();
                    assert_eq!(got, want, "{w}, {n} sections, {len} samples");
                    // The states after the run, as after the pushes (a later run goes on).
                    for (a, b) in ran.sections.iter().zip(&pushed.sections) {
                        assert_eq!(a.s.map(f64::to_bits), b.s.map(f64::to_bits));
                    }
                }
            }
        }
    }
}
