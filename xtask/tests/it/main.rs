//! xtask's one integration-test binary: runs the built `cargo xtask`
//! (`CARGO_BIN_EXE_xtask`) on the malformed-input corpus, twice on the
//! same scenario (determinism), on small batches (failures recorded,
//! shards merged), with a URDF or a wrong file as `--device`, and `config`.

mod config;
mod determinism;
mod device;
mod experiments;
mod malformed;
