//! The malformed-input corpus (`tests/malformed/`): its manifest, read by
//! the workspace tests (`it/malformed.rs`, the loaders) and by xtask's
//! (`xtask/tests/malformed.rs`, `cargo xtask simulate`'s exit status).

use std::path::{Path, PathBuf};

/// The corpus folder.
#[must_use]
pub fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("malformed")
}

/// What a case's file is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A scenario file (CommonRoad XML or walkway TOML).
    #[default]
    Scenario,
    /// A device profile or the URDF a profile names.
    Device,
}

/// One file of the corpus and what its error must say.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Scenario or device.
    #[serde(default)]
    pub kind: Kind,
    /// The faulty file, relative to [`dir`].
    pub file: String,
    /// For a faulty URDF: the profile that names it, relative to [`dir`].
    pub via: Option<String>,
    /// The fault, in the words of issue 7.
    pub fault: String,
    /// What the message must contain besides the path: the field, element
    /// or key at fault.
    pub names: String,
    /// The line the message must give (`PATH:LINE:`), where the format has
    /// lines and the reader knows it.
    pub line: Option<u32>,
}

impl Case {
    /// The faulty file's path.
    #[must_use]
    pub fn path(&self) -> PathBuf {
        dir().join(&self.file)
    }

    /// The file given to the loader or `--device`: `via`, else the file.
    #[must_use]
    pub fn entry(&self) -> PathBuf {
        dir().join(self.via.as_deref().unwrap_or(&self.file))
    }

    /// Checks an error message: one line, naming the faulty file's path
    /// (with `:LINE` after it when [`line`](Self::line) is set) and
    /// [`names`](Self::names).
    ///
    /// # Errors
    /// What is missing, as text for an assertion.
    pub fn check_message(&self, message: &str) -> Result<(), String> {
        let path = self.path().display().to_string();
        let expected = match self.line {
            Some(line) => format!("{path}:{line}:"),
            None => path,
        };
        if !message.contains(&expected) {
            return Err(format!(
                "{}: message lacks `{expected}`: {message}",
                self.file
            ));
        }
        if !message.contains(&self.names) {
            return Err(format!(
                "{}: message lacks `{}`: {message}",
                self.file, self.names
            ));
        }
        if message.trim_end().contains('\n') {
            return Err(format!("{}: message is not one line: {message}", self.file));
        }
        Ok(())
    }
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    case: Vec<Case>,
}

/// Every case of `tests/malformed/manifest.toml`.
///
/// # Panics
/// When the manifest cannot be read or parsed.
#[must_use]
pub fn cases() -> Vec<Case> {
    let path = dir().join("manifest.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let manifest: Manifest =
        toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    manifest.case
}
