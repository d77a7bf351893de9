//! The vehicle's own random road after ISO 8608 ([`iso8608`], which holds the spectrum, the
//! classes and the method), with [`BINS`] harmonics in bins of equal width in `log n` (64 to an
//! octave: the same relative resolution at every wavelength, with few harmonics, because the
//! FMU evaluates the road at every step). Pure: nothing here knows about FMI.
//!
//! **Evaluation.** The FMU needs the height at every communication point. Rather than a cosine
//! per harmonic a step, it turns each harmonic's phasor by the step's angle ([`Road::advance`],
//! a complex multiplication) and recomputes the phasors from the time every [`RESYNC`] steps;
//! the heights then agree with [`Road::height`] to 1e-10 of the road's rms (tested; most of that
//! is the rounding of the direct evaluation's own argument `ω t + φ`).
//!
//! **Once per instance.** The heights depend only on the road (class, speed, seed) and the
//! step, so an instance records them on its first run ([`Tape`]) and reads them back on every
//! run after `fmi2Reset`: the same bits as turning the phasors again, at the cost of a load a
//! step. A tape holds at most [`TAPE_MAX`] heights (8 bytes each; see [`Tape::bytes`]).

pub use iso8608::{band_power, CLASSES, N0, N_HI, N_LO};
use std::f64::consts::PI;

/// Harmonics: 64 per octave over the 8.0 octaves of the band.
pub const BINS: usize = 512;

/// One seeded road driven at a constant speed.
#[derive(Clone, Debug, PartialEq)]
pub struct Road {
    /// `Gd(n0)` (m³), speed (m/s), seed.
    pub gd0: f64,
    pub speed: f64,
    pub seed: u64,
    /// Per harmonic: amplitude (m), temporal angular frequency `2π n V` (rad/s), phase (rad).
    amp: Vec<f64>,
    omega: Vec<f64>,
    phase: Vec<f64>,
    /// Spatial frequencies (cycles/m).
    n: Vec<f64>,
    /// `Σ A_i cos φ_i`, the height at `s = 0` before the offset (m).
    z0: f64,
}

impl Road {
    /// A road of `Gd(n0) = gd0` (m³, finite, > 0) at `speed` (m/s, finite, > 0) from `seed`.
    /// The caller (the FMU) has checked the ranges; out-of-range values give `None`.
    pub fn new(gd0: f64, speed: f64, seed: u64) -> Option<Road> {
        if !(gd0.is_finite() && gd0 > 0.0 && speed.is_finite() && speed > 0.0) {
            return None;
        }
        let harmonics = iso8608::harmonics(gd0, seed, iso8608::log_bins(BINS));
        Some(Road {
            gd0,
            speed,
            seed,
            amp: harmonics.iter().map(|h| h.amp).collect(),
            omega: harmonics.iter().map(|h| 2.0 * PI * h.n * speed).collect(),
            phase: harmonics.iter().map(|h| h.phase).collect(),
            n: harmonics.iter().map(|h| h.n).collect(),
            z0: iso8608::offset(&harmonics),
        })
    }

    /// Height (m) at time `t` (s) from the start, distance `V t`.
    pub fn height(&self, t: f64) -> f64 {
        let mut z = 0.0;
        for ((a, w), p) in self.amp.iter().zip(&self.omega).zip(&self.phase) {
            z += a * (w * t + p).cos();
        }
        z - self.z0
    }

    /// Velocity (m/s) at time `t`: the harmonics' exact derivative.
    pub fn velocity(&self, t: f64) -> f64 {
        let mut v = 0.0;
        for ((a, w), p) in self.amp.iter().zip(&self.omega).zip(&self.phase) {
            v -= a * w * (w * t + p).sin();
        }
        v
    }

    /// The profile's variance `∫ Gd dn` over the band (m²).
    pub fn variance(&self) -> f64 {
        band_power(self.gd0, N_LO, N_HI)
    }

