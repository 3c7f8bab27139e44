//! The `hexa` binary: parse arguments, dispatch to a subcommand, map the outcome to an exit code.

use hexa_cli as cli;

use clap::{Parser, Subcommand};
use cli::Exit;
use std::process::ExitCode;

/// Write, check and run hybrid automata that steer a six-legged robot.
#[derive(Parser)]
#[command(name = "hexa", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// When diagnostics are coloured: `auto` colours on a terminal unless `NO_COLOR` is set.
    #[arg(long, global = true, value_enum, default_value_t = cli::ColorWhen::Auto)]
    color: cli::ColorWhen,
}

#[derive(Subcommand)]
enum Command {
    Check(cli::check::CheckArgs),
    Graph(cli::graph::GraphArgs),
    /// One leg's kinematics: forward, inverse, Jacobian.
    Leg(cli::leg::LegArgs),
    /// Run an automaton, on its own or driving the hexapod through a scenario.
    Run(Box<cli::run::RunArgs>),
    /// A gait's schedule (Fig. 4), as a table and as SVG.
    Gait(cli::gait::GaitArgs),
    Fmt(cli::fmt::FmtArgs),
    Lsp(cli::lsp::LspArgs),
    /// Write a world as a scenario: generated (rooms, clutter, maze) or a Moving AI map's problem.
    World(cli::world::WorldArgs),
    /// Run a study: automata × worlds × parameters × seeds × noise, one row per run.
    Study(Box<cli::study::StudyArgs>),
    /// Shell completions, on stdout.
    ///
    /// Examples: `hexa completions bash > ~/.local/share/bash-completion/completions/hexa`,
    /// `hexa completions zsh > ~/.zfunc/_hexa`,
    /// `hexa completions fish > ~/.config/fish/completions/hexa.fish`.
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
}

/// The completions of `hexa` for `shell`, written to stdout (a closed pipe is an error that
/// `main` ends quietly on).
fn completions(shell: clap_complete::Shell) -> anyhow::Result<Exit> {
    use clap::CommandFactory;
    let mut text = Vec::new();
    clap_complete::generate(shell, &mut Cli::command(), "hexa", &mut text);
    cli::write_stdout(&text)?;
    Ok(Exit::Clean)
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            let exit = if e.use_stderr() {
                Exit::BadInput
            } else {
                Exit::Clean
            };
            return ExitCode::from(exit.code());
        }
    };
    cli::set_color(cli.color);
    let result: anyhow::Result<Exit> = match cli.command {
        Command::Check(args) => cli::check::run(args),
        Command::Graph(args) => cli::graph::run(args),
        Command::Leg(args) => cli::leg::run(args),
        Command::Run(args) => cli::run::run(*args),
        Command::Gait(args) => cli::gait::run(args),
        Command::Fmt(args) => cli::fmt::run(args),
        Command::Lsp(args) => cli::lsp::run(args),
        Command::World(args) => cli::world::run(args),
        Command::Study(args) => cli::study::run(*args),
        Command::Completions { shell } => completions(shell),
    };
    ExitCode::from(cli::outcome(result).code())
}
