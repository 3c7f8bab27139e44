//! `hexa lsp`: a scripted JSON-RPC session with the binary over stdio, framed as an editor frames
//! it: initialize, the check's diagnostics as files open and change (the analysis's too), hover,
//! definition, completion, symbols, semantic tokens, formatting, a file that does not parse, bad
//! input, unknown methods, and shutdown and exit.

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

/// How long the session waits for a message: a guard against a hang, not a timing assertion.
const PATIENCE: Duration = Duration::from_secs(120);

struct Session {
    child: Child,
    stdin: ChildStdin,
    messages: Receiver<Value>,
    next_id: i64,
    /// The server's log (stderr), when it is kept.
    log: Option<std::thread::JoinHandle<String>>,
}

impl Session {
    fn start(args: &[&str]) -> Session {
        Session::spawn(args, false)
    }

    /// A session whose log (stderr) is kept, for [`Session::log_and_exit_code`].
    fn start_logged(args: &[&str]) -> Session {
        Session::spawn(args, true)
    }

    fn spawn(args: &[&str], logged: bool) -> Session {
        let mut child = crate::cli::hexa()
            .arg("lsp")
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(if logged {
                Stdio::piped()
            } else {
                Stdio::inherit()
            })
            .spawn()
            .expect("start hexa lsp");
        let log = child.stderr.take().map(|mut e| {
            std::thread::spawn(move || {
                let mut text = String::new();
                e.read_to_string(&mut text).ok();
                text
            })
        });
        let stdin = child.stdin.take().unwrap();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let (tx, messages) = channel();
        std::thread::spawn(move || loop {
            let mut length = None;
            loop {
                let mut line = String::new();
                if stdout.read_line(&mut line).unwrap_or(0) == 0 {
                    return;
                }
                assert!(
                    line.ends_with("\r\n"),
                    "a header line ends in CRLF: {line:?}"
                );
                if line == "\r\n" {
                    break;
                }
                if let Some(n) = line.strip_prefix("Content-Length: ") {
                    length = Some(n.trim().parse::<usize>().unwrap());
                }
            }
            let mut body = vec![0; length.expect("a Content-Length header")];
            stdout.read_exact(&mut body).unwrap();
            if tx.send(serde_json::from_slice(&body).unwrap()).is_err() {
                return;
            }
        });
        Session {
            child,
            stdin,
            messages,
            next_id: 1,
            log,
        }
    }

    fn raw(&mut self, body: &[u8]) {
        write!(self.stdin, "Content-Length: {}\r\n\r\n", body.len()).unwrap();
        self.stdin.write_all(body).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        let msg = json!({"jsonrpc": "2.0", "method": method, "params": params});
        self.raw(msg.to_string().as_bytes());
    }

    /// The next message that `want` accepts; the others before it are passed over.
    fn wait(&mut self, what: &str, want: impl Fn(&Value) -> bool) -> Value {
        loop {
            let msg = self
                .messages
                .recv_timeout(PATIENCE)
                .unwrap_or_else(|_| panic!("no {what} within {PATIENCE:?}"));
            if want(&msg) {
                return msg;
            }
        }
    }

    /// Sends a request and returns its response.
    fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        let msg = json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params});
        self.raw(msg.to_string().as_bytes());
        self.wait(&format!("answer to {method}"), |m| m["id"] == id)
    }

    /// The diagnostics published for `uri` at `version`: the last, once the server says they
    /// are done.
    fn diagnostics(&mut self, uri: &str, version: i64) -> Vec<Value> {
        self.publications(uri, version).pop().unwrap()
    }

    /// Every publication of the diagnostics of `uri` at `version`, in order, to the server's
    /// `done` (the messages of other documents and versions passed over).
    fn publications(&mut self, uri: &str, version: i64) -> Vec<Vec<Value>> {
        let mut out = Vec::new();
        loop {
            let msg = self.wait(&format!("diagnostics of {uri} v{version}"), |m| {
                (m["method"] == "textDocument/publishDiagnostics"
                    || m["method"] == "hexa/diagnosticsProgress")
                    && m["params"]["uri"] == uri
                    && m["params"]["version"] == version
            });
            if msg["method"] == "hexa/diagnosticsProgress" {
                if msg["params"]["stage"] == "done" {
                    return out;
                }
                continue;
            }
            out.push(msg["params"]["diagnostics"].as_array().unwrap().clone());
        }
    }

    fn open(&mut self, uri: &str, text: &str) {
        self.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "hexa", "version": 1, "text": text}}),
        );
    }

    /// The exit code, once the input is closed.
    fn exit_code(self) -> i32 {
        drop(self.stdin);
        crate::cli::finish(self.child).0
    }

    /// The exit code and the server's log, once the input is closed.
    fn log_and_exit_code(mut self) -> (String, i32) {
        let log = self.log.take();
        let code = self.exit_code();
        (log.map(|l| l.join().unwrap()).unwrap_or_default(), code)
    }
}

fn at(uri: &str, line: u32, character: u32) -> Value {
    json!({"textDocument": {"uri": uri}, "position": {"line": line, "character": character}})
}

/// The line and UTF-16 column of the `nth` `needle` in `text`, plus `skip` characters.
fn find(text: &str, needle: &str, nth: usize, skip: u32) -> (u32, u32) {
    let i = text.match_indices(needle).nth(nth).expect(needle).0;
    let line = text[..i].matches('\n').count() as u32;
    let start = text[..i].rfind('\n').map_or(0, |n| n + 1);
    let col = text[start..i].encode_utf16().count() as u32;
    (line, col + skip)
}