    /// The highest temporal frequency in the road, `V·N_HI` (Hz).
    pub fn max_frequency(&self) -> f64 {
        self.speed * N_HI
    }

    /// `(n_i, A_i, φ_i)`: spatial frequency (cycles/m), amplitude (m), phase (rad).
    pub fn harmonics(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        self.n
            .iter()
            .zip(&self.amp)
            .zip(&self.phase)
            .map(|((n, a), p)| (*n, *a, *p))
    }
}

/// Steps after which [`Road::advance`] recomputes the phasors from the time instead of turning
/// them, so that rounding cannot build up (turning costs a few multiplications where a fresh
/// phasor costs a sine and a cosine).
pub const RESYNC: u32 = 1000;

/// Each harmonic's phasor `(cos θ_i, sin θ_i)`, `θ_i = 2π n_i V t + φ_i`, at one time, and the
/// steps since it was last computed from the time.
#[derive(Clone, Debug, PartialEq)]
pub struct Phasors {
    pub cos: Vec<f64>,
    pub sin: Vec<f64>,
    pub steps: u32,
}

/// The turn of every phasor over a step `h`: `(cos ω_i h, sin ω_i h)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Turn {
    pub h: f64,
    cos: Vec<f64>,
    sin: Vec<f64>,
}

impl Road {
    /// The phasors at time `t`, from the time.
    pub fn phasors(&self, t: f64) -> Phasors {
        let mut p = Phasors {
            cos: vec![0.0; BINS],
            sin: vec![0.0; BINS],
            steps: 0,
        };
        self.sync(t, &mut p);
        p
    }

    fn sync(&self, t: f64, p: &mut Phasors) {
        for (((c, s), w), ph) in p
            .cos
            .iter_mut()
            .zip(&mut p.sin)
            .zip(&self.omega)
            .zip(&self.phase)
        {
            (*s, *c) = (w * t + ph).sin_cos();
        }
        p.steps = 0;
    }

    /// The turn over a step `h` (s).
    pub fn turn(&self, h: f64) -> Turn {
        let (sin, cos) = self.omega.iter().map(|w| (w * h).sin_cos()).unzip();
        Turn { h, cos, sin }
    }

    /// `next` = `p` turned by `turn` (to time `t1`), or recomputed at `t1` every [`RESYNC`]
    /// steps. Only multiplications and additions in a fixed order between resyncs, so the
    /// same steps give the same bits on every machine.
    pub fn advance(&self, p: &Phasors, turn: &Turn, t1: f64, next: &mut Phasors) {
        if p.steps + 1 >= RESYNC || p.cos.len() != BINS || turn.cos.len() != BINS {
            next.cos.resize(BINS, 0.0);
            next.sin.resize(BINS, 0.0);
            self.sync(t1, next);
            return;
        }
        let rows = next
            .cos
            .iter_mut()
            .zip(&mut next.sin)
            .zip(p.cos.iter().zip(&p.sin));
        for (((nc, ns), (c, s)), (tc, ts)) in rows.zip(turn.cos.iter().zip(&turn.sin)) {
            *nc = c * tc - s * ts;
            *ns = s * tc + c * ts;
        }
        next.steps = p.steps + 1;
    }

    /// The height (m) the phasors give: `Σ A_i cos θ_i − z0`, the same sum as [`Road::height`].
    pub fn height_of(&self, p: &Phasors) -> f64 {
        let mut z = 0.0;
        for (a, c) in self.amp.iter().zip(&p.cos) {
            z += a * c;
        }
        z - self.z0
    }
}

/// The most heights a [`Tape`] holds: 2²⁰ (8 MiB), over 17 minutes at 1 ms. Past it the
/// phasors are turned as without a tape.
pub const TAPE_MAX: usize = 1 << 20;

