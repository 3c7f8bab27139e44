//! `hexa run --out`: the trace as CSV (`hexa_exec::trace`, which defines the rows and their
//! text), or as an Arrow IPC file for a `.feather`, `.arrow` or `.ipc` path
//! (`hexa_exec::feather`), one row per step (and the start, and a last partial step), or one grid row in
//! `--out-every`. The run's thread copies each row's values into a block ([`Capture`]); full
//! blocks go through a bounded channel to a writer thread, which formats them ([`Text`]) into the
//! output's buffer, a whole row at a time, writes the buffer to the file at 1 MiB or when the run
//! says so, and sends the blocks back: the formatting, most of a step, is off the run's thread,
//! and a run in its steps allocates nothing for its trace. When the writer is behind by every
//! block, the run waits for it.
//!
//! The writer is not woken at every block: waking a sleeping thread is a system call on the
//! run's thread (several microseconds in a virtual machine, a step's time several times over).
//! It naps instead, `NAP_MIN` at first and twice as long after each nap that found no block,
//! up to `NAP_MAX` (a block fills in about 600 µs of a fast run), and the run wakes it only
//! when it must not wait: to write the file now (a flush), at the end, and when the run needs
//! an empty block that the writer still holds (it then naps, `NAP_MIN` at a time, until the
//! writer has sent one back).

use super::output::Output;
use hexa_core::ir::Compiled;
use hexa_core::sema::model::Model;
use hexa_exec::feather::Feather;
use hexa_exec::trace::{Capture, Columns, Rows, Text};
use hexa_exec::{Probe, Record};
use std::path::Path;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TryRecvError};
use std::thread::JoinHandle;
use std::time::Duration;

/// Rows per block.
const BLOCK_ROWS: usize = 512;
/// Blocks in all: one being filled, the others queued for the writer or being written.
const BLOCKS: usize = 8;
/// The buffered text that makes the writer write to the file, bytes.
const WRITE_BYTES: usize = 1 << 20;
/// The writer's first nap when it finds no block, and its longest.
const NAP_MIN: Duration = Duration::from_micros(400);
const NAP_MAX: Duration = Duration::from_millis(5);

/// What the trace is written as, by the extension of the file's name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    /// An Arrow IPC file (Feather v2): `.feather`, `.arrow`, `.ipc`.
    Feather,
}

impl Format {
    pub fn of(path: &Path) -> Format {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        match ext.to_ascii_lowercase().as_str() {
            "feather" | "arrow" | "ipc" => Format::Feather,
            _ => Format::Csv,
        }
    }
}

/// The writer thread's encoder of blocks.
enum Encoder {
    Csv(Text),
    Feather(Feather),
}

impl Encoder {
    fn write(&mut self, rows: &Rows, out: &mut Vec<u8>) {
        match self {
            Encoder::Csv(t) => t.write(rows, out),
            Encoder::Feather(f) => f.write(rows, out),
        }
    }

    /// After the last block: the CSV is whole, the Arrow file gets its last batch and footer.
    fn finish(&mut self, out: &mut Vec<u8>) {
        match self {
            Encoder::Csv(_) => {}
            Encoder::Feather(f) => f.finish(out),
        }
    }
}

/// A block sent to the writer; `flush`: the text goes to the file once written.
struct Block {
    rows: Rows,
    flush: bool,
}

/// What the writer hands back at the end: the output, and the first error writing it.
type Written = (Output, Option<std::io::Error>);

/// The trace being written.
pub struct Trace {
    capture: Capture,
    /// The block being filled.
    rows: Rows,
    /// To the writer (dropped: the writer ends), and the blocks it sends back.
    full: Option<SyncSender<Block>>,
    empty: Receiver<Rows>,
    writer: Option<JoinHandle<Option<Written>>>,
}

impl Trace {
    /// A trace into `output` as `format` of a run with step `dt_s`, one grid row in `every`,
    /// with the plant's columns `plant_names` and the names `recorded` after the variables
    /// (`--record`: each as given, and what it is), and its writer thread. When the thread cannot
    /// be started, `output` is discarded.
    pub fn new(
        (output, format): (Output, Format),
        model: &Model,
        code: &Compiled,
        (dt_s, every): (f64, u64),
        plant_names: Vec<String>,
        recorded: &[(String, Probe)],
    ) -> anyhow::Result<Trace> {
        let probes: Vec<Probe> = recorded.iter().map(|(_, p)| *p).collect();
        let capture =
            Capture::new(model, code, dt_s, every, plant_names.len()).recording(model, &probes);
        let columns: Vec<String> = recorded
            .iter()
            .flat_map(|(name, p)| p.columns(model, name))
            .collect();
        let text = match format {
            Format::Csv => Encoder::Csv(Text::new(model, dt_s, plant_names).recording(columns)),
            Format::Feather => {
                Encoder::Feather(Feather::new(model, plant_names).recording(columns))
            }
        };
        let (full, full_rx) = sync_channel::<Block>(BLOCKS);
        let (empty_tx, empty) = sync_channel::<Rows>(BLOCKS);
        // The pool of blocks, made now: one to fill, the others ready for it.
        for _ in 1..BLOCKS {
            let _ = empty_tx.send(capture.block(BLOCK_ROWS));
        }
        // The output goes to the writer once it runs, so that it is still here to discard if
        // the thread cannot start.
        let (output_tx, output_rx) = sync_channel::<Output>(1);
        let spawned = std::thread::Builder::new()
            .name("trace".to_string())
            .spawn(move || write(text, output_rx, full_rx, empty_tx));
        let writer = match spawned {
            Ok(w) => w,
            Err(e) => {
                output.discard();
                anyhow::bail!("cannot start the thread that writes the trace: {e}");
            }
        };
        if let Err(e) = output_tx.send(output) {
            e.0.discard();
            anyhow::bail!("the thread that writes the trace ended before it began");
        }
        Ok(Trace {
            rows: capture.block(BLOCK_ROWS),
            capture,
            full: Some(full),
            empty,
            writer: Some(writer),
        })
    }

