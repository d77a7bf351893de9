//! The `road:` floor: a random road profile after ISO 8608 ([`iso8608`], which holds the
//! spectrum, the classes and the method), with one harmonic in every bin of width [`DN`] =
//! 0.001 cycles/m (2819 over the band, so the profile does not repeat every `1/DN` = 1 km as it
//! would on a fixed grid), evaluated directly ([`Road::at`]) or by turning phasors
//! ([`Road::sample`]); the velocity and acceleration are the harmonics' exact time derivatives.

use iso8608::{band_power, Harmonic};
pub use iso8608::{class_gd, CLASSES, N0, N_HI, N_LO, W};
use std::f64::consts::PI;

/// Width of the bins, one harmonic each (cycles/m).
pub const DN: f64 = 0.001;

/// One seeded road profile, driven at a constant speed. Serialises as what defines it; the
/// harmonics are drawn again from the seed.
#[derive(Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "RoadSpec", try_from = "RoadSpec")]
pub struct Road {
    /// `Gd(n0)`, m³.
    pub gd0: f64,
    /// The ISO 8608 class it was given by, if any.
    pub class: Option<char>,
    /// Vehicle speed (m/s).
    pub speed: f64,
    pub seed: u64,
    harmonics: Vec<Harmonic>,
    /// `Σ A_i cos φ_i`: the height at `s = 0` before the offset (m).
    z0: f64,
}

impl std::fmt::Debug for Road {
    /// What defines it; the harmonics follow from these.
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.debug_struct("Road")
            .field("gd0", &self.gd0)
            .field("class", &self.class)
            .field("speed", &self.speed)
            .field("seed", &self.seed)
            .finish_non_exhaustive()
    }
}

/// What defines a [`Road`].
#[derive(serde::Serialize, serde::Deserialize)]
struct RoadSpec {
    gd0: f64,
    class: Option<char>,
    speed: f64,
    seed: u64,
}

impl From<Road> for RoadSpec {
    fn from(r: Road) -> RoadSpec {
        RoadSpec {
            gd0: r.gd0,
            class: r.class,
            speed: r.speed,
            seed: r.seed,
        }
    }
}

