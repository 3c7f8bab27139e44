//! The register machine that runs compiled code: a flat slice of `f64` slots and a list of ops.
//!
//! The op set and what each op does in `f64` are defined once, in `crate::ops`; this module is
//! the loop. An op reads and writes slots by index; the compiler guarantees every index is inside
//! the frame, so a run does no allocation and no name look-up.

pub use crate::ops::{Cmp, Op, Slot, Trap};

/// Runs `code` on `frame`. Returns a trap when a checked value is NaN or infinite.
pub fn run(code: &[Op], frame: &mut [f64]) -> Result<(), Trap> {
    run_from(code, 0, frame)
}

/// Runs `code` from op `start` on.
pub fn run_from(code: &[Op], start: usize, frame: &mut [f64]) -> Result<(), Trap> {
    let mut pc = start;
    while pc < code.len() {
        code[pc].exec(frame, &mut pc)?;
    }
    Ok(())
}
