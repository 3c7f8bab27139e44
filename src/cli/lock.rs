//! One writer per results file: `hexa study` and `hexa study merge` hold an advisory lock
//! (`flock`, through `File::try_lock`) on `FILE.lock` beside the results file while they read
//! and write it. The lock file holds the holder's pid, only so that a study refused can name
//! it: the lock itself dies with its process, so a lock file left by a killed study blocks
//! nothing. The holder removes the file when it ends, while it still holds the lock; a study
//! that was waiting then holds a lock on a file no longer at the path, sees so and takes the
//! lock again on a new one.

use super::eoutln;
use anyhow::{bail, Context};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The lock on a results file, held until dropped.
#[derive(Debug)]
pub struct Lock {
    file: File,
    path: PathBuf,
}

/// The lock file of a results file: `FILE.lock` beside the file a symlink points to (so that
/// two names of one file share a lock), or `None` for an output that is no regular file (a
/// merge into a FIFO or a device: its directory may not be ours, and nothing reads it back).
pub fn lock_path(results: &Path) -> Option<PathBuf> {
    let target = match std::fs::metadata(results) {
        Ok(m) if !m.is_file() => return None,
        Ok(_) => std::fs::canonicalize(results).unwrap_or_else(|_| results.to_path_buf()),
        Err(_) => results.to_path_buf(),
    };
    let mut name = target.file_name()?.to_os_string();
    name.push(".lock");
    Some(target.with_file_name(name))
}

/// The pid a lock file holds, when it holds one.
fn holder_pid(path: &Path) -> Option<u32> {
    std::fs::read_to_string(path).ok()?.trim().parse().ok()
}

fn holder(pid: Option<u32>) -> String {
    pid.map_or_else(
        || "a process that has not written its pid yet".to_string(),
        |p| format!("pid {p}"),
    )
}

/// Whether `file` is still the file at `path` (a holder that ended removed it, and another
/// process may have made a new one).
fn is_at(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        path.exists()
    }
}

impl Lock {
    /// Takes the lock of `results` (`None`: a results file that is no regular file, which is not
    /// locked). Held by another process: with `wait`, waits for it to end (saying so on
    /// stderr); else an error naming the holder's pid and the lock file.
    pub fn take(results: &Path, wait: bool) -> anyhow::Result<Option<Lock>> {
        let Some(path) = lock_path(results) else {
            return Ok(None);
        };
        loop {
            let file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .with_context(|| {
                    format!(
                        "cannot create `{}`, the lock of `{}`",
                        path.display(),
                        results.display()
                    )
                })?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    let who = holder(holder_pid(&path));
                    if !wait {
                        bail!(
                            "`{}` is being written by another study ({who}; its lock is `{}`): \
                             wait for it to end or give --wait, or give another --out",
                            results.display(),
                            path.display()
                        );
                    }
                    eoutln!(
                        "waiting for the study writing `{}` ({who}) to end",
                        results.display()
                    )?;
                    file.lock()
                        .with_context(|| format!("cannot lock `{}`", path.display()))?;
                }
                Err(TryLockError::Error(e)) => {
                    return Err(e).with_context(|| format!("cannot lock `{}`", path.display()))
                }
            }
            if !is_at(&file, &path) {
                continue;
            }
            let mut lock = Lock { file, path };
            lock.write_pid()?;
            return Ok(Some(lock));
        }
    }

    fn write_pid(&mut self) -> anyhow::Result<()> {
        let shown = self.path.display().to_string();
        self.file
            .set_len(0)
            .and_then(|()| writeln!(self.file, "{}", std::process::id()))
            .with_context(|| format!("cannot write `{shown}`"))
    }

    /// The pid of the process that holds the lock of `results`, if one does (the lock is free, or
    /// there is no lock file: `None`). Only looks: a free lock is not kept.
    pub fn holder_of(results: &Path) -> Option<Option<u32>> {
        let path = lock_path(results)?;
        let file = File::open(&path).ok()?;
        match file.try_lock_shared() {
            Err(TryLockError::WouldBlock) => Some(holder_pid(&path)),
            _ => None,
        }
    }

    /// Describes a holder for a message.
    pub fn describe(pid: Option<u32>) -> String {
        holder(pid)
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        // Removed while held: a process waiting on this file then sees it gone (`is_at`).
        #[cfg(unix)]
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}
