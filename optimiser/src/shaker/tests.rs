//! The frequency floors against their formulas: derivatives by central differences, the start
//! at rest, the noise's power in every bin (orthogonality over its period), the limits.

use super::*;
use crate::excitation::{Excitation, Floor};

fn derivatives_hold(name: &str, at: impl Fn(f64) -> (f64, f64, f64), ts: &[f64]) {
    let e = 1e-6;
    for &t in ts {
        let (x, v, a) = at(t);
        let (xm, vm, _) = at(t - e);
        let (xp, vp, _) = at(t + e);
        let dv = (xp - xm) / (2.0 * e);
        let da = (vp - vm) / (2.0 * e);
        assert!(
            (dv - v).abs() < 1e-6 * v.abs().max(x.abs()).max(1e-3),
            "{name} v at {t}: {dv} {v}"
        );
        assert!(
            (da - a).abs() < 1e-5 * a.abs().max(v.abs()).max(1e-2),
            "{name} a at {t}: {da} {a}"
        );
    }
}

#[test]
fn sines_sweeps_and_their_derivatives() {
    let ts = [0.013, 0.4, 1.1, 2.71, 7.9];
    for spec in [
        "sine:f=3.7,a=0.004",
        "sine:f=2.2,acc=1.5,ramp=1.3",
        "sweep:f0=0.5,f1=20,rate=60,a=0.002",
        "sweep:f0=0.7,f1=9,rate=45,acc=2,ramp=0.5",
    ] {
        let e = Excitation::parse(spec).unwrap();
        derivatives_hold(spec, |t| e.at(t).unwrap(), &ts);
    }
    // sine: x = X sin(2πft), with X = acc/ω² for an acceleration amplitude.
    let s = Excitation::parse("sine:f=2,acc=3").unwrap();
    let w = 4.0 * PI;
    let (x, v, a) = s.at(0.1).unwrap();
    assert!((x - 3.0 / (w * w) * (w * 0.1).sin()).abs() < 1e-15);
    assert!((a + 3.0 * (w * 0.1).sin()).abs() < 1e-12);
    assert!((v - 3.0 / w * (w * 0.1).cos()).abs() < 1e-14);
    // At rest at t = 0 only if asked.
    assert!(s.at(0.0).unwrap().1 > 0.1);
    let r = Excitation::parse("sine:f=2,acc=3,ramp=0.5").unwrap();
    assert_eq!(r.at(0.0).unwrap(), (0.0, 0.0, 0.0));
    assert_eq!(r.at(0.7).unwrap(), s.at(0.7).unwrap());
    // sweep: 1 octave a second from 1 Hz: 2 Hz at 1 s, f1 = 8 Hz reached at 3 s.
    let Excitation::Sweep(sw) = Excitation::parse("sweep:f0=1,f1=8,rate=60,a=0.01").unwrap() else {
        panic!()
    };
    assert!((sw.frequency(1.0) - 2.0).abs() < 1e-12 && (sw.t1() - 3.0).abs() < 1e-12);
    assert_eq!(sw.frequency(10.0), 8.0);
    // The phase is ∫ 2πf dt: the zero crossings of x are half periods of the local frequency.
    let (x1, _, _) = sw.at(3.0);
    let phase = 2.0 * PI * (8.0 - 1.0) / LN_2; // 2π f0 (2^(rt) − 1)/(r ln 2) at t = 3
    assert!((x1 - 0.01 * phase.sin()).abs() < 1e-12, "{x1}");
    // acc=: the acceleration's amplitude is acc to O(r ln2/ω).
    let Excitation::Sweep(sa) = Excitation::parse("sweep:f0=2,f1=16,rate=30,acc=1").unwrap() else {
        panic!()
    };
    let peak = (0..20_000)
        .map(|i| sa.at(1.0 + i as f64 * 1e-4).2.abs())
        .fold(0.0, f64::max);
    assert!((peak - 1.0).abs() < 0.05, "{peak}");
}

#[test]
fn noise_has_its_psd_in_every_bin_and_exact_integrals() {
    let e = Excitation::parse("noise:f0=0.5,f1=20,rms=1.2,seed=4").unwrap();
    let (h, stop) = (1e-3, 20.0);
    let f = Floor::sample(&e, stop, h).unwrap();
    let n = f.steps();
    // Over its period, mean(a²) = Σ A_k²/2 = G·(number of harmonics)/T exactly.
    let g = 1.2 * 1.2 / 19.5;
    let harmonics = (0.5 * stop) as usize..=(20.0 * stop) as usize;
    let power = g * harmonics.count() as f64 / stop;
    let ms = f.a[..n].iter().map(|a| a * a).sum::<f64>() / n as f64;
    assert!((ms / power - 1.0).abs() < 1e-10, "{ms} {power}");
    assert_eq!(f.a[0], f.a[n]);
    // v and x are its integrals: central differences agree to O((ωh)²).
    for k in [1, 777, 5000, 19_998] {
        let dv = (f.v[k + 1] - f.v[k - 1]) / (2.0 * h);
        let dx = (f.x[k + 1] - f.x[k - 1]) / (2.0 * h);
        assert!((dv - f.a[k]).abs() < 3e-3 * 1.2, "a[{k}] {dv} {}", f.a[k]);
        assert!((dx - f.v[k]).abs() < 3e-3 * f.v.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    }
    // Seeded: the same seed, the same floor; another, another.
    let again = Floor::sample(&e, stop, h).unwrap();
    assert_eq!(again.a, f.a);
    let other = Floor::sample(
        &Excitation::parse("noise:f0=0.5,f1=20,rms=1.2,seed=5").unwrap(),
        stop,
        h,
    )
    .unwrap();
    assert_ne!(other.a, f.a);
    // Started at rest when asked.
    let r = Floor::sample(
        &Excitation::parse("noise:f0=0.5,f1=20,psd=0.1,ramp=1").unwrap(),
        5.0,
        h,
    )
    .unwrap();
    assert_eq!((r.x[0], r.v[0], r.a[0]), (0.0, 0.0, 0.0));
    assert_eq!(r.excited, Some(Excited::Band { f0: 0.5, f1: 20.0 }));
}

#[test]
fn a_psd_table_is_read_and_interpolated_in_log_log() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("seat-class.csv");
    std::fs::write(&p, "frequency,psd\n1,0.01\n4,0.16\n10,0.16\n").unwrap();
    let e = Excitation::parse(&format!("noise:psd={},seed=2", p.display())).unwrap();
    let Excitation::Noise(n) = &e else { panic!() };
    assert_eq!((n.f0, n.f1), (1.0, 10.0));
    // A slope of 2 in log-log from 1 to 4 Hz: G(2) = 0.01·2² = 0.04.
    assert!((n.psd(2.0) - 0.04).abs() < 1e-15);
    assert!((n.psd(7.0) - 0.16).abs() < 1e-15);
    assert_eq!(n.psd(0.5), 0.0);
    std::fs::write(&p, "frequency,psd\n1,0.01\n1,0.16\n").unwrap();
    let msg = Excitation::parse(&format!("noise:psd={}", p.display()))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("row 2: frequency 1 does not increase"),
        "{msg}"
    );
}

