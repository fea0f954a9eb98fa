//! One integration-test binary for the workspace (see ARCHITECTURE.md).
