//! `fopid demo`: the README's main command. Tunes the PMSM speed loop for ωc = 40 rad/s and
//! φm = 55° (a from the estimation model, else the paper's 9.968), packs both FMUs, co-simulates
//! a 1000 rpm speed step at t = 0 and a load step at t = 0.5 s with the Rust master on
//! `systems/pmsm_speed_loop.ssd`, prints the results and writes `out/` (FMUs, CSV, SVG plots).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use fopid::sim::Scenario;
use fopid::tuning::{margins, tune_fopid, Spec};
use fopid::Plant;
use report::coefficient::ASource;
use report::loops::CosimLoop;
use report::plot::Figure;
use report::study::{response_chart, run_case, StudySettings};

#[derive(Args)]
pub struct DemoArgs {
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Crossover frequency ωc (rad/s).
    #[arg(long, default_value_t = 40.0)]
    pub wc: f64,
    /// Phase margin φm (degrees).
    #[arg(long, default_value_t = 55.0)]
    pub pm: f64,
    /// Speed reference step at t = 0 (rpm).
    #[arg(long, default_value_t = 1000.0)]
    pub reference: f64,
    /// Load step, as the equivalent q-axis current T_L/C_m (A), applied at --load-time.
    #[arg(long, default_value_t = 200.0)]
    pub load: f64,
    /// Time of the load step (s).
    #[arg(long, default_value_t = 0.5)]
    pub load_time: f64,
    /// End of the run (s).
    #[arg(long, default_value_t = 1.0)]
    pub stop: f64,
    /// Coefficient a of Kd = 1/(a·Ki): `auto` (the estimation model, else the paper's 9.968) or
    /// a number, e.g. 9.968 for the paper's C1.
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    pub a: String,
    /// The SSP system to co-simulate.
    #[arg(long, default_value = "systems/pmsm_speed_loop.ssd")]
    pub system: PathBuf,
}

pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    let started = std::time::Instant::now();
    let plant = Plant::PMSM;
    let spec = Spec {
        wc: args.wc,
        pm_deg: args.pm,
    };
    let (a, a_note) = match args.a.as_str() {
        "auto" => ASource::shipped().a(plant.tau1, plant.tau2, spec.wc, spec.pm_deg),
        text => {
            let a: f64 = text
                .parse()
                .with_context(|| format!("--a {text}: expected `auto` or a positive number"))?;
            (a, format!("a = {a} (given with --a)"))
        }
    };
    println!("a: {a_note}");
    let tuned = tune_fopid(&plant, spec, a).context("tuning the simplified FOPID")?;
    let params = tuned.params;
    let achieved = margins(&params, &plant).context("margins of the tuned loop")?;

    let fmus = super::report::ensure_fmus(false)?;
    if !args.system.is_file() {
        anyhow::bail!(
            "system {} not found (run from the repository root or give --system)",
            args.system.display()
        );
    }
    let runner = CosimLoop::new(&args.system);
    let scenario = Scenario {
        reference: args.reference,
        load_step: Some((args.load_time, args.load)),
        stop_time: args.stop,
    };
    let settings = StudySettings {
        reference_rpm: args.reference,
        load_time: args.load_time,
        load_current: args.load,
        stop_time: args.stop,
        exact_stride: 1,
        ..StudySettings::default()
    };
    let case = run_case(
        &runner,
        "tuned a-FOPID",
        &params,
        &plant,
        &scenario,
        &settings,
    )?;
    let load = case.load.expect("the demo scenario has a load step");
    let load_wide = case.load_wide.expect("the demo scenario has a load step");
    let recovery = |t: f64| {
        if t.is_finite() {
            format!("{t:.4}")
        } else {
            format!("inf (not recovered by t = {} s)", args.stop)
        }
    };

    let rows = [
        ("Kp", format!("{:.4}", params.kp)),
        ("Ki", format!("{:.4}", params.ki)),
        ("Kd", format!("{:.6}", params.kd)),
        ("λ = μ", format!("{:.4}", params.lambda)),
        ("a", format!("{a:.4}")),
        (
            "achieved ωc (rad/s)",
            format!("{:.3} (spec {})", achieved.wc, spec.wc),
        ),
        (
            "achieved φm (deg)",
            format!("{:.3} (spec {})", achieved.pm_deg, spec.pm_deg),
        ),
        ("overshoot (%)", format!("{:.2}", case.step.overshoot_pct)),
        (
            "settling time, 2 % band (s)",
            format!("{:.4}", case.step.settling_time),
        ),
        (
            "speed drop (% of reference)",
            format!("{:.3}", load.speed_drop_pct),
        ),
        (
            "recovery time, 2 % of drop (s)",
            recovery(load.recovery_time),
        ),
        (
            "recovery time, 5 % of drop (s)",
            recovery(load_wide.recovery_time),
        ),
        (
            "max |FMU co-sim − exact| (rpm)",
            format!("{:.4}", case.compared.max_deviation),
        ),
    ];
    println!(
        "\nPMSM speed loop (eq. 29), {} rpm step at t = 0, load step {} A (equivalent current) at t = {} s, co-simulated by the Rust master over the FMUs:",
        args.reference, args.load, args.load_time
    );
    for (name, value) in &rows {
        println!("  {name:<32} {value}");
    }

    // out/: the FMUs, the CSV and the plots.
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    for fmu in &fmus {
        let name = fmu.file_name().expect("FMU paths have a file name");
        std::fs::copy(fmu, args.out.join(name))
            .with_context(|| format!("cannot copy {} to {}", fmu.display(), args.out.display()))?;
    }
    let csv_path = args.out.join("demo.csv");
    write_csv(&csv_path, &case)?;
    let full = response_chart(
        &format!(
            "Speed step {} rpm and load step at {} s (FMU co-simulation)",
            args.reference, args.load_time
        ),
        std::slice::from_ref(&case),
        (0.0, args.stop),
        "FMU co-sim",
    );
    let zoom = response_chart(
        &format!(
            "Load disturbance of {} A at t = {} s",
            args.load, args.load_time
        ),
        std::slice::from_ref(&case),
        (args.load_time - 0.02, args.stop),
        "FMU co-sim",
    );
    let svg = args.out.join("demo_speed.svg");
    Figure::single(full).write_svg(&svg)?;
    let svg_load = args.out.join("demo_load.svg");
    Figure::single(zoom).write_svg(&svg_load)?;
    println!(
        "\nwrote {}: FopidController.fmu, PmsmPlant.fmu, demo.csv, demo_speed.svg, demo_load.svg ({:.1} s)",
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// time, co-simulated speed and the exact speed at every communication point.
fn write_csv(path: &Path, case: &report::study::LoopCase) -> anyhow::Result<()> {
    let trace = &case.compared.trace;
    let exact = &case.compared.exact;
    let mut text = String::from("time_s,speed_rpm,exact_speed_rpm\n");
    let mut j = 0;
    for (t, y) in trace.t.iter().zip(&trace.y) {
        // The exact reference is evaluated at every sample with t > 0; t = 0 is at rest.
        let e = if j < exact.t.len() && exact.t[j] == *t {
            j += 1;
            exact.y[j - 1]
        } else {
            0.0
        };
        text.push_str(&format!("{t},{y},{e}\n"));
    }
    let tmp = path.with_extension("csv.tmp");
    let mut file =
        std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    file.write_all(text.as_bytes())
        .with_context(|| format!("cannot write {}", tmp.display()))?;
    drop(file);
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
