//! `hexa check`: read each file, resolve its configuration (`hexa_sim::config`: the front end with the
//! overrides of `--set` and `--scenario`), run the analysis, print the findings, and decide the
//! exit code.

use super::{AfterWork, Exit};
use clap::{Args, ValueEnum};
use hexa_core::sema::Override;
use hexa_diag::json::Finding;
use hexa_diag::render_json_searches;
use hexa_sim::config::{Config, Render, Request, Setting, Sources};
use std::io::{BufWriter, Write};
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// As rustc prints them, to stderr.
    Human,
    /// One JSON object per finding and line, to stdout.
    Json,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Deny {
    /// Treat warnings as errors.
    Warnings,
    /// Treat a search left open (not decided within the budget, or resting on the sampled
    /// ranges) as an error.
    Undecided,
}

/// Check `.ha` files: syntax, names, types, ports, requirements and the behaviour graph.
#[derive(Debug, Args)]
#[command(
    after_help = "Each file ends with a line on stderr: its errors and warnings, and how many searches of the analysis were left open (not decided within the budget, or resting on the sampled ranges), by code; `--explain CODE FILE` lists them. With `--format json` each open search is also a line on stdout, `\"kind\": \"search\"` (findings are `\"kind\": \"finding\"`).\n\nExamples:\n  hexa check automata/navigation.ha\n  hexa check automata/*.ha --deny warnings --deny undecided\n  hexa check automata/navigation.ha --time-budget 2s\n  hexa check automata/navigation.ha --set v0=0.01 --format json\n  hexa check automata/navigation.ha --scenario examples/scenarios/sim2.toml\n\nExit codes: 0 no finding is an error, 1 one is (with `--deny undecided`, also an open search), or the witnesses, the suggestion, stdout or stderr cannot be written after the check, 2 a file cannot be read, parsed or typed, or the command line is wrong."
)]
pub struct CheckArgs {
    /// The `.ha` files to check.
    #[arg(required_unless_present = "explain", value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Override a parameter: `NAME=VALUE`, VALUE a real or `[x, y]` (repeatable; wins over the
    /// scenario's `[params]`).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = super::parse_override)]
    pub set: Vec<Override>,
    /// A scenario (TOML) whose `[params]` and `dt` apply as in `hexa run`, so that the automaton
    /// checked is the one that runs there. Without it, the file's own values.
    #[arg(long, value_name = "S.toml")]
    pub scenario: Option<PathBuf>,
    /// The run's step, s, for the findings that depend on it (`thin-fat-guard`, the confirming
    /// runs): default the scenario's, else 0.01; at least 1e-9.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// How to print findings.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
    /// `--deny warnings` makes every warning an error; `--deny undecided` makes every search
    /// left open an error (one not decided within the budget, and one resting on the sampled
    /// ranges, which is no proof). Repeatable.
    #[arg(long, value_enum, value_name = "warnings|undecided")]
    pub deny: Vec<Deny>,
    /// Each scenario `[params]` entry the automaton does not declare as a warning of its own,
    /// at its line (else one line names them all).
    #[arg(long)]
    pub verbose: bool,
    #[command(flatten)]
    pub analysis: super::analysis::AnalysisArgs,
}