const NAV_URI: &str = "file:///work/navigation.ha";

#[test]
fn lsp_session_answers_what_an_editor_asks() {
    let nav = std::fs::read_to_string(crate::at(
        std::path::Path::new(root!()).join("automata/navigation.ha"),
    ))
    .unwrap();
    // The analysis is the next test's: here the front end's findings only.
    let mut s = Session::start(&["--no-analysis"]);

    // Before `initialize`, a request is refused.
    let r = s.request("textDocument/hover", at(NAV_URI, 0, 0));
    assert_eq!(r["error"]["code"], -32002, "{r}");
    let r = s.request("initialize", json!({"capabilities": {}}));
    let caps = &r["result"]["capabilities"];
    assert_eq!(caps["textDocumentSync"]["change"], 1, "whole texts: {caps}");
    for cap in [
        "hoverProvider",
        "definitionProvider",
        "documentSymbolProvider",
        "documentFormattingProvider",
    ] {
        assert_eq!(caps[cap], true, "{cap}: {caps}");
    }
    assert!(caps["completionProvider"].is_object());
    let legend = &caps["semanticTokensProvider"]["legend"];
    let types = legend["tokenTypes"].as_array().unwrap().clone();
    assert!(types.contains(&json!("keyword")) && types.contains(&json!("comment")));
    assert_eq!(caps["semanticTokensProvider"]["full"], true);
    s.notify("initialized", json!({}));

    // A type error: the check's code, message and range (line 1, `true`).
    let bad_uri = "file:///work/bad.ha";
    let bad = "automaton a\nvar x: real = true\nbehaviour b { der x = 1 }\ninitial b\n";
    s.open(bad_uri, bad);
    let d = s.diagnostics(bad_uri, 1);
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!(d[0]["code"], "type");
    assert_eq!(d[0]["severity"], 1);
    assert_eq!(
        d[0]["range"],
        json!({"start": {"line": 1, "character": 14}, "end": {"line": 1, "character": 18}})
    );
    // The message `hexa check` gives, first.
    let (_dir, file) = crate::cli::temp_file("bad.ha", bad.as_bytes());
    let (_, check, _) = crate::cli::run(&["check", "--format", "json", &file]);
    let first: Value = serde_json::from_str(check.lines().next().unwrap()).unwrap();
    assert_eq!(first["code"], "type");
    let message = d[0]["message"].as_str().unwrap();
    assert!(
        message.starts_with(first["message"].as_str().unwrap()),
        "the check's message first: {message}\n{first}"
    );
    // The fix, as an edit: no finding left, published for the new version.
    let fixed = bad.replace("true", "0");
    s.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": bad_uri, "version": 2}, "contentChanges": [{"text": fixed}]}),
    );
    assert_eq!(s.diagnostics(bad_uri, 2), Vec::<Value>::new());

    s.open(NAV_URI, &nav);
    assert_eq!(
        s.diagnostics(NAV_URI, 1),
        Vec::<Value>::new(),
        "navigation.ha's front end is clean"
    );

    // Hover: a parameter's value and unit, a port's meaning.
    let (l, c) = find(&nav, "v0 *", 0, 0);
    let h = s.request("textDocument/hover", at(NAV_URI, l, c));
    let text = h["result"]["contents"]["value"].as_str().unwrap();
    assert!(
        text.contains("value `0.05`") && text.contains("m/s"),
        "{text}"
    );
    assert_eq!(
        h["result"]["range"]["start"],
        json!({"line": l, "character": c})
    );
    let (l, c) = find(&nav, "sensor.obstacle", 0, 8);
    let h = s.request("textDocument/hover", at(NAV_URI, l, c));
    let text = h["result"]["contents"]["value"].as_str().unwrap();
    assert!(
        text.starts_with("port `sensor.obstacle`: vec2, in, m, global")
            && text.contains("equivalent obstacle point"),
        "{text}"
    );
    // Nothing to say on a keyword.
    let h = s.request("textDocument/hover", at(NAV_URI, 1, 2));
    assert_eq!(h["result"], Value::Null, "{h}");

    // Definition: a guard used in an edge, declared above.
    let (l, c) = find(&nav, "when too_close", 0, 6);
    let r = s.request("textDocument/definition", at(NAV_URI, l, c));
    let (dl, dc) = find(&nav, "guard too_close", 0, 6);
    assert_eq!(r["result"]["uri"], NAV_URI);
    assert_eq!(
        r["result"]["range"],
        json!({"start": {"line": dl, "character": dc}, "end": {"line": dl, "character": dc + 9}})
    );

    // Completion: a port after `from`, a function in an expression.
    let comp_uri = "file:///work/comp.ha";
    let comp = "automaton c\ninput p: vec2 from sen\nlet k = no\n";
    s.open(comp_uri, comp);
    let labels = |r: &Value| -> Vec<String> {
        r["result"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| i["label"].as_str().unwrap().to_string())
            .collect()
    };
    let r = s.request("textDocument/completion", at(comp_uri, 1, 22));
    let ports = labels(&r);
    assert!(
        ports.contains(&"sensor.goal_clearance".to_string()),
        "{ports:?}"
    );
    let item = &r["result"][0];
    assert_eq!(
        item["textEdit"]["range"],
        json!({"start": {"line": 1, "character": 19}, "end": {"line": 1, "character": 22}}),
        "it replaces the word written"
    );
    let r = s.request("textDocument/completion", at(comp_uri, 2, 10));
    let items = r["result"].as_array().unwrap();
    let norm = items.iter().find(|i| i["label"] == "norm").expect("norm");
    assert_eq!(norm["detail"], "norm(vec2) -> real");
    assert!(
        !labels(&r).contains(&"behaviour".to_string()),
        "no item keyword in an expression"
    );

    // Document symbols: behaviours, guards, parameters, edges.
    let r = s.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": NAV_URI}}),
    );
    let symbols = r["result"].as_array().unwrap();
    let named = |n: &str| {
        symbols
            .iter()
            .find(|s| s["name"] == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    assert_eq!(named("follow_cw")["kind"], 5, "a behaviour is a class");
    assert_eq!(named("at_goal")["kind"], 17, "a guard is a boolean");
    assert_eq!(named("v0")["kind"], 14, "a parameter is a constant");
    assert_eq!(named("v0")["detail"], "real");
    assert_eq!(named("any -> arrived")["kind"], 24, "an edge is an event");
    let (l, c) = find(&nav, "behaviour arrived", 0, 10);
    assert_eq!(
        named("arrived")["selectionRange"]["start"],
        json!({"line": l, "character": c})
    );

    // Semantic tokens: well-formed (five numbers each, in order, within the lines, of the
    // legend), the first the header comment, `automaton` a keyword.
    let r = s.request(
        "textDocument/semanticTokens/full",
        json!({"textDocument": {"uri": NAV_URI}}),
    );
    let data: Vec<u64> = r["result"]["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert!(
        !data.is_empty() && data.len().is_multiple_of(5),
        "{}",
        data.len()
    );
    let lines: Vec<&str> = nav.lines().collect();
    let (mut line, mut col) = (0u64, 0u64);
    let mut tokens = Vec::new();
    for t in data.chunks(5) {
        if t[0] > 0 {
            col = 0;
        }
        line += t[0];
        col += t[1];
        let text: Vec<u16> = lines[line as usize].encode_utf16().collect();
        assert!(
            col + t[2] <= text.len() as u64,
            "token past its line {line}"
        );
        assert!((t[3] as usize) < types.len());
        let word = String::from_utf16(&text[col as usize..(col + t[2]) as usize]).unwrap();
        tokens.push((word, types[t[3] as usize].as_str().unwrap().to_string()));
    }
    assert_eq!(tokens[0].1, "comment");
    assert_eq!(tokens[1], ("automaton".to_string(), "keyword".to_string()));
    assert!(tokens.contains(&(
        "robot.reference_velocity".to_string(),
        "namespace".to_string()
    )));
    assert!(tokens.contains(&("0.05".to_string(), "number".to_string())));

    // Formatting: the edits make the text `hexa fmt` makes.
    let messy_uri = "file:///work/messy.ha";
    let messy = "automaton a // name\nvar x:real=1\nbehaviour b{der x=-x}\ninitial b\n";
    s.open(messy_uri, messy);
    let r = s.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": messy_uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    let edits = r["result"].as_array().unwrap();
    let formatted = apply(messy, edits);
    let mut fmt = crate::cli::hexa()
        .args(["fmt", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    fmt.stdin
        .take()
        .unwrap()
        .write_all(messy.as_bytes())
        .unwrap();
    let (_, out, _) = crate::cli::finish(fmt);
    assert_eq!(formatted, out);
    // Formatted already: no edit.
    let r = s.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": NAV_URI}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert_eq!(r["result"], json!([]));

    // A syntax error: its diagnostic, and the other features still answer; no edit.
    let broken_uri = "file:///work/broken.ha";
    let broken = "automaton a\nparam k = 2  // gain, 1/s\nvar x: real = 0\nbehaviour b { der x = -k * x }\ninitial b\nb -> b when x >\n";
    s.open(broken_uri, broken);
    let d = s.diagnostics(broken_uri, 1);
    assert!(d.iter().any(|d| d["code"] == "syntax"), "{d:?}");
    let (l, c) = find(broken, "k * x", 0, 0);
    let h = s.request("textDocument/hover", at(broken_uri, l, c));
    assert!(
        h["result"]["contents"]["value"]
            .as_str()
            .unwrap()
            .contains("gain, 1/s"),
        "{h}"
    );
    let r = s.request("textDocument/definition", at(broken_uri, l, c));
    assert_eq!(
        r["result"]["range"]["start"],
        json!({"line": 1, "character": 6})
    );
    let r = s.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": broken_uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert_eq!(
        r["result"],
        json!([]),
        "no edit for a file that does not parse"
    );

    // Bad input: not JSON, not JSON-RPC, an unknown method, bad parameters, a document not
    // open. Each is answered with an error, and the server goes on.
    s.raw(b"{\"jsonrpc\": \"2.0\", \"id\": 9");
    let e = s.wait("parse error", |m| m["error"]["code"] == -32700);
    assert_eq!(e["id"], Value::Null);
    s.raw(b"[1, 2]");
    s.wait("invalid request", |m| m["error"]["code"] == -32600);
    // A header block without Content-Length, and one with a length that is no number.
    s.stdin.write_all(b"Content-Type: text\r\n\r\n").unwrap();
    let e = s.wait("parse error", |m| m["error"]["code"] == -32700);
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap()
            .contains("Content-Length"),
        "{e}"
    );
    s.stdin.write_all(b"Content-Length: many\r\n\r\n").unwrap();
    s.stdin.flush().unwrap();
    s.wait("parse error", |m| m["error"]["code"] == -32700);
    let r = s.request("hexa/unknown", json!({}));
    assert_eq!(r["error"]["code"], -32601, "{r}");
    let r = s.request("textDocument/hover", json!({"position": "here"}));
    assert_eq!(r["error"]["code"], -32602, "{r}");
    let r = s.request("textDocument/hover", at("file:///nowhere.ha", 0, 0));
    assert_eq!(r["error"]["code"], -32602, "{r}");
    // A position past the end of the text is the end.
    let r = s.request("textDocument/hover", at(NAV_URI, 9999, 9999));
    assert!(r["error"].is_null(), "{r}");

    // Closing a document clears its diagnostics.
    s.notify(
        "textDocument/didClose",
        json!({"textDocument": {"uri": broken_uri}}),
    );
    let m = s.wait("cleared diagnostics", |m| {
        m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == broken_uri
    });
    assert_eq!(m["params"]["diagnostics"], json!([]));

    let r = s.request("shutdown", Value::Null);
    assert_eq!(r["result"], Value::Null);
    assert!(r["error"].is_null());
    let r = s.request("textDocument/hover", at(NAV_URI, 0, 0));
    assert_eq!(r["error"]["code"], -32600, "after shutdown: {r}");
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}

#[test]
fn lsp_diagnostics_include_the_analysis() {
    // The bouncing ball's switching times accumulate: a `zeno` finding of the analysis, which
    // decides every search in its first round (a time budget that does not run out).
    let mut s = Session::start(&["--time-budget", "60s"]);
    s.request("initialize", json!({"capabilities": {}}));
    let ball_uri = "file:///work/ball.ha";
    let ball = std::fs::read_to_string(crate::at(
        std::path::Path::new(root!()).join("examples/findings/bouncing_ball.ha"),
    ))
    .unwrap();
    s.open(ball_uri, &ball);
    let d = s.diagnostics(ball_uri, 1);
    let codes: Vec<&str> = d.iter().map(|d| d["code"].as_str().unwrap()).collect();
    assert_eq!(codes, ["zeno"], "{d:?}");
    assert_eq!(d[0]["severity"], 2, "a warning");
    assert_eq!(d[0]["range"]["start"], json!({"line": 19, "character": 0}));
    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null());
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}

