//! What a frequency metric costs in one evaluation beside `rms(wk(a1))`: the plan's
//! accumulators fed one 5 s run at 1 ms (the default window) and read, with the FMU's outputs
//! replaced by a signal made from the floor (the simulation's own cost is the evaluate
//! bench's). `cargo bench -p optimiser --bench frequency`; docs/frequency.md gives the figures.

use criterion::{criterion_group, criterion_main, Criterion};
use optimiser::excitation::{Excitation, Floor};
use optimiser::expr::{Expr, Plan, Window};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let floor = Floor::sample(
        &Excitation::parse("road:class=C,speed=20,seed=1").unwrap(),
        5.0,
        1e-3,
    )
    .unwrap();
    let window = Window { from: 0.0, to: 5.0 };
    let observable = vec!["a1".to_string()];
    // A response to the floor: a1 = 0.8 a(t - 3h).
    let a1: Vec<f64> = (0..floor.a.len())
        .map(|k| 0.8 * floor.a[k.saturating_sub(3)])
        .collect();
    let mut g = c.benchmark_group("metric per evaluation (5 s at 1 ms)");
    for src in [
        "rms(wk(a1))",
        "tf(a1, exc.a, f=4)",
        "peak_tf(a1, exc.a, from=1, to=20)",
        "resonance(a1, exc.a, from=1, to=20) + peak_tf(a1, exc.a, from=1, to=20)",
        "band_rms(wk(a1), from=4, to=8)",
    ] {
        let e = Expr::parse(src).unwrap();
        let (plan, compiled) = Plan::new(&[&e], &observable, &floor, window).unwrap();
        g.bench_function(src, |b| {
            b.iter(|| {
                let mut acc = plan.start();
                for y in &a1 {
                    acc.push(std::slice::from_ref(y));
                }
                black_box(compiled[0].eval(&acc.metrics()))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
