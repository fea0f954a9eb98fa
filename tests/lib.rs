//! Workspace-level integration tests live in `it/`; this library holds only
//! what other harnesses share with them: the fuzz-target bodies (so that
//! `cargo test` replays the fuzz corpus through the code `fuzz/` runs) and
//! the manifest of the malformed-input corpus (read by xtask's tests too).

pub mod fuzz_targets;
pub mod malformed;
