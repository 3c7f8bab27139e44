//! The code the fuzz targets share, kept with the integration tests so that the regression tests
//! replay crashes through the same functions: the random-automaton generator and the harness (what
//! each target does with its bytes).

#[path = "../../tests/it/random_automaton.rs"]
pub mod random_automaton;

#[path = "../../tests/it/fuzz_harness.rs"]
pub mod fuzz_harness;
