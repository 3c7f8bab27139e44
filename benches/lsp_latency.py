#!/usr/bin/env python3
"""The language server's latency after an edit, as a client over stdio sees it.

    benches/lsp_latency.py [HEXA] [FILE] [EDITS]
    benches/lsp_latency.py target/release/hexa automata/navigation.ha 20

Opens FILE in `HEXA lsp` and makes EDITS edits, one at a time (a blank appended, a new
version each), and for each measures the wall time from sending the edit to (a) the first
publication of its diagnostics, the front end's, and (b) the server's `done` for that version
(`hexa/diagnosticsProgress`): the whole analysis, which is when the diagnostics came before
the front end's were published at once (the baseline, in the same run). Then EDITS pairs of
edits 200 ms apart, the second during the first's analysis, and the time to the second's front
end (the analysis stopped first). Prints
the median and the spread of each, the ratio of the first two, and the CPU time (rusage) of
the server over the run.
"""
import json
import os
import resource
import statistics
import subprocess
import sys
import time

hexa = sys.argv[1] if len(sys.argv) > 1 else "target/release/hexa"
path = sys.argv[2] if len(sys.argv) > 2 else "automata/navigation.ha"
edits = int(sys.argv[3]) if len(sys.argv) > 3 else 20
text = open(path).read()
uri = "file://" + os.path.abspath(path)

server = subprocess.Popen([hexa, "lsp"], stdin=subprocess.PIPE, stdout=subprocess.PIPE)


def send(msg):
    body = json.dumps(msg).encode()
    server.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
    server.stdin.flush()


def receive():
    length = None
    while True:
        line = server.stdout.readline()
        if not line:
            sys.exit("the server ended")
        if line == b"\r\n":
            break
        if line.lower().startswith(b"content-length:"):
            length = int(line.split(b":")[1])
    return json.loads(server.stdout.read(length))


def until_done(version):
    """Seconds from now to the first publication of `version` and to its `done`."""
    start = time.perf_counter()
    first = None
    while True:
        m = receive()
        p = m.get("params") or {}
        if p.get("uri") != uri or p.get("version") != version:
            continue
        if m.get("method") == "textDocument/publishDiagnostics" and first is None:
            first = time.perf_counter() - start
        if m.get("method") == "hexa/diagnosticsProgress" and p.get("stage") == "done":
            return first, time.perf_counter() - start


send({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {"capabilities": {}}})
receive()
send({"jsonrpc": "2.0", "method": "initialized", "params": {}})
send({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {"textDocument": {
    "uri": uri, "languageId": "hexa", "version": 1, "text": text}}})
until_done(1)
front, done = [], []
for v in range(2, edits + 2):
    text += " "
    sent = time.perf_counter()
    send({"jsonrpc": "2.0", "method": "textDocument/didChange", "params": {
        "textDocument": {"uri": uri, "version": v}, "contentChanges": [{"text": text}]}})
    f, d = until_done(v)
    front.append(f)
    done.append(d)
# An edit during an analysis: the one running must stop before the new text's front end.
during = []
for v in range(edits + 2, 2 * edits + 2):
    text += " "
    send({"jsonrpc": "2.0", "method": "textDocument/didChange", "params": {
        "textDocument": {"uri": uri, "version": v}, "contentChanges": [{"text": text}]}})
    while True:
        m = receive()
        p = m.get("params") or {}
        if p.get("version") == v and p.get("stage") == "front-end":
            break
    time.sleep(0.2)
    text += " "
    send({"jsonrpc": "2.0", "method": "textDocument/didChange", "params": {
        "textDocument": {"uri": uri, "version": v + edits}, "contentChanges": [{"text": text}]}})
    f, _ = until_done(v + edits)
    during.append(f)
send({"jsonrpc": "2.0", "id": 2, "method": "shutdown", "params": None})
send({"jsonrpc": "2.0", "method": "exit", "params": None})
server.wait()
cpu = resource.getrusage(resource.RUSAGE_CHILDREN)


def ms(xs):
    q = statistics.quantiles(xs, n=10) if len(xs) > 1 else xs * 9
    return "median %.1f ms (10%% %.1f, 90%% %.1f)" % (
        1e3 * statistics.median(xs), 1e3 * q[0], 1e3 * q[-1])


print(f"{path}, {edits} edits, `{hexa} lsp`")
print(f"  front end's diagnostics published: {ms(front)}")
print(f"  all diagnostics (done, the baseline): {ms(done)}")
print("  ratio front end / all: %.3f" % (statistics.median(front) / statistics.median(done)))
print(f"  front end's after an edit 200 ms into an analysis (which it stops): {ms(during)}")
print("  server CPU time over the run: user %.2f s, system %.2f s" % (cpu.ru_utime, cpu.ru_stime))
