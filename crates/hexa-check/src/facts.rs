//! Facts: what the comparisons a state has passed say about the values computed from it.
//!
//! A comparison the machine gets past has finite operands (it traps on any other), and on the
//! path past it its truth is known: `norm(e) < 0.01` false says `norm(e) ≥ 0.01` there. The
//! same expression of the state has the same machine value in every program (the ops are the
//! same functions of the same inputs), so a fact learnt in one program holds in another: the
//! flow domain of a behaviour (none of its guards holds) tells its flows that `norm(e_ga)` is at
//! least `arrive`, and the guard `on_boundary and blocked` tells the comparison in `blocked`
//! that `norm(e_oa)` is near `d_o`. Values are identified by *value numbers*: a state slot is
//! its own number, and an op's result is numbered by what it computes (its kind and
//! immediates) and the numbers of what it reads, whatever slots hold them.
//!
//! With facts, an interval evaluation narrows each value with a fact to the fact (and drops
//! its undefinedness: a value that passed a comparison is finite); an empty intersection says
//! that no point of the box takes that path. Used where a program may trap: a trap that only
//! the undefined value of a compared expression made possible is refuted where the facts of
//! the domain and of the path to it exclude it.

use hexa_core::interp::{self, Cmp, Hooks, Val};
use hexa_core::interval::{next_down, next_up, Interval, Tri};
use hexa_core::ir::Code;
use hexa_core::ops::{Cmp as Order, Comparison, Form, Key, Op, Operand, Relation, Slot};
use std::cell::RefCell;
use std::collections::HashMap;

/// A value number: what a slot holds, as an expression of the state.
pub type Vn = u32;

/// What a value number stands for: an op's kind and immediates, the numbers of what it
/// reads, and which component of its result.
type Expr = (Key, Vec<Vn>, u8);

/// The value numbers of every program the checker evaluates with facts, interned once per
/// analysis.
pub struct Numbering {
    state_len: u32,
    table: RefCell<HashMap<Expr, Vn>>,
    /// Per number above the state's, the state slots it is computed from, as a bit set (for
    /// `depends`): a number reads only numbers made before it, so the set is made with it.
    reads: RefCell<Vec<Vec<u64>>>,
}

/// A program's numbers: per op, the numbers of what it writes (for `wrote`), and per op, the
/// numbers of the slots it compares (for the facts its truth gives).
pub struct Numbers {
    state_len: u32,
    written: Vec<Option<(Slot, u8, [Vn; 2])>>,
    compared: Vec<Option<(Option<Vn>, Option<Vn>)>>,
    /// Per op: a comparison without tolerance (`x < y`, not `x < y` within a band), so that
    /// operands of one value decide it.
    untolerant: Vec<bool>,
    /// The state slots the program writes, with the numbers they hold at its end.
    pub out: Vec<(Slot, Vn)>,
}

impl Numbering {
    pub fn new(state_len: usize) -> Numbering {
        Numbering {
            state_len: state_len as u32,
            table: RefCell::default(),
            reads: RefCell::default(),
        }
    }

    fn intern(&self, key: Expr) -> Vn {
        let mut t = self.table.borrow_mut();
        let next = self.state_len + t.len() as u32;
        let operands = key.1.clone();
        let v = *t.entry(key).or_insert(next);
        if v == next {
            let mut reads = self.reads.borrow_mut();
            let mut set = vec![0u64; (self.state_len as usize).div_ceil(64)];
            for r in operands {
                if r < self.state_len {
                    set[(r / 64) as usize] |= 1 << (r % 64);
                } else if let Some(of) = reads.get((r - self.state_len) as usize) {
                    for (w, o) in set.iter_mut().zip(of) {
                        *w |= o;
                    }
                } else {
                    // Not made here: taken to read every slot.
                    set.iter_mut().for_each(|w| *w = !0);
                }
            }
            reads.push(set);
        }
        v
    }

    /// Whether the value numbered `v` is computed from a state slot marked in `slots`.
    pub fn depends(&self, v: Vn, slots: &[bool]) -> bool {
        let marked = |s: usize| slots.get(s).copied().unwrap_or(true);
        if v < self.state_len {
            return marked(v as usize);
        }
        let reads = self.reads.borrow();
        let Some(set) = reads.get((v - self.state_len) as usize) else {
            return true;
        };
        set.iter().enumerate().any(|(i, &w)| {
            let mut w = w;
            while w != 0 {
                if marked(64 * i + w.trailing_zeros() as usize) {
                    return true;
                }
                w &= w - 1;
            }
            false
        })
    }

