//! Floors for frequency work, as a vibration table drives a seat in a laboratory (ISO 10326-1,
//! ISO 7096): a sine at a frequency, a logarithmic sweep and band-limited random noise. Each
//! gives the displacement `x` (m), velocity `v` (m/s) and acceleration `a` (m/s²) as exact
//! derivatives of one formula; none starts at rest unless asked (`ramp=T`: the motion fades in
//! over `T` s by a smootherstep, so that `x`, `v` and `a` start at 0).
//!
//! - `sine:f=HZ,a=M` (displacement amplitude) or `sine:f=HZ,acc=M/S2` (acceleration
//!   amplitude): `x = X sin(2πft)`.
//! - `sweep:f0=0.5,f1=20,rate=OCT/MIN,a=M|acc=M/S2`: `x = X(t) sin φ(t)`, the frequency
//!   `f0·2^(rt)` rising at `r` octaves a minute to `f1` and staying there; with `acc=`,
//!   `X(t) = acc/ω(t)²`, so the acceleration's amplitude is `acc` to terms of order
//!   `r ln2/ω`.
//! - `noise:f0=0.5,f1=20,psd=G|rms=A|psd=FILE,seed=1`: the acceleration a sum of harmonics at
//!   every `k/T` Hz in the band (`T` the run's length, so the floor repeats after the run)
//!   with amplitudes `sqrt(2 G(f_k)/T)` and seeded random phases (a random-phase multisine:
//!   Gaussian to the central limit, its PSD `G` in every bin without the scatter of random
//!   amplitudes); `G` flat ((m/s²)²/Hz), from an overall rms (m/s²), or read from a CSV table
//!   `frequency,psd` (interpolated in log-log). The velocity and displacement are the
//!   harmonics' exact integrals (zero mean). Sampled by one inverse FFT (realfft).

use num_complex::Complex64;
use rand::{Rng as _, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::RealFftPlanner;
use std::f64::consts::{LN_2, PI};
use std::path::{Path, PathBuf};

/// The most octaves a sweep may cross within one analysis segment: beyond that a segment
/// holds too wide a band for the response in it to be near its steady state, and the
/// estimate over the sweep is biased (docs/frequency.md measures it).
pub const MAX_OCTAVES_PER_SEGMENT: f64 = 0.5;

/// An amplitude, of displacement (m) or of acceleration (m/s²).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Amplitude {
    Displacement(f64),
    Acceleration(f64),
}

impl Amplitude {
    /// The displacement amplitude at angular frequency `w` (rad/s).
    fn at(self, w: f64) -> f64 {
        match self {
            Amplitude::Displacement(x) => x,
            Amplitude::Acceleration(a) => a / (w * w),
        }
    }

    fn describe(self) -> String {
        match self {
            Amplitude::Displacement(x) => format!("displacement amplitude {x} m"),
            Amplitude::Acceleration(a) => format!("acceleration amplitude {a} m/s²"),
        }
    }
}

/// `sine:f=HZ,a=M|acc=M/S2[,ramp=S]`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tone {
    pub f: f64,
    pub amplitude: Amplitude,
    pub ramp: f64,
}

/// `sweep:f0=HZ,f1=HZ,rate=OCT/MIN,a=M|acc=M/S2[,ramp=S]`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sweep {
    pub f0: f64,
    pub f1: f64,
    /// Octaves a minute.
    pub rate: f64,
    pub amplitude: Amplitude,
    pub ramp: f64,
}

/// The noise's acceleration PSD over its band.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Psd {
    /// (m/s²)²/Hz.
    Flat(f64),
    /// `(frequency Hz, PSD)` rows of a file, interpolated in log-log.
    Table {
        path: PathBuf,
        rows: Vec<(f64, f64)>,
    },
}

/// `noise:f0=HZ,f1=HZ,psd=G|rms=A|psd=FILE[,seed=N,ramp=S]`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Noise {
    pub f0: f64,
    pub f1: f64,
    pub psd: Psd,
    pub seed: u64,
    pub ramp: f64,
}

/// What a floor excites, for the checks of frequency metrics on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Excited {
    /// One frequency (Hz).
    Tone(f64),
    /// A band (Hz), all of it all the time.
    Band { f0: f64, f1: f64 },
    /// A band swept from `f0` at `octaves_per_s`, reaching `f1` at `t1` (s).
    Sweep {
        f0: f64,
        f1: f64,
        octaves_per_s: f64,
        t1: f64,
    },
}

