//! Atomic writes: a file goes to a temporary name in its destination's
//! folder, is synced, then renamed over the destination, so a reader never
//! sees half a file and a failed or interrupted write leaves the old one.
//! The temporary names are registered, so that a signal handler can remove
//! them before the process exits ([`remove_temporary_files`]).

use crate::{Error, ErrorKind};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes bytes to `path` through a temporary file in the same folder, then
/// renames it over `path`: readers never see a half-written file, and an
/// existing file is replaced only once the new one is complete.
///
/// Shapes: `bytes` is the whole file to write.
///
/// # Errors
/// [`Error`] naming the path.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    stage_atomic(path, bytes)?.commit()
}

/// The first half of [`write_atomic`]: `bytes` written and synced to a
/// temporary file next to `path`, which [`Staged::commit`] renames over
/// `path`. Dropped without a commit, the temporary file is removed and
/// `path` keeps its old contents. A caller uses the time the disk takes to
/// sync for other work (a check that decides whether the file goes out).
///
/// # Errors
/// [`Error`] naming the path; no temporary file is left.
pub fn stage_atomic(path: &Path, bytes: &[u8]) -> Result<Staged, Error> {
    let err = |e: std::io::Error| Error {
        path: path.to_path_buf(),
        kind: ErrorKind::Io(e),
    };
    let (dir, name) = folder_and_name(path).map_err(err)?;
    let (tmp, mut f) = create_temporary(&dir, &name).map_err(err)?;
    let staged = Staged {
        tmp,
        path: path.to_path_buf(),
    };
    f.write_all(bytes).map_err(err)?;
    f.sync_all().map_err(err)?;
    Ok(staged)
}

/// A complete, synced file under a temporary name, waiting to replace its
/// destination ([`stage_atomic`]).
#[derive(Debug)]
pub struct Staged {
    tmp: PathBuf,
    path: PathBuf,
}

impl Staged {
    /// Renames the file over its destination.
    ///
    /// # Errors
    /// [`Error`] naming the destination; the temporary file is removed.
    pub fn commit(self) -> Result<(), Error> {
        let result = std::fs::rename(&self.tmp, &self.path);
        // On success the temporary name is gone; on failure Drop removes it.
        if result.is_ok() {
            forget_temporary(&self.tmp);
        }
        result.map_err(|e| Error {
            path: self.path.clone(),
            kind: ErrorKind::Io(e),
        })
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        let mut registry = lock_temporaries();
        if let Some(k) = registry.0.iter().position(|t| *t == self.tmp) {
            registry.0.swap_remove(k);
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Checks that [`write_atomic`] can write `path`, before a long job: creates
/// and removes a temporary file next to it.
///
/// # Errors
/// [`Error`] naming the path (a folder without write permission, a
/// read-only or full disk, a name that is not a file).
pub fn check_writable(path: &Path) -> Result<(), Error> {
    let err = |e: std::io::Error| Error {
        path: path.to_path_buf(),
        kind: ErrorKind::Io(e),
    };
    let (dir, name) = folder_and_name(path).map_err(err)?;
    let (tmp, f) = create_temporary(&dir, &name).map_err(err)?;
    drop(f);
    let removed = std::fs::remove_file(&tmp);
    forget_temporary(&tmp);
    removed.map_err(err)
}

/// The folder `path` is in (`.` for a bare name) and its file name.
fn folder_and_name(path: &Path) -> std::io::Result<(PathBuf, String)> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the output path names no file",
        )
    })?;
    Ok((dir, name.to_string_lossy().into_owned()))
}

/// Temporary files being written by [`write_atomic`], so that a signal
/// handler can remove them ([`remove_temporary_files`]); `true` once that
/// happened (the process is exiting: no new temporary file).
static TEMPORARIES: std::sync::Mutex<(Vec<PathBuf>, bool)> =
    std::sync::Mutex::new((Vec::new(), false));

/// Creates `.NAME.<pid>.<n>.tmp` in `dir` with `O_EXCL` (never opening a
/// file some other writer, or a dead process with the same pid, left),
/// and registers it. Both happen under the registry's lock, so a signal
/// handler sees every temporary file that exists.
fn create_temporary(dir: &Path, name: &str) -> std::io::Result<(PathBuf, std::fs::File)> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let mut registry = lock_temporaries();
    if registry.1 {
        return Err(std::io::Error::new(
            std::io::ErrorKind::Interrupted,
            "interrupted by a signal",
        ));
    }
    loop {
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let tmp = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => {
                registry.0.push(tmp.clone());
                return Ok((tmp, f));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
}

fn lock_temporaries() -> std::sync::MutexGuard<'static, (Vec<PathBuf>, bool)> {
    TEMPORARIES.lock().unwrap_or_else(|p| p.into_inner())
}

fn forget_temporary(tmp: &Path) {
    lock_temporaries().0.retain(|t| t != tmp);
}

/// Removes every temporary file [`write_atomic`] is writing at this moment
/// (for a handler of SIGINT / SIGTERM that exits the process next: the
/// interrupted writes leave nothing behind, and their outputs keep their
/// old contents). A write that already renamed its file is complete and
/// not touched.
pub fn remove_temporary_files() {
    let mut registry = lock_temporaries();
    registry.1 = true;
    for tmp in registry.0.drain(..) {
        let _ = std::fs::remove_file(tmp);
    }
}
