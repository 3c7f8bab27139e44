//! What hexa's front ends (the binary and the Python package) read from a user: every file and
//! stream goes through here, each kind of input with its one limit on size ([`Kind`]), and the
//! files a glob names ([`expand`]); [`Disk`] is a study's files read so. Reading stops one byte
//! past the limit, so a device that never ends (`/dev/zero`), a FIFO or a file far too long costs
//! at most the limit in memory, and is refused with the file's name and the limit. The one module
//! of the library that touches the file system: the layers behind it do no I/O.

use std::io::{BufRead, Read};
use std::path::{Path, PathBuf};

/// A kind of input: what it is called in messages, the most bytes it may have, and what it begins
/// with (for the message about an empty one; `None`: an empty one is the parser's business).
#[derive(Debug, Clone, Copy)]
pub struct Kind {
    pub what: &'static str,
    pub limit: u64,
    pub starts: Option<&'static str>,
}

/// A `.ha` file (also on stdin for `hexa fmt -`), bytes.
pub const MAX_HA_BYTES: u64 = 64 << 20;
/// A scenario file, bytes: room for `MAX_OBSTACLE_POINTS` points written out one by one.
pub const MAX_SCENARIO_BYTES: u64 = 256 << 20;
/// A study file, bytes.
pub const MAX_STUDY_BYTES: u64 = 16 << 20;
/// A Moving AI `.map` or `.scen` file, bytes: room for a map of `MAX_MAP_CELLS` cells.
pub const MAX_MOVINGAI_BYTES: u64 = 256 << 20;
/// A Markdown file a study writes its tables into (`hexa study --markdown`), bytes.
pub const MAX_MARKDOWN_BYTES: u64 = 16 << 20;
/// One message to `hexa lsp` (its `Content-Length`), bytes.
pub const MAX_LSP_MESSAGE_BYTES: u64 = 64 << 20;
/// One row (line) of a study's results file, bytes.
pub const MAX_RESULTS_ROW_BYTES: u64 = 1 << 20;

pub const HA: Kind = Kind {
    what: "a `.ha` file",
    limit: MAX_HA_BYTES,
    starts: Some("`automaton NAME`"),
};
pub const SCENARIO: Kind = Kind {
    what: "a scenario",
    limit: MAX_SCENARIO_BYTES,
    starts: Some("`name = \"...\"`"),
};
pub const STUDY: Kind = Kind {
    what: "a study file",
    limit: MAX_STUDY_BYTES,
    starts: None,
};
pub const MARKDOWN: Kind = Kind {
    what: "a Markdown file",
    limit: MAX_MARKDOWN_BYTES,
    starts: None,
};
pub const MOVINGAI: Kind = Kind {
    what: "a Moving AI `.map` or `.scen` file",
    limit: MAX_MOVINGAI_BYTES,
    starts: None,
};

/// A size in bytes as a person reads it: `16 MiB`, `1 KiB`, `100 bytes`.
pub fn size(bytes: u64) -> String {
    const UNITS: [(u64, &str); 3] = [(1 << 30, "GiB"), (1 << 20, "MiB"), (1 << 10, "KiB")];
    for (unit, name) in UNITS {
        if bytes >= unit && bytes.is_multiple_of(unit) {
            return format!("{} {name}", bytes / unit);
        }
    }
    format!("{bytes} bytes")
}

/// What is wrong with an input that is longer than its kind allows.
fn too_long(shown: &str, kind: &Kind) -> String {
    format!(
        "`{shown}` is longer than {} ({} bytes), the most {} may have; hexa read no further (is it the right file?)",
        size(kind.limit),
        kind.limit,
        kind.what
    )
}

/// Reads at most `limit + 1` bytes of `r`: the bytes, or `None` when there are more than `limit`.
pub fn read_limited(r: impl Read, limit: u64) -> std::io::Result<Option<Vec<u8>>> {
    let mut bytes = Vec::new();
    r.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    Ok((bytes.len() as u64 <= limit).then_some(bytes))
}

/// Reads one line of `r` (up to and with its `\n`) into `line`, at most `limit` bytes of it:
/// the bytes read (0 at the end), or `None` when the line goes on past `limit` bytes.
pub fn read_line_limited(
    r: &mut impl BufRead,
    line: &mut Vec<u8>,
    limit: u64,
) -> std::io::Result<Option<usize>> {
    line.clear();
    let n = r.take(limit).read_until(b'\n', line)?;
    Ok(((n as u64) < limit || line.ends_with(b"\n")).then_some(n))
}

