//! The FMU importer's rejections, on hand-made archives: each error names the `.fmu` file.
//!
//! The binaries are a small C fake (`support/fake_fmu.c`) compiled with the system C compiler,
//! so these tests need no FMU from the workspace.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

type FmuSlave = cosim::importer::FmuSlave<cosim::fmi2::Fmi2>;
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
    compile_fake(
        dir,
        false,
        if omit_do_step {
            &["-DOMIT_DO_STEP"]
        } else {
            &[]
        },
    )
}

/// Compiles `support/fake_fmu.c` for FMI 2.0 or (`fmi3`) FMI 3.0 with these defines.
pub(crate) fn compile_fake(dir: &Path, fmi3: bool, defines: &[&str]) -> Vec<u8> {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/support/fake_fmu.c");
    let out = dir.join(format!(
        "fake{}{}.so",
        if fmi3 { 3 } else { 2 },
        defines.join("").replace(['-', '=', '"', '/', '.'], "_")
    ));
    let mut cmd = Command::new("cc");
    cmd.args(["-shared", "-fPIC", "-O1", "-o"])
        .arg(&out)
        .arg(&source)
        .arg(if fmi3 {
            "-DFMI_VERSION=3"
        } else {
            "-DFMI_VERSION=2"
        })
        .args(defines)
        // dladdr, with which the fake finds its script (in libc itself since glibc 2.34).
        .arg("-ldl");
    let status = cmd
        .status()
        .expect("a C compiler (cc) is needed for the loader tests");
    assert!(status.success(), "compiling the fake FMU failed");
    std::fs::read(out).unwrap()
}

/// Writes a zip with the given raw entry names (no normalisation by the zip writer).
pub(crate) fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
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
    assert_eq!(slave.model_description().guid, "{stub-guid}");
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

#[test]
fn a_status_that_is_not_an_fmi_status_is_a_typed_error() {
    let f = Fixture::new();
    // The fake's first fmi2DoStep returns 7.
    let path = f.fmu(
        "seven.fmu",
        &[
            ("modelDescription.xml", GOOD_MD.as_bytes()),
            ("binaries/linux64/Stub.so", &f.stub),
            ("resources/script", b"fmi2DoStep 1 7\n"),
        ],
    );
    let mut slave = FmuSlave::load(&path, "comp", LogLevel::Error).unwrap();
    slave.setup_experiment(0.0, Some(1.0)).unwrap();
    slave.enter_initialization_mode().unwrap();
    slave.exit_initialization_mode().unwrap();
    let err = slave.do_step(0.0, 0.1).unwrap_err();
    let text = err.to_string();
    match err {
        cosim::Error::InvalidStatus {
            component,
            fmu,
            function,
            value,
        } => {
            assert_eq!(
                (component.as_str(), function, value),
                ("comp", "fmi2DoStep", 7)
            );
            assert_eq!(fmu, path);
        }
        other => panic!("expected InvalidStatus, got {other:?}"),
    }
    assert!(
        text.contains("comp (")
            && text.contains("seven.fmu): fmi2DoStep returned 7, which is not an FMI status"),
        "{text}"
    );
    // Nothing about the instance can be trusted after that: it is treated as after fmi2Error,
    // where the table allows no step.
    let text = slave.do_step(0.1, 0.1).unwrap_err().to_string();
    assert!(
        text.contains("comp: fmi2DoStep is not allowed in state Error"),
        "{text}"
    );
}

#[test]
fn a_model_identifier_that_escapes_is_refused_before_anything_loads() {
    let f = Fixture::new();
    let marker = f.dir.path().join("constructor-ran");
    let define = format!("-DMARKER_PATH=\"{}\"", marker.display());
    let evil = compile_fake(f.dir.path(), false, &[&define]);
    // binaries/linux64/../../evil.so is the archive's own top-level evil.so: the identifier
    // alone must be refused, wherever the path would lead.
    let md = GOOD_MD.replace(
        r#"modelIdentifier="Stub""#,
        r#"modelIdentifier="../../evil""#,
    );
    let path = f.fmu(
        "escape.fmu",
        &[
            ("modelDescription.xml", md.as_bytes()),
            ("evil.so", &evil),
            ("binaries/linux64/Stub.so", &f.stub),
        ],
    );
    let err = load_error(&path);
    assert!(err.contains("is not a valid C identifier"), "{err}");
    assert!(!marker.exists(), "the library outside binaries/ was loaded");
}

#[test]
fn symlinks_and_oversized_archives_are_refused_naming_the_entry() {
    let f = Fixture::new();
    // A symlink entry (unix mode 0o120777) pointing out of the folder, then a file below it.
    let path = f.dir.path().join("link.fmu");
    {
        let file = std::fs::File::create(&path).unwrap();
        let mut zip = zip::ZipWriter::new(file);
        let options = zip::write::SimpleFileOptions::default();
        zip.add_symlink("resources", "/tmp", options).unwrap();
        zip.start_file("resources/x", options).unwrap();
        zip.write_all(b"x").unwrap();
        zip.finish().unwrap();
    }
    let err = load_error(&path);
    assert!(
        err.contains("rejected archive entry 'resources': is a symbolic link"),
        "{err}"
    );

    let path = f.fmu(
        "big.fmu",
        &[
            ("modelDescription.xml", GOOD_MD.as_bytes()),
            ("binaries/linux64/Stub.so", &f.stub),
            ("resources/zeros", &vec![0u8; 100_000]),
        ],
    );
    let small = cosim::LoadOptions {
        max_extracted_bytes: 50_000,
        ..cosim::LoadOptions::with_log_level(LogLevel::Error)
    };
    let err = cosim::load_fmu(&path, "comp", &small)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("extracts to more than the limit of 50000 bytes"),
        "{err}"
    );
    assert!(cosim::load_fmu(
        &path,
        "comp",
        &cosim::LoadOptions::with_log_level(LogLevel::Error)
    )
    .is_ok());
}

#[test]
fn a_binary_that_cannot_load_gives_the_loaders_reason() {
    let f = Fixture::new();
    let garbage = f.fmu(
        "garbage.fmu",
        &[
            ("modelDescription.xml", GOOD_MD.as_bytes()),
            ("binaries/linux64/Stub.so", b"this is not a shared library"),
        ],
    );
    let err = load_error(&garbage);
    assert!(
        err.contains(
            "cannot load binaries/linux64/Stub.so (the file is not an ELF shared library)"
        ),
        "{err}"
    );
    // dlerror's own text follows, once.
    assert!(err.matches("Stub.so").count() >= 2, "{err}");
    // The same binary with another machine in its ELF header.
    let mut foreign = f.stub.clone();
    let other: u16 = if cfg!(target_arch = "aarch64") {
        62
    } else {
        183
    };
    foreign[18..20].copy_from_slice(&other.to_le_bytes());
    let path = f.fmu(
        "foreign.fmu",
        &[
            ("modelDescription.xml", GOOD_MD.as_bytes()),
            ("binaries/linux64/Stub.so", &foreign),
        ],
    );
    let err = load_error(&path);
    assert!(
        err.contains(&format!("ELF machine {other}), this host is")),
        "{err}"
    );
}
