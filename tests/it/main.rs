//! The integration tests, one binary with a module per area.
mod check;
mod cli;
mod config;
mod exec;
mod front;
mod ops;
mod robot;
mod run;
mod world;
