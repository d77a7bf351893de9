//! The random road's spectrum, measured here: long profiles, as the optimiser samples them,
//! from several seeds, against ISO 8608's one-sided `Gd(n) = Gd(n0) (n/n0)^-2` in octave
//! bands from 0.011 to 2.83 cycles/m (`iso8608::testing`: Welch's method, Hann windows, half
//! overlap).

use iso8608::testing::check_spectrum;
use optimiser::excitation::{Excitation, Floor};

#[test]
fn the_psd_averaged_over_seeds_is_iso_8608s_within_1_db_in_octave_bands() {
    // Class C at 20 m/s sampled every 5 ms: a sample every 0.1 m (the spatial Nyquist
    // frequency is 5 cycles/m), 2048 m a seed; segments of 8192 samples (819.2 m).
    let (speed, h, length, m) = (20.0, 0.005, 2048.0, 8192);
    let n = (length / (speed * h)) as usize;
    let mut gd0 = 0.0;
    let profiles: Vec<Vec<f64>> = (1..=3u64)
        .map(|seed| {
            let spec = format!("road:class=C,speed={speed},seed={seed}");
            let e = Excitation::parse(&spec).unwrap();
            let Excitation::Road(r) = &e else { panic!() };
            gd0 = r.gd0;
            let floor = Floor::sample(&e, n as f64 * h, h).unwrap();
            assert_eq!(floor.x.len(), n + 1);
            floor.x
        })
        .collect();
    check_spectrum(&profiles, speed * h, m, gd0, 0.05);
}

#[test]
fn classes_scale_the_profile_and_the_seed_changes_it() {
    let floor = |spec: &str| Floor::sample(&Excitation::parse(spec).unwrap(), 2.0, 0.001).unwrap();
    let (c, d) = (floor("road:class=C,seed=7"), floor("road:class=D,seed=7"));
    // Class D has four times class C's Gd(n0): the same harmonics, twice the amplitude.
    for k in [1, 500, 2000] {
        assert!((d.x[k] - 2.0 * c.x[k]).abs() < 1e-12, "{k}");
        assert!((d.v[k] - 2.0 * c.v[k]).abs() < 1e-10, "{k}");
        assert!((d.a[k] - 2.0 * c.a[k]).abs() < 1e-7, "{k}");
    }
    let g = floor("road:gd=256e-6,seed=7");
    assert_eq!(g.x, c.x);
    let other = floor("road:class=C,seed=8");
    assert_ne!(other.x[1000], c.x[1000]);
    assert!(c.x[0].abs() < 1e-15);
}
