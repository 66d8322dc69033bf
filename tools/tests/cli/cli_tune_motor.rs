//! `fopid tune --motor`: the plant derived from motor data (eqs. 24–28) instead of `--plant`.

use std::process::{Command, Output};

use fopid::drive::Motor;

fn tune(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fopid"))
        .arg("tune")
        .args(args)
        .output()
        .expect("run the fopid binary")
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

fn motor_arg(m: &Motor) -> String {
    format!(
        "{},{},{},{},{},{},{}",
        m.r, m.l, m.ce, m.cm, m.gd2, m.ks, m.ts
    )
}

#[test]
fn the_default_motor_tunes_like_eq29() {
    let spec = ["--wc", "40", "--pm", "55", "--a", "9.968", "--json"];
    let by_plant = json(&tune(&spec));
    let m = motor_arg(&Motor::eq29());
    let mut args = spec.to_vec();
    args.extend(["--motor", &m]);
    let by_motor = json(&tune(&args));
    let plant = &by_motor["plant"];
    for (key, eq29) in [("K", 47979.257), ("tau1", 127.38), ("tau2", 9995.678)] {
        let got = plant[key].as_f64().unwrap();
        assert!((got / eq29 - 1.0).abs() < 1e-9, "{key}: {got}");
    }
    for key in ["Kp", "Ki", "lambda"] {
        let a = by_plant[key].as_f64().unwrap();
        let b = by_motor[key].as_f64().unwrap();
        assert!((a / b - 1.0).abs() < 1e-8, "{key}: {a} vs {b}");
    }
}

#[test]
fn another_motor_prints_the_reduction_from_its_time_constants() {
    // R, L, C_e, C_m, GD², K_s, T_s; expected values from T_l = L/R, T_m = GD² R/(375 C_e C_m):
    // τ1 = 1/T_l, τ2 = (K_s/(R T_s) + 1/T_m)/T_l, K = K_s/(C_e T_m T_s T_l).
    let (r, l, ce, cm, gd2, ks, ts) = (0.8, 6e-3, 0.1, 0.95, 60.0, 0.006, 1e-4);
    let tl = l / r;
    let tm = gd2 * r / (375.0 * ce * cm);
    let expected = [
        ("K", ks / (ce * tm * ts * tl)),
        ("tau1", 1.0 / tl),
        ("tau2", (ks / (r * ts) + 1.0 / tm) / tl),
    ];
    let m = format!("{r},{l},{ce},{cm},{gd2},{ks},{ts}");
    let text = tune(&["--wc", "40", "--pm", "55", "--a", "9", "--motor", &m]);
    let out = String::from_utf8_lossy(&text.stdout);
    assert!(out.contains("derived K"), "{out}");
    let v = json(&tune(&[
        "--wc", "40", "--pm", "55", "--a", "9", "--motor", &m, "--json",
    ]));
    for (key, want) in expected {
        let got = v["plant"][key].as_f64().unwrap();
        assert!((got / want - 1.0).abs() < 1e-12, "{key}: {got} vs {want}");
    }
}

#[test]
fn bad_motor_arguments_are_named() {
    let o = tune(&["--wc", "40", "--pm", "55", "--a", "9", "--motor", "1,2,3"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("seven"));
    let o = tune(&[
        "--wc",
        "40",
        "--pm",
        "55",
        "--a",
        "9",
        "--motor",
        "0.5,x,1,1,1,1,1",
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("L = \"x\""));
    let o = tune(&[
        "--wc",
        "40",
        "--pm",
        "55",
        "--a",
        "9",
        "--motor",
        "0.5,1,1,1,-2,1,1",
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("GD2"));
    let o = tune(&[
        "--wc",
        "40",
        "--pm",
        "55",
        "--a",
        "9",
        "--motor",
        "1,1,1,1,1,1,1",
        "--plant",
        "1,2,3",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot be used with"));
}
