//! A run's trace as an Arrow IPC file (Feather v2: pandas' `read_feather`, polars' `read_ipc`,
//! pyarrow's `ipc.open_file`), the columns of the CSV trace ([`crate::trace`]): `t_s` (the f64
//! the run computed, where the CSV writes the grid's decimal `k·dt`), `behaviour` (utf8, `a|b`
//! for a sliding pair), then each value column as f64 (a bool 0 or 1, as in the CSV). The rows
//! come in blocks ([`Rows`]), are gathered by column and written as a record batch of up to
//! [`BATCH_ROWS`] rows; [`Feather::finish`] writes the last batch and the footer. No I/O: the
//! caller says where the bytes go.
//!
//! The format is written here, not by the `arrow-ipc` crates: a file is the magic, the schema
//! message, the record batches (each a flatbuffer message, then its column buffers, raw
//! little-endian), the end-of-stream marker, the footer (the schema again and where each batch
//! is) and the magic. [`Fb`] is the little flatbuffer writer the messages need: tables, vectors
//! of tables and structs, strings, laid out front to back.

use crate::trace::{Mode, Rows};
use hexa_core::sema::model::Model;

/// Rows per record batch: the columns of one are held until it is written (8,192 rows of a
/// robot's 52 value columns, 3.3 MiB).
pub const BATCH_ROWS: usize = 8192;

const MAGIC: &[u8; 6] = b"ARROW1";
/// `MetadataVersion::V5`.
const V5: i16 = 4;
/// `Type` union tags.
const FLOATING_POINT: u8 = 3;
const UTF8: u8 = 5;
/// `MessageHeader` union tags.
const SCHEMA: u8 = 1;
const RECORD_BATCH: u8 = 3;
/// `Precision::DOUBLE`.
const DOUBLE: i16 = 2;

/// Where a record batch is in the file: the footer's `Block`.
#[derive(Debug, Clone, Copy)]
struct Block {
    offset: u64,
    metadata: u32,
    body: u64,
}

/// The trace as an Arrow IPC file: the schema at the first block, a record batch every
/// [`BATCH_ROWS`] rows, the footer at [`Feather::finish`]. The blocks of one trace go through
/// one `Feather`, in order, as through a [`crate::trace::Text`].
#[derive(Debug, Clone)]
pub struct Feather {
    names: Vec<String>,
    behaviours: Vec<String>,
    /// The rows gathered, not yet written: times, the behaviour's text (its end offsets into
    /// `text`), and each value column.
    t_s: Vec<f64>,
    ends: Vec<i32>,
    text: Vec<u8>,
    columns: Vec<Vec<f64>>,
    /// Bytes of the file so far, and the batches written.
    written: u64,
    blocks: Vec<Block>,
    started: bool,
    /// A record batch's message, made at the first and filled in for each (its sizes do not
    /// change), and the flatbuffer it is written into: a batch allocates nothing.
    batch_message: Option<Node>,
    fb: Fb,
}

impl Feather {
    /// The file of a run of `model` with the plant's columns `plant_names`.
    pub fn new(model: &Model, plant_names: Vec<String>) -> Feather {
        let names = crate::trace::header(model, plant_names);
        Feather {
            // Each made anew: a clone (as `vec![v; n]` makes) has no spare capacity.
            columns: (2..names.len())
                .map(|_| Vec::with_capacity(BATCH_ROWS))
                .collect(),
            names,
            behaviours: model.behaviours.iter().map(|b| b.name.clone()).collect(),
            t_s: Vec::with_capacity(BATCH_ROWS),
            ends: Vec::with_capacity(BATCH_ROWS),
            text: Vec::new(),
            written: 0,
            blocks: Vec::new(),
            started: false,
            batch_message: None,
            fb: Fb::new(),
        }
    }

    /// The same file with the recorded columns `columns` after the variables (as
    /// [`crate::trace::Text::recording`]).
    pub fn recording(mut self, columns: Vec<String>) -> Feather {
        self.columns
            .extend(columns.iter().map(|_| Vec::with_capacity(BATCH_ROWS)));
        self.names.extend(columns);
        self
    }

    /// The columns' names: `t_s`, `behaviour`, the plant's columns, the variables, the recorded
    /// names.
    pub fn header(&self) -> &[String] {
        &self.names
    }

