//! `fopid sweep`, `fopid sweep merge` and `fopid fit` end to end: byte-identical output for any
//! thread count or sharding, clear errors on bad input, and a fit report.

use crate::support;
use support::scratch;

use std::path::Path;
use std::process::Command;

fn fopid() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fopid"))
}

const GRID: [&str; 8] = [
    "--tau1", "100,160", "--tau2", "8000", "--wc", "40:60:20", "--pm", "36,54",
];

fn sweep(out: &Path, extra: &[&str]) -> std::process::Output {
    let o = fopid()
        .arg("sweep")
        .args(GRID)
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

#[test]
fn sweep_is_identical_across_threads_and_shards() {
    let dir = scratch("sweep1");
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    sweep(&a, &["--threads", "1"]);
    sweep(&b, &["--threads", "2"]);
    let full = std::fs::read(&a).unwrap();
    assert_eq!(full, std::fs::read(&b).unwrap());
    let text = String::from_utf8(full.clone()).unwrap();
    // The paper's ten columns first, then the branch optimum (λ ≤ 1).
    assert!(text.starts_with(
        "tau1,tau2,wc,pm,a_opt,itae,Kp,Ki,lambda,status,a_branch,itae_branch,lambda_branch\n"
    ));
    assert_eq!(text.lines().count(), 9);
    let shards: Vec<_> = (1..=3).map(|i| dir.join(format!("s{i}.csv"))).collect();
    for (i, s) in shards.iter().enumerate() {
        sweep(s, &["--shard", &format!("{}/3", i + 1)]);
    }
    let merged = dir.join("m.csv");
    let o = fopid()
        .args(["sweep", "merge"])
        .args(&shards)
        .args(GRID)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&merged).unwrap(), full);
    // An absent shard is refused and leaves no output behind.
    let partial = dir.join("p.csv");
    let o = fopid()
        .args(["sweep", "merge"])
        .args(&shards[..2])
        .args(GRID)
        .arg("--out")
        .arg(&partial)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing"));
    assert!(!partial.exists());
}

#[test]
fn bad_arguments_are_reported() {
    let dir = scratch("sweep2");
    for (args, needle) in [
        (vec!["--tau1", "90:180"], "start:stop:step"),
        (vec!["--shard", "0/4"], "1..=N"),
        (vec!["--pm", "120"], "pm"),
        (vec!["--threads", "0"], "threads"),
    ] {
        let o = fopid()
            .arg("sweep")
            .args(&args)
            .arg("--out")
            .arg(dir.join("x.csv"))
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let o = fopid()
        .args(["fit", "/nonexistent/sweep.csv"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/sweep.csv"));
}

#[test]
fn fit_reports_each_stage() {
    let dir = scratch("sweep3");
    // Synthetic sweep from a known model (a = A e^{B ωc}, A and B of the eqs. 22–23 forms).
    let mut text = String::from(
        "tau1,tau2,wc,pm,a_opt,itae,Kp,Ki,lambda,status,a_branch,itae_branch,lambda_branch\n",
    );
    for t1 in [90.0, 120.0, 150.0, 180.0] {
        for t2 in [6000.0, 7500.0, 9000.0, 11000.0] {
            for w in [34.0, 52.0, 70.0] {
                let x: f64 = t2 / t1;
                let a = 30.0 * (-0.03 * x).exp() + 4.0 * (0.002 * x).exp();
                let b = -0.04 + 1e-6 * t2 - 2e-5 * t1;
                let a = a * (b * w).exp();
                // The fit uses the branch columns; a_opt differs to prove it.
                text += &format!("{t1},{t2},{w},40,{},1,1,1,1.2,ok,{a},1,1\n", 3.0 * a);
            }
        }
    }
    let csv = dir.join("s.csv");
    std::fs::write(&csv, text).unwrap();
    let model = dir.join("m.json");
    let o = fopid()
        .arg("fit")
        .arg(&csv)
        .arg("--out")
        .arg(&model)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    for needle in ["eq. 21", "eq. 22", "eq. 23", "worst relative error"] {
        assert!(out.contains(needle), "{out}");
    }
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
    assert_eq!(json["b_coefficients"].as_array().unwrap().len(), 9);
    assert!(json["stats"]["worst_rel_error_points"].as_f64().unwrap() < 1e-6);
}

#[test]
fn an_overflowing_range_is_refused() {
    let dir = scratch("sweep4");
    let out = dir.join("x.csv");
    let o = fopid()
        .args(["sweep", "--tau1", "90:1e300:1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success(), "0 design points accepted");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("tau1") && err.contains("1,000,000"), "{err}");
    assert!(!out.exists());
}

#[test]
fn an_unwritable_out_fails_before_computing_with_the_reason_once() {
    let o = fopid()
        .args([
            "sweep", "--tau1", "100", "--tau2", "8000", "--wc", "40", "--pm", "40",
        ])
        .args(["--out", "/nonexistent/x.csv"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    // Named as the option, before the sweep (whose summary line would follow a computation).
    assert!(err.contains("--out /nonexistent/x.csv"), "{err}");
    assert!(!err.contains("design points"), "{err}");
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");
}

#[test]
fn a_killed_sweep_resumes_and_gives_the_same_bytes() {
    let dir = scratch("sweep5");
    let grid = ["--tau1", "100", "--tau2", "6800", "--threads", "1"];
    let full = dir.join("full.csv");
    let o = fopid()
        .arg("sweep")
        .args(grid)
        .arg("--out")
        .arg(&full)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Kill a second run once its journal holds a few finished points.
    let out = dir.join("resumed.csv");
    let journal = dir.join("resumed.csv.journal");
    let mut child = fopid()
        .arg("sweep")
        .args(grid)
        .arg("--out")
        .arg(&out)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    loop {
        let lines = std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count());
        if lines > 10 || std::time::Instant::now() > deadline {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !out.exists(),
        "the run finished before it could be interrupted"
    );
    let kept = std::fs::read_to_string(&journal).unwrap().lines().count() - 1;
    assert!(kept >= 10, "journal kept {kept} points");
    let o = fopid()
        .arg("sweep")
        .args(grid)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("resuming:"), "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&full).unwrap());
    assert!(!journal.exists(), "journal left behind");
}
