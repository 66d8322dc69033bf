//! `fopid sim` end to end: the paper's controllers against the exact loop, partial CSV output on
//! failure, and one-line errors with a non-zero exit for bad input.

use crate::support;
use support::scratch;

use crate::fmus;

use std::path::Path;
use std::process::{Command, Output};

use fopid::{FopidParams, Plant};

fn fopid(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fopid"))
        .current_dir(fmus::workspace_root())
        .args(args)
        .output()
        .unwrap()
}

/// Asserts a failed run: exit ≠ 0 and exactly one stderr line `error: ...` containing `needle`.
fn assert_one_line_error(output: &Output, needle: &str) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !output.status.success(),
        "expected failure, stderr: {stderr}"
    );
    let errors: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("error: "))
        .collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(
        errors[0].contains(needle),
        "expected '{needle}' in '{}'",
        errors[0]
    );
}

/// Reads a CSV written by `fopid sim`, checking that every line is complete.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "the file ends mid-row");
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    assert_eq!(header[0], "time");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            let row: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            assert_eq!(row.len(), header.len(), "incomplete row '{l}'");
            row
        })
        .collect();
    (header, rows)
}

fn check_controllers(algorithm: &str, tolerance: f64) {
    if !fmus::fmus_ready() {
        return;
    }
    let dir = scratch(algorithm);
    for (name, gains) in fmus::CONTROLLERS {
        let csv = dir.join(format!("{name}.csv"));
        let mut args: Vec<String> = [
            "sim",
            "systems/pmsm_speed_loop.ssd",
            "--stop",
            "1",
            "--step",
            "1e-4",
            "--algorithm",
            algorithm,
            "--set",
            "controller.reference=1",
            "--json",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        args.push(csv.display().to_string());
        for (target, value) in fmus::gain_sets(gains) {
            args.push("--set".into());
            args.push(format!("{target}={value}"));
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let output = fopid(&refs);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
        assert_eq!(json["steps"], 10_000);
        assert_eq!(json["metrics"]["variable"], "plant.speed");
        let (header, rows) = read_csv(&csv);
        let speed = header.iter().position(|h| h == "plant.speed").unwrap();
        let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let params = FopidParams {
            kp: gains[0],
            ki: gains[1],
            kd: gains[2],
            lambda: gains[3],
            mu: gains[4],
        };
        let exact = fopid::reference::step_response(&params, &Plant::PMSM, &times).unwrap();
        let err = rows
            .iter()
            .zip(&exact)
            .map(|(r, e)| (r[speed] - e).abs())
            .fold(0.0, f64::max);
        eprintln!("{algorithm} {name}: max |speed - exact| = {err:.3e}");
        assert!(err <= tolerance, "{algorithm} {name}: {err} > {tolerance}");
        let final_speed = json["final_values"]["plant.speed"].as_f64().unwrap();
        assert_eq!(final_speed, rows.last().unwrap()[speed]);
    }
}

#[test]
fn paper_controllers_gauss_seidel_within_half_a_percent_of_the_exact_loop() {
    check_controllers("gauss-seidel", 0.005);
}

#[test]
fn paper_controllers_jacobi_within_one_percent_of_the_exact_loop() {
    check_controllers("jacobi", 0.01);
}

#[test]
fn a_run_failing_mid_way_leaves_only_complete_rows() {
    if !fmus::fmus_ready() {
        return;
    }
    let dir = scratch(&line!().to_string());
    let csv = dir.join("partial.csv");
    let output = fopid(&[
        "sim",
        "systems/pmsm_speed_loop.ssd",
        "--set",
        "controller.reference=1",
        "--input",
        "plant.load_torque=step:0.5:0:NaN",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_one_line_error(&output, "signal 'plant.load_torque': value NaN at t = 0.5");
    let (_, rows) = read_csv(&csv);
    // Rows at t = 0 … 0.5 (the failing step starts at 0.5 and was never taken).
    assert_eq!(rows.len(), 5001);
    assert!((rows.last().unwrap()[0] - 0.5).abs() < 1e-12);

    // An FMU that refuses its parameters (at set, initialization or the first step): the
    // error is the FMU's, on one line, and the file holds no partial line.
    let csv = dir.join("refused.csv");
    let output = fopid(&[
        "sim",
        "systems/pmsm_speed_loop.ssd",
        "--stop",
        "1001",
        "--step",
        "1001",
        "--out",
        csv.to_str().unwrap(),
    ]);
    // 1.001e7 samples in one step: beyond the controller's per-call bound (fmi2Discard).
    assert_one_line_error(&output, "controller: fmi2DoStep returned fmi2Discard");
    let (_, rows) = read_csv(&csv);
    assert_eq!(
        rows.len(),
        1,
        "only the initial row precedes the failing first step"
    );
}

#[test]
fn bad_input_gives_one_line_and_a_non_zero_exit() {
    let ssd = "systems/pmsm_speed_loop.ssd";
    // Checked before any FMU is loaded.
    assert_one_line_error(
        &fopid(&["sim", ssd, "--step", "0"]),
        "step size 0 must be > 0",
    );
    assert_one_line_error(&fopid(&["sim", ssd, "--step", "-1e-4"]), "must be > 0");
    assert_one_line_error(
        &fopid(&["sim", ssd, "--start", "1", "--stop", "0.5"]),
        "stop time 0.5 must be finite and after the start time 1",
    );
    assert_one_line_error(
        &fopid(&["sim", ssd, "--set", "Kp"]),
        "'Kp' is not of the form",
    );
    assert_one_line_error(
        &fopid(&["sim", ssd, "--input", "plant.load_torque=ramp:1"]),
        "unknown signal kind 'ramp'",
    );
    assert_one_line_error(
        &fopid(&["sim", ssd, "--algorithm", "rk4"]),
        "'rk4' is not one of",
    );
    assert_one_line_error(
        &fopid(&["sim", ssd, "--log", "loud"]),
        "'loud' is not one of",
    );
    assert_one_line_error(&fopid(&["sim", "no/such.ssd"]), "no/such.ssd");

    let dir = scratch(&line!().to_string());
    let text = std::fs::read_to_string(fmus::pmsm_ssd()).unwrap();
    let missing = dir.join("missing.ssd");
    std::fs::write(
        &missing,
        text.replace("../target/fmu/FopidController.fmu", "Nope.fmu"),
    )
    .unwrap();
    assert_one_line_error(
        &fopid(&["sim", missing.to_str().unwrap()]),
        "Nope.fmu: no such file",
    );
    let corrupt = dir.join("corrupt.ssd");
    std::fs::write(dir.join("Corrupt.fmu"), b"not a zip").unwrap();
    std::fs::write(
        &corrupt,
        text.replace("../target/fmu/FopidController.fmu", "Corrupt.fmu"),
    )
    .unwrap();
    assert_one_line_error(
        &fopid(&["sim", corrupt.to_str().unwrap()]),
        "Corrupt.fmu: not a valid zip archive",
    );

    if !fmus::fmus_ready() {
        return;
    }
    assert_one_line_error(
        &fopid(&["sim", ssd, "--set", "motor.Kp=1"]),
        "unknown component 'motor'",
    );
    assert_one_line_error(
        &fopid(&["sim", ssd, "--set", "controller.Kq=1"]),
        "controller.Kq: no such variable",
    );
    assert_one_line_error(
        &fopid(&["sim", ssd, "--set", "controller.Kp=fast"]),
        "controller.Kp: value 'fast' is not a number",
    );
    assert_one_line_error(
        &fopid(&["sim", ssd, "--input", "controller.measurement=const:1"]),
        "already driven",
    );
}

/// Runs `fopid sim ... --json --out CSV` and returns the JSON and the CSV.
fn sim_json(args: &[&str], csv: &Path) -> (serde_json::Value, Vec<String>, Vec<Vec<f64>>) {
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--json", "--out", csv.to_str().unwrap()]);
    let output = fopid(&all);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let (header, rows) = read_csv(csv);
    (json, header, rows)
}

#[test]
fn metrics_default_to_the_system_output_against_the_reference_signal() {
    if !fmus::fmus_ready() {
        return;
    }
    let dir = scratch(&line!().to_string());
    let ssd = "systems/pmsm_speed_loop.ssd";
    // A 100 rpm step through the system input `reference`: the metrics must be those of the
    // speed (the source of the system output `speed`), relative to 100 rpm.
    let (json, header, rows) = sim_json(
        &[
            "sim",
            ssd,
            "--stop",
            "1",
            "--input",
            "reference=step:0:0:100",
        ],
        &dir.join("default.csv"),
    );
    let metrics = &json["metrics"];
    assert_eq!(metrics["variable"], "plant.speed");
    assert_eq!(
        metrics["variable_chosen_as"],
        "drives system output 'speed'"
    );
    assert_eq!(metrics["reference_variable"], "controller.reference");
    assert_eq!(metrics["reference"], 100.0);
    // Truth: the exact continuous C1 loop (the shipped system's bound gains). Gauss–Seidel stays
    // within 0.5 % of the step of it (the test above), so the overshoots, both in % of the step,
    // differ by at most 0.5 percentage points.
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let c1 = fmus::CONTROLLERS[0].1;
    let params = FopidParams {
        kp: c1[0],
        ki: c1[1],
        kd: c1[2],
        lambda: c1[3],
        mu: c1[4],
    };
    let exact: Vec<f64> = fopid::reference::step_response(&params, &Plant::PMSM, &times)
        .unwrap()
        .iter()
        .map(|y| 100.0 * y)
        .collect();
    let exact_overshoot = fopid::metrics::step_metrics(&times, &exact, 100.0)
        .unwrap()
        .overshoot_pct;
    let overshoot = metrics["overshoot_pct"].as_f64().unwrap();
    eprintln!("overshoot {overshoot:.3} % vs exact loop {exact_overshoot:.3} %");
    assert!(
        (overshoot - exact_overshoot).abs() <= 0.5,
        "{overshoot} vs {exact_overshoot}"
    );
    assert!(header.contains(&"controller.u".to_string()));

    // Explicit choices win: the controller output, and the load input as the step size.
    let (json, _, _) = sim_json(
        &[
            "sim",
            ssd,
            "--stop",
            "0.1",
            "--set",
            "controller.reference=1",
            "--input",
            "load_torque=const:2",
            "--metrics",
            "controller.u",
            "--reference",
            "load_torque",
        ],
        &dir.join("explicit.csv"),
    );
    assert_eq!(json["metrics"]["variable"], "controller.u");
    assert_eq!(json["metrics"]["variable_chosen_as"], "--metrics");
    assert_eq!(json["metrics"]["reference_variable"], "plant.load_torque");
    assert_eq!(json["metrics"]["reference"], 2.0);

    // Without system output connectors the first recorded variable is used.
    let text = std::fs::read_to_string(fmus::pmsm_ssd()).unwrap();
    let no_outputs = text
        .replace(
            r#"<ssd:Connector name="speed" kind="output"><ssc:Real/></ssd:Connector>"#,
            "",
        )
        .replace(
            r#"<ssd:Connection startElement="plant" startConnector="speed" endConnector="speed"/>"#,
            "",
        );
    assert_ne!(
        no_outputs, text,
        "the shipped system changed: update this test"
    );
    // Written beside target/fmu (references may not leave the .ssd folder's parent, nor be
    // absolute), with the FMU sources relative to it.
    let beside = fmus::workspace_root().join(format!("target/sim-test-{}", std::process::id()));
    std::fs::create_dir_all(&beside).unwrap();
    let no_outputs_ssd = beside.join("no_outputs.ssd");
    std::fs::write(
        &no_outputs_ssd,
        no_outputs.replace("../target/fmu/", "../fmu/"),
    )
    .unwrap();
    let (json, _, _) = sim_json(
        &[
            "sim",
            no_outputs_ssd.to_str().unwrap(),
            "--stop",
            "0.1",
            "--set",
            "controller.reference=1",
            "--record",
            "plant.speed",
            "--record",
            "controller.u",
        ],
        &dir.join("no_outputs.csv"),
    );
    assert_eq!(json["metrics"]["variable"], "plant.speed");
    assert_eq!(
        json["metrics"]["variable_chosen_as"],
        "first recorded variable"
    );
    std::fs::remove_dir_all(&beside).unwrap();

    // A --reference that names nothing fails before the run, in one line.
    assert_one_line_error(
        &fopid(&["sim", ssd, "--reference", "nope"]),
        "invalid --reference: 'nope' is neither component.variable nor a system input connector",
    );
}