#[test]
fn lsp_bad_frames_odd_ids_and_random_bytes_are_answered_and_reading_goes_on() {
    let mut s = Session::start_logged(&["--no-analysis"]);
    s.request("initialize", json!({"capabilities": {}}));
    // A negative length, then a message: the error, then the message's answer.
    s.stdin
        .write_all(b"Content-Length: -5\r\n\r\n{\"jsonrpc\": \"2.0\", \"id\": 99}")
        .unwrap();
    let e = s.wait("parse error", |m| m["error"]["code"] == -32700);
    assert_eq!(e["id"], Value::Null);
    assert!(
        e["error"]["message"].as_str().unwrap().contains("-5"),
        "{e}"
    );
    let r = s.request("textDocument/hover", at("file:///nowhere.ha", 0, 0));
    assert_eq!(r["error"]["code"], -32602, "{r}");
    // A request whose id is an object, or a fraction: invalid, answered with the id null.
    for id in [json!({"a": 1}), json!(1.5)] {
        let msg = json!({"jsonrpc": "2.0", "id": id, "method": "shutdown"});
        s.raw(msg.to_string().as_bytes());
        let e = s.wait("invalid request", |m| m["error"]["code"] == -32600);
        assert_eq!(e["id"], Value::Null, "{e}");
    }
    // 5 KiB of random bytes (a linear congruential generator's): logged, and the next
    // message is read.
    let mut x: u32 = 2024;
    let noise: Vec<u8> = (0..5 << 10)
        .map(|_| {
            x = x.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            (x >> 16) as u8
        })
        .collect();
    s.stdin.write_all(&noise).unwrap();
    let r = s.request("textDocument/hover", at("file:///nowhere.ha", 0, 0));
    assert_eq!(r["error"]["code"], -32602, "{r}");
    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null(), "{r}");
    s.notify("exit", Value::Null);
    let (log, code) = s.log_and_exit_code();
    assert_eq!(code, 0, "{log}");
    assert!(log.contains("is negative"), "{log}");
    assert!(log.contains("to the next Content-Length header"), "{log}");

    // A message over the limit is refused by its length alone: the answer comes before any
    // of its body is sent. The input then ends inside it: exit 1.
    let mut s = Session::start_logged(&["--no-analysis"]);
    s.stdin
        .write_all(b"Content-Length: 1099511627776\r\n\r\n")
        .unwrap();
    s.stdin.flush().unwrap();
    let e = s.wait("refusal", |m| m["error"]["code"] == -32700);
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap()
            .contains("over the limit of 64 MiB"),
        "{e}"
    );
    let (log, code) = s.log_and_exit_code();
    assert_eq!(code, 1, "{log}");
}

