//! `hexa fmt`: rewrites `.ha` files in place in the canonical layout (`syntax::format`; a file keeps its inode, a link its target), checks that they
//! are in it (`--check`, for CI: the unified diff of what would change, `diag::unified_diff`),
//! or prints the layout (`-`, `--stdout`).

use super::output::Target;
use super::{eout, eoutln, out, Exit};
use clap::Args;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Format `.ha` files: the canonical layout of `docs/language.md`, every comment kept.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  hexa fmt automata/*.ha\n  hexa fmt --check automata/\n  hexa fmt --stdout automata/bug2.ha\n  cat f.ha | hexa fmt -\n\nExit codes: 0 done (or, with --check, every file is formatted), 1 with --check a file would change (its diff is printed), 2 a file cannot be read or has syntax errors (it is left as it is)."
)]
pub struct FmtArgs {
    /// The `.ha` files, and directories to format the `.ha` files in (and in their subdirectories);
    /// `-` reads one from stdin and prints it formatted.
    #[arg(value_name = "FILE", required = true)]
    pub files: Vec<PathBuf>,
    /// Change nothing: print a unified diff of what formatting would change in each file (`a/FILE`,
    /// `b/FILE`), and exit 1 if a file would change.
    #[arg(long, conflicts_with = "stdout")]
    pub check: bool,
    /// Print the formatted files on stdout instead of rewriting them.
    #[arg(long)]
    pub stdout: bool,
}

pub fn run(args: FmtArgs) -> anyhow::Result<Exit> {
    let mut exit = Exit::Clean;
    let mut files = Vec::new();
    for path in &args.files {
        if path.is_dir() {
            if let Err(e) = ha_files(path, &mut files) {
                eoutln!("error: cannot read the directory `{}`: {e}", path.display())?;
                exit = Exit::BadInput;
            }
        } else {
            files.push(path.clone());
        }
    }
    for path in &files {
        let stdin = path.as_os_str() == "-";
        let name = if stdin {
            "<stdin>".to_string()
        } else {
            path.display().to_string()
        };
        // The file to rewrite, checked before it is read (a FIFO read is gone).
        let dest = if stdin || args.check || args.stdout {
            Ok(path.clone())
        } else {
            rewritten(path)
        };
        let src = match (&dest, stdin) {
            (Err(e), _) => Err(e.clone()),
            (Ok(_), true) => super::input::read_stdin(&super::input::HA),
            (Ok(_), false) => super::read_source(path),
        };
        let src = match src {
            Ok(s) => s,
            Err(msg) => {
                eoutln!("error: {msg}")?;
                exit = Exit::BadInput;
                continue;
            }
        };
        let formatted = match hexa_syntax::format(&src) {
            Ok(f) => f,
            Err(diags) => {
                eout!(
                    "{}",
                    hexa_diag::render_human(&diags, &name, &src, super::color())
                )?;
                eoutln!("error: `{name}` has syntax errors; it is left as it is")?;
                exit = Exit::BadInput;
                continue;
            }
        };
        if args.check {
            if formatted != src {
                out!("{}", hexa_diag::unified_diff(&name, &src, &formatted))?;
                exit = exit.max(Exit::Findings);
            }
        } else if stdin || args.stdout {
            out!("{formatted}")?;
        } else if let (true, Ok(dest)) = (formatted != src, &dest) {
            if let Err(e) = replace(dest, &formatted) {
                eoutln!("error: cannot write `{name}`: {e}")?;
                exit = Exit::BadInput;
            }
        }
    }
    Ok(exit)
}

/// The `.ha` files in `dir` and its subdirectories, in the order of their paths.
fn ha_files(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    let mut entries = std::fs::read_dir(dir)?
        .map(|e| e.map(|e| e.path()))
        .collect::<std::io::Result<Vec<_>>>()?;
    entries.sort();
    for path in entries {
        if path.is_dir() {
            ha_files(&path, out)?;
        } else if path.extension().is_some_and(|x| x == "ha") {
            out.push(path);
        }
    }
    Ok(())
}

/// The file `hexa fmt` rewrites for `path`: a regular file, or the one a symbolic link leads to.
fn rewritten(path: &Path) -> Result<PathBuf, String> {
    match Target::of(path) {
        Ok(Target::File(dest)) => Ok(dest),
        Ok(_) => Err(format!(
            "`{}` is no regular file, and `hexa fmt` rewrites files in place: use `--stdout`, `--check` or `hexa fmt - < FILE`",
            path.display()
        )),
        Err(e) => Err(format!("{e:#}")),
    }
}

/// Replaces the text of the file `dest` by `text` in place, so that it keeps its inode: its hard
/// links, permissions and owner hold. The text is first written beside it
/// (`.NAME.hexa-fmt-PID`), then over it; the copy is removed once the file holds the text, and
/// named in the error if writing the file failed after it began (the file may then be
/// half-written; where no copy could be made, the error says so).
fn replace(dest: &Path, text: &str) -> Result<(), String> {
    let dir = dest
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let file_name = dest.file_name().unwrap_or_default().to_string_lossy();
    let copy = dir.join(format!(".{file_name}.hexa-fmt-{}", std::process::id()));
    let copied = std::fs::write(&copy, text).is_ok();
    let mut file = match std::fs::OpenOptions::new().write(true).open(dest) {
        Ok(f) => f,
        Err(e) => {
            // Nothing was written: the file is as it was.
            let _ = std::fs::remove_file(&copy);
            return Err(e.to_string());
        }
    };
    let written = file
        .write_all(text.as_bytes())
        .and_then(|()| file.set_len(text.len() as u64));
    match written {
        Ok(()) => {
            let _ = std::fs::remove_file(&copy);
            Ok(())
        }
        Err(e) if copied => Err(format!(
            "{e}; it may be half-written: the formatted text is in `{}`",
            copy.display()
        )),
        Err(e) => Err(format!(
            "{e}; it may be half-written (no copy of the formatted text could be made beside it)"
        )),
    }
}