impl TryFrom<RoadSpec> for Road {
    type Error = RoadError;
    fn try_from(s: RoadSpec) -> Result<Road, RoadError> {
        Road::new(s.gd0, s.class, s.speed, s.seed)
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RoadError {
    #[error("Gd(n0) = {0} m³: expected a finite value > 0 (class C is 256e-6)")]
    Gd(f64),
    #[error("speed = {0} m/s: expected a finite speed > 0")]
    Speed(f64),
}

impl Road {
    /// A road of `Gd(n0) = gd0` (m³) at `speed` (m/s), drawn from `seed`.
    pub fn new(gd0: f64, class: Option<char>, speed: f64, seed: u64) -> Result<Road, RoadError> {
        if !(gd0.is_finite() && gd0 > 0.0) {
            return Err(RoadError::Gd(gd0));
        }
        if !(speed.is_finite() && speed > 0.0) {
            return Err(RoadError::Speed(speed));
        }
        let harmonics = iso8608::harmonics(gd0, seed, iso8608::linear_bins(DN));
        let z0 = iso8608::offset(&harmonics);
        Ok(Road {
            gd0,
            class: class.map(|c| c.to_ascii_uppercase()),
            speed,
            seed,
            harmonics,
            z0,
        })
    }

    /// The target one-sided PSD `Gd(n)` (m³) at `n` cycles/m: zero outside the band.
    pub fn psd(&self, n: f64) -> f64 {
        iso8608::psd(self.gd0, n)
    }

    /// The profile's variance, `∫ Gd dn` over the band (m²).
    pub fn variance(&self) -> f64 {
        band_power(self.gd0, N_LO, N_HI)
    }

    /// The highest temporal frequency in the floor motion, `V·N_HI` (Hz).
    pub fn max_frequency(&self) -> f64 {
        self.speed * N_HI
    }

    /// Height `z(s)` (m) at distance `s` (m).
    pub fn height(&self, s: f64) -> f64 {
        self.harmonics
            .iter()
            .map(|h| h.amp * (2.0 * PI * h.n * s + h.phase).cos())
            .sum::<f64>()
            - self.z0
    }

    /// Displacement (m), velocity (m/s) and acceleration (m/s²) at time `t` (s), directly.
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let (mut x, mut v, mut a) = (-self.z0, 0.0, 0.0);
        for h in &self.harmonics {
            let w = 2.0 * PI * h.n * self.speed;
            let (s, c) = (w * t + h.phase).sin_cos();
            x += h.amp * c;
            v -= h.amp * w * s;
            a -= h.amp * w * w * c;
        }
        (x, v, a)
    }

    /// [`Road::at`] at `t_k = k·h`, `k = 0..=n`: each harmonic's phasor is turned by `ωh` a
    /// step (re-computed exactly every 1024 steps, so rounding cannot build up), which costs
    /// a few multiplications where `at` costs a sine and a cosine.
    pub fn sample(&self, h: f64, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        const RESYNC: usize = 1024;
        let (mut x, mut v, mut a) = (vec![-self.z0; n + 1], vec![0.0; n + 1], vec![0.0; n + 1]);
        for hm in &self.harmonics {
            let w = 2.0 * PI * hm.n * self.speed;
            let (sd, cd) = (w * h).sin_cos();
            let (av, aa) = (hm.amp * w, hm.amp * w * w);
            let (mut s, mut c) = (0.0, 0.0);
            for k in 0..=n {
                if k % RESYNC == 0 {
                    (s, c) = (w * (k as f64 * h) + hm.phase).sin_cos();
                } else {
                    (s, c) = (s * cd + c * sd, c * cd - s * sd);
                }
                x[k] += hm.amp * c;
                v[k] -= av * s;
                a[k] -= aa * c;
            }
        }
        (x, v, a)
    }

    /// What it is, with its numbers.
    pub fn describe(&self) -> String {
        let class = match self.class {
            Some(c) => format!("class {c}, "),
            None => String::new(),
        };
        format!(
            "road: ISO 8608 {class}Gd(n0) = {:e} m³ (n0 = {N0} cycles/m, w = {W}), {N_LO}..{N_HI} cycles/m, \
             {} harmonics with random phases, seed {}, at {} m/s (rms height {:.4} m)",
            self.gd0,
            self.harmonics.len(),
            self.seed,
            self.speed,
            self.variance().sqrt()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The harmonics' power and bins are `iso8608`'s tests; here, that the floor has one in
    /// every bin of width `DN`.
    #[test]
    fn one_harmonic_per_bin_of_width_dn() {
        let r = Road::new(256e-6, Some('C'), 20.0, 3).unwrap();
        assert_eq!(r.harmonics.len(), 2819);
        assert_eq!(
            r.harmonics,
            iso8608::harmonics(256e-6, 3, iso8608::linear_bins(DN))
        );
        assert!((r.variance() - band_power(256e-6, N_LO, N_HI)).abs() < 1e-18);
    }

    #[test]
    fn starts_at_zero_and_the_derivatives_are_the_profiles() {
        let r = Road::new(1024e-6, None, 15.0, 11).unwrap();
        assert!(r.at(0.0).0.abs() < 1e-15);
        assert!(r.height(0.0).abs() < 1e-15);
        let e = 1e-5;
        for t in [0.3, 1.7, 4.2] {
            let (x, v, a) = r.at(t);
            assert!((x - r.height(15.0 * t)).abs() < 1e-14);
            let (xm, vm, _) = r.at(t - e);
            let (xp, vp, _) = r.at(t + e);
            let dv = (xp - xm) / (2.0 * e);
            let da = (vp - vm) / (2.0 * e);
            assert!((dv - v).abs() < 1e-6 * v.abs().max(0.1), "{dv} {v}");
            assert!((da - a).abs() < 1e-5 * a.abs().max(1.0), "{da} {a}");
        }
    }

    #[test]
    fn sampling_by_turning_phasors_matches_direct_evaluation() {
        let r = Road::new(64e-6, Some('b'), 25.0, 5).unwrap();
        assert_eq!(r.class, Some('B'));
        let (h, n) = (1e-3, 3000);
        let (x, v, a) = r.sample(h, n);
        let (sx, sv, sa) = (r.variance().sqrt(), 1.0, 100.0);
        for k in [0, 1, 1023, 1024, 1025, 2999, 3000] {
            let (xe, ve, ae) = r.at(k as f64 * h);
            assert!((x[k] - xe).abs() < 1e-12 * sx, "x[{k}]");
            assert!((v[k] - ve).abs() < 1e-11 * sv, "v[{k}]");
            assert!((a[k] - ae).abs() < 1e-9 * sa, "a[{k}]");
        }
    }

    #[test]
    fn seeds_and_classes() {
        let a = Road::new(256e-6, None, 20.0, 1).unwrap();
        assert_eq!(a, Road::new(256e-6, None, 20.0, 1).unwrap());
        assert_ne!(a.at(1.0), Road::new(256e-6, None, 20.0, 2).unwrap().at(1.0));
        assert_eq!(class_gd('c'), Some(256e-6));
        assert_eq!(class_gd('H'), Some(262144e-6));
        assert_eq!(class_gd('I'), None);
        assert_eq!(Road::new(-1.0, None, 20.0, 1), Err(RoadError::Gd(-1.0)));
        assert_eq!(Road::new(1e-6, None, 0.0, 1), Err(RoadError::Speed(0.0)));
    }
}
