//! The built-in operations, defined once: the machine's op set as one table.
//!
//! Every op is one line of the table below: its name, its destination slot and width, the slots
//! it reads and their widths, its immediate operands, its jump target, its class, and, for
//! arithmetic, its semantics over any [`Domain`] (the `f64` instance of which is the definition:
//! `docs/semantics.md`) and where it is undefined ([`Partial`]); for a comparison, what it
//! compares ([`Comparison`]). From the table come the [`Op`] enum, the slots an op reads and
//! writes, its jump target and retargeting, its class ([`Op::is_total`], [`Op::is_comparison`]),
//! [`Op::undefined`] and [`Op::comparison`], the keys the compiler shares common subexpressions
//! by, the language's built-in functions ([`Func`], with their signatures) and [`Op::exec`], the
//! machine's `f64` step that `ir::vm` loops over and constant folding ([`fold`]) calls. The
//! checker's interpreter (`interp`) runs the same arithmetic in its domains through
//! [`Op::arith`], and every comparison through [`Comparison::surface`].
//!
//! Booleans are 0.0 and 1.0; a vec2 takes two consecutive slots (x, then y).

mod domain;

pub use domain::{turn, Domain};
pub use hexa_diag::{boolean, truth};

use hexa_syntax::ast::{BinaryOp, Type, UnaryOp};

/// A slot index into the frame.
pub type Slot = u32;

/// A trap site: an index into `ir::Compiled::sites`.
pub type Site = u32;

/// Why a run of code stopped early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trap {
    /// The expression that produced the non-finite value: what it is part of and the names it
    /// reads.
    pub site: Site,
    /// The site of the comparison or check that found it, for its span: `site` itself, but
    /// where a shared name's deferred comparison is decided at a use of the name
    /// ([`Op::CheckTrap`]), the comparison inside the name.
    pub at: Site,
}

impl Trap {
    /// A trap at `site` itself.
    #[inline(always)]
    pub fn new(site: Site) -> Trap {
        Trap { site, at: site }
    }
}

/// The trap slot of a deferred comparison that would have trapped at `site`: `site + 1` (0 is
/// "no trap"; a `u32` is exact in an `f64`).
#[inline(always)]
pub fn trap_code(site: Site) -> f64 {
    site as f64 + 1.0
}

/// The slots an op runs on in `f64`: [`Op::exec_in`] reads and writes a frame through this, so
/// the one definition of each op runs on a checked slice and on the machine's validated frame.
pub trait Frame {
    fn get(&self, s: Slot) -> f64;
    fn set(&mut self, s: Slot, v: f64);
}

/// A plain slice: every access is bounds-checked (a slot outside it panics).
impl Frame for [f64] {
    #[inline(always)]
    fn get(&self, s: Slot) -> f64 {
        self[s as usize]
    }

    #[inline(always)]
    fn set(&mut self, s: Slot, v: f64) {
        self[s as usize] = v;
    }
}

/// What an op is, for the compiler's scheduling and the checker.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Class {
    /// Total arithmetic: it never traps and reads no comparison result, so it may run before
    /// the jumps around it (the compiler hoists it and shares it across short circuits).
    Arith,
    /// A constant load or a copy.
    Load,
    /// `not`, `and`, `or` on boolean slots, and the choice of `if`.
    Logic,
    /// A comparison of reals (a value, or a fused compare-and-branch): the places a guard's
    /// surface can be. It traps on a non-finite operand.
    Compare,
    /// A jump.
    Jump,
    /// A finiteness check, or the check of a deferred trap.
    Check,
    /// The total form of a shared name's booleans (`ir`'s deferred lowering): a comparison that
    /// records the trap it would make instead of making it ([`Op::TryCompare`],
    /// [`Op::TryWithin`]), and `and`, `or`, `not` and `if` on such *deferred booleans*, a truth
    /// and a trap slot in two slots (the trap slot 0, or [`trap_code`] of the first comparison
    /// that would have trapped, in the language's order of evaluation with its short
    /// circuits). They never trap, so the compiler hoists them with the arithmetic; a
    /// [`Op::CheckTrap`] traps where the value decides.
    Deferred,
}

/// An ordering or equality test of two reals, relaxed by a tolerance for orderings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cmp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

/// The sign test of a comparison's *surface function* `s`: `a < b` is `s < 0` with
/// `s = a − b`, the fat `|a − b| < w` is `s < 0` with `s = |a − b| − w`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Test {
    /// true iff s < 0 (`<`, `>`, `within`).
    Neg,
    /// true iff s ≤ 0 (`<=`, `>=`).
    NonPos,
    /// true iff s = 0 (`==`).
    Zero,
    /// true iff s ≠ 0 (`!=`).
    NonZero,
}

impl Test {
    /// The truth for a real s.
    #[inline(always)]
    pub fn holds(self, s: f64) -> bool {
        match self {
            Test::Neg => s < 0.0,
            Test::NonPos => s <= 0.0,
            Test::Zero => s == 0.0,
            Test::NonZero => s != 0.0,
        }
    }
}

impl Cmp {
    /// The comparison's surface function and its sign test: `x < y + tol` is
    /// `x − (y + tol) < 0`, `x >= y − tol` is `(y − tol) − x <= 0`, `x == y` is `x − y = 0`
    /// (`tol` does not apply to `==` and `!=`). For finite operands the test of the rounded
    /// surface is exactly the comparison (a difference of floats is 0 only when they are equal).
    #[inline(always)]
    pub fn surface<V: Domain>(self, x: V, y: V, tol: V) -> (Test, V) {
        match self {
            Cmp::Lt => (Test::Neg, x.sub(y.add(tol))),
            Cmp::Le => (Test::NonPos, x.sub(y.add(tol))),
            Cmp::Gt => (Test::Neg, y.sub(tol).sub(x)),
            Cmp::Ge => (Test::NonPos, y.sub(tol).sub(x)),
            Cmp::Eq => (Test::Zero, x.sub(y)),
            Cmp::Ne => (Test::NonZero, x.sub(y)),
        }
    }

    /// Whether `x cmp y` (relaxed by `tol`) holds: `None` (a trap) when an operand is not finite.
    #[inline(always)]
    pub fn eval(self, x: f64, y: f64, tol: f64) -> Option<bool> {
        if x.is_finite() && y.is_finite() {
            Some(self.holds(x, self.bound(y, tol)))
        } else {
            None
        }
    }

    /// What `x` is compared with: `y` moved by `tol` (`y + tol` for `<` and `<=`, `y − tol` for
    /// `>` and `>=`, `y` for `==` and `!=`).
    #[inline(always)]
    pub fn bound(self, y: f64, tol: f64) -> f64 {
        match self {
            Cmp::Lt | Cmp::Le => y + tol,
            Cmp::Gt | Cmp::Ge => y - tol,
            Cmp::Eq | Cmp::Ne => y,
        }
    }

    /// [`Cmp::eval`] against a constant: whether `x cmp bound` holds, the bound from
    /// [`Cmp::bound`] of a finite `y`; `None` (a trap) when `x` is not finite.
    #[inline(always)]
    pub fn eval_bound(self, x: f64, bound: f64) -> Option<bool> {
        x.is_finite().then(|| self.holds(x, bound))
    }

    /// Whether `x cmp bound` holds, the bound from [`Cmp::bound`].
    #[inline(always)]
    pub fn holds(self, x: f64, bound: f64) -> bool {
        match self {
            Cmp::Lt => x < bound,
            Cmp::Le => x <= bound,
            Cmp::Gt => x > bound,
            Cmp::Ge => x >= bound,
            Cmp::Eq => x == bound,
            Cmp::Ne => x != bound,
        }
    }

    pub fn of(op: BinaryOp) -> Option<Cmp> {
        Some(match op {
            BinaryOp::Lt => Cmp::Lt,
            BinaryOp::Le => Cmp::Le,
            BinaryOp::Gt => Cmp::Gt,
            BinaryOp::Ge => Cmp::Ge,
            BinaryOp::Eq => Cmp::Eq,
            BinaryOp::Ne => Cmp::Ne,
            _ => return None,
        })
    }
}

/// The surface function of the fat comparison `|a − b| < w` (test [`Test::Neg`]).
#[inline(always)]
pub fn within_surface<V: Domain>(a: V, b: V, w: V) -> V {
    a.sub(b).abs().sub(w)
}

/// Whether `|a − b| < w`: `None` (a trap) when an operand is not finite.
#[inline(always)]
pub fn within(a: f64, b: f64, w: f64) -> Option<bool> {
    if a.is_finite() && b.is_finite() && w.is_finite() {
        Some(Test::Neg.holds(within_surface(a, b, w)))
    } else {
        None
    }
}

/// A comparison's second operand, or a band's half width: a slot, or a constant given as an
/// immediate (a fused branch's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Operand {
    Slot(Slot),
    Imm(f64),
}

impl Operand {
    /// Its value, a slot's read through `read`.
    #[inline(always)]
    pub fn value<V: Domain>(self, read: impl Fn(Slot) -> V) -> V {
        match self {
            Operand::Slot(s) => read(s),
            Operand::Imm(x) => V::konst(x),
        }
    }

