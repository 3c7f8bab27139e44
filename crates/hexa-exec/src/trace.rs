//! A run's trace as CSV text, one row per [`Record`]: `t_s`, `behaviour`, the plant's columns
//! ([`Columns`]), then the automaton's variables (a vec2 `p` is `p.x`, `p.y`; a bool is 0 or 1),
//! then the names recorded besides them, if any ([`Probe`]s: [`Capture::recording`],
//! [`Text::recording`]), alike; a recorded value with no finite value at a row is `NaN`.
//! Numbers are written straight into a byte buffer in their shortest round-trip form (`itoa` for
//! integral values, `zmij` for the others, with an exponent for very large or small ones: `1e308`,
//! `1e-7`); `t_s` on the grid is the decimal product of the step's index and `dt` (`3.57`, not
//! `3.5700000000000003`). Many values repeat from one row to the next (a stance foot, a contact
//! flag, a still joint): [`Text`] keeps each value column's last value, by its bits, with its
//! text, and copies the text for a value with the same bits instead of formatting it again.
//! No I/O: the caller says where the text goes.
//!
//! A row is taken in two parts, so that the formatting (two thirds of a robot's step, with the
//! copied text) can be done off the stepping thread: [`Capture`] copies each row's time, mode and values into a reused
//! block ([`Rows`]), and [`Text`] writes a block as CSV, wherever the block was sent. [`Csv`] does
//! both on the caller's thread.

use super::{Handle, NoPlant, Probe, Record};
use hexa_core::ir::Compiled;
use hexa_core::sema::model::{BehaviourId, Model, Value, VarId};
use hexa_syntax::ast::Type;

/// The columns a plant adds to the trace, between `behaviour` and the variables.
pub trait Columns<S> {
    /// The columns' names, each with its unit (`cog_x_m`, `theta_rad`).
    fn names(&self) -> Vec<String>;
    /// Pushes one value per column at a record.
    fn values(&self, record: &Record<'_, S>, out: &mut Vec<f64>);
}

/// A closed automaton's trace has no plant columns.
impl Columns<()> for NoPlant {
    fn names(&self) -> Vec<String> {
        Vec::new()
    }
    fn values(&self, _: &Record<'_, ()>, _: &mut Vec<f64>) {}
}

/// The grid time `k·dt` as a decimal: `dt = mantissa · 10^exp10`, its shortest form.
#[derive(Debug, Clone, Copy)]
struct Grid {
    dt_s: f64,
    mantissa: u64,
    exp10: i32,
}

impl Grid {
    fn new(dt_s: f64) -> Option<Grid> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return None;
        }
        // The shortest text, `0.01`, `1e-9` or `2.5e-7`: its digits and where the point is.
        let mut buf = zmij::Buffer::new();
        let text = buf.format_finite(dt_s);
        let (digits, exp) = match text.split_once('e') {
            Some((d, e)) => (d, e.parse::<i32>().ok()?),
            None => (text, 0),
        };
        let (int, frac) = digits.split_once('.').unwrap_or((digits, ""));
        let frac = frac.trim_end_matches('0');
        let mantissa: u64 = format!("{int}{frac}").parse().ok()?;
        Some(Grid {
            dt_s,
            mantissa,
            exp10: exp - frac.len() as i32,
        })
    }

    /// The index of the grid point `t_s` is on: `k` with `k·dt == t_s` in f64, as the executor
    /// computes a run's grid times from 0; `None` between grid points.
    fn index(&self, t_s: f64) -> Option<u64> {
        let k = (t_s / self.dt_s).round();
        ((0.0..9.0e15).contains(&k) && k * self.dt_s == t_s).then_some(k as u64)
    }

