//! The analysis part of `hexa check`: `--budget`, `--time-budget`, `--explain CODE`,
//! `--witness DIR`. Runs `hexa_check` on a well-formed model, adds its findings, prints the
//! explanation and the searches that are no finding (certificates, undecided searches) of a
//! code, writes confirming runs as CSV, and makes the one-line account of a file.

use super::Exit;
use clap::Args;
use hexa_check::{self as analysis, Effort};
use hexa_diag::{Code, Search, Standing};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A finding code, parsed by `Code::from_str` (its message suggests the closest code), with the
/// codes as the possible values the shell completions offer.
#[derive(Debug, Clone, Copy)]
struct CodeParser;

impl clap::builder::TypedValueParser for CodeParser {
    type Value = Code;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<Code, clap::Error> {
        let text = clap::builder::StringValueParser::new().parse_ref(cmd, arg, value)?;
        text.parse::<Code>().map_err(|e| {
            let name = arg.map_or("--explain".to_string(), |a| a.to_string());
            clap::Error::raw(
                clap::error::ErrorKind::ValueValidation,
                format!("invalid value '{text}' for '{name}': {e}\n"),
            )
            .with_cmd(cmd)
        })
    }

    fn possible_values(
        &self,
    ) -> Option<Box<dyn Iterator<Item = clap::builder::PossibleValue> + '_>> {
        let codes = Code::ALL
            .iter()
            .map(|c| clap::builder::PossibleValue::new(c.as_str()));
        Some(Box::new(codes))
    }
}

#[derive(Debug, Args)]
pub struct AnalysisArgs {
    /// Describe a finding code with a small example; with files, also list that code's
    /// certificates and undecided searches for them.
    #[arg(long, value_name = "CODE", value_parser = CodeParser, hide_possible_values = true)]
    pub explain: Option<Code>,
    /// Write each confirming run of the analysis as CSV into this directory.
    #[arg(long, value_name = "DIR")]
    pub witness: Option<PathBuf>,
    /// Boxes one proof may evaluate before it gives up (the analysis's search budget).
    #[arg(long, value_name = "N", default_value_t = analysis::Options::default().budget as u32,
          value_parser = clap::value_parser!(u32).range(1..), allow_negative_numbers = true)]
    pub budget: u32,
    /// Spend up to this time on each file (`2s`, `500ms`), its front end and compile included:
    /// the analysis runs in rounds from `--budget` up, four times the boxes each, while searches
    /// are left open; the result is the last round that finished (not deterministic: it depends
    /// on the machine's speed). `--suggest`'s check of the patched file has a budget of its own.
    #[arg(long, value_name = "T", value_parser = parse_time_budget, allow_hyphen_values = true)]
    pub time_budget: Option<Duration>,
    /// Skip the analysis (front-end findings only).
    #[arg(long)]
    pub no_analysis: bool,
    /// For the `chattering` findings, suggest a hysteresis band as a unified diff of the file
    /// (on stdout), shown only when the patched automaton checks free of chattering and runs
    /// from each witness without chattering.
    #[arg(long)]
    pub suggest: bool,
    /// Write the patched automaton of `--suggest` to this file (one FILE checked only).
    #[arg(long, value_name = "FILE")]
    pub suggest_write: Option<PathBuf>,
}

/// The longest `--time-budget`, s (a day).
const MAX_TIME_BUDGET_S: f64 = 86_400.0;

/// `--time-budget`: a positive number of seconds (`2s`, `1.5s`, `2`) or milliseconds (`500ms`),
/// at most a day.
pub(super) fn parse_time_budget(s: &str) -> Result<Duration, String> {
    let t = s.trim();
    let (num, scale) = if let Some(n) = t.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else {
        (t, 1.0)
    };
    let bad = || {
        format!("`{s}` is not a time: write seconds or milliseconds, as `2s` or `500ms`, more than 0 and at most {MAX_TIME_BUDGET_S} s")
    };
    let v: f64 = num.trim().parse().map_err(|_| bad())?;
    let secs = v * scale;
    if !(secs > 0.0 && secs <= MAX_TIME_BUDGET_S) {
        return Err(bad());
    }
    Ok(Duration::from_secs_f64(secs))
}

