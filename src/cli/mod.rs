//! The command-line interface: one module per subcommand, each handing the work to the library.
//! Only this part of hexa prints, reads files and decides exit codes.

pub mod analysis;
pub mod check;
pub mod graph;

/// How a command ended; the process exits with this code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Exit {
    /// 0: no finding is an error.
    Ok = 0,
    /// 1: a finding is an error (or a target is unreachable, a run failed).
    Findings = 1,
    /// 2: the input could not be read, parsed or typed, or the command line is wrong.
    Usage = 2,
}

impl From<hexa::Outcome> for Exit {
    fn from(o: hexa::Outcome) -> Exit {
        match o {
            hexa::Outcome::Clean => Exit::Ok,
            hexa::Outcome::Findings => Exit::Findings,
            hexa::Outcome::Malformed => Exit::Usage,
        }
    }
}

/// A `.ha` file as read from disk, or why it could not be.
pub(crate) enum Source {
    Text(String),
    Problem(String),
}

/// Reads `path` as UTF-8 text; a missing file, a directory, bytes that are not UTF-8 and an empty
/// file each get their own message.
pub(crate) fn read_source(path: &std::path::Path) -> Source {
    let shown = path.display();
    if path.is_dir() {
        return Source::Problem(format!("`{shown}` is a directory, not a `.ha` file"));
    }
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Source::Problem(format!("cannot read `{shown}`: no such file"))
        }
        Err(e) => return Source::Problem(format!("cannot read `{shown}`: {e}")),
    };
    if bytes.is_empty() {
        return Source::Problem(format!(
            "`{shown}` is empty; a `.ha` file begins with `automaton NAME`"
        ));
    }
    match String::from_utf8(bytes) {
        Ok(s) => Source::Text(s),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let text = String::from_utf8_lossy(&e.as_bytes()[..at]);
            let line = text.matches('\n').count() + 1;
            Source::Problem(format!(
                "`{shown}` is not UTF-8 text: invalid byte at offset {at} (line {line})"
            ))
        }
    }
}
