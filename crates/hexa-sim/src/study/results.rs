//! A results file's bytes: rows as JSON lines, or CSV (a header line, then a row a line). A row
//! is written whole ([`row_bytes`]) and read back a line at a time ([`Reader`]); reading stops at
//! a last line without its end, a row cut short when a study was killed, and
//! [`Reader::whole_bytes`] is then where a resumed study cuts the file. [`Resume`] gathers the
//! runs a study's results file holds, refusing another study's rows; [`Merge`] joins shards'
//! rows by run number and says which runs are absent ([`Merge::account`]). No I/O: the CLI
//! reads and writes the files, and holds their locks.

use std::collections::{BTreeMap, BTreeSet};

use super::{absent_shards, Plan, Row, Shard};

/// How a results file holds its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    JsonLines,
    Csv,
}

impl Format {
    /// CSV for a name that ends in `.csv` (in any case), else JSON lines.
    pub fn of(path: &std::path::Path) -> Format {
        let csv = (path.extension()).is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        if csv {
            Format::Csv
        } else {
            Format::JsonLines
        }
    }
}

/// A results file's rows that cannot be read: the line (1-based) and why.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    #[error("{line}: not UTF-8 text: {error}")]
    NotUtf8 {
        line: usize,
        error: std::str::Utf8Error,
    },
    #[error("{line}: {error}")]
    Csv { line: usize, error: csv::Error },
    #[error("{line}: {error}")]
    Json {
        line: usize,
        error: serde_json::Error,
    },
}

/// The CSV header of a results file, with its line end.
pub fn csv_header() -> Vec<u8> {
    let mut bytes = csv_bytes(&Row::default(), true);
    let end = (bytes.iter().position(|b| *b == b'\n')).map_or(bytes.len(), |i| i + 1);
    bytes.truncate(end);
    bytes
}

fn csv_bytes(row: &Row, headers: bool) -> Vec<u8> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(headers)
        .from_writer(Vec::new());
    // A row's fields are strings and numbers, which CSV always holds, into memory, which
    // cannot fail.
    w.serialize(row).expect("a row is CSV");
    w.into_inner().expect("a row is written into memory")
}

/// A row as the results file holds it, with its line end (in CSV, without the header).
pub fn row_bytes(row: &Row, format: Format) -> Vec<u8> {
    match format {
        Format::Csv => csv_bytes(row, false),
        Format::JsonLines => {
            let mut b = serde_json::to_vec(row).expect("a row is JSON");
            b.push(b'\n');
            b
        }
    }
}

/// Reads a results file a line at a time.
#[derive(Debug)]
pub struct Reader {
    format: Format,
    header: Option<csv::StringRecord>,
    /// The lines read, whole.
    lines: usize,
    /// The bytes of the whole lines read.
    whole: u64,
    /// A line without its end was read: there is no more.
    cut: bool,
}

impl Reader {
    pub fn new(format: Format) -> Reader {
        Reader {
            format,
            header: None,
            lines: 0,
            whole: 0,
            cut: false,
        }
    }

    /// The next line's bytes, with its line end as read: its row; `None` for the CSV header,
    /// an empty line, or a last line without its end (a row cut short), after which nothing
    /// more is read ([`Reader::is_cut`]).
    pub fn line(&mut self, bytes: &[u8]) -> Result<Option<Row>, ResultsError> {
        if self.cut || !bytes.ends_with(b"\n") {
            self.cut |= !bytes.is_empty();
            return Ok(None);
        }
        self.lines += 1;
        self.whole += bytes.len() as u64;
        let line = self.lines;
        let text = std::str::from_utf8(bytes)
            .map_err(|error| ResultsError::NotUtf8 { line, error })?
            .trim_end();
        if text.is_empty() {
            return Ok(None);
        }
        match self.format {
            Format::JsonLines => serde_json::from_str(text)
                .map(Some)
                .map_err(|error| ResultsError::Json { line, error }),
            Format::Csv => {
                let csv = |error| ResultsError::Csv { line, error };
                let mut r = csv::ReaderBuilder::new()
                    .has_headers(false)
                    .from_reader(text.as_bytes());
                let record = (r.records().next().transpose().map_err(csv)?).unwrap_or_default();
                match &self.header {
                    None => {
                        self.header = Some(record);
                        Ok(None)
                    }
                    Some(h) => record.deserialize(Some(h)).map(Some).map_err(csv),
                }
            }
        }
    }

    /// The whole lines read so far (the number of the last).
    pub fn lines(&self) -> usize {
        self.lines
    }

    /// The bytes of the whole lines read: all but a last row cut short.
    pub fn whole_bytes(&self) -> u64 {
        self.whole
    }

