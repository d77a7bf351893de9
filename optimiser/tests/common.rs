//! Shared by the optimiser's end-to-end tests: the built seat.fmu.
#![allow(dead_code)]

use std::path::PathBuf;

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