    /// Writes `k·dt` as a plain decimal; `false` (nothing written) when it would need more than
    /// 17 digits or is very large or small, where the caller writes the f64 instead.
    fn write(&self, k: u64, out: &mut Vec<u8>) -> bool {
        let n = u128::from(k) * u128::from(self.mantissa);
        if n == 0 {
            out.push(b'0');
            return true;
        }
        let mut buf = itoa::Buffer::new();
        let digits = buf.format(n).as_bytes();
        // The decimal exponent of the leading digit.
        let lead = digits.len() as i32 - 1 + self.exp10;
        if digits.len() > 17 || !(-5..16).contains(&lead) {
            return false;
        }
        if self.exp10 >= 0 {
            out.extend_from_slice(digits);
            out.extend(std::iter::repeat_n(b'0', self.exp10 as usize));
            return true;
        }
        // Without the fraction's trailing zeros.
        let zeros = digits.iter().rev().take_while(|&&d| d == b'0').count();
        let zeros = zeros.min((-self.exp10) as usize);
        let digits = &digits[..digits.len() - zeros];
        let frac_len = (-self.exp10) as usize - zeros;
        if frac_len == 0 {
            out.extend_from_slice(digits);
        } else if digits.len() > frac_len {
            let at = digits.len() - frac_len;
            out.extend_from_slice(&digits[..at]);
            out.push(b'.');
            out.extend_from_slice(&digits[at..]);
        } else {
            out.extend_from_slice(b"0.");
            out.extend(std::iter::repeat_n(b'0', frac_len - digits.len()));
            out.extend_from_slice(digits);
        }
        true
    }
}

/// Writes `x` in its shortest round-trip form: an integral value below 10^16 as an integer
/// (`1`, `-3`, `0`), another finite one by `zmij` (`0.25`, `1e308`, `1.5e-7`: a Schubfach
/// shortest-digits printer, hexa's one float printer), `NaN`, `inf` or `-inf`.
pub fn write_real(x: f64, out: &mut Vec<u8>) {
    let mut text = [0; REAL_MAX_LEN];
    let len = format_real(x, &mut text);
    out.extend_from_slice(&text[..len]);
}

/// The longest text `write_real` writes for an f64 (`-2.2250738585072014e-308`).
const REAL_MAX_LEN: usize = 24;

/// `write_real`'s text of `x`, into `out`; returns its length. The one definition of a value's
/// text in the trace (and of a time's off the grid).
fn format_real(x: f64, out: &mut [u8; REAL_MAX_LEN]) -> usize {
    let magnitude = x.abs();
    if magnitude < 1e16 {
        // Integral: below 2^52, adding 2^52 rounds to an integer, which taking 2^52 away again
        // leaves exact, so only an integer comes back unchanged; from 2^52 on every f64 is one.
        // Cheaper than `fract` (a call to `trunc`) or a round trip through i64 (saturating).
        const TWO_52: f64 = 4_503_599_627_370_496.0;
        if magnitude >= TWO_52 || (magnitude + TWO_52) - TWO_52 == magnitude {
            if x == 0.0 && x.is_sign_negative() {
                return copy_short(b"-0", out);
            }
            return copy_short(itoa::Buffer::new().format(x as i64).as_bytes(), out);
        }
        copy_short(zmij::Buffer::new().format_finite(x).as_bytes(), out)
    } else if magnitude.is_finite() {
        // zmij writes a positive exponent as `e+16`; the trace's form is `e16` (as below 1e-5
        // it is `e-7`). Only a value of 10^16 or more has one.
        let mut buffer = zmij::Buffer::new();
        let mut len = 0;
        for &c in buffer
            .format_finite(x)
            .as_bytes()
            .iter()
            .filter(|&&c| c != b'+')
        {
            out[len] = c;
            len += 1;
        }
        len
    } else {
        copy_short(zmij::Buffer::new().format(x).as_bytes(), out)
    }
}

/// Copies `text` (at most `REAL_MAX_LEN` bytes) to the start of `out` in two overlapping
/// fixed-size moves instead of a call to `memcpy`; returns its length.
fn copy_short(text: &[u8], out: &mut [u8; REAL_MAX_LEN]) -> usize {
    let len = text.len();
    if len >= 16 {
        out[..16].copy_from_slice(&text[..16]);
        out[len - 16..len].copy_from_slice(&text[len - 16..]);
    } else if len >= 8 {
        out[..8].copy_from_slice(&text[..8]);
        out[len - 8..len].copy_from_slice(&text[len - 8..]);
    } else if len >= 4 {
        out[..4].copy_from_slice(&text[..4]);
        out[len - 4..len].copy_from_slice(&text[len - 4..]);
    } else {
        out[..len].copy_from_slice(text);
    }
    len
}

/// A cell's room: the comma, the longest number, padding, so that a cell is copied to the row
/// in one fixed-size move.
const CELL_LEN: usize = 32;