    /// Whether a last line without its end was read.
    pub fn is_cut(&self) -> bool {
        self.cut
    }
}

/// The rows of a results file's `bytes` and the bytes of its whole lines (a last row cut short
/// left out).
pub fn read(bytes: &[u8], format: Format) -> Result<(Vec<Row>, u64), ResultsError> {
    let mut reader = Reader::new(format);
    let mut rows = Vec::new();
    for line in bytes.split_inclusive(|b| *b == b'\n') {
        rows.extend(reader.line(line)?);
    }
    Ok((rows, reader.whole_bytes()))
}

/// A row of another study than the one it is read for.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("holds runs of another study (fingerprint {found}, this study's {expected})")]
pub struct OtherStudy {
    /// The row's run number and fingerprint.
    pub index: u64,
    pub found: String,
    pub expected: String,
}

/// The runs of a study that its results file holds, to resume it.
#[derive(Debug)]
pub struct Resume<'a> {
    plan: &'a Plan,
    /// The runs done.
    pub done: BTreeSet<u64>,
}

impl<'a> Resume<'a> {
    pub fn new(plan: &'a Plan) -> Resume<'a> {
        Resume {
            plan,
            done: BTreeSet::new(),
        }
    }

    /// A row the results file holds: its run is done, if it is of this study.
    pub fn add(&mut self, row: &Row) -> Result<(), OtherStudy> {
        if row.study != self.plan.fingerprint {
            return Err(OtherStudy {
                index: row.index,
                found: row.study.clone(),
                expected: self.plan.fingerprint.clone(),
            });
        }
        self.done.insert(row.index);
        Ok(())
    }

    /// The runs of `shard`, and those of them not done yet, in order.
    pub fn todo(&self, shard: Shard) -> (u64, Vec<u64>) {
        let runs = (0..self.plan.len()).filter(|i| shard.contains(*i));
        let in_shard = runs.clone().count() as u64;
        let todo = runs.filter(|i| !self.done.contains(i)).collect();
        (in_shard, todo)
    }
}

/// Why two results files do not merge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    /// A row of another study than the rows before.
    #[error("holds runs of another study (fingerprint {found}, not {first})")]
    OtherStudy { found: String, first: String },
    /// A run already merged, with another result (its wall time aside).
    #[error("run {index} is in two files with different results")]
    Conflict { index: u64 },
}

/// Shards' rows joined by run number.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Merge {
    rows: BTreeMap<u64, Row>,
    study: Option<String>,
    /// The study's number of runs, as the rows say (the least; 0: a row written before rows
    /// said).
    runs: Option<u64>,
}

/// What a merge holds of its study's runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Account {
    pub merged: u64,
    /// The study's number of runs; `None` when a row does not say it (written by a hexa before
    /// rows held it).
    pub total: Option<u64>,
    /// The runs absent, in order.
    pub absent: Vec<u64>,
    /// The shards the absent runs are, when they are whole shards ([`absent_shards`]): their
    /// K and N.
    pub shards: Option<(Vec<u64>, u64)>,
}

impl Account {
    /// Every run of the study is merged (and the rows say how many it has).
    pub fn is_complete(&self) -> bool {
        self.total.is_some() && self.absent.is_empty()
    }
}

impl Merge {
    pub fn new() -> Merge {
        Merge::default()
    }

    /// Adds a row: of the study of the rows before, and, for a run already merged, with the
    /// same result.
    pub fn add(&mut self, row: Row) -> Result<(), MergeError> {
        match &self.study {
            Some(s) if *s != row.study => {
                return Err(MergeError::OtherStudy {
                    found: row.study,
                    first: s.clone(),
                })
            }
            Some(_) => {}
            None => self.study = Some(row.study.clone()),
        }
        self.runs = Some(self.runs.map_or(row.runs, |r| r.min(row.runs)));
        if let Some(old) = self.rows.get(&row.index) {
            if old.without_wall_time() != row.without_wall_time() {
                return Err(MergeError::Conflict { index: row.index });
            }
            return Ok(());
        }
        self.rows.insert(row.index, row);
        Ok(())
    }

