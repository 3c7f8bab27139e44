//! What hexa reads and writes on the file system, through the binary: an input longer than its
//! kind's limit is refused, read no further than the limit; an output is written so that nothing
//! it names is destroyed (a FIFO or a device node written straight through, a symbolic link
//! followed to its target, `-` and `/dev/stdout` as hexa's own stdout), and `hexa fmt` rewrites a
//! file in place, keeping its inode. Each test makes its own FIFOs, links and device nodes in a
//! temporary directory.

use crate::cli::{finish, hexa, output};
use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc::channel;
use std::thread::JoinHandle;
use std::time::Duration;

/// How long a test waits for what a child sends: a guard against a hang, not a timing assertion.
const PATIENCE: Duration = Duration::from_secs(120);

/// Makes a FIFO at `path` (with the system's `mkfifo`).
fn mkfifo(path: &Path) {
    let made = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("run mkfifo");
    assert!(made.success(), "mkfifo {}", path.display());
}

/// A writer of zeros into the FIFO at `path` for as long as someone reads it: the bytes it got
/// in, when it ends (a reader gone: a broken pipe).
fn endless(path: &Path) -> JoinHandle<u64> {
    let path = path.to_path_buf();
    std::thread::spawn(move || {
        let mut fifo = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
        let chunk = vec![0u8; 1 << 16];
        let mut sent = 0u64;
        while let Ok(n) = fifo.write(&chunk) {
            sent += n as u64;
        }
        sent
    })
}

/// Ends the writer into the FIFO `path`: opened for reading and writing (which Linux never
/// blocks), it releases a writer still waiting for a reader, and when it is closed the writer's
/// next write fails.
fn release(path: &Path, writer: JoinHandle<u64>) -> u64 {
    drop(
        std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path),
    );
    writer.join().unwrap()
}

/// A reader of the FIFO at `path`, to its end.
fn drain(path: &Path) -> JoinHandle<Vec<u8>> {
    let path = path.to_path_buf();
    std::thread::spawn(move || {
        let mut bytes = Vec::new();
        std::fs::File::open(&path)
            .unwrap()
            .read_to_end(&mut bytes)
            .unwrap();
        bytes
    })
}

fn ball() -> PathBuf {
    Path::new(root!()).join("examples/findings/bouncing_ball.ha")
}

/// The run's arguments for the bouncing ball, one second.
fn ball_run() -> Vec<String> {
    ["run", ball().to_str().unwrap(), "--until", "1"]
        .map(String::from)
        .to_vec()
}

#[test]
fn files_an_endless_input_is_refused_at_its_kinds_limit_read_no_further() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("endless");
    mkfifo(&fifo);
    let f = fifo.to_str().unwrap();
    let nav = "automata/navigation.ha";
    // (arguments, the limit, the kind of file the message names)
    let cases: &[(&[&str], u64, &str)] = &[
        (&["check", f], 64 << 20, "a `.ha` file"),
        (&["run", f], 64 << 20, "a `.ha` file"),
        (&["graph", f], 64 << 20, "a `.ha` file"),
        (&["fmt", "--check", f], 64 << 20, "a `.ha` file"),
        (&["run", nav, "--scenario", f], 256 << 20, "a scenario"),
        (&["study", f], 16 << 20, "a study file"),
        (
            &["world", "--import", f, "--scen", "x.scen"],
            256 << 20,
            "a Moving AI `.map` or `.scen` file",
        ),
    ];
    for (args, limit, kind) in cases {
        let writer = endless(&fifo);
        let (code, _, err) = output(hexa().args(*args));
        let sent = release(&fifo, writer);
        assert_eq!(code, 2, "{args:?}: {err}");
        let mib = format!("longer than {} MiB", limit >> 20);
        assert!(
            err.contains(&format!("`{f}`")) && err.contains(&mib) && err.contains(kind),
            "{args:?}: {err}"
        );
        // hexa took the limit and one byte; the pipe holds at most its buffer (64 KiB here,
        // 1 MiB at most) besides.
        assert!(sent <= limit + 1 + (1 << 20), "{args:?}: {sent} bytes sent");
    }
}