    pub fn slot(self) -> Option<Slot> {
        match self {
            Operand::Slot(s) => Some(s),
            Operand::Imm(_) => None,
        }
    }
}

/// What a comparison tests of its operands `x` and `y`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Relation {
    /// `x cmp y`, relaxed by the tolerance (`Cmp::bound`).
    Order(Cmp, f64),
    /// `|x − y| < w` (`within`).
    Within(Operand),
}

/// What a comparison op does with the truth it finds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// Writes it to the slot (0 or 1); traps where an operand is not finite.
    Value(Slot),
    /// Goes on where it holds and jumps to the target where it does not; traps where an operand
    /// is not finite.
    Branch(u32),
    /// Writes the deferred boolean `[truth, trap]` to the slot and the next one, the trap slot
    /// set where an operand is not finite; traps nowhere (a shared name's comparison).
    Deferred(Slot),
}

/// A comparison of reals, as the table states it for every op that compares (a value, a fused
/// branch, a deferred comparison; [`Op::comparison`]): its operands, what it tests, what it does
/// with the truth, and its trap site. Its meaning in any domain is [`Comparison::surface`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// The first operand, `x`.
    pub a: Slot,
    /// The second operand, `y`.
    pub b: Operand,
    pub relation: Relation,
    pub form: Form,
    pub site: Site,
}

impl Comparison {
    /// The comparison's surface function and sign test (`Cmp::surface`, `within_surface`) over
    /// the operands as `read` gives the slots: one meaning of every form, in any domain.
    #[inline(always)]
    pub fn surface<V: Domain>(&self, read: impl Fn(Slot) -> V) -> Surface<V> {
        let (x, y) = (read(self.a), self.b.value(&read));
        match self.relation {
            Relation::Order(cmp, tol) => {
                let (test, s) = cmp.surface(x, y, V::konst(tol));
                Surface {
                    test,
                    s,
                    operands: [x, y, y],
                    n: 2,
                }
            }
            Relation::Within(w) => {
                let w = w.value(&read);
                Surface {
                    test: Test::Neg,
                    s: within_surface(x, y, w),
                    operands: [x, y, w],
                    n: 3,
                }
            }
        }
    }
}

/// A comparison's surface function `s` at its operands, with the sign test that is its truth.
#[derive(Debug, Clone, Copy)]
pub struct Surface<V> {
    pub test: Test,
    pub s: V,
    operands: [V; 3],
    n: usize,
}

impl<V> Surface<V> {
    /// The operands' values (`x`, `y`, and a band's `w`): where one is not finite the comparison
    /// has no truth (it traps, or records a deferred trap).
    pub fn operands(&self) -> &[V] {
        &self.operands[..self.n]
    }
}

/// One condition of where an arithmetic op is undefined ([`Op::undefined`]), on its operands'
/// slots (a vector's first).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Where {
    /// The real is 0 (or −0).
    Zero(Slot),
    /// The real is below 0.
    Negative(Slot),
    /// The real is 0 or below.
    NonPositive(Slot),
    /// The real is not an integer.
    Fraction(Slot),
    /// The vector is [0, 0].
    ZeroVec(Slot),
    /// The two vectors are equal.
    Equal(Slot, Slot),
    /// The first real is above the second.
    Above(Slot, Slot),
}

impl Where {
    /// Whether the condition holds of the operands in `f`.
    pub fn holds(self, f: &[f64]) -> bool {
        let r = |s: Slot| f[s as usize];
        match self {
            Where::Zero(x) => r(x) == 0.0,
            Where::Negative(x) => r(x) < 0.0,
            Where::NonPositive(x) => r(x) <= 0.0,
            Where::Fraction(x) => r(x).fract() != 0.0,
            Where::ZeroVec(v) => r(v) == 0.0 && r(v + 1) == 0.0,
            Where::Equal(a, b) => r(a) == r(b) && r(a + 1) == r(b + 1),
            Where::Above(a, b) => r(a) > r(b),
        }
    }
}

/// Where an arithmetic op is undefined for finite operands: its result (a component of it) is
/// NaN or infinite exactly where one of its cases holds, each case all of its conditions. A
/// total op has no case. Left out everywhere is overflow (a result, or a step inside an op,
/// beyond `f64::MAX` in magnitude, and what follows from it, such as ∞ − ∞ in `dot`): it is
/// no thin set, and interval evaluation shows it.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Partial {
    cases: [[Where; 2]; 2],
    lens: [u8; 2],
    n: u8,
}

impl std::fmt::Debug for Partial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.cases()).finish()
    }
}

impl Partial {
    pub const TOTAL: Partial = Partial {
        cases: [[Where::Zero(0); 2]; 2],
        lens: [0; 2],
        n: 0,
    };

    /// Undefined where any of `cases` holds (at most two, of at most two conditions each).
    fn any(cases: &[&[Where]]) -> Partial {
        let mut p = Partial::TOTAL;
        for (k, case) in cases.iter().enumerate() {
            p.cases[k][..case.len()].copy_from_slice(case);
            p.lens[k] = case.len() as u8;
        }
        p.n = cases.len() as u8;
        p
    }

    pub fn is_total(&self) -> bool {
        self.n == 0
    }

    /// Each case: the conditions that together make the op undefined.
    pub fn cases(&self) -> impl Iterator<Item = &[Where]> {
        (0..self.n as usize).map(|k| &self.cases[k][..self.lens[k] as usize])
    }

    /// Whether the op is undefined at the operands in `f` (finite ones).
    pub fn holds(&self, f: &[f64]) -> bool {
        self.cases().any(|c| c.iter().all(|w| w.holds(f)))
    }
}

/// The slots an op reads: up to three, each with its width.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Reads {
    slots: [(Slot, u8); 3],
    len: u8,
}

impl Reads {
    fn push(&mut self, s: Slot, w: u8) {
        self.slots[self.len as usize] = (s, w);
        self.len += 1;
    }

    /// Each read: its first slot and its width.
    pub fn iter(&self) -> impl Iterator<Item = (Slot, u8)> + '_ {
        self.slots[..self.len as usize].iter().copied()
    }

    /// Whether `slot` is among the slots read.
    pub fn contains(&self, slot: Slot) -> bool {
        self.iter().any(|(s, w)| s <= slot && slot < s + w as u32)
    }
}

/// The key by which the compiler shares an op: what it is and what it reads (not where it
/// writes, nor its trap site).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Key {
    kind: Kind,
    slots: [Slot; 3],
    imms: [u64; 3],
}

impl Key {
    /// What the op computes whatever it reads: its kind and immediates (the checker numbers
    /// the values it reads itself).
    pub fn without_slots(self) -> Key {
        Key {
            slots: [0; 3],
            ..self
        }
    }

    fn new(kind: Kind) -> Key {
        Key {
            kind,
            slots: [0; 3],
            imms: [0; 3],
        }
    }
}

// Helpers of the table's macro, matching the width tokens (`1`, `2`, or the immediate that holds
// the width) and the immediates' types.
macro_rules! slot {
    ($x:tt) => {
        Slot
    };
}
macro_rules! width {
    (1) => {
        1u8
    };
    (2) => {
        2u8
    };
    (3) => {
        3u8
    };
    (R2) => {
        2u8
    };
    ($n:ident) => {
        $n
    };
}
macro_rules! val_ty {
    ($v:ident, 1) => {
        $v
    };
    ($v:ident, 2) => {
        [$v; 2]
    };
    ($v:ident, 3) => {
        [$v; 3]
    };
    ($v:ident, R2) => {
        [$v; 2]
    };
}
macro_rules! type_of {
    (1) => {
        Type::Real
    };
    (2) => {
        Type::Vec2
    };
}
/// The signature of an arithmetic op from its widths: none for a superinstruction's three-slot
/// or two-real (`R2`) destination (two results, no type of the language).
macro_rules! signature {
    ([ $( $rw:tt ),* ], 3) => {
        None
    };
    ([ $( $rw:tt ),* ], R2) => {
        None
    };
    ([ $( $rw:tt ),* ], $dw:tt) => {
        Some((&[ $( type_of!($rw) ),* ][..], type_of!($dw)))
    };
}
macro_rules! rd {
    ($f:ident, $s:expr, 1) => {
        $f[$s as usize]
    };
    ($f:ident, $s:expr, 2) => {
        [$f[$s as usize], $f[$s as usize + 1]]
    };
}
macro_rules! wr {
    ($f:ident, $d:expr, 1, $v:expr) => {
        $f[$d as usize] = $v
    };
    ($f:ident, $d:expr, 2, $v:expr) => {{
        let v = $v;
        $f[$d as usize] = v[0];
        $f[$d as usize + 1] = v[1];
    }};
    ($f:ident, $d:expr, R2, $v:expr) => {
        wr!($f, $d, 2, $v)
    };
    ($f:ident, $d:expr, 3, $v:expr) => {{
        let v = $v;
        $f[$d as usize] = v[0];
        $f[$d as usize + 1] = v[1];
        $f[$d as usize + 2] = v[2];
    }};
}
macro_rules! get {
    ($f:ident, $s:expr, 1) => {
        $f.get($s)
    };
    ($f:ident, $s:expr, 2) => {
        [$f.get($s), $f.get($s + 1)]
    };
}
macro_rules! set {
    ($f:ident, $d:expr, 1, $v:expr) => {
        $f.set($d, $v)
    };
    ($f:ident, $d:expr, 2, $v:expr) => {{
        let v = $v;
        $f.set($d, v[0]);
        $f.set($d + 1, v[1]);
    }};
    ($f:ident, $d:expr, R2, $v:expr) => {
        set!($f, $d, 2, $v)
    };
    ($f:ident, $d:expr, 3, $v:expr) => {{
        let v = $v;
        $f.set($d, v[0]);
        $f.set($d + 1, v[1]);
        $f.set($d + 2, v[2]);
    }};
}
/// An immediate's part of a CSE key (a trap site is not part of it).
macro_rules! key_bits {
    (f64, $x:expr) => {
        Some($x.to_bits())
    };
    (Cmp, $x:expr) => {
        Some($x as u64)
    };
    (u8, $x:expr) => {
        Some($x as u64)
    };
    (Site, $x:expr) => {{
        let _ = $x;
        None
    }};
}
macro_rules! site_of {
    (Site, $x:expr) => {
        Some($x)
    };
    ($t:ident, $x:expr) => {{
        let _ = $x;
        None
    }};
}
macro_rules! first {
    ($a:expr, $b:tt) => {
        $a
    };
}