/// What the analysis of a file left for the account and `--format json`.
#[derive(Debug)]
pub struct Analysed {
    /// Every search that is no finding.
    pub searches: Vec<Search>,
    pub effort: Effort,
    /// The time budget it ran under.
    pub time_budget: Option<Duration>,
    /// The bands suggested for its chattering findings, not yet checked.
    pub suggestions: Vec<analysis::suggest::Suggestion>,
    /// The options it ran with (for the suggestions' check, which has a time budget of its
    /// own: `started` is not set).
    pub options: analysis::Options,
    /// `--witness DIR` could not be written: why, and what was (the findings stand).
    pub witness_error: Option<String>,
    /// The independent re-check of the proofs.
    pub recheck: analysis::recheck::Recheck,
}

impl Analysed {
    /// The searches left open: undecided, or resting on the sampled ranges.
    pub fn open(&self) -> impl Iterator<Item = &Search> {
        self.searches.iter().filter(|s| !s.standing.is_decided())
    }
}

/// Why a file was not analysed, for its account.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NotAnalysed {
    /// `--no-analysis`.
    Off,
    /// The front end found errors (or the file is malformed).
    Errors,
}

fn plural(n: usize, word: &str) -> String {
    let end = match (n, word.ends_with('h')) {
        (1, _) => "",
        (_, true) => "es",
        _ => "s",
    };
    format!("{n} {word}{end}")
}

/// `N code, M code` for the searches of one standing, by code in the table's order.
fn by_code<'a>(searches: impl Iterator<Item = &'a Search>) -> (usize, String) {
    let mut counts: Vec<(Code, usize)> = Vec::new();
    for s in searches {
        match counts.iter_mut().find(|(c, _)| *c == s.code) {
            Some((_, n)) => *n += 1,
            None => counts.push((s.code, 1)),
        }
    }
    counts.sort();
    let total = counts.iter().map(|(_, n)| n).sum();
    let parts: Vec<String> = counts.iter().map(|(c, n)| format!("{c} {n}")).collect();
    (total, parts.join(", "))
}

/// The one-line account of a checked file: its errors and warnings, and what the analysis left
/// open (by code) with the way to see it, or why it did not run.
pub fn account(
    name: &str,
    errors: usize,
    warnings: usize,
    analysed: Result<&Analysed, NotAnalysed>,
) -> String {
    let mut line = format!(
        "{name}: {}, {}",
        plural(errors, "error"),
        plural(warnings, "warning")
    );
    let a = match analysed {
        Err(NotAnalysed::Off) => return line + "; not analysed (`--no-analysis`)",
        Err(NotAnalysed::Errors) => return line + "; not analysed: the file has errors",
        Ok(a) => a,
    };
    let (undecided, u_codes) = by_code(a.open().filter(|s| s.standing == Standing::Undecided));
    let (sampled, s_codes) = by_code(a.open().filter(|s| s.standing == Standing::Sampled));
    let (assumed, a_codes) = by_code(a.open().filter(|s| s.standing == Standing::Assumed));
    if undecided + sampled + assumed == 0 {
        line.push_str("; every search decided");
    } else {
        let mut parts = Vec::new();
        if undecided > 0 {
            parts.push(format!(
                "{} not decided within the budget ({u_codes})",
                plural(undecided, "search")
            ));
        }
        if sampled > 0 {
            let verb = if sampled == 1 { "rests" } else { "rest" };
            parts.push(format!(
                "{sampled} {verb} on the sampled ranges ({s_codes})"
            ));
        }
        if assumed > 0 {
            parts.push(format!(
                "{} only if the declared ranges hold ({a_codes})",
                if assumed == 1 {
                    "1 is proved".to_string()
                } else {
                    format!("{assumed} are proved")
                }
            ));
        }
        line.push_str(&format!(
            "; {}: `hexa check --explain CODE {name}` lists them",
            parts.join(", ")
        ));
    }
    if let Some(t) = a.time_budget {
        let e = a.effort;
        line.push_str(&if e.cut_short {
            format!(
                " (the time budget of {} s ran out in the first round, at `--budget {}`: later searches were cut short)",
                hexa_diag::fmt_num(t.as_secs_f64()),
                e.budget
            )
        } else {
            format!(
                " (within the time budget of {} s: the result of `--budget {}`, round {} of {})",
                hexa_diag::fmt_num(t.as_secs_f64()),
                e.budget,
                e.round,
                e.rounds
            )
        });
    }
    line
}

