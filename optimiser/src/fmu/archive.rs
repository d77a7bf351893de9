//! Unpacking an FMU archive into a temporary folder, refusing entries whose path would leave it.

use super::FmuError;
use std::fs::{self, File};
use std::io;
use std::path::Path;

pub fn unpack(path: &Path) -> Result<tempfile::TempDir, FmuError> {
    let file = File::open(path).map_err(FmuError::Open)?;
    let mut zip = zip::ZipArchive::new(file)?;
    let dir = tempfile::Builder::new()
        .prefix("optimiser-fmu-")
        .tempdir()
        .map_err(FmuError::Unpack)?;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i)?;
        // enclosed_name() is None for absolute paths and for paths with `..` that leave the folder.
        let rel = entry
            .enclosed_name()
            .ok_or_else(|| FmuError::UnsafeEntry(entry.name().to_string()))?;
        let out = dir.path().join(rel);
        if entry.is_dir() {
            fs::create_dir_all(&out).map_err(FmuError::Unpack)?;
        } else {
            if let Some(parent) = out.parent() {
                fs::create_dir_all(parent).map_err(FmuError::Unpack)?;
            }
            let mut f = File::create(&out).map_err(FmuError::Unpack)?;
            io::copy(&mut entry, &mut f).map_err(FmuError::Unpack)?;
        }
    }
    Ok(dir)
}
