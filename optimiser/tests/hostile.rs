//! The optimiser against hostile archives and absurd settings, as a user would meet them:
//! each is refused with exit code 2 and a message naming what is wrong and the cap or flag,
//! at once (before any simulation), and no temporary folder stays behind, whether the run
//! ends normally, on an error, or on SIGINT or SIGTERM. Paths need not be UTF-8.

mod common;
use std::ffi::{OsStr, OsString};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Far longer than any refusal takes (milliseconds), short enough that a run that went on
/// to simulate is caught rather than waited for.
const GENEROUS: Duration = Duration::from_secs(60);

fn optimiser(tmp: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_optimiser"));
    c.env("TMPDIR", tmp)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    c
}

/// Kills the child if a test fails before it ends.
struct Running(Option<Child>);

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(c) = self.0.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Runs to the end, or fails the test if it is still running after [`GENEROUS`].
fn run(mut cmd: Command) -> Output {
    let mut child = Running(Some(cmd.spawn().unwrap()));
    let start = Instant::now();
    loop {
        let c = child.0.as_mut().unwrap();
        if c.try_wait().unwrap().is_some() {
            return child.0.take().unwrap().wait_with_output().unwrap();
        }
        assert!(
            start.elapsed() < GENEROUS,
            "still running after {GENEROUS:?}: the setting was not refused up front"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn refused(out: &Output, words: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    // Notices (e.g. folders left by killed runs, removed) may come first.
    assert!(
        err.lines().any(|l| l.starts_with("optimiser: error: ")),
        "{err}"
    );
    for w in words {
        assert!(err.contains(w), "stderr does not mention {w:?}: {err}");
    }
    assert!(
        out.stdout.is_empty(),
        "a study ran: {}",
        String::from_utf8_lossy(&out.stdout)
    );
}

fn entries_in(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect()
}

fn assert_empty(tmp: &Path) {
    let left = entries_in(tmp);
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// seat.fmu's entries with `before` ahead of them (an archive is unpacked in order) and its
/// description edited by `xml`.
fn fmu_with(
    dir: &Path,
    name: &str,
    before: &[(String, Vec<u8>)],
    xml: impl Fn(String) -> String,
) -> PathBuf {
    let mut zin = zip::ZipArchive::new(std::fs::File::open(common::seat_fmu()).unwrap()).unwrap();
    let path = dir.join(name);
    let mut zout = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (n, b) in before {
        zout.start_file(n.as_str(), opts).unwrap();
        zout.write_all(b).unwrap();
    }
    for i in 0..zin.len() {
        let mut e = zin.by_index(i).unwrap();
        if e.is_dir() || before.iter().any(|(n, _)| n == e.name()) {
            continue;
        }
        let mut bytes = vec![];
        std::io::copy(&mut e, &mut bytes).unwrap();
        if e.name() == "modelDescription.xml" {
            bytes = xml(String::from_utf8(bytes).unwrap()).into_bytes();
        }
        zout.start_file(e.name(), opts).unwrap();
        zout.write_all(&bytes).unwrap();
    }
    zout.finish().unwrap();
    path
}

fn same(x: String) -> String {
    x
}

fn identifier(id: &str) -> impl Fn(String) -> String + '_ {
    move |x| {
        assert!(x.contains("modelIdentifier=\"seat\""));
        x.replace(
            "modelIdentifier=\"seat\"",
            &format!("modelIdentifier=\"{id}\""),
        )
    }
}

/// A shared library that writes the file named by OPTIMISER_TEST_MARKER when it is loaded.
fn marker_library(dir: &Path) -> PathBuf {
    let src = dir.join("evil.c");
    std::fs::write(
        &src,
        r#"#include <stdio.h>
#include <stdlib.h>
__attribute__((constructor)) static void loaded(void) {
    const char *m = getenv("OPTIMISER_TEST_MARKER");
    FILE *f = m ? fopen(m, "w") : NULL;
    if (f) { fputs("loaded\n", f); fclose(f); }
}
"#,
    )
    .unwrap();
    let lib = dir.join("x").join("evil.so");
    std::fs::create_dir_all(lib.parent().unwrap()).unwrap();
    let cc = std::env::var_os("CC").unwrap_or_else(|| "cc".into());
    let st = Command::new(cc)
        .args(["-shared", "-fPIC", "-o"])
        .arg(&lib)
        .arg(&src)
        .status()
        .expect("a C compiler (cc, or CC) to build the test library");
    assert!(st.success());
    lib
}

#[test]
fn a_model_identifier_that_is_not_a_plain_file_name_is_refused_before_any_library_is_loaded() {
    let dir = tempfile::tempdir().unwrap();
    let (d, tmp) = (dir.path(), dir.path().join("tmp"));
    std::fs::create_dir(&tmp).unwrap();
    let lib = marker_library(d);
    let marker = d.join("loaded");

    // The control: the same library as the FMU's own binary is loaded, and the marker shows it.
    let own = fmu_with(
        d,
        "own.fmu",
        &[(
            "binaries/linux64/evil.so".into(),
            std::fs::read(&lib).unwrap(),
        )],
        identifier("evil"),
    );
    let mut c = optimiser(&tmp);
    c.env("OPTIMISER_TEST_MARKER", &marker)
        .arg("--fmu")
        .arg(&own);
    refused(&run(c), &["does not export"]);
    assert!(marker.exists(), "the control library was not loaded");
    std::fs::remove_file(&marker).unwrap();
    assert_empty(&tmp);

    // From binaries/linux64/ in the unpacked folder, enough `..` reach the root; then the
    // library's own path (without its extension, which the optimiser adds).
    let climb = format!(
        "{}{}",
        "../".repeat(40),
        lib.with_extension("")
            .to_str()
            .unwrap()
            .trim_start_matches('/')
    );
    let absolute = lib.with_extension("").to_str().unwrap().to_string();
    for (i, id) in [climb.as_str(), absolute.as_str(), "..", "x\\evil", ""]
        .into_iter()
        .enumerate()
    {
        let fmu = fmu_with(d, &format!("bad{i}.fmu"), &[], identifier(id));
        let mut c = optimiser(&tmp);
        c.env("OPTIMISER_TEST_MARKER", &marker)
            .arg("--fmu")
            .arg(&fmu);
        let shown = format!("modelIdentifier=\"{}\"", id.escape_debug());
        refused(&run(c), &[&shown, "not a plain file name"]);
        assert!(
            !marker.exists(),
            "{id:?}: a library outside the archive was loaded"
        );
        assert_empty(&tmp);
    }
}

/// Rewrites the uncompressed size that `name`'s local header and central directory entry
/// declare.
fn declare_size(archive: &Path, name: &str, size: u32) {
    let mut bytes = std::fs::read(archive).unwrap();
    let n = name.as_bytes();
    let mut patched = 0;
    for i in 0..bytes.len().saturating_sub(46 + n.len()) {
        // Where the uncompressed size, the name's length and the name are.
        let (at, len_at, name_at) = match &bytes[i..i + 4] {
            [0x50, 0x4b, 0x03, 0x04] => (22, 26, 30),
            [0x50, 0x4b, 0x01, 0x02] => (24, 28, 46),
            _ => continue,
        };
        let len = u16::from_le_bytes([bytes[i + len_at], bytes[i + len_at + 1]]) as usize;
        if len == n.len() && &bytes[i + name_at..i + name_at + len] == n {
            bytes[i + at..i + at + 4].copy_from_slice(&size.to_le_bytes());
            patched += 1;
        }
    }
    assert_eq!(patched, 2, "both headers of {name}");
    std::fs::write(archive, bytes).unwrap();
}

#[test]
fn a_zip_bomb_is_stopped_at_the_cap_and_the_cap_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let (d, tmp) = (dir.path(), dir.path().join("tmp"));
    std::fs::create_dir(&tmp).unwrap();
    // 24 MiB of zeros that deflate to a few KiB, declared as 100 bytes: only counting the
    // bytes as they are written can stop it.
    let bomb = vec![0u8; 24 << 20];
    let fmu = fmu_with(d, "bomb.fmu", &[("resources/bomb.bin".into(), bomb)], same);
    let size = std::fs::metadata(&fmu).unwrap().len();
    let base = std::fs::metadata(common::seat_fmu()).unwrap().len();
    assert!(size < base + 100_000, "{size} bytes: not a small archive");
    declare_size(&fmu, "resources/bomb.bin", 100);
    let mut c = optimiser(&tmp);
    c.arg("--fmu").arg(&fmu).args(["--max-unpacked-size", "4M"]);
    let out = run(c);
    refused(
        &out,
        &[
            "resources/bomb.bin",
            "the cap on the total unpacked size, 4194304 bytes (4 MiB)",
            "--max-unpacked-size",
            "declares 100",
        ],
    );
    // Stopped one byte past what was left of the cap.
    let err = String::from_utf8_lossy(&out.stderr);
    let written: u64 = err
        .split("stopped after writing ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!(written <= (4 << 20) + 1, "{written} bytes written");
    assert_empty(&tmp);

    // At the default caps, an entry whose header declares 3 GiB is refused before a byte of
    // it is written: 512 MiB is one entry's cap.
    let big = fmu_with(
        d,
        "big.fmu",
        &[("resources/big.bin".into(), vec![1; 10])],
        same,
    );
    declare_size(&big, "resources/big.bin", 3 << 30);
    let mut c = optimiser(&tmp);
    c.arg("--fmu").arg(&big);
    refused(
        &run(c),
        &[
            "resources/big.bin",
            "the cap on one entry's unpacked size, 536870912 bytes (512 MiB)",
            "its header declares 3221225472 bytes",
            "--max-entry-size",
        ],
    );
    assert_empty(&tmp);
}

#[test]
fn an_archive_of_too_many_entries_is_refused_before_any_is_unpacked() {
    let dir = tempfile::tempdir().unwrap();
    let (d, tmp) = (dir.path(), dir.path().join("tmp"));
    std::fs::create_dir(&tmp).unwrap();
    let many: Vec<(String, Vec<u8>)> = (0..12_000)
        .map(|i| (format!("resources/{i}.txt"), vec![]))
        .collect();
    let fmu = fmu_with(d, "many.fmu", &many, same);
    let entries = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap())
        .unwrap()
        .len();
    assert!(entries > 12_000);
    let mut c = optimiser(&tmp);
    c.arg("--fmu").arg(&fmu);
    refused(
        &run(c),
        &[
            &format!("{entries} archive entries"),
            "limit of 10000",
            "--max-entries",
        ],
    );
    assert_empty(&tmp);
}

#[test]
fn absurd_settings_are_refused_at_once_with_the_limit_and_the_memory_they_need() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["--population", "1000000000"],
            vec![
                "--population 1000000000",
                "limit of 1000000",
                "GiB of memory",
            ],
        ),
        (
            vec!["--generations", "1000000000"],
            vec![
                "--generations 1000000000",
                "limit of 1000000",
                "GiB of memory",
            ],
        ),
        (
            vec!["--step", "1e-300"],
            vec!["--step 1e-300", "limit of 100000000 steps", "EiB"],
        ),
        (
            vec!["--stop-time", "1e6", "--step", "1e-6"],
            vec![
                "--stop-time 1000000 / --step 1e-6 is 1000000000000 communication steps",
                "limit of 100000000 steps",
                "29.1 TiB of memory",
            ],
        ),
        (
            vec!["--report-grid", "100000"],
            vec![
                "--report-grid 100000",
                "limit of 1000 points per axis",
                "10000000000 simulations",
                "TiB of memory",
            ],
        ),
        (
            vec!["--threads", "100000"],
            vec![
                "--threads 100000",
                "above the limit of",
                "GiB of address space",
            ],
        ),
        // Each under its own cap, together too much.
        (
            vec!["--population", "100000", "--generations", "100000"],
            vec![
                "study sine would need about",
                "TiB of memory",
                "more than the limit of 4 GiB (--max-memory)",
                "the GA's candidates and cache",
            ],
        ),
        (
            vec!["--stop-time", "200", "--step", "0.00001"],
            vec![
                "20000000 steps",
                "more than the limit of 4 GiB (--max-memory)",
            ],
        ),
        (
            vec!["--max-memory", "1M"],
            vec!["more than the limit of 1 MiB (--max-memory)"],
        ),
    ];
    let fmu = common::seat_fmu();
    for (extra, words) in cases {
        let mut c = optimiser(&tmp);
        c.arg("--fmu")
            .arg(&fmu)
            .arg("--out")
            .arg(dir.path().join("out"))
            .args(["--excitation", "sine"])
            .args(&extra);
        refused(&run(c), &words);
        assert_empty(&tmp);
    }
    // A size that is not one.
    let mut c = optimiser(&tmp);
    c.arg("--fmu").arg(&fmu).args(["--max-memory", "lots"]);
    let out = run(c);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected a size in bytes"));
}

