//! The integration tests, one binary with a module per area.

/// The repository's root: the tests belong to `crates/hexa-cli`, which builds the binary they
/// drive.
macro_rules! root {
    () => {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../..")
    };
}

/// `rel` in the repository (a path that is absolute already stays as it is): the tests run in
/// `crates/hexa-cli`, and read the repository's files by their paths from its root.
pub fn at(rel: impl AsRef<std::path::Path>) -> std::path::PathBuf {
    std::path::Path::new(root!()).join(rel)
}
mod baselines;
mod check;
mod cli;
mod config;
mod detect;
mod docs;
mod editors;
mod exec;
mod files;
mod fmt;
mod front;
mod fuzz_harness;
mod fuzz_regressions;
mod generate;
mod json;
mod lang;
mod lsp;
mod memory;
mod noise;
mod ops;
mod plant;
mod plots;
mod proofs;
mod random_automaton;
mod recheck;
mod robot;
mod robustness;
mod run;
mod scale;
mod sensing;
mod slide;
mod study;
mod suggest;
mod summary;
mod tidy;
mod trace;
mod world;
mod worlds;
mod z3;