impl Excited {
    /// Whether a frequency metric over `from..=to` Hz (one frequency when equal), estimated
    /// from the window `t0..t1` (s) with segments of `segment` s, has an input to work on.
    pub fn check(&self, from: f64, to: f64, t0: f64, t1: f64, segment: f64) -> Result<(), String> {
        let tol = 1e-9 * to.abs().max(1.0);
        match *self {
            Excited::Tone(f) if from == to && (from - f).abs() <= tol => Ok(()),
            Excited::Tone(f) => Err(format!(
                "the floor is a sine at {f} Hz, which excites no other frequency: expected \
                 tf(..., f={f}), or a sweep or noise floor for a band"
            )),
            Excited::Band { f0, f1 } => {
                if from < f0 - tol || to > f1 + tol {
                    Err(format!(
                        "the floor excites {f0}..{f1} Hz, not all of {from}..{to} Hz"
                    ))
                } else {
                    Ok(())
                }
            }
            Excited::Sweep {
                f0,
                f1,
                octaves_per_s,
                t1: t_end,
            } => {
                let crossed = octaves_per_s * segment;
                if crossed > MAX_OCTAVES_PER_SEGMENT {
                    return Err(format!(
                        "the sweep's rate {} octaves/min crosses {crossed:.3} octaves in one \
                         analysis segment of {segment} s, more than {MAX_OCTAVES_PER_SEGMENT}: \
                         too fast for the window; expected a rate <= {:.4} octaves/min, or a \
                         coarser df",
                        octaves_per_s * 60.0,
                        MAX_OCTAVES_PER_SEGMENT / segment * 60.0
                    ));
                }
                let at = |t: f64| (f0 * 2f64.powf(octaves_per_s * t.min(t_end))).min(f1);
                let (lo, hi) = (at(t0), at(t1));
                if from < lo - tol || to > hi + tol {
                    Err(format!(
                        "the sweep is at {lo:.4}..{hi:.4} Hz over the window {t0}..{t1} s (it \
                         reaches {f1} Hz at {t_end:.4} s), not over all of {from}..{to} Hz"
                    ))
                } else {
                    Ok(())
                }
            }
        }
    }
}

/// `(e, e', e'')` of the fade-in over `ramp` s (1 throughout when 0): the quintic
/// smootherstep `e(u) = 10u³ − 15u⁴ + 6u⁵`, `u = t/ramp`, whose value, slope and curvature are 0
/// at the start and whose slope and curvature are 0 at the end, so that the floor starts with
/// `x = v = a = 0` and its acceleration stays continuous.
fn envelope(t: f64, ramp: f64) -> (f64, f64, f64) {
    if ramp <= 0.0 || t >= ramp {
        return (1.0, 0.0, 0.0);
    }
    let u = t / ramp;
    (
        u * u * u * (10.0 + u * (-15.0 + 6.0 * u)),
        30.0 * u * u * (1.0 - u) * (1.0 - u) / ramp,
        60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (ramp * ramp),
    )
}

/// `e·s` and its two derivatives, by the product rule.
fn faded((s, ds, dds): (f64, f64, f64), t: f64, ramp: f64) -> (f64, f64, f64) {
    let (e, de, dde) = envelope(t, ramp);
    (e * s, de * s + e * ds, dde * s + 2.0 * de * ds + e * dds)
}

impl Tone {
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let w = 2.0 * PI * self.f;
        let x = self.amplitude.at(w);
        let (s, c) = (w * t).sin_cos();
        faded((x * s, x * w * c, -x * w * w * s), t, self.ramp)
    }

    pub fn describe(&self) -> String {
        format!(
            "sine: {} Hz, {}{}",
            self.f,
            self.amplitude.describe(),
            ramp_text(self.ramp)
        )
    }
}

fn ramp_text(ramp: f64) -> String {
    if ramp > 0.0 {
        format!(", faded in over {ramp} s from rest")
    } else {
        String::new()
    }
}

impl Sweep {
    /// Octaves a second.
    pub fn octaves_per_s(&self) -> f64 {
        self.rate / 60.0
    }

    /// When it reaches `f1` (s).
    pub fn t1(&self) -> f64 {
        (self.f1 / self.f0).log2() / self.octaves_per_s()
    }

