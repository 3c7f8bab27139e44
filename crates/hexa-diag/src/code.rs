//! Every finding code, defined once: its stable string, which phases report it, whether it makes
//! a file malformed, and its `hexa check --explain` text.
//!
//! **Invariant:** a code exists only as a row of the table below; the enum, `Code::ALL`, the
//! strings, the malformed set and the explanations are all generated from it, so no code can lack
//! an explanation or be missing from the list.

use std::fmt;
use std::str::FromStr;

/// The part of hexa that reports a code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Phase {
    /// `syntax`: text to tree.
    Syntax,
    /// `sema`: names, types, ports, parameters, `require`s.
    Sema,
    /// `graph`: the behaviour graph's structure.
    Graph,
    /// `analysis`: the checker's proofs and witnesses.
    Analysis,
    /// `exec`: the executor, as a run's error.
    Run,
    /// `world::scenario`: a scenario file.
    Scenario,
    /// The command line: a file that cannot be read.
    Cli,
}

impl Phase {
    /// The front end: what `hexa::load` reports.
    pub fn is_front_end(self) -> bool {
        matches!(self, Phase::Syntax | Phase::Sema | Phase::Graph)
    }
}

macro_rules! codes {
    ($(
        $(#[$doc:meta])*
        $variant:ident = $name:literal, malformed: $malformed:literal,
            phases: [$($phase:ident),+], explain: $text:expr;
    )+) => {
        /// A finding code. Its string (`as_str`) is stable: it is what `--format json` prints,
        /// what `--explain` takes and what the table of `docs/language.md` lists.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum Code {
            $($(#[$doc])* $variant,)+
        }

        impl Code {
            /// Every code, in the order of the table.
            pub const ALL: &'static [Code] = &[$(Code::$variant),+];

            /// The stable string: `syntax`, `dead-edge`, ...
            pub fn as_str(self) -> &'static str {
                match self {
                    $(Code::$variant => $name,)+
                }
            }

            /// Whether an error with this code makes the file malformed: no `Model` is built.
            pub fn is_malformed(self) -> bool {
                match self {
                    $(Code::$variant => $malformed,)+
                }
            }

            /// The phases that report this code.
            pub fn phases(self) -> &'static [Phase] {
                match self {
                    $(Code::$variant => &[$(Phase::$phase),+],)+
                }
            }

            /// The `hexa check --explain CODE` text: what the code means, how it is decided, and a
            /// small example that is flagged.
            pub fn explanation(self) -> &'static str {
                match self {
                    $(Code::$variant => $text,)+
                }
            }
        }
    };
}

