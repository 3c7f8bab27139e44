//! `hexa lsp`: a language server on stdin and stdout (the Language Server Protocol, through
//! rust-analyzer's `lsp-server` and `lsp-types`). The answers come from `hexa::ide`; here are
//! the protocol and the threads: a reader that frames messages and answers what is not JSON-RPC
//! with an error instead of ending, the message loop, and the checker's worker, which runs the
//! diagnostics of the newest text of each document off the loop, publishes them as they are
//! decided, and never publishes those of a text an edit has replaced.

use super::Exit;
use clap::Args;
use crossbeam_channel::{Receiver, Sender};
use hexa::ide::{self, Access, CompletionKind, Document, Highlight, Lines, SymbolKind};
use hexa_core::sema::DeclKind;
use hexa_diag::{Code, Diagnostic as Finding, Severity};
use hexa_syntax::ast::Span;
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types as lsp;
use std::collections::HashMap;
use std::io::{BufRead, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Run a language server on stdin and stdout, for an editor.
#[derive(Debug, Args)]
#[command(
    after_help = "The editor starts it; it speaks the Language Server Protocol over stdio: diagnostics as you type (those of `hexa check --time-budget T`: the front end's at once, the analysis's as it decides them, off the message loop), quick fixes, hover, go to definition, references, highlights, rename, completion, signature help, inlay hints, folding, document symbols, semantic tokens and formatting (`hexa fmt`'s layout). README \"Editors\" has the set-up for VS Code, Neovim and Helix.\n\nExamples:\n  hexa lsp\n  hexa lsp --time-budget 500ms\n  hexa lsp --no-analysis\n\nExit codes: 0 after `shutdown` and `exit`, 1 when the input ends or `exit` comes without `shutdown`."
)]
pub struct LspArgs {
    /// The analysis of each edit may take up to this time (`2s`, `500ms`), at `hexa check`'s
    /// default budget and in rounds above it while time is left (as `hexa check --time-budget`).
    #[arg(long, value_name = "T", default_value = "1s",
          value_parser = super::analysis::parse_time_budget, allow_hyphen_values = true)]
    pub time_budget: Duration,
    /// Front-end findings only (as `hexa check --no-analysis`).
    #[arg(long)]
    pub no_analysis: bool,
}

/// The longest line of a header the reader takes for one, bytes: a longer one is no header.
const MAX_HEADER_LINE: u64 = 1 << 10;

pub fn run(args: LspArgs) -> anyhow::Result<Exit> {
    let (to_loop, from_reader) = crossbeam_channel::unbounded::<Message>();
    let (to_writer, from_loop) = crossbeam_channel::unbounded::<Message>();
    let writer = std::thread::spawn(move || -> std::io::Result<()> {
        for msg in from_loop {
            msg.write(&mut std::io::stdout().lock())?;
        }
        Ok(())
    });
    std::thread::spawn(move || read_messages(to_loop));
    let connection = Connection {
        sender: to_writer,
        receiver: from_reader,
    };
    let budget = (!args.no_analysis).then_some(args.time_budget);
    let exit = Server::new(connection, budget).run();
    // The loop's sender is gone: the writer writes what it was given, and ends. An analysis
    // still running is not waited for.
    let _ = writer.join();
    Ok(exit)
}

/// Writes one framed message of JSON text to stdout.
fn write_frame(text: &str) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    write!(out, "Content-Length: {}\r\n\r\n{text}", text.len())?;
    out.flush()
}

/// A JSON-RPC error for what cannot be read as a message (no id to answer to: `null`).
fn frame_error(code: ErrorCode, message: &str) {
    let v = serde_json::json!({"jsonrpc": "2.0", "id": null,
        "error": {"code": code as i32, "message": message}});
    let _ = write_frame(&v.to_string());
}

/// What the reader found next in its input.
#[derive(Debug, PartialEq)]
enum Frame {
    /// A message's body.
    Body(Vec<u8>),
    /// Something that frames no message, answered with a parse error saying why; after it the
    /// reader looks for the next `Content-Length` header.
    Bad(String),
    /// The input ended.
    End,
}

/// The framing of the Language Server Protocol over a byte stream: header lines (`Name: value`,
/// ended by CRLF or LF) up to an empty line, then `Content-Length` bytes of body. What cannot
/// be read so (a line that is no header, a length that is no number or is negative, a block
/// without one) is a [`Frame::Bad`], after which the reader skips to the next
/// `Content-Length` wherever it is (the bytes skipped logged on stderr), so that a bad frame
/// costs that frame only; a message over `MAX_LSP_MESSAGE_BYTES` is refused by its length and
/// its body skipped unread.
struct Frames<R> {
    input: R,
    /// After a bad frame: the next header is to be found.
    lost: bool,
    /// The body of a message refused by its length, to skip before the next frame.
    skip: u64,
}

/// A line of the server's log, on stderr (which an editor shows); a stderr that cannot be
/// written is no reason to stop.
fn log(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "hexa lsp: {line}");
}

/// Up to 40 bytes of `bytes` as text, for a log.
fn preview(bytes: &[u8]) -> String {
    let shown: String = bytes
        .iter()
        .take(40)
        .flat_map(|b| std::ascii::escape_default(*b))
        .map(char::from)
        .collect();
    format!("\"{shown}{}\"", if bytes.len() > 40 { "…" } else { "" })
}

impl<R: BufRead> Frames<R> {
    fn new(input: R) -> Frames<R> {
        Frames {
            input,
            lost: false,
            skip: 0,
        }
    }

    /// Skips to just past the next `Content-Length` (in any case), logging what it skipped;
    /// false at the end of the input.
    fn find_header(&mut self) -> std::io::Result<bool> {
        const NEEDLE: &[u8] = b"content-length";
        let (mut matched, mut seen) = (0, 0u64);
        let mut start = Vec::new();
        loop {
            let buf = self.input.fill_buf()?;
            if buf.is_empty() {
                if seen > 0 {
                    log(&format!(
                        "skipped {seen} bytes at the end of the input, which frame no message: {}",
                        preview(&start)
                    ));
                }
                return Ok(false);
            }
            let mut used = 0;
            let mut found = false;
            for &b in buf {
                used += 1;
                if start.len() < 41 {
                    start.push(b);
                }
                let b = b.to_ascii_lowercase();
                // The needle's first letter occurs in it only there, so a failed match
                // restarts at this byte.
                matched = if b == NEEDLE[matched] {
                    matched + 1
                } else {
                    usize::from(b == NEEDLE[0])
                };
                if matched == NEEDLE.len() {
                    found = true;
                    break;
                }
            }
            self.input.consume(used);
            seen += used as u64;
            if found {
                let skipped = seen - NEEDLE.len() as u64;
                if skipped > 0 {
                    let end = (skipped as usize).min(start.len());
                    log(&format!(
                        "skipped {skipped} bytes to the next Content-Length header: {}",
                        preview(&start[..end])
                    ));
                }
                return Ok(true);
            }
        }
    }

