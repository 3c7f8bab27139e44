//! `hexa graph`: the behaviour graph of one file, in DOT or JSON, on stdout.

use super::check::{read_source, Source};
use super::{eout, eoutln, Exit};
use clap::{Args, ValueEnum};
use hexa::diag::render_human;
use hexa::graph::BehaviourGraph;
use hexa::Override;
use std::io::{IsTerminal, Write};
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
    after_help = "Examples:\n  hexa graph automata/navigation.ha | dot -Tsvg > navigation.svg\n  hexa graph automata/thermostat.ha --format json\n\nExit codes: 0 no finding is an error, 1 one is, 2 the file cannot be read, parsed or typed."
)]
pub struct GraphArgs {
    /// The `.ha` file.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Dot)]
    pub format: Format,
    /// Override a parameter: `NAME=VALUE` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = super::check::parse_override)]
    pub set: Vec<Override>,
}

pub fn run(args: GraphArgs) -> anyhow::Result<Exit> {
    let name = args.file.display().to_string();
    let src = match read_source(&args.file) {
        Source::Text(s) => s,
        Source::Problem(msg) => {
            eoutln!("error: {msg}")?;
            return Ok(Exit::Usage);
        }
    };
    let loaded = hexa::load(&src, &args.set);
    let color = std::io::stderr().is_terminal();
    // Errors are printed; warnings are `hexa check`'s business.
    let errors: Vec<_> = loaded
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .cloned()
        .collect();
    eout!("{}", render_human(&errors, &name, &src, color))?;
    let Some(model) = &loaded.model else {
        return Ok(Exit::Usage);
    };
    let g = BehaviourGraph::new(model);
    let text = match args.format {
        Format::Dot => g.to_dot(model),
        Format::Json => g.to_json(model),
    };
    std::io::stdout().write_all(text.as_bytes())?;
    Ok(if errors.is_empty() {
        Exit::Ok
    } else {
        Exit::Findings
    })
}
