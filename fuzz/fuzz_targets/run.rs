//! `hexa run` (compile and execute for 0.05 s) on grammar-generated closed and robot automata and
//! on mutated `.ha` files.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| hexa_fuzz::fuzz_harness::run(data));