#[test]
fn lsp_exit_without_shutdown_or_at_the_end_of_the_input_is_1() {
    let mut s = Session::start(&["--no-analysis"]);
    s.request("initialize", json!({"capabilities": {}}));
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 1);
    let s = Session::start(&[]);
    assert_eq!(s.exit_code(), 1);
}

#[test]
fn lsp_a_newer_edit_supersedes_the_diagnostics_of_an_older_text() {
    // Ten versions sent at once: whatever is published in between, the last version's
    // diagnostics come, and no message says a version older than one already published.
    let mut s = Session::start(&["--no-analysis"]);
    s.request("initialize", json!({"capabilities": {}}));
    let uri = "file:///work/edits.ha";
    s.open(uri, "automaton a\n");
    for v in 2..=10 {
        let text = if v == 10 {
            "automaton a\nvar x: real = true\nbehaviour b { }\ninitial b\n".to_string()
        } else {
            format!("automaton a\nparam p{v} = {v}\n")
        };
        s.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": uri, "version": v}, "contentChanges": [{"text": text}]}),
        );
    }
    let mut seen = Vec::new();
    let last = loop {
        let m = s.wait("diagnostics", |m| {
            m["method"] == "textDocument/publishDiagnostics"
        });
        let v = m["params"]["version"].as_i64().unwrap();
        seen.push(v);
        if v == 10 {
            break m;
        }
    };
    assert!(seen.windows(2).all(|w| w[0] < w[1]), "{seen:?}");
    let d = last["params"]["diagnostics"].as_array().unwrap();
    assert_eq!(d.len(), 1);
    assert_eq!(d[0]["code"], "type");
    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null());
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}