/// The partiality column: `total`, or `undefined` and its cases, each `[Condition(slot, ...),
/// ...]` (a `Where` of the op's operands).
macro_rules! partiality {
    (total) => {
        Partial::TOTAL
    };
    (undefined $( [ $( $c:ident ( $( $a:expr ),+ ) ),+ ] )+) => {
        Partial::any(&[ $( &[ $( Where::$c( $( $a ),+ ) ),+ ] ),+ ])
    };
}
/// Whether an op of the class is a comparison that must state its column.
macro_rules! compares_by_class {
    (Compare) => {
        true
    };
    ($c:ident) => {
        false
    };
}
macro_rules! present {
    () => {
        false
    };
    ($x:ident) => {
        true
    };
}

/// Generates everything the table defines; see the table below for its grammar.
macro_rules! define_ops {
    (
        arith {
            $(
                $(#[doc = $adoc:literal])*
                $aname:ident ( $ad:ident : $adw:tt ; $( $ar:ident : $arw:tt ),* ; $( $ai:ident : $ait:ident ),* )
                $( fn $afn:ident )?
                => $asem:expr ,
                $partial:ident $( [ $( $pc:ident ( $( $pa:ident ),+ ) ),+ ] )* ;
            )*
        }
        other {
            $(
                $(#[doc = $odoc:literal])*
                $class:ident $oname:ident ( $( $od:ident : $odw:tt )? ; $( $or:ident : $orw:tt ),* ; $( $oi:ident : $oit:ident ),* )
                $( -> $to:ident )?
                $( compares { $ca:ident , $cb:expr , $cr:expr , $cf:expr , $cs:ident } )?
                ;
            )*
        }
    ) => {
        /// One instruction. The destination slot comes first, then the slots read, then the
        /// immediates, then the jump target; a vec2 destination writes `d` and `d + 1`.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum Op {
            $(
                $(#[doc = $adoc])*
                $aname(slot!($ad), $( slot!($ar), )* $( $ait, )*),
            )*
            $(
                $(#[doc = $odoc])*
                $oname($( slot!($od), )? $( slot!($or), )* $( $oit, )* $( slot!($to) )?),
            )*
        }

        /// Which op, without its operands.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Kind {
            $( $aname, )*
            $( $oname, )*
        }

        // A comparison op (class `Compare`) states its comparison: nothing that traps on a
        // comparison is left out of `Op::comparison`.
        $(
            const _: () = assert!(
                !compares_by_class!($class) || present!($( $ca )?),
                concat!(stringify!($oname), " is a comparison: give it its `compares` column"),
            );
        )*

        /// Every arithmetic op: its kind, the count of its operand slots and of its immediates.
        #[cfg(test)]
        const ARITH: &[(Kind, usize, usize)] = &[
            $( (Kind::$aname, <[&str]>::len(&[ $( stringify!($ar) ),* ]), <[&str]>::len(&[ $( stringify!($ai) ),* ])), )*
        ];

        /// The arithmetic of each op over any domain: THE semantics, instantiated at `f64` for
        /// the machine and at intervals and dual numbers for the checker.
        #[allow(non_snake_case)]
        pub mod sem {
            use super::*;
            $(
                $(#[doc = $adoc])*
                #[inline(always)]
                pub fn $aname<V: Domain>($( $ar: val_ty!(V, $arw), )* $( $ai: $ait, )*) -> val_ty!(V, $adw) {
                    $asem
                }
            )*
        }

        /// The language's built-in functions (docs/language.md), each an op of the table.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Func {
            $( $( #[doc = concat!("`", stringify!($afn), "`")] $aname, )? )*
        }

        impl Func {
            /// Every function, in the table's order.
            pub const ALL: &'static [Func] = &[ $( $( first!(Func::$aname, $afn), )? )* ];

            /// The function's name in the language.
            pub fn name(self) -> &'static str {
                match self {
                    $( $( Func::$aname => stringify!($afn), )? )*
                }
            }

            /// The op that computes it.
            pub fn kind(self) -> Kind {
                match self {
                    $( $( Func::$aname => first!(Kind::$aname, $afn), )? )*
                }
            }
        }

        impl Kind {
            /// For arithmetic: the operand types and the result type (from the widths).
            pub fn signature(self) -> Option<(&'static [Type], Type)> {
                match self {
                    $( Kind::$aname => signature!([ $( $arw ),* ], $adw), )*
                    _ => None,
                }
            }

            /// The arithmetic op writing `d` from the slots `args` and the immediates `imms`
            /// (in the table's order). Panics on another count, or on an op that is not
            /// arithmetic.
            pub fn make(self, d: Slot, args: &[Slot], imms: &[f64]) -> Op {
                match self {
                    $(
                        Kind::$aname => {
                            let &[ $( $ar ),* ] = args else {
                                panic!("{self:?}: {} operand slots", args.len())
                            };
                            let &[ $( $ai ),* ] = imms else {
                                panic!("{self:?}: {} immediates", imms.len())
                            };
                            Op::$aname(d, $( $ar, )* $( $ai, )*)
                        }
                    )*
                    _ => panic!("{self:?} is not arithmetic"),
                }
            }
        }

        #[allow(unused_variables, unused_mut, unused_assignments)]
        impl Op {
            pub fn kind(&self) -> Kind {
                match *self {
                    $( Op::$aname(..) => Kind::$aname, )*
                    $( Op::$oname(..) => Kind::$oname, )*
                }
            }

            pub fn class(&self) -> Class {
                match *self {
                    $( Op::$aname(..) => Class::Arith, )*
                    $( Op::$oname(..) => Class::$class, )*
                }
            }

            /// Where the op is undefined for finite operands (the table's partiality column): an
            /// arithmetic op's cases, on its operand slots; every other op is total (only a
            /// comparison or a check traps, on an operand that is not finite already).
            pub fn undefined(&self) -> Partial {
                match *self {
                    $(
                        Op::$aname($ad, $( $ar, )* $( $ai, )*) => {
                            partiality!($partial $( [ $( $pc ( $( $pa ),+ ) ),+ ] )*)
                        }
                    )*
                    _ => Partial::TOTAL,
                }
            }

            /// The comparison the op makes (the table's comparison column), for every op that
            /// compares reals: a value, a fused branch or a deferred comparison.
            #[inline(always)]
            pub fn comparison(&self) -> Option<Comparison> {
                match *self {
                    $( Op::$aname(..) => None, )*
                    $(
                        Op::$oname($( $od, )? $( $or, )* $( $oi, )* $( $to )?) => {
                            None $( .or(Some(Comparison {
                                a: $ca,
                                b: $cb,
                                relation: $cr,
                                form: $cf,
                                site: $cs,
                            })) )?
                        }
                    )*
                }
            }

            /// The slots the op reads, with their widths.
            pub fn reads(&self) -> Reads {
                let mut r = Reads::default();
                match *self {
                    $( Op::$aname($ad, $( $ar, )* $( $ai, )*) => { $( r.push($ar, width!($arw)); )* } )*
                    $(
                        Op::$oname($( $od, )? $( $or, )* $( $oi, )* $( $to )?) => {
                            $( r.push($or, width!($orw)); )*
                        }
                    )*
                }
                r
            }

            /// The slot the op writes and its width, if any.
            pub fn writes(&self) -> Option<(Slot, u8)> {
                match *self {
                    $( Op::$aname($ad, ..) => Some(($ad, width!($adw))), )*
                    $(
                        Op::$oname($( $od, )? $( $or, )* $( $oi, )* $( $to )?) => {
                            None $( .or(Some(($od, width!($odw)))) )?
                        }
                    )*
                }
            }

            /// The op's jump target, if it jumps.
            pub fn target(&self) -> Option<u32> {
                match *self {
                    $( Op::$aname(..) => None, )*
                    $(
                        Op::$oname($( $od, )? $( $or, )* $( $oi, )* $( $to )?) => {
                            None $( .or(Some($to)) )?
                        }
                    )*
                }
            }

            /// The op with its jump target mapped through `f` (other ops unchanged).
            pub fn retarget(self, f: impl Fn(u32) -> u32) -> Op {
                match self {
                    $(
                        Op::$oname($( $od, )? $( $or, )* $( $oi, )* $( $to )?) => {
                            Op::$oname($( $od, )? $( $or, )* $( $oi, )* $( f($to) )?)
                        }
                    )*
                    op => op,
                }
            }

            /// The trap site of an op that can trap.
            pub fn site(&self) -> Option<Site> {
                match *self {
                    $( Op::$aname(..) => None, )*
                    $(
                        Op::$oname($( $od, )? $( $or, )* $( $oi, )* $( $to )?) => {
                            None $( .or(site_of!($oit, $oi)) )*
                        }
                    )*
                }
            }

            /// The key for sharing the op: its kind, the slots it reads, its immediates (not its
            /// destination, trap site or target).
            pub fn key(&self) -> Key {
                match *self {
                    $(
                        Op::$aname($ad, $( $ar, )* $( $ai, )*) => {
                            let mut k = Key::new(Kind::$aname);
                            let mut n = 0;
                            $( k.slots[n] = $ar; n += 1; )*
                            let mut n = 0;
                            $( if let Some(b) = key_bits!($ait, $ai) { k.imms[n] = b; n += 1; } )*
                            let _ = n;
                            k
                        }
                    )*
                    $(
                        Op::$oname($( $od, )? $( $or, )* $( $oi, )* $( $to )?) => {
                            let mut k = Key::new(Kind::$oname);
                            let mut n = 0;
                            $( k.slots[n] = $or; n += 1; )*
                            let mut n = 0;
                            $( if let Some(b) = key_bits!($oit, $oi) { k.imms[n] = b; n += 1; } )*
                            let _ = n;
                            k
                        }
                    )*
                }
            }

            /// Runs an arithmetic op on a frame of any domain: false (and nothing done) for
            /// another op.
            #[inline(always)]
            pub fn arith<V: Domain>(&self, f: &mut [V]) -> bool {
                match *self {
                    $(
                        Op::$aname($ad, $( $ar, )* $( $ai, )*) => {
                            let v = sem::$aname::<V>($( rd!(f, $ar, $arw), )* $( $ai, )*);
                            wr!(f, $ad, $adw, v);
                            true
                        }
                    )*
                    _ => false,
                }
            }

            /// One step of the machine in `f64`: what the op does to the frame, and the index of
            /// the op the run goes on with, in `pc` (the next one, or a jump's target). `Err` when
            /// a checked value (a comparison's operand, a checked output) is not finite.
            #[inline(always)]
            pub fn exec(&self, f: &mut [f64], pc: &mut usize) -> Result<(), Trap> {
                self.exec_in(f, pc)
            }

            /// [`Op::exec`] on any [`Frame`] (`ir::vm` runs validated code on one that skips
            /// the bounds checks).
            #[inline(always)]
            pub fn exec_in<F: Frame + ?Sized>(&self, f: &mut F, pc: &mut usize) -> Result<(), Trap> {
                match self.step_in(f)? {
                    None => *pc += 1,
                    Some(to) => *pc = to as usize,
                }
                Ok(())
            }

            /// The definition of [`Op::exec_in`]: what the op does to the frame, and where the
            /// run goes on: `None` for the next op, or a jump's target.
            #[inline(always)]
            pub fn step_in<F: Frame + ?Sized>(&self, f: &mut F) -> Result<Option<u32>, Trap> {
                match *self {
                    $(
                        Op::$aname($ad, $( $ar, )* $( $ai, )*) => {
                            let v = sem::$aname::<f64>($( get!(f, $ar, $arw), )* $( $ai, )*);
                            set!(f, $ad, $adw, v);
                        }
                    )*
                    Op::Const(d, v) => f.set(d, v),
                    Op::Copy(d, a) => f.set(d, f.get(a)),
                    Op::Not(d, a) => f.set(d, boolean(!truth(f.get(a)))),
                    Op::And(d, a, b) => {
                        f.set(d, boolean(truth(f.get(a)) && truth(f.get(b))));
                    }
                    Op::Or(d, a, b) => {
                        f.set(d, boolean(truth(f.get(a)) || truth(f.get(b))));
                    }
                    Op::Select(d, c, a, b) => {
                        f.set(d, if truth(f.get(c)) { f.get(a) } else { f.get(b) });
                    }
                    Op::Select2(d, c, a, b) => {
                        let s = if truth(f.get(c)) { a } else { b };
                        f.set(d, f.get(s));
                        f.set(d + 1, f.get(s + 1));
                    }
                    Op::Compare(d, a, b, cmp, tol, site) => {
                        match cmp.eval(f.get(a), f.get(b), tol) {
                            Some(t) => f.set(d, boolean(t)),
                            None => return Err(Trap::new(site)),
                        }
                    }
                    Op::Within(d, a, b, w, site) => {
                        match within(f.get(a), f.get(b), f.get(w)) {
                            Some(t) => f.set(d, boolean(t)),
                            None => return Err(Trap::new(site)),
                        }
                    }
                    Op::Branch(a, b, cmp, tol, site, to) => {
                        match cmp.eval(f.get(a), f.get(b), tol) {
                            Some(true) => {}
                            Some(false) => return Ok(Some(to)),
                            None => return Err(Trap::new(site)),
                        }
                    }
                    Op::BranchWithin(a, b, w, site, to) => {
                        match within(f.get(a), f.get(b), f.get(w)) {
                            Some(true) => {}
                            Some(false) => return Ok(Some(to)),
                            None => return Err(Trap::new(site)),
                        }
                    }
                    Op::BranchK(a, cmp, bound, site, to) => {
                        match cmp.eval_bound(f.get(a), bound) {
                            Some(true) => {}
                            Some(false) => return Ok(Some(to)),
                            None => return Err(Trap::new(site)),
                        }
                    }
                    Op::BranchWithinK(a, b, w, site, to) => {
                        match within(f.get(a), b, w) {
                            Some(true) => {}
                            Some(false) => return Ok(Some(to)),
                            None => return Err(Trap::new(site)),
                        }
                    }
                    Op::JumpIfFalse(c, to) => {
                        if !truth(f.get(c)) {
                            return Ok(Some(to));
                        }
                    }
                    Op::JumpIfTrue(c, to) => {
                        if truth(f.get(c)) {
                            return Ok(Some(to));
                        }
                    }
                    Op::Jump(to) => return Ok(Some(to)),
                    Op::CheckFinite(a, n, site) => {
                        for k in 0..n as usize {
                            if !f.get(a + k as Slot).is_finite() {
                                return Err(Trap::new(site));
                            }
                        }
                    }
                    Op::CheckTrap(p, site) => {
                        let code = f.get(p);
                        if code != 0.0 {
                            return Err(Trap { site, at: (code - 1.0) as Site });
                        }
                    }
                    Op::TryCompare(d, a, b, cmp, tol, site) => {
                        let (x, y) = (f.get(a), f.get(b));
                        let (test, s) = cmp.surface(x, y, tol);
                        f.set(d, boolean(test.holds(s)));
                        f.set(d + 1, deferred_trap([x, y], site));
                    }
                    Op::TryWithin(d, a, b, w, site) => {
                        let (x, y, w) = (f.get(a), f.get(b), f.get(w));
                        f.set(d, boolean(Test::Neg.holds(within_surface(x, y, w))));
                        f.set(d + 1, deferred_trap([x, y, w], site));
                    }
                    Op::Lift(d, t) => {
                        f.set(d, f.get(t));
                        f.set(d + 1, 0.0);
                    }
                    Op::AndT(d, a, b) => {
                        let (at, ap, bt, bp) = (f.get(a), f.get(a + 1), f.get(b), f.get(b + 1));
                        f.set(d, boolean(truth(at) && truth(bt)));
                        f.set(d + 1, first_trap(ap, if truth(at) { bp } else { 0.0 }));
                    }
                    Op::OrT(d, a, b) => {
                        let (at, ap, bt, bp) = (f.get(a), f.get(a + 1), f.get(b), f.get(b + 1));
                        f.set(d, boolean(truth(at) || truth(bt)));
                        f.set(d + 1, first_trap(ap, if truth(at) { 0.0 } else { bp }));
                    }
                    Op::NotT(d, a) => {
                        let (at, ap) = (f.get(a), f.get(a + 1));
                        f.set(d, boolean(!truth(at)));
                        f.set(d + 1, ap);
                    }
                    Op::SelectT(d, c, a, b) => {
                        let (ct, cp) = (f.get(c), f.get(c + 1));
                        let s = if truth(ct) { a } else { b };
                        let (t, p) = (f.get(s), f.get(s + 1));
                        f.set(d, t);
                        f.set(d + 1, first_trap(cp, p));
                    }
                    Op::Pick(d, c, a, b) => {
                        f.set(d, if truth(f.get(c)) { f.get(a) } else { f.get(b) });
                    }
                    Op::Pick2(d, c, a, b) => {
                        let s = if truth(f.get(c)) { a } else { b };
                        let (x, y) = (f.get(s), f.get(s + 1));
                        f.set(d, x);
                        f.set(d + 1, y);
                    }
                    Op::PickTrap(d, c, a, b) => {
                        let (ct, cp) = (f.get(c), f.get(c + 1));
                        let p = if truth(ct) { f.get(a) } else { f.get(b) };
                        f.set(d, first_trap(cp, p));
                    }
                    Op::FirstTrap(d, a, b) => f.set(d, first_trap(f.get(a), f.get(b))),
                    Op::AfterTrap(d, p, a) => {
                        let (p, at, ap) = (f.get(p), f.get(a), f.get(a + 1));
                        f.set(d, at);
                        f.set(d + 1, first_trap(p, ap));
                    }
                }
                Ok(None)
            }
        }
    };
}

// The table. An arithmetic op is `Name(d: W; reads: W, ...; immediates: type, ...)`, optionally
// `fn name` (a built-in function of the language, with the signature its widths give), then
// `=> semantics` over `V: Domain` (reads of width 2 are `[V; 2]`), then where it is undefined
// for finite operands: `total`, or `undefined` and its cases (`[Zero(b)]`: a case is all of its
// conditions, each a `Where` of the operands; a unit test holds the column to the semantics on a
// grid of operands). Any other op is `Class Name(d: W; reads; immediates) -> target`, with the
// destination and the target optional; its `f64` meaning is `Op::exec` and its meaning in the
// checker's domains is in `interp`. A read's width may name the immediate that holds it
// (`CheckFinite`). An op that compares reals ends with `compares { a, b, relation, form, site }`,
// its `Comparison` (required of the class `Compare`).
define_ops! {
    arith {
        /// `a + b`.
        Add(d: 1; a: 1, b: 1;) => a.add(b), total;
        /// `a − b`.
        Sub(d: 1; a: 1, b: 1;) => a.sub(b), total;
        /// `a · b`.
        Mul(d: 1; a: 1, b: 1;) => a.mul(b), total;
        /// `a / b`.
        Div(d: 1; a: 1, b: 1;) => a.div(b), undefined [Zero(b)];
        /// `a ^ b`.
        Pow(d: 1; a: 1, b: 1;) => a.pow(b),
            undefined [Negative(a), Fraction(b)] [Zero(a), Negative(b)];
        /// `−a`.
        Neg(d: 1; a: 1;) => a.neg(), total;
        /// `a + b` on vectors.
        Add2(d: 2; a: 2, b: 2;) => [a[0].add(b[0]), a[1].add(b[1])], total;
        /// `a − b` on vectors.
        Sub2(d: 2; a: 2, b: 2;) => [a[0].sub(b[0]), a[1].sub(b[1])], total;
        /// `s · v` (a real times a vector).
        Scale2(d: 2; s: 1, v: 2;) => [s.mul(v[0]), s.mul(v[1])], total;
        /// `v / s`.
        Div2(d: 2; v: 2, s: 1;) => [v[0].div(s), v[1].div(s)], undefined [Zero(s)];
        /// `−a` on a vector.
        Neg2(d: 2; a: 2;) => [a[0].neg(), a[1].neg()], total;
        Abs(d: 1; x: 1;) fn abs => x.abs(), total;
        Sqrt(d: 1; x: 1;) fn sqrt => x.sqrt(), undefined [Negative(x)];
        Exp(d: 1; x: 1;) fn exp => x.exp(), total;
        Ln(d: 1; x: 1;) fn ln => x.ln(), undefined [NonPositive(x)];
        Sin(d: 1; x: 1;) fn sin => x.sin(), total;
        Cos(d: 1; x: 1;) fn cos => x.cos(), total;
        // No double is a pole of the tangent: it is finite at every finite one.
        Tan(d: 1; x: 1;) fn tan => x.tan(), total;
        Atan2(d: 1; y: 1, x: 1;) fn atan2 => y.atan2(x), total;
        Min(d: 1; a: 1, b: 1;) fn min => a.min(b), total;
        Max(d: 1; a: 1, b: 1;) fn max => a.max(b), total;
        Clamp(d: 1; x: 1, lo: 1, hi: 1;) fn clamp => x.clamp(lo, hi), undefined [Above(lo, hi)];
        Sign(d: 1; x: 1;) fn sign => x.sign(), total;
        Norm(d: 1; v: 2;) fn norm => v[0].hypot(v[1]), total;
        Dot(d: 1; a: 2, b: 2;) fn dot => a[0].mul(b[0]).add(a[1].mul(b[1])), total;
        /// The z component of the cross product.
        Cross(d: 1; a: 2, b: 2;) fn cross => a[0].mul(b[1]).sub(a[1].mul(b[0])), total;
        Dist(d: 1; a: 2, b: 2;) fn dist => a[0].sub(b[0]).hypot(a[1].sub(b[1])), total;
        /// `v / norm(v)`.
        Unit(d: 2; v: 2;) fn unit => {
            let n = v[0].hypot(v[1]);
            [v[0].div(n), v[1].div(n)]
        }, undefined [ZeroVec(v)];
        /// `atan2(v.y, v.x)`.
        Angle(d: 1; v: 2;) fn angle => v[1].atan2(v[0]), total;
        /// `v` turned counter-clockwise by `a` radians.
        Rotate(d: 2; v: 2, a: 1;) fn rotate => {
            let (s, c) = a.sin_cos();
            turn(v, c, s)
        }, total;
        /// `v` shortened to length `m` where it is longer: `v · clamp(1, 0, m / norm(v))` (NaN
        /// for m < 0, as `clamp` with lo > hi, and for `limit([0, 0], 0)`, 0/0).
        Limit(d: 2; v: 2, m: 1;) fn limit => {
            let s = V::konst(1.0).clamp(V::konst(0.0), m.div(v[0].hypot(v[1])));
            [v[0].mul(s), v[1].mul(s)]
        }, undefined [Negative(m)] [ZeroVec(v), Zero(m)];
        /// The angle from `a` to `b`, counter-clockwise, in [−π, π]:
        /// `atan2(cross(a, b), dot(a, b))`.
        AngleBetween(d: 1; a: 2, b: 2;) fn angle_between => {
            let cross = a[0].mul(b[1]).sub(a[1].mul(b[0]));
            cross.atan2(a[0].mul(b[0]).add(a[1].mul(b[1])))
        }, total;
        /// The distance from `p` to the line through `a` and `b`:
        /// `abs(cross(b − a, p − a)) / dist(a, b)` (NaN when a = b).
        LineDist(d: 1; p: 2, a: 2, b: 2;) fn line_dist => {
            let (ux, uy) = (b[0].sub(a[0]), b[1].sub(a[1]));
            let (wx, wy) = (p[0].sub(a[0]), p[1].sub(a[1]));
            ux.mul(wy).sub(uy.mul(wx)).abs().div(ux.hypot(uy))
        }, undefined [Equal(a, b)];
        /// `rotate(v, a)` for a constant `a`, given by its cosine and sine.
        RotateK(d: 2; v: 2; c: f64, s: f64) => turn(v, V::konst(c), V::konst(s)), total;
        // Superinstructions: two ops of the table in one, each result in its own slot as the
        // two ops would write it, computed by the same operations in the same order (`ir::fuse`
        // forms them in the executor's step programs).
        /// `Sub2` into `d` then `Norm` of it into `d + 2`: `e = a − b` and `norm(e)`.
        SubNorm(d: 3; a: 2, b: 2;) => {
            let e = [a[0].sub(b[0]), a[1].sub(b[1])];
            [e[0], e[1], e[0].hypot(e[1])]
        }, total;
        /// `Div` into `d` then `Scale2` by it into `d + 1`: `s = k / n` and `s · v`.
        DivScale2(d: 3; k: 1, n: 1, v: 2;) => {
            let s = k.div(n);
            [s, s.mul(v[0]), s.mul(v[1])]
        }, undefined [Zero(n)];
        // The next ones write two reals (`R2`): the first op's result into `d`, the second's
        // into `d + 1`.
        /// `Mul` then `Add` of it: `m = a · b` and `m + c`.
        MulAdd(d: R2; a: 1, b: 1, c: 1;) => {
            let m = a.mul(b);
            [m, m.add(c)]
        }, total;
        /// `Mul` then `Mul` by it: `m = a · b` and `c · m`.
        MulMul(d: R2; a: 1, b: 1, c: 1;) => {
            let m = a.mul(b);
            [m, c.mul(m)]
        }, total;
        /// `Sub` then `Mul` by it: `s = a − b` and `c · s`.
        SubMul(d: R2; a: 1, b: 1, c: 1;) => {
            let s = a.sub(b);
            [s, c.mul(s)]
        }, total;
        /// `Div` then `Neg` of it: `q = a / b` and `−q`.
        DivNeg(d: R2; a: 1, b: 1;) => {
            let q = a.div(b);
            [q, q.neg()]
        }, undefined [Zero(b)];
        /// `RotateK` into `d` then `Dot` of it with `b` into `d + 2`.
        RotateKDot(d: 3; v: 2, b: 2; c: f64, s: f64) => {
            let r = turn(v, V::konst(c), V::konst(s));
            [r[0], r[1], r[0].mul(b[0]).add(r[1].mul(b[1]))]
        }, total;
    }
    other {
        /// `d = v`.
        Load Const(d: 1; ; v: f64);
        /// `d = a`.
        Load Copy(d: 1; a: 1;);
        Logic Not(d: 1; a: 1;);
        /// `d = a and b`, after a short-circuit jump did not skip the right side (in exact
        /// arithmetic `a` is then known; a three-valued interpreter needs both).
        Logic And(d: 1; a: 1, b: 1;);
        Logic Or(d: 1; a: 1, b: 1;);
        /// `d = if c then a else b`, after the code of the branch `c` picks ran (the compiler
        /// jumps around the other); a three-valued interpreter that ran both takes their hull
        /// where it cannot tell `c`.
        Logic Select(d: 1; c: 1, a: 1, b: 1;);
        /// `Select` of vectors.
        Logic Select2(d: 2; c: 1, a: 2, b: 2;);
        /// `d = (a cmp b)`, relaxed by `tol` (`inv_tol` in invariants, 0 in guards); traps at
        /// `site` when an operand is not finite.
        Compare Compare(d: 1; a: 1, b: 1; cmp: Cmp, tol: f64, site: Site) compares {
            a, Operand::Slot(b), Relation::Order(cmp, tol), Form::Value(d), site
        };
        /// `d = |a − b| < w`; traps like `Compare`.
        Compare Within(d: 1; a: 1, b: 1, w: 1; site: Site) compares {
            a, Operand::Slot(b), Relation::Within(Operand::Slot(w)), Form::Value(d), site
        };
        /// Jumps to `to` unless `a cmp b` (relaxed by `tol`) holds; traps like `Compare`. A
        /// guard's conjunctions compile to a row of these.
        Compare Branch(; a: 1, b: 1; cmp: Cmp, tol: f64, site: Site) -> to compares {
            a, Operand::Slot(b), Relation::Order(cmp, tol), Form::Branch(to), site
        };
        /// Jumps to `to` unless `|a − b| < w`; traps like `Within`.
        Compare BranchWithin(; a: 1, b: 1, w: 1; site: Site) -> to compares {
            a, Operand::Slot(b), Relation::Within(Operand::Slot(w)), Form::Branch(to), site
        };
        /// `Branch` on `a cmp b` with `b` a finite constant, given as the bound `x` is compared
        /// with (`Cmp::bound` of `b` and the tolerance); traps when `a` is not finite.
        Compare BranchK(; a: 1; cmp: Cmp, bound: f64, site: Site) -> to compares {
            a, Operand::Imm(bound), Relation::Order(cmp, 0.0), Form::Branch(to), site
        };
        /// `BranchWithin` with `b` and `w` finite constants.
        Compare BranchWithinK(; a: 1; b: f64, w: f64, site: Site) -> to compares {
            a, Operand::Imm(b), Relation::Within(Operand::Imm(w)), Form::Branch(to), site
        };
        /// Jumps when the slot is 0.
        Jump JumpIfFalse(; c: 1;) -> to;
        /// Jumps when the slot is not 0.
        Jump JumpIfTrue(; c: 1;) -> to;
        Jump Jump(;;) -> to;
        /// Traps at `site` unless the `n` slots from `a` are finite.
        Check CheckFinite(; a: n; n: u8, site: Site);
        /// Traps where a deferred trap slot `p` is set (not 0), at `site` (the use of the shared
        /// name whose value it is: what it is part of), found at the comparison the slot names
        /// ([`Trap::at`]).
        Check CheckTrap(; p: 1; site: Site);
        // A deferred boolean is two slots, its truth and its trap slot (0, or the trap code of
        // the comparison that would have trapped first); a deferred value of another type has
        // its trap slot apart. The truth computed is that of the operands' truths, whether or
        // not a trap is recorded: a value with a trap recorded is never used but to trap.
        /// `d = [a cmp b, 0]`, or `[_, trap_code(site)]` where an operand is not finite (where
        /// `Compare` would trap). The truth is the sign test of the comparison's surface
        /// (`Cmp::surface`), which is the comparison for finite operands and what the checker's
        /// domains enclose for any.
        Deferred TryCompare(d: R2; a: 1, b: 1; cmp: Cmp, tol: f64, site: Site) compares {
            a, Operand::Slot(b), Relation::Order(cmp, tol), Form::Deferred(d), site
        };
        /// `TryCompare` of `|a − b| < w`.
        Deferred TryWithin(d: R2; a: 1, b: 1, w: 1; site: Site) compares {
            a, Operand::Slot(b), Relation::Within(Operand::Slot(w)), Form::Deferred(d), site
        };
        /// `d = [t, 0]`: a boolean slot as a deferred boolean.
        Deferred Lift(d: R2; t: 1;);
        /// `a and b`: a's trap, else (a true) b's.
        Deferred AndT(d: R2; a: 2, b: 2;);
        /// `a or b`: a's trap, else (a false) b's.
        Deferred OrT(d: R2; a: 2, b: 2;);
        /// `not a`, with a's trap.
        Deferred NotT(d: R2; a: 2;);
        /// `if c then a else b` of deferred booleans: c's trap, else the chosen one's.
        Deferred SelectT(d: R2; c: 2, a: 2, b: 2;);
        /// The value of `if c then a else b` of reals, `c` deferred (its trap: `PickTrap`).
        Deferred Pick(d: 1; c: 2, a: 1, b: 1;);
        /// `Pick` of vectors.
        Deferred Pick2(d: 2; c: 2, a: 2, b: 2;);
        /// The trap slot of `if c then a else b`: c's, else that of the branch c chooses (`a`,
        /// `b`: the branches' trap slots).
        Deferred PickTrap(d: 1; c: 2, a: 1, b: 1;);
        /// The first of two trap slots: `a` where set, else `b` (a's expression is evaluated
        /// first).
        Deferred FirstTrap(d: 1; a: 1, b: 1;);
        /// The deferred boolean `a` evaluated after an expression with the trap slot `p`: its
        /// truth, and p where set, else a's trap.
        Deferred AfterTrap(d: R2; p: 1, a: 2;);
    }
}

impl Func {
    pub fn from_name(name: &str) -> Option<Func> {
        Func::ALL.iter().copied().find(|f| f.name() == name)
    }

    /// Argument types and result type.
    pub fn signature(self) -> (&'static [Type], Type) {
        self.kind()
            .signature()
            .expect("a function is an arithmetic op")
    }
}

impl Op {
    /// Whether the op never traps and does not jump, so that the compiler may hoist it out of
    /// any short circuit: arithmetic (class [`Class::Arith`]) and the deferred logic of shared
    /// names ([`Class::Deferred`]).
    pub fn is_total(&self) -> bool {
        matches!(self.class(), Class::Arith | Class::Deferred)
    }

    /// Whether the op compares reals: the places a guard's surface can be (class
    /// [`Class::Compare`], and the deferred comparisons [`Op::TryCompare`] and
    /// [`Op::TryWithin`]): whether it has a [`Op::comparison`].
    pub fn is_comparison(&self) -> bool {
        self.comparison().is_some()
    }
}

/// The trap slot of a deferred comparison at `site` of `operands`: set where one is not finite.
#[inline(always)]
fn deferred_trap<const N: usize>(operands: [f64; N], site: Site) -> f64 {
    if operands.iter().all(|x| x.is_finite()) {
        0.0
    } else {
        trap_code(site)
    }
}

/// The first of two trap slots: `a` where it is set, else `b`.
#[inline(always)]
pub fn first_trap(a: f64, b: f64) -> f64 {
    if a != 0.0 {
        a
    } else {
        b
    }
}

/// How a binary operator applies to its operands' types (the operator table of `docs/language.md`): the
/// language's typing rule and the compiler's lowering both come from here.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Binary {
    /// Arithmetic: the op, on (left, right) or with the operands swapped, and the result type.
    Arith { kind: Kind, swap: bool, ty: Type },
    /// A comparison of reals.
    Compare(Cmp),
    /// `and`, `or`: short circuits, lowered to jumps.
    Logic,
}

impl Binary {
    pub fn ty(self) -> Type {
        match self {
            Binary::Arith { ty, .. } => ty,
            Binary::Compare(_) | Binary::Logic => Type::Bool,
        }
    }
}

/// The meaning of `l op r` for operands of types `l` and `r`; `None` when it has none.
pub fn binary(op: BinaryOp, l: Type, r: Type) -> Option<Binary> {
    use BinaryOp::*;
    use Type::*;
    let arith = |kind, swap, ty| Some(Binary::Arith { kind, swap, ty });
    match (op, l, r) {
        (And | Or, Bool, Bool) => Some(Binary::Logic),
        (Lt | Le | Gt | Ge | Eq | Ne, Real, Real) => Cmp::of(op).map(Binary::Compare),
        (Add, Real, Real) => arith(Kind::Add, false, Real),
        (Sub, Real, Real) => arith(Kind::Sub, false, Real),
        (Mul, Real, Real) => arith(Kind::Mul, false, Real),
        (Div, Real, Real) => arith(Kind::Div, false, Real),
        (Pow, Real, Real) => arith(Kind::Pow, false, Real),
        (Add, Vec2, Vec2) => arith(Kind::Add2, false, Vec2),
        (Sub, Vec2, Vec2) => arith(Kind::Sub2, false, Vec2),
        (Mul, Real, Vec2) => arith(Kind::Scale2, false, Vec2),
        (Mul, Vec2, Real) => arith(Kind::Scale2, true, Vec2),
        (Div, Vec2, Real) => arith(Kind::Div2, false, Vec2),
        _ => None,
    }
}

/// The op of a unary operator on an operand of type `ty` (`d`, then the operand's slot; the
/// result has the operand's type); `None` when it does not apply.
pub fn unary(op: UnaryOp, ty: Type) -> Option<fn(Slot, Slot) -> Op> {
    match (op, ty) {
        (UnaryOp::Neg, Type::Vec2) => Some(Op::Neg2),
        (UnaryOp::Neg, Type::Real) => Some(Op::Neg),
        (UnaryOp::Not, Type::Bool) => Some(Op::Not),
        _ => None,
    }
}

/// Runs one op on constant operands, as the machine does: `args` are the operands' values (each
/// of the width the op reads), the result is the `width` slots the op writes. `None` where the
/// machine would trap. Constant folding (the compiler) and constant evaluation (`sema`) both come
/// here, so a constant has the value the machine would compute.
pub fn fold(
    make: impl FnOnce(Slot, &[Slot]) -> Op,
    args: &[&[f64]],
    width: u8,
) -> Option<[f64; 2]> {
    let mut frame = [0.0f64; 12];
    let mut slots = [0 as Slot; 4];
    let mut at = 0usize;
    for (k, a) in args.iter().enumerate() {
        slots[k] = at as Slot;
        frame[at..at + a.len()].copy_from_slice(a);
        at += a.len();
    }
    let op = make(at as Slot, &slots[..args.len()]);
    debug_assert!(op.target().is_none(), "{op:?} is folded");
    op.exec(&mut frame, &mut 0).ok()?;
    Some([frame[at], if width == 2 { frame[at + 1] } else { 0.0 }])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_describes_each_op() {
        let op = Op::Scale2(7, 1, 3);
        assert_eq!(op.reads().iter().collect::<Vec<_>>(), [(1, 1), (3, 2)]);
        assert_eq!(op.writes(), Some((7, 2)));
        assert!(op.is_total() && !op.is_comparison());
        let b = Op::Branch(2, 4, Cmp::Ge, 0.0, 9, 12);
        assert_eq!(b.target(), Some(12));
        assert_eq!(b.retarget(|t| t + 3).target(), Some(15));
        assert_eq!(b.site(), Some(9));
        assert!(b.is_comparison() && b.writes().is_none());
        assert_eq!(Op::CheckFinite(5, 2, 0).reads().iter().next(), Some((5, 2)));
        // The key ignores the destination and the site, not the operands or the tolerance.
        assert_eq!(
            Op::Compare(1, 2, 3, Cmp::Lt, 0.0, 4).key(),
            Op::Compare(9, 2, 3, Cmp::Lt, 0.0, 8).key()
        );
        assert_ne!(
            Op::Compare(1, 2, 3, Cmp::Lt, 0.0, 4).key(),
            Op::Compare(1, 2, 3, Cmp::Lt, 1e-6, 4).key()
        );
        assert_ne!(Op::Add(0, 1, 2).key(), Op::Add(0, 2, 1).key());
        assert_ne!(
            Op::RotateK(0, 1, 0.5, 0.2).key(),
            Op::RotateK(0, 1, 0.5, 0.3).key()
        );
    }

    #[test]
    fn deferred_logic_records_the_trap_the_language_would_make_first() {
        // Slots: 0 = NaN, 1 = 1, 2 = 2; 10.. deferred booleans. A comparison of NaN records
        // its site; 1 < 2 holds with no trap.
        let mut f = [0.0; 40];
        f[0] = f64::NAN;
        f[1] = 1.0;
        f[2] = 2.0;
        let run = |f: &mut [f64], op: Op| op.exec(f, &mut 0).unwrap();
        run(&mut f, Op::TryCompare(10, 0, 2, Cmp::Lt, 0.0, 7)); // NaN < 2: trap at 7
        run(&mut f, Op::TryCompare(12, 1, 2, Cmp::Lt, 0.0, 8)); // 1 < 2: true
        run(&mut f, Op::TryCompare(14, 2, 1, Cmp::Lt, 0.0, 9)); // 2 < 1: false
        assert_eq!((f[11], f[12], f[13], f[15]), (trap_code(7), 1.0, 0.0, 0.0));
        // `and`, `or`: the left side's trap first; the right side's only where it is evaluated.
        run(&mut f, Op::AndT(16, 14, 10)); // false and trap: false, no trap
        run(&mut f, Op::AndT(18, 12, 10)); // true and trap: the trap
        run(&mut f, Op::OrT(20, 12, 10)); // true or trap: true, no trap
        run(&mut f, Op::OrT(22, 10, 12)); // trap or true: the trap
        run(&mut f, Op::NotT(24, 10)); // not trap: the trap
        run(&mut f, Op::SelectT(26, 14, 10, 12)); // if false then trap else true: true
        assert_eq!(
            [f[16], f[17], f[19], f[20], f[21], f[23], f[25], f[26], f[27]],
            [
                0.0,
                0.0,
                trap_code(7),
                1.0,
                0.0,
                trap_code(7),
                trap_code(7),
                1.0,
                0.0
            ]
        );
        // A use traps at the use's site, found at the comparison the slot names.
        let t = Op::CheckTrap(19, 3).exec(&mut f, &mut 0);
        assert_eq!(t, Err(Trap { site: 3, at: 7 }));
        assert_eq!(Op::CheckTrap(17, 3).exec(&mut f, &mut 0), Ok(()));
        assert!(Op::TryCompare(0, 1, 2, Cmp::Lt, 0.0, 0).is_total());
        assert!(Op::TryCompare(0, 1, 2, Cmp::Lt, 0.0, 0).is_comparison());
    }

    #[test]
    fn functions_come_from_the_table() {
        let names: Vec<&str> = Func::ALL.iter().map(|f| f.name()).collect();
        assert_eq!(names.len(), 22);
        assert!(names.contains(&"clamp") && names.contains(&"rotate"));
        let (params, ret) = Func::Rotate.kind().signature().unwrap();
        assert_eq!((params, ret), (&[Type::Vec2, Type::Real][..], Type::Vec2));
        assert_eq!(
            Func::Clamp.kind().make(4, &[1, 2, 3], &[]),
            Op::Clamp(4, 1, 2, 3)
        );
    }

    #[test]
    fn folding_runs_the_machine_op() {
        let clamp = |d, s: &[Slot]| Op::Clamp(d, s[0], s[1], s[2]);
        assert!(fold(clamp, &[&[5.0], &[3.0], &[1.0]], 1).unwrap()[0].is_nan());
        assert_eq!(fold(clamp, &[&[5.0], &[1.0], &[3.0]], 1).unwrap()[0], 3.0);
        let lt = |d, s: &[Slot]| Op::Compare(d, s[0], s[1], Cmp::Lt, 0.0, 0);
        assert_eq!(fold(lt, &[&[1.0], &[2.0]], 1), Some([1.0, 0.0]));
        assert_eq!(fold(lt, &[&[f64::NAN], &[2.0]], 1), None, "traps");
        let unit = |d, s: &[Slot]| Op::Unit(d, s[0]);
        let u = fold(unit, &[&[0.0, 0.0]], 2).unwrap();
        assert!(u[0].is_nan() && u[1].is_nan());
    }

    #[test]
    fn the_vector_helpers_at_their_edges() {
        let limit = |v: [f64; 2], m: f64| {
            fold(|d, s: &[Slot]| Op::Limit(d, s[0], s[1]), &[&v, &[m]], 2).unwrap()
        };
        assert_eq!(limit([3.0, 4.0], 10.0), [3.0, 4.0]);
        assert_eq!(limit([3.0, 4.0], 5.0), [3.0, 4.0]);
        let l = limit([3.0, 4.0], 1.0);
        assert!(
            (l[0] - 0.6).abs() < 1e-15 && (l[1] - 0.8).abs() < 1e-15,
            "{l:?}"
        );
        assert_eq!(limit([0.0, 0.0], 1.0), [0.0, 0.0]);
        assert_eq!(limit([3.0, 4.0], 0.0), [0.0, 0.0]);
        assert_eq!(limit([3.0, 4.0], f64::INFINITY), [3.0, 4.0]);
        assert!(limit([3.0, 4.0], -1.0)[0].is_nan(), "a negative length");
        assert!(limit([0.0, 0.0], -1.0)[0].is_nan());
        assert!(limit([0.0, 0.0], 0.0)[0].is_nan(), "0/0");
        let between = |a: [f64; 2], b: [f64; 2]| {
            fold(
                |d, s: &[Slot]| Op::AngleBetween(d, s[0], s[1]),
                &[&a, &b],
                1,
            )
            .unwrap()[0]
        };
        let pi = std::f64::consts::PI;
        assert_eq!(between([1.0, 0.0], [0.0, 2.0]), pi / 2.0);
        assert_eq!(between([0.0, 2.0], [1.0, 0.0]), -pi / 2.0);
        assert_eq!(between([1.0, 0.0], [-1.0, 0.0]), pi);
        assert_eq!(between([1.0, 1.0], [2.0, 2.0]), 0.0);
        assert_eq!(between([0.0, 0.0], [1.0, 0.0]), 0.0, "atan2(0, 0)");
        let line = |p: [f64; 2], a: [f64; 2], b: [f64; 2]| {
            fold(
                |d, s: &[Slot]| Op::LineDist(d, s[0], s[1], s[2]),
                &[&p, &a, &b],
                1,
            )
            .unwrap()[0]
        };
        assert_eq!(line([0.0, 3.0], [-1.0, 0.0], [5.0, 0.0]), 3.0);
        assert_eq!(line([0.0, -3.0], [-1.0, 0.0], [5.0, 0.0]), 3.0, "unsigned");
        assert_eq!(
            line([9.0, 0.0], [-1.0, 0.0], [5.0, 0.0]),
            0.0,
            "beyond the points"
        );
        assert!((line([1.0, 0.0], [0.0, 0.0], [1.0, 1.0]) - 0.5f64.sqrt()).abs() < 1e-15);
        assert!(line([1.0, 0.0], [2.0, 2.0], [2.0, 2.0]).is_nan(), "no line");
    }

    /// Every operand of `op`, laid out at slots 0, 2, 4 (a real's second slot unused), from the
    /// grids: reals for a real operand, vectors of the components for a vector's.
    fn each_operand_frame(
        op: Op,
        reals: &[f64],
        components: &[f64],
        mut visit: impl FnMut(&[f64]),
    ) {
        let reads: Vec<(Slot, u8)> = op.reads().iter().collect();
        let mut frame = [0.0f64; 12];
        let choices: Vec<usize> = reads
            .iter()
            .map(|&(_, w)| {
                if w == 1 {
                    reals.len()
                } else {
                    components.len().pow(2)
                }
            })
            .collect();
        let mut at = vec![0usize; reads.len()];
        loop {
            for (k, &(s, w)) in reads.iter().enumerate() {
                if w == 1 {
                    frame[s as usize] = reals[at[k]];
                } else {
                    frame[s as usize] = components[at[k] / components.len()];
                    frame[s as usize + 1] = components[at[k] % components.len()];
                }
            }
            visit(&frame);
            // The next combination, or the end.
            let mut k = 0;
            loop {
                if k == at.len() {
                    return;
                }
                at[k] += 1;
                if at[k] < choices[k] {
                    break;
                }
                at[k] = 0;
                k += 1;
            }
        }
    }

    #[test]
    fn each_arithmetic_op_is_undefined_exactly_where_its_column_says() {
        // Finite operands far from overflow (0, ±0, ±tiny, ±1, …, lo > hi and lo = hi among
        // the triples, equal vectors and the zero vector among the pairs): the result (a
        // component of it) is NaN or infinite exactly where the column says.
        let reals = [
            0.0, -0.0, 1e-100, -1e-100, 0.5, -0.5, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0,
        ];
        let components = [0.0, -0.0, 1e-100, -1.0, 0.5, 2.0];
        let mut partial = Vec::new();
        for &(kind, slots, imms) in ARITH {
            let op = kind.make(6, &[0, 2, 4][..slots], &[0.6, 0.8][..imms]);
            let (d, w) = op.writes().unwrap();
            let undefined = op.undefined();
            let mut cases = [0usize; 2];
            each_operand_frame(op, &reals, &components, |operands| {
                let mut f = operands.to_vec();
                op.exec(&mut f, &mut 0).unwrap();
                let bad = f[d as usize..(d + w as Slot) as usize]
                    .iter()
                    .any(|x| !x.is_finite());
                assert_eq!(
                    bad,
                    undefined.holds(operands),
                    "{op:?} at {:?}: the result is {:?}, the column {undefined:?}",
                    &operands[..6],
                    &f[d as usize..(d + w as Slot) as usize],
                );
                for (k, case) in undefined.cases().enumerate() {
                    cases[k] += case.iter().all(|c| c.holds(operands)) as usize;
                }
            });
            // Each case is met on the grid: none is vacuous.
            for (k, _) in undefined.cases().enumerate() {
                assert!(cases[k] > 0, "{op:?}: case {k} never holds on the grid");
            }
            if !undefined.is_total() {
                partial.push(kind);
            }
        }
        use Kind::*;
        let functions = [Sqrt, Ln, Clamp, Unit, Limit, LineDist];
        assert!(functions.iter().all(|k| partial.contains(k)), "{partial:?}");
        assert_eq!(partial.len(), 11, "{partial:?}");
    }

    #[test]
    fn each_comparison_op_states_what_it_compares() {
        use Form::*;
        let cases = [
            (Op::Compare(9, 1, 2, Cmp::Le, 0.5, 3), Value(9)),
            (Op::Within(9, 1, 2, 4, 3), Value(9)),
            (Op::Branch(1, 2, Cmp::Le, 0.5, 3, 7), Branch(7)),
            (Op::BranchWithin(1, 2, 4, 3, 7), Branch(7)),
            (Op::BranchK(1, Cmp::Le, 2.5, 3, 7), Branch(7)),
            (Op::BranchWithinK(1, 2.0, 0.25, 3, 7), Branch(7)),
            (Op::TryCompare(9, 1, 2, Cmp::Le, 0.5, 3), Deferred(9)),
            (Op::TryWithin(9, 1, 2, 4, 3), Deferred(9)),
        ];
        // Slot 1 = 2.2, 2 = 2.0, 4 = 0.25: 2.2 <= 2 + 0.5 holds, |2.2 − 2| < 0.25 holds.
        let mut f = [0.0; 12];
        (f[1], f[2], f[4]) = (2.2, 2.0, 0.25);
        for (op, form) in cases {
            let c = op.comparison().unwrap();
            assert_eq!((c.a, c.form, c.site), (1, form, 3), "{op:?}");
            assert!(op.is_comparison());
            let sf = c.surface(|s| f[s as usize]);
            assert!(sf.test.holds(sf.s), "{op:?}: {}", sf.s);
            assert!(sf.operands().iter().all(|x| x.is_finite()));
            // The machine agrees: a value of 1, no jump, or a true deferred boolean.
            let mut g = f;
            let mut pc = 0;
            op.exec(&mut g, &mut pc).unwrap();
            assert_eq!(pc, 1, "{op:?}");
            if let Value(d) | Deferred(d) = form {
                assert_eq!(g[d as usize], 1.0, "{op:?}");
            }
        }
        let k = Op::BranchK(1, Cmp::Le, 2.5, 3, 7).comparison().unwrap();
        assert_eq!(
            (k.b, k.relation),
            (Operand::Imm(2.5), Relation::Order(Cmp::Le, 0.0))
        );
        let w = Op::BranchWithinK(1, 2.0, 0.25, 3, 7).comparison().unwrap();
        assert_eq!(
            (w.b, w.relation),
            (Operand::Imm(2.0), Relation::Within(Operand::Imm(0.25)))
        );
        for op in [
            Op::Add(0, 1, 2),
            Op::JumpIfFalse(1, 3),
            Op::CheckFinite(1, 1, 0),
            Op::AndT(0, 2, 4),
        ] {
            assert!(op.comparison().is_none() && !op.is_comparison(), "{op:?}");
        }
    }

    #[test]
    fn comparisons_by_surface_are_the_comparisons() {
        let xs = [
            -1e308,
            -3.0,
            -1e-310,
            -0.0,
            0.0,
            5e-324,
            0.1,
            0.30000000000000004,
            7.0,
            1e308,
        ];
        for &x in &xs {
            for &y in &xs {
                for tol in [0.0, 1e-6] {
                    let direct = [
                        x < y + tol,
                        x <= y + tol,
                        x > y - tol,
                        x >= y - tol,
                        x == y,
                        x != y,
                    ];
                    let cmps = [Cmp::Lt, Cmp::Le, Cmp::Gt, Cmp::Ge, Cmp::Eq, Cmp::Ne];
                    for (c, d) in cmps.iter().zip(direct) {
                        assert_eq!(c.eval(x, y, tol), Some(d), "{x} {c:?} {y} ± {tol}");
                    }
                }
                assert_eq!(within(x, y, 0.5), Some((x - y).abs() < 0.5));
            }
        }
    }
}
