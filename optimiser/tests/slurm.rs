//! A study submitted with `sbatch` to a single-node Slurm on this machine
//! (`scripts/slurm-local.sh`: munged, slurmctld and slurmd in a temporary folder), as
//! `scripts/slurm-study.sh` runs it on a cluster: `srun --mpi=pmix` starts two ranks of the
//! optimiser (built with `--features mpi`) inside the allocation. Its JSON, generations CSV
//! and Pareto CSV equal, bit for bit (timing aside), those of the same study run on threads
//! without Slurm. A rank killed with SIGKILL ends the job with srun naming its task, and the
//! same `sbatch` command again resumes the run to the files of one never interrupted. Two
//! plain copies started by `srun` (no `--engine mpi`) are refused rather than left to write
//! over each other's files.
//! Needs Debian's slurm-wlm and munge (`scripts/setup.sh --tests`).
#![cfg(feature = "mpi")]

mod common;
use common::{comparable_results as results, ok};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scripts")
        .join(name)
}

/// A running single-node cluster, stopped when dropped (a failing test included).
struct Cluster {
    dir: PathBuf,
}

impl Cluster {
    fn start(dir: PathBuf) -> Cluster {
        let o = Command::new(script("slurm-local.sh"))
            .arg("start")
            .arg(&dir)
            // Two ranks whatever the machine's cores.
            .env("SLURM_LOCAL_CPUS", "2")
            .output()
            .expect("scripts/slurm-local.sh runs");
        let cluster = Cluster { dir };
        assert!(
            o.status.success(),
            "the local Slurm did not start:\n{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        cluster
    }

    fn conf(&self) -> PathBuf {
        self.dir.join("slurm.conf")
    }

    /// The daemons' logs, for a failure's message.
    fn logs(&self) -> String {
        ["slurmctld", "slurmd", "munged"]
            .iter()
            .map(|d| {
                let text = std::fs::read_to_string(self.dir.join(format!("log/{d}.log")))
                    .unwrap_or_default();
                let tail: Vec<&str> = text.lines().rev().take(20).collect();
                let tail: Vec<&str> = tail.into_iter().rev().collect();
                format!("--- {d}.log\n{}\n", tail.join("\n"))
            })
            .collect()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(script("slurm-local.sh"))
            .arg("stop")
            .arg(&self.dir)
            .output();
    }
}

/// What `scripts/slurm-study.sh` says last, before the optimiser's exit code.
const ENDED: &str = "slurm-study: the optimiser ended with exit code";

/// `sbatch scripts/slurm-study.sh OUT ARGS` on one node, two tasks of one CPU each; returns
/// the job's output file.
fn sbatch(cluster: &Cluster, dir: &Path, job: &str, out: &Path, args: &[String]) -> PathBuf {
    let log = dir.join(format!("{job}.out"));
    let o = Command::new("sbatch")
        .env("SLURM_CONF", cluster.conf())
        .env("OPTIMISER", env!("CARGO_BIN_EXE_optimiser"))
        // Containers often forbid the cross-memory attach OpenMPI would use between ranks.
        .env("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
        .args([
            "--nodes=1",
            "--ntasks=2",
            "--ntasks-per-node=2",
            "--cpus-per-task=1",
            "--time=5",
            &format!("--job-name={job}"),
        ])
        .arg(format!("--output={}", log.display()))
        .arg(format!("--chdir={}", dir.display()))
        .arg(script("slurm-study.sh"))
        .arg(out)
        .args(args)
        .output()
        .unwrap();
    ok(&o);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.starts_with("Submitted batch job"), "{said}");
    log
}

/// Waits (on the job's output file: no accounting to ask) until the script says how the
/// optimiser ended; returns the output.
fn ended(cluster: &Cluster, log: &Path, job: &str, timeout: Duration) -> String {
    let start = Instant::now();
    loop {
        let text = std::fs::read_to_string(log).unwrap_or_default();
        if text.contains(ENDED) {
            return text;
        }
        assert!(
            start.elapsed() < timeout,
            "job {job} not done after {timeout:?}; its output:\n{text}\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn a_study_submitted_with_sbatch_gives_the_bits_of_a_local_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cluster = Cluster::start(d.join("cluster"));
    let fmu = common::seat_fmu();
    // NSGA-II (two objectives, a constraint) on seat.fmu: small, but every kind of file.
    let study: Vec<String> = [
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "sine",
        "--stop-time",
        "1",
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
        "--seed",
        "31",
        "--no-report",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();

    let local = d.join("local");
    let o = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args(&study)
        .arg("--out")
        .arg(&local)
        .args(["--engine", "threads", "--threads", "2"])
        .output()
        .unwrap();
    ok(&o);
    let want = results(&local, "sine");
    assert!(
        want.2.as_ref().is_some_and(|p| p.lines().count() > 1),
        "a front"
    );
    assert_eq!(want.1.len(), 5, "a header and generations 0..=3");

    let out = d.join("slurm");
    let log = sbatch(&cluster, d, "study", &out, &study);
    let text = ended(&cluster, &log, "study", Duration::from_secs(120));
    assert!(
        text.contains(&format!("{ENDED} 0")),
        "{text}\n{}",
        cluster.logs()
    );
    // Two ranks started by srun inside the allocation, not one process.
    assert!(text.contains("2 ranks, 1 worker(s) each"), "{text}");
    assert!(text.contains("MPI rank 1 of 2"), "{text}");
    assert_eq!(results(&out, "sine"), want, "sbatch against threads");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sine.json")).unwrap()).unwrap();
    assert_eq!(json["threads"], 2, "simulations at once: a worker per rank");

    // srun starting two copies of a run that does not share its study out.
    let twice = d.join("twice");
    let log = d.join("twice.out");
    let wrap = format!(
        "srun --mpi=pmix {} {} --out {}; echo {ENDED} $?",
        env!("CARGO_BIN_EXE_optimiser"),
        shell_words::join(&study),
        twice.display()
    );
    let o = Command::new("sbatch")
        .env("SLURM_CONF", cluster.conf())
        .args(["--ntasks=2", "--time=1"])
        .arg(format!("--output={}", log.display()))
        .arg(format!("--wrap={wrap}"))
        .output()
        .unwrap();
    ok(&o);
    let text = ended(&cluster, &log, "twice", Duration::from_secs(60));
    assert!(
        text.contains("started as one of 2 MPI tasks without --engine mpi")
            && text.contains(&format!("{ENDED} 2")),
        "{text}"
    );
    assert!(!twice.join("sine.json").exists());
}

#[test]
fn a_rank_killed_under_srun_ends_the_job_naming_it_and_the_same_sbatch_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cluster = Cluster::start(d.join("cluster"));
    // Every simulation sleeps 20 ms, so the job is caught between two checkpoints.
    let so = common::faulty_library_with(d, "slow.so", 5, 0.0, 2.0, &["SLEEP_NS=20000000L"]);
    let fmu = common::faulty_fmu_of(&so, &d.join("slow.fmu"));
    let mut study = common::faulty_study(&fmu, 10, 14, 23);
    study.push("--no-report".into());
    let whole = d.join("whole");
    let o = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args(&study)
        .arg("--out")
        .arg(&whole)
        .args(["--engine", "threads", "--threads", "2"])
        .output()
        .unwrap();
    ok(&o);

    let out = d.join("slurm");
    let log = sbatch(&cluster, d, "cut", &out, &study);
    let ck = out.join("sine.checkpoint.json");
    let start = Instant::now();
    let rank1 = loop {
        let text = std::fs::read_to_string(&log).unwrap_or_default();
        if let Some((pid, g)) = common::rank1_and_generation(&text, &ck) {
            if g >= 2 {
                break pid;
            }
        }
        assert!(!text.contains(ENDED), "ended before the kill:\n{text}");
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no checkpoint after 120 s:\n{text}\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(2));
    };
    // SAFETY: kill on a pid read from the job's output (the node is this machine).
    assert_eq!(unsafe { libc::kill(rank1, libc::SIGKILL) }, 0);
    let text = ended(&cluster, &log, "cut", Duration::from_secs(30));
    assert!(
        text.contains("task 1: Killed") && !text.contains(&format!("{ENDED} 0")),
        "the lost rank is not named, or the job succeeded:\n{text}"
    );
    assert!(
        !out.join("sine.json").exists(),
        "killed after the study ended"
    );

    // The same command again (what a requeue runs, too) resumes from the checkpoint.
    let log = sbatch(&cluster, d, "again", &out, &study);
    let text = ended(&cluster, &log, "again", Duration::from_secs(120));
    assert!(text.contains(&format!("{ENDED} 0")), "{text}");
    assert!(text.contains("resumed after generation"), "{text}");
    assert_eq!(results(&out, "sine"), results(&whole, "sine"), "resumed");
}
