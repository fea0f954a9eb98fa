//! `cargo xtask inspect --scenario FILE [--json]`: loads a CommonRoad or
//! walkway scenario and prints what a user checks first.

use std::path::Path;

/// Loads `scenario` and prints its [`amble::scenario::Summary`]: the
/// human-readable block, or with `json` one JSON object on one line.
///
/// # Errors
/// The loader's one-line message (file, line, element, id, what is wrong)
/// if the scenario does not load.
pub fn run(scenario: &Path, json: bool) -> anyhow::Result<()> {
    // the loader's message is complete on one line; keep it that way
    let sc = amble::scenario::load(scenario).map_err(|e| anyhow::anyhow!("{e}"))?;
    let summary = sc.summary();
    if json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!("{summary}");
    }
    Ok(())
}
