//! The master on FMI 3.0 FMUs (`target/fmu/fmi3/`): the shipped FMI 3.0 system and the mixed
//! one (FMI 3.0 controller, FMI 2.0 plant) give the FMI 2.0 run's numbers bit for bit, for
//! every paper controller and both algorithms; the importer reads the version from the
//! description and rejects a broken FMI 3.0 archive with a message naming the problem.

use crate::fmus;

use std::io::Write;
use std::path::{Path, PathBuf};

use cosim::{simulate, Algorithm, Assignment, LoadOptions, System};

fn system(name: &str) -> PathBuf {
    fmus::workspace_root().join("systems").join(name)
}

fn fmi3_ready() -> bool {
    if !fmus::fmus_ready() {
        return false;
    }
    let dir = fmus::workspace_root().join("target/fmu/fmi3");
    let ready = fmus::fmu_crates()
        .iter()
        .all(|f| dir.join(f.fmu_file_name()).is_file());
    if !ready {
        let why = "target/fmu/fmi3/*.fmu are missing (fopid pack --fmi all)";
        if std::env::var("FOPID_REQUIRE_ALL").as_deref() == Ok("1") {
            panic!("{why}");
        }
        eprintln!("skipping: {why}");
    }
    ready
}

/// speed and u of a run, as bits.
fn run(ssd: &Path, algorithm: Algorithm, gains: [f64; 5]) -> (Vec<u64>, Vec<u64>) {
    let mut system = System::load(ssd).unwrap_or_else(|e| panic!("{}: {e}", ssd.display()));
    assert_eq!(system.step_order(), vec!["plant", "controller"]);
    let options = fmus::speed_loop_options(
        algorithm,
        gains,
        1000.0,
        vec![Assignment::real("plant", "load_torque", 0.0)],
        0.4,
        &[("plant", "speed"), ("controller", "u")],
    );
    let result = simulate(&mut system, &options).unwrap();
    assert_eq!(result.steps, 4000);
    let bits = |name: &str| -> Vec<u64> {
        result
            .column(name)
            .unwrap()
            .iter()
            .map(|v| v.to_bits())
            .collect()
    };
    (bits("plant.speed"), bits("controller.u"))
}

#[test]
fn fmi3_and_mixed_systems_equal_the_fmi2_run_bit_for_bit() {
    if !fmi3_ready() {
        return;
    }
    for algorithm in [Algorithm::GaussSeidel, Algorithm::Jacobi] {
        for (name, gains) in fmus::CONTROLLERS {
            let two = run(&system("pmsm_speed_loop.ssd"), algorithm, gains);
            let three = run(&system("pmsm_speed_loop_fmi3.ssd"), algorithm, gains);
            let mixed = run(&system("pmsm_speed_loop_mixed.ssd"), algorithm, gains);
            assert!(
                two.0.iter().any(|&b| f64::from_bits(b) > 900.0),
                "{name}: the loop runs"
            );
            assert!(
                three == two,
                "{algorithm:?} {name}: FMI 3.0 differs from FMI 2.0"
            );
            assert!(
                mixed == two,
                "{algorithm:?} {name}: mixed differs from FMI 2.0"
            );
        }
    }
}

#[test]
fn the_importer_reads_the_version_and_the_fmi3_variables() {
    if !fmi3_ready() {
        return;
    }
    let path = fmus::workspace_root().join("target/fmu/fmi3/PmsmPlant.fmu");
    let slave = cosim::load_fmu(&path, "plant", &LoadOptions::default()).unwrap();
    let model = slave.model();
    assert_eq!(model.fmi_version, "3.0");
    let speed = model.variable("speed").unwrap();
    assert_eq!(speed.kind, cosim::model::ValueKind::Real);
    assert_eq!(speed.causality, cosim::model::Causality::Output);
    let time = model.variable("time").unwrap();
    assert_eq!(time.causality, cosim::model::Causality::Independent);
    assert!(!time.settable_at_start);
    assert!(model.variable("iq_ref").unwrap().settable_at_start);
    assert_eq!(model.default_step, Some(1e-4));
}

/// Rewrites an archive with one entry replaced (or removed with `None`).
fn rewrite(source: &Path, target: &Path, entry: &str, content: Option<&[u8]>) {
    let file = std::fs::File::open(source).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let out = std::fs::File::create(target).unwrap();
    let mut writer = zip::ZipWriter::new(out);
    let options = zip::write::SimpleFileOptions::default();
    for i in 0..zip.len() {
        let mut f = zip.by_index(i).unwrap();
        let name = f.name().expect("an entry name").to_string();
        let mut data = Vec::new();
        std::io::Read::read_to_end(&mut f, &mut data).unwrap();
        let data = if name == entry {
            match content {
                Some(c) => c.to_vec(),
                None => continue,
            }
        } else {
            data
        };
        writer.start_file(name, options).unwrap();
        writer.write_all(&data).unwrap();
    }
    writer.finish().unwrap();
}

#[test]
fn broken_fmi3_archives_are_refused_with_a_reason() {
    if !fmi3_ready() {
        return;
    }
    let source = fmus::workspace_root().join("target/fmu/fmi3/PmsmPlant.fmu");
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("broken.fmu");
    let md = {
        let file = std::fs::File::open(&source).unwrap();
        let mut zip = zip::ZipArchive::new(file).unwrap();
        let mut text = String::new();
        std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut text)
            .unwrap();
        text
    };
    let token = md
        .split("instantiationToken=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    let cases: Vec<(Option<String>, &str, &str)> = vec![
        (
            Some(md.replace(token, "{00000000-0000-0000-0000-000000000000}")),
            "modelDescription.xml",
            "does not match",
        ),
        (
            None,
            "binaries/x86_64-linux/PmsmPlant.so",
            "no binary for this platform",
        ),
        (
            Some(md.replace(
                "modelIdentifier=\"PmsmPlant\"",
                "modelIdentifier=\"../PmsmPlant\"",
            )),
            "modelDescription.xml",
            "is not a C identifier",
        ),
        (
            Some(md.replace("fmiVersion=\"3.0\"", "fmiVersion=\"4.0\"")),
            "modelDescription.xml",
            "not supported",
        ),
    ];
    for (content, entry, needle) in cases {
        rewrite(
            &source,
            &target,
            entry,
            content.as_ref().map(|c| c.as_bytes()),
        );
        let err = match cosim::load_fmu(&target, "plant", &LoadOptions::default()) {
            Ok(_) => panic!("{needle}: loaded"),
            Err(e) => e.to_string(),
        };
        assert!(err.contains(needle), "{err:?} should contain {needle:?}");
        assert!(err.contains("broken.fmu"), "{err:?} should name the file");
    }
}