    /// Numbers the arithmetic of `code`. Arithmetic runs before the first jump (`ir::Code`),
    /// so each op's operands hold the same values on every path; a slot written after a jump
    /// (a boolean, a constant) has no number.
    pub fn number(&self, code: &Code) -> Numbers {
        let mut cur: HashMap<Slot, Vn> = HashMap::new();
        let mut jumped = false;
        let n = code.ops().len();
        let mut written = vec![None; n];
        let mut compared = vec![None; n];
        let mut untolerant = vec![false; n];
        let vn = |cur: &HashMap<Slot, Vn>, s: Slot| -> Option<Vn> {
            if s < self.state_len {
                Some(cur.get(&s).copied().unwrap_or(s))
            } else {
                cur.get(&s).copied()
            }
        };
        for (pc, op) in code.ops().iter().enumerate() {
            if let Some(c) = op.comparison() {
                // A constant operand has no number: what is learnt is of the other.
                compared[pc] = Some((vn(&cur, c.a), c.b.slot().and_then(|b| vn(&cur, b))));
                untolerant[pc] = matches!(c.relation, Relation::Order(_, tol) if tol == 0.0);
            }
            if op.target().is_some() {
                jumped = true;
            }
            let Some((d, w)) = op.writes() else { continue };
            // A copy holds what it copies: the same number.
            let copied = match *op {
                Op::Copy(_, a) if !jumped => vn(&cur, a).map(|v| [v, v]),
                _ => None,
            };
            let number = if copied.is_some() {
                copied
            } else if !jumped && (op.is_total() || matches!(op, Op::Const(..))) {
                let reads: Option<Vec<Vn>> = op
                    .reads()
                    .iter()
                    .flat_map(|(s, w)| (s..s + w as u32).map(|k| vn(&cur, k)))
                    .collect();
                reads.map(|r| {
                    let key = op.key().without_slots();
                    [self.intern((key, r.clone(), 0)), self.intern((key, r, 1))]
                })
            } else {
                None
            };
            for k in 0..w as u32 {
                match number {
                    Some(v) => cur.insert(d + k, v[k as usize]),
                    None => cur.remove(&(d + k)),
                };
            }
            if op.is_total() {
                written[pc] = number.map(|v| (d, w, v));
            }
        }
        let mut out: Vec<(Slot, Vn)> = cur
            .iter()
            .filter(|&(&s, _)| s < self.state_len)
            .map(|(&s, &v)| (s, v))
            .collect();
        out.sort_unstable();
        Numbers {
            state_len: self.state_len,
            written,
            compared,
            untolerant,
            out,
        }
    }
}

/// Known enclosures of values, by number.
#[derive(Debug, Clone, Default)]
pub struct Facts {
    known: Vec<(Vn, Interval)>,
    /// State slots known to hold the value of an expression (an entry value right after the
    /// jump that captured it): the slot's number stands for the expression's.
    same: Vec<(Vn, Vn)>,
    /// Some fact contradicts another: no point takes this path.
    pub empty: bool,
    /// Strict orders give closed bounds only (`x < y` as `x ≤ y`), not the float's step
    /// between machine values: for a bound on how far a value is from a surface, which a
    /// flow in exact arithmetic crosses (`zeno`'s hysteresis gap), not one machine state's
    /// truths (two guards at one state).
    pub loose: bool,
}

/// The finite numbers.
fn finite() -> Interval {
    Interval::new(-f64::MAX, f64::MAX)
}

impl Facts {
    /// No facts, and `loose` (see the field).
    pub fn loose() -> Facts {
        Facts {
            loose: true,
            ..Facts::default()
        }
    }

    /// The number `v` stands for.
    fn canon(&self, v: Vn) -> Vn {
        self.same
            .iter()
            .find(|(s, _)| *s == v)
            .map_or(v, |&(_, e)| e)
    }

    /// What is still known after a jump that writes the state slots marked in `written` (its
    /// resets, `dwell`, the entry values): the facts of values computed without them, and that
    /// each entry slot holds the value of the expression it captured (`captured`, numbered
    /// over the state after the jump).
    pub fn after_jump(&mut self, numbering: &Numbering, written: &[bool], captured: &[(Slot, Vn)]) {
        if self.empty {
            return;
        }
        let canon: Vec<(Vn, Interval)> = self
            .known
            .iter()
            .map(|&(v, i)| (self.canon(v), i))
            .collect();
        self.same.clear();
        self.known = canon
            .into_iter()
            .filter(|&(v, _)| !numbering.depends(v, written))
            .collect();
        // An expression that reads an entry slot is not taken (it could be circular).
        let mut entries = vec![false; written.len()];
        for &(s, _) in captured {
            if let Some(m) = entries.get_mut(s as usize) {
                *m = true;
            }
        }
        for &(s, e) in captured {
            if e != s && !numbering.depends(e, &entries) {
                self.same.push((s, e));
            }
        }
    }

    fn add(&mut self, v: Option<Vn>, i: Interval) {
        let Some(v) = v else { return };
        let v = self.canon(v);
        let i = match i.meet(finite()) {
            Some(i) => Interval::new(i.lo, i.hi),
            None => {
                self.empty = true;
                return;
            }
        };
        match self.known.iter_mut().find(|(k, _)| *k == v) {
            Some((_, old)) => match old.meet(i) {
                Some(m) => *old = Interval::new(m.lo, m.hi),
                None => self.empty = true,
            },
            None => self.known.push((v, i)),
        }
    }

    fn get(&self, v: Vn) -> Option<Interval> {
        let v = self.canon(v);
        self.known.iter().find(|(k, _)| *k == v).map(|(_, i)| *i)
    }

    /// Whether the two operands are known to hold one value.
    fn one_value(&self, (x, y): (Option<Vn>, Option<Vn>)) -> bool {
        matches!((x, y), (Some(x), Some(y)) if self.canon(x) == self.canon(y))
    }

    pub fn is_empty(&self) -> bool {
        self.known.is_empty() && self.same.is_empty() && !self.empty
    }