    /// Its frequency at `t` (Hz).
    pub fn frequency(&self, t: f64) -> f64 {
        self.f0 * 2f64.powf(self.octaves_per_s() * t.min(self.t1()))
    }

    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let r = self.octaves_per_s() * LN_2; // 1/s
        let t1 = self.t1();
        let (phi, w, dw) = if t <= t1 {
            let w = 2.0 * PI * self.f0 * (r * t).exp();
            (2.0 * PI * self.f0 * (r * t).exp_m1() / r, w, w * r)
        } else {
            let w1 = 2.0 * PI * self.f1;
            (
                2.0 * PI * self.f0 * (r * t1).exp_m1() / r + w1 * (t - t1),
                w1,
                0.0,
            )
        };
        let x = self.amplitude.at(w);
        // X(t) = acc/ω² changes with ω: X' = −2 (ω'/ω) X, X'' = 4 (ω'/ω)² X − 2 (ω''/ω − ω'²/ω²) X
        // and ω''/ω = (ω'/ω)² for the exponential, so X'' = 4 (ω'/ω)² X − 0.
        let (dx, ddx) = match self.amplitude {
            Amplitude::Displacement(_) => (0.0, 0.0),
            Amplitude::Acceleration(_) => {
                let g = dw / w;
                (-2.0 * g * x, 4.0 * g * g * x)
            }
        };
        let (s, c) = phi.sin_cos();
        let y = x * s;
        let dy = dx * s + x * w * c;
        let ddy = ddx * s + 2.0 * dx * w * c + x * dw * c - x * w * w * s;
        faded((y, dy, ddy), t, self.ramp)
    }

    pub fn describe(&self) -> String {
        format!(
            "sweep: logarithmic, {} to {} Hz at {} octaves/min (reaching {} Hz at {:.4} s, then \
             staying), {}{}",
            self.f0,
            self.f1,
            self.rate,
            self.f1,
            self.t1(),
            self.amplitude.describe(),
            ramp_text(self.ramp)
        )
    }
}

/// `(x, v, a)` at every communication point.
pub type Samples = (Vec<f64>, Vec<f64>, Vec<f64>);

impl Noise {
    /// The acceleration PSD at `f` Hz, (m/s²)²/Hz: 0 outside the band.
    pub fn psd(&self, f: f64) -> f64 {
        if f < self.f0 || f > self.f1 {
            return 0.0;
        }
        match &self.psd {
            Psd::Flat(g) => *g,
            Psd::Table { rows, .. } => {
                let i = rows.partition_point(|r| r.0 <= f).clamp(1, rows.len() - 1);
                let ((fa, ga), (fb, gb)) = (rows[i - 1], rows[i]);
                if ga <= 0.0 || gb <= 0.0 {
                    // log-log needs both ends > 0; linear otherwise.
                    return ga + (gb - ga) * ((f - fa) / (fb - fa)).clamp(0.0, 1.0);
                }
                let u = ((f / fa).ln() / (fb / fa).ln()).clamp(0.0, 1.0);
                (ga.ln() + u * (gb / ga).ln()).exp()
            }
        }
    }

