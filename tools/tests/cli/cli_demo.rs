//! `fopid demo` end to end: tune, pack, co-simulate with the Rust master, table and out/.
//! Checked against the paper's C1 (eq. 30) and the exact continuous response.

use crate::support;
use support::scratch;

use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The value printed after `name` in the demo's table.
fn table_value(stdout: &str, name: &str) -> f64 {
    let line = stdout
        .lines()
        .find(|l| {
            l.trim_start()
                .strip_prefix(name)
                .is_some_and(|rest| rest.starts_with(' '))
        })
        .unwrap_or_else(|| panic!("no line '{name}' in:\n{stdout}"));
    line.trim_start()[name.len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap_or_else(|e| panic!("'{line}': {e}"))
}

#[test]
fn demo_tunes_packs_cosimulates_and_writes_out() {
    let out = scratch("ok");
    let output = Command::new(env!("CARGO_BIN_EXE_fopid"))
        .current_dir(workspace_root())
        .args(["demo", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "stdout:\n{stdout}\nstderr:\n{stderr}"
    );

    // The default takes a from the estimation model (or the paper's value) and says which.
    assert!(stdout.starts_with("a: "), "{stdout}");
    assert!(stdout.contains("from the estimation model"), "{stdout}");
    // Within 5 % of the brute-force optimum at the PMSM, (40 rad/s, 55°): a = 10.547 with λ ≤ 1
    // (estimation/README.md, tests/brute_force.rs).
    let a = table_value(&stdout, "a");
    assert!((a / 10.547 - 1.0).abs() < 0.05, "a = {a}");
    assert!((table_value(&stdout, "achieved ωc (rad/s)") - 40.0).abs() < 1e-2);
    assert!((table_value(&stdout, "achieved φm (deg)") - 55.0).abs() < 1e-2);

    // Overshoot and settling against the exact continuous response of the printed gains.
    let params = fopid::FopidParams {
        kp: table_value(&stdout, "Kp"),
        ki: table_value(&stdout, "Ki"),
        kd: table_value(&stdout, "Kd"),
        lambda: table_value(&stdout, "λ = μ"),
        mu: table_value(&stdout, "λ = μ"),
    };
    let t: Vec<f64> = (1..=500).map(|i| i as f64 * 1e-3).collect();
    let y = fopid::reference::step_response(&params, &fopid::Plant::PMSM, &t).unwrap();
    let peak = y.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let exact_overshoot = (peak - 1.0) * 100.0;
    let overshoot = table_value(&stdout, "overshoot (%)");
    assert!(
        (overshoot - exact_overshoot).abs() < 0.5,
        "{overshoot} vs exact {exact_overshoot}"
    );
    let drop = table_value(&stdout, "speed drop (% of reference)");
    assert!(drop > 0.1 && drop < 10.0, "speed drop {drop} %");
    // Recovery within ±2 % and ±5 % of the peak drop against the exact continuous response
    // (linear loop: 1000 rpm step response plus 200 A load response from t = 0.5 s).
    let t: Vec<f64> = (0..=10_000).map(|i| i as f64 * 1e-4).collect();
    let step = fopid::reference::step_response(&params, &fopid::Plant::PMSM, &t[1..]).unwrap();
    let after: Vec<f64> = t.iter().filter(|&&v| v > 0.5).map(|v| v - 0.5).collect();
    let load = fopid::reference::load_response(&params, &fopid::Plant::PMSM, &after).unwrap();
    let mut y = vec![0.0];
    y.extend(step.iter().map(|v| 1000.0 * v));
    let first_after = t.len() - after.len();
    for (k, v) in load.iter().enumerate() {
        y[first_after + k] += 200.0 * v;
    }
    for (band, name) in [
        (0.02, "recovery time, 2 % of drop (s)"),
        (0.05, "recovery time, 5 % of drop (s)"),
    ] {
        let exact = fopid::metrics::load_metrics_relative(&t, &y, 0.5, 1000.0, band)
            .unwrap()
            .recovery_time;
        let ours = table_value(&stdout, name);
        assert!(
            (ours - exact).abs() < 0.01,
            "{name}: {ours} vs exact {exact}"
        );
    }
    assert!(
        table_value(&stdout, "recovery time, 5 % of drop (s)")
            <= table_value(&stdout, "recovery time, 2 % of drop (s)")
    );
    // The model is used inside its fitted ranges: no warning.
    assert!(
        !stdout.lines().next().unwrap().contains("warning"),
        "{stdout}"
    );

    // out/: both FMUs (zip archives), the CSV and the plots.
    for fmu in ["FopidController.fmu", "PmsmPlant.fmu"] {
        let bytes = std::fs::read(out.join(fmu)).unwrap();
        assert_eq!(&bytes[..2], b"PK", "{fmu} is not a zip archive");
    }
    let csv = std::fs::read_to_string(out.join("demo.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("time_s,speed_rpm,exact_speed_rpm"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 10_001, "1 s at 10 kHz plus t = 0");
    let worst = rows.iter().map(|r| (r[1] - r[2]).abs()).fold(0.0, f64::max);
    // Sampled-data loop at 10 kHz against the continuous one: within 0.5 % of 1000 rpm.
    assert!(
        worst < 5.0,
        "co-simulation deviates from the exact response by {worst} rpm"
    );
    for svg in ["demo_speed.svg", "demo_load.svg"] {
        let text = std::fs::read_to_string(out.join(svg)).unwrap();
        assert!(
            text.starts_with("<svg")
                && text.contains("time t (s)")
                && text.contains("speed n (rpm)")
        );
    }
}

#[test]
fn demo_with_the_papers_a_reproduces_c1() {
    let out = scratch("c1");
    let output = Command::new(env!("CARGO_BIN_EXE_fopid"))
        .current_dir(workspace_root())
        .args(["demo", "--a", "9.968", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    // Paper eq. 30: Kp 8.032, Ki 13.207, Kd 0.0076, λ 0.983 (printed to 3–4 digits).
    assert!(
        (table_value(&stdout, "Kp") / 8.032 - 1.0).abs() < 2e-3,
        "{stdout}"
    );
    assert!(
        (table_value(&stdout, "Ki") / 13.207 - 1.0).abs() < 2e-3,
        "{stdout}"
    );
    assert!(
        (table_value(&stdout, "Kd") / 0.0076 - 1.0).abs() < 1e-2,
        "{stdout}"
    );
    assert!(
        (table_value(&stdout, "λ = μ") - 0.983).abs() < 1e-3,
        "{stdout}"
    );
    // C1 settles and recovers within the run.
    assert!(table_value(&stdout, "settling time, 2 % band (s)") < 0.5);
    assert!(table_value(&stdout, "recovery time, 2 % of drop (s)") < 0.5);
}

#[test]
fn demo_rejects_a_negative_a_with_a_typed_message() {
    let out = scratch("neg");
    let output = Command::new(env!("CARGO_BIN_EXE_fopid"))
        .current_dir(workspace_root())
        .args(["demo", "--a", "-3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("a = -3") || stderr.contains("a must"),
        "{stderr}"
    );
}

#[test]
fn demo_with_a_missing_system_fails_with_a_clear_message() {
    let out = scratch("bad");
    let output = Command::new(env!("CARGO_BIN_EXE_fopid"))
        .current_dir(workspace_root())
        .args(["demo", "--system", "systems/no_such_system.ssd", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("no_such_system.ssd") && stderr.contains("not found"),
        "{stderr}"
    );
}