    /// What `x cmp y` (relaxed by `tol`) having the truth `holds` says of x and y, whose
    /// enclosures are given; and that both are finite.
    fn compared(
        &mut self,
        (vx, vy): (Option<Vn>, Option<Vn>),
        x: Interval,
        y: Interval,
        cmp: Order,
        tol: f64,
        holds: bool,
    ) {
        // The machine compares with y ± tol rounded; y itself where tol is 0.
        let t = Interval::point(tol);
        let shift = |y: Interval, t: Interval| if tol == 0.0 { y } else { y.add(t) };
        // A strict order between machine values (floats) leaves a float's step between them:
        // x < y ≤ hi gives x ≤ the float below hi (`x < 0.5` true, then `x < 0.5` false at
        // the same state is empty). For y, whose bound comes from x − tol, only where the
        // comparison is exact (tol = 0). Not in `loose` facts.
        let strict = !self.loose
            && matches!(
                (cmp, holds),
                (Order::Lt | Order::Gt, true) | (Order::Le | Order::Ge, false)
            );
        let y_strict = strict && tol == 0.0;
        let up = |i: Interval, strict: bool| {
            let hi = if strict && i.hi > -f64::MAX {
                next_down(i.hi)
            } else {
                i.hi
            };
            Interval::new(-f64::MAX, hi)
        };
        let down = |i: Interval, strict: bool| {
            let lo = if strict && i.lo < f64::MAX {
                next_up(i.lo)
            } else {
                i.lo
            };
            Interval::new(lo, f64::MAX)
        };
        let all = finite();
        // x below y + tol (x ≤ (y + tol).hi, y ≥ (x − tol).lo), or x above y − tol.
        let (fx, fy) = match (cmp, holds) {
            (Order::Lt | Order::Le, true) | (Order::Gt | Order::Ge, false) => {
                let tt = if matches!(cmp, Order::Lt | Order::Le) {
                    t
                } else {
                    t.neg()
                };
                (up(shift(y, tt), strict), down(shift(x, tt.neg()), y_strict))
            }
            (Order::Gt | Order::Ge, true) | (Order::Lt | Order::Le, false) => {
                let tt = if matches!(cmp, Order::Gt | Order::Ge) {
                    t.neg()
                } else {
                    t
                };
                (down(shift(y, tt), strict), up(shift(x, tt.neg()), y_strict))
            }
            (Order::Eq, true) | (Order::Ne, false) => (y, x),
            _ => (all, all),
        };
        self.add(vx, fx);
        self.add(vy, fy);
    }

    fn within(
        &mut self,
        (vx, vy): (Option<Vn>, Option<Vn>),
        x: Interval,
        y: Interval,
        w: Interval,
        holds: bool,
    ) {
        if holds && !w.maybe_nonfinite() {
            let band = Interval::new(-w.hi, w.hi);
            self.add(vx, y.add(band));
            self.add(vy, x.add(band));
        } else {
            self.add(vx, finite());
            self.add(vy, finite());
        }
    }

    /// What the surface function of the comparison at `pc` lying in `[lo, hi]` says of its
    /// first operand x (for `x − (y + tol)`: x within y + tol + [lo, hi]; for `|x − y| − w`:
    /// x within y ± (w + hi)), the operands read off `f`.
    pub fn learn_near(
        &mut self,
        code: &Code,
        nums: &Numbers,
        pc: usize,
        f: &[Interval],
        lo: f64,
        hi: f64,
    ) {
        let Some((vx, _)) = nums.compared[pc] else {
            return;
        };
        let band = Interval::new(lo, hi);
        let Some(c) = code.ops()[pc].comparison() else {
            return;
        };
        let y = operand(c.b, f);
        match c.relation {
            Relation::Order(cmp, tol) => {
                let t = Interval::point(tol);
                match cmp {
                    Order::Lt | Order::Le => self.add(vx, y.add(t).add(band)),
                    // s = (y − tol) − x: x = (y − tol) − s.
                    Order::Gt | Order::Ge => self.add(vx, y.sub(t).sub(band)),
                    Order::Eq | Order::Ne => self.add(vx, y.add(band)),
                }
            }
            Relation::Within(w) => {
                let w = operand(w, f);
                if !w.maybe_nonfinite() {
                    let r = w.add(Interval::point(hi)).hi.max(0.0);
                    self.add(vx, y.add(Interval::new(-r, r)));
                }
            }
        }
    }

    /// The facts the comparison at `pc` of a program gives when its truth is `holds`, its
    /// operands read off `f` (the frame after the program's arithmetic).
    pub fn learn(&mut self, code: &Code, nums: &Numbers, pc: usize, f: &[Interval], holds: bool) {
        let Some(vns) = nums.compared[pc] else { return };
        let Some(c) = code.ops()[pc].comparison() else {
            return;
        };
        let (x, y) = (f[c.a as usize], operand(c.b, f));
        match c.relation {
            Relation::Order(cmp, tol) => self.compared(vns, x, y, cmp, tol, holds),
            Relation::Within(w) => self.within(vns, x, y, operand(w, f), holds),
        }
    }
}

/// An operand's enclosure on the frame `f`.
fn operand(o: Operand, f: &[Interval]) -> Interval {
    o.value(|s| f[s as usize])
}

/// Whether `op` writes `slot` (among the slots it writes).
fn writes_slot(op: &Op, slot: Slot) -> bool {
    op.writes()
        .is_some_and(|(d, n)| d <= slot && slot < d + n as u32)
}

/// The last op before `at` that writes `slot`.
pub fn last_writer(code: &Code, slot: Slot, at: usize) -> Option<usize> {
    (0..at).rev().find(|&i| writes_slot(&code.ops()[i], slot))
}

/// Whether `op` jumps past op `w` to at most op `at`.
fn jumps_past(op: &Op, w: usize, at: usize) -> bool {
    op.target()
        .is_some_and(|t| t as usize > w && t as usize <= at)
}

/// The jumps before op `w` that land after it, up to `at`: the paths to `at` that skip `w`.
pub fn skips(code: &Code, w: usize, at: usize) -> impl Iterator<Item = (usize, &Op)> {
    (code.ops()[..w].iter().enumerate()).filter(move |(_, op)| jumps_past(op, w, at))
}

