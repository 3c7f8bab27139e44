//! The integration tests, one binary with a module per area.
mod check;
mod exec;
mod front;
mod generate;
mod robot;
mod run;
mod scale;
mod world;
