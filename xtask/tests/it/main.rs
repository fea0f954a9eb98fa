//! xtask's one integration-test binary: runs the built `cargo xtask`
//! (`CARGO_BIN_EXE_xtask`) on the malformed-input corpus, twice on the
//! same scenario (determinism), and on small batches (failures recorded,
//! shards merged).

mod determinism;
mod experiments;
mod malformed;