/// `text` with LSP edits applied (those of one formatting answer: not overlapping).
fn apply(text: &str, edits: &[Value]) -> String {
    let offset = |p: &Value| {
        let (line, col) = (
            p["line"].as_u64().unwrap() as usize,
            p["character"].as_u64().unwrap() as usize,
        );
        let start: usize = text.split_inclusive('\n').take(line).map(str::len).sum();
        let rest = &text[start.min(text.len())..];
        let mut units = 0;
        let mut at = rest.len();
        for (i, c) in rest.char_indices() {
            if units >= col || c == '\n' {
                at = i;
                break;
            }
            units += c.len_utf16();
        }
        start + at
    };
    let mut edits: Vec<&Value> = edits.iter().collect();
    edits.sort_by_key(|e| std::cmp::Reverse(offset(&e["range"]["start"])));
    let mut out = text.to_string();
    for e in edits {
        let (a, b) = (offset(&e["range"]["start"]), offset(&e["range"]["end"]));
        out.replace_range(a..b, e["newText"].as_str().unwrap());
    }
    out
}

#[test]
fn lsp_a_chain_of_40_doubling_guards_gets_the_checks_diagnostics() {
    // The guards' inline code doubled per level: the server published nothing for 20 s at 16
    // levels. Shared, the analysis decides every search at 40 and finds nothing.
    let mut s = Session::start(&["--time-budget", "60s"]);
    s.request("initialize", json!({"capabilities": {}}));
    let uri = "file:///work/chain.ha";
    s.open(uri, &crate::generate::doubling_chain(40));
    assert_eq!(s.diagnostics(uri, 1), Vec::<Value>::new());
    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null());
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}

#[test]
fn lsp_an_edit_stops_the_analysis_of_the_text_it_replaces() {
    // The searches of `endless_chain` stay open, and under an hour's time budget the rounds
    // grow (four times the boxes each) for the hour. The edit that replaces it must stop that
    // analysis: the new text's diagnostics come (within the session's patience) only if it
    // does.
    let mut s = Session::start(&["--time-budget", "3600s"]);
    s.request("initialize", json!({"capabilities": {}}));
    // A first document, so that the chain's analysis has begun when the edit comes: the
    // worker takes the documents in turn, the chain right after this one is published.
    let first = "file:///work/first.ha";
    s.open(
        first,
        "automaton a\nvar x: real = 0\nbehaviour b { der x = 1 }\ninitial b\n",
    );
    let uri = "file:///work/chain.ha";
    s.open(uri, &crate::generate::endless_chain(200));
    assert_eq!(s.diagnostics(first, 1), Vec::<Value>::new());
    std::thread::sleep(Duration::from_millis(200));
    let bad = "automaton a\nvar x: real = true\nbehaviour b { der x = 1 }\ninitial b\n";
    s.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": bad}]}),
    );
    // Before the edit's: at most the chain's front end (published at once), never its end.
    let mut before = Vec::new();
    let m = loop {
        let m = s.wait("diagnostics of the chain's edit", |m| {
            (m["method"] == "textDocument/publishDiagnostics"
                || m["method"] == "hexa/diagnosticsProgress")
                && m["params"]["uri"] == uri
        });
        if m["params"]["version"] == 2 && m["method"] == "textDocument/publishDiagnostics" {
            break m;
        }
        before.push(m);
    };
    assert!(
        before
            .iter()
            .all(|m| m["params"]["version"] == 1 && m["params"]["stage"] != "done"),
        "the replaced text's analysis is never published: {before:?}"
    );
    let published = |m: &&Value| m["method"] == "textDocument/publishDiagnostics";
    assert!(before.iter().filter(published).count() <= 1, "{before:?}");
    let d = m["params"]["diagnostics"].as_array().unwrap();
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!(d[0]["code"], "type");
    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null());
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}