/// A value column's last value and its text: the next row's value, when it has the same bits
/// (a stance foot, a contact flag, a still joint), copies the text instead of formatting it.
/// Always a value and its text: a new cell is 0.0's (`,0`).
#[derive(Debug, Clone, Copy)]
struct Cell {
    bits: u64,
    /// The text's length, the comma included.
    len: usize,
    /// `,`, then `write_real`'s text of the value, then padding.
    text: [u8; CELL_LEN],
}

impl Cell {
    fn new() -> Cell {
        let mut cell = Cell {
            bits: 0,
            len: 0,
            text: [0; CELL_LEN],
        };
        cell.set(0.0);
        cell
    }

    /// Formats `x` into the cell.
    fn set(&mut self, x: f64) {
        self.bits = x.to_bits();
        self.text[0] = b',';
        let number = (&mut self.text[1..=REAL_MAX_LEN]).try_into().unwrap();
        self.len = 1 + format_real(x, number);
    }

    /// Appends `,x` to `out`, from the cell when `x` is its value (bit for bit: `-0.0` is not
    /// `0.0`), else formatted into it first.
    fn write(&mut self, x: f64, out: &mut Vec<u8>) {
        if x.to_bits() != self.bits {
            self.set(x);
        }
        // The whole cell, then back to its text's end: one fixed-size move, no `memcpy` call.
        out.extend_from_slice(&self.text);
        out.truncate(out.len() - CELL_LEN + self.len);
    }
}

/// A row's mode: the behaviour, and the other one of a sliding pair.
pub type Mode = (BehaviourId, Option<BehaviourId>);

/// A block of rows as the run recorded them, not yet text: each row's time, mode and values
/// (the plant's, then the variables'). [`Capture`] fills it at the steps and [`Text`] writes it,
/// on the same thread or another; a block is made once, for a number of rows, and reused
/// ([`Rows::clear`]): filling it up to that number allocates nothing.
#[derive(Debug, Clone)]
pub struct Rows {
    /// Values per row.
    width: usize,
    capacity: usize,
    t_s: Vec<f64>,
    modes: Vec<Mode>,
    values: Vec<f64>,
}

impl Rows {
    /// The number of rows in the block.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// Values per row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Each row's time (s).
    pub fn times(&self) -> &[f64] {
        &self.t_s
    }

    /// Each row's mode: the behaviour, and the other one of a sliding pair.
    pub fn modes(&self) -> &[Mode] {
        &self.modes
    }

    /// The rows' values, row after row, [`Rows::width`] each.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Holds the rows it was made for: the next would allocate.
    pub fn is_full(&self) -> bool {
        self.t_s.len() >= self.capacity
    }

    /// Empties the block, keeping its memory.
    pub fn clear(&mut self) {
        self.t_s.clear();
        self.modes.clear();
        self.values.clear();
    }

    /// A block of `width` values per row for `capacity` rows, for another module's tests.
    #[cfg(test)]
    pub(crate) fn for_test(width: usize, capacity: usize) -> Rows {
        Rows {
            width,
            capacity,
            t_s: Vec::new(),
            modes: Vec::new(),
            values: Vec::new(),
        }
    }

    #[cfg(test)]
    pub(crate) fn push_for_test(&mut self, t_s: f64, mode: Mode, values: &[f64]) {
        self.push(t_s, mode, values);
    }

    fn push(&mut self, t_s: f64, mode: Mode, values: &[f64]) {
        debug_assert_eq!(values.len(), self.width);
        self.t_s.push(t_s);
        self.modes.push(mode);
        self.values.extend_from_slice(values);
    }
}

/// The trace's rows as a run records them: every `every`-th grid row (and every row off the
/// grid, and the last one: [`Capture::finish`]) into [`Rows`].
#[derive(Debug, Clone)]
pub struct Capture {
    /// The variables' columns, found once.
    vars: Vec<Handle>,
    /// Values per row: the plant's columns and the variables'.
    width: usize,
    grid: Option<Grid>,
    every: u64,
    /// The time and mode of the last grid row the thinning left out, its values in
    /// `kept`, until a row is written: the run's last row is always written (`finish`).
    skipped: Option<(f64, Mode)>,
    kept: Vec<f64>,
    /// The names recorded after the variables, and the first one with no finite value at a
    /// row, with the row's time.
    probes: Vec<Probe>,
    undefined: Option<(usize, f64)>,
}

