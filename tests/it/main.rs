//! The integration tests, one binary with a module per area.
mod check;
mod exec;
mod front;
mod fuzz_harness;
mod fuzz_regressions;
mod random_automaton;
mod robot;
mod run;
mod world;
