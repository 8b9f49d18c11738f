//! Writing a file so that readers only ever see the old or the complete new
//! content: write a temporary file next to the target, then rename it over.
//!
//! A process killed by a signal runs no destructors, so a temporary file
//! being written would stay behind. Every temporary file is therefore
//! registered while it exists, and [`abandon_pending_writes`] (called by a
//! program's signal handler, e.g. the `fm` tool's) removes them all and
//! stops any later rename: after it, the directory holds only the old files
//! and the complete new ones.

use crate::MeshError;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

/// The temporary files of writes in progress, and whether writing was
/// abandoned. Creating, renaming and removing happen under this lock, so a
/// file is either registered or gone.
struct Pending {
    paths: Vec<PathBuf>,
    abandoned: bool,
}

static PENDING: Mutex<Pending> = Mutex::new(Pending {
    paths: Vec::new(),
    abandoned: false,
});

fn pending() -> MutexGuard<'static, Pending> {
    // A panic while holding the lock leaves the list valid (every update
    // is a single push or removal).
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

fn abandoned_error() -> io::Error {
    io::Error::new(
        io::ErrorKind::Interrupted,
        "writing was abandoned (the program is being stopped by a signal)",
    )
}

/// Remove the temporary file of every [`write_atomic`] in progress, in any
/// thread, and make every later or unfinished `write_atomic` fail with
/// [`io::ErrorKind::Interrupted`] before it renames anything. Returns the
/// number of files removed. For signal handlers (run it on an ordinary
/// thread, not inside the handler): after it, exit.
pub fn abandon_pending_writes() -> usize {
    let mut p = pending();
    p.abandoned = true;
    let removed = p.paths.len();
    for path in p.paths.drain(..) {
        let _ = fs::remove_file(&path);
    }
    removed
}

/// Write `path` atomically: `write` fills a temporary file in the same
/// directory (so the final rename never crosses file systems), which is
/// flushed, synced and renamed onto `path`.
///
/// If `write` (or flushing, syncing, renaming) fails, or `write` panics, the
/// temporary file is removed and an existing `path` is left untouched. A
/// symbolic link at `path` is replaced by the new file, not written through.
/// Errors are [`MeshError::Io`] naming `path`.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), MeshError> {
    let io_error = |source: io::Error| MeshError::Io {
        path: path.to_path_buf(),
        source,
    };
    let Some(file_name) = path.file_name() else {
        return Err(io_error(io::Error::new(
            io::ErrorKind::InvalidInput,
            "not a file path (it has no file name)",
        )));
    };
    let directory = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let (file, temp) = create_temp(directory, &file_name.to_string_lossy()).map_err(io_error)?;
    let mut out = BufWriter::new(file);
    write(&mut out).map_err(io_error)?;
    let file = out.into_inner().map_err(|e| io_error(e.into_error()))?;
    // Without the sync a crash shortly after the rename can leave an empty
    // file under the target name on some file systems.
    file.sync_all().map_err(io_error)?;
    drop(file);
    // Rename under the lock, so an abandon either came first (no rename) or
    // waits for it (the file is complete).
    let mut p = pending();
    let renamed = if p.abandoned {
        Err(abandoned_error())
    } else {
        fs::rename(&temp.path, path)
    };
    if renamed.is_ok() {
        p.paths.retain(|q| q != &temp.path);
    }
    // Unlock before `temp` may remove itself (its drop takes the lock).
    drop(p);
    renamed.map_err(io_error)?;
    temp.keep();
    Ok(())
}

/// A temporary file removed on drop unless kept (covers errors and panics).
struct TempFile {
    path: PathBuf,
    keep: bool,
}

impl TempFile {
    fn keep(mut self) {
        self.keep = true;
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.keep {
            let mut p = pending();
            let _ = fs::remove_file(&self.path);
            p.paths.retain(|q| q != &self.path);
        }
    }
}

/// Create a new hidden file `.<name>.<pid>.<n>.tmp` in `directory`; never
/// reuses an existing name, so concurrent writers cannot clobber each other.
fn create_temp(directory: &Path, name: &str) -> io::Result<(File, TempFile)> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let pid = std::process::id();
    let mut p = pending();
    if p.abandoned {
        return Err(abandoned_error());
    }
    loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = directory.join(format!(".{name}.{pid}.{n}.tmp"));
        match OpenOptions::new().write(true).create_new(true).open(&path) {
            Ok(file) => {
                p.paths.push(path.clone());
                return Ok((file, TempFile { path, keep: false }));
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
}
