//! Cost per simulation over MPI against local worker processes (needs target/fmu/seat.fmu,
//! and the feature: `cargo bench -p optimiser --features mpi --bench mpi`): batches of 50
//! distinct evaluations of the paper's sine case on 2 local worker processes, and on 2 MPI
//! ranks of 1 worker process each (rank 0 and rank 1 under `mpirun -n 2`, which the bench
//! starts itself under); the same simulations at once, so the ratio is what MPI adds.

use criterion::Criterion;
use optimiser::cli::{Args, Config};
use optimiser::resolved::{FmuIdentity, ResolvedStudy};
use optimiser::worker::mpi::{serve, stop, Ranks};
use optimiser::worker::{process::Processes, Launch};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

fn seat_fmu() -> PathBuf {
    std::env::var_os("SEAT_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/seat.fmu"))
}

fn main() {
    if std::env::var_os("OMPI_COMM_WORLD_SIZE").is_none() {
        // Not under mpirun yet: start this bench as 2 ranks.
        let status = std::process::Command::new("mpirun")
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .env("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
            .args(["--oversubscribe", "-n", "2"])
            .arg(std::env::current_exe().unwrap())
            .args(std::env::args_os().skip(1))
            .status()
            .expect("mpirun (OpenMPI's openmpi-bin)");
        std::process::exit(status.code().unwrap_or(1));
    }
    use mpi::traits::Communicator;
    let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Funneled).unwrap();
    let world = universe.world();
    if world.rank() > 0 {
        serve(&world);
        return;
    }
    let config = Config::from_args(Args {
        fmu: Some(seat_fmu()),
        ..Default::default()
    })
    .unwrap();
    let sine = &config.studies[0];
    let resolved = ResolvedStudy::new(sine, FmuIdentity::of(&config.fmu).unwrap());
    let launch = Launch {
        program: PathBuf::from(env!("CARGO_BIN_EXE_optimiser")),
        echo_log: false,
        timeout: Some(Duration::from_secs(60)),
    };
    let batch: Vec<Vec<f64>> = (0..50)
        .map(|i| vec![5000.0 + 5000.0 * i as f64, 50.0 + 19.0 * i as f64])
        .collect();
    let mut c = Criterion::default().configure_from_args();
    let mut group = c.benchmark_group("batch of 50 evaluations");
    group.sample_size(20);
    let mut local = Processes::new(launch.clone(), &resolved, 2);
    let want = local.evaluate(&batch);
    group.bench_function("2 worker processes", |b| {
        b.iter(|| black_box(local.evaluate(&batch)))
    });
    drop(local);
    let mut ranks = Ranks::new(launch, &resolved, 1, false).unwrap();
    // The workers start at the first batch; they are measured running.
    assert_eq!(ranks.evaluate(&batch), want, "MPI gives other outcomes");
    group.bench_function("2 MPI ranks x 1 worker process", |b| {
        b.iter(|| black_box(ranks.evaluate(&batch)))
    });
    group.finish();
    drop(ranks);
    c.final_summary();
    stop(&world);
}
