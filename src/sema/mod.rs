//! `sema`: names, types and ports; the syntax tree to a checked `Model`.

pub mod model;
