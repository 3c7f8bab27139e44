//! The register machine that runs compiled code: a flat slice of `f64` slots and a list of ops.
//!
//! The op set and what each op does in `f64` are defined once, in `crate::ops`; this module is
//! the loop. An op reads and writes slots by index. [`run`] checks every index; a validated
//! [`Code`] (every slot it touches below its `reach`, every jump target inside it) runs with
//! [`run_code`], which checks the frame's length once and then accesses slots unchecked. A run
//! does no allocation and no name look-up.

use super::Code;
pub use crate::ops::{Cmp, Frame, Op, Slot, Trap};

/// Runs `code` on `frame`, every slot access checked. Returns a trap when a checked value is NaN
/// or infinite.
pub fn run(code: &[Op], frame: &mut [f64]) -> Result<(), Trap> {
    let mut pc = 0;
    while pc < code.len() {
        code[pc].exec(frame, &mut pc)?;
    }
    Ok(())
}

/// Runs validated `code` from op `start` on. Panics when `frame` is shorter than the code's
/// reach (a frame of another program: `Compiled::frame` makes one long enough for all its code).
pub fn run_code(code: &Code, start: usize, frame: &mut [f64]) -> Result<(), Trap> {
    assert!(
        frame.len() >= code.reach(),
        "a frame of {} slots for code reaching slot {}",
        frame.len(),
        code.reach()
    );
    let ops = code.ops();
    let mut f = Validated(frame);
    // The ops from `start` on, walked by an iterator (no index arithmetic per op); a jump starts
    // a new one at its target.
    let mut rest = ops.get(start..).unwrap_or(&[]).iter();
    while let Some(op) = rest.next() {
        if let Some(to) = op.step_in(&mut f)? {
            // `Code::new` checked every target to be at most the code's length.
            rest = ops[to as usize..].iter();
        }
    }
    Ok(())
}

/// A frame at least as long as the reach of the code that runs on it: made only by
/// [`run_code`], after checking that length, for the ops of that code.
struct Validated<'a>(&'a mut [f64]);

impl Frame for Validated<'_> {
    #[inline(always)]
    fn get(&self, s: Slot) -> f64 {
        debug_assert!((s as usize) < self.0.len(), "slot {s} outside the frame");
        // SAFETY: a `Validated` frame is only made by `run_code`, which checked that the frame
        // holds every slot below `Code::reach`, and only the ops of that `Code` run on it;
        // `Code::new` computed `reach` as one past the highest slot any of its ops reads or
        // writes, and a `Code`'s ops cannot change after it is made.
        unsafe { *self.0.get_unchecked(s as usize) }
    }

    #[inline(always)]
    fn set(&mut self, s: Slot, v: f64) {
        debug_assert!((s as usize) < self.0.len(), "slot {s} outside the frame");
        // SAFETY: as in `get`.
        unsafe { *self.0.get_unchecked_mut(s as usize) = v }
    }
}