    /// The next frame.
    fn next(&mut self) -> std::io::Result<Frame> {
        if self.skip > 0 {
            // A refused message's body, skipped unread.
            let n = std::mem::take(&mut self.skip);
            if std::io::copy(&mut (&mut self.input).take(n), &mut std::io::sink())? < n {
                return Ok(Frame::End);
            }
        }
        let mut first = Vec::new();
        if self.lost {
            if !self.find_header()? {
                return Ok(Frame::End);
            }
            self.lost = false;
            first.extend_from_slice(b"Content-Length");
        }
        let mut length: Option<Result<u64, String>> = None;
        let mut line = Vec::new();
        loop {
            let got = super::input::read_line_limited(&mut self.input, &mut line, MAX_HEADER_LINE)?;
            let mut whole = std::mem::take(&mut first);
            whole.extend_from_slice(&line);
            match got {
                None => {
                    self.lost = true;
                    return Ok(Frame::Bad(format!(
                        "a header line longer than {MAX_HEADER_LINE} bytes: {}",
                        preview(&whole)
                    )));
                }
                // The input ended, or ended inside a line.
                Some(0) => return Ok(Frame::End),
                Some(_) if !line.ends_with(b"\n") => return Ok(Frame::End),
                Some(_) => {}
            }
            let text = whole.strip_suffix(b"\n").unwrap_or(&whole);
            let text = text.strip_suffix(b"\r").unwrap_or(text);
            if text.is_empty() {
                break;
            }
            let header = std::str::from_utf8(text)
                .ok()
                .filter(|t| t.bytes().all(|b| b == b'\t' || (b' '..=b'~').contains(&b)))
                .and_then(|t| t.split_once(':'))
                .filter(|(name, _)| {
                    !name.is_empty()
                        && name
                            .bytes()
                            .all(|b| b.is_ascii_alphanumeric() || b"-_.!#$%&'*+^`|~".contains(&b))
                });
            let Some((name, value)) = header else {
                self.lost = true;
                return Ok(Frame::Bad(format!(
                    "a line that is no header: {}",
                    preview(text)
                )));
            };
            if name.eq_ignore_ascii_case("content-length") {
                let value = value.trim();
                length = Some(match value.parse::<u64>() {
                    Ok(n) => Ok(n),
                    Err(_) if value.starts_with('-') => {
                        Err(format!("Content-Length `{value}` is negative"))
                    }
                    Err(_) => Err(format!("bad Content-Length `{value}`: not a number")),
                });
            }
        }
        let limit = super::input::MAX_LSP_MESSAGE_BYTES;
        match length {
            None => {
                self.lost = true;
                Ok(Frame::Bad("a message without Content-Length".into()))
            }
            Some(Err(why)) => {
                self.lost = true;
                Ok(Frame::Bad(why))
            }
            Some(Ok(n)) if n > limit => {
                // Refused by its length, at once; its body is skipped unread before the next.
                self.skip = n;
                Ok(Frame::Bad(format!(
                    "a message of {n} bytes, over the limit of {} ({limit} bytes): its body is skipped",
                    super::input::size(limit)
                )))
            }
            Some(Ok(n)) => {
                let mut body = vec![0; n as usize];
                match self.input.read_exact(&mut body) {
                    Ok(()) => Ok(Frame::Body(body)),
                    Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => Ok(Frame::End),
                    Err(e) => Err(e),
                }
            }
        }
    }
}

/// A JSON-RPC id as the protocol has it: a number or a string.
fn valid_id(id: &serde_json::Value) -> bool {
    id.is_string() || id.as_i64().is_some_and(|n| i32::try_from(n).is_ok())
}

/// Reads framed messages from stdin and passes them on until the input ends or `exit` comes.
/// What frames no message (see [`Frames`]), a body that is not JSON, or not a JSON-RPC message,
/// and a request whose id is neither a number nor a string are answered with an error (parse
/// error, invalid request; the id `null` where there is none to answer to), and reading goes on.
fn read_messages(to_loop: Sender<Message>) {
    let stdin = std::io::stdin();
    let mut frames = Frames::new(stdin.lock());
    loop {
        let body = match frames.next() {
            Ok(Frame::Body(body)) => body,
            Ok(Frame::Bad(why)) => {
                log(&why);
                frame_error(ErrorCode::ParseError, &why);
                continue;
            }
            Ok(Frame::End) => return,
            Err(e) => {
                log(&format!("cannot read the input: {e}"));
                return;
            }
        };
        let value: serde_json::Value = match serde_json::from_slice(&body) {
            Ok(v) => v,
            Err(e) => {
                frame_error(
                    ErrorCode::ParseError,
                    &format!("the message is not JSON: {e}"),
                );
                continue;
            }
        };
        let invalid = |why: String| {
            let id = value
                .get("id")
                .filter(|id| valid_id(id))
                .cloned()
                .unwrap_or(serde_json::Value::Null);
            let v = serde_json::json!({"jsonrpc": "2.0", "id": id, "error": {
                "code": ErrorCode::InvalidRequest as i32, "message": why}});
            let _ = write_frame(&v.to_string());
        };
        // A request's id must be one the answer can carry (lsp-server would take a request
        // with another id for a notification, and answer nothing).
        if let Some(id) = value.get("id").filter(|id| !valid_id(id)) {
            if value.get("method").is_some() {
                invalid(format!(
                    "the id of a request is a number (32 bits) or a string, not {id}"
                ));
                continue;
            }
        }
        let msg: Message = match serde_json::from_value(value.clone()) {
            Ok(m) => m,
            Err(e) => {
                invalid(format!(
                    "not a JSON-RPC request, response or notification: {e}"
                ));
                continue;
            }
        };
        let exit = matches!(&msg, Message::Notification(n) if n.method == "exit");
        if to_loop.send(msg).is_err() || exit {
            return;
        }
    }
}

/// A text for the checker's worker: the document, its version and text (`None`: it was
/// closed, its diagnostics are cleared), and the flag the loop sets when an edit or the close
/// of the document makes the job stale (its analysis stops then: `analysis::analyse_unless`).
struct Job {
    uri: lsp::Uri,
    version: i32,
    text: Option<Arc<str>>,
    stale: Arc<AtomicBool>,
}

/// The newest version of each open document, which a worker's result must still be of.
type Versions = Arc<Mutex<HashMap<String, i32>>>;

/// A document's key in the server's maps: its URI as text (`lsp::Uri` hashes through a cache,
/// which makes a poor key).
fn key(uri: &lsp::Uri) -> String {
    uri.as_str().to_string()
}

fn current(versions: &Versions, uri: &lsp::Uri, version: i32) -> bool {
    versions
        .lock()
        .map(|v| v.get(&key(uri)) == Some(&version))
        .unwrap_or(false)
}

/// The notification that tells a client how far the diagnostics of a version are: `stage` is
/// `front-end` once the front end's are published (the analysis, if any, runs from then on)
/// and `done` once the last are; a text an edit replaced gets no `done`.
const PROGRESS: &str = "hexa/diagnosticsProgress";

