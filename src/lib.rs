//! hexa: write, check and run hybrid automata that steer a six-legged robot.
//!
//! The pipeline, one module per phase: `syntax` (text to tree), `sema` (names, types, ports: tree
//! to `Model`), `graph` (the behaviour graph), `ir` (the compiled form), `exec` (the executor and
//! its detectors), `analysis` (the checker's proofs and witnesses), with `robot` (the hexapod's
//! kinematics), `world` (scenarios, obstacles, the sensor) and `plot` (SVG drawings). `diag` is the
//! plain-data diagnostic every phase reports. Only the binary does I/O.

pub mod diag;
pub mod graph;
pub mod sema;
pub mod syntax;

pub use sema::Override;

/// What `load` made of a file: the model when the file is well-formed, and every finding.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub model: Option<sema::model::Model>,
    pub diagnostics: Vec<diag::Diagnostic>,
}

impl Loaded {
    /// Whether some finding is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(|d| d.is_error())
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
