//! `hexa graph`: the behaviour graph of one file, in DOT or JSON, on stdout.

use super::{eout, eoutln, Exit};
use clap::{Args, ValueEnum};
use hexa_core::graph::BehaviourGraph;
use hexa_core::sema::Override;
use hexa_sim::config::{Config, Render, Request, Sources};
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Graphviz DOT: `hexa graph f.ha | dot -Tsvg > f.svg`.
    Dot,
    /// One JSON document: behaviours, edges and transitions.
    Json,
}

/// Print the behaviour graph: behaviours, the initial one marked, edges labelled by their guards.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  hexa graph automata/navigation.ha | dot -Tsvg > navigation.svg\n  hexa graph automata/thermostat.ha --format json\n\nExit codes: 0 no finding is an error, 1 one is (or stdout cannot be written), 2 the file cannot be read, parsed or typed, or the command line is wrong."
)]
pub struct GraphArgs {
    /// The `.ha` file.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Dot)]
    pub format: Format,
    /// Override a parameter: `NAME=VALUE` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = super::parse_override)]
    pub set: Vec<Override>,
}

pub fn run(args: GraphArgs) -> anyhow::Result<Exit> {
    let name = args.file.display().to_string();
    let src = match super::read_source(&args.file) {
        Ok(s) => s,
        Err(msg) => {
            eoutln!("error: {msg}")?;
            return Ok(Exit::BadInput);
        }
    };
    let request = Request {
        automaton: &src,
        set: &args.set,
        ..Request::default()
    };
    let sources = Sources {
        automaton: (&name, &src),
        scenario: None,
        verbose: false,
    };
    let how = Render::Human {
        color: super::color(),
    };
    let config = match Config::resolve(&request) {
        Ok(c) => c,
        Err(e) => {
            eout!("{}", super::render_error(&sources, &e, how))?;
            return Ok(Exit::BadInput);
        }
    };
    // Errors are printed; warnings are `hexa check`'s business.
    let diagnostics = &config.loaded.diagnostics;
    eout!(
        "{}",
        sources.render(&config, diagnostics, how, |d| d.is_error())
    )?;
    let Some(model) = config.model() else {
        return Ok(Exit::BadInput);
    };
    let g = BehaviourGraph::new(model);
    let text = match args.format {
        Format::Dot => g.to_dot(model),
        Format::Json => g.to_json(model),
    };
    super::write_stdout(text.as_bytes())?;
    Ok(Exit::from(config.outcome(false)))
}