#[test]
fn bad_frequency_floors_say_what_is_wrong() {
    for (spec, words) in [
        (
            "sine:f=2",
            "expected an amplitude: a=M (displacement) or acc=M/S2",
        ),
        ("sine:f=2,a=1,acc=1", "a (m) or acc (m/s²), not both"),
        ("sine:f=-2,a=1", "f = \"-2\": expected a finite number > 0"),
        (
            "sine:f=2,d=1,a=1",
            "sine has no setting \"d\" (it has f, a, acc, ramp)",
        ),
        (
            "sweep:f0=5,f1=2,rate=1,a=1",
            "f0 = 5 Hz is not below f1 = 2 Hz",
        ),
        ("sweep:f0=1,f1=2,a=1", "expected rate=..."),
        (
            "noise:f0=1,f1=2",
            "expected psd=(m/s²)²/Hz, rms=m/s² or psd=FILE",
        ),
        ("noise:f0=1,f1=2,psd=1,rms=1", "psd or rms, not both"),
        ("noise:f0=1,f1=2,psd=1,seed=x", "seed = \"x\""),
        ("noise:psd=/nonexistent.csv", "cannot read it"),
        ("sine:f=2,a=1,ramp=-1", "ramp = \"-1\""),
    ] {
        let e = Excitation::parse(spec).unwrap_err().to_string();
        assert!(e.contains(words), "{spec}: {e}");
    }
    // Above the Nyquist frequency of the step.
    for spec in [
        "sine:f=600,a=1e-6",
        "sweep:f0=1,f1=800,rate=60,a=1e-6",
        "noise:f0=1,f1=500,psd=1",
    ] {
        let e = Floor::sample(&Excitation::parse(spec).unwrap(), 1.0, 1e-3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("Nyquist frequency 500 Hz"), "{spec}: {e}");
    }
    let e = Floor::sample(
        &Excitation::parse("noise:f0=1,f1=1.2,psd=1").unwrap(),
        2.0,
        1e-3,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("fewer than two harmonics at the spacing 1/T = 0.5 Hz"),
        "{e}"
    );
    // A sine without a frequency is the road's sine.
    assert!(matches!(
        Excitation::parse("sine:a=0.01,d=0.5,v=4").unwrap(),
        Excitation::Sine { .. }
    ));
}

#[test]
fn what_a_floor_excites_limits_the_metrics_on_it() {
    let tone = Excited::Tone(4.0);
    assert!(tone.check(4.0, 4.0, 0.0, 10.0, 4.0).is_ok());
    assert!(tone
        .check(5.0, 5.0, 0.0, 10.0, 4.0)
        .unwrap_err()
        .contains("sine at 4 Hz"));
    let band = Excited::Band { f0: 1.0, f1: 20.0 };
    assert!(band
        .check(0.5, 10.0, 0.0, 10.0, 4.0)
        .unwrap_err()
        .contains("excites 1..20 Hz"));
    // 1 octave/min over 4 s segments: 0.067 octaves a segment; 30 octaves/min: 2.
    let sweep = Excited::Sweep {
        f0: 0.5,
        f1: 20.0,
        octaves_per_s: 30.0 / 60.0,
        t1: 10.64,
    };
    let e = sweep.check(1.0, 10.0, 0.0, 20.0, 4.0).unwrap_err();
    assert!(
        e.contains("too fast for the window") && e.contains("rate <= 7.5000 octaves/min"),
        "{e}"
    );
    let slow = Excited::Sweep {
        f0: 0.5,
        f1: 20.0,
        octaves_per_s: 6.0 / 60.0,
        t1: 53.2,
    };
    assert!(slow.check(1.0, 10.0, 0.0, 60.0, 4.0).is_ok());
    let e = slow.check(1.0, 10.0, 0.0, 20.0, 4.0).unwrap_err();
    assert!(
        e.contains("the sweep is at 0.5000..2.0000 Hz over the window 0..20 s"),
        "{e}"
    );
}
