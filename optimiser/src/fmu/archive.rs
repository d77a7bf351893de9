//! Unpacking an FMU archive into a temporary folder, taking only what a run needs
//! (`modelDescription.xml`, `binaries/<platform>/`, `resources/`) and refusing what could
//! harm the machine: entries whose path would leave the folder, links and other special
//! files, more entries or more bytes than [`ArchiveLimits`] allow. Sizes are counted as the
//! bytes are written, not taken from the archive's headers, which can lie.

use super::{FmuError, Platform};
use crate::scratch::ScratchDir;
use std::ffi::OsStr;
use std::fs::{self, File};
use std::io::{self, Read};
use std::path::{Component, Path};

/// How much an FMU archive may unpack to. The defaults are far above any FMU's needs (a
/// binary and its resources are megabytes, rarely hundreds of them) and far below what
/// fills an ordinary disk or a `/tmp` held in memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ArchiveLimits {
    /// Bytes unpacked in all (`--max-unpacked-size`).
    pub total: u64,
    /// Bytes of one entry unpacked (`--max-entry-size`).
    pub entry: u64,
    /// Entries in the archive, extracted or not (`--max-entries`): a few hundred in a large
    /// FMU with its sources; many thousands are a bomb of empty files.
    pub entries: usize,
}

pub const GIB: u64 = 1 << 30;
pub const MIB: u64 = 1 << 20;

impl Default for ArchiveLimits {
    fn default() -> Self {
        ArchiveLimits {
            total: GIB,
            entry: 512 * MIB,
            entries: 10_000,
        }
    }
}

/// Which cap an archive went past.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cap {
    Total,
    Entry,
}

impl Cap {
    pub fn what(self) -> &'static str {
        match self {
            Cap::Total => "the cap on the total unpacked size",
            Cap::Entry => "the cap on one entry's unpacked size",
        }
    }
}

/// Unpacks the FMU at `path` into a new temporary folder `optimiser-fmu-…`.
pub fn unpack(
    path: &Path,
    platform: Platform,
    limits: &ArchiveLimits,
) -> Result<ScratchDir, FmuError> {
    let file = File::open(path).map_err(FmuError::Open)?;
    let mut zip = zip::ZipArchive::new(io::BufReader::new(file))?;
    let dir = ScratchDir::new(super::SCRATCH_PREFIX).map_err(FmuError::Unpack)?;
    unpack_into(&mut zip, dir.path(), platform, limits)?;
    Ok(dir)
}

/// Whether an entry, by its path's parts, is one a run needs.
fn needed(parts: &[&OsStr], platform: Platform, is_dir: bool) -> bool {
    match parts {
        [name] if !is_dir && *name == "modelDescription.xml" => true,
        [first, ..] if *first == "resources" => true,
        // Both versions' folder for this machine: an FMU of either holds only its own.
        [first, second, ..] if *first == "binaries" => {
            *second == platform.fmi2 || *second == platform.fmi3
        }
        [first] => is_dir && *first == "binaries",
        _ => false,
    }
}

/// What [`unpack_into`] wrote.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct Unpacked {
    pub files: usize,
    pub bytes: u64,
}

pub fn unpack_into<R: Read + io::Seek>(
    zip: &mut zip::ZipArchive<R>,
    dir: &Path,
    platform: Platform,
    limits: &ArchiveLimits,
) -> Result<Unpacked, FmuError> {
    unpack_taking(zip, dir, limits, &|parts, is_dir| {
        needed(parts, platform, is_dir)
    })
}

/// Unpacks the FMU at `path` into the existing folder `dir` (an FMU inside a system's
/// folder), within `limits`.
pub fn unpack_at(
    path: &Path,
    dir: &Path,
    platform: Platform,
    limits: &ArchiveLimits,
) -> Result<Unpacked, FmuError> {
    let file = File::open(path).map_err(FmuError::Open)?;
    let mut zip = zip::ZipArchive::new(io::BufReader::new(file))?;
    fs::create_dir_all(dir).map_err(FmuError::Unpack)?;
    unpack_into(&mut zip, dir, platform, limits)
}