/// The checker's worker: takes the newest job of each document (the older ones waiting are
/// dropped), and publishes its diagnostics as they are decided (`ide::diagnostics_as_decided`):
/// the front end's at once, then the analysis's as it goes, each only while no edit came
/// meanwhile.
fn check_worker(
    jobs: Receiver<Job>,
    out: Sender<Notification>,
    versions: Versions,
    budget: Option<Duration>,
) {
    let publish = |uri: &lsp::Uri, version: Option<i32>, diagnostics| {
        let params = lsp::PublishDiagnosticsParams {
            uri: uri.clone(),
            diagnostics,
            version,
        };
        let n = Notification::new("textDocument/publishDiagnostics".into(), params);
        out.send(n).is_ok()
    };
    while let Ok(first) = jobs.recv() {
        let mut newest: Vec<Job> = vec![first];
        for job in jobs.try_iter() {
            newest.retain(|j| j.uri != job.uri);
            newest.push(job);
        }
        for job in newest {
            let Some(text) = &job.text else {
                if !publish(&job.uri, None, Vec::new()) {
                    return;
                }
                continue;
            };
            if !current(&versions, &job.uri, job.version) {
                continue;
            }
            let lines = Lines::new(text);
            let mut open = true;
            // What was published last for this text: the same again is not sent.
            let mut last: Option<(Vec<Finding>, Vec<ide::Band>)> = None;
            let run = std::panic::AssertUnwindSafe(|| {
                let report = &mut |stage, found: &[Finding], bands: &[ide::Band]| {
                    if !open || !current(&versions, &job.uri, job.version) {
                        return;
                    }
                    let now = (found.to_vec(), bands.to_vec());
                    if last.as_ref() != Some(&now) {
                        let diagnostics = (found.iter())
                            .map(|d| {
                                let mut lsp = diagnostic(&job.uri, text, &lines, d);
                                let band = bands
                                    .iter()
                                    .find(|b| d.code == Code::Chattering && b.span == d.span);
                                if let Some(b) = band {
                                    lsp.data = Some(band_data(text, &lines, b));
                                }
                                lsp
                            })
                            .collect();
                        last = Some(now);
                        open = publish(&job.uri, Some(job.version), diagnostics);
                    }
                    let stage = match stage {
                        ide::Stage::FrontEnd => "front-end",
                        ide::Stage::Analysis => return,
                        ide::Stage::Done => "done",
                    };
                    let n = Notification::new(
                        PROGRESS.into(),
                        serde_json::json!({"uri": job.uri.as_str(), "version": job.version,
                            "stage": stage}),
                    );
                    open = open && out.send(n).is_ok();
                };
                ide::diagnostics_as_decided(text, budget, Some(&job.stale), report)
            });
            let _ = std::panic::catch_unwind(run);
            if !open {
                return;
            }
        }
    }
}

/// A chattering finding's checked band, as its diagnostic's `data`: the code action's title
/// and edits.
fn band_data(text: &str, lines: &Lines, b: &ide::Band) -> serde_json::Value {
    let edits: Vec<lsp::TextEdit> = (b.edits.iter())
        .map(|(s, t)| lsp::TextEdit {
            range: range(text, lines, *s),
            new_text: t.clone(),
        })
        .collect();
    serde_json::json!({"band": {"title": b.title, "edits": edits}})
}

fn range(text: &str, lines: &Lines, span: Span) -> lsp::Range {
    let p = |o: u32| {
        let (line, character) = lines.position(text, o as usize);
        lsp::Position { line, character }
    };
    lsp::Range {
        start: p(span.start),
        end: p(span.end),
    }
}

