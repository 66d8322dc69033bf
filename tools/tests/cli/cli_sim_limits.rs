//! `fopid sim` within bounds: absurd step counts are refused with one line instead of an abort
//! or a panic, memory does not grow with the run when rows are streamed, and Ctrl-C or SIGTERM
//! remove the extracted FMU folders (exit 130 / 143).

use crate::support;
use support::scratch;

use crate::fmus;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn fopid(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fopid"))
        .current_dir(fmus::workspace_root())
        .args(args)
        .output()
        .unwrap()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn absurd_step_counts_are_refused_with_one_line() {
    let ssd = "systems/pmsm_speed_loop.ssd";
    for stop in ["1e9", "1e15", "1e17"] {
        let started = Instant::now();
        let output = fopid(&["sim", ssd, "--stop", stop, "--step", "1e-4"]);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "--stop {stop}: {text}");
        assert!(
            text.trim_end().lines().count() == 1 && text.contains("invalid step count"),
            "--stop {stop}: {text}"
        );
        assert!(
            text.contains("more than the limit of 10000000000"),
            "{text}"
        );
        assert!(started.elapsed() < Duration::from_secs(60));
    }
    let output = fopid(&[
        "sim",
        ssd,
        "--stop",
        "1e3",
        "--step",
        "1e-4",
        "--max-steps",
        "1000",
    ]);
    assert!(
        stderr(&output).contains("more than the limit of 1000"),
        "{}",
        stderr(&output)
    );
    let output = fopid(&["sim", ssd, "--max-steps", "18014398509481984"]);
    assert!(
        stderr(&output).contains("invalid --max-steps"),
        "{}",
        stderr(&output)
    );
}

/// Peak resident memory of a `fopid sim` run in kB, measured by GNU time.
fn peak_kb(args: &[&str]) -> Option<u64> {
    let time = Path::new("/usr/bin/time");
    if !time.exists() {
        eprintln!("skipping: /usr/bin/time is not installed");
        return None;
    }
    let output = Command::new(time)
        .current_dir(fmus::workspace_root())
        .arg("-f")
        .arg("peak_kb=%M")
        .arg(env!("CARGO_BIN_EXE_fopid"))
        .args(args)
        .output()
        .unwrap();
    let text = stderr(&output);
    assert!(output.status.success(), "{text}");
    text.lines()
        .find_map(|l| l.strip_prefix("peak_kb="))
        .map(|v| v.trim().parse().unwrap())
}

#[test]
fn memory_does_not_grow_with_the_step_count_when_rows_are_streamed() {
    if !fmus::fmus_ready() {
        return;
    }
    // 50,000 and 4,000,000 steps, rows streamed to /dev/null; only controller.u recorded, so no
    // metrics column is kept either. Keeping the rows would take 64 MB more for the long run.
    let run = |stop: &str| {
        peak_kb(&[
            "sim",
            "systems/pmsm_speed_loop.ssd",
            "--stop",
            stop,
            "--step",
            "1e-4",
            "--set",
            "controller.reference=1",
            "--record",
            "controller.u",
            "--out",
            "/dev/null",
        ])
    };
    let (Some(short), Some(long)) = (run("5"), run("400")) else {
        return;
    };
    eprintln!("peak memory: {short} kB for 5e4 steps, {long} kB for 4e6 steps");
    assert!(long < short + 16_000, "grew from {short} kB to {long} kB");
}

fn cosim_folders(tmp: &Path) -> Vec<PathBuf> {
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

fn interrupted_run_cleans_up(signal: &str, code: i32) {
    let tmp = scratch(signal);
    let mut child = Command::new(env!("CARGO_BIN_EXE_fopid"))
        .current_dir(fmus::workspace_root())
        .env("TMPDIR", &*tmp)
        .args([
            "sim",
            "systems/pmsm_speed_loop.ssd",
            "--stop",
            "100000",
            "--step",
            "1e-4",
            "--set",
            "controller.reference=1",
            "--record",
            "controller.u",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until both FMUs are extracted (the run then steps for minutes).
    let started = Instant::now();
    while cosim_folders(&tmp).len() < 2 {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the FMUs were never extracted"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(200));
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(code), "after SIG{signal}");
    assert_eq!(
        cosim_folders(&tmp),
        Vec::<PathBuf>::new(),
        "after SIG{signal}"
    );
}

#[test]
fn sigint_and_sigterm_remove_the_extracted_folders() {
    if !fmus::fmus_ready() {
        return;
    }
    interrupted_run_cleans_up("INT", 130);
    interrupted_run_cleans_up("TERM", 143);
}
