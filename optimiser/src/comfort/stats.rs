//! Streaming statistics of a sampled signal `y_k = y(k h)`, one sample at a time with no
//! allocation per sample, from which the metrics are formed:
//!
//! - [`Peak`]: `max |y|`;
//! - [`Integral`] of `y²` or `y⁴` by the trapezoidal rule: the rms
//!   `sqrt((1/T) ∫ y² dt)` and the vibration dose value `VDV = (∫ y⁴ dt)^(1/4)` (m/s^1.75);
//! - [`RunningRms`]: the maximum transient vibration value of ISO 2631-1 §6.3.1,
//!   `MTVV = max_t sqrt((1/τ) ∫_{t−τ}^{t} y² dt)` with τ = 1 s, as a linear (rectangular)
//!   running average over the last `round(τ/h)` samples, not the exponential one the
//!   standard also allows.
//!
//! The crest factor is `peak/rms` and SEAT a ratio of two rms values (see `expr`).

/// `max |y|` over the samples (0 before the first).
#[derive(Clone, Copy, Debug, Default)]
pub struct Peak {
    peak: f64,
}

impl Peak {
    #[inline]
    pub fn push(&mut self, y: f64) {
        self.peak = self.peak.max(y.abs());
    }

    /// [`Peak::push`] of every value in turn.
    pub fn extend(&mut self, ys: impl IntoIterator<Item = f64>) {
        self.peak = max_abs(self.peak, ys);
    }

    pub fn value(&self) -> f64 {
        self.peak
    }
}

/// `max(start, max |y|)` as [`Peak::push`] takes it (`f64::max`, which passes over NaN),
/// for a `start` that is not NaN. Four running maxima, then the largest: over values with no
/// sign (|y|) and without NaN, `max` does not depend on the order, so the result is the
/// same bits as one after the other, in a quarter of the time (each comparison waits for the
/// one before).
pub fn max_abs(start: f64, ys: impl IntoIterator<Item = f64>) -> f64 {
    // `a > m` is false for a NaN `a`, which is passed over, as by `f64::max`.
    let up = |m: &mut f64, y: f64| {
        let a = y.abs();
        if a > *m {
            *m = a;
        }
    };
    let mut m = [start; 4];
    let mut ys = ys.into_iter();
    'all: loop {
        for m in &mut m {
            let Some(y) = ys.next() else { break 'all };
            up(m, y);
        }
    }
    let [a, b, c, d] = m;
    a.max(b).max(c.max(d))
}

/// `∫ y^p dt` (p = 2 or 4) over the samples by the trapezoidal rule.
#[derive(Clone, Copy, Debug)]
pub struct Integral {
    power: i32,
    sum: f64,
    first: f64,
    last: f64,
    n: usize,
}

impl Integral {
    /// `power` 2 (for rms) or 4 (for VDV).
    pub fn new(power: i32) -> Integral {
        Integral {
            power,
            sum: 0.0,
            first: 0.0,
            last: 0.0,
            n: 0,
        }
    }

    #[inline]
    pub fn push(&mut self, y: f64) {
        let y2 = y * y;
        let v = if self.power == 4 { y2 * y2 } else { y2 };
        if self.n == 0 {
            self.first = v;
        }
        self.last = v;
        self.sum += v;
        self.n += 1;
    }

    /// [`Integral::push`] of every value in turn, on a copy held in registers (through
    /// `&mut self` each sample would store and load the sum).
    pub fn extend(&mut self, ys: impl IntoIterator<Item = f64>) {
        let mut s = *self;
        ys.into_iter().for_each(|y| s.push(y));
        *self = s;
    }

    /// `Σ' y^p`, the trapezoidal sum (half weight at both ends), in units of `h`.
    fn trapezoid(&self) -> f64 {
        self.sum - 0.5 * (self.first + self.last)
    }

    /// `sqrt((1/T) ∫ y² dt)` with `T = (n − 1) h`; a single sample is its own rms.
    pub fn rms(&self) -> f64 {
        match self.n {
            0 => 0.0,
            1 => self.first.sqrt(),
            n => (self.trapezoid().max(0.0) / (n - 1) as f64).sqrt(),
        }
    }

    /// `(∫ y⁴ dt)^(1/4)` at step `h` (s).
    pub fn vdv(&self, h: f64) -> f64 {
        (h * self.trapezoid().max(0.0)).powf(0.25)
    }
}

/// The largest running rms over windows of `n` samples (the signal taken as 0 before the
/// first sample, so windows shorter than `n` at the start never exceed the first full one).
#[derive(Clone, Debug)]
pub struct RunningRms {
    squares: Vec<f64>,
    pos: usize,
    sum: f64,
    max_mean: f64,
}

impl RunningRms {
    /// A window of `n ≥ 1` samples.
    pub fn new(n: usize) -> RunningRms {
        RunningRms {
            squares: vec![0.0; n.max(1)],
            pos: 0,
            sum: 0.0,
            max_mean: 0.0,
        }
    }

    /// The samples a window of `tau` seconds holds at step `h`.
    pub fn window_samples(tau: f64, h: f64) -> usize {
        ((tau / h).round() as usize).max(1)
    }

    #[inline]
    pub fn push(&mut self, y: f64) {
        let y2 = y * y;
        self.sum += y2 - self.squares[self.pos];
        self.squares[self.pos] = y2;
        self.pos += 1;
        if self.pos == self.squares.len() {
            self.pos = 0;
            // Once per window, the sum afresh: no drift from adding and subtracting.
            self.sum = self.squares.iter().sum();
        }
        self.max_mean = self.max_mean.max(self.sum / self.squares.len() as f64);
    }

    pub fn value(&self) -> f64 {
        self.max_mean.max(0.0).sqrt()
    }
}
