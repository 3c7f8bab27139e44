//! `hexa check --suggest`: for each `chattering` finding, a hysteresis band on the switching
//! surface, and its check.
//!
//! Two behaviours A and B chatter on the surface s = 0 of a comparison in the guard of A → B
//! (and one in the guard of B → A) when both flows push into it. A band of half-width δ moves
//! the two surfaces apart: A → B fires only δ past the surface, B → A only δ back on A's side.
//! Each stay then crosses the band, 2δ wide; one step of `dt` moves s by at most r·dt, r the
//! larger of |∇s·f_A| and |∇s·f_B| at the witness. The smallest band one step cannot cross has
//! δ = r·dt/2; the suggestion takes [`MARGIN`] times that, rounded up to two significant digits.
//!
//! The edit is textual, on the comparisons the two guards cross: `l < r` becomes `l < r - δ`,
//! `l > r` becomes `l > r + δ` (a literal right side is folded: `x < 0` becomes `x < -0.02`), so
//! that the guard is stricter. A comparison written in a `let` or a named guard (shared by
//! other expressions) or a fat guard is not edited: no suggestion then ([`Suggestion::refused`]).
//! A suggestion is shown only when it passes its check ([`check`]: the file patched, loaded again
//! as it was, and [`verify`]): the patched automaton has no `chattering` finding, and from each
//! witness a confirming run does not chatter and switches less than once a step (a band that
//! one step crosses leaves Filippov's condition false, but not the switching).

use super::space::Space;
use hexa_core::sema::model::*;
use hexa_core::Loaded;
use hexa_diag::{Code, Diagnostic};
use hexa_exec::surface::Filippov;
use hexa_exec::{self as exec, End};
use hexa_syntax::ast::{BinaryOp, Span};

/// The band's half-width over the smallest one step cannot cross.
pub const MARGIN: f64 = 2.0;

/// A text edit: replace the bytes of `span` by `text`.
#[derive(Debug, Clone, PartialEq)]
pub struct Edit {
    pub span: Span,
    pub text: String,
}

/// The hysteresis band suggested for one `chattering` finding.
#[derive(Debug, Clone, PartialEq)]
pub struct Suggestion {
    /// The behaviours A and B, by name.
    pub behaviours: [String; 2],
    /// The edges A → B and B → A, as `a -> b`.
    pub edges: [String; 2],
    /// The span of the finding (the guard of A → B).
    pub span: Span,
    /// δ, in the units of the surface function.
    pub delta: f64,
    /// r: the larger of |∇s·f_A| and |∇s·f_B| at the witness, per second.
    pub rate_per_s: f64,
    pub dt_s: f64,
    /// The edits; empty when refused.
    pub edits: Vec<Edit>,
    /// Why no band is suggested.
    pub refused: Option<NoBand>,
    /// The witness (A and the state slots) a confirming run starts from.
    pub witness: (BehaviourId, Vec<f64>),
}

impl Suggestion {
    /// One line: the band, and where its width comes from.
    pub fn describe(&self) -> String {
        format!(
            "a hysteresis band of half-width δ = {} between `{}` and `{}` ({} and {}): one step of {} s moves the surface function by at most {} at the witness, so a band of 2δ > {} cannot be crossed in a step (δ is {} times the smallest such half-width, rounded up)",
            exec::fmt_real(self.delta),
            self.behaviours[0],
            self.behaviours[1],
            self.edges[0],
            self.edges[1],
            hexa_diag::fmt_num(self.dt_s),
            hexa_diag::fmt_num(self.rate_per_s * self.dt_s),
            hexa_diag::fmt_num(self.rate_per_s * self.dt_s),
            MARGIN
        )
    }
}

/// Why no band is suggested for a `chattering` finding.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoBand {
    /// Neither flow moves the surface function at the witness.
    #[error("the flows do not move the surface function at the witness (rate {}), so no band width follows from them", hexa_diag::fmt_num(*rate))]
    Still { rate: f64 },
    /// The comparison the edge switches on has no place in the file.
    #[error("the comparison has no place in the file")]
    NoPlace,
    /// The comparison is not in the edge's guard (a `let` or named guard others share), or
    /// the guard is a fat guard.
    #[error("the comparison `{edge}` switches on is written outside its guard (in a `let` or named guard that other expressions share), or is a fat guard")]
    Shared { edge: String },
    /// The edge switches on `==` or `!=`.
    #[error("the guard of `{edge}` switches on `==` or `!=`, which a band does not widen")]
    Equality { edge: String },
}