/// `hexa check --explain CODE` without files.
pub fn explain_only(args: &AnalysisArgs) -> anyhow::Result<Exit> {
    if let Some(code) = args.explain {
        super::write_stdout(format!("{}\n", code.explanation()).as_bytes())?;
    }
    Ok(Exit::Clean)
}

/// Runs the analysis on a loaded file, for a run of step `dt_s`, and adds its findings, within
/// the time budget counted from `started` (when the file's check began); the explanation of
/// `--explain CODE` (unless `explained` says it was given for an earlier file) and its searches
/// go to `out`. Returns what the analysis left for the account, or why it did not run.
pub fn extend(
    args: &AnalysisArgs,
    path: &Path,
    started: std::time::Instant,
    dt_s: f64,
    loaded: &mut hexa_core::Loaded,
    out: &mut String,
    explained: &mut bool,
) -> anyhow::Result<Result<Analysed, NotAnalysed>> {
    if let Some(code) = args.explain {
        let text = code.explanation();
        if !*explained {
            out.push_str(text);
            out.push_str("\n\n");
            *explained = true;
        }
    }
    if args.no_analysis {
        return Ok(Err(NotAnalysed::Off));
    }
    let options = analysis::Options {
        budget: args.budget as usize,
        time_budget: args.time_budget,
        started: Some(started),
        dt_s,
        ..Default::default()
    };
    let Some(report) = analysis::extend(loaded, &options) else {
        return Ok(Err(NotAnalysed::Errors));
    };
    if let Some(code) = args.explain {
        for s in report.searches.iter().filter(|s| s.code == code) {
            out.push_str(&format!("{}: {s}\n", path.display()));
        }
    }
    let witness_error =
        (args.witness.as_ref()).and_then(|dir| write_witnesses(dir, path, &report.runs).err());
    Ok(Ok(Analysed {
        searches: report.searches,
        effort: report.effort,
        time_budget: args.time_budget,
        suggestions: report.suggestions,
        options: analysis::Options {
            started: None,
            ..options
        },
        witness_error,
        recheck: report.recheck,
    }))
}

/// The message of a failed re-check: a bug in hexa, with what to report.
pub fn recheck_failures(name: &str, src: &str, recheck: &analysis::recheck::Recheck) -> String {
    let mut s = String::new();
    for (claim, why) in &recheck.failures {
        let (line, col) = hexa_diag::line_col(src, claim.span.start as usize);
        s.push_str(&format!(
            "internal error: {name}:{line}:{col}: the independent re-check of a `{}` proof failed: {why}\n",
            claim.kind.as_str()
        ));
    }
    if !s.is_empty() {
        s.push_str("this is a bug in hexa, not a finding about the file: the proof is not to be trusted; please report it with the file (exit code 70)\n");
    }
    s
}

/// Writes each confirming run into `dir` as `STEM-NAME.csv`; the error says which file failed
/// and which were written before it.
fn write_witnesses(
    dir: &Path,
    path: &Path,
    runs: &[analysis::confirm::WitnessRun],
) -> Result<(), String> {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "automaton".into());
    let mut written: Vec<String> = Vec::new();
    let failed = |what: String, written: &[String]| {
        let kept = if written.is_empty() {
            "no witness file was written".to_string()
        } else {
            format!("written before: {}", written.join(", "))
        };
        Err(format!("{what}; {kept}"))
    };
    if let Err(e) = std::fs::create_dir_all(dir) {
        return failed(format!("cannot create `{}`: {e}", dir.display()), &written);
    }
    for run in runs {
        let file = dir.join(format!("{stem}-{}.csv", run.name));
        let text = || -> csv::Result<Vec<u8>> {
            let mut w = csv::Writer::from_writer(Vec::new());
            w.write_record(&run.columns)?;
            for row in run.text_rows() {
                w.write_record(&row)?;
            }
            w.into_inner().map_err(|e| e.into_error().into())
        };
        let text = match text() {
            Ok(t) => t,
            Err(e) => return failed(format!("cannot write `{}`: {e}", file.display()), &written),
        };
        if let Err(e) = super::output::write_whole(&file, &text, false) {
            return failed(format!("{e:#}"), &written);
        }
        written.push(format!("`{}`", file.display()));
    }
    Ok(())
}