#[test]
fn paths_need_not_be_utf8_and_temporary_folders_go_on_a_normal_or_error_exit() {
    use std::os::unix::ffi::OsStrExt;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let odd = |s: &[u8]| d.join(OsStr::from_bytes(s));
    let (tmp, fmu_dir, out) = (odd(b"tmp\xff"), odd(b"fmu\xfe"), odd(b"res\xff"));
    std::fs::create_dir(&tmp).unwrap();
    std::fs::create_dir(&fmu_dir).unwrap();
    let fmu = fmu_dir.join("seat.fmu");
    std::fs::copy(common::seat_fmu(), &fmu).unwrap();
    let mut c = optimiser(&tmp);
    c.arg("--fmu").arg(&fmu).arg("--out").arg(&out).args([
        "--excitation",
        "sine",
        "--generations",
        "2",
        "--population",
        "6",
        "--elite",
        "1",
        "--no-report",
    ]);
    let o = run(c);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("sine.json")).unwrap()).unwrap();
    assert_eq!(json["study"]["ga"]["population"], 6);
    assert!(out.join("sine-generations.csv").is_file());
    assert_empty(&tmp);

    // An error after the FMU was unpacked.
    let mut c = optimiser(&tmp);
    c.arg("--fmu")
        .arg(&fmu)
        .arg("--out")
        .arg(&out)
        .args(["--param", "nope=1..2"]);
    refused(&run(c), &["no Real parameter \"nope\""]);
    assert_empty(&tmp);
}

