//! The front end (`hexa::load`: syntax, sema, the graph's findings) on arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| hexa_fuzz::fuzz_harness::front(data));
