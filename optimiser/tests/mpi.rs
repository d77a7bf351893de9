//! `--engine mpi` under `mpirun --oversubscribe` (built with `--features mpi`): the same seed
//! gives the same bits on threads, worker processes and 1, 2, 4 and 8 ranks (8 with
//! `MPI_RANKS_8=1`), for a GA and an NSGA-II study (the JSON but for its time and worker
//! count, the generations CSV but for its time column, the Pareto CSV whole), with the FMU's
//! path or its bytes sent; an FMU that crashes on a rank costs its
//! candidate only; a rank killed with SIGKILL ends the job naming the rank, and `--resume`
//! without MPI finishes bit-identical to a run left alone.
#![cfg(feature = "mpi")]

mod common;
use common::{comparable_results as results, ok};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// `mpirun --oversubscribe -n RANKS optimiser ARGS --engine mpi`, allowed as root (CI).
fn mpirun(ranks: usize) -> Command {
    let mut c = Command::new("mpirun");
    c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        // Containers often forbid the cross-memory attach OpenMPI would use between ranks.
        .env("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
        .args(["--oversubscribe", "-n", &ranks.to_string()])
        .arg(env!("CARGO_BIN_EXE_optimiser"));
    c
}

fn local() -> Command {
    Command::new(env!("CARGO_BIN_EXE_optimiser"))
}

fn run(mut c: Command) -> Output {
    c.output().unwrap()
}

/// The rank counts compared: 1, 2, 4 and 8 (8 only with `MPI_RANKS_8=1`: see
/// docs/testing.md).
fn rank_counts() -> Vec<usize> {
    let mut ranks = vec![1, 2, 4];
    if std::env::var_os("MPI_RANKS_8").is_some_and(|v| v == "1") {
        ranks.push(8);
    }
    ranks
}

/// Runs the study `args` (to which `--out DIR` is added) on 2 threads, on 3 worker processes
/// and on every rank count of [`rank_counts`] (2 ranks with the FMU's bytes sent), and
/// checks they all give the same bits; returns what they gave.
fn same_bits_everywhere(
    dir: &Path,
    name: &str,
    args: &[String],
    study: &str,
    files: &[&str],
) -> (serde_json::Value, Vec<String>, Option<String>) {
    let out = |what: &str| dir.join(format!("{name}-{what}"));
    let base = out("threads");
    let mut c = local();
    c.args(args)
        .arg("--out")
        .arg(&base)
        .args(["--engine", "threads", "--threads", "2"]);
    ok(&run(c));
    let want = results(&base, study);

    let o = out("processes");
    let mut c = local();
    c.args(args).arg("--out").arg(&o).args(["--threads", "3"]);
    ok(&run(c));
    assert_eq!(results(&o, study), want, "{name}: 3 worker processes");

    for ranks in rank_counts() {
        let extra: &[&str] = if ranks == 2 { &["--mpi-send-fmu"] } else { &[] };
        let o = out(&format!("mpi-{ranks}"));
        let mut c = mpirun(ranks);
        c.args(args)
            .arg("--out")
            .arg(&o)
            .args(["--engine", "mpi", "--threads", "1"])
            .args(extra);
        ok(&run(c));
        assert_eq!(results(&o, study), want, "{name}: {ranks} ranks {extra:?}");
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(o.join(format!("{study}.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(
            json["threads"], ranks,
            "simulations at once: a worker per rank"
        );
        // Only rank 0 writes: the folder holds one run's files.
        let mut found: Vec<String> = std::fs::read_dir(&o)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        found.sort();
        assert_eq!(found, files, "{name}: {ranks} ranks");
    }
    want
}

#[test]
fn the_same_seed_gives_the_same_bits_on_threads_processes_and_1_2_4_8_ranks() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::seat_fmu();
    let args = |extra: &[&str]| -> Vec<String> {
        [
            "--fmu",
            fmu.to_str().unwrap(),
            "--excitation",
            "sine",
            "--stop-time",
            "1",
            "--seed",
            "29",
            "--no-report",
        ]
        .iter()
        .chain(extra)
        .map(|s| s.to_string())
        .collect()
    };
    // NSGA-II: two objectives and a constraint.
    let pareto = args(&[
        "--objective",
        "rms(wk(a1))",
        "--objective",
        "peak(ssws)",
        "--constraint",
        "peak(sag) <= 0.05",
        "--population",
        "12",
        "--generations",
        "3",
    ]);
    let want = same_bits_everywhere(
        dir.path(),
        "nsga2",
        &pareto,
        "sine",
        &[
            "run.json",
            "sine-generations.csv",
            "sine-pareto.csv",
            "sine.checkpoint.json",
            "sine.json",
        ],
    );
    assert!(want.2.as_ref().is_some_and(|p| p.lines().count() > 1));
    assert_eq!(want.1.len(), 5, "a header and generations 0..=3");
    // The GA: the seat's default objective, a constraint.
    let ga = args(&[
        "--constraint",
        "peak(ssws) <= 0.03",
        "--population",
        "10",
        "--generations",
        "3",
    ]);
    let want = same_bits_everywhere(
        dir.path(),
        "ga",
        &ga,
        "sine",
        &[
            "run.json",
            "sine-generations.csv",
            "sine.checkpoint.json",
            "sine.json",
        ],
    );
    assert_eq!(want.1.len(), 5, "a header and generations 0..=3");
    assert!(want.2.is_none(), "a GA writes no front");

    // N copies of a plain run under mpirun are refused rather than left to overwrite each
    // other's files.
    let out = dir.path().join("refused");
    let mut c = mpirun(2);
    c.args(&pareto).arg("--out").arg(&out);
    let o = run(c);
    assert_ne!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("without --engine mpi"), "{err}");
    assert!(!out.join("sine.json").exists());
}

/// faulty.fmu with `mode` for LO <= p < HI, and `defines`.
fn faulty(dir: &Path, mode: u32, lo: f64, hi: f64, defines: &[&str]) -> PathBuf {
    let name = format!("faulty-{mode}-{lo}-{hi}-{}", defines.join("-"));
    let so = common::faulty_library_with(dir, &format!("{name}.so"), mode, lo, hi, defines);
    common::faulty_fmu_of(&so, &dir.join(format!("{name}.fmu")))
}

fn faulty_study(fmu: &Path, out: &Path, generations: usize) -> Vec<String> {
    let mut args = common::faulty_study(fmu, 10, generations, 17);
    args.extend(
        [
            "--out",
            out.to_str().unwrap(),
            "--no-report",
            "--threads",
            "1",
        ]
        .map(String::from),
    );
    args
}

#[test]
fn a_crash_on_a_rank_costs_its_candidate_and_a_killed_rank_ends_the_job_for_resume() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A segfault on a rank: the candidates in [0, 0.5) fail with the reason, exactly as the
    // well-behaved twin that scores them +inf, run on threads.
    let segv = faulty(d, 1, 0.0, 0.5, &[]);
    let twin = faulty(d, 7, 0.0, 0.5, &[]);
    let (a, b) = (d.join("segv"), d.join("twin"));
    let mut c = mpirun(2);
    c.args(faulty_study(&segv, &a, 4)).args(["--engine", "mpi"]);
    ok(&run(c));
    let mut c = local();
    c.args(faulty_study(&twin, &b, 4))
        .args(["--engine", "threads"]);
    ok(&run(c));
    let (ra, rb) = (results(&a, "sine"), results(&b, "sine"));
    assert_eq!(ra.1, rb.1, "the generations CSV");
    for key in ["optimum", "generations", "evaluations", "simulations"] {
        assert_eq!(ra.0[key], rb.0[key], "{key}");
    }
    assert!(ra.0["failures"].as_u64().unwrap() > 0);
    let examples = ra.0["failure_examples"].to_string();
    assert!(examples.contains("worker killed by SIGSEGV"), "{examples}");

    // Every simulation sleeps 20 ms: rank 1 is killed once a checkpoint is written.
    let slow = faulty(d, 5, 0.0, 2.0, &["SLEEP_NS=20000000L"]);
    let whole = d.join("whole");
    let mut c = local();
    c.args(faulty_study(&slow, &whole, 14))
        .args(["--engine", "threads"]);
    ok(&run(c));

    let cut = d.join("cut");
    let log = d.join("mpirun.log");
    let mut c = mpirun(2);
    c.args(faulty_study(&slow, &cut, 14))
        .args(["--engine", "mpi"])
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).unwrap());
    let mut job = c.spawn().unwrap();
    let ck = cut.join("sine.checkpoint.json");
    let start = Instant::now();
    let rank1 = loop {
        let text = std::fs::read_to_string(&log).unwrap_or_default();
        if let Some((pid, g)) = common::rank1_and_generation(&text, &ck) {
            if g >= 2 {
                break pid;
            }
        }
        assert!(job.try_wait().unwrap().is_none(), "ended before the kill");
        assert!(start.elapsed() < Duration::from_secs(120), "no checkpoint");
        std::thread::sleep(Duration::from_millis(2));
    };
    // SAFETY: kill on a pid read from the job's log.
    assert_eq!(unsafe { libc::kill(rank1, libc::SIGKILL) }, 0);
    let killed = Instant::now();
    let status = loop {
        if let Some(s) = job.try_wait().unwrap() {
            break s;
        }
        assert!(
            killed.elapsed() < Duration::from_secs(30),
            "the job still runs 30 s after a rank was killed"
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    assert!(!status.success());
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(
        text.contains("rank 1") && text.contains("signal 9"),
        "the lost rank is not named:\n{text}"
    );
    assert!(
        !cut.join("sine.json").exists(),
        "killed after the study ended"
    );
    // The last checkpoint is whole, and --resume on local worker processes finishes it.
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&ck).unwrap()).unwrap();
    assert!(v["generation"].as_u64().unwrap() < 14);
    let mut c = local();
    c.args(["--resume", cut.to_str().unwrap(), "--engine", "processes"]);
    ok(&run(c));
    assert_eq!(results(&cut, "sine"), results(&whole, "sine"));
}