/// Whether every path to op `at` runs op `w` (no jump skips it).
pub fn on_every_path(code: &Code, w: usize, at: usize) -> bool {
    !code.ops()[..w].iter().any(|op| jumps_past(op, w, at))
}

/// Whether the operands of the op at `c` still hold their values at the program's end.
pub fn reads_kept(code: &Code, c: usize) -> bool {
    let ops = code.ops();
    let reads = ops[c].reads();
    !ops[c + 1..]
        .iter()
        .filter_map(|op| op.writes())
        .any(|(d, w)| {
            reads
                .iter()
                .any(|(s, v)| d < s + v as u32 && s < d + w as u32)
        })
}

/// The ops before `at` that write `slot`'s value there, found backwards: the last writer, if
/// every path to `at` that skips it leaves `slot` with the other truth than `holds` (a
/// short-circuit jump on `slot` itself), or is not taken anywhere on the box (its condition's
/// truth there is known, from `f`, the frame after the program), so that where `slot` is
/// `holds` the writer ran.
fn writer_for(code: &Code, f: &[Interval], slot: Slot, at: usize, holds: bool) -> Option<usize> {
    let w = last_writer(code, slot, at)?;
    for (j, op) in skips(code, w, at) {
        // A jump not taken anywhere on the box skips nothing.
        let taken = match *op {
            Op::JumpIfFalse(c, _) => known_at(code, f, c, j, 0) != Tri::True,
            Op::JumpIfTrue(c, _) => known_at(code, f, c, j, 0) != Tri::False,
            _ => true,
        };
        if !taken {
            continue;
        }
        let excluded = match *op {
            Op::JumpIfFalse(c, _) => c == slot && holds,
            Op::JumpIfTrue(c, _) => c == slot && !holds,
            _ => false,
        };
        // Nothing may write the slot between the jump and its target on the skipping path.
        let quiet = !code.ops()[j + 1..w].iter().any(|o| writes_slot(o, slot));
        if !(excluded && quiet) {
            return None;
        }
    }
    Some(w)
}

/// Where `slot` at `at` is the result of `slot and c` (for `holds` false) or `slot or c` (for
/// `holds` true) whose left side may have short-circuited past it: the `And`/`Or` op and `c`,
/// when the only jump that skips the op is the short circuit on `slot` itself and nothing
/// writes `slot` between the two. On both paths the left side had the truth `holds` or `c` had.
fn short_circuit(code: &Code, slot: Slot, at: usize, holds: bool) -> Option<(usize, Slot)> {
    let ops = code.ops();
    let w = last_writer(code, slot, at)?;
    let c = match ops[w] {
        Op::And(d, a, c) | Op::AndT(d, a, c) if !holds && d == slot && a == slot => c,
        Op::Or(d, a, c) | Op::OrT(d, a, c) if holds && d == slot && a == slot => c,
        _ => return None,
    };
    let mut skipping = skips(code, w, at);
    let (j, jump) = skipping.next()?;
    let short = match *jump {
        Op::JumpIfFalse(d, _) => d == slot && !holds,
        Op::JumpIfTrue(d, _) => d == slot && holds,
        _ => false,
    };
    let quiet = !ops[j + 1..w].iter().any(|o| writes_slot(o, slot));
    (short && quiet && skipping.next().is_none()).then_some((w, c))
}

/// The truth over the box of the boolean `slot` as op `at` reads it, where the frame after the
/// program (`f`) still shows it: the value its last writer before `at` gave, when every path to
/// `at` runs that writer and nothing writes the value it holds after it (through copies).
/// Unknown otherwise.
fn known_at(code: &Code, f: &[Interval], slot: Slot, at: usize, depth: u32) -> Tri {
    let Some(w) = last_writer(code, slot, at) else {
        return Tri::Unknown;
    };
    if !on_every_path(code, w, at) || depth > 32 {
        return Tri::Unknown;
    }
    match code.ops()[w] {
        Op::Copy(_, a) => known_at(code, f, a, w, depth + 1),
        _ if last_writer(code, slot, code.ops().len()) == Some(w) => f[slot as usize].truth(),
        _ => Tri::Unknown,
    }
}

impl Prepared<'_> {
    /// The facts that the boolean `slot` having the truth `holds` at op `at` gives, through
    /// the copies, `not`, `and` (true) and `or` (false) that made it, down to comparisons;
    /// `f` is the frame after the program. The same through the deferred booleans of shared
    /// names: a value the program used passed its `CheckTrap`, so no comparison it took its
    /// truth from would have trapped.
    fn learn_truth(&self, facts: &mut Facts, f: &[Interval], slot: Slot, at: usize, holds: bool) {
        // Depth first, the left operand first; each (slot, op, truth) once: the deferred
        // booleans of shared names are a graph, not a tree.
        let mut todo = vec![(slot, at, holds, 0u32)];
        let mut seen = std::collections::HashSet::new();
        while let Some((slot, at, holds, depth)) = todo.pop() {
            if depth > 32 || !seen.insert((slot, at, holds)) {
                continue;
            }
            let Some(w) = writer_for(self.code, f, slot, at, holds) else {
                // `a and c` false where c is true on the box, whether or not `a` short-circuited:
                // `a` is false on both paths (`or` the same with the truths swapped).
                if let Some((w, c)) = short_circuit(self.code, slot, at, holds) {
                    if known_at(self.code, f, c, w, 0) == Tri::from_bool(!holds) {
                        todo.push((slot, w, holds, depth + 1));
                    }
                }
                continue;
            };
            let op = self.code.ops()[w];
            // A comparison that writes the truth (a value, or a deferred boolean's).
            if op.comparison().is_some() {
                if reads_kept(self.code, w) {
                    facts.learn(self.code, &self.nums, w, f, holds);
                }
                continue;
            }
            let mut then = |a: Slot, t: bool| todo.push((a, w, t, depth + 1));
            match op {
                Op::Copy(_, a) | Op::Lift(_, a) | Op::AfterTrap(_, _, a) => then(a, holds),
                Op::Not(_, a) | Op::NotT(_, a) => then(a, !holds),
                Op::And(_, a, c) | Op::AndT(_, a, c) if holds => {
                    then(c, true);
                    then(a, true);
                }
                Op::Or(_, a, c) | Op::OrT(_, a, c) if !holds => {
                    then(c, false);
                    then(a, false);
                }
                // `a and c` false where one side is true on the box: the other is false; `or`
                // the same with the truths swapped.
                Op::And(_, a, c) | Op::AndT(_, a, c) | Op::Or(_, a, c) | Op::OrT(_, a, c) => {
                    let other = !holds;
                    if known_at(self.code, f, a, w, 0) == Tri::from_bool(other) {
                        then(c, holds);
                    }
                    if known_at(self.code, f, c, w, 0) == Tri::from_bool(other) {
                        then(a, holds);
                    }
                }
                Op::Const(_, v) if hexa_core::ops::truth(v) != holds => facts.empty = true,
                // Anything else (arithmetic, a choice of `if`) says nothing of its truth here.
                _ => {}
            }
        }
    }
}

