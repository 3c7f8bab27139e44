//! The scenario reader (TOML parsing and validation, the write-back, the plant set-up) on
//! arbitrary text.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| hexa_fuzz::fuzz_harness::scenario(data));
