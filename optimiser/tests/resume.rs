//! `kill -9` in the middle of a run, then `optimiser --resume OUT`: the results equal those
//! of the same run left alone (the optimum and every count in the JSON, the generations CSV
//! but for its time column); a finished study is not run again.

mod common;
use common::ok;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn args(out: &Path) -> Vec<String> {
    let fmu = common::seat_fmu();
    [
        "--fmu",
        fmu.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--excitation",
        "sine",
        "--excitation",
        "step",
        "--population",
        "40",
        "--generations",
        "16",
        "--mutation-rate",
        "0.4",
        "--seed",
        "5",
        "--threads",
        "2",
        "--no-report",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run(args: &[String]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args(args)
        .output()
        .unwrap()
}

/// The checkpoint's generation, when there is one.
fn generation(path: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["generation"].as_u64()
}

/// What must not depend on the interruption: the JSON but for the wall time, and the
/// generations CSV but for its time column.
fn results(out: &Path, study: &str) -> (serde_json::Value, Vec<String>) {
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join(format!("{study}.json"))).unwrap())
            .unwrap();
    json.as_object_mut().unwrap().remove("time");
    let csv = std::fs::read_to_string(out.join(format!("{study}-generations.csv"))).unwrap();
    let rows = csv
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect();
    (json, rows)
}

/// Starts the run and kills it with SIGKILL once `study`'s checkpoint has passed `after`.
fn kill_after(args: &[String], out: &Path, study: &str, after: u64) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let ck = out.join(format!("{study}.checkpoint.json"));
    let start = Instant::now();
    while generation(&ck).is_none_or(|g| g < after) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(start.elapsed() < Duration::from_secs(120), "no checkpoint");
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(
        !out.join(format!("{study}.json")).exists(),
        "killed after {study} was finished"
    );
}