/// Interval evaluation under facts: every arithmetic result with a fact is narrowed to it;
/// otherwise as `Proving`, noting every op that may trap.
pub struct Under<'a> {
    facts: &'a Facts,
    nums: &'a Numbers,
    /// Some value left the facts' range: no point of the box takes this path.
    pub empty: bool,
    /// The ops that may trap, in order.
    pub traps: Vec<usize>,
    /// When set, each comparison met: its op index, its surface function under the facts and
    /// its truth.
    pub seen: Option<Vec<(usize, Interval, Tri)>>,
    /// Every comparison is reached: each is noted as it decides, and then taken as
    /// undecided, so that the run goes down every path (a gap of a comparison that a
    /// short circuit skips at entry, `zeno`'s hysteresis bound).
    pub reach_all: bool,
}

impl<'a> Under<'a> {
    pub fn new(facts: &'a Facts, nums: &'a Numbers) -> Under<'a> {
        Under {
            facts,
            nums,
            empty: facts.empty,
            traps: Vec::new(),
            seen: None,
            reach_all: false,
        }
    }

    /// Runs `ops` (a program's, or its first ops) on `f` under the facts, the state slots
    /// (their own value numbers) narrowed first.
    pub fn run(&mut self, ops: &[Op], f: &mut [Interval]) {
        let aliased = self
            .facts
            .same
            .iter()
            .filter_map(|&(s, e)| Some((s, self.facts.get(e)?)));
        let own = self.facts.known.iter().copied();
        for (v, i) in own.chain(aliased) {
            if v < self.nums.state_len {
                let slot = &mut f[v as usize];
                match slot.meet(i) {
                    Some(m) => *slot = Interval::new(m.lo, m.hi),
                    None => self.empty = true,
                }
            }
        }
        let _ = interp::run(ops, f, self);
    }
}

impl Under<'_> {
    /// The surface of the comparison at `pc`: exactly 0 where its operands are known to hold
    /// one value and it has no tolerance (`x < x` is false, `x <= x` true), else `s`.
    fn surface(&self, pc: usize, s: Interval) -> Interval {
        let same = self.nums.untolerant.get(pc).copied().unwrap_or(false)
            && self.nums.compared[pc].is_some_and(|vs| self.facts.one_value(vs));
        if same {
            Interval::point(0.0)
        } else {
            s
        }
    }
}

impl Hooks<Interval> for Under<'_> {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: Interval, _: f64) -> Tri {
        let s = self.surface(pc, s);
        let t = cmp.on_interval(s);
        if let Some(seen) = &mut self.seen {
            seen.push((pc, s, t));
        }
        if self.reach_all {
            Tri::Unknown
        } else {
            t
        }
    }
    fn trap(&mut self, pc: usize, _: u32) -> bool {
        self.traps.push(pc);
        true
    }
    fn wrote(&mut self, pc: usize, f: &mut [Interval]) {
        let Some((d, w, vs)) = self.nums.written[pc] else {
            return;
        };
        for k in 0..w as usize {
            let Some(fact) = self.facts.get(vs[k]) else {
                continue;
            };
            let slot = &mut f[d as usize + k];
            match slot.meet(fact) {
                // Passed a comparison: finite, so not undefined.
                Some(m) => *slot = Interval::new(m.lo, m.hi),
                None => self.empty = true,
            }
        }
    }
}

/// Under facts in interval dual numbers: the value narrowed, the derivative as it is.
impl Hooks<hexa_core::interp::Dual<Interval>> for Under<'_> {
    fn decide(&mut self, pc: usize, cmp: Cmp, s: hexa_core::interp::Dual<Interval>, _: f64) -> Tri {
        cmp.on_interval(self.surface(pc, s.v))
    }
    fn trap(&mut self, pc: usize, _: u32) -> bool {
        self.traps.push(pc);
        true
    }
    fn wrote(&mut self, pc: usize, f: &mut [hexa_core::interp::Dual<Interval>]) {
        let Some((d, w, vs)) = self.nums.written[pc] else {
            return;
        };
        for k in 0..w as usize {
            let Some(fact) = self.facts.get(vs[k]) else {
                continue;
            };
            let slot = &mut f[d as usize + k].v;
            match slot.meet(fact) {
                Some(m) => *slot = Interval::new(m.lo, m.hi),
                None => self.empty = true,
            }
        }
    }
}

