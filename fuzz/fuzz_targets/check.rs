//! `hexa check` (the front end and the analysis with a small budget) on grammar-generated automata
//! and on mutated `.ha` files.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| hexa_fuzz::fuzz_harness::check(data));