/// Starts a study that would run for hours, and waits until its FMU is unpacked (the last
/// entry of the archive, the binary, is there whole).
fn long_study(tmp: &Path, fmu: &Path, out: &Path) -> (Running, PathBuf) {
    let mut c = optimiser(tmp);
    c.arg("--fmu").arg(fmu).arg("--out").arg(out).args([
        "--excitation",
        "sine:a=0.025,d=0.8,v=6.38",
        "--generations",
        "100000",
        "--stall-generations",
        "100000",
        "--threads",
        "2",
        "--no-report",
        // One process, one unpacked folder: these tests follow that folder (worker
        // processes, each with a folder of its own, are tests/isolation.rs's and
        // a_killed_runs_dying_worker_folder_is_not_a_live_runs_...'s).
        "--in-process",
    ]);
    let child = Running(Some(c.spawn().unwrap()));
    let so_len = {
        let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
        let size = z.by_name("binaries/linux64/seat.so").unwrap().size();
        size
    };
    let start = Instant::now();
    loop {
        let dirs: Vec<PathBuf> = entries_in(tmp)
            .into_iter()
            .filter(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with("optimiser-fmu-")
            })
            .collect();
        // The run's own folder, by the process its lock names (not another run's worker's).
        let own: Vec<&PathBuf> = dirs
            .iter()
            .filter(|d| optimiser::scratch::owner(d) == Some(child.0.as_ref().unwrap().id()))
            .collect();
        if let [dir] = own.as_slice() {
            let so = dir.join("binaries/linux64/seat.so");
            if std::fs::metadata(&so).map(|m| m.len()).ok() == Some(so_len) {
                // Give it a moment to load the binary and start simulating.
                std::thread::sleep(Duration::from_millis(300));
                return (child, (*dir).clone());
            }
        }
        assert!(start.elapsed() < GENEROUS, "the FMU was never unpacked");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Every file under `dir`, relative.
fn tree(dir: &Path) -> Vec<String> {
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_string_lossy().into_owned());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn only_what_a_run_needs_is_unpacked_and_a_signal_removes_it() {
    let dir = tempfile::tempdir().unwrap();
    let (d, tmp) = (dir.path(), dir.path().join("tmp"));
    std::fs::create_dir(&tmp).unwrap();
    let extra: Vec<(String, Vec<u8>)> = [
        "documentation/notes.html",
        "sources/seat.c",
        "binaries/win64/seat.dll",
        "binaries/linux32/seat.so",
        "model.png",
        "resources/table.csv",
        "resources/sub/more.txt",
    ]
    .iter()
    .map(|n| (n.to_string(), format!("{n} contents").into_bytes()))
    .collect();
    let fmu = fmu_with(d, "extra.fmu", &extra, same);
    for (signal, code) in [("TERM", 143), ("INT", 130), ("HUP", 129)] {
        let out = d.join(format!("out-{signal}"));
        let (mut child, unpacked) = long_study(&tmp, &fmu, &out);
        let files: Vec<String> = tree(&unpacked)
            .into_iter()
            .filter(|f| f != optimiser::scratch::LOCK)
            .collect();
        assert_eq!(
            files,
            [
                "binaries/linux64/seat.so",
                "modelDescription.xml",
                "resources/studies.toml",
                "resources/sub/more.txt",
                "resources/table.csv",
            ],
            "only the description, this platform's binary and the resources"
        );
        let pid = child.0.as_ref().unwrap().id().to_string();
        let st = Command::new("kill")
            .args([&format!("-{signal}"), &pid])
            .status()
            .unwrap();
        assert!(st.success());
        let start = Instant::now();
        let status = loop {
            if let Some(s) = child.0.as_mut().unwrap().try_wait().unwrap() {
                break s;
            }
            assert!(start.elapsed() < GENEROUS, "SIG{signal} did not stop it");
            std::thread::sleep(Duration::from_millis(10));
        };
        let o = child.0.take().unwrap().wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(status.code(), Some(code), "SIG{signal}: {status:?} {err}");
        assert!(err.contains(&format!("stopped by SIG{signal}")), "{err}");
        assert!(!unpacked.exists(), "{} is left", unpacked.display());
        assert_empty(&tmp);
        // No temporary file of an atomic write is left in the output folder either.
        let left: Vec<OsString> = entries_in(&out)
            .into_iter()
            .filter_map(|p| p.file_name().map(|n| n.to_os_string()))
            .filter(|n| n.to_string_lossy().starts_with('.'))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }
}

/// The peak resident memory of a running process, in bytes, as Linux reports it.
fn peak_rss(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[test]
fn the_memory_estimate_bounds_what_a_run_takes() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    // Long histories (5·10⁵ steps) of every output dominate; the GA is tiny. An objective of
    // our own, so every Real output of the FMU is traced.
    let settings = |c: &mut Command| {
        c.arg("--fmu")
            .arg(common::seat_fmu())
            .arg("--out")
            .arg(dir.path().join("out"))
            .args(["--excitation", "sine", "--objective", "rms(a1)"])
            .args(["--stop-time", "50", "--step", "0.0001"])
            .args(["--population", "4", "--elite", "1", "--generations", "0"])
            .args(["--threads", "2", "--no-report"]);
    };
    let mut c = optimiser(&tmp);
    settings(&mut c);
    c.args(["--max-memory", "1"]);
    let out = run(c);
    refused(&out, &["would need about", "MiB of memory"]);
    let err = String::from_utf8_lossy(&out.stderr);
    let estimate: f64 = err
        .split("would need about ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    let estimate = estimate * 1048576.0;

    let mut c = optimiser(&tmp);
    settings(&mut c);
    let mut child = Running(Some(c.spawn().unwrap()));
    let pid = child.0.as_ref().unwrap().id();
    let mut peak = 0;
    let start = Instant::now();
    while child.0.as_mut().unwrap().try_wait().unwrap().is_none() {
        // Monotone while the process lives: the last reading is within a few ms of the end.
        peak = peak.max(peak_rss(pid).unwrap_or(0));
        assert!(start.elapsed() < GENEROUS * 4, "the run did not end");
        std::thread::sleep(Duration::from_millis(5));
    }
    let o = child.0.take().unwrap().wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let peak = peak as f64;
    eprintln!("peak resident {peak} bytes, estimate {estimate} bytes");
    // The program, its libraries and the FMU take some tens of MiB the estimate leaves out.
    let baseline = 64.0 * 1048576.0;
    assert!(
        peak <= estimate + baseline,
        "peak {peak} bytes above the estimate {estimate}"
    );
    assert!(
        peak >= 0.5 * estimate,
        "peak {peak} bytes: the estimate {estimate} is far too high"
    );
}

#[test]
fn help_gives_each_limit_with_its_default() {
    let out = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .arg("--help")
        .output()
        .unwrap();
    let help = String::from_utf8(out.stdout).unwrap();
    for w in [
        "Limits:",
        "--max-unpacked-size <BYTES>",
        "[default: 1G]",
        "--max-entry-size <BYTES>",
        "[default: 512M]",
        "--max-entries <N>",
        "[default: 10000]",
        "--max-memory <BYTES>",
        "[default: 4G]",
        "--report-grid 1000",
        "--threads 64 per core",
    ] {
        assert!(help.contains(w), "--help lacks {w:?}:\n{help}");
    }
}

#[test]
fn a_folder_left_by_kill_9_is_removed_by_the_next_run_and_a_live_runs_is_not() {
    let dir = tempfile::tempdir().unwrap();
    let (d, tmp) = (dir.path(), dir.path().join("tmp"));
    std::fs::create_dir(&tmp).unwrap();
    let fmu = common::seat_fmu();
    let (mut killed, left) = long_study(&tmp, &fmu, &d.join("out-killed"));
    let c = killed.0.as_mut().unwrap();
    c.kill().unwrap(); // SIGKILL: nothing of the optimiser runs.
    c.wait().unwrap();
    assert!(left.is_dir(), "kill -9 leaves the unpacked FMU");

    let (mut live, alive) = long_study_beside(&tmp, &fmu, &d.join("out-live"), &left);
    // A run refused up front still sweeps first.
    let mut c = optimiser(&tmp);
    c.arg("--fmu")
        .arg(&fmu)
        .args(["--population", "1000000000"]);
    let out = run(c);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("error: --population 1000000000"), "{err}");
    assert!(
        err.contains("removed 1 unpacked FMU folder(s) left by killed runs"),
        "{err}"
    );
    assert!(!left.exists(), "{} is left", left.display());
    assert!(alive.is_dir(), "a live run's folder was removed");

    let pid = live.0.as_ref().unwrap().id().to_string();
    assert!(Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .unwrap()
        .success());
    let status = live.0.take().unwrap().wait().unwrap();
    assert_eq!(status.code(), Some(143));
    assert_empty(&tmp);
}

/// [`long_study`] while `other` is in the same temporary folder.
fn long_study_beside(tmp: &Path, fmu: &Path, out: &Path, other: &Path) -> (Running, PathBuf) {
    let hidden = tmp.with_extension("aside");
    std::fs::create_dir_all(&hidden).unwrap();
    let parked = hidden.join(other.file_name().unwrap());
    std::fs::rename(other, &parked).unwrap();
    let started = long_study(tmp, fmu, out);
    std::fs::rename(&parked, other).unwrap();
    std::fs::remove_dir(&hidden).unwrap();
    started
}

/// The unpacked FMU folders in `tmp` whose binary is there whole and whose lock file names
/// their process, with that process's id.
fn unpacked_with_owners(tmp: &Path, fmu: &Path) -> Vec<(PathBuf, u32)> {
    let so_len = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap())
        .unwrap()
        .by_name("binaries/linux64/seat.so")
        .unwrap()
        .size();
    entries_in(tmp)
        .into_iter()
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("optimiser-fmu-")
                && std::fs::metadata(p.join("binaries/linux64/seat.so"))
                    .is_ok_and(|m| m.len() == so_len)
        })
        .filter_map(|p| optimiser::scratch::owner(&p).map(|o| (p, o)))
        .collect()
}

