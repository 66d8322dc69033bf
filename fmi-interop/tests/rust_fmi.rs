//! The packed FMUs of both FMI versions imported by the `fmi` crate (rust-fmi 0.8, written
//! independently of this project: its own unzip, XML schema and bindgen-generated C bindings),
//! stepped in the speed loop exactly as `fopid sim` steps the shipped systems (Gauss–Seidel,
//! plant first), and compared with `fopid sim`'s CSV bit for bit. FMU states are saved,
//! serialized, restored and continued through rust-fmi as well. The export layer's example
//! models (examples/) run as `fopid sim` runs their one-component systems, bit for bit too.
//!
//! Needs `target/fmu/*.fmu`, `target/fmu/fmi3/*.fmu` (`fopid pack`), the examples in
//! `target/fmu/examples/` (`fopid pack --manifest-path`) and `target/release/fopid`;
//! without them the tests skip with a message, unless `FOPID_REQUIRE_ALL=1`.

use std::path::{Path, PathBuf};
use std::process::Command;

use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
use fmi::traits::{FmiImport as _, FmiStatus as _};

const STEP: f64 = 1e-4;
const STOP: f64 = 0.3;
const REFERENCE: f64 = 1000.0;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The artefact at `relative`, or `None` after saying why the test is skipped.
fn artefact(relative: &str) -> Option<PathBuf> {
    let path = root().join(relative);
    if path.is_file() {
        return Some(path);
    }
    let message = format!("{relative} is missing (run `cargo run --release -p tools -- pack`)");
    if std::env::var("FOPID_REQUIRE_ALL").is_ok_and(|v| !v.is_empty() && v != "0") {
        panic!("{message}; FOPID_REQUIRE_ALL=1 forbids skipping");
    }
    eprintln!("skipped: {message}");
    None
}

/// A copy of an FMI 3.0 archive that rust-fmi 0.8's strict `fmi-schema` parser accepts. It
/// rejects two things the standard allows and the FMUs write (FMPy's XSD check of the
/// fmi3ModelDescription.xsd confirms them): the `<BaseUnit>` exponents `A` and `K` (it spells
/// them `a` and `k`), and the unit attributes `unit`, `displayUnit` and `quantity` of
/// `<Float64>` (it does not know them). So the copy renames the former and drops the latter.
/// The binary, the instantiationToken, the variables and their value references, causalities
/// and start values are unchanged; units play no part in stepping. The copy is deleted as soon
/// as rust-fmi has extracted it.
fn for_rust_fmi(path: &Path) -> PathBuf {
    use std::io::{Read, Write};
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let copy = tempfile_dir().join(path.file_name().unwrap());
    let mut out = zip::ZipWriter::new(std::fs::File::create(&copy).unwrap());
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).unwrap();
        let name = entry.name().unwrap().to_string();
        let mut data = Vec::new();
        entry.read_to_end(&mut data).unwrap();
        if name == "modelDescription.xml" {
            let text = String::from_utf8(data).unwrap();
            let fixed: Vec<String> = text
                .lines()
                .map(|line| {
                    let trimmed = line.trim_start();
                    if trimmed.starts_with("<BaseUnit ") {
                        line.replace(" A=\"", " a=\"").replace(" K=\"", " k=\"")
                    } else if trimmed.starts_with("<Float64 ") {
                        ["unit", "displayUnit", "quantity"]
                            .iter()
                            .fold(line.to_string(), |l, attr| drop_attribute(&l, attr))
                    } else {
                        line.to_string()
                    }
                })
                .collect();
            data = (fixed.join("\n") + "\n").into_bytes();
        }
        out.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        out.write_all(&data).unwrap();
    }
    out.finish().unwrap();
    copy
}

/// `line` without the attribute ` name="..."` (values never contain a quote: they are escaped).
fn drop_attribute(line: &str, name: &str) -> String {
    let key = format!(" {name}=\"");
    match line.find(&key) {
        None => line.to_string(),
        Some(start) => {
            let value = start + key.len();
            let end = value + line[value..].find('"').expect("a closing quote") + 1;
            format!("{}{}", &line[..start], &line[end..])
        }
    }
}

/// One co-simulation instance, whichever FMI version.
trait Component {
    fn set(&mut self, vr: u32, value: f64);
    fn get(&mut self, vr: u32) -> f64;
    fn step(&mut self, t: f64, h: f64);
}

struct Fmi2(fmi::fmi2::instance::InstanceCS);
struct Fmi3(fmi::fmi3::instance::InstanceCS);

impl Component for Fmi2 {
    fn set(&mut self, vr: u32, value: f64) {
        self.0.set_real(&[vr], &[value]).expect("fmi2SetReal");
    }
    fn get(&mut self, vr: u32) -> f64 {
        let mut v = [0.0];
        self.0.get_real(&[vr], &mut v).expect("fmi2GetReal");
        v[0]
    }
    fn step(&mut self, t: f64, h: f64) {
        self.0.do_step(t, h, true).expect("fmi2DoStep");
    }
}

