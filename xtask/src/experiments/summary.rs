//! `summary.json`: what a batch (or one shard of it) ran, what failed and
//! why, and every run's `metrics.json`; and the merge of several shards'
//! summaries into one, as `cargo xtask report DIR…` does.
//!
//! A shard's summary lists only its own files, each with its position in
//! the whole list, so that the merge can put them back in order, check that
//! the shards are disjoint and complete, and give the same labels and
//! tables as one unsharded run.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

/// One scenario file of the list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FileEntry {
    /// Position in the whole (unsharded) list, from 0.
    pub index: usize,
    /// The path as given (folders expanded).
    pub file: String,
    /// The canonical path, to read the file again when merging.
    pub path: PathBuf,
    /// Scenario name, if the file loaded (also the result folder's name).
    pub scenario: Option<String>,
    /// `CommonRoad` or `walkway`, if loaded.
    pub format: Option<String>,
    /// Device the file runs with, if loaded.
    pub device: Option<String>,
    /// `region` or `survival`, if loaded.
    pub goal_kind: Option<String>,
}

/// Where a failure happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Stage {
    /// The file could not be loaded.
    Load,
    /// The closed-loop run ended in an error (planner, simulation, panic).
    Run,
}

impl Stage {
    /// Outcome label of a failure at this stage.
    pub fn outcome(self) -> &'static str {
        match self {
            Self::Load => "load failure",
            Self::Run => "run failure",
        }
    }
}

/// A file that did not load, or a (file, method) run that did not finish.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Failure {
    /// Position of the file in the whole list.
    pub index: usize,
    /// The path as given.
    pub file: String,
    /// Scenario name, if the file loaded.
    pub scenario: Option<String>,
    /// The method, for a run failure (`None`: every method, the file did not load).
    pub method: Option<String>,
    /// Load or run.
    pub stage: Stage,
    /// The error, on one line.
    pub reason: String,
}

/// Wall-clock figures of the batch (left out when runs are compared).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct BatchTiming {
    /// Wall time of the runs, s (summed over shards when merged).
    pub run_seconds: f64,
    /// Runs in parallel (the largest over shards when merged).
    pub jobs: usize,
}

/// The whole `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Summary {
    /// `I/N` for one shard of a batch; `None` for the whole list.
    pub shard: Option<String>,
    /// Files in the whole list (every shard's).
    pub files_total: usize,
    /// Methods, in order.
    pub methods: Vec<String>,
    /// `--replan`.
    pub replan: usize,
    /// `--max-steps`.
    pub max_steps: Option<usize>,
    /// The files of this summary, in list order.
    pub files: Vec<FileEntry>,
    /// Failures, in list order, then method order.
    pub failures: Vec<Failure>,
    /// Every finished run's `metrics.json`, in list order, then method order.
    pub runs: Vec<serde_json::Value>,
    /// Wall-clock figures.
    pub timing: BatchTiming,
}

impl Summary {
    /// Reads `dir/summary.json`.
    pub fn read(dir: &Path) -> Result<Self> {
        let p = dir.join("summary.json");
        let text =
            std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
        serde_json::from_str(&text).with_context(|| {
            format!(
                "{}: not a summary written by `cargo xtask experiments`",
                p.display()
            )
        })
    }

    /// Writes `dir/summary.json`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let p = dir.join("summary.json");
        std::fs::write(&p, serde_json::to_string_pretty(self)? + "\n")
            .with_context(|| format!("writing {}", p.display()))
    }

    /// Whether the run of `method` on file `index` failed (or the file did not load).
    pub fn failed(&self, index: usize, method: &str) -> bool {
        self.failures
            .iter()
            .any(|f| f.index == index && f.method.as_deref().is_none_or(|m| m == method))
    }

    /// Sorts failures by file position, load failures first, then method order.
    pub fn sort_failures(&mut self) {
        let order: BTreeMap<&str, usize> = self
            .methods
            .iter()
            .enumerate()
            .map(|(i, m)| (m.as_str(), i))
            .collect();
        let key = |f: &Failure| {
            (
                f.index,
                f.stage,
                f.method.as_deref().and_then(|m| order.get(m)).copied(),
            )
        };
        let mut failures = std::mem::take(&mut self.failures);
        failures.sort_by_key(|f| key(f));
        self.failures = failures;
    }
}

/// The result folder of each loaded file of one source, by list position:
/// its scenario name, or, where an earlier file of the same source has that
/// name (files made from one template often share it), `NAME~STEM` with the
/// file's stem, then `NAME~POSITION`. A function of the source's own files,
/// so the runs and the report stage agree on it without writing it down.
pub(crate) fn folders(files: &[FileEntry]) -> BTreeMap<usize, String> {
    let mut taken: BTreeSet<String> = BTreeSet::new();
    let mut out = BTreeMap::new();
    for f in files {
        let Some(name) = &f.scenario else { continue };
        let stem = Path::new(&f.file)
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        let folder = [
            name.clone(),
            format!("{name}~{stem}"),
            format!("{name}~{}", f.index),
        ]
        .into_iter()
        .find(|c| !taken.contains(c))
        .unwrap_or_else(|| format!("{name}~{}~{}", f.index, taken.len()));
        taken.insert(folder.clone());
        out.insert(f.index, folder);
    }
    out
}