/// The heights of one road at the communication points `t_k` of a run from `t = 0` in steps
/// of `h`, as [`Road::advance`] and [`Road::height_of`] made them (`t_k` the running sum of
/// the steps, as the model keeps its time), and the times at which the phasors were
/// recomputed, from which [`Road::replay`] rebuilds the phasors at any recorded point.
#[derive(Clone, Debug, PartialEq)]
pub struct Tape {
    /// The step (s).
    pub h: f64,
    /// `heights[k]`: the height (m) at `t_k`; `heights[0]` at `t = 0`.
    heights: Vec<f64>,
    /// `resyncs[j]`: `t_k` (s) at `k = (j + 1)·RESYNC`.
    resyncs: Vec<f64>,
}

impl Tape {
    /// A tape for steps of `h` (s) holding the height at `t = 0`.
    pub fn new(h: f64, z0: f64) -> Tape {
        Tape {
            h,
            heights: vec![z0],
            resyncs: vec![],
        }
    }

    /// The height at point `k`, if recorded.
    #[inline]
    pub fn height(&self, k: usize) -> Option<f64> {
        self.heights.get(k).copied()
    }

    pub fn len(&self) -> usize {
        self.heights.len()
    }

    pub fn is_empty(&self) -> bool {
        self.heights.is_empty()
    }

    /// Whether point `k` would be recorded now: the next one, and room for it.
    pub fn wants(&self, k: usize) -> bool {
        k == self.heights.len() && k < TAPE_MAX
    }

    /// Records height `z` (m) at point `k` reached at time `t` (s), when [`Tape::wants`] it.
    pub fn record(&mut self, k: usize, z: f64, t: f64) {
        if !self.wants(k) {
            return;
        }
        self.heights.push(z);
        if k.is_multiple_of(RESYNC as usize) {
            self.resyncs.push(t);
        }
    }

    /// Gives back the room reserved beyond what is recorded.
    pub fn shrink(&mut self) {
        self.heights.shrink_to_fit();
        self.resyncs.shrink_to_fit();
    }

    /// The memory the tape holds (bytes): 8 a height and 8 a resync.
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<Tape>() + 8 * (self.heights.capacity() + self.resyncs.capacity())
    }
}