/// The text of `range` in `text` (one line).
fn text_at<'t>(text: &'t str, range: &Value) -> &'t str {
    let line = text
        .lines()
        .nth(range["start"]["line"].as_u64().unwrap() as usize)
        .unwrap();
    let col = |p: &Value| {
        let units = p["character"].as_u64().unwrap() as usize;
        (line.char_indices().map(|(i, _)| i))
            .chain([line.len()])
            .nth(units)
            .unwrap()
    };
    &line[col(&range["start"])..col(&range["end"])]
}

#[test]
fn lsp_references_rename_highlights_fixes_and_assists() {
    let nav = std::fs::read_to_string(crate::at(
        std::path::Path::new(root!()).join("automata/navigation.ha"),
    ))
    .unwrap();
    let mut s = Session::start(&["--no-analysis"]);
    let r = s.request("initialize", json!({"capabilities": {}}));
    let caps = &r["result"]["capabilities"];
    for cap in [
        "referencesProvider",
        "documentHighlightProvider",
        "foldingRangeProvider",
        "inlayHintProvider",
    ] {
        assert_eq!(caps[cap], true, "{cap}: {caps}");
    }
    assert_eq!(caps["renameProvider"]["prepareProvider"], true, "{caps}");
    assert_eq!(
        caps["codeActionProvider"]["codeActionKinds"],
        json!(["quickfix"])
    );
    assert!(caps["signatureHelpProvider"]["triggerCharacters"].is_array());
    s.notify("initialized", json!({}));
    s.open(NAV_URI, &nav);
    assert_eq!(s.diagnostics(NAV_URI, 1), Vec::<Value>::new());

    // References of a behaviour, from a use: every one is the name, the declaration among them.
    let (l, c) = find(&nav, "-> follow_cw", 0, 3);
    let with = |decl: bool| {
        json!({"textDocument": {"uri": NAV_URI},
        "position": {"line": l, "character": c}, "context": {"includeDeclaration": decl}})
    };
    let r = s.request("textDocument/references", with(true));
    let refs = r["result"].as_array().unwrap().clone();
    assert!(refs.len() >= 5, "{refs:?}");
    assert!(refs
        .iter()
        .all(|r| text_at(&nav, &r["range"]) == "follow_cw"));
    let (dl, _) = find(&nav, "behaviour follow_cw", 0, 0);
    assert!(refs.iter().any(|r| r["range"]["start"]["line"] == dl));
    let r = s.request("textDocument/references", with(false));
    assert_eq!(r["result"].as_array().unwrap().len(), refs.len() - 1);
    // Highlights: the same uses, the declaration a write.
    let r = s.request("textDocument/documentHighlight", at(NAV_URI, l, c));
    let hl = r["result"].as_array().unwrap();
    assert_eq!(hl.len(), refs.len());
    assert_eq!(
        hl.iter().filter(|h| h["kind"] == 3).count(),
        1,
        "one write: {hl:?}"
    );

    // Rename: refused on a built-in, and to a name that is taken, with the reason.
    let (l, c) = find(&nav, "norm(", 0, 1);
    let r = s.request("textDocument/prepareRename", at(NAV_URI, l, c));
    assert_eq!(r["error"]["code"], -32803, "{r}");
    assert!(r["error"]["message"]
        .as_str()
        .unwrap()
        .contains("no declared name"));
    let (l, c) = find(&nav, "e_ga)", 0, 1);
    let r = s.request("textDocument/prepareRename", at(NAV_URI, l, c));
    assert_eq!(r["result"]["placeholder"], "e_ga", "{r}");
    let rename = |to: &str| {
        json!({"textDocument": {"uri": NAV_URI}, "position": {"line": l, "character": c},
            "newName": to})
    };
    let r = s.request("textDocument/rename", rename("e_oa"));
    let why = r["error"]["message"].as_str().unwrap();
    assert!(
        why.contains("already declared (let `e_oa`, line 28)"),
        "{why}"
    );
    let r = s.request("textDocument/rename", rename("norm"));
    assert!(r["error"]["message"]
        .as_str()
        .unwrap()
        .contains("built-in function"));
    let r = s.request("textDocument/rename", rename("to_goal"));
    let edits = r["result"]["changes"][NAV_URI].as_array().unwrap().clone();
    let renamed = apply(&nav, &edits);
    assert_eq!(renamed.matches("to_goal").count(), edits.len());
    assert!(!renamed.contains("e_ga"));
    s.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": NAV_URI, "version": 2}, "contentChanges": [{"text": renamed}]}),
    );
    assert_eq!(
        s.diagnostics(NAV_URI, 2),
        Vec::<Value>::new(),
        "it checks as before"
    );

    // Nested symbols: the edges from a behaviour under it.
    let r = s.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": NAV_URI}}),
    );
    let cw = (r["result"].as_array().unwrap().iter())
        .find(|s| s["name"] == "follow_cw")
        .unwrap()
        .clone();
    let children = cw["children"].as_array().unwrap();
    assert!(children
        .iter()
        .all(|c| c["name"].as_str().unwrap().starts_with("follow_cw -> ")));
    assert_eq!(children.len(), 2, "{cw}");

    // Folding: the comment run above the inputs.
    let r = s.request(
        "textDocument/foldingRange",
        json!({"textDocument": {"uri": NAV_URI}}),
    );
    let (l, _) = find(&renamed, "// Positions are within", 0, 0);
    assert!(
        (r["result"].as_array().unwrap().iter())
            .any(|f| f["startLine"] == l && f["endLine"] == l + 2 && f["kind"] == "comment"),
        "{r}"
    );

    // Signature help in a call, at its second argument.
    let (l, c) = find(&renamed, "rotate(u_oa, -pi", 0, 14);
    let r = s.request("textDocument/signatureHelp", at(NAV_URI, l, c));
    let sig = &r["result"]["signatures"][0];
    assert_eq!(sig["label"], "rotate(v: vec2, a: real) -> vec2", "{r}");
    assert_eq!(r["result"]["activeParameter"], 1);
    assert_eq!(sig["parameters"][1]["label"], json!([16, 23]));

    // Inlay hints: a `let`'s type, an argument's name.
    let lines = renamed.lines().count() as u32;
    let r = s.request(
        "textDocument/inlayHint",
        json!({"textDocument": {"uri": NAV_URI},
            "range": {"start": {"line": 0, "character": 0}, "end": {"line": lines, "character": 0}}}),
    );
    let hints = r["result"].as_array().unwrap();
    let (l, c) = find(&renamed, "let to_goal", 0, 11);
    assert!(
        hints
            .iter()
            .any(|h| h["position"] == json!({"line": l, "character": c})
                && h["label"] == ": vec2"
                && h["kind"] == 1),
        "{hints:?}"
    );
    assert!(hints.iter().any(|h| h["label"] == "a:" && h["kind"] == 2));

    // Completion inside an expression: names and functions, no item keyword.
    let (l, c) = find(&renamed, "lambda * rotate", 0, 0);
    let r = s.request("textDocument/completion", at(NAV_URI, l, c));
    let labels: Vec<&str> = (r["result"].as_array().unwrap().iter())
        .map(|i| i["label"].as_str().unwrap())
        .collect();
    assert!(
        labels.contains(&"lambda") && labels.contains(&"rotate"),
        "{labels:?}"
    );
    assert!(
        !labels.contains(&"param") && !labels.contains(&"automaton"),
        "{labels:?}"
    );
    assert!(
        !labels.contains(&"follow_cw"),
        "no behaviour in an expression"
    );

    // The quick fix of a "did you mean": the diagnostic carries it, the code action applies it.
    let uri = "file:///work/typo.ha";
    let typo =
        "automaton a\nparam speed = 1\nvar x: real = 0\nbehaviour b { der x = sped }\ninitial b\n";
    s.open(uri, typo);
    let d = s.diagnostics(uri, 1);
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!(d[0]["data"]["replacement"], "speed");
    let r = s.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": uri}, "range": d[0]["range"],
            "context": {"diagnostics": d}}),
    );
    let actions = r["result"].as_array().unwrap();
    assert_eq!(actions.len(), 1, "{r}");
    assert_eq!(actions[0]["title"], "replace `sped` with `speed`");
    assert_eq!(actions[0]["kind"], "quickfix");
    assert_eq!(actions[0]["isPreferred"], true);
    let fixed = apply(typo, actions[0]["edit"]["changes"][uri].as_array().unwrap());
    s.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": fixed}]}),
    );
    assert_eq!(s.diagnostics(uri, 2), Vec::<Value>::new());

    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null());
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}

