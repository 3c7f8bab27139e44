//! hexa: write, check and run hybrid automata that steer a six-legged robot.
//!
//! This crate is the facade a program that embeds hexa uses; the layers behind it are crates of
//! their own (`crates/`): `hexa-diag` (spans, values, diagnostics), `hexa-syntax` (text to tree,
//! the only crate that links pest), `hexa-core` (the op table, the port tables plants declare,
//! names and types, the behaviour graph, the compiled form), `hexa-exec` (the executor and its
//! plants), `hexa-check` (the checker), `hexa-robot` (the hexapod's kinematics) and `hexa-sim`
//! (the robot plant and its ports, worlds, studies, plots and a run's configuration). Of the
//! library only [`input`] touches the file system: it reads what a front end (the binary
//! `hexa-cli`, the Python package `hexa-py`) is given, within each kind's limit.
//!
//! # What is API
//!
//! What this crate names is the API: the functions and types at its root, and the modules it
//! re-exports whole — `diag` (diagnostics, findings and their JSON records), `exec` (the
//! executor, plants, observers, traces), `robot`, `sim` with `config`, `plot`, `study` and
//! `world`, and its own `model`, `report` and `ide`. The layer crates' other modules (the
//! syntax tree, `sema`, the compiler's `ir`, the op table) are not: they are the layers' own,
//! and may change with them.
//!
//! [`Model`] and [`Compiled`] are read through their methods: a model's name, behaviours,
//! edges, parameters and ports ([`Model::behaviour_name`], [`Model::edge_label`],
//! [`Model::edge_ends`], [`Model::param_value`], …, with the ids and types of [`model`]), and
//! the code's initial behaviour ([`Compiled::initial`]); a compiled automaton is otherwise handed
//! to the executor as it is, and a value of a run is found by name ([`exec::Handle::find`]).
//! Their fields are `pub` for the layers behind the facade (the compiler, the executor and the
//! checker read them), and hold types this crate does not name (typed expressions, register
//! code): they are no part of the API.

pub use hexa_check::{
    analyse, extend as analyse_loaded, extend_unless as analyse_loaded_unless,
    Effort as CheckEffort, Options as CheckOptions, Report as CheckReport, WitnessRun,
};
pub use hexa_core::graph::{
    BehaviourGraph, GraphBehaviour, GraphDocument, GraphEdge, GraphReset, GraphTransition,
};
pub use hexa_core::ir::{compile, CompileOptions, Compiled};
/// Parses and checks a file against a plant's port table (the plant's [`exec::Plant::ports`]),
/// and adds the behaviour graph's structural findings: the front end in one call.
pub use hexa_core::load as load_with;
pub use hexa_core::ports::{
    Direction, Motion, PortDecl, PortId, PortTable, PortTableError, Rate, MAX_INTEGRAL_SLOTS,
};
pub use hexa_core::sema::model::{Model, Value};
pub use hexa_core::sema::{Override, OverrideError, OverrideErrorKind, OverrideParseError};
pub use hexa_core::{Loaded, Outcome};
pub use hexa_diag::Type;

pub use hexa_diag as diag;
pub use hexa_exec as exec;
pub use hexa_robot as robot;
pub use hexa_sim as sim;
pub use hexa_sim::{config, plot, study, world};

/// What an editor is told about a document (the language server's answers, without I/O).
pub mod closed;
pub mod ide;
pub mod input;
pub mod probes;
pub mod report;
pub mod studies;

/// The ids and types an embedder reads a [`Model`] by.
pub mod model {
    pub use hexa_core::sema::model::{BehaviourId, EdgeId, Source, Value};
}

/// Parses and checks a robot automaton: [`load_with`] against the hexapod's ports
/// (`sim::ports::hexapod`), the table `hexa check` and `hexa run` use.
pub fn load(src: &str, overrides: &[Override]) -> Loaded {
    hexa_core::load(src, overrides, hexa_sim::ports::hexapod())
}
