//! The files a run writes. Each is written beside its final path as `FILE.PID.partial` (PID:
//! hexa's process id) and renamed to `FILE` when the run ends, so that two runs writing one path
//! each leave a whole file (the last to end wins) and no reader sees a half-written one. A run
//! that is interrupted, or that fails before its files are complete, leaves them as
//! `FILE.partial`; after `kill -9` they stay `FILE.PID.partial`.
//!
//! Text is buffered here and reaches the file only when the writer says so ([`Output::sync`]),
//! which it does at row boundaries: a file on disk never ends in half a row.

use anyhow::{bail, Context};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// An output file being written.
pub struct Output {
    /// Where the file goes when the run ends.
    path: PathBuf,
    /// Where it is written meanwhile.
    temp: PathBuf,
    file: File,
    /// The text not yet in the file.
    buf: Vec<u8>,
    /// Renamed (into place or to `FILE.partial`): nothing left to do on drop.
    closed: bool,
}

/// `FILE.SUFFIX`, beside `FILE`.
fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(suffix);
    path.with_file_name(name)
}

/// Where a run keeps `path` while it writes it: `FILE.PID.partial`.
pub fn temp_path(path: &Path, pid: u32) -> PathBuf {
    with_suffix(path, &format!(".{pid}.partial"))
}

/// Where an interrupted or failed run leaves `path`: `FILE.partial`.
pub fn partial_path(path: &Path) -> PathBuf {
    with_suffix(path, ".partial")
}

impl Output {
    /// Creates `FILE.PID.partial` beside `path`.
    pub fn create(path: &Path) -> anyhow::Result<Output> {
        if path.is_dir() {
            bail!("cannot write `{}`: it is a directory", path.display());
        }
        let temp = temp_path(path, std::process::id());
        let file =
            File::create(&temp).with_context(|| format!("cannot write `{}`", path.display()))?;
        Ok(Output {
            path: path.to_path_buf(),
            temp,
            file,
            buf: Vec::new(),
            closed: false,
        })
    }

    /// Removes the file: the run did not start.
    pub fn discard(mut self) {
        self.closed = true;
        let _ = std::fs::remove_file(&self.temp);
    }

    /// Appends to the buffer.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    /// The buffer, for a writer that formats into it.
    pub fn text(&mut self) -> &mut Vec<u8> {
        &mut self.buf
    }

    /// Bytes buffered and not yet in the file.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }

    /// Writes the buffered text to the file. Call it where the text ends in a whole row.
    pub fn sync(&mut self) -> std::io::Result<()> {
        if !self.buf.is_empty() {
            self.file.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    /// Writes what is buffered and renames the file to `to` (to `FILE.partial` if the text
    /// could not all be written).
    fn close(&mut self, to: &Path) -> anyhow::Result<PathBuf> {
        self.closed = true;
        let synced = self.sync().and_then(|()| self.file.flush());
        let to = match synced {
            Ok(()) => to.to_path_buf(),
            Err(_) => partial_path(&self.path),
        };
        std::fs::rename(&self.temp, &to).with_context(|| {
            format!(
                "cannot put `{}` in place; its text is in `{}`",
                to.display(),
                self.temp.display()
            )
        })?;
        synced.with_context(|| {
            format!(
                "cannot write `{}`; what was written is in `{}`",
                self.path.display(),
                to.display()
            )
        })?;
        Ok(to)
    }

    /// The run ended: the file goes in place.
    pub fn commit(mut self) -> anyhow::Result<PathBuf> {
        let to = self.path.clone();
        self.close(&to)
    }

    /// The run was interrupted: the file is kept as `FILE.partial`.
    pub fn keep_partial(mut self) -> anyhow::Result<PathBuf> {
        let to = partial_path(&self.path);
        self.close(&to)
    }
}

/// A run that ends without committing (an error, a panic) keeps what it wrote as `FILE.partial`.
impl Drop for Output {
    fn drop(&mut self) {
        if !self.closed {
            let to = partial_path(&self.path);
            let _ = self.close(&to);
        }
    }
}

/// The path as the file system resolves it: canonical where the file or its folder exists.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match (parent.canonicalize(), path.file_name()) {
        (Ok(dir), Some(name)) => dir.join(name),
        _ => std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
    }
}

/// Refuses two outputs that name one file, an output's `FILE.partial` that is another output,
/// and an output that is one of the inputs. Each entry is (option, path), e.g. ("--out", p).
pub fn check_distinct(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    let outs: Vec<(&str, &Path, PathBuf)> = outputs
        .iter()
        .map(|(opt, p)| (*opt, *p, resolved(p)))
        .collect();
    for (i, (a, pa, ra)) in outs.iter().enumerate() {
        for (b, pb, rb) in &outs[i + 1..] {
            if ra == rb {
                bail!(
                    "{a} `{}` and {b} `{}` name the same file; give each output its own",
                    pa.display(),
                    pb.display()
                );
            }
        }
        for (b, pb, rb) in &outs {
            if resolved(&partial_path(pa)) == *rb {
                bail!(
                    "{b} `{}` is where an interrupted run keeps {a}'s partial file; choose another name",
                    pb.display()
                );
            }
        }
        for (b, pb) in inputs {
            if resolved(pb) == *ra {
                bail!(
                    "{a} `{}` is the {b} this run reads; choose another name",
                    pa.display()
                );
            }
        }
    }
    Ok(())
}
