//! `cargo xtask simulate` on every file of the malformed-input corpus
//! (`tests/malformed/`, issue 7): a non-zero exit status, an `error:` line
//! naming the file and the field, and no panic.

use std::process::Command;

use amble_tests::malformed::{Kind, cases};

#[test]
fn simulate_refuses_every_malformed_file_with_a_failure_status() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask has a parent")
        .to_path_buf();
    let out = std::env::temp_dir().join(format!("amble-xtask-malformed-{}", std::process::id()));
    for case in cases() {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_xtask"));
        cmd.arg("simulate").arg("--out").arg(&out);
        match case.kind {
            Kind::Scenario => cmd.arg("--scenario").arg(case.entry()),
            Kind::Device => cmd
                .arg("--scenario")
                .arg(root.join("scenarios/walkway/campus_walkway.toml"))
                .arg("--device")
                .arg(case.entry()),
        };
        let output = cmd.output().expect("xtask runs");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(
            !output.status.success(),
            "{}: exit status {}",
            case.file,
            output.status
        );
        assert_eq!(output.status.code(), Some(1), "{}: {stderr}", case.file);
        assert!(!stderr.contains("panicked"), "{}: {stderr}", case.file);
        let error = stderr
            .lines()
            .find(|l| l.starts_with("error: "))
            .unwrap_or_else(|| panic!("{}: no `error:` line in {stderr}", case.file));
        if let Err(why) = case.check_message(error) {
            panic!("{why}");
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}
