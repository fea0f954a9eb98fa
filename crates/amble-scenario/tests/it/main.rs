//! Integration tests of amble-scenario: the shipped scenarios load, malformed
//! inputs get their specific errors, and no input makes a reader panic.

mod commonroad;
mod fuzz;
mod loader_classes;
mod summary;
mod walkway;

use std::path::PathBuf;

/// `crates/amble-scenario/tests/fixtures/<name>`.
pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// `<workspace>/scenarios/<rel>`.
pub fn scenarios(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(rel)
}

/// Files in a folder with the given extension, sorted.
pub fn files(dir: &std::path::Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v
}

/// 1-based line of the first occurrence of `needle` in `text`.
pub fn line_of(text: &str, needle: &str) -> u32 {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle} not found"));
    u32::try_from(text[..at].matches('\n').count() + 1).unwrap()
}
