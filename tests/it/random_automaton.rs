//! Random `.ha` automata from a byte string: every byte string gives a syntactically valid file,
//! and most give a well-typed one. The generator reads its choices from the bytes (zero once they
//! run out, and choice zero is always the simplest), so a fuzzer's mutations of the bytes are
//! mutations of the automaton's structure.
//!
//! Used by the checker's property test (`check::fuzz`) and, through `#[path]`, by the fuzz targets
//! in `fuzz/` (`check`, `run`): one grammar of random automata for both.
//!
//! An automaton has parameters (with extreme literals), `require`s, variables (real and vec2,
//! with and without ranges), `let`s, named guards, behaviours with flows, outputs and invariants,
//! `initial` with resets and edges with guards (built-in functions, `t`, `dwell`, `entry`, fat
//! comparisons, `if`) and resets. A robot automaton also reads ports and writes
//! `robot.reference_velocity`; a closed one has no ports.

/// Whether the automaton uses the robot's ports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Closed,
    Robot,
}

/// The automaton that `data` describes.
pub fn automaton(data: &[u8], kind: Kind) -> String {
    Gen {
        bytes: data,
        pos: 0,
        names: Vec::new(),
    }
    .file(kind)
}

/// Literals the generator picks from: ordinary ones first, then the extremes of `f64`.
const LITERALS: [&str; 23] = [
    "1",
    "0",
    "0.5",
    "2",
    "10",
    ".25",
    "3",
    "0.1",
    "100",
    "1e-3",
    "10_000",
    "0.0",
    "1e20",
    "1e-20",
    "1e300",
    "1e308",
    "1.7976931348623157e308",
    "1e-308",
    "5e-324",
    "2.2250738585072014e-308",
    "9007199254740993",
    "1e-400",
    "123456789.123456789e-5",
];

const REAL_FUNCS_1: [&str; 8] = ["abs", "sqrt", "exp", "ln", "sin", "cos", "tan", "sign"];
const REAL_FUNCS_2: [&str; 3] = ["atan2", "min", "max"];
const CMP_OPS: [&str; 6] = ["<", "<=", ">", ">=", "==", "!="];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ty {
    Real,
    Vec2,
    Bool,
}

/// Where an expression stands (as in sema): what it may name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ctx {
    /// Parameters, `require`s, ranges, initial values: literals and parameters.
    Const,
    /// The resets of `initial`: no `entry`.
    Initial,
    /// Everything else.
    Run,
}

/// A declared name the expressions may use.
struct Name {
    text: String,
    ty: Ty,
    /// A parameter (usable in constant expressions).
    constant: bool,
    /// Its value takes an `entry(...)` (not usable in `initial`).
    entry: bool,
}

struct Gen<'a> {
    bytes: &'a [u8],
    pos: usize,
    names: Vec<Name>,
}

