//! No extracted folder is left behind by a load that fails, whatever the reason (one test in its
//! own process, with the process's TMPDIR pointed at a private folder that is then inspected).

use std::io::Write;
use std::path::{Path, PathBuf};

use cosim::{LoadOptions, LogLevel};

const GOOD_MD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Stub" guid="{stub-guid}">
  <CoSimulation modelIdentifier="Stub"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>
"#;

fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in entries {
        zip.start_file(*name, options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

fn leftovers(tmp: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(tmp)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("cosim-")
        })
        .collect()
}

#[test]
fn failed_loads_leave_no_extracted_folder() {
    let work = tempfile::tempdir().unwrap();
    let tmp = work.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    // Only this test runs in this process, so nothing else reads TMPDIR meanwhile.
    std::env::set_var("TMPDIR", &tmp);
    assert_eq!(std::env::temp_dir(), tmp);

    // About 150,000 levels (1 MB) in the description: an overflow of the reader's stack on the
    // old recursive tree, which aborted and left the folder behind.
    let deep = GOOD_MD.replace(
        "<ModelStructure/>",
        &format!(
            "<ModelStructure/>{}{}",
            "<a>".repeat(150_000),
            "</a>".repeat(150_000)
        ),
    );
    type Entries = Vec<(&'static str, Vec<u8>)>;
    let cases: Vec<(&str, Entries, &str)> = vec![
        (
            "deep.fmu",
            vec![("modelDescription.xml", deep.into_bytes())],
            "deeper than the limit of 256",
        ),
        (
            "nobinary.fmu",
            vec![("modelDescription.xml", GOOD_MD.as_bytes().to_vec())],
            "no binary for this platform",
        ),
        (
            "garbage.fmu",
            vec![
                ("modelDescription.xml", GOOD_MD.as_bytes().to_vec()),
                ("binaries/linux64/Stub.so", b"not a library".to_vec()),
            ],
            "cannot load binaries/linux64/Stub.so",
        ),
        (
            "big.fmu",
            vec![
                ("modelDescription.xml", GOOD_MD.as_bytes().to_vec()),
                ("resources/zeros", vec![0; 3_000_000]),
            ],
            "extracts to more than the limit of 2000000 bytes",
        ),
    ];
    let options = LoadOptions {
        max_extracted_bytes: 2_000_000,
        ..LoadOptions::with_log_level(LogLevel::Error)
    };
    for (name, entries, needle) in cases {
        let path = work.path().join(name);
        let entries: Vec<(&str, &[u8])> = entries.iter().map(|(n, b)| (*n, b.as_slice())).collect();
        write_zip(&path, &entries);
        let err = cosim::load_fmu(&path, "comp", &options)
            .err()
            .expect(name)
            .to_string();
        assert!(err.contains(needle), "{name}: {err}");
        assert_eq!(
            leftovers(&tmp),
            Vec::<PathBuf>::new(),
            "{name} left its folder"
        );
        assert!(cosim::temp::live_folders().is_empty(), "{name}");
    }
    // A bad .ssp archive too.
    let ssp = work.path().join("empty.ssp");
    write_zip(&ssp, &[("README", b"no ssd here")]);
    let err = cosim::System::load(&ssp).unwrap_err().to_string();
    assert!(
        err.contains("the archive has no SystemStructure.ssd"),
        "{err}"
    );
    assert_eq!(leftovers(&tmp), Vec::<PathBuf>::new());
}
