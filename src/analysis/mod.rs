//! `analysis`: the checker's proofs and witnesses over the compiled form of an automaton.
//!
//! Interval evaluation (with bisection of the domain) proves; sampling and local search find
//! witnesses; dual numbers give the gradients of guard surfaces and the rate of a guard quantity
//! along a flow; the executor confirms chattering and Zeno witnesses. Nothing here does I/O.

pub mod interp;
pub mod interval;