/// `--suggest`: the file's bands checked (`hexa_check::suggest::check`); the diff (or, as JSON,
/// one object) for stdout, the notes for stderr, and the patched text when it passed its check.
/// `resolve` loads a patched text as the file was (the same `--set`, `--scenario` and `--dt`).
pub fn suggest(
    name: &str,
    src: &str,
    a: &Analysed,
    json: bool,
    resolve: impl FnOnce(&str) -> Option<hexa_core::Loaded>,
) -> (String, String, Option<String>) {
    use analysis::suggest;
    let (mut out, mut err) = (String::new(), String::new());
    if a.suggestions.is_empty() {
        return (out, err, None);
    }
    let suggest::Checked {
        patched,
        usable,
        verdict,
    } = suggest::check(src, &a.suggestions, &a.options, resolve);
    let mut refused = Vec::new();
    for s in a.suggestions.iter() {
        if let Some(why) = &s.refused {
            refused.push(format!(
                "no band between `{}` and `{}`: {why}",
                s.behaviours[0], s.behaviours[1]
            ));
        }
    }
    let diff = hexa_diag::unified_diff(name, src, &patched);
    if json {
        let bands: Vec<serde_json::Value> = a
            .suggestions
            .iter()
            .map(|s| {
                serde_json::json!({"behaviours": s.behaviours, "edges": s.edges,
                    "delta": s.delta, "rate_per_s": s.rate_per_s, "dt_s": s.dt_s,
                    "margin": suggest::MARGIN,
                    "refused": s.refused.as_ref().map(|r| r.to_string())})
            })
            .collect();
        let v = serde_json::json!({"kind": "suggestion", "file": name,
            "shown": verdict.is_ok(),
            "why_not": verdict.as_ref().err().map(|e| e.to_string()),
            "diff": verdict.is_ok().then_some(&diff), "bands": bands});
        out.push_str(&format!("{v}\n"));
    } else {
        for r in &refused {
            err.push_str(&format!("{name}: suggestion: {r}\n"));
        }
        match &verdict {
            Ok(()) => {
                for s in &usable {
                    err.push_str(&format!("{name}: suggestion: {}\n", s.describe()));
                }
                err.push_str(&format!(
                    "{name}: suggestion checked: the patched automaton has no chattering finding, and a run from each witness does not chatter\n"
                ));
                out.push_str(&diff);
            }
            Err(why) => err.push_str(&format!(
                "{name}: suggestion not shown: it fails its check: {why}\n"
            )),
        }
    }
    let ok = verdict.is_ok();
    (out, err, ok.then_some(patched))
}

#[cfg(test)]
mod tests {
    use super::*;
    use analysis::recheck::{Claim, Kind, Question, Recheck};

    #[test]
    fn a_failed_recheck_is_a_bug_report_at_its_place() {
        let src = "automaton a\n\nbehaviour b { }\n";
        let claim = Claim {
            kind: Kind::DeadEdge,
            span: hexa_diag::Span::new(13, 24),
            question: Question::Empty(Vec::new()),
            within: Vec::new(),
            over_reals: false,
            shifted: Vec::new(),
            boxes: Vec::new(),
        };
        assert_eq!(recheck_failures("a.ha", src, &Recheck::default()), "");
        let failed = Recheck {
            counts: Vec::new(),
            failures: vec![(claim, "its boxes do not cover the domain".into())],
        };
        let text = recheck_failures("a.ha", src, &failed);
        assert!(
            text.starts_with("internal error: a.ha:3:1: the independent re-check of a `dead-edge` proof failed: its boxes do not cover the domain\n"),
            "{text}"
        );
        assert!(
            text.contains("this is a bug in hexa, not a finding"),
            "{text}"
        );
        assert_eq!(Exit::Bug.code(), 70);
    }
}
