//! Replays every committed fuzz corpus file (`fuzz/corpus/<target>/*`)
//! through the target body `fuzz/` runs (`amble_tests::fuzz_targets`): the
//! seed corpus and every crash the fuzzer found are regression tests.

use std::path::PathBuf;

use amble_tests::fuzz_targets::TARGETS;

use crate::common::root;

fn corpus_files(target: &str) -> Vec<PathBuf> {
    let dir = root().join("fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

#[test]
fn every_fuzz_corpus_file_replays_without_a_panic() {
    for (target, body) in TARGETS {
        let files = corpus_files(target);
        assert!(!files.is_empty(), "fuzz/corpus/{target} is empty");
        for file in files {
            let data = std::fs::read(&file).expect("corpus file reads");
            let outcome = std::panic::catch_unwind(|| body(&data));
            assert!(outcome.is_ok(), "{target}: {} panics", file.display());
        }
    }
}

#[test]
fn every_fuzz_target_has_a_corpus_and_a_binary() {
    let mut binaries: Vec<String> = std::fs::read_dir(root().join("fuzz/fuzz_targets"))
        .expect("fuzz/fuzz_targets")
        .map(|e| {
            let p = e.expect("directory entry").path();
            p.file_stem()
                .expect("file name")
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let mut corpora: Vec<String> = std::fs::read_dir(root().join("fuzz/corpus"))
        .expect("fuzz/corpus")
        .map(|e| {
            e.expect("directory entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let mut targets: Vec<String> = TARGETS.iter().map(|(n, _)| (*n).to_owned()).collect();
    for v in [&mut binaries, &mut corpora, &mut targets] {
        v.sort();
    }
    assert_eq!(binaries, targets, "fuzz/fuzz_targets/*.rs vs TARGETS");
    assert_eq!(corpora, targets, "fuzz/corpus/* vs TARGETS");
}
