//! xtask's one integration-test binary: runs the built `cargo xtask`
//! (`CARGO_BIN_EXE_xtask`) on the malformed-input corpus and twice on the
//! same scenario (determinism).

mod determinism;
mod device;
mod malformed;