    /// `(x, v, a)` at `t_k = k h`, `k = 0..=n`, periodic over `n h`: one inverse FFT each.
    pub fn sample(&self, h: f64, n: usize) -> Result<Samples, String> {
        let period = n as f64 * h;
        let nyquist = 0.5 / h;
        if self.f1 >= nyquist {
            return Err(format!(
                "f1 = {} Hz is at or above the Nyquist frequency {nyquist} Hz of the step {h} s: \
                 expected a smaller step or a lower f1",
                self.f1
            ));
        }
        let bins = n / 2;
        let k0 = (self.f0 * period).ceil().max(1.0) as usize;
        let k1 = ((self.f1 * period).floor() as usize).min(bins.saturating_sub(1));
        if k1 < k0 + 1 {
            return Err(format!(
                "the band {}..{} Hz holds fewer than two harmonics at the spacing 1/T = {} Hz of a \
                 {period} s run: expected a wider band or a longer run",
                self.f0,
                self.f1,
                1.0 / period
            ));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let unit =
            |rng: &mut ChaCha8Rng| (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        let zero = Complex64::new(0.0, 0.0);
        let (mut cx, mut cv, mut ca) = (
            vec![zero; bins + 1],
            vec![zero; bins + 1],
            vec![zero; bins + 1],
        );
        for k in 1..bins {
            let phase = 2.0 * PI * unit(&mut rng);
            if k < k0 || k > k1 {
                continue;
            }
            let f = k as f64 / period;
            let w = 2.0 * PI * f;
            let amp = (2.0 * self.psd(f) / period).sqrt();
            let p = Complex64::from_polar(amp / 2.0, phase);
            ca[k] = p;
            cv[k] = p * Complex64::new(0.0, -1.0 / w);
            cx[k] = -p / (w * w);
        }
        let inverse = RealFftPlanner::<f64>::new().plan_fft_inverse(n);
        let out = |mut c: Vec<Complex64>| -> Vec<f64> {
            let mut y = inverse.make_output_vec();
            inverse
                .process(&mut c, &mut y)
                .expect("a Hermitian spectrum of the planned length");
            y.push(y[0]);
            y
        };
        let (mut x, mut v, mut a) = (out(cx), out(cv), out(ca));
        if self.ramp > 0.0 {
            for k in 0..=n {
                let t = k as f64 * h;
                (x[k], v[k], a[k]) = faded((x[k], v[k], a[k]), t, self.ramp);
            }
        }
        Ok((x, v, a))
    }

    /// The acceleration's rms over the band, `sqrt(∫ G df)` (m/s²), by the trapezoidal rule
    /// on a fine log grid.
    pub fn rms(&self) -> f64 {
        let n = 4000;
        let (a, b) = (self.f0.ln(), self.f1.ln());
        let mut s = 0.0;
        let mut prev = (self.f0, self.psd(self.f0));
        for i in 1..=n {
            let f = (a + (b - a) * i as f64 / n as f64).exp();
            let g = self.psd(f);
            s += 0.5 * (g + prev.1) * (f - prev.0);
            prev = (f, g);
        }
        s.sqrt()
    }

    pub fn describe(&self) -> String {
        let psd = match &self.psd {
            Psd::Flat(g) => format!("flat acceleration PSD {g} (m/s²)²/Hz"),
            Psd::Table { path, rows } => format!(
                "acceleration PSD from {} ({} rows, log-log)",
                path.display(),
                rows.len()
            ),
        };
        format!(
            "noise: {}..{} Hz, {psd} (rms {:.4} m/s²), random phases seed {}{}",
            self.f0,
            self.f1,
            self.rms(),
            self.seed,
            ramp_text(self.ramp)
        )
    }
}

/// Reads a PSD table: a header naming `frequency` (Hz) and `psd` ((m/s²)²/Hz), rows with
/// increasing frequencies > 0 and PSDs ≥ 0.
pub fn read_psd(path: &Path) -> Result<Vec<(f64, f64)>, String> {
    let text = std::fs::read(path).map_err(|e| format!("cannot read it: {e}"))?;
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_slice());
    let header: Vec<String> = rdr
        .headers()
        .map_err(|e| e.to_string())?
        .iter()
        .map(String::from)
        .collect();
    let col = |n: &str| {
        header.iter().position(|h| h == n).ok_or_else(|| {
            format!("no \"{n}\" column in the header {header:?}: expected frequency,psd")
        })
    };
    let (fi, pi) = (col("frequency")?, col("psd")?);
    let mut rows: Vec<(f64, f64)> = vec![];
    for (i, r) in rdr.records().enumerate() {
        let r = r.map_err(|e| e.to_string())?;
        let num = |j: usize| {
            r.get(j)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|v| v.is_finite())
        };
        let (f, g) = match (num(fi), num(pi)) {
            (Some(f), Some(g)) if f > 0.0 && g >= 0.0 => (f, g),
            _ => {
                return Err(format!(
                    "row {}: expected a frequency > 0 and a psd >= 0, found {:?}",
                    i + 1,
                    r.iter().collect::<Vec<_>>()
                ))
            }
        };
        if let Some(&(last, _)) = rows.last() {
            if f <= last {
                return Err(format!(
                    "row {}: frequency {f} does not increase (after {last})",
                    i + 1
                ));
            }
        }
        rows.push((f, g));
    }
    if rows.len() < 2 {
        return Err("expected at least two rows".into());
    }
    Ok(rows)
}

/// The settings `kind` (`sine` with `f`, `sweep`, `noise`) takes from `KEY=VALUE` pairs.
pub enum Parsed {
    Tone(Tone),
    Sweep(Sweep),
    Noise(Noise),
}

