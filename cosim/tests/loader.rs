//! The FMU importer's rejections, on hand-made archives: each error names the `.fmu` file.
//!
//! The binaries are a small C stub (`support/stub_fmu.c`) compiled with the system C compiler,
//! so these tests need no FMU from the workspace.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use cosim::fmu::FmuSlave;
use cosim::{LogLevel, Slave};

const GOOD_MD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Stub" guid="{stub-guid}">
  <CoSimulation modelIdentifier="Stub"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="2" dependencies=""/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

fn compile_stub(dir: &Path, omit_do_step: bool) -> Vec<u8> {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/support/stub_fmu.c");
    let out = dir.join(if omit_do_step {
        "stub_nostep.so"
    } else {
        "stub.so"
    });
    let mut cmd = Command::new("cc");
    cmd.args(["-shared", "-fPIC", "-O1", "-o"])
        .arg(&out)
        .arg(&source);
    if omit_do_step {
        cmd.arg("-DOMIT_DO_STEP");
    }
    let status = cmd
        .status()
        .expect("a C compiler (cc) is needed for the loader tests");
    assert!(status.success(), "compiling the stub FMU failed");
    std::fs::read(out).unwrap()
}

/// Writes a zip with the given raw entry names (no normalisation by the zip writer).
fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
    let file = std::fs::File::create(path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let options =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, bytes) in entries {
        zip.start_file(*name, options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

struct Fixture {
    dir: tempfile::TempDir,
    stub: Vec<u8>,
}

impl Fixture {
    fn new() -> Fixture {
        let dir = tempfile::tempdir().unwrap();
        let stub = compile_stub(dir.path(), false);
        Fixture { dir, stub }
    }

    fn fmu(&self, name: &str, entries: &[(&str, &[u8])]) -> PathBuf {
        let path = self.dir.path().join(name);
        write_zip(&path, entries);
        path
    }
}

fn load_error(path: &Path) -> String {
    match FmuSlave::load(path, "comp", LogLevel::Error) {
        Ok(_) => panic!("{} loaded but should not", path.display()),
        Err(e) => {
            let text = e.to_string();
            assert!(
                text.starts_with(&format!("{}: ", path.display())),
                "error does not name the file: {text}"
            );
            assert!(!text.contains('\n'), "one line: {text}");
            text
        }
    }
}

#[test]
fn a_well_formed_stub_loads_steps_and_drops() {
    let f = Fixture::new();
    let path = f.fmu(
        "good.fmu",
        &[
            ("modelDescription.xml", GOOD_MD.as_bytes()),
            ("binaries/linux64/Stub.so", &f.stub),
        ],
    );
    let mut slave = FmuSlave::load(&path, "comp", LogLevel::Error).unwrap();
    assert_eq!(slave.instance_name(), "comp");
    assert_eq!(slave.description().guid, "{stub-guid}");
    slave.setup_experiment(0.0, Some(1.0)).unwrap();
    slave.enter_initialization_mode().unwrap();
    slave.exit_initialization_mode().unwrap();
    slave.do_step(0.0, 0.1).unwrap();
    drop(slave); // terminates and frees; must not crash
}

#[test]
fn entries_escaping_the_folder_are_rejected() {
    let f = Fixture::new();
    for (file, entry, reason) in [
        ("dotdot.fmu", "../evil", "contains '..'"),
        ("nested.fmu", "binaries/../../evil", "contains '..'"),
        ("abs.fmu", "/abs", "is an absolute path"),
        (
            "backslash.fmu",
            "binaries\\linux64\\Stub.so",
            "contains a backslash",
        ),
    ] {
        let path = f.fmu(
            file,
            &[
                ("modelDescription.xml", GOOD_MD.as_bytes()),
                (entry, b"x"),
                ("binaries/linux64/Stub.so", &f.stub),
            ],
        );
        let err = load_error(&path);
        assert!(
            err.contains(&format!("rejected archive entry '{entry}'")) && err.contains(reason),
            "{err}"
        );
    }
    // Nothing was written outside the extraction folder.
    assert!(!f.dir.path().join("evil").exists());
}

#[test]
fn a_missing_binary_is_named() {
    let f = Fixture::new();
    let path = f.fmu(
        "nobinary.fmu",
        &[
            ("modelDescription.xml", GOOD_MD.as_bytes()),
            ("binaries/win64/Stub.dll", &f.stub),
        ],
    );
    let err = load_error(&path);
    assert!(
        err.contains("no binary for this platform: binaries/linux64/Stub.so is missing"),
        "{err}"
    );
}

#[test]
fn bad_xml_is_reported_with_its_position() {
    let f = Fixture::new();
    let broken = GOOD_MD.replace("</ModelVariables>", "");
    let path = f.fmu(
        "badxml.fmu",
        &[
            ("modelDescription.xml", broken.as_bytes()),
            ("binaries/linux64/Stub.so", &f.stub),
        ],
    );
    let err = load_error(&path);
    assert!(err.contains("modelDescription.xml: "), "{err}");
    assert!(err.contains("line "), "{err}");
    let path = f.fmu("nomd.fmu", &[("binaries/linux64/Stub.so", &f.stub)]);
    assert!(load_error(&path).contains("no modelDescription.xml"));
}

#[test]
fn a_guid_the_binary_refuses_gives_the_fmus_own_message() {
    let f = Fixture::new();
    let md = GOOD_MD.replace("{stub-guid}", "{another-guid}");
    let path = f.fmu(
        "guid.fmu",
        &[
            ("modelDescription.xml", md.as_bytes()),
            ("binaries/linux64/Stub.so", &f.stub),
        ],
    );
    let err = load_error(&path);
    assert!(err.contains("fmi2Instantiate returned NULL"), "{err}");
    assert!(err.contains("{another-guid}"), "{err}");
    assert!(
        err.contains("GUID mismatch: this binary is {stub-guid}"),
        "{err}"
    );
}

#[test]
fn a_missing_symbol_fails_the_load() {
    let f = Fixture::new();
    let nostep = compile_stub(f.dir.path(), true);
    let path = f.fmu(
        "nostep.fmu",
        &[
            ("modelDescription.xml", GOOD_MD.as_bytes()),
            ("binaries/linux64/Stub.so", &nostep),
        ],
    );
    let err = load_error(&path);
    assert!(
        err.contains("binaries/linux64/Stub.so lacks the function fmi2DoStep"),
        "{err}"
    );
}

#[test]
fn missing_and_corrupt_archives() {
    let f = Fixture::new();
    let missing = f.dir.path().join("absent.fmu");
    assert!(load_error(&missing).contains("no such FMU file"));
    let corrupt = f.dir.path().join("corrupt.fmu");
    std::fs::write(&corrupt, b"PK\x03\x04 this is not a zip").unwrap();
    assert!(load_error(&corrupt).contains("not a valid zip archive"));
}