impl Capture {
    /// The rows of a run of `model` (compiled as `code`) with step `dt_s`, from t = 0, with
    /// `plant_columns` plant columns ([`Columns::names`]), one grid row in `every` (at least 1;
    /// 0 counts as 1).
    pub fn new(
        model: &Model,
        code: &Compiled,
        dt_s: f64,
        every: u64,
        plant_columns: usize,
    ) -> Capture {
        let var_columns: usize = model
            .vars
            .iter()
            .map(|v| if matches!(v.ty, Type::Vec2) { 2 } else { 1 })
            .sum();
        let width = plant_columns + var_columns;
        Capture {
            vars: (0..model.vars.len())
                .map(|v| Handle::var(model, code, VarId(v as u32)))
                .collect(),
            width,
            grid: Grid::new(dt_s),
            every: every.max(1),
            skipped: None,
            kept: Vec::with_capacity(width),
            probes: Vec::new(),
            undefined: None,
        }
    }

    /// The same rows with `probes` recorded after the variables, in order (`hexa run --record`).
    pub fn recording(mut self, model: &Model, probes: &[Probe]) -> Capture {
        self.width += probes
            .iter()
            .map(|p| {
                if matches!(p.ty(model), Type::Vec2) {
                    2
                } else {
                    1
                }
            })
            .sum::<usize>();
        self.kept.reserve(self.width);
        self.probes.extend_from_slice(probes);
        self
    }

    /// The first recorded name (its index among the probes) with no finite value at a row, and
    /// the row's time, s: its columns hold `NaN` there.
    pub fn undefined(&self) -> Option<(usize, f64)> {
        self.undefined
    }

    /// An empty block for `rows` rows of this trace.
    pub fn block(&self, rows: usize) -> Rows {
        let rows = rows.max(1);
        Rows {
            width: self.width,
            capacity: rows,
            t_s: Vec::with_capacity(rows),
            modes: Vec::with_capacity(rows),
            values: Vec::with_capacity(rows * self.width),
        }
    }

    /// Puts the row of `r` into `rows`, or keeps it for later if the thinning leaves it out.
    /// The values are written where they stay: into the block, or into the kept row.
    pub fn row<S>(&mut self, r: &Record<'_, S>, plant: &impl Columns<S>, rows: &mut Rows) {
        let mode = (r.behaviour, r.sliding());
        let index = self.grid.and_then(|g| g.index(r.t_s));
        if index.is_some_and(|k| k % self.every != 0) {
            // Kept until a row is written: the run's last row is always written.
            let mut kept = std::mem::take(&mut self.kept);
            kept.clear();
            self.fill(r, plant, &mut kept);
            self.kept = kept;
            self.skipped = Some((r.t_s, mode));
            return;
        }
        self.skipped = None;
        self.fill(r, plant, &mut rows.values);
        rows.t_s.push(r.t_s);
        rows.modes.push(mode);
        debug_assert_eq!(rows.values.len(), rows.t_s.len() * self.width);
    }

    /// Appends the values of `r`'s row: the plant's columns, the variables, the probes.
    fn fill<S>(&mut self, r: &Record<'_, S>, plant: &impl Columns<S>, out: &mut Vec<f64>) {
        plant.values(r, out);
        for h in &self.vars {
            match r.get(*h) {
                Value::Real(x) => out.push(x),
                Value::Vec2([x, y]) => out.extend([x, y]),
                Value::Bool(b) => out.push(if b { 1.0 } else { 0.0 }),
            }
        }
        for (k, p) in self.probes.iter().enumerate() {
            match r.probe(*p) {
                Some(Value::Real(x)) => out.push(x),
                Some(Value::Vec2([x, y])) => out.extend([x, y]),
                Some(Value::Bool(b)) => out.push(if b { 1.0 } else { 0.0 }),
                None => {
                    let w = if matches!(p.ty(r.model), Type::Vec2) {
                        2
                    } else {
                        1
                    };
                    out.extend(std::iter::repeat_n(f64::NAN, w));
                    self.undefined.get_or_insert((k, r.t_s));
                }
            }
        }
    }

    /// The run has ended: the last row, if the thinning left it out, goes into `rows`.
    pub fn finish(&mut self, rows: &mut Rows) {
        if let Some((t_s, mode)) = self.skipped.take() {
            rows.push(t_s, mode, &self.kept);
        }
    }
}