/// A finding as the protocol has it: its code and message as `hexa check` gives them, then its
/// label, notes and help on lines of their own; its secondary labels as related places.
fn diagnostic(uri: &lsp::Uri, text: &str, lines: &Lines, d: &Finding) -> lsp::Diagnostic {
    let mut message = d.message.clone();
    if let Some(l) = &d.label {
        message.push_str(&format!("\n{l}"));
    }
    for n in d.all_notes() {
        message.push_str(&format!("\nnote: {n}"));
    }
    if let Some(h) = &d.help {
        message.push_str(&format!("\nhelp: {h}"));
    }
    let related: Vec<lsp::DiagnosticRelatedInformation> = d
        .secondary
        .iter()
        .map(|l| lsp::DiagnosticRelatedInformation {
            location: lsp::Location {
                uri: uri.clone(),
                range: range(text, lines, l.span),
            },
            message: l.message.clone(),
        })
        .collect();
    lsp::Diagnostic {
        range: range(text, lines, d.span),
        severity: Some(match d.severity {
            Severity::Error => lsp::DiagnosticSeverity::ERROR,
            Severity::Warning => lsp::DiagnosticSeverity::WARNING,
            Severity::Note => lsp::DiagnosticSeverity::INFORMATION,
        }),
        code: Some(lsp::NumberOrString::String(d.code.as_str().to_string())),
        source: Some("hexa".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        // What the code action of a "did you mean" puts in place of the range.
        data: (d.replacement.as_ref()).map(|r| serde_json::json!({ "replacement": r })),
        ..Default::default()
    }
}

/// The semantic token types, in the legend's order, and each highlight's type and modifiers.
const TOKEN_TYPES: [lsp::SemanticTokenType; 12] = [
    lsp::SemanticTokenType::KEYWORD,
    lsp::SemanticTokenType::COMMENT,
    lsp::SemanticTokenType::STRING,
    lsp::SemanticTokenType::NUMBER,
    lsp::SemanticTokenType::OPERATOR,
    lsp::SemanticTokenType::TYPE,
    lsp::SemanticTokenType::PARAMETER,
    lsp::SemanticTokenType::PROPERTY,
    lsp::SemanticTokenType::VARIABLE,
    lsp::SemanticTokenType::FUNCTION,
    lsp::SemanticTokenType::ENUM_MEMBER,
    lsp::SemanticTokenType::NAMESPACE,
];
const TOKEN_MODIFIERS: [lsp::SemanticTokenModifier; 3] = [
    lsp::SemanticTokenModifier::DECLARATION,
    lsp::SemanticTokenModifier::READONLY,
    lsp::SemanticTokenModifier::DEFAULT_LIBRARY,
];
const READONLY: u32 = 1 << 1;
const LIBRARY: u32 = 1 << 2;

/// A highlight's token type (its index in `TOKEN_TYPES`) and modifiers (bits of
/// `TOKEN_MODIFIERS`, the declaration's aside).
fn token_type(h: Highlight) -> (u32, u32) {
    let at = |t: lsp::SemanticTokenType| TOKEN_TYPES.iter().position(|x| *x == t).unwrap() as u32;
    use lsp::SemanticTokenType as T;
    match h {
        Highlight::Keyword => (at(T::KEYWORD), 0),
        Highlight::Comment => (at(T::COMMENT), 0),
        Highlight::String => (at(T::STRING), 0),
        Highlight::Number => (at(T::NUMBER), 0),
        Highlight::Operator => (at(T::OPERATOR), 0),
        Highlight::Type => (at(T::TYPE), 0),
        Highlight::Param => (at(T::PARAMETER), READONLY),
        Highlight::Input => (at(T::PROPERTY), READONLY),
        Highlight::Output => (at(T::PROPERTY), 0),
        Highlight::Var => (at(T::VARIABLE), 0),
        Highlight::Let => (at(T::VARIABLE), READONLY),
        Highlight::Guard => (at(T::FUNCTION), 0),
        Highlight::Behaviour => (at(T::ENUM_MEMBER), 0),
        Highlight::Port => (at(T::NAMESPACE), LIBRARY),
        Highlight::Function => (at(T::FUNCTION), LIBRARY),
        Highlight::BuiltinName => (at(T::VARIABLE), LIBRARY | READONLY),
        Highlight::Field => (at(T::PROPERTY), 0),
    }
}

fn capabilities() -> lsp::ServerCapabilities {
    lsp::ServerCapabilities {
        position_encoding: Some(lsp::PositionEncodingKind::UTF16),
        text_document_sync: Some(lsp::TextDocumentSyncCapability::Options(
            lsp::TextDocumentSyncOptions {
                open_close: Some(true),
                change: Some(lsp::TextDocumentSyncKind::FULL),
                ..Default::default()
            },
        )),
        hover_provider: Some(lsp::HoverProviderCapability::Simple(true)),
        definition_provider: Some(lsp::OneOf::Left(true)),
        completion_provider: Some(lsp::CompletionOptions {
            trigger_characters: Some(vec![".".into()]),
            ..Default::default()
        }),
        document_symbol_provider: Some(lsp::OneOf::Left(true)),
        references_provider: Some(lsp::OneOf::Left(true)),
        folding_range_provider: Some(lsp::FoldingRangeProviderCapability::Simple(true)),
        signature_help_provider: Some(lsp::SignatureHelpOptions {
            trigger_characters: Some(vec!["(".into(), ",".into()]),
            retrigger_characters: None,
            work_done_progress_options: Default::default(),
        }),
        inlay_hint_provider: Some(lsp::OneOf::Left(true)),
        workspace_symbol_provider: Some(lsp::OneOf::Left(true)),
        document_highlight_provider: Some(lsp::OneOf::Left(true)),
        rename_provider: Some(lsp::OneOf::Right(lsp::RenameOptions {
            prepare_provider: Some(true),
            work_done_progress_options: Default::default(),
        })),
        code_action_provider: Some(lsp::CodeActionProviderCapability::Options(
            lsp::CodeActionOptions {
                code_action_kinds: Some(vec![lsp::CodeActionKind::QUICKFIX]),
                ..Default::default()
            },
        )),
        document_formatting_provider: Some(lsp::OneOf::Left(true)),
        semantic_tokens_provider: Some(
            lsp::SemanticTokensServerCapabilities::SemanticTokensOptions(
                lsp::SemanticTokensOptions {
                    legend: lsp::SemanticTokensLegend {
                        token_types: TOKEN_TYPES.to_vec(),
                        token_modifiers: TOKEN_MODIFIERS.to_vec(),
                    },
                    full: Some(lsp::SemanticTokensFullOptions::Bool(true)),
                    range: None,
                    ..Default::default()
                },
            ),
        ),
        ..Default::default()
    }
}

/// An open document: what `ide` made of its text.
struct Open {
    doc: Document,
}

/// Why a request got no result.
struct Refusal {
    code: ErrorCode,
    message: String,
}

impl Refusal {
    fn new(code: ErrorCode, message: impl Into<String>) -> Refusal {
        Refusal {
            code,
            message: message.into(),
        }
    }
}

struct Server {
    connection: Connection,
    documents: HashMap<String, Open>,
    versions: Versions,
    jobs: Sender<Job>,
    /// The stale flag of each document's newest job.
    stale: HashMap<String, Arc<AtomicBool>>,
    /// The worker's diagnostics, which the loop sends on.
    published: Receiver<Notification>,
    initialized: bool,
    shut_down: bool,
    /// The workspace's folders, whose `.ha` files `workspace/symbol` reads.
    roots: Vec<PathBuf>,
}

impl Server {
    fn new(connection: Connection, budget: Option<Duration>) -> Server {
        let versions: Versions = Arc::default();
        let (jobs, from_loop) = crossbeam_channel::unbounded();
        let (out, published) = crossbeam_channel::unbounded();
        let v = versions.clone();
        std::thread::spawn(move || check_worker(from_loop, out, v, budget));
        Server {
            connection,
            documents: HashMap::new(),
            versions,
            jobs,
            stale: HashMap::new(),
            published,
            initialized: false,
            shut_down: false,
            roots: Vec::new(),
        }
    }

    /// The message loop, to `exit` or the end of the input; how it ended: clean after a
    /// `shutdown` request, else a run that failed (the protocol's exit code 1).
    fn run(mut self) -> Exit {
        let mut exit = Exit::RunFailed;
        loop {
            let msg = crossbeam_channel::select! {
                recv(self.connection.receiver) -> msg => match msg {
                    Ok(msg) => msg,
                    Err(_) => break,
                },
                recv(self.published) -> n => {
                    if let Ok(n) = n {
                        self.send(n);
                    }
                    continue;
                }
            };
            match msg {
                Message::Request(req) => self.request(req),
                Message::Notification(n) if n.method == "exit" => {
                    if self.shut_down {
                        exit = Exit::Clean;
                    }
                    break;
                }
                Message::Notification(n) => self.notification(n),
                Message::Response(_) => {}
            }
        }
        exit
    }

    fn send(&self, msg: impl Into<Message>) {
        let _ = self.connection.sender.send(msg.into());
    }

    fn request(&mut self, req: Request) {
        let id = req.id.clone();
        let result = if req.method == "initialize" {
            if self.initialized {
                Err(Refusal::new(
                    ErrorCode::InvalidRequest,
                    "already initialized",
                ))
            } else {
                self.initialized = true;
                self.roots = workspace_roots(&req.params);
                Ok(serde_json::json!({
                    "capabilities": capabilities(),
                    "serverInfo": {"name": "hexa", "version": env!("CARGO_PKG_VERSION")},
                }))
            }
        } else if !self.initialized {
            Err(Refusal::new(
                ErrorCode::ServerNotInitialized,
                "the server is not initialized",
            ))
        } else if self.shut_down {
            Err(Refusal::new(
                ErrorCode::InvalidRequest,
                "the server is shut down",
            ))
        } else if req.method == "shutdown" {
            self.shut_down = true;
            Ok(serde_json::Value::Null)
        } else if req.method == "workspace/symbol" {
            serde_json::from_value::<lsp::WorkspaceSymbolParams>(req.params)
                .map_err(|e| {
                    Refusal::new(
                        ErrorCode::InvalidParams,
                        format!("bad parameters for `workspace/symbol`: {e}"),
                    )
                })
                .and_then(|p| {
                    serde_json::to_value(workspace_symbols(&self.documents, &self.roots, &p.query))
                        .map_err(|e| Refusal::new(ErrorCode::InternalError, e.to_string()))
                })
        } else {
            let documents = &self.documents;
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| answer(documents, req)))
                .unwrap_or_else(|_| {
                    Err(Refusal::new(
                        ErrorCode::InternalError,
                        "the server failed on this request",
                    ))
                })
        };
        let response = match result {
            Ok(v) => Response::new_ok(id, v),
            Err(r) => Response::new_err(id, r.code as i32, r.message),
        };
        self.send(response);
    }

    fn notification(&mut self, n: Notification) {
        if !self.initialized {
            return;
        }
        match n.method.as_str() {
            "textDocument/didOpen" => {
                if let Ok(p) = serde_json::from_value::<lsp::DidOpenTextDocumentParams>(n.params) {
                    let d = p.text_document;
                    self.update(d.uri, d.version, d.text);
                }
            }
            "textDocument/didChange" => {
                if let Ok(p) = serde_json::from_value::<lsp::DidChangeTextDocumentParams>(n.params)
                {
                    let uri = p.text_document.uri;
                    let Some(open) = self.documents.get(&key(&uri)) else {
                        return;
                    };
                    let mut text = open.doc.text().to_string();
                    for change in p.content_changes {
                        text = match change.range {
                            None => change.text,
                            // A client may send ranges although the server asks for whole texts.
                            Some(r) => {
                                let lines = Lines::new(&text);
                                let a = lines.offset(&text, r.start.line, r.start.character);
                                let b = lines.offset(&text, r.end.line, r.end.character).max(a);
                                format!("{}{}{}", &text[..a], change.text, &text[b..])
                            }
                        };
                    }
                    self.update(uri, p.text_document.version, text);
                }
            }
            "textDocument/didClose" => {
                if let Ok(p) = serde_json::from_value::<lsp::DidCloseTextDocumentParams>(n.params) {
                    let uri = p.text_document.uri;
                    self.documents.remove(&key(&uri));
                    if let Ok(mut v) = self.versions.lock() {
                        v.remove(&key(&uri));
                    }
                    let k = key(&uri);
                    self.queue(uri, 0, None);
                    // A closed document's job only clears its diagnostics: no analysis to stop.
                    self.stale.remove(&k);
                }
            }
            _ => {}
        }
    }

    /// A document's new text: read now for the requests, checked by the worker.
    fn update(&mut self, uri: lsp::Uri, version: i32, text: String) {
        if let Ok(mut v) = self.versions.lock() {
            v.insert(key(&uri), version);
        }
        let job_text: Arc<str> = Arc::from(text.as_str());
        let doc = std::panic::catch_unwind(|| Document::new(text))
            .unwrap_or_else(|_| Document::new(String::new()));
        self.documents.insert(key(&uri), Open { doc });
        self.queue(uri, version, Some(job_text));
    }

    /// Queues a job for the worker: the document's earlier job, queued or running, is stale.
    fn queue(&mut self, uri: lsp::Uri, version: i32, text: Option<Arc<str>>) {
        let stale = Arc::new(AtomicBool::new(false));
        if let Some(old) = self.stale.insert(key(&uri), stale.clone()) {
            old.store(true, Ordering::Relaxed);
        }
        let _ = self.jobs.send(Job {
            uri,
            version,
            text,
            stale,
        });
    }
}

