//! hexa: write, check and run hybrid automata that steer a six-legged robot.
//!
//! The pipeline, one module per phase: `syntax` (text to tree), `sema` (names, types, ports: tree
//! to `Model`), `graph` (the behaviour graph), `ir` (the compiled form), `exec` (the executor and
//! its detectors), `analysis` (the checker's proofs and witnesses), with `robot` (the hexapod's
//! kinematics), `world` (scenarios, obstacles, the sensor) and `plot` (SVG drawings). `ops` defines
//! the built-in operations once, for every phase that computes them. `diag` is the plain-data
//! diagnostic every phase reports. Only the binary does I/O.

pub mod analysis;
pub mod diag;
pub mod exec;
pub mod graph;
pub mod ir;
pub mod ops;
pub mod plot;
pub mod robot;
pub mod sema;
pub mod sim;
pub mod syntax;
pub mod world;

pub use sema::Override;

/// What `load` made of a file: the model when the file is well-formed, and every finding.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub model: Option<sema::model::Model>,
    pub diagnostics: Vec<diag::Diagnostic>,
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

    /// The outcome; with `deny_warnings`, warnings count as errors.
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
    let (file, mut diagnostics) = syntax::parse(src);
    let model = match file {
        Some(file) if diagnostics.is_empty() => {
            let (model, sema_diags) = sema::check(&file, overrides);
            diagnostics.extend(sema_diags);
            if let Some(m) = &model {
                diagnostics.extend(graph::BehaviourGraph::new(m).findings(m));
            }
            model
        }
        _ => None,
    };
    diagnostics.sort_by_key(|d| (d.span.start, d.span.end));
    Loaded { model, diagnostics }
}