/// The trace's columns: `t_s`, `behaviour`, the plant's columns, the variables.
pub(crate) fn header(model: &Model, plant_names: Vec<String>) -> Vec<String> {
    let mut header = vec!["t_s".to_string(), "behaviour".to_string()];
    header.extend(plant_names);
    for v in &model.vars {
        match v.ty {
            Type::Vec2 => {
                header.push(format!("{}.x", v.name));
                header.push(format!("{}.y", v.name));
            }
            _ => header.push(v.name.clone()),
        }
    }
    header
}

/// The trace's text: the header, then [`Rows`] as CSV. It owns what it needs (the names, and
/// each value column's last value with its text, which the next block's first row may copy),
/// so that it can write on a thread of its own; the blocks of one trace go through one `Text`,
/// in order.
#[derive(Debug, Clone)]
pub struct Text {
    header: Vec<String>,
    /// The behaviours' names, by index.
    behaviours: Vec<String>,
    grid: Option<Grid>,
    header_written: bool,
    /// Per value column, its last value and text.
    cells: Vec<Cell>,
}

impl Text {
    /// The text of a run of `model` with step `dt_s`, with the plant's columns `plant_names`.
    pub fn new(model: &Model, dt_s: f64, plant_names: Vec<String>) -> Text {
        let header = header(model, plant_names);
        Text {
            cells: vec![Cell::new(); header.len() - 2],
            header,
            behaviours: model.behaviours.iter().map(|b| b.name.clone()).collect(),
            grid: Grid::new(dt_s),
            header_written: false,
        }
    }

    /// The same text with the recorded columns `columns` after the variables
    /// ([`Probe::columns`], in the order of [`Capture::recording`]'s probes).
    pub fn recording(mut self, columns: Vec<String>) -> Text {
        self.cells.extend(columns.iter().map(|_| Cell::new()));
        self.header.extend(columns);
        self
    }

    /// The header: `t_s`, `behaviour`, the plant's columns, the variables, the recorded names.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// Writes `rows` into `out`, each whole (the header first, at the first call).
    pub fn write(&mut self, rows: &Rows, out: &mut Vec<u8>) {
        if !self.header_written {
            self.header_written = true;
            out.extend_from_slice(self.header.join(",").as_bytes());
            out.push(b'\n');
        }
        assert_eq!(rows.width, self.cells.len(), "rows of another trace");
        let w = rows.width;
        for (i, (&t_s, &mode)) in rows.t_s.iter().zip(&rows.modes).enumerate() {
            self.write_row(t_s, mode, &rows.values[i * w..(i + 1) * w], out);
        }
    }

    /// One row: the time, the mode's name, the values.
    fn write_row(&mut self, t_s: f64, (a, b): Mode, values: &[f64], out: &mut Vec<u8>) {
        let on_grid = self.grid.and_then(|g| g.index(t_s).map(|k| (g, k)));
        if !on_grid.is_some_and(|(g, k)| g.write(k, out)) {
            write_real(t_s, out);
        }
        out.push(b',');
        out.extend_from_slice(self.behaviours[a.index()].as_bytes());
        if let Some(b) = b {
            out.push(b'|');
            out.extend_from_slice(self.behaviours[b.index()].as_bytes());
        }
        // Room for every cell whole: `Cell::write` then never grows `out`.
        out.reserve(values.len() * CELL_LEN + 1);
        for (&x, cell) in values.iter().zip(&mut self.cells) {
            cell.write(x, out);
        }
        out.push(b'\n');
    }
}

/// The trace written on the caller's thread: [`Capture`] and [`Text`] with a block of one row,
/// into a byte buffer.
pub struct Csv {
    capture: Capture,
    text: Text,
    rows: Rows,
}

impl Csv {
    /// A trace of a run of `model` (compiled as `code`) with step `dt_s`, from t = 0, with the
    /// plant's columns `plant_names` ([`Columns::names`]), writing one grid row in `every`
    /// (at least 1; 0 counts as 1).
    pub fn new(
        model: &Model,
        code: &Compiled,
        dt_s: f64,
        every: u64,
        plant_names: Vec<String>,
    ) -> Csv {
        let capture = Capture::new(model, code, dt_s, every, plant_names.len());
        Csv {
            rows: capture.block(1),
            text: Text::new(model, dt_s, plant_names),
            capture,
        }
    }

    /// The header: `t_s`, `behaviour`, the plant's columns, the variables.
    pub fn header(&self) -> &[String] {
        self.text.header()
    }