/// Why suggestions are not shown: they fail their check.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Failed {
    #[error("no chattering finding has a band to suggest")]
    NoBand,
    /// The patched text, loaded as the file was, gives no model.
    #[error("the patched file does not load")]
    DoesNotLoad,
    #[error("the patched file has errors (the edits do not type)")]
    Errors,
    /// The check of the patched automaton ran out of its time budget before it decided.
    #[error("the check of the patched automaton ran out of its time budget")]
    OutOfTime,
    /// The check of the patched automaton has `chattering` findings: how many, the first's
    /// message.
    #[error("the patched automaton still chatters ({count} finding{}: {first})", if *count == 1 { "" } else { "s" })]
    StillChatters { count: usize, first: String },
    /// A run from the witness of `edge` chatters, is Zeno or fails; the finding or error in
    /// words.
    #[error(
        "a run of the patched automaton from the witness of `{edge}` still chatters: {finding}"
    )]
    RunChatters { edge: String, finding: String },
    #[error("a run of the patched automaton from the witness of `{edge}` is Zeno: {finding}")]
    RunZeno { edge: String, finding: String },
    #[error("a run of the patched automaton from the witness of `{edge}` failed: {error}")]
    RunFailed { edge: String, error: String },
    /// A run from the witness of `edge` switches at least once a step on average: a stay is
    /// shorter than a step, so the band is narrower than a step's motion (no chattering by
    /// Filippov's condition, which a band leaves false, but the switching the band was to end).
    #[error("a run of the patched automaton from the witness of `{edge}` switches {switches} times in {steps} steps: the band is narrower than one step's motion")]
    RunSwitchesEveryStep {
        edge: String,
        switches: u64,
        steps: u64,
    },
}

/// A file's suggestions checked ([`check`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Checked {
    /// The file with the edits of every suggestion not refused.
    pub patched: String,
    /// Those suggestions.
    pub usable: Vec<Suggestion>,
    /// Whether they pass their check, and why not.
    pub verdict: Result<(), Failed>,
}

/// The pipeline of `hexa check --suggest`: the suggestions not refused patched into `src`, the
/// patched text loaded by `reload` as the file was (the same overrides, scenario and step;
/// `None` when it cannot be configured so), and, when it loads without errors, [`verify`]'s
/// check with `options`.
pub fn check(
    src: &str,
    suggestions: &[Suggestion],
    options: &super::Options,
    reload: impl FnOnce(&str) -> Option<Loaded>,
) -> Checked {
    let usable: Vec<Suggestion> = (suggestions.iter())
        .filter(|s| s.refused.is_none())
        .cloned()
        .collect();
    let patched = patch(src, &usable);
    let verdict = if usable.is_empty() {
        Err(Failed::NoBand)
    } else {
        match reload(&patched) {
            None => Err(Failed::DoesNotLoad),
            Some(l) if l.has_errors() => Err(Failed::Errors),
            Some(l) => match &l.model {
                None => Err(Failed::DoesNotLoad),
                Some(m) => verify(m, &usable, options),
            },
        }
    };
    Checked {
        patched,
        usable,
        verdict,
    }
}

/// `x` rounded up (away from 0) to two significant digits: the number whose decimal text has
/// two digits and reads back as at least `x`.
fn round_up(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let e = x.log10().floor() as i32 - 1;
    let mut digits = (x / 10f64.powi(e)).ceil() as i64;
    loop {
        let r: f64 = format!("{digits}e{e}").parse().unwrap_or(x);
        if r >= x {
            return r;
        }
        digits += 1;
    }
}

/// The edit that makes the comparison at `pc` of the guard of `e` stricter by `delta`.
fn stricter(sp: &Space, e: EdgeId, pc: usize, delta: f64) -> Result<Edit, NoBand> {
    let model = sp.model;
    let code = &sp.code.edges[e.index()].guard;
    let site = code.ops()[pc].site().ok_or(NoBand::NoPlace)?;
    let span = sp.code.sites[site as usize].span;
    let guard = &model.edges[e.index()].guard;
    let mut found = None;
    guard.walk(&mut |x| {
        if x.span == span {
            if let TExprKind::Binary(op, _, r) = &x.kind {
                found = Some((*op, r.as_ref()));
            }
        }
    });
    let edge = model.edge_label(e);
    let Some((op, r)) = found else {
        return Err(NoBand::Shared { edge });
    };
    let sign = match op {
        BinaryOp::Lt | BinaryOp::Le => -1.0,
        BinaryOp::Gt | BinaryOp::Ge => 1.0,
        _ => return Err(NoBand::Equality { edge }),
    };
    let d = exec::fmt_real(delta);
    Ok(match r.kind {
        TExprKind::Const(Value::Real(c)) => Edit {
            span: r.span,
            text: exec::fmt_real(c + sign * delta),
        },
        _ => Edit {
            span: Span {
                start: r.span.end,
                end: r.span.end,
            },
            text: if sign < 0.0 {
                format!(" - {d}")
            } else {
                format!(" + {d}")
            },
        },
    })
}

