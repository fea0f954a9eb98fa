//! Amble task runner.
fn main() {}