impl Road {
    /// Into `out`, the phasors at recorded point `k` of `tape` bit for bit as turning them
    /// from `t = 0` by `turn` (the turn over `tape.h`) made them: recomputed at the last
    /// resync before `k`, then turned the steps since (fewer than [`RESYNC`]).
    pub fn replay(&self, tape: &Tape, k: usize, turn: &Turn, out: &mut Phasors) {
        let steps = k % RESYNC as usize;
        let r = k - steps;
        let t = if r == 0 {
            0.0
        } else {
            tape.resyncs[r / RESYNC as usize - 1]
        };
        out.cos.resize(BINS, 0.0);
        out.sin.resize(BINS, 0.0);
        self.sync(t, out);
        for _ in 0..steps {
            for (((c, s), tc), ts) in out
                .cos
                .iter_mut()
                .zip(&mut out.sin)
                .zip(&turn.cos)
                .zip(&turn.sin)
            {
                (*c, *s) = (*c * tc - *s * ts, *s * tc + *c * ts);
            }
        }
        out.steps = steps as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The harmonics' power and bins are `iso8608`'s tests; here, that the road holds them,
    /// one per logarithmic bin, and starts at 0.
    #[test]
    fn the_road_holds_iso8608s_harmonics_in_log_bins() {
        let r = Road::new(256e-6, 20.0, 3).unwrap();
        let want = iso8608::harmonics(256e-6, 3, iso8608::log_bins(BINS));
        assert_eq!(r.harmonics().count(), BINS);
        for ((n, a, p), h) in r.harmonics().zip(&want) {
            assert_eq!((n, a, p), (h.n, h.amp, h.phase));
        }
        assert!((r.variance() - band_power(256e-6, N_LO, N_HI)).abs() < 1e-18);
        assert!(r.height(0.0).abs() < 1e-15);
    }

    /// Turning the phasors step by step gives the heights the harmonics give from the time,
    /// to rounding, over many resyncs and for steps of two sizes; a resync is exact.
    #[test]
    fn turned_phasors_follow_the_harmonics() {
        let r = Road::new(4096e-6, 31.0, 12).unwrap();
        let rms = r.variance().sqrt();
        let (a, b) = (r.turn(1e-3), r.turn(2.5e-4));
        let mut p = r.phasors(0.0);
        let mut next = p.clone();
        assert_eq!(r.height_of(&p), r.height(0.0));
        let mut t = 0.0;
        let mut worst: f64 = 0.0;
        for k in 0..5000 {
            let turn = if k % 7 == 3 { &b } else { &a };
            t += turn.h;
            r.advance(&p, turn, t, &mut next);
            std::mem::swap(&mut p, &mut next);
            worst = worst.max((r.height_of(&p) - r.height(t)).abs());
            if p.steps == 0 {
                assert_eq!(r.height_of(&p).to_bits(), r.height(t).to_bits(), "{k}");
            }
        }
        assert!(worst < 1e-10 * rms, "{worst:e} of rms {rms:e}");
        assert!(worst > 0.0, "the turns were not used");
    }

    /// A tape records what the turned phasors gave, and a replay at any recorded point gives
    /// the phasors the run had there, bit for bit, on both sides of the resyncs.
    #[test]
    fn a_replay_rebuilds_the_phasors_of_the_run() {
        let r = Road::new(1024e-6, 17.0, 5).unwrap();
        let h = 1e-3;
        let turn = r.turn(h);
        let mut p = r.phasors(0.0);
        let mut next = p.clone();
        let mut tape = Tape::new(h, r.height_of(&p));
        let mut runs = vec![p.clone()];
        let mut t = 0.0;
        for k in 1..=2600 {
            t += h;
            r.advance(&p, &turn, t, &mut next);
            std::mem::swap(&mut p, &mut next);
            tape.record(k, r.height_of(&p), t);
            runs.push(p.clone());
        }
        assert_eq!(tape.len(), 2601);
        let mut out = r.phasors(1.0);
        for k in [0, 1, 2, 999, 1000, 1001, 1999, 2000, 2001, 2600] {
            r.replay(&tape, k, &turn, &mut out);
            assert_eq!(out, runs[k], "{k}");
            assert_eq!(
                tape.height(k).unwrap().to_bits(),
                r.height_of(&runs[k]).to_bits()
            );
        }
        tape.record(5000, 1.0, 5.0);
        assert_eq!(tape.len(), 2601, "only the next point is recorded");
        assert!(tape.bytes() >= 8 * 2601 && tape.bytes() < 8 * 2601 * 2 + 200);
    }

    #[test]
    fn the_velocity_is_the_heights_derivative() {
        let r = Road::new(1024e-6, 13.0, 9).unwrap();
        for t in [0.1, 1.7, 8.3] {
            let d = 1e-6;
            let fd = (r.height(t + d) - r.height(t - d)) / (2.0 * d);
            assert!((fd - r.velocity(t)).abs() < 1e-6 * r.velocity(t).abs().max(1e-3));
        }
    }

    #[test]
    fn the_seed_decides_the_road_and_gd_scales_it() {
        let (a, b) = (
            Road::new(256e-6, 20.0, 7).unwrap(),
            Road::new(1024e-6, 20.0, 7).unwrap(),
        );
        let c = Road::new(256e-6, 20.0, 8).unwrap();
        for t in [0.3, 2.0, 9.9] {
            assert!((b.height(t) - 2.0 * a.height(t)).abs() < 1e-12);
            assert_ne!(a.height(t), c.height(t));
        }
        assert_eq!(a, Road::new(256e-6, 20.0, 7).unwrap());
        assert!(Road::new(0.0, 20.0, 1).is_none());
        assert!(Road::new(256e-6, f64::NAN, 1).is_none());
    }
}