#[test]
fn lsp_the_overlap_warning_has_the_allow_fix() {
    let mut s = Session::start(&["--time-budget", "60s"]);
    s.request("initialize", json!({"capabilities": {}}));
    let uri = "file:///work/overlap.ha";
    let text =
        "automaton a\nvar x: real = 0\nbehaviour b { der x = 1 }\nbehaviour c { der x = -1 }\n\
                initial b\nb -> c when x > 2\nb -> c when x > 1 and x < 3\nc -> b when x < 0\n";
    s.open(uri, text);
    let d = s.diagnostics(uri, 1);
    let overlap: Vec<Value> = (d.iter())
        .filter(|d| d["code"] == "overlapping-edges")
        .cloned()
        .collect();
    assert_eq!(overlap.len(), 1, "{d:?}");
    let r = s.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": uri}, "range": overlap[0]["range"],
            "context": {"diagnostics": overlap}}),
    );
    let actions = r["result"].as_array().unwrap();
    assert_eq!(actions.len(), 1, "{r}");
    let fixed = apply(text, actions[0]["edit"]["changes"][uri].as_array().unwrap());
    assert!(
        fixed.contains("initial b\nallow overlapping-edges\nb -> c when x > 2\n"),
        "{fixed}"
    );
    s.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": fixed}]}),
    );
    let d = s.diagnostics(uri, 2);
    assert!(
        d.iter().all(|d| d["code"] != "overlapping-edges"),
        "the overlap is allowed: {d:?}"
    );
    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null());
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}