    /// Takes one row (or keeps it, if the thinning leaves it out). Returns whether its block is
    /// full: the caller sends it ([`Trace::send`]), after the events before it.
    pub fn row<S>(&mut self, r: &Record<'_, S>, plant: &impl Columns<S>) -> bool {
        self.capture.row(r, plant, &mut self.rows);
        self.rows.is_full()
    }

    /// The first recorded name (by index) with no finite value at a row, and the row's time.
    pub fn undefined(&self) -> Option<(usize, f64)> {
        self.capture.undefined()
    }

    /// Sends the rows taken so far to the writer, which writes them to the file at once if
    /// `flush`; waits for an empty block when the writer is behind by every block.
    pub fn send(&mut self, flush: bool) {
        if self.rows.is_empty() && !flush {
            return;
        }
        let Some(full) = &self.full else {
            self.rows.clear();
            return;
        };
        // The run waits in naps too, woken writer or not: a blocking `recv` would make the
        // thread's waiting context (std's channels allocate it at a thread's first wait), an
        // allocation in a step of a run whose writer fell behind (a busy machine).
        let next = loop {
            match self.empty.try_recv() {
                Ok(rows) => break rows,
                Err(TryRecvError::Empty) => {
                    self.wake();
                    std::thread::sleep(NAP_MIN);
                }
                Err(TryRecvError::Disconnected) => {
                    // The writer has stopped (a panic): the rows go nowhere, and `finish` says so.
                    self.full = None;
                    self.rows.clear();
                    return;
                }
            }
        };
        let rows = std::mem::replace(&mut self.rows, next);
        if full.send(Block { rows, flush }).is_err() {
            self.full = None;
        }
        if flush {
            self.wake();
        }
    }

    /// Ends the writer's nap, if it naps.
    fn wake(&self) {
        if let Some(w) = &self.writer {
            w.thread().unpark();
        }
    }

    /// The run has ended: its last row is taken, every row is written and the writer ends.
    /// Returns the output (none if the writer stopped in a panic; it kept its file as
    /// `FILE.partial`) and the first error writing it.
    pub fn finish(mut self) -> (Option<Output>, Option<String>) {
        self.capture.finish(&mut self.rows);
        self.send(true);
        self.full = None;
        self.wake();
        match self.writer.take().map(JoinHandle::join) {
            Some(Ok(Some((output, error)))) => (Some(output), error.map(|e| e.to_string())),
            _ => (None, Some("the trace's writer stopped".to_string())),
        }
    }
}

/// A trace dropped before `finish` (an error, a panic): the writer writes what it has and ends,
/// and its output keeps the text as `FILE.partial`.
impl Drop for Trace {
    fn drop(&mut self) {
        self.full = None;
        self.wake();
        if let Some(w) = self.writer.take() {
            let _ = w.join();
        }
    }
}

/// The writer thread: formats the blocks into the output's buffer and writes it to the file at
/// `WRITE_BYTES` or a block's `flush`, until the run drops its sender (then the encoder's end,
/// written to the file), napping while there is no block; the first error stops the writing
/// (the blocks still come back).
fn write(
    mut text: Encoder,
    output: Receiver<Output>,
    full: Receiver<Block>,
    empty: SyncSender<Rows>,
) -> Option<Written> {
    let mut output = output.recv().ok()?;
    let mut error = None;
    let mut nap = NAP_MIN;
    loop {
        let Block { mut rows, flush } = match full.try_recv() {
            Ok(block) => block,
            Err(TryRecvError::Empty) => {
                std::thread::park_timeout(nap);
                nap = (nap * 2).min(NAP_MAX);
                continue;
            }
            Err(TryRecvError::Disconnected) => {
                if error.is_none() {
                    text.finish(output.text());
                    error = output.sync().err();
                }
                break;
            }
        };
        nap = NAP_MIN;
        if error.is_none() {
            text.write(&rows, output.text());
            if flush || output.pending() >= WRITE_BYTES {
                error = output.sync().err();
            }
        }
        rows.clear();
        // The run may have ended and dropped its receiver.
        let _ = empty.send(rows);
    }
    Some((output, error))
}
