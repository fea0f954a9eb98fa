//! One integration-test binary for the workspace (see ARCHITECTURE.md):
//! architecture edges, scenario loading, closed-loop runs and the golden
//! `metrics.json` of a short baseline run.

mod architecture;
mod closed_loop;
mod common;
mod config;
mod crowd;
mod fuzz_corpus;
mod golden;
mod inspect;
mod loader_classes;
mod malformed;
mod robustness;
mod task;