#[test]
fn killed_and_resumed_equals_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    ok(&run(&args(&whole)));

    // Killed during the first study, then during the second.
    let cut = dir.path().join("cut");
    kill_after(&args(&cut), &cut, "sine", 3);
    assert!(!cut.join("step.checkpoint.json").exists());
    let resume = || run(&["--resume".into(), cut.to_str().unwrap().into()]);
    // Resumed, and killed again during the second study.
    let mut child = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args(["--resume", cut.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let ck = cut.join("step.checkpoint.json");
    let start = Instant::now();
    while generation(&ck).is_none_or(|g| g < 2) {
        assert!(child.try_wait().unwrap().is_none(), "ended before the kill");
        assert!(start.elapsed() < Duration::from_secs(120));
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(cut.join("sine.json").exists() && !cut.join("step.json").exists());
    let sine_written = std::fs::metadata(cut.join("sine.json"))
        .unwrap()
        .modified()
        .unwrap();

    let last = resume();
    ok(&last);
    let err = String::from_utf8_lossy(&last.stderr);
    assert!(
        err.contains("study sine: finished before, not run again")
            && err.contains("study step: resumed after generation"),
        "{err}"
    );
    // The finished study's files are left as they were.
    assert_eq!(
        std::fs::metadata(cut.join("sine.json"))
            .unwrap()
            .modified()
            .unwrap(),
        sine_written
    );
    for study in ["sine", "step"] {
        let (a, b) = (results(&whole, study), results(&cut, study));
        // Only the output folder, in the settings' echo, may differ: none is recorded.
        assert_eq!(a.0["optimum"], b.0["optimum"], "{study}");
        assert_eq!(a.0, b.0, "{study}: the JSON but for its time");
        assert_eq!(a.1, b.1, "{study}: the generations CSV but for its time");
        assert!(a.1.len() > 5);
    }
    // Resuming a finished run runs nothing and changes nothing.
    let again = resume();
    ok(&again);
    assert!(String::from_utf8_lossy(&again.stderr).contains("study step: finished before"));
    assert_eq!(results(&cut, "step"), results(&whole, "step"));

    // Another command line is refused beside --resume; a folder without a run is named.
    let both = run(&[
        "--resume".into(),
        cut.to_str().unwrap().into(),
        "--seed".into(),
        "2".into(),
    ]);
    assert_eq!(both.status.code(), Some(2));
    let none = run(&["--resume".into(), dir.path().to_str().unwrap().into()]);
    assert_eq!(none.status.code(), Some(2));
    let err = String::from_utf8_lossy(&none.stderr);
    assert!(
        err.contains("run.json") && err.contains("--out folder of an earlier run"),
        "{err}"
    );
}

#[test]
fn resume_refuses_a_changed_fmu_and_a_refused_run_leaves_no_run_json() {
    let dir = tempfile::tempdir().unwrap();
    // A copy of the FMU that can change under the run.
    let fmu = dir.path().join("seat.fmu");
    std::fs::copy(common::seat_fmu(), &fmu).unwrap();
    let out = dir.path().join("out");
    let args: Vec<String> = [
        "--fmu",
        fmu.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--excitation",
        "sine",
        "--population",
        "8",
        "--generations",
        "2",
        "--threads",
        "1",
        "--no-report",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    ok(&run(&args));
    // The same FMU resumes (the study finished: nothing to do).
    let resume = ["--resume".to_string(), out.to_str().unwrap().to_string()];
    ok(&run(&resume));
    // The FMU rebuilt: the same model with one more file, so another SHA-256.
    {
        let mut old =
            zip::ZipArchive::new(std::fs::File::open(common::seat_fmu()).unwrap()).unwrap();
        let mut new = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
        for i in 0..old.len() {
            new.raw_copy_file(old.by_index(i).unwrap()).unwrap();
        }
        new.start_file(
            "documentation/rebuilt.txt",
            zip::write::SimpleFileOptions::default(),
        )
        .unwrap();
        std::io::Write::write_all(&mut new, b"rebuilt").unwrap();
        new.finish().unwrap();
    }
    let refused = run(&resume);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{err}");
    assert!(
        err.contains("the FMU changed since the checkpoint"),
        "{err}"
    );

    // A name the FMU does not have is refused before run.json is written.
    let out2 = dir.path().join("out2");
    let mut bad = args.clone();
    bad[3] = out2.to_str().unwrap().to_string();
    bad.extend(["--param".to_string(), "no_such_parameter=1..2".to_string()]);
    let refused = run(&bad);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("no_such_parameter"));
    assert!(
        !out2.join("run.json").exists(),
        "a refused run left run.json"
    );
}

/// An NSGA-II study: two objectives, two constraints.
fn pareto_args(out: &Path) -> Vec<String> {
    let fmu = common::seat_fmu();
    [
        "--fmu",
        fmu.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--excitation",
        "sine",
        "--stop-time",
        "1",
        "--objective",
        "rms(wk(a1))",
        "--objective",
        "peak(ssws)",
        "--constraint",
        "peak(ssws) <= 0.015",
        "--constraint",
        "peak(sag) <= 0.05",
        "--population",
        "16",
        "--generations",
        "14",
        "--seed",
        "9",
        "--threads",
        "2",
        "--no-report",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

#[test]
fn a_killed_nsga2_study_resumes_and_ends_as_if_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    ok(&run(&pareto_args(&whole)));

    let cut = dir.path().join("cut");
    kill_after(&pareto_args(&cut), &cut, "sine", 4);
    let ck = cut.join("sine.checkpoint.json");
    let at = generation(&ck).unwrap();
    assert!((4..14).contains(&at), "killed at generation {at}");
    let resumed = run(&["--resume".into(), cut.to_str().unwrap().into()]);
    ok(&resumed);
    // It went on from the checkpoint (a restart would end the same, deterministic as it is).
    let err = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        err.contains(&format!("study sine: resumed after generation {at} of 14")),
        "{err}"
    );
    let (a, b) = (results(&whole, "sine"), results(&cut, "sine"));
    assert!(
        a.0["front"].as_array().is_some_and(|f| f.len() > 1),
        "a front"
    );
    assert_eq!(a.0["front"], b.0["front"], "the front");
    assert_eq!(a.0["hypervolume"], b.0["hypervolume"]);
    assert_eq!(a.0, b.0, "the JSON but for its time");
    assert_eq!(a.1, b.1, "the generations CSV but for its time");
    assert_eq!(a.1.len(), 16, "a header and 15 populations");
    let front = |d: &Path| std::fs::read_to_string(d.join("sine-pareto.csv")).unwrap();
    assert_eq!(front(&whole), front(&cut));
    // The finished checkpoint is NSGA-II's; resuming again runs nothing.
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&ck).unwrap()).unwrap();
    assert_eq!(v["finished"], true);
    assert_eq!(v["generation"], 14);
    assert_eq!(v["nsga2"]["told"], 15);
    let again = run(&["--resume".into(), cut.to_str().unwrap().into()]);
    ok(&again);
    assert!(String::from_utf8_lossy(&again.stderr).contains("study sine: finished before"));
    assert_eq!(results(&cut, "sine"), results(&whole, "sine"));
}