#[test]
fn files_an_endless_stdin_to_fmt_is_refused_at_the_limit() {
    let mut child = hexa()
        .args(["fmt", "-"])
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let chunk = vec![b'\n'; 1 << 16];
        let mut sent = 0u64;
        while let Ok(n) = stdin.write(&chunk) {
            sent += n as u64;
        }
        sent
    });
    let (code, _, err) = finish(child);
    let sent = writer.join().unwrap();
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(
            "`<stdin>` is longer than 64 MiB (67108864 bytes), the most a `.ha` file may have"
        ),
        "{err}"
    );
    assert!(sent <= (64 << 20) + 1 + (1 << 20), "{sent}");
}

#[test]
fn files_a_fifo_given_as_each_output_gets_what_a_regular_file_gets() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The robot's outputs: trace, events, both plots and the replay page, first as files.
    let base = |outs: [&Path; 5]| -> Vec<String> {
        let mut args: Vec<String> = ["run", "automata/navigation.ha", "--until", "3"]
            .map(String::from)
            .to_vec();
        for (opt, p) in ["--out", "--events", "--plot", "--plot-series", "--html"]
            .iter()
            .zip(outs)
        {
            args.push(opt.to_string());
            args.push(p.display().to_string());
        }
        args
    };
    let names = ["t.csv", "e.jsonl", "p.svg", "s.svg", "r.html"];
    let files = names.map(|n| d.join(n));
    let fifos = names.map(|n| d.join(format!("fifo-{n}")));
    let (code, reference, err) = output(hexa().args(base(files.each_ref().map(PathBuf::as_path))));
    assert_eq!(code, 0, "{err}");
    for f in &fifos {
        mkfifo(f);
    }
    let readers: Vec<JoinHandle<Vec<u8>>> = fifos.iter().map(|f| drain(f)).collect();
    let (code, out, err) = output(hexa().args(base(fifos.each_ref().map(PathBuf::as_path))));
    assert_eq!(code, 0, "{err}");
    for ((reader, file), fifo) in readers.into_iter().zip(&files).zip(&fifos) {
        let got = reader.join().unwrap();
        assert_eq!(
            got,
            std::fs::read(crate::at(file)).unwrap(),
            "{}",
            fifo.display()
        );
        // The FIFO is still a FIFO, and nothing was left beside it.
        assert!(std::fs::symlink_metadata(fifo)
            .unwrap()
            .file_type()
            .is_fifo());
    }
    let mut left: Vec<String> = std::fs::read_dir(crate::at(d))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("partial"))
        .collect();
    left.sort();
    assert!(left.is_empty(), "{left:?}");
    assert_eq!(without_wall_time(&out), without_wall_time(&reference));
}

