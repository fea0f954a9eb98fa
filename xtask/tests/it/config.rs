//! `cargo xtask config`: `--defaults` prints `configs/default.toml` byte
//! for byte and `--out` writes the same; `--config FILE` prints a file's
//! full configuration, which reads back to it; a bad value is refused
//! naming its dotted field.

use std::process::Command;

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask has a parent")
        .to_path_buf()
}

fn xtask(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg("config")
        .args(args)
        .current_dir(root())
        .output()
        .expect("xtask runs")
}

#[test]
fn defaults_print_and_write_the_committed_file() {
    let committed = std::fs::read_to_string(root().join("configs/default.toml")).expect("read");
    let out = xtask(&["--defaults"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8_lossy(&out.stdout) == committed,
        "stdout differs"
    );
    let dir = std::env::temp_dir().join(format!("amble-xtask-config-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("default.toml");
    let out = xtask(&["--defaults", "--out", file.to_str().expect("utf-8 path")]);
    assert!(out.status.success() && out.stdout.is_empty());
    assert!(std::fs::read_to_string(&file).expect("written") == committed);
    // neither flag: a usage error
    assert!(!xtask(&[]).status.success());
}

#[test]
fn a_config_file_is_filled_in_or_refused_by_field() {
    let dir = std::env::temp_dir().join(format!("amble-xtask-config-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("c.toml");
    std::fs::write(&file, "method = \"baseline\"\n[regulation]\nrho = 0.25\n").expect("write");
    let out = xtask(&["--config", file.to_str().expect("utf-8 path")]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let mut want = amble::PlannerConfig::for_method(amble::Method::Baseline);
    want.regulation.rho = 0.25;
    assert_eq!(
        amble::PlannerConfig::from_toml_str(&text, "stdout").expect("reads back"),
        want
    );
    std::fs::write(&file, "[prediction]\nsigma0 = 0.0\n").expect("write");
    let out = xtask(&["--config", file.to_str().expect("utf-8 path")]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("`prediction.sigma0` = 0 is invalid"),
        "{stderr}"
    );
}
