//! Shared by the optimiser's end-to-end tests: seat.fmu, variants of it, C test FMUs.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

// `SEAT_FMU`, or seat.fmu assembled from the seat library cargo built for this run (a
// dev-dependency for that reason), shared with the seat's own tests (the test-support crate).
#[allow(unused_imports)] // only fmi3.rs assembles an archive from the library
pub use fmu_file::built_library;
pub use fmu_file::fmu_path as seat_fmu;
use test_support::fmu_file;

/// `vehicle_seat.ssp`: beside `SEAT_FMU` when that is set (`scripts/test.sh`: the shipped
/// system), else made once per test binary from this build's seat and vehicle libraries by
/// `scripts/make_ssp.py`, as `scripts/build-fmu.sh` makes it.
pub fn system_ssp() -> PathBuf {
    static PATH: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PATH.get_or_init(|| {
        let seat = seat_fmu();
        if std::env::var_os("SEAT_FMU").is_some() {
            return seat.with_file_name("vehicle_seat.ssp");
        }
        let vehicle = fmu_file::assemble(
            "vehicle",
            "modelDescription/vehicle/modelDescription.xml",
            &fmu_file::built_library("vehicle"),
        );
        let ssp = seat.with_extension("ssp");
        let part = seat.with_extension(format!("ssp.{}.part", std::process::id()));
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scripts/make_ssp.py");
        let out = std::process::Command::new("python3")
            .arg(&script)
            .args([&vehicle, &seat, &part])
            .output()
            .expect("python3 runs scripts/make_ssp.py");
        assert!(
            out.status.success(),
            "make_ssp.py failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::rename(&part, &ssp).unwrap();
        ssp
    })
    .clone()
}

/// A copy of seat.fmu with its entries changed: `edit(name, bytes)` returns the new bytes or
/// None to drop the entry; `extra` entries are added.
pub fn variant(
    dir: &Path,
    name: &str,
    edit: impl Fn(&str, Vec<u8>) -> Option<Vec<u8>>,
    extra: &[(&str, &[u8])],
) -> PathBuf {
    let src = std::fs::File::open(seat_fmu()).unwrap();
    let mut zin = zip::ZipArchive::new(src).unwrap();
    let path = dir.join(name);
    let mut zout = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    for i in 0..zin.len() {
        let mut e = zin.by_index(i).unwrap();
        if e.is_dir() {
            continue;
        }
        let mut bytes = vec![];
        std::io::copy(&mut e, &mut bytes).unwrap();
        if let Some(bytes) = edit(e.name(), bytes) {
            zout.start_file(e.name(), opts).unwrap();
            zout.write_all(&bytes).unwrap();
        }
    }
    for (n, b) in extra {
        zout.start_file(*n, opts).unwrap();
        zout.write_all(b).unwrap();
    }
    zout.finish().unwrap();
    path
}

/// A copy of the FMU at `src` with its entries changed: `edit(name, bytes)` returns the new
/// name and bytes, or None to drop the entry.
pub fn variant_of(
    src: &Path,
    dir: &Path,
    name: &str,
    edit: impl Fn(&str, Vec<u8>) -> Option<(String, Vec<u8>)>,
) -> PathBuf {
    let mut zin = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let path = dir.join(name);
    let mut zout = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    for i in 0..zin.len() {
        let mut e = zin.by_index(i).unwrap();
        if e.is_dir() {
            continue;
        }
        let mut bytes = vec![];
        std::io::copy(&mut e, &mut bytes).unwrap();
        if let Some((n, bytes)) = edit(e.name(), bytes) {
            zout.start_file(n, opts).unwrap();
            zout.write_all(&bytes).unwrap();
        }
    }
    zout.finish().unwrap();
    path
}

pub fn edit_xml(f: impl Fn(String) -> String) -> impl Fn(&str, Vec<u8>) -> Option<Vec<u8>> {
    move |name, bytes| {
        Some(if name == "modelDescription.xml" {
            f(String::from_utf8(bytes).unwrap()).into_bytes()
        } else {
            bytes
        })
    }
}

/// The FMI 2.0 standard's C headers, which the test FMUs in `tests/fmus` are compiled against.
pub fn fmi2_headers() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/include")
}