    /// Takes `rows`, writing into `out` the file's start at the first call and a record batch
    /// whenever [`BATCH_ROWS`] rows are gathered.
    pub fn write(&mut self, rows: &Rows, out: &mut Vec<u8>) {
        self.start(out);
        assert_eq!(rows.width(), self.columns.len(), "rows of another trace");
        let w = rows.width();
        let mut from = 0;
        while from < rows.len() {
            // The rows that fit in the batch, gathered column by column.
            let to = rows.len().min(from + BATCH_ROWS - self.t_s.len());
            self.t_s.extend_from_slice(&rows.times()[from..to]);
            for &mode in &rows.modes()[from..to] {
                self.push_mode(mode);
            }
            // Row by row: each value goes to the end of its column, read in order.
            for row in rows.values()[from * w..to * w].chunks_exact(w) {
                for (column, &x) in self.columns.iter_mut().zip(row) {
                    column.push(x);
                }
            }
            from = to;
            if self.t_s.len() >= BATCH_ROWS {
                self.batch(out);
            }
        }
    }

    /// The run has ended: the rows gathered and the footer go into `out` (the file's start too,
    /// for a trace of no rows).
    pub fn finish(&mut self, out: &mut Vec<u8>) {
        self.start(out);
        if !self.t_s.is_empty() {
            self.batch(out);
        }
        // The end-of-stream marker, then the footer, its length and the magic.
        self.append(out, &[0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0]);
        let mut fb = Fb::new();
        let blocks: Vec<u8> = self
            .blocks
            .iter()
            .flat_map(|b| {
                let mut s = [0u8; 24];
                s[..8].copy_from_slice(&(b.offset as i64).to_le_bytes());
                s[8..12].copy_from_slice(&(b.metadata as i32).to_le_bytes());
                s[16..].copy_from_slice(&(b.body as i64).to_le_bytes());
                s
            })
            .collect();
        let footer = Node::Table(vec![
            (0, Field::I16(V5)),
            (1, Field::Child(self.schema())),
            (2, Field::Child(Node::Structs(24, Vec::new()))),
            (3, Field::Child(Node::Structs(24, blocks))),
        ]);
        fb.root(&footer);
        let len = fb.buf.len() as i32;
        self.append(out, &fb.buf);
        self.append(out, &len.to_le_bytes());
        self.append(out, MAGIC);
    }

    fn append(&mut self, out: &mut Vec<u8>, bytes: &[u8]) {
        out.extend_from_slice(bytes);
        self.written += bytes.len() as u64;
    }

    /// The magic and the schema message, once.
    fn start(&mut self, out: &mut Vec<u8>) {
        if std::mem::replace(&mut self.started, true) {
            return;
        }
        self.append(out, MAGIC);
        self.append(out, &[0, 0]);
        let schema = self.schema();
        self.message(out, SCHEMA, schema, 0);
    }

    fn push_mode(&mut self, (a, b): Mode) {
        self.text
            .extend_from_slice(self.behaviours[a.index()].as_bytes());
        if let Some(b) = b {
            self.text.push(b'|');
            self.text
                .extend_from_slice(self.behaviours[b.index()].as_bytes());
        }
        self.ends.push(self.text.len() as i32);
    }

    /// The schema: `t_s` and the values f64, `behaviour` utf8, none nullable.
    fn schema(&self) -> Node {
        let field = |(i, name): (usize, &String)| {
            let (tag, ty) = if i == 1 {
                (UTF8, Node::Table(Vec::new()))
            } else {
                (FLOATING_POINT, Node::Table(vec![(0, Field::I16(DOUBLE))]))
            };
            Node::Table(vec![
                (0, Field::Child(Node::Str(name.clone()))),
                (1, Field::Bool(false)),
                (2, Field::U8(tag)),
                (3, Field::Child(ty)),
                (5, Field::Child(Node::Tables(Vec::new()))),
            ])
        };
        Node::Table(vec![
            // Little-endian.
            (0, Field::I16(0)),
            (
                1,
                Field::Child(Node::Tables(
                    self.names.iter().enumerate().map(field).collect(),
                )),
            ),
        ])
    }

