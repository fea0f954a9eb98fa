//! The malformed-input corpus (`tests/malformed/`, issue 7): every file is
//! refused by its loader with a one-line error naming the file, the field
//! and (where the format has lines) the line; the manifest and the folder
//! list the same files; the bundled scenarios and devices still load.

use std::collections::BTreeSet;

use amble::device::DeviceModel;
use amble_tests::malformed::{Kind, cases, dir};

use crate::common::{root, scenario_files};

#[test]
fn every_malformed_file_is_refused_naming_the_file_and_the_field() {
    let cases = cases();
    assert!(cases.len() >= 20, "{} cases", cases.len());
    for case in &cases {
        let message = match case.kind {
            Kind::Scenario => amble::scenario::load(case.entry())
                .map(|_| ())
                .map_err(|e| e.to_string()),
            Kind::Device => DeviceModel::from_profile_file(case.entry())
                .map(|_| ())
                .map_err(|e| e.to_string()),
        }
        .expect_err(&format!("{} ({}) loaded", case.file, case.fault));
        if let Err(why) = case.check_message(&message) {
            panic!("{why}");
        }
    }
}

#[test]
fn the_manifest_and_the_malformed_folder_list_the_same_files() {
    let mut on_disk = BTreeSet::new();
    for sub in ["scenarios", "devices"] {
        for e in std::fs::read_dir(dir().join(sub)).expect("corpus folder") {
            let name = e.expect("directory entry").file_name();
            on_disk.insert(format!("{sub}/{}", name.to_string_lossy()));
        }
    }
    let mut listed = BTreeSet::new();
    for case in cases() {
        assert!(
            listed.insert(case.file.clone()),
            "{} listed twice",
            case.file
        );
        if let Some(via) = case.via {
            listed.insert(via);
        }
    }
    assert_eq!(on_disk, listed, "tests/malformed/ vs manifest.toml");
    let top: BTreeSet<String> = std::fs::read_dir(dir())
        .expect("tests/malformed")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    let expected: BTreeSet<String> = ["devices", "manifest.toml", "scenarios"]
        .map(String::from)
        .into();
    assert_eq!(top, expected, "tests/malformed/ holds only the corpus");
}

#[test]
fn the_stricter_readers_still_load_every_bundled_file() {
    for file in scenario_files("commonroad", "xml")
        .into_iter()
        .chain(scenario_files("walkway", "toml"))
    {
        if let Err(e) = amble::scenario::load(&file) {
            panic!("{}: {e}", file.display());
        }
    }
    for profile in ["walker.toml", "vehicle.toml"] {
        let path = root().join("devices").join(profile);
        if let Err(e) = DeviceModel::from_profile_file(&path) {
            panic!("{e}");
        }
    }
}
