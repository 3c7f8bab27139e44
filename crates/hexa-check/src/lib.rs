//! `analysis`: the checker's proofs and witnesses over the compiled form of an automaton.
//!
//! Interval evaluation (with bisection of the domain) proves, over every value a run can take
//! (declared ranges, else every finite number); sampling and local search find witnesses, in the
//! declared ranges or documented defaults (`space`); a result that holds only there is no proof
//! (`Standing::Sampled`); dual numbers give the gradients of guard surfaces and the rate of a guard quantity
//! along a flow; the executor confirms chattering, Zeno and instantaneous-cycle witnesses.
//! Findings are `Diagnostic`s with their standing, witnesses and certificate as data; the searches
//! that are no finding are `Search` records. Nothing here does I/O: the CLI renders both and
//! writes the witness runs.
//!
//! One file per concern: `interval` and `interp` (the value domains and the interpreter over
//! `ir::vm::Op`), `space` (the state box, predicates, branch and bound), `ranges` (the declared ranges, checked
//! before anything assumes them), `edges` (dead, shadowed,
//! overlapping edges and unreachable behaviours), `chatter` (Filippov sliding), `zeno`
//! (instantaneous cycles, contracting cycles, non-Zeno certificates), `values` (undefined values
//! and thin fat guards), `confirm` (the point-mass plant and the confirming runs), `suggest`
//! (hysteresis bands for chattering findings, and their check).

pub mod chatter;
pub mod confirm;
pub mod edges;
pub mod facts;
pub mod ranges;
pub mod recheck;
pub mod sliding;
pub mod space;
pub mod suggest;
pub mod values;
pub mod zeno;

pub use confirm::{PointMass, WitnessRun};

use hexa_core::ir::{self, CompileOptions};
use hexa_core::sema::model::Model;
use hexa_diag::{Diagnostic, Search};
use space::{Rng, Space};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// How hard the analysis tries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Boxes one proof may evaluate before it gives up (`--budget`), per stage: inside the
    /// sample box, then over the whole domain.
    pub budget: usize,
    /// The time the whole analysis of one model may take (`--time-budget`). The analysis then
    /// runs in rounds, from `budget` up, each round with four times the boxes of the one before,
    /// while searches are left open and time is left; the result is that of the last round that
    /// finished, which is what `budget` set to that round's boxes gives (`Report::effort`). A
    /// round the time runs out in is dropped, but for the first, whose searches are then cut
    /// short. Which round is reached depends on the machine: the result is deterministic only
    /// without a time budget. It counts from `started`, compile included.
    pub time_budget: Option<std::time::Duration>,
    /// When the time budget started counting: the start of the whole check (`hexa check`'s
    /// file, the language server's text), so that the front end's time is within it too;
    /// `None`: when the analysis starts.
    pub started: Option<Instant>,
    /// Random points tried before a search bisects, and candidate points per local search.
    pub samples: usize,
    /// The run's step, s (for `thin-fat-guard`).
    pub dt_s: f64,
    /// The range `t` and `dwell` are sampled from (proofs cover every time from 0), and the
    /// length of confirming runs from an initial state, s.
    pub horizon_s: f64,
    /// Run the executor to confirm witnesses.
    pub confirm: bool,
    pub seed: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            budget: 1000,
            time_budget: None,
            started: None,
            samples: 32,
            dt_s: hexa_exec::DEFAULT_DT_S,
            horizon_s: hexa_exec::DEFAULT_UNTIL_S,
            confirm: true,
            seed: 0x5eed_4e8a,
        }
    }
}

/// What the analysis found.
#[derive(Debug, Clone, Default)]
pub struct Report {
    pub diagnostics: Vec<Diagnostic>,
    /// The searches that are no finding: certificates, priority overlaps, undecided questions.
    pub searches: Vec<Search>,
    /// Confirming runs, for `--witness DIR`.
    pub runs: Vec<WitnessRun>,
    /// A hysteresis band per `chattering` finding between two behaviours (`hexa check
    /// --suggest`), not yet checked (`suggest::verify`).
    pub suggestions: Vec<suggest::Suggestion>,
    /// Searches run (branch and bound or local search).
    pub searches_run: usize,
    pub effort: Effort,
    /// The proofs as data: every proof of the kinds `recheck` knows, with its boxes.
    pub claims: Vec<recheck::Claim>,
    /// The independent re-check of `claims` (`recheck`).
    pub recheck: recheck::Recheck,
}

/// The effort behind a report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Effort {
    /// The boxes per proof stage of the round the report comes from (`Options::budget`, or
    /// what a time budget reached).
    pub budget: usize,
    /// The round the report comes from, from 1.
    pub round: usize,
    /// Rounds run under a time budget (1 without one), a dropped last one included.
    pub rounds: usize,
    /// The time budget ran out during the round the report comes from: searches after that
    /// were cut short (undecided).
    pub cut_short: bool,
}

impl Report {
    /// Whether a search was left open: undecided, or resting on the sampled ranges.
    pub fn has_open_searches(&self) -> bool {
        self.searches.iter().any(|s| !s.standing.is_decided())
    }
}

/// The largest budget rounds under a time budget go up to.
const MAX_ROUND_BUDGET: usize = 1 << 30;

/// The shared state of one analysis.
pub struct Ctx {
    pub options: Options,
    pub report: Report,
}