impl Component for Fmi3 {
    fn set(&mut self, vr: u32, value: f64) {
        self.0.set_float64(&[vr], &[value]).expect("fmi3SetFloat64");
    }
    fn get(&mut self, vr: u32) -> f64 {
        let mut v = [0.0];
        self.0.get_float64(&[vr], &mut v).expect("fmi3GetFloat64");
        v[0]
    }
    fn step(&mut self, t: f64, h: f64) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        self.0
            .do_step(
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
            .expect("fmi3DoStep");
        assert!(!event && !terminate && !early, "fmi3DoStep output flags");
        assert_eq!(last, t + h, "lastSuccessfulTime");
    }
}

/// An FMU loaded (extracted, description read, binary opened) by rust-fmi.
enum Loaded {
    V2(fmi::fmi2::import::Fmi2Import),
    V3(fmi::fmi3::import::Fmi3Import),
}

impl Loaded {
    fn open(path: &Path) -> Loaded {
        let description =
            fmi::import::peek_descr_path(path).expect("rust-fmi reads the description");
        use fmi::schema::traits::FmiModelDescription as _;
        match description.major_version().expect("a version") {
            fmi::schema::MajorVersion::FMI2 => {
                Loaded::V2(fmi::import::from_path(path).expect("rust-fmi imports the FMI 2.0 FMU"))
            }
            fmi::schema::MajorVersion::FMI3 => {
                let copy = for_rust_fmi(path);
                let import = fmi::import::from_path(&copy);
                std::fs::remove_dir_all(copy.parent().unwrap()).ok();
                Loaded::V3(import.expect("rust-fmi imports the FMI 3.0 FMU"))
            }
            other => panic!("unexpected version {other:?}"),
        }
    }

    fn vr(&self, name: &str) -> u32 {
        match self {
            Loaded::V2(i) => {
                i.model_description()
                    .model_variables
                    .variables
                    .iter()
                    .find(|v| v.name == name)
                    .unwrap_or_else(|| panic!("no variable {name}"))
                    .value_reference
            }
            Loaded::V3(i) => i
                .model_description()
                .model_variables
                .find_by_name(name)
                .unwrap_or_else(|| panic!("no variable {name}"))
                .value_reference(),
        }
    }

    /// instantiate → (setupExperiment) → parameters → initialization mode → Step Mode, as the
    /// master does; `inputs` are set in initialization mode.
    fn start(
        &self,
        name: &str,
        parameters: &[(&str, f64)],
        inputs: &[(&str, f64)],
        stop: f64,
    ) -> Box<dyn Component> {
        let resolve = |list: &[(&str, f64)]| -> Vec<(u32, f64)> {
            list.iter().map(|(n, v)| (self.vr(n), *v)).collect()
        };
        let (parameters, inputs) = (resolve(parameters), resolve(inputs));
        match self {
            Loaded::V2(import) => {
                let mut inst = import
                    .instantiate_cs(name, false, false)
                    .expect("fmi2Instantiate");
                inst.setup_experiment(None, 0.0, Some(stop))
                    .expect("fmi2SetupExperiment");
                for (vr, v) in parameters {
                    inst.set_real(&[vr], &[v]).expect("parameter");
                }
                inst.enter_initialization_mode()
                    .expect("fmi2EnterInitializationMode");
                for (vr, v) in inputs {
                    inst.set_real(&[vr], &[v]).expect("input");
                }
                inst.exit_initialization_mode()
                    .expect("fmi2ExitInitializationMode");
                Box::new(Fmi2(inst))
            }
            Loaded::V3(import) => {
                let mut inst = import
                    .instantiate_cs(name, false, false, false, false, &[])
                    .expect("fmi3InstantiateCoSimulation");
                for (vr, v) in parameters {
                    inst.set_float64(&[vr], &[v]).expect("parameter");
                }
                inst.enter_initialization_mode(None, 0.0, Some(stop))
                    .expect("fmi3EnterInitializationMode");
                for (vr, v) in inputs {
                    inst.set_float64(&[vr], &[v]).expect("input");
                }
                inst.exit_initialization_mode()
                    .expect("fmi3ExitInitializationMode");
                Box::new(Fmi3(inst))
            }
        }
    }
}

/// The shipped system's parameter bindings (C1, eq. 29).
const CONTROLLER_PARAMETERS: [(&str, f64); 5] = [
    ("Kp", 8.032),
    ("Ki", 13.207),
    ("Kd", 0.0076),
    ("lambda", 0.983),
    ("mu", 0.983),
];
const PLANT_PARAMETERS: [(&str, f64); 3] = [("K", 47979.257), ("tau1", 127.38), ("tau2", 9995.678)];

