//! Fuzz target `planner`: the body is `amble_tests::fuzz_targets::planner`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| amble_tests::fuzz_targets::planner(data));
