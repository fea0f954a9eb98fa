//! Fuzz target `commonroad`: the body is `amble_tests::fuzz_targets::commonroad`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| amble_tests::fuzz_targets::commonroad(data));