/// Unpacks the SSP at `path` into a new temporary folder: its `SystemStructure.ssd` and its
/// `resources/` (where the FMUs are), under the same caps as an FMU.
pub fn unpack_ssp(path: &Path, limits: &ArchiveLimits) -> Result<(ScratchDir, Unpacked), FmuError> {
    let file = File::open(path).map_err(FmuError::Open)?;
    let mut zip = zip::ZipArchive::new(io::BufReader::new(file))?;
    let dir = ScratchDir::new(super::SCRATCH_PREFIX).map_err(FmuError::Unpack)?;
    let done = unpack_taking(&mut zip, dir.path(), limits, &|parts, is_dir| match parts {
        [name] => !is_dir && *name == "SystemStructure.ssd",
        [first, ..] => *first == "resources",
        _ => false,
    })?;
    Ok((dir, done))
}

fn unpack_taking<R: Read + io::Seek>(
    zip: &mut zip::ZipArchive<R>,
    dir: &Path,
    limits: &ArchiveLimits,
    needed: &dyn Fn(&[&OsStr], bool) -> bool,
) -> Result<Unpacked, FmuError> {
    if zip.len() > limits.entries {
        return Err(FmuError::TooManyEntries {
            count: zip.len(),
            limit: limits.entries,
        });
    }
    let mut done = Unpacked::default();
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i)?;
        let name = entry.name().to_string();
        // enclosed_name() is None for absolute paths, NUL and `..` leaving the folder; `..`
        // anywhere, even one that comes back, has no place in an FMU.
        let rel = entry
            .enclosed_name()
            .filter(|p| {
                p.components()
                    .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
            })
            .ok_or_else(|| FmuError::UnsafeEntry(name.clone()))?;
        let parts: Vec<&OsStr> = rel
            .components()
            .filter_map(|c| match c {
                Component::Normal(p) => Some(p),
                _ => None,
            })
            .collect();
        if parts.is_empty() || !needed(&parts, entry.is_dir()) {
            continue;
        }
        // Only folders and regular files: a link could point anywhere, a device or a pipe
        // is no part of an FMU. Archives that record no file type hold plain files.
        const S_IFMT: u32 = 0o170000;
        let kind = entry.unix_mode().map(|m| m & S_IFMT).unwrap_or(0);
        if entry.is_symlink() || !matches!(kind, 0 | 0o100000 | 0o040000) {
            return Err(FmuError::SpecialEntry(name));
        }
        let out = dir.join(&rel);
        if entry.is_dir() {
            fs::create_dir_all(&out).map_err(FmuError::Unpack)?;
            continue;
        }
        // The declared size refuses an honest bomb before a byte is written; the count
        // below refuses a lying one once the cap is reached.
        let left = limits.total - done.bytes;
        let allowed = limits.entry.min(left);
        let cap = if limits.entry <= left {
            Cap::Entry
        } else {
            Cap::Total
        };
        let declared = entry.size();
        let too_big = |written: u64| FmuError::TooLarge {
            entry: name.clone(),
            declared,
            cap,
            limit: match cap {
                Cap::Total => limits.total,
                Cap::Entry => limits.entry,
            },
            written,
        };
        if declared > allowed {
            return Err(too_big(0));
        }
        if let Some(parent) = out.parent() {
            fs::create_dir_all(parent).map_err(FmuError::Unpack)?;
        }
        let mut f = File::create(&out).map_err(FmuError::Unpack)?;
        let n =
            io::copy(&mut (&mut entry).take(allowed.saturating_add(1)), &mut f).map_err(|e| {
                if e.kind() == io::ErrorKind::InvalidData {
                    FmuError::Zip(zip::result::ZipError::Io(e))
                } else {
                    FmuError::Unpack(e)
                }
            })?;
        if n > allowed {
            return Err(too_big(n));
        }
        done.files += 1;
        done.bytes += n;
    }
    Ok(done)
}

#[cfg(test)]
mod tests {
    const LINUX: Platform = Platform {
        fmi2: "linux64",
        fmi3: "x86_64-linux",
    };

    use super::*;
    use std::io::{Cursor, Write};

    fn archive(entries: &[(&str, &[u8])]) -> zip::ZipArchive<Cursor<Vec<u8>>> {
        let mut w = zip::ZipWriter::new(Cursor::new(vec![]));
        let opts = zip::write::SimpleFileOptions::default();
        for (name, bytes) in entries {
            w.start_file(*name, opts).unwrap();
            w.write_all(bytes).unwrap();
        }
        zip::ZipArchive::new(Cursor::new(w.finish().unwrap().into_inner())).unwrap()
    }

