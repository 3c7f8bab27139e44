//! The one writer of the files hexa is told to write whole (`hexa run`'s outputs, `hexa world
//! -o`, `check --witness` and `--suggest-write`, `gait --svg`, a study's plots; a study's results
//! file is appended to in place, `cli::study`), so that writing one never destroys what the
//! path names:
//!
//! - a regular file (or none yet) is written beside its final path as `FILE.PID.partial` (PID:
//!   hexa's process id) and renamed to `FILE` when the writer is done, so that two runs writing
//!   one path each leave a whole file (the last to end wins) and no reader sees a half-written
//!   one. A run that is interrupted, or that fails before its files are complete, leaves them as
//!   `FILE.partial`; after `kill -9` they stay `FILE.PID.partial`;
//! - a symbolic link is followed (to the end of its chain) and its target is replaced so: the
//!   link stays a link, and the temporary and partial files are beside the target;
//! - a path that exists and is no regular file (a FIFO, a character or block device, a socket,
//!   `/dev/stdout`) is opened and written straight through, never renamed onto or removed: it
//!   gets the text as it is written (a half-written text can be seen there, and an interrupted
//!   run's text stops where the run stopped, at a row boundary);
//! - `-`, where a command allows it ([`Output::create_or_stdout`]), and a path that names hexa's
//!   own standard output (`/dev/stdout`, `/proc/self/fd/1`) are hexa's standard output.
//!
//! Text is buffered here and reaches the file only when the writer says so ([`Output::sync`]),
//! which it does at row boundaries: a file on disk never ends in half a row.

use anyhow::{bail, Context};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The most symbolic links followed from one path (Linux's own limit).
const MAX_LINKS: usize = 40;

/// Where the text for a path goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// A regular file, or none yet: the path to write by a temporary file renamed onto it (a
    /// symbolic link's target).
    File(PathBuf),
    /// No regular file (a FIFO, a device, a socket, another open file descriptor): written
    /// straight through.
    Stream(PathBuf),
    /// hexa's own standard output.
    Stdout,
    /// hexa's own standard error (`/dev/stderr`).
    Stderr,
}

/// The directory of `/proc` that lists a process's open file descriptors, and the process's id.
fn fd_dir_pid(dir: &Path) -> Option<&str> {
    let mut parts = dir.strip_prefix("/proc").ok()?.iter();
    let pid = parts.next()?.to_str()?;
    match (parts.next()?.to_str()?, parts.next(), parts.next()) {
        ("fd", None, _) => Some(pid),
        ("task", Some(_), Some(fd)) if fd == "fd" && parts.next().is_none() => Some(pid),
        _ => None,
    }
}

impl Target {
    /// Where `path` writes to (`-` is a file named `-`; see [`Target::of_or_stdout`]).
    pub fn of(path: &Path) -> anyhow::Result<Target> {
        let mut p = path.to_path_buf();
        let mut followed = false;
        for _ in 0..=MAX_LINKS {
            let Some(name) = p.file_name().map(ToOwned::to_owned) else {
                bail!("cannot write `{}`: it is a directory", path.display());
            };
            let parent = match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            };
            // A folder that does not exist is the file system's error, when the file is created.
            let Ok(dir) = parent.canonicalize() else {
                return Ok(Target::File(p));
            };
            if let Some(pid) = fd_dir_pid(&dir) {
                // An open file descriptor (`/dev/stdout` is `/proc/self/fd/1`): not a file to
                // replace, and hexa's own stdout is written as hexa writes it.
                let own = pid == "self" || pid == std::process::id().to_string();
                return Ok(match (own, name.to_str()) {
                    (true, Some("1")) => Target::Stdout,
                    (true, Some("2")) => Target::Stderr,
                    _ => Target::Stream(dir.join(name)),
                });
            }
            let full = dir.join(&name);
            let shown = if followed { full.clone() } else { p.clone() };
            match std::fs::symlink_metadata(&full) {
                Err(_) => return Ok(Target::File(shown)),
                Ok(m) if m.file_type().is_symlink() => {
                    let link = std::fs::read_link(&full)
                        .with_context(|| format!("cannot read the link `{}`", full.display()))?;
                    p = dir.join(link);
                    followed = true;
                }
                Ok(m) if m.is_file() => return Ok(Target::File(shown)),
                Ok(m) if m.is_dir() => {
                    bail!("cannot write `{}`: it is a directory", path.display())
                }
                Ok(_) => return Ok(Target::Stream(full)),
            }
        }
        bail!(
            "cannot write `{}`: more than {MAX_LINKS} symbolic links in a chain",
            path.display()
        )
    }

    /// Where `path` writes to, `-` being hexa's standard output.
    pub fn of_or_stdout(path: &Path) -> anyhow::Result<Target> {
        if path.as_os_str() == "-" {
            return Ok(Target::Stdout);
        }
        Target::of(path)
    }
}

