//! The quarter car in process: one communication step with the internal road (512 harmonics
//! turned to the step's end) against the measured road (no harmonics), at 1 ms; a 10 s run
//! of the internal road on an instance's first run (the phasors turned, the heights recorded)
//! against a run after a restart (`fmi2Reset`: the heights read back). Prints the memory of an
//! instance after a 10 s and a 600 s run.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vehicle::model::{Params, QuarterCar, START};

fn run(car: &mut QuarterCar, steps: usize) -> f64 {
    car.settle();
    for k in 0..steps {
        car.set_input(0, black_box(-900.0 - (k % 7) as f64));
        car.step(1e-3).unwrap();
    }
    car.x_floor()
}

fn step(c: &mut Criterion) {
    for (name, external) in [("internal road", 0.0), ("measured road", 1.0)] {
        let mut car = QuarterCar::new(Params {
            road_external: external,
            ..START
        })
        .unwrap();
        car.settle();
        c.bench_function(&format!("vehicle step 1 ms, {name}"), |b| {
            b.iter(|| {
                car.set_input(0, black_box(-900.0));
                car.step(black_box(1e-3)).unwrap();
                black_box(car.x_floor())
            })
        });
    }

    let mut group = c.benchmark_group("vehicle 10 s at 1 ms, internal road");
    group.sample_size(20);
    group.bench_function("first run (phasors turned, heights recorded)", |b| {
        b.iter(|| black_box(run(&mut QuarterCar::new(START).unwrap(), 10_000)))
    });
    let mut car = QuarterCar::new(START).unwrap();
    run(&mut car, 10_000);
    group.bench_function("after a restart (heights read back)", |b| {
        b.iter(|| {
            car.restart(START).unwrap();
            black_box(run(&mut car, 10_000))
        })
    });
    group.finish();

    for seconds in [10, 600] {
        let mut car = QuarterCar::new(START).unwrap();
        run(&mut car, seconds * 1000);
        car.restart(START).unwrap();
        eprintln!(
            "memory of a vehicle instance after a {seconds} s run at 1 ms: {} bytes, of which \
             the road's heights {} bytes",
            car.bytes(),
            car.tape_bytes()
        );
    }
}

criterion_group!(benches, step);
criterion_main!(benches);
