//! Shared by the optimiser's end-to-end tests: the built seat.fmu.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};

pub fn seat_fmu() -> PathBuf {
    let path = std::env::var_os("SEAT_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/seat.fmu")
        });
    assert!(
        path.exists(),
        "{} does not exist: build it with scripts/build-fmu.sh (or set SEAT_FMU)",
        path.display()
    );
    path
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

pub fn edit_xml(f: impl Fn(String) -> String) -> impl Fn(&str, Vec<u8>) -> Option<Vec<u8>> {
    move |name, bytes| {
        Some(if name == "modelDescription.xml" {
            f(String::from_utf8(bytes).unwrap()).into_bytes()
        } else {
            bytes
        })
    }
}