/// Waits until `cond` holds (or fails after [`GENEROUS`], saying `what`).
fn wait_for(what: &str, mut cond: impl FnMut() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(start.elapsed() < GENEROUS, "{what}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// With worker processes a run has a folder of its own and one per worker. After `kill -9`
/// of a run its workers remove their folders a moment later: the kill -9 test, following
/// "the one folder there is", took such a dying worker's folder for the next live run's and
/// saw it go. The sweep itself removes only the killed run's folder, never a live run's
/// nor a live run's workers'. Folders are told apart here by the process their lock names
/// (the test's fault, not the sweep's).
#[test]
fn a_killed_runs_dying_worker_folder_is_not_a_live_runs_and_a_sweep_spares_live_workers() {
    let dir = tempfile::tempdir().unwrap();
    let (d, tmp) = (dir.path(), dir.path().join("tmp"));
    std::fs::create_dir(&tmp).unwrap();
    let fmu = common::seat_fmu();
    let start = |out: &str| {
        let mut c = optimiser(&tmp);
        c.arg("--fmu")
            .arg(&fmu)
            .arg("--out")
            .arg(d.join(out))
            .args([
                "--excitation",
                "sine",
                "--generations",
                "100000",
                "--stall-generations",
                "100000",
                "--threads",
                "2",
                "--no-report",
            ]);
        Running(Some(c.spawn().unwrap()))
    };
    // A run and its two workers, each with its folder.
    let mut killed = start("out-killed");
    let k = killed.0.as_ref().unwrap().id();
    let mut folders = vec![];
    wait_for("the killed run's three folders", || {
        folders = unpacked_with_owners(&tmp, &fmu);
        folders.len() == 3 && folders.iter().filter(|(_, o)| *o == k).count() == 1
    });
    let left = folders.iter().find(|(_, o)| *o == k).unwrap().0.clone();
    let c = killed.0.as_mut().unwrap();
    c.kill().unwrap();
    c.wait().unwrap();
    // Its workers see it gone and remove their own folders; the run's own stays.
    wait_for("the killed run's workers' folders to go", || {
        folders.iter().all(|(p, o)| *o == k || !p.exists())
    });
    assert!(left.is_dir(), "kill -9 leaves the run's own folder");

    // The live run sweeps as it starts: the killed run's folder is kept out of its sight.
    let hidden = tmp.with_extension("aside");
    std::fs::create_dir_all(&hidden).unwrap();
    let parked = hidden.join(left.file_name().unwrap());
    std::fs::rename(&left, &parked).unwrap();
    let mut live = start("out-live");
    let l = live.0.as_ref().unwrap().id();
    let mut alive = vec![];
    wait_for("the live run's three folders", || {
        alive = unpacked_with_owners(&tmp, &fmu)
            .into_iter()
            .filter(|(p, _)| *p != left)
            .collect();
        alive.len() == 3 && alive.iter().filter(|(_, o)| *o == l).count() == 1
    });
    std::fs::rename(&parked, &left).unwrap();
    std::fs::remove_dir(&hidden).unwrap();
    // A refused run sweeps first: the killed run's folder goes, the live run's three stay.
    let mut c = optimiser(&tmp);
    c.arg("--fmu")
        .arg(&fmu)
        .args(["--population", "1000000000"]);
    let out = run(c);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("removed 1 unpacked FMU folder(s) left by killed runs"),
        "{err}"
    );
    assert!(!left.exists(), "{} is left", left.display());
    for (p, o) in &alive {
        assert!(
            p.is_dir(),
            "{} of live process {o} was removed",
            p.display()
        );
    }
    let pid = l.to_string();
    assert!(Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .unwrap()
        .success());
    let status = live.0.take().unwrap().wait().unwrap();
    assert_eq!(status.code(), Some(143));
    wait_for("the live run's workers' folders to go", || {
        entries_in(&tmp).is_empty()
    });
}
