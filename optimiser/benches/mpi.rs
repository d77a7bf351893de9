//! Cost per simulation over MPI against local worker processes (needs target/fmu/seat.fmu,
//! and the feature: `cargo bench -p optimiser --features mpi --bench mpi`): batches of 50
//! distinct evaluations of the paper's sine case on 2 local worker processes, and on 2 MPI
//! ranks of 1 worker process each (rank 0 and rank 1 under `mpirun -n 2`, which the bench
//! starts itself under); the same simulations at once, so the ratio is what MPI adds.
//! Then rank 0's part of handing out one chunk of 2 candidates, without simulating: its
//! frame encoded and the answer's 2 outcomes decoded, and an empty chunk's round trip to
//! rank 1 and back (MPI's latency with rank 1's polling); and it prints the messages' sizes.

use criterion::Criterion;
use optimiser::cli::{Args, Config};
use optimiser::resolved::{FmuIdentity, ResolvedStudy};
use optimiser::worker::mpi::{serve, stop, Ranks, BATCH, DONE};
use optimiser::worker::protocol::{read_frame, write_frame, Batch, Reply, Request};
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
    // A rank's local workers are copies of the process that starts them (as the optimiser's
    // are of the optimiser): here, of this bench.
    if std::env::args().any(|a| a == "--worker") {
        std::process::exit(optimiser::worker::serve().into());
    }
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
    use mpi::traits::*;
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
    let got = ranks.evaluate(&batch);
    if got != want {
        // A panic would leave rank 1 waiting in MPI_Finalize for ever.
        eprintln!("MPI gives other outcomes:\n{got:?}\nagainst\n{want:?}");
        world.abort(1);
    }
    group.bench_function("2 MPI ranks x 1 worker process", |b| {
        b.iter(|| black_box(ranks.evaluate(&batch)))
    });
    group.finish();
    drop(ranks);

    // What rank 0 does per chunk besides waiting: the chunk's frame, the answer's outcomes.
    let chunk = Request::Batch(Batch {
        candidates: (0..2).map(|i| (i as u64, batch[i].clone())).collect(),
    });
    let mut answer = vec![];
    for (i, o) in want[..2].iter().enumerate() {
        let r = Reply::Done {
            id: i as u64,
            outcome: o.clone(),
        };
        write_frame(&mut answer, &r.encode()).unwrap();
    }
    eprintln!(
        "messages: the resolved study {} bytes (and the FMU's {} bytes with --mpi-send-fmu), \
         a chunk of 2 candidates {} bytes, its answer {} bytes",
        resolved.to_json().len(),
        std::fs::metadata(&config.fmu).map(|m| m.len()).unwrap_or(0),
        chunk.encode().len(),
        answer.len()
    );
    let mut group = c.benchmark_group("rank 0 per chunk of 2 candidates");
    group.bench_function("chunk encoded, answer decoded", |b| {
        b.iter(|| {
            let frame = black_box(&chunk).encode();
            let mut at = black_box(&answer[..]);
            let mut n = 0;
            while let Some(f) = read_frame(&mut at).unwrap() {
                n += matches!(Reply::decode(&f).unwrap(), Reply::Done { .. }) as usize;
            }
            (frame.len(), n)
        })
    });
    let empty = Request::Batch(Batch { candidates: vec![] }).encode();
    let one = world.process_at_rank(1);
    group.bench_function("empty chunk to rank 1 and back", |b| {
        b.iter(|| {
            one.send_with_tag(&empty[..], BATCH);
            one.matched_probe_with_tag(DONE)
                .matched_receive_vec::<u8>()
                .0
        })
    });
    group.finish();
    c.final_summary();
    stop(&world);
}
