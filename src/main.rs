//! The `hexa` binary: parse arguments, dispatch to a subcommand, map the outcome to an exit code.

use hexa::cli;

use clap::{Parser, Subcommand};
use cli::Exit;
use std::io::Write;
use std::process::ExitCode;

/// Write, check and run hybrid automata that steer a six-legged robot.
#[derive(Parser)]
#[command(name = "hexa", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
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
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { Exit::Usage as u8 } else { 0 });
        }
    };
    let result: anyhow::Result<Exit> = match cli.command {
        Command::Check(args) => cli::check::run(args),
        Command::Graph(args) => cli::graph::run(args),
        Command::Leg(args) => cli::leg::run(args),
        Command::Run(args) => cli::run::run(*args),
        Command::Gait(args) => cli::gait::run(args),
    };
    match result {
        Ok(exit) => ExitCode::from(exit as u8),
        // The reader of stdout or stderr has gone: end quietly, as a filter does.
        Err(e) if cli::is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            // Nothing more can be said if stderr itself is closed.
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            ExitCode::from(Exit::Usage as u8)
        }
    }
}