/// The conditions known on every path to each op of a program: (the comparison's index, its
/// truth), as nodes of a tree. A node adds one condition to its parent's; each comparison's two
/// outcomes are made once (compiled code jumps only forward, so every edge into an op is seen
/// before the op), so the conditions that two paths share are those of their deepest common
/// ancestor, and meeting two paths costs O(log depth), not the length of their lists (a fan of
/// k guards in one behaviour had k² of them).
pub struct Paths {
    /// Per node: its condition (the root's is unused), its depth, and its 2^j-th ancestors.
    cond: Vec<(usize, bool)>,
    depth: Vec<u32>,
    up: Vec<Vec<u32>>,
    /// Per op: the node of what holds there, `None` where no path reaches it.
    at: Vec<Option<u32>>,
}

impl Paths {
    fn new(levels: usize) -> Paths {
        Paths {
            cond: vec![(0, false)],
            depth: vec![0],
            up: vec![vec![0]; levels],
            at: Vec::new(),
        }
    }

    fn push(&mut self, parent: u32, cond: (usize, bool)) -> u32 {
        let id = self.cond.len() as u32;
        self.cond.push(cond);
        self.depth.push(self.depth[parent as usize] + 1);
        let mut a = parent;
        for j in 0..self.up.len() {
            self.up[j].push(a);
            a = self.up[j][a as usize];
        }
        id
    }

    /// The deepest common ancestor of nodes `a` and `b`.
    fn meet(&self, mut a: u32, mut b: u32) -> u32 {
        if self.depth[a as usize] < self.depth[b as usize] {
            std::mem::swap(&mut a, &mut b);
        }
        let rise = self.depth[a as usize] - self.depth[b as usize];
        for (j, up) in self.up.iter().enumerate() {
            if rise >> j & 1 == 1 {
                a = up[a as usize];
            }
        }
        if a == b {
            return a;
        }
        for up in self.up.iter().rev() {
            if up[a as usize] != up[b as usize] {
                a = up[a as usize];
                b = up[b as usize];
            }
        }
        self.up[0][a as usize]
    }

    /// The conditions on every path to op `pc`, in program order; `None` where no path reaches
    /// it.
    pub fn at(&self, pc: usize) -> Option<Vec<(usize, bool)>> {
        let mut node = (*self.at.get(pc)?)?;
        let mut out = Vec::with_capacity(self.depth[node as usize] as usize);
        while node != 0 {
            out.push(self.cond[node as usize]);
            node = self.up[0][node as usize];
        }
        out.reverse();
        Some(out)
    }
}

/// The conditions known on every path to each op of `code` ([`Paths`]): one pass in order,
/// since what holds at an op is what holds on every edge into it.
pub fn paths(code: &Code) -> Paths {
    let n = code.ops().len();
    let comparisons = (code.ops().iter())
        .filter(|op| op.comparison().is_some())
        .count();
    // Enough levels that 2^levels exceeds the deepest node (one per comparison outcome kept).
    let levels = (usize::BITS - (comparisons + 1).leading_zeros()) as usize;
    let mut t = Paths::new(levels.max(1));
    let mut at: Vec<Option<u32>> = vec![None; n + 1];
    at[0] = Some(0);
    fn meet(t: &Paths, slot: &mut Option<u32>, c: u32) {
        *slot = Some(match *slot {
            None => c,
            Some(old) => t.meet(old, c),
        });
    }
    for pc in 0..n {
        let Some(here) = at[pc] else { continue };
        let op = code.ops()[pc];
        if let Some(Comparison {
            form: Form::Branch(to),
            ..
        }) = op.comparison()
        {
            let yes = t.push(here, (pc, true));
            let no = t.push(here, (pc, false));
            meet(&t, &mut at[pc + 1], yes);
            meet(&t, &mut at[(to as usize).min(n)], no);
            continue;
        }
        match op {
            Op::Jump(to) => meet(&t, &mut at[(to as usize).min(n)], here),
            Op::JumpIfFalse(_, to) | Op::JumpIfTrue(_, to) => {
                meet(&t, &mut at[pc + 1], here);
                meet(&t, &mut at[(to as usize).min(n)], here);
            }
            _ => meet(&t, &mut at[pc + 1], here),
        }
    }
    at.truncate(n);
    t.at = at;
    t
}

/// A program with its value numbers and the conditions on the paths to each op.
pub struct Prepared<'c> {
    pub code: &'c Code,
    nums: Numbers,
    paths: Paths,
}