/// The speed loop, Gauss–Seidel with the plant first: speed and u at t_k = k·h, k = 0…n.
fn speed_loop(controller: &Loaded, plant: &Loaded) -> (Vec<f64>, Vec<f64>) {
    let mut p = plant.start(
        "plant",
        &PLANT_PARAMETERS,
        &[("iq_ref", 0.0), ("load_torque", 0.0)],
        STOP,
    );
    let mut c = controller.start(
        "controller",
        &[&CONTROLLER_PARAMETERS[..], &[("reference", REFERENCE)]].concat(),
        &[("measurement", 0.0)],
        STOP,
    );
    let (speed, iq_ref, measurement, u) = (
        plant.vr("speed"),
        plant.vr("iq_ref"),
        controller.vr("measurement"),
        controller.vr("u"),
    );
    let steps = (STOP / STEP).round() as usize;
    let mut speeds = vec![p.get(speed)];
    let mut us = vec![c.get(u)];
    for k in 0..steps {
        let t = k as f64 * STEP;
        p.set(iq_ref, *us.last().unwrap());
        p.step(t, STEP);
        let y = p.get(speed);
        c.set(measurement, y);
        c.step(t, STEP);
        speeds.push(y);
        us.push(c.get(u));
    }
    (speeds, us)
}

/// `fopid sim` on the speed loop: the recorded columns of its CSV, by name.
fn fopid_sim(system: &str) -> std::collections::HashMap<String, Vec<f64>> {
    fopid_sim_with(
        system,
        &[
            "--stop",
            &STOP.to_string(),
            "--step",
            &STEP.to_string(),
            &format!("--set=controller.reference={REFERENCE}"),
            "--record",
            "plant.speed",
            "--record",
            "controller.u",
        ],
    )
}

