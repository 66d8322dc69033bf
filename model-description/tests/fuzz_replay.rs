//! The `model_description` fuzz target's inputs as ordinary tests: every committed corpus file
//! (fuzz/corpus/model_description) and every crash or hang input found
//! (fuzz/artifacts/model_description) goes through the same calls as under cargo-fuzz, each
//! within a deadline.

use std::path::Path;
use std::time::{Duration, Instant};

use model_description::ModelDescription;

/// What the fuzz target does with its input.
fn run(data: &[u8]) {
    let _ = model_description::xml::root_attribute(data, "fmiVersion");
    if let Ok(md) = ModelDescription::from_xml_bytes(data) {
        let _ = md.validate();
        let _ = ModelDescription::from_xml(&md.to_xml());
    }
}

#[test]
fn corpus_and_artifacts_replay_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz");
    let mut files = 0;
    for dir in ["corpus/model_description", "artifacts/model_description"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        for entry in entries.flatten() {
            let data = std::fs::read(entry.path()).unwrap();
            let started = Instant::now();
            run(&data);
            let took = started.elapsed();
            assert!(
                took < Duration::from_secs(10),
                "{}: {took:?}",
                entry.path().display()
            );
            files += 1;
        }
    }
    assert!(
        files >= 4,
        "only {files} corpus files: the seeds are missing"
    );
}

#[test]
fn the_shipped_descriptions_in_the_corpus_read() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/model_description");
    for name in [
        "seed_FopidController.xml",
        "seed_PmsmPlant.xml",
        "seed_stub.xml",
    ] {
        let bytes = std::fs::read(root.join(name)).unwrap();
        let md = ModelDescription::from_xml_bytes(&bytes).unwrap();
        assert_eq!(md.fmi_version, "2.0", "{name}");
    }
}