impl<'c> Prepared<'c> {
    pub fn new(numbering: &Numbering, code: &'c Code) -> Prepared<'c> {
        Prepared {
            code,
            nums: numbering.number(code),
            paths: paths(code),
        }
    }

    pub fn numbers(&self) -> &Numbers {
        &self.nums
    }

    /// The facts that the surface function at `pc` lies in `[lo, hi]` gives, the program run
    /// on `f`.
    pub fn learn_near_after(&self, facts: &mut Facts, f: &[Interval], pc: usize, lo: f64, hi: f64) {
        if reads_kept(self.code, pc) {
            facts.learn_near(self.code, &self.nums, pc, f, lo, hi);
        }
    }

    /// The facts the program's result `out` having the truth `holds` gives (`learn_truth`),
    /// `f` the frame after the program ran.
    pub fn learn_truth_after(&self, facts: &mut Facts, f: &[Interval], out: Slot, holds: bool) {
        self.learn_truth(facts, f, out, self.code.ops().len(), holds);
    }
}

/// Whether `code` may trap on the box frame `f` under the facts `given` (of the domain): an
/// interval run under those facts; each op where it may trap is looked at again with the facts
/// of the path to that op added (the comparisons passed on every path there). The site of the
/// first op that may still trap, if any.
pub fn may_trap(p: &Prepared, f: &[Interval], given: &Facts) -> Option<u32> {
    let (code, nums) = (p.code, &p.nums);
    let mut after = f.to_vec();
    let mut h = Under::new(given, nums);
    h.run(code.ops(), &mut after);
    if h.empty || h.traps.is_empty() {
        return None;
    }
    let traps = std::mem::take(&mut h.traps);
    let paths = &p.paths;
    for pc in traps {
        let op = code.ops()[pc];
        let site = op.site();
        let Some(conds) = paths.at(pc) else {
            return site;
        };
        let mut facts = given.clone();
        for (c, t) in conds {
            if reads_kept(p.code, c) {
                facts.learn(code, nums, c, &after, t);
            }
        }
        let mut again = f.to_vec();
        let mut h = Under::new(&facts, nums);
        h.run(&code.ops()[..pc], &mut again);
        if h.empty {
            continue;
        }
        if interp::may_trap(&op, &again) {
            return site;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn code(ops: Vec<Op>) -> Code {
        Code::new(ops, 0)
    }

    /// x in slot 0: `x > 0.5 and 0.5 / x > 0`, as the compiler lays it out (the division
    /// hoisted before the comparisons).
    fn guarded() -> Code {
        code(vec![
            Op::Const(1, 0.5),
            Op::Const(2, 0.0),
            Op::Div(3, 1, 0),
            Op::Branch(0, 1, Order::Gt, 0.0, 0, 5),
            Op::Compare(4, 3, 2, Order::Gt, 0.0, 1),
        ])
    }

    #[test]
    fn a_comparison_passed_on_the_path_clears_a_later_trap() {
        let numbering = Numbering::new(1);
        let c = guarded();
        let p = Prepared::new(&numbering, &c);
        let mut f = vec![Interval::point(0.0); 5];
        f[0] = Interval::new(-1.0, 1.0);
        // 0.5 / x is unbounded on the box, but only where x > 0.5 is it compared.
        assert_eq!(may_trap(&p, &f, &Facts::default()), None);
        // Without the condition the comparison may trap.
        let bare = code(vec![
            Op::Const(1, 0.5),
            Op::Const(2, 0.0),
            Op::Div(3, 1, 0),
            Op::Compare(4, 3, 2, Order::Gt, 0.0, 1),
        ]);
        let p = Prepared::new(&numbering, &bare);
        assert_eq!(may_trap(&p, &f, &Facts::default()), Some(1));
        assert_eq!(paths(&c).at(4), Some(vec![(3, true)]));
    }

    /// The conditions on every path to each op, as lists intersected at every meet: what
    /// `paths` computes, the slow way.
    fn paths_by_lists(code: &Code) -> Vec<Option<Vec<(usize, bool)>>> {
        let n = code.ops().len();
        let mut at: Vec<Option<Vec<(usize, bool)>>> = vec![None; n + 1];
        at[0] = Some(Vec::new());
        let meet = |slot: &mut Option<Vec<(usize, bool)>>, c: Vec<(usize, bool)>| match slot {
            None => *slot = Some(c),
            Some(old) => old.retain(|x| c.contains(x)),
        };
        for pc in 0..n {
            let Some(here) = at[pc].clone() else { continue };
            let with = |t: bool| [here.clone(), vec![(pc, t)]].concat();
            match code.ops()[pc] {
                Op::Branch(_, _, _, _, _, to) => {
                    meet(&mut at[pc + 1], with(true));
                    meet(&mut at[(to as usize).min(n)], with(false));
                }
                Op::Jump(to) => meet(&mut at[(to as usize).min(n)], here),
                _ => meet(&mut at[pc + 1], here),
            }
        }
        at.truncate(n);
        at
    }

    #[test]
    fn the_path_tree_meets_paths_as_their_lists_intersect() {
        // Random forward-jumping programs of branches, jumps and constants (a fixed generator):
        // at every op the tree gives the lists' intersection.
        let mut state: u64 = 0x9e3779b97f4a7c15;
        let mut next = |m: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % m as u64) as usize
        };
        for _ in 0..300 {
            let n = 1 + next(40);
            let ops: Vec<Op> = (0..n)
                .map(|pc| {
                    let to = (pc + 1 + next(n - pc)) as u32;
                    match next(4) {
                        0 | 1 => Op::Branch(0, 0, Order::Gt, 0.0, 0, to),
                        2 => Op::Jump(to),
                        _ => Op::Const(1, 0.0),
                    }
                })
                .collect();
            let c = code(ops);
            let (tree, lists) = (paths(&c), paths_by_lists(&c));
            for (pc, list) in lists.iter().enumerate() {
                assert_eq!(&tree.at(pc), list, "op {pc} of {:?}", c.ops());
            }
        }
    }

    #[test]
    fn a_fact_learnt_in_one_program_narrows_the_same_value_in_another() {
        let numbering = Numbering::new(1);
        // Guard `0.5 / x < 0.25` (false in the domain: 0.5 / x ≥ 0.25), then flows that
        // compute ln(0.5 / x - 0.25), checked.
        let guard = code(vec![
            Op::Const(1, 0.5),
            Op::Const(2, 0.25),
            Op::Div(3, 1, 0),
            Op::Compare(4, 3, 2, Order::Lt, 0.0, 0),
        ]);
        let flows = code(vec![
            Op::Const(7, 0.5),
            Op::Const(8, 0.25),
            Op::Div(5, 7, 0),
            Op::Sub(6, 5, 8),
            Op::Sqrt(9, 6),
            Op::CheckFinite(9, 1, 3),
        ]);
        let (pg, pf) = (
            Prepared::new(&numbering, &guard),
            Prepared::new(&numbering, &flows),
        );
        let mut f = vec![Interval::point(0.0); 10];
        f[0] = Interval::new(0.1, 4.0);
        assert_eq!(may_trap(&pf, &f, &Facts::default()), Some(3));
        let mut facts = Facts::default();
        let mut g = f.clone();
        interp::run(
            guard.ops(),
            &mut g,
            &mut super::super::space::Proving::default(),
        )
        .unwrap();
        pg.learn_truth_after(&mut facts, &g, 4, false);
        assert_eq!(may_trap(&pf, &f, &facts), None, "{facts:?}");
        // The opposite truth leaves no point where the value is both below and above.
        let mut none = facts.clone();
        pg.learn_truth_after(&mut none, &g, 4, true);
        assert!(none.empty || may_trap(&pf, &f, &none).is_none());
    }

    #[test]
    fn a_strict_order_leaves_a_floats_step_and_a_loose_fact_does_not() {
        // x in slot 0, compared with 0.5: `x < 0.5` true says x ≤ the float below 0.5, so
        // that `x < 0.5` false at the same state is empty; loose, x ≤ 0.5 only.
        let numbering = Numbering::new(1);
        let guard = code(vec![
            Op::Const(1, 0.5),
            Op::Compare(2, 0, 1, Order::Lt, 0.0, 0),
        ]);
        let p = Prepared::new(&numbering, &guard);
        let mut g = vec![Interval::point(0.0); 3];
        g[0] = Interval::new(0.0, 1.0);
        interp::run(
            guard.ops(),
            &mut g,
            &mut super::super::space::Proving::default(),
        )
        .unwrap();
        let below = next_down(0.5);
        let mut strict = Facts::default();
        p.learn_truth_after(&mut strict, &g, 2, true);
        assert_eq!(strict.get(0).map(|i| i.hi), Some(below), "{strict:?}");
        p.learn_truth_after(&mut strict, &g, 2, false);
        assert!(strict.empty, "{strict:?}");
        let mut loose = Facts::loose();
        p.learn_truth_after(&mut loose, &g, 2, true);
        assert_eq!(loose.get(0).map(|i| i.hi), Some(0.5), "{loose:?}");
        // `x <= 0.5` false: x above 0.5 by a step, strict; at least 0.5, loose.
        let mut above = Facts::default();
        let le = code(vec![
            Op::Const(1, 0.5),
            Op::Compare(2, 0, 1, Order::Le, 0.0, 0),
        ]);
        let p = Prepared::new(&numbering, &le);
        p.learn_truth_after(&mut above, &g, 2, false);
        assert_eq!(above.get(0).map(|i| i.lo), Some(next_up(0.5)), "{above:?}");
    }

    #[test]
    fn a_false_and_with_one_side_true_on_the_box_makes_the_other_false() {
        // x in slot 0, y in slot 1; `L and R` false where x < 0 holds on the whole box, laid
        // out as the compiler does (`d = L; if not d skip; d = d and R`): R false gives y < 0
        // whichever side x < 0 is on, and so does the same with `or` true and the truths
        // swapped (`x >= 0 or y >= 0` true).
        let numbering = Numbering::new(2);
        let lt = |d, a| Op::Compare(d, a, 2, Order::Lt, 0.0, 0);
        let ge = |d, a| Op::Compare(d, a, 2, Order::Ge, 0.0, 1);
        // (the two comparisons, `and` (else `or`))
        let layouts = [
            (vec![lt(3, 0), ge(4, 1)], true),
            (vec![ge(3, 1), lt(4, 0)], true),
            (vec![ge(3, 0), ge(4, 1)], false),
            (vec![ge(3, 1), ge(4, 0)], false),
        ];
        for (cmps, and) in layouts {
            // The result's truth: `and` false, `or` true.
            let holds = !and;
            let jump = if and {
                Op::JumpIfFalse(5, 7)
            } else {
                Op::JumpIfTrue(5, 7)
            };
            let join = if and {
                Op::And(5, 5, 4)
            } else {
                Op::Or(5, 5, 4)
            };
            let (l, r) = (cmps[0], cmps[1]);
            let c = code(vec![
                Op::Const(2, 0.0),
                l,
                Op::Copy(5, 3),
                jump,
                Op::Const(6, 0.0),
                r,
                join,
            ]);
            let p = Prepared::new(&numbering, &c);
            let mut f = vec![Interval::point(0.0); 7];
            // x < 0 (and x >= 0 false) on the box; y either side of 0.
            f[0] = Interval::new(-2.0, -1.0);
            f[1] = Interval::new(-2.0, 2.0);
            let eval = |f: &mut Vec<Interval>| {
                interp::run(c.ops(), f, &mut super::super::space::Proving::default()).unwrap()
            };
            eval(&mut f);
            let mut facts = Facts::default();
            p.learn_truth_after(&mut facts, &f, 5, holds);
            let y = facts.get(1).expect("a fact of y");
            if and {
                assert_eq!(y.hi, next_down(0.0), "{:?}: {facts:?}", c.ops());
            } else {
                assert_eq!(y.lo, 0.0, "{:?}: {facts:?}", c.ops());
            }
            // With y's side unknown and x's too, nothing is learnt of y.
            f[0] = Interval::new(-2.0, 2.0);
            eval(&mut f);
            let mut none = Facts::default();
            p.learn_truth_after(&mut none, &f, 5, holds);
            assert_eq!(none.get(1), None, "{:?}: {none:?}", c.ops());
        }
    }
}