#[test]
fn lsp_the_front_end_is_published_at_once_and_the_analysis_as_it_is_decided() {
    // The front end warns of an unused parameter; the analysis finds an overlap (its edges'
    // search) and then an instantaneous cycle (Zeno's search, later): three publications, in
    // that order.
    let mut s = Session::start(&["--time-budget", "10s"]);
    s.request("initialize", json!({"capabilities": {}}));
    let uri = "file:///work/ball.ha";
    let ball = "automaton ball\nparam g = 9.81\nparam e = 0.8\nparam unused_k = 1\n\
                var h: real = 1\nvar v: real = 0\n\
                behaviour fall { der h = v  der v = -g  invariant h >= 0 }\ninitial fall\n\
                fall -> fall when h <= 0 and v < 0 do v := -e * v\n\
                fall -> fall when h <= 0 do v := 0\n";
    s.open(uri, ball);
    let mut sequence = Vec::new();
    loop {
        let m = s.wait("the ball's diagnostics", |m| m["params"]["uri"] == uri);
        if m["method"] == "hexa/diagnosticsProgress" {
            let stage = m["params"]["stage"].as_str().unwrap().to_string();
            sequence.push(format!("<{stage}>"));
            if stage == "done" {
                break;
            }
            continue;
        }
        let codes: Vec<&str> = (m["params"]["diagnostics"].as_array().unwrap().iter())
            .map(|d| d["code"].as_str().unwrap())
            .collect();
        sequence.push(codes.join(" "));
    }
    assert_eq!(
        sequence,
        [
            "unused",
            "<front-end>",
            "unused overlapping-edges",
            "unused overlapping-edges instantaneous-cycle",
            "<done>"
        ],
        "the front end's alone first, then each analysis's as it is decided"
    );
    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null());
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}

#[test]
fn lsp_a_chattering_finding_has_the_checked_band_of_check_suggest() {
    let mut s = Session::start(&["--time-budget", "60s"]);
    s.request("initialize", json!({"capabilities": {}}));
    let uri = "file:///work/hard_switch.ha";
    let text = std::fs::read_to_string(crate::at(
        std::path::Path::new(root!()).join("examples/findings/hard_switch.ha"),
    ))
    .unwrap();
    s.open(uri, &text);
    let d = s.diagnostics(uri, 1);
    let chatter: Vec<Value> = (d.iter())
        .filter(|d| d["code"] == "chattering")
        .cloned()
        .collect();
    assert_eq!(chatter.len(), 1, "{d:?}");
    let r = s.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": uri}, "range": chatter[0]["range"],
            "context": {"diagnostics": chatter}}),
    );
    let actions = r["result"].as_array().unwrap();
    let band = (actions.iter())
        .find(|a| {
            a["title"]
                .as_str()
                .unwrap()
                .starts_with("add a hysteresis band (checked)")
        })
        .unwrap_or_else(|| panic!("{r}"));
    let edits = band["edit"]["changes"][uri].as_array().unwrap();
    assert_eq!(edits.len(), 2, "one per guard: {edits:?}");
    // The edit is `hexa check --suggest`'s own: the same patched text.
    let fixed = apply(&text, edits);
    let (_dir, file) = crate::cli::temp_file("hard_switch.ha", text.as_bytes());
    let out = tempfile::tempdir().unwrap();
    let patched = out.path().join("patched.ha");
    crate::cli::run(&["check", &file, "--suggest-write", patched.to_str().unwrap()]);
    assert_eq!(fixed, std::fs::read_to_string(&patched).unwrap());
    s.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": fixed}]}),
    );
    let d = s.diagnostics(uri, 2);
    assert!(d.iter().all(|d| d["code"] != "chattering"), "{d:?}");
    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null());
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}

#[test]
fn lsp_workspace_symbols_come_from_the_open_and_the_workspaces_files() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("my work");
    std::fs::create_dir_all(root.join("sub")).unwrap();
    std::fs::create_dir_all(root.join("target")).unwrap();
    let file = |name: &str, behaviour: &str| {
        format!("automaton {name}\nvar x: real = 0\nbehaviour {behaviour} {{ der x = 1 }}\ninitial {behaviour}\n{behaviour} -> {behaviour} when x > 1 do x := 0\n")
    };
    std::fs::write(root.join("sub/a.ha"), file("a", "follow_wall")).unwrap();
    std::fs::write(root.join("target/skipped.ha"), file("s", "follow_skipped")).unwrap();
    std::fs::write(root.join("b.ha"), file("b", "rest")).unwrap();
    let mut s = Session::start(&["--no-analysis"]);
    let root_uri = format!("file://{}", root.display()).replace(' ', "%20");
    let r = s.request(
        "initialize",
        json!({"capabilities": {}, "rootUri": root_uri}),
    );
    assert_eq!(r["result"]["capabilities"]["workspaceSymbolProvider"], true);
    // An open document, whose text is not on disk.
    s.open("file:///elsewhere/open.ha", &file("o", "follow_open"));
    s.diagnostics("file:///elsewhere/open.ha", 1);
    let r = s.request("workspace/symbol", json!({"query": "folw"}));
    let mut found: Vec<(String, String)> = (r["result"].as_array().unwrap().iter())
        .map(|s| {
            let uri = s["location"]["uri"].as_str().unwrap();
            let file = uri.rsplit('/').next().unwrap().to_string();
            (s["name"].as_str().unwrap().to_string(), file)
        })
        .collect();
    found.sort();
    let mut want: Vec<(String, String)> = [
        ("follow_open", "open.ha"),
        ("follow_open -> follow_open", "open.ha"),
        ("follow_wall", "a.ha"),
        ("follow_wall -> follow_wall", "a.ha"),
    ]
    .iter()
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .collect();
    want.sort();
    assert_eq!(found, want, "not `target/`'s: {r}");
    // The location is the file's, percent-escaped, and the range is the name's.
    let wall = (r["result"].as_array().unwrap().iter())
        .find(|s| s["name"] == "follow_wall")
        .unwrap();
    assert!(wall["location"]["uri"]
        .as_str()
        .unwrap()
        .ends_with("/my%20work/sub/a.ha"));
    assert_eq!(
        wall["location"]["range"]["start"],
        json!({"line": 2, "character": 10})
    );
    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null());
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}