pub fn run(args: CheckArgs) -> anyhow::Result<Exit> {
    if args.files.is_empty() {
        return super::analysis::explain_only(&args.analysis);
    }
    if args.analysis.suggest_write.is_some() && args.files.len() > 1 {
        let msg = "`--suggest-write FILE` writes one patched automaton: check one file with it\n";
        std::io::stderr().write_all(format!("error: {msg}").as_bytes())?;
        return Ok(Exit::BadInput);
    }
    let how = match args.format {
        Format::Human => Render::Human {
            color: super::color(),
        },
        Format::Json => Render::Json,
    };
    // A file that cannot be read: a finding with no place in it.
    let io_error = |name: &str, msg: &str| match args.format {
        Format::Human => format!("error: {msg}\n"),
        Format::Json => {
            let d = hexa_diag::Diagnostic::error(hexa_diag::Code::Io, Default::default(), msg);
            hexa_diag::json::line(&Finding::unplaced(name, d))
        }
    };
    let (mut out, mut err) = (String::new(), String::new());
    // Findings go to stderr for people, to stdout for machines.
    let findings = |out: &mut String, err: &mut String, text: &str| match args.format {
        Format::Human => err.push_str(text),
        Format::Json => out.push_str(text),
    };
    let scenario_name = args.scenario.as_ref().map(|p| p.display().to_string());
    let scenario = match &args.scenario {
        Some(path) => match super::read_scenario(path) {
            Ok(text) => Some(text),
            Err(msg) => {
                let text = io_error(scenario_name.as_deref().unwrap_or_default(), &msg);
                findings(&mut out, &mut err, &text);
                return write_out(&mut out, &mut err, Exit::BadInput);
            }
        },
        None => None,
    };
    let mut exit = Exit::Clean;
    let mut explained = false;
    for (i, path) in args.files.iter().enumerate() {
        // A time budget counts from here: the file's front end and compile are within it.
        let started = std::time::Instant::now();
        let name = path.display().to_string();
        let src = match super::read_source(path) {
            Ok(s) => s,
            Err(msg) => {
                findings(&mut out, &mut err, &io_error(&name, &msg));
                exit = exit.max(Exit::BadInput);
                continue;
            }
        };
        let sources = Sources {
            automaton: (&name, &src),
            scenario: scenario_name.as_deref().zip(scenario.as_deref()),
            verbose: args.verbose,
        };
        let request = Request {
            automaton: &src,
            scenario: scenario.as_deref(),
            default_world: false,
            dt: args.dt.map(|dt| Setting::command_line("--dt", dt)),
            set: &args.set,
            ..Request::default()
        };
        let mut config = match Config::resolve(&request) {
            Ok(c) => c,
            Err(e) => {
                // The scenario or `--dt` is wrong, for every file alike.
                findings(&mut out, &mut err, &super::render_error(&sources, &e, how));
                return write_out(&mut out, &mut err, Exit::BadInput);
            }
        };
        // Explanations and searches go where the findings do not: stdout for people, stderr for JSON.
        let text_out = match args.format {
            Format::Human => &mut out,
            Format::Json => &mut err,
        };
        let analysed = super::analysis::extend(
            &args.analysis,
            path,
            started,
            config.dt.value,
            &mut config.loaded,
            text_out,
            &mut explained,
        )?;
        if let (Ok(a), true) = (&analysed, args.deny.contains(&Deny::Undecided)) {
            let diagnostics = &mut config.loaded.diagnostics;
            diagnostics.extend(a.open().map(|s| s.denied()));
            diagnostics.sort_by_key(|d| (d.span.start, d.span.end));
        }
        let deny = args.deny.contains(&Deny::Warnings);
        exit = exit.max(Exit::from(config.outcome(deny)));
        if deny {
            let diagnostics = config.loaded.diagnostics.iter_mut();
            let problems = config.problems.iter_mut().map(|l| &mut l.diagnostic);
            for d in diagnostics.chain(problems) {
                if d.is_warning() {
                    d.severity = hexa_diag::Severity::Error;
                    d.notes
                        .push("`--deny warnings` makes this warning an error".into());
                }
            }
        }
        let all = || {
            let problems = config.problems.iter().map(|l| &l.diagnostic);
            config.loaded.diagnostics.iter().chain(problems)
        };
        let errors = all().filter(|d| d.is_error()).count();
        let warnings = all().filter(|d| d.is_warning()).count();
        let text = sources.render(&config, &config.loaded.diagnostics, how, |_| true);
        findings(&mut out, &mut err, &text);
        if let (Ok(a), Format::Json) = (&analysed, args.format) {
            out.push_str(&render_json_searches(a.open(), &name, &src));
        }
        if let (Ok(a), true) = (
            &analysed,
            args.analysis.suggest || args.analysis.suggest_write.is_some(),
        ) {
            let resolve = |text: &str| {
                Config::resolve(&Request {
                    automaton: text,
                    ..request.clone()
                })
                .ok()
                .map(|c| c.loaded)
            };
            let (o, e, patched) =
                super::analysis::suggest(&name, &src, a, args.format == Format::Json, resolve);
            out.push_str(&o);
            err.push_str(&e);
            if let Some(file) = &args.analysis.suggest_write {
                match patched {
                    // After the check: its findings are printed all the same, and it exits 1.
                    Some(text) => {
                        if let Err(e) = super::output::write_whole(file, text.as_bytes(), false) {
                            err.push_str(&format!(
                                "error: {name}: {e:#}; nothing written (the findings and the diff are the check's)\n"
                            ));
                            exit = exit.max(Exit::Findings);
                        }
                    }
                    None => err.push_str(&format!(
                        "{name}: nothing written to `{}`: no checked suggestion\n",
                        file.display()
                    )),
                }
            }
        }
        if let Ok(a) = &analysed {
            let bug = super::analysis::recheck_failures(&name, &src, &a.recheck);
            if !bug.is_empty() {
                err.push_str(&bug);
                exit = exit.max(Exit::Bug);
            }
        }
        if let Ok(Some(why)) = analysed.as_ref().map(|a| a.witness_error.as_ref()) {
            // After the check: its findings are printed all the same, and it exits 1.
            err.push_str(&format!("error: {name}: --witness: {why}\n"));
            exit = exit.max(Exit::Findings);
        }
        let analysed = analysed.as_ref().map_err(|e| *e);
        err.push_str(&super::analysis::account(&name, errors, warnings, analysed));
        err.push('\n');
        // Each file's findings go out as soon as they are rendered, not at the end of the run;
        // what cannot be written comes after the file's check.
        flush(&mut out, &mut err).map_err(|e| {
            let kept = format!(
                "`{name}` is checked (file {} of {}); its findings were not all written",
                i + 1,
                args.files.len()
            );
            AfterWork::wrap(e, kept)
        })?;
    }
    write_out(&mut out, &mut err, exit)
}

/// Writes what a check has to say so far, stdout first, and empties the buffers.
fn flush(out: &mut String, err: &mut String) -> anyhow::Result<()> {
    let mut stdout = BufWriter::new(std::io::stdout().lock());
    (stdout.write_all(out.as_bytes()))
        .and_then(|()| stdout.flush())
        .map_err(super::StdoutError)?;
    let mut stderr = BufWriter::new(std::io::stderr().lock());
    stderr.write_all(err.as_bytes())?;
    stderr.flush()?;
    out.clear();
    err.clear();
    Ok(())
}

/// Writes what a check has left to say, stdout first.
fn write_out(out: &mut String, err: &mut String, exit: Exit) -> anyhow::Result<Exit> {
    flush(out, err)?;
    Ok(exit)
}
