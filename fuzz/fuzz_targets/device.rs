//! Fuzz target `device`: the body is `amble_tests::fuzz_targets::device`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| amble_tests::fuzz_targets::device(data));
