//! `cargo xtask simulate --device`: a URDF alone runs with the walker's
//! default limits (said on stderr); a file that is neither a profile nor a
//! URDF is refused naming it and what was expected.

use std::process::Command;

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask has a parent")
        .to_path_buf()
}

/// A 10 m walkway, short enough for a quick run.
const SHORT: &str = r#"
time_limit = 12.0
[path]
centre = [[0, 0], [10, 0]]
width = 2.0
[start]
s = 0.5
[goal]
s = 4.0
"#;

#[test]
fn device_takes_a_urdf_with_walker_defaults() {
    let dir = std::env::temp_dir().join(format!("amble-xtask-device-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let scenario = dir.join("short.toml");
    std::fs::write(&scenario, SHORT).expect("write scenario");
    let out = dir.join("out");
    let output = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["simulate", "--method", "baseline", "--scenario"])
        .arg(&scenario)
        .arg("--device")
        .arg(root().join("devices/walker.urdf"))
        .arg("--out")
        .arg(&out)
        .output()
        .expect("xtask runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains("walker.urdf is a URDF") && stderr.contains("devices/walker.toml"),
        "{stderr}"
    );
    let metrics = std::fs::read_to_string(out.join("metrics.json")).expect("metrics.json");
    let m: serde_json::Value = serde_json::from_str(&metrics).expect("parses");
    assert!(
        m["device"].as_str().is_some_and(|d| d.contains("URDF")),
        "{}",
        m["device"]
    );

    // neither TOML nor URDF: refused, naming the file and what was expected
    let bogus = dir.join("device.cfg");
    std::fs::write(&bogus, "walker please\n").expect("write");
    let output = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["simulate", "--scenario"])
        .arg(&scenario)
        .arg("--device")
        .arg(&bogus)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("xtask runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let error = stderr
        .lines()
        .find(|l| l.starts_with("error: "))
        .unwrap_or_else(|| panic!("no error line: {stderr}"));
    assert!(
        error.contains("device.cfg") && error.contains("not a valid TOML device profile"),
        "{error}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