/// The band for a chattering pair found at `x` in `a` with the test's result `w`.
pub fn hysteresis(
    sp: &Space,
    a: BehaviourId,
    e1: EdgeId,
    x: &[f64],
    w: &Filippov,
    dt_s: f64,
) -> Suggestion {
    let model = sp.model;
    let b = model.edges[e1.index()].target;
    let rate = w.rate_a.abs().max(w.rate_b.abs());
    let delta = round_up(MARGIN * rate * dt_s / 2.0);
    let mut s = Suggestion {
        behaviours: [
            model.behaviours[a.index()].name.clone(),
            model.behaviours[b.index()].name.clone(),
        ],
        edges: [model.edge_label(e1), model.edge_label(w.e2)],
        span: model.edges[e1.index()].guard.span,
        delta,
        rate_per_s: rate,
        dt_s,
        edits: Vec::new(),
        refused: None,
        witness: (a, x.to_vec()),
    };
    if !(delta.is_finite() && delta > 0.0) {
        s.refused = Some(NoBand::Still { rate });
        return s;
    }
    match (
        stricter(sp, e1, w.pc, delta),
        stricter(sp, w.e2, w.pc2, delta),
    ) {
        (Ok(x1), Ok(x2)) => s.edits = vec![x1, x2],
        (Err(why), _) | (_, Err(why)) => s.refused = Some(why),
    }
    s
}

/// `src` with the edits of every suggestion applied; two edits of one place keep the widest
/// band (the later suggestion's edit is dropped unless it is the only one there).
pub fn patch(src: &str, suggestions: &[Suggestion]) -> String {
    let mut edits: Vec<(&Edit, f64)> = Vec::new();
    for s in suggestions.iter().filter(|s| s.refused.is_none()) {
        for e in &s.edits {
            match edits.iter_mut().find(|(x, _)| x.span == e.span) {
                Some(slot) if slot.1 < s.delta => *slot = (e, s.delta),
                Some(_) => {}
                None => edits.push((e, s.delta)),
            }
        }
    }
    edits.sort_by_key(|(e, _)| std::cmp::Reverse(e.span.start));
    let mut out = src.to_string();
    for (e, _) in edits {
        out.replace_range(e.span.range(), &e.text);
    }
    out
}

/// The check of suggestions on the patched automaton `patched` (checked with `options`): no
/// `chattering` finding there, and from each witness a confirming run that does not chatter,
/// is not Zeno and switches less than once a step. `Err` says why not.
pub fn verify(
    patched: &Model,
    suggestions: &[Suggestion],
    options: &super::Options,
) -> Result<(), Failed> {
    let report = super::analyse(patched, options);
    if report.effort.cut_short {
        return Err(Failed::OutOfTime);
    }
    let left: Vec<&Diagnostic> = report
        .diagnostics
        .iter()
        .filter(|d| d.code == Code::Chattering)
        .collect();
    if let Some(d) = left.first() {
        return Err(Failed::StillChatters {
            count: left.len(),
            first: d.message.clone(),
        });
    }
    let code = hexa_core::ir::compile(patched, hexa_core::ir::CompileOptions::default());
    let sp = Space::new(patched, &code, options.horizon_s);
    for (k, s) in suggestions.iter().enumerate() {
        let run_options = super::confirm::chatter_options(options);
        let (a, x) = &s.witness;
        let (summary, _) =
            super::confirm::run_from(&sp, x, *a, run_options, format!("suggestion-{}", k + 1));
        let edge = s.edges[0].clone();
        match (&summary.end, &summary.zeno) {
            (End::Chattering(f), _) => {
                let finding = f.describe(patched);
                return Err(Failed::RunChatters { edge, finding });
            }
            (_, Some(z)) => {
                let finding = z.describe(patched);
                return Err(Failed::RunZeno { edge, finding });
            }
            (End::Error(e), _) => {
                let error = e.message(patched);
                return Err(Failed::RunFailed { edge, error });
            }
            _ => {}
        }
        let (switches, steps) = (summary.switches.iter().sum::<u64>(), summary.steps);
        if switches > 0 && switches >= steps {
            return Err(Failed::RunSwitchesEveryStep {
                edge,
                switches,
                steps,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_up_keeps_two_digits_and_never_rounds_down() {
        assert_eq!(round_up(0.000498), 0.0005);
        assert_eq!(round_up(0.0123), 0.013);
        assert_eq!(round_up(5.0), 5.0);
        for x in [1e-7, 3.3333e-4, 0.0999, 12.34, 7.77e5] {
            assert!(round_up(x) >= x && round_up(x) <= 1.1 * x, "{x}");
        }
    }
}