impl Gen<'_> {
    fn byte(&mut self) -> u8 {
        let b = self.bytes.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }

    /// A choice in `0..n` (`n` ≤ 256); 0 once the bytes run out.
    fn below(&mut self, n: usize) -> usize {
        if n <= 1 {
            0
        } else {
            self.byte() as usize % n
        }
    }

    /// True with probability `k` in 8 (false once the bytes run out).
    fn chance(&mut self, k: u8) -> bool {
        self.byte() % 8 >= 8 - k
    }

    fn pick<'s>(&mut self, xs: &[&'s str]) -> &'s str {
        xs[self.below(xs.len())]
    }

    fn declare(&mut self, text: String, ty: Ty, constant: bool, entry: bool) {
        self.names.push(Name {
            text,
            ty,
            constant,
            entry,
        });
    }

    /// A name of type `ty` usable in `ctx`, if there is one.
    fn name(&mut self, ty: Ty, ctx: Ctx) -> Option<String> {
        let usable: Vec<&Name> = self
            .names
            .iter()
            .filter(|n| {
                n.ty == ty
                    && match ctx {
                        Ctx::Const => n.constant,
                        Ctx::Initial => !n.entry,
                        Ctx::Run => true,
                    }
            })
            .collect();
        if usable.is_empty() {
            return None;
        }
        let i = self.bytes.get(self.pos).copied().unwrap_or(0) as usize % usable.len();
        let text = usable[i].text.clone();
        self.pos += 1;
        Some(text)
    }

    fn literal(&mut self) -> String {
        // Mostly the ordinary literals; an extreme one about one time in eight.
        if self.chance(1) {
            self.pick(&LITERALS).to_string()
        } else {
            self.pick(&LITERALS[..12]).to_string()
        }
    }

    fn real_leaf(&mut self, ctx: Ctx) -> String {
        match self.below(6) {
            0 | 1 => self.literal(),
            2 if ctx != Ctx::Const => self.pick(&["t", "dwell"]).to_string(),
            3 => "pi".to_string(),
            _ => self.name(Ty::Real, ctx).unwrap_or_else(|| self.literal()),
        }
    }

    /// An expression of type real; `entry` says whether `entry(...)` may appear.
    fn real(&mut self, depth: u32, ctx: Ctx, entry: bool) -> String {
        if depth == 0 {
            return self.real_leaf(ctx);
        }
        let d = depth - 1;
        match self.below(12) {
            0..=2 => self.real_leaf(ctx),
            3 => {
                let (a, b) = (self.real(d, ctx, entry), self.real(d, ctx, entry));
                let op = self.pick(&["+", "-", "*", "/"]);
                format!("({a} {op} {b})")
            }
            4 => {
                let (a, b) = (self.real(d, ctx, entry), self.real(d, ctx, entry));
                format!("({a} ^ {b})")
            }
            5 => format!("-{}", self.real(d, ctx, entry)),
            6 => {
                let f = self.pick(&REAL_FUNCS_1);
                format!("{f}({})", self.real(d, ctx, entry))
            }
            7 => {
                let f = self.pick(&REAL_FUNCS_2);
                let (a, b) = (self.real(d, ctx, entry), self.real(d, ctx, entry));
                format!("{f}({a}, {b})")
            }
            8 => {
                let (a, b, c) = (
                    self.real(d, ctx, entry),
                    self.real(d, ctx, entry),
                    self.real(d, ctx, entry),
                );
                format!("clamp({a}, {b}, {c})")
            }
            9 => match self.below(2) {
                0 => {
                    let f = self.pick(&["norm", "angle"]);
                    format!("{f}({})", self.vec(d, ctx, entry))
                }
                _ if self.chance(1) => {
                    let (p, a, b) = (
                        self.vec(d, ctx, entry),
                        self.vec(d, ctx, entry),
                        self.vec(d, ctx, entry),
                    );
                    format!("line_dist({p}, {a}, {b})")
                }
                _ => {
                    let f = self.pick(&["dot", "cross", "dist", "angle_between"]);
                    let (a, b) = (self.vec(d, ctx, entry), self.vec(d, ctx, entry));
                    format!("{f}({a}, {b})")
                }
            },
            10 => {
                let axis = self.pick(&["x", "y"]);
                format!("({}).{axis}", self.vec(d, ctx, entry))
            }
            _ if entry && ctx == Ctx::Run => format!("entry({})", self.real(d, ctx, false)),
            _ if self.chance(4) => {
                let c = self.boolean(d, ctx, entry);
                let (a, b) = (self.real(d, ctx, entry), self.real(d, ctx, entry));
                format!("(if {c} then {a} else {b})")
            }
            _ => format!("({})", self.real(d, ctx, entry)),
        }
    }

    /// An expression of type vec2.
    fn vec(&mut self, depth: u32, ctx: Ctx, entry: bool) -> String {
        let leaf = |g: &mut Self| match g.name(Ty::Vec2, ctx) {
            Some(n) if g.chance(5) => n,
            _ => format!("[{}, {}]", g.real_leaf(ctx), g.real_leaf(ctx)),
        };
        if depth == 0 {
            return leaf(self);
        }
        let d = depth - 1;
        match self.below(9) {
            0 | 1 => leaf(self),
            2 => format!(
                "[{}, {}]",
                self.real(d, ctx, entry),
                self.real(d, ctx, entry)
            ),
            3 => {
                let (a, b) = (self.vec(d, ctx, entry), self.vec(d, ctx, entry));
                let op = self.pick(&["+", "-"]);
                format!("({a} {op} {b})")
            }
            4 => {
                let (r, v) = (self.real(d, ctx, entry), self.vec(d, ctx, entry));
                if self.chance(4) {
                    format!("({r} * {v})")
                } else {
                    format!("({v} * {r})")
                }
            }
            5 => {
                let (v, r) = (self.vec(d, ctx, entry), self.real(d, ctx, entry));
                format!("({v} / {r})")
            }
            6 => format!("-{}", self.vec(d, ctx, entry)),
            7 if self.chance(2) => {
                let (v, m) = (self.vec(d, ctx, entry), self.real(d, ctx, entry));
                format!("limit({v}, {m})")
            }
            7 => format!("unit({})", self.vec(d, ctx, entry)),
            _ if self.chance(4) => {
                let c = self.boolean(d, ctx, entry);
                let (a, b) = (self.vec(d, ctx, entry), self.vec(d, ctx, entry));
                format!("(if {c} then {a} else {b})")
            }
            _ => {
                let (v, r) = (self.vec(d, ctx, entry), self.real(d, ctx, entry));
                format!("rotate({v}, {r})")
            }
        }
    }

    /// An expression of type bool.
    fn boolean(&mut self, depth: u32, ctx: Ctx, entry: bool) -> String {
        let d = depth.saturating_sub(1);
        match self.below(if depth == 0 { 3 } else { 9 }) {
            0 | 3 | 4 => {
                let (a, b) = (self.real(d, ctx, entry), self.real(d, ctx, entry));
                let op = self.pick(&CMP_OPS[..4]);
                format!("{a} {op} {b}")
            }
            1 => self
                .name(Ty::Bool, ctx)
                .unwrap_or_else(|| "true".to_string()),
            2 => self.pick(&["true", "false"]).to_string(),
            5 => {
                let (a, b, w) = (
                    self.real(d, ctx, entry),
                    self.real(d, ctx, entry),
                    self.real(d, ctx, entry),
                );
                if self.chance(6) {
                    format!("{a} == {b} within {w}")
                } else {
                    let op = self.pick(&CMP_OPS[4..]);
                    format!("{a} {op} {b}")
                }
            }
            6 if self.chance(2) => {
                let (c, a, b) = (
                    self.boolean(d, ctx, entry),
                    self.boolean(d, ctx, entry),
                    self.boolean(d, ctx, entry),
                );
                format!("(if {c} then {a} else {b})")
            }
            6 => {
                let (a, b) = (self.boolean(d, ctx, entry), self.boolean(d, ctx, entry));
                let op = self.pick(&["and", "or"]);
                format!("({a}) {op} ({b})")
            }
            7 => format!("not ({})", self.boolean(d, ctx, entry)),
            _ => format!("({})", self.boolean(d, ctx, entry)),
        }
    }

    fn expr(&mut self, ty: Ty, depth: u32, ctx: Ctx, entry: bool) -> String {
        match ty {
            Ty::Real => self.real(depth, ctx, entry),
            Ty::Vec2 => self.vec(depth, ctx, entry),
            Ty::Bool => self.boolean(depth, ctx, entry),
        }
    }

    /// ` in [lo, hi]` (for a vec2 sometimes ` in [xlo, xhi] [ylo, yhi]`), or nothing.
    fn range(&mut self, ty: Ty) -> String {
        if ty == Ty::Bool || !self.chance(4) {
            return String::new();
        }
        let interval = |g: &mut Self| {
            if g.chance(6) {
                let hi = g.literal();
                format!("[-{hi}, {hi}]")
            } else {
                let (a, b) = (g.real(1, Ctx::Const, false), g.real(1, Ctx::Const, false));
                if g.chance(1) {
                    // Possibly empty: an error.
                    format!("[{a}, {b}]")
                } else {
                    format!("[min({a}, {b}), max({a}, {b})]")
                }
            }
        };
        let first = interval(self);
        if ty == Ty::Vec2 && self.chance(4) {
            format!(" in {first} {}", interval(self))
        } else {
            format!(" in {first}")
        }
    }

    fn ty(&mut self) -> Ty {
        if self.chance(2) {
            Ty::Vec2
        } else {
            Ty::Real
        }
    }

    fn type_name(ty: Ty) -> &'static str {
        match ty {
            Ty::Real => "real",
            Ty::Vec2 => "vec2",
            Ty::Bool => "bool",
        }
    }

    /// `x := EXPR, ...` over some of `vars`, or nothing.
    fn resets(&mut self, vars: &[(String, Ty)], ctx: Ctx) -> String {
        let mut assigned = Vec::new();
        for (v, ty) in vars {
            if self.chance(3) {
                assigned.push(format!("{v} := {}", self.expr(*ty, 2, ctx, true)));
            }
        }
        if assigned.is_empty() {
            String::new()
        } else {
            format!(" do {}", assigned.join(", "))
        }
    }

    fn file(&mut self, kind: Kind) -> String {
        let mut items: Vec<String> = Vec::new();

        for i in 0..self.below(4) {
            let ty = self.ty();
            let name = format!("k{i}");
            let value = self.expr(ty, 2, Ctx::Const, false);
            items.push(match ty {
                Ty::Vec2 => format!("param {name}: vec2 = {value}"),
                _ => format!("param {name} = {value}"),
            });
            self.declare(name, ty, true, false);
        }
        if self.chance(1) {
            let cond = self.boolean(1, Ctx::Const, false);
            items.push(format!("require {cond}, \"a \\\"requirement\\\"\""));
        }

        let mut drives = false;
        if kind == Kind::Robot {
            let ports: [(&str, &str, Ty); 7] = [
                ("p", "robot.reference", Ty::Vec2),
                ("goal", "scenario.goal", Ty::Vec2),
                ("obstacle", "sensor.obstacle", Ty::Vec2),
                ("sensed", "sensor.detected", Ty::Bool),
                ("heading", "robot.heading", Ty::Real),
                ("cog", "robot.position", Ty::Vec2),
                ("nearest", "sensor.nearest", Ty::Vec2),
            ];
            for (i, (name, port, ty)) in ports.into_iter().enumerate() {
                if i < 2 || self.chance(3) {
                    let range = self.range(ty);
                    let tn = Self::type_name(ty);
                    items.push(format!("input {name}: {tn} from {port}{range}"));
                    self.declare(name.to_string(), ty, false, false);
                }
            }
            drives = true;
        }

        let mut vars: Vec<(String, Ty)> = Vec::new();
        for i in 0..1 + self.below(3) {
            let ty = self.ty();
            let name = format!("x{i}");
            let init = self.expr(ty, 1, Ctx::Const, false);
            let range = self.range(ty);
            let tn = Self::type_name(ty);
            items.push(format!("var {name}: {tn} = {init}{range}"));
            self.declare(name.clone(), ty, false, false);
            vars.push((name, ty));
        }

        for i in 0..self.below(4) {
            let ty = self.ty();
            let name = format!("l{i}");
            let entry = self.chance(1);
            let value = self.expr(ty, 2, Ctx::Run, entry);
            let takes = value.contains("entry(") || self.names_in(&value).any(|n| n.entry);
            items.push(format!("let {name} = {value}"));
            self.declare(name, ty, false, takes);
        }
        for i in 0..self.below(3) {
            let name = format!("g{i}");
            let entry = self.chance(2);
            let value = self.boolean(2, Ctx::Run, entry);
            let takes = value.contains("entry(") || self.names_in(&value).any(|n| n.entry);
            items.push(format!("guard {name} = {value}"));
            self.declare(name, Ty::Bool, false, takes);
        }

        // The output: with a default, or set in every behaviour (now and then in none).
        let default = drives && self.chance(3);
        if drives {
            let value = if default {
                format!(" = {}", self.vec(1, Ctx::Run, false))
            } else {
                String::new()
            };
            items.push(format!(
                "output velocity: vec2 to robot.reference_velocity{value}"
            ));
        }
        let omit_output = drives && !default && self.chance(1) && self.chance(1);

        let n = 1 + self.below(5);
        for b in 0..n {
            let mut lines = Vec::new();
            for (v, ty) in vars.clone() {
                if !self.chance(1) {
                    lines.push(format!("der {v} = {}", self.expr(ty, 3, Ctx::Run, true)));
                }
            }
            if drives && !omit_output && (!default || self.chance(3)) {
                lines.push(format!("velocity = {}", self.vec(3, Ctx::Run, true)));
            }
            if self.chance(2) {
                lines.push(format!("invariant {}", self.boolean(2, Ctx::Run, true)));
            }
            items.push(format!(
                "behaviour b{b} {{\n    {}\n}}",
                lines.join("\n    ")
            ));
        }

        let first = self.below(n);
        let resets = self.resets(&vars, Ctx::Initial);
        items.push(format!("initial b{first}{resets}"));

        for _ in 0..self.below(9) {
            let source = if n > 1 && self.chance(1) {
                "any".to_string()
            } else {
                format!("b{}", self.below(n))
            };
            let target = self.below(n);
            let guard = if self.chance(2) {
                self.name(Ty::Bool, Ctx::Run)
                    .unwrap_or_else(|| self.boolean(2, Ctx::Run, true))
            } else {
                self.boolean(2, Ctx::Run, true)
            };
            let resets = self.resets(&vars, Ctx::Run);
            items.push(format!("{source} -> b{target} when {guard}{resets}"));
        }

        // Items come in any order: now and then move one.
        if items.len() > 1 && self.chance(1) {
            let (i, j) = (self.below(items.len()), self.below(items.len()));
            let item = items.remove(i);
            items.insert(j, item);
        }
        format!("automaton fuzz\n\n{}\n", items.join("\n"))
    }

    /// The declared names that occur in `text` as whole words.
    fn names_in<'s>(&'s self, text: &'s str) -> impl Iterator<Item = &'s Name> + 's {
        let words: Vec<&str> = text
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .collect();
        self.names
            .iter()
            .filter(move |n| words.contains(&n.text.as_str()))
    }
}