    /// One encapsulated message: the continuation marker, the metadata's length, the message
    /// flatbuffer padded to 8 bytes; the body follows. Returns the metadata's length, prefix
    /// included.
    fn message(&mut self, out: &mut Vec<u8>, tag: u8, header: Node, body: u64) -> u32 {
        self.write_message(out, &message(tag, header, body))
    }

    /// `message` ([`message`]) as an encapsulated message, through the reused flatbuffer.
    fn write_message(&mut self, out: &mut Vec<u8>, message: &Node) -> u32 {
        let mut fb = std::mem::replace(&mut self.fb, Fb { buf: Vec::new() });
        fb.buf.clear();
        fb.root(message);
        fb.pad_to(8);
        let len = fb.buf.len() as u32;
        self.append(out, &[0xFF, 0xFF, 0xFF, 0xFF]);
        self.append(out, &(len as i32).to_le_bytes());
        self.append(out, &fb.buf);
        self.fb = fb;
        8 + len
    }

    /// The rows gathered as one record batch, the columns emptied.
    fn batch(&mut self, out: &mut Vec<u8>) {
        let n = self.t_s.len() as i64;
        let padded = |len: usize| len.next_multiple_of(8) as i64;
        // The buffers in the body: per column, its (empty) validity and its data; the
        // behaviour's offsets and text.
        let reals = 8 * self.t_s.len();
        let lens = [0, reals, 0, 4 * (self.ends.len() + 1), self.text.len()]
            .into_iter()
            .chain(self.columns.iter().flat_map(|_| [0, reals]));
        let mut message = self
            .batch_message
            .take()
            .unwrap_or_else(|| batch_message(self.names.len(), 5 + 2 * self.columns.len()));
        let mut at = 0i64;
        {
            let (rows, nodes, buffers, body) = batch_fields(&mut message);
            *rows = n;
            for node in nodes.chunks_exact_mut(16) {
                node[..8].copy_from_slice(&n.to_le_bytes());
                node[8..].copy_from_slice(&0i64.to_le_bytes());
            }
            for (buffer, len) in buffers.chunks_exact_mut(16).zip(lens) {
                buffer[..8].copy_from_slice(&at.to_le_bytes());
                buffer[8..].copy_from_slice(&(len as i64).to_le_bytes());
                at += padded(len);
            }
            *body = at;
        }
        let body = at as u64;
        let offset = self.written;
        let metadata = self.write_message(out, &message);
        self.batch_message = Some(message);
        let start = out.len();
        out.reserve(body as usize);
        reals_le(&self.t_s, out);
        pad(out, start);
        out.extend_from_slice(&0i32.to_le_bytes());
        for end in &self.ends {
            out.extend_from_slice(&end.to_le_bytes());
        }
        pad(out, start);
        out.extend_from_slice(&self.text);
        pad(out, start);
        for column in &mut self.columns {
            reals_le(column, out);
            column.clear();
        }
        debug_assert_eq!((out.len() - start) as u64, body);
        self.written += body;
        self.blocks.push(Block {
            offset,
            metadata,
            body,
        });
        self.t_s.clear();
        self.ends.clear();
        self.text.clear();
    }
}

/// A message: its version, its header's type and the header, and the length of its body.
fn message(tag: u8, header: Node, body: u64) -> Node {
    Node::Table(vec![
        (0, Field::I16(V5)),
        (1, Field::U8(tag)),
        (2, Field::Child(header)),
        (3, Field::I64(body as i64)),
    ])
}

/// A record batch's message of `columns` field nodes and `buffers` buffers, to be filled in
/// ([`batch_fields`]).
fn batch_message(columns: usize, buffers: usize) -> Node {
    let header = Node::Table(vec![
        (0, Field::I64(0)),
        (1, Field::Child(Node::Structs(16, vec![0; 16 * columns]))),
        (2, Field::Child(Node::Structs(16, vec![0; 16 * buffers]))),
    ]);
    message(RECORD_BATCH, header, 0)
}