codes! {
    /// The text does not follow the grammar.
    Syntax = "syntax", malformed: true, phases: [Syntax],
    explain: "syntax: the text does not follow the grammar.

Every syntax error in the file is reported, each at the token where the grammar stops, with what
was expected there in the language of the file (\"expected an expression\"). Comparisons do not
chain, keywords are not names, and a file begins with `automaton NAME`. A file with a syntax
error is malformed (exit 2): nothing after the parser runs.

    fall -> fall wen h < 0        // expected `when`
    fall -> fall when 0 < h < 1   // comparisons do not chain: `0 < h and h < 1`";

    /// A name, function, behaviour or port that does not exist.
    UnknownName = "unknown-name", malformed: true, phases: [Sema],
    explain: "unknown-name: a name, function, behaviour or port that does not exist.

Names live in one namespace (parameters, variables, inputs, outputs, definitions, guards,
behaviours). A close match is suggested where there is one. Malformed (exit 2).

    param speed = 1
    behaviour go { der x = sped }   // did you mean `speed`?";

    /// An expression of the wrong type.
    Type = "type", malformed: true, phases: [Sema],
    explain: "type: an expression of the wrong type.

Types are `real`, `vec2` and `bool`, with no implicit conversion: a guard is a `bool`, a `der`
has the type of its variable, `norm` takes a `vec2`, `==` between vectors does not exist.
Malformed (exit 2).

    var x: real = 0
    m -> m when x            // a guard must be a `bool`, this is a `real`";

    /// A name, assignment, port binding or `initial` given twice.
    Duplicate = "duplicate", malformed: true, phases: [Sema],
    explain: "duplicate: something that may exist once is given twice.

A name is declared once in its one namespace (a declaration may shadow a built-in:
`shadowed-builtin`); a behaviour sets each output and each `der` once; an edge resets each variable once; a port is
bound once; an automaton has one `initial`. Malformed (exit 2).

    param x = 1
    var x: real = 0          // `x` is already a parameter";

    /// Definitions, guards or parameters that depend on themselves.
    Cycle = "cycle", malformed: true, phases: [Sema],
    explain: "cycle: definitions, guards or parameters that depend on themselves.

`let`s, `guard`s and `param`s may use each other in any order, but not in a circle: each is
evaluated from what it uses. The finding lists the circle. Malformed (exit 2).

    param a = b + 1
    param b = a * 2          // a -> b -> a";

    /// A construct used where it has no meaning.
    Context = "context", malformed: true, phases: [Sema],
    explain: "context: a construct used where it has no meaning.

`der` and `:=` apply to variables only; outputs are written, never read; `entry(...)` is not
nested and has no meaning in a parameter, a requirement or `initial`; parameters, requirements,
ranges and initial values use numbers and parameters only (no `t`, `dwell`, inputs or
variables). Malformed (exit 2).

    param k = 1
    behaviour m { der k = 1 }   // `k` is a parameter, not a variable";

    /// A port used in the wrong direction, with the wrong type, or one that does not exist.
    Port = "port", malformed: true, phases: [Sema],
    explain: "port: a port used in the wrong direction or with the wrong type.

Inputs are bound `from` the input ports of the plant the automaton is checked against, and
outputs `to` its output ports, each with its type. The hexapod's (`hexa check`, `hexa run`):
inputs `robot.reference`, `robot.position`, `robot.heading`, `scenario.goal`,
`sensor.detected`, `sensor.obstacle`, `sensor.nearest`, `sensor.goal_clearance`,
`sensor.repulsion`, `sensor.blocked`, `sensor.tangent_left`, `sensor.tangent_right`,
`map.waypoint`, `map.unreachable`; output
`robot.reference_velocity`. Malformed (exit 2).

    output o: vec2 to sensor.obstacle   // a sensor port is read, not written";

    /// No `initial`.
    MissingInitial = "missing-initial", malformed: true, phases: [Sema],
    explain: "missing-initial: the automaton does not say where it starts.

Every automaton has exactly one `initial BEHAVIOUR` (with optional resets). Malformed (exit 2).

    automaton nowhere
    var x: real = 0
    behaviour m { der x = 1 }           // add `initial m`";

    /// A bad `--set` (or scenario `[params]`) override.
    Override = "override", malformed: true, phases: [Sema],
    explain: "override: a `--set NAME=VALUE` or a scenario's `[params]` entry that does not fit the automaton.

An override names a parameter of the automaton and gives it a value of the parameter's type
(`--set goal=[1, 2]` for a `vec2`). The finding is shown where the value came from: on the
command line (`--> command line:1:7`) or at the scenario's line. A `--set` of a name that is no
parameter, and a value of another type from either place, are errors: malformed (exit 2). A
scenario is a world many automata run in: its entry for a name the automaton does not declare
is a warning, and the run goes on without it.

    param gain = 1
    hexa check file.ha --set gian=2      // `file` has no parameter `gian`; did you mean `gain`?";

    /// A behaviour sets no value for an output that has no default.
    MissingOutput = "missing-output", malformed: false, phases: [Sema],
    explain: "missing-output: a behaviour sets no value for an output that has no default.

An output keeps no value between behaviours: each behaviour sets it, or the output's
declaration gives a default (`output u: vec2 to robot.reference_velocity = [0, 0]`). An error
(exit 1); the model is built.

    output u: vec2 to robot.reference_velocity
    behaviour moving { u = -p }
    behaviour still { }                  // `u` has no value in `still`";

    /// A `require` fails for the current parameters.
    Require = "require", malformed: false, phases: [Sema],
    explain: "require: a `require` fails for the current parameters.

Requirements are evaluated after the `--set` overrides, with the parameters' values; the
finding gives its message and the values it read. An error (exit 1).

    param v0 = 0.05
    param c = 1
    param eps = 10
    require c / eps <= v0, \"obstacle avoidance must not outrun the critical velocity\"";

    /// A declaration that nothing uses.
    Unused = "unused", malformed: false, phases: [Sema],
    explain: "unused: a parameter, input, definition or guard that nothing uses.

A warning; a name that starts with `_` is kept without one.

    param spare = 2          // never used: remove it, or call it `_spare`";

    /// `==` or `!=` between reals.
    ExactEquality = "exact-equality", malformed: false, phases: [Sema],
    explain: "exact-equality: `==` or `!=` between reals in a guard or an invariant.

A flowing real almost never equals a number at a step or a located event: `h == 0` is missed,
and `v != 0` almost always holds. Write a one-sided comparison, or a fat comparison with a band
(`h == 0 within 0.001`). Requirements and parameters compare constants and are exempt. A
warning.

    guard ground = h == 0                // write `h <= 0` or `h == 0 within 0.001`";

    /// A declaration whose name is a built-in's, which it shadows.
    ShadowedBuiltin = "shadowed-builtin", malformed: false, phases: [Sema],
    explain: "shadowed-builtin: a declaration named like a built-in function or name, which it hides.

A parameter, input, output, variable, definition, guard or behaviour may take the name of a
built-in (`limit`, `norm`, `pi`, `t`, `dwell`, `entry`, ...): in this file the name means the
declaration, everywhere, and the built-in cannot be used. So a new built-in never breaks a file
that already uses its name. A note, not a warning: `--deny warnings` does not make it an error;
rename the declaration to use the built-in.

    param limit = 0.3        // the parameter; `limit(v, m)` is not callable in this file";

    /// No run from `initial` can reach this behaviour.
    UnreachableBehaviour = "unreachable-behaviour", malformed: false, phases: [Graph, Analysis],
    explain: "unreachable-behaviour: no run from `initial` can reach this behaviour.

The front end reports a behaviour that no path of edges reaches from `initial`. The analysis
then removes every edge proved dead or shadowed and searches the rest of the graph from
`initial`: a behaviour left out is unreachable (proved).

    var x: real = 0 in [0, 1]
    behaviour a { der x = 1 }
    behaviour b { der x = 0 }
    initial a
    a -> b when x > 2      // dead: x never exceeds 1, so `b` is unreachable";

    /// This edge's guard can never hold where it is tried.
    DeadEdge = "dead-edge", malformed: false, phases: [Analysis],
    explain: "dead-edge: this edge's guard can never hold where it is tried.

Proved by interval evaluation of the guard over the source's domain, bisecting the box where one
interval is too coarse. The domain is every value a run can take: the declared ranges
(`in [lo, hi]`), every finite number for a variable or input declared without one, `t` and
`dwell` every time from 0, booleans both values, and the source's invariant. Witnesses are
sampled from the declared ranges or, where there is none, from defaults (positions in
[-10, 10] m per axis, the heading in [-pi, pi], other reals in [-100, 100], `t` and `dwell` in
[0, 60] s). A guard that cannot hold there but is not proved for every value is no finding:
`--explain dead-edge FILE` lists it as resting on the sampled ranges; declare the ranges to
decide it.

    var x: real = 0 in [0, 1]
    a -> b when x > 2";

    /// An earlier edge from the same behaviour always fires first.
    ShadowedEdge = "shadowed-edge", malformed: false, phases: [Analysis],
    explain: "shadowed-edge: an earlier edge from the same behaviour always fires first.

Edges are tried in file order; this edge's guard is proved to imply an earlier one's in the
source's domain (every value a run can take, as for `dead-edge`), so it never fires.

    a -> b when x > 0
    a -> c when x > 1      // whenever x > 1, x > 0 fired first";

    /// Two edges from one behaviour can hold at once.
    OverlappingEdges = "overlapping-edges", malformed: false, phases: [Analysis],
    explain: "overlapping-edges: two edges from one behaviour can hold at once; file order decides.

The witness is a point of the source's domain where both guards hold (checked with the exact
machine). Not an error: make the guards exclusive, or, where file order is meant to decide,
say so with `allow overlapping-edges` before either edge. An earlier `any` edge is a priority
by construction. The overlaps of both are listed by `--explain overlapping-edges FILE` instead
of warned about.

    a -> b when x > 0
    a -> c when x < 1      // at x = 0.5 both hold; `a -> b` fires

    allow overlapping-edges
    a -> b when x > 0      // intended: `a -> b` has priority where both hold
    a -> c when x < 1";

    /// A `within` band that one step can jump over.
    ThinFatGuard = "thin-fat-guard", malformed: false, phases: [Analysis],
    explain: "thin-fat-guard: a `within` band that one step can jump over at the speeds the flows allow.

`A == B within D` holds on a band 2D wide. If the flow changes A - B by R per second, one step
of dt moves it R*dt: with R*dt >= 2D a run can step over the band and never see the guard.
Proved safe by an interval bound on R (dual numbers over intervals); flagged with a witness
point on the band's edge.

    var x: real = 0
    behaviour a { der x = 10 }
    a -> b when x == 1 within 0.01   // 10 m/s * 0.01 s = 0.1 > 0.02";

    /// A cycle of edges that can all fire at one instant.
    InstantaneousCycle = "instantaneous-cycle", malformed: false, phases: [Analysis, Run],
    explain: "instantaneous-cycle: a cycle of edges that can all fire at one instant.

The executor would jump around the cycle until `max_jumps` and stop with an error. Proved
absent when two consecutive guards cannot hold at one instant (resets applied); flagged with a
witness replayed for 64 jumps and confirmed by a run.

    a -> b when x >= 0
    b -> a when x >= 0";

    /// Two behaviours switch on one surface with both flows pushing into it.
    Chattering = "chattering", malformed: false, phases: [Analysis],
    explain: "chattering: two behaviours switch on one surface with both flows pushing into it.

At a point of the switching surface s = 0 (for `f < g`, s = f - g; for a fat guard both band
edges), the first behaviour's flow has n.f_A pushing into the second's guard, and the second's
flow n.f_B pushes back into the first's: Filippov sliding. A run switches at every step (or at
every located event). The witness gives the state, the inputs and both normal components; the
executor, started there, confirms it with its chattering detector (\"confirmed: N switches in
T s\"). Three behaviours that chatter pairwise into a corner get one more finding where their
surfaces meet. Fix: a sliding behaviour on the surface, or hysteresis.

The absence is proved first: branch and bound over the domain shows no point where a run could
slide (both guards switching near it with dwell 0, each with a comparison on its surface that
the two flows do not move one way, interval dual numbers); `--explain chattering FILE` shows
that `no-sliding` certificate. Where the proof fails and no witness is found, the search is
undecided, or rests on the sampled ranges.

    var x: real = 1
    behaviour pos { der x = -1 }
    behaviour neg { der x = 1 }
    pos -> neg when x < 0
    neg -> pos when x > 0   // x' = -sign(x): sliding at x = 0";

    /// Switching times that can accumulate.
    Zeno = "zeno", malformed: false, phases: [Analysis],
    explain: "zeno: switching times that can accumulate.

Three results, per cycle of the graph of live edges:
- instantaneous cycles (reported as `instantaneous-cycle`);
- cycles whose runs go round in geometrically shrinking rounds (the bouncing ball, the two
  water tanks, a ball that squashes on the floor: the intervals within a round may shrink by
  different factors): a run of the executor with its Zeno detector gives the estimated accumulation
  time and the state near it;
- a non-Zeno certificate for cycles with a positive minimum dwell: a timer guard (`dwell >= T`
  proved false below some T), a hysteresis gap divided by the fastest rate of the guard's
  quantity (interval dual numbers), or a clock: a variable one edge of the cycle resets to a
  constant, that every behaviour of the cycle moves one way at most R per second, and that a
  guard of the cycle needs to have moved D from there (a round takes D / R); or, for a cycle
  that goes round once at most, that right after one edge the next guard needs a comparison
  to change which the flow moves only away from its other truth. With a file,
  `--explain zeno FILE` lists the certificates.

    behaviour fall { der h = v  der v = -g  invariant h >= 0 }
    fall -> fall when h <= 0 and v < 0 do v := -e * v";

    /// An expression that can be NaN or infinite where it is used.
    UndefinedValue = "undefined-value", malformed: false, phases: [Sema, Analysis, Run],
    explain: "undefined-value: an expression that can be NaN or infinite where it is used.

The front end evaluates parameters and constant initial values: one that is NaN or infinite is
an error (exit 1). The analysis searches each program over the domain where the executor runs
it: outputs and flows over the behaviour's flow domain (no outgoing guard holds), guards over
its ranges and invariant, resets where their edge fires, each over every value a run can take
(as for `dead-edge`). Proved defined by interval evaluation, which knows what the domain's
comparisons say (where `norm(e) < r` is false, norm(e) ≥ r, so a division by it is defined) and
that a component of e/|e| is in [-1, 1]; flagged with a point where the compiled code traps
(0/0, x/0, ln or sqrt of a negative, `clamp` with lo > hi), sampled from the declared or default
ranges or, for a single point or a thin set where an operation is undefined (the zero of a
divisor, `unit([0, 0])`, `line_dist` with a = b, `limit([0, 0], 0)`), solved for by Newton steps
from samples. Such a point is in the behaviour's domain; whether a run reaches it is not
established: exclude it with an invariant or a guard if none can. Without declared ranges a sum
or product of variables may overflow for huge values, and the proof then rests on the sampled
ranges (`--explain undefined-value FILE` says so). A
run stops with this code at the first value that is not a finite number.

    param n = ln(-1)                      // an error: no finite value
    let u = (goal - p) / norm(goal - p)   // 0/0 at p = goal unless an edge leaves first";

    /// A reset or a flow can take a variable outside its declared range.
    RangeBroken = "range-broken", malformed: false, phases: [Analysis],
    explain: "range-broken: a reset or a flow can take a variable outside its declared range.

A variable declared `in [lo, hi]` is an assumption the proofs use (`dead-edge`, `shadowed-edge`,
the certificates): the checker holds the file to it. Assuming every declared range holds, it
searches each reset of the variable for a point where the edge fires and the new value is outside
the range, and each behaviour that moves it for a point of the range's edge, in the behaviour's
flow domain (no edge of it holds there), where the flow points out; the initial value is checked
too. A point found is the finding, witnessed with the exact machine (whether a run reaches it is
not established); a range proved kept is used as before. A range the file can break, or that is
not proved kept, is no assumption: proofs then cover every finite value of the variable (its
range is where witnesses are sampled first; a witness may lie past it), and a proof that holds only with the range stands
as \"proved only if the declared ranges hold\" (`proved-if-the-declared-ranges-hold`), which
`--deny undecided` counts as open. An input's range is the plant's promise, which the automaton
cannot break: it is used as declared, and a run reports a sensed value outside it.

    var x: real = 0 in [0, 1]
    behaviour a { der x = 1 }          // x passes 1: no edge of `a` holds there
    behaviour b { der x = 0 }
    a -> b when x > 2                  // not proved dead: x can exceed 1";

    /// A run's invariant fails and no edge is enabled.
    Blocked = "blocked", malformed: false, phases: [Run],
    explain: "blocked: a run's invariant fails and no edge is enabled.

The executor relaxes an invariant by `--inv-tol` and locates the crossing; when the invariant
still fails and no edge out of the behaviour holds, the run cannot go on and stops with this
error (exit 1). Give the behaviour an edge that holds where the invariant ends.

    behaviour fall { der h = -1  invariant h >= 0 }
    fall -> rest when h <= -1             // h stops at 0; this guard never holds there";

    /// Too many events within one step.
    EventFlood = "event-flood", malformed: false, phases: [Run],
    explain: "event-flood: too many located events within one step.

The executor locates every guard crossing inside a step by bisection; a step with more than
`max_events_per_step` (100,000) events does not settle, and the run stops with this error
(exit 1). Usually a switching surface that the run crosses back and forth without end, with
the chattering detector set to warn (`--on-chatter warn`): see `chattering`.

    error[event-flood]: 100001 events within one step at t = 2.500000 s; the switching does not settle";

    /// The robot model refused a step.
    Robot = "robot", malformed: false, phases: [Run],
    explain: "robot: the hexapod model refused a step.

A run that drives the robot stops with this error (exit 1) when the stepper cannot follow the
command: a foot target outside its leg's reach, a singular leg (Eq. 13), or a value that is not
finite. The message gives the time, the leg and the target.

    error[robot]: the robot model failed at t = 12.340000 s: leg 3: target (...) m in the leg frame: out of reach";

    /// A run option outside its range.
    Options = "options", malformed: false, phases: [Run],
    explain: "options: a run's option is outside the range the executor can work with.

`dt` and the time limit are finite and at least 1e-9 s, `max_jumps` is from 1 up to its limit,
`event_tol` lies between the executor's time slack (1e-12 s) and `dt`, `max_events_per_step` is
at least 1, the chattering count at least 2 and its window finite and positive. The executor
refuses to start a run with others (`Executor::new`); `hexa run` checks its options first and
names the command-line option (exit 2).

    hexa run automata/thermostat.ha --event-tol 1   // --event-tol must be ... below dt, not 1";

    /// A scenario file with an unknown key or a bad value.
    Scenario = "scenario", malformed: true, phases: [Scenario],
    explain: "scenario: a scenario file (`--scenario S.toml`) with an unknown key or a bad value.

The finding gives the key's path and its line and column in the TOML file; the run does not
start (exit 2).

    [robot]
    gait = \"gallop\"                       # not `tripod`, `diagonal` or `wave`";

    /// A file that cannot be read.
    Io = "io", malformed: true, phases: [Cli],
    explain: "io: a file that cannot be read as a `.ha` file.

A missing file, a directory, an empty file or bytes that are not UTF-8 text; the message says
which (exit 2).

    hexa check no_such_file.ha            // cannot read `no_such_file.ha`: no such file";
}