/// One source of a merge: a folder and its summary.
pub(crate) struct Source {
    /// The folder (holds `SCENARIO/METHOD/` result folders).
    pub dir: PathBuf,
    /// Its `summary.json`.
    pub summary: Summary,
}

/// The merged summary (runs left empty: the caller reads them from the
/// folders) and, per file position, the folder holding its results.
pub(crate) struct Merged {
    /// Files, failures and settings of every source.
    pub summary: Summary,
    /// File position → the folder of its runs (`SOURCE/FOLDER`, holding
    /// one folder per method).
    pub dirs: BTreeMap<usize, PathBuf>,
}

/// Merges shard summaries: the same settings, disjoint files, and
/// together either every file of the list or a single source (a shard's
/// own report).
pub(crate) fn merge(sources: &[Source]) -> Result<Merged> {
    let Some(first) = sources.first() else {
        bail!("no folder to report on");
    };
    let f = &first.summary;
    for s in &sources[1..] {
        let g = &s.summary;
        let differs = |what: &str, a: String, b: String| {
            anyhow::anyhow!(
                "{} and {} come from different batches: {what} {a} against {b}",
                first.dir.display(),
                s.dir.display()
            )
        };
        if g.methods != f.methods {
            return Err(differs("methods", f.methods.join(","), g.methods.join(",")));
        }
        if g.files_total != f.files_total {
            return Err(differs(
                "list length",
                f.files_total.to_string(),
                g.files_total.to_string(),
            ));
        }
        if g.replan != f.replan {
            return Err(differs(
                "--replan",
                f.replan.to_string(),
                g.replan.to_string(),
            ));
        }
        if g.max_steps != f.max_steps {
            return Err(differs(
                "--max-steps",
                format!("{:?}", f.max_steps),
                format!("{:?}", g.max_steps),
            ));
        }
    }
    let mut files: BTreeMap<usize, (FileEntry, usize)> = BTreeMap::new();
    for (k, s) in sources.iter().enumerate() {
        for e in &s.summary.files {
            if e.index >= f.files_total {
                bail!(
                    "{}: file {} at position {} of a list of {}",
                    s.dir.display(),
                    e.file,
                    e.index,
                    f.files_total
                );
            }
            if let Some((other, j)) = files.get(&e.index) {
                bail!(
                    "{} and {} both hold position {} of the list ({}): shards must be disjoint",
                    sources[*j].dir.display(),
                    s.dir.display(),
                    e.index,
                    other.file
                );
            }
            files.insert(e.index, (e.clone(), k));
        }
    }
    let complete = files.len() == f.files_total;
    let shard = if sources.len() == 1 {
        f.shard.clone()
    } else if complete {
        None
    } else {
        let present: BTreeSet<String> = sources
            .iter()
            .filter_map(|s| s.summary.shard.clone())
            .collect();
        bail!(
            "the folders hold {} of the list's {} files (shards {}); run the missing shards first",
            files.len(),
            f.files_total,
            present.into_iter().collect::<Vec<_>>().join(", ")
        );
    };
    if shard.is_none() && !complete {
        bail!(
            "{}: lists {} of {} files but names no shard",
            first.dir.display(),
            files.len(),
            f.files_total
        );
    }

    let failures: Vec<Failure> = sources
        .iter()
        .flat_map(|s| s.summary.failures.iter().cloned())
        .collect();
    let folder_of: Vec<BTreeMap<usize, String>> =
        sources.iter().map(|s| folders(&s.summary.files)).collect();
    let mut entries = Vec::new();
    let mut dirs = BTreeMap::new();
    for (index, (e, k)) in files {
        if let Some(folder) = folder_of[k].get(&index) {
            dirs.insert(index, sources[k].dir.join(folder));
        }
        entries.push(e);
    }
    let mut summary = Summary {
        shard,
        files_total: f.files_total,
        methods: f.methods.clone(),
        replan: f.replan,
        max_steps: f.max_steps,
        files: entries,
        failures,
        runs: Vec::new(),
        timing: BatchTiming {
            run_seconds: sources.iter().map(|s| s.summary.timing.run_seconds).sum(),
            jobs: sources
                .iter()
                .map(|s| s.summary.timing.jobs)
                .max()
                .unwrap_or(1),
        },
    };
    summary.sort_failures();
    Ok(Merged { summary, dirs })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(index: usize, name: Option<&str>) -> FileEntry {
        FileEntry {
            index,
            file: format!("f{index}.xml"),
            path: PathBuf::from(format!("/x/f{index}.xml")),
            scenario: name.map(str::to_string),
            format: name.map(|_| "CommonRoad".to_string()),
            device: name.map(|_| "car".to_string()),
            goal_kind: name.map(|_| "region".to_string()),
        }
    }

    fn summary(shard: Option<&str>, total: usize, files: Vec<FileEntry>) -> Summary {
        Summary {
            shard: shard.map(str::to_string),
            files_total: total,
            methods: vec!["baseline".into(), "proposed".into()],
            replan: 1,
            max_steps: None,
            files,
            failures: Vec::new(),
            runs: Vec::new(),
            timing: BatchTiming {
                run_seconds: 2.0,
                jobs: 1,
            },
        }
    }

    fn source(dir: &str, s: Summary) -> Source {
        Source {
            dir: PathBuf::from(dir),
            summary: s,
        }
    }

    #[test]
    fn two_shards_merge_in_list_order() {
        let mut a = summary(Some("1/2"), 4, vec![entry(0, Some("a")), entry(2, None)]);
        a.failures.push(Failure {
            index: 2,
            file: "f2.xml".into(),
            scenario: None,
            method: None,
            stage: Stage::Load,
            reason: "bad".into(),
        });
        let mut b = summary(
            Some("2/2"),
            4,
            vec![entry(1, Some("b")), entry(3, Some("c"))],
        );
        b.failures.push(Failure {
            index: 1,
            file: "f1.xml".into(),
            scenario: Some("b".into()),
            method: Some("proposed".into()),
            stage: Stage::Run,
            reason: "planner".into(),
        });
        let m = merge(&[source("/s2", b), source("/s1", a)]).unwrap();
        assert_eq!(m.summary.shard, None);
        let idx: Vec<usize> = m.summary.files.iter().map(|e| e.index).collect();
        assert_eq!(idx, [0, 1, 2, 3]);
        let fail: Vec<usize> = m.summary.failures.iter().map(|f| f.index).collect();
        assert_eq!(fail, [1, 2]);
        assert_eq!(m.dirs[&0], PathBuf::from("/s1/a"));
        assert_eq!(m.dirs[&3], PathBuf::from("/s2/c"));
        assert!(
            !m.dirs.contains_key(&2),
            "a file that did not load has no runs"
        );
        assert!(m.summary.failed(1, "proposed"));
        assert!(!m.summary.failed(1, "baseline"));
        assert!(m.summary.failed(2, "baseline"));
        assert!((m.summary.timing.run_seconds - 4.0).abs() < 1e-12);
    }

    #[test]
    fn missing_or_overlapping_shards_are_refused() {
        let a = summary(Some("1/3"), 3, vec![entry(0, Some("a"))]);
        let b = summary(Some("2/3"), 3, vec![entry(1, Some("b"))]);
        let e = merge(&[source("/a", a.clone()), source("/b", b)])
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("hold 2 of the list's 3 files"), "{e}");
        assert!(e.contains("1/3, 2/3"), "{e}");
        let e = merge(&[source("/a", a.clone()), source("/a2", a.clone())])
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("both hold position 0"), "{e}");
        let mut c = summary(Some("2/3"), 3, vec![entry(1, Some("b"))]);
        c.methods = vec!["baseline".into()];
        let e = merge(&[source("/a", a.clone()), source("/c", c)])
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("methods baseline,proposed against baseline"),
            "{e}"
        );
        // one shard alone is a shard's own report
        let m = merge(&[source("/a", a)]).unwrap();
        assert_eq!(m.summary.shard.as_deref(), Some("1/3"));
    }

    #[test]
    fn files_sharing_a_scenario_name_get_folders_of_their_own() {
        let mut files = vec![
            entry(0, Some("same")),
            entry(1, Some("other")),
            entry(2, Some("same")),
            entry(3, None),
            entry(4, Some("same")),
        ];
        files[4].file = "elsewhere/f2.xml".into();
        let f = folders(&files);
        let got: Vec<(usize, &str)> = f.iter().map(|(k, v)| (*k, v.as_str())).collect();
        assert_eq!(
            got,
            [(0, "same"), (1, "other"), (2, "same~f2"), (4, "same~4")]
        );
        // in two shards, each keeps the plain name in its own folder
        let a = summary(Some("1/2"), 2, vec![entry(0, Some("same"))]);
        let b = summary(Some("2/2"), 2, vec![entry(1, Some("same"))]);
        let m = merge(&[source("/a", a), source("/b", b)]).unwrap();
        assert!(m.summary.failures.is_empty());
        assert_eq!(m.dirs[&0], PathBuf::from("/a/same"));
        assert_eq!(m.dirs[&1], PathBuf::from("/b/same"));
    }
}