/// A run's summary without its wall-time line, which differs between runs.
fn without_wall_time(summary: &str) -> String {
    summary
        .lines()
        .filter(|l| !l.trim_start().starts_with("wall time"))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn files_an_interrupted_run_into_a_fifo_says_how_it_ended_and_the_fifo_has_whole_rows() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("trace");
    mkfifo(&fifo);
    let sim1 = std::fs::read_to_string(crate::at("examples/scenarios/sim1.toml")).unwrap();
    let far = dir.path().join("far.toml");
    std::fs::write(
        &far,
        sim1.replace("goal = [0.0, 1.4]", "goal = [0.0, 1000.0]"),
    )
    .unwrap();
    let child = hexa()
        .args([
            "run",
            "automata/navigation.ha",
            "--until",
            "100000",
            "--quiet",
        ])
        .args(["--scenario", far.to_str().unwrap(), "--format", "json"])
        .args(["--out", fifo.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Reads the FIFO line by line, and says when a row is past t = 5 s.
    let (past, past_rx) = channel();
    let path = fifo.clone();
    let reader = std::thread::spawn(move || {
        let mut lines = Vec::new();
        let mut said = false;
        let r = BufReader::new(std::fs::File::open(&path).unwrap());
        for line in r.split(b'\n') {
            let line = String::from_utf8(line.unwrap()).unwrap();
            let t = line.split(',').next().and_then(|t| t.parse::<f64>().ok());
            if !said && t.is_some_and(|t| t > 5.0) {
                said = true;
                let _ = past.send(());
            }
            lines.push(line);
        }
        lines
    });
    past_rx
        .recv_timeout(PATIENCE)
        .expect("a row past t = 5 s in the FIFO");
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let (code, out, err) = finish(child);
    assert_eq!(code, 130, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["end"]["kind"], "interrupted", "{summary}");
    assert!(
        err.contains(&format!(
            "`{}` got the rows up to the interruption",
            fifo.display()
        )) && err.contains("written straight through"),
        "{err}"
    );
    let lines = reader.join().unwrap();
    // Whole rows: each has the header's fields, and the last is the run's last step.
    let fields = lines[0].split(',').count();
    assert!(lines.iter().all(|l| l.split(',').count() == fields));
    assert_eq!(
        lines.len() as u64 - 1,
        summary["steps"].as_u64().unwrap() + 1
    );
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    assert!(!dir.path().join("trace.partial").exists());
}

/// Whether this process may make device nodes (root may: CI runs as root).
fn can_mknod(dir: &Path) -> bool {
    Command::new("mknod")
        .arg(dir.join("probe"))
        .args(["c", "1", "3"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn files_a_device_node_given_as_an_output_is_written_through_and_stays_a_device() {
    let dir = tempfile::tempdir().unwrap();
    if !can_mknod(dir.path()) {
        eprintln!("skipped: making a device node needs root");
        return;
    }
    // Our own nodes of the null (1, 3) and full (1, 7) devices.
    let null = dir.path().join("null");
    let full = dir.path().join("full");
    for (node, minor) in [(&null, "3"), (&full, "7")] {
        let made = Command::new("mknod")
            .arg(node)
            .args(["c", "1", minor])
            .status()
            .unwrap();
        assert!(made.success());
    }
    let device = |p: &Path| {
        let m = std::fs::symlink_metadata(p).unwrap();
        (m.file_type().is_char_device(), m.rdev())
    };
    let (before_null, before_full) = (device(&null), device(&full));
    let (code, _, err) = output(
        hexa()
            .args(ball_run())
            .args(["--out", null.to_str().unwrap()])
            .args([
                "--events",
                null.to_str().unwrap().replace("/null", "/./null").as_str(),
            ]),
    );
    // Two spellings of one device are refused as one file.
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = output(
        hexa()
            .args(ball_run())
            .args(["--out", null.to_str().unwrap()]),
    );
    assert_eq!(code, 0, "{err}");
    // A device that refuses the text: the run failed to write its files, and says where.
    let (code, _, err) = output(
        hexa()
            .args(ball_run())
            .args(["--out", full.to_str().unwrap()]),
    );
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("No space left on device")
            && err.contains(&format!(
                "`{}`, which is written straight through",
                full.display()
            )),
        "{err}"
    );
    assert_eq!(device(&null), before_null);
    assert_eq!(device(&full), before_full);
    let names: Vec<_> = std::fs::read_dir(crate::at(dir.path())).unwrap().collect();
    assert_eq!(names.len(), 3, "nothing beside the nodes: {names:?}");
}

#[test]
fn files_an_output_through_a_symbolic_link_replaces_its_target_and_the_link_stays() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let reference = d.join("reference.csv");
    let (code, _, err) = output(
        hexa()
            .args(ball_run())
            .args(["--out", reference.to_str().unwrap()]),
    );
    assert_eq!(code, 0, "{err}");
    let want = std::fs::read(crate::at(&reference)).unwrap();
    std::fs::create_dir(d.join("data")).unwrap();
    let target = d.join("data/trace.csv");
    std::fs::write(&target, "an earlier run\n").unwrap();
    // A chain of two links, one relative, one absolute.
    std::os::unix::fs::symlink("data/trace.csv", d.join("first")).unwrap();
    std::os::unix::fs::symlink(d.join("first"), d.join("link.csv")).unwrap();
    let (code, _, err) = output(
        hexa()
            .args(ball_run())
            .args(["--out", d.join("link.csv").to_str().unwrap()]),
    );
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::symlink_metadata(d.join("link.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read(crate::at(&target)).unwrap(), want);
    // A link to no file yet: the file it names is made.
    std::os::unix::fs::symlink("data/new.csv", d.join("dangling")).unwrap();
    let (code, _, err) = output(
        hexa()
            .args(ball_run())
            .args(["--out", d.join("dangling").to_str().unwrap()]),
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read(crate::at(d.join("data/new.csv"))).unwrap(),
        want
    );
    assert!(std::fs::symlink_metadata(d.join("dangling"))
        .unwrap()
        .file_type()
        .is_symlink());
    // `hexa world -o` through a link too.
    let scenario = d.join("data/world.toml");
    std::os::unix::fs::symlink("data/world.toml", d.join("world-link.toml")).unwrap();
    std::fs::write(&scenario, "old").unwrap();
    let (code, _, err) = output(
        hexa()
            .args(["world", "--kind", "maze", "--seed", "2", "-o"])
            .arg(d.join("world-link.toml")),
    );
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(crate::at(&scenario))
        .unwrap()
        .starts_with("# hexa world --kind maze --seed 2"));
    assert!(std::fs::symlink_metadata(d.join("world-link.toml"))
        .unwrap()
        .file_type()
        .is_symlink());
}

#[test]
fn files_dash_and_dev_stdout_are_hexas_own_stdout_and_the_summary_goes_to_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference.csv");
    let (code, summary, err) = output(
        hexa()
            .args(ball_run())
            .args(["--out", reference.to_str().unwrap()]),
    );
    assert_eq!(code, 0, "{err}");
    let first_line = summary.lines().next().unwrap().to_string();
    let want = std::fs::read(crate::at(&reference)).unwrap();
    for path in ["-", "/dev/stdout"] {
        let (code, out, err) = output(hexa().args(ball_run()).args(["--out", path]));
        assert_eq!(code, 0, "{path}: {err}");
        assert_eq!(out.as_bytes(), want, "{path}");
        assert!(err.contains(&first_line), "{path}: {err}");
    }
    // `hexa world -o -` is stdout, as without -o.
    let (_, plain, _) = output(hexa().args(["world", "--kind", "rooms"]));
    let (code, dash, err) = output(hexa().args(["world", "--kind", "rooms", "-o", "-"]));
    assert_eq!(code, 0, "{err}");
    assert_eq!(plain, dash);
    // One stdout for two outputs is refused before anything runs.
    let (code, _, err) =
        output(
            hexa()
                .args(ball_run())
                .args(["--out", "-", "--events", "/dev/stdout"]),
        );
    assert_eq!(code, 2);
    assert!(err.contains("are both hexa's standard output"), "{err}");
}

#[test]
fn files_fmt_rewrites_in_place_keeping_the_inode_hard_links_permissions_and_links() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let messy = "automaton a\nvar x:real=1\nbehaviour b { der x = -x }\ninitial b\n";
    let tidy = "automaton a\nvar x: real = 1\nbehaviour b { der x = -x }\ninitial b\n";
    let file = d.join("a.ha");
    std::fs::write(&file, messy).unwrap();
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o640)).unwrap();
    std::fs::hard_link(&file, d.join("hard.ha")).unwrap();
    std::os::unix::fs::symlink("a.ha", d.join("link.ha")).unwrap();
    let inode = std::fs::metadata(crate::at(&file)).unwrap().ino();
    let (code, _, err) = output(hexa().arg("fmt").arg(d.join("link.ha")));
    assert_eq!(code, 0, "{err}");
    for name in ["a.ha", "hard.ha", "link.ha"] {
        assert_eq!(
            std::fs::read_to_string(crate::at(d.join(name))).unwrap(),
            tidy,
            "{name}"
        );
    }
    let m = std::fs::metadata(crate::at(&file)).unwrap();
    assert_eq!((m.ino(), m.nlink()), (inode, 2));
    assert_eq!(m.permissions().mode() & 0o777, 0o640);
    assert!(std::fs::symlink_metadata(d.join("link.ha"))
        .unwrap()
        .file_type()
        .is_symlink());
    // Through the hard link, a second time: the same inode again, and no copy left beside it.
    std::fs::write(d.join("hard.ha"), messy).unwrap();
    let (code, _, err) = output(hexa().arg("fmt").arg(d.join("hard.ha")));
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(crate::at(&file)).unwrap(), tidy);
    assert_eq!(std::fs::metadata(crate::at(&file)).unwrap().ino(), inode);
    let mut names: Vec<String> = std::fs::read_dir(crate::at(d))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["a.ha", "hard.ha", "link.ha"]);
}

#[test]
fn files_fmt_refuses_to_rewrite_a_fifo_without_reading_it() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("f.ha");
    mkfifo(&fifo);
    // No writer: a read of the FIFO would wait for ever, so an answer means it was not opened.
    let mut child = hexa()
        .arg("fmt")
        .arg(&fifo)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, rx) = channel();
    let mut err = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        let mut text = String::new();
        err.read_to_string(&mut text).unwrap();
        let _ = tx.send(text);
    });
    let err = match rx.recv_timeout(PATIENCE) {
        Ok(text) => text,
        Err(_) => {
            child.kill().unwrap();
            panic!("hexa fmt waited on the FIFO");
        }
    };
    assert_eq!(finish(child).0, 2, "{err}");
    assert!(
        err.contains("is no regular file, and `hexa fmt` rewrites files in place"),
        "{err}"
    );
}