    /// Writes the row of `r` into `out` (the header first), whole, or keeps it for later if the
    /// thinning leaves it out.
    pub fn row<S>(&mut self, r: &Record<'_, S>, plant: &impl Columns<S>, out: &mut Vec<u8>) {
        self.capture.row(r, plant, &mut self.rows);
        self.text.write(&self.rows, out);
        self.rows.clear();
    }

    /// The run has ended: the last row, if the thinning left it out, goes into `out`.
    pub fn finish(&mut self, out: &mut Vec<u8>) {
        self.capture.finish(&mut self.rows);
        self.text.write(&self.rows, out);
        self.rows.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn real(x: f64) -> String {
        let mut out = Vec::new();
        write_real(x, &mut out);
        String::from_utf8(out).unwrap()
    }

    fn grid(dt: f64, k: u64) -> String {
        let g = Grid::new(dt).unwrap();
        let mut out = Vec::new();
        assert!(g.write(k, &mut out), "{dt} × {k}");
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn numbers_are_written_in_their_shortest_round_trip_form() {
        assert_eq!(real(1e308), "1e308");
        assert_eq!(real(-1e308), "-1e308");
        assert_eq!(real(1e-7), "1e-7");
        assert_eq!(real(0.25), "0.25");
        assert_eq!(real(1.0), "1");
        assert_eq!(real(-3.0), "-3");
        assert_eq!(real(0.0), "0");
        assert_eq!(real(-0.0), "-0");
        assert_eq!(real(f64::NAN), "NaN");
        assert_eq!(real(f64::INFINITY), "inf");
        assert_eq!(real(f64::NEG_INFINITY), "-inf");
        assert_eq!(real(1.5e16), "1.5e16");
        assert_eq!(real(-2e20), "-2e20");
        for x in [
            0.1,
            1.0 / 3.0,
            123456.789,
            5e-324,
            f64::MAX,
            9.999e15,
            1e16,
            -2.5e-10,
        ] {
            assert_eq!(real(x).parse::<f64>().unwrap(), x, "{x}");
            assert!(real(x).len() <= 24, "{x}: {}", real(x));
        }
    }

    /// The trace's form of a real: the fewest significant digits, correctly rounded, that read
    /// back as `x` (so, of the shortest, the nearest), positional from 10^-5 up to below 10^16
    /// (`0.00012`, `123.5`), else with an exponent (`1.5e-7`, `1e16`), as the trace wrote it
    /// with ryu before it wrote with zmij.
    fn reference(x: f64) -> String {
        let sci = (0..17)
            .map(|p| format!("{x:.p$e}"))
            .find(|t| t.parse::<f64>() == Ok(x))
            .unwrap();
        let sci = match sci.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => sci,
        };
        let (mantissa, exp) = sci.split_once('e').unwrap();
        let exp: i32 = exp.parse().unwrap();
        let (sign, mantissa) = match mantissa.strip_prefix('-') {
            Some(m) => ("-", m),
            None => ("", mantissa),
        };
        let digits: String = mantissa.chars().filter(|c| *c != '.').collect();
        let n = digits.len() as i32;
        // Where the point goes after the first `point` digits.
        let point = exp + 1;
        let body = if (1..=16).contains(&point) {
            if point >= n {
                format!("{digits}{}.0", "0".repeat((point - n) as usize))
            } else {
                format!(
                    "{}.{}",
                    &digits[..point as usize],
                    &digits[point as usize..]
                )
            }
        } else if (-4..=0).contains(&point) {
            format!("0.{}{digits}", "0".repeat((-point) as usize))
        } else if n == 1 {
            format!("{digits}e{exp}")
        } else {
            format!("{}.{}e{exp}", &digits[..1], &digits[1..])
        };
        format!("{sign}{body}")
    }

    /// The text is the shortest round trip in the trace's form ([`reference`]) for values of
    /// every magnitude and for pseudo-random bit patterns.
    #[test]
    fn the_text_is_the_shortest_round_trip_in_the_traces_form() {
        let mut z = 0x9E37_79B9_7F4A_7C15u64;
        let mut xs: Vec<f64> = (-320..309)
            .flat_map(|e| [1.0, 1.5, 9.999, 0.049999999999999996].map(|m| m * 10f64.powi(e)))
            .collect();
        for _ in 0..20_000 {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            xs.push(f64::from_bits(z));
            xs.push((z >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
        }
        // Not the integers below 10^16, which itoa writes.
        for x in xs
            .into_iter()
            .filter(|x| x.is_finite() && !(x.fract() == 0.0 && x.abs() < 1e16))
        {
            assert_eq!(real(x), reference(x), "{x:e}");
        }
    }

    /// The text as `write_real` wrote it before it wrote through a fixed buffer (and before
    /// the cells): the plain path the fast ones are held to.
    fn plain(x: f64) -> String {
        let mut out = Vec::new();
        if x.abs() < 1e16 && (x as i64) as f64 == x {
            if x == 0.0 && x.is_sign_negative() {
                out.extend_from_slice(b"-0");
            } else {
                out.extend_from_slice(itoa::Buffer::new().format(x as i64).as_bytes());
            }
        } else if x.is_finite() {
            let mut buffer = zmij::Buffer::new();
            let text = buffer.format_finite(x).as_bytes();
            if x.abs() >= 1e16 {
                out.extend(text.iter().filter(|&&c| c != b'+'));
            } else {
                out.extend_from_slice(text);
            }
        } else {
            out.extend_from_slice(zmij::Buffer::new().format(x).as_bytes());
        }
        String::from_utf8(out).unwrap()
    }

    /// Values of every kind the trace writes: integers (small, negative, the largest below
    /// 10^16), zeros of both signs, fractions, 17-digit values, exponents both ways, the extremes,
    /// a value and its neighbours one bit away.
    fn kinds() -> Vec<f64> {
        let third = 1.0 / 3.0;
        vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            2.0,
            42.0,
            -7.0,
            9_999_999_999_999_998.0,
            // About 2^52, where the integral test changes: the last halves, the first integers.
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            4_503_599_627_370_497.0,
            9_007_199_254_740_992.0,
            9_007_199_254_740_994.0,
            2.5,
            0.49999999999999994,
            1e16,
            -1e16,
            1.5e16,
            0.5,
            0.1,
            0.2,
            third,
            f64::from_bits(third.to_bits() + 1),
            f64::from_bits(third.to_bits() - 1),
            1.0000000000000002,
            0.00012293120000001645,
            -0.15661621133246262,
            1e-7,
            -2.5e-10,
            1e308,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -4.999999800000007e31,
            // Never in a trace (a run stops at a value that is not finite), written all the same.
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ]
    }

    /// Writes `values` through one cell, value after value: its text after each.
    fn through_a_cell(values: &[f64]) -> Vec<String> {
        let mut cell = Cell::new();
        values
            .iter()
            .map(|&x| {
                let mut out = b"old text".to_vec();
                cell.write(x, &mut out);
                let text = String::from_utf8(out).unwrap();
                text.strip_prefix("old text,").unwrap().to_string()
            })
            .collect()
    }

    #[test]
    fn the_fixed_buffer_writes_the_plain_text() {
        let mut z = 0x2545_F491_4F6C_DD1Du64;
        let mut xs = kinds();
        for _ in 0..20_000 {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            xs.push(f64::from_bits(z));
            xs.push((z >> 40) as f64 - 8_388_608.0);
            // Integers and halves near 2^52 and 2^53, where the integral test changes.
            let near = (z >> 54) as f64 * 0.5 - 256.0;
            xs.extend([2f64.powi(52) + near, -(2f64.powi(53) + near)]);
        }
        for x in xs {
            assert_eq!(real(x), plain(x), "{x:e}");
        }
    }

    /// A cell writes the plain text of each value, whether it repeats the last (the cell's
    /// text) or not (formatted anew), in every order of every kind of value.
    #[test]
    fn a_cell_writes_the_plain_text_of_repeated_and_changed_values() {
        let kinds = kinds();
        for &a in &kinds {
            for &b in &kinds {
                let values = [a, a, b, b, a, b, a, a];
                let expect: Vec<String> = values.iter().map(|&x| plain(x)).collect();
                assert_eq!(through_a_cell(&values), expect, "{a:e}, {b:e}");
            }
        }
        // A new cell holds 0.0's text: a first 0.0 is a hit, a first -0.0 is not.
        assert_eq!(through_a_cell(&[0.0]), ["0"]);
        assert_eq!(through_a_cell(&[-0.0, 0.0, -0.0]), ["-0", "0", "-0"]);
    }

    /// The cell compares bits, not values: 0.0 == -0.0 and a value one bit away has other
    /// text of the same length, both of which a cache keyed on `==` or on a tolerance would
    /// write from the stale text.
    #[test]
    fn a_cell_never_writes_the_text_of_its_last_value_for_another() {
        let x = -0.15661621133246262f64;
        let next = f64::from_bits(x.to_bits() + 1);
        assert_eq!(plain(next).len(), plain(x).len());
        assert_eq!(
            through_a_cell(&[x, next, next, x]),
            [plain(x), plain(next), plain(next), plain(x)]
        );
        assert_eq!(through_a_cell(&[0.0, -0.0]), ["0", "-0"]);
        assert_eq!(through_a_cell(&[0.1, 0.2, 0.1]), ["0.1", "0.2", "0.1"]);
    }

    /// Whole rows: the text of a trace whose columns repeat and change at random, with plain
    /// mode and sliding rows, is the plain text of each row, across blocks.
    #[test]
    fn rows_are_written_as_their_plain_text() {
        let model = hexa_core::load(
            "automaton a\nvar x: real = 0\nvar p: vec2 = [0, 0]\nvar on: bool = false\n\
             behaviour one { der x = 1 }\nbehaviour two { der x = -1 }\ninitial one\n",
            &[],
            hexa_core::ports::PortTable::none(),
        )
        .model
        .unwrap();
        let plant: Vec<String> = (0..5).map(|i| format!("c{i}")).collect();
        let mut text = Text::new(&model, 0.01, plant);
        let width = 9;
        assert_eq!(text.header().len(), 2 + width);
        let kinds = kinds();
        let mut z = 0x9E37_79B9_7F4A_7C15u64;
        let mut last = vec![0.0; width];
        let mut out = Vec::new();
        let mut expect = text.header().join(",") + "\n";
        for block in 0..20 {
            let mut rows = Rows {
                width,
                capacity: 16,
                t_s: Vec::new(),
                modes: Vec::new(),
                values: Vec::new(),
            };
            for r in 0..16 {
                let k = block * 16 + r;
                let mut values = last.clone();
                for v in &mut values {
                    z ^= z << 13;
                    z ^= z >> 7;
                    z ^= z << 17;
                    // Most columns keep their value; the others take any kind.
                    if z.is_multiple_of(3) {
                        *v = kinds[(z >> 8) as usize % kinds.len()];
                    }
                }
                let mode = match k % 5 {
                    4 => (BehaviourId(1), Some(BehaviourId(0))),
                    3 => (BehaviourId(1), None),
                    _ => (BehaviourId(0), None),
                };
                let t_s = k as f64 * 0.01;
                rows.push(t_s, mode, &values);
                let name = |b: BehaviourId| ["one", "two"][b.index()];
                let mode = match mode.1 {
                    None => name(mode.0).to_string(),
                    Some(b) => format!("{}|{}", name(mode.0), name(b)),
                };
                let mut t = Vec::new();
                assert!(Grid::new(0.01).unwrap().write(k as u64, &mut t));
                let t = String::from_utf8(t).unwrap();
                let values: Vec<String> = values.iter().map(|&x| plain(x)).collect();
                expect += &format!("{t},{mode},{}\n", values.join(","));
                last = values_of(&rows, r);
            }
            text.write(&rows, &mut out);
        }
        assert_eq!(String::from_utf8(out).unwrap(), expect);
    }

    fn values_of(rows: &Rows, i: usize) -> Vec<f64> {
        rows.values[i * rows.width..(i + 1) * rows.width].to_vec()
    }

    #[test]
    fn grid_times_are_the_decimal_product_of_the_index_and_dt() {
        assert_eq!(grid(0.01, 357), "3.57");
        assert_eq!(grid(0.01, 0), "0");
        assert_eq!(grid(0.01, 100), "1");
        assert_eq!(grid(0.1, 3), "0.3");
        assert_eq!(grid(0.05, 7), "0.35");
        assert_eq!(grid(2.0, 21), "42");
        assert_eq!(grid(1e-3, 1_234_567), "1234.567");
        assert_eq!(grid(1e-4, 3), "0.0003");
        // Tiny or long values fall back to the f64 (the caller writes it).
        let g = Grid::new(1e-9).unwrap();
        assert!(!g.write(1, &mut Vec::new()));
        assert_eq!(g.index(3.0 * 1e-9), Some(3));
        // Between grid points, no index.
        assert_eq!(Grid::new(0.01).unwrap().index(0.015), None);
        assert_eq!(Grid::new(0.01).unwrap().index(357.0 * 0.01), Some(357));
    }
}