    /// The rows merged, by run number.
    pub fn rows(&self) -> impl Iterator<Item = &Row> {
        self.rows.values()
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// What the merge holds of the study's runs.
    pub fn account(&self) -> Account {
        let total = self.runs.filter(|r| *r > 0);
        let absent: Vec<u64> = match total {
            Some(total) => (0..total).filter(|i| !self.rows.contains_key(i)).collect(),
            None => Vec::new(),
        };
        let shards = total.and_then(|t| absent_shards(t, &absent));
        Account {
            merged: self.rows.len() as u64,
            total,
            absent,
            shards,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(index: u64, study: &str, runs: u64) -> Row {
        Row {
            index,
            study: study.into(),
            automaton: "a".into(),
            world: "w".into(),
            runs,
            ..Row::default()
        }
    }

    #[test]
    fn a_row_cut_short_is_left_out_and_the_whole_bytes_end_before_it() {
        for format in [Format::JsonLines, Format::Csv] {
            let mut bytes = if format == Format::Csv {
                csv_header()
            } else {
                Vec::new()
            };
            let rows = [row(0, "s", 3), row(2, "s", 3)];
            for r in &rows {
                bytes.extend(row_bytes(r, format));
            }
            let whole = bytes.len() as u64;
            bytes.extend_from_slice(&row_bytes(&row(1, "s", 3), format)[..9]);
            let (read_back, end) = read(&bytes, format).unwrap();
            assert_eq!(read_back, rows, "{format:?}");
            assert_eq!(end, whole, "{format:?}");
        }
    }

    /// A merge writes the rows it read: each number must read back as the bits written
    /// (1389.3600000000001 once read back as 1389.36), in both formats, for any finite value.
    #[test]
    fn a_row_reads_back_bit_for_bit() {
        let mut g = rand_pcg::Pcg64::new(0xcafe_f00d_d15e_a5e5, 0x0a02_bdbf_7bb3_c0a7);
        let mut numbers = vec![1389.3600000000001, 0.1 + 0.2, 5e-324, f64::MAX, -0.0];
        for _ in 0..2000 {
            let bits: u64 = rand::RngExt::random(&mut g);
            let x = f64::from_bits(bits);
            if x.is_finite() {
                numbers.push(x);
            }
        }
        for format in [Format::JsonLines, Format::Csv] {
            let mut bytes = if format == Format::Csv {
                csv_header()
            } else {
                Vec::new()
            };
            let rows: Vec<Row> = numbers
                .iter()
                .enumerate()
                .map(|(i, &x)| Row {
                    sim_time_s: x,
                    path_cog_m: -x,
                    ratio: Some(x),
                    ..row(i as u64, "s", numbers.len() as u64)
                })
                .collect();
            for r in &rows {
                bytes.extend(row_bytes(r, format));
            }
            let (read_back, _) = read(&bytes, format).unwrap();
            for (a, b) in rows.iter().zip(&read_back) {
                let bits = |r: &Row| {
                    (
                        r.sim_time_s.to_bits(),
                        r.path_cog_m.to_bits(),
                        r.ratio.map(f64::to_bits),
                    )
                };
                assert_eq!(
                    bits(a),
                    bits(b),
                    "{format:?}: {} read back as {}",
                    a.sim_time_s,
                    b.sim_time_s
                );
            }
        }
    }

    #[test]
    fn a_bad_line_is_named_by_its_number() {
        let mut bytes = row_bytes(&row(0, "s", 1), Format::JsonLines);
        bytes.extend_from_slice(b"{\"index\": \"x\"}\n");
        let e = read(&bytes, Format::JsonLines).unwrap_err();
        assert!(matches!(e, ResultsError::Json { line: 2, .. }), "{e:?}");
        assert!(e.to_string().starts_with("2: "), "{e}");
        let e = read(b"\xff\n", Format::JsonLines).unwrap_err();
        assert!(matches!(e, ResultsError::NotUtf8 { line: 1, .. }), "{e:?}");
    }

    #[test]
    fn a_merge_names_the_absent_runs_and_refuses_another_study_or_another_result() {
        let mut m = Merge::new();
        for i in [0, 2, 3, 5] {
            m.add(row(i, "s", 6)).unwrap();
        }
        m.add(row(2, "s", 6)).unwrap();
        let a = m.account();
        assert_eq!((a.merged, a.total), (4, Some(6)));
        assert_eq!(a.absent, [1, 4]);
        assert_eq!(a.shards, Some((vec![1], 3)));
        assert!(!a.is_complete());
        assert_eq!(
            m.add(row(1, "t", 6)),
            Err(MergeError::OtherStudy {
                found: "t".into(),
                first: "s".into()
            })
        );
        let other = Row {
            sim_time_s: 1.0,
            ..row(3, "s", 6)
        };
        assert_eq!(m.add(other), Err(MergeError::Conflict { index: 3 }));
        // Rows that do not say how many runs their study has.
        let mut old = Merge::new();
        old.add(row(0, "s", 0)).unwrap();
        let a = old.account();
        assert_eq!((a.total, a.absent.len()), (None, 0));
        assert!(!a.is_complete());
    }
}
