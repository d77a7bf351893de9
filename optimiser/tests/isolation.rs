//! Fault isolation with FMUs that misbehave, built here from tests/fmus/faulty.c: for some
//! values of their parameter p, fmi2DoStep segfaults, aborts, exits, hangs, fails or is slow.
//! Each study still ends with exit code 0, the reasons in its results, and exactly the result
//! of the same study on the well-behaved twin that scores those values +inf (an independent
//! run, in process, with no restarts), on 1 and 2 workers. A study where every candidate fails
//! ends with exit code 3.

mod common;
use common::ok;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SEGV: u32 = 1;
const ABORT: u32 = 2;
const HANG: u32 = 3;
const ERROR: u32 = 4;
const SLOW: u32 = 5;
const EXIT: u32 = 6;
const INF: u32 = 7;

/// faulty.fmu compiled with `mode` for LO <= p < HI.
fn faulty_fmu(dir: &Path, mode: u32, lo: f64, hi: f64) -> PathBuf {
    let so = common::faulty_library(dir, &format!("faulty-{mode}-{lo}-{hi}.so"), mode, lo, hi);
    common::faulty_fmu_of(&so, &dir.join(format!("faulty-{mode}-{lo}-{hi}.fmu")))
}

fn optimiser(fmu: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args(common::faulty_study(fmu, 20, 6, 11))
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

struct Result {
    json: serde_json::Value,
    /// The generations CSV without its time column.
    generations: Vec<String>,
}

fn result(out: &Path) -> Result {
    let json =
        serde_json::from_str(&std::fs::read_to_string(out.join("sine.json")).unwrap()).unwrap();
    let csv = std::fs::read_to_string(out.join("sine-generations.csv")).unwrap();
    let generations = csv
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect();
    Result { json, generations }
}

/// Everything of a result that must not depend on how the simulations ran.
fn assert_same(a: &Result, b: &Result, what: &str) {
    for key in [
        "optimum",
        "passive",
        "generations",
        "termination",
        "evaluations",
        "simulations",
        "failures",
    ] {
        assert_eq!(a.json[key], b.json[key], "{what}: {key}");
    }
    assert_eq!(a.generations, b.generations, "{what}: generations CSV");
}

fn examples(r: &Result) -> Vec<String> {
    r.json["failure_examples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap().to_string())
        .collect()
}

#[test]
fn a_crash_abort_exit_or_error_costs_only_its_candidate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let twin = faulty_fmu(d, INF, 0.0, 0.3);
    let twin_out = d.join("twin");
    ok(&optimiser(
        &twin,
        &twin_out,
        &["--in-process", "--threads", "1"],
    ));
    let expected = result(&twin_out);
    let failures = expected.json["failures"].as_u64().unwrap();
    assert!(
        failures >= 3,
        "the faulty range is met: {failures} failures"
    );
    let p = expected.json["optimum"]["params"][0]["value"]
        .as_f64()
        .unwrap();
    assert!(
        (p - 0.7).abs() < 0.05,
        "the optimum p = {p} lies near 0.7, outside the faulty range"
    );

    for (mode, reason, workers) in [
        (SEGV, "worker killed by SIGSEGV", "1"),
        (SEGV, "worker killed by SIGSEGV", "2"),
        (ABORT, "worker aborted (SIGABRT)", "2"),
        (EXIT, "worker exited with code 3", "2"),
        (ERROR, "fmi2DoStep returned fmi2Error (error: p = ", "2"),
    ] {
        let fmu = faulty_fmu(d, mode, 0.0, 0.3);
        let out = d.join(format!("out-{mode}-{workers}"));
        let run = optimiser(&fmu, &out, &["--threads", workers]);
        ok(&run);
        let r = result(&out);
        let what = format!("{reason} on {workers} worker(s)");
        assert_same(&r, &expected, &what);
        let ex = examples(&r);
        assert!(!ex.is_empty(), "{what}");
        for e in &ex {
            assert!(e.contains(reason), "{what}: {e}");
            // "at (p): reason", p in the faulty range.
            let at: f64 = e["at (".len()..e.find(')').unwrap()].parse().unwrap();
            assert!((0.0..0.3).contains(&at), "{what}: {e}");
        }
        // A killed worker's copy of the FMU is removed; nothing is left in the output.
        let names: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    }
}

#[test]
fn a_hang_is_timed_out_and_a_slow_simulation_is_not() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Hangs for p below 0.08: a few candidates, each costing the time limit.
    let twin_out = d.join("twin");
    ok(&optimiser(
        &faulty_fmu(d, INF, 0.0, 0.08),
        &twin_out,
        &["--in-process"],
    ));
    let expected = result(&twin_out);
    assert!(expected.json["failures"].as_u64().unwrap() >= 1);
    let out = d.join("hang");
    let start = std::time::Instant::now();
    ok(&optimiser(
        &faulty_fmu(d, HANG, 0.0, 0.08),
        &out,
        &["--threads", "2", "--sim-timeout", "0.5"],
    ));
    let r = result(&out);
    assert_same(&r, &expected, "hang");
    for e in examples(&r) {
        assert!(e.ends_with(": no answer within 0.5 s"), "{e}");
    }
    let hangs = expected.json["failures"].as_u64().unwrap() as f64;
    assert!(start.elapsed().as_secs_f64() >= 0.5 * hangs / 2.0);

    // 0.2 s for p below 0.25, within a 2 s limit: no failure, the well-behaved result.
    let plain_out = d.join("plain");
    ok(&optimiser(
        &faulty_fmu(d, 0, 0.0, 0.0),
        &plain_out,
        &["--in-process"],
    ));
    let plain = result(&plain_out);
    assert_eq!(plain.json["failures"], 0);
    let out = d.join("slow");
    ok(&optimiser(
        &faulty_fmu(d, SLOW, 0.0, 0.25),
        &out,
        &["--threads", "2", "--sim-timeout", "2"],
    ));
    assert_same(&result(&out), &plain, "slow");
}