/// A test FMU built here from `tests/fmus/NAME.c` and `tests/fmus/NAME.xml` (its model
/// description, edited by `xml`), compiled with the C compiler (`$CC`, else `cc`) into
/// `binaries/<platform>/NAME.so` (FMI 2.0's or FMI 3.0's platform name, as the description
/// says), zipped as `dir/FILE`.
pub fn c_fmu(dir: &Path, name: &str, file: &str, xml: impl Fn(String) -> String) -> PathBuf {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fmus");
    let lib = dir.join(format!("{file}{}", std::env::consts::DLL_SUFFIX));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = std::process::Command::new(&cc)
        .args([
            "-shared",
            "-fPIC",
            "-O2",
            "-fvisibility=hidden",
            "-std=c99",
            "-Wall",
        ])
        .arg("-I")
        .arg(fmi2_headers())
        .arg("-o")
        .arg(&lib)
        .arg(src.join(format!("{name}.c")))
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler {cc}: {e}"));
    assert!(
        out.status.success(),
        "{cc} failed on {name}.c: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = xml(std::fs::read_to_string(src.join(format!("{name}.xml"))).unwrap());
    // FMI 3.0 names the platform folders by architecture and system.
    let platform = match (std::env::consts::OS, md.contains("fmiVersion=\"3.0\"")) {
        ("macos", false) => "darwin64",
        ("windows", false) => "win64",
        (_, false) => "linux64",
        ("macos", true) => "x86_64-darwin",
        ("windows", true) => "x86_64-windows",
        (_, true) => "x86_64-linux",
    };
    let path = dir.join(format!("{file}.fmu"));
    let mut zout = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    zout.start_file("modelDescription.xml", opts).unwrap();
    zout.write_all(md.as_bytes()).unwrap();
    zout.start_file(
        format!("binaries/{platform}/{name}{}", std::env::consts::DLL_SUFFIX),
        opts,
    )
    .unwrap();
    zout.write_all(&std::fs::read(&lib).unwrap()).unwrap();
    zout.finish().unwrap();
    path
}

/// The optimiser binary run with `args`, to its end.
pub fn optimiser(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args(args)
        .output()
        .unwrap()
}

/// Asserts the run exited 0, showing its stderr if not.
pub fn ok(out: &Output) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `tests/fmus/faulty.c` compiled to `dir/name` with fault `mode` for LO <= p < HI (the modes:
/// the `FAULT` cases in faulty.c).
pub fn faulty_library(dir: &Path, name: &str, mode: u32, lo: f64, hi: f64) -> PathBuf {
    faulty_library_with(dir, name, mode, lo, hi, &[])
}

/// As [`faulty_library`], with more `-D` definitions (`SLEEP_NS=20000000L`, say).
pub fn faulty_library_with(
    dir: &Path,
    name: &str,
    mode: u32,
    lo: f64,
    hi: f64,
    defines: &[&str],
) -> PathBuf {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fmus");
    let so = dir.join(name);
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(&cc)
        .args(["-shared", "-fPIC", "-O1", "-fvisibility=hidden"])
        .arg(format!("-DFAULT={mode}"))
        .arg(format!("-DLO={lo:?}"))
        .arg(format!("-DHI={hi:?}"))
        .args(defines.iter().map(|d| format!("-D{d}")))
        .arg("-I")
        .arg(fmi2_headers())
        .arg(src.join("faulty.c"))
        .arg("-o")
        .arg(&so)
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler {cc}: {e}"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    so
}

/// faulty.fmu around the library `so` (from [`faulty_library`]), as `path`.
pub fn faulty_fmu_of(so: &Path, path: &Path) -> PathBuf {
    let mut z = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    z.start_file("modelDescription.xml", opts).unwrap();
    z.write_all(
        &std::fs::read(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fmus/faulty.xml"))
            .unwrap(),
    )
    .unwrap();
    z.start_file("binaries/linux64/faulty.so", opts).unwrap();
    z.write_all(&std::fs::read(so).unwrap()).unwrap();
    z.finish().unwrap();
    path.to_path_buf()
}

/// The study the tests run on faulty.fmu: its parameter `p`, `peak(y)`, a short sine floor
/// bound to its inputs (bound here: an input is bound only by `--input`, a study file or the
/// FMU's default studies, and faulty.fmu carries none).
pub const FAULTY_STUDY: [&str; 14] = [
    "--param",
    "p=0..1",
    "--objective",
    "1*peak(y)",
    "--excitation",
    "sine:a=0.025,d=0.8,v=6.38",
    "--input",
    "x_b=x",
    "--input",
    "v_b=v",
    "--stop-time",
    "0.1",
    "--step",
    "0.01",
];

/// `optimiser`'s arguments for [`FAULTY_STUDY`] on `fmu`, `population` × `generations`
/// from `seed`.
pub fn faulty_study(fmu: &Path, population: usize, generations: usize, seed: u64) -> Vec<String> {
    let [p, g, s] = [population as u64, generations as u64, seed].map(|n| n.to_string());
    ["--fmu".into(), fmu.to_str().unwrap().into()]
        .into_iter()
        .chain(FAULTY_STUDY.map(String::from))
        .chain([
            "--population".into(),
            p,
            "--generations".into(),
            g,
            "--seed".into(),
            s,
        ])
        .collect()
}

/// The objective `w·peak(der_x) + rms(x)` of `dx/dt = -k x`, `x(0) = x0`, sampled at
/// `t_j = j h`, `j = 0..=n`: `peak(der_x) = k x0` at t = 0, and the rms a geometric sum.
pub fn decay_objective(k: f64, x0: f64, w: f64, h: f64, n: usize) -> f64 {
    let q = (-2.0 * k * h).exp();
    let sum = (1.0 - q.powi(n as i32 + 1)) / (1.0 - q);
    // rms by the trapezoidal rule over the n steps: half weight at both ends.
    let trapezoid = sum - 0.5 * (1.0 + q.powi(n as i32));
    x0 * (w * k + (trapezoid / n as f64).sqrt())
}

/// Study `study`'s results in `out` as compared across engines and rank counts: the JSON but
/// for the wall time and the thread count, the generations CSV but for its time column, and
/// the Pareto CSV where there is one.
pub fn comparable_results(
    out: &Path,
    study: &str,
) -> (serde_json::Value, Vec<String>, Option<String>) {
    let path = |suffix: &str| out.join(format!("{study}{suffix}"));
    let read = |suffix: &str| {
        std::fs::read_to_string(path(suffix))
            .unwrap_or_else(|e| panic!("{study}{suffix} in {}: {e}", out.display()))
    };
    let mut json: serde_json::Value = serde_json::from_str(&read(".json")).unwrap();
    let o = json.as_object_mut().unwrap();
    o.remove("time");
    o.remove("threads");
    let rows = read("-generations.csv")
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect();
    (
        json,
        rows,
        std::fs::read_to_string(path("-pareto.csv")).ok(),
    )
}

/// Rank 1's process id, as an MPI run logs it in `log_text`, and the generation of the
/// checkpoint `ck`, once both are there.
pub fn rank1_and_generation(log_text: &str, ck: &Path) -> Option<(i32, u64)> {
    let pid = log_text
        .split("MPI rank 1 of 2 (pid ")
        .nth(1)
        .and_then(|t| t.split(')').next())
        .and_then(|p| p.parse::<i32>().ok())?;
    let generation = std::fs::read_to_string(ck)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["generation"].as_u64())?;
    Some((pid, generation))
}
