//! The `ssd` fuzz target's inputs as ordinary tests: every committed corpus file
//! (fuzz/corpus/ssd) and every crash or hang input found (fuzz/artifacts/ssd) goes through the
//! same calls as under cargo-fuzz, each within a deadline.

use std::path::Path;
use std::time::{Duration, Instant};

/// What the fuzz target does with its input.
fn run(data: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(data) else {
        return false;
    };
    let base = Path::new("/nonexistent-fuzz-base");
    match cosim::ssp::parse_ssd(text, Path::new("fuzz.ssd"), base) {
        Ok(s) => {
            let _ = s.output_sources();
            for c in &s.system_connectors {
                let _ = s.input_targets(&c.name);
            }
            true
        }
        Err(_) => false,
    }
}

#[test]
fn corpus_and_artifacts_replay_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz");
    let mut files = 0;
    let mut parsed = 0;
    for dir in ["corpus/ssd", "artifacts/ssd"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        for entry in entries.flatten() {
            let data = std::fs::read(entry.path()).unwrap();
            let started = Instant::now();
            parsed += run(&data) as usize;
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
    // The seeds that are valid systems (shipped, OSP layout, bindings) read.
    assert!(
        parsed >= 3,
        "only {parsed} of {files} corpus files read as systems"
    );
}