/// Where the bytes of an [`Output`] go.
enum Sink {
    /// A regular file: written as `temp`, renamed to `dest` (or `dest.partial`) at the end.
    Replace {
        dest: PathBuf,
        temp: PathBuf,
        file: File,
    },
    /// Written straight through.
    Stream(File),
}

/// An output file being written.
pub struct Output {
    /// The path as it was given, for messages.
    path: PathBuf,
    sink: Sink,
    /// The text not yet in the file.
    buf: Vec<u8>,
    /// Renamed (into place or to `FILE.partial`), or flushed: nothing left to do on drop.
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

/// hexa's standard output (or error) as a file of its own: a duplicate of the descriptor, so
/// that the text goes where stdout goes, at its offset, and nothing is opened anew (which, for
/// a stdout redirected to a file, would write from the file's start).
pub fn own_file(stderr: bool) -> std::io::Result<File> {
    use std::os::fd::AsFd;
    let fd = if stderr {
        std::io::stderr().as_fd().try_clone_to_owned()
    } else {
        std::io::stdout().as_fd().try_clone_to_owned()
    };
    fd.map(File::from)
}

/// Where a file ended up when its writer was done.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Placed {
    /// The path it has (`FILE`, `FILE.partial`, or the stream's path).
    pub path: PathBuf,
    /// Written straight through (a FIFO, a device, stdout): there was nothing to rename.
    pub streamed: bool,
}

impl Output {
    /// Starts writing `path` (see the module's documentation; `-` is a file named `-`).
    pub fn create(path: &Path) -> anyhow::Result<Output> {
        Output::to(path, Target::of(path)?)
    }

    /// Starts writing `path`, `-` being hexa's standard output.
    pub fn create_or_stdout(path: &Path) -> anyhow::Result<Output> {
        Output::to(path, Target::of_or_stdout(path)?)
    }

    fn to(path: &Path, target: Target) -> anyhow::Result<Output> {
        let cannot = || format!("cannot write `{}`", path.display());
        let sink = match target {
            Target::File(dest) => {
                if dest.is_dir() {
                    bail!("cannot write `{}`: it is a directory", path.display());
                }
                let temp = temp_path(&dest, std::process::id());
                let file = File::create(&temp).with_context(cannot)?;
                Sink::Replace { dest, temp, file }
            }
            Target::Stream(p) => Sink::Stream(
                std::fs::OpenOptions::new()
                    .write(true)
                    .open(&p)
                    .with_context(cannot)?,
            ),
            Target::Stdout => Sink::Stream(own_file(false).with_context(cannot)?),
            Target::Stderr => Sink::Stream(own_file(true).with_context(cannot)?),
        };
        Ok(Output {
            path: path.to_path_buf(),
            sink,
            buf: Vec::new(),
            closed: false,
        })
    }