    /// Every regular file under `dir`, relative, with its size on disk.
    fn files(dir: &Path) -> Vec<(String, u64)> {
        let mut out = vec![];
        let mut stack = vec![dir.to_path_buf()];
        while let Some(d) = stack.pop() {
            for e in fs::read_dir(&d).unwrap() {
                let e = e.unwrap();
                let m = e.metadata().unwrap();
                if m.is_dir() {
                    stack.push(e.path());
                } else {
                    let rel = e
                        .path()
                        .strip_prefix(dir)
                        .unwrap()
                        .to_string_lossy()
                        .into_owned();
                    out.push((rel, m.len()));
                }
            }
        }
        out.sort();
        out
    }

    #[test]
    fn only_the_description_this_platforms_binaries_and_resources_are_extracted() {
        let mut zip = archive(&[
            ("modelDescription.xml", b"<x/>"),
            ("binaries/linux64/m.so", b"elf"),
            ("binaries/win64/m.dll", b"pe"),
            ("binaries/x86_64-linux/m.so", b"elf3"),
            ("binaries/x86_64-windows/m.dll", b"pe3"),
            ("resources/table.csv", b"1,2"),
            ("resources/sub/deep.txt", b"d"),
            ("documentation/index.html", b"<html/>"),
            ("sources/m.c", b"int x;"),
            ("model.png", b"png"),
            ("extra/modelDescription.xml", b"no"),
        ]);
        let dir = tempfile::tempdir().unwrap();
        let done = unpack_into(&mut zip, dir.path(), LINUX, &ArchiveLimits::default()).unwrap();
        let expected = [
            ("binaries/linux64/m.so", 3),
            ("binaries/x86_64-linux/m.so", 4),
            ("modelDescription.xml", 4),
            ("resources/sub/deep.txt", 1),
            ("resources/table.csv", 3),
        ];
        let got = files(dir.path());
        let want: Vec<(String, u64)> = expected.iter().map(|(n, s)| (n.to_string(), *s)).collect();
        assert_eq!(got, want);
        assert_eq!(
            done,
            Unpacked {
                files: 5,
                bytes: 15
            }
        );
    }

    /// Rewrites the uncompressed size that the local header and the central directory give
    /// for every entry, as a hostile archive would.
    fn lie_about_sizes(bytes: &mut [u8], size: u32) {
        let mut i = 0;
        while i + 4 <= bytes.len() {
            match &bytes[i..i + 4] {
                [0x50, 0x4b, 0x03, 0x04] => {
                    bytes[i + 22..i + 26].copy_from_slice(&size.to_le_bytes())
                }
                [0x50, 0x4b, 0x01, 0x02] => {
                    bytes[i + 24..i + 28].copy_from_slice(&size.to_le_bytes())
                }
                _ => {}
            }
            i += 1;
        }
    }

    /// An archive with a description and `n` bytes of zeros, deflated, and its size.
    fn zeros(name: &str, n: usize, lie: Option<u32>) -> (zip::ZipArchive<Cursor<Vec<u8>>>, usize) {
        let mut w = zip::ZipWriter::new(Cursor::new(vec![]));
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        w.start_file("modelDescription.xml", opts).unwrap();
        w.write_all(b"<x/>").unwrap();
        w.start_file(name, opts).unwrap();
        let block = vec![0u8; 1 << 16];
        for _ in 0..n / block.len() {
            w.write_all(&block).unwrap();
        }
        let mut bytes = w.finish().unwrap().into_inner();
        if let Some(size) = lie {
            lie_about_sizes(&mut bytes, size);
        }
        let len = bytes.len();
        (zip::ZipArchive::new(Cursor::new(bytes)).unwrap(), len)
    }

