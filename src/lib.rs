//! hexa: write, check and run hybrid automata that steer a six-legged robot.
//!
//! The pipeline, one module per phase: `syntax` (text to tree), `sema` (names, types, ports: tree
//! to `Model`), `graph` (the behaviour graph), `ir` (the compiled form), `exec` (the executor and
//! its detectors), `analysis` (the checker's proofs and witnesses), `config` (a run's settings,
//! resolved once, each with its origin), with `robot` (the hexapod's kinematics), `world`
//! (scenarios, obstacles, the sensor) and `plot` (SVG drawings). `ops` defines the built-in
//! operations once, for every phase that computes them. `diag` is the plain-data diagnostic every
//! phase reports. Only the binary does I/O.

// The facade: what a program that embeds hexa uses. Load and check a file (`load`, `Loaded`),
// compile it (`compile`), run it with an executor and a plant of one's own (`exec`), analyse it
// (`analyse`), run it on the hexapod through a scenario (`sim`, `world`, `config`), read the
// diagnostics (`diag`) and draw what a run did (`plot`). The kinematic backend (`robot`) is a
// library of its own.
pub mod config;
pub mod diag;
pub mod exec;
pub mod plot;
pub mod robot;
pub mod sim;
pub mod world;

pub use analysis::{
    analyse, Effort as CheckEffort, Options as CheckOptions, Report as CheckReport, WitnessRun,
};
pub use graph::BehaviourGraph;
pub use ir::{compile, CompileOptions, Compiled};
pub use sema::model::{Direction, Model, Port, Value};
pub use sema::{Override, OverrideError, OverrideErrorKind, OverrideParseError};

/// The phases behind the facade. They are crate-private; the project's own tests and benches see
/// them through the `internals` feature (a dev-dependency of the crate on itself turns it on), which
/// is not part of the API and may change with any commit.
macro_rules! internals {
    ($($(#[$doc:meta])* $name:ident;)*) => {$(
        $(#[$doc])*
        #[cfg(feature = "internals")]
        #[doc(hidden)]
        pub mod $name;
        $(#[$doc])*
        #[cfg(not(feature = "internals"))]
        #[allow(dead_code, unused_imports)]
        mod $name;
    )*};
}

internals! {
    /// The checker's proofs and witnesses.
    analysis;
    /// The behaviour graph.
    graph;
    /// The compiled form and its virtual machine.
    ir;
    /// The built-in operations, defined once.
    ops;
    /// Names, types and ports: tree to `Model`.
    sema;
    /// Text to tree (the only module that names pest).
    syntax;
}

/// The command line, for the `hexa` binary only: not part of the API.
#[doc(hidden)]
pub mod cli;

/// What `load` made of a file: the model when the file is well-formed, every finding, and the
/// overrides that cannot be applied (`config` reports them where their values came from).
#[derive(Debug, Clone)]
pub struct Loaded {
    pub model: Option<sema::model::Model>,
    pub diagnostics: Vec<diag::Diagnostic>,
    pub override_errors: Vec<sema::OverrideError>,
}

/// What a check came to, for the exit code: 0, 1 or 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// No finding is an error.
    Clean,
    /// A finding is an error, but the file is well-formed.
    Findings,
    /// The file could not be parsed or typed: no model.
    Malformed,
}

impl Loaded {
    /// Whether some finding is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(|d| d.is_error())
    }

    /// The outcome; with `deny_warnings`, warnings count as errors. An override that cannot be
    /// applied leaves no model: the automaton asked for is not there.
    pub fn outcome(&self, deny_warnings: bool) -> Outcome {
        if self.model.is_none() {
            Outcome::Malformed
        } else if self
            .diagnostics
            .iter()
            .any(|d| d.is_error() || deny_warnings)
        {
            Outcome::Findings
        } else {
            Outcome::Clean
        }
    }
}

/// Parses and checks `src` with `overrides`, and adds the behaviour graph's structural findings:
/// the front end in one call. Sema runs only on a file without syntax errors.
pub fn load(src: &str, overrides: &[Override]) -> Loaded {
    let (file, diagnostics) = syntax::parse(src);
    load_parsed(file.as_ref(), diagnostics, overrides)
}

/// [`load`] after the parse: `file` and the parser's `diagnostics` (sema runs only when there is
/// none).
pub(crate) fn load_parsed(
    file: Option<&syntax::ast::File>,
    mut diagnostics: Vec<diag::Diagnostic>,
    overrides: &[Override],
) -> Loaded {
    let mut override_errors = Vec::new();
    let model = match file {
        Some(file) if diagnostics.is_empty() => {
            let checked = sema::check(file, overrides);
            diagnostics.extend(checked.diagnostics);
            override_errors = checked.override_errors;
            if let Some(m) = &checked.model {
                diagnostics.extend(graph::BehaviourGraph::new(m).findings(m));
            }
            checked.model
        }
        _ => None,
    };
    diagnostics.sort_by_key(|d| (d.span.start, d.span.end));
    Loaded {
        model,
        diagnostics,
        override_errors,
    }
}
