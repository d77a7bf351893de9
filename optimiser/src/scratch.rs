//! The temporary folders and files a run makes (the unpacked FMU, files being written
//! atomically), registered while they live so that whatever ends the run can remove them.
//!
//! Each is removed by its owner on drop, which covers a normal exit, an error exit and a
//! panic. A signal gives no drop: the command line's handler calls [`remove_all`], which
//! takes the registry's lock and keeps it until the process is gone, so nothing is created
//! after the sweep. Creating under the same lock leaves no moment when a folder exists but
//! is not registered.
//!
//! Nothing runs on `kill -9`. So each folder holds a lock file, locked by its process for as
//! long as the process lives; [`sweep`] removes the folders whose lock nobody holds.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

static PATHS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn paths() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the lock was held leaves the list as it was: still the right list.
    PATHS.lock().unwrap_or_else(|e| e.into_inner())
}

/// A registered path, unregistered on drop (its owner removes the file or folder itself).
#[derive(Debug)]
pub struct Registration(PathBuf);

impl Drop for Registration {
    fn drop(&mut self) {
        let mut paths = paths();
        if let Some(i) = paths.iter().rposition(|p| *p == self.0) {
            paths.swap_remove(i);
        }
    }
}

/// Makes a temporary file or folder with `make` and registers the path `path_of` gives,
/// both under the registry's lock.
pub fn create<T>(
    make: impl FnOnce() -> io::Result<T>,
    path_of: impl FnOnce(&T) -> &Path,
) -> io::Result<(T, Registration)> {
    let mut paths = paths();
    let made = make()?;
    let path = path_of(&made).to_path_buf();
    paths.push(path.clone());
    Ok((made, Registration(path)))
}

/// The lock file in each scratch folder, held by the process that made the folder; it holds
/// that process's id ([`owner`]).
pub const LOCK: &str = ".optimiser-owner.lock";

/// A temporary folder in the system's temporary folder (`TMPDIR`), named `PREFIX…`, removed
/// on drop and by [`remove_all`], or by [`sweep`] once its process is gone.
#[derive(Debug)]
pub struct ScratchDir {
    // Unregistered first, unlocked, then removed.
    _registration: Registration,
    _lock: File,
    dir: tempfile::TempDir,
}

impl ScratchDir {
    pub fn new(prefix: &str) -> io::Result<ScratchDir> {
        let (dir, registration) = create(
            || tempfile::Builder::new().prefix(prefix).tempdir(),
            |d| d.path(),
        )?;
        // Locked under another name, then renamed: a sweep never finds the lock file free
        // before its owner has taken it.
        let new = dir.path().join(format!("{LOCK}.new"));
        let mut lock = File::create(&new)?;
        lock.lock()?;
        // Whose folder it is, for whoever looks (a run's worker processes each have one).
        writeln!(lock, "{}", std::process::id())?;
        std::fs::rename(&new, dir.path().join(LOCK))?;
        Ok(ScratchDir {
            _registration: registration,
            _lock: lock,
            dir,
        })
    }

    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

/// The id of the process that made the scratch folder `dir` (alive or not), as its lock
/// file says.
pub fn owner(dir: &Path) -> Option<u32> {
    std::fs::read_to_string(dir.join(LOCK))
        .ok()?
        .trim()
        .parse()
        .ok()
}

/// Removes every registered file and folder and returns how many there were. The lock stays
/// taken: call it only on the way out of the process.
pub fn remove_all() -> usize {
    let paths = paths();
    for p in paths.iter() {
        // A folder, or a file; whichever it is, the other call fails harmlessly.
        if std::fs::remove_dir_all(p).is_err() {
            let _ = std::fs::remove_file(p);
        }
    }
    let n = paths.len();
    std::mem::forget(paths);
    n
}

/// Removes the folders `PREFIX…` in the system's temporary folder that a process killed
/// outright left behind: those whose lock file is there and held by nobody. Folders being
/// made (no lock file yet), folders of live runs and anything else are left alone. Returns
/// how many were removed.
pub fn sweep(prefix: &str) -> usize {
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let ours = e.file_name().to_string_lossy().starts_with(prefix)
            && e.file_type().map(|t| t.is_dir()).unwrap_or(false);
        if !ours {
            continue;
        }
        let Ok(lock) = File::open(e.path().join(LOCK)) else {
            continue;
        };
        if lock.try_lock().is_ok() && std::fs::remove_dir_all(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// The paths registered now (for tests).
pub fn registered() -> Vec<PathBuf> {
    paths().clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scratch_dir_is_registered_while_it_lives_and_removed_on_drop() {
        let d = ScratchDir::new("optimiser-scratch-test-").unwrap();
        let path = d.path().to_path_buf();
        assert!(path.is_dir());
        assert!(registered().contains(&path));
        // Its own process holds it: a sweep leaves it.
        assert_eq!(sweep("optimiser-scratch-test-"), 0);
        assert!(path.join(LOCK).is_file());
        assert_eq!(owner(&path), Some(std::process::id()));
        drop(d);
        assert!(!path.exists());
        assert!(!registered().contains(&path));
    }

    #[test]
    fn a_sweep_removes_only_folders_whose_lock_nobody_holds() {
        let tmp = std::env::temp_dir();
        let prefix = format!("optimiser-sweep-test-{}-", std::process::id());
        let orphan = tmp.join(format!("{prefix}orphan"));
        std::fs::create_dir(&orphan).unwrap();
        std::fs::write(orphan.join(LOCK), "").unwrap();
        std::fs::write(orphan.join("x.so"), "left by a killed run").unwrap();
        let unlocked = tmp.join(format!("{prefix}no-lock"));
        std::fs::create_dir(&unlocked).unwrap();
        let held = tmp.join(format!("{prefix}held"));
        std::fs::create_dir(&held).unwrap();
        let lock = File::create(held.join(LOCK)).unwrap();
        lock.lock().unwrap();

        assert_eq!(sweep(&prefix), 1);
        assert!(!orphan.exists());
        assert!(unlocked.is_dir(), "a folder being made is left alone");
        assert!(held.is_dir(), "a live run's folder is left alone");
        drop(lock);
        assert_eq!(sweep(&prefix), 1);
        assert!(!held.exists());
        std::fs::remove_dir(&unlocked).unwrap();
    }
}