/// Reads the file at `path`, of the kind `kind`: a missing file, a directory and one longer than
/// the kind's limit each get their own message.
pub fn read_bytes(path: &Path, kind: &Kind) -> Result<Vec<u8>, String> {
    let shown = path.display();
    if path.is_dir() {
        return Err(format!("`{shown}` is a directory, not {}", kind.what));
    }
    let file = std::fs::File::open(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => format!("cannot read `{shown}`: no such file"),
        _ => format!("cannot read `{shown}`: {e}"),
    })?;
    match read_limited(file, kind.limit) {
        Ok(Some(bytes)) => Ok(bytes),
        Ok(None) => Err(too_long(&shown.to_string(), kind)),
        Err(e) => Err(format!("cannot read `{shown}`: {e}")),
    }
}

/// `bytes` read from `shown` as UTF-8 text: bytes that are not UTF-8 and (for a kind that says
/// what it begins with) an empty input each get their own message.
fn text(bytes: Vec<u8>, shown: &str, kind: &Kind) -> Result<String, String> {
    if let (true, Some(starts)) = (bytes.is_empty(), kind.starts) {
        return Err(format!(
            "`{shown}` is empty; {} begins with {starts}",
            kind.what
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..at]);
        let line = text.matches('\n').count() + 1;
        format!("`{shown}` is not UTF-8 text: invalid byte at offset {at} (line {line})")
    })
}

/// The file at `path` as UTF-8 text, of the kind `kind` (see [`read_bytes`]).
pub fn read_text(path: &Path, kind: &Kind) -> Result<String, String> {
    text(read_bytes(path, kind)?, &path.display().to_string(), kind)
}

/// Standard input as UTF-8 text, of the kind `kind`; `<stdin>` in messages.
pub fn read_stdin(kind: &Kind) -> Result<String, String> {
    let shown = "<stdin>";
    match read_limited(std::io::stdin().lock(), kind.limit) {
        Ok(Some(bytes)) => text(bytes, shown, kind),
        Ok(None) => Err(too_long(shown, kind)),
        Err(e) => Err(format!("cannot read stdin: {e}")),
    }
}

/// A `.ha` file's text (see [`read_text`]).
pub fn read_source(path: &Path) -> Result<String, String> {
    read_text(path, &HA)
}

/// A scenario file's text (see [`read_text`]).
pub fn read_scenario(path: &Path) -> Result<String, String> {
    read_text(path, &SCENARIO)
}

/// The files `pattern` (a glob) names, sorted; an error when it names none.
pub fn expand(pattern: &str) -> Result<Vec<PathBuf>, String> {
    let mut files: Vec<PathBuf> = glob::glob(pattern)
        .map_err(|e| format!("`{pattern}` is no glob: {e}"))?
        .filter_map(Result::ok)
        .filter(|p| p.is_file())
        .collect();
    if files.is_empty() {
        return Err(format!("`{pattern}` names no file"));
    }
    files.sort();
    Ok(files)
}

/// A study's files read from the disk, each kind within its limit, and its globs expanded.
#[derive(Debug, Clone, Copy, Default)]
pub struct Disk;

impl crate::studies::Files for Disk {
    fn automaton(&self, path: &Path) -> Result<String, String> {
        read_source(path)
    }
    fn scenario(&self, path: &Path) -> Result<String, String> {
        read_scenario(path)
    }
    fn movingai(&self, path: &Path) -> Result<String, String> {
        read_text(path, &MOVINGAI)
    }
    fn expand(&self, pattern: &str) -> Result<Vec<PathBuf>, String> {
        expand(pattern)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reading_stops_one_byte_past_the_limit() {
        // An endless reader: only limit + 1 bytes of it are taken.
        let endless = std::io::repeat(b'a');
        assert_eq!(read_limited(endless, 10).unwrap(), None);
        assert_eq!(
            read_limited(&b"0123456789"[..], 10).unwrap().unwrap().len(),
            10
        );
        let mut line = Vec::new();
        let mut r = std::io::BufReader::new(std::io::repeat(b'x'));
        assert_eq!(read_line_limited(&mut r, &mut line, 8).unwrap(), None);
        assert_eq!(line.len(), 8);
        let mut r = &b"abc\ndef"[..];
        assert_eq!(read_line_limited(&mut r, &mut line, 4).unwrap(), Some(4));
        assert_eq!(read_line_limited(&mut r, &mut line, 4).unwrap(), Some(3));
        assert_eq!(read_line_limited(&mut r, &mut line, 4).unwrap(), Some(0));
    }

    #[test]
    fn sizes_read_as_people_write_them() {
        assert_eq!(size(MAX_HA_BYTES), "64 MiB");
        assert_eq!(size(1 << 30), "1 GiB");
        assert_eq!(size(1536), "1536 bytes");
        assert_eq!(size(2048), "2 KiB");
    }
}
