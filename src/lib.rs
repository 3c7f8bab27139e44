//! hexa: write, check and run hybrid automata that steer a six-legged robot.
//!
//! The pipeline, one module per phase: `syntax` (text to tree), `sema` (names, types, ports: tree
//! to `Model`), `graph` (the behaviour graph), `ir` (the compiled form), `exec` (the executor and
//! its detectors), `analysis` (the checker's proofs and witnesses), with `robot` (the hexapod's
//! kinematics), `world` (scenarios, obstacles, the sensor) and `plot` (SVG drawings). `diag` is the
//! plain-data diagnostic every phase reports. Only the binary does I/O.

pub mod analysis;
pub mod diag;
pub mod exec;
pub mod ir;
pub mod sema;
pub mod syntax;