/// `fopid sim` on a shipped system with `args`: the recorded columns of its CSV, by name.
fn fopid_sim_with(system: &str, args: &[&str]) -> std::collections::HashMap<String, Vec<f64>> {
    let fopid = root().join("target/release/fopid");
    let dir = tempfile_dir();
    let csv = dir.join("run.csv");
    let out = Command::new(&fopid)
        .arg("sim")
        .arg(root().join(system))
        .args(args)
        .arg("--out")
        .arg(&csv)
        .output()
        .expect("run fopid sim");
    assert!(
        out.status.success(),
        "fopid sim {system}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).expect("the CSV");
    std::fs::remove_dir_all(&dir).ok();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    for line in lines {
        for (column, cell) in columns.iter_mut().zip(line.split(',')) {
            column.push(cell.parse().expect("a number"));
        }
    }
    header.into_iter().zip(columns).collect()
}

fn tempfile_dir() -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "fmi-interop-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

struct Fmus {
    controller2: Loaded,
    plant2: Loaded,
    controller3: Loaded,
    plant3: Loaded,
}

fn fmus() -> Option<Fmus> {
    Some(Fmus {
        controller2: Loaded::open(&artefact("target/fmu/FopidController.fmu")?),
        plant2: Loaded::open(&artefact("target/fmu/PmsmPlant.fmu")?),
        controller3: Loaded::open(&artefact("target/fmu/fmi3/FopidController.fmu")?),
        plant3: Loaded::open(&artefact("target/fmu/fmi3/PmsmPlant.fmu")?),
    })
}

#[test]
fn rust_fmi_steps_both_versions_and_agrees_with_fopid_sim_bit_for_bit() {
    let Some(f) = fmus() else { return };
    artefact("target/release/fopid").expect("fopid");
    let (speed2, u2) = speed_loop(&f.controller2, &f.plant2);
    let (speed3, u3) = speed_loop(&f.controller3, &f.plant3);
    let (speed_mixed, u_mixed) = speed_loop(&f.controller3, &f.plant2);
    // The loop is a real step response (C1 overshoots ~22 % and settles near 1000 rpm).
    let peak = speed2.iter().cloned().fold(f64::MIN, f64::max);
    assert!(peak > 1.1 * REFERENCE && (speed2.last().unwrap() - REFERENCE).abs() < 20.0);
    // FMI 3.0 and mixed runs equal the FMI 2.0 run bit for bit.
    assert_eq!(bits(&speed3), bits(&speed2));
    assert_eq!(bits(&u3), bits(&u2));
    assert_eq!(bits(&speed_mixed), bits(&speed2));
    assert_eq!(bits(&u_mixed), bits(&u2));
    // And `fopid sim` on the shipped systems gives the same numbers.
    for system in [
        "systems/pmsm_speed_loop.ssd",
        "systems/pmsm_speed_loop_fmi3.ssd",
        "systems/pmsm_speed_loop_mixed.ssd",
    ] {
        let sim = fopid_sim(system);
        assert_eq!(
            bits(&sim["plant.speed"]),
            bits(&speed2),
            "{system}: plant.speed"
        );
        assert_eq!(
            bits(&sim["controller.u"]),
            bits(&u2),
            "{system}: controller.u"
        );
    }
}

#[test]
fn fmu_states_round_trip_through_rust_fmi_bit_for_bit() {
    // rust-fmi 0.8 exposes FMU states for FMI 2.0 only (its FMI 3.0 state API is compiled
    // out); FMI 3.0 state round trips are checked by fmi3-export's tests and through FMPy.
    let Some(f) = fmus() else { return };
    let Loaded::V2(import) = &f.controller2 else {
        unreachable!()
    };
    let (measurement, u) = (f.controller2.vr("measurement"), f.controller2.vr("u"));
    let mut c = import.instantiate_cs("c", false, false).unwrap();
    c.setup_experiment(None, 0.0, None).unwrap();
    c.set_real(&[f.controller2.vr("reference")], &[1.0])
        .unwrap();
    c.enter_initialization_mode().unwrap();
    c.exit_initialization_mode().unwrap();
    let run = |c: &mut fmi::fmi2::instance::InstanceCS, from: usize| -> Vec<u64> {
        let mut out = Vec::new();
        for k in from..from + 50 {
            c.set_real(&[measurement], &[0.001 * k as f64]).unwrap();
            c.do_step(k as f64 * STEP, STEP, true).unwrap();
            let mut v = [0.0];
            c.get_real(&[u], &mut v).unwrap();
            out.push(v[0].to_bits());
        }
        out
    };
    run(&mut c, 0);
    let state = c.get_fmu_state().expect("fmi2GetFMUstate");
    let bytes = c
        .serialize_fmu_state(&state)
        .expect("fmi2SerializeFMUstate");
    let first = run(&mut c, 50);
    let restored = c
        .deserialize_fmu_state(&bytes)
        .expect("fmi2DeSerializeFMUstate");
    assert!(c.set_fmu_state(&restored).ok().is_ok(), "fmi2SetFMUstate");
    let again = run(&mut c, 50);
    assert_eq!(first, again);
    assert!(
        first.iter().any(|&b| f64::from_bits(b) != 0.0),
        "the controller responds"
    );
}

/// The export layer's example models (examples/: continuous models, integrated within each
/// step by the layer's solver, with a state event for the ball), stepped by rust-fmi as
/// `fopid sim` steps their one-component systems (t_k = k·h, fixed h), equal to its CSV bit
/// for bit in both versions.
#[test]
fn example_models_run_in_rust_fmi_with_fopid_sims_numbers() {
    const EXAMPLE_STEP: f64 = 0.01;
    let examples: [(&str, &str, &[&str], f64); 3] = [
        ("Dahlquist", "example_dahlquist", &["x"], 10.0),
        ("VanDerPol", "example_van_der_pol", &["x0", "x1"], 20.0),
        ("BouncingBall", "example_bouncing_ball", &["h", "v"], 3.0),
    ];
    for (model, system, outputs, stop) in examples {
        for (folder, suffix) in [
            ("target/fmu/examples", ""),
            ("target/fmu/examples/fmi3", "_fmi3"),
        ] {
            let Some(path) = artefact(&format!("{folder}/{model}.fmu")) else {
                return;
            };
            artefact("target/release/fopid").expect("fopid");
            let fmu = Loaded::open(&path);
            let vrs: Vec<u32> = outputs.iter().map(|name| fmu.vr(name)).collect();
            let mut instance = fmu.start("model", &[], &[], stop);
            let mut columns: Vec<Vec<f64>> = vrs.iter().map(|&vr| vec![instance.get(vr)]).collect();
            let steps = (stop / EXAMPLE_STEP).round() as usize;
            for k in 0..steps {
                instance.step(k as f64 * EXAMPLE_STEP, EXAMPLE_STEP);
                for (column, &vr) in columns.iter_mut().zip(&vrs) {
                    column.push(instance.get(vr));
                }
            }
            let sim = fopid_sim_with(
                &format!("systems/{system}{suffix}.ssd"),
                &["--step", &EXAMPLE_STEP.to_string()],
            );
            for (name, column) in outputs.iter().zip(&columns) {
                assert_eq!(
                    bits(&sim[&format!("model.{name}")]),
                    bits(column),
                    "{model}{suffix}: {name}"
                );
            }
            // The runs are the models' own, not a constant: Dahlquist decays, the oscillator
            // swings, the ball bounces back up.
            let first = &columns[0];
            let (lowest, highest) = first
                .iter()
                .fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            assert!(
                highest - lowest > 0.5,
                "{model}{suffix}: {name} hardly moves",
                name = outputs[0]
            );
        }
    }
}
