//! The vehicle's road spectrum, measured: long profiles sampled as the FMU evaluates them,
//! from several seeds, against ISO 8608's one-sided `Gd(n) = Gd(n0) (n/n0)^-2` in octave bands
//! from 0.011 to 2.83 cycles/m (`iso8608::testing`: Welch's method, Hann windows, half
//! overlap).

use iso8608::testing::check_spectrum;
use vehicle::road::Road;

#[test]
fn the_psd_averaged_over_seeds_is_iso_8608s_within_1_db_in_octave_bands() {
    // Class D at 25 m/s, a sample every 4 ms (0.1 m), 4096 m a seed; segments of 819.2 m.
    let (gd0, speed, h, length, m) = (1024e-6, 25.0, 0.004, 4096.0, 8192);
    let n = (length / (speed * h)) as usize;
    let profiles: Vec<Vec<f64>> = [2u64, 5, 11, 17]
        .iter()
        .map(|&seed| {
            let road = Road::new(gd0, speed, seed).unwrap();
            (0..=n).map(|k| road.height(k as f64 * h)).collect()
        })
        .collect();
    check_spectrum(&profiles, speed * h, m, gd0, 0.1);
}