    /// Removes the file: the run did not start (a stream has been sent nothing).
    pub fn discard(mut self) {
        self.closed = true;
        if let Sink::Replace { temp, .. } = &self.sink {
            let _ = std::fs::remove_file(temp);
        }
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

    fn file(&mut self) -> &mut File {
        match &mut self.sink {
            Sink::Replace { file, .. } | Sink::Stream(file) => file,
        }
    }

    /// Writes the buffered text to the file. Call it where the text ends in a whole row.
    pub fn sync(&mut self) -> std::io::Result<()> {
        if !self.buf.is_empty() {
            let buf = std::mem::take(&mut self.buf);
            let written = self.file().write_all(&buf);
            self.buf = buf;
            written?;
            self.buf.clear();
        }
        Ok(())
    }

    /// Writes what is buffered and renames the file to `partial` ? `FILE.partial` : `FILE` (to
    /// `FILE.partial` too if the text could not all be written); a stream is only flushed.
    fn close(&mut self, partial: bool) -> anyhow::Result<Placed> {
        self.closed = true;
        let synced = self.sync().and_then(|()| self.file().flush());
        let shown = self.path.display().to_string();
        let (temp, dest) = match &self.sink {
            Sink::Stream(_) => {
                synced.with_context(|| {
                    format!("cannot write `{shown}`, which is written straight through (it has what was written before the failure)")
                })?;
                return Ok(Placed {
                    path: self.path.clone(),
                    streamed: true,
                });
            }
            Sink::Replace { temp, dest, .. } => (temp, dest),
        };
        let to = match (&synced, partial) {
            (Ok(()), false) => dest.clone(),
            _ => partial_path(dest),
        };
        std::fs::rename(temp, &to).with_context(|| {
            format!(
                "cannot put `{}` in place; its text is in `{}`",
                to.display(),
                temp.display()
            )
        })?;
        synced.with_context(|| {
            format!(
                "cannot write `{shown}`; what was written is in `{}`",
                to.display()
            )
        })?;
        Ok(Placed {
            path: if to == *dest { self.path.clone() } else { to },
            streamed: false,
        })
    }

    /// The run ended: the file goes in place.
    pub fn commit(mut self) -> anyhow::Result<Placed> {
        self.close(false)
    }

    /// The run was interrupted: the file is kept as `FILE.partial`.
    pub fn keep_partial(mut self) -> anyhow::Result<Placed> {
        self.close(true)
    }
}

/// A run that ends without committing (an error, a panic) keeps what it wrote as `FILE.partial`.
impl Drop for Output {
    fn drop(&mut self) {
        if !self.closed {
            let _ = self.close(true);
        }
    }
}

/// Writes `bytes` to `path` whole, by the rules of [`Output`]; `-` is stdout if `stdout_ok`. A
/// regular file that cannot be written whole is left as it was (the temporary file removed).
pub fn write_whole(path: &Path, bytes: &[u8], stdout_ok: bool) -> anyhow::Result<()> {
    let mut out = if stdout_ok {
        Output::create_or_stdout(path)?
    } else {
        Output::create(path)?
    };
    out.push(bytes);
    if let Err(e) = out.sync().and_then(|()| out.file().flush()) {
        out.discard();
        return Err(e).with_context(|| format!("cannot write `{}`", path.display()));
    }
    out.commit().map(|_| ())
}

/// Whether `path` (an output where `-` is stdout) is hexa's standard output.
pub fn is_stdout(path: &Path) -> bool {
    matches!(Target::of_or_stdout(path), Ok(Target::Stdout))
}

/// The path as the file system resolves it: canonical where the file or its folder exists;
/// `None` for hexa's standard output.
fn resolved(path: &Path) -> Option<PathBuf> {
    if is_stdout(path) {
        return None;
    }
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    Some(match (parent.canonicalize(), path.file_name()) {
        (Ok(dir), Some(name)) => dir.join(name),
        _ => std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
    })
}

/// Refuses two outputs that name one file (or both stdout), an output's `FILE.partial` that is
/// another output, and an output that is one of the inputs. Each entry is (option, path), e.g.
/// ("--out", p); an output's `-` is stdout.
pub fn check_distinct(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    let outs: Vec<(&str, &Path, Option<PathBuf>)> = outputs
        .iter()
        .map(|(opt, p)| (*opt, *p, resolved(p)))
        .collect();
    for (i, (a, pa, ra)) in outs.iter().enumerate() {
        for (b, pb, rb) in &outs[i + 1..] {
            if ra == rb {
                let what = if ra.is_none() {
                    "are both hexa's standard output"
                } else {
                    "name the same file"
                };
                bail!(
                    "{a} `{}` and {b} `{}` {what}; give each output its own",
                    pa.display(),
                    pb.display()
                );
            }
        }
        let Some(ra) = ra else { continue };
        for (b, pb, rb) in &outs {
            if resolved(&partial_path(pa)).as_ref() == rb.as_ref() {
                bail!(
                    "{b} `{}` is where an interrupted run keeps {a}'s partial file; choose another name",
                    pb.display()
                );
            }
        }
        for (b, pb) in inputs {
            if resolved(pb).as_ref() == Some(ra) {
                bail!(
                    "{a} `{}` is the {b} this run reads; choose another name",
                    pa.display()
                );
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_descriptor_folders_of_proc_are_told_apart() {
        assert_eq!(fd_dir_pid(Path::new("/proc/12/fd")), Some("12"));
        assert_eq!(fd_dir_pid(Path::new("/proc/self/fd")), Some("self"));
        assert_eq!(fd_dir_pid(Path::new("/proc/12/task/13/fd")), Some("12"));
        assert_eq!(fd_dir_pid(Path::new("/proc/12/fdinfo")), None);
        assert_eq!(fd_dir_pid(Path::new("/proc/12")), None);
        assert_eq!(fd_dir_pid(Path::new("/tmp/fd")), None);
    }

    #[test]
    fn a_chain_of_links_is_followed_to_its_target_and_a_loop_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.csv");
        std::os::unix::fs::symlink("target.csv", dir.path().join("a")).unwrap();
        std::os::unix::fs::symlink(dir.path().join("a"), dir.path().join("b")).unwrap();
        let canonical = dir.path().canonicalize().unwrap().join("target.csv");
        // A dangling link is written through to the file it names.
        assert_eq!(
            Target::of(&dir.path().join("b")).unwrap(),
            Target::File(canonical.clone())
        );
        std::fs::write(&target, "old").unwrap();
        assert_eq!(
            Target::of(&dir.path().join("b")).unwrap(),
            Target::File(canonical)
        );
        // A path that is no link keeps its spelling.
        assert_eq!(Target::of(&target).unwrap(), Target::File(target.clone()));
        std::os::unix::fs::symlink("loop", dir.path().join("loop")).unwrap();
        let e = Target::of(&dir.path().join("loop")).unwrap_err();
        assert!(e.to_string().contains("symbolic links"), "{e}");
        assert_eq!(
            Target::of_or_stdout(Path::new("-")).unwrap(),
            Target::Stdout
        );
        assert!(matches!(
            Target::of(Path::new("-")).unwrap(),
            Target::File(_)
        ));
    }
}
