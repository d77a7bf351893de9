//! Speed of the optimiser on seat.fmu (needs target/fmu/seat.fmu, scripts/build-fmu.sh):
//! one evaluation of the paper's sine case (5 s window, 1 ms step) on one core, with the
//! paper's objective and with the ISO 2631-1 `rms(wk(a1))` (one weighting filter per step);
//! batches of 50 distinct candidates on 1 and 2 threads and on 1 and 2 worker processes (the
//! default, fault isolation; evaluations per second = 50 / time); the whole paper study (sine
//! and step, 50 × 100) as `optimiser --fmu seat.fmu --in-process` runs it; one evaluation
//! of the system vehicle_seat.ssp (the SSD's 10 s at 1 ms, the vehicle's own road, both
//! components stepped by the optimiser's master, `rms(wk(seat.a1))`); the NSGA-II study of the
//! seat that scripts/bench-peers.sh runs against pymoo (10 × 5, two objectives, 1 thread).

use criterion::{criterion_group, criterion_main, Criterion};
use optimiser::cli::{Args, Config};
use optimiser::evaluate::Pool;
use optimiser::fmu::{Fmu, Instance};
use optimiser::objective::Objective;
use optimiser::resolved::{FmuIdentity, ResolvedStudy};
use optimiser::run::run_study;
use optimiser::worker::{process::Processes, Launch};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

fn seat_fmu() -> PathBuf {
    std::env::var_os("SEAT_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/seat.fmu"))
}

fn bench(c: &mut Criterion) {
    let config = Config::from_args(Args {
        fmu: Some(seat_fmu()),
        ..Default::default()
    })
    .unwrap();
    let fmu = Arc::new(Fmu::open(&config.fmu).unwrap());
    let sine = &config.studies[0];
    let problem = Arc::new(optimiser::run::problem(&fmu, sine, false).unwrap());

    let mut inst = Instance::new(&fmu, "bench", false).unwrap();
    c.bench_function(
        "one evaluation: sine, 5 s at 1 ms, reset + simulate + objective",
        |b| {
            b.iter(|| {
                inst.reset().unwrap();
                black_box(problem.simulate(&mut inst, &[19600.0, 2156.0]).unwrap())
            })
        },
    );

    let mut iso = sine.clone();
    iso.objective = Objective::parse("rms(wk(a1))").unwrap();
    let weighted = optimiser::run::problem(&fmu, &iso, false).unwrap();
    c.bench_function(
        "one evaluation: sine, 5 s at 1 ms, reset + simulate + rms(wk(a1))",
        |b| {
            b.iter(|| {
                inst.reset().unwrap();
                black_box(weighted.simulate(&mut inst, &[19600.0, 2156.0]).unwrap())
            })
        },
    );

    let batch: Vec<Vec<f64>> = (0..50)
        .map(|i| vec![5000.0 + 5000.0 * i as f64, 50.0 + 19.0 * i as f64])
        .collect();
    // Pools and worker processes start only for the benches the filter keeps, so that a
    // profile of one evaluation (callgrind) holds no other simulations.
    let mut group = c.benchmark_group("batch of 50 evaluations");
    group.sample_size(20);
    for threads in [1, 2] {
        let mut pool = None;
        group.bench_function(format!("{threads} thread(s)"), |b| {
            let pool = pool.get_or_insert_with(|| Pool::new(problem.clone(), threads));
            b.iter(|| black_box(pool.evaluate(&batch)))
        });
    }
    let launch = Launch {
        program: PathBuf::from(env!("CARGO_BIN_EXE_optimiser")),
        echo_log: false,
        timeout: Some(Duration::from_secs(60)),
    };
    let resolved = ResolvedStudy::new(sine, FmuIdentity::of(&config.fmu).unwrap());
    for workers in [1, 2] {
        let mut pool = None;
        group.bench_function(format!("{workers} worker process(es)"), |b| {
            let pool = pool.get_or_insert_with(|| {
                let mut pool = Processes::new(launch.clone(), &resolved, workers);
                // The workers start at the first batch; they are measured running.
                assert_eq!(
                    pool.evaluate(&batch),
                    Pool::new(problem.clone(), 1).evaluate(&batch)
                );
                pool
            });
            b.iter(|| black_box(pool.evaluate(&batch)))
        });
    }
    group.finish();

    let ssp = seat_fmu().with_file_name("vehicle_seat.ssp");
    let system_config = Config::from_args(Args {
        fmu: Some(ssp),
        params: vec!["seat.k_se=4000..80000".into(), "seat.c_se=40..3000".into()],
        excitation: vec!["none".into()],
        objective: vec!["rms(wk(seat.a1))".into()],
        ..Default::default()
    })
    .unwrap();
    let system = Arc::new(Fmu::open(&system_config.fmu).unwrap());
    let problem = optimiser::run::problem(&system, &system_config.studies[0], false).unwrap();
    let mut inst = Instance::new(&system, "bench", false).unwrap();
    let mut group = c.benchmark_group("system");
    group.sample_size(20);
    group.bench_function(
        "one evaluation: vehicle_seat.ssp, 10 s at 1 ms, reset + simulate + rms(wk(seat.a1))",
        |b| {
            b.iter(|| {
                inst.reset().unwrap();
                black_box(problem.simulate(&mut inst, &[19600.0, 2156.0]).unwrap())
            })
        },
    );
    group.finish();

    // The NSGA-II study scripts/bench-peers.sh runs against pymoo: the seat, two objectives.
    let nsga = Config::from_args(Args {
        fmu: Some(seat_fmu()),
        excitation: vec!["sine".into()],
        objective: vec!["rms(wk(a1))".into(), "peak(ssws)".into()],
        population: Some(10),
        generations: Some(5),
        ..Default::default()
    })
    .unwrap();
    let mut group = c.benchmark_group("nsga-ii");
    group.sample_size(10);
    group.bench_function("seat, rms(wk(a1)) and peak(ssws), 10 x 5, 1 thread", |b| {
        b.iter(|| black_box(run_study(fmu.clone(), &nsga.studies[0], 1, false, |_| {}).unwrap()))
    });
    group.finish();

    let mut group = c.benchmark_group("paper study");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    group.bench_function("sine and step, 50 x 100, 2 threads", |b| {
        b.iter(|| {
            for s in &config.studies {
                black_box(run_study(fmu.clone(), s, 2, false, |_| {}).unwrap());
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
