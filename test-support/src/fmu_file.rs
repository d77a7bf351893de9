//! Which `seat.fmu` the tests load: `SEAT_FMU` if set (`scripts/test.sh` sets it to the
//! FMU `scripts/build-fmu.sh` ships), else one assembled here from the library cargo has just
//! built for this test run, so that `cargo test` alone tests the code in the tree, a change
//! to the model included.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// `SEAT_FMU`, or `seat.fmu` assembled from this build's `libseat.so` (once per process).
pub fn fmu_path() -> PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| match std::env::var_os("SEAT_FMU") {
        Some(p) => {
            let p = PathBuf::from(p);
            assert!(p.is_file(), "SEAT_FMU={} is not a file", p.display());
            p
        }
        None => assemble(
            "seat",
            "modelDescription/modelDescription.xml",
            &built_library("seat"),
        ),
    })
    .clone()
}

/// The cdylib `name` (this package's, or a dependency's) as cargo built it for this run. A test or benchmark runs as
/// `target/<profile>/deps/<name>-<hash>`, an example as `target/<profile>/examples/<name>`, and
/// cargo builds the package's library, both its crate types, into that `deps` folder before
/// them (wherever the tree is, as under cargo-mutants, which builds a copy).
pub fn built_library(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's own path");
    let dir = exe.parent().expect("the test binary's folder");
    let deps = if dir.ends_with("examples") {
        dir.parent().unwrap().join("deps")
    } else {
        dir.to_path_buf()
    };
    let lib = deps.join(format!(
        "{}{name}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ));
    assert!(
        lib.is_file(),
        "{} does not exist: cargo builds it with the tests (crate-type cdylib); or set SEAT_FMU",
        lib.display()
    );
    lib
}

/// FMI 2.0's folder for this platform's binaries.
fn platform() -> &'static str {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64" | "aarch64") => "linux64",
        ("macos", _) => "darwin64",
        ("windows", "x86_64") => "win64",
        (os, arch) => panic!("no FMI 2.0 binaries folder for {os} on {arch}"),
    }
}

/// This process's own folder, `<base>/fmus/<pid>`, held by an exclusive lock on
/// `<base>/fmus/<pid>.lock` for as long as the process lives (the system frees it when the
/// process ends, however it ends). First, the folders of processes that have ended are
/// removed ([`sweep`]): so the archives the tests assemble, 10 MB each, never pile up;
/// what stays is at most the last run's.
fn own_dir(base: &Path) -> PathBuf {
    static DIR: OnceLock<(PathBuf, std::fs::File)> = OnceLock::new();
    let (dir, _lock) = DIR.get_or_init(|| {
        let root = base.join("fmus");
        std::fs::create_dir_all(&root).unwrap();
        sweep(&root);
        let pid = std::process::id();
        let path = root.join(format!("{pid}.lock"));
        let lock = loop {
            let f = std::fs::File::create(&path).unwrap();
            f.lock().unwrap();
            // A sweep may have taken the new file's lock first and removed it.
            if path.exists() {
                break f;
            }
        };
        let dir = root.join(pid.to_string());
        std::fs::create_dir_all(&dir).unwrap();
        (dir, lock)
    });
    dir.clone()
}

/// Removes each `root/<pid>` folder whose `<pid>.lock` no running process holds, and that
/// lock file, under the lock (so its owner cannot be starting at the same time).
pub fn sweep(root: &Path) {
    let Ok(entries) = std::fs::read_dir(root) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.extension().is_none_or(|e| e != "lock") {
            continue;
        }
        let Ok(f) = std::fs::File::open(&path) else {
            continue;
        };
        if f.try_lock().is_ok() {
            let _ = std::fs::remove_dir_all(path.with_extension(""));
            let _ = std::fs::remove_file(&path);
        }
    }
}

/// `<target>/tmp/fmus/<pid>/<name>-<test>.fmu` ([`own_dir`], removed by a later test run once this process has ended): the
/// repository's model description `xml` (relative to the repository), `lib` as
/// `binaries/<platform>/<name>.<so>` and the files of a `resources/` folder beside the model
/// description, as `scripts/build-fmu.sh` packs them. Written aside and renamed, so a thread of the same test
/// binary never sees half an archive.
pub fn assemble(name: &str, xml: &str, lib: &Path) -> PathBuf {
    let xml_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(xml);
    let xml = std::fs::read(&xml_path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", xml_path.display()));
    let binary =
        std::fs::read(lib).unwrap_or_else(|e| panic!("cannot read {}: {e}", lib.display()));
    let exe = std::env::current_exe().unwrap();
    let stem = exe.file_stem().unwrap().to_string_lossy();
    // The target directory's `tmp` (cargo's CARGO_TARGET_TMPDIR): the binary runs as
    // `<target>/<profile>/deps/<name>` or `<target>/<profile>/examples/<name>`.
    let target = exe
        .ancestors()
        .nth(3)
        .expect("a binary in <target>/<profile>/<folder>");
    let dir = own_dir(&target.join("tmp"));
    let fmu = dir.join(format!("{name}-{stem}.fmu"));
    let part = dir.join(format!("{name}-{stem}.fmu.{}.part", std::process::id()));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&part).unwrap());
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    let so = format!(
        "binaries/{}/{name}{}",
        platform(),
        std::env::consts::DLL_SUFFIX
    );
    let mut entries = vec![("modelDescription.xml".to_string(), xml), (so, binary)];
    if let Ok(dir) = std::fs::read_dir(xml_path.parent().unwrap().join("resources")) {
        let mut files: Vec<_> = dir
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        for f in files {
            let name = format!("resources/{}", f.file_name().unwrap().to_string_lossy());
            entries.push((name, std::fs::read(&f).unwrap()));
        }
    }
    for (name, bytes) in &entries {
        zip.start_file(name.as_str(), opts).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
    std::fs::rename(&part, &fmu).unwrap();
    fmu
}
