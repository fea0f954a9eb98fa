//! The tuning set and the report set of `scenarios/sets.toml` (issue 12):
//! the scenarios defaults are chosen on, and the disjoint ones the
//! experiments report by default.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// Which of the two sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Which {
    /// The scenarios the experiments report (the default).
    Report,
    /// The scenarios the defaults are chosen on.
    Tuning,
}

/// Both sets, as paths under the workspace root, in the file's order.
#[derive(Debug, Clone)]
pub(crate) struct Sets {
    /// Scenarios defaults may be chosen on.
    pub tuning: Vec<PathBuf>,
    /// Scenarios the experiments report.
    pub report: Vec<PathBuf>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    tuning: Entry,
    report: Entry,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    files: Vec<String>,
}

/// The sets file under `root`.
pub(crate) const SETS: &str = "scenarios/sets.toml";

impl Sets {
    /// Reads `root/scenarios/sets.toml`; refuses a file listed twice, in
    /// both sets, or missing.
    pub(crate) fn load(root: &Path) -> Result<Self> {
        let path = root.join(SETS);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let file: File =
            toml::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
        let mut seen = std::collections::BTreeMap::new();
        for (set, entry) in [("tuning", &file.tuning), ("report", &file.report)] {
            for f in &entry.files {
                if let Some(other) = seen.insert(f.clone(), set) {
                    bail!(
                        "{}: {f} is listed in [{other}] and in [{set}]; a scenario belongs to one set",
                        path.display()
                    );
                }
                if !root.join(f).is_file() {
                    bail!(
                        "{}: [{set}] lists {f}, which does not exist",
                        path.display()
                    );
                }
            }
        }
        let paths = |e: &Entry| e.files.iter().map(|f| root.join(f)).collect();
        Ok(Self {
            tuning: paths(&file.tuning),
            report: paths(&file.report),
        })
    }

    /// One of the two sets.
    pub(crate) fn get(&self, which: Which) -> &[PathBuf] {
        match which {
            Which::Report => &self.report,
            Which::Tuning => &self.tuning,
        }
    }

    /// The scenario names (file stems) of the tuning set.
    pub(crate) fn tuning_names(&self) -> Vec<String> {
        self.tuning
            .iter()
            .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bundled sets: disjoint, every file present, and every bundled
    /// walkway in one of them.
    #[test]
    fn bundled_sets_are_disjoint_and_cover_every_walkway() {
        let root = crate::root();
        let sets = Sets::load(&root).unwrap();
        assert!(!sets.tuning.is_empty() && !sets.report.is_empty());
        for p in &sets.tuning {
            assert!(!sets.report.contains(p), "{} in both sets", p.display());
        }
        let walkways = std::fs::read_dir(root.join("scenarios/walkway")).unwrap();
        for w in walkways {
            let w = w.unwrap().path();
            if w.extension().is_some_and(|x| x == "toml") {
                assert!(
                    sets.tuning.contains(&w) || sets.report.contains(&w),
                    "{} is in neither set of {SETS}",
                    w.display()
                );
            }
        }
        // the paper's three low-speed T-junctions are reported, not tuned on
        for t in ["1_100", "1_36", "1_27"] {
            let f = root.join(format!("scenarios/commonroad/ZAM_Tjunction-{t}_T-1.xml"));
            assert!(sets.report.contains(&f), "{t}");
        }
    }

    #[test]
    fn a_scenario_in_both_sets_or_missing_is_refused_naming_it() {
        let dir = std::env::temp_dir().join(format!("amble-sets-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("scenarios")).unwrap();
        std::fs::write(dir.join("scenarios/a.toml"), "").unwrap();
        let write = |text: &str| std::fs::write(dir.join(SETS), text).unwrap();
        write(
            "[tuning]\nfiles = [\"scenarios/a.toml\"]\n[report]\nfiles = [\"scenarios/a.toml\"]\n",
        );
        let e = format!("{:#}", Sets::load(&dir).unwrap_err());
        assert!(
            e.contains("scenarios/a.toml is listed in [tuning] and in [report]"),
            "{e}"
        );
        write(
            "[tuning]\nfiles = [\"scenarios/a.toml\"]\n[report]\nfiles = [\"scenarios/b.toml\"]\n",
        );
        let e = format!("{:#}", Sets::load(&dir).unwrap_err());
        assert!(
            e.contains("[report] lists scenarios/b.toml, which does not exist"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
