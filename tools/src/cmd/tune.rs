//! `fopid tune`: the simplified FOPID (Kd = 1/(a·Ki), μ = λ) from ωc, φm and a, with the
//! margins it actually achieves.

use anyhow::{bail, Context};
use clap::Args;
use fopid::drive::Motor;
use fopid::tuning::{margins, tune_fopid_meeting_spec, Spec};
use fopid::{FopidParams, Plant};
use serde_json::json;

const EQ29: &str = "47979.257,127.38,9995.678";

#[derive(Args)]
#[command(
    long_about = "Tune the simplified FOPID C(s) = Kp(1 + Ki/s^λ + Kd·s^λ) with Kd = 1/(a·Ki) \
    for the plant G(s) = K/(s³ + τ1·s² + τ2·s) so that the open loop crosses 0 dB at ωc with \
    phase margin φm and a flat phase there (paper eqs. 2–16). Prints Kp, Ki, Kd, λ, μ, a and the \
    achieved crossover (rad/s), phase margin (degrees) and phase slope (rad per rad/s). When the \
    equations have several roots with λ in (0, 2), the one with λ closest to 1 is chosen and the \
    others are listed."
)]
pub struct TuneArgs {
    /// Plant as K,TAU1,TAU2 (K in rpm/(A·s²), τ1 in 1/s, τ2 in 1/s²); default: the PMSM of eq. 29.
    #[arg(long, value_name = "K,TAU1,TAU2", default_value = EQ29)]
    plant: String,
    /// Plant from motor data instead of --plant: R (Ω), L (H), C_e (V/rpm), C_m (N·m/A),
    /// GD² (N·m²) and the current loop's K_s (V/A) and T_s (s) of eqs. 24–27, reduced to
    /// K, τ1, τ2 (printed). The default motor of PmsmDrive reduces to eq. 29.
    #[arg(long, value_name = "R,L,CE,CM,GD2,KS,TS", conflicts_with = "plant")]
    motor: Option<String>,
    /// Gain crossover frequency ωc in rad/s (> 0).
    #[arg(long, value_name = "RAD_PER_S")]
    wc: f64,
    /// Phase margin φm in degrees, in (0, 180).
    #[arg(long, value_name = "DEG")]
    pm: f64,
    /// Coefficient a of Kd = 1/(a·Ki) (> 0), or `auto` to estimate it from the plant's τ1, τ2
    /// and ωc with the shipped estimation model (eqs. 21–23; warns when outside its ranges).
    #[arg(long, value_name = "A")]
    a: String,
    /// Print one JSON object (keys Kp, Ki, Kd, lambda, mu, a, wc, pm, phase_slope, other_roots).
    #[arg(long)]
    json: bool,
}

fn parse_plant(text: &str) -> anyhow::Result<Plant> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("--plant must be three comma-separated numbers K,TAU1,TAU2, got {text:?}");
    }
    let mut values = [0.0; 3];
    for (value, (part, name)) in values
        .iter_mut()
        .zip(parts.iter().zip(["K", "TAU1", "TAU2"]))
    {
        *value = part
            .parse()
            .with_context(|| format!("--plant: {name} = {part:?} is not a number"))?;
    }
    let plant = Plant {
        k: values[0],
        tau1: values[1],
        tau2: values[2],
    };
    for (name, v) in [("K", plant.k), ("TAU1", plant.tau1), ("TAU2", plant.tau2)] {
        if !(v.is_finite() && v > 0.0) {
            bail!("--plant: {name} = {v} must be a finite number > 0");
        }
    }
    Ok(plant)
}

fn parse_motor(text: &str) -> anyhow::Result<Motor> {
    const NAMES: [&str; 7] = ["R", "L", "CE", "CM", "GD2", "KS", "TS"];
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != NAMES.len() {
        bail!("--motor must be seven comma-separated numbers R,L,CE,CM,GD2,KS,TS, got {text:?}");
    }
    let mut v = [0.0; 7];
    for (value, (part, name)) in v.iter_mut().zip(parts.iter().zip(NAMES)) {
        let parsed: f64 = part
            .parse()
            .with_context(|| format!("--motor: {name} = {part:?} is not a number"))?;
        *value = parsed;
        if !(parsed.is_finite() && parsed > 0.0) {
            bail!("--motor: {name} = {value} must be a finite number > 0");
        }
    }
    Ok(Motor::new(v[0], v[1], v[2], v[3], v[4], v[5], v[6])?)
}

/// What `--a` asked for.
enum Coefficient {
    Given(f64),
    Auto,
}