#[test]
fn every_candidate_failing_is_exit_code_3() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = faulty_fmu(dir.path(), SEGV, -1.0, 2.0);
    let run = optimiser(&fmu, &dir.path().join("out"), &["--threads", "2"]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{err}");
    assert!(err.contains("every evaluation failed"), "{err}");
    assert!(err.contains("worker killed by SIGSEGV"), "{err}");
    // --sim-timeout must be a time.
    let run = optimiser(&fmu, &dir.path().join("out"), &["--sim-timeout=-1"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--sim-timeout -1"));
}

#[test]
fn workers_that_cannot_start_fail_the_candidates_with_the_reason_and_do_not_hang() {
    use optimiser::cli::{Args, Config};
    use optimiser::resolved::{FmuIdentity, ResolvedStudy};
    use optimiser::worker::{process::Processes, Launch};
    let dir = tempfile::tempdir().unwrap();
    let fmu = faulty_fmu(dir.path(), 0, 0.0, 0.0);
    let config = Config::from_args(Args {
        fmu: Some(fmu.clone()),
        params: vec!["p=0..1".into()],
        excitation: vec!["sine:a=0.025,d=0.8,v=6.38".into()],
        objective: vec!["peak(y)".into()],
        stop_time: Some(0.1),
        step: Some(0.01),
        ..Default::default()
    })
    .unwrap();
    let mut study = ResolvedStudy::new(&config.studies[0], FmuIdentity::of(&fmu).unwrap());
    // A program that is no optimiser: it exits at once, before it is ready.
    let launch = Launch {
        program: "/bin/sh".into(),
        echo_log: false,
        timeout: Some(std::time::Duration::from_secs(5)),
    };
    let mut pool = Processes::new(launch, &study, 2);
    let out = pool.evaluate(&[vec![0.1], vec![0.2], vec![0.3]]);
    assert_eq!(out.len(), 3);
    for o in &out {
        let e = o.as_ref().unwrap_err();
        assert!(
            e.contains("workers in a row ended before they were ready"),
            "{e}"
        );
        assert!(e.contains("worker exited with code"), "{e}");
    }
    // A study the worker cannot build: refused, named.
    let launch = Launch {
        program: env!("CARGO_BIN_EXE_optimiser").into(),
        echo_log: false,
        timeout: None,
    };
    let mut gone = study.clone();
    gone.fmu.path = "/nonexistent/x.fmu".into();
    let mut pool = Processes::new(launch.clone(), &gone, 1);
    let e = pool.evaluate(&[vec![0.5]]).pop().unwrap().unwrap_err();
    assert!(
        e.contains("a worker cannot run the study") && e.contains("/nonexistent/x.fmu"),
        "{e}"
    );
    // An FMU whose bytes are not those the study names: refused, with both hashes.
    let expected = study.fmu.sha256.clone();
    study.fmu.sha256 = "0".repeat(64);
    let mut pool = Processes::new(launch.clone(), &study, 1);
    let e = pool.evaluate(&[vec![0.5]]).pop().unwrap().unwrap_err();
    assert!(
        e.contains("a worker cannot run the study")
            && e.contains(&expected)
            && e.contains(&"0".repeat(64))
            && e.contains("the file changed"),
        "{e}"
    );
}

#[test]
fn help_explains_isolation_resume_and_the_exit_codes() {
    let out = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .arg("--help")
        .output()
        .unwrap();
    let help = String::from_utf8(out.stdout).unwrap();
    for w in [
        "--sim-timeout",
        "0: no limit",
        "a hung FMU stalls the study for a minute at most. [default: 60]",
        "--in-process",
        "--resume <DIR>",
        "worker processes",
        "Exit codes: 0 done; 1 results could not be written; 2 bad input",
        "3 every simulation of a study failed",
    ] {
        assert!(help.contains(w), "--help lacks {w:?}");
    }
    assert!(!help.contains("--worker"), "the worker flag is hidden");
}
