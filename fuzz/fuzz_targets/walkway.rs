//! Fuzz target `walkway`: the body is `amble_tests::fuzz_targets::walkway`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| amble_tests::fuzz_targets::walkway(data));
