//! The integration tests, one binary with a module per area.
mod check;
mod cli;
mod config;
mod docs;
mod exec;
mod front;
mod fuzz_harness;
mod fuzz_regressions;
mod generate;
mod ops;
mod plant;
mod random_automaton;
mod robot;
mod run;
mod scale;
mod tidy;
mod world;