impl Code {
    /// Whether some phase of the front end (`hexa::load`) reports this code.
    pub fn is_front_end(self) -> bool {
        self.phases().iter().any(|p| p.is_front_end())
    }

    /// Whether the analysis (`hexa check` after the front end) reports this code.
    pub fn is_analysis(self) -> bool {
        self.phases().contains(&Phase::Analysis)
    }
}

impl fmt::Display for Code {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl serde::Serialize for Code {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> serde::Deserialize<'de> for Code {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Code, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// A string that is no code: `hexa check --explain` names the known ones.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a finding code; codes: {codes}", codes = Code::ALL.iter().map(|c| c.as_str()).collect::<Vec<_>>().join(", "))]
pub struct UnknownCode(pub String);

impl FromStr for Code {
    type Err = UnknownCode;

    fn from_str(s: &str) -> Result<Code, UnknownCode> {
        Code::ALL
            .iter()
            .copied()
            .find(|c| c.as_str() == s)
            .ok_or_else(|| UnknownCode(s.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_has_a_unique_string_that_parses_back() {
        for (i, c) in Code::ALL.iter().enumerate() {
            assert_eq!(c.as_str().parse::<Code>(), Ok(*c));
            assert!(
                Code::ALL[..i].iter().all(|d| d.as_str() != c.as_str()),
                "{c} twice"
            );
            assert!(c
                .as_str()
                .chars()
                .all(|ch| ch.is_ascii_lowercase() || ch == '-'));
        }
        assert!("no-such-code".parse::<Code>().is_err());
    }

    #[test]
    fn every_code_has_an_explanation_with_an_example() {
        for c in Code::ALL {
            let t = c.explanation();
            assert!(t.starts_with(&format!("{c}: ")), "{c}");
            assert!(
                t.lines().any(|l| l.starts_with("    ")),
                "{c} has no example"
            );
            assert!(!c.phases().is_empty(), "{c}");
        }
    }

    #[test]
    fn the_malformed_codes_are_the_front_ends_structural_errors() {
        let malformed: Vec<&str> = Code::ALL
            .iter()
            .filter(|c| c.is_front_end() && c.is_malformed())
            .map(|c| c.as_str())
            .collect();
        assert_eq!(
            malformed,
            [
                "syntax",
                "unknown-name",
                "type",
                "duplicate",
                "cycle",
                "context",
                "port",
                "missing-initial",
                "override"
            ]
        );
    }
}