    #[test]
    fn a_bomb_that_lies_about_its_size_is_stopped_at_the_cap_when_it_is_written() {
        let limits = ArchiveLimits {
            total: 8 * MIB,
            entry: 2 * MIB,
            entries: 100,
        };
        // 32 MiB of zeros declaring 4 bytes: only counting the bytes written catches it.
        let (mut zip, len) = zeros("resources/zeros.bin", 32 << 20, Some(4));
        assert!(len < 100_000, "a small archive: {len} bytes");
        assert_eq!(zip.by_index(1).unwrap().size(), 4);
        let dir = tempfile::tempdir().unwrap();
        let err = unpack_into(&mut zip, dir.path(), LINUX, &limits).unwrap_err();
        match err {
            FmuError::TooLarge {
                cap,
                limit,
                written,
                ..
            } => {
                assert_eq!((cap, limit), (Cap::Entry, 2 * MIB));
                assert_eq!(written, 2 * MIB + 1);
            }
            e => panic!("{e}"),
        }
        let on_disk: u64 = files(dir.path()).iter().map(|f| f.1).sum();
        assert!(on_disk <= 2 * MIB + 1 + 4, "{on_disk} bytes written");
    }

    #[test]
    fn an_honest_bomb_is_refused_before_a_byte_of_it_is_written() {
        let limits = ArchiveLimits {
            total: 3 * MIB,
            entry: 2 * MIB,
            entries: 100,
        };
        let (mut zip, _) = zeros("resources/zeros.bin", 4 << 20, None);
        let dir = tempfile::tempdir().unwrap();
        match unpack_into(&mut zip, dir.path(), LINUX, &limits).unwrap_err() {
            FmuError::TooLarge { cap, written, .. } => assert_eq!((cap, written), (Cap::Entry, 0)),
            e => panic!("{e}"),
        }
        assert_eq!(files(dir.path()), vec![("modelDescription.xml".into(), 4)]);
    }

    #[test]
    fn entries_each_under_the_entry_cap_are_stopped_by_the_total_cap() {
        let limits = ArchiveLimits {
            total: 5 * 1024,
            entry: 2 * 1024,
            entries: 100,
        };
        let block = [7u8; 2000];
        let names: Vec<String> = (0..4).map(|i| format!("resources/{i}.bin")).collect();
        let entries: Vec<(&str, &[u8])> = names.iter().map(|n| (n.as_str(), &block[..])).collect();
        let mut zip = archive(&entries);
        let dir = tempfile::tempdir().unwrap();
        match unpack_into(&mut zip, dir.path(), LINUX, &limits).unwrap_err() {
            FmuError::TooLarge {
                cap, limit, entry, ..
            } => {
                assert_eq!((cap, limit), (Cap::Total, 5 * 1024));
                assert_eq!(entry, "resources/2.bin");
            }
            e => panic!("{e}"),
        }
    }

    #[test]
    fn too_many_entries_links_and_climbing_paths_are_refused() {
        let limits = ArchiveLimits {
            entries: 3,
            ..Default::default()
        };
        let mut zip = archive(&[("a", b""), ("b", b""), ("c", b""), ("d", b"")]);
        let dir = tempfile::tempdir().unwrap();
        let err = unpack_into(&mut zip, dir.path(), LINUX, &limits).unwrap_err();
        assert!(
            matches!(err, FmuError::TooManyEntries { count: 4, limit: 3 }),
            "{err}"
        );
        assert!(files(dir.path()).is_empty());

        let mut w = zip::ZipWriter::new(Cursor::new(vec![]));
        w.add_symlink(
            "resources/passwd",
            "/etc/passwd",
            zip::write::SimpleFileOptions::default(),
        )
        .unwrap();
        let mut zip = zip::ZipArchive::new(Cursor::new(w.finish().unwrap().into_inner())).unwrap();
        let err = unpack_into(&mut zip, dir.path(), LINUX, &ArchiveLimits::default()).unwrap_err();
        assert!(
            matches!(&err, FmuError::SpecialEntry(n) if n == "resources/passwd"),
            "{err}"
        );

        for name in ["resources/../../x", "resources/a/../b", "/etc/x"] {
            let mut zip = archive(&[(name, b"x")]);
            let err =
                unpack_into(&mut zip, dir.path(), LINUX, &ArchiveLimits::default()).unwrap_err();
            assert!(
                matches!(&err, FmuError::UnsafeEntry(n) if n == name),
                "{name}: {err}"
            );
        }
        assert!(files(dir.path()).is_empty());
    }
}