/// A record batch message's rows, field nodes' bytes, buffers' bytes and body length.
fn batch_fields(message: &mut Node) -> (&mut i64, &mut [u8], &mut [u8], &mut i64) {
    let Node::Table(fields) = message else {
        unreachable!("a message is a table")
    };
    let [_, _, (_, Field::Child(Node::Table(header))), (_, Field::I64(body))] = &mut fields[..]
    else {
        unreachable!("a record batch's message")
    };
    let [(_, Field::I64(rows)), (_, Field::Child(Node::Structs(_, nodes))), (_, Field::Child(Node::Structs(_, buffers)))] =
        &mut header[..]
    else {
        unreachable!("a record batch")
    };
    (rows, nodes, buffers, body)
}

/// `xs` as little-endian bytes.
fn reals_le(xs: &[f64], out: &mut Vec<u8>) {
    out.reserve(8 * xs.len());
    for x in xs {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

/// Zeros up to the next multiple of 8 bytes since `start`.
fn pad(out: &mut Vec<u8>, start: usize) {
    let len = out.len() - start;
    out.resize(start + len.next_multiple_of(8), 0);
}

/// The most slots of a table [`Fb`] writes.
const MAX_SLOTS: usize = 16;

/// A flatbuffer value to write: a table (its fields by slot), a string, a vector of tables, a
/// vector of structs (each struct's size, a multiple of 8, and their bytes).
#[derive(Debug, Clone)]
enum Node {
    Table(Vec<(u16, Field)>),
    Str(String),
    Tables(Vec<Node>),
    Structs(usize, Vec<u8>),
}

/// A table's field: a scalar, or an offset to a node.
#[derive(Debug, Clone)]
enum Field {
    Bool(bool),
    U8(u8),
    I16(i16),
    I64(i64),
    Child(Node),
}

impl Field {
    /// Size (and alignment) in the table.
    fn size(&self) -> usize {
        match self {
            Field::Bool(_) | Field::U8(_) => 1,
            Field::I16(_) => 2,
            Field::I64(_) => 8,
            Field::Child(_) => 4,
        }
    }
}

/// A flatbuffer written front to back: the root offset, then each table after its vtable and
/// before its children, every offset pointing forward, as the format allows. The buffer is
/// placed at an 8-aligned offset of the file, so alignment within it is alignment in the file.
#[derive(Debug, Clone)]
struct Fb {
    buf: Vec<u8>,
}

impl Fb {
    fn new() -> Fb {
        Fb { buf: Vec::new() }
    }

    fn pad_to(&mut self, align: usize) {
        self.buf.resize(self.buf.len().next_multiple_of(align), 0);
    }

    fn put_u32(&mut self, at: usize, x: u32) {
        self.buf[at..at + 4].copy_from_slice(&x.to_le_bytes());
    }

    /// `node` as the root.
    fn root(&mut self, node: &Node) {
        self.buf.extend_from_slice(&[0; 4]);
        self.node(node, 0);
    }

    /// Writes `node` and sets the offset at `from` to point at it.
    fn node(&mut self, node: &Node, from: usize) {
        match node {
            Node::Table(fields) => {
                // The vtable, then the table 8-aligned after it: its vtable offset, then the
                // fields, largest first so that each is aligned.
                self.pad_to(2);
                let slots = fields.iter().map(|(s, _)| *s + 1).max().unwrap_or(0) as usize;
                assert!(slots <= MAX_SLOTS, "a table of {slots} slots");
                let mut place = [0u16; MAX_SLOTS];
                let mut at = 4usize;
                // Largest first, so that each is aligned; in their order within a size.
                for size in [8, 4, 2, 1] {
                    for (slot, _) in fields.iter().filter(|(_, f)| f.size() == size) {
                        at = at.next_multiple_of(size);
                        place[*slot as usize] = at as u16;
                        at += size;
                    }
                }
                let table_len = at;
                let vtable_len = 4 + 2 * slots;
                // The table starts 8-aligned after the vtable.
                let vtable = (self.buf.len() + vtable_len).next_multiple_of(8) - vtable_len;
                self.buf.resize(vtable, 0);
                self.buf
                    .extend_from_slice(&(vtable_len as u16).to_le_bytes());
                self.buf
                    .extend_from_slice(&(table_len as u16).to_le_bytes());
                for p in &place[..slots] {
                    self.buf.extend_from_slice(&p.to_le_bytes());
                }
                let table = self.buf.len();
                debug_assert_eq!(table % 8, 0);
                self.buf.resize(table + table_len, 0);
                self.buf[table..table + 4]
                    .copy_from_slice(&((table - vtable) as i32).to_le_bytes());
                self.put_u32(from, (table - from) as u32);
                for (slot, f) in fields {
                    let at = table + place[*slot as usize] as usize;
                    match f {
                        Field::Bool(b) => self.buf[at] = u8::from(*b),
                        Field::U8(x) => self.buf[at] = *x,
                        Field::I16(x) => self.buf[at..at + 2].copy_from_slice(&x.to_le_bytes()),
                        Field::I64(x) => self.buf[at..at + 8].copy_from_slice(&x.to_le_bytes()),
                        Field::Child(_) => {}
                    }
                }
                // The children after the table, in the fields' order.
                for (slot, f) in fields {
                    if let Field::Child(n) = f {
                        self.node(n, table + place[*slot as usize] as usize);
                    }
                }
            }
            Node::Str(s) => {
                self.pad_to(4);
                let at = self.buf.len();
                self.buf.extend_from_slice(&(s.len() as u32).to_le_bytes());
                self.buf.extend_from_slice(s.as_bytes());
                self.buf.push(0);
                self.put_u32(from, (at - from) as u32);
            }
            Node::Tables(nodes) => {
                self.pad_to(4);
                let at = self.buf.len();
                self.buf
                    .extend_from_slice(&(nodes.len() as u32).to_le_bytes());
                let slots = self.buf.len();
                self.buf.resize(slots + 4 * nodes.len(), 0);
                self.put_u32(from, (at - from) as u32);
                for (i, n) in nodes.iter().enumerate() {
                    self.node(n, slots + 4 * i);
                }
            }
            Node::Structs(size, bytes) => {
                // The length 4 bytes before an 8-aligned start.
                let at = (self.buf.len() + 4).next_multiple_of(8) - 4;
                self.buf.resize(at, 0);
                let count = bytes.len() / size;
                self.buf.extend_from_slice(&(count as u32).to_le_bytes());
                self.buf.extend_from_slice(bytes);
                self.put_u32(from, (at - from) as u32);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hexa_core::sema::model::BehaviourId;

    /// A flatbuffer read: the table at `pos`, field `slot`'s position, if present.
    fn field(buf: &[u8], table: usize, slot: usize) -> Option<usize> {
        let u16_at = |at: usize| u16::from_le_bytes(buf[at..at + 2].try_into().unwrap()) as usize;
        let vtable = (table as i64
            - i32::from_le_bytes(buf[table..table + 4].try_into().unwrap()) as i64)
            as usize;
        if 4 + 2 * slot >= u16_at(vtable) {
            return None;
        }
        let at = u16_at(vtable + 4 + 2 * slot);
        (at != 0).then_some(table + at)
    }

    fn deref(buf: &[u8], at: usize) -> usize {
        at + u32::from_le_bytes(buf[at..at + 4].try_into().unwrap()) as usize
    }

    fn i64_at(buf: &[u8], at: usize) -> i64 {
        i64::from_le_bytes(buf[at..at + 8].try_into().unwrap())
    }

    /// Reads back, by the footer, each batch's rows: their times, the behaviours' text and
    /// each value column, from the buffers the batch's metadata names.
    fn read(file: &[u8]) -> (Vec<f64>, Vec<String>, Vec<Vec<f64>>) {
        assert!(file.starts_with(b"ARROW1\0\0") && file.ends_with(b"ARROW1"));
        let n = file.len();
        let len = i32::from_le_bytes(file[n - 10..n - 6].try_into().unwrap()) as usize;
        let footer = &file[n - 10 - len..n - 10];
        let root = deref(footer, 0);
        let blocks = deref(footer, field(footer, root, 3).unwrap());
        let count = u32::from_le_bytes(footer[blocks..blocks + 4].try_into().unwrap()) as usize;
        let (mut times, mut modes, mut columns) = (Vec::new(), Vec::new(), Vec::new());
        for b in 0..count {
            let s = blocks + 4 + 24 * b;
            let (offset, meta) = (i64_at(footer, s) as usize, i64_at(footer, s + 8) as u32);
            let body = offset + meta as usize;
            assert_eq!(&file[offset..offset + 4], &[0xFF; 4]);
            let message = &file[offset + 8..body];
            let root = deref(message, 0);
            assert_eq!(message[field(message, root, 1).unwrap()], RECORD_BATCH);
            let batch = deref(message, field(message, root, 2).unwrap());
            let rows = i64_at(message, field(message, batch, 0).unwrap()) as usize;
            let buffers = deref(message, field(message, batch, 2).unwrap());
            let buffer = |i: usize| {
                let at = buffers + 4 + 16 * i;
                let (o, l) = (
                    i64_at(message, at) as usize,
                    i64_at(message, at + 8) as usize,
                );
                &file[body + o..body + o + l]
            };
            let reals = |bytes: &[u8]| -> Vec<f64> {
                bytes
                    .chunks(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                    .collect()
            };
            times.extend(reals(buffer(1)));
            let ends: Vec<usize> = buffer(3)
                .chunks(4)
                .map(|c| i32::from_le_bytes(c.try_into().unwrap()) as usize)
                .collect();
            let text = buffer(4);
            assert_eq!(ends.len(), rows + 1);
            modes.extend(
                ends.windows(2)
                    .map(|w| String::from_utf8(text[w[0]..w[1]].to_vec()).unwrap()),
            );
            let width = (u32::from_le_bytes(message[buffers..buffers + 4].try_into().unwrap())
                as usize
                - 5)
                / 2;
            columns.resize(width, Vec::new());
            for (c, column) in columns.iter_mut().enumerate() {
                column.extend(reals(buffer(5 + 2 * c + 1)));
            }
        }
        (times, modes, columns)
    }

    #[test]
    fn the_file_holds_every_row_in_batches_the_footer_finds() {
        let model = hexa_core::load(
            "automaton a\nvar x: real = 0\nvar p: vec2 = [0, 0]\nvar on: bool = false\n\
             behaviour one { der x = 1 }\nbehaviour two { der x = -1 }\ninitial one\n",
            &[],
            hexa_core::ports::PortTable::none(),
        )
        .model
        .unwrap();
        let plant: Vec<String> = (0..2).map(|i| format!("c{i}")).collect();
        let mut feather = Feather::new(&model, plant).recording(vec!["r".to_string()]);
        assert_eq!(feather.header().len(), 2 + 7);
        // A batch's columns are made whole at once: none grows while the first batch fills.
        for column in &feather.columns {
            assert!(column.capacity() >= BATCH_ROWS, "{}", column.capacity());
        }
        let total = 2 * BATCH_ROWS + 300;
        let value = |k: usize, c: usize| match c {
            0 => -0.0,
            1 => f64::from_bits(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(k as u64 + 1) >> 2),
            _ => k as f64 * 0.1 + c as f64,
        };
        let mode = |k: usize| match k % 3 {
            0 => (BehaviourId(0), None),
            1 => (BehaviourId(1), None),
            _ => (BehaviourId(1), Some(BehaviourId(0))),
        };
        let mut out = Vec::new();
        let mut k = 0;
        while k < total {
            let mut rows = Rows::for_test(7, 100);
            for _ in 0..100.min(total - k) {
                let values: Vec<f64> = (0..7).map(|c| value(k, c)).collect();
                rows.push_for_test(k as f64 * 0.01, mode(k), &values);
                k += 1;
            }
            feather.write(&rows, &mut out);
        }
        feather.finish(&mut out);
        assert_eq!(feather.written, out.len() as u64);
        let (times, modes, columns) = read(&out);
        assert_eq!(times.len(), total);
        assert_eq!(feather.blocks.len(), 3);
        for k in 0..total {
            assert_eq!(times[k].to_bits(), (k as f64 * 0.01).to_bits());
            let name = ["one", "two", "two|one"][k % 3];
            assert_eq!(modes[k], name);
            for (c, column) in columns.iter().enumerate() {
                assert_eq!(
                    column[k].to_bits(),
                    value(k, c).to_bits(),
                    "row {k} column {c}"
                );
            }
        }
        // A trace of no rows is a file of no batch.
        let mut empty = Vec::new();
        Feather::new(&model, Vec::new()).finish(&mut empty);
        assert_eq!(read(&empty).0.len(), 0);
    }
}