impl Ctx {
    pub fn push(&mut self, d: Diagnostic) {
        self.report.diagnostics.push(d);
    }
    pub fn record(&mut self, s: Search) {
        self.report.searches.push(s);
    }
    pub fn count_search(&mut self) {
        self.report.searches_run += 1;
    }
    /// Keeps the proof the search just made (`Space::take_cover`) as a claim.
    pub fn claim(
        &mut self,
        sp: &Space,
        kind: recheck::Kind,
        span: hexa_diag::Span,
        question: recheck::Question,
        within: Vec<(usize, [f64; 2])>,
    ) {
        let boxes = sp.take_cover();
        self.report.claims.push(recheck::Claim {
            kind,
            span,
            question,
            within,
            over_reals: false,
            shifted: sp.shifted().to_vec(),
            boxes,
        });
    }
}

/// The analysis step of a check (`hexa check`, and the language server's diagnostics): runs
/// [`analyse`] on the loaded file's model when the front end found it well-formed and free of
/// errors, and adds its findings to `loaded.diagnostics`, kept in span order. Returns the rest
/// of the report (its `diagnostics` moved out), or `None` when the analysis did not run.
pub fn extend(loaded: &mut hexa_core::Loaded, options: &Options) -> Option<Report> {
    extend_unless(loaded, options, None)
}

/// [`extend`], stopped early where `cancel` is set (see [`analyse_unless`]).
pub fn extend_unless(
    loaded: &mut hexa_core::Loaded,
    options: &Options,
    cancel: Option<&AtomicBool>,
) -> Option<Report> {
    let model = loaded.model.as_ref().filter(|_| !loaded.has_errors())?;
    let mut report = analyse_unless(model, options, cancel);
    loaded.diagnostics.append(&mut report.diagnostics);
    loaded
        .diagnostics
        .sort_by_key(|d| (d.span.start, d.span.end));
    Some(report)
}

/// Runs every analysis on a checked model, within `options.budget` per proof, or in rounds of
/// growing budgets within `options.time_budget` (see `Options`).
pub fn analyse(model: &Model, options: &Options) -> Report {
    analyse_unless(model, options, None)
}

/// [`analyse`], stopped early where another thread sets `cancel` (the language server, when an
/// edit makes the text stale): every search polls it as it polls the deadline, and the report
/// is then that of a round cut short, its open searches undecided.
pub fn analyse_unless(model: &Model, options: &Options, cancel: Option<&AtomicBool>) -> Report {
    analyse_as_decided(model, options, cancel, &mut |_| {})
}

/// [`analyse_unless`], telling `decided` the findings as they are decided: those of the first
/// round after each of its analyses (ranges, edges, chattering, Zeno, values), then those of
/// each later round that replaces it (not in span order). What `decided` was told last is
/// the report's `diagnostics`, unless the analysis was cancelled.
pub fn analyse_as_decided(
    model: &Model,
    options: &Options,
    cancel: Option<&AtomicBool>,
    decided: &mut dyn FnMut(&[Diagnostic]),
) -> Report {
    let deadline = options
        .time_budget
        .map(|t| options.started.unwrap_or_else(Instant::now) + t);
    let code = ir::compile(model, CompileOptions::default());
    let stop = space::Stop { deadline, cancel };
    if deadline.is_none() {
        let mut r = round(model, &code, options, stop, decided);
        r.recheck = recheck::recheck_until(model, &code, &r.claims, stop);
        return r;
    }
    let mut best = round(model, &code, options, stop, decided);
    let mut budget = options.budget.max(1);
    let mut rounds = 1;
    while !best.effort.cut_short && best.has_open_searches() && budget < MAX_ROUND_BUDGET {
        budget = budget.saturating_mul(4).min(MAX_ROUND_BUDGET);
        rounds += 1;
        let next = round(
            model,
            &code,
            &Options { budget, ..*options },
            stop,
            &mut |_| {},
        );
        if next.effort.cut_short {
            break;
        }
        best = next;
        decided(&best.diagnostics);
        best.effort.round = rounds;
    }
    best.effort.rounds = rounds;
    best.recheck = recheck::recheck_until(model, &code, &best.claims, stop);
    best
}

/// One analysis at `options.budget`, its searches stopped by `stop`.
/// `decided` is told the findings so far after each analysis.
fn round(
    model: &Model,
    code: &ir::Compiled,
    options: &Options,
    stop: space::Stop,
    decided: &mut dyn FnMut(&[Diagnostic]),
) -> Report {
    let mut cx = Ctx {
        options: *options,
        report: Report::default(),
    };
    let mut rng = Rng::new(options.seed);
    // The declared ranges first: what the rest may assume.
    let broken = ranges::analyse(model, code, stop, &mut cx, &mut rng);
    decided(&cx.report.diagnostics);
    let sp = Space::with_broken(model, code, options.horizon_s, &broken).with_stop(stop);
    let live = edges::analyse(&sp, &mut cx, &mut rng);
    decided(&cx.report.diagnostics);
    let chattering = chatter::analyse(&sp, &live, &mut cx, &mut rng);
    decided(&cx.report.diagnostics);
    zeno::analyse(&sp, &live, &chattering, &mut cx, &mut rng);
    decided(&cx.report.diagnostics);
    values::analyse(&sp, &mut cx, &mut rng);
    ranges::assumed(&sp, &mut cx.report.searches);
    cx.report
        .diagnostics
        .sort_by_key(|d| (d.span.start, d.span.end));
    decided(&cx.report.diagnostics);
    cx.report.effort = Effort {
        budget: options.budget,
        round: 1,
        rounds: 1,
        cut_short: sp.timed_out(),
    };
    cx.report
}