fn parse_a(text: &str) -> anyhow::Result<Coefficient> {
    if text.trim().eq_ignore_ascii_case("auto") {
        return Ok(Coefficient::Auto);
    }
    text.trim()
        .parse()
        .map(Coefficient::Given)
        .with_context(|| format!("--a must be a number > 0 or `auto`, got {text:?}"))
}

/// a from the shipped estimation model, with a warning on stderr for every input outside the
/// ranges it was fitted on (τ1, τ2, ωc; and φm, which the model does not use but was fitted over).
fn estimated_a(plant: &Plant, spec: &Spec) -> anyhow::Result<f64> {
    let model = estimation::EstimationModel::shipped();
    let (a, warnings) = model
        .predict(plant.tau1, plant.tau2, spec.wc)
        .context("--a auto: estimating a")?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let pm = model.ranges.pm;
    if spec.pm_deg < pm[0] || spec.pm_deg > pm[1] {
        eprintln!(
            "warning: pm = {} is outside the fitted range [{}, {}]: the estimate of a was not \
             validated there",
            spec.pm_deg, pm[0], pm[1]
        );
    }
    eprintln!("a = {a} (estimated by the shipped model, eqs. 21-23)");
    Ok(a)
}

fn root_json(p: &FopidParams) -> serde_json::Value {
    json!({ "Kp": p.kp, "Ki": p.ki, "Kd": p.kd, "lambda": p.lambda, "mu": p.mu })
}

pub fn run(args: TuneArgs) -> anyhow::Result<()> {
    let motor = args.motor.as_deref().map(parse_motor).transpose()?;
    let plant = match &motor {
        Some(m) => m.reduce().context("--motor: reducing to K, tau1, tau2")?,
        None => parse_plant(&args.plant)?,
    };
    let spec = Spec {
        wc: args.wc,
        pm_deg: args.pm,
    };
    let (a, estimated) = match parse_a(&args.a)? {
        Coefficient::Given(a) => (a, false),
        Coefficient::Auto => (estimated_a(&plant, &spec)?, true),
    };
    // A root whose loop crosses 0 dB again, is unstable or has degenerate gains is refused
    // (fopid::tuning::check_meets_spec), with the reason.
    let tuned = tune_fopid_meeting_spec(&plant, spec, a)?;
    let p = tuned.params;
    let achieved = margins(&p, &plant).context("computing the achieved margins")?;
    if args.json {
        let mut out = json!({
            "Kp": p.kp,
            "Ki": p.ki,
            "Kd": p.kd,
            "lambda": p.lambda,
            "mu": p.mu,
            "a": tuned.a,
            "wc": achieved.wc,
            "pm": achieved.pm_deg,
            "phase_slope": achieved.phase_slope,
            "other_roots": tuned.other_roots.iter().map(root_json).collect::<Vec<_>>(),
        });
        if motor.is_some() {
            out["plant"] = json!({ "K": plant.k, "tau1": plant.tau1, "tau2": plant.tau2 });
        }
        println!("{out}");
    } else {
        if let Some(m) = &motor {
            println!(
                "motor: R = {} ohm, L = {} H, C_e = {} V/rpm, C_m = {} N.m/A, GD2 = {} N.m^2, \
                 K_s = {} V/A, T_s = {} s",
                m.r, m.l, m.ce, m.cm, m.gd2, m.ks, m.ts
            );
            println!("derived K    = {}", plant.k);
            println!("derived tau1 = {}", plant.tau1);
            println!("derived tau2 = {}", plant.tau2);
        }
        println!(
            "plant: G(s) = {}/(s^3 + {} s^2 + {} s)",
            plant.k, plant.tau1, plant.tau2
        );
        println!(
            "specs: wc = {} rad/s, pm = {} deg, a = {a}{}",
            spec.wc,
            spec.pm_deg,
            if estimated {
                " (estimated by the model)"
            } else {
                ""
            }
        );
        println!("Kp          = {:.6}", p.kp);
        println!("Ki          = {:.6}", p.ki);
        println!("Kd          = {:.6}  (= 1/(a Ki))", p.kd);
        println!("lambda      = {:.6}", p.lambda);
        println!("mu          = {:.6}", p.mu);
        println!("a           = {}", tuned.a);
        println!("achieved wc = {:.6} rad/s", achieved.wc);
        println!("achieved pm = {:.6} deg", achieved.pm_deg);
        println!(
            "phase slope = {:.3e} rad/(rad/s) at wc",
            achieved.phase_slope
        );
        for r in &tuned.other_roots {
            println!(
                "other root: Kp = {:.6}, Ki = {:.6}, Kd = {:.6e}, lambda = mu = {:.6}",
                r.kp, r.ki, r.kd, r.lambda
            );
        }
    }
    Ok(())
}
