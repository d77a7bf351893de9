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

/// `CARGO_TARGET_TMPDIR/<name>-<test>.fmu` (an example's own folder for an example): the
/// repository's model description `xml` (relative to the repository) and `lib` as
/// `binaries/<platform>/<name>.<so>`. Written aside and renamed, so a test binary running at
/// the same time never sees half an archive.
pub fn assemble(name: &str, xml: &str, lib: &Path) -> PathBuf {
    let xml_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(xml);
    let xml = std::fs::read(&xml_path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", xml_path.display()));
    let binary =
        std::fs::read(lib).unwrap_or_else(|e| panic!("cannot read {}: {e}", lib.display()));
    let exe = std::env::current_exe().unwrap();
    let stem = exe.file_stem().unwrap().to_string_lossy();
    let dir = match option_env!("CARGO_TARGET_TMPDIR") {
        Some(d) => PathBuf::from(d),
        None => exe.parent().unwrap().to_path_buf(),
    };
    std::fs::create_dir_all(&dir).unwrap();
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
    for (name, bytes) in [("modelDescription.xml", &xml), (so.as_str(), &binary)] {
        zip.start_file(name, opts).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
    std::fs::rename(&part, &fmu).unwrap();
    fmu
}
