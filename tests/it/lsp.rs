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

    /// The diagnostics published for `uri` at `version`.
    fn diagnostics(&mut self, uri: &str, version: i64) -> Vec<Value> {
        let msg = self.wait(&format!("diagnostics of {uri} v{version}"), |m| {
            m["method"] == "textDocument/publishDiagnostics"
                && m["params"]["uri"] == uri
                && m["params"]["version"] == version
        });
        msg["params"]["diagnostics"].as_array().unwrap().clone()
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
    assert!(labels(&r).contains(&"behaviour".to_string()));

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
    let m = s.wait("diagnostics of the chain's edit", |m| {
        m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri
    });
    assert_eq!(
        m["params"]["version"], 2,
        "the replaced text's are never published: {m}"
    );
    let d = m["params"]["diagnostics"].as_array().unwrap();
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!(d[0]["code"], "type");
    let r = s.request("shutdown", Value::Null);
    assert!(r["error"].is_null());
    s.notify("exit", Value::Null);
    assert_eq!(s.exit_code(), 0);
}
