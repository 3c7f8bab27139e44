//! `hexa fmt`: rewrites `.ha` files in the canonical layout (`syntax::format`), checks that they
//! are in it (`--check`, for CI: the unified diff of what would change, `diag::unified_diff`),
//! or prints the layout (`-`, `--stdout`).

use super::{eout, eoutln, out, Exit};
use clap::Args;
use std::io::Read;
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
    let mut exit = Exit::Ok;
    let mut files = Vec::new();
    for path in &args.files {
        if path.is_dir() {
            if let Err(e) = ha_files(path, &mut files) {
                eoutln!("error: cannot read the directory `{}`: {e}", path.display())?;
                exit = Exit::Usage;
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
        let src = if stdin {
            let mut s = String::new();
            match std::io::stdin().read_to_string(&mut s) {
                Ok(_) => Ok(s),
                Err(e) => Err(format!("cannot read stdin: {e}")),
            }
        } else {
            super::read_source(path)
        };
        let src = match src {
            Ok(s) => s,
            Err(msg) => {
                eoutln!("error: {msg}")?;
                exit = Exit::Usage;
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
                exit = Exit::Usage;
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
        } else if formatted != src {
            if let Err(e) = replace(path, &formatted) {
                eoutln!("error: cannot write `{name}`: {e}")?;
                exit = Exit::Usage;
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

/// Replaces the file at `path` by `text` at once: written beside it, then renamed over it, so that
/// an interrupted write leaves the old file whole. The file keeps its permissions.
fn replace(path: &Path, text: &str) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let file_name = path.file_name().unwrap_or_default().to_string_lossy();
    let tmp = dir.join(format!(".{file_name}.hexa-fmt-{}", std::process::id()));
    let result = std::fs::write(&tmp, text)
        .and_then(|()| {
            let perms = std::fs::metadata(path)?.permissions();
            std::fs::set_permissions(&tmp, perms)
        })
        .and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