/// The folders of the workspace an `initialize` names: its `workspaceFolders`, else its
/// `rootUri`, else its `rootPath`; `file:` URIs only.
fn workspace_roots(params: &serde_json::Value) -> Vec<PathBuf> {
    let folders = params["workspaceFolders"].as_array();
    let uris: Vec<&str> = match folders {
        Some(f) => f.iter().filter_map(|f| f["uri"].as_str()).collect(),
        None => params["rootUri"].as_str().into_iter().collect(),
    };
    let mut roots: Vec<PathBuf> = uris.into_iter().filter_map(file_path).collect();
    if roots.is_empty() {
        roots.extend(params["rootPath"].as_str().map(PathBuf::from));
    }
    roots
}

/// The path of a `file:` URI, its `%XX` escapes decoded.
fn file_path(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file://")?;
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        match (
            bytes[i],
            bytes.get(i + 1).copied().and_then(hex),
            bytes.get(i + 2).copied().and_then(hex),
        ) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (b, _, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok().map(PathBuf::from)
}

/// The `file:` URI of an absolute path, its bytes outside the unreserved ones and `/` escaped.
fn file_uri(path: &Path) -> Option<lsp::Uri> {
    let mut out = String::from("file://");
    for b in path.to_str()?.bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out.parse().ok()
}

/// The most `.ha` files `workspace/symbol` reads in the workspace's folders, and how deep it
/// looks: a bound on the time one query takes.
const MAX_WORKSPACE_FILES: usize = 2000;
const MAX_WORKSPACE_DEPTH: usize = 8;

/// The `.ha` files under `dir`, to `MAX_WORKSPACE_DEPTH` and `MAX_WORKSPACE_FILES`, in name
/// order; hidden folders, `target` and `node_modules` are skipped, and what cannot be read is.
fn ha_files(dir: &Path, depth: usize, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for path in entries {
        if out.len() >= MAX_WORKSPACE_FILES {
            return;
        }
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if path.is_dir() {
            let skipped = name.starts_with('.') || name == "target" || name == "node_modules";
            if !skipped && depth < MAX_WORKSPACE_DEPTH {
                ha_files(&path, depth + 1, out);
            }
        } else if name.ends_with(".ha") {
            out.push(path);
        }
    }
}

/// The symbols of the open documents and of the workspace's other `.ha` files whose name holds
/// `query`'s characters in order (any case), the edges under a behaviour included.
fn workspace_symbols(
    documents: &HashMap<String, Open>,
    roots: &[PathBuf],
    query: &str,
) -> Vec<lsp::WorkspaceSymbol> {
    let query: Vec<char> = query.to_lowercase().chars().collect();
    let matches = |name: &str| {
        let mut q = query.iter().peekable();
        for c in name.to_lowercase().chars() {
            if q.peek() == Some(&&c) {
                q.next();
            }
        }
        q.peek().is_none()
    };
    let mut out = Vec::new();
    let mut add = |uri: &lsp::Uri, doc: &Document, file: &str| {
        let mut stack: Vec<(ide::Symbol, Option<String>)> =
            doc.symbols().into_iter().map(|s| (s, None)).collect();
        while let Some((s, container)) = stack.pop() {
            if matches(&s.name) {
                let (line, character) = doc.position(s.name_span.start as usize);
                let (end_line, end_character) = doc.position(s.name_span.end as usize);
                out.push(lsp::WorkspaceSymbol {
                    name: s.name.clone(),
                    kind: symbol_kind(s.kind),
                    tags: None,
                    container_name: Some(container.clone().unwrap_or_else(|| file.to_string())),
                    location: lsp::OneOf::Left(lsp::Location {
                        uri: uri.clone(),
                        range: lsp::Range {
                            start: lsp::Position { line, character },
                            end: lsp::Position {
                                line: end_line,
                                character: end_character,
                            },
                        },
                    }),
                    data: None,
                });
            }
            let name = s.name.clone();
            stack.extend(s.children.into_iter().map(|c| (c, Some(name.clone()))));
        }
    };
    for (k, open) in documents {
        if let Ok(uri) = k.parse::<lsp::Uri>() {
            let file = k.rsplit('/').next().unwrap_or(k).to_string();
            add(&uri, &open.doc, &file);
        }
    }
    let mut files = Vec::new();
    for root in roots {
        ha_files(root, 0, &mut files);
    }
    for path in files {
        let Some(uri) = file_uri(&path) else { continue };
        if documents.contains_key(&key(&uri)) {
            continue;
        }
        let Ok(text) = super::input::read_source(&path) else {
            continue;
        };
        let file = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("")
            .to_string();
        let doc = std::panic::catch_unwind(|| Document::new(text));
        if let Ok(doc) = doc {
            add(&uri, &doc, &file);
        }
    }
    out
}

/// The answer to a request about a document.
fn answer(documents: &HashMap<String, Open>, req: Request) -> Result<serde_json::Value, Refusal> {
    fn params<P: serde::de::DeserializeOwned>(req: Request) -> Result<P, Refusal> {
        serde_json::from_value(req.params).map_err(|e| {
            Refusal::new(
                ErrorCode::InvalidParams,
                format!("bad parameters for `{}`: {e}", req.method),
            )
        })
    }
    let open = |uri: &lsp::Uri| {
        documents.get(&key(uri)).ok_or_else(|| {
            Refusal::new(
                ErrorCode::InvalidParams,
                format!("`{}` is not open", uri.as_str()),
            )
        })
    };
    fn json(v: impl serde::Serialize) -> Result<serde_json::Value, Refusal> {
        serde_json::to_value(v).map_err(|e| Refusal::new(ErrorCode::InternalError, e.to_string()))
    }
    let at = |doc: &Document, p: lsp::Position| doc.offset(p.line, p.character);
    let span_range = |doc: &Document, s: Span| {
        let p = |o: u32| {
            let (line, character) = doc.position(o as usize);
            lsp::Position { line, character }
        };
        lsp::Range {
            start: p(s.start),
            end: p(s.end),
        }
    };
    match req.method.as_str() {
        "textDocument/hover" => {
            let p: lsp::HoverParams = params(req)?;
            let tp = p.text_document_position_params;
            let doc = &open(&tp.text_document.uri)?.doc;
            json(doc.hover(at(doc, tp.position)).map(|h| lsp::Hover {
                contents: lsp::HoverContents::Markup(lsp::MarkupContent {
                    kind: lsp::MarkupKind::Markdown,
                    value: h.markdown,
                }),
                range: Some(span_range(doc, h.span)),
            }))
        }
        "textDocument/definition" => {
            let p: lsp::GotoDefinitionParams = params(req)?;
            let tp = p.text_document_position_params;
            let doc = &open(&tp.text_document.uri)?.doc;
            json(doc.definition(at(doc, tp.position)).map(|s| {
                lsp::GotoDefinitionResponse::Scalar(lsp::Location {
                    uri: tp.text_document.uri.clone(),
                    range: span_range(doc, s),
                })
            }))
        }
        "textDocument/completion" => {
            let p: lsp::CompletionParams = params(req)?;
            let tp = p.text_document_position;
            let doc = &open(&tp.text_document.uri)?.doc;
            let (replace, items) = doc.completions(at(doc, tp.position));
            let range = span_range(doc, replace);
            let items: Vec<lsp::CompletionItem> = items
                .into_iter()
                .map(|c| lsp::CompletionItem {
                    kind: Some(completion_kind(c.kind)),
                    detail: Some(c.detail),
                    documentation: c.documentation.map(|d| {
                        lsp::Documentation::MarkupContent(lsp::MarkupContent {
                            kind: lsp::MarkupKind::Markdown,
                            value: d,
                        })
                    }),
                    text_edit: Some(lsp::CompletionTextEdit::Edit(lsp::TextEdit {
                        range,
                        new_text: c.label.clone(),
                    })),
                    label: c.label,
                    ..Default::default()
                })
                .collect();
            json(lsp::CompletionResponse::Array(items))
        }
        "textDocument/documentSymbol" => {
            let p: lsp::DocumentSymbolParams = params(req)?;
            let doc = &open(&p.text_document.uri)?.doc;
            fn nested(s: ide::Symbol, range: &dyn Fn(Span) -> lsp::Range) -> lsp::DocumentSymbol {
                #[allow(deprecated)]
                lsp::DocumentSymbol {
                    name: s.name,
                    detail: s.detail,
                    kind: symbol_kind(s.kind),
                    tags: None,
                    deprecated: None,
                    range: range(s.span),
                    selection_range: range(s.name_span),
                    children: (!s.children.is_empty())
                        .then(|| (s.children.into_iter()).map(|c| nested(c, range)).collect()),
                }
            }
            let range = |s: Span| span_range(doc, s);
            let symbols: Vec<lsp::DocumentSymbol> = (doc.symbols().into_iter())
                .map(|s| nested(s, &range))
                .collect();
            json(lsp::DocumentSymbolResponse::Nested(symbols))
        }
        "textDocument/foldingRange" => {
            let p: lsp::FoldingRangeParams = params(req)?;
            let doc = &open(&p.text_document.uri)?.doc;
            let folds: Vec<lsp::FoldingRange> = (doc.folds().into_iter())
                .map(|f| lsp::FoldingRange {
                    start_line: doc.position(f.span.start as usize).0,
                    end_line: doc.position(f.span.end as usize).0,
                    kind: Some(if f.comment {
                        lsp::FoldingRangeKind::Comment
                    } else {
                        lsp::FoldingRangeKind::Region
                    }),
                    ..Default::default()
                })
                .collect();
            json(folds)
        }
        "textDocument/signatureHelp" => {
            let p: lsp::SignatureHelpParams = params(req)?;
            let tp = p.text_document_position_params;
            let doc = &open(&tp.text_document.uri)?.doc;
            json(doc.signature_help(at(doc, tp.position)).map(|s| {
                // Parameter labels as UTF-16 offsets into the label, as the protocol counts.
                let utf16 = |b: usize| s.label[..b].encode_utf16().count() as u32;
                lsp::SignatureHelp {
                    signatures: vec![lsp::SignatureInformation {
                        documentation: s.documentation.clone().map(|d| {
                            lsp::Documentation::MarkupContent(lsp::MarkupContent {
                                kind: lsp::MarkupKind::Markdown,
                                value: d,
                            })
                        }),
                        parameters: Some(
                            (s.parameters.iter())
                                .map(|&(a, b)| lsp::ParameterInformation {
                                    label: lsp::ParameterLabel::LabelOffsets([utf16(a), utf16(b)]),
                                    documentation: None,
                                })
                                .collect(),
                        ),
                        active_parameter: Some(s.active as u32),
                        label: s.label.clone(),
                    }],
                    active_signature: Some(0),
                    active_parameter: Some(s.active as u32),
                }
            }))
        }
        "textDocument/inlayHint" => {
            let p: lsp::InlayHintParams = params(req)?;
            let doc = &open(&p.text_document.uri)?.doc;
            let range = Span::new(at(doc, p.range.start), at(doc, p.range.end));
            let hints: Vec<lsp::InlayHint> = (doc.inlays(range).into_iter())
                .map(|h| {
                    let (line, character) = doc.position(h.offset);
                    let parameter = h.kind == ide::InlayKind::Parameter;
                    lsp::InlayHint {
                        position: lsp::Position { line, character },
                        label: lsp::InlayHintLabel::String(h.label),
                        kind: Some(if parameter {
                            lsp::InlayHintKind::PARAMETER
                        } else {
                            lsp::InlayHintKind::TYPE
                        }),
                        text_edits: None,
                        tooltip: None,
                        padding_left: None,
                        padding_right: Some(parameter),
                        data: None,
                    }
                })
                .collect();
            json(hints)
        }
        "textDocument/semanticTokens/full" => {
            let p: lsp::SemanticTokensParams = params(req)?;
            let doc = &open(&p.text_document.uri)?.doc;
            let mut data = Vec::new();
            let (mut line, mut col) = (0, 0);
            for h in doc.highlights() {
                let (l, c) = doc.position(h.span.start as usize);
                let (_, end) = doc.position(h.span.end as usize);
                let (token_type, mut modifiers) = token_type(h.kind);
                if h.declaration {
                    modifiers |= 1;
                }
                data.push(lsp::SemanticToken {
                    delta_line: l - line,
                    delta_start: if l == line { c - col } else { c },
                    length: end.saturating_sub(c),
                    token_type,
                    token_modifiers_bitset: modifiers,
                });
                (line, col) = (l, c);
            }
            json(lsp::SemanticTokensResult::Tokens(lsp::SemanticTokens {
                result_id: None,
                data,
            }))
        }
        "textDocument/formatting" => {
            let p: lsp::DocumentFormattingParams = params(req)?;
            let doc = &open(&p.text_document.uri)?.doc;
            let edits: Vec<lsp::TextEdit> = doc
                .formatted()
                .map(|new_text| lsp::TextEdit {
                    range: span_range(doc, Span::new(0, doc.text().len())),
                    new_text,
                })
                .into_iter()
                .collect();
            json(edits)
        }
        "textDocument/references" => {
            let p: lsp::ReferenceParams = params(req)?;
            let tp = p.text_document_position;
            let doc = &open(&tp.text_document.uri)?.doc;
            let uri = &tp.text_document.uri;
            json(doc.uses(at(doc, tp.position)).map(|u| {
                (u.uses.into_iter())
                    .filter(|u| p.context.include_declaration || u.access != Access::Declaration)
                    .map(|u| lsp::Location {
                        uri: uri.clone(),
                        range: span_range(doc, u.span),
                    })
                    .collect::<Vec<_>>()
            }))
        }
        "textDocument/documentHighlight" => {
            let p: lsp::DocumentHighlightParams = params(req)?;
            let tp = p.text_document_position_params;
            let doc = &open(&tp.text_document.uri)?.doc;
            json(doc.uses(at(doc, tp.position)).map(|u| {
                (u.uses.into_iter())
                    .map(|u| lsp::DocumentHighlight {
                        range: span_range(doc, u.span),
                        kind: Some(match u.access {
                            Access::Declaration | Access::Write => {
                                lsp::DocumentHighlightKind::WRITE
                            }
                            Access::Read => lsp::DocumentHighlightKind::READ,
                        }),
                    })
                    .collect::<Vec<_>>()
            }))
        }
        "textDocument/prepareRename" => {
            let tp: lsp::TextDocumentPositionParams = params(req)?;
            let doc = &open(&tp.text_document.uri)?.doc;
            let span = doc
                .prepare_rename(at(doc, tp.position))
                .map_err(|e| Refusal::new(ErrorCode::RequestFailed, e.to_string()))?;
            json(lsp::PrepareRenameResponse::RangeWithPlaceholder {
                range: span_range(doc, span),
                placeholder: doc.text()[span.range()].to_string(),
            })
        }
        "textDocument/rename" => {
            let p: lsp::RenameParams = params(req)?;
            let tp = p.text_document_position;
            let doc = &open(&tp.text_document.uri)?.doc;
            let spans = doc
                .rename(at(doc, tp.position), &p.new_name)
                .map_err(|e| Refusal::new(ErrorCode::RequestFailed, e.to_string()))?;
            let edits = (spans.into_iter())
                .map(|s| lsp::TextEdit {
                    range: span_range(doc, s),
                    new_text: p.new_name.clone(),
                })
                .collect();
            json(lsp::WorkspaceEdit {
                changes: Some(HashMap::from([(tp.text_document.uri, edits)])),
                ..Default::default()
            })
        }
        "textDocument/codeAction" => {
            let p: lsp::CodeActionParams = params(req)?;
            let uri = p.text_document.uri;
            let doc = &open(&uri)?.doc;
            let wanted = p.context.only.as_ref().is_none_or(|only| {
                only.iter().any(|k| {
                    lsp::CodeActionKind::QUICKFIX
                        .as_str()
                        .starts_with(k.as_str())
                })
            });
            let mut actions = Vec::new();
            for d in p.context.diagnostics.iter().filter(|_| wanted) {
                let Some(lsp::NumberOrString::String(code)) = &d.code else {
                    continue;
                };
                let Ok(code) = code.parse::<Code>() else {
                    continue;
                };
                let span = Span::new(at(doc, d.range.start), at(doc, d.range.end));
                let replacement = (d.data.as_ref()).and_then(|v| v["replacement"].as_str());
                let band = (d.data.as_ref()).map(|v| &v["band"]);
                let band_edits = band.and_then(|b| {
                    serde_json::from_value::<Vec<lsp::TextEdit>>(b["edits"].clone()).ok()
                });
                if let (Some(edits), Some(title)) =
                    (band_edits, band.and_then(|b| b["title"].as_str()))
                {
                    actions.push(lsp::CodeActionOrCommand::CodeAction(lsp::CodeAction {
                        title: title.to_string(),
                        kind: Some(lsp::CodeActionKind::QUICKFIX),
                        diagnostics: Some(vec![d.clone()]),
                        edit: Some(lsp::WorkspaceEdit {
                            changes: Some(HashMap::from([(uri.clone(), edits)])),
                            ..Default::default()
                        }),
                        is_preferred: Some(true),
                        ..Default::default()
                    }));
                }
                for fix in doc.fixes(code, span, replacement) {
                    let edits = (fix.edits.into_iter())
                        .map(|(s, new_text)| lsp::TextEdit {
                            range: span_range(doc, s),
                            new_text,
                        })
                        .collect();
                    actions.push(lsp::CodeActionOrCommand::CodeAction(lsp::CodeAction {
                        title: fix.title,
                        kind: Some(lsp::CodeActionKind::QUICKFIX),
                        diagnostics: Some(vec![d.clone()]),
                        edit: Some(lsp::WorkspaceEdit {
                            changes: Some(HashMap::from([(uri.clone(), edits)])),
                            ..Default::default()
                        }),
                        is_preferred: Some(fix.preferred),
                        ..Default::default()
                    }));
                }
            }
            json(actions)
        }
        other => Err(Refusal::new(
            ErrorCode::MethodNotFound,
            format!("`{other}` is not a method hexa answers"),
        )),
    }
}

fn completion_kind(k: CompletionKind) -> lsp::CompletionItemKind {
    use lsp::CompletionItemKind as K;
    match k {
        CompletionKind::Declared(d) => match d {
            DeclKind::Param => K::CONSTANT,
            DeclKind::Input | DeclKind::Output => K::FIELD,
            DeclKind::Var => K::VARIABLE,
            DeclKind::Let => K::VALUE,
            DeclKind::Guard => K::EVENT,
            DeclKind::Behaviour => K::ENUM_MEMBER,
        },
        CompletionKind::Port => K::MODULE,
        CompletionKind::Function => K::FUNCTION,
        CompletionKind::BuiltinName => K::CONSTANT,
        CompletionKind::Keyword => K::KEYWORD,
        CompletionKind::Type => K::TYPE_PARAMETER,
    }
}

fn symbol_kind(k: SymbolKind) -> lsp::SymbolKind {
    use lsp::SymbolKind as K;
    match k {
        SymbolKind::Declared(d) => match d {
            DeclKind::Param => K::CONSTANT,
            DeclKind::Input | DeclKind::Output => K::FIELD,
            DeclKind::Var => K::VARIABLE,
            DeclKind::Let => K::VARIABLE,
            DeclKind::Guard => K::BOOLEAN,
            DeclKind::Behaviour => K::CLASS,
        },
        SymbolKind::Edge => K::EVENT,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_highlight_has_a_token_type_of_the_legend() {
        for h in Highlight::ALL {
            let (t, m) = token_type(h);
            assert!((t as usize) < TOKEN_TYPES.len());
            assert!(m < 1 << TOKEN_MODIFIERS.len());
        }
    }

    /// Every frame of `input`, to its end.
    fn frames(input: &[u8]) -> Vec<Frame> {
        let mut f = Frames::new(input);
        let mut all = Vec::new();
        loop {
            match f.next().unwrap() {
                Frame::End => return all,
                frame => all.push(frame),
            }
        }
    }

    fn body(text: &str) -> Frame {
        Frame::Body(text.as_bytes().to_vec())
    }

    fn bad(frame: &Frame, part: &str) -> bool {
        matches!(frame, Frame::Bad(why) if why.contains(part))
    }

    #[test]
    fn messages_are_framed_by_their_length_whatever_the_case_and_line_ends() {
        let got = frames(b"Content-Length: 2\r\n\r\n{}content-length:3\nContent-Type: x\n\n[1]");
        assert_eq!(got, [body("{}"), body("[1]")]);
    }

    #[test]
    fn after_a_negative_or_non_numeric_length_the_next_message_is_found() {
        let input = b"Content-Length: -5\r\n\r\n{\"a\": 1}Content-Length: 2\r\n\r\n{}\
                      Content-Length: many\r\n\r\nxyzContent-Length: 2\r\n\r\n[]";
        let got = frames(input);
        assert_eq!(got.len(), 4, "{got:?}");
        assert!(bad(&got[0], "Content-Length `-5` is negative"), "{got:?}");
        assert_eq!(got[1], body("{}"));
        assert!(bad(&got[2], "`many`: not a number"), "{got:?}");
        assert_eq!(got[3], body("[]"));
    }

    #[test]
    fn random_bytes_cost_one_bad_frame_and_the_message_after_them_is_read() {
        // A linear congruential generator's bytes, 5 KiB, with no `Content-Length` in them.
        let mut x: u32 = 12345;
        let mut input: Vec<u8> = (0..5 << 10)
            .map(|_| {
                x = x.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                (x >> 16) as u8
            })
            .collect();
        input.extend_from_slice(b"Content-Length: 2\r\n\r\n{}");
        let got = frames(&input);
        assert_eq!(got.last(), Some(&body("{}")), "{got:?}");
        assert!(got[..got.len() - 1]
            .iter()
            .all(|f| matches!(f, Frame::Bad(_))));
        assert!(got.len() <= 3, "{got:?}");
    }

    #[test]
    fn a_message_over_the_limit_is_refused_by_its_length_and_its_body_skipped() {
        let n = super::super::input::MAX_LSP_MESSAGE_BYTES + 1;
        let mut input = format!("Content-Length: {n}\r\n\r\n").into_bytes();
        input.resize(input.len() + n as usize, b'x');
        input.extend_from_slice(b"Content-Length: 2\r\n\r\n{}");
        let got = frames(&input);
        assert_eq!(got.len(), 2, "{:?}", got.first());
        assert!(bad(&got[0], "over the limit of 64 MiB"), "{:?}", got[0]);
        assert_eq!(got[1], body("{}"));
        // A header line too long to be one, and a header block without a length: the reader
        // goes on to the next length after each.
        let long = format!("X-{}: 1\r\n\r\n", "a".repeat(5000));
        let input = format!(
            "{long}Content-Length: 2\r\n\r\n[]Content-Type: text\r\n\r\nContent-Length: 1\r\n\r\n1"
        );
        let got = frames(input.as_bytes());
        assert_eq!(got.len(), 4, "{got:?}");
        assert!(bad(&got[0], "a header line longer than 1024 bytes"));
        assert_eq!(got[1], body("[]"));
        assert!(bad(&got[2], "without Content-Length"));
        assert_eq!(got[3], body("1"));
    }

    #[test]
    fn ids_are_numbers_or_strings() {
        for id in [
            serde_json::json!(1),
            serde_json::json!("a"),
            serde_json::json!(-3),
        ] {
            assert!(valid_id(&id), "{id}");
        }
        for id in [
            serde_json::json!({"a": 1}),
            serde_json::json!([1]),
            serde_json::json!(null),
            serde_json::json!(1.5),
            serde_json::json!(1u64 << 40),
            serde_json::json!(true),
        ] {
            assert!(!valid_id(&id), "{id}");
        }
    }
}