/// Parses a frequency floor's settings; `Err` names the bad setting and what was expected.
pub fn parse(kind: &str, pairs: &[(&str, &str)]) -> Result<Parsed, String> {
    let positive = |k: &str, v: &str| -> Result<f64, String> {
        v.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite() && *x > 0.0)
            .ok_or_else(|| format!("{k} = \"{v}\": expected a finite number > 0"))
    };
    let known: &[&str] = match kind {
        "sine" => &["f", "a", "acc", "ramp"],
        "sweep" => &["f0", "f1", "rate", "a", "acc", "ramp"],
        _ => &["f0", "f1", "psd", "rms", "seed", "ramp"],
    };
    let mut num = std::collections::HashMap::new();
    let mut psd_file = None;
    let mut seed = 1;
    for &(k, v) in pairs {
        if !known.contains(&k) {
            return Err(format!(
                "{kind} has no setting \"{k}\" (it has {})",
                known.join(", ")
            ));
        }
        if num.contains_key(k) {
            return Err(format!("{k} is given twice"));
        }
        match k {
            "seed" => {
                seed = v
                    .parse()
                    .map_err(|_| format!("seed = \"{v}\": expected a whole number >= 0"))?
            }
            "psd" if v.parse::<f64>().is_err() => psd_file = Some(PathBuf::from(v)),
            "ramp" => {
                let r: f64 = v
                    .parse()
                    .ok()
                    .filter(|x: &f64| x.is_finite() && *x >= 0.0)
                    .ok_or_else(|| format!("ramp = \"{v}\": expected a time >= 0 in seconds"))?;
                num.insert(k, r);
            }
            _ => {
                num.insert(k, positive(k, v)?);
            }
        }
    }
    let ramp = num.get("ramp").copied().unwrap_or(0.0);
    let amplitude = || match (num.get("a"), num.get("acc")) {
        (Some(&a), None) => Ok(Amplitude::Displacement(a)),
        (None, Some(&a)) => Ok(Amplitude::Acceleration(a)),
        (Some(_), Some(_)) => Err("give a (m) or acc (m/s²), not both".to_string()),
        (None, None) => Err(format!(
            "expected an amplitude: a=M (displacement) or acc=M/S2 (acceleration), e.g. {kind}:{}",
            if kind == "sine" {
                "f=4,acc=1"
            } else {
                "f0=0.5,f1=20,rate=30,acc=1"
            }
        )),
    };
    let need = |k: &str, example: &str| {
        num.get(k)
            .copied()
            .ok_or_else(|| format!("expected {k}=..., e.g. {kind}:{example}"))
    };
    let band = |example: &str| -> Result<(f64, f64), String> {
        let (f0, f1) = (need("f0", example)?, need("f1", example)?);
        if f0 >= f1 {
            return Err(format!("f0 = {f0} Hz is not below f1 = {f1} Hz"));
        }
        Ok((f0, f1))
    };
    match kind {
        "sine" => Ok(Parsed::Tone(Tone {
            f: need("f", "f=4,acc=1")?,
            amplitude: amplitude()?,
            ramp,
        })),
        "sweep" => {
            let (f0, f1) = band("f0=0.5,f1=20,rate=30,acc=1")?;
            Ok(Parsed::Sweep(Sweep {
                f0,
                f1,
                rate: need("rate", "f0=0.5,f1=20,rate=30,acc=1")?,
                amplitude: amplitude()?,
                ramp,
            }))
        }
        _ => {
            let example = "f0=0.5,f1=20,rms=1,seed=1";
            let given = (num.get("psd"), num.get("rms"), psd_file);
            let (psd, f0, f1) = match given {
                (_, _, Some(path)) => {
                    if num.contains_key("rms") {
                        return Err("give psd or rms, not both".into());
                    }
                    let rows =
                        read_psd(&path).map_err(|e| format!("psd file {}: {e}", path.display()))?;
                    let f0 = num.get("f0").copied().unwrap_or(rows[0].0);
                    let f1 = num.get("f1").copied().unwrap_or(rows[rows.len() - 1].0);
                    if f0 >= f1 {
                        return Err(format!("f0 = {f0} Hz is not below f1 = {f1} Hz"));
                    }
                    (Psd::Table { path, rows }, f0, f1)
                }
                (Some(&g), None, None) => {
                    let (f0, f1) = band(example)?;
                    (Psd::Flat(g), f0, f1)
                }
                (None, Some(&r), None) => {
                    let (f0, f1) = band(example)?;
                    (Psd::Flat(r * r / (f1 - f0)), f0, f1)
                }
                (Some(_), Some(_), None) => return Err("give psd or rms, not both".into()),
                (None, None, None) => {
                    return Err(format!(
                        "expected psd=(m/s²)²/Hz, rms=m/s² or psd=FILE, e.g. noise:{example}"
                    ))
                }
            };
            Ok(Parsed::Noise(Noise {
                f0,
                f1,
                psd,
                seed,
                ramp,
            }))
        }
    }
}

#[cfg(test)]
mod tests;
