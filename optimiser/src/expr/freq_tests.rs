//! The frequency metrics through a plan: against steady-state ratios and known gains, with the
//! study window applied, and every refusal naming its limit.

use super::*;
use crate::excitation::{Excitation, Floor};
use std::f64::consts::PI;

fn observable() -> Vec<String> {
    ["a1", "a_se", "F_b"]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// The metrics of `src` with the FMU's signals given from the floor's samples at point k.
fn metrics(
    src: &str,
    floor: &Floor,
    window: Window,
    signals: &dyn Fn(&str, usize) -> f64,
) -> Result<Vec<f64>, ExprError> {
    let e = Expr::parse(src)?;
    let (plan, _) = Plan::new(&[&e], &observable(), floor, window)?;
    let mut acc = plan.start();
    let mut y = vec![0.0; plan.outputs().len()];
    for k in 0..=floor.steps() {
        for (v, name) in y.iter_mut().zip(plan.outputs()) {
            *v = signals(name, k);
        }
        acc.push(&y);
    }
    Ok(acc.metrics())
}

fn floor(spec: &str, stop: f64, h: f64) -> Floor {
    Floor::sample(&Excitation::parse(spec).unwrap(), stop, h).unwrap()
}

fn all(f: &Floor) -> Window {
    Window {
        from: 0.0,
        to: f.steps() as f64 * f.h,
    }
}

#[test]
fn frequency_metrics_print_as_they_parse() {
    for src in [
        "tf(a1, exc.a, f=4)",
        "peak_tf(a1, exc.a, from=0.5, to=20, df=0.25)",
        "resonance(wk(a1), a_se, from=1, to=10)",
        "band_rms(wk(a1), from=4, to=8)",
        "2*tf(F_b, exc.a, f=4.5) + peak(a1)",
    ] {
        let e = Expr::parse(src).unwrap();
        assert_eq!(e.to_string(), src);
        assert_eq!(Expr::parse(&e.to_string()).unwrap(), e);
    }
    let e = Expr::parse("tf(a1, a_se, f=4) + band_rms(F_b, from=1, to=2)").unwrap();
    assert_eq!(e.variables(), ["a1", "a_se", "F_b"]);
    assert!(e.uses_frequency());
    assert!(!Expr::parse("rms(wk(a1))").unwrap().uses_frequency());
    assert_eq!(e.transfer_pairs().len(), 1);
}

#[test]
fn bad_frequency_calls_are_refused_where_they_are_wrong() {
    for (src, col, words) in [
        (
            "tf(a1, f=4)",
            7,
            "expected the input signal (e.g. exc.a) as the second argument of tf",
        ),
        (
            "tf(a1)",
            5,
            "',' and the input signal after the output of tf",
        ),
        ("tf(a1, exc.a)", 0, "tf needs f=HZ, e.g. tf(a1, exc.a, f=4)"),
        (
            "tf(a1, exc.a, from=1)",
            14,
            "expected f=, df= (Hz) after ',' in tf",
        ),
        (
            "peak_tf(a1, exc.a, from=5, to=2)",
            0,
            "from=5 Hz is not below to=2 Hz",
        ),
        (
            "resonance(a1, exc.a, to=2)",
            0,
            "resonance needs a band from=F0, to=F1",
        ),
        ("band_rms(a1, exc.a)", 13, "expected from=, to=, df= (Hz)"),
        (
            "tf(a1, exc.a, f=-1)",
            16,
            "a frequency in Hz (a number > 0)",
        ),
        ("tf(a1, exc.a, f=1, f=2)", 19, "f is given twice in tf"),
    ] {
        let e = Expr::parse(src).unwrap_err();
        assert!(e.message.contains(words), "{src}: {}", e.message);
        assert_eq!(e.col, col, "{src}: {}", e.message);
    }
}

#[test]
fn a_sine_at_f_gives_the_steady_state_ratio() {
    // exc.a = −acc sin(ωt); a1 = g·acc·sin(ωt + θ) after the window's start: |tf| = g.
    let (f, g, th, h) = (4.0, 1.37, 0.8, 1e-3);
    let fl = floor("sine:f=4,acc=2", 12.0, h);
    let a1 = |k: usize| {
        let t = k as f64 * h;
        -g * 2.0 * (2.0 * PI * f * t + th).sin()
    };
    let m = metrics("tf(a1, exc.a, f=4)", &fl, all(&fl), &|_, k| a1(k)).unwrap();
    assert!((m[0] - g).abs() < 1e-6 * g, "{}", m[0]);
    // The study window applies: a signal that is 0 before 4 s and 3·exc.a after, windowed 4..
    let w = Window {
        from: 4.0,
        to: 12.0,
    };
    let late = |_: &str, k: usize| if k >= 4000 { 3.0 * fl.a[k] } else { 0.0 };
    let m = metrics("tf(a1, exc.a, f=4)", &fl, w, &late).unwrap();
    assert!((m[0] - 3.0).abs() < 1e-9, "{}", m[0]);
    let m = metrics("tf(a1, exc.a, f=4)", &fl, all(&fl), &late).unwrap();
    assert!((m[0] - 3.0).abs() > 0.1, "{}", m[0]);
}

#[test]
fn noise_through_a_gain_and_a_delay() {
    // a1 = 0.5·exc.a(t − 2h), a_se = exc.a: |tf| = 0.5 everywhere in the band, and
    // band_rms(a_se) is the floor's rms over the band: sqrt(G (to − from)).
    let h = 1e-3;
    let fl = floor("noise:f0=0.5,f1=30,psd=0.2,seed=3", 40.0, h);
    let sig = |name: &str, k: usize| match name {
        "a1" => 0.5 * fl.a[k.saturating_sub(2)],
        _ => fl.a[k],
    };
    let m = metrics(
        "tf(a1, exc.a, f=7.3) + peak_tf(a1, exc.a, from=1, to=20) + resonance(a_se, exc.a, from=2, to=9) \
         + band_rms(a_se, from=4, to=8) + band_rms(exc.a, from=4, to=8) + tf(a1, a_se, f=12)",
        &fl,
        all(&fl),
        &sig,
    )
    .unwrap();
    assert!((m[0] - 0.5).abs() < 2e-3, "tf {}", m[0]);
    assert!((m[1] - 0.5).abs() < 5e-3, "peak_tf {}", m[1]);
    assert!((2.0..=9.0).contains(&m[2]), "resonance {}", m[2]);
    let band = (0.2f64 * 4.0).sqrt();
    assert!((m[3] / band - 1.0).abs() < 0.1, "band_rms {} {band}", m[3]);
    assert_eq!(m[3], m[4]);
    assert!((m[5] - 0.5).abs() < 2e-3, "tf(a1, a_se) {}", m[5]);
}

#[test]
fn limits_are_refused_with_the_limit_named() {
    let h = 1e-3;
    let noise = floor("noise:f0=0.5,f1=30,psd=0.2", 20.0, h);
    let sweep = floor("sweep:f0=0.5,f1=20,rate=30,acc=1", 20.0, h);
    let tone = floor("sine:f=4,acc=1", 20.0, h);
    for (src, fl, words) in [
        (
            "tf(a1, exc.a, f=600)",
            &noise,
            "at or above the Nyquist frequency 500 Hz",
        ),
        (
            "tf(a1, exc.a, f=0.1)",
            &noise,
            "below the resolution df = 0.25 Hz",
        ),
        (
            "peak_tf(a1, exc.a, from=4, to=4.3)",
            &noise,
            "narrower than twice the resolution df = 0.25 Hz",
        ),
        (
            "tf(a1, exc.a, f=4, df=0.01)",
            &noise,
            "segments of 100 s, but the record is 20 s long",
        ),
        (
            "tf(a1, exc.a, f=40)",
            &noise,
            "the floor excites 0.5..30 Hz, not all of 40..40 Hz",
        ),
        (
            "peak_tf(a1, exc.a, from=1, to=10)",
            &sweep,
            "too fast for the window",
        ),
        (
            "tf(a1, exc.a, f=5)",
            &tone,
            "sine at 4 Hz, which excites no other frequency",
        ),
    ] {
        let e = metrics(src, fl, all(fl), &|_, _| 0.0).unwrap_err();
        assert!(e.message.contains(words), "{src}: {}", e.message);
        assert!(
            e.message
                .starts_with(&Expr::parse(src).unwrap().to_string()),
            "{}",
            e.message
        );
    }
    // The study window is the record: 4 s of it cannot hold 2 segments of 4 s.
    let w = Window {
        from: 16.0,
        to: 20.0,
    };
    let e = metrics("tf(a1, exc.a, f=4, df=0.25)", &noise, w, &|_, _| 0.0).unwrap_err();
    assert!(
        e.message.contains("the study window 16..20 s"),
        "{}",
        e.message
    );
    // A floor that does not move has no transfer.
    let still = floor("none", 20.0, h);
    let e = metrics("tf(a1, exc.a, f=4)", &still, all(&still), &|_, _| 0.0).unwrap_err();
    assert!(
        e.message.contains("does not move over the window"),
        "{}",
        e.message
    );
}

#[test]
fn frequency_metrics_take_signal_expressions() {
    // a1 = 3·exc.a, F_b = exc.a on a sine at 4 Hz: a1 − F_b is 2·exc.a, so its transfer to
    // exc.a is 2; a1 over a1 − F_b is 1.5; a1 − 3·exc.a is nothing in every band.
    let h = 1e-3;
    let fl = floor("sine:f=4,acc=2", 12.0, h);
    let sig = |name: &str, k: usize| match name {
        "a1" => 3.0 * fl.a[k],
        _ => fl.a[k],
    };
    let src = "tf(a1 - F_b, exc.a, f=4) + tf(2*a1, exc.a, f=4) + tf(a1, a1 - F_b, f=4) \
               + band_rms(a1 - 3*exc.a, from=1, to=8) + tf(wk(a1 - F_b), wk(exc.a), f=4)";
    let e = Expr::parse(src).unwrap();
    assert_eq!(Expr::parse(&e.to_string()).unwrap(), e);
    assert_eq!(e.variables(), ["a1", "F_b"]);
    let m = metrics(src, &fl, all(&fl), &sig).unwrap();
    assert!((m[0] - 2.0).abs() < 1e-9, "tf(a1 - F_b) {}", m[0]);
    assert!((m[1] - 6.0).abs() < 1e-9, "tf(2*a1) {}", m[1]);
    assert!((m[2] - 1.5).abs() < 1e-9, "tf(a1, a1 - F_b) {}", m[2]);
    assert!(m[3].abs() < 1e-9, "band_rms {}", m[3]);
    assert!(
        (m[4] - 2.0).abs() < 1e-9,
        "tf(wk(a1 - F_b), wk(exc.a)) {}",
        m[4]
    );
}
