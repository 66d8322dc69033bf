//! `fopid report` end to end: the study regenerated from the FMUs by the Rust master, with the
//! paper's printed values beside ours, checked against the exact continuous responses.

use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fopid-cli-report-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The cells of the Markdown table row starting with `| label |` after `caption`.
fn row(md: &str, caption: &str, label: &str) -> Vec<String> {
    let start = md.find(caption).unwrap_or_else(|| panic!("no '{caption}'"));
    let line = md[start..]
        .lines()
        .find(|l| l.starts_with(&format!("| {label} |")))
        .unwrap_or_else(|| panic!("no row '{label}' after '{caption}'"));
    line.trim_matches('|')
        .split(" | ")
        .map(|c| c.trim().to_string())
        .collect()
}

/// Exact 2 % settling time of a 1000 rpm step (1 ms grid on 0..1 s).
fn exact_settling(params: &fopid::FopidParams) -> f64 {
    let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 1e-3).collect();
    let mut y = vec![0.0];
    y.extend(fopid::reference::step_response(params, &fopid::Plant::PMSM, &t[1..]).unwrap());
    fopid::metrics::step_metrics(&t, &y, 1.0)
        .unwrap()
        .settling_time
}

/// A tiny sweep CSV for one plant (τ1 = 100, τ2 = 6800): a = 12 e^{−0.03 ωc}, two φm.
fn tiny_sweep(dir: &Path) -> PathBuf {
    let mut text = String::from("tau1,tau2,wc,pm,a_opt,itae,Kp,Ki,lambda,status\n");
    for wc in [34.0f64, 40.0, 46.0, 52.0] {
        for pm in [40.0, 50.0] {
            let a = 12.0 * (-0.03 * wc).exp();
            text.push_str(&format!("100,6800,{wc},{pm},{a},0.01,8,13,0.98,ok\n"));
        }
    }
    let path = dir.join("tiny_sweep.csv");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn report_regenerates_the_study_beside_the_paper() {
    let out = scratch("ok");
    let sweep = tiny_sweep(&out);
    let output = Command::new(env!("CARGO_BIN_EXE_fopid"))
        .current_dir(workspace_root())
        .args(["report", "--sweep"])
        .arg(&sweep)
        .arg("--out")
        .arg(out.join("r"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "stdout:\n{stdout}\nstderr:\n{stderr}"
    );
    let dir = out.join("r");
    let md = std::fs::read_to_string(dir.join("index.md")).unwrap();
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();

    // The time responses come from the master over the FMUs.
    assert!(md.contains("Rust co-simulation master"), "{md}");
    // Every figure the report references exists and is an SVG with labelled axes.
    for line in md.lines().filter(|l| l.starts_with("![")) {
        let file = &line[line.find("](").unwrap() + 2..line.len() - 1];
        let svg = std::fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(svg.starts_with("<svg"), "{file}");
        assert!(
            html.contains(&format!("src=\"{file}\"")),
            "{file} missing from the HTML"
        );
    }
    for fig in [
        "fig13_bode_c1.svg",
        "fig14_gain_c1.svg",
        "fig15_step.svg",
        "fig16_load.svg",
        "fig17_step.svg",
        "fig18_load.svg",
        "fig10_feasible_FOPI.svg",
        "fig11_feasible_integer_PID.svg",
        "fig12_feasible_simplified_FOPID.svg",
        "fig04_a_vs_wc.svg",
    ] {
        assert!(md.contains(fig), "{fig} not in the report");
    }
    // The sweep CSV was used, and its eq. 21 fit recovers A = 12, B = −0.03.
    assert!(md.contains("tiny_sweep.csv"));
    let fit = row(&md, "Eq. 21 per plant", "100");
    assert!(
        (fit[3].parse::<f64>().unwrap() - 12.0).abs() < 1e-3,
        "{fit:?}"
    );
    assert!(
        (fit[4].parse::<f64>().unwrap() + 0.03).abs() < 1e-4,
        "{fit:?}"
    );

    // Tables 1 and 3: the paper's printed values beside ours, ours matching the exact response.
    let c3 = row(&md, "Table 1: step response", "C3 opt-FOPID");
    let c4 = row(&md, "Table 1: step response", "C4 a-FOPID");
    assert_eq!((c3[2].as_str(), c3[4].as_str()), ("0.313", "19.49"));
    assert_eq!((c4[2].as_str(), c4[4].as_str()), ("0.255", "21.46"));
    let c5 = row(&md, "Table 3: step response", "C5 BS-FOPID");
    let c6 = row(&md, "Table 3: step response", "C6 a-FOPID");
    assert_eq!((c5[2].as_str(), c5[4].as_str()), ("0.408", "24.24"));
    assert_eq!((c6[2].as_str(), c6[4].as_str()), ("0.292", "22.44"));
    for (cells, c) in [
        (&c3, report::paper::C3),
        (&c4, report::paper::C4),
        (&c5, report::paper::C5),
        (&c6, report::paper::C6),
    ] {
        let ours: f64 = cells[1].parse().unwrap();
        let exact = exact_settling(&c.params);
        assert!(
            (ours - exact).abs() < 0.01,
            "{}: report {ours} s, exact {exact} s",
            c.id
        );
        // Largest deviation from the exact response: below 0.5 % of the 1000 rpm step.
        assert!(cells[5].parse::<f64>().unwrap() < 5.0, "{cells:?}");
    }
    let t2 = row(&md, "Table 2: load disturbance", "C4 a-FOPID");
    assert_eq!((t2[2].as_str(), t2[4].as_str()), ("0.055", "1.83"));
    let t4 = row(&md, "Table 4: load disturbance", "C6 a-FOPID");
    assert_eq!(t4[2], "not printed");
    // The conditions the paper leaves out are stated.
    for stated in ["1000 rpm", "200 A", "±2 % band", "No output saturation"] {
        assert!(md.contains(stated), "'{stated}' not stated");
    }
}

#[test]
fn report_with_an_unreadable_sweep_fails_naming_the_file() {
    let out = scratch("bad");
    let output = Command::new(env!("CARGO_BIN_EXE_fopid"))
        .current_dir(workspace_root())
        .args([
            "report",
            "--loop",
            "in-process",
            "--sweep",
            "no/such/sweep.csv",
            "--out",
        ])
        .arg(out.join("r"))
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("no/such/sweep.csv"), "{stderr}");
}
