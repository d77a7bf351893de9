//! The metrics of one seat evaluation over its recorded columns: 5 s at 1 ms (5 001
//! points), the ISO 2631-1 Wk filter, then the rms of its output and the peak of another
//! column, as `rms(wk(a1))` and `peak(ssws)` take them after a run. The filter's recurrence
//! runs one sample after the other, so its time is its latency, which instruction counts
//! do not show.

use criterion::{criterion_group, criterion_main, Criterion};
use optimiser::comfort::stats::{max_abs, Integral};
use optimiser::comfort::Weighting;
use std::hint::black_box;

const H: f64 = 1e-3;
const POINTS: usize = 5001;

fn bench(c: &mut Criterion) {
    // A seat acceleration's shape: two tones and a decaying transient (m/s²).
    let a1: Vec<f64> = (0..POINTS)
        .map(|k| {
            let t = k as f64 * H;
            1.7 * (2.0 * std::f64::consts::PI * 4.3 * t).sin()
                + 0.4 * (2.0 * std::f64::consts::PI * 11.9 * t).cos()
                + 2.0 * (-3.0 * t).exp()
        })
        .collect();
    let ssws: Vec<f64> = a1.iter().map(|a| 0.01 * a).collect();
    let wk = Weighting::Wk.discretise(H).expect("Wk at 1 ms");
    let mut out = vec![0.0; POINTS];

    let mut group = c.benchmark_group("metrics of a 5 s run at 1 ms");
    group.bench_function("Wk filter over the column", |b| {
        b.iter(|| {
            let mut f = wk;
            f.run(|k| a1[k], &mut out);
            black_box(&out);
        })
    });
    group.bench_function("Wk, its rms, and the peak of a second column", |b| {
        b.iter(|| {
            let mut f = wk;
            f.run(|k| a1[k], &mut out);
            let mut rms = Integral::new(2);
            rms.extend(out.iter().copied());
            black_box((rms.rms(), max_abs(0.0, ssws.iter().copied())))
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
